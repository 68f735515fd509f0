"""References and measurements for validating the unsteady panel method
(:mod:`flutter_env.aero.unsteady`) against classical unsteady thin-airfoil
theory: Wagner's indicial lift and Theodorsen's function.

One implementation for the validation script (``scripts/validate_unsteady.py``),
the tests and the documentation (``docs/unsteady_validation.md``).

Units and conventions. Airfoils of chord 2 (semichord b = 1, leading edge at
x = 0), U∞ = 1, ρ = 1, so the distance travelled in semichords is s = U t / b = t.
h is positive down, α nose up, the lift L positive up (Theodorsen's and the
panel method's conventions).

References
----------
* Wagner's function Φ(s), the lift after an impulsive start at constant angle
  over its final value (H. Wagner, ZAMM 5, 1925). Exactly, from Theodorsen's
  function C(k) = K₁(p)/(K₀(p) + K₁(p)) at p = ik by inverting the Laplace
  transform Φ̂(p) = C(p)/p along the branch cut p = x e^{±iπ}, where
  K_ν(x e^{±iπ}) = e^{∓iνπ} K_ν(x) ∓ iπ I_ν(x) and the Wronskian
  I₀K₁ + I₁K₀ = 1/x leave (:func:`wagner_function`)::

      Φ(s) = 1 − ∫₀^∞ e^{−xs} dx / (x² [(K₀(x) − K₁(x))² + π² (I₀(x) + I₁(x))²]),

  a smooth, non-oscillatory integral (Φ(0) = ½, Φ → 1). Independently,
  Garrick's Fourier form (I. E. Garrick, NACA Report 629, 1938)
  Φ(s) = 1 + (2/π) ∫₀^∞ (Im C(k)/k) cos(ks) dk (:func:`wagner_function_garrick`).
* R. T. Jones's approximation 1 − 0.165 e^{−0.0455 s} − 0.335 e^{−0.3 s}
  (NACA Report 681, 1940), off the exact Φ by up to 1 % (:func:`jones_wagner_function`).
* Theodorsen's function C(k) and loads (:mod:`flutter_env.analysis.theodorsen`).

Measurements
------------
* :func:`wagner_lift`: a run from rest at a fixed small angle, L(s)/L∞, L∞ the
  section's own steady pressure lift in the same discretisation.
* :func:`harmonic_run`: harmonic plunge or pitch about x = (1 + a) b, the
  first harmonic of the lift over the last cycle, and C(k) from it
  (:func:`circulation_from_lift`): Theodorsen's lift

      L = π ρ b² (ḧ + U α̇ − b a α̈) + a₀ ρ U b C(k) [ḣ + U α + b(½ − a) α̇]

  with the non-circulatory (apparent-mass) part removed and a₀ the section's
  own steady lift slope L/(ρ U² b α) (2π for the flat plate): C is the
  circulatory lift over its quasi-steady value. ``circulation_2pi`` is the
  same with a₀ = 2π.
* :class:`MeasuredCirculation`: a C(k) interpolated between measured points,
  to run the p-k method of :mod:`~flutter_env.analysis.theodorsen` with the
  panel model's own circulation function.
* :class:`MeasuredAerodynamics`: the panel model's whole harmonic load model
  (lift and moment per unit plunge and pitch, measured about the quarter chord
  and moved to any elastic axis), for the p-k method in place of Theodorsen's
  loads altogether.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq
from scipy.special import hankel2, ive, kve

from .._checks import real_number
from ..aero.unsteady import Kinematics, UnsteadyConfig, UnsteadyFlow
from ..fsi.section import SectionParameters
from ..geometry import Airfoil
from .theodorsen import theodorsen_function, theodorsen_loads

__all__ = [
    "FLUTTER_SETS",
    "HarmonicRun",
    "MeasuredAerodynamics",
    "MeasuredCirculation",
    "THEODORSEN_K",
    "WAGNER_S",
    "circulation_from_lift",
    "convergence_order",
    "describing_function_lco",
    "flutter_determinant",
    "harmonic_run",
    "jones_wagner_function",
    "steady_lift_slope",
    "thin_section",
    "wagner_function",
    "wagner_function_garrick",
    "wagner_lift",
]

#: Distances (semichords) at which the Wagner lift is reported.
WAGNER_S = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
#: Reduced frequencies of the harmonic runs.
THEODORSEN_K = (0.05, 0.1, 0.2, 0.5, 1.0)
MOTIONS = ("plunge", "pitch")
#: Typical-section parameter sets of the flutter validation: the textbook set (Hodges &
#: Pierce), Lee, Price & Wong's, and three more spanning k_F ≈ 0.2-0.4, μ = 10-50, a = −0.4-0.
FLUTTER_SETS = {
    "textbook": SectionParameters.textbook(),
    "LPW": SectionParameters.lee_price_wong(),
    "A": SectionParameters(a=-0.4, x_alpha=0.2, r_alpha2=0.25, sigma=0.5, mu=50.0),
    "B": SectionParameters(a=-0.3, x_alpha=0.15, r_alpha2=0.3, sigma=0.3, mu=10.0),
    "C": SectionParameters(a=0.0, x_alpha=0.2, r_alpha2=0.25, sigma=0.6, mu=30.0),
}


# ---------------------------------------------------------------------------
# Exact references
# ---------------------------------------------------------------------------


def _branch_cut_density(x: float) -> float:
    """1 / (x² [(K₀ − K₁)² + π² (I₀ + I₁)²]) with scaled Bessel functions (no overflow)."""
    if x == 0.0:
        return 1.0  # K₁ ~ 1/x dominates: the limit is 1
    k0, k1, i0, i1 = kve(0, x), kve(1, x), ive(0, x), ive(1, x)
    # (K₀ − K₁)² = e^{−2x}(k̃₀ − k̃₁)², (I₀ + I₁)² = e^{2x}(ĩ₀ + ĩ₁)²: divide through by e^{2x}
    return math.exp(-2.0 * x) / (x * x * (math.exp(-4.0 * x) * (k0 - k1) ** 2 + math.pi**2 * (i0 + i1) ** 2))


def wagner_function(s) -> np.ndarray:
    """Wagner's function Φ(s), exactly (module docstring: the branch-cut integral).

    Parameters
    ----------
    s : array_like
        Distance travelled since the start, in semichords, ≥ 0.

    Returns
    -------
    ndarray
        Φ(s), same shape; adaptive quadrature to about 1e-12.
    """
    s_arr = np.asarray(s, dtype=float)
    if np.any(~np.isfinite(s_arr)) or np.any(s_arr < 0):
        raise ValueError(f"s must be finite and >= 0, got {s!r}")
    out = np.empty(s_arr.shape)
    for idx, value in np.ndenumerate(s_arr):
        integral = sum(
            quad(lambda x, v=value: math.exp(-x * v) * _branch_cut_density(x), lo, hi, limit=200, epsabs=1e-14)[0]
            for lo, hi in ((0.0, 1e-3), (1e-3, 0.1), (0.1, 1.0), (1.0, 10.0), (10.0, 60.0))
        )
        out[idx] = 1.0 - integral
    return out


def wagner_function_garrick(s, k_max: float = 400.0) -> np.ndarray:
    """Φ(s) = 1 + (2/π) ∫₀^∞ (Im C(k)/k) cos(ks) dk (Garrick 1938), s > 0.

    An independent check of :func:`wagner_function` (another integral of
    another form of C). Truncated at ``k_max``, where Im C/k ~ −1/(8k³): good
    to about 1e-6.
    """
    s_arr = np.asarray(s, dtype=float)
    if np.any(~np.isfinite(s_arr)) or np.any(s_arr <= 0):
        raise ValueError(f"s must be finite and > 0, got {s!r}")
    edges = np.concatenate([[1e-12], np.geomspace(1e-3, k_max, 60)])

    def integrand(k):
        return float(theodorsen_function(k).imag) / k

    out = np.empty(s_arr.shape)
    for idx, value in np.ndenumerate(s_arr):
        total = sum(
            quad(integrand, lo, hi, weight="cos", wvar=value, limit=200)[0]
            for lo, hi in zip(edges[:-1], edges[1:], strict=True)
        )
        out[idx] = 1.0 + 2.0 / math.pi * total
    return out


def jones_wagner_function(s) -> np.ndarray:
    """R. T. Jones's approximation 1 − 0.165 e^{−0.0455 s} − 0.335 e^{−0.3 s}."""
    s = np.asarray(s, dtype=float)
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)


