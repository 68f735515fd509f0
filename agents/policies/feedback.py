"""The no-control action and the linear feedback law of the v0 envs (the paper's model)."""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from ..errors import AgentError

__all__ = ["OBS_PER_POINT", "FeedbackPolicy", "neutral_action", "parse_feedback"]

#: Observation entries per moving point (see AirfoilFlutterEnv's docstring).
OBS_PER_POINT = 6


def neutral_action(env: gym.Env) -> np.ndarray:
    """The action that applies no control: a = -1 for damping (c = 0), a = 0 for forcing (F = 0)."""
    base = env.unwrapped
    space = env.action_space
    if hasattr(base, "neutral_action"):
        return np.asarray(base.neutral_action, dtype=np.float32).reshape(space.shape)
    control = getattr(base, "control", None)
    if control == "damping":
        return np.full(space.shape, -1.0, dtype=np.float32)
    if control == "forcing":
        return np.zeros(space.shape, dtype=np.float32)
    raise AgentError(f"cannot tell the no-control action of {type(base).__name__} (control={control!r})")


@dataclass
class FeedbackPolicy:
    """a_p = clip(g · obs_p + bias, -1, 1) for each moving point p.

    obs_p is the point's block of the observation (6 entries: dx, dy, vx, vy,
    φ - φ_eq, dφ/dt, scaled as the env documents). The spec
    ``feedback:g1,g2,...[;b]`` gives up to 6 gains (missing gains are 0) and
    an optional bias b. Every action of a point (normal, and tangent with
    ``tangential=True``) gets the same law. See agents/README.md for the tuned
    laws.
    """

    gains: np.ndarray
    bias: float = 0.0

    def __call__(self, obs: np.ndarray, n_points: int, per_point: int) -> np.ndarray:
        obs = np.asarray(obs, dtype=float)
        g = np.zeros(OBS_PER_POINT)
        g[: self.gains.size] = self.gains
        out = np.empty(n_points * per_point, dtype=np.float32)
        for p in range(n_points):
            o = obs[OBS_PER_POINT * p : OBS_PER_POINT * (p + 1)]
            out[p * per_point : (p + 1) * per_point] = np.clip(float(g @ o) + self.bias, -1.0, 1.0)
        return out


def parse_feedback(text: str) -> FeedbackPolicy:
    gains_s, _, bias_s = text.partition(";")
    try:
        gains = np.array([float(g) for g in gains_s.split(",") if g.strip()], dtype=float)
        bias = float(bias_s) if bias_s.strip() else 0.0
    except ValueError:
        raise AgentError(f"feedback gains must be comma-separated numbers (optionally ';bias'), got {text!r}") from None
    if gains.size > OBS_PER_POINT:
        raise AgentError(
            f"feedback takes at most {OBS_PER_POINT} gains (one per observation entry of a point), got {text!r}"
        )
    if gains.size == 0 or not np.all(np.isfinite(gains)) or not np.isfinite(bias):
        raise AgentError(f"feedback gains must be finite numbers, got {text!r}")
    return FeedbackPolicy(gains=gains, bias=bias)
