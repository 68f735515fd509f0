"""Shared pieces of the agents: env ids, policy specifications, model loading.

A policy specification is a string:

    uncontrolled          the neutral action (no damping, no force)
    random                uniform actions from the action space (seeded)
    constant:<v>          the same action v ∈ [-1, 1] for every actuator
    feedback:<g1,g2,...>  a linear law a = clip(g · obs + b) (see FeedbackPolicy; on v1 the
                          section's block, agents.section_policies.SectionFeedbackPolicy)
    lqr[:q_h,q_alpha,r]   v1 only: LQR on Jones's model of the section (agents.section_policies)
    ppo:<path>            a stable-baselines3 PPO run folder or model .zip (sac:<path>, td3:<path>
                          for those algorithms' models, e.g. rl-zoo3 runs)

Loading a ``ppo:`` model unpickles code: only load files you trust.
"""

from __future__ import annotations

import difflib
import json
import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np

import flutter_env  # noqa: F401  (registers the ids)

ENV_IDS = ("AirfoilFlutter-v0", "AirfoilFlutterForcing-v0", "AirfoilFlutter-v1", "AirfoilFlutterForcing-v1")
#: Observation entries per moving point (see AirfoilFlutterEnv's docstring).
OBS_PER_POINT = 6


class AgentError(ValueError):
    """Bad input to the agents' tools (unknown id, policy spec, model file)."""


#: The env classes every id the agents accept must make (the paper's model, v0; the typical section, v1).
ENTRY_POINTS = (
    "flutter_env.envs.airfoil_flutter:AirfoilFlutterEnv",
    "flutter_env.envs.section_flutter:SectionFlutterEnv",
)


def flutter_env_ids() -> list[str]:
    """Every registered id whose entry point is one of flutter-env's env classes
    (the built-in ids first, then any registered by the user)."""
    extra = sorted(k for k, spec in gym.registry.items() if spec.entry_point in ENTRY_POINTS and k not in ENV_IDS)
    return list(ENV_IDS) + extra


def check_env_id(env_id: str) -> str:
    """Return ``env_id`` if it is a registered flutter-env environment, else raise
    with close matches (an id of another package, e.g. CartPole-v1, is refused:
    the agents read flutter-env's observations, actions and infos)."""
    if not isinstance(env_id, str):
        raise AgentError(f"an environment id must be a string, got {env_id!r}")
    ours = flutter_env_ids()
    if env_id in ours:
        return env_id
    if env_id in gym.registry:
        raise AgentError(
            f"{env_id!r} is not a flutter-env environment (its entry point is"
            f" {gym.registry[env_id].entry_point!r}); flutter-env provides {', '.join(ours)}"
        )
    close = difflib.get_close_matches(env_id, ours, n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    raise AgentError(f"unknown environment id {env_id!r}{hint} (flutter-env provides {', '.join(ours)})")


def make_env(env_id: str, env_kwargs: dict | None = None) -> gym.Env:
    """``gym.make`` of a checked id; bad keyword arguments raise AgentError naming them."""
    check_env_id(env_id)
    kwargs = {} if env_kwargs is None else env_kwargs
    if not isinstance(kwargs, dict):
        raise AgentError(f"env_kwargs must be a dict of keyword arguments, got {kwargs!r}")
    try:
        return gym.make(env_id, **kwargs)
    except TypeError as exc:  # an unknown keyword: gym.make passes them to the class
        raise AgentError(f"env_kwargs {kwargs!r} do not fit {env_id!r}: {exc}") from None
    except ValueError as exc:  # a bad value: the env's own message names it
        raise AgentError(f"env_kwargs for {env_id!r}: {exc}") from None


def parse_env_kwargs(text: str, flag: str = "--env-kwargs") -> dict:
    """The JSON object given to a command-line ``flag``, or AgentError naming the flag."""
    try:
        kwargs = json.loads(text)
    except json.JSONDecodeError as exc:
        raise AgentError(f"{flag} must be a JSON object, e.g. '{{\"U_inf\": 1.2}}'; got {text!r} ({exc})") from None
    if not isinstance(kwargs, dict):
        raise AgentError(f"{flag} must be a JSON object, got {text!r}")
    return kwargs


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0 (seeds, counts)."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    import argparse

    value = nonnegative_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def check_writable(path, flag: str) -> Path:
    """Refuse, before any work, an output file that cannot be written: its folder
    missing or read-only, or the path a folder or a read-only file."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise AgentError(f"{flag} {str(p)!r} is a folder, not a file")
    if not folder.is_dir():
        raise AgentError(f"{flag} {str(p)!r}: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise AgentError(f"{flag} {str(p)!r} is not writable")
    return p


def check_writable_folder(path, flag: str) -> Path:
    """Refuse, before any work, an output folder that cannot be made or written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise AgentError(f"{flag} {str(p)!r} exists and is not a folder")
    existing = p
    while not existing.exists():
        existing = existing.parent
    if not os.access(existing, os.W_OK | os.X_OK):
        raise AgentError(f"{flag} {str(p)!r} cannot be written (no write access to {str(existing)!r})")
    return p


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
    ``ppo_vecnormalize_<N>_steps.pkl``), ``NAME/vecnormalize.pkl`` (an rl-zoo3
    run folder: ``<env id>.zip`` beside ``<env id>/``) or else the folder's
    vecnormalize.pkl.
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
        candidates.append(p.parent / stem / "vecnormalize.pkl")  # rl-zoo3: <run>/<env id>.zip, <run>/<env id>/
        candidates.append(p.with_name("vecnormalize.pkl"))
    stats = next((c for c in candidates if c.exists()), None)
    return p, stats


