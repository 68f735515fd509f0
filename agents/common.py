"""Shared pieces of the agents: env ids, policy specifications, model loading.

A policy specification is a string:

    uncontrolled          the neutral action (no damping, no force)
    random                uniform actions from the action space (seeded)
    constant:<v>          the same action v ∈ [-1, 1] for every actuator
    feedback:<g1,g2,...>  a linear law a = clip(g · obs + b) (see FeedbackPolicy)
    ppo:<path>            a stable-baselines3 PPO run folder or model .zip

Loading a ``ppo:`` model unpickles code: only load files you trust.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import flutter_env  # noqa: F401  (registers the ids)

ENV_IDS = ("AirfoilFlutter-v0", "AirfoilFlutterForcing-v0")
#: Observation entries per moving point (see AirfoilFlutterEnv's docstring).
OBS_PER_POINT = 6


class AgentError(ValueError):
    """Bad input to the agents' tools (unknown id, policy spec, model file)."""


def check_env_id(env_id: str) -> str:
    """Return ``env_id`` if it is registered, else raise with close matches."""
    if env_id in gym.registry:
        return env_id
    close = difflib.get_close_matches(env_id, list(ENV_IDS) + list(gym.registry), n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    raise AgentError(f"unknown environment id {env_id!r}{hint} (flutter-env provides {', '.join(ENV_IDS)})")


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


def resolve_model_path(path: str) -> tuple[Path, Path | None]:
    """The model .zip and its VecNormalize statistics (or None) of a run folder or file.

    A run folder gives model.zip with vecnormalize.pkl (saved together at the
    end of training). A file ``best_model.zip`` pairs with
    ``best_vecnormalize.pkl`` (saved at the same evaluation), any other
    ``NAME.zip`` with ``NAME_vecnormalize.pkl`` (checkpoints:
    ``ppo_vecnormalize_<N>_steps.pkl``) or else the folder's vecnormalize.pkl.
    """
    p = Path(path)
    if p.is_dir():
        for name in ("model.zip", "best_model.zip"):
            if (p / name).exists():
                p = p / name
                break
        else:
            raise AgentError(f"no model.zip or best_model.zip in the folder {str(p)!r}")
    if not p.exists():
        raise AgentError(f"model file {str(p)!r} does not exist")
    if p.suffix != ".zip":
        raise AgentError(f"model file {str(p)!r} is not a stable-baselines3 .zip")
    stem = p.stem
    candidates = []
    if stem == "best_model":
        candidates.append(p.with_name("best_vecnormalize.pkl"))
    elif stem == "model":
        candidates.append(p.with_name("vecnormalize.pkl"))
    else:
        parts = stem.rsplit("_", 2)  # ppo_<N>_steps -> ppo_vecnormalize_<N>_steps
        if len(parts) == 3 and parts[2] == "steps":
            candidates.append(p.with_name(f"{parts[0]}_vecnormalize_{parts[1]}_steps.pkl"))
        candidates.append(p.with_name(f"{stem}_vecnormalize.pkl"))
        candidates.append(p.with_name("vecnormalize.pkl"))
    stats = next((c for c in candidates if c.exists()), None)
    return p, stats


def _trained_env_id(model_path: Path) -> str | None:
    """The env id recorded in the run's config.yml next to the model (None if absent)."""
    for folder in (model_path.parent, model_path.parent.parent):
        cfg = folder / "config.yml"
        if cfg.exists():
            import yaml

            try:
                data = yaml.safe_load(cfg.read_text()) or {}
            except Exception as exc:
                raise AgentError(f"could not read {str(cfg)!r}: {exc}") from exc
            if isinstance(data, dict) and len(data) == 1:
                return next(iter(data))
            return None
    return None


class PPOPolicy:
    """A trained PPO policy with its observation normalisation (deterministic).

    Loading unpickles code from the model and statistics files: load only
    files you trust.
    """

    def __init__(self, path: str, env: gym.Env):
        try:
            from stable_baselines3 import PPO
            from stable_baselines3.common.vec_env import VecNormalize
        except ImportError as exc:  # pragma: no cover
            raise AgentError("ppo policies need the training extra: pip install 'flutter-env[train]'") from exc
        model_path, stats_path = resolve_model_path(path)
        self.model_path, self.stats_path = model_path, stats_path
        env_id = env.spec.id if env.spec is not None else None
        trained_id = _trained_env_id(model_path)
        if env_id is not None and trained_id is not None and trained_id != env_id:
            raise AgentError(
                f"model {str(model_path)!r} was trained on {trained_id!r} (its config.yml), not on {env_id!r}"
            )
        try:
            self.model = PPO.load(str(model_path), device="cpu")
        except Exception as exc:  # corrupt zip, wrong format
            raise AgentError(f"could not load the PPO model {str(model_path)!r}: {type(exc).__name__}: {exc}") from exc
        if self.model.observation_space.shape != env.observation_space.shape:
            raise AgentError(
                f"model {str(model_path)!r} expects observations of shape {self.model.observation_space.shape},"
                f" the environment gives {env.observation_space.shape}: it was trained for another env or config"
            )
        if self.model.action_space.shape != env.action_space.shape:
            raise AgentError(
                f"model {str(model_path)!r} acts with shape {self.model.action_space.shape},"
                f" the environment expects {env.action_space.shape}: it was trained for another env or config"
            )
        self.obs_rms = None
        self.clip_obs = 10.0
        self.epsilon = 1e-8
        self.norm_obs = False
        if stats_path is not None:
            import pickle

            try:
                with open(stats_path, "rb") as fh:
                    vn = pickle.load(fh)
            except Exception as exc:
                raise AgentError(
                    f"could not read the normalisation statistics {str(stats_path)!r}: {type(exc).__name__}: {exc}"
                ) from exc
            if not isinstance(vn, VecNormalize):
                raise AgentError(f"{str(stats_path)!r} holds a {type(vn).__name__}, not VecNormalize statistics")
            if np.shape(vn.obs_rms.mean) != env.observation_space.shape:
                raise AgentError(
                    f"the normalisation statistics {str(stats_path)!r} are for observations of shape"
                    f" {np.shape(vn.obs_rms.mean)}, the environment gives {env.observation_space.shape}"
                )
            self.norm_obs = bool(vn.norm_obs)
            self.obs_rms = vn.obs_rms
            self.clip_obs = float(vn.clip_obs)
            self.epsilon = float(vn.epsilon)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float64)
        if self.norm_obs:
            o = np.clip(
                (o - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon), -self.clip_obs, self.clip_obs
            )
        action, _ = self.model.predict(o.astype(np.float32), deterministic=True)
        return np.clip(action, -1.0, 1.0).astype(np.float32)


