"""Linear stability of the segment on the unsteady flow (flutter_env.models.unsteady.linear):
the structural modes of the one-step map's Jacobian against limits and exact cases
(the rods' own leapfrog frequencies as U∞ → 0, a dashpot's exact shift of the rates),
against time simulation (growth rates of a run started on a mode), against the dense
reference's step (the equilibrium is its fixed point), convergence in Δt, and the
input errors."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.analysis import critical_speed, linear_modes
from flutter_env.models import FlutterConfig, FlutterModel
from flutter_env.models.unsteady import OneStepMap, StateLayout, speed_config, unsteady_linear_modes
from flutter_env.models.unsteady.linear import (
    NEUTRAL_RATE,
    WAKE_STEP_BOUND,
    map_jacobian,
    mode_state,
    participation_factors,
    select_structural,
    simulated_rate,
    speed_sweep,
    structural_share,
    verdicts,
)


def paper(U: float, **kw) -> FlutterConfig:
    """The paper's segment (knot 2, i = 1, E = m = ρ = 1, Δt = 0.01) on the unsteady flow."""
    return FlutterConfig(aero="unsteady", U_inf=U, **kw)


def rod_stiffness_at(cfg: FlutterConfig, xi: complex) -> np.ndarray:
    """-∂F/∂ξ of the two rods at the point ξ, from the rod law F_j = E (r/ℓ0 - 1) (z_j - ξ)/r
    differentiated by hand: E/ℓ0 t tᵀ + E (r/ℓ0 - 1)/r (I - t tᵀ) per rod (t = (z_j - ξ)/r)."""
    z = cfg.airfoil.nodes
    d = cfg.moving_indices[0]
    i = cfg.half_width
    K = np.zeros((2, 2))
    for zj in (z[d - i], z[d + i]):
        l0 = abs(zj - z[d])
        dv = zj - xi
        r = abs(dv)
        t = np.array([dv.real, dv.imag]) / r
        K += cfg.E / l0 * np.outer(t, t) + cfg.E * (r / l0 - 1.0) / r * (np.eye(2) - np.outer(t, t))
    return K


@pytest.fixture(scope="module")
def fast_slow_at_4():
    """The paper's load sign at U∞ = 4: the rod mode grows (σ ≈ +3e-4), the slow mode decays."""
    cfg = paper(4.0, pressure="paper")
    return cfg, unsteady_linear_modes(cfg)


# ---------------------------------------------------------------------------
# Limits and exact cases
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("pressure", ["bernoulli", "paper"])
@pytest.mark.parametrize("U", [1e-3, 1e-2])
def test_small_speed_frequencies_are_the_rods_own(pressure, U):
    """As U∞ → 0 the two structural modes are the point on its rods at the static equilibrium:
    ω_map² - ω_rod² within the aerodynamic stiffness's scale ρU∞²/m, where ω_rod is
    leapfrog's discrete frequency (2/Δt) arcsin(ω Δt/2) of ω² = eig(K(ξ_eq))/m, K the rods'
    stiffness differentiated by hand. The rod mode tells leapfrog's value from the
    continuous one (their ω² differ by 0.1, ρU∞²/m is 1e-6 to 1e-4); the slow mode's K holds
    the rods' tension at ξ_eq (at ξ* its ω would be 0.017, at U∞ = 1e-3 it is 0.036 or 0.014).
    The growth rates are within the aerodynamic damping's scale ρU∞ℓ0/m (ℓ0 the shorter rod)."""
    cfg = paper(U, pressure=pressure)
    lm = unsteady_linear_modes(cfg)
    assert lm.growth_rate.size == 2 and lm.real_eigenvalues.size == 0
    assert lm.selection_margin > 0.5
    w = np.sqrt(np.linalg.eigvalsh(rod_stiffness_at(cfg, lm.equilibrium[0])) / cfg.mass)
    w_leapfrog = 2.0 / cfg.dt * np.arcsin(w * cfg.dt / 2.0)
    order = np.argsort(lm.angular_frequency)
    scale = cfg.rho * U**2 / cfg.mass
    assert np.all(np.abs(lm.angular_frequency[order] ** 2 - w_leapfrog**2) < scale)
    l0 = float(np.min(cfg.rest_lengths))
    assert np.all(np.abs(lm.growth_rate) < cfg.rho * U * l0 / cfg.mass)


