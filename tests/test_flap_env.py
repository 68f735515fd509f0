"""AirfoilFlutter-v2: the flap's hinge damper over the flight envelope (flutter_env.envs.v2.flap_env)."""

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import flutter_env  # noqa: F401
from agents.errors import AgentError
from agents.evaluate import evaluate
from agents.policies import make_policy
from flutter_env.envs.v2.config import FATIGUE_AMPLITUDE
from flutter_env.envs.v2.flap_config import (
    DEFAULT_C_MAX_FRACTION,
    FLAP_FLUTTER_SPEED,
    measure_flap_flutter_speed,
)

ID = "AirfoilFlutter-v2"


@pytest.fixture(scope="module")
def env():
    e = gym.make(ID)
    yield e
    e.close()


def rollout(env, actions, seed, options=None):
    obs, info = env.reset(seed=seed, options=options)
    out = [obs]
    infos = [info]
    for a in actions:
        obs, r, term, trunc, info = env.step(np.array([a], dtype=np.float32))
        out.append(np.r_[obs, r])
        infos.append(info)
        if term or trunc:
            break
    return np.concatenate(out), infos


def test_checkers_pass(env):
    check_env(env.unwrapped, skip_render_check=True)
    from stable_baselines3.common.env_checker import check_env as sb3_check

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sb3_check(gym.make(ID), warn=False)


def test_seeding_is_exact_and_seeds_differ(env):
    acts = np.linspace(-1, 1, 30)
    a, _ = rollout(env, acts, seed=11)
    b, _ = rollout(env, acts, seed=11)
    c, _ = rollout(env, acts, seed=12)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_vector_env_is_the_single_env():
    N = 3
    venv = gym.make_vec(ID, num_envs=N, vectorization_mode="vector_entry_point")
    single = gym.make(ID)
    rng = np.random.default_rng(0)
    acts = rng.uniform(-1, 1, (25, N, 1)).astype(np.float32)
    obs_v, _ = venv.reset(seed=[5, 6, 7])
    rows_v = [obs_v]
    for t in range(25):
        o, r, term, trunc, info = venv.step(acts[t])
        rows_v.append(o)
    venv.close()
    for j, seed in enumerate((5, 6, 7)):
        o, _ = single.reset(seed=seed)
        assert np.allclose(o, rows_v[0][j], rtol=0, atol=1e-6)
        for t in range(25):
            o, *_ = single.step(acts[t, j])
            assert np.allclose(o, rows_v[t + 1][j], rtol=0, atol=1e-5), (j, t)
    single.close()


def test_the_speed_is_drawn_from_the_envelope_and_fixed_by_U_ratio(env):
    speeds = [env.reset(seed=s)[1]["U_ratio"] for s in range(20)]
    assert min(speeds) >= 1.0 and max(speeds) <= 1.4 and np.std(speeds) > 0.05
    _, info = env.reset(seed=0, options={"U_ratio": 1.23})
    assert info["U_ratio"] == 1.23
    assert info["air_data"] == pytest.approx((1.23 - 1.2) / 0.2)
    fixed = gym.make(ID, U_ratio=0.95)
    assert fixed.reset(seed=3)[1]["U_ratio"] == 0.95
    fixed.close()


def test_action_sets_the_hinge_damper_and_effort(env):
    env.reset(seed=2, options={"U_ratio": 1.2})
    u = env.unwrapped
    crit = u._batch.critical_damping(0)
    for a, frac in ((-1.0, 0.0), (0.0, 0.5), (1.0, 1.0)):
        _, _, _, _, info = env.step(np.array([a], dtype=np.float32))
        assert info["damping"] == pytest.approx(frac * DEFAULT_C_MAX_FRACTION * crit, rel=1e-12)
        assert info["damping_fraction"] == pytest.approx(frac * DEFAULT_C_MAX_FRACTION, rel=1e-12)
        assert info["effort"] == pytest.approx(frac**2)
        assert info["actuator_power"] >= 0.0  # (a damper only dissipates)
    # the critical damping 2 I_β ω_β at this speed: ω_α = U∞/(b U*)
    sysm = u.system
    m = sysm.section.mass(1.0, 1.0)
    omega_a = 1.0 / (1.2 * FLAP_FLUTTER_SPEED)
    assert crit == pytest.approx(m * omega_a * 2 * sysm.flap.r_beta2 * sysm.flap.omega_ratio, rel=1e-12)


def test_reward_is_lift_gain_less_the_fatigue_of_the_last_period(env):
    _, infos = rollout(env, [0.2] * 40, seed=4)
    u = env.unwrapped
    for info in infos[1:]:
        r = info["lift_gain"] - 0.17 * info["fatigue"]
        assert info["reward_lift"] + info["reward_fatigue"] + info["reward_effort"] == pytest.approx(r, abs=1e-12)
    # the window holds one nominal period of pitch samples; its variance over A_F²/2
    w = u._window
    assert w.size == u.envelope_ref.history_length
    assert infos[-1]["fatigue"] == pytest.approx(np.var(w) / (0.5 * FATIGUE_AMPLITUDE**2), rel=1e-12)


def test_damper_quenches_the_cycle_and_the_switching_law_does_better():
    """At U/U_F = 1.2 in still air the damper held on cuts the pitch cycle and the on-off law
    (on when β̇ (α - α_eq) > 0) cuts it further (docs/v2_design.md measures both over the envelope)."""
    env = gym.make(ID, U_ratio=1.2, gust=None)
    amp = {}
    for spec in ("uncontrolled", "constant:1", "semi-active"):
        pol = make_policy(spec, env)
        obs, _ = env.reset(seed=0)
        alphas = []
        for _ in range(400):
            obs, _, term, trunc, info = env.step(pol(obs))
            alphas.append(info["pitch"])
            assert not term
        tail = np.array(alphas[-60:])
        amp[spec] = 0.5 * np.ptp(tail)
    env.close()
    assert math.degrees(amp["uncontrolled"]) > 5.0
    assert amp["constant:1"] < 0.8 * amp["uncontrolled"]
    assert amp["semi-active"] < 0.9 * amp["constant:1"]


