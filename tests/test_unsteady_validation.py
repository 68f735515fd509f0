"""The unsteady panel method against classical unsteady theory: Wagner's
indicial lift, Theodorsen's function, typical-section flutter and limit cycles
(flutter_env.analysis.panel_loads and section_unsteady).

The default run checks the references and tools (exact Wagner function in two
independent forms, the C(k) extraction against Theodorsen's loads, the
independent flutter determinant, the p-k hook, the describing-function LCO,
the matrix pencil). The full validations are slow-marked (``pytest -m slow``):
each asserts against an exact or independent value with the tolerance its
measurement in scripts/validate_unsteady.py (docs/unsteady_validation.md)
supports."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from flutter_env import Airfoil
from flutter_env.analysis import (
    MeasuredCirculation,
    aerodynamic_matrix,
    flutter_speed,
    harmonic_balance_lco,
    harmonic_run,
    jones_circulation_function,
    panel_circulation,
    panel_flutter_speed,
    panel_section_lco,
    pk_with_circulation,
    section_lco,
    theodorsen_function,
    theodorsen_loads,
    typical_section_flutter,
    typical_section_lco,
    wagner_lift,
)
from flutter_env.analysis.panel_loads import HarmonicRun, circulation_from_lift
from flutter_env.analysis.panel_section import _extrema
from flutter_env.geometry import thin_section
from flutter_env.signals import matrix_pencil
from flutter_env.structure import SectionParameters
from flutter_env.theory import flutter_determinant, jones_wagner_function, wagner_function

from validation_tools import (
    FLUTTER_SETS,
    MeasuredAerodynamics,
    convergence_order,
    describing_function_lco,
    wagner_function_garrick,
)

TEXTBOOK, LPW = FLUTTER_SETS["textbook"], FLUTTER_SETS["LPW"]
# parameter sets nothing was tuned on (the model's resolution was chosen from Wagner and C(k))
SET_A, SET_C = FLUTTER_SETS["A"], FLUTTER_SETS["C"]


# ---------------------------------------------------------------------------
# References and tools (default run)
# ---------------------------------------------------------------------------


def test_wagner_function_two_independent_forms_agree():
    s = np.array([0.5, 1.0, 2.0, 5.0, 10.0, 20.0])
    # the branch-cut (Laplace) integral and Garrick's Fourier integral: two forms of C(k)
    np.testing.assert_allclose(wagner_function(s), wagner_function_garrick(s), atol=2e-6)
    assert wagner_function(0.0) == pytest.approx(0.5, abs=1e-12)  # half the lift at once
    # far from the start 1 - Φ ~ 1/s (the branch-cut density tends to 1 at x = 0)
    assert 1e4 * (1 - wagner_function(1e4)) == pytest.approx(1.0, rel=2e-3)


def test_jones_approximation_is_within_one_percent_of_wagner():
    """Off by up to 1 % of the final lift: 0.96 % near s = 80 (its exponentials
    tend to 1 faster than Φ's 1/s); relative to Φ(s), 1.08 % near s = 0.85."""
    s = np.concatenate([np.linspace(0.0, 1.5, 31), np.linspace(2.0, 20.0, 10), np.linspace(40.0, 140.0, 51)])
    exact, jones = wagner_function(s), jones_wagner_function(s)
    assert 0.0095 < np.max(np.abs(jones - exact)) < 0.0097
    assert 60 < s[np.argmax(np.abs(jones - exact))] < 100
    assert 0.0107 < np.max(np.abs(jones / exact - 1)) < 0.0109


@pytest.mark.parametrize("motion", ["pitch", "plunge"])
@pytest.mark.parametrize("k", [0.05, 0.3, 1.0])
@pytest.mark.parametrize("a", [-0.5, 0.2])
def test_circulation_extraction_inverts_theodorsens_loads(motion, k, a):
    """Theodorsen's lift (theodorsen_loads, another implementation) in, C(k) out."""
    A = 0.01
    h, alpha = (-1j * A, 0.0) if motion == "plunge" else (0.0, -1j * A)  # A sin ωt = Re(-iA e^{iωt})
    lift, _ = theodorsen_loads(h, alpha, k, a)
    C = circulation_from_lift(complex(lift), k, motion, A, a, 2 * math.pi)
    assert abs(C - complex(theodorsen_function(k))) <= 1e-12
    # with another lift slope the circulatory part is rescaled, the apparent mass kept
    lift, _ = theodorsen_loads(h, alpha, k, a, circulation=lambda q: 1.1 * theodorsen_function(q))
    C = circulation_from_lift(complex(lift), k, motion, A, a, 1.1 * 2 * math.pi)
    assert abs(C - complex(theodorsen_function(k))) <= 1e-12


def test_flutter_determinant_is_independent_and_agrees_with_pk():
    """Theodorsen's flutter determinant solved directly (own loads and root finding)."""
    for p in (TEXTBOOK, SET_C):
        speed, frequency = flutter_determinant(p)
        pk = flutter_speed(p)
        assert abs(pk.speed / speed - 1) < 1e-8 and abs(pk.frequency / frequency - 1) < 1e-8


def test_pk_finds_a_flutter_speed_that_is_a_grid_point():
    """A speed grid through Theodorsen's own U_F (LPW: the grid point's decay rate is zero to
    round-off, and re-solved it may come out +0): the flutter point is that grid point."""
    reference = flutter_speed(LPW)
    grid = flutter_speed(LPW, speeds=reference.speed * np.linspace(0.8, 1.2, 81))
    assert grid.speed == pytest.approx(reference.speed, rel=1e-9)
    assert grid.frequency == pytest.approx(reference.frequency, rel=1e-9)


def test_pk_circulation_hook():
    p, speeds = TEXTBOOK, np.linspace(1.6, 2.6, 21)
    base = flutter_speed(p, speeds=speeds)
    same = flutter_speed(p, speeds=speeds, circulation=theodorsen_function)
    assert same.speed == base.speed and same.frequency == base.frequency
    jones = flutter_speed(p, "jones", method="pk", speeds=speeds)
    hooked = flutter_speed(p, speeds=speeds, circulation=jones_circulation_function)
    assert abs(hooked.speed / jones.speed - 1) < 1e-12
    with pytest.raises(ValueError, match="circulation"):
        flutter_speed(p, "jones", method="eigen", circulation=theodorsen_function)
    with pytest.raises(ValueError, match="circulation"):
        flutter_speed(p, circulation=1.0)


def test_measured_circulation_interpolates_and_pickles():
    k = np.array([0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2])
    between = np.geomspace(0.05, 1.2, 200)

    def ratio(q):  # smooth in ln k, as the panel model's C/C_T is (docs/unsteady_validation.md)
        return 1.02 - 0.01j * q / (1 + q) - 0.005 * np.log(q)

    measured = MeasuredCirculation(k, ratio(k) * theodorsen_function(k))
    np.testing.assert_allclose(measured(k), ratio(k) * theodorsen_function(k), rtol=1e-14)
    assert np.max(np.abs(measured(between) - ratio(between) * theodorsen_function(between))) < 1e-5  # 5e-6
    assert measured(0.0) == pytest.approx(ratio(0.05))  # held constant beyond the range: C(0) = R(k_min)
    again = pickle.loads(pickle.dumps(measured))
    np.testing.assert_array_equal(again(between), measured(between))
    # Jones's C_J sampled at 20 points: the p-k flutter speed of the Jones model (measured 3e-4, 9e-5)
    nodes = np.geomspace(0.01, 3.0, 20)
    jones = MeasuredCirculation(nodes, jones_circulation_function(nodes))
    for p, speeds in ((TEXTBOOK, np.linspace(1.6, 2.6, 21)), (LPW, np.linspace(4.0, 8.0, 21))):
        via = flutter_speed(p, speeds=speeds, circulation=jones).speed
        assert abs(via / flutter_speed(p, "jones", method="pk", speeds=speeds).speed - 1) < 5e-4
    with pytest.raises(ValueError, match="increasing"):
        MeasuredCirculation([0.2, 0.1], [1.0, 1.0])


def _theodorsen_runs(k_values):
    """HarmonicRun records carrying Theodorsen's own first harmonics (lift and quarter-chord
    moment, theodorsen_loads) of the motions A sin ωt, as a panel run would record them."""
    runs = []
    for k in k_values:
        for motion, A in (("plunge", 0.02), ("pitch", 0.01)):
            h, alpha = (-1j * A, 0.0) if motion == "plunge" else (0.0, -1j * A)  # A sin ωt = Re(-iA e^{iωt})
            lift, moment = theodorsen_loads(h, alpha, k, -0.5)
            C = complex(theodorsen_function(k))
            runs.append(
                HarmonicRun(k, motion, A, -0.5, None, complex(lift), complex(moment), 2 * math.pi, C, C, 0.05, 80, 0, 4)
            )
    return runs


def test_measured_loads_move_to_any_elastic_axis_and_give_theodorsens_flutter():
    """Theodorsen's quarter-chord loads in, MeasuredAerodynamics out: its transfer to the axis at
    a must be Theodorsen's matrix built at a directly (theodorsen.aerodynamic_matrix), and the
    p-k method with it must find the flutter determinant's speed."""
    nodes = np.geomspace(0.02, 3.0, 25)
    loads = MeasuredAerodynamics.from_runs(_theodorsen_runs(nodes))
    for a in (-0.5, -0.2, 0.0, 0.3):
        for k in (0.02, 0.137, 0.5, 2.2):  # at nodes and between them: the ratio to Theodorsen is 1
            direct = aerodynamic_matrix(k, a)
            assert np.max(np.abs(loads.aerodynamic_matrix(k, a) - direct)) <= 1e-12 * np.max(np.abs(direct))
    for p, speeds in ((TEXTBOOK, np.linspace(1.6, 2.6, 21)), (SET_C, None)):
        independent, frequency = flutter_determinant(p)
        via = flutter_speed(p, speeds=speeds, circulation=loads)
        assert abs(via.speed / independent - 1) < 1e-8 and abs(via.frequency / frequency - 1) < 1e-8
    # a lift 5 % larger everywhere (C and apparent mass) is a section 5 % denser in air: μ/1.05
    scaled = MeasuredAerodynamics(loads.k, loads.transfer * 1.05)
    lighter = dataclasses.replace(TEXTBOOK, mu=TEXTBOOK.mu / 1.05)
    assert flutter_speed(TEXTBOOK, speeds=np.linspace(1.4, 2.6, 25), circulation=scaled).speed == pytest.approx(
        flutter_determinant(lighter)[0], rel=1e-8
    )


def test_measured_loads_argument_errors():
    runs = _theodorsen_runs([0.1, 0.3])
    with pytest.raises(ValueError, match="plunge run and a quarter-chord pitch run"):
        MeasuredAerodynamics.from_runs(runs[:3])
    with pytest.raises(ValueError, match="quarter-chord pitch"):
        MeasuredAerodynamics.from_runs([*runs[:3], dataclasses.replace(runs[3], a=0.0)])
    with pytest.raises(ValueError, match="increasing"):
        MeasuredAerodynamics([0.3, 0.1], np.ones((2, 2, 2)))
    with pytest.raises(ValueError, match="shapes"):
        MeasuredAerodynamics([0.1, 0.3], np.ones((2, 2)))


def _jones_section_ode(a, x_alpha, r_alpha2, sigma, mu, speed):
    """The typical section on Theodorsen's loads with R. T. Jones's Wagner function
    φ(s) = 1 − ψ₁e^{−ε₁s} − ψ₂e^{−ε₂s}, written out here (not the package's state space).

    Time s = U t / b, ξ = h/b. The circulatory lift 2πρU²b Γ with Γ = φ(0) Q + Σ ψᵢεᵢ zᵢ,
    zᵢ' = Q − εᵢ zᵢ (Duhamel's integral of φ' against the ¾-chord downwash
    Q = ξ' + α + (½ − a) α', the flow at rest at s = 0); apparent mass into the mass
    matrix. Returns the linear state matrix of (ξ, α, ξ', α', z₁, z₂) and the mass matrix."""
    psi, eps = (0.165, 0.335), (0.0455, 0.3)
    mass = np.array([[1 + 1 / mu, x_alpha - a / mu], [x_alpha - a / mu, r_alpha2 + (0.125 + a * a) / mu]])
    Q = np.array([0.0, 1.0, 1.0, 0.5 - a, 0.0, 0.0])
    gamma = (1 - psi[0] - psi[1]) * Q + np.array([0, 0, 0, 0, psi[0] * eps[0], psi[1] * eps[1]])
    force = np.zeros((2, 6))
    force[0, 0] = -((sigma / speed) ** 2)  # plunge: ξ'' + x_α α'' + (σ/U*)² ξ = −(ξ'' + α' − a α'' + 2Γ)/μ
    force[0, 3] = -1 / mu
    force[0] -= 2 / mu * gamma
    force[1, 1] = -r_alpha2 / speed**2  # pitch: … = (a ξ'' − (½ − a) α' − (⅛ + a²) α'' + (1 + 2a) Γ)/μ
    force[1, 3] = -(0.5 - a) / mu
    force[1] += (1 + 2 * a) / mu * gamma
    A = np.zeros((6, 6))
    A[0, 2] = A[1, 3] = 1.0
    A[2:4] = np.linalg.solve(mass, force)
    A[4], A[5] = Q - [0, 0, 0, 0, eps[0], 0], Q - [0, 0, 0, 0, 0, eps[1]]
    return A, mass


def test_jones_lco_against_an_independent_integration():
    """typical_section_lco(aero="jones") against solve_ivp on _jones_section_ode (LPW, β_α = 3):
    U_F from its own eigenvalues (Lee, Price & Wong give U* = 6.285), the pitch amplitude after
    3000 τ (measured agreement 1e-7; the brief asked for 1 %)."""
    a, x_alpha, r_alpha2, sigma, mu, beta = -0.5, 0.25, 0.25, 0.2, 100.0, 3.0

    def growth(v):
        lam = np.linalg.eigvals(_jones_section_ode(a, x_alpha, r_alpha2, sigma, mu, v)[0])
        return np.max(lam[np.abs(lam.imag) > 1e-9].real)

    uf = brentq(growth, 5.0, 7.0, xtol=1e-12)
    assert uf == pytest.approx(6.285, abs=1e-3)
    for ratio in (1.05, 1.2):
        v = ratio * uf
        A, mass = _jones_section_ode(a, x_alpha, r_alpha2, sigma, mu, v)
        cubic = np.linalg.solve(mass, [0.0, -r_alpha2 / v**2 * beta])  # the β α³ part of the pitch spring

        def rhs(s, y, A=A, cubic=cubic):
            dy = A @ y
            dy[2:4] += cubic * y[1] ** 3
            return dy

        end = 3000.0 * v  # τ = ω_α t = s / U*
        sol = solve_ivp(
            rhs, (0, end), [0, 0.05, 0, 0, 0, 0], method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True
        )
        alpha = sol.sol(np.linspace(end - 2 * math.pi * v * 20, end, 100_001))[1]
        amplitude = 0.5 * (alpha.max() - alpha.min())
        result = typical_section_lco(a, x_alpha, r_alpha2, sigma, mu, beta, ratio, aero="jones")
        assert result.status == "lco"
        assert result.flutter_speed == pytest.approx(uf, rel=1e-6)
        assert result.pitch_amplitude == pytest.approx(amplitude, rel=1e-4)


def test_describing_function_lco_matches_the_harmonic_balance():
    """The stiffness-scaling construction on Jones's C(k) against section_lco's describing function."""
    p = SectionParameters.lee_price_wong(beta_alpha=3.0)
    for ratio in (1.05, 1.2):
        amp, freq = describing_function_lco(p, ratio, aero="jones")  # Jones's state-space eigenvalues
        hb = [b for b in harmonic_balance_lco(p, ratio, n_harmonics=1) if b.stable][-1]
        assert amp == pytest.approx(hb.describing_function_amplitude, rel=1e-9)
        assert freq == pytest.approx(hb.frequency, rel=1e-9)


def test_matrix_pencil_recovers_damped_exponentials():
    t = np.arange(300) * 0.1
    poles = np.array([-0.02 + 0.65j, -0.3 + 0.45j, -0.1])
    y1 = (1.0 * np.exp(poles[0] * t) + 0.5j * np.exp(poles[1] * t)).real + 0.2 * np.exp(poles[2] * t).real
    y2 = (0.3 * np.exp(poles[0] * t) - 0.2 * np.exp(poles[1] * t)).real
    found, _, residual = matrix_pencil(np.vstack([y1, y2]), 0.1)
    for p in poles:
        assert np.min(np.abs(found - p)) < 1e-8
    assert residual < 1e-10


def test_convergence_order_and_extrema():
    h = np.array([0.1, 0.05, 0.025])
    order, limit = convergence_order(h, 2.0 + 0.3 * h**2)
    assert order == pytest.approx(2.0, abs=1e-9) and limit == pytest.approx(2.0, abs=1e-12)
    tau = np.linspace(0, 20, 2001)
    x = 0.3 * np.sin(0.9 * tau)
    maxima, minima = _extrema(tau, x, 0.27 * np.cos(0.9 * tau))
    assert len(maxima) == 3 and len(minima) == 3
    assert max(abs(v - 0.3) for _, v in maxima) < 1e-6 and max(abs(v + 0.3) for _, v in minima) < 1e-6


def test_unsteady_branches_argument_errors():
    with pytest.raises(ValueError, match="aero='unsteady' takes no method"):
        typical_section_flutter(-0.2, 0.1, 0.24, 0.4, 20.0, aero="unsteady", method="pk")
    with pytest.raises(TypeError, match="apply to aero='unsteady' only"):
        typical_section_flutter(-0.2, 0.1, 0.24, 0.4, 20.0, dt=0.05)
    with pytest.raises(ValueError, match="U_ratio"):
        typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, -1.0, aero="unsteady")
    with pytest.raises(ValueError, match="initial_state"):
        panel_section_lco(LPW, 1.1, flutter_speed_value=6.2, initial_state=[0.1, 0.2])
    with pytest.raises(ValueError, match="chord 2"):
        harmonic_run(Airfoil.naca4("0002", n_panels=40, chord=1.0), 0.5, "pitch")
    with pytest.raises(ValueError, match="multiple of ds"):
        wagner_lift(thin_section(2, 40), [1.03], ds=0.05)
    with pytest.raises(ValueError, match="thickness"):
        thin_section(0)


