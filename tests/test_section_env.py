"""AirfoilFlutter-v1 / AirfoilFlutterForcing-v1: the typical section with the morphing
trailing edge on the unsteady flow. The API, the limit cycle it starts on, the
batched env against single envs, the reward's terms, the actuator options, the
termination reasons and bad input."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import flutter_env  # noqa: F401
from flutter_env.envs import v1 as sf
from flutter_env.models import FlutterConfig
from flutter_env.signals import crossing_frequency

IDS = ("AirfoilFlutter-v1", "AirfoilFlutterForcing-v1")


@pytest.mark.parametrize("env_id", IDS)
def test_env_checker_and_config(env_id):
    env = gym.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    cfg = env.unwrapped.config
    assert isinstance(cfg, FlutterConfig)
    assert cfg.aero == "unsteady" and cfg.structure == "typical_section"
    assert math.isclose(cfg.U_star, sf.DEFAULT_U_RATIO * sf.V1_FLUTTER_SPEED)
    assert env.spec.max_episode_steps == 400
    env.close()


def test_uncontrolled_episode_is_a_bounded_limit_cycle_within_five_degrees():
    """An uncontrolled episode from the attractor: no termination over the whole
    400 steps (800 time units), and its cycle (the second half) is the reference's:
    amplitude and mean within 2 %, pitch amplitude between 3 and 5 degrees, period
    within 2 % of the reference's."""
    env = gym.make("AirfoilFlutter-v1")
    ref = env.unwrapped.ref
    env.reset(seed=3)
    pitch, t = [], []
    for _ in range(400):
        _, r, term, trunc, info = env.step(np.array([-1.0], dtype=np.float32))
        assert not term
        pitch.append(info["pitch"])
        t.append(info["time"])
    assert trunc
    pitch, t = np.array(pitch[200:]), np.array(t[200:])
    amp = 0.5 * np.ptp(pitch)
    assert math.radians(3.0) < amp < math.radians(5.0)
    assert abs(amp - ref.pitch_amplitude) <= 0.02 * ref.pitch_amplitude
    w = crossing_frequency(t, pitch)
    assert abs(w - ref.frequency) <= 0.02 * ref.frequency
    # the cycle is oscillatory about the equilibrium's pitch, not a drift
    assert pitch.min() < ref.q_eq[1] < pitch.max()


def test_reference_cycle_is_above_the_flutter_speed_only():
    """Below U_F the uncontrolled section decays to rest: no cycle to start on."""
    from flutter_env.errors import SimulationError

    cfg = sf.v1_config(U_ratio=0.9)
    with pytest.raises(SimulationError, match="no oscillation|did not settle"):
        sf.reference_cycle(cfg, transient=1500.0)


def test_other_speeds_keep_the_nominal_observation_scaling():
    """Below the flutter speed (U/U_F = 0.9) the env exists and the motion decays; its
    observations are scaled as the default env's (one policy, one scaling), while its
    reward's L0 is its own static equilibrium's. With no cycle, the attractor start is the
    static equilibrium with a kick."""
    default = sf.SectionFlutterEnv()
    slow = sf.SectionFlutterEnv(U_ratio=0.9, start="perturbation")
    assert slow.ref is default.ref
    for key, val in default.scales.items():
        np.testing.assert_array_equal(slow.scales[key], val)
    assert slow.own.lift_eq != default.own.lift_eq
    slow.reset(seed=0, options={"pitch_kick": 0.05})
    pitch = [slow.step(np.array([-1.0], dtype=np.float32))[4]["pitch"] for _ in range(300)]
    early, late = np.ptp(pitch[:60]), np.ptp(pitch[-60:])
    assert late < 0.5 * early
    # no cycle to start on: the attractor start is the equilibrium itself, kicked
    attractor = sf.SectionFlutterEnv(U_ratio=0.9)
    assert attractor.start_state == "equilibrium" and attractor.own.lift_eq == slow.own.lift_eq
    obs, _ = attractor.reset(seed=3)
    assert np.all(np.abs(obs) < attractor.observation_limit)


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_equals_single_envs(env_id):
    N, steps = 3, 12
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point")
    singles = [gym.make(env_id) for _ in range(N)]
    obs_v, _ = venv.reset(seed=7)
    obs_s = [e.reset(seed=7 + j)[0] for j, e in enumerate(singles)]
    np.testing.assert_array_equal(obs_v, np.array(obs_s))
    rng = np.random.default_rng(0)
    for _ in range(steps):
        a = rng.uniform(-1, 1, size=(N, 1)).astype(np.float32)
        ov, rv, tv, _, iv = venv.step(a)
        for j, e in enumerate(singles):
            o, r, t, _, info = e.step(a[j])
            # one compiled call for all envs against one per env: the same arithmetic
            np.testing.assert_allclose(ov[j], o, rtol=0, atol=1e-6)
            assert abs(rv[j] - r) <= 1e-12 * max(1.0, abs(info["lift"]))
            assert tv[j] == t
            assert abs(iv["lift"][j] - info["lift"]) <= 1e-12
    venv.close()


