"""Bifurcation sweeps: time simulations across U∞ with the oscillation of
each run summarised by :func:`~flutter_env.analysis.lco.analyse_oscillation`.

Each U∞ is an independent run, so the runs go to an executor
(:func:`~flutter_env.analysis.parallel.map_points`: local processes by
default, a Dask cluster's ``client.get_executor()``, or serial with
``workers=1``): a run is thousands of serial steps, so runs, not steps, are
what parallelise. The result is the same on any executor.
Runs that blow up (a point leaves its neighbourhood, the state turns
non-finite) are kept, flagged ``failed`` with the model's message, and
analysed up to the failure (``simulate(on_failure="truncate")``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._checks import real_number, step_count
from .._repr import short_repr
from ..errors import SimulationError
from ..models import FlutterConfig, FlutterModel, ModelState
from .lco import OscillationAnalysis, analyse_oscillation, signal_of
from .parallel import map_points

__all__ = ["SweepPoint", "SweepResult", "run_point", "bifurcation_sweep"]


@dataclass
@short_repr
class SweepPoint:
    """One run of a sweep.

    U : U∞; verdict, amplitude, period, growth_rate : from the analysis of the
    chosen signal over the last ``tail`` of the run (NaN amplitude/period and
    verdict "growing" for a run that failed before it could be analysed);
    failed, message : whether (and why) the run stopped early; t_end : the last
    recorded time; final_state : the model state at t_end; xi_min, xi_max :
    the componentwise range of ξ of the analysed point over the analysis span
    (complex, x + iy); xi_mean : its mean; phi_min, phi_max : the range of φ
    there; equilibrium : ξ_eq if it was computed (else None).
    """

    U: float
    verdict: str
    amplitude: float
    period: float
    growth_rate: float
    failed: bool
    message: str
    t_end: float
    final_state: ModelState | None = field(repr=False, default=None)
    xi_min: complex = np.nan
    xi_max: complex = np.nan
    xi_mean: complex = np.nan
    phi_min: float = np.nan
    phi_max: float = np.nan
    equilibrium: np.ndarray | None = None
    analysis: OscillationAnalysis | None = field(repr=False, default=None)
    trajectory: object = field(repr=False, default=None)


@dataclass
@short_repr
class SweepResult:
    """All runs of a sweep, in the order of ``U_values``, with arrays."""

    points: list

    @property
    def U(self) -> np.ndarray:
        return np.array([p.U for p in self.points])

    @property
    def amplitude(self) -> np.ndarray:
        return np.array([p.amplitude for p in self.points])

    @property
    def period(self) -> np.ndarray:
        return np.array([p.period for p in self.points])

    @property
    def verdict(self) -> list:
        return [p.verdict for p in self.points]

    @property
    def failed(self) -> np.ndarray:
        return np.array([p.failed for p in self.points])

    @property
    def growth_rate(self) -> np.ndarray:
        return np.array([p.growth_rate for p in self.points])

    def __iter__(self):
        return iter(self.points)

    def __len__(self):
        return len(self.points)


def run_point(
    config: FlutterConfig,
    U: float,
    T: float,
    *,
    perturbation=0.0,
    from_equilibrium: bool = False,
    damping=None,
    signal: str = "displacement",
    point: int = 0,
    record_every: int = 1,
    tail: float = 0.5,
    rel_tol: float = 0.02,
    keep_trajectory: bool = False,
    engine_wrapper=None,
) -> SweepPoint:
    """One run of a sweep at U∞ = U (see :func:`bifurcation_sweep`); T is at
    most ``MAX_STEPS_PER_CALL`` (10^6) steps Δt."""
    cfg = config.replace(U_inf=float(U))
    step_count("T", real_number("T", T, nonnegative=True), cfg.dt)
    model = FlutterModel(cfg, compute_lift=(signal == "lift"))
    if engine_wrapper is not None:
        model.engine = engine_wrapper(model.engine, cfg)
    xi_eq = None
    pert = np.asarray(perturbation, dtype=complex)
    if from_equilibrium:
        try:
            xi_eq = model.equilibrium()
        except SimulationError as exc:
            return SweepPoint(float(U), "growing", np.nan, np.nan, np.nan, True, f"no equilibrium: {exc}", 0.0)
        pert = xi_eq - model.xi_star + pert
    try:
        model.reset(pert)
    except (ValueError, SimulationError) as exc:
        return SweepPoint(float(U), "growing", np.nan, np.nan, np.nan, True, f"cannot start: {exc}", 0.0)
    traj = model.simulate(T, damping=damping, record_every=record_every, on_failure="truncate")
    failed = traj.status != "ok"
    state = model.get_state()
    n0 = int(len(traj) * (1 - tail))
    xi = traj.xi[n0:, point]
    rng = dict(
        xi_min=complex(xi.real.min(), xi.imag.min()) if xi.size else np.nan,
        xi_max=complex(xi.real.max(), xi.imag.max()) if xi.size else np.nan,
        xi_mean=complex(xi.mean()) if xi.size else np.nan,
        phi_min=float(traj.phi[n0:, point].min()) if xi.size else np.nan,
        phi_max=float(traj.phi[n0:, point].max()) if xi.size else np.nan,
    )
    try:
        an = analyse_oscillation(traj.t, signal_of(traj, signal, point, tail), tail=tail, rel_tol=rel_tol)
    except ValueError:
        an = None
    if an is None:
        verdict, amp, per, gr = ("growing" if failed else "decaying"), np.nan, np.nan, np.nan
    else:
        verdict, amp, per, gr = an.verdict, an.amplitude, an.period, an.growth_rate
        if failed:
            verdict = "growing"
    return SweepPoint(
        U=float(U),
        verdict=verdict,
        amplitude=amp,
        period=per,
        growth_rate=gr,
        failed=failed,
        message=traj.message,
        t_end=float(traj.t[-1]),
        final_state=state,
        equilibrium=xi_eq,
        analysis=an,
        trajectory=traj if keep_trajectory else None,
        **rng,
    )


def _run_star(args):
    config, U, T, kw = args
    return run_point(config, U, T, **kw)


def bifurcation_sweep(
    config: FlutterConfig,
    U_values,
    T: float,
    *,
    perturbation=0.0,
    from_equilibrium: bool = False,
    damping=None,
    signal: str = "displacement",
    point: int = 0,
    record_every: int = 1,
    tail: float = 0.5,
    rel_tol: float = 0.02,
    keep_trajectory: bool = False,
    engine_wrapper=None,
    executor=None,
    workers: int | None = None,
    progress: bool = True,
) -> SweepResult:
    """Simulate ``config`` for time T at each U∞ of ``U_values`` and
    summarise each run's oscillation.

    Parameters
    ----------
    perturbation : complex or (k,) array
        ξ̂ of eq. (19): the start is ξ* + ξ̂ (the paper's release from the
        undeformed shape when 0), or ξ_eq + ξ̂ with ``from_equilibrium``.
    signal, point, tail, rel_tol
        What is analysed, and the verdict's span and tolerance
        (:func:`~flutter_env.analysis.lco.analyse_oscillation`).
    keep_trajectory : bool
        Return each run's recorded trajectory too (memory: 4 complex arrays
        per recorded step).
    engine_wrapper : callable(engine, config) -> engine, optional
        Replaces each model's flow engine (a diagnostic hook; must be
        picklable unless the sweep runs serially).
    executor : concurrent.futures.Executor or None
        Where the runs go (any Executor, e.g. a Dask ``client.get_executor()``);
        None: local processes (see ``workers``). The points come back in the
        order of ``U_values`` and do not depend on the executor.
    workers : int or None
        Processes of the default local pool (None: min(number of runs, CPU
        count); 1: serial, in this process). Ignored with ``executor``.
    progress : bool
        A tqdm bar over finished runs.
    """
    U_values = [float(u) for u in np.atleast_1d(np.asarray(U_values, dtype=float))]
    kw = dict(
        perturbation=perturbation,
        from_equilibrium=from_equilibrium,
        damping=damping,
        signal=signal,
        point=point,
        record_every=record_every,
        tail=tail,
        rel_tol=rel_tol,
        keep_trajectory=keep_trajectory,
        engine_wrapper=engine_wrapper,
    )
    step_count("T", real_number("T", T, nonnegative=True), config.dt)  # refused before any run starts
    tasks = [(config, U, T, kw) for U in U_values]
    results = map_points(_run_star, tasks, executor, workers=workers, progress=progress, desc="bifurcation sweep")
    return SweepResult(results)
