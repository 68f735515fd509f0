"""trim-lqg (agents.policies.lqg): trim-lqr's regulator on a Kalman filter whose model holds the
turbulence's shaping filter."""

import gymnasium as gym
import numpy as np
import pytest

import flutter_env  # noqa: F401
from agents.errors import AgentError
from agents.policies import make_policy


def test_the_filter_estimates_the_unobserved_gust():
    """The gust is not in the observation; the filter's estimate of it (the shaping filter's output
    C_w x̂) follows the gust the flow meets at mid-chord (a correlation above 0.5 within two control
    steps of lag; measured 0.72 at one step: the gust shows in the section's motion after it acts)."""
    env = gym.make("AirfoilFlutterForcing-v2", U_ratio=1.2)
    pol = make_policy("trim-lqg", env)
    obs, _ = env.reset(seed=3)
    est, true = [], []
    for _ in range(400):
        obs, _, term, _, info = env.step(pol(obs))
        assert not term
        est.append(float(pol.design["C_w"] @ pol.x))
        true.append(info["gust_velocity"])
    est, true = np.array(est[50:]), np.array(true)
    corr = [np.corrcoef(est, true[50 - lag : len(true) - lag])[0, 1] for lag in range(3)]
    assert max(corr) > 0.5, corr
    assert 0.3 < est.std() / true[50:].std() < 3.0
    env.close()


def test_trim_lqg_quenches_the_cycle_in_still_air():
    env = gym.make("AirfoilFlutterForcing-v2", U_ratio=1.3, gust=None)
    alphas = {}
    for spec in ("uncontrolled", "trim-lqg"):
        pol = make_policy(spec, env)
        obs, _ = env.reset(seed=0)
        a = []
        for _ in range(400):
            obs, _, term, _, info = env.step(pol(obs))
            a.append(info["pitch"])
        alphas[spec] = 0.5 * np.ptp(a[-100:])
    env.close()
    assert alphas["trim-lqg"] < 0.1 * alphas["uncontrolled"]


def test_trim_lqg_refuses_what_it_cannot_design():
    with pytest.raises(AgentError, match="state-space form"):
        make_policy("trim-lqg", gym.make("AirfoilFlutterForcing-v2", gust="one_minus_cosine"))
    with pytest.raises(AgentError, match="AirfoilFlutterForcing-v2"):
        make_policy("trim-lqg", gym.make("AirfoilFlutterForcing-v1"))
    with pytest.raises(AgentError, match="r must be > 0"):
        make_policy("trim-lqg:0.75,0,1,0", gym.make("AirfoilFlutterForcing-v2"))
