"""The transpiration fidelity of the unsteady model (flutter_env.models.unsteady.transpiration):
its compiled kernel against its dense step, its agreement with the exact (moved-panel) path
in the limits where first order must hold, its range check, and the envs' keyword."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import flutter_env  # noqa: F401
from flutter_env.aero.contour import FlowError
from flutter_env.aero.inflow import Gust
from flutter_env.aero.unsteady import Kinematics
from flutter_env.envs.v1.config import v1_config
from flutter_env.models import ConfigError, FlutterConfig, FlutterModel
from flutter_env.models.unsteady import fast as uf
from flutter_env.models.unsteady.transpiration import MAX_ROTATION, moved_panels, panel_rotations
from flutter_env.structure import TrailingEdgeSegment, segment_airfoil

EPS = float(np.finfo(float).eps)


def _fixed(naca="0012", fidelity="transpiration", half_width=3):
    """The v1 segment on the airfoil held at 3° (no section motion): the flow's own response."""
    seg = TrailingEdgeSegment(half_width=half_width)
    base = v1_config(segment=seg)
    af, moving = segment_airfoil(naca, chord=2.0, n_panels=120, segment=seg)
    return base.replace(
        airfoil=af,
        moving_nodes=moving,
        structure="segment",
        section=None,
        U_star=None,
        alpha=0.05236,
        fidelity=fidelity,
    )


def _lift_scale(model):
    """The size of the terms the pressure integral sums: ρ Σ ℓ (4|φ|/Δt + U²) (tests/rounding.py)."""
    z = model.base_nodes
    phi = np.abs(model.flow.state.phi_hist[0]).max()
    return float(model.config.rho * np.abs(np.diff(z)).sum() * (4 * phi / model.config.dt + model.config.U_inf**2))


@pytest.mark.parametrize("gust", [None, Gust.sine(0.02, 0.3)])
def test_compiled_transpiration_equals_its_dense_step(gust):
    """The compiled kernel and the numpy step (UnsteadyFlow.step with panel_rotation) of the
    same first-order model: the same arithmetic in another order, so equal to rounding."""
    steps = 150
    cfg = v1_config(fidelity="transpiration", gust=gust)
    a, b = FlutterModel(cfg), FlutterModel(cfg)
    for m in (a, b):
        m.reset(perturbation=0.002, section_state=(0.0, np.radians(3.0) + 0.03, 0.0, 0.0))
    assert a.compiled
    force = np.full(a.k, -0.1j)
    ra = a.advance(steps, damping=0.5, force=force)
    rb = b.advance_dense(steps, damping=0.5, force=force)
    assert ra.status == rb.status == "ok"
    tol = 10 * EPS * steps
    assert np.max(np.abs(ra.lift - rb.lift)) <= tol * _lift_scale(b)
    # the points' positions are O(1); their displacements, what the flow changes, 1e-3
    assert np.max(np.abs(ra.xi - rb.xi)) <= tol * np.abs(rb.xi).max()
    assert np.max(np.abs((ra.xi - a.xi_star) - (rb.xi - b.xi_star))) <= 1e-9 * np.abs(rb.xi - b.xi_star).max()
    assert np.max(np.abs(ra.q - rb.q)) <= tol * (1 + np.abs(rb.q).max())
    # the run keeps b, not γ: handed back to the model, γ = B_u b is the dense step's γ to the
    # conditioning of the solve (κ∞(A_u) times the rounding of b)
    fa, fb = a.flow.state, b.flow.state
    A_u = a._runner().geo.A_u
    kappa = np.linalg.norm(A_u, np.inf) * np.linalg.norm(np.linalg.inv(A_u), np.inf)
    assert np.max(np.abs(fa.gamma - fb.gamma)) <= kappa * tol * np.abs(fb.gamma).max()
    assert abs(fa.circulation - fb.circulation) <= kappa * tol * np.abs(fb.gamma).max()
    assert np.max(np.abs(fa.wake_G - fb.wake_G)) <= kappa * tol * np.abs(fb.gamma).max()
    assert np.max(np.abs(fa.phi_hist[0] - fb.phi_hist[0])) <= tol * _lift_scale(b)
    # the contour never moved: the flow state keeps the undeformed nodes
    np.testing.assert_array_equal(b.flow.state.nodes, b.base_nodes)
    assert np.ptp(rb.q[:, 1]) > 1e-3 and np.abs(rb.xi - b.xi_star).max() > 1e-3


