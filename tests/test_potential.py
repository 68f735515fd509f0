"""The complex potential w± of paper §4 on the two domains D±: its derivative
is the velocity, the contour is a streamline, φ jumps by Γ at the trailing
edge (§4.4) and is continuous everywhere else along the contour."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.aero import FlowError, outward_node_normals, points_inside, solve
from flutter_env.geometry import Airfoil

from rounding import EPS, assert_within, potential_summand_size


def fitted_order(n, err):
    return -np.polyfit(np.log(n), np.log(err), 1)[0]


def branches(airfoil):
    """The branch of each node: w- from the TE up to the LE, w+ after."""
    le = airfoil.leading_edge_index
    return np.where(np.arange(airfoil.nodes.size) < le, "lower", "upper")


def _arg_pm(v, branch):
    """Arg± of paper eq. (11): ln+ - ln- = -2πi for vectors pointing downstream."""
    th = np.angle(v)
    if branch == "upper":  # cut along -π/2: Arg+ ∈ (-π/2, 3π/2]
        return np.where(th <= -np.pi / 2, th + 2 * np.pi, th)
    return np.where(th <= np.pi / 2, th + 2 * np.pi, th)  # cut along +π/2


def paper_w(sol, z, branch):
    """Eqs. (12)-(13) as printed (α = 0), summed term by term with numpy's
    principal complex log for ln((z - z_{k+1}) / (z - z_k))."""
    zk, zk1 = sol.nodes[:-1], sol.nodes[1:]
    g = sol.gamma
    A, B, C = zk1 - zk, g[1:] - g[:-1], g[1:] + g[:-1]
    ds = np.abs(A)
    v = z - zk1
    ln_pm = np.log(np.abs(v)) + 1j * _arg_pm(v, branch)
    ratio = np.log((z - zk1) / (z - zk))
    term = ds / (2 * A) * (B * (zk + z) - C * A * ln_pm + (zk - z) * (C * zk - B * z - 2 * g[:-1] * zk1) * ratio / A)
    return sol.U_inf * z + np.sum(term) / (2j * np.pi)


@pytest.mark.parametrize(
    "z0, branch",
    [(-1 + 0.5j, "upper"), (1 + 0.8j, "upper"), (3 + 0.2j, "upper"), (0.5 - 0.3j, "lower"), (3 - 0.2j, "lower")],
)
def test_complex_potential_is_the_papers_eq_12_13(paper_solution, z0, branch):
    """The same function, integration constant included (measured to ~2e-14)."""
    w = paper_solution.complex_potential(z0, branch)
    assert abs(w - paper_w(paper_solution, z0, branch)) < 1e-12


# ---------------------------------------------------------------------------
# The contour is a streamline
# ---------------------------------------------------------------------------


def test_stream_function_same_on_both_branches(paper_solution):
    z = paper_solution.nodes
    wu = paper_solution.complex_potential(z, "upper")
    wl = paper_solution.complex_potential(z, "lower")
    assert np.max(np.abs(wu.imag - wl.imag)) < 1e-12
    # and off the contour, in either domain
    pts = np.array([-1 + 0.5j, 1 + 0.8j, 3 - 0.4j, 1 - 0.5j, 2.5 + 0.01j])
    d = paper_solution.complex_potential(pts, "upper") - paper_solution.complex_potential(pts, "lower")
    assert np.max(np.abs(d.imag)) < 1e-12
    assert np.allclose(paper_solution.stream_function(pts, "upper"), paper_solution.stream_function(pts))


def test_contour_is_a_streamline_to_second_order():
    """ψ = Im w along the nodes is constant up to the discretisation error,
    which falls at second order (measured spread 6.24e-4, 1.57e-4, 3.94e-5 at
    n = 120, 240, 480; order 1.99)."""
    n, spread = [], []
    for P in (15, 30, 60):
        af = Airfoil.paper_default(P)
        sol = solve(af.nodes)
        psi = sol.stream_function(af.nodes, "lower")
        n.append(af.n_panels)
        spread.append(np.ptp(psi))
    assert spread[1] == pytest.approx(1.6e-4, rel=0.05)
    order = fitted_order(n, spread)
    assert 1.8 < order < 2.2, (spread, order)


def test_circulation_is_the_trailing_edge_jump_of_phi(paper_solution, naca2412_solution):
    """Paper §4.4: φ+(z_TE) - φ-(z_TE) = Γ."""
    for sol in (paper_solution, naca2412_solution):
        te = sol.nodes[0]
        jump = sol.potential(te, "upper") - sol.potential(te, "lower")
        assert abs(jump - sol.circulation) < 1e-12
        # the node potential runs once round: φ_n - φ_0 = Γ as well
        phi = sol.node_potential()
        assert abs(phi[-1] - phi[0] - sol.circulation) < 1e-12


def test_branches_agree_upstream_and_differ_by_gamma_downstream(naca2412_solution):
    """w+ and w- differ only through Arg± of vectors pointing downstream:
    equal ahead of the airfoil, w+ - w- = Γ behind it."""
    sol = naca2412_solution
    ahead = np.array([-0.5 + 0.3j, -0.2 - 0.4j, -3 + 0j, -0.01 + 0j])
    behind = np.array([1.5 + 0.3j, 1.2 - 0.4j, 4 + 0j, 1.01 + 0.001j])
    d_ahead = sol.complex_potential(ahead, "upper") - sol.complex_potential(ahead, "lower")
    d_behind = sol.complex_potential(behind, "upper") - sol.complex_potential(behind, "lower")
    assert np.max(np.abs(d_ahead)) < 1e-12
    assert np.max(np.abs(d_behind - sol.circulation)) < 1e-12


# ---------------------------------------------------------------------------
# dw/dz = V = u - iv
# ---------------------------------------------------------------------------

FIELD_POINTS = [
    (1.0 + 0.6j, "upper"),
    (1.5 + 0.4j, "upper"),
    (-0.3 + 0.1j, "upper"),
    (-0.3 + 0.1j, "lower"),
    (0.5 - 0.2j, "lower"),
    (1.2 - 0.12j, "lower"),
    (-0.3 - 0.1j, "lower"),
    (3.0 + 0.05j, "upper"),
    (3.0 - 0.05j, "lower"),
    (2.05 + 0j, "upper"),
    (2.05 + 0j, "lower"),
]


@pytest.mark.parametrize("z0, branch", FIELD_POINTS)
def test_derivative_of_w_is_conjugate_velocity(paper_solution, z0, branch):
    sol = paper_solution
    assert not points_inside(np.array([z0]), sol.nodes)[0]
    h = 1e-5
    w = sol.complex_potential(np.array([z0 - h, z0 + h, z0 - 1j * h, z0 + 1j * h]), branch)
    dwdx = (w[1] - w[0]) / (2 * h)
    dwdy = (w[3] - w[2]) / (2 * h)
    V = np.conj(sol.velocity(z0))  # u - iv
    # measured differences ~1e-9 (h² truncation plus round-off / h)
    assert abs(dwdx - V) < 1e-7
    assert abs(dwdy / 1j - V) < 1e-7  # Cauchy–Riemann: w is analytic there
    # and φ = Re w is the velocity potential: ∇φ = (u, v)
    assert abs(dwdx.real - V.real) < 1e-7 and abs(dwdy.real + V.imag) < 1e-7


# ---------------------------------------------------------------------------
# Continuity of φ along the contour and at the nodes
# ---------------------------------------------------------------------------


def test_phi_continuous_along_the_contour(paper_airfoil, paper_solution):
    """φ at the nodes and at nine points on every panel (fluid-side limits),
    on the branch of the surface: no jump anywhere but the Γ jump at the TE.
    Each step is bounded by the largest surface speed times its length."""
    sol = paper_solution
    z = paper_airfoil.nodes
    le = paper_airfoil.leading_edge_index
    f = np.linspace(0, 1, 11)[:-1]
    pts = (z[:-1, None] + f[None, :] * np.diff(z)[:, None]).ravel()
    pts = np.append(pts, z[-1])
    panel = np.minimum(np.arange(pts.size) // f.size, z.size - 2)
    lower = panel < le
    phi = np.empty(pts.size)
    phi[lower] = sol.potential(pts[lower], "lower")
    phi[~lower] = sol.potential(pts[~lower], "upper")
    ds = np.abs(np.diff(pts))
    dphi = np.abs(np.diff(phi))
    vmax = np.max(np.abs(sol.gamma))
    assert np.all(dphi <= 1.2 * vmax * ds + 1e-12), np.max(dphi / ds)
    assert abs(phi[-1] - phi[0] - sol.circulation) < 1e-12
    # the node values are the same points of this curve
    # the same kernel on other batches of points: rounding of the 2n summands (tests/rounding.py)
    bound = 2 * sol.gamma.size * EPS * potential_summand_size(sol.nodes, sol.gamma)
    assert_within(phi[:: f.size], sol.node_potential(), bound, "φ on the curve at the nodes")


def test_node_potential_is_potential_at_the_nodes(paper_airfoil, paper_solution):
    sol = paper_solution
    br = branches(paper_airfoil)
    single = np.array([sol.potential(zj, b) for zj, b in zip(paper_airfoil.nodes, br, strict=True)])
    # one point at a time against all nodes at once: rounding of the 2n summands (measured: 14 ε Φ_j)
    bound = 2 * sol.gamma.size * EPS * potential_summand_size(sol.nodes, sol.gamma)
    assert_within(sol.node_potential(), single, bound, "node potential")


def test_node_potential_along_the_contour_integrates_gamma():
    """dφ/ds on the fluid side is γ + (inner tangential velocity); the inner
    velocity vanishes with refinement, so φ_j - φ_0 tends to ∫ γ ds (exact
    trapezoid for linear γ). Measured max differences 4.4e-3, 1.3e-3, 3.7e-4."""
    n, err, circ = [], [], []
    for P in (15, 30, 60):
        af = Airfoil.paper_default(P)
        sol = solve(af.nodes)
        phi = sol.node_potential()
        ds = np.abs(np.diff(af.nodes))
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (sol.gamma[:-1] + sol.gamma[1:]) * ds)])
        n.append(af.n_panels)
        err.append(np.max(np.abs(phi - phi[0] - cum)))
        circ.append(sol.circulation)
    assert err[1] < 1e-3 * circ[1]
    assert fitted_order(n, err) > 1.6  # measured 1.78


@pytest.mark.parametrize("eps", [1e-3, 1e-5, 1e-7])
def test_node_value_is_the_limit_from_outside(paper_airfoil, paper_solution, eps):
    """φ(z_j + ε n_j) → φ(z_j) along the outward bisector, at every node,
    no faster than the surface speed allows (|Δφ| ≤ 2 max|γ| ε)."""
    sol = paper_solution
    z = paper_airfoil.nodes
    nrm = outward_node_normals(z)
    br = branches(paper_airfoil)
    phi = sol.node_potential()
    vmax = np.max(np.abs(sol.gamma))
    off = np.empty(z.size)
    for b in ("lower", "upper"):
        s = br == b
        off[s] = sol.potential(z[s] + eps * nrm[s], b)
    assert np.max(np.abs(off - phi)) <= 2 * vmax * eps


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------


def test_potential_rejects_points_inside_and_bad_branch(paper_solution):
    sol = paper_solution
    with pytest.raises(FlowError, match=r"point 1 = .*1\.2-0\.05j.* inside the airfoil"):
        sol.potential(np.array([3 + 0j, 1.2 - 0.05j]))
    with pytest.raises(FlowError, match=r"point 0 = .*1\+0\.2j.* inside"):
        sol.complex_potential(1 + 0.2j, "upper")
    with pytest.raises(FlowError, match=r"branch must be \"upper\" or \"lower\", got 'middle'"):
        sol.potential(3 + 0j, "middle")
    with pytest.raises(FlowError, match=r"point 0 = .*nan.* is not finite"):
        sol.potential(complex(np.nan, 0))
    # the check can be switched off (the sheet model's inner field is finite)
    assert np.isfinite(sol.potential(1 + 0.2j, check_inside=False))