# ---------------------------------------------------------------------------
# Sections and the steady reference
# ---------------------------------------------------------------------------


def thin_section(thickness: int, n_panels: int = 120) -> Airfoil:
    """The symmetric NACA 00tt section of chord 2 (b = 1), ``thickness`` in percent (1-30)."""
    if isinstance(thickness, bool) or not isinstance(thickness, (int, np.integer)) or not 1 <= thickness <= 30:
        raise ValueError(f"thickness must be an integer percentage in [1, 30], got {thickness!r}")
    return Airfoil.naca4(f"00{int(thickness):02d}", n_panels=n_panels, chord=2.0)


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
    :func:`~flutter_env.analysis.theodorsen.flutter_speed`; picklable.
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


def _theodorsen_transfer(k: float) -> np.ndarray:
    """Theodorsen's [[L_h, L_α], [M_h, M_α]] about the quarter chord (b = U = ρ = 1; unit h in
    semichords, positive down; unit α in rad; moment nose up) at reduced frequency k."""
    lift, moment = theodorsen_loads([1.0, 0.0], [0.0, 1.0], k, -0.5)
    return np.array([lift, moment])


class MeasuredAerodynamics:
    """The panel model's whole harmonic load model, measured, for the p-k method.

    From harmonic plunge and pitch about the quarter chord (:func:`harmonic_run`,
    a = −½) at each k: the transfer functions T = [[L_h, L_α], [M_h, M_α]] (lift
    and quarter-chord moment per unit plunge, in semichords, and pitch, rad;
    ρ = U = b = 1). Each entry's ratio to Theodorsen's is interpolated as in
    :class:`MeasuredCirculation`. For an elastic axis at a, d = −½ − a semichords
    from it to the quarter chord: motion about the axis is h_qc = ξ + d α, and the
    moment about the axis M_ea = M_qc − d L, whence 𝒜(k) = [−L, M_ea]/(π k²)
    (ρ = 1/π as in :func:`~flutter_env.analysis.theodorsen.aerodynamic_matrix`).
    Passed as ``circulation`` to :func:`~flutter_env.analysis.theodorsen.flutter_speed`,
    it replaces Theodorsen's loads entirely (apparent mass, lift slope, moment).
    """

    def __init__(self, k, transfer):
        k = np.asarray(k, dtype=float)
        T = np.asarray(transfer, dtype=complex)
        if k.ndim != 1 or k.size < 2 or T.shape != (k.size, 2, 2):
            raise ValueError(f"k (K,) and transfer (K, 2, 2) are needed, got shapes {k.shape} and {T.shape}")
        if np.any(~np.isfinite(k)) or np.any(k <= 0) or np.any(np.diff(k) <= 0):
            raise ValueError(f"k must be positive, finite and strictly increasing, got {k.tolist()!r}")
        self.k, self.transfer = k, T
        ratio = T / np.array([_theodorsen_transfer(q) for q in k])
        x = np.log(k)
        self._re = PchipInterpolator(x, ratio.real, axis=0, extrapolate=False)
        self._im = PchipInterpolator(x, ratio.imag, axis=0, extrapolate=False)

    @classmethod
    def from_runs(cls, runs):
        """From :class:`HarmonicRun` pairs (plunge and pitch about the quarter chord) at each k."""
        ks = sorted({r.k for r in runs})
        T = []
        for k in ks:
            by = {r.motion: r for r in runs if r.k == k}
            if set(by) != {"plunge", "pitch"} or any(abs(r.a + 0.5) > 1e-12 for r in by.values()):
                raise ValueError(f"need a plunge run and a quarter-chord pitch run at k = {k!r}")
            # the motion is A sin ωt = Re(−iA e^{iωt}): per unit complex amplitude divide by −iA
            col_h = np.array([by["plunge"].lift, by["plunge"].moment]) / (-1j * by["plunge"].amplitude)
            col_a = np.array([by["pitch"].lift, by["pitch"].moment]) / (-1j * by["pitch"].amplitude)
            T.append(np.column_stack([col_h, col_a]))
        return cls(ks, T)

    def transfer_at(self, k: float) -> np.ndarray:
        x = math.log(min(max(float(k), self.k[0]), self.k[-1]))
        return (self._re(x) + 1j * self._im(x)) * _theodorsen_transfer(k)

    def aerodynamic_matrix(self, k: float, a: float) -> np.ndarray:
        (Lh, La), (Mh, Ma) = self.transfer_at(k)
        d = -0.5 - a
        L_xi, L_alpha = Lh, Lh * d + La
        M_xi, M_alpha = Mh - d * Lh, Mh * d + Ma - d * L_alpha
        return np.array([[-L_xi, -L_alpha], [M_xi, M_alpha]]) / (math.pi * k**2)


