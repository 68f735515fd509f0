"""stable-baselines3's VecEnv over the batched vector envs of every id (the
``vector_entry_point`` of v0 and v1): :func:`make_sb3_vec_env`. stable-baselines3 is
imported only when the adapter is first used (the ``train`` extra)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

__all__ = ["make_sb3_vec_env"]


def _sb3_base():
    from stable_baselines3.common.vec_env import VecEnv

    return VecEnv


def _make_adapter_class():
    VecEnv = _sb3_base()

    class _Adapter(VecEnv):
        """stable-baselines3's VecEnv over a flutter-env vector env (the ids' ``vector_entry_point``).

        SB3 resets a finished env at once and returns its new first observation,
        with the last one in ``infos[j]["terminal_observation"]`` and
        ``infos[j]["TimeLimit.truncated"]``; here that is a masked reset of the
        finished envs right after the step (``reset_mask``), so the vector env's
        own NEXT_STEP autoreset never fires.
        """

        def __init__(self, vector_env):
            self.venv = vector_env
            super().__init__(vector_env.num_envs, vector_env.single_observation_space, vector_env.single_action_space)
            self._actions = None

        def reset(self):
            seeds = self._seeds
            seed = None if all(s is None for s in seeds) else seeds
            opts = self._options[0] if self._options and self._options[0] else None
            obs, info = self.venv.reset(seed=seed, options=opts)
            self.reset_infos = _unstack(info, self.num_envs)
            self._reset_seeds()
            self._reset_options()
            return obs

        def step_async(self, actions):
            self._actions = np.asarray(actions)

        def step_wait(self):
            obs, rew, term, trunc, info = self.venv.step(self._actions)
            done = term | trunc
            infos = _unstack(info, self.num_envs)
            for j in np.flatnonzero(done):
                infos[j]["terminal_observation"] = obs[j].copy()
                infos[j]["TimeLimit.truncated"] = bool(trunc[j] and not term[j])
            if done.any():
                obs_r, rinfo = self.venv.reset(options={"reset_mask": done})
                obs = obs.copy()
                obs[done] = obs_r[done]
                rin = _unstack(rinfo, self.num_envs)
                for j in np.flatnonzero(done):
                    self.reset_infos[j] = rin[j]
            return obs, rew.astype(np.float32), done, infos

        def close(self):
            self.venv.close()

        def _targets(self, indices):
            return [self.venv.envs[j] for j in self._get_indices(indices)]

        def get_attr(self, attr_name, indices=None):
            return [getattr(e, attr_name) for e in self._targets(indices)]

        def set_attr(self, attr_name, value, indices=None):
            raise AttributeError("set_attr is not supported: the vector env copies its settings at construction")

        def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
            return [getattr(e, method_name)(*method_args, **method_kwargs) for e in self._targets(indices)]

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False for _ in self._targets(indices)]

    _Adapter.__name__ = _Adapter.__qualname__ = "SB3VecEnvAdapter"
    return _Adapter


def _unstack(info: dict, n: int) -> list[dict]:
    out = [{} for _ in range(n)]
    for key, val in info.items():
        if key.startswith("_"):
            continue
        mask = info.get("_" + key)
        for j in range(n):
            if mask is None or mask[j]:
                out[j][key] = val[j]
    return out


def __getattr__(name):
    if name == "SB3VecEnvAdapter":
        cls = _make_adapter_class()
        globals()["SB3VecEnvAdapter"] = cls
        return cls
    raise AttributeError(name)


def make_sb3_vec_env(env_id: str = "AirfoilFlutter-v0", n_envs: int = 1, seed: int | None = None, **kwargs):
    """An SB3 VecEnv of ``n_envs`` batched envs of ``env_id`` (kwargs to the env);
    ``seed`` seeds the first reset (env j gets seed + j)."""
    venv = gym.make_vec(env_id, num_envs=n_envs, vectorization_mode="vector_entry_point", **kwargs)
    adapter = __getattr__("SB3VecEnvAdapter")(venv)
    if seed is not None:
        adapter.seed(seed)
    return adapter
