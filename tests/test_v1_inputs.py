"""Bad input on the v1 envs and the unsteady model: every argument checked before any work
(type first, then range), a clear error naming it, and the statics independent of Δt."""

from __future__ import annotations

import math
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import flutter_env  # noqa: F401
from flutter_env.aero import FlowError, Kinematics, UnsteadyConfig, UnsteadyFlow
from flutter_env.envs import v1 as sf
from flutter_env.envs.v1.config import ARGUMENT_RANGES, FIXED_MODEL_OPTIONS
from flutter_env.geometry import Airfoil
from flutter_env.models import FlutterConfig, FlutterModel
from flutter_env.models.unsteady import EquilibriumError


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(pretension=0.0), r"pretension must lie in \(0, 1000\]"),
        (dict(model_options={"solver": "dense"}), r"model_options \['solver'\] cannot be set: .*compiled path"),
        (dict(model_options={"U_inf": 1e-3}), r"model_options \['U_inf'\] cannot be set"),
        (dict(dt=1e-3), r"dt must lie in \[0.01, 0.1\]"),
        (dict(U_ratio=0.1), r"U_ratio must lie in \[0.3, 1.5\]"),
        (dict(U_ratio=2.0), r"U_ratio must lie in \[0.3, 1.5\]"),
        (dict(beta_alpha="40"), "beta_alpha must be a real number, got '40'"),
        (dict(beta_alpha=True), "beta_alpha must be a real number, got True"),
        (dict(beta_alpha=None), "beta_alpha must be a real number, got None"),
        (dict(alpha0="0.05"), "alpha0 must be a real number"),
        (dict(n_panels=10**9), r"n_panels must be an integer in \[60, 400\]"),
        (dict(n_panels=20), r"n_panels must be an integer in \[60, 400\]"),
        (dict(n_panels=121), "n_panels must be an even integer"),
        # (where the range is used: a perturbation start, or an equilibrium one below U_F)
        (dict(perturbation_range=(0.01, 0.3), start="perturbation"), "perturbation_range"),
        (dict(perturbation_range=(0.01, 0.3), U_ratio=0.9), "perturbation_range"),
        (dict(perturbation_range="0.1"), "perturbation_range"),
    ],
)
def test_bad_v1_arguments_fail_fast_and_name_themselves(kwargs, match):
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=match):
        gym.make("AirfoilFlutterForcing-v1", **kwargs)
    assert time.perf_counter() - t0 < 30.0  # (the reference cycle of a valid kick check is cached after once)


def test_every_model_option_the_env_sets_is_refused():
    for name in FIXED_MODEL_OPTIONS:
        with pytest.raises(ValueError, match=f"model_options \\['{name}'\\] cannot be set"):
            sf.SectionFlutterEnv(model_options={name: 1.0})


def test_an_observation_scale_that_leaves_the_box_is_refused():
    with pytest.raises(ValueError, match=r"F_max = 0.0001.*observation_limit"):
        sf.SectionFlutterEnv(control="forcing", F_max=1e-4)


def test_a_kick_beyond_the_pitch_limit_is_refused():
    env = sf.SectionFlutterEnv(control="forcing")
    with pytest.raises(ValueError, match=r"options\['pitch_kick'\] must lie in \(-0.25"):
        env.reset(seed=0, options={"pitch_kick": 0.3})
    obs, _ = env.reset(seed=0, options={"pitch_kick": -0.2})
    assert np.all(np.abs(obs) < env.observation_limit)


def test_a_step_that_ends_before_its_first_substep_reports_one_lift():
    """A state already beyond the pitch limit (put there by hand: no valid start is) stops the
    next step before its first substep: its lift gain and the episode's mean are then the same
    number, the episode's time 0, the reward the gain less the penalty."""
    env = sf.SectionFlutterEnv(control="forcing")
    env.reset(seed=0)
    env._batch.run.q[0, 1] = env.config.section.alpha0 + env.pitch_limit + 0.05
    _, reward, term, _, info = env.step(np.array([0.0], dtype=np.float32))
    assert term and info["termination_reason"] == "pitch_limit"
    assert info["time"] == 0.0
    assert info["episode_mean_lift_gain"] == info["lift_gain"]
    assert reward == pytest.approx(info["lift_gain"] - env.termination_penalty, abs=1e-15)


def test_vector_env_says_what_is_wrong():
    venv = gym.make_vec("AirfoilFlutterForcing-v1", num_envs=2, vectorization_mode="vector_entry_point")
    with pytest.raises(ResetNeeded):
        venv.step(np.zeros((2, 1), dtype=np.float32))
    with pytest.raises(ValueError, match="seed must be None, an integer >= 0"):
        venv.reset(seed=1.5)
    with pytest.raises(ValueError, match=r"seed\[1\] must be an integer"):
        venv.reset(seed=[1, "x"])
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"reset_mask'\] must be a boolean array of shape \(2,\)"):
        venv.reset(options={"reset_mask": [True, False, True]})


def test_the_static_equilibrium_does_not_depend_on_the_time_step():
    """At rest the loads do not depend on Δt; the solve is posed at one step (the wake's slot)
    and its state taken at the model's own: the same equilibrium from Δt = 0.1 to 1e-6."""
    ref = FlutterModel(sf.v1_config(dt=0.1)).equilibrium(full=True)
    for dt in (0.01, 1e-4, 1e-6):
        eq = FlutterModel(sf.v1_config(dt=dt)).equilibrium(full=True)
        np.testing.assert_allclose(eq.xi, ref.xi, rtol=0, atol=1e-12)
        np.testing.assert_allclose(eq.q, ref.q, rtol=0, atol=1e-12)
        assert eq.fixed_point_residual < 1e-8  # the state is the fixed point of the model's own map