# ---------------------------------------------------------------------------
# Convergence
# ---------------------------------------------------------------------------


def convergence_order(h, values, exact=None):
    """Observed order of convergence of ``values`` at steps ``h`` (ascending or not;
    the step is what goes to zero: Δt, or 1/n for n panels).

    With ``exact`` given: the least-squares slope of ln|value − exact| against
    ln h. Without: Richardson's three-point estimate from the three finest,
    p = ln(|v₁ − v₂| / |v₂ − v₃|) / ln(h₁/h₂) (constant refinement ratio), and the
    extrapolated limit v₃ + (v₃ − v₂)/(r^p − 1).

    Returns
    -------
    (order, limit) : float, float (limit = exact when given)
    """
    h = np.asarray(h, dtype=float)
    v = np.asarray(values, dtype=float)
    order = np.argsort(h)[::-1]  # coarse to fine
    h, v = h[order], v[order]
    if exact is not None:
        err = np.abs(v - exact)
        slope = np.polyfit(np.log(h), np.log(err), 1)[0]
        return float(slope), float(exact)
    if h.size < 3:
        raise ValueError("Richardson's estimate needs at least three resolutions")
    (h1, h2, h3), (v1, v2, v3) = h[-3:], v[-3:]
    r = h1 / h2
    if abs(h2 / h3 - r) > 1e-6 * r:
        raise ValueError(f"Richardson's estimate needs a constant refinement ratio, got h = {h[-3:].tolist()!r}")
    p = math.log(abs(v1 - v2) / abs(v2 - v3)) / math.log(r)
    return float(p), float(v3 + (v3 - v2) / (r**p - 1))


