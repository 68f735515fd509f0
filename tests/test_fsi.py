"""The flutter model's must-shows (paper §5–6, docs/design.md "The paper's FSI model").

Costs (2 shared cores): a step of the dense engine is ~70 ms, of the fast
engine ~2 ms, of the model with the still-flow engine below ~0.25 ms. Long
runs use the fast engine when it is installed and otherwise are marked slow.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import root

from flutter_env.aero import solve
from flutter_env.aero.engines import FlowSample
from flutter_env.errors import SimulationError
from flutter_env.models import ConfigError, FlutterConfig, FlutterModel

# time simulations of a few thousand steps use the fast engine (the dense one is ~20-70 ms/step);
# tests/test_fast_engine.py shows the two agree to round-off
SOLVER = "fast"


class StillFlow:
    """The flow of U∞ = 0: γ = 0 and φ = 0 for every geometry (the panel
    system's right-hand side vanishes). A cheap stand-in for the real engine,
    checked against it in :func:`test_still_flow_engine_is_the_real_engine_at_zero_speed`."""

    name = "still"

    def __init__(self, n_nodes, k):
        self.n1, self.k = n_nodes, k

    def evaluate(self, nodes, need_nodes=True):
        return FlowSample(np.zeros(self.n1), np.zeros(self.k), np.zeros(self.n1) if need_nodes else None)


def still_model(**kw) -> FlutterModel:
    cfg = FlutterConfig(U_inf=0.0, **kw)
    m = FlutterModel(cfg, compute_lift=False)
    m.engine = StillFlow(cfg.airfoil.nodes.size, m.k)
    m.reset()
    return m


def rod_eigen(cfg):
    lam, vec = np.linalg.eigh(cfg.rod_stiffness[0])
    return lam[-1], complex(vec[0, -1], vec[1, -1])


# ---------------------------------------------------------------------------
# (a) U∞ = 0: the point oscillates under the rods alone
# ---------------------------------------------------------------------------


def test_still_flow_engine_is_the_real_engine_at_zero_speed():
    cfg = FlutterConfig(U_inf=0.0, solver=SOLVER)
    real = FlutterModel(cfg, compute_lift=True)
    real.reset(0.002 + 0.003j)
    assert np.all(real.state.gamma == 0.0) and np.all(real.state.phi_nodes == 0.0)
    tr_real = real.simulate(0.3)
    # at U∞ = 0 the real engine's flow is exactly zero at every step
    assert np.all(real.state.gamma == 0.0)
    assert np.all(tr_real.phi == 0.0) and np.all(tr_real.dphi_dt == 0.0) and np.all(tr_real.lift == 0.0)
    still = still_model()
    still.reset(0.002 + 0.003j)
    tr_still = still.simulate(0.3)
    # the real engine steps in the compiled stepper, the still one in the model's Python
    # step: the same rod force and leapfrog, with complex arithmetic that may round
    # differently (a few ulps of each step's velocity, 30 steps)
    eps = np.finfo(float).eps
    assert np.max(np.abs(tr_real.xi - tr_still.xi)) <= 64 * eps * np.max(np.abs(tr_still.xi))
    assert np.max(np.abs(tr_real.v - tr_still.v)) <= 64 * eps * np.max(np.abs(tr_still.v))


def test_rods_alone_leapfrog_energy_bounded_over_1e5_steps():
    """No drift of the leapfrog's discrete energy ½m v_{n-½}·v_{n+½} + V(ξ_n)
    (exactly conserved for a quadratic V) over 10⁵ steps of a large, nonlinear
    oscillation (|ξ̂| ≈ 0.24 rest lengths, both directions excited)."""
    m = still_model()
    m.reset(0.003 + 0.003j)
    mass = m.config.mass
    n_steps = 100_000
    E = np.empty(n_steps)
    v_half_1 = None
    v_prev = m.state.v_half
    xi_prev = m.state.xi
    for n in range(n_steps):
        st = m.step()
        if n == 0:
            v_half_1 = st.v_half.copy()
        else:  # v_{n-½} and v_{n+½} about ξ_n (the start-up step is a half step)
            E[n] = 0.5 * mass * float(np.sum((np.conj(v_prev) * st.v_half).real)) + m.rod_energy(xi_prev)
        v_prev, xi_prev = st.v_half, st.xi
    E = E[1:]
    # the invariant of a start from rest: V(ξ0) - ½m|v_½|² (v_{-½} = -v_½), not V(ξ0)
    E0 = m.rod_energy(m.xi_star + (0.003 + 0.003j))
    E_inv = E0 - 0.5 * mass * float(np.sum(np.abs(v_half_1) ** 2))
    first, last = E[:10_000], E[-10_000:]
    # bounded: within the O(Δt²)·(nonlinearity) wobble of the invariant
    assert np.max(np.abs(E - E_inv)) < 2e-5 * E0
    # no drift: the mean and the spread of the first and last 10⁴ steps agree
    assert abs(last.mean() - first.mean()) < 1e-7 * E0
    assert np.ptp(last) < 1.1 * np.ptp(first)


def test_rods_alone_small_oscillation_frequency_is_the_leapfrog_value():
    m = still_model()
    cfg = m.config
    lam, u = rod_eigen(cfg)
    dt = cfg.dt
    m.reset(1e-7 * u)
    tr = m.simulate(60.0)
    s = (tr.displacement[:, 0] * np.conj(u)).real
    i = np.nonzero(np.sign(s[:-1]) * np.sign(s[1:]) < 0)[0]
    tc = tr.t[i] - s[i] * (tr.t[i + 1] - tr.t[i]) / (s[i + 1] - s[i])
    omega = np.pi * (tc.size - 1) / (tc[-1] - tc[0])
    omega_leapfrog = 2.0 / dt * np.arcsin(dt / 2 * np.sqrt(lam / cfg.mass))
    omega_exact = np.sqrt(lam / cfg.mass)
    assert abs(omega / omega_leapfrog - 1) < 1e-5
    # the test resolves the scheme's own dispersion (5e-4 here)
    assert abs(omega / omega_exact - 1) > 3e-4


# ---------------------------------------------------------------------------
# (b) determinism and chunking
# ---------------------------------------------------------------------------


def test_trajectories_are_deterministic_and_independent_of_chunking():
    cfg = FlutterConfig(U_inf=2.0, solver=SOLVER)
    a = FlutterModel(cfg, compute_lift=True)
    whole = a.simulate(0.6)
    b = FlutterModel(cfg, compute_lift=True)
    parts = [b.simulate(0.2), b.simulate(0.1), b.simulate(0.3)]
    cat = {
        f: np.concatenate([parts[0].__dict__[f]] + [p.__dict__[f][1:] for p in parts[1:]])
        for f in ("t", "xi", "v", "phi", "lift")
    }
    for f in ("xi", "v", "phi", "lift"):
        assert np.array_equal(whole.__dict__[f], cat[f]), f
    np.testing.assert_allclose(whole.t, cat["t"], rtol=0, atol=1e-12)
    c = FlutterModel(cfg, compute_lift=True)
    again = c.simulate(0.6)
    assert np.array_equal(whole.xi, again.xi) and np.array_equal(whole.lift, again.lift)
    # record_every keeps the same steps
    d = FlutterModel(cfg, compute_lift=True)
    sparse = d.simulate(0.6, record_every=20)
    assert np.array_equal(sparse.xi, whole.xi[::20])
    # and the motion is not trivial
    assert np.ptp(whole.xi.imag) > 1e-5


def test_get_set_state_resumes_exactly():
    cfg = FlutterConfig(U_inf=3.0, solver=SOLVER)
    m = FlutterModel(cfg, compute_lift=False)
    m.simulate(0.1)
    snap = m.get_state()
    ref = m.simulate(0.1)
    m.set_state(snap)
    again = m.simulate(0.1)
    assert np.array_equal(ref.xi, again.xi) and np.array_equal(ref.v, again.v)


# ---------------------------------------------------------------------------
# (d) steady lift, (e) Bernoulli pressure
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("U, alpha", [(1.0, 0.0), (3.0, 0.0), (1.0, 0.05)])
def test_pressure_integrated_steady_lift_is_kutta_joukowski(U, alpha):
    cfg = FlutterConfig(U_inf=U, alpha=alpha, solver="dense")
    L_model = FlutterModel(cfg, compute_lift=False).steady_lift
    L_kj = solve(cfg.airfoil.nodes, U_inf=U, alpha=alpha).lift_kutta_joukowski
    assert L_kj > 0
    assert abs(L_model / L_kj - 1) < 0.01


def test_bernoulli_pressure_falls_where_speed_rises_and_paper_pressure_does_not():
    # knot 2 (lower surface) and knot 6 (upper surface, much faster flow)
    base = dict(moving_knots=(2, 6), U_inf=1.0, solver="dense")
    pb = FlutterModel(FlutterConfig(pressure="bernoulli", **base), compute_lift=False)
    pp = FlutterModel(FlutterConfig(pressure="paper", **base), compute_lift=False)
    st = pb.state
    nodes = pb.nodes_for(st.xi)
    zero = np.zeros(2)
    speed = np.abs(st.gamma[pb.moving])
    assert speed[1] > speed[0] + 0.3
    p_b = pb.pressure(nodes, st.gamma, zero, zero.astype(complex))
    p_p = pp.pressure(nodes, st.gamma, zero, zero.astype(complex))
    # Bernoulli: p = p∞ + ρ(U∞² - |u|²)/2 exactly, lower where the flow is faster
    np.testing.assert_allclose(p_b, 0.5 * (1.0 - speed**2), rtol=0, atol=1e-14)
    assert p_b[1] < p_b[0]
    # the paper's expression rises with the speed
    np.testing.assert_allclose(p_p, 0.5 * speed**2 + 0.5, rtol=0, atol=1e-14)
    assert p_p[1] > p_p[0]
    # and the same point in a faster free stream
    fast = FlutterModel(FlutterConfig(pressure="bernoulli", **{**base, "U_inf": 2.0}), compute_lift=False)
    s2 = fast.state
    p2 = fast.pressure(fast.nodes_for(s2.xi), s2.gamma, zero, zero.astype(complex))
    np.testing.assert_allclose(p2, 4.0 * p_b, rtol=1e-10)  # ρU∞²(1 - (γ/U∞)²)/2 scales as U∞²


# ---------------------------------------------------------------------------
# (f) bad input
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["mass", "E", "dt", "rho"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_nonpositive_parameters_are_rejected(name, value):
    with pytest.raises(ConfigError, match=name):
        FlutterConfig(**{name: value})
    assert issubclass(ConfigError, ValueError)


def test_dt_above_stability_limit_is_rejected_with_the_limit():
    limit = FlutterConfig().dt_limit
    assert 0.1 < limit < 1.0
    with pytest.raises(ValueError) as exc:
        FlutterConfig(dt=1.01 * limit)
    assert f"{limit:.4g}" in str(exc.value)
    FlutterConfig(dt=0.99 * limit)  # just below: accepted
    # the limit is the rods' leapfrog limit 2/ω_max
    lam, _ = rod_eigen(FlutterConfig())
    assert limit == pytest.approx(2 / np.sqrt(lam), rel=1e-12)


@pytest.mark.parametrize(
    "knots, match", [((0,), "trailing edge"), ((8,), "trailing edge"), ((9,), "out of range"), ((-2,), "out of range")]
)
def test_bad_moving_knots(knots, match):
    with pytest.raises(ValueError, match=match):
        FlutterConfig(moving_knots=knots)


def test_overlapping_rods_are_rejected():
    n60 = FlutterConfig().moving_indices[0]
    with pytest.raises(ValueError, match="overlap"):
        FlutterConfig(moving_nodes=(n60, n60 + 1))
    with pytest.raises(ValueError, match="overlap"):
        FlutterConfig(moving_nodes=(n60, n60 + 4), half_width=3)
    FlutterConfig(moving_nodes=(n60, n60 + 2))  # sharing a fixed rod end is fine


def test_perturbation_that_would_cross_a_neighbour_is_rejected():
    m = FlutterModel(FlutterConfig(solver=SOLVER), compute_lift=False)
    bound = m.config.displacement_bound[0]
    with pytest.raises(ValueError, match="neighbouring node"):
        m.reset(1.01 * bound)
    with pytest.raises(ValueError, match="neighbouring node"):
        m.reset(1.01j * bound)
    m.reset(0.5 * bound)  # accepted


@pytest.mark.parametrize("how", ["force", "speed"])
def test_a_point_that_leaves_its_neighbourhood_stops_the_run(how):
    if how == "force":
        cfg, force = FlutterConfig(solver=SOLVER), 5.0j
    else:
        cfg, force = FlutterConfig(U_inf=40.0, solver=SOLVER), None
    m = FlutterModel(cfg, compute_lift=True)
    with pytest.raises(SimulationError, match="neighbourhood|collapsed"):
        m.simulate(5.0, force=force)
    m2 = FlutterModel(cfg, compute_lift=True)
    tr = m2.simulate(5.0, force=force, on_failure="truncate")
    assert tr.status == "failed" and tr.message
    assert 1 < len(tr) < 501
    for f in ("t", "xi", "v", "phi", "dphi_dt", "lift"):
        assert np.all(np.isfinite(tr.__dict__[f])), f
    assert np.all(np.abs(tr.displacement) <= cfg.displacement_bound[0])


# ---------------------------------------------------------------------------
# (g) equilibrium
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("U", [1.0, 4.0])
def test_equilibrium_residual_and_independence_of_the_initial_guess(U):
    cfg = FlutterConfig(U_inf=U, solver=SOLVER)
    m = FlutterModel(cfg, compute_lift=False)
    xi = m.equilibrium()

    def force(x):
        z = np.array([complex(x[0], x[1])])
        nodes = m.nodes_for(z)
        s = m.engine.evaluate(nodes, need_nodes=False)
        F = m.rod_force(z) + m.aero_force(nodes, s.gamma, np.zeros(1), np.zeros(1, complex))
        return np.array([F[0].real, F[0].imag])

    assert np.max(np.abs(force([xi[0].real, xi[0].imag]))) <= 1e-12
    # it is a real displacement: the load pushes the point in, by more than 20 % of a rod
    d = xi[0] - m.xi_star[0]
    assert d.imag > 0.2 * cfg.rest_lengths.min()
    # other starting points (inside the bound) find the same point
    ell = cfg.rest_lengths.min()
    for g in (0.1j, 0.6j, 0.4 + 0.3j, -0.3 + 0.5j):
        z0 = m.xi_star[0] + g * ell
        sol = root(force, [z0.real, z0.imag], method="hybr", options={"xtol": 1e-14})
        assert np.max(np.abs(force(sol.x))) <= 1e-12, sol.message
        assert abs(complex(*sol.x) - xi[0]) < 1e-10
