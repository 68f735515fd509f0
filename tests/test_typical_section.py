"""The classical typical section: structure, Theodorsen and Jones aerodynamics,
flutter and limit cycles, tested against physics: tabulated values and
asymptotes of C(k), rigid-body kinematics of the loads, an independent flutter
determinant, limits, the published LPW flutter speed, static aeroelasticity,
similarity and symmetry laws of the nonlinear spring, and two independent LCO
computations (time integration and harmonic balance)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import special
from scipy.optimize import brentq

from flutter_env.analysis import (
    describing_function,
    flutter_speed,
    harmonic_balance_lco,
    jones_circulation_function,
    jones_eigenvalues,
    jones_flutter_speed,
    jones_state_space,
    lco_sweep,
    section_lco,
    theodorsen_function,
    theodorsen_loads,
    typical_section_flutter,
    typical_section_lco,
)
from flutter_env.structure import SectionParameters

LPW = SectionParameters.lee_price_wong()
TEXTBOOK = SectionParameters.textbook()
EULER_GAMMA = 0.5772156649015329


# ---------------------------------------------------------------------------
# Independent helpers (no code shared with the package)
# ---------------------------------------------------------------------------


def theodorsen_bessel(k):
    """C = F + iG in the real Bessel-function form (J, Y of the first and second kind)."""
    j0, j1, y0, y1 = special.j0(k), special.j1(k), special.y0(k), special.y1(k)
    den = (j1 + y0) ** 2 + (y1 - j0) ** 2
    return (j1 * (j1 + y0) + y1 * (y1 - j0)) / den - 1j * (y1 * y0 + j1 * j0) / den


def flutter_determinant_coefficients(k, p: SectionParameters):
    """Coefficients (c2, c1, c0) of the flutter determinant, quadratic in X = (ω_α/ω)².

    Smilg–Wasserman aerodynamic coefficients (L_h, L_α, M_h, M_α) about mid-chord
    moved to the elastic axis; harmonic motion, loads over πρb³ω² and πρb⁴ω².
    """
    c = theodorsen_bessel(k)
    lh = 1 - 2j * c / k
    la = 0.5 - 1j * (1 + 2 * c) / k - 2 * c / k**2
    mh = 0.5
    ma = 0.375 - 1j / k
    e = 0.5 + p.a
    l_xi, l_alpha = lh, la - e * lh
    m_xi, m_alpha = mh - e * lh, ma - e * (la + mh) + e**2 * lh
    plunge, pitch = p.mu * p.sigma**2, p.mu * p.r_alpha2
    c2 = plunge * pitch
    c1 = -plunge * (pitch + m_alpha) - pitch * (p.mu + l_xi)
    c0 = (p.mu + l_xi) * (pitch + m_alpha) - (p.mu * p.x_alpha + l_alpha) * (p.mu * p.x_alpha + m_xi)
    return c2, c1, c0


def determinant_flutter(p: SectionParameters):
    """Theodorsen's method: k at which the determinant has a real root X > 0.

    c2 is real, so a real root X satisfies Im(c1) X + Im(c0) = 0 and then the
    real part; the flutter k are the zeros of the real part at that X.
    Returns (U_F/(b ω_α), ω_F/ω_α) of the lowest flutter speed.
    """

    def real_root(k):
        c2, c1, c0 = flutter_determinant_coefficients(k, p)
        x = -c0.imag / c1.imag
        return x, c2.real * x**2 + c1.real * x + c0.real

    ks = np.geomspace(3.0, 0.005, 3000)
    values = np.array([real_root(k)[1] for k in ks])
    best = (math.inf, None)
    for i in np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]:
        k = brentq(lambda q: real_root(q)[1], ks[i + 1], ks[i], xtol=1e-15, rtol=1e-15)
        x = real_root(k)[0]
        if x > 0 and 1 / (k * math.sqrt(x)) < best[0]:
            best = (1 / (k * math.sqrt(x)), 1 / math.sqrt(x))
    return best


def in_vacuo_frequencies(p: SectionParameters):
    """Roots Ω = ω/ω_α of (r² − x²) Ω⁴ − r² (1 + σ²) Ω² + r² σ² = 0."""
    r2, x, s = p.r_alpha2, p.x_alpha, p.sigma
    return np.sqrt(np.sort(np.roots([r2 - x**2, -r2 * (1 + s**2), r2 * s**2]).real))


# ---------------------------------------------------------------------------
# Section parameters and structure
# ---------------------------------------------------------------------------


def test_presets():
    assert (LPW.mu, LPW.a, LPW.x_alpha, LPW.r_alpha2, LPW.sigma) == (100.0, -0.5, 0.25, 0.25, 0.2)
    assert (TEXTBOOK.a, TEXTBOOK.x_alpha, TEXTBOOK.r_alpha2, TEXTBOOK.sigma, TEXTBOOK.mu) == (
        -0.2,
        0.1,
        0.24,
        0.4,
        20.0,
    )
    assert SectionParameters.lee_price_wong(beta_alpha=3.0).beta_alpha == 3.0


@pytest.mark.parametrize(
    "field, value",
    [
        ("mu", 0.0),
        ("mu", -5.0),
        ("r_alpha2", 0.0625),  # = x_alpha² for LPW: zero inertia about the CG
        ("r_alpha2", 0.01),
        ("sigma", 0.0),
        ("sigma", -0.2),
        ("a", 1.0),
        ("a", -1.5),
        ("mu", math.nan),
        ("x_alpha", math.inf),
        ("sigma", True),
        ("mu", "100"),
        ("zeta_h", -0.01),
        ("zeta_alpha", -1e-3),
        ("freeplay", -0.01),
        ("beta_alpha", math.nan),
        ("alpha0", math.inf),
    ],
)
def test_bad_section_parameters_name_the_value(field, value):
    with pytest.raises(ValueError, match=field):
        dataclasses.replace(LPW, **{field: value})


def test_structural_matrices_give_the_natural_frequencies_and_damping():
    b, rho, w_alpha = 0.3, 1.2, 40.0
    p = dataclasses.replace(TEXTBOOK, zeta_h=0.02, zeta_alpha=0.03)
    mass, stiffness = p.mass_matrix(b, rho), p.stiffness_matrix(b, rho, w_alpha)
    # coupled in-vacuo frequencies scale with ω_α and do not depend on b or ρ
    w = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real))
    np.testing.assert_allclose(w / w_alpha, in_vacuo_frequencies(p), rtol=1e-12)
    # with the CG on the EA each degree of freedom is an oscillator of its own ratio ζ
    q = dataclasses.replace(p, x_alpha=0.0)
    m, c, k = q.mass_matrix(b, rho), q.damping_matrix(b, rho, w_alpha), q.stiffness_matrix(b, rho, w_alpha)
    for i, (zeta, omega) in enumerate([(q.zeta_h, q.sigma * w_alpha), (q.zeta_alpha, w_alpha)]):
        roots = np.roots([m[i, i], c[i, i], k[i, i]])
        np.testing.assert_allclose(np.abs(roots), omega, rtol=1e-12)
        np.testing.assert_allclose(-roots.real / np.abs(roots), zeta, rtol=1e-12)
    # the nondimensional matrices are the dimensional ones over m with b = ω_α = 1
    dim = [p.mass_matrix(1.0, rho), p.damping_matrix(1.0, rho, 1.0), p.stiffness_matrix(1.0, rho, 1.0)]
    for nondim, full in zip(p.nondimensional_matrices(), dim, strict=True):
        np.testing.assert_allclose(nondim, full / p.mass(1.0, rho), rtol=1e-14)


def test_pitch_restoring_function_cubic_freeplay_preload():
    alpha = np.linspace(-0.5, 0.5, 101)
    cubic = SectionParameters.lee_price_wong(beta_alpha=3.0)
    np.testing.assert_allclose(cubic.pitch_restoring_function(alpha), alpha + 3 * alpha**3, rtol=1e-14)
    np.testing.assert_allclose(cubic.pitch_restoring_function(-alpha), -cubic.pitch_restoring_function(alpha))
    gap = SectionParameters.lee_price_wong(freeplay=0.1, beta_alpha=2.0)
    f = gap.pitch_restoring_function(alpha)
    assert np.all(f[np.abs(alpha) <= 0.1] == 0)
    d = np.abs(alpha) - 0.1
    np.testing.assert_allclose(f[d > 0], np.sign(alpha[d > 0]) * (d[d > 0] + 2 * d[d > 0] ** 3), rtol=1e-14)
    preload = SectionParameters.lee_price_wong(alpha0=0.05, beta_alpha=3.0)
    np.testing.assert_allclose(preload.pitch_restoring_function(alpha + 0.05), cubic.pitch_restoring_function(alpha))
    k_alpha = cubic.stiffness_matrix(0.2, 1.1, 30.0)[1, 1]
    np.testing.assert_allclose(cubic.restoring_moment(alpha, 0.2, 1.1, 30.0), k_alpha * (alpha + 3 * alpha**3))


# ---------------------------------------------------------------------------
# Theodorsen's function and loads
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("k, expected", [(0.1, 0.8319 - 0.1723j), (0.5, 0.5979 - 0.1507j), (1.0, 0.5394 - 0.1003j)])
def test_theodorsen_function_tabulated_values(k, expected):
    c = complex(theodorsen_function(k))
    assert abs(c.real - expected.real) <= 5e-5 and abs(c.imag - expected.imag) <= 5e-5


def test_theodorsen_function_matches_bessel_form_and_asymptotes():
    k = np.geomspace(1e-3, 1e3, 400)
    np.testing.assert_allclose(theodorsen_function(k), theodorsen_bessel(k), rtol=1e-12, atol=1e-14)
    # small k: C ≈ 1 − πk/2 + i k (ln(k/2) + γ), error O(k² ln² k)
    small = 1e-6
    approx = 1 - math.pi * small / 2 + 1j * small * (math.log(small / 2) + EULER_GAMMA)
    assert abs(complex(theodorsen_function(small)) - approx) <= 10 * small**2 * math.log(small) ** 2
    # large k: C ≈ 1/2 − i/(8k), error O(1/k²)
    large = 1e4
    assert abs(complex(theodorsen_function(large)) - (0.5 - 1j / (8 * large))) <= 1 / large**2
    assert theodorsen_function(0.0) == 1.0 and theodorsen_function(np.inf) == 0.5


def test_theodorsen_function_trends():
    k = np.geomspace(1e-4, 1e3, 2000)
    c = theodorsen_function(k)
    assert np.all(np.diff(c.real) < 0)  # F falls from 1 to 1/2
    assert np.all(np.diff(np.abs(c)) < 0)  # |C| falls monotonically
    assert np.all(c.imag < 0)  # the circulatory lift lags
    lag = -np.angle(c)
    peak = np.argmax(lag)
    assert 0 < peak < len(k) - 1
    assert np.all(np.diff(lag[: peak + 1]) > 0) and np.all(np.diff(lag[peak:]) < 0)  # one maximum of the lag


def test_jones_approximation_is_close_and_has_the_same_limits():
    k = np.geomspace(1e-4, 1e3, 1000)
    assert np.max(np.abs(jones_circulation_function(k) - theodorsen_function(k))) < 0.02
    assert jones_circulation_function(0.0) == 1.0 and jones_circulation_function(np.inf) == 0.5


@pytest.mark.parametrize("bad", [-0.1, math.nan, 1j, "0.1", True, [0.1, -1.0]])
def test_bad_reduced_frequency(bad):
    with pytest.raises(ValueError, match="reduced frequency"):
        theodorsen_function(bad)


def test_loads_quasi_steady_and_apparent_mass_limits():
    b, rho, U, a = 0.4, 1.2, 30.0, -0.3
    # k → 0: steady thin-airfoil lift 2πρU²bα acting at the quarter chord
    lift, moment = theodorsen_loads(0.0, 0.01, 1e-7, a, b=b, rho=rho, U=U)
    steady = 2 * math.pi * rho * U**2 * b * 0.01
    assert abs(lift / steady - 1) < 1e-5
    assert abs(moment / (b * (a + 0.5) * steady) - 1) < 1e-5
    # k → ∞ in plunge: the apparent mass πρb² of the flat plate, L → πρb² ḧ
    k = 1e5
    omega = k * U / b
    lift, _ = theodorsen_loads(1e-3, 0.0, k, a, b=b, rho=rho, U=U)
    assert abs(lift / (math.pi * rho * b**2 * (-(omega**2)) * 1e-3) - 1) < 1e-4


def test_loads_obey_rigid_body_kinematics_when_the_axis_moves():
    """The same motion described about two axes: same lift, moment shifted by d·L."""
    b, rho, U, k = 0.5, 1.0, 20.0, 0.3
    h1, alpha = 0.01 + 0.004j, 0.02 - 0.01j
    a1, a2 = -0.4, 0.3
    lift1, moment1 = theodorsen_loads(h1, alpha, k, a1, b=b, rho=rho, U=U)
    h2 = h1 + (a2 - a1) * b * alpha  # the aft axis moves down as the nose goes up
    lift2, moment2 = theodorsen_loads(h2, alpha, k, a2, b=b, rho=rho, U=U)
    assert abs(lift2 - lift1) <= 1e-12 * abs(lift1)
    assert abs(moment2 - (moment1 + (a2 - a1) * b * lift1)) <= 1e-12 * abs(moment1)


# ---------------------------------------------------------------------------
# Flutter
# ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def flutter_results():
    out = {}
    for name, p in (("lpw", LPW), ("textbook", TEXTBOOK)):
        for aero, method in (("theodorsen", "pk"), ("theodorsen", "k"), ("jones", "eigen"), ("jones", "pk")):
            out[name, aero, method] = flutter_speed(p, aero, method=method)
    return out


@pytest.mark.parametrize("name", ["lpw", "textbook"])
def test_pk_k_and_jones_methods_agree(flutter_results, name):
    pk, k = flutter_results[name, "theodorsen", "pk"], flutter_results[name, "theodorsen", "k"]
    assert pk.instability == k.instability == "flutter"
    assert abs(pk.speed / k.speed - 1) < 1e-8 and abs(pk.frequency / k.frequency - 1) < 1e-8
    # the Jones state matrix and the p-k method with Jones's C_J(k) are one model, two codes
    eigen, jones_pk = flutter_results[name, "jones", "eigen"], flutter_results[name, "jones", "pk"]
    assert abs(eigen.speed / jones_pk.speed - 1) < 1e-8 and abs(eigen.frequency / jones_pk.frequency - 1) < 1e-8
    # Jones's approximation moves the flutter speed by less than 1 %
    assert abs(eigen.speed / pk.speed - 1) < 0.01
    assert abs(pk.reduced_frequency - pk.frequency / pk.speed) < 1e-15


def test_lee_price_wong_jones_flutter_speed(flutter_results):
    """Lee, Price & Wong (1999): U* = 6.285 with Jones's approximation for their section."""
    assert abs(flutter_results["lpw", "jones", "eigen"].speed - 6.285) <= 5e-4
    assert abs(jones_flutter_speed(SectionParameters.lee_price_wong(beta_alpha=3.0)) - 6.285) <= 5e-4