def test_termination_cost_is_the_rule(env):
    u = env.unwrapped
    env.reset(seed=0)
    u._steps = 100
    bound = 2.0 * (u.pitch_limit / FATIGUE_AMPLITUDE) ** 2
    assert u.termination_cost() == pytest.approx(300 * 0.17 * bound)
    fixed = gym.make(ID, termination_penalty=5.0).unwrapped
    assert fixed.termination_cost() == 5.0


def test_pitch_limit_ends_the_episode_cleanly():
    env = gym.make(ID, U_ratio=1.4, gust=None, pitch_limit=math.radians(5.0), observation_limit=1e3)
    env.reset(seed=0)
    for _ in range(400):
        _, r, term, trunc, info = env.step(np.array([-1.0], dtype=np.float32))
        if term:
            break
    assert term and info["termination_reason"] == "pitch_limit"
    assert "pitch" in info["termination_message"] and np.isfinite(r)
    with pytest.raises(gym.error.ResetNeeded):
        env.step(np.array([0.0], dtype=np.float32))
    env.close()


def test_evaluate_reports_the_reward_terms_and_the_protocol():
    res = evaluate(ID, "semi-active", episodes=3)
    assert res["seed"] == 10000 and res["episodes"] == 3
    for key in ("mean_reward", "mean_fatigue", "mean_effort", "mean_lift_gain", "lco_amplitude"):
        assert np.isfinite(res[key])
    assert all(1.0 <= r["U_ratio"] <= 1.4 for r in res["records"])


def test_rendering():
    env = gym.make(ID, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([1.0], dtype=np.float32))
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.std() > 0
    env.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"envelope": (1.3, 1.1)}, "envelope"),
        ({"envelope": (0.5, 1.2)}, "envelope"),
        ({"fatigue_weight": -1.0}, "fatigue_weight"),
        ({"effort_weight": float("nan")}, "effort_weight"),
        ({"c_max_fraction": 0.0}, "c_max_fraction"),
        ({"c_max_fraction": 2.0}, "c_max_fraction"),
        ({"U_ratio": 2.0}, "U_ratio"),
        ({"substeps": 0}, "substeps"),
        ({"control": "forcing"}, "control"),
        ({"perturbation_range": (0.1, 0.4)}, "perturbation_range"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ID, **kwargs)


def test_strong_turbulence_warns_with_the_measured_rates():
    with pytest.warns(UserWarning, match="21 of 50 at 0.06.*observation_limit"):
        gym.make(ID, gust_options={"intensity": 0.04}).close()
    from flutter_env.envs.v2.config import intensity_warning

    assert "not measured" in intensity_warning(0.5, {0.01: (0, 50)}, 0.01, "the page")  # (beyond every rate)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym.make(ID).close()  # (the default, 0.02: no episode of 50 ended)


def test_policies_refuse_the_wrong_actuator(env):
    with pytest.raises(AgentError, match="hinge damper"):
        make_policy("trim-lqr", env)
    with pytest.raises(AgentError, match="AirfoilFlutter-v2"):
        make_policy("semi-active", gym.make("AirfoilFlutterForcing-v2"))
    with pytest.raises(AgentError, match="four"):
        make_policy("semi-active:1,2", env)


@pytest.mark.slow
def test_flutter_speed_is_the_recorded_one():
    measured, rates = measure_flap_flutter_speed()
    assert measured == pytest.approx(FLAP_FLUTTER_SPEED, rel=2e-4)
    # the flutter frequency near ω_α (Theodorsen: ω_F/ω_α = 1.05 for this flap)
    (u, _, w) = min(rates, key=lambda x: abs(x[1]))
    assert 1.0 < w * u < 1.1


def test_clipped_lqr_is_the_lqr_moment_where_a_damper_can_give_it():
    """The clipped-optimal law sets the damper to give the LQR's hinge moment u* where u* opposes β̇
    (c = -u*/β̇, at most c_max) and switches it off where it cannot; its LQR's gain is mostly on the
    pitch (the moment in phase with α: on this section the clipped law destabilises the cycle,
    docs/v2_flap_design.md records it)."""
    from agents.policies.semi_active import ClippedLQR

    env = gym.make(ID, U_ratio=1.2, gust=None)
    pol = ClippedLQR(env, r=1.0)
    obs, _ = env.reset(seed=0)
    for _ in range(50):
        a = pol(obs)
        assert -1.0 <= a[0] <= 1.0
        obs, *_ = env.step(a)
    K = pol.K[:6]
    assert abs(K[1]) > 10 * max(abs(K[0]), abs(K[2]))
    x = obs[:6] * env.unwrapped.scales
    w = pol.w_alpha
    q = np.array([x[0], x[1], x[2], x[3] / w, x[4] / w, x[5] / w])
    u = -float(pol.K @ np.concatenate([q, pol.lag]))
    a = pol(obs)[0]
    if u * q[5] >= 0:
        assert a == -1.0
    else:
        c_bar = env.unwrapped.c_max / (pol.mass * w)
        assert a == pytest.approx(2.0 * min(1.0, -u / q[5] / c_bar) - 1.0, abs=1e-6)
    env.close()
