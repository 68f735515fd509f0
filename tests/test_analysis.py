"""Linear stability, limit-cycle detection and bifurcation sweeps
(flutter_env.analysis) against time simulations and known oscillators."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from flutter_env.analysis import (
    analyse_oscillation,
    bifurcation_sweep,
    critical_speed,
    dominant_direction,
    linear_modes,
    mode_initial_state,
    one_step_map,
)
from flutter_env.models import FlutterConfig, FlutterModel

# time simulations of a few thousand steps use the fast engine (the dense one is ~20-70 ms/step);
# tests/test_fast_engine.py shows the two agree to round-off
SOLVER = "fast"


def measured_growth_and_frequency(tr, xi_eq):
    """Growth rate and angular frequency of a recorded single-mode motion about
    ξ_eq, from its peaks along the dominant direction (parabolic refinement)."""
    d = tr.xi[:, 0] - xi_eq[0]
    s = (d * np.conj(dominant_direction(d))).real
    i = np.nonzero((s[1:-1] > s[:-2]) & (s[1:-1] >= s[2:]))[0] + 1
    a, b, c = s[i - 1], s[i], s[i + 1]
    delta = 0.5 * (a - c) / (a - 2 * b + c)
    peak = b - 0.25 * (a - c) * delta
    tp = tr.t[i] + delta * (tr.t[1] - tr.t[0])
    growth = np.polyfit(tp, np.log(peak), 1)[0]
    omega = 2 * np.pi * (tp.size - 1) / (tp[-1] - tp[0])
    return growth, omega


@pytest.fixture(scope="module")
def modes_U1():
    return linear_modes(FlutterConfig(U_inf=1.0, solver=SOLVER))


# ---------------------------------------------------------------------------
# linear_modes: structure
# ---------------------------------------------------------------------------


def test_linear_modes_structure_and_fixed_point(modes_U1):
    lm = modes_U1
    cfg = FlutterConfig(U_inf=1.0, solver=SOLVER)
    # one point: 4 eigenvalues, two oscillatory modes (conjugate pairs counted once)
    assert lm.eigenvalues.shape == (4,) and lm.growth_rate.shape == (2,) and lm.angular_frequency.shape == (2,)
    assert np.all(np.diff(lm.growth_rate) <= 0)
    assert np.all(lm.mode_eigenvalues.imag > 0)
    np.testing.assert_allclose(lm.growth_rate, np.log(np.abs(lm.mode_eigenvalues)) / cfg.dt)
    np.testing.assert_allclose(lm.angular_frequency, np.angle(lm.mode_eigenvalues) / cfg.dt)
    # the conjugate of every mode eigenvalue is an eigenvalue too
    for mu in lm.mode_eigenvalues:
        assert np.min(np.abs(lm.eigenvalues - np.conj(mu))) < 1e-12
    # the equilibrium is a fixed point of the model's own step
    # equilibrium() stops at a force residual of at most 1e-12·E, which one step turns
    # into a velocity of at most Δt/m times that (and a position change Δt times smaller)
    assert lm.fixed_point_residual <= cfg.dt / cfg.mass * 1e-12 * cfg.E
    m = FlutterModel(cfg, compute_lift=False)
    np.testing.assert_allclose(lm.equilibrium, m.equilibrium(), atol=1e-13)


def test_rods_alone_map_is_symplectic_with_leapfrog_frequencies():
    """At U∞ = 0 the step is the leapfrog of the rods: area-preserving (det J = 1,
    |μ| = 1) with the frequencies 2/Δt·asin(Δt/2·√(λ/m)) of the rod stiffness."""
    cfg = FlutterConfig(U_inf=0.0, solver=SOLVER)
    lm = linear_modes(cfg)
    assert abs(np.linalg.det(lm.jacobian) - 1) < 1e-8
    assert np.max(np.abs(lm.growth_rate)) < 1e-6
    lam = np.linalg.eigvalsh(cfg.rod_stiffness[0])
    expect = 2 / cfg.dt * np.arcsin(cfg.dt / 2 * np.sqrt(lam / cfg.mass))
    got = np.sort(lm.angular_frequency)
    expect = np.sort(expect)
    # the stiff mode along the rods to 1e-6; the soft one across them (ω ≈ 0.017) to the
    # finite-difference resolution of the Jacobian, ~1e-7 rad/time
    assert abs(got[1] / expect[1] - 1) < 1e-6
    assert abs(got[0] - expect[0]) < 1e-6


def test_one_step_map_is_the_model_step():
    cfg = FlutterConfig(U_inf=2.0, solver=SOLVER)
    m = FlutterModel(cfg, compute_lift=False)
    m.simulate(0.05)  # a state with v ≠ 0 and dφ/dt ≠ 0
    st = m.get_state()
    nxt = m.step()
    x = np.concatenate([st.xi.real, st.xi.imag, st.v_half.real, st.v_half.imag])
    y = one_step_map(FlutterModel(cfg, compute_lift=False), x)
    np.testing.assert_allclose(y[:2], [nxt.xi[0].real, nxt.xi[0].imag], rtol=0, atol=1e-14)
    np.testing.assert_allclose(y[2:], [nxt.v_half[0].real, nxt.v_half[0].imag], rtol=0, atol=1e-11)


# ---------------------------------------------------------------------------
# (c) linear theory against small-amplitude time simulations
# ---------------------------------------------------------------------------


def test_linear_modes_match_a_small_amplitude_simulation(modes_U1):
    lm = modes_U1
    cfg = FlutterConfig(U_inf=1.0, solver=SOLVER)
    g_pred, w_pred = lm.growth_rate[0], lm.angular_frequency[0]
    assert g_pred > 0.05  # the aerodynamic mode of this reading is far from neutral: measurable
    m = FlutterModel(cfg, compute_lift=False)
    m.set_state(mode_initial_state(m, lm, 1e-7, which=0))
    tr = m.simulate(20.0)
    assert np.max(np.abs(tr.xi[:, 0] - lm.equilibrium[0])) < 1e-5  # still linear
    g, w = measured_growth_and_frequency(tr, lm.equilibrium)
    assert abs(g / g_pred - 1) < 0.05
    assert abs(w / w_pred - 1) < 0.05
    # in fact much closer than 5 %
    assert abs(g / g_pred - 1) < 5e-3 and abs(w / w_pred - 1) < 1e-3


def test_damping_control_shifts_growth_by_minus_c_over_2m():
    cfg = FlutterConfig(U_inf=1.0, solver=SOLVER, mass=2.0)
    c = 0.3
    free = linear_modes(cfg)
    damped = linear_modes(cfg, damping=c)
    # the rod mode (the higher frequency): its aerodynamic rate is tiny, the
    # control adds -c/(2m)
    i_free = int(np.argmax(free.angular_frequency))
    i_damp = int(np.argmax(damped.angular_frequency))
    assert abs(free.growth_rate[i_free]) < 1e-3
    shift = damped.growth_rate[i_damp] - free.growth_rate[i_free]
    assert abs(shift / (-c / (2 * cfg.mass)) - 1) < 0.01
    # every mode is damped by about the same amount
    np.testing.assert_allclose(np.sort(damped.growth_rate) - np.sort(free.growth_rate), -c / (2 * cfg.mass), rtol=0.02)
    np.testing.assert_allclose(damped.equilibrium, free.equilibrium, atol=1e-13)


def test_damped_rod_mode_simulation_matches_linear_theory():
    cfg = FlutterConfig(U_inf=1.0, solver=SOLVER)
    c = 0.2
    lm = linear_modes(cfg, damping=c)
    j = int(np.argmax(lm.angular_frequency))
    m = FlutterModel(cfg, compute_lift=False)
    m.set_state(mode_initial_state(m, lm, 1e-7, which=j))
    tr = m.simulate(10.0, damping=c)
    g, w = measured_growth_and_frequency(tr, lm.equilibrium)
    assert abs(g / lm.growth_rate[j] - 1) < 0.05
    assert abs(w / lm.angular_frequency[j] - 1) < 0.05
    assert abs(g + c / 2) < 0.01  # ≈ -c/(2m)


def test_linear_modes_converge_as_dt_is_halved():
    dts = [0.01, 0.005, 0.0025]
    res = [linear_modes(FlutterConfig(U_inf=1.0, solver=SOLVER, dt=dt)) for dt in dts]
    # the aerodynamic mode's growth and both frequencies: at least first order (the
    # backward difference for dφ/dt is first order, the leapfrog second)
    for v in (
        np.array([r.growth_rate[0] for r in res]),
        np.array([r.angular_frequency[0] for r in res]),
        np.array([r.angular_frequency[1] for r in res]),
    ):
        d1, d2 = abs(v[1] - v[0]), abs(v[2] - v[1])
        assert d2 < 0.6 * d1, (v, d1, d2)
    # the rod mode's tiny aerodynamic growth (~3e-4) is converged to below 1 % already
    gr = np.array([r.growth_rate[1] for r in res])
    assert np.ptp(gr) < 0.01 * abs(gr[-1])
    # the modes stay the same modes, and Δt = 0.01 is within 0.2 % of the Richardson limit
    g = np.array([r.growth_rate[0] for r in res])
    w = np.array([r.angular_frequency[0] for r in res])
    assert abs(g[0] / (2 * g[2] - g[1]) - 1) < 2e-3
    assert abs(w[0] / (2 * w[2] - w[1]) - 1) < 2e-3


# ---------------------------------------------------------------------------
# critical speed
# ---------------------------------------------------------------------------


def test_critical_speed_with_damping_is_where_the_growth_rate_vanishes():
    cfg = FlutterConfig(solver=SOLVER)
    c = 0.6
    res = critical_speed(cfg, (1.0, 3.0), n_grid=3, damping=c, xtol=1e-5)
    assert res.U_crit is not None and 1.0 < res.U_crit < 3.0
    g = linear_modes(cfg.replace(U_inf=res.U_crit), damping=c).max_growth_rate
    assert abs(g) < 1e-3
    assert linear_modes(cfg.replace(U_inf=res.U_crit - 0.05), damping=c).max_growth_rate < 0
    assert linear_modes(cfg.replace(U_inf=res.U_crit + 0.05), damping=c).max_growth_rate > 0


def test_critical_speed_reports_why_there_is_none():
    res = critical_speed(FlutterConfig(solver=SOLVER), (0.5, 4.0), n_grid=3)
    # the paper reading of docs/design.md: the equilibrium is unstable at every U∞ > 0
    assert res.U_crit is None and not res
    assert "unstable at every" in res.reason
    assert np.all(res.growth_grid > 0)


# ---------------------------------------------------------------------------
# LCO detection on known oscillators
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("sigma, verdict", [(0.01, "growing"), (-0.01, "decaying"), (0.0, "settled")])
def test_envelope_verdicts_on_exponential_oscillations(sigma, verdict):
    t = np.arange(0, 300, 0.01)
    s = 0.7 + 1e-3 * np.exp(sigma * t) * np.cos(3.0 * t + 0.3)
    an = analyse_oscillation(t, s)
    assert an.verdict == verdict
    assert an.period == pytest.approx(2 * np.pi / 3.0, rel=1e-3)
    assert an.growth_rate == pytest.approx(sigma, abs=5e-4)
    assert an.mean == pytest.approx(0.7, abs=2e-3)


def test_van_der_pol_limit_cycle_is_settled_with_amplitude_two():
    mu = 0.2
    sol = solve_ivp(
        lambda t, y: [y[1], mu * (1 - y[0] ** 2) * y[1] - y[0]],
        (0, 400),
        [0.01, 0.0],
        t_eval=np.arange(0, 400, 0.01),
        rtol=1e-10,
        atol=1e-12,
    )
    t, x = sol.t, sol.y[0]
    an = analyse_oscillation(t, x, tail=0.4)
    assert an.verdict == "settled"
    assert an.amplitude == pytest.approx(2.0, rel=5e-3)  # 2 + O(μ²)
    assert an.period == pytest.approx(2 * np.pi * (1 + mu**2 / 16), rel=5e-3)
    # the start, from near the unstable focus, is growing
    early = analyse_oscillation(t[t < 30], x[t < 30])
    assert early.verdict == "growing"
    assert early.growth_rate == pytest.approx(mu / 2, rel=0.1)


def test_beating_two_modes_envelope():
    t = np.arange(0, 200, 0.01)
    s = 1e-3 * np.cos(3.0 * t) + 0.4e-3 * np.cos(10.2 * t)
    an = analyse_oscillation(t, s)
    assert an.verdict == "settled"
    assert an.amplitude == pytest.approx(1.4e-3, rel=0.02)
    assert an.period == pytest.approx(2 * np.pi / 3.0, rel=1e-3)


def test_a_signal_at_rest_is_decaying():
    t = np.arange(0, 50, 0.01)
    an = analyse_oscillation(t, np.full_like(t, 0.3))
    assert an.verdict == "decaying" and an.amplitude == 0.0


# ---------------------------------------------------------------------------
# bifurcation sweep
# ---------------------------------------------------------------------------


def test_bifurcation_sweep_verdicts_blowup_and_parallel_equals_serial():
    cfg = FlutterConfig(solver=SOLVER)
    c = 0.6  # with this damping the linear crossing lies between U∞ = 1 and 3 (test above)
    U = [1.0, 3.0]
    kw = dict(from_equilibrium=True, perturbation=2e-5j, damping=c, progress=False)
    par = bifurcation_sweep(cfg, U, 12.0, workers=2, **kw)
    ser = bifurcation_sweep(cfg, U, 12.0, workers=1, **kw)
    assert list(par.U) == U
    assert par.verdict[0] == "decaying" and par.verdict[1] == "growing"
    assert not par.failed[0] and not par.failed[1]
    # linear regime: the measured envelope rates are the linear ones
    for p in par.points[:2]:
        g = linear_modes(cfg.replace(U_inf=p.U), damping=c).growth_rate[0]
        assert p.growth_rate == pytest.approx(g, rel=0.05, abs=2e-3)
    # U∞ = 40 released from ξ* blows up and is flagged, with the model's reason
    boom = bifurcation_sweep(cfg, [40.0], 12.0, progress=False).points[0]
    assert boom.failed and ("neighbourhood" in boom.message or "collapsed" in boom.message)
    assert boom.t_end < 12.0 and boom.verdict == "growing"
    assert np.all(np.isfinite(boom.final_state.xi))
    for a, b in zip(par.points, ser.points, strict=True):
        assert a.verdict == b.verdict and a.failed == b.failed
        assert np.array_equal(a.final_state.xi, b.final_state.xi)
        assert a.amplitude == b.amplitude or (np.isnan(a.amplitude) and np.isnan(b.amplitude))