@pytest.mark.parametrize("name, params", [("textbook", TEXTBOOK), ("lpw", LPW)])
def test_flutter_speed_against_the_flutter_determinant(flutter_results, name, params):
    speed, frequency = determinant_flutter(params)
    result = flutter_results[name, "theodorsen", "pk"]
    assert abs(result.speed / speed - 1) < 1e-6
    assert abs(result.frequency / frequency - 1) < 1e-6


def test_flutter_curves_cross_zero_damping_at_the_flutter_speed(flutter_results):
    result = flutter_results["textbook", "theodorsen", "pk"]
    damping = result.curve_damping[:, result.mode]
    speeds = result.curve_speed[:, result.mode]
    below, above = speeds < result.speed, speeds > result.speed
    assert damping[below][-1] < 0 < damping[above][0]
    assert np.all(result.curve_decay_rate[below] <= 0)
    with pytest.raises(ValueError):
        result.curve_damping[0, 0] = 1.0  # the result's arrays are read-only


def test_infinite_mass_ratio_gives_the_in_vacuo_modes():
    p = dataclasses.replace(TEXTBOOK, mu=1e10)
    result = flutter_speed(p, speeds=[0.5, 1.0, 2.0])
    for row in range(3):
        np.testing.assert_allclose(result.curve_frequency[row], in_vacuo_frequencies(p), rtol=1e-7)
        assert np.all(np.abs(result.curve_decay_rate[row]) < 1e-7)
    # and with the CG on the EA the two oscillators are the uncoupled ones, with their own damping
    q = dataclasses.replace(p, x_alpha=0.0, zeta_h=0.02, zeta_alpha=0.03)
    result = flutter_speed(q, speeds=[0.5, 1.0])
    for row in range(2):
        roots = result.curve_decay_rate[row] + 1j * result.curve_frequency[row]
        np.testing.assert_allclose(np.abs(roots), [q.sigma, 1.0], rtol=1e-7)
        np.testing.assert_allclose(-roots.real / np.abs(roots), [0.02, 0.03], rtol=1e-6)


