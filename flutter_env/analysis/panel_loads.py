"""Measured loads of the unsteady panel method (:mod:`flutter_env.aero.unsteady`) for
comparison with classical unsteady thin-airfoil theory (:mod:`flutter_env.theory`):
Wagner's indicial lift and Theodorsen's circulation function.

Units and conventions. Airfoils of chord 2 (semichord b = 1, leading edge at
x = 0), U∞ = 1, ρ = 1, so the distance travelled in semichords is s = U t / b = t.
h is positive down, α nose up, the lift L positive up (Theodorsen's and the
panel method's conventions).

* :func:`wagner_lift`: a run from rest at a fixed small angle, L(s)/L∞, L∞ the
  section's own steady pressure lift in the same discretisation (compare with
  :func:`~flutter_env.theory.wagner.wagner_function`).
* :func:`harmonic_run`: harmonic plunge or pitch about x = (1 + a) b, the
  first harmonic of the lift over the last cycle, and C(k) from it
  (:func:`circulation_from_lift`): Theodorsen's lift

      L = π ρ b² (ḧ + U α̇ − b a α̈) + a₀ ρ U b C(k) [ḣ + U α + b(½ − a) α̇]

  with the non-circulatory (apparent-mass) part removed and a₀ the section's
  own steady lift slope L/(ρ U² b α) (2π for the flat plate): C is the
  circulatory lift over its quasi-steady value. ``circulation_2pi`` is the
  same with a₀ = 2π.
* :class:`MeasuredCirculation`: a C(k) interpolated between measured points,
  to run the p-k method of :mod:`flutter_env.theory.theodorsen` with the
  panel model's own circulation function.

The validation (``scripts/validate_unsteady.py``, docs/unsteady_validation.md) runs
these; its own tools (convergence orders, the panel model's whole load model for
the p-k method) are in ``scripts/validation_tools.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from .._checks import MAX_STEPS_PER_CALL, integer, real_number
from .._repr import short_repr
from ..aero.unsteady import Kinematics, UnsteadyConfig, UnsteadyFlow
from ..theory.theodorsen import theodorsen_function

__all__ = [
    "HarmonicRun",
    "MeasuredCirculation",
    "WAGNER_S",
    "circulation_from_lift",
    "harmonic_run",
    "steady_lift_slope",
    "wagner_lift",
]

#: Distances (semichords) at which the Wagner lift is reported.
WAGNER_S = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
MOTIONS = ("plunge", "pitch")
#: The reduced frequencies of a harmonic run: (0, 50]. Typical sections flutter at
#: k ≲ 1 and thin-airfoil theory is checked to k of a few; a period must hold at
#: least 3 steps of ds ≤ 0.1 (the fit has three unknowns).
K_MAX = 50.0
#: UnsteadyConfig's bound on the body-frame wake's slots.
MAX_WAKE_SLOTS = 200_000
#: The largest amplitude of a harmonic run: 0.5 rad of pitch, or of the plunge's
#: quasi-steady angle k·A (the flow's validity, |α| ≤ 0.5 rad).
MAX_ANGLE = 0.5


def _semichord(airfoil) -> float:
    z = airfoil.nodes if hasattr(airfoil, "nodes") else np.asarray(airfoil)
    return 0.5 * float(np.max(np.abs(z - z[0])))


def steady_lift_slope(airfoil, config: UnsteadyConfig, alpha: float = math.radians(1.0)) -> float:
    """The section's own steady lift slope a₀ = L/(ρ U² b α) from the unsteady model's
    steady fixed point (its pressure lift, the same discretisation as the runs)."""
    flow = UnsteadyFlow(airfoil, config, Kinematics(alpha=alpha), start="steady")
    lift = flow.step(Kinematics(alpha=alpha)).lift
    b = _semichord(airfoil)
    return lift / (config.rho * config.U_inf**2 * b * alpha)


# ---------------------------------------------------------------------------
# Wagner
# ---------------------------------------------------------------------------


def wagner_lift(
    airfoil, s_values=WAGNER_S, *, ds: float = 0.05, alpha: float = math.radians(1.0), wake: str = "body", **config
) -> np.ndarray:
    """L(s)/L∞ of the panel model after an impulsive start at angle ``alpha``.

    Parameters
    ----------
    airfoil : Airfoil (chord 2 for s in semichords; any chord: s = U t / b)
    s_values : sequence of float
        Distances travelled (semichords), each a multiple of ``ds``.
    ds : float
        U∞Δt/b.
    alpha : float
        The angle (rad) held from the start.
    wake : str
        The wake model; further ``config`` fields go to UnsteadyConfig. The
        default body-frame wake holds every element shed during the run.

    Returns
    -------
    ndarray
        L(s)/L∞ at ``s_values``; L∞ is the section's steady lift at ``alpha``
        (:func:`steady_lift_slope`).
    """
    ds = real_number("ds", ds, positive=True)
    s_values = np.asarray(s_values, dtype=float)
    b = _semichord(airfoil)
    steps = np.rint(s_values / ds).astype(int)
    if np.any(steps < 1) or np.any(np.abs(steps * ds - s_values) > 1e-9 * np.maximum(s_values, 1.0)):
        raise ValueError(f"every s must be a positive multiple of ds = {ds!r}, got {s_values.tolist()!r}")
    opts = {"wake_slots": int(steps.max()) + 10, **config}
    cfg = UnsteadyConfig(dt=ds * b, z_ref=0.5 * b, wake=wake, semichord=b, **opts)
    L_inf = steady_lift_slope(airfoil, cfg, alpha) * cfg.rho * cfg.U_inf**2 * b * alpha
    flow = UnsteadyFlow(airfoil, cfg, Kinematics(alpha=alpha), start="rest")
    out = np.empty(s_values.size)
    want = {int(n): i for i, n in enumerate(steps)}
    for n in range(1, int(steps.max()) + 1):
        r = flow.step(Kinematics(alpha=alpha))
        if n in want:
            out[want[n]] = r.lift / L_inf
    return out


# ---------------------------------------------------------------------------
# Theodorsen
# ---------------------------------------------------------------------------


def circulation_from_lift(lift, k, motion: str, amplitude: float, a: float, lift_slope: float) -> complex:
    """C(k) from the complex lift amplitude of a harmonic run (module docstring).

    b = U = ρ = 1. ``motion`` "pitch": α = Im(ᾱ e^{iωt})... i.e. α = amplitude·sin ωt
    about x = (1 + a) b; "plunge": h = amplitude·sin ωt (semichords). ``lift`` is
    L̂ with L = Re(L̂ e^{iωt}). ``lift_slope`` a₀ normalises the circulatory part.
    """
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {MOTIONS}, got {motion!r}")
    w = float(k)  # ω = k U / b
    iw = 1j * w
    alpha_hat, h_hat = (-1j * amplitude, 0.0) if motion == "pitch" else (0.0, -1j * amplitude)
    non_circulatory = math.pi * (iw**2 * h_hat + iw * alpha_hat - a * iw**2 * alpha_hat)
    downwash = iw * h_hat + alpha_hat + (0.5 - a) * iw * alpha_hat
    return complex((lift - non_circulatory) / (lift_slope * downwash))


@dataclass(frozen=True)
@short_repr
class HarmonicRun:
    """One harmonic run of the panel model (:func:`harmonic_run`).

    Attributes
    ----------
    k, motion, amplitude, a : the run (amplitude: rad for pitch, semichords for plunge).
    thickness : float or None — t/c of the section if known.
    lift, moment : complex — first harmonics, L = Re(L̂ e^{iωt}) (ρ = U = b = 1),
        moment about the pivot, nose up.
    lift_slope : float — the section's own a₀ = L/(ρU²bα).
    circulation : complex — C(k) normalised by a₀.
    circulation_2pi : complex — C(k) normalised by 2π.
    ds, n_panels, wake_length, cycles : the resolution.
    """

    k: float
    motion: str
    amplitude: float
    a: float
    thickness: float | None
    lift: complex
    moment: complex
    lift_slope: float
    circulation: complex
    circulation_2pi: complex
    ds: float
    n_panels: int
    wake_length: float
    cycles: int

    @property
    def lift_magnitude(self) -> float:
        return abs(self.lift)

    @property
    def lift_phase_deg(self) -> float:
        """Phase of L̂ relative to the motion's sin ωt (the motion is Re(-i A e^{iωt})), degrees."""
        return math.degrees(np.angle(self.lift / (-1j)))


