"""The morphing trailing-edge segment (fsi.actuator): its mesh, its definition by
chord fraction, and the two-point segment on the typical section, compiled path
against the dense reference."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.geometry import Airfoil, GeometryError
from flutter_env.models import FlutterConfig, FlutterModel
from flutter_env.models.unsteady import fast as uf
from flutter_env.structure import SectionParameters, TrailingEdgeSegment, segment_airfoil, segment_stations

from rounding import EPS


@pytest.mark.parametrize("n_panels", [60, 120, 480])
@pytest.mark.parametrize("span,half_width", [((0.85, 1.0), 3), ((0.8, 0.9), 2), ((0.9, 1.0), 1)])
def test_stations_hold_a_uniform_patch_over_the_span(n_panels, span, half_width):
    seg = TrailingEdgeSegment(span=span, half_width=half_width)
    xs = segment_stations(n_panels, seg)
    assert xs[0] == 0.0 and xs[-1] == 1.0 and np.all(np.diff(xs) > 0)
    i1 = int(np.argmin(np.abs(xs - span[0])))
    patch = xs[i1 : i1 + 2 * half_width + 1]
    h = (span[1] - span[0]) / (2 * half_width)
    np.testing.assert_allclose(np.diff(patch), h, rtol=1e-12)
    np.testing.assert_allclose(patch[[0, -1]], span, atol=1e-15)
    # no other station inside the patch or closer than half a patch panel to it
    outside = np.concatenate([xs[:i1], xs[i1 + 2 * half_width + 1 :]])
    assert np.all((outside < span[0] - 0.5 * h) | (outside > span[1] + 0.5 * h))


def test_segment_is_the_chord_fraction_whatever_the_panel_count():
    for n in (60, 120, 240):
        af, moving = segment_airfoil(n_panels=n)
        z = af.nodes
        assert len(moving) == 2
        for d in moving:
            # the point in the middle of the span, its rod ends at x/c = 0.85 and 1 (chord 2)
            np.testing.assert_allclose(z[d].real, 1.85, atol=1e-12)
            np.testing.assert_allclose([z[d - 3].real, z[d + 3].real], sorted([1.7, 2.0])[:: 1 if d > 50 else -1])
        lower, upper = moving
        assert z[lower].imag < 0 < z[upper].imag
        # the rear rod ends are the trailing edge (node 0 and node n)
        assert {lower - 3, upper + 3} == {0, z.size - 1}


def test_naca_stations_match_the_cosine_default():
    half = 60
    beta = np.linspace(0.0, np.pi, half + 1)
    a = Airfoil.naca4("2412", n_panels=2 * half, chord=2.0)
    b = Airfoil.naca4("2412", chord=2.0, stations=0.5 * (1 - np.cos(beta)))
    np.testing.assert_allclose(a.nodes, b.nodes, rtol=0, atol=4 * EPS)


@pytest.mark.parametrize(
    "kw,match",
    [
        (dict(span=(0.9, 0.85)), "x2 - x1"),
        (dict(span=(0.0, 1.0)), "span"),
        (dict(span=(0.5, 1.2)), "span"),
        (dict(span=0.9), "pair"),
        (dict(surfaces=("upper", "upper")), "surfaces"),
        (dict(surfaces=("top",)), "surfaces"),
        (dict(half_width=0), "half_width"),
    ],
)
def test_segment_rejects_bad_definitions(kw, match):
    with pytest.raises(ValueError, match=match):
        TrailingEdgeSegment(**kw)


@pytest.mark.parametrize(
    "stations,n_panels",
    [([0.0, 0.5, 1.0], None), ([0.0, 0.6, 0.5, 0.9, 1.0], None), ([0.1, 0.4, 0.6, 1.0], None), ([0, 0.3, 0.6, 1], 10)],
)
def test_naca_rejects_bad_stations(stations, n_panels):
    with pytest.raises(GeometryError):
        Airfoil.naca4("0012", n_panels=n_panels, stations=stations)


def _section_config(**kw):
    af, moving = segment_airfoil(n_panels=60)
    base = dict(
        airfoil=af,
        moving_nodes=moving,
        half_width=3,
        aero="unsteady",
        structure="typical_section",
        section=SectionParameters.lee_price_wong(beta_alpha=40.0, alpha0=np.radians(3.0)),
        U_star=7.0,
        U_inf=1.0,
        dt=0.1,
        E=0.5,
        mass=5.0,
        pretension=0.75,
    )
    base.update(kw)
    return FlutterConfig(**base)


def test_two_point_trailing_edge_segment_compiled_equals_dense():
    """Both surfaces' points, rods ending at the trailing edge: the compiled path's
    low-rank updates (rank up to half the unknowns) against the dense step."""
    steps = 150
    fast = FlutterModel(_section_config())
    dense = FlutterModel(_section_config(solver="dense"))
    assert fast.compiled and not dense.compiled
    for m in (fast, dense):
        m.reset(perturbation=0.002, section_state=(0.0, np.radians(3.0) + 0.03, 0.0, 0.0))
    force = np.array([-0.05j, -0.05j])
    a = fast.advance(steps, damping=0.2, force=force)
    b = dense.advance(steps, damping=0.2, force=force)
    assert a.status == b.status == "ok"
    # the compiled path took every step itself (no refused update handed to the dense step)
    probe = FlutterModel(_section_config())
    probe.reset(perturbation=0.002, section_state=(0.0, np.radians(3.0) + 0.03, 0.0, 0.0))
    run = uf.UnsteadyRun(probe, 1)
    run.load(0, probe)
    run.damping[0], run.force[0] = 0.2, force
    run.run(steps, np.ones(1, dtype=bool))
    assert int(run.status[0]) == uf.STATUS_OK and int(run.n_done[0]) == steps
    tol = 10 * EPS * steps
    z = dense.base_nodes
    phi = np.abs(dense.flow.state.phi_hist[0]).max()
    S = float(dense.config.rho * np.abs(np.diff(z)).sum() * (4 * phi / dense.config.dt + dense.config.U_inf**2))
    assert np.max(np.abs(a.lift - b.lift)) <= tol * S
    assert np.max(np.abs(a.xi - b.xi)) <= tol * np.abs(b.xi).max()
    assert np.max(np.abs(a.q - b.q)) <= tol * (1 + np.abs(b.q).max())
    assert np.ptp(b.q[:, 1]) > 1e-3 and np.ptp(np.abs(b.xi - dense.xi_star)) > 1e-4


@pytest.mark.parametrize("f", [-0.1j, 0.05 + 0.08j])
def test_actuator_is_internal_to_the_section(f):
    """The actuator pushes the point and, equally and oppositely, the section: at the static
    equilibrium with a held commanded force the springs carry the whole airfoil's
    aerodynamic force and moment, whatever the force (an unreacted force would add to them)."""
    model = FlutterModel(_section_config())
    eq = model.equilibrium(force=f, full=True)
    assert np.max(np.abs(eq.displacement)) > 0.005  # the force moved the segment
    # one step from the equilibrium (a fixed point of the step): the stepper's own loads
    model.set_state_vector(eq.state)
    model.advance(1, force=f)
    st = model.state
    spring = model._elastic(st.q)  # (k_h h, k_α F(α)): plunge down, pitch nose up
    scale = abs(st.lift) + abs(f) * 2
    assert abs(spring[0] + st.lift) <= 1e-10 * scale
    assert abs(spring[1] - st.moment) <= 1e-10 * scale


def test_rigid_airfoil_on_the_unsteady_flow_is_at_its_angle_of_attack():
    """structure="segment" with alpha != 0: the start, the step and the static equilibrium
    all see the angle (the lift is the steady lift of the airfoil at that angle, and odd in it)."""
    af, moving = segment_airfoil(n_panels=60)
    lifts = {}
    for alpha in (0.05, -0.05):
        cfg = FlutterConfig(
            airfoil=af, moving_nodes=moving, half_width=3, aero="unsteady", alpha=alpha, dt=0.1, E=0.5, mass=5.0,
            pretension=0.75,
        )  # fmt: skip
        model = FlutterModel(cfg)
        L0 = model.steady_lift
        assert abs(L0) > 0.25
        model.reset()
        res = model.advance(20, damping=2.0)
        eq = model.equilibrium(full=True)
        model.set_state_vector(eq.state)
        model.advance(1)
        for value in (res.lift[-1], model.state.lift):
            assert abs(value - L0) <= 0.02 * abs(L0)
        lifts[alpha] = model.state.lift
    assert abs(lifts[0.05] + lifts[-0.05]) <= 1e-10 * abs(lifts[0.05])
