"""The linear-vortex panel solution (paper §3) against exact potential flow:
reference lift values, Kármán–Trefftz airfoils by conformal mapping, far-field
limits, and the boundary condition."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.aero import FlowError, solve
from flutter_env.aero.panel import collocation_points, panel_directions
from flutter_env.geometry import Airfoil, GeometryError

from exact_flows import KarmanTrefftz


def fitted_order(n, err):
    """Least-squares slope of log(err) against log(1/n)."""
    return -np.polyfit(np.log(n), np.log(err), 1)[0]


# ---------------------------------------------------------------------------
# Reference values
# ---------------------------------------------------------------------------


def test_symmetric_airfoil_at_zero_incidence_has_no_circulation():
    sol = solve(Airfoil.naca4("0012", n_panels=240).nodes, alpha=0.0)
    assert abs(sol.circulation) < 1e-10
    # and the strengths are antisymmetric: γ_j = -γ_{n-j} (clockwise speed)
    assert np.max(np.abs(sol.gamma + sol.gamma[::-1])) < 1e-10


def test_naca0012_lift_matches_inviscid_xfoil():
    sol = solve(Airfoil.naca4("0012", n_panels=240).nodes, alpha=np.radians(5.0))
    assert sol.cl == pytest.approx(0.6033, rel=0.005)  # measured 0.60298 (-0.05 %)


def test_naca2412_lift_matches_inviscid_xfoil(naca2412_solution):
    assert naca2412_solution.cl == pytest.approx(0.858, rel=0.01)  # measured 0.86157 (+0.42 %)


def test_alpha_is_in_radians():
    nodes = Airfoil.naca4("0012", n_panels=120).nodes
    with pytest.raises(FlowError, match=r"radians .* got 5\.0"):
        solve(nodes, alpha=5.0)


def test_linearity_in_U_and_alpha():
    """γ is linear in the free stream: γ(U, α) = U (cos α γ(1, 0) + sin α γ(1, π/2))."""
    nodes = Airfoil.naca4("2412", n_panels=120).nodes
    g0 = solve(nodes, 1.0, 0.0).gamma
    g90 = solve(nodes, 1.0, np.pi / 2).gamma
    a = 0.3
    g = solve(nodes, 2.5, a).gamma
    assert np.max(np.abs(g - 2.5 * (np.cos(a) * g0 + np.sin(a) * g90))) < 1e-11


def test_kutta_joukowski_and_pressure_lift_agree(paper_solution, naca2412_solution):
    for sol in (paper_solution, naca2412_solution):
        L_kj = sol.lift_kutta_joukowski
        assert L_kj == pytest.approx(sol.rho * sol.U_inf * sol.circulation, rel=1e-15)
        # measured: paper default 1.41862 vs 1.41859, NACA 2412 0.43081 vs 0.43077
        assert sol.lift_pressure == pytest.approx(L_kj, rel=0.01)
    # paper default: Γ ≈ 1.40 at U∞ = 1 (docs/design.md, paper Fig. 17)
    assert paper_solution.lift_kutta_joukowski == pytest.approx(1.40, rel=0.02)


def test_pressure_drag_vanishes_with_refinement():
    """d'Alembert: the integrated steady pressure has no drag in the limit."""
    n, drag, lift = [], [], []
    for P in (15, 30, 60):
        sol = solve(Airfoil.paper_default(P).nodes)
        n.append(sol.nodes.size - 1)
        drag.append(abs(sol.drag_pressure))
        lift.append(sol.lift_pressure)
    assert drag[1] < 1e-3 * lift[1]
    assert fitted_order(n, drag) > 1.5  # measured 1.76


# ---------------------------------------------------------------------------
# The boundary condition on the sheet
# ---------------------------------------------------------------------------


def test_no_penetration_and_sheet_jump_at_collocation_points(paper_solution):
    sol = paper_solution
    zc = collocation_points(sol.nodes)
    e = panel_directions(sol.nodes)
    n_out = 1j * e
    gamma_mid = 0.5 * (sol.gamma[:-1] + sol.gamma[1:])
    outer = sol.velocity(zc) * np.conj(e)  # (tangential, normal) = (Re, Im) in the panel frame
    inner = sol.velocity(zc - 1e-9 * n_out) * np.conj(e)
    # eq. (8): the velocity at the collocation points is tangential
    assert np.max(np.abs(outer.imag)) < 1e-12
    # the jump of the tangential velocity across the sheet is its strength
    assert np.max(np.abs(outer.real - inner.real - gamma_mid)) < 1e-7
    # and surface_speed, cp are |γ| and 1 - γ²
    np.testing.assert_array_equal(sol.surface_speed, np.abs(sol.gamma))
    np.testing.assert_allclose(sol.cp, 1 - sol.gamma**2, rtol=0, atol=1e-15)


