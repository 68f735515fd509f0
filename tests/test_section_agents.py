"""The controllers of the v1 envs (agents.policies): the LQR's design against
its model, its errors, what it does to the limit cycle, and the batched evaluation."""

from __future__ import annotations

import numpy as np
import pytest

from agents.common import make_env
from agents.errors import AgentError
from agents.evaluate import run_episode, run_episodes_batched
from agents.policies import make_policy


@pytest.fixture(scope="module")
def forcing_env():
    env = make_env("AirfoilFlutterForcing-v1")
    yield env
    env.close()


def test_lqr_stabilises_its_unstable_design_model(forcing_env):
    """At U/(b ω_α) = 6.79 Jones's model of the section is beyond its flutter speed
    (6.285): the open-loop discrete model has an eigenvalue outside the unit circle,
    the closed loop none."""
    from scipy.linalg import expm

    pol = make_policy("lqr", forcing_env, seed=0)
    assert np.all(np.abs(pol.closed_loop) < 1.0)
    from flutter_env.analysis import jones_state_space

    cfg = forcing_env.unwrapped.config
    import dataclasses

    sys = jones_state_space(dataclasses.replace(cfg.section, beta_alpha=0.0), 1.0, omega_alpha=1.0 / cfg.U_star)
    assert np.max(np.abs(np.linalg.eigvals(expm(np.array(sys.A) * pol.dt)))) > 1.0


def test_lqr_reduces_the_limit_cycle(forcing_env):
    env = forcing_env
    amps = {}
    for spec in ("uncontrolled", "lqr"):
        obs, _ = env.reset(seed=4)
        pol = make_policy(spec, env, seed=4)
        pitch = []
        for _ in range(150):
            obs, _, term, _, info = env.step(pol(obs))
            assert not term
            pitch.append(info["pitch"])
        amps[spec] = 0.5 * np.ptp(pitch[75:])
    assert amps["lqr"] < 0.5 * amps["uncontrolled"]


def test_batched_evaluation_equals_single_episodes():
    """A stateful policy (the LQR's lag estimate) over the batched path and one env per
    episode: the same records."""
    kw = {"max_episode_steps": 25}
    batched = run_episodes_batched("AirfoilFlutterForcing-v1", "lqr", [2, 3], kw)
    for seed, rec in zip((2, 3), batched, strict=True):
        env = make_env("AirfoilFlutterForcing-v1", kw)
        single = run_episode(env, make_policy("lqr", env, seed=seed), seed)
        assert single["length"] == rec["length"] == 25
        assert abs(single["mean_lift_gain"] - rec["mean_lift_gain"]) <= 1e-10
        assert abs(single["lco_amplitude"] - rec["lco_amplitude"]) <= 1e-10


@pytest.mark.parametrize(
    "env_id,spec,match",
    [
        ("AirfoilFlutter-v0", "lqr", "v1"),
        ("AirfoilFlutterForcing-v1", "lqr:1,2", "three"),
        ("AirfoilFlutterForcing-v1", "lqr:1,1,0", "r must be > 0"),
        ("AirfoilFlutterForcing-v1", "lqr:1,-1,1", "q_alpha"),
        ("AirfoilFlutterForcing-v1", "feedback:1,2,3,4,5", "at most 4"),
    ],
)
def test_bad_policy_specs(env_id, spec, match):
    env = make_env(env_id)
    with pytest.raises(AgentError, match=match):
        make_policy(spec, env, seed=0)


def test_section_feedback_acts_on_the_section_block(forcing_env):
    pol = make_policy("feedback:0,0,0,-2;0.1", forcing_env, seed=0)
    obs = np.zeros(forcing_env.observation_space.shape, dtype=np.float32)
    obs[-1] = 0.3  # α̇
    obs[:12] = 5.0  # the points' entries are ignored
    np.testing.assert_allclose(pol(obs), [-0.5], atol=1e-7)


def test_lqr_says_why_it_cannot_be_designed(forcing_env, monkeypatch):
    """No equilibrium to linearise about, and an actuator without authority (the flutter mode,
    unstable at U/U_F = 1.1, unreachable): each a clear AgentError, not a gain matrix of NaNs."""
    import agents.policies.lqr as sp
    from flutter_env.errors import SimulationError

    def no_equilibrium(env):
        raise SimulationError("the static equilibrium iteration did not converge")

    monkeypatch.setattr(sp, "actuator_authority", no_equilibrium)
    with pytest.raises(AgentError, match="no static equilibrium to linearise about"):
        make_policy("lqr", forcing_env, seed=0)
    monkeypatch.setattr(sp, "actuator_authority", lambda env: (0.0, 0.0))
    with pytest.raises(AgentError, match="unstable mode the actuator cannot reach"):
        make_policy("lqr", forcing_env, seed=0)