@pytest.mark.parametrize("U", [1e-3, 4.0])
def test_a_dashpot_shifts_every_structural_rate_by_c_over_2m(U):
    """A dashpot c on the point (time-centred in leapfrog: |μ|² = (1 - a)/(1 + a), a = cΔt/2m,
    so σ = -c/2m to O(a²)) moves each structural rate by -c/2m; the flow couples the two modes
    (they are no longer the dashpot's own), which leaves a part of the shift (measured ≤ 8.2e-4
    of it): within 1 % of c/2m. The frequencies become the damped ones √(ω² - (c/2m)²) (the slow
    mode at U∞ = 1e-3, ω = 0.036, drops by 1 % for c = 1e-2), within 1e-4 of themselves."""
    cfg = paper(U, pressure="paper")
    base = unsteady_linear_modes(cfg)
    for c in (1e-3, 1e-2):
        damped = unsteady_linear_modes(cfg, c, equilibrium=base.static)
        shift = damped.growth_rate - base.growth_rate
        assert np.all(np.abs(shift / (-c / (2 * cfg.mass)) - 1.0) < 1e-2), (c, shift)
        damped_frequency = np.sqrt(base.angular_frequency**2 - (c / (2 * cfg.mass)) ** 2)
        assert np.all(np.abs(damped.angular_frequency / damped_frequency - 1.0) < 1e-4)


def test_equilibrium_is_a_fixed_point_of_the_dense_reference():
    """ξ_eq found on the compiled map stays put under the dense reference's own step
    (step_python) for 20 steps, to 1e-9 of the displacement bound; the rods' force
    (the rod law, by hand) balances the stored aerodynamic load to 1e-10 of E."""
    cfg = paper(2.0, pressure="paper")
    lm = unsteady_linear_modes(cfg)
    eq = lm.static
    xi = eq.xi[0]
    z = cfg.airfoil.nodes
    d, i = cfg.moving_indices[0], cfg.half_width
    rods = sum(cfg.E * (abs(zj - xi) / abs(zj - z[d]) - 1.0) * (zj - xi) / abs(zj - xi) for zj in (z[d - i], z[d + i]))
    assert abs(rods + eq.point_load[0]) < 1e-10 * cfg.E
    assert abs(xi - z[d]) > 0.1 * cfg.displacement_bound[0]  # a loaded equilibrium, not the rest shape
    model = FlutterModel(cfg, compute_lift=False)
    model.set_state_vector(eq.state)
    bound = cfg.displacement_bound[0]
    for _ in range(20):
        st = model.step_python()
        assert abs(st.xi[0] - xi) < 1e-9 * bound
        assert abs(st.v_half[0]) < 1e-9 * bound / cfg.dt


# ---------------------------------------------------------------------------
# Against time simulation, and convergence
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("which", [0, 1])
def test_jacobian_rates_match_a_run_started_on_the_mode(fast_slow_at_4, which):
    """A run started on each structural mode (amplitude 1e-4 of the bound, 60 time units),
    fitted by the matrix pencil: σ within 1e-3 of the Jacobian's (one growing at +3.4e-4,
    one decaying at -4.5e-4 per time unit), ω within 1e-6."""
    cfg, lm = fast_slow_at_4
    assert lm.growth_rate[0] > NEUTRAL_RATE > -NEUTRAL_RATE > lm.growth_rate[1]
    sim = simulated_rate(cfg, lm, which, T=60.0)
    assert sim.rate_error < 1e-3, (sim.rate, sim.linear_rate)
    assert sim.frequency_error < 1e-6
    assert sim.max_displacement < sim.bound


