"""Linear stability of the flutter model's fixed point (paper §6.1).

The model's dynamical state after step n is (ξ_n, v_{n-1/2}) per moving point:
the flow is quasi-steady, so γ and φ are functions of the geometry alone, and
dφ/dt_n = (φ(ξ_n) - φ(ξ_n - Δt v_{n-1/2})) / Δt. One leapfrog step is then a
map M: R^{4k} → R^{4k},

    x = (Re ξ, Im ξ, Re v, Im v)  ↦  M(x),

with the fixed point x_eq = (ξ_eq, 0) at the static equilibrium. This module
evaluates M with the model's own :meth:`FlutterModel.step` (so every reading
option, damping and engine is the model's), linearises it by central finite
differences at x_eq and reports the eigenvalues μ of the Jacobian as
continuous-time rates: growth rate ln|μ| / Δt and angular frequency
|arg μ| / Δt.

The unsteady family's linearisation is :mod:`flutter_env.models.unsteady.linear`;
:func:`flutter_env.analysis.linear_modes` picks the family's.
"""

from __future__ import annotations

import numpy as np

from ..config import FlutterConfig
from ..modes import LinearModes, modes_from_jacobian
from .model import ModelState, QuasiSteadyModel

__all__ = [
    "mode_initial_state",
    "one_step_map",
    "quasi_steady_linear_modes",
    "state_at",
    "step_jacobian",
]


def _split(x: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float)
    return x[:k] + 1j * x[k : 2 * k], x[2 * k : 3 * k] + 1j * x[3 * k :]


def _join(xi: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([xi.real, xi.imag, v.real, v.imag])


def state_at(model: QuasiSteadyModel, xi, v_half, n: int = 1) -> ModelState:
    """The model state at ξ with half-step velocity v_{n-1/2}, as if the run
    had come from ξ - Δt v (which fixes dφ/dt by the model's backward
    difference). ``n`` ≥ 1 is the step index (n = 0 would make the next step
    the start-up half step of eq. 22)."""
    if n < 1:
        raise ValueError(f"n must be >= 1 (n = 0 is the start-up state), got {n!r}")
    xi = np.asarray(xi, dtype=complex).reshape(model.k)
    v_half = np.asarray(v_half, dtype=complex).reshape(model.k)
    dt = model.config.dt
    prev = model._flow_state((n - 1) * dt, n - 1, xi - dt * v_half, np.zeros(model.k, complex), None)
    return model._flow_state(n * dt, n, xi, v_half, prev)


def one_step_map(model: QuasiSteadyModel, x, damping=None, force=None) -> np.ndarray:
    """M(x): one leapfrog step from x = (Re ξ, Im ξ, Re v, Im v) (4k reals).

    Leaves ``model.state`` at the stepped state.
    """
    xi, v = _split(x, model.k)
    model.set_state(state_at(model, xi, v))
    new = model.step(damping=damping, force=force)
    return _join(new.xi, new.v_half)


def step_jacobian(model: QuasiSteadyModel, x0, damping=None, force=None, rel_step: float = 1e-5) -> np.ndarray:
    """∂M/∂x at x0 by central differences (8k evaluations of M).

    The position step is ``rel_step`` times the shortest rod rest length; the
    velocity step is that times the fastest rod frequency √(λ_max/m), so both
    perturb the map by a comparable amount.
    """
    cfg = model.config
    x0 = np.asarray(x0, dtype=float)
    k = model.k
    h_xi = rel_step * float(np.min(cfg.rest_lengths))
    omega = float(np.sqrt(max(np.linalg.eigvalsh(K).max() for K in cfg.rod_stiffness) / cfg.mass))
    h = np.concatenate([np.full(2 * k, h_xi), np.full(2 * k, h_xi * omega)])
    J = np.empty((x0.size, x0.size))
    for j in range(x0.size):
        dx = np.zeros_like(x0)
        dx[j] = h[j]
        J[:, j] = (one_step_map(model, x0 + dx, damping, force) - one_step_map(model, x0 - dx, damping, force)) / (
            2 * h[j]
        )
    return J


def quasi_steady_linear_modes(
    config: FlutterConfig,
    damping=0.0,
    *,
    model: QuasiSteadyModel | None = None,
    equilibrium=None,
    rel_step: float | None = None,
    engine_wrapper=None,
) -> LinearModes:
    """Growth rates and frequencies of the linearised one-step map at the
    static equilibrium of ``config`` (see the module docstring).

    Parameters
    ----------
    config : FlutterConfig
    damping : float or (k,) array
        The damping control c ≥ 0 (force -c·v) held during the step.
    model : FlutterModel, optional
        A model of ``config`` to reuse (its state is overwritten).
    equilibrium : (k,) complex, optional
        ξ_eq if already known; otherwise :meth:`FlutterModel.equilibrium`.
    rel_step : float, optional
        Finite-difference step relative to the shortest rod rest length (default
        1e-5; on the unsteady flow relative to each state's size, default 1e-4).
    engine_wrapper : callable(engine, config) -> engine, optional
        Replaces the model's flow engine (a diagnostic hook, e.g.
        :func:`~flutter_env.analysis.diagnostics.reference_gauge`).
    """
    rel_step = 1e-5 if rel_step is None else rel_step
    if model is None:
        model = QuasiSteadyModel(config, compute_lift=False)
        if engine_wrapper is not None:
            model.engine = engine_wrapper(model.engine, config)
    xi_eq = model.equilibrium() if equilibrium is None else np.asarray(equilibrium, dtype=complex)
    x_eq = _join(xi_eq, np.zeros(model.k, dtype=complex))
    resid = float(np.max(np.abs(one_step_map(model, x_eq, damping) - x_eq)))
    J = step_jacobian(model, x_eq, damping, rel_step=rel_step)
    mu, m_osc, w_osc, growth, freq, mu_real = modes_from_jacobian(J, config.dt)
    c = np.broadcast_to(np.asarray(damping if damping is not None else 0.0, dtype=float), (model.k,)).copy()
    return LinearModes(
        growth_rate=growth,
        angular_frequency=freq,
        eigenvalues=mu,
        mode_eigenvalues=m_osc,
        mode_vectors=w_osc,
        real_eigenvalues=mu_real,
        equilibrium=xi_eq,
        jacobian=J,
        fixed_point_residual=resid,
        dt=config.dt,
        U_inf=config.U_inf,
        damping=c,
    )


def mode_initial_state(model: QuasiSteadyModel, modes: LinearModes, amplitude: float, which: int = 0) -> ModelState:
    """A state on one linear mode: x = x_eq + Re(a ŵ), ŵ the mode's right
    eigenvector scaled to |Δξ|_max = 1 and a = ``amplitude`` (a length)."""
    w = modes.mode_vectors[:, which]
    k = model.k
    dxi = w[:k] + 1j * w[k : 2 * k]
    w = w / np.max(np.abs(dxi))
    dx = amplitude * w.real
    xi, v = _split(_join(modes.equilibrium, np.zeros(k, complex)) + dx, k)
    return state_at(model, xi, v)
