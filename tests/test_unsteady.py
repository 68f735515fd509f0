"""The unsteady panel method (flutter_env.aero.unsteady) against physics: the
steady fixed point, Kelvin's theorem, the impulse theorem, Wagner's
indicial lift, Theodorsen's function, the typical section's flutter speed,
and its bad-input checks. The long validations (convergence in Δt, n,
thickness and wake length) are scripts/validate_unsteady.py's; the tests
here run at reduced resolution, with tolerances from those measurements."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from flutter_env import Airfoil
from flutter_env.aero import FlowError, Kinematics, UnsteadyConfig, UnsteadyFlow, solve
from flutter_env.aero.unsteady import _centroid
from flutter_env.analysis import harmonic_run, wagner_lift
from flutter_env.theory import theodorsen_function as theodorsen
from flutter_env.theory import wagner_function


@pytest.fixture(scope="module")
def thin():
    return Airfoil.naca4("0004", n_panels=100, chord=2.0)  # b = 1


def test_exact_references():
    assert theodorsen(0.1) == pytest.approx(0.8319 - 0.1723j, abs=1e-4)
    # Wagner against R. T. Jones's approximation (within 1 % of the exact function)
    for s in (1.0, 5.0, 20.0):
        jones = 1 - 0.165 * np.exp(-0.0455 * s) - 0.335 * np.exp(-0.3 * s)
        assert wagner_function(s) == pytest.approx(jones, rel=0.012)


@pytest.mark.parametrize("wake", ["body", "inertial"])
def test_steady_fixed_point_is_the_steady_solution(thin, wake):
    a = np.radians(3.0)
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1, wake=wake), Kinematics(alpha=a), start="steady")
    ref = solve(thin.nodes, 1.0, a)
    for _ in range(5):
        r = flow.step(Kinematics(alpha=a))
        assert np.max(np.abs(r.gamma - ref.gamma)) <= 1e-10 * np.max(np.abs(ref.gamma))
        assert abs(r.shed) <= 1e-12 * abs(ref.circulation)
    # the pressure lift is the steady Kutta-Joukowski lift to the discretisation's accuracy
    assert r.lift == pytest.approx(ref.lift_kutta_joukowski, rel=2e-3)


@pytest.mark.parametrize("wake", ["body", "inertial", "free"])
def test_kelvin_total_circulation_is_conserved(thin, wake):
    cfg = UnsteadyConfig(dt=0.1, wake=wake, wake_slots=30, max_distance=3.0, merge_distance=1.5)
    flow = UnsteadyFlow(thin, cfg, Kinematics(alpha=0.02), start="steady")
    total0 = flow.state.circulation + flow.state.wake_G.sum() + flow.state.G_inf
    for i in range(60):  # long enough for vorticity to leave the wake (into G_∞)
        t = 0.1 * (i + 1)
        flow.step(Kinematics(alpha=0.02 + 0.05 * np.sin(0.8 * t), alpha_dot=0.04 * np.cos(0.8 * t)))
    st = flow.state
    assert st.G_inf != -flow.state.circulation  # something was released or shed
    total = st.circulation + st.wake_G.sum() + st.G_inf
    assert total == pytest.approx(total0, abs=1e-13 * (abs(total0) + 1))


@pytest.mark.parametrize("wake", ["inertial", "body"])
def test_pressure_force_obeys_the_impulse_theorem(thin, wake):
    """F = -dI/dt + ρ A dV_c/dt (UnsteadyFlow.impulse), from rest, pitch and plunge."""
    dt = 0.05
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=dt, z_ref=0.5, wake=wake), Kinematics(), start="rest")

    def kin(t):
        return Kinematics(
            alpha=0.035 * np.sin(0.5 * t),
            alpha_dot=0.0175 * np.cos(0.5 * t),
            h=0.1 * np.sin(0.7 * t),
            h_dot=0.07 * np.cos(0.7 * t),
        )

    F, I = [], []
    for i in range(1, 240):
        r = flow.step(kin(i * dt))
        F.append(r.force)
        I.append(r.impulse)
    F, I = np.array(F), np.array(I)
    z = thin.nodes
    area = -0.5 * np.sum(z.real[:-1] * z.imag[1:] - z.real[1:] * z.imag[:-1])
    zc = _centroid(z)
    t = dt * np.arange(1, 240)
    k = [kin(x) for x in t]
    Vc = np.array([-1j * q.h_dot - 1j * q.alpha_dot * (zc - 0.5) * np.exp(-1j * q.alpha) for q in k])
    F_imp = -(I[2:] - I[:-2]) / (2 * dt) + area * (Vc[2:] - Vc[:-2]) / (2 * dt)
    lift, scale = F[1:-1].imag[40:], np.abs(F.imag).max()
    # measured: 0.6 % of the lift's range for both wakes (the discretisations of the two differ)
    assert np.max(np.abs(lift - F_imp.imag[40:])) <= 0.015 * scale


def test_wagner_indicial_lift_thin_section():
    """NACA 0002 (n = 120, Δs = 0.05): within 2 % of Wagner's function at s ≥ 1
    (measured -1.9 % at s = 1, falling linearly with thickness to about -0.4 %
    extrapolated to zero thickness: scripts/validate_unsteady.py)."""
    s = np.array([1.0, 2.0, 5.0])
    got = wagner_lift(Airfoil.naca4("0002", n_panels=120, chord=2.0), s, ds=0.05)
    np.testing.assert_allclose(got, wagner_function(s), rtol=0.02)


def test_wagner_thickness_trend(thin):
    """The deficit grows with thickness (the section's own steady lift as the reference)."""
    thick = wagner_lift(Airfoil.naca4("0012", n_panels=100, chord=2.0), [2.0], ds=0.1)[0]
    thinner = wagner_lift(thin, [2.0], ds=0.1)[0]
    assert thick < thinner < wagner_function(2.0)


@pytest.mark.parametrize("motion", ["pitch", "plunge"])
def test_theodorsen_function_at_k_half(thin, motion):
    """NACA 0004: within 3 % in magnitude and 2° in phase of Theodorsen's C(0.5)
    (measured -2.4 %, -1.0°; the same for both motions, as the theory has it)."""
    C = harmonic_run(thin, 0.5, motion, cycles=3).circulation
    Ce = theodorsen(0.5)
    assert abs(C) == pytest.approx(abs(Ce), rel=0.03)
    assert np.degrees(abs(np.angle(C) - np.angle(Ce))) <= 2.0


def test_state_copies_and_pickles(thin):
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1), Kinematics(alpha=0.02), start="rest")
    for i in range(5):
        flow.step(Kinematics(alpha=0.02 + 0.01 * i))
    a, b = flow.copy(), pickle.loads(pickle.dumps(flow))
    ra = [a.step(Kinematics(alpha=0.05 + 0.01 * i)).lift for i in range(5)]
    rb = [b.step(Kinematics(alpha=0.05 + 0.01 * i)).lift for i in range(5)]
    rc = [flow.step(Kinematics(alpha=0.05 + 0.01 * i)).lift for i in range(5)]
    assert ra == rb  # the copy and the pickled copy: the same arrays, the same arithmetic
    # the original may differ in the last bits: OpenBLAS picks kernels by the arrays' memory
    # alignment, which a copy does not keep (measured: 8e-15 on lifts of 0.5)
    np.testing.assert_allclose(ra, rc, rtol=0, atol=64 * np.finfo(float).eps * np.max(np.abs(rc)))


