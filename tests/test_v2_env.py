"""AirfoilFlutterForcing-v2: v1's section over a flight envelope, in turbulence, with the
fatigue-priced reward. The API and checkers, seeding, the batched env against single envs,
each env at its own speed, the equilibrium the observation is taken about (against the full
model's at speeds off the grid), the fatigue window (against a sinusoid's mean square and the
uncontrolled cycle), the reward's terms, the classical policies, bad input."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import flutter_env  # noqa: F401
from agents import evaluate as ev
from agents.errors import AgentError
from agents.policies import make_policy
from flutter_env.envs.base import config_key
from flutter_env.envs.v1 import static_reference, v1_config
from flutter_env.envs.v2 import config as v2c

ID = "AirfoilFlutterForcing-v2"


@pytest.fixture(scope="module")
def env():
    e = gym.make(ID)
    yield e
    e.close()


def test_env_checker_spaces_and_registration(env):
    check_env(env.unwrapped, skip_render_check=True)
    assert env.spec.max_episode_steps == 400
    base = env.unwrapped
    assert base.observation_space.shape == (6 * base.k + 5,)
    assert base.config.fidelity == "transpiration" and base.segment_damping == v2c.DEFAULT_SEGMENT_DAMPING
    assert base.gust == "von_karman" and base.gust_parameters["intensity"] == v2c.DEFAULT_TURBULENCE["intensity"]


def test_speed_is_drawn_over_the_envelope_and_observed(env):
    speeds = []
    for seed in range(12):
        obs, info = env.reset(seed=seed)
        u = info["U_ratio"]
        speeds.append(u)
        assert v2c.DEFAULT_ENVELOPE[0] <= u <= v2c.DEFAULT_ENVELOPE[1]
        assert obs[-1] == np.float32((u - v2c.AIR_DATA_CENTRE) / v2c.AIR_DATA_SCALE)
    assert np.ptp(speeds) > 0.2  # uniform over a 0.4 range: 12 draws spread
    obs, info = env.reset(seed=0, options={"U_ratio": 0.9})
    assert info["U_ratio"] == 0.9 and math.isclose(obs[-1], -1.5, rel_tol=1e-6)


def test_seeding_is_exact_and_the_vector_env_equals_single_envs():
    """Same seeds, same trajectories (turbulence, speeds and starts included); the batched vector
    env, whose environments fly at different speeds in one compiled run, gives the single envs'
    observations and rewards to rounding."""
    seeds = [3, 4, 5]
    venv = gym.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point")
    singles = [gym.make(ID) for _ in seeds]
    twin = gym.make(ID)
    obs, info = venv.reset(seed=seeds)
    assert len(set(np.round(info["U_ratio"], 6))) == 3
    for j, s in enumerate(singles):
        o, _ = s.reset(seed=seeds[j])
        np.testing.assert_array_equal(o, obs[j])
    twin.reset(seed=seeds[0])
    rng = np.random.default_rng(0)
    for _ in range(25):
        a = rng.uniform(-0.6, 0.6, (3, 1)).astype(np.float32)
        o, r, term, trunc, _ = venv.step(a)
        assert not term.any()
        o1, r1, *_ = twin.step(a[0])
        for j, s in enumerate(singles):
            oj, rj, tj, _, _ = s.step(a[j])
            # one env's arithmetic is the same in a block of three (its own rows): rounding at most
            np.testing.assert_allclose(oj, o[j], rtol=0, atol=1e-5)
            assert abs(rj - r[j]) <= 1e-9 * (1 + abs(rj))
            if j == 0:  # the same seed twice: the same episode, bit for bit
                np.testing.assert_array_equal(o1, oj)
                assert r1 == rj
    for e in (venv, twin, *singles):
        e.close()


def test_same_seed_same_episode():
    a, b = gym.make(ID), gym.make(ID)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for _ in range(10):
        ra = a.step(np.array([0.3], np.float32))
        rb = b.step(np.array([0.3], np.float32))
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1] == rb[1]
    a.close()
    b.close()


@pytest.mark.parametrize("u", [1.03, 1.23, 1.37])
def test_the_equilibrium_between_grid_speeds_is_the_full_models(env, u):
    """The observation's and the reward's equilibrium at a speed off the grid (cubic splines over
    the grid's 13 speeds) against the full model's static equilibrium solved at that speed:
    the interpolation error of a smooth function on a 0.05 grid, far below the cycle's scales."""
    base = env.unwrapped
    got = base.envelope_ref.equilibrium(u)
    cfg = base.config.replace(U_star=u * base.flutter_speed)
    want = static_reference(cfg)
    assert abs(got["lift_eq"] - want.lift_eq) < 1e-6 * abs(want.lift_eq)
    np.testing.assert_allclose(got["q_eq"], want.q_eq, rtol=1e-6)
    np.testing.assert_allclose(got["xi_eq"], want.xi_eq, rtol=1e-9, atol=1e-9)


def test_fatigue_window_is_a_sinusoids_mean_square(env):
    """The window (one nominal period of substeps, a ring buffer fed a control step at a time)
    against a sinusoid whose period it holds a whole number of times: fatigue = (A/A_F)²
    (the mean square of A sin over whole periods is A²/2), whatever the phase of the feed."""
    base = env.unwrapped
    base.reset(seed=0)
    n = base._window.size
    A = math.radians(3.0)
    t = np.arange(5 * n + 7)
    alpha = 0.05 + A * np.sin(2 * np.pi * t / n)
    f = None
    for i in range(0, t.size - 20, 20):
        f = base._push_window(alpha[i : i + 20])
    np.testing.assert_allclose(f, (A / v2c.FATIGUE_AMPLITUDE) ** 2, rtol=1e-9)
    base._push_window(np.full(3 * n, 0.07))  # a steady offset: no fatigue
    assert base._push_window(np.full(20, 0.07)) == pytest.approx(0.0, abs=1e-20)


def test_uncontrolled_cycle_in_still_air_has_fatigue_about_one_and_the_reward_its_terms():
    """At U/U_F = 1.1 in still air the uncontrolled cycle (±4.49°) has fatigue (4.49/4.5)² ≈ 1
    by construction of the unit; every step's reward is its three terms."""
    e = gym.make(ID, U_ratio=1.1, gust=None, effort_weight=0.3)
    e.reset(seed=2)
    fats = []
    for _ in range(80):
        _, r, term, _, info = e.step(np.array([0.0], np.float32))
        assert not term
        want = info["lift_gain"] - e.unwrapped.fatigue_weight * info["fatigue"] - 0.3 * info["effort"]
        assert r == pytest.approx(want, abs=1e-15)
        fats.append(info["fatigue"])
    assert 0.9 < np.mean(fats[-40:]) < 1.05
    # a full push held: the lift rises by the actuator's authority, the cycle decays, the effort is 1
    e.reset(seed=2)
    for _ in range(200):
        _, r, term, _, info = e.step(np.array([1.0], np.float32))
    assert info["effort"] == pytest.approx(1.0)
    assert info["lift_gain"] > 0.1 and info["fatigue"] < 0.1 * np.mean(fats[-40:])
    e.close()


def test_termination_cost_is_never_cheaper_than_going_on(env):
    base = env.unwrapped
    base.reset(seed=0)
    bound = 2 * (base.pitch_limit / v2c.FATIGUE_AMPLITUDE) ** 2
    assert base.termination_cost() == pytest.approx(400 * base.fatigue_weight * bound)
    fixed = gym.make(ID, termination_penalty=2.5)
    fixed.reset(seed=0)
    assert fixed.unwrapped.termination_cost() == 2.5
    fixed.close()


def test_trim_lqr_quenches_the_cycle_that_a_held_push_leaves():
    """At U/U_F = 1.3 in still air a held full push leaves a cycle; the scheduled trim + LQR
    (designed on Jones's model, not on this env) cuts the pitch amplitude of the episode's
    second half to below a quarter of it, while keeping most of the push's lift."""
    out = {}
    for spec in ("constant:1", "trim-lqr", "scheduled-lqr"):
        e = gym.make(ID, U_ratio=1.3, gust=None)
        obs, _ = e.reset(seed=1)
        pol = make_policy(spec, e, seed=1)
        al, gain = [], []
        for _ in range(200):
            obs, r, term, _, info = e.step(pol(obs))
            assert not term
            al.append(info["pitch"])
            gain.append(info["lift_gain"])
        out[spec] = (0.5 * np.ptp(al[100:]), np.mean(gain[100:]))
        e.close()
    assert out["constant:1"][0] > math.radians(2.0)
    assert out["scheduled-lqr"][0] < 0.25 * out["constant:1"][0]  # feedback alone quenches it too
    assert out["trim-lqr"][1] > out["scheduled-lqr"][1] + 0.05  # the trim keeps the push's lift
    assert out["trim-lqr"][0] < 0.25 * out["constant:1"][0]
    assert out["trim-lqr"][1] > 0.5 * out["constant:1"][1]


def test_evaluate_reports_the_reward_terms_and_uses_the_protocol(tmp_path):
    res = ev.evaluate(ID, "constant:0.5", episodes=2, verbose=False, env_kwargs={"U_ratio": 1.2})
    assert res["seed"] == v2c.EVALUATION_SEED
    for key in ("mean_fatigue", "mean_effort", "mean_lift_gain", "lco_amplitude"):
        assert key in res
    assert res["mean_effort"] == pytest.approx(0.25)
    assert all(r["U_ratio"] == 1.2 for r in res["records"])
    assert ev.protocol_defaults(ID) == (v2c.EVALUATION_EPISODES, v2c.EVALUATION_SEED)


def test_render_frame(env):
    e = gym.make(ID, render_mode="rgb_array")
    e.reset(seed=0)
    e.step(np.array([0.5], np.float32))
    frame = e.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0
    e.close()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"envelope": (1.4, 1.0)}, r"envelope must have low <= high"),
        ({"envelope": None}, "envelope"),
        ({"envelope": (0.5, 1.2)}, r"envelope\[0\]"),
        ({"envelope": (1.0, 1.7)}, r"envelope\[1\]"),
        ({"envelope": "wide"}, "envelope"),
        ({"U_ratio": 2.0}, "U_ratio"),
        ({"fatigue_weight": -0.1}, "fatigue_weight"),
        ({"fatigue_weight": float("nan")}, "fatigue_weight"),
        ({"effort_weight": float("inf")}, "effort_weight"),
        ({"termination_penalty": -1.0}, "termination_penalty"),
        ({"control": "damping"}, "control"),
        ({"start": "attractor"}, "start"),
        ({"amplitude_penalty": 1.0}, "amplitude_penalty"),
        ({"gust": "hurricane"}, "gust"),
        ({"gust_options": {"intensity": -0.01}}, "intensity"),
    ],
)
def test_bad_arguments_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        gym.make(ID, **kwargs)