# ---------------------------------------------------------------------------
# An independent Theodorsen flutter solution
# ---------------------------------------------------------------------------


def _flutter_quadratic_roots(k: float, p: SectionParameters) -> np.ndarray:
    """The two roots X = (ω_α/ω)² of det(X K̄ − M̄ − 𝒜(k)/μ) = 0 at reduced frequency k.

    𝒜 is written out here from Theodorsen's harmonic loads (b = U = 1, πρ = 1,
    ω = k; C from the Hankel functions directly): with Q = ikξ + α + (½ − a)ikα,

        ℓ_L = −k²ξ + ikα + a k²α + 2 C Q,
        ℓ_M = −a k²ξ − (½ − a) ikα + (⅛ + a²) k²α + (1 + 2a) C Q,

    and 𝒜 = [−ℓ_L, ℓ_M]/k² per unit ξ and α (columns), so that the typical
    section's harmonic equations are K̄ q = Ω² (M̄ + 𝒜/μ) q, Ω = ω/ω_α.
    """
    H1, H0 = hankel2(1, k), hankel2(0, k)
    C = H1 / (H1 + 1j * H0)
    a = p.a
    # columns: unit plunge ξ, unit pitch α
    Q = np.array([1j * k, 1.0 + (0.5 - a) * 1j * k])
    lift = np.array([-(k**2), 1j * k + a * k**2]) + 2 * C * Q
    moment = np.array([-a * k**2, -(0.5 - a) * 1j * k + (0.125 + a**2) * k**2]) + (1 + 2 * a) * C * Q
    A = np.array([-lift, moment]) / k**2
    B = np.array([[1.0, p.x_alpha], [p.x_alpha, p.r_alpha2]]) + A / p.mu
    s2, r2 = p.sigma**2, p.r_alpha2
    c2 = s2 * r2
    c1 = -(s2 * B[1, 1] + r2 * B[0, 0])
    c0 = B[0, 0] * B[1, 1] - B[0, 1] * B[1, 0]
    disc = np.sqrt(c1 * c1 - 4 * c2 * c0)
    return np.array([(-c1 + disc) / (2 * c2), (-c1 - disc) / (2 * c2)])


