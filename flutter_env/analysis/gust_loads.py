"""Measured gust loads of the unsteady panel method, for comparison with thin-airfoil
gust theory (:mod:`flutter_env.theory.gusts`): Küssner's indicial lift, Sears's
function, and the typical section's response to a sinusoidal gust.

Units and conventions as :mod:`.panel_loads`: chord 2 (b = 1, leading edge at x = 0),
U∞ = ρ = 1, s = U∞t/b, h positive down, α nose up, lift and gust velocity positive up,
harmonic quantities Re(x̂ e^{iks}). The gust is a frozen field convected at U∞
(:class:`~flutter_env.aero.inflow.Gust`); its clock is the flow's t = nΔt.

* :func:`kussner_lift`: the section at α = 0 entering a sharp-edged gust of w₀ whose
  front reaches the leading edge at s = 0; the lift (less the section's own at α = 0)
  over L∞, the steady lift the section has at the angle w₀/U∞ in the same
  discretisation (the ratio compares with ψ(s) whatever the section's lift slope).
* :func:`sears_run`: a sinusoidal gust w₀ cos(ks) at the mid-chord; the lift's first
  harmonic over the last period over the same quasi-steady lift a₀ ρ U∞ b w₀ (a₀ the
  section's own lift slope): Sears's S(k) (``S_2pi``: over 2π ρ U∞ b w₀).
* :func:`section_gust_run`: a typical section on its linear springs
  (:class:`~flutter_env.models.unsteady.section_model.SectionModel`) in a sinusoidal
  gust, started on the linear Theodorsen-Sears model's periodic motion
  (:func:`~flutter_env.theory.gusts.section_gust_response`) so that little transient
  is left to decay; the first harmonics of h/b and α over the last periods, per unit
  w₀/U∞.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._checks import MAX_STEPS_PER_CALL, integer, real_number
from .._repr import short_repr
from ..aero.inflow import Gust
from ..aero.unsteady import Kinematics, UnsteadyConfig, UnsteadyFlow
from ..models.unsteady.section_model import SectionModel
from ..structure.section import SectionParameters
from ..theory.gusts import section_gust_response
from .panel_loads import K_MAX, MAX_WAKE_SLOTS, _semichord, steady_lift_slope

__all__ = [
    "KUSSNER_S",
    "SEARS_K",
    "SearsRun",
    "SectionGustRun",
    "kussner_lift",
    "sears_run",
    "section_gust_run",
]

#: Distances (semichords past the leading edge) at which the Küssner lift is reported.
KUSSNER_S = (1.0, 2.0, 4.0, 6.0, 10.0, 20.0)
#: The reduced frequencies of Sears's function in the validation.
SEARS_K = (0.05, 0.1, 0.2, 0.5, 1.0)
#: The largest gust of these runs, w₀/U∞: the loads are compared with linear theory.
MAX_GUST = 0.1


def _chord_ends(airfoil) -> tuple[float, float]:
    x = np.asarray(airfoil.nodes).real
    return float(x.min()), float(x.max())


def _gust_amplitude(w0) -> float:
    w0 = real_number("w0", w0, why="w0/U, the gust's amplitude")
    if w0 == 0.0 or abs(w0) > MAX_GUST:
        raise ValueError(f"w0 must be nonzero and |w0| <= {MAX_GUST:g} (w0/U, a linear-theory gust), got {w0!r}")
    return w0


def _steps(text: str, n: float, ds: float) -> None:
    if n > MAX_STEPS_PER_CALL:
        raise ValueError(
            f"{text} is {n:.3g} steps of ds = {ds:g}; a single call may take at most {MAX_STEPS_PER_CALL:,}"
            " steps (flutter_env._checks.MAX_STEPS_PER_CALL)"
        )


def _first_harmonic(t, x, w) -> complex:
    """x̂ of x ≈ Re(x̂ e^{iwt}) + c, least squares."""
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones(t.size)])
    (xs, xc, _), *_ = np.linalg.lstsq(basis, x, rcond=None)
    return complex(xc, -xs)


# ---------------------------------------------------------------------------
# Küssner
# ---------------------------------------------------------------------------


def kussner_lift(airfoil, s_values=KUSSNER_S, *, ds: float = 0.05, w0: float = 0.01, wake: str = "body", **config):
    """L(s)/L∞ of the panel model entering a sharp-edged gust (module docstring).

    Parameters
    ----------
    airfoil : Airfoil of chord 2 (b = 1) at α = 0.
    s_values : sequence of float
        Distances the front has travelled past the leading edge (semichords), each a
        positive multiple of ``ds``.
    ds : float
        U∞Δt/b, in (0, 0.1].
    w0 : float
        The gust's velocity over U∞ (positive up), nonzero, |w0| ≤ 0.1.
    wake, config
        The wake model and further UnsteadyConfig fields; the default body-frame wake
        holds every element shed during the run.

    Returns
    -------
    ndarray
        (L(s) − L₀)/L∞ at ``s_values``: L₀ the section's steady lift at α = 0 (0 for a
        symmetric one), L∞ = its steady lift at the angle w0 (:func:`~.panel_loads.steady_lift_slope`).
    """
    ds = real_number("ds", ds, positive=True, high=0.1, why="U dt/b, the body wake's slot")
    w0 = _gust_amplitude(w0)
    s_values = np.asarray(s_values, dtype=float)
    if s_values.ndim != 1 or s_values.size == 0 or not np.all(np.isfinite(s_values)):
        raise ValueError(f"s_values must be a non-empty 1-D sequence of finite distances, got {s_values!r}")
    b = _semichord(airfoil)
    steps = np.rint(s_values / (ds * 1.0)).astype(int)
    if np.any(steps < 1) or np.any(np.abs(steps * ds - s_values) > 1e-9 * np.maximum(s_values, 1.0)):
        raise ValueError(f"every s must be a positive multiple of ds = {ds!r}, got {s_values.tolist()!r}")
    _steps(f"s = {s_values.max():g}", steps.max(), ds)
    if steps.max() + 10 > MAX_WAKE_SLOTS:
        raise ValueError(f"s = {s_values.max():g} needs {steps.max() + 10:,} wake slots, more than {MAX_WAKE_SLOTS:,}")
    opts = {"wake_slots": int(steps.max()) + 10, **config}
    cfg = UnsteadyConfig(dt=ds * b, z_ref=0.5 * b, wake=wake, semichord=b, **opts)
    U = cfg.U_inf
    rest = Kinematics()
    L0 = UnsteadyFlow(airfoil, cfg, rest, start="steady").step(rest).lift
    L_inf = steady_lift_slope(airfoil, cfg, w0) * cfg.rho * U**2 * b * w0
    x_le, _ = _chord_ends(airfoil)
    flow = UnsteadyFlow(airfoil, cfg, rest, start="steady", gust=Gust.step(w0 * U, x_ref=x_le, t0=0.0))
    out = np.empty(s_values.size)
    want = {}
    for i, n in enumerate(steps):
        want.setdefault(int(n), []).append(i)
    for n in range(1, int(steps.max()) + 1):
        r = flow.step(rest)
        for i in want.get(n, ()):
            out[i] = (r.lift - L0) / L_inf
    return out


# ---------------------------------------------------------------------------
# Sears
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
@short_repr
class SearsRun:
    """One sinusoidal-gust run of the panel model (:func:`sears_run`).

    Attributes
    ----------
    k, w0 : the gust (reduced frequency, amplitude over U∞).
    lift : complex, the lift's first harmonic L̂ (L = Re(L̂ e^{iks}), ρ = U∞ = b = 1).
    S : complex, L̂ over the quasi-steady a₀ ρ U∞ b w₀ (a₀ the section's own lift slope).
    S_2pi : complex, L̂ over 2π ρ U∞ b w₀.
    lift_slope : a₀ = L/(ρ U∞² b α), steady, the same discretisation.
    ds, n_panels, cycles, wake_length : the resolution.
    """

    k: float
    w0: float
    lift: complex
    S: complex
    S_2pi: complex
    lift_slope: float
    ds: float
    n_panels: int
    cycles: int
    wake_length: float


def _period_steps(k: float, ds: float, cycles: int, what: str) -> tuple[int, float]:
    T = 2.0 * math.pi / k
    _steps(f"{what} of k = {k:g}", cycles * T / ds, ds)
    per = math.ceil(T / ds - 1e-9)
    if per < 3:
        raise ValueError(f"k = {k:g} with ds = {ds:g} leaves {per} steps a period; the fit needs 3 (k * ds < pi)")
    return per, T / per


def sears_run(
    airfoil,
    k: float,
    *,
    ds: float = 0.05,
    cycles: int = 4,
    w0: float = 0.01,
    wake: str = "body",
    wake_length: float | None = None,
    **config,
) -> SearsRun:
    """Sears's function of the panel model: the section at α = 0 in w₀ cos(ks) at the mid-chord.

    Parameters
    ----------
    airfoil : Airfoil of chord 2 (b = 1).
    k : float
        Reduced frequency ω b/U∞, in (0, 50].
    ds : float
        About U∞Δt/b, in (0, 0.1]; adjusted so that a period is a whole number of steps.
    cycles : int
        Periods run from the steady flow (the gust over the whole chord from the start),
        ≥ 2; the lift's first harmonic is fitted, with a constant, over the last.
    w0 : float
        The gust's amplitude over U∞, nonzero, |w0| ≤ 0.1.
    wake, wake_length, config
        The wake model; ``wake_length`` (semichords) of the body-frame wake (default: all
        that is shed during the run); further UnsteadyConfig fields.
    """
    k = real_number("k", k, low=0.0, high=K_MAX, low_open=True, why="the reduced frequency omega b/U")
    ds = real_number("ds", ds, positive=True, high=0.1, why="U dt/b, the body wake's slot")
    cycles = integer("cycles", cycles, low=2, high=1000)
    w0 = _gust_amplitude(w0)
    b = _semichord(airfoil)
    if abs(b - 1.0) > 1e-9:
        raise ValueError(f"sears_run needs an airfoil of chord 2 (b = 1), got b = {b!r}")
    per, dt = _period_steps(k, ds, cycles, f"cycles = {cycles}")
    n_steps = cycles * per
    if wake_length is None:
        slots = n_steps + 10
    else:
        wake_length = real_number("wake_length", wake_length, positive=True, why="semichords")
        slots = max(1, int(round(wake_length / dt)))
    if slots > MAX_WAKE_SLOTS:
        raise ValueError(f"the wake needs {slots:,} slots, more than {MAX_WAKE_SLOTS:,}: pass a shorter wake_length")
    cfg = UnsteadyConfig(dt=dt, z_ref=0.5, wake=wake, wake_slots=slots, semichord=1.0, **config)
    rest = Kinematics()
    a0 = steady_lift_slope(airfoil, cfg, w0)
    x_le, _ = _chord_ends(airfoil)
    gust = Gust.sine(w0 * cfg.U_inf, k, semichord=1.0, x_ref=x_le + 1.0, t0=0.0)
    flow = UnsteadyFlow(airfoil, cfg, rest, start="steady", gust=gust)
    lift = np.empty(n_steps)
    for i in range(n_steps):
        lift[i] = flow.step(rest).lift
    t = dt * np.arange(1, n_steps + 1)
    last = slice(n_steps - per, n_steps)
    L_hat = _first_harmonic(t[last], lift[last], k * cfg.U_inf)
    quasi_steady = cfg.rho * cfg.U_inf * w0 * cfg.U_inf  # ρ U∞ b w₀ (w₀ = w0 U∞, b = 1)
    return SearsRun(
        k=k,
        w0=w0,
        lift=L_hat,
        S=L_hat / (a0 * quasi_steady),
        S_2pi=L_hat / (2.0 * math.pi * quasi_steady),
        lift_slope=float(a0),
        ds=dt,
        n_panels=int(np.asarray(airfoil.nodes).size - 1),
        cycles=cycles,
        wake_length=slots * dt,
    )


# ---------------------------------------------------------------------------
# The typical section in a gust
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
@short_repr
class SectionGustRun:
    """The panel model's typical section in a sinusoidal gust (:func:`section_gust_run`).

    Attributes
    ----------
    k, U_star, w0 : the gust's reduced frequency, the section's U∞/(b ω_α), w₀/U∞.
    plunge, pitch : complex, ĥ/b and α̂ per unit w₀/U∞ (first harmonics over the last
        ``periods``).
    theory : the linear Theodorsen-Sears model's response it started from
        (:class:`~flutter_env.theory.gusts.SectionGustResponse`).
    settle, periods, dt, n_panels : the run.
    """

    k: float
    U_star: float
    w0: float
    plunge: complex
    pitch: complex
    theory: object
    settle: float
    periods: int
    dt: float
    n_panels: int


def section_gust_run(
    params: SectionParameters,
    U_star: float,
    k: float,
    *,
    airfoil,
    dt: float = 0.05,
    w0: float = 0.01,
    settle: float = 600.0,
    periods: int = 2,
    flow_options: dict | None = None,
) -> SectionGustRun:
    """The typical section on its linear springs in w₀ cos(ks) at the mid-chord (module docstring).

    Parameters
    ----------
    params : SectionParameters (β_α and the freeplay must be 0: the linear section).
    U_star : float
        U∞/(b ω_α).
    k : float
        The gust's reduced frequency, in (0, 50].
    airfoil : Airfoil of chord 2.
    dt : float
        About U∞Δt/b (≤ 0.1); adjusted so that a gust period is a whole number of steps.
    w0 : float
        w₀/U∞, nonzero, |w0| ≤ 0.1.
    settle : float
        Time (b/U∞) run before the fit, for what is left of the start's transient to
        decay; then ``periods`` gust periods are fitted.
    flow_options : dict
        UnsteadyConfig fields (default: 400 explicit wake slots and the exponential far wake).
    """
    if not isinstance(params, SectionParameters):
        raise ValueError(f"params must be a SectionParameters, got {params!r}")
    if params.beta_alpha != 0.0 or params.freeplay != 0.0:
        raise ValueError(
            f"section_gust_run is the linear section: beta_alpha and freeplay must be 0, got"
            f" {params.beta_alpha!r} and {params.freeplay!r}"
        )
    k = real_number("k", k, low=0.0, high=K_MAX, low_open=True, why="the reduced frequency omega b/U")
    dt = real_number("dt", dt, positive=True, high=0.1, why="U dt/b, the body wake's slot")
    w0 = _gust_amplitude(w0)
    settle = real_number("settle", settle, low=0.0, high=1e6, why="b/U")
    periods = integer("periods", periods, low=1, high=100)
    theory = section_gust_response(params, U_star, k)
    b = _semichord(airfoil)
    if abs(b - 1.0) > 1e-9:
        raise ValueError(f"section_gust_run needs an airfoil of chord 2 (b = 1), got b = {b!r}")
    per, dt = _period_steps(k, dt, 1, "a period")
    T = per * dt
    n_settle = per * math.ceil(settle / T - 1e-9)
    n_steps = n_settle + periods * per
    _steps(f"settle = {settle:g} and {periods} periods", n_steps, dt)
    opts = {"wake_slots": 400, "far_wake": "exponential", **(flow_options or {})}
    x_le, _ = _chord_ends(airfoil)
    gust = Gust.sine(w0, k, semichord=1.0, x_ref=x_le + 1.0, t0=0.0)
    model = SectionModel(params, U_star, airfoil, dt=dt, flow_options=opts, gust=gust)
    # the linear model's periodic motion at t = 0 (U∞ = b = 1: ω = k)
    h0, a0 = theory.plunge * w0, theory.pitch * w0
    model.reset(h=h0.real, alpha=params.alpha0 + a0.real, h_dot=(1j * k * h0).real, alpha_dot=(1j * k * a0).real)
    t = np.empty(n_steps)
    h = np.empty(n_steps)
    alpha = np.empty(n_steps)
    for i in range(n_steps):
        model.step()
        t[i], h[i], alpha[i] = (i + 1) * dt, model.q[0], model.q[1]
    last = slice(n_settle, n_steps)
    return SectionGustRun(
        k=k,
        U_star=float(U_star),
        w0=w0,
        plunge=_first_harmonic(t[last], h[last], k) / w0,
        pitch=_first_harmonic(t[last], alpha[last], k) / w0,
        theory=theory,
        settle=n_settle * dt,
        periods=periods,
        dt=dt,
        n_panels=int(np.asarray(airfoil.nodes).size - 1),
    )