def test_rates_converge_in_dt():
    """σ of both structural modes at Δt = 0.01, 0.005, 0.0025 (paper's load sign, U∞ = 4): each
    halving changes them at most half as much as the one before, and by under 1 %."""
    rates = np.array(
        [unsteady_linear_modes(paper(4.0, pressure="paper", dt=dt)).growth_rate for dt in (1e-2, 5e-3, 2.5e-3)]
    )
    d1, d2 = np.abs(rates[1] - rates[0]), np.abs(rates[2] - rates[1])
    assert np.all(d2 < 0.5 * d1)
    assert np.all(d1 < 1e-2 * np.abs(rates[2]))


# ---------------------------------------------------------------------------
# Dispatch from flutter_env.analysis.linear
# ---------------------------------------------------------------------------


def test_linear_modes_dispatches_to_the_structural_modes():
    """linear_modes on aero="unsteady" reports the two structural modes of the point (4 real
    states: ξ and v), not the hundreds of the flow's memory."""
    cfg = paper(1.0)
    lm = linear_modes(cfg)
    layout = lm.layout
    assert isinstance(layout, StateLayout) and layout.n > 500
    assert int(layout.mask("structure").sum()) == 4
    assert lm.growth_rate.size + lm.real_eigenvalues.size // 2 == 2
    assert lm.flow_eigenvalues.size == layout.n - 4
    assert lm.max_flow_growth_rate < NEUTRAL_RATE


def test_critical_speed_with_a_dashpot_is_where_the_rod_mode_outgrows_it():
    """Without damping the paper's load sign makes the rod mode grow at every U∞ (no finite
    flutter speed); with a dashpot c = 2e-4 critical_speed finds a destabilising crossing, where
    the undamped rate equals c/2m (the dashpot's exact shift) to within 1 % of c/2m."""
    cfg = paper(1.0, pressure="paper")
    undamped = critical_speed(cfg, (2.0, 3.0), n_grid=2, workers=1)
    assert undamped.U_crit is None and np.all(undamped.growth_grid > 0)
    c = 2e-4
    cs = critical_speed(cfg, (2.0, 3.0), n_grid=2, damping=c, workers=1)
    assert cs.U_crit is not None and 2.0 < cs.U_crit < 3.0
    at = unsteady_linear_modes(speed_config(cfg, cs.U_crit))
    assert abs(at.growth_rate[0] - c / (2 * cfg.mass)) < 1e-2 * c / (2 * cfg.mass)


def test_quasi_steady_linear_modes_keep_their_default_step():
    """The quasi-steady path is untouched by the dispatch: its default step is still 1e-5."""
    cfg = FlutterConfig()
    a, b = linear_modes(cfg), linear_modes(cfg, rel_step=1e-5)
    assert np.array_equal(a.eigenvalues, b.eigenvalues)


# ---------------------------------------------------------------------------
# Sweeps and verdicts
# ---------------------------------------------------------------------------


def test_speed_sweep_verdicts_of_the_two_load_signs():
    """U∞ = 0.5, 3, 4: Bernoulli's load keeps both modes within |σ| < 1e-4 (neutral); the paper's
    sign grows the rod mode past 1e-4 by U∞ = 3 (flutter), and its rates grow with U∞."""
    U = [0.5, 3.0, 4.0]
    b = speed_sweep(paper(1.0), U)
    p = speed_sweep(paper(1.0, pressure="paper"), U)
    assert not b.failures and not p.failures
    assert verdicts(b) == ["neutral"] * 3
    assert verdicts(p) == ["neutral", "flutter", "flutter"]
    assert np.all(np.diff(p.max_growth) > 0)
    assert np.all(p.dt == min(0.01, WAKE_STEP_BOUND * 1.0 / 4.0))


# ---------------------------------------------------------------------------
# Linear algebra of the selection (exact cases)
# ---------------------------------------------------------------------------