def test_a_small_free_stream_has_its_equilibrium():
    """U∞ = 1e-3 at the same U* (the springs scale with U∞², the rods do not): the section's rows
    cancel the rods' tension, and Newton accepts their rounding rather than reporting a fold."""
    eq = FlutterModel(sf.v1_config(U_inf=1e-3)).equilibrium(full=True)
    assert abs(eq.q[1] - FlutterModel(sf.v1_config()).equilibrium(full=True).q[1]) < 1e-3


def test_rods_without_pretension_end_the_static_solve_quickly():
    t0 = time.perf_counter()
    with pytest.raises(EquilibriumError, match="static divergence"):
        FlutterModel(sf.v1_config(pretension=0.0)).equilibrium()
    assert time.perf_counter() - t0 < 20.0


def test_the_unsteady_flow_refuses_motion_it_cannot_follow():
    flow = UnsteadyFlow(Airfoil.naca4("0012", n_panels=60, chord=2.0).nodes, UnsteadyConfig())
    t0 = flow.state.t
    for kin, name in ((Kinematics(alpha_dot=1e300), "alpha_dot"), (Kinematics(h_dot=20.0), "h_dot")):
        with pytest.raises(FlowError, match=f"kinematics.{name}"):
            flow.step(kin)
        assert flow.state.t == t0
    with pytest.raises(FlowError, match="alpha"):
        flow.step(Kinematics(alpha=4.0))


@pytest.mark.parametrize("aero", ["quasi_steady", "unsteady"])
def test_models_refuse_a_damping_or_force_they_cannot_integrate(aero):
    model = FlutterModel(FlutterConfig(aero=aero))
    with pytest.raises(ValueError, match="damping .* exceeds 2·mass/dt"):
        model.advance(20, damping=1e300)
    with pytest.raises(ValueError, match="force .* exceeds"):
        model.advance(20, force=1e300)


_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.booleans(),
    st.none(),
    st.text(max_size=4),
)


@settings(max_examples=60, deadline=5000, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(sorted(ARGUMENT_RANGES)), value=_NUMBERS)
def test_any_bad_value_of_any_argument_is_refused_before_any_work(name, value):
    """An argument outside its type or range is refused at once (the deadline: no reference
    cycle runs); one inside it may make the env (then finite observations in the box)."""
    low, high, _ = ARGUMENT_RANGES[name]
    if name == "action_rate_limit" and value is None:
        return  # None: no rate limit (the default)
    inside = (
        isinstance(value, (int, float))
        and not isinstance(value, bool)
        and math.isfinite(value)
        and low <= value <= high
    )
    if inside:
        return  # valid values are made and stepped by the other tests (each make is seconds)
    with pytest.raises(ValueError, match=name):
        sf.SectionFlutterEnv(**{name: value})


#: arguments that leave the model (and so the cached reference) as it is: cheap to vary
_CHEAP = {
    "F_max": st.floats(0.05, 10.0),
    "c_max": st.floats(1e-3, 1e3),
    "amplitude_penalty": st.floats(0.0, 1e3),
    "control_cost_weight": st.floats(0.0, 1e3),
    "termination_penalty": st.floats(0.0, 1e6),
    "pitch_limit": st.floats(0.15, 0.5),
    "action_delay": st.integers(0, 100),
    "action_rate_limit": st.one_of(st.none(), st.floats(1e-3, 2.0)),
    "observation_noise": st.floats(0.0, 10.0),
}


@settings(max_examples=15, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(kwargs=st.fixed_dictionaries({}, optional=_CHEAP), control=st.sampled_from(["damping", "forcing"]))
def test_any_valid_cheap_arguments_give_finite_outputs_inside_the_spaces(kwargs, control):
    """In-range values make an env (or a clear ValueError about their combination, as c_max
    beyond 2m/Δt with the structural damping), whose observations, rewards and infos stay
    finite and inside the spaces (or the episode ends saying why)."""
    try:
        env = sf.SectionFlutterEnv(control=control, **kwargs)
    except ValueError as exc:
        assert any(name in str(exc) for name in (*kwargs, "F_max", "c_max")), exc
        return
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(5):
        obs, reward, term, trunc, info = env.step(rng.uniform(-1, 1, size=1).astype(np.float32))
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        assert all(np.all(np.isfinite(v)) for v in info.values() if isinstance(v, (float, np.ndarray)))
        if term:
            assert info["termination_reason"]
            break


@pytest.mark.slow
@pytest.mark.parametrize("U_ratio", [0.3, 0.5, 1.4, 1.5])
def test_the_ends_of_the_speed_range_make_envs_inside_the_box(U_ratio):
    """The ends of the documented U_ratio range: the env makes, and uncontrolled episodes from
    either start stay inside the observation box (at 1.5 the perturbation transients may leave
    it: the docstring says so; the attractor start stays inside)."""
    for start in ("attractor", "perturbation"):
        env = sf.SectionFlutterEnv(control="forcing", U_ratio=U_ratio, start=start)
        for seed in range(3):
            obs, _ = env.reset(seed=seed)
            assert env.observation_space.contains(obs)
            for _ in range(400):
                obs, _, term, _, info = env.step(np.zeros(1, dtype=np.float32))
                if term:
                    assert U_ratio == 1.5 and start == "perturbation", info["termination_message"]
                    break