def make_policy(spec: str, env: gym.Env, seed: int | None = None):
    """A callable obs -> action for a policy specification (see module doc)."""
    kind, _, arg = spec.partition(":")
    if not isinstance(spec, str):
        raise AgentError(f"a policy specification must be a string, got {spec!r}")
    if kind == "uncontrolled" and not arg:
        a0 = neutral_action(env)
        return lambda obs: a0
    if kind == "random" and not arg:
        rng = np.random.default_rng(seed)
        low, high = env.action_space.low, env.action_space.high
        return lambda obs: rng.uniform(low, high).astype(np.float32)
    if kind == "constant":
        try:
            v = float(arg)
        except ValueError:
            raise AgentError(f"constant policy needs a number in [-1, 1], got {arg!r}") from None
        if not (np.isfinite(v) and -1.0 <= v <= 1.0):
            raise AgentError(f"constant action must lie in [-1, 1], got {v!r}")
        a = np.full(env.action_space.shape, v, dtype=np.float32)
        return lambda obs: a
    if kind == "feedback":
        fb = parse_feedback(arg)
        base = env.unwrapped
        n_points = int(getattr(base, "n_points", 1))
        n_act = int(np.prod(env.action_space.shape))
        if n_act % n_points:
            raise AgentError(f"cannot split {n_act} actions over {n_points} moving points")
        per_point = n_act // n_points
        return lambda obs: fb(obs, n_points, per_point)
    if kind == "ppo":
        if not arg:
            raise AgentError("ppo policy needs a path: ppo:<run folder or model.zip>")
        return PPOPolicy(arg, env)
    raise AgentError(
        f"unknown policy {spec!r}; use uncontrolled, random, constant:<v>, feedback:<g1,g2,...>, or ppo:<path>"
    )