def test_participation_of_decoupled_blocks_is_exact():
    """A block-triangular map (structure → flow only, no flow → structure): the structural
    eigenvalues' left vectors vanish on the flow, so their structural share is exactly 1; each
    mode's participations sum to 1, and the choice has margin 1 - (flow's largest share)."""
    rng = np.random.default_rng(1)
    n_s, n_f = 4, 7
    A = rng.normal(size=(n_s, n_s))
    F = 0.3 * rng.normal(size=(n_f, n_f))
    J = np.block([[A, np.zeros((n_s, n_f))], [rng.normal(size=(n_f, n_s)), F]])
    mu, _, _, P = participation_factors(J)
    assert np.allclose(P.sum(axis=0), 1.0, rtol=0, atol=1e-12)
    layout = StateLayout(k=1, section=False, n_slots=1, n_moments=1, n_nodes=1)
    assert layout.n == 11 == n_s + n_f
    share = structural_share(P, layout)
    idx, margin = select_structural(mu, share, n_s)
    assert np.allclose(np.sort_complex(mu[idx]), np.sort_complex(np.linalg.eigvals(A)), rtol=0, atol=1e-12)
    assert np.allclose(share[idx], 1.0, rtol=0, atol=1e-12)
    assert margin > 1.0 - 1e-12


def test_structural_share_does_not_depend_on_units():
    """A diagonal change of units D J D⁻¹ leaves every |p_j| and so the shares unchanged."""
    rng = np.random.default_rng(2)
    J = rng.normal(size=(11, 11))
    D = np.diag(10.0 ** rng.uniform(-3, 3, size=11))
    layout = StateLayout(k=1, section=False, n_slots=1, n_moments=1, n_nodes=1)
    mu1, _, _, P1 = participation_factors(J)
    mu2, _, _, P2 = participation_factors(D @ J @ np.linalg.inv(D))
    o1, o2 = np.lexsort((mu1.imag, mu1.real)), np.lexsort((mu2.imag, mu2.real))
    s1, s2 = structural_share(P1, layout)[o1], structural_share(P2, layout)[o2]
    assert np.allclose(s1, s2, rtol=1e-8, atol=0)


# ---------------------------------------------------------------------------
# Input errors
# ---------------------------------------------------------------------------


def test_input_errors(fast_slow_at_4):
    cfg, lm = fast_slow_at_4
    with pytest.raises(ValueError, match="aero"):
        speed_config(FlutterConfig(), 1.0)
    for bad in (0.0, -1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="U_inf"):
            speed_config(cfg, bad)
    with pytest.raises(ValueError, match="aero"):
        unsteady_linear_modes(FlutterConfig())
    with pytest.raises(ValueError, match="FlutterConfig"):
        unsteady_linear_modes("config")
    with pytest.raises(ValueError, match="body-frame wake"):
        unsteady_linear_modes(paper(1.0, wake="free"))
    with pytest.raises(ValueError, match="StaticEquilibrium"):
        unsteady_linear_modes(cfg, equilibrium=lm.equilibrium)
    with pytest.raises(ValueError, match="engine_wrapper"):
        linear_modes(cfg, engine_wrapper=lambda e, c: e)
    step_map = OneStepMap(FlutterModel(cfg, compute_lift=False), capacity=4)
    for bad in (0.0, -1e-4, 0.05, np.nan):
        with pytest.raises(ValueError, match="rel_step"):
            map_jacobian(step_map, lm.static.state, bad)
    with pytest.raises(ValueError, match="n_structural"):
        select_structural(np.array([0.5, 0.2]), np.array([1.0, 0.0]), 3)
    with pytest.raises(ValueError, match="which"):
        mode_state(lm, 1e-4, which=2)
    for bad in (0.0, -1.0, np.nan):
        with pytest.raises(ValueError, match="amplitude"):
            mode_state(lm, bad)
    with pytest.raises(ValueError, match="alias"):  # 10 samples over 60 time units: under one per period
        simulated_rate(cfg, lm, 0, T=60.0, samples=10)
    for bad in ([], [2.0, 1.0], [0.0, 1.0], [[1.0, 2.0]]):
        with pytest.raises(ValueError, match="U_values"):
            speed_sweep(cfg, bad)