def test_mass_balance_raises_the_flutter_speed_until_it_is_gone():
    """Theodorsen (1935): the flutter speed grows as the CG moves forward to the EA.

    With x_α = 0 and the EA at the quarter chord (a = −1/2, LPW) the circulatory
    lift has no moment about the EA, and in the quasi-steady limit the flutter
    determinant (σ² − λ) r² (1 − λ) = 0 has the real roots σ², 1 at every speed:
    no coalescence. Scanned to 6× LPW's flutter speed neither method finds one.
    """
    speeds = [flutter_speed(dataclasses.replace(LPW, x_alpha=x), speed_max=40.0).speed for x in (0.2, 0.1, 0.05, 0.02)]
    assert np.all(np.diff(speeds) > 0)
    balanced = dataclasses.replace(LPW, x_alpha=0.0)
    assert not flutter_speed(balanced, speed_max=40.0).found
    assert not flutter_speed(balanced, "jones", speed_max=40.0).found


def test_jones_divergence_speed_is_the_static_one():
    """A mass-balanced textbook section diverges first: V_D² = μ r_α² / (2 (a + 1/2)) exactly,
    since C_J(0) = C(0) = 1 (static aeroelasticity)."""
    p = dataclasses.replace(TEXTBOOK, x_alpha=-0.05)
    result = flutter_speed(p, "jones")
    assert result.instability == "divergence" and result.frequency == 0.0
    assert abs(result.speed / math.sqrt(p.mu * p.r_alpha2 / (2 * (p.a + 0.5))) - 1) < 1e-9


