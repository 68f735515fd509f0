"""Trained stable-baselines3 policies (PPO, SAC, TD3) with their observation
normalisation: finding a run's model and statistics, checking that they were trained on
the env, loading them (stable-baselines3's own ``load`` and ``VecNormalize.load``).
Loading unpickles code from the files: load only files you trust."""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np

from flutter_env._threads import apply_torch_default

from ..errors import AgentError

__all__ = ["ALGORITHMS", "ENV_ID_ATTRIBUTE", "PPOPolicy", "resolve_model_path"]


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

            apply_torch_default()  # one intra-op thread per policy beside the envs (flutter_env._threads)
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