def test_a_defective_flow_eigenvalue_gets_no_share():
    """A Jordan block in the flow (μ = 0 twice, one eigenvector: lᴴ r = 0) has no participation
    factors: NaN in P, share 0, and the structural modes are still chosen with margin 1."""
    A = np.array([[0.9, 0.2, 0, 0], [-0.2, 0.9, 0, 0], [0, 0, 0.5, 0.1], [0, 0, -0.1, 0.5]])
    J = np.zeros((11, 11))
    J[:4, :4] = A
    J[4:, :4] = 0.1
    J[4, 5] = 1.0  # states 4, 5: a nilpotent block
    J[6:, 6:] = np.diag([0.1, 0.2, 0.3, 0.4, 0.6])
    layout = StateLayout(k=1, section=False, n_slots=1, n_moments=1, n_nodes=1)
    with np.errstate(divide="raise", invalid="raise"):
        mu, _, _, P = participation_factors(J)
        share = structural_share(P, layout)
    defective = np.isnan(P).all(axis=0)
    assert defective.sum() >= 1 and np.all(np.abs(mu[defective]) < 1e-6)
    assert np.all(share[defective] == 0.0)
    idx, margin = select_structural(mu, share, 4)
    assert np.allclose(np.sort_complex(mu[idx]), np.sort_complex(np.linalg.eigvals(A)), rtol=0, atol=1e-12)
    assert margin > 1.0 - 1e-12


def test_static_equilibrium_depends_on_rho_U2_over_E_only():
    """At rest the loads are the steady flow's, ρU∞² times a function of the shape, and the rods'
    force is E times one: the equilibrium depends on ρU∞²/E alone, and not on m. (U∞, E, m) =
    (2, 1, 1), (1, 0.25, 1) and (1, 0.25, 10) put the point at the same ξ to 1e-9 of the bound;
    the stored loads scale with E; (2, 1) and (1, 1) differ (the law is not vacuous)."""
    from flutter_env.models.unsteady import static_equilibrium

    def eq(U, E, m):
        cfg = paper(U, pressure="paper", E=E, mass=m)
        return cfg, static_equilibrium(FlutterModel(cfg, compute_lift=False))

    cfg, a = eq(2.0, 1.0, 1.0)
    _, b = eq(1.0, 0.25, 1.0)
    _, c = eq(1.0, 0.25, 10.0)
    _, d = eq(1.0, 1.0, 1.0)
    bound = cfg.displacement_bound[0]
    assert abs(a.xi[0] - b.xi[0]) < 1e-9 * bound
    assert abs(b.xi[0] - c.xi[0]) < 1e-9 * bound
    assert abs(a.point_load[0] - 4.0 * b.point_load[0]) < 1e-9 * abs(a.point_load[0])
    assert abs(a.xi[0] - d.xi[0]) > 0.1 * bound


def test_verdicts_follow_the_largest_structural_rate():
    """The four verdicts on a hand-made sweep: σ = +2e-4 flutter; every σ < -1e-4 stable; the
    largest σ within ±1e-4 neutral (even beside a damped mode); no equilibrium, or a real μ > 1
    growing at 2e-4, divergence."""
    from flutter_env.models.unsteady.linear import SpeedSweep, regions

    growth = np.array([[2e-4, -3e-4], [-2e-4, -3e-4], [5e-5, -3e-4], [-5e-5, -2e-4], [np.nan, np.nan], [-2e-4, -3e-4]])
    n = growth.shape[0]
    U = np.arange(1.0, n + 1.0)
    sweep = SpeedSweep(
        config=paper(1.0),
        U=U,
        dt=np.full(n, 0.01),
        growth=growth,
        frequency=np.ones_like(growth),
        real_rate=np.array([-np.inf] * 5 + [2e-4]),
        real_positive=np.array([False] * 5 + [True]),
        flow_rate=np.zeros(n),
        displacement=np.zeros(n),
        margin=np.ones(n),
        failures={5.0: "no equilibrium"},
    )
    assert verdicts(sweep) == ["flutter", "stable", "neutral", "neutral", "divergence", "divergence"]
    assert regions(sweep) == [
        ("flutter", 1.0, 1.0),
        ("stable", 2.0, 2.0),
        ("neutral", 3.0, 4.0),
        ("divergence", 5.0, 6.0),
    ]
