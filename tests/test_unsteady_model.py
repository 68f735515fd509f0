"""The flutter model on the unsteady flow: the compiled path (fsi.unsteady_fast)
against the dense reference (fsi.unsteady_model on aero.unsteady), its batching,
fallbacks and failures, and the physics the coupled model must keep."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.errors import SimulationError
from flutter_env.geometry import Airfoil
from flutter_env.models import FlutterConfig, FlutterModel
from flutter_env.structure import SectionParameters

from rounding import EPS

AIRFOIL = Airfoil.naca4("0012", n_panels=80, chord=2.0)


def config(section: bool, **kw) -> FlutterConfig:
    base = dict(airfoil=AIRFOIL, aero="unsteady", U_inf=1.0, dt=0.02, E=5.0, mass=0.2, moving_nodes=(14,), half_width=2)
    if section:
        base.update(
            structure="typical_section",
            section=SectionParameters.lee_price_wong(beta_alpha=3.0, alpha0=0.05),
            U_star=6.0,
        )
    base.update(kw)
    return FlutterConfig(**base)


def start(model, section: bool, xh=0.002 + 0.001j, alpha=0.08):
    if section:
        return model.reset(perturbation=xh, section_state=(0.01, alpha, 0.0, 0.0))
    return model.reset(perturbation=xh)


def lift_term_size(model) -> float:
    """S = ρ Σ_k L_k (4 Φ/Δt + U∞²): the size of the terms whose sum is the pressure
    lift (BDF2's (3φ - 4φ + φ)/2Δt adds terms of 4Φ/Δt, Φ = max |φ| at the nodes)."""
    cfg = model.config
    z = model.base_nodes
    phi = np.abs(model.flow.state.phi_hist[0]).max()
    return float(cfg.rho * np.abs(np.diff(z)).sum() * (4.0 * phi / cfg.dt + cfg.U_inf**2))


def run_both(section: bool, steps: int, damping=0.1, force=0.01, **kw):
    fast = FlutterModel(config(section, **kw))
    dense = FlutterModel(config(section, solver="dense", **kw))
    assert fast.compiled and not dense.compiled
    for m in (fast, dense):
        start(m, section)
    a = fast.advance(steps, damping=damping, force=force)
    b = dense.advance(steps, damping=damping, force=force)
    assert a.status == b.status == "ok" and a.n_done == b.n_done == steps
    return fast, dense, a, b


# rounding per step, with a margin of 10: ε·steps·10
def rounding(steps: int) -> float:
    return 10.0 * EPS * steps


@pytest.mark.parametrize("section", [False, True], ids=["segment", "typical_section"])
def test_compiled_path_equals_dense_reference(section):
    steps = 300
    fast, dense, a, b = run_both(section, steps)
    S = lift_term_size(dense)
    tol = rounding(steps)
    assert np.max(np.abs(a.lift - b.lift)) <= tol * S
    scale = np.abs(b.xi).max()
    assert np.max(np.abs(a.xi - b.xi)) <= tol * scale
    assert np.max(np.abs(a.v_half - b.v_half)) <= tol * (scale / fast.config.dt)
    assert np.max(np.abs(a.q - b.q)) <= tol * (1.0 + np.abs(b.q).max())
    phi = np.abs(dense.flow.state.phi_hist[0]).max()
    assert np.max(np.abs(a.phi - b.phi)) <= tol * phi
    assert np.max(np.abs(a.dphi_dt - b.dphi_dt)) <= tol * 4.0 * phi / fast.config.dt
    # the motion is not trivial: the comparison means something
    assert np.ptp(b.lift) > 1e3 * tol * S
    assert np.ptp(np.abs(b.xi[:, 0] - fast.xi_star[0])) > 1e-4
    if section:
        assert np.ptp(b.q[:, 1]) > 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("section", [False, True], ids=["segment", "typical_section"])
def test_compiled_path_equals_dense_reference_2000_steps(section):
    steps = 2000
    _, dense, a, b = run_both(section, steps)
    tol = rounding(steps)
    assert np.max(np.abs(a.lift - b.lift)) <= tol * lift_term_size(dense)
    assert np.max(np.abs(a.xi - b.xi)) <= tol * np.abs(b.xi).max()
    assert np.max(np.abs(a.q - b.q)) <= tol * (1.0 + np.abs(b.q).max())


def test_dense_step_continues_a_compiled_state():
    """The compiled state written back into the model (flow included) is the dense one's."""
    fast, dense, _, _ = run_both(True, 40)
    x = fast.step_python(damping=0.1, force=0.01)
    y = dense.step_python(damping=0.1, force=0.01)
    assert abs(x.lift - y.lift) <= rounding(41) * lift_term_size(dense)
    np.testing.assert_allclose(fast.flow.state.wake_G, dense.flow.state.wake_G, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.flow.state.far_moments, dense.flow.state.far_moments, rtol=0, atol=1e-12)


def test_chunked_runs_are_the_same_run():
    one = FlutterModel(config(True))
    many = FlutterModel(config(True))
    start(one, True)
    start(many, True)
    r = one.advance(60, damping=0.2, force=-0.02)
    parts = [many.advance(n, damping=0.2, force=-0.02) for n in (1, 7, 30, 22)]
    lift = np.concatenate([p.lift for p in parts])
    np.testing.assert_array_equal(lift, r.lift)
    np.testing.assert_array_equal(many.state.xi, one.state.xi)
    np.testing.assert_array_equal(many.state.q, one.state.q)
    assert many.state.n == one.state.n == 60


def test_batched_environments_are_independent():
    """N environments in one call, each from its own state, equal N single runs."""
    from flutter_env.models.unsteady import UnsteadyRun

    starts = [(0.001, 0.05), (0.003 - 0.001j, 0.1), (-0.002j, 0.0), (0.0, -0.06)]
    models = []
    for xh, a in starts:
        m = FlutterModel(config(True))
        start(m, True, xh=xh, alpha=a)
        models.append(m)
    run = UnsteadyRun(models[0], len(models))
    for e, m in enumerate(models):
        run.load(e, m)
    run.damping[:] = np.array([0.0, 0.1, 0.5, 1.0])[:, None]
    run.force[:] = 0.01
    run.run(50, np.ones(len(models), dtype=bool))
    assert np.all(run.status == 0) and np.all(run.n_done == 50)
    for e, m in enumerate(models):
        res = m.advance(50, damping=run.damping[e], force=0.01)
        tol = rounding(50) * lift_term_size(m)
        assert np.max(np.abs(run.rec_lift[e, :50] - res.lift)) <= tol
        assert np.max(np.abs(run.rec_q[e, :50] - res.q)) <= rounding(50)


def test_inactive_environments_do_not_move():
    from flutter_env.models.unsteady import UnsteadyRun

    m = FlutterModel(config(True))
    start(m, True)
    run = UnsteadyRun(m, 2)
    run.load(0, m)
    run.load(1, m)
    before = run.xi[1].copy(), run.q[1].copy()
    run.run(10, np.array([True, False]))
    assert run.n_done[0] == 10 and run.n_done[1] == 0
    np.testing.assert_array_equal(run.xi[1], before[0])
    np.testing.assert_array_equal(run.q[1], before[1])


def test_refused_updates_fall_back_to_the_dense_step():
    """With the capacitance bound at 0 every update is refused: each step is then the dense
    reference's, and the run equals it exactly."""
    fast = FlutterModel(config(True))
    dense = FlutterModel(config(True, solver="dense"))
    for m in (fast, dense):
        start(m, True)
    run = fast._runner()
    run.geo = run.geo._replace(cond_max=0.0)
    a = fast.advance(5, damping=0.1)
    b = dense.advance(5, damping=0.1)
    np.testing.assert_array_equal(a.lift, b.lift)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(fast.state.xi, dense.state.xi)


def test_failure_stops_with_the_dense_message_and_keeps_the_last_state():
    m = FlutterModel(config(False, max_displacement=0.004))
    start(m, False)
    res = m.advance(2000, force=0.2)
    assert res.status == "failed" and res.reason == "displacement_bound"
    assert "left the contour's neighbourhood" in res.message and "exceeds the bound 0.004" in res.message
    assert m.state.n == res.n_done
    assert abs(m.state.xi[0] - m.xi_star[0]) <= 0.004
    with pytest.raises(SimulationError, match="left the contour"):
        m.step(force=0.2)


def test_pitch_beyond_the_model_range_ends_the_run():
    m = FlutterModel(config(True, U_star=12.0))  # far beyond the flutter speed: divergent oscillation
    start(m, True, alpha=0.3)
    res = m.advance(20000)
    assert res.status == "failed" and res.reason == "pitch_range", (res.status, res.reason, res.n_done)
    assert abs(m.state.q[1] - 0.05) <= 0.5


def test_kelvin_total_circulation_is_conserved_in_the_compiled_run():
    fast = FlutterModel(config(True))
    start(fast, True)
    fl = fast.flow.state
    total0 = fl.circulation + fl.wake_G.sum() + fl.far_moments[0]
    fast.advance(200, damping=0.3, force=0.05)
    fl = fast.flow.state
    total = fl.circulation + fl.wake_G.sum() + fl.far_moments[0]
    size = abs(fl.circulation) + np.abs(fl.wake_G).sum() + abs(fl.far_moments[0])
    assert abs(total - total0) <= 200 * 10 * EPS * size


def test_lagrangian_wakes_use_the_dense_reference():
    m = FlutterModel(config(False, wake="inertial", wake_slots=40))
    assert not m.compiled
    start(m, False)
    res = m.advance(3)
    assert res.status == "ok" and res.n_done == 3


def test_unsteady_kernels_compiled():
    from flutter_env._numba import compiled_signatures
    from flutter_env.models.unsteady import fast as unsteady_fast

    m = FlutterModel(config(True))
    start(m, True)
    m.advance(2)
    assert compiled_signatures(unsteady_fast.advance_unsteady)


def test_simulate_records_the_section():
    m = FlutterModel(config(True))
    start(m, True)
    tr = m.simulate(1.0, record_every=5)
    assert len(tr) == 11 and tr.q.shape == (11, 2) and tr.qd.shape == (11, 2)
    np.testing.assert_allclose(tr.t, np.arange(11) * 0.1, atol=1e-12)
    assert tr.q[0, 1] == pytest.approx(0.08)
    with pytest.raises(ValueError, match="whole number"):
        m.simulate(0.013)
    with pytest.raises(ValueError, match="n_steps"):
        m.advance(-1)
    with pytest.raises(ValueError, match="damping"):
        m.advance(1, damping=-1.0)
