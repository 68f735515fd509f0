"""Wagner's indicial function: the lift after an impulsive start at constant angle
over its final value (H. Wagner, ZAMM 5, 1925), exactly, and R. T. Jones's
two-exponential approximation (NACA Report 681, 1940).

Exactly, from Theodorsen's function C(k) = K₁(p)/(K₀(p) + K₁(p)) at p = ik by
inverting the Laplace transform Φ̂(p) = C(p)/p along the branch cut p = x e^{±iπ},
where K_ν(x e^{±iπ}) = e^{∓iνπ} K_ν(x) ∓ iπ I_ν(x) and the Wronskian
I₀K₁ + I₁K₀ = 1/x leave (:func:`wagner_function`)::

    Φ(s) = 1 − ∫₀^∞ e^{−xs} dx / (x² [(K₀(x) − K₁(x))² + π² (I₀(x) + I₁(x))²]),

a smooth, non-oscillatory integral (Φ(0) = ½, Φ → 1); s is the distance travelled
in semichords. Jones's 1 − 0.165 e^{−0.0455 s} − 0.335 e^{−0.3 s} is off the exact Φ
by up to 1 % (:func:`jones_wagner_function`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad
from scipy.special import ive, kve

from .jones import real_array

__all__ = ["jones_wagner_function", "wagner_function"]


def _branch_cut_density(x: float) -> float:
    """1 / (x² [(K₀ − K₁)² + π² (I₀ + I₁)²]) with scaled Bessel functions (no overflow)."""
    if x == 0.0:
        return 1.0  # K₁ ~ 1/x dominates: the limit is 1
    k0, k1, i0, i1 = kve(0, x), kve(1, x), ive(0, x), ive(1, x)
    # (K₀ − K₁)² = e^{−2x}(k̃₀ − k̃₁)², (I₀ + I₁)² = e^{2x}(ĩ₀ + ĩ₁)²: divide through by e^{2x}
    return math.exp(-2.0 * x) / (x * x * (math.exp(-4.0 * x) * (k0 - k1) ** 2 + math.pi**2 * (i0 + i1) ** 2))


#: The most distances one call of :func:`wagner_function` evaluates (one adaptive
#: quadrature each, about 14 ms: 10^4 take about 2 minutes).
MAX_POINTS = 10_000


def _distance(s) -> np.ndarray:
    """s as a float array, checked: real (no booleans, strings, None or complex), finite, ≥ 0."""
    arr = real_array("s", s, "a real number or array, finite and >= 0")
    if np.any(~np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"s must be finite and >= 0, got {s!r}")
    return arr


def wagner_function(s) -> np.ndarray:
    """Wagner's function Φ(s), exactly (module docstring: the branch-cut integral).

    Parameters
    ----------
    s : array_like
        Distance travelled since the start, in semichords: finite and ≥ 0, at most
        ``MAX_POINTS`` (10⁴) values.

    Returns
    -------
    ndarray
        Φ(s), same shape; adaptive quadrature to about 1e-12.

    Raises
    ------
    ValueError
        For a negative, non-finite, boolean, complex or non-numeric s, or too many values.
    """
    s_arr = _distance(s)
    if s_arr.size > MAX_POINTS:
        raise ValueError(f"s must hold at most {MAX_POINTS:,} values (one quadrature each), got {s_arr.size:,}")
    out = np.empty(s_arr.shape)
    for idx, value in np.ndenumerate(s_arr):
        v = float(value)
        integral = sum(
            quad(lambda x, v=v: math.exp(-x * v) * _branch_cut_density(x), lo, hi, limit=200, epsabs=1e-14)[0]
            for lo, hi in ((0.0, 1e-3), (1e-3, 0.1), (0.1, 1.0), (1.0, 10.0), (10.0, 60.0))
        )
        out[idx] = 1.0 - integral
    return out


def jones_wagner_function(s) -> np.ndarray:
    """R. T. Jones's approximation 1 − 0.165 e^{−0.0455 s} − 0.335 e^{−0.3 s}.

    ``s`` (semichords) is checked as by :func:`wagner_function`: finite and ≥ 0.
    """
    s = _distance(s)
    return 1.0 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
