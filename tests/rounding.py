"""Rounding bounds for tests that compare two computations of the same number.

Two codes that sum the same terms in different orders (BLAS blocking on
another CPU, a batched against a single evaluation, a compiled kernel against
its numpy oracle) agree only to rounding *relative to the size of the terms
summed*, not of the result: a lift of 1.4 that is the sum of ±400-sized
dφ/dt·Δx terms carries rounding of order 1e-13, and a lift gain (L - L0)/L0
of 1e-4 inherits it whole. The helpers here compute those sizes from the
arrays themselves, so that a tolerance says where it comes from.

- :func:`solve_bound`: two backward-stable solves of A x = b differ by at most
  κ∞(A)·(η1 + η2)·‖x‖∞, η the normwise backward error of each (computed).
- :func:`potential_summand_size`: Φ_j = |Re(U∞e^{-iα}z_j)| + Σ_k |Q_jk γ_k|,
  the size of the terms whose sum is the node potential φ_j.
- :func:`lift_term_size`: ρ Σ_j |W_j| (γ_j²/2 + 2Φ_j/Δt), the size of the
  terms the lift quadrature L = ρ Σ W_j (γ_j²/2 - dφ_j/dt) adds (dφ/dt is a
  difference of two potentials, each a sum of terms of size Φ_j, over Δt).
"""

from __future__ import annotations

import numpy as np

EPS = float(np.finfo(float).eps)


def backward_error(A: np.ndarray, b: np.ndarray, x: np.ndarray) -> float:
    """η = ‖b - A x‖∞ / (‖A‖∞ ‖x‖∞ + ‖b‖∞)."""
    r = np.abs(b - A @ x).max()
    scale = np.abs(A).sum(axis=1).max() * np.abs(x).max() + np.abs(b).max()
    return float(r / scale) if scale > 0 else 0.0


def solve_bound(A: np.ndarray, b: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> float:
    """Bound on ‖x1 - x2‖∞ / ‖x2‖∞ for two solutions of A x = b that were each
    computed backward-stably: κ∞(A) (η1 + η2), η the measured backward errors
    (floored at ε: an η of exactly 0 still carries the rounding of its check)."""
    kappa = np.linalg.cond(A, np.inf)
    eta = max(backward_error(A, b, x1), EPS) + max(backward_error(A, b, x2), EPS)
    return float(kappa * eta)


def trapezoid_weights(nodes: np.ndarray, alpha: float = 0.0) -> np.ndarray:
    """|W_j|: the lift quadrature's weight of node j, ½(|Δx_{j-1}| + |Δx_j|)."""
    dx = np.abs((np.diff(nodes) * np.exp(-1j * alpha)).real)
    w = np.zeros(nodes.size)
    w[:-1] += 0.5 * dx
    w[1:] += 0.5 * dx
    return w


def potential_summand_size(nodes, gamma, U_inf=1.0, alpha=0.0) -> np.ndarray:
    """Φ_j: the size of the terms of the node potential φ_j = Re(U∞e^{-iα}z_j) +
    Σ_k Q_jk γ_k (lower-surface nodes on w-, the others on w+, as the engines)."""
    from flutter_env.aero import outward_node_normals
    from flutter_env.aero.kernels import TWO_PI, nodal_from_panel, potential_coefficients
    from flutter_env.aero.panel import node_branch_mask

    lower = node_branch_mask(nodes)
    approach = outward_node_normals(nodes)
    out = np.abs((U_inf * np.exp(-1j * alpha) * nodes).real)
    for br, sel in (("lower", lower), ("upper", ~lower)):
        pa, pb = potential_coefficients(nodes[sel], nodes, br, approach[sel])
        Q = nodal_from_panel(pa, pb).imag / TWO_PI
        out[sel] += np.abs(Q) @ np.abs(gamma)
    return out


def lift_term_size(nodes, gamma, phi_size, dt, rho=1.0, alpha=0.0) -> float:
    """ρ Σ_j |W_j| (γ_j²/2 + 2Φ_j/Δt), Φ_j = :func:`potential_summand_size`: the
    size of the terms the lift adds (dφ_j/dt = (φ_j - φ_j^old)/Δt is a difference
    of two sums of terms of size Φ_j, whose rounding Δt divides)."""
    w = trapezoid_weights(nodes, alpha)
    return float(rho * np.sum(w * (0.5 * gamma**2 + 2.0 * phi_size / dt)))


def assert_within(actual, expected, bound, what: str = "") -> float:
    """|actual - expected| <= bound elementwise (bound a scalar or an array);
    returns the largest ratio |difference| / bound (for reports)."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    diff = np.abs(actual - expected)
    bound = np.broadcast_to(np.asarray(bound, dtype=float), diff.shape)
    bad = ~(diff <= bound)
    if bad.any():
        i = np.unravel_index(int(np.argmax(np.where(bad, diff / np.maximum(bound, 1e-300), 0))), diff.shape)
        raise AssertionError(
            f"{what}: {int(bad.sum())} of {diff.size} differences exceed the bound; worst at {i}:"
            f" |{actual[i]!r} - {expected[i]!r}| = {diff[i]:.3g} > {bound[i]:.3g}"
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(bound > 0, diff / bound, 0.0)
    return float(r.max()) if r.size else 0.0
