"""Streamlines by the RK2 scheme of eq. (9) and the potential integrated along
them by eq. (15), against φ± = Re w± (the paper's Fig. 10 check)."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.aero import FlowError, streamline

# Start points of the two streamlines: one passes above the airfoil (in D+,
# branch "upper"), one below (in D-, "lower"). Pseudo-time T = 5 carries
# each from x = -1 to x ≈ 3.5-4.4, past the trailing edge at x = 2.
STREAMLINES = [(-1.0 + 0.3j, "upper"), (-1.0 - 0.3j, "lower")]
T_END = 5.0
FIG10_STEP = 1e-3  # Δt of the documented Fig. 10 check


@pytest.mark.parametrize("start, branch", STREAMLINES)
def test_fig10_rk2_phi_agrees_with_w(paper_solution, start, branch):
    """Measured max |φ_RK - Re w±| along the path at Δt = 1e-3: 3.5e-7 above,
    3.8e-8 below (it falls as Δt², see the next test)."""
    sol = paper_solution
    sl = streamline(sol, start, step=FIG10_STEP, n_steps=int(round(T_END / FIG10_STEP)), branch=branch)
    assert sl.stopped == ""
    # the path passes the airfoil on the intended side
    assert sl.z.real.min() == start.real and sl.z[-1].real > 3.0
    passing = (sl.z.real > 0) & (sl.z.real < 2)
    assert passing.any()
    side = np.sign(start.imag)
    assert np.all(side * sl.z[passing].imag > 0)
    phi_w = sol.potential(sl.z, branch)
    assert sl.phi[0] == pytest.approx(phi_w[0], abs=1e-14)
    assert np.max(np.abs(sl.phi - phi_w)) < 1e-6


def test_rk2_error_falls_at_second_order(paper_solution):
    sol = paper_solution
    start, branch = STREAMLINES[0]
    steps = np.array([0.04, 0.02, 0.01])
    err = []
    for h in steps:
        sl = streamline(sol, start, step=h, n_steps=int(round(T_END / h)), branch=branch)
        err.append(np.max(np.abs(sl.phi - sol.potential(sl.z, branch))))
    order = np.polyfit(np.log(steps), np.log(err), 1)[0]
    # measured: 5.7e-4, 1.4e-4, 3.6e-5; order 2.00
    assert 1.9 < order < 2.1, (err, order)


def test_streamline_follows_the_velocity(paper_solution):
    """The path is tangent to u (ψ is constant along it to RK2 accuracy)."""
    sol = paper_solution
    sl = streamline(sol, -1.0 + 0.3j, step=0.01, n_steps=500, branch="upper")
    psi = sol.stream_function(sl.z, "upper")
    assert np.ptp(psi) < 1e-4
    sl2 = streamline(sol, -1.0 + 0.3j, step=0.005, n_steps=1000, branch="upper")
    psi2 = sol.stream_function(sl2.z, "upper")
    assert np.ptp(psi2) < np.ptp(psi) / 3  # second order: ~ /4


def test_streamline_defaults_and_stops(paper_solution):
    sol = paper_solution
    # default branch from the side of the TE chord line, default phi0 = Re w±(start)
    up = streamline(sol, -1 + 0.3j, step=0.05, n_steps=10)
    assert up.phi[0] == sol.potential(-1 + 0.3j, "upper")
    lo = streamline(sol, -1 - 0.3j, step=0.05, n_steps=10)
    assert lo.phi[0] == sol.potential(-1 - 0.3j, "lower")
    assert up.z.size == 11 and up.t[-1] == pytest.approx(0.5)
    sl = streamline(sol, -1 + 0.3j, step=0.05, n_steps=1000, x_max=2.5)
    assert sl.stopped == "x_max reached"
    assert sl.z[-1].real > 2.5 and sl.z[-2].real <= 2.5


def test_streamline_rejects_bad_input(paper_solution):
    sol = paper_solution
    with pytest.raises(FlowError, match=r"start .*1\+0\.2j.* inside the airfoil"):
        streamline(sol, 1 + 0.2j)
    with pytest.raises(FlowError, match="step must be positive, got -0.1"):
        streamline(sol, -1 + 0j, step=-0.1)
    with pytest.raises(FlowError, match="n_steps must be >= 1, got 0"):
        streamline(sol, -1 + 0j, n_steps=0)
    with pytest.raises(FlowError, match=r"start .*nan.* is not finite"):
        streamline(sol, complex(np.nan, 1.0))
