"""Linear stability of any flutter model's fixed point, and its critical speed.

:func:`linear_modes` linearises the one-step map of ``config``'s family at its static
equilibrium: the paper's quasi-steady model (:mod:`flutter_env.models.quasi_steady.linear`:
the state is (ξ, v) per point) or the unsteady model
(:mod:`flutter_env.models.unsteady.linear`: the state holds the flow's memory too, and
the modes reported are the structural ones). :func:`growth_rate_curve` and
:func:`critical_speed` run it over a grid of U∞ (on the unsteady flow with the
structure held fixed, :func:`~flutter_env.models.unsteady.linear.speed_config`) and
find where the largest growth rate crosses zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from .._repr import short_repr
from ..errors import SimulationError
from ..models.config import FlutterConfig
from ..models.modes import LinearModes
from ..models.quasi_steady.linear import (
    mode_initial_state,
    one_step_map,
    quasi_steady_linear_modes,
    state_at,
    step_jacobian,
)
from ..models.unsteady.linear import speed_config, unsteady_linear_modes
from .parallel import map_points

__all__ = [
    "CriticalSpeed",
    "LinearModes",
    "critical_speed",
    "growth_rate_curve",
    "linear_modes",
    "mode_initial_state",
    "one_step_map",
    "state_at",
    "step_jacobian",
]


def linear_modes(
    config: FlutterConfig,
    damping=0.0,
    *,
    model=None,
    equilibrium=None,
    rel_step: float | None = None,
    engine_wrapper=None,
) -> LinearModes:
    """Growth rates and frequencies of the linearised one-step map of ``config``'s model
    at its static equilibrium, one entry per oscillatory mode (a conjugate pair counted
    once), sorted by growth rate, largest first.

    Parameters
    ----------
    config : FlutterConfig
    damping : float or (k,) array
        The damping control c ≥ 0 (force -c·v) held during the step.
    model : FlutterModel, optional
        A model of ``config`` to reuse (its state is overwritten).
    equilibrium : optional
        The fixed point if already known: ξ_eq (k,) complex on the quasi-steady flow, a
        :class:`~flutter_env.models.unsteady.map.StaticEquilibrium` on the unsteady one.
    rel_step : float, optional
        Finite-difference step: relative to the shortest rod rest length on the
        quasi-steady flow (default 1e-5), to each state's size on the unsteady one (1e-4).
    engine_wrapper : callable(engine, config) -> engine, optional
        Quasi-steady flow only: replaces the model's flow engine (a diagnostic hook, e.g.
        :func:`~flutter_env.analysis.diagnostics.reference_gauge`).

    Returns a :class:`~flutter_env.models.modes.LinearModes`; on the unsteady flow an
    :class:`~flutter_env.models.unsteady.linear.UnsteadyLinearModes` (structural modes only).
    """
    if isinstance(config, FlutterConfig) and config.aero == "unsteady":
        if engine_wrapper is not None:
            raise ValueError('engine_wrapper is a hook of the quasi-steady engine; aero="unsteady" has none')
        step = 1e-4 if rel_step is None else rel_step
        return unsteady_linear_modes(config, damping, model=model, equilibrium=equilibrium, rel_step=step)
    return quasi_steady_linear_modes(
        config, damping, model=model, equilibrium=equilibrium, rel_step=rel_step, engine_wrapper=engine_wrapper
    )


# ---------------------------------------------------------------------------
# Growth rate against U∞ and the critical speed
# ---------------------------------------------------------------------------


def _at_speed(config: FlutterConfig, U: float) -> FlutterConfig:
    """The configuration of one grid speed: U∞ replaced; on the unsteady flow with the
    structure held and Δt within the wake's bound (linear_unsteady.speed_config)."""
    if config.aero == "unsteady":
        return speed_config(config, U)
    return config.replace(U_inf=float(U))


def _modes_at(task):
    """Work item of the grids (top level, so that workers can unpickle it): the
    LinearModes at one U∞, or (None, message) when ``skip`` and there is no
    equilibrium there."""
    config, U, damping, engine_wrapper, skip = task
    try:
        return linear_modes(_at_speed(config, U), damping, engine_wrapper=engine_wrapper), None
    except (SimulationError, ValueError, np.linalg.LinAlgError) as exc:
        if not skip:
            raise
        return None, str(exc)


def _refine_crossing(task):
    """Work item: the zero of the largest growth rate in one bracket [a, b] (Brent's method)."""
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
@short_repr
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
    (:func:`~flutter_env.models.unsteady.linear.speed_config`); a speed
    without a static equilibrium (the branch from the unloaded segment folds)
    is skipped or raises like any other.
    """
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