# ---------------------------------------------------------------------------
# Full validations (slow)
# ---------------------------------------------------------------------------


@pytest.mark.slow
def test_wagner_within_two_percent_at_every_listed_distance():
    """NACA 0002, n = 120, Δs = 0.05 (measured −1.89, −1.34, −0.74, −0.39, −0.18 % at s = 1-20)."""
    s = np.array([1.0, 2.0, 5.0, 10.0, 20.0])
    got = wagner_lift(thin_section(2, 120), s, ds=0.05)
    np.testing.assert_allclose(got, wagner_function(s), rtol=0.02)


@pytest.mark.slow
def test_wagner_converges_to_the_exact_function_as_ds_and_thickness_vanish():
    """First order in Δs at each thickness (measured orders 1.05-1.23), the Richardson
    limits linear in thickness, and at zero thickness Wagner's function (measured within
    0.01 % at s = 1, 2, 5)."""
    s = np.array([1.0, 2.0, 5.0])
    ds = (0.05, 0.025, 0.0125)
    limits = []
    for t in (1, 2):
        vals = np.array([wagner_lift(thin_section(t, 80), s, ds=d) for d in ds])
        row = []
        for j in range(s.size):
            order, limit = convergence_order(ds, vals[:, j])
            assert 0.9 < order < 1.4
            row.append(limit)
        limits.append(row)
    limits = np.array(limits)
    zero = 2 * limits[0] - limits[1]  # linear in t/c through 1 % and 2 %
    np.testing.assert_allclose(zero, wagner_function(s), rtol=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("motion", ["plunge", "pitch"])
def test_theodorsen_function_within_three_percent_and_two_degrees(motion):
    """NACA 0002, n = 80, Δs = 0.05 at every k (measured |C| −0.4 to −1.8 %, phase within −0.6°)."""
    af = thin_section(2, 80)
    for k in (0.05, 0.1, 0.2, 0.5, 1.0):
        C = harmonic_run(af, k, motion, cycles=3 if k < 0.1 else 4).circulation
        Ct = complex(theodorsen_function(k))
        assert abs(abs(C) / abs(Ct) - 1) < 0.03, k
        assert abs(math.degrees(np.angle(C / Ct))) < 2.0, k


@pytest.mark.slow
def test_theodorsen_function_converges_as_thickness_vanishes():
    """At k = 1 the deficit of |C| (own lift slope) is linear in thickness (measured
    −0.90, −1.69, −3.29 % at 1, 2, 4 %) and vanishes with it (extrapolated within 0.2 %)."""
    k, Ct = 1.0, complex(theodorsen_function(1.0))
    err = [abs(harmonic_run(thin_section(t, 80), k, "pitch").circulation) / abs(Ct) - 1 for t in (1, 2, 4)]
    slope, zero = np.polyfit([1, 2, 4], err, 1)
    assert abs(zero) < 2e-3
    assert slope < 0 and abs(err[1] - (zero + 2 * slope)) < 1e-3  # linear


@pytest.fixture(scope="module")
def own_loads():
    """The panel model's whole measured loads at the flutter resolution (its plunge and
    quarter-chord pitch runs)."""
    _, runs = panel_circulation([0.1, 0.2, 0.3, 0.5, 0.8, 1.2], workers=1)
    return MeasuredAerodynamics.from_runs(runs)


@pytest.mark.slow
@pytest.mark.parametrize("params", [TEXTBOOK, SET_A, SET_C], ids=["textbook", "A", "C"])
def test_panel_flutter_speed(params, own_loads):
    """Time-simulation growth rates (NACA 0002, n = 80, Δt = 0.05): within 3 % of Theodorsen's
    flutter determinant (measured −0.32, −0.31, −0.13 % for textbook, A, C), and within 0.1 %
    of the p-k method on the panel model's own measured loads (measured 0.008, 0.005, 0.015 %).

    The panel model's own C(k) alone, in Theodorsen's load structure, is not enough: it is off
    the time simulation by up to 0.5 % (LPW; 0.30 % for A): thickness changes the apparent mass
    and the moment as well (docs/unsteady_validation.md). So that is not asserted here."""
    independent, frequency = flutter_determinant(params)
    result = typical_section_flutter(
        params.a, params.x_alpha, params.r_alpha2, params.sigma, params.mu, aero="unsteady", workers=1
    )
    assert abs(result.speed / independent - 1) < 0.03
    assert abs(result.frequency / frequency - 1) < 0.03
    pk = pk_with_circulation(params, own_loads)
    assert abs(result.speed / pk.speed - 1) < 1e-3
    assert abs(result.frequency / pk.frequency - 1) < 2e-3


@pytest.mark.slow
def test_panel_lco_within_ten_percent_of_jones_and_its_cause():
    """LPW with β_α = 3 at U/U_F = 1.05, 1.1, 1.2 (each model's own U_F): the panel model's
    pitch amplitude within 10 % of Jones's (measured −6.8, −7.3, −8.2 %); the difference is
    the amplitude: with β_α = 48 (a quarter of the amplitude), A √β is within 1 % of Jones's."""
    uf = panel_flutter_speed(LPW, dt=0.1, workers=1).speed
    cubic = SectionParameters.lee_price_wong(beta_alpha=3.0)
    section = (cubic.a, cubic.x_alpha, cubic.r_alpha2, cubic.sigma, cubic.mu, cubic.beta_alpha)
    for ratio in (1.05, 1.1, 1.15, 1.2):
        panel = typical_section_lco(*section, ratio, aero="unsteady", flutter_speed_value=uf)
        jones = typical_section_lco(*section, ratio, aero="jones")
        assert panel.status == "lco" and jones.status == "lco"
        assert abs(panel.pitch_amplitude / jones.pitch_amplitude - 1) < 0.10, ratio
    stiff = dataclasses.replace(cubic, beta_alpha=48.0)
    panel = panel_section_lco(stiff, 1.1, flutter_speed_value=uf)
    jones = section_lco(stiff, 1.1)
    assert abs(panel.pitch_amplitude / jones.pitch_amplitude - 1) < 0.01
