"""The thin airfoil in a vertical gust: Sears's function and Küssner's indicial
function, exactly, with the classical exponential fits for comparison.

Conventions (those of :mod:`.theodorsen` and docs/design.md): harmonic time
dependence e^{iks}, s = U∞t/b the distance travelled in semichords, x the chordwise
coordinate in semichords measured from the mid-chord (leading edge x = −1,
trailing edge x = +1), the gust velocity w_g positive up and the lift positive up.
A frozen gust is convected past the airfoil at U∞, w_g(x, s) = g(s − x − 1), so
its value at the leading edge is g(s) and at the mid-chord g(s − 1).

Sinusoidal gust (W. R. Sears, J. Aeronaut. Sci. 8, 1941; the form of Bisplinghoff,
Ashley & Halfman, *Aeroelasticity*, 1955)::

    w_g = w₀ e^{ik(s − x)}  →  L = 2π ρ U∞ b w₀ S(k) e^{iks},
    S(k) = [J₀(k) − i J₁(k)] C(k) + i J₁(k)                     (mid-chord reference)
         = 2 / (π k [H₀⁽²⁾(k) − i H₁⁽²⁾(k)])

with C Theodorsen's function; the second form follows from the first with
C = H₁⁽²⁾/(H₁⁽²⁾ + i H₀⁽²⁾) and the Wronskian J₁Y₀ − J₀Y₁ = 2/(πk).
:func:`sears_function` evaluates the first, the tests check it against the second.

Sharp-edged gust (H. G. Küssner, Luftfahrtforschung 13, 1936): g(s) = w₀ for
s ≥ 0 (the front reaches the leading edge at s = 0, the mid-chord at s = 1, the
trailing edge at s = 2); the lift is 2π ρ U∞ b w₀ ψ(s), ψ(0) = 0, ψ(∞) = 1.
ψ is the step response of the transfer function from the leading-edge gust to
the lift, S_LE(k) = S(k) e^{−ik} (:func:`sears_function` with
``reference="leading_edge"``), a causal system, so that (:func:`kussner_function`)::

    ψ(s) = (2/π) ∫₀^∞ Re S_LE(k) sin(ks)/k dk = 1 + (2/π) ∫₀^∞ Im S_LE(k) cos(ks)/k dk,   s > 0.

In the Laplace variable p = ik, S_LE = 1/(p [K₀(p) + K₁(p)] e^{p}), whence
∫₀^∞ ψ(s) e^{−ps} ds = S_LE(p)/p, and the limits: ψ(s) ≈ √(2s)/π for s → 0
(S_LE ≈ e^{−iπ/4}/√(2πk) for k → ∞) and ψ(s) ≈ 1 − 1/s for s → ∞
(Re S_LE ≈ 1 − πk/2 for k → 0).

The fits of R. T. Jones (NACA Report 681, 1940) and of Sears & Sparks (J. Aeronaut.
Sci. 9, 1941) are :func:`kussner_jones` and :func:`sears_sparks`; their errors are
measured against the exact ψ in their docstrings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad
from scipy.special import hankel2e, j0, j1

from .._checks import real_number
from .._repr import short_repr
from ..structure.section import SectionParameters
from .jones import _reduced_frequency
from .theodorsen import theodorsen_function, theodorsen_loads

__all__ = [
    "SectionGustResponse",
    "kussner_function",
    "kussner_jones",
    "sears_function",
    "sears_sparks",
    "section_gust_response",
]

#: The points the phase of :func:`sears_function` may be referred to.
REFERENCES = ("midchord", "leading_edge")

#: R. T. Jones's fit of Küssner's function: ((Aᵢ, εᵢ)), ψ ≈ 1 − Σ Aᵢ e^{−εᵢ s}.
KUSSNER_JONES = ((0.5, 0.13), (0.5, 1.0))
#: Sears & Sparks's fit of Küssner's function, same form (Σ Aᵢ = 0.92: ψ(0) = 0.08).
SEARS_SPARKS = ((0.236, 0.058), (0.513, 0.364), (0.171, 2.42))

# Quadrature of kussner_function: QAWO on these k-segments, QAWF beyond the last.
_K_TAIL = 50.0
_K_EDGES = np.concatenate([[0.0], np.geomspace(1e-3, _K_TAIL, 40)])


def _distance(s) -> np.ndarray:
    """s as a float array, checked: real, ≥ 0, not NaN (+inf allowed)."""
    if isinstance(s, (bool, np.bool_, str, bytes)):
        raise ValueError(f"distance s must be a real number or array, got {s!r}")
    arr = np.asarray(s)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise ValueError(f"distance s must be real, got {s!r}")
    arr = arr.astype(float)
    bad = np.isnan(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"distance s (in semichords) must be >= 0 and not NaN, got {arr[bad].ravel()[0]!r}")
    return arr


def sears_function(k, reference: str = "midchord") -> np.ndarray:
    """Sears's function S(k), the lift of a sinusoidal gust over 2π ρ U∞ b w₀, vectorised.

    S(k) = [J₀(k) − i J₁(k)] C(k) + i J₁(k) (Sears 1941), C Theodorsen's function
    (:func:`~flutter_env.theory.theodorsen.theodorsen_function`, from the scaled
    Hankel functions; J₀, J₁ are bounded), so every finite k gives a finite value.

    Parameters
    ----------
    k : array_like
        Reduced frequency ω b / U∞ ≥ 0; S(0) = 1 and S(∞) = 0 (``np.inf``).
    reference : {"midchord", "leading_edge"}
        Where the gust's phase is taken. Write the frozen gust, x in semichords
        from the mid-chord, as w_g = w₀ e^{ik(s − x)}, and the lift as
        L = 2π ρ U∞ b w_ref S_ref(k) e^{iks}, w_ref e^{iks} the gust at the
        reference point. At the mid-chord (x = 0) w_ref = w₀: Sears's S. At the
        leading edge (x = −1) the same gust reads w₀ e^{ik} e^{iks}: it arrives one
        semichord earlier, so the same lift needs w_ref = w₀ e^{ik} and
        S_LE(k) = S(k) e^{−ik}: the lift lags the leading-edge gust by k more.
        |S_LE| = |S|; S_LE is the transfer function of a causal system (the lift
        starts when the gust reaches the leading edge; :func:`kussner_function` is
        its step response) and tends to 0 along a ray, S_LE ≈ e^{−iπ/4}/√(2πk),
        while S ≈ e^{i(k − π/4)}/√(2πk) spirals into the origin.

    Returns
    -------
    ndarray of complex
        S(k), same shape as ``k``.

    Raises
    ------
    ValueError
        For negative, NaN, complex, boolean or non-numeric k, or an unknown
        ``reference``.
    """
    if not isinstance(reference, str) or reference not in REFERENCES:
        raise ValueError(f"reference must be one of {REFERENCES}, got {reference!r}")
    k = _reduced_frequency(k)
    out = np.zeros(k.shape, dtype=complex)  # S(∞) = 0
    finite = np.isfinite(k)
    kf = k[finite]
    s_mid = (j0(kf) - 1j * j1(kf)) * theodorsen_function(kf) + 1j * j1(kf)
    out[finite] = s_mid if reference == "midchord" else s_mid * np.exp(-1j * kf)
    return out


def _sears_leading_edge_real(k: float) -> float:
    """Re S_LE(k) = Re 2/(π k [H̃₀ − i H̃₁]), H̃ₙ = e^{ik} Hₙ⁽²⁾ (``hankel2e``), scalar k > 0."""
    return (2.0 / (math.pi * k * (hankel2e(0, k) - 1j * hankel2e(1, k)))).real


def _sears_leading_edge_over_k(k: float) -> float:
    return _sears_leading_edge_real(k) / k


def _kussner_remainder(k: float) -> float:
    """(Re S_LE(k) − e^{−k})/k: bounded at k → 0 (Re S_LE = 1 − πk/2 + …), 0 at k = 0 taken as its limit."""
    if k == 0.0:
        return 1.0 - math.pi / 2.0
    return (_sears_leading_edge_real(k) - math.exp(-k)) / k


def kussner_function(s) -> np.ndarray:
    """Küssner's function ψ(s), exactly, from Sears's function (module docstring).

    ψ(s) = (2/π) ∫₀^∞ Re S_LE(k) sin(ks)/k dk with S_LE = S e^{−ik} the Sears
    function referred to the leading edge (the sharp-edged gust's front reaches
    the leading edge at s = 0). Computed as

        ψ(s) = (2/π) [arctan s + ∫₀^∞ (Re S_LE(k) − e^{−k}) sin(ks)/k dk]

    (∫₀^∞ e^{−k} sin(ks)/k dk = arctan s), the remainder by QUADPACK's QAWO
    (``quad(weight="sin")``) on 40 segments of k up to 50 and QAWF beyond, where
    Re S_LE/k ~ k^{−3/2} is smooth and not oscillatory. Good to about 1e-10 (checked
    in the tests against the cosine form of the same inversion by composite
    Gauss-Legendre quadrature, and against its Laplace transform S_LE(p)/p).

    Parameters
    ----------
    s : array_like
        Distance travelled since the front reached the leading edge, in
        semichords, ≥ 0 (``np.inf`` gives 1).

    Returns
    -------
    ndarray
        ψ(s), same shape; ψ(0) = 0, ψ ≈ √(2s)/π near 0 and ≈ 1 − 1/s far away.
        Some 5 ms a value.

    Raises
    ------
    ValueError
        For negative, NaN, complex, boolean or non-numeric s.
    """
    s_arr = _distance(s)
    out = np.empty(s_arr.shape)
    for idx, value in np.ndenumerate(s_arr):
        if value == 0.0:
            out[idx] = 0.0
            continue
        if math.isinf(value):
            out[idx] = 1.0
            continue
        total = math.atan(value)
        for lo, hi in zip(_K_EDGES[:-1], _K_EDGES[1:], strict=True):
            total += quad(_kussner_remainder, lo, hi, weight="sin", wvar=value, limit=200, epsabs=1e-13)[0]
        # beyond _K_TAIL, e^{−k} < 2e-22 is left out of the remainder
        tail = quad(_sears_leading_edge_over_k, _K_TAIL, np.inf, weight="sin", wvar=value, limlst=100, epsabs=1e-13)
        total += tail[0]
        out[idx] = 2.0 / math.pi * total
    return out


def _exponential_fit(s, terms) -> np.ndarray:
    s = _distance(s)
    out = np.ones(s.shape)
    for amplitude, rate in terms:
        out -= amplitude * np.exp(-rate * s)
    return out


def kussner_jones(s) -> np.ndarray:
    """R. T. Jones's fit of Küssner's function, 1 − 0.5 e^{−0.13 s} − 0.5 e^{−s} (NACA Report 681, 1940).

    An approximation, for comparison only: against :func:`kussner_function` it is
    off by up to 0.095 for s < 1 (at s ≈ 0.2: the exact ψ rises like √(2s)/π, the
    fit linearly), 9.5 % at s = 1, under 1 % for 2 ≤ s ≤ 10 and up to 3.6 %
    (0.034 at s ≈ 25) beyond, where its exponential approach to 1 outruns the
    exact 1 − 1/s.

    Parameters
    ----------
    s : array_like
        Distance travelled in semichords, ≥ 0.
    """
    return _exponential_fit(s, KUSSNER_JONES)


def sears_sparks(s) -> np.ndarray:
    """Sears & Sparks's fit 1 − 0.236 e^{−0.058 s} − 0.513 e^{−0.364 s} − 0.171 e^{−2.42 s} (1941).

    An approximation, for comparison only. Its amplitudes sum to 0.92, so it
    starts at ψ(0) = 0.08 instead of 0; against :func:`kussner_function` it is off
    by 2.7 % at s = 1, under 2 % for 2 ≤ s ≤ 10 and under 1.3 % beyond (up to
    s = 200).

    Parameters
    ----------
    s : array_like
        Distance travelled in semichords, ≥ 0.
    """
    return _exponential_fit(s, SEARS_SPARKS)


# ---------------------------------------------------------------------------
# The typical section in a sinusoidal gust
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
@short_repr
class SectionGustResponse:
    """The harmonic response of a typical section to a sinusoidal gust w₀ e^{iks} at the mid-chord.

    Attributes
    ----------
    k : the gust's reduced frequency ω b/U∞.
    U_star : the section's reduced speed U∞/(b ω_α).
    plunge, pitch : complex, ĥ/b and α̂ (rad) per unit w₀/U∞, h = Re(ĥ e^{iks}) positive
        down, α nose up.
    """

    k: float
    U_star: float
    plunge: complex
    pitch: complex


def section_gust_response(params: SectionParameters, U_star: float, k: float) -> SectionGustResponse:
    """The linear Theodorsen-Sears model of a typical section in a sinusoidal gust.

    With the gust w_g = w₀ e^{ik(s − x)} (x from the mid-chord) the loads are Theodorsen's
    of the motion (:func:`~flutter_env.theory.theodorsen.theodorsen_loads`) plus the gust's
    L_g = 2π ρ U∞ b w₀ S(k), acting at the quarter chord (M_ea,g = b(a + ½) L_g; the flat
    plate's gust lift has no moment about its quarter chord); the section's equations
    (:mod:`flutter_env.structure.section`, linear springs: β_α and the freeplay are left out)

        (−ω² M + iω C + K) q̂ = [−L(q̂) − L_g, M_ea(q̂) + M_ea,g],   q = (h, α),

    solved for q̂ at ω = k U∞/b. b = U∞ = ρ = 1 without loss: ĥ/b and α̂ per unit w₀/U∞
    depend on μ, the section and U* = U∞/(b ω_α) only.
    """
    if not isinstance(params, SectionParameters):
        raise ValueError(f"params must be a SectionParameters, got {params!r}")
    U_star = real_number("U_star", U_star, low=1e-3, high=1e6, why="U/(b omega_alpha)")
    k = real_number("k", k, positive=True, high=50.0, why="the reduced frequency omega b/U")
    b = rho = U = 1.0
    omega_alpha = U / (b * U_star)
    M = params.mass_matrix(b, rho)
    C = params.damping_matrix(b, rho, omega_alpha)
    K = params.stiffness_matrix(b, rho, omega_alpha)
    w = k * U / b
    lift, moment = theodorsen_loads([1.0, 0.0], [0.0, 1.0], k, params.a, b=b, rho=rho, U=U)
    # the motion's loads moved to the left: F = (−L, M_ea) = −[[L_h, L_α], [−M_h, −M_α]] q̂
    A = -(w**2) * M + 1j * w * C + K + np.array([[lift[0], lift[1]], [-moment[0], -moment[1]]])
    L_g = 2.0 * math.pi * rho * U * b * complex(sears_function(k))  # w₀ = 1: per unit w₀/U∞
    rhs = np.array([-L_g, b * (params.a + 0.5) * L_g])
    h_hat, a_hat = np.linalg.solve(A, rhs)
    return SectionGustResponse(k=k, U_star=U_star, plunge=complex(h_hat / b), pitch=complex(a_hat))
