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

For ``aero="unsteady"`` configurations :func:`linear_modes` and
:func:`critical_speed` dispatch to :mod:`flutter_env.analysis.linear_unsteady`:
the state there holds the flow's memory too, and the modes reported are the
structural ones; a U∞ grid holds the structure fixed
(:func:`~flutter_env.analysis.linear_unsteady.speed_config`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..fsi.config import FlutterConfig
from ..fsi.model import FlutterModel, ModelState

__all__ = [
    "LinearModes",
    "CriticalSpeed",
    "state_at",
    "one_step_map",
    "step_jacobian",
    "linear_modes",
    "growth_rate_curve",
    "critical_speed",
]


# ---------------------------------------------------------------------------
# The one-step map
# ---------------------------------------------------------------------------


def _split(x: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(x, dtype=float)
    return x[:k] + 1j * x[k : 2 * k], x[2 * k : 3 * k] + 1j * x[3 * k :]


def _join(xi: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.concatenate([xi.real, xi.imag, v.real, v.imag])


def state_at(model: FlutterModel, xi, v_half, n: int = 1) -> ModelState:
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


def one_step_map(model: FlutterModel, x, damping=None, force=None) -> np.ndarray:
    """M(x): one leapfrog step from x = (Re ξ, Im ξ, Re v, Im v) (4k reals).

    Leaves ``model.state`` at the stepped state.
    """
    xi, v = _split(x, model.k)
    model.set_state(state_at(model, xi, v))
    new = model.step(damping=damping, force=force)
    return _join(new.xi, new.v_half)


def step_jacobian(model: FlutterModel, x0, damping=None, force=None, rel_step: float = 1e-5) -> np.ndarray:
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


# ---------------------------------------------------------------------------
# Modes
# ---------------------------------------------------------------------------


@dataclass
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


def _modes_from_jacobian(J, dt, imag_tol=1e-12):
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


def linear_modes(
    config: FlutterConfig,
    damping=0.0,
    *,
    model: FlutterModel | None = None,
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

    For ``config.aero == "unsteady"`` this is
    :func:`~flutter_env.analysis.linear_unsteady.unsteady_linear_modes` (an
    :class:`~flutter_env.analysis.linear_unsteady.UnsteadyLinearModes`, structural
    modes only; ``equilibrium`` then a StaticEquilibrium, no ``engine_wrapper``).
    """
    if isinstance(config, FlutterConfig) and config.aero == "unsteady":
        from .linear_unsteady import unsteady_linear_modes

        if engine_wrapper is not None:
            raise ValueError('engine_wrapper is a hook of the quasi-steady engine; aero="unsteady" has none')
        step = 1e-4 if rel_step is None else rel_step
        return unsteady_linear_modes(config, damping, model=model, equilibrium=equilibrium, rel_step=step)
    rel_step = 1e-5 if rel_step is None else rel_step
    if model is None:
        model = FlutterModel(config, compute_lift=False)
        if engine_wrapper is not None:
            model.engine = engine_wrapper(model.engine, config)
    xi_eq = model.equilibrium() if equilibrium is None else np.asarray(equilibrium, dtype=complex)
    x_eq = _join(xi_eq, np.zeros(model.k, dtype=complex))
    resid = float(np.max(np.abs(one_step_map(model, x_eq, damping) - x_eq)))
    J = step_jacobian(model, x_eq, damping, rel_step=rel_step)
    mu, m_osc, w_osc, growth, freq, mu_real = _modes_from_jacobian(J, config.dt)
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


def mode_initial_state(model: FlutterModel, modes: LinearModes, amplitude: float, which: int = 0) -> ModelState:
    """A state on one linear mode: x = x_eq + Re(a ŵ), ŵ the mode's right
    eigenvector scaled to |Δξ|_max = 1 and a = ``amplitude`` (a length)."""
    w = modes.mode_vectors[:, which]
    k = model.k
    dxi = w[:k] + 1j * w[k : 2 * k]
    w = w / np.max(np.abs(dxi))
    dx = amplitude * w.real
    xi, v = _split(_join(modes.equilibrium, np.zeros(k, complex)) + dx, k)
    return state_at(model, xi, v)


__all__ += ["mode_initial_state"]


# ---------------------------------------------------------------------------
# Growth rate against U∞ and the critical speed
# ---------------------------------------------------------------------------


def _at_speed(config: FlutterConfig, U: float) -> FlutterConfig:
    """The configuration of one grid speed: U∞ replaced; on the unsteady flow with the
    structure held and Δt within the wake's bound (linear_unsteady.speed_config)."""
    if config.aero == "unsteady":
        from .linear_unsteady import speed_config

        return speed_config(config, U)
    return config.replace(U_inf=float(U))


def _modes_at(task):
    """Work item of the grids (top level, so that workers can unpickle it): the
    LinearModes at one U∞, or (None, message) when ``skip`` and there is no
    equilibrium there."""
    from ..fsi.model import SimulationError

    config, U, damping, engine_wrapper, skip = task
    try:
        return linear_modes(_at_speed(config, U), damping, engine_wrapper=engine_wrapper), None
    except (SimulationError, ValueError, np.linalg.LinAlgError) as exc:
        if not skip:
            raise
        return None, str(exc)


def _refine_crossing(task):
    """Work item: the zero of the largest growth rate in one bracket [a, b] (Brent's method)."""
    from scipy.optimize import brentq

    config, a, b, damping, which, engine_wrapper, xtol = task

    def g(U):
        lm = linear_modes(_at_speed(config, U), damping, engine_wrapper=engine_wrapper)
        return _max_growth(lm, which)

    return float(brentq(g, a, b, xtol=xtol))


def growth_rate_curve(
    config: FlutterConfig,
    U_values,
    damping=0.0,
    *,
    which: str = "all",
    engine_wrapper=None,
    executor=None,
    workers: int | None = None,
    progress: bool = False,
) -> dict:
    """Linear modes over a set of U∞: a dict with ``U``, ``max_growth`` (per
    U, over all modes when ``which="all"``, the oscillatory ones when
    ``which="oscillatory"``), ``growth`` and ``frequency`` (lists of arrays)
    and ``equilibrium`` (per U). The U∞ are independent and run on
    ``executor`` (:func:`~flutter_env.analysis.parallel.map_points`: default
    local processes, ``workers=1`` serial); the result does not depend on it."""
    from .parallel import map_points

    U_values = np.asarray(U_values, dtype=float)
    _max_growth(None, which)  # check ``which`` before any work
    out = {"U": U_values, "max_growth": [], "growth": [], "frequency": [], "equilibrium": [], "modes": []}
    tasks = [(config, float(U), damping, engine_wrapper, False) for U in U_values]
    for lm, _ in map_points(_modes_at, tasks, executor, workers=workers, progress=progress, desc="growth rates"):
        out["max_growth"].append(_max_growth(lm, which))
        out["growth"].append(lm.growth_rate)
        out["frequency"].append(lm.angular_frequency)
        out["equilibrium"].append(lm.equilibrium)
        out["modes"].append(lm)
    out["max_growth"] = np.array(out["max_growth"])
    return out


def _max_growth(lm: LinearModes | None, which: str) -> float:
    if which not in ("all", "oscillatory"):
        raise ValueError(f'which must be "all" or "oscillatory", got {which!r}')
    if lm is None:
        return np.nan
    if which == "all":
        return lm.max_growth_rate
    if which == "oscillatory":
        return float(lm.growth_rate[0]) if lm.growth_rate.size else -np.inf
    raise ValueError(f'which must be "all" or "oscillatory", got {which!r}')


@dataclass
class CriticalSpeed:
    """Result of :func:`critical_speed`.

    U_crit : the first U∞ on the grid where the largest growth rate crosses
        zero from below (stable → unstable), refined by Brent's method; None
        when there is no such crossing, with ``reason`` saying why.
    crossings : every sign change found on the grid, refined, as
        (U, "destabilising" | "restabilising").
    U_grid, growth_grid : the grid and its largest growth rates (NaN where
        the equilibrium could not be found).
    modes : the :class:`LinearModes` of each grid point (None where skipped).
    skipped : (U, reason) of the grid points without an equilibrium.
    """

    U_crit: float | None
    reason: str
    crossings: list
    U_grid: np.ndarray
    growth_grid: np.ndarray
    modes: list = field(default_factory=list, repr=False)
    skipped: list = field(default_factory=list)

    def __bool__(self) -> bool:
        return self.U_crit is not None


def critical_speed(
    config: FlutterConfig,
    U_range=(0.25, 10.0),
    *,
    n_grid: int = 16,
    damping=0.0,
    which: str = "all",
    xtol: float = 1e-4,
    on_error: str = "skip",
    engine_wrapper=None,
    executor=None,
    workers: int | None = None,
    progress: bool = False,
) -> CriticalSpeed:
    """The flutter speed U∞*: where the largest linear growth rate crosses
    zero. ``U_range`` is (U_min, U_max) for a uniform grid of ``n_grid``
    points, or an explicit increasing grid; each sign change is bracketed on
    the grid and refined with :func:`scipy.optimize.brentq`. A U∞ where the
    equilibrium cannot be found is skipped (``on_error="skip"``) or raises.

    The grid points, and then the brackets, are independent and run on
    ``executor`` (:func:`~flutter_env.analysis.parallel.map_points`: default
    local processes, ``workers=1`` serial); the result does not depend on it.

    For ``aero="unsteady"`` the growth rates are those of the structural modes
    (:mod:`.linear_unsteady`) and each grid speed holds the structure fixed
    (E, m, and the typical section's ω_α: U_star = U∞/(b ω_α) with the ω_α of
    ``config``), with Δt shortened where U∞Δt would exceed 0.1 b
    (:func:`~flutter_env.analysis.linear_unsteady.speed_config`); a speed
    without a static equilibrium (the branch from the unloaded segment folds)
    is skipped or raises like any other.
    """
    from .parallel import map_points

    if on_error not in ("skip", "raise"):
        raise ValueError(f'on_error must be "skip" or "raise", got {on_error!r}')
    _max_growth(None, which)  # check ``which`` before any work
    U_range = np.asarray(U_range, dtype=float)
    grid = np.linspace(U_range[0], U_range[1], n_grid) if U_range.size == 2 else U_range
    if np.any(np.diff(grid) <= 0):
        raise ValueError("U_range must be increasing")

    tasks = [(config, float(U), damping, engine_wrapper, on_error == "skip") for U in grid]
    done = map_points(_modes_at, tasks, executor, workers=workers, progress=progress, desc="critical speed grid")
    modes = [lm for lm, _ in done]
    failed = [(float(U), why) for U, (lm, why) in zip(grid, done, strict=True) if lm is None]
    vals = np.array([_max_growth(lm, which) for lm in modes])
    crossings, brackets = [], []
    for a, b, ga, gb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if not (np.isfinite(ga) and np.isfinite(gb)):
            continue
        if ga == 0.0:
            crossings.append((float(a), "destabilising" if gb > 0 else "restabilising"))
        elif ga * gb < 0:
            brackets.append((float(a), float(b), "destabilising" if gb > 0 else "restabilising"))
    tasks = [(config, a, b, damping, which, engine_wrapper, xtol) for a, b, _ in brackets]
    roots = map_points(_refine_crossing, tasks, executor, workers=workers, progress=progress, desc="crossings")
    crossings += [(U0, kind) for U0, (_, _, kind) in zip(roots, brackets, strict=True)]
    crossings.sort(key=lambda c: c[0])
    up = [U for U, kind in crossings if kind == "destabilising"]
    if up:
        return CriticalSpeed(up[0], "", crossings, grid, vals, modes, failed)
    finite = vals[np.isfinite(vals)]
    if finite.size == 0:
        reason = f"no equilibrium found on the grid {grid[0]:g}..{grid[-1]:g}: {failed[:1]}"
    elif np.all(finite < 0):
        reason = (
            f"stable at every U∞ in [{grid[0]:g}, {grid[-1]:g}]: the largest growth rate stays negative"
            f" (max {finite.max():.3e} /time)"
        )
    elif np.all(finite > 0):
        reason = (
            f"unstable at every U∞ in [{grid[0]:g}, {grid[-1]:g}]: the largest growth rate stays positive"
            f" (min {finite.min():.3e} /time)"
        )
    else:
        reason = "the growth rate only crosses zero from above (restabilising) on the grid"
    if failed:
        reason += f"; {len(failed)} grid point(s) skipped (no equilibrium)"
    return CriticalSpeed(None, reason, crossings, grid, vals, modes, failed)
