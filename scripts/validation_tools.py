"""Tools of the unsteady validation (``validate_unsteady.py``) and its tests, kept out
of the library: convergence orders, an independent form of Wagner's function, the
panel model's whole measured load model for the p-k method, and the describing-function
LCO on any linear load model. The library's measured loads are
:mod:`flutter_env.analysis.panel_loads`; the classical references :mod:`flutter_env.theory`.
"""

from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from scipy.integrate import quad
from scipy.interpolate import PchipInterpolator
from scipy.optimize import brentq

from flutter_env.structure import SectionParameters
from flutter_env.theory import flutter_speed, theodorsen_function, theodorsen_loads

__all__ = [
    "CK_CYCLES",
    "CK_DS",
    "CK_N",
    "FLUTTER",
    "FLUTTER_SETS",
    "LCO_DT",
    "MAIN_THICKNESS",
    "OWN_C_K",
    "SWEEP_UP",
    "WAGNER_DS",
    "WAGNER_N",
    "log",
    "THEODORSEN_K",
    "MeasuredAerodynamics",
    "convergence_order",
    "describing_function_lco",
    "wagner_function_garrick",
]

#: The resolutions of the validation runs (docs/unsteady_validation.md): panels, step,
#: thickness (%) of Wagner's and of the harmonic runs, the flutter runs, the LCO runs.
WAGNER_N, WAGNER_DS, MAIN_THICKNESS = 120, 0.05, 2
CK_N, CK_DS, CK_CYCLES = 120, 0.05, 4
FLUTTER = {"thickness": 2, "n_panels": 80, "dt": 0.05}
LCO_DT = 0.1
#: The reduced frequencies of the panel model's own C(k) (for the p-k method).
OWN_C_K = (0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2)
#: U/U_F of the panel model's LCO sweep (up, then back down).
SWEEP_UP = (1.02, 1.05, 1.1, 1.15, 1.2, 1.3)
_T0 = time.time()


def log(message: str) -> None:
    """A line of the run's log, with the seconds since the start."""
    print(f"[{time.time() - _T0:7.1f} s] {message}", flush=True)


#: Reduced frequencies of the harmonic runs.
THEODORSEN_K = (0.05, 0.1, 0.2, 0.5, 1.0)
#: Typical-section parameter sets of the flutter validation: the textbook set (Hodges &
#: Pierce), Lee, Price & Wong's, and three more spanning k_F ≈ 0.2-0.4, μ = 10-50, a = −0.4-0.
FLUTTER_SETS = {
    "textbook": SectionParameters.textbook(),
    "LPW": SectionParameters.lee_price_wong(),
    "A": SectionParameters(a=-0.4, x_alpha=0.2, r_alpha2=0.25, sigma=0.5, mu=50.0),
    "B": SectionParameters(a=-0.3, x_alpha=0.15, r_alpha2=0.3, sigma=0.3, mu=10.0),
    "C": SectionParameters(a=0.0, x_alpha=0.2, r_alpha2=0.25, sigma=0.6, mu=30.0),
}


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
    (ρ = 1/π as in :func:`~flutter_env.theory.theodorsen.aerodynamic_matrix`).
    Passed as ``circulation`` to :func:`~flutter_env.theory.theodorsen.flutter_speed`,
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


def describing_function_lco(
    params: SectionParameters, U_ratio: float, *, aero: str = "theodorsen", method: str | None = None, circulation=None
):
    """The first-harmonic (describing-function) LCO of the cubic pitch spring on any
    linear aerodynamic model that :func:`~flutter_env.theory.theodorsen.flutter_speed` solves.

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
