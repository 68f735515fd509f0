"""Geometry: the paper's complex cubic spline (§2), NACA 4-digit sections,
coordinate input, and the checks on bad contours."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline

from flutter_env.geometry import (
    PAPER_DEFAULT_KNOTS,
    Airfoil,
    GeometryError,
    evaluate_spline,
    signed_area,
    spline_coefficients,
    validate_nodes,
)

KNOTS = PAPER_DEFAULT_KNOTS
M = KNOTS.size - 1


# ---------------------------------------------------------------------------
# The spline
# ---------------------------------------------------------------------------


def _jump_bound(knots, k, derivative, eps):
    """Mean-value bound on |S^(d)(k + eps) - S^(d)(k - eps)| for a C^d+1 piece
    on either side: 2 eps max|S^(d+1)| over the two adjacent intervals."""
    a, b, c, d, _ = spline_coefficients(knots)
    if derivative < 2:
        p = np.linspace(k - 1, k + 1, 201)
        return 2 * eps * np.max(np.abs(evaluate_spline(knots, p, derivative + 1)))
    return 2 * eps * 6 * max(abs(d[k - 1]), abs(d[k]))  # S''' = 6 d_k on interval k


def _check_spline(knots):
    m = knots.size - 1
    # interpolation at every knot
    s = evaluate_spline(knots, np.arange(m + 1, dtype=float))
    assert np.max(np.abs(s - knots)) <= 1e-12
    # first and second derivatives (and the value) continuous at interior knots,
    # from both sides: a jump of the second derivative of size δ would show as δ here
    eps = 1e-7
    for k in range(1, m):
        for der in (0, 1, 2):
            left = evaluate_spline(knots, np.array([k - eps]), der)[0]
            right = evaluate_spline(knots, np.array([k + eps]), der)[0]
            assert abs(right - left) <= _jump_bound(knots, k, der, eps) + 1e-12, (k, der)
    # exact one-sided limits from the polynomial pieces: interval k ends at t = 0,
    # interval k + 1 starts at t = -1
    a, b, c, d, _ = spline_coefficients(knots)
    for k in range(1, m):
        t = -1.0
        right = (
            a[k] + t * (b[k] + t * (c[k] + t * d[k])),
            b[k] + t * (2 * c[k] + 3 * t * d[k]),
            2 * c[k] + 6 * t * d[k],
        )
        left = (a[k - 1], b[k - 1], 2 * c[k - 1])
        for der in range(3):
            assert abs(right[der] - left[der]) <= 1e-12 * (1 + abs(left[der])), (k, der)


def test_spline_interpolates_and_is_c2_paper_knots():
    _check_spline(KNOTS)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(st.floats(-0.03, 0.03), st.floats(-0.03, 0.03)),
        min_size=M - 1,
        max_size=M - 1,
    )
)
def test_spline_interpolates_and_is_c2_perturbed_knots(perturb):
    knots = KNOTS.copy()
    knots[1:-1] += np.array([complex(x, y) for x, y in perturb])
    _check_spline(knots)


def test_spline_is_the_natural_cubic_spline():
    """Eq. (3) with h_k = 1, c_0 = c_m = 0 is the natural cubic spline of the
    real and imaginary parts over p = 0..m (independent implementation)."""
    p = np.arange(M + 1, dtype=float)
    sx = CubicSpline(p, KNOTS.real, bc_type="natural")
    sy = CubicSpline(p, KNOTS.imag, bc_type="natural")
    q = np.linspace(0, M, 1001)
    for der in (0, 1, 2):
        ref = sx(q, der) + 1j * sy(q, der)
        assert np.max(np.abs(evaluate_spline(KNOTS, q, der) - ref)) < 1e-12
    # natural ends: zero curvature both sides of the trailing edge
    assert abs(evaluate_spline(KNOTS, np.array([0.0]), 2)[0]) < 1e-12
    assert abs(evaluate_spline(KNOTS, np.array([float(M)]), 2)[0]) < 1e-12


def test_spline_sampling_convention():
    """Nodes are s_k(p_{k-1} + j/P), j = 0..P-1, k = 1..m, then ξ_m; knot j is node j·P."""
    P = 7
    af = Airfoil.from_knots(KNOTS, points_per_interval=P)
    assert af.n_panels == M * P
    expected = np.concatenate([evaluate_spline(KNOTS, np.arange(M * P) / P), [KNOTS[-1]]])
    assert np.max(np.abs(af.nodes - expected)) < 1e-14
    np.testing.assert_array_equal(af.knot_indices, np.arange(M + 1) * P)
    np.testing.assert_array_equal(af.nodes[af.knot_indices], KNOTS)


def test_evaluate_spline_rejects_bad_derivative_and_parameter():
    with pytest.raises(ValueError, match="derivative must be 0, 1 or 2, got 3"):
        evaluate_spline(KNOTS, np.array([0.5]), derivative=3)
    with pytest.raises(GeometryError, match=r"outside \[0, 8\].*8\.5"):
        evaluate_spline(KNOTS, np.array([0.5, 8.5]))


# ---------------------------------------------------------------------------
# The paper's default airfoil
# ---------------------------------------------------------------------------


def test_paper_default_layout(paper_airfoil):
    af = paper_airfoil
    assert af.n_panels == 240
    assert af.nodes.size == 241
    assert af.points_per_interval == 30
    # ξδ* = knot 2 at node 60
    assert af.knot_indices[2] == 60
    assert af.nodes[60] == pytest.approx(1.169 - 0.089j, abs=1e-15)
    # closed at the trailing edge (2, 0); leading-edge knot (0, 0) at node 120
    assert af.nodes[0] == af.nodes[-1] == 2.0
    assert af.nodes[120] == 0.0
    # clockwise: negative shoelace area, lower surface (y < 0) first
    assert signed_area(af.nodes) < 0
    assert np.all(af.nodes[1:120].imag < 0)
    assert np.all(af.nodes[121:240].imag > 0)
    # chord 2 along x, to within the spline's overshoot past the LE knot
    assert af.nodes.real.max() == 2.0
    assert -1e-3 < af.nodes.real.min() <= 0.0


# ---------------------------------------------------------------------------
# NACA 4-digit
# ---------------------------------------------------------------------------


def test_naca0012_is_symmetric_with_12_percent_thickness():
    af = Airfoil.naca4("0012", n_panels=240)
    z = af.nodes
    assert z[0] == z[-1] == 1.0
    assert z[120] == 0.0
    # upper surface is the mirror image of the lower, in reversed order
    assert np.max(np.abs(z[::-1] - np.conj(z))) < 1e-15
    # maximum thickness 0.12 c near x = 0.3 (sampled on the cosine grid)
    thick = 2 * z[120:].imag
    assert thick.max() == pytest.approx(0.12, abs=2e-5)
    assert z[120 + np.argmax(thick)].real == pytest.approx(0.3, abs=0.02)
    assert signed_area(z) < 0


def test_naca2412_camber_line():
    """Upper and lower points at the same station are offset ± y_t along the
    camber-line normal, so their midpoint is the camber point (x, y_c)."""
    af = Airfoil.naca4("2412", n_panels=200, chord=1.0)
    z = af.nodes
    half = 100
    lower = z[half::-1]  # LE .. TE
    upper = z[half:]  # LE .. TE
    mid = 0.5 * (lower + upper)
    x = mid.real
    m, p = 0.02, 0.4
    yc = np.where(x < p, m / p**2 * (2 * p * x - x**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x**2))
    assert np.max(np.abs(mid.imag - yc)) < 1e-15
    assert yc.max() == pytest.approx(0.02, abs=1e-4)


def test_naca_chord_scaling():
    a1 = Airfoil.naca4("4415", n_panels=100)
    a3 = Airfoil.naca4("4415", n_panels=100, chord=3.0)
    assert np.max(np.abs(a3.nodes - 3.0 * a1.nodes)) < 1e-14
    assert a3.chord == pytest.approx(3.0, rel=1e-3)


# ---------------------------------------------------------------------------
# Coordinates
# ---------------------------------------------------------------------------


def _selig_text(af: Airfoil, fmt: str = "%.17g") -> str:
    """Selig format: a name line, then x y from the upper TE round the LE to
    the lower TE (counter-clockwise), i.e. the package order reversed."""
    pts = af.nodes[::-1]
    lines = ["NACA 2412 (test)"] + [f"{fmt % p.real}  {fmt % p.imag}" for p in pts]
    return "\n".join(lines) + "\n"


def test_from_coordinates_array_and_selig_give_package_order():
    ref = Airfoil.naca4("2412", n_panels=160)
    xy = np.column_stack([ref.nodes.real, ref.nodes.imag])
    a = Airfoil.from_coordinates(xy)
    np.testing.assert_array_equal(a.nodes, ref.nodes)
    # counter-clockwise input (Selig order) as an array is reversed to clockwise
    b = Airfoil.from_coordinates(xy[::-1])
    np.testing.assert_array_equal(b.nodes, ref.nodes)
    # Selig text at full precision: identical nodes, and the header is the name
    s = Airfoil.from_coordinates(_selig_text(ref))
    np.testing.assert_array_equal(s.nodes, ref.nodes)
    assert s.name == "NACA 2412 (test)"
    # Selig text at the usual 6 decimals: the same to the printed precision
    s6 = Airfoil.from_coordinates(_selig_text(ref, "%.6f"))
    assert s6.nodes.size == ref.nodes.size
    assert np.max(np.abs(s6.nodes - ref.nodes)) < 1e-6
    # complex points, either way round
    c = Airfoil.from_coordinates(ref.nodes[::-1].copy())
    np.testing.assert_array_equal(c.nodes, ref.nodes)


def test_from_coordinates_reads_a_file(tmp_path):
    """A Selig file as a pathlib.Path, an open file, or a one-line string that names it."""
    ref = Airfoil.naca4("2412", n_panels=160)
    f = tmp_path / "naca2412.dat"
    f.write_text(_selig_text(ref))
    with open(f) as fh:
        from_file = Airfoil.from_coordinates(fh)
    for got in (Airfoil.from_coordinates(f), Airfoil.from_coordinates(str(f)), from_file):
        np.testing.assert_array_equal(got.nodes, ref.nodes)
    with pytest.raises(GeometryError, match="cannot read the coordinate file"):
        Airfoil.from_coordinates(tmp_path / "missing.dat")
    with pytest.raises(GeometryError, match="neither coordinate text .* nor an existing file"):
        Airfoil.from_coordinates(str(tmp_path / "missing.dat"))


def test_from_coordinates_closes_a_blunt_trailing_edge():
    ref = Airfoil.naca4("0012", n_panels=80)
    z = ref.nodes.copy()
    z[0], z[-1] = 1.0 - 0.001j, 1.0 + 0.001j  # a blunt TE: a 0.002 gap
    a = Airfoil.from_coordinates(np.column_stack([z.real, z.imag]))
    assert a.nodes[0] == a.nodes[-1] == 1.0
    np.testing.assert_array_equal(a.nodes[1:-1], ref.nodes[1:-1])


def test_from_coordinates_rejects_bad_text():
    with pytest.raises(GeometryError, match=r"line 3 .*'0\.5 abc'"):
        Airfoil.from_coordinates("name\n1 0\n0.5 abc\n0 0\n0.5 -0.1\n1 0\n")
    with pytest.raises(GeometryError, match="not a closed contour|do not form a closed contour"):
        Airfoil.from_coordinates(np.array([[1, 0], [0.5, 0.1], [0, 0], [0.5, -0.1], [0.6, -0.05]]))


# ---------------------------------------------------------------------------
# Bad input
# ---------------------------------------------------------------------------


def test_bad_knots_raise_with_the_value():
    assert issubclass(GeometryError, ValueError)
    with pytest.raises(GeometryError, match=r"knots must be closed.*1\.65\+0\.25j"):
        Airfoil.from_knots(KNOTS[:-1])
    with pytest.raises(GeometryError, match="at least 4 distinct knots, got 3"):
        Airfoil.from_knots([2, 1 - 0.1j, 0, 2])
    with pytest.raises(GeometryError, match=r"knots 3 and 4 repeat the same point .*0\.5-0\.09j"):
        Airfoil.from_knots(np.insert(KNOTS, 3, KNOTS[3]))
    with pytest.raises(GeometryError, match=r"knot 3 = .*nan"):
        Airfoil.from_knots(np.where(np.arange(KNOTS.size) == 3, np.nan, KNOTS))
    with pytest.raises(GeometryError, match=r"knot 5 = .*inf"):
        Airfoil.from_knots(np.where(np.arange(KNOTS.size) == 5, np.inf * 1j, KNOTS))
    # an upper-surface knot pulled through the lower surface: still clockwise
    # overall, but the contour crosses itself
    knots = KNOTS.copy()
    knots[7] = 1.0 - 0.3j
    with pytest.raises(GeometryError, match=r"self-intersect: panel \d+ .* crosses panel \d+"):
        Airfoil.from_knots(knots)


def test_bad_points_per_interval():
    with pytest.raises(GeometryError, match="points_per_interval must be >= 1, got 0"):
        Airfoil.from_knots(KNOTS, points_per_interval=0)
    with pytest.raises(GeometryError, match="points_per_interval must be >= 1, got -2"):
        Airfoil.from_knots(KNOTS, points_per_interval=-2)
    with pytest.raises(GeometryError, match="points_per_interval must be an integer, got 2.5"):
        Airfoil.from_knots(KNOTS, points_per_interval=2.5)
    # P = 1 is allowed: the nodes are the knots themselves
    af = Airfoil.from_knots(KNOTS, points_per_interval=1)
    np.testing.assert_array_equal(af.nodes, KNOTS)


@pytest.mark.parametrize("code", ["24a2", "12345", "241", ""])
def test_bad_naca_codes(code):
    with pytest.raises(GeometryError, match=f"four digits, got '{code}'"):
        Airfoil.naca4(code)


def test_bad_naca_parameters():
    with pytest.raises(GeometryError, match="zero thickness"):
        Airfoil.naca4("2400")
    with pytest.raises(GeometryError, match="n_panels must be an even integer >= 6, got 241"):
        Airfoil.naca4("0012", n_panels=241)


def test_validate_nodes_errors(paper_airfoil):
    z = paper_airfoil.nodes.copy()
    bad = z.copy()
    bad[17] = np.nan
    with pytest.raises(GeometryError, match=r"nodes\[17\] = .*nan.* is not finite"):
        validate_nodes(bad)
    bad = z.copy()
    bad[33] = complex(1.0, np.inf)
    with pytest.raises(GeometryError, match=r"nodes\[33\] = .*inf.* is not finite"):
        validate_nodes(bad)
    with pytest.raises(GeometryError, match="must be closed"):
        validate_nodes(z[:-1])
    with pytest.raises(GeometryError, match=r"panel 40 of nodes has zero length"):
        validate_nodes(np.insert(z, 41, z[40]))
    with pytest.raises(GeometryError, match=r"counter-clockwise \(signed area 0\.8"):
        validate_nodes(z[::-1])
    # two neighbouring nodes swapped: panels 49 and 51 cross
    bad = z.copy()
    bad[50], bad[51] = z[51], z[50]
    with pytest.raises(GeometryError, match=r"self-intersect: panel 49 .* crosses panel 51"):
        validate_nodes(bad)
    validate_nodes(z)  # and the good contour passes