def test_reward_terms_and_amplitude_penalty():
    env = gym.make("AirfoilFlutter-v1", amplitude_penalty=2.0)
    plain = gym.make("AirfoilFlutter-v1")
    env.reset(seed=1)
    plain.reset(seed=1)
    ref = env.unwrapped.ref
    for _ in range(10):
        _, r, _, _, info = env.step(np.array([0.3], dtype=np.float32))
        _, r0, _, _, info0 = plain.step(np.array([0.3], dtype=np.float32))
        assert info["lift"] == info0["lift"]  # the penalty changes the reward only
        assert r == pytest.approx(info["reward_lift"] + info["reward_amplitude"] + info["reward_control"], abs=1e-15)
        assert info["reward_lift"] == pytest.approx(info["lift"] - ref.lift_eq, abs=1e-15)  # q∞ c = 1
        assert info["reward_amplitude"] < 0 and r < r0
        assert info0["reward_amplitude"] == 0.0


def test_forcing_moves_the_lift_as_measured_and_costs_as_weighted():
    """Constant full-scale forcing on the free section: the mean C_L over the second half
    of 150 control steps rises by more than 20 % of the cycle's C_L amplitude for a = +1
    and falls for a = -1 (the servo-tab effect, scripts/v1_design.py)."""
    env = gym.make("AirfoilFlutterForcing-v1", control_cost_weight=0.5)
    ref = env.unwrapped.ref
    means = {}
    for a in (1.0, -1.0):
        env.reset(seed=0)
        lifts = []
        for _ in range(150):
            _, r, term, _, info = env.step(np.array([a], dtype=np.float32))
            assert not term
            assert info["reward_control"] == pytest.approx(-0.5)
            lifts.append(info["lift"])
        means[a] = np.mean(lifts[75:]) - ref.lift_eq
    assert means[1.0] > 0.2 * ref.lift_amplitude
    assert means[-1.0] < -0.2 * ref.lift_amplitude


def test_action_delay_and_rate_limit():
    env = gym.make("AirfoilFlutterForcing-v1", action_delay=2, action_rate_limit=0.25)
    env.reset(seed=0)
    actions = [1.0, 1.0, -1.0, -1.0, 0.5, 0.5]
    applied = []
    for a in actions:
        _, _, _, _, info = env.step(np.array([a], dtype=np.float32))
        applied.append(info["applied_action"])
    # delayed by two steps (0 before), then moving at most 0.25 per step
    expected, prev = [], 0.0
    for cmd in [0.0, 0.0] + actions[:-2]:
        prev = float(np.clip(cmd, prev - 0.25, prev + 0.25))
        expected.append(prev)
    np.testing.assert_allclose(applied, expected, atol=1e-15)


def test_pitch_limit_terminates_with_its_reason():
    env = gym.make("AirfoilFlutter-v1", pitch_limit=math.radians(2.0))
    env.reset(seed=0)
    for _ in range(60):
        _, r, term, _, info = env.step(np.array([-1.0], dtype=np.float32))
        if term:
            break
    assert term
    assert info["termination_reason"] == "pitch_limit"
    assert "2 deg" in info["termination_message"]
    assert r < -0.5  # the termination penalty
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.array([0.0], dtype=np.float32))