# ---------------------------------------------------------------------------
# Kármán–Trefftz airfoils: exact solutions by conformal mapping
# ---------------------------------------------------------------------------

# Why second order: linear-strength panels with mid-panel collocation on a
# smooth contour converge as h² (the sheet strength is interpolated linearly
# and the polygon is a second-order chord approximation of the curve). The
# one non-smooth point is the trailing-edge corner, where the exact speed
# vanishes like r^(π/(2π-τ) - 1); nodes uniform in angle on the circle map to
# a mesh graded like (Δθ)^n there, which keeps the error away from the TE at
# second order. Measured pairwise orders rise towards 2 (1.82, 1.93, 1.97 for
# the speed), so the bands leave room below 2 for the pre-asymptotic range and
# exclude first order (≤ 1.5) and a spurious super-convergence (> 2.3).
KT = KarmanTrefftz()  # μ = -0.1 + 0.1i, τ = 10°, α = 5°; chord ≈ 3.93, Γ = 2.45661
KT_N = (80, 160, 320, 640)


def test_karman_trefftz_reference_is_consistent():
    """Check the reference itself: the map's derivative, the Kutta condition,
    the trailing-edge angle, the orientation and the far field."""
    zeta = np.array([0.5 + 1.2j, -1.5 - 0.3j, 3.0 + 0.1j, -0.2 - 1.3j])
    h = 1e-6
    fd = (KT.map(zeta + h) - KT.map(zeta - h)) / (2 * h)
    assert np.max(np.abs(fd - KT.dmap(zeta))) < 1e-9
    # stagnation at the TE of the circle: dF = 0 up to rounding of its three O(U) terms
    q = KT.b - KT.mu
    terms = abs(KT.U) + abs(KT.U * KT.R**2 / q**2) + abs(KT.circulation / (2 * np.pi * q))
    assert abs(KT.dF(KT.b)) <= 8 * np.finfo(float).eps * terms
    z, _ = KT.nodes(20000)
    te_angle = abs(np.angle((z[-2] - z[0]) / (z[1] - z[0])))
    assert te_angle == pytest.approx(KT.tau, rel=1e-3)
    area = 0.5 * np.sum(z[:-1].real * z[1:].imag - z[1:].real * z[:-1].imag)
    assert area < 0  # clockwise
    assert np.all(z[1 : z.size // 4].imag < 0.1)  # lower surface first
    far = 1e4 * np.exp(1j * np.linspace(0, 2 * np.pi, 7))
    V = KT.conj_velocity(far)
    assert np.max(np.abs(V - KT.U * np.exp(-1j * KT.alpha))) < 1e-3


@pytest.fixture(scope="module")
def kt_solutions():
    out = []
    for n in KT_N:
        z, zeta = KT.nodes(n)
        out.append((n, z, zeta, solve(z, KT.U, KT.alpha)))
    return out


def test_karman_trefftz_circulation_converges_at_second_order(kt_solutions):
    G = KT.circulation
    err = [abs(sol.circulation - G) for _, _, _, sol in kt_solutions]
    order = fitted_order(KT_N, err)
    # measured: errors 2.9e-3, 7.7e-4, 2.0e-4, 4.9e-5 (Γ = 2.4566); order 1.97
    assert 1.8 < order < 2.3, (err, order)
    assert err[-1] < 1e-4 * G


def test_karman_trefftz_surface_speed_converges_at_second_order(kt_solutions):
    """|γ| at the nodes against the exact speed |dF/dζ| / |dz/dζ| at the same
    mapped points, away from the trailing edge (|z - z_TE| > 0.2 chord)."""
    err = []
    for _, z, zeta, sol in kt_solutions:
        chord = np.max(np.abs(z - z[0]))
        away = np.abs(z - z[0]) > 0.2 * chord
        exact = np.abs(KT.conj_velocity(zeta[away]))
        err.append(np.max(np.abs(sol.surface_speed[away] - exact)))
    order = fitted_order(KT_N, err)
    # measured: max errors 7.5e-3, 2.1e-3, 5.6e-4, 1.4e-4 (speeds up to 1.63); order 1.91
    assert 1.8 < order < 2.3, (err, order)


def test_karman_trefftz_surface_velocity_direction(kt_solutions):
    """γ > 0 means flow clockwise along the contour: its sign follows the exact
    tangential velocity (negative between the TE and the lower stagnation point)."""
    _, z, zeta, sol = kt_solutions[-1]
    t_cw = -1j * KT.R * np.exp(1j * np.angle(zeta - KT.mu))  # dζ/d(-θ): clockwise on the circle
    # tangential velocity along the clockwise direction of the airfoil: Re(V dz) / |dz|
    dz = KT.dmap(zeta[1:-1]) * t_cw[1:-1]
    ut = (KT.conj_velocity(zeta[1:-1]) * dz).real / np.abs(dz)
    big = np.abs(ut) > 0.05
    assert np.all(np.sign(sol.gamma[1:-1][big]) == np.sign(ut[big]))


# ---------------------------------------------------------------------------
# Far field
# ---------------------------------------------------------------------------


def test_far_field_tends_to_free_stream_with_circulation_decay(naca2412_solution):
    sol = naca2412_solution
    U, a, G = sol.U_inf, sol.alpha, sol.circulation
    theta = np.linspace(0, 2 * np.pi, 13)[:-1]
    resid = []
    for r in (10.0, 100.0, 1000.0):
        z = 0.5 + r * np.exp(1j * theta)
        u = sol.velocity(z)  # physical u + iv
        assert np.max(np.abs(u - U * np.exp(1j * a))) < 2 * G / (2 * np.pi * r)
        # V = u - iv = U e^{-iα} + iΓ / (2π (z - z0)) + O(1/r²)
        lead = (np.conj(u) - U * np.exp(-1j * a)) * (z - 0.5)
        resid.append(np.max(np.abs(lead - 1j * G / (2 * np.pi))))
    # the remainder of the 1/r term decays like 1/r
    assert resid[1] == pytest.approx(resid[0] / 10, rel=0.1)
    assert resid[2] == pytest.approx(resid[1] / 10, rel=0.1)


@pytest.mark.parametrize("radius", [0.8, 1.5, 5.0])
def test_circulation_around_a_large_circle(naca2412_solution, radius):
    """Γ = ∮ u·dl on a clockwise circle (trapezoidal rule, spectrally accurate).

    Measured relative errors are ~5e-13 up to r = 5. (Farther out they grow like
    r²: round-off in the panel kernel, whose induced velocity ~ L/r is formed from
    O(1) terms, reaches 5e-10 at r = 50 and 1e-9 at r = 200.)"""
    sol = naca2412_solution
    m = 512
    t = 2 * np.pi * np.arange(m) / m
    z = 0.5 + radius * np.exp(-1j * t)  # clockwise
    dz_dt = -1j * radius * np.exp(-1j * t)
    u = sol.velocity(z)
    circ = np.sum((np.conj(u) * dz_dt).real) * (2 * np.pi / m)  # Re ∮ V dz = ∮ u·dl
    assert circ == pytest.approx(sol.circulation, rel=1e-11)


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------


def test_solve_rejects_bad_input(paper_airfoil):
    z = paper_airfoil.nodes
    with pytest.raises(GeometryError, match=r"counter-clockwise \(signed area 0\.8"):
        solve(z[::-1])
    bad = z.copy()
    bad[12] = np.nan
    with pytest.raises(GeometryError, match=r"nodes\[12\] = .*nan"):
        solve(bad)
    with pytest.raises(FlowError, match="U_inf must be non-negative, got -1"):
        solve(z, U_inf=-1)
    with pytest.raises(FlowError, match="rho must be positive, got 0"):
        solve(z, rho=0)
    with pytest.raises(FlowError, match="alpha must be finite, got inf"):
        solve(z, alpha=np.inf)
    # the Airfoil object itself is accepted
    assert solve(paper_airfoil).circulation == pytest.approx(solve(z).circulation, rel=1e-15)
