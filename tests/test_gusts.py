"""The unsteady flow in a vertical gust (flutter_env.aero.inflow.Gust): the profiles, the
compiled path against the dense reference, the symmetries and the linearity of the
response, Küssner's and Sears's functions, the thickness limit, and the typical section
against the linear Theodorsen-Sears model."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_unsteady_model import config, lift_term_size, rounding, start

from flutter_env.aero import FlowError, Kinematics, UnsteadyConfig, UnsteadyFlow
from flutter_env.aero.inflow import Gust, gust_velocity, panel_gust
from flutter_env.analysis.gust_loads import kussner_lift, sears_run, section_gust_run
from flutter_env.geometry import thin_section
from flutter_env.models import ConfigError, FlutterConfig, FlutterModel
from flutter_env.structure import SectionParameters
from flutter_env.theory import kussner_function, sears_function
from flutter_env.theory.gusts import section_gust_response

from rounding import EPS

# -- the profiles -----------------------------------------------------------------------


def test_the_profiles_are_frozen_fields_convected_at_the_free_stream():
    rng = np.random.default_rng(3)
    gusts = [
        Gust.step(0.1, x_ref=0.3, t0=1.0),
        Gust.sine(0.05, 0.4, x_ref=1.0, t0=0.5),
        Gust.one_minus_cosine(0.02, 3.0, x_ref=0.0, t0=2.0),
        Gust.sampled(rng.standard_normal(50), 0.2, origin=-1.0, x_ref=0.0, t0=0.0),
    ]
    X = np.linspace(-3.0, 5.0, 41)
    for g in gusts:
        for U in (1.0, 2.5):
            # w(X + U τ, t + τ) = w(X, t): the pattern moves downstream at U
            a = gust_velocity(g, X, 3.0, U)
            b = gust_velocity(g, X + U * 0.7, 3.7, U)
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * max(1.0, np.abs(a).max()))


def test_the_profiles_values():
    U = 1.0
    step = Gust.step(0.1, x_ref=0.0, t0=0.0)
    # the front at X = U t: behind it (X < U t) the gust, ahead of it nothing
    assert gust_velocity(step, np.array([0.49, 0.51]), 0.5, U).tolist() == [0.1, 0.0]
    sine = Gust.sine(0.05, 0.4, semichord=1.0, x_ref=1.0)
    t = np.linspace(0, 20, 7)
    np.testing.assert_allclose([gust_velocity(sine, [1.0], x, U)[0] for x in t], 0.05 * np.cos(0.4 * t), atol=1e-15)
    omc = Gust.one_minus_cosine(0.02, 3.0)
    d = np.array([-0.1, 0.0, 1.5, 3.0, 6.0, 6.1])  # d = U t - X at t = 0: X = -d
    np.testing.assert_allclose(gust_velocity(omc, -d, 0.0, U), [0.0, 0.0, 0.01, 0.02, 0.0, 0.0], atol=1e-15)
    samples = np.array([1.0, 3.0, -1.0])
    rec = Gust.sampled(samples, 0.5, origin=2.0)
    # d = 2, 2.25, 2.5, 3 → the samples and their midpoint; outside the record 0
    np.testing.assert_allclose(
        gust_velocity(rec, -np.array([1.9, 2.0, 2.25, 2.5, 3.0, 3.1]), 0.0, U), [0, 1, 2, 3, -1, 0], atol=1e-15
    )


def test_the_panel_mean_is_the_integral_of_the_profile_over_the_panel():
    """gust_mean (the wall condition's share of the gust) against a fine midpoint rule."""
    rng = np.random.default_rng(7)
    gusts = [
        Gust.step(0.1, x_ref=0.3, t0=1.0),
        Gust.sine(0.05, 2.0, x_ref=1.0, t0=0.5),
        Gust.one_minus_cosine(0.02, 0.4, x_ref=0.0, t0=0.6),
        Gust.sampled(rng.standard_normal(30), 0.05, origin=-0.3, x_ref=0.0, t0=0.0),
    ]
    m = 20_000
    for g in gusts:
        for Xa, Xb in ((0.1, 0.35), (0.8, 0.2), (-0.4, 1.7), (1.2, 1.2 + 1e-14), (5.0, 6.0)):
            x = Xa + (Xb - Xa) * (np.arange(m) + 0.5) / m
            quadrature = gust_velocity(g, x, 1.3, 1.0).mean()
            mean = panel_gust(g, np.array([Xa, Xb]), 1.3, 1.0)[0]
            # the midpoint rule is O(1/m) at a kink or a jump of the profile inside the panel
            assert mean == pytest.approx(
                quadrature, abs=2e-4 * abs(g.amplitude) * max(1.0, np.abs(g.samples).max(initial=0))
            )


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Gust("gusty"), "gust kind must be one of"),
        (lambda: Gust.step(math.nan), "gust amplitude must be finite"),
        (lambda: Gust.sine(0.1, 0.0), "k must be positive"),
        (lambda: Gust.one_minus_cosine(0.1, -1.0), "the gradient distance H > 0"),
        (lambda: Gust.sampled([1.0, math.nan], 0.1), "finite numbers"),
        (lambda: Gust.sampled([1.0], 0.1), "at least 2 samples"),
        (lambda: Gust.sampled([1.0, 2.0], 0.0), "spacing > 0"),
        (lambda: Gust.sampled(np.ones((2, 2)), 0.1), "1-D array"),
    ],
)
def test_bad_gusts_are_refused(make, message):
    with pytest.raises(FlowError, match=message):
        make()


