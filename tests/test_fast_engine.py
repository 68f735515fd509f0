"""The fast flow engine (flutter_env.aero.lowrank) against the dense reference.

The fast engine must give the dense engine's numbers to rounding: γ to 1e-10
relative at every step, and whole trajectories (ξ, φ at the points, the lift
L) to 1e-8, at U∞ = 1 and at U∞ = 3.5 (near the paper's flutter speed), with
one and with two moving points and with half_width = 2. The 2,000-step
trajectories are marked slow (the dense engine costs 20-60 ms a step, so the
six of them take about 15 minutes); the default run compares 300 steps of
three of them (U∞ = 1 with one point, U∞ = 3.5 with two, U∞ = 1 with
half_width 2), and 120 steps at U∞ = 3.5 with one point in the test that
mixes two factorisations.

Tolerances: the trajectory errors are max |fast - dense| over the run,
divided by max(1, max |dense|) of the quantity. The pair kernels are compared
with the complex kernels to 1e-12 absolute: their coefficients are O(0.1-1)
and carry rounding errors of about 5e-14 in either implementation (the
coefficients are differences of O(L) terms divided by the panel length L).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from flutter_env.aero import influence_matrix, outward_node_normals, right_hand_side
from flutter_env.aero.engines import DenseEngine
from flutter_env.aero.kernels import TWO_PI, potential_coefficients
from flutter_env.aero.lowrank import FastEngine
from flutter_env.aero.pairs import LOWER_CUT, UPPER_CUT, PanelTable, normal_influence_pairs, potential_pairs
from flutter_env.aero.panel import collocation_points, panel_directions
from flutter_env.geometry import Airfoil
from flutter_env.models import FlutterConfig, FlutterModel
from flutter_env.models.quasi_steady import make_engine

from rounding import EPS, assert_within, potential_summand_size, solve_bound

GAMMA_RTOL = 1e-10
TRAJ_TOL = 1e-8


def _rel(a, b) -> float:
    return float(np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300))


def _scaled(a, b) -> float:
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


@pytest.fixture(scope="module")
def paper_config():
    return FlutterConfig(solver="dense")


def _deformed(cfg: FlutterConfig, scale: float, seed: int = 0) -> np.ndarray:
    """The contour with every moving point displaced by ``scale`` × its bound."""
    model = FlutterModel(cfg.replace(solver="dense"), compute_lift=False)
    rng = np.random.default_rng(seed)
    xi = model.xi_star + scale * cfg.displacement_bound * np.exp(2j * np.pi * rng.random(model.k))
    return model.nodes_for(xi)


# -- the pair kernels ---------------------------------------------------------------


def _straight_rod_contour() -> np.ndarray:
    """The paper airfoil with knot 2 moved and half_width 3 (collinear rod nodes)."""
    cfg = FlutterConfig(half_width=3, solver="dense")
    return _deformed(cfg, 0.4, seed=3)


@pytest.mark.parametrize("contour", ["paper", "rods", "naca"])
def test_normal_influence_pairs_match_influence_matrix(contour):
    z = {
        "paper": Airfoil.paper_default().nodes,
        "rods": _straight_rod_contour(),
        "naca": Airfoil.naca4("2412", n_panels=120).nodes,
    }[contour]
    n = z.size - 1
    q, k = (a.ravel() for a in np.meshgrid(np.arange(n), np.arange(n), indexing="ij"))
    zc, e = collocation_points(z), panel_directions(z)
    Aa, Ab = normal_influence_pairs(zc[q], e[q] / TWO_PI, PanelTable(z).take(k))
    A = np.zeros((n, n + 1))
    A[:, :-1] += Aa.reshape(n, n)
    A[:, 1:] += Ab.reshape(n, n)
    np.testing.assert_allclose(A, influence_matrix(z)[:n], rtol=0, atol=1e-12)


@pytest.mark.parametrize("branch", ["lower", "upper"])
@pytest.mark.parametrize("contour", ["paper", "rods"])
def test_potential_pairs_match_kernel_at_nodes(branch, contour):
    """Every node against every panel: on-panel, at-node and trailing-edge pairs included."""
    z = Airfoil.paper_default().nodes if contour == "paper" else _straight_rod_contour()
    n = z.size - 1
    ap = outward_node_normals(z)
    pa, pb = potential_coefficients(z, z, branch, ap)
    q, k = (a.ravel() for a in np.meshgrid(np.arange(n + 1), np.arange(n), indexing="ij"))
    cut = np.full(q.size, LOWER_CUT if branch == "lower" else UPPER_CUT)
    qa, qb = potential_pairs(z[q], PanelTable(z).take(k), cut, ap[q])
    np.testing.assert_allclose(qa, (pa.imag / -TWO_PI).ravel(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(qb, (pb.imag / -TWO_PI).ravel(), rtol=0, atol=1e-12)


def test_potential_pairs_match_kernel_in_the_field():
    z = Airfoil.paper_default().nodes
    n = z.size - 1
    rng = np.random.default_rng(7)
    pts = np.concatenate(
        [
            rng.uniform(-1.0, 3.0, 200) + 1j * rng.uniform(-1.5, 1.5, 200),
            collocation_points(z)[::7],  # on panels
            z[:1] + 0.3,  # downstream of the trailing edge, on the wake line
        ]
    )
    tab = PanelTable(z)
    q, k = (a.ravel() for a in np.meshgrid(np.arange(pts.size), np.arange(n), indexing="ij"))
    for branch, cut in (("lower", LOWER_CUT), ("upper", UPPER_CUT)):
        pa, pb = potential_coefficients(pts, z, branch)
        qa, qb = potential_pairs(pts[q], tab.take(k), np.full(q.size, cut))
        np.testing.assert_allclose(qa, (pa.imag / -TWO_PI).ravel(), rtol=0, atol=1e-12)
        np.testing.assert_allclose(qb, (pb.imag / -TWO_PI).ravel(), rtol=0, atol=1e-12)


def test_pair_kernel_comparison_can_fail():
    """The kernel check is sensitive: the wrong branch for one pair is caught."""
    z = Airfoil.paper_default().nodes
    ap = outward_node_normals(z)
    q = np.array([10])  # a lower-surface node, seen on the upper branch
    k = np.array([150])
    pa, _ = potential_coefficients(z[q], z, "lower", ap[q])
    qa, _ = potential_pairs(z[q], PanelTable(z).take(k), np.array([UPPER_CUT]), ap[q])
    assert abs(qa[0] - pa[0, 150].imag / -TWO_PI) > 1e-3


# -- single geometries ------------------------------------------------------------------

CONFIGS = {
    "paper": {},
    "two points": {"moving_knots": (2, 6)},
    "half_width 2": {"half_width": 2},
    "half_width 3": {"half_width": 3},
    "leading edge": {"moving_knots": (4,)},
    "next to TE (lower)": {"moving_nodes": (1,)},
    "next to TE (upper)": {"moving_nodes": (239,)},
    "alpha, U 3.5": {"alpha": 0.1, "U_inf": 3.5},
}


def _check_sample(cfg, nodes, fast=None):
    dense = DenseEngine(cfg)
    fast = fast or FastEngine(cfg)
    sd = dense.evaluate(nodes)
    sf = fast.evaluate(nodes)
    assert _rel(sf.gamma, sd.gamma) <= GAMMA_RTOL
    assert _scaled(sf.phi_nodes, sd.phi_nodes) <= GAMMA_RTOL
    assert _scaled(sf.phi_points, sd.phi_points) <= GAMMA_RTOL
    sp = fast.evaluate(nodes, need_nodes=False)
    assert sp.phi_nodes is None
    assert _scaled(sp.phi_points, sd.phi_points) <= GAMMA_RTOL
    return sd, sf


def test_undeformed_is_the_dense_solution(paper_config):
    nodes = paper_config.airfoil.nodes
    sd = DenseEngine(paper_config).evaluate(nodes)
    sf = FastEngine(paper_config).evaluate(nodes)
    # two LU solves of the same system (scipy's solve, and lu_solve of a stored
    # factorisation): they differ by at most κ∞(A)(η1 + η2) (tests/rounding.py)
    A, b = influence_matrix(nodes), right_hand_side(nodes, paper_config.U_inf, paper_config.alpha)
    rel = solve_bound(A, b, sf.gamma, sd.gamma)
    assert _rel(sf.gamma, sd.gamma) <= rel
    # the same node potentials of the two γ: the γ difference through |Q|, plus rounding of the summands
    gmax = np.abs(sd.gamma).max()
    q_rows = potential_summand_size(nodes, np.ones_like(sd.gamma), 0.0)
    size = potential_summand_size(nodes, sd.gamma, paper_config.U_inf)
    assert_within(sf.phi_nodes, sd.phi_nodes, q_rows * rel * gmax + 4 * EPS * size, "undeformed φ")


@pytest.mark.parametrize("name", list(CONFIGS))
def test_matches_dense_at_displaced_points(name):
    cfg = FlutterConfig(solver="dense", **CONFIGS[name])
    fast = FastEngine(cfg)
    for scale in (1e-6, 0.1, 0.6, 0.99):
        _check_sample(cfg, _deformed(cfg, scale, seed=int(1e3 * scale)), fast)
    assert fast.stats.dense_solves == 0
    assert fast.stats.updates >= 8


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    r=st.floats(0.0, 0.999),
    angle=st.floats(0.0, 2 * np.pi),
    knot=st.sampled_from([1, 2, 3, 4, 5, 6, 7]),
    hw=st.sampled_from([1, 2]),
)
def test_matches_dense_anywhere_within_the_bound(r, angle, knot, hw):
    cfg = FlutterConfig(solver="dense", moving_knots=(knot,), half_width=hw, stability_check="off")
    model = FlutterModel(cfg, compute_lift=False)
    nodes = model.nodes_for(model.xi_star + r * cfg.displacement_bound * np.exp(1j * angle))
    _check_sample(cfg, nodes)


def test_engine_selection():
    assert FlutterConfig().solver == "fast"
    assert isinstance(make_engine(FlutterConfig()), FastEngine)
    assert isinstance(make_engine(FlutterConfig(solver="dense")), DenseEngine)
    assert FastEngine.name == "fast"


def test_rejects_a_contour_of_another_size(paper_config):
    with pytest.raises(ValueError, match="shape"):
        FastEngine(paper_config).evaluate(paper_config.airfoil.nodes[:-1])


# -- the accuracy guard ---------------------------------------------------------------------


def test_large_displacement_is_solved_densely_and_matches(paper_config):
    """Far outside the model's bound (0.45 along the chord, 25 rod lengths,
    next to the lower surface) the capacitance matrix is ill-conditioned
    (cond₁ K about 6e5; an unguarded update is off by about 5e-10 there): the
    update is refused and the engine solves the full system there. Back near
    the undeformed shape the update serves again."""
    model = FlutterModel(paper_config, compute_lift=False)
    fast = FastEngine(paper_config)
    _check_sample(paper_config, model.nodes_for(model.xi_star - 0.45), fast)
    solves = fast.stats.dense_solves
    assert solves >= 1 and fast.stats.refused == solves  # (_check_sample evaluates twice)
    assert "capacitance" in fast.stats.refusal_reasons[0]
    _check_sample(paper_config, model.nodes_for(model.xi_star + 0.003), fast)
    assert fast.stats.last_path == "update"
    assert fast.stats.dense_solves == solves


def test_guard_catches_a_wrong_factorisation(paper_config):
    """Corrupt the stored inverse: a small error is removed by iterative
    refinement, a large one by refusing the update (a dense solve); γ is right
    either way."""
    nodes = _deformed(paper_config, 0.5)
    fast = FastEngine(paper_config)
    fast.B[:, 3] *= 1.0 + 1e-6
    fast._structures.clear()  # the structures hold slices of B
    _check_sample(paper_config, nodes, fast)
    assert fast.stats.refinements >= 1
    assert fast.stats.dense_solves == 0
    fast.B[:] = fast.B * (1.0 + 0.5 * np.random.default_rng(0).random(fast.B.shape))
    fast._structures.clear()
    _check_sample(paper_config, nodes, fast)
    assert fast.stats.dense_solves >= 1
    assert fast.stats.refusal_reasons[-1].startswith("backward error")


def test_unguarded_corruption_would_be_wrong(paper_config):
    """The check above can fail: with the guard switched off the corrupted
    factorisation gives a wrong γ."""
    nodes = _deformed(paper_config, 0.5)
    fast = FastEngine(paper_config, residual_tol=np.inf, capacitance_cond_max=np.inf)
    fast.B[:] = fast.B * (1.0 + 0.5 * np.random.default_rng(0).random(fast.B.shape))
    sd = DenseEngine(paper_config).evaluate(nodes)
    assert _rel(fast.evaluate(nodes).gamma, sd.gamma) > 1e-3


def test_many_changed_nodes_fall_back_to_a_dense_solve(paper_config):
    other = Airfoil.paper_default().nodes.copy()
    other[1:-1] += 1e-4 * np.exp(1j * np.arange(other.size - 2))
    fast = FastEngine(paper_config)
    _check_sample(paper_config, other, fast)
    assert fast.stats.dense_solves >= 1 and fast.stats.updates == 0
    assert fast.stats.dense_potentials >= 1


# -- trajectories ---------------------------------------------------------------------------

# The default displacement bound (the shorter rod's rest length) stops the runs
# at U∞ = 3.5 after about 50 steps (the straight rods have no normal stiffness
# until they stretch) and the two-point run at U∞ = 1 after 1,331 steps (knot 6
# passes its bound); all but the paper run use max_displacement = 0.2.
RUNS = {
    "U1": dict(U_inf=1.0),
    "U3.5": dict(U_inf=3.5, max_displacement=0.2),
    "U1 two points": dict(U_inf=1.0, moving_knots=(2, 6), max_displacement=0.2),
    "U3.5 two points": dict(U_inf=3.5, moving_knots=(2, 6), max_displacement=0.2),
    "U1 half_width 2": dict(U_inf=1.0, half_width=2, max_displacement=0.2),
    "U3.5 half_width 2": dict(U_inf=3.5, half_width=2, max_displacement=0.2),
}


def compare_runs(settings_: dict, steps: int) -> dict:
    """Run the dense and the fast model side by side; return the largest errors.

    ``gamma``: γ of a separate fast engine at the dense run's geometry, relative,
    worst step; ``xi``, ``phi``, ``lift``: the two runs' trajectories.
    """
    cfg = FlutterConfig(**settings_)
    dense = FlutterModel(cfg.replace(solver="dense"))
    fast = FlutterModel(cfg.replace(solver="fast"))
    assert isinstance(fast.engine, FastEngine) and isinstance(dense.engine, DenseEngine)
    probe = FastEngine(cfg)
    gamma_err = 0.0
    rec = {"xi": ([], []), "phi": ([], []), "lift": ([], [])}
    for _ in range(steps):
        sd, sf = dense.step(), fast.step()
        s = probe.evaluate(dense.nodes_for(sd.xi))
        gamma_err = max(gamma_err, _rel(s.gamma, sd.gamma), _scaled(s.phi_nodes, sd.phi_nodes))
        for name, (a, b) in rec.items():
            a.append(getattr(sd, name if name != "phi" else "phi_points"))
            b.append(getattr(sf, name if name != "phi" else "phi_points"))
    out = {"gamma": gamma_err}
    for name, (a, b) in rec.items():
        out[name] = _scaled(np.array(b), np.array(a))
    out["dense_solves"] = fast.engine.stats.dense_solves + probe.stats.dense_solves
    return out


def _assert_agree(err):
    assert err["gamma"] <= GAMMA_RTOL, err
    for name in ("xi", "phi", "lift"):
        assert err[name] <= TRAJ_TOL, err


@pytest.mark.parametrize("run", ["U1", "U3.5 two points", "U1 half_width 2"])
def test_trajectory_matches_dense_300_steps(run):
    _assert_agree(compare_runs(RUNS[run], 300))


@pytest.mark.slow
@pytest.mark.parametrize("run", list(RUNS))
def test_trajectory_matches_dense_2000_steps(run):
    _assert_agree(compare_runs(RUNS[run], 2000))


def test_trajectory_mixing_compiled_and_python_steps_matches_dense():
    """With the stepper's capacitance limit set inside the range the run meets, about
    half of its updates are refused and those steps are taken by the model's exact
    Python path: the run, which mixes the two, is still the dense one."""
    cfg = FlutterConfig(**RUNS["U3.5"])
    dense = FlutterModel(cfg.replace(solver="dense"))
    fast = FlutterModel(cfg.replace(solver="fast"))
    run = fast._runner()
    probe = fast.simulate(0.3)  # the capacitance condition numbers this run meets
    cond = run.stats[0, 1]
    fast.reset()
    run.geo = run.geo._replace(cond_max=0.999 * cond)
    refused_before = fast.engine.stats.refused
    xd, xf, ld, lf = [], [], [], []
    for _ in range(120):
        sd, sf = dense.step(), fast.step()
        xd.append(sd.xi)
        xf.append(sf.xi)
        ld.append(sd.lift)
        lf.append(sf.lift)
    assert len(probe) > 1
    refused = fast.engine.stats.evaluations  # every Python step evaluates the engine once
    assert 10 <= refused <= 110, refused
    assert fast.engine.stats.refused == refused_before  # the engine's own limit accepts them
    assert _scaled(np.array(xf), np.array(xd)) <= TRAJ_TOL
    assert _scaled(np.array(lf), np.array(ld)) <= TRAJ_TOL


def test_runs_repeat_bit_for_bit_after_reset():
    """γ depends on the geometry alone (updates always of the undeformed
    factorisation), even after the engine solved a geometry far away."""
    cfg = FlutterConfig(**RUNS["U3.5"])
    model = FlutterModel(cfg)
    first = model.simulate(1.0)
    model.engine.evaluate(model.nodes_for(model.xi_star - 0.45))
    assert model.engine.stats.dense_solves == 1
    model.reset()
    second = model.simulate(1.0)
    for name in ("xi", "phi", "lift"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))


# -- the compiled engine and stepper against the numpy oracle ---------------------------
#
# tests/oracle holds the numpy fast engine the compiled one replaced. The model's Python
# step on the oracle engine and the compiled stepper do the same arithmetic in other
# orders: each step's results differ by rounding of the size of the terms summed
# (~1e-15 relative for γ and φ, 1e-13 for dφ/dt and L, whose terms are ~Φ/Δt), and the
# difference grows along a run by the flutter instability. Measured over 2,000 steps of
# every run below: at most 3e-12 (scaled as TRAJ_TOL's errors); bound 1e-10.
ORACLE_TOL = 1e-10

ORACLE_RUNS = {
    **RUNS,
    "gauge infinity": dict(U_inf=1.0, phi_gauge="infinity"),
    "bernoulli": dict(U_inf=0.5, pressure="bernoulli", max_displacement=0.2),
    "chord normal, c3": dict(U_inf=1.0, normal="chord", force_scale="c3_chord1", max_displacement=0.2),
}


def compare_oracle(settings_: dict, steps: int) -> dict:
    from oracle.fast import FastEngine as OracleEngine

    cfg = FlutterConfig(**settings_)
    compiled = FlutterModel(cfg)
    oracle = FlutterModel(cfg)
    oracle.engine = OracleEngine(cfg)
    oracle.reset()
    assert compiled.compiled and not oracle.compiled
    a = compiled.simulate(steps * cfg.dt)
    b = oracle.simulate(steps * cfg.dt)
    assert len(a) == len(b) == steps + 1
    return {name: _scaled(getattr(a, name), getattr(b, name)) for name in ("xi", "v", "phi", "dphi_dt", "lift")}


@pytest.mark.parametrize("run", ["U1", "U3.5 two points", "U1 half_width 2", "gauge infinity", "bernoulli"])
def test_compiled_trajectory_equals_oracle_300_steps(run):
    err = compare_oracle(ORACLE_RUNS[run], 300)
    assert max(err.values()) <= ORACLE_TOL, err


@pytest.mark.slow
@pytest.mark.parametrize("run", list(ORACLE_RUNS))
def test_compiled_trajectory_equals_oracle_2000_steps(run):
    err = compare_oracle(ORACLE_RUNS[run], 2000)
    assert max(err.values()) <= ORACLE_TOL, err


def test_compiled_kernels_ran():
    """The compiled stepper and engine kernels actually ran (numba compiled them): not a
    silent Python fallback."""
    from flutter_env._numba import compiled_signatures
    from flutter_env.aero import lowrank_potential, lowrank_update
    from flutter_env.models.quasi_steady import stepper

    m = FlutterModel(FlutterConfig())
    m.simulate(0.05)
    m.engine.evaluate(_deformed(m.config, 0.3))
    assert compiled_signatures(stepper.advance)
    assert compiled_signatures(lowrank_update._solve_update_kernel)
    assert compiled_signatures(lowrank_potential._potential_change_kernel)