def test_bad_input(thin):
    with pytest.raises(FlowError, match="time step too long"):
        UnsteadyFlow(thin, UnsteadyConfig(dt=0.2, U_inf=1.0))
    with pytest.raises(FlowError, match="wake must be one of"):
        UnsteadyConfig(wake="frozen")
    with pytest.raises(FlowError, match="dt must be positive"):
        UnsteadyConfig(dt=-1.0)
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1))
    with pytest.raises(FlowError, match="kinematics.alpha must be finite"):
        flow.step(Kinematics(alpha=np.nan))
    with pytest.raises(FlowError, match="nodes and node_velocity must be finite"):
        z = thin.nodes.copy()
        z[5] = np.inf
        flow.step(Kinematics(), nodes=z)
    # a wake vortex inside the body (here put there by hand: the checks run every step)
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1, wake="inertial"), Kinematics(), start="rest")
    for _ in range(3):
        flow.step(Kinematics(alpha=0.05))
    flow.state.wake_vertices[-1] = 1.0 + 0.0j  # mid-chord, inside the section
    with pytest.raises(FlowError, match="wake crosses the body"):
        flow.step(Kinematics(alpha=0.05))
    # a wake vortex that jumps through the thin section in one step (the body plunges up past
    # it by 0.1 semichord) and lands outside again, below it: the inside check alone misses it
    for wake in ("inertial", "free"):
        flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1, wake=wake), Kinematics(), start="rest")
        for _ in range(3):
            flow.step(Kinematics(alpha=0.01))
        flow.state.wake_vertices[-1] = 1.0 + 0.05j  # above mid-chord (NACA 0004: half-thickness 0.04 there)
        with pytest.raises(FlowError, match="passed through the body"):
            flow.step(Kinematics(alpha=0.01, h=-0.1))
    flow = UnsteadyFlow(thin, UnsteadyConfig(dt=0.1, wake="inertial"), Kinematics(), start="rest")
    flow.step(Kinematics(alpha=0.05))
    flow.state.wake_G[0] = np.nan
    with pytest.raises(FlowError, match="non-finite"):
        flow.step(Kinematics(alpha=0.05))


def test_far_wake_state_space_reproduces_the_long_wake(thin):
    """The exponential far wake (10 explicit slots, then ~36 moments) against 1,010
    explicit slots: the same Wagner lift to 1e-9 (measured 2e-10) to s = 30."""
    a = np.radians(1.0)
    runs = []
    for kw in (dict(wake_slots=610), dict(wake_slots=10, far_wake="exponential")):
        cfg = UnsteadyConfig(dt=0.05, z_ref=0.5, **kw)
        flow = UnsteadyFlow(thin, cfg, Kinematics(alpha=a), start="rest")
        runs.append(np.array([flow.step(Kinematics(alpha=a)).lift for _ in range(600)]))
        if "far_wake" in kw:
            assert flow.far.order < 60 and max(flow.far.errors.values()) < 1e-6
    assert np.max(np.abs(runs[0] - runs[1])) <= 1e-9 * np.max(np.abs(runs[0]))