def test_the_configuration_refuses_a_gust_the_model_cannot_fly_through():
    with pytest.raises(ConfigError, match="quasi-steady model has no wake and no gust response"):
        FlutterConfig(gust=Gust.step(0.01))
    with pytest.raises(ConfigError, match="gust must be a flutter_env.aero.inflow.Gust"):
        FlutterConfig(aero="unsteady", gust="dryden")
    with pytest.raises(FlowError, match="gust must be"):
        UnsteadyFlow(thin_section(2, 40), UnsteadyConfig(), gust=0.1)


# -- the compiled path against the dense reference --------------------------------------

GUSTS = {
    "step": Gust.step(0.05, x_ref=0.0, t0=0.3),
    "sine": Gust.sine(0.03, 0.4, t0=0.1),
    "one_minus_cosine": Gust.one_minus_cosine(0.05, 3.0, x_ref=-0.5),
    "sampled": Gust.sampled(0.03 * np.random.default_rng(1).standard_normal(400), 0.02, origin=-2.0),
}


@pytest.mark.parametrize("kind", list(GUSTS))
@pytest.mark.parametrize("section", [False, True], ids=["segment", "typical_section"])
def test_compiled_path_equals_dense_reference_in_a_gust(kind, section):
    steps = 300
    g = GUSTS[kind]
    fast = FlutterModel(config(section, gust=g))
    dense = FlutterModel(config(section, solver="dense", gust=g))
    still = FlutterModel(config(section))
    assert fast.compiled and not dense.compiled
    for m in (fast, dense, still):
        start(m, section)
    a = fast.advance(steps, damping=0.1, force=0.01)
    b = dense.advance(steps, damping=0.1, force=0.01)
    c = still.advance(steps, damping=0.1, force=0.01)
    assert a.status == b.status == "ok" and a.n_done == b.n_done == steps
    S = lift_term_size(dense)
    tol = rounding(steps)
    assert np.max(np.abs(a.lift - b.lift)) <= tol * S
    assert np.max(np.abs(a.xi - b.xi)) <= tol * np.abs(b.xi).max()
    assert np.max(np.abs(a.q - b.q)) <= tol * (1.0 + np.abs(b.q).max())
    # the gust changes the run by far more than the rounding the comparison allows
    assert np.max(np.abs(b.lift - c.lift)) > 1e4 * tol * S


def test_before_the_gust_arrives_the_compiled_run_is_the_still_air_run_to_the_last_bit():
    late = Gust.one_minus_cosine(0.05, 3.0, x_ref=0.0, t0=4.0)  # the front at the leading edge at t = 4
    a = FlutterModel(config(True, gust=late))
    b = FlutterModel(config(True))
    for m in (a, b):
        start(m, True)
    ra = a.advance(400, damping=0.1, force=0.01)
    rb = b.advance(400, damping=0.1, force=0.01)
    first = int(round(4.0 / a.config.dt))  # steps up to t = 4: no air has moved yet
    np.testing.assert_array_equal(ra.lift[:first], rb.lift[:first])
    np.testing.assert_array_equal(ra.q[:first], rb.q[:first])
    assert np.max(np.abs(ra.lift[first + 5 :] - rb.lift[first + 5 :])) > 1e-3


def test_a_model_keeps_its_gust_through_reset_and_takes_a_new_one():
    m = FlutterModel(config(True))
    g = GUSTS["sine"]
    m.gust = g
    start(m, True)
    assert m.flow.gust is g
    r1 = m.advance(50, damping=0.1, force=0.01)
    m2 = FlutterModel(config(True, gust=g))
    start(m2, True)
    r2 = m2.advance(50, damping=0.1, force=0.01)
    np.testing.assert_array_equal(r1.lift, r2.lift)
    with pytest.raises(ConfigError, match="gust must be"):
        m.gust = "sine"


# -- the physics of the response --------------------------------------------------------


def _rigid_run(gust, steps=80, n=60):
    cfg = UnsteadyConfig(dt=0.05, z_ref=0.5, wake_slots=steps + 10, semichord=1.0)
    flow = UnsteadyFlow(thin_section(4, n), cfg, Kinematics(), start="steady", gust=gust)
    out = [flow.step(Kinematics()) for _ in range(steps)]
    return np.array([s.lift for s in out]), np.array([s.moment for s in out]), flow