def flutter_determinant(p: SectionParameters, k_range=(0.005, 5.0), n_scan: int = 2000):
    """Theodorsen's flutter determinant solved directly: the reduced frequencies at
    which a root X of :func:`_flutter_quadratic_roots` is real and positive.

    An implementation independent of :mod:`flutter_env.analysis.theodorsen`
    (its own loads, Hankel functions and root finding): the roots are followed
    along a log-spaced scan of k, each zero of Im X is refined by Brent's method,
    and U_F = 1/(k √X), ω_F/ω_α = 1/√X. Undamped structure only.

    Returns
    -------
    (speed, frequency) : the lowest flutter speed U_F/(b ω_α) and ω_F/ω_α,
    or (inf, None) if there is none in ``k_range``.
    """
    if p.zeta_h or p.zeta_alpha:
        raise ValueError("flutter_determinant is for an undamped structure (zeta_h = zeta_alpha = 0)")
    ks = np.geomspace(k_range[1], k_range[0], n_scan)
    roots = [_flutter_quadratic_roots(ks[0], p)]
    for k in ks[1:]:
        new = _flutter_quadratic_roots(k, p)
        prev = roots[-1]
        if abs(new[0] - prev[0]) + abs(new[1] - prev[1]) > abs(new[1] - prev[0]) + abs(new[0] - prev[1]):
            new = new[::-1]
        roots.append(new)
    roots = np.array(roots)
    best = (math.inf, None)
    for j in range(2):
        im = roots[:, j].imag
        for i in np.nonzero(np.sign(im[:-1]) * np.sign(im[1:]) < 0)[0]:

            def f(k, j=j, ref=roots[i, j]):
                r = _flutter_quadratic_roots(k, p)
                return r[np.argmin(np.abs(r - ref))].imag

            kf = brentq(f, ks[i + 1], ks[i], xtol=1e-15, rtol=1e-14)
            r = _flutter_quadratic_roots(kf, p)
            X = r[np.argmin(np.abs(r - roots[i, j]))].real
            if X > 0 and 1 / (kf * math.sqrt(X)) < best[0]:
                best = (1 / (kf * math.sqrt(X)), 1 / math.sqrt(X))
    return best


# ---------------------------------------------------------------------------
# Describing-function LCO with a linear aerodynamic model
# ---------------------------------------------------------------------------


def describing_function_lco(
    params: SectionParameters, U_ratio: float, *, aero: str = "theodorsen", method: str | None = None, circulation=None
):
    """The first-harmonic (describing-function) LCO of the cubic pitch spring on any
    linear aerodynamic model that :func:`~flutter_env.analysis.theodorsen.flutter_speed` solves.

    For α = A cos ωt the cubic spring F = α + β α³ acts, to first harmonic, as the
    linear spring N k_α, N = 1 + ¾ β A² (Gelb & Vander Velde 1968). A pitch
    stiffness N k_α is the section with ω_α' = √N ω_α, hence σ' = σ/√N and
    U/(b ω_α') = V/√N: its flutter speed in the original units is
    U_F(N) = √N V_F(σ/√N). The cycle at V = U_ratio · U_F(1) is the N with
    U_F(N) = V (Brent's method), and A = √((N − 1)/(¾ β)).

    Returns
    -------
    (pitch_amplitude, frequency) : A (rad) and ω/ω_α of the cycle.
    """
    import dataclasses

    from .theodorsen import flutter_speed

    if params.freeplay or params.alpha0 or params.beta_alpha <= 0:
        raise ValueError(
            "describing_function_lco needs a hardening cubic spring (beta_alpha > 0), no freeplay, alpha0 = 0"
        )
    linear = dataclasses.replace(params, beta_alpha=0.0)

    def flutter(N):
        q = dataclasses.replace(linear, sigma=linear.sigma / math.sqrt(N))
        r = flutter_speed(q, aero, method=method, circulation=circulation)
        if not r.found:
            raise RuntimeError(f"no flutter of the section with pitch stiffness factor N = {N:.6g}")
        return math.sqrt(N) * r.speed, math.sqrt(N) * r.frequency

    V = U_ratio * flutter(1.0)[0]
    hi = 1.5
    while flutter(hi)[0] < V:
        hi *= 1.5
        if hi > 1e3:
            raise RuntimeError(f"no describing-function cycle at U/U_F = {U_ratio!r}")
    N = brentq(lambda n: flutter(n)[0] - V, 1.0, hi, xtol=1e-12, rtol=1e-12)
    return math.sqrt((N - 1.0) / (0.75 * params.beta_alpha)), flutter(N)[1]
