"""The additive constant ("gauge") of φ: eqs. (12)–(13) as printed against the
potential whose constant is fixed at infinity, in the flow and in the
flutter model's ``phi_gauge`` option."""

import numpy as np
import pytest

from flutter_env import Airfoil
from flutter_env.aero import FlowError, solve
from flutter_env.aero.kernels import paper_constant
from flutter_env.models import ConfigError, FlutterConfig, FlutterModel


@pytest.fixture(scope="module")
def sol():
    return solve(Airfoil.paper_default().nodes)


def _branch_arg(z, branch):
    th = np.angle(z)
    if branch == "upper":
        return th + 2 * np.pi if th <= -np.pi / 2 else th
    return th + 2 * np.pi if th <= np.pi / 2 else th


@pytest.mark.parametrize("branch, direction", [("upper", 0.3), ("lower", -2.0)])
def test_infinity_gauge_has_no_constant_far_away(sol, branch, direction):
    """w - U∞ z - (Γ/2πi) ln z falls off as 1/R in the infinity gauge (the
    next term of the far-field expansion), and tends to a non-zero constant,
    -paper_constant, in the printed gauge."""
    rem_inf, rem_paper = [], []
    for R in (10.0, 100.0, 1000.0):
        z = R * np.exp(1j * direction)
        far = z + (1j * sol.circulation / (2 * np.pi)) * (np.log(R) + 1j * _branch_arg(z, branch))
        rem_inf.append(abs(sol.complex_potential(z, branch, gauge="infinity") - far))
        rem_paper.append(sol.complex_potential(z, branch, gauge="paper") - far)
    order = np.log10(rem_inf[0] / rem_inf[2]) / 2
    assert 0.95 < order < 1.05
    C = paper_constant(sol.nodes, sol.gamma)
    assert abs(C) > 0.1  # the printed formula's constant is not small here
    assert abs(rem_paper[2] - C) < 1e-3


def test_gauges_differ_by_one_constant_and_not_in_velocity(sol):
    z = np.array([0.5 + 0.8j, 1.0 + 0.6j, 3 + 0.2j, -1 + 1j])
    d = sol.potential(z, "upper") - sol.potential(z, "upper", gauge="infinity")
    assert np.ptp(d) < 1e-12
    assert abs(d[0] - paper_constant(sol.nodes, sol.gamma).real) < 1e-12
    h = 1e-6
    for g in ("paper", "infinity"):
        dw = (sol.complex_potential(z + h, "upper", gauge=g) - sol.complex_potential(z - h, "upper", gauge=g)) / (2 * h)
        assert np.max(np.abs(dw - np.conj(sol.velocity(z)))) < 1e-7


def test_bad_gauge_is_rejected(sol):
    with pytest.raises(FlowError, match="gauge"):
        sol.potential(1 + 1j, "upper", gauge="far")
    with pytest.raises(ConfigError, match="phi_gauge"):
        FlutterConfig(phi_gauge="far")


def test_model_gauge_shifts_phi_uniformly_but_changes_the_dynamics():
    """At t = 0 the two gauges differ by the constant only; the constant moves
    with the geometry, so its rate changes the force and the trajectory."""
    a = FlutterModel(FlutterConfig(U_inf=1.0, phi_gauge="paper"))
    b = FlutterModel(FlutterConfig(U_inf=1.0, phi_gauge="infinity"))
    d = a.state.phi_nodes - b.state.phi_nodes
    assert np.ptp(d) < 1e-12
    ta = a.simulate(1.0)
    tb = b.simulate(1.0)
    shift = ta.phi[:, 0] - tb.phi[:, 0]
    assert np.ptp(shift) > 1e-4  # the constant changes as the point moves
    assert np.max(np.abs(ta.xi - tb.xi)) > 1e-6
    # the steady lift is the same (dφ/dt = 0 there)
    assert a.steady_lift == b.steady_lift