def test_a_held_push_beyond_the_limit_is_the_pitch_limit_not_divergence():
    """Full-scale forcing at a = -1 pitches the section down (its step response overshoots
    the static state 1.6 degrees lower); with a 2.5-degree limit the run ends on the way.
    A static equilibrium exists under that push: "pitch_limit", not "divergence"."""
    env = gym.make(
        "AirfoilFlutterForcing-v1",
        pitch_limit=math.radians(2.5),
        start="perturbation",
        perturbation_range=(0.0, 0.01),  # (kicks must stay inside the limit; this test kicks by 0)
    )
    env.reset(seed=0, options={"pitch_kick": 0.0})
    for _ in range(200):
        _, _, term, _, info = env.step(np.array([-1.0], dtype=np.float32))
        if term:
            break
    assert term and info["termination_reason"] == "pitch_limit"


def test_static_divergence_is_refused_at_make():
    """The elastic axis at 65 % of the chord (a = 0.3), aft of the aerodynamic centre:
    the section diverges for U/(b ω_α) > √(μ r_α² / (2(a + 1/2))) = 3.95 (thin-airfoil
    statics); at U* = 4.9, with a linear pitch spring, there is no static equilibrium and no
    env to make. (The hardening spring, β_α = 40, has one there: at α = 12.6 degrees.)"""
    from flutter_env.errors import SimulationError
    from flutter_env.structure import SectionParameters

    section = SectionParameters.lee_price_wong(a=0.3, beta_alpha=0.0, alpha0=math.radians(3.0))
    with pytest.raises(SimulationError, match="static divergence"):
        sf.SectionFlutterEnv(U_ratio=0.8, model_options={"section": section})


@pytest.mark.parametrize(
    "kwargs,name",
    [
        (dict(U_ratio=0.0), "U_ratio"),
        (dict(U_ratio=float("nan")), "U_ratio"),
        (dict(c_max=-1.0), "c_max"),
        (dict(F_max=0.0), "F_max"),
        (dict(pitch_limit=1.0), "pitch_limit"),
        (dict(action_delay=-1), "action_delay"),
        (dict(action_delay=1.5), "action_delay"),
        (dict(action_rate_limit=0.0), "action_rate_limit"),
        (dict(control="push"), "control"),
        (dict(start="rest"), "start"),
        (dict(segment=(0.8, 1.0)), "segment"),
        (dict(perturbation_range=(0.1, 0.05)), "perturbation_range"),
        (dict(substeps=0), "substeps"),
        (dict(c_max=200.0), "c_max"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(ValueError, match=name):
        sf.SectionFlutterEnv(**kwargs)


@pytest.mark.parametrize("action", [np.array([1.5]), np.array([np.nan]), np.array([True]), np.array([0.1, 0.2])])
def test_bad_actions_raise(action):
    env = gym.make("AirfoilFlutter-v1")
    env.reset(seed=0)
    with pytest.raises(ValueError):
        env.step(action)


def test_render_draws_a_frame():
    pytest.importorskip("matplotlib")
    env = gym.make("AirfoilFlutter-v1", render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.0], dtype=np.float32))
    frame = env.render()
    assert frame.shape == (450, 800, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # not a blank image


def test_sb3_adapter_steps_v1():
    pytest.importorskip("stable_baselines3")
    from flutter_env.envs import make_sb3_vec_env

    venv = make_sb3_vec_env("AirfoilFlutterForcing-v1", n_envs=2, seed=0)
    obs = venv.reset()
    assert obs.shape == (2, 16)
    obs, rew, done, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
    assert rew.shape == (2,) and np.all(np.isfinite(rew)) and not done.any()
    venv.close()


@pytest.mark.slow
def test_flutter_speed_constant_is_the_measured_one():
    U, rates = sf.measure_flutter_speed()
    assert abs(U / sf.V1_FLUTTER_SPEED - 1) <= 0.005, rates
