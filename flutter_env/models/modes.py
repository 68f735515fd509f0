"""The result of a linear stability analysis, shared by both model families: the
eigenvalues μ of a one-step map's Jacobian at a fixed point, as continuous-time rates
(growth rate ln|μ| / Δt, angular frequency |arg μ| / Δt)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._repr import short_repr

__all__ = ["LinearModes", "modes_from_jacobian"]


@dataclass
@short_repr
class LinearModes:
    """Eigen-analysis of the linearised one-step map at the equilibrium.

    Attributes
    ----------
    growth_rate, angular_frequency : (n_osc,) arrays
        ln|μ| / Δt and |arg μ| / Δt of each oscillatory mode (a complex-
        conjugate pair of eigenvalues counted once), sorted by growth rate,
        largest first.
    eigenvalues : (4k,) complex
        All eigenvalues μ of the Jacobian, sorted by |μ|, largest first.
    mode_eigenvalues : (n_osc,) complex
        The eigenvalue (Im μ > 0) of each oscillatory mode, in the order of
        ``growth_rate``.
    mode_vectors : (4k, n_osc) complex
        Right eigenvectors of those eigenvalues in x = (Re ξ, Im ξ, Re v, Im v).
    real_eigenvalues : array
        The real eigenvalues (non-oscillatory modes; negative ones alternate
        in sign each step).
    equilibrium : (k,) complex
        ξ_eq, the fixed point's positions (v = 0).
    jacobian : (4k, 4k)
    fixed_point_residual : float
        max |M(x_eq) - x_eq|, a check that x_eq is a fixed point of the step.
    dt, U_inf : float
    """

    growth_rate: np.ndarray
    angular_frequency: np.ndarray
    eigenvalues: np.ndarray
    mode_eigenvalues: np.ndarray
    mode_vectors: np.ndarray
    real_eigenvalues: np.ndarray
    equilibrium: np.ndarray
    jacobian: np.ndarray
    fixed_point_residual: float
    dt: float
    U_inf: float
    damping: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def period(self) -> np.ndarray:
        """2π / angular frequency of each oscillatory mode."""
        return 2 * np.pi / self.angular_frequency

    @property
    def max_growth_rate(self) -> float:
        """ln(max |μ|) / Δt over all eigenvalues (oscillatory or not)."""
        return float(np.log(np.max(np.abs(self.eigenvalues))) / self.dt)

    @property
    def leading(self) -> tuple[float, float]:
        """(growth rate, angular frequency) of the least stable oscillatory mode."""
        return float(self.growth_rate[0]), float(self.angular_frequency[0])

    def summary(self) -> str:
        rows = [f"U∞ = {self.U_inf:g}, ξ_eq = {np.round(self.equilibrium, 8)}"]
        for g, w in zip(self.growth_rate, self.angular_frequency, strict=True):
            rows.append(f"  mode: growth {g:+.6e} /time, ω = {w:.6f} rad/time")
        for mu in self.real_eigenvalues:
            rows.append(f"  real eigenvalue μ = {mu:+.8f} (growth {np.log(abs(mu)) / self.dt:+.3e})")
        return "\n".join(rows)


def modes_from_jacobian(J, dt, imag_tol=1e-12):
    mu, W = np.linalg.eig(J)
    order = np.argsort(-np.abs(mu))
    mu, W = mu[order], W[:, order]
    osc = mu.imag > imag_tol * np.maximum(1.0, np.abs(mu))
    real = np.abs(mu.imag) <= imag_tol * np.maximum(1.0, np.abs(mu))
    m_osc, w_osc = mu[osc], W[:, osc]
    growth = np.log(np.abs(m_osc)) / dt
    freq = np.abs(np.angle(m_osc)) / dt
    o = np.argsort(-growth, kind="stable")
    return mu, m_osc[o], w_osc[:, o], growth[o], freq[o], mu[real].real