def test_a_symmetric_section_in_opposite_gusts_has_opposite_lift_and_moment():
    """Mirror symmetry (y → −y) of a symmetric section at α = 0: w_g → −w_g flips the loads."""
    up = Gust.one_minus_cosine(0.02, 1.5, x_ref=0.0)
    down = up.replace(amplitude=-0.02)
    L1, M1, flow = _rigid_run(up)
    L2, M2, _ = _rigid_run(down)
    phi = np.abs(flow.state.phi_hist[0]).max()
    size = np.abs(np.diff(flow.base)).sum() * (4.0 * phi / flow.config.dt + 1.0)  # the lift's terms
    assert np.max(np.abs(L1 + L2)) <= 100 * EPS * size
    assert np.max(np.abs(M1 + M2)) <= 100 * EPS * size
    assert np.abs(L1).max() > 1e-3


def test_the_response_is_linear_in_a_small_gust():
    """L(2w) − 2 L(w) is second order: the pressure's w² and the wall's w·∇φ' terms."""
    g = Gust.sine(0.005, 0.5, x_ref=1.0)
    L1, _, _ = _rigid_run(g)
    L2, _, _ = _rigid_run(g.replace(amplitude=0.01))
    L4, _, _ = _rigid_run(g.replace(amplitude=0.02))
    d1 = np.abs(L2 - 2 * L1).max()
    d2 = np.abs(L4 - 2 * L2).max()
    assert d1 < 1e-3 * np.abs(L2).max()
    assert d2 == pytest.approx(4 * d1, rel=0.05)  # the defect scales as w²


def test_kussner_lift_approaches_the_exact_function():
    s = (4.0, 10.0, 20.0)
    panel = kussner_lift(thin_section(2, 120), s, ds=0.05)
    error = panel / kussner_function(np.array(s)) - 1
    # measured -0.99, -0.41, -0.17 %: the thin section's error shrinks as the lift settles
    assert np.all(np.abs(error) < 0.015)
    assert abs(error[0]) > abs(error[1]) > abs(error[2])


def test_sears_function_of_a_thin_section():
    r = sears_run(thin_section(2, 120), 0.5, ds=0.05, cycles=3)
    S = complex(sears_function(0.5))
    assert abs(abs(r.S) / abs(S) - 1) < 0.03
    assert abs(math.degrees(np.angle(r.S / S))) < 3.0


def test_sears_function_is_recovered_as_the_thickness_vanishes():
    """The panel's |S| error at k = 1 is linear in thickness (1 %, 2 %: -1.4 %, -2.9 %);
    its extrapolation to zero thickness is Sears's value."""
    k = 1.0
    S = abs(complex(sears_function(k)))
    e1, e2 = (abs(sears_run(thin_section(t, 120), k, ds=0.05, cycles=3).S) / S - 1 for t in (1, 2))
    assert e2 < e1 < 0
    assert abs(2 * e1 - e2) < 0.005


def test_the_linear_section_model_has_the_static_aeroelastic_limit():
    """k → 0: the gust is a steady angle w0/U; the section takes its static deflection
    under K q = (−L, M_ea), L = 2πρU²b(α + w0/U), M_ea = b(a + ½) L."""
    p = SectionParameters.textbook()  # a = -0.2: the gust's lift (at the quarter chord) pitches it
    U_star = 1.5  # below its static divergence (k_α > b(a + ½)·2πρU²b)
    r = section_gust_response(p, U_star, 1e-6)
    b = rho = U = 1.0
    K = p.stiffness_matrix(b, rho, U / (b * U_star))
    q_slope = 2 * math.pi * rho * U**2 * b
    # k_h h = −q_slope (α + 1);  k_α α = b(a + ½) q_slope (α + 1)
    e = b * (p.a + 0.5) * q_slope
    assert K[1, 1] > e
    alpha = e / (K[1, 1] - e)
    h = -q_slope * (alpha + 1) / K[0, 0]
    assert abs(alpha) > 0.1
    assert r.pitch == pytest.approx(alpha, rel=1e-4)
    assert r.plunge == pytest.approx(h, rel=1e-4)


@pytest.mark.slow
def test_the_panel_section_in_a_gust_follows_the_linear_theodorsen_sears_model():
    """LPW on linear springs at U* = 0.7 × Theodorsen's U_F, k = 0.35 (between its modes):
    measured +0.25 % (plunge) and +0.23 % (pitch) in amplitude."""
    p = SectionParameters.lee_price_wong()
    r = section_gust_run(p, 0.7 * 6.2566, 0.35, airfoil=thin_section(2, 80), dt=0.05, settle=600)
    assert abs(abs(r.plunge) / abs(r.theory.plunge) - 1) < 0.05
    assert abs(abs(r.pitch) / abs(r.theory.pitch) - 1) < 0.05