def harmonic_run(
    airfoil,
    k: float,
    motion: str,
    *,
    ds: float = 0.05,
    cycles: int = 4,
    amplitude: float | None = None,
    a: float = -0.5,
    wake: str = "body",
    wake_length: float | None = None,
    thickness: float | None = None,
    **config,
) -> HarmonicRun:
    """Harmonic plunge or pitch of the panel model and its C(k).

    Parameters
    ----------
    airfoil : Airfoil of chord 2 (b = 1).
    k : float
        Reduced frequency ω b / U (ω = k with U = b = 1), in (0, 50] (``K_MAX``).
    motion : {"plunge", "pitch"}
        Pitch α = A sin ωt about x = (1 + a) b, or plunge h = A sin ωt.
    ds : float
        About U∞Δt/b, in (0, 0.1]; adjusted so that a period is a whole number of
        steps (the bound 0.1 b is kept: ds ≤ 0.1), at least 3 (k·ds < π).
    cycles : int
        Periods run from the steady flow at rest, an integer ≥ 2; the lift's first
        harmonic is fitted (with a constant) over the last one. The run, cycles
        periods, is at most :data:`~flutter_env._checks.MAX_STEPS_PER_CALL` (10⁶)
        steps, and with the default wake at most 200,000 (the wake's slots).
    amplitude : float
        Default: 0.5° of pitch, or for plunge the amplitude whose quasi-steady
        angle kA is 0.5°. Given: > 0, at most 0.5 rad of pitch or of k·A.
    a : float
        The pivot, a semichords aft of mid-chord, in [-1, 1] (on the chord).
    wake, wake_length, config
        The wake model; ``wake_length`` (semichords, > 0) of the body-frame wake
        (default: all that is shed during the run); further UnsteadyConfig fields.
    thickness : float, optional
        Recorded with the result (t/c in [0, 1]).
    """
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {MOTIONS}, got {motion!r}")
    k = real_number("k", k, low=0.0, high=K_MAX, low_open=True, why="the reduced frequency omega b/U")
    ds = real_number("ds", ds, positive=True, high=0.1)
    cycles = integer("cycles", cycles, low=2)
    a = real_number("a", a, low=-1.0, high=1.0, why="the pivot on the chord")
    if amplitude is not None:
        amplitude = real_number("amplitude", amplitude, positive=True)
        angle = amplitude if motion == "pitch" else k * amplitude
        if angle > MAX_ANGLE:
            what = "amplitude" if motion == "pitch" else "k * amplitude (the plunge's quasi-steady angle)"
            raise ValueError(f"{what} must be <= {MAX_ANGLE:g} rad (the flow's validity), got {angle!r}")
    if wake_length is not None:
        wake_length = real_number("wake_length", wake_length, positive=True, why="semichords")
    if thickness is not None:
        thickness = real_number("thickness", thickness, low=0.0, high=1.0, why="t/c")
    b = _semichord(airfoil)
    if abs(b - 1.0) > 1e-9:
        raise ValueError(f"harmonic_run needs an airfoil of chord 2 (b = 1), got b = {b!r}")
    if amplitude is None:
        amplitude = math.radians(0.5) if motion == "pitch" else math.radians(0.5) / k
    w = k
    T = 2 * math.pi / w
    if cycles * T / ds > MAX_STEPS_PER_CALL:
        raise ValueError(
            f"cycles = {cycles} of k = {k:g} is {cycles * T / ds:.3g} steps of ds = {ds:g}; a single call may take at"
            f" most {MAX_STEPS_PER_CALL:,} steps (flutter_env._checks.MAX_STEPS_PER_CALL)"
        )
    per = math.ceil(T / ds - 1e-9)
    if per < 3:
        raise ValueError(
            f"k = {k:g} with ds = {ds:g} leaves {per} steps a period; the fit of the lift's first harmonic needs at "
            "least 3 (k * ds < pi)"
        )
    dt = T / per
    n_steps = cycles * per
    if wake_length is None:
        slots = n_steps + 10
        if slots > MAX_WAKE_SLOTS:
            raise ValueError(
                f"cycles = {cycles} of k = {k:g} is {n_steps:,} steps, and the wake that holds all they shed needs "
                f"{slots:,} slots, more than the {MAX_WAKE_SLOTS:,} of UnsteadyConfig: pass a wake_length"
            )
    else:
        if wake_length / dt > MAX_WAKE_SLOTS:
            raise ValueError(
                f"wake_length = {wake_length:g} is {wake_length / dt:.3g} slots of dt = {dt:g}, more than the "
                f"{MAX_WAKE_SLOTS:,} of UnsteadyConfig"
            )
        slots = max(1, int(round(wake_length / dt)))
    cfg = UnsteadyConfig(dt=dt, z_ref=1.0 + a, wake=wake, wake_slots=slots, semichord=1.0, **config)
    a0 = steady_lift_slope(airfoil, cfg)

    def kin(t):
        if motion == "pitch":
            return Kinematics(alpha=amplitude * math.sin(w * t), alpha_dot=amplitude * w * math.cos(w * t))
        return Kinematics(h=amplitude * math.sin(w * t), h_dot=amplitude * w * math.cos(w * t))

    flow = UnsteadyFlow(airfoil, cfg, kin(0.0), start="steady")
    t = dt * np.arange(1, n_steps + 1)
    lift = np.empty(n_steps)
    moment = np.empty(n_steps)
    for i, x in enumerate(t):
        r = flow.step(kin(x))
        lift[i], moment[i] = r.lift, r.moment
    last = slice(n_steps - per, n_steps)
    basis = np.column_stack([np.sin(w * t[last]), np.cos(w * t[last]), np.ones(per)])
    (ls, lc, _), *_ = np.linalg.lstsq(basis, lift[last], rcond=None)
    (ms, mc, _), *_ = np.linalg.lstsq(basis, moment[last], rcond=None)
    L_hat, M_hat = complex(lc, -ls), complex(mc, -ms)
    C = circulation_from_lift(L_hat, k, motion, amplitude, a, a0)
    C2 = circulation_from_lift(L_hat, k, motion, amplitude, a, 2 * math.pi)
    return HarmonicRun(
        k=k,
        motion=motion,
        amplitude=float(amplitude),
        a=float(a),
        thickness=thickness,
        lift=L_hat,
        moment=M_hat,
        lift_slope=float(a0),
        circulation=C,
        circulation_2pi=C2,
        ds=dt,
        n_panels=int(np.asarray(airfoil.nodes).size - 1),
        wake_length=slots * dt,
        cycles=int(cycles),
    )


