"""Sweeps on executors: map_points, and the bifurcation sweep, the critical-speed
grid, policy evaluation and the baseline search on local processes and on a
Dask LocalCluster, each compared exactly with its serial run (the same code on
the same inputs must give the same numbers wherever it runs)."""

from __future__ import annotations

import dataclasses
import math
import operator

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.search_baselines import run_search
from flutter_env.analysis import bifurcation_sweep, critical_speed, map_points
from flutter_env.analysis.parallel import process_context
from flutter_env.models import FlutterConfig

DAMPING = "AirfoilFlutter-v0"


def assert_same(a, b, path="result"):
    """Exact equality of nested results: dataclasses field by field, arrays by
    value and dtype (NaN equal to NaN), floats bit for bit."""
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        assert type(a) is type(b), path
        for f in dataclasses.fields(a):
            assert_same(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
    elif isinstance(a, dict):
        assert a.keys() == b.keys(), path
        for k in a:
            assert_same(a[k], b[k], f"{path}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert type(a) is type(b) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, path
        assert np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"), path
    elif isinstance(a, (float, complex, np.floating, np.complexfloating)):
        assert (a == b) or (np.isnan(a) and np.isnan(b)), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


# -- map_points ------------------------------------------------------------------------


def test_map_points_keeps_the_order_of_the_items():
    items = list(range(12))
    assert map_points(operator.neg, items, workers=1, progress=False) == [-i for i in items]
    assert map_points(operator.neg, items, workers=2, progress=False) == [-i for i in items]
    assert map_points(operator.neg, [], workers=2) == []


def test_map_points_raises_the_work_items_error():
    with pytest.raises(ValueError, match="math domain error"):
        map_points(math.sqrt, [4.0, -1.0, 9.0], workers=2, progress=False)
    with pytest.raises(ValueError, match="workers must be >= 1, got 0"):
        map_points(operator.neg, [1, 2], workers=0)


def test_map_points_shows_a_progress_bar(capsys):
    """The main job ran ~110 s without a sign of life when tqdm was missing: tqdm is
    a dependency now, and the bar is on by default."""
    map_points(operator.neg, range(3), workers=1, desc="three items")
    err = capsys.readouterr().err
    assert "three items" in err and "/3 [" in err


def test_default_workers_never_fork_the_calling_process():
    assert process_context().get_start_method() in ("forkserver", "spawn")


def test_map_points_on_a_dask_cluster(dask_executor):
    assert map_points(operator.neg, range(7), dask_executor, progress=False) == [-i for i in range(7)]
    with pytest.raises(ValueError, match="math domain error"):
        map_points(math.sqrt, [-1.0], dask_executor, progress=False)


# -- the sweeps ------------------------------------------------------------------------


def test_bifurcation_sweep_on_dask_and_processes_equals_serial(dask_executor):
    cfg = FlutterConfig()
    # two runs that flutter and one that leaves the bound at once (failed, truncated)
    U = [0.8, 1.2, 40.0]
    kw = dict(perturbation=0.002j, record_every=5, keep_trajectory=True, progress=False)
    serial = bifurcation_sweep(cfg, U, 3.0, workers=1, **kw)
    assert [p.failed for p in serial] == [False, False, True]
    assert_same(bifurcation_sweep(cfg, U, 3.0, executor=dask_executor, **kw), serial)
    assert_same(bifurcation_sweep(cfg, U, 3.0, workers=2, **kw), serial)


def test_bifurcation_sweep_bounds_the_steps_of_a_run():
    with pytest.raises(ValueError, match=r"T = 1e\+12 is 1e\+14 steps of dt = 0.01"):
        bifurcation_sweep(FlutterConfig(), [1.0], 1e12, workers=1)


def test_critical_speed_grid_on_dask_equals_serial(dask_executor):
    cfg = FlutterConfig(U_inf=1.0)
    kw = dict(n_grid=3, damping=0.35, xtol=1e-3)
    serial = critical_speed(cfg, (1.0, 3.0), workers=1, **kw)
    on_dask = critical_speed(cfg, (1.0, 3.0), executor=dask_executor, **kw)
    assert serial.crossings, "the damped grid must cross zero for the refinement to be compared"
    assert_same(on_dask, serial)


# -- agents ----------------------------------------------------------------------------------


def test_evaluate_on_dask_and_processes_equals_serial(dask_executor):
    kw = dict(episodes=3, seed=4, env_kwargs={"max_episode_steps": 12, "substeps": 2}, verbose=False)
    serial = evaluate(DAMPING, "random", workers=1, **kw)
    for other in (
        evaluate(DAMPING, "random", executor=dask_executor, **kw),
        evaluate(DAMPING, "random", workers=2, **kw),
    ):
        for key in serial:
            if key != "wall_time_s":
                assert_same(other[key], serial[key], key)
    # the random policy of an episode depends on its seed alone, not on the episodes before it
    alone = evaluate(DAMPING, "random", workers=1, **{**kw, "episodes": 1, "seed": 6})
    assert_same(alone["records"][0], serial["records"][2])


def test_baseline_search_on_dask_equals_serial(dask_executor, monkeypatch):
    import agents.search_baselines as sb

    monkeypatch.setitem(sb.CONSTANTS, DAMPING, [-0.5, 0.5])
    monkeypatch.setattr(sb, "feedback_grid", lambda env_id: ["feedback:0,-50;2.5"])
    kw = dict(env_kwargs={"max_episode_steps": 8, "substeps": 2})
    serial = run_search([DAMPING], 2, 1000, workers=1, **kw)
    assert [r["policy"] for r in serial[DAMPING]] == ["constant:-0.5", "constant:0.5", "feedback:0,-50;2.5"]
    assert_same(run_search([DAMPING], 2, 1000, executor=dask_executor, **kw), serial)


def test_the_readme_dask_script_gives_the_serial_numbers(dask_executor):
    """scripts/dask_sweep.py (the README's example): on a cluster with Dask's own defaults,
    the same sweep and critical speed as serially, bit for bit."""
    import dask_sweep

    on_dask = dask_sweep.run(dask_executor, T=2.0)
    serial = dask_sweep.run(None, T=2.0)
    assert_same(on_dask[0], serial[0])
    assert on_dask[1].U_crit == serial[1].U_crit
    np.testing.assert_array_equal(on_dask[1].growth_grid, serial[1].growth_grid)
