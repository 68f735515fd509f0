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

from .._checks import real_number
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
        Reduced frequency ω b / U (ω = k with U = b = 1).
    motion : {"plunge", "pitch"}
        Pitch α = A sin ωt about x = (1 + a) b, or plunge h = A sin ωt.
    ds : float
        About U∞Δt/b; adjusted so that a period is a whole number of steps (the
        bound 0.1 b is kept: ds ≤ 0.1).
    cycles : int
        Periods run from the steady flow at rest; the lift's first harmonic is
        fitted (with a constant) over the last one.
    amplitude : float
        Default: 0.5° of pitch, or for plunge the amplitude whose quasi-steady
        angle kA is 0.5°.
    wake, wake_length, config
        The wake model; ``wake_length`` (semichords) of the body-frame wake
        (default: all that is shed during the run); further UnsteadyConfig fields.
    thickness : float, optional
        Recorded with the result.
    """
    if motion not in MOTIONS:
        raise ValueError(f"motion must be one of {MOTIONS}, got {motion!r}")
    k = real_number("k", k, positive=True)
    ds = real_number("ds", ds, positive=True, high=0.1)
    if isinstance(cycles, bool) or not isinstance(cycles, (int, np.integer)) or cycles < 2:
        raise ValueError(f"cycles must be an integer >= 2, got {cycles!r}")
    b = _semichord(airfoil)
    if abs(b - 1.0) > 1e-9:
        raise ValueError(f"harmonic_run needs an airfoil of chord 2 (b = 1), got b = {b!r}")
    if amplitude is None:
        amplitude = math.radians(0.5) if motion == "pitch" else math.radians(0.5) / k
    w = k
    T = 2 * math.pi / w
    per = math.ceil(T / ds - 1e-9)
    dt = T / per
    n_steps = cycles * per
    slots = n_steps + 10 if wake_length is None else max(1, int(round(wake_length / dt)))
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