def _static_authority(cfg, F, form="first_order"):
    """ΔC_L of a held push F per point (-y), each fidelity against its own F = 0 (the aerodynamic
    load alone deflects the segment a little)."""
    out = []
    for f in (0.0, F):
        m = FlutterModel(cfg)
        m.transpiration_form = form
        r = m.advance(600, force=np.full(m.k, -1j * f), damping=np.full(m.k, 10.0))
        assert r.status == "ok"
        out.append(r.lift[-50:].mean())
    return out[1] - out[0]


def test_turned_normals_alone_miss_the_surface_speed_by_the_thickness():
    """The turned normals alone meet the onset's tangential velocity where the displaced wall
    meets the fluid's surface speed, about 15 % below U∞ near NACA 0012's trailing edge: an
    error of the authority proportional to the thickness (NACA 0004: a third of it)."""
    err = {}
    for naca in ("0004", "0012"):
        exact = _static_authority(_fixed(naca, "exact"), 0.016)
        err[naca] = _static_authority(_fixed(naca), 0.016, form="turned_normal") / exact - 1.0
    assert 0.1 < err["0012"] < 0.2
    assert 2.5 < err["0012"] / err["0004"] < 3.5


def test_first_order_transpiration_converges_to_the_exact_engine():
    """With the transpiration velocity d(U_t δn)/ds the error left is the discretisation on the
    segment's patch: 0.4 of the turned normals' on the v1 patch (below half), and it shrinks when the
    patch is refined (half_width 3 -> 6), while the exact engine itself moves by under 1 %."""
    exact3 = _static_authority(_fixed("0012", "exact"), 0.016)
    exact6 = _static_authority(_fixed("0012", "exact", half_width=6), 0.016)
    err3 = _static_authority(_fixed("0012"), 0.016) / exact3 - 1.0
    err6 = _static_authority(_fixed("0012", half_width=6), 0.016) / exact6 - 1.0
    naive3 = _static_authority(_fixed("0012"), 0.016, form="turned_normal") / exact3 - 1.0
    assert abs(exact6 / exact3 - 1.0) < 0.01
    assert 0.0 < err3 < 0.5 * naive3
    assert 0.0 < err6 < 0.75 * err3


def test_panel_rotation_beyond_the_range_stops_with_a_message():
    """A deformation beyond the first-order range is an error naming the limit and pointing at
    the exact engine, in the dense step, the compiled run and the env alike."""
    cfg = _fixed("0012", "transpiration")
    for dense in (False, True):
        m = FlutterModel(cfg)
        force = np.full(m.k, -1.0j)
        r = m.advance_dense(300, force=force) if dense else m.advance(300, force=force)
        assert r.status == "failed" and r.reason == "transpiration_range"
        assert "MAX_ROTATION" in r.message and 'fidelity="exact"' in r.message
        rot = panel_rotations(m.base_nodes, m.nodes_for(m.state.xi))
        assert np.abs(rot).max() <= MAX_ROTATION  # the state kept is the last within range
    env = gym.make("AirfoilFlutterForcing-v1", fidelity="transpiration", F_max=1.0, observation_limit=1e3)
    env.reset(seed=0)
    for _ in range(50):
        _, _, term, _, info = env.step(np.array([1.0], dtype=np.float32))
        if term:
            break
    assert term and info["termination_reason"] == "transpiration_range"
    assert "fidelity=" in info["termination_message"]


def test_moved_panels_are_those_the_points_touch():
    m = FlutterModel(v1_config(fidelity="transpiration"))
    R = moved_panels(m)
    z = m.nodes_for(m.xi_star + 0.01)
    turned = np.flatnonzero(np.abs(panel_rotations(m.base_nodes, z)) > 1e-12)
    assert set(turned) == set(R)
    assert np.all(np.diff(R) > 0)