def _zoo_yaml(text: str):
    """rl-zoo3's args.yml: an OrderedDict dumped with PyYAML's python tag, read
    with the safe loader (the tag is turned into a plain dict; nothing is run)."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    def ordered_dict(loader, node):
        pairs = loader.construct_sequence(node.value[0], deep=True) if node.value else []
        return {k: v for k, v in pairs}

    Loader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", ordered_dict)
    return yaml.load(text, Loader=Loader)  # a SafeLoader subclass: constructs plain data only


def _trained_env_id(model_path: Path) -> str | None:
    """The env id recorded beside the model: the config.yml of an agents.train run
    folder (or of its parent, for checkpoints/), or the args.yml of an rl-zoo3
    run (``<run>/<env id>.zip`` with ``<run>/<env id>/args.yml``); None if absent."""
    import yaml

    zoo_args = model_path.parent / model_path.stem / "args.yml"
    if zoo_args.exists():
        try:
            data = _zoo_yaml(zoo_args.read_text()) or {}
        except yaml.YAMLError as exc:
            raise AgentError(f"could not read {str(zoo_args)!r}: {exc}") from exc
        env = data.get("env") if isinstance(data, dict) else None
        return env if isinstance(env, str) else None
    for folder in (model_path.parent, model_path.parent.parent):
        cfg = folder / "config.yml"
        if cfg.exists():
            try:
                data = yaml.safe_load(cfg.read_text()) or {}
            except Exception as exc:
                raise AgentError(f"could not read {str(cfg)!r}: {exc}") from exc
            if isinstance(data, dict) and len(data) == 1:
                return next(iter(data))
            return None
    return None


#: The attribute under which agents.train stores the env id in the model file
#: (SB3 saves a model's attributes with it and restores them on load).
ENV_ID_ATTRIBUTE = "flutter_env_id"


def _spaces_differ(saved, env_space) -> str | None:
    """Why a model's saved space is not the env's (None when they are equal)."""
    if type(saved) is not type(env_space):
        return f"{type(saved).__name__} against {type(env_space).__name__}"
    if saved.shape != env_space.shape:
        return f"shape {saved.shape} against {env_space.shape}"
    if getattr(saved, "dtype", None) != getattr(env_space, "dtype", None):
        return f"dtype {saved.dtype} against {env_space.dtype}"
    for bound in ("low", "high"):
        a, b = getattr(saved, bound, None), getattr(env_space, bound, None)
        if a is not None and not np.array_equal(a, b):
            return f"{bound} bounds {np.asarray(a).tolist()} against {np.asarray(b).tolist()}"
    return None


#: Policy kinds of trained stable-baselines3 models, and their classes.
ALGORITHMS = {"ppo": "PPO", "sac": "SAC", "td3": "TD3"}


class PPOPolicy:
    """A trained PPO policy (or SAC, TD3: ``algo``) with its observation normalisation (deterministic).

    The model must have been trained on ``env``: its saved observation and
    action spaces (shapes, bounds, dtypes) must equal the env's, and the env id
    it records (in the file, from agents.train, or in its run folder's
    config.yml, or in an rl-zoo3 run's args.yml) must be the env's. The two built-in ids have the same spaces, so
    a model that records no id gets a warning (it cannot be told apart).
    Loading unpickles code from the model and statistics files: load only
    files you trust.
    """

    def __init__(self, path: str, env: gym.Env, algo: str = "ppo"):
        try:
            import stable_baselines3
            from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
        except ImportError as exc:  # pragma: no cover
            raise AgentError("ppo policies need the training extra: pip install 'flutter-env[train]'") from exc
        model_path, stats_path = resolve_model_path(path)
        self.model_path, self.stats_path = model_path, stats_path
        env_id = env.spec.id if env.spec is not None else None
        config_id = _trained_env_id(model_path)
        Algorithm = getattr(stable_baselines3, ALGORITHMS[algo])
        try:
            self.model = Algorithm.load(str(model_path), device="cpu")
        except Exception as exc:  # corrupt zip, wrong format
            raise AgentError(
                f"could not load the {ALGORITHMS[algo]} model {str(model_path)!r}: {type(exc).__name__}: {exc}"
            ) from exc
        file_id = getattr(self.model, ENV_ID_ATTRIBUTE, None)
        for trained_id, where in ((file_id, "the model file"), (config_id, "its run folder")):
            if env_id is not None and trained_id is not None and trained_id != env_id:
                raise AgentError(
                    f"model {str(model_path)!r} was trained on {trained_id!r} ({where}), not on {env_id!r}"
                )
        self.trained_env_id = file_id or config_id
        for what, saved, mine in (
            ("observation", self.model.observation_space, env.observation_space),
            ("action", self.model.action_space, env.action_space),
        ):
            why = _spaces_differ(saved, mine)
            if why is not None:
                verb = "expects observations" if what == "observation" else "acts"
                raise AgentError(
                    f"model {str(model_path)!r} {verb} in another {what} space than the environment's ({why}):"
                    " it was trained for another env or config"
                )
        if self.trained_env_id is None:
            warnings.warn(
                f"model {str(model_path)!r} records no env id (no {ENV_ID_ATTRIBUTE!r} in the file, no config.yml"
                f" or rl-zoo3 args.yml beside it) and ids of one version have the same spaces: make sure it was"
                f" trained on {env_id!r}",
                UserWarning,
                stacklevel=2,
            )
        self.vec_normalize = None
        if stats_path is not None:
            try:
                vn = VecNormalize.load(str(stats_path), DummyVecEnv([lambda: env]))
            except AssertionError as exc:  # SB3's check_shape_equal
                raise AgentError(
                    f"the normalisation statistics {str(stats_path)!r} do not fit the environment's observations"
                    f" {env.observation_space.shape}: {exc}"
                ) from exc
            except Exception as exc:
                raise AgentError(
                    f"could not read the normalisation statistics {str(stats_path)!r}: {type(exc).__name__}: {exc}"
                ) from exc
            if not isinstance(vn, VecNormalize):  # pragma: no cover (load returns what it unpickled)
                raise AgentError(f"{str(stats_path)!r} holds a {type(vn).__name__}, not VecNormalize statistics")
            vn.training = False
            self.vec_normalize = vn

    @property
    def norm_obs(self) -> bool:
        return self.vec_normalize is not None and bool(self.vec_normalize.norm_obs)

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        o = np.asarray(obs, dtype=np.float32)
        if self.vec_normalize is not None:
            o = self.vec_normalize.normalize_obs(o)
        action, _ = self.model.predict(o, deterministic=True)
        return np.clip(action, -1.0, 1.0).astype(np.float32)


def _is_section(env) -> bool:
    from .section_policies import is_section_env

    return is_section_env(env)


def make_policy(spec: str, env: gym.Env, seed: int | None = None):
    """A callable obs -> action for a policy specification (see module doc)."""
    kind, _, arg = spec.partition(":")
    if not isinstance(spec, str):
        raise AgentError(f"a policy specification must be a string, got {spec!r}")
    if kind == "uncontrolled" and not arg:
        a0 = neutral_action(env)
        return lambda obs: a0
    if kind == "random" and not arg:
        # a child of the seed's SeedSequence: not the stream the env's np_random draws from the same seed
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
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
    if kind == "feedback" and _is_section(env):
        from .section_policies import SECTION_OBS, SectionFeedbackPolicy

        fb = parse_feedback(arg)
        if fb.gains.size > SECTION_OBS:
            raise AgentError(
                f"feedback on a v1 env takes at most {SECTION_OBS} gains (h, alpha, h_dot, alpha_dot), got {arg!r}"
            )
        return SectionFeedbackPolicy(gains=fb.gains, bias=fb.bias)
    if kind == "lqr":
        if not _is_section(env):
            raise AgentError("lqr is designed on the typical section: it needs a v1 env (AirfoilFlutter[Forcing]-v1)")
        from .section_policies import LQRPolicy, parse_lqr

        return LQRPolicy(env, **parse_lqr(arg))
    if kind == "feedback":
        fb = parse_feedback(arg)
        base = env.unwrapped
        n_points = int(getattr(base, "n_points", 1))
        n_act = int(np.prod(env.action_space.shape))
        if n_act % n_points:
            raise AgentError(f"cannot split {n_act} actions over {n_points} moving points")
        per_point = n_act // n_points
        return lambda obs: fb(obs, n_points, per_point)
    if kind in ALGORITHMS:
        if not arg:
            raise AgentError(f"{kind} policy needs a path: {kind}:<run folder or model.zip>")
        return PPOPolicy(arg, env, algo=kind)
    raise AgentError(
        f"unknown policy {spec!r}; use uncontrolled, random, constant:<v>, feedback:<g1,g2,...>, lqr[:q_h,q_alpha,r]"
        " (v1), ppo:<path>, sac:<path> or td3:<path>"
    )