def test_flutter_argument_errors():
    with pytest.raises(ValueError, match="aero='unsteady' takes no method"):  # the panel model: no p-k options
        typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, aero="unsteady", method="pk")
    with pytest.raises(ValueError, match="aero"):
        typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, aero="vortex")
    with pytest.raises(ValueError, match="method"):
        typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, method="p")
    with pytest.raises(ValueError, match="method"):
        flutter_speed(LPW, "theodorsen", method="eigen")
    with pytest.raises(ValueError, match="mu"):
        typical_section_flutter(-0.5, 0.25, 0.25, 0.2, -1.0)
    with pytest.raises(ValueError, match="speeds"):
        flutter_speed(LPW, speeds=[2.0, 1.0])
    with pytest.raises(ValueError, match="speed_max"):
        flutter_speed(LPW, speed_max=math.nan)
    with pytest.raises(TypeError, match="SectionParameters"):
        flutter_speed({"mu": 100})


# ---------------------------------------------------------------------------
# Jones state space
# ---------------------------------------------------------------------------


def test_jones_steady_response_is_static_aeroelasticity():
    """DC gain −C A⁻¹ B + D against the static balance with the steady lift 2πρU²b α."""
    p, b, w_alpha, U = TEXTBOOK, 0.25, 50.0, 20.0
    system = jones_state_space(p, U, b=b, omega_alpha=w_alpha)
    gain = -np.asarray(system.C) @ np.linalg.solve(system.A, system.B) + system.D
    rho = 1.0  # any: loads and mass scale together at fixed μ
    m = p.mass(b, rho)
    k_h, k_alpha = m * (p.sigma * w_alpha) ** 2, m * p.r_alpha2 * b**2 * w_alpha**2
    q = rho * U**2
    for u in ([0.1, 0.0], [0.0, 0.05]):
        # k_α α = M = 2 q b² ΔC_M + b (a + ½) 2π q b α ;  k_h h = −L = −q b (2π α + ΔC_L)
        alpha = 2 * q * b**2 * u[1] / (k_alpha - 2 * math.pi * q * b**2 * (p.a + 0.5))
        h = -q * b * (2 * math.pi * alpha + u[0]) / k_h
        y = gain @ np.array(u)
        np.testing.assert_allclose(y[:4], [h, alpha, 0.0, 0.0], rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(y[4], 2 * math.pi * alpha + u[0], rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(y[5], (p.a + 0.5) * math.pi * alpha + u[1], rtol=1e-10, atol=1e-14)


def test_jones_similarity_dimensional_eigenvalues_scale_with_the_pitch_frequency():
    b, w_alpha, V = 0.7, 25.0, 4.0
    dimensional = np.linalg.eigvals(jones_state_space(LPW, V * b * w_alpha, b=b, omega_alpha=w_alpha).A)
    nondimensional = jones_eigenvalues(LPW, V)
    np.testing.assert_allclose(np.sort_complex(dimensional), np.sort_complex(w_alpha * nondimensional), rtol=1e-10)


def test_jones_nonlinear_rhs_adds_the_spring_moment_through_the_total_inertia():
    p = SectionParameters.lee_price_wong(beta_alpha=3.0)
    b, w_alpha, U = 0.3, 20.0, 35.0
    system = jones_state_space(p, U, b=b, omega_alpha=w_alpha)
    x = np.array([0.01, 0.2, -0.3, 0.5, 0.1, -0.05])
    linear = jones_state_space(dataclasses.replace(p, beta_alpha=0.0), U, b=b, omega_alpha=w_alpha)
    np.testing.assert_allclose(linear.nonlinear_rhs(0.0, x), linear.A @ x, rtol=1e-14)
    rho = 1.0
    apparent = math.pi * rho * b**2 * np.array([[1, -b * p.a], [-b * p.a, b**2 * (0.125 + p.a**2)]])
    inertia = p.mass_matrix(b, rho) + apparent
    extra_moment = -p.stiffness_matrix(b, rho, w_alpha)[1, 1] * 3.0 * x[1] ** 3
    expected = system.A @ x
    expected[2:4] += np.linalg.solve(inertia, [0.0, extra_moment])
    np.testing.assert_allclose(system.nonlinear_rhs(0.0, x), expected, rtol=1e-12)
    u = np.array([0.02, -0.01])
    np.testing.assert_allclose(system.nonlinear_rhs(0.0, x, u) - system.nonlinear_rhs(0.0, x), system.B @ u, atol=1e-12)
    assert system.state_names[:4] == ("h", "alpha", "h_dot", "alpha_dot") and len(system.state_names) == 6
    assert system.input_names == ("delta_C_L", "delta_C_M") and system.output_names[4:] == ("C_L", "C_M")


def test_jones_state_space_errors():
    with pytest.raises(ValueError, match="U"):
        jones_state_space(LPW, 0.0)
    with pytest.raises(ValueError, match="omega_alpha"):
        jones_state_space(LPW, 1.0, omega_alpha=-1.0)
    with pytest.raises(TypeError, match="SectionParameters"):
        jones_state_space((0.1, 0.2), 1.0)


# ---------------------------------------------------------------------------
# Limit cycles
# ---------------------------------------------------------------------------

CUBIC = SectionParameters.lee_price_wong(beta_alpha=3.0)


@pytest.fixture(scope="module")
def cubic_flutter_speed():
    return jones_flutter_speed(CUBIC)


@pytest.fixture(scope="module")
def cubic_cycles(cubic_flutter_speed):
    return {r: section_lco(CUBIC, r, flutter_speed_value=cubic_flutter_speed) for r in (1.01, 1.05, 1.1, 1.2)}


@pytest.mark.parametrize("ratio", [1.05, 1.1, 1.2])
def test_harmonic_balance_matches_time_integration(cubic_cycles, ratio):
    cycle = cubic_cycles[ratio]
    assert cycle.status == "lco" and cycle.found and cycle.bounded
    (hb,) = cycle.harmonic_balance
    assert hb.stable and hb.n_harmonics == 3
    assert abs(hb.pitch_amplitude / cycle.pitch_amplitude - 1) < 2e-3
    assert abs(hb.plunge_amplitude / cycle.plunge_amplitude - 1) < 2e-3
    assert abs(hb.frequency / cycle.frequency - 1) < 1e-3
    assert abs(cycle.pitch_mean) < 1e-6 * cycle.pitch_amplitude  # odd spring: symmetric cycle


def test_describing_function_is_exact_at_onset_and_harmonics_correct_it(cubic_cycles):
    errors = [
        abs(cubic_cycles[r].harmonic_balance[0].describing_function_amplitude / cubic_cycles[r].pitch_amplitude - 1)
        for r in (1.01, 1.05, 1.2)
    ]
    assert errors[0] < 3e-3 and errors[0] < errors[1] < errors[2]
    refined = abs(cubic_cycles[1.2].harmonic_balance[0].pitch_amplitude / cubic_cycles[1.2].pitch_amplitude - 1)
    assert refined < errors[2] / 10
    a = np.array([0.05, 0.2, 0.4])
    np.testing.assert_allclose(describing_function(CUBIC, a), 1 + 0.75 * 3.0 * a**2, rtol=1e-13)
    gap = SectionParameters.lee_price_wong(freeplay=0.02)
    r = gap.freeplay / a
    np.testing.assert_allclose(
        describing_function(gap, a), 1 - (2 / math.pi) * (np.arcsin(r) + r * np.sqrt(1 - r**2)), rtol=1e-12
    )


def test_supercritical_amplitude_grows_as_the_square_root_of_the_excess_speed(cubic_flutter_speed):
    """Hopf bifurcation: A ∝ √(U/U_F − 1) near onset (time integration only)."""
    eps = np.array([0.005, 0.01, 0.02])
    amps = [section_lco(CUBIC, 1 + e, flutter_speed_value=cubic_flutter_speed, harmonic_balance=False) for e in eps]
    assert all(a.status == "lco" for a in amps)
    slopes = np.diff(np.log([a.pitch_amplitude for a in amps])) / np.diff(np.log(eps))
    assert np.all(np.abs(slopes - 0.5) < 0.02)
    assert abs(slopes[0] - 0.5) < abs(slopes[1] - 0.5)


def test_cubic_amplitude_scales_as_one_over_root_beta(cubic_cycles, cubic_flutter_speed):
    """F = α + β α³: x → c x maps the β solution onto β/c², so A(4β) = A(β)/2 exactly."""
    base = cubic_cycles[1.1]
    stiffer = section_lco(
        dataclasses.replace(CUBIC, beta_alpha=12.0),
        1.1,
        initial_state=np.array([0, 0.05, 0, 0, 0, 0]) / 2,
        flutter_speed_value=cubic_flutter_speed,
        harmonic_balance=False,
    )
    assert abs(2 * stiffer.pitch_amplitude / base.pitch_amplitude - 1) < 1e-4
    assert abs(2 * stiffer.plunge_amplitude / base.plunge_amplitude - 1) < 1e-4
    assert abs(stiffer.frequency / base.frequency - 1) < 1e-4


def test_hardening_spring_below_flutter_returns_to_rest(cubic_flutter_speed):
    result = section_lco(CUBIC, 0.9, initial_state=[0, 0.02, 0, 0, 0, 0], flutter_speed_value=cubic_flutter_speed)
    assert result.status == "decayed" and not result.found and result.pitch_amplitude == 0.0
    assert result.harmonic_balance == ()


def test_softening_spring_unstable_cycle_separates_decay_from_escape():
    """Subcritical: below U_F harmonic balance finds an unstable cycle; starting just inside it
    the motion decays, just outside it escapes. (Searched up to 0.5 rad: F = α − 3α³ turns
    back at α = 1/√3.)"""
    soft = SectionParameters.lee_price_wong(beta_alpha=-3.0)
    uf = jones_flutter_speed(soft)
    (branch,) = harmonic_balance_lco(soft, 0.95, flutter_speed_value=uf, max_pitch=0.5)
    assert not branch.stable and branch.n_harmonics == 3
    options = {"flutter_speed_value": uf, "harmonic_balance": False}
    inside = section_lco(soft, 0.95, initial_state=0.99 * branch.state(0.0), **options)
    outside = section_lco(soft, 0.95, initial_state=1.01 * branch.state(0.0), **options)
    assert inside.status == "decayed"
    assert outside.status == "unbounded" and not outside.bounded


@pytest.fixture(scope="module")
def freeplay_cycle():
    gap = SectionParameters.lee_price_wong(freeplay=math.radians(0.5))
    return gap, section_lco(gap, 0.8, initial_state=[0, 0.03, 0, 0, 0, 0])


def test_freeplay_gives_a_limit_cycle_below_the_flutter_speed(freeplay_cycle):
    gap, cycle = freeplay_cycle
    assert np.max(jones_eigenvalues(gap, cycle.speed).real) < 0  # the linear section is stable here
    assert cycle.status == "lco" and cycle.pitch_amplitude > gap.freeplay
    stable = cycle.stable_harmonic_balance
    assert abs(stable.pitch_amplitude / cycle.pitch_amplitude - 1) < 5e-3


def test_freeplay_amplitude_is_proportional_to_the_gap(freeplay_cycle):
    """A piecewise-linear spring is homogeneous: doubling δ (and the start) doubles the cycle."""
    gap, cycle = freeplay_cycle
    wider = section_lco(
        dataclasses.replace(gap, freeplay=2 * gap.freeplay),
        0.8,
        initial_state=[0, 0.06, 0, 0, 0, 0],
        flutter_speed_value=cycle.flutter_speed,
        harmonic_balance=False,
    )
    assert abs(wider.pitch_amplitude / (2 * cycle.pitch_amplitude) - 1) < 1e-4
    assert abs(wider.plunge_amplitude / (2 * cycle.plunge_amplitude) - 1) < 1e-4


def test_sweep_continues_from_the_previous_state(cubic_cycles, cubic_flutter_speed):
    sweep = lco_sweep(CUBIC, [1.1, 1.05], "both", flutter_speed_value=cubic_flutter_speed, harmonic_balance=False)
    assert sweep.direction == ("up", "up", "down", "down")
    np.testing.assert_allclose(sweep.U_ratio, [1.05, 1.1, 1.1, 1.05])
    # a supercritical branch is single-valued: up and down agree with the isolated points
    for ratio, amplitude in zip(sweep.U_ratio, sweep.pitch_amplitude, strict=True):
        assert abs(amplitude / cubic_cycles[float(ratio)].pitch_amplitude - 1) < 1e-4
    for before, after in zip(sweep.points[:-1], sweep.points[1:], strict=True):
        np.testing.assert_array_equal(after.initial_state, before.final_state)


def test_freeplay_hysteresis_rest_going_up_cycle_coming_down():
    gap = SectionParameters.textbook(freeplay=0.01)
    uf = jones_flutter_speed(gap)
    up = lco_sweep(
        gap, [0.6, 0.8], "up", initial_state=[0, 0.005, 0, 0, 0, 0], flutter_speed_value=uf, harmonic_balance=False
    )
    top = section_lco(gap, 0.95, flutter_speed_value=uf, harmonic_balance=False)
    down = lco_sweep(
        gap, [0.8, 0.6], "down", initial_state=top.final_state, flutter_speed_value=uf, harmonic_balance=False
    )
    assert up.status == ("decayed", "decayed")
    assert down.status == ("lco", "lco") and np.all(down.pitch_amplitude > gap.freeplay)


def test_lco_argument_errors():
    with pytest.raises(ValueError, match="U_ratio"):  # checked before the panel model runs
        typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, -1.1, aero="unsteady")
    with pytest.raises(ValueError, match="aero"):
        typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, aero="theodorsen")
    with pytest.raises(ValueError, match="U_ratio"):
        section_lco(CUBIC, -1.0)
    with pytest.raises(ValueError, match="U_ratio"):
        section_lco(CUBIC, math.nan)
    with pytest.raises(ValueError, match="initial_state"):
        section_lco(CUBIC, 1.1, initial_state=[0.0, 0.1])
    with pytest.raises(ValueError, match="beta_alpha"):
        typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, math.inf, 1.1)
    with pytest.raises(ValueError, match="alpha0"):
        harmonic_balance_lco(dataclasses.replace(CUBIC, alpha0=0.01), 1.1)
    with pytest.raises(ValueError, match="direction"):
        lco_sweep(CUBIC, [1.1], "sideways")
    with pytest.raises(ValueError, match="U_ratios"):
        lco_sweep(CUBIC, [])
    with pytest.raises(ValueError, match="no flutter"):
        jones_flutter_speed(dataclasses.replace(LPW, x_alpha=0.0))