def test_bad_reset_option_and_policies(env):
    with pytest.raises(ValueError, match="U_ratio"):
        env.reset(options={"U_ratio": 1.6})
    with pytest.raises(ValueError, match="not known"):
        env.reset(options={"pitch_kick": 0.01})
    with pytest.raises(AgentError, match="trim"):
        make_policy("trim-lqr:1.5", env)
    with pytest.raises(AgentError, match="v2"):
        make_policy("trim-lqr", gym.make("AirfoilFlutterForcing-v1"))


def test_v1_config_is_v2s_section():
    """v2 flies v1's section and segment: its model configuration at the nominal speed is v1's
    on the transpiration engine (the segment's damping is the env's, not the model's)."""
    e = gym.make(ID)
    assert config_key(e.unwrapped.config) == config_key(v1_config(fidelity="transpiration"))
    e.close()


def test_strong_turbulence_warns_with_the_measured_rate():
    with pytest.warns(UserWarning, match=r"8 of 50 at 0.06.*pitch_limit"):
        e = gym.make(ID, gust_options={"intensity": 0.05})
    e.close()
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        gym.make(ID, gust_options={"intensity": 0.04}).close()


def test_sb3_checker(env):
    """stable-baselines3's checker passes without a warning (the observation box symmetric and
    bounded, float32 spaces, seeding)."""
    pytest.importorskip("stable_baselines3")
    import warnings

    from stable_baselines3.common.env_checker import check_env as sb3_check

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sb3_check(env.unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []


def test_vector_autoreset_draws_a_new_speed_and_sets_it():
    """After a truncation the vector env's next step resets the env (NEXT_STEP): a new speed is
    drawn, observed, and flown (the batch's springs for that env are the new speed's)."""
    venv = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=2)
    obs, info = venv.reset(seed=[7, 8])
    first = info["U_ratio"].copy()
    for _ in range(2):
        obs, _, term, trunc, info = venv.step(np.zeros((2, 1), np.float32))
    assert trunc.all() and not term.any()
    obs, _, _, _, info = venv.step(np.zeros((2, 1), np.float32))  # the autoreset step
    new = info["U_ratio"]
    assert not np.allclose(new, first)
    np.testing.assert_allclose(obs[:, -1], (new - v2c.AIR_DATA_CENTRE) / v2c.AIR_DATA_SCALE, rtol=1e-6)
    run = venv.unwrapped.batch.run
    for j, env in enumerate(venv.unwrapped.envs):
        held = run.sec_par[j].copy()
        qdd = run.qdd[j].copy()
        run.set_speed(j, first[j] * env.flutter_speed)
        old = run.sec_par[j].copy()
        run.set_speed(j, new[j] * env.flutter_speed)  # the row the autoreset should have set
        np.testing.assert_array_equal(held, run.sec_par[j])
        assert not np.array_equal(held, old)  # (the springs depend on the speed)
        run.qdd[j] = qdd
        assert env.U_ratio == new[j]
    venv.close()