def test_panel_helpers_are_the_dense_flows_forms():
    """The transpiration engine's precomputed forms: the paper constant as a linear form in γ,
    the node-potential matrix as the fast engine's, node normals outward."""
    from flutter_env.aero.kernels import paper_constant
    from flutter_env.aero.panel import node_potential_matrix, paper_constant_weights, solve
    from flutter_env.geometry import Airfoil
    from flutter_env.models.unsteady.transpiration import node_normals

    af = Airfoil.naca4("0012", n_panels=60, chord=2.0)
    z = np.asarray(af.nodes, dtype=complex)
    g = np.random.default_rng(0).normal(size=z.size)
    w = paper_constant_weights(z)
    assert abs(w @ g - paper_constant(z, g).real) <= 1e-13 * np.abs(w).sum() * np.abs(g).max()
    sol = solve(z, 1.0, 0.1)
    phi_sheet = node_potential_matrix(z) @ sol.gamma
    phi_fs = (np.exp(-0.1j) * z).real
    from flutter_env.aero.panel import node_potential

    np.testing.assert_allclose(phi_fs + phi_sheet, node_potential(z, sol.gamma, 1.0, 0.1), rtol=0, atol=1e-12)
    nn = node_normals(z)
    assert np.all(((nn[1:-1] * np.conj(z[1:-1] - z.mean())).real) > 0)  # outward on a convex-ish section


def test_fidelity_is_checked():
    with pytest.raises(ConfigError, match="fidelity must be one of"):
        v1_config(fidelity="first_order")
    with pytest.raises(ConfigError, match='needs aero="unsteady"'):
        FlutterConfig(fidelity="transpiration")
    with pytest.raises(ValueError, match="fidelity"):
        gym.make("AirfoilFlutter-v1", fidelity="fast")
    with pytest.raises(ValueError, match="the env's own argument"):
        gym.make("AirfoilFlutter-v1", model_options={"fidelity": "transpiration"})
    with pytest.raises(ConfigError, match='needs wake="body"'):
        v1_config(fidelity="transpiration", wake="inertial")
    m = FlutterModel(v1_config(fidelity="transpiration"))
    with pytest.raises(ValueError, match="transpiration_form must be"):
        m.transpiration_form = "first order"
    with pytest.raises(ValueError, match="belongs to"):
        FlutterModel(v1_config()).transpiration_form = "turned_normal"
    with pytest.raises(FlowError, match="node_offset must be"):
        m.flow.step(Kinematics(), node_offset=np.zeros(m.base_nodes.size))
    # the v1 ids keep the exact path (their agents and recorded evaluations)
    assert gym.make("AirfoilFlutterForcing-v1").unwrapped.config.fidelity == "exact"


def test_vector_env_equals_single_envs_on_transpiration():
    N, steps = 3, 10
    kw = {"fidelity": "transpiration", "gust": "von_karman"}
    venv = gym.make_vec("AirfoilFlutterForcing-v1", num_envs=N, vectorization_mode="vector_entry_point", **kw)
    singles = [gym.make("AirfoilFlutterForcing-v1", **kw) for _ in range(N)]
    obs_v, _ = venv.reset(seed=3)
    obs_s = [e.reset(seed=3 + j)[0] for j, e in enumerate(singles)]
    np.testing.assert_array_equal(obs_v, np.array(obs_s))
    rng = np.random.default_rng(1)
    for _ in range(steps):
        a = (0.5 * rng.uniform(-1, 1, size=(N, 1))).astype(np.float32)
        ov, rv, tv, _, iv = venv.step(a)
        for j, e in enumerate(singles):
            o, r, t, _, info = e.step(a[j])
            np.testing.assert_allclose(ov[j], o, rtol=0, atol=1e-6)
            assert abs(rv[j] - r) <= 1e-12 * max(1.0, abs(info["lift"]))
            assert tv[j] == t
    venv.close()
    assert venv.unwrapped.batch.run.kernel is uf.advance_transpiration