class MeasuredCirculation:
    """A circulation function C(k) interpolated between measured points.

    The ratio R(k) = C_meas(k)/C_T(k) to Theodorsen's function is interpolated
    (monotone cubic, PCHIP, in its real and imaginary parts against ln k) and
    held constant beyond the measured range; C(k) = R(k) C_T(k), so C(0) = R(k_min)
    and C(∞) = R(k_max)/2. With ``scale`` the result is multiplied by a₀/2π (the
    section's own lift slope over the flat plate's), which is how the p-k method's
    circulatory lift 2π ρ U b C Q becomes the panel model's a₀ ρ U b C Q.

    Callable with an array of k ≥ 0, as the ``circulation`` argument of
    :func:`~flutter_env.theory.theodorsen.flutter_speed`; picklable.
    """

    def __init__(self, k, C, scale: float = 1.0):
        k = np.asarray(k, dtype=float)
        C = np.asarray(C, dtype=complex)
        if k.ndim != 1 or k.size < 2 or C.shape != k.shape:
            raise ValueError(f"k and C must be 1-D of equal length >= 2, got shapes {k.shape} and {C.shape}")
        if np.any(~np.isfinite(k)) or np.any(k <= 0) or np.any(np.diff(k) <= 0):
            raise ValueError(f"k must be positive, finite and strictly increasing, got {k.tolist()!r}")
        if np.any(~np.isfinite(C)):
            raise ValueError("C must be finite")
        self.k = k
        self.C = C
        self.scale = real_number("scale", scale, positive=True)
        ratio = C / theodorsen_function(k)
        self._re = PchipInterpolator(np.log(k), ratio.real, extrapolate=False)
        self._im = PchipInterpolator(np.log(k), ratio.imag, extrapolate=False)
        self._ends = (ratio[0], ratio[-1])

    def ratio(self, k) -> np.ndarray:
        k = np.asarray(k, dtype=float)
        x = np.log(np.clip(k, self.k[0], self.k[-1]))
        return self._re(x) + 1j * self._im(x)

    def __call__(self, k) -> np.ndarray:
        k = np.asarray(k, dtype=float)
        return self.scale * self.ratio(k) * theodorsen_function(k)