_LOADED_FAMILIES = r"""
import json, sys, gymnasium as gym, numpy as np
import flutter_env
from flutter_env.models.quasi_steady import stepper
from flutter_env.models.unsteady import kernel, kernel_transpiration
env = gym.make(sys.argv[1], **json.loads(sys.argv[2]))
env.reset(seed=0)
env.step(env.action_space.sample())
print(json.dumps({"quasi_steady": len(stepper.advance.signatures), "exact": len(kernel.advance_unsteady.signatures),
                  "transpiration": len(kernel_transpiration.advance_transpiration.signatures)}))
"""


@pytest.mark.parametrize(
    "env_id, kwargs, loaded",
    [
        (
            "AirfoilFlutterForcing-v1",
            {"fidelity": "transpiration"},
            {"quasi_steady": 0, "exact": 0, "transpiration": 1},
        ),
        ("AirfoilFlutterForcing-v1", {}, dict(quasi_steady=0, exact=1, transpiration=0)),
        ("AirfoilFlutter-v0", {}, dict(quasi_steady=1, exact=0, transpiration=0)),
    ],
)
def test_an_env_loads_only_its_kernel_family(env_id, kwargs, loaded):
    """Cold start: an env compiles (or loads from the cache) its own model family's stepper
    only: the transpiration env neither the exact unsteady kernel nor the quasi-steady
    stepper, the exact v1 env not the quasi-steady stepper, v0 no unsteady kernel."""
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    p = subprocess.run(
        [sys.executable, "-c", _LOADED_FAMILIES, env_id, json.dumps(kwargs)],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert json.loads(p.stdout.strip().splitlines()[-1]) == loaded


def test_a_non_finite_state_is_reported_as_such():
    """A non-finite point is STATUS_NON_FINITE in the compiled run (not the range check's
    status, whose angle would be NaN too), before anything is committed."""
    m = FlutterModel(v1_config(fidelity="transpiration"))
    run = uf.UnsteadyRun(m, 1)
    run.load(0, m)
    run.xi[0, :] = complex(np.nan, 0.0)  # (every moved panel: their turns are NaN)
    run.run(3, np.ones(1, dtype=bool))
    assert int(run.status[0]) == uf.STATUS_NON_FINITE and int(run.n_done[0]) == 0


@pytest.mark.parametrize("fidelity", ["exact", "transpiration"])
def test_an_environment_at_its_own_speed_is_a_run_built_at_that_speed(fidelity):
    """UnsteadyRun.set_speed (the v2 envelope: one batch, each env its own U/U_F) changes only
    the section's springs and damping: an env moved from U/U_F 1.1 to 1.3 steps as a run whose
    configuration is at 1.3 (the same sums in the same order: equal to a few ulps of the terms),
    and its neighbour at 1.1 is a different motion."""
    c11, c13 = v1_config(U_ratio=1.1, fidelity=fidelity), v1_config(U_ratio=1.3, fidelity=fidelity)
    runs = []
    for cfg, n in ((c11, 2), (c13, 1)):
        m = FlutterModel(cfg)
        m.reset(section_state=(0.0, 0.08, 0.0, 0.0))
        run = uf.UnsteadyRun(m, n)
        for e in range(n):
            run.load(e, m)
        runs.append(run)
    mixed, own = runs
    mixed.set_speed(1, c13.U_star)
    np.testing.assert_array_equal(mixed.qdd[1], own.qdd[0])
    mixed.run(100, np.ones(2, dtype=bool))
    own.run(100, np.ones(1, dtype=bool))
    assert (mixed.status == 0).all() and own.status[0] == 0
    scale = np.abs(own.rec_lift[0]).max() + 1.0
    np.testing.assert_allclose(mixed.rec_lift[1, :100], own.rec_lift[0, :100], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(mixed.q[1], own.q[0], rtol=0, atol=1e-13)
    assert abs(mixed.q[0, 1] - mixed.q[1, 1]) > 1e-3  # the speed matters
    with pytest.raises(ValueError, match="U_star"):
        mixed.set_speed(0, float("nan"))
