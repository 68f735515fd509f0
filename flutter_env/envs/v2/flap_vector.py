"""``AirfoilFlutter-v2``'s ``vector_entry_point``: N flap envs, each at its own flight speed, in one
compiled flap run stepped once per control step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..._checks import integer
from ..base import check_action, reset_mask, stack_infos, vector_seeds
from ..v1.config import DEFAULT_MAX_EPISODE_STEPS
from .flap_env import FlapFlutterEnv
from .flap_reference import FlapBatch

__all__ = ["FlapFlutterVectorEnv"]


class FlapFlutterVectorEnv(VectorEnv):
    """N :class:`FlapFlutterEnv` s in one :class:`~flutter_env.envs.v2.flap_reference.FlapBatch`;
    each keeps its own env for its seed, start, speed, gust, delay and rate limit, so the
    trajectories equal N single envs' with the same seeds (tests/test_flap_env.py). Autoreset:
    NEXT_STEP, as Gymnasium's default."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS, **kwargs):
        self.num_envs = integer("num_envs", num_envs, low=1, high=4096)
        if max_episode_steps is not None:
            max_episode_steps = integer("max_episode_steps", max_episode_steps, low=1)
        self.max_episode_steps = max_episode_steps
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; render a single env")
        self.envs = [FlapFlutterEnv(**kwargs, _batch=False) for _ in range(self.num_envs)]
        e0 = self.envs[0]
        self.batch = FlapBatch(e0.system, e0.flutter_speed, self.num_envs, e0.pitch_limit)
        e0.check_observation_box(self.batch)
        self.single_action_space = e0.action_space
        self.single_observation_space = e0.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._obs = np.zeros((self.num_envs,) + self.single_observation_space.shape, dtype=np.float32)
        self._was_reset = False

    def _reset_envs(self, idx, seeds, options):
        infos = [None] * self.num_envs
        for j in idx:
            env = self.envs[j]
            gym.Env.reset(env, seed=None if seeds is None else seeds[j])
            self.batch.restore(j, env._start_snapshot(options))
            env.begin_flight(self.batch, j)
            env.begin_gust(self.batch, j)
            env.begin_episode()
            self._obs[j] = env.noisy(env.observation_of(self.batch.run, j))
            infos[j] = env.reset_info(self.batch.run, j)
            self._elapsed[j] = 0
            self._done[j] = False
        return infos

    def reset(self, *, seed=None, options=None):
        if options is not None and not isinstance(options, dict):
            raise ValueError(f"options must be a dict, got {options!r}")
        options = {} if options is None else dict(options)
        mask = reset_mask(options.pop("reset_mask", None), self.num_envs)
        seeds = vector_seeds(seed, self.num_envs)
        if mask is not None and not self._was_reset and not mask.all():
            raise ValueError("the first reset must reset every env (reset_mask all True)")
        idx = range(self.num_envs) if mask is None else np.flatnonzero(mask)
        infos = self._reset_envs(idx, seeds, options or None)
        self._was_reset = True
        chosen = set(idx)
        return self._obs.copy(), stack_infos([infos[j] if j in chosen else None for j in range(self.num_envs)])

    def step(self, actions):
        if not self._was_reset:
            raise ResetNeeded("call reset() before step()")
        N = self.num_envs
        acts = check_action(np.asarray(actions), (N,) + self.single_action_space.shape, name="actions")
        rewards = np.zeros(N)
        term = np.zeros(N, dtype=bool)
        trunc = np.zeros(N, dtype=bool)
        infos = [None] * N
        resetting = np.flatnonzero(self._done)
        if resetting.size:
            rinfo = self._reset_envs(resetting, None, None)
            for j in resetting:
                infos[j] = rinfo[j]
        active = np.ones(N, dtype=bool)
        active[resetting] = False
        applied = np.zeros(N)
        c = np.zeros(N)
        for j in np.flatnonzero(active):
            env = self.envs[j]
            applied[j] = env.apply_action(float(acts[j, 0]))
            c[j] = env.damping_of(applied[j])
            env.gust_ahead(self.batch, j)
        res = self.batch.step(active, c, self.envs[0].substeps)
        for j in np.flatnonzero(active):
            obs, r, t, info = self.envs[j].finish_step(self.batch.run, j, res, applied[j], c[j])
            self._obs[j] = self.envs[j].noisy(obs)
            rewards[j], term[j], infos[j] = r, t, info
            self._elapsed[j] += 1
            if self.max_episode_steps is not None and self._elapsed[j] >= self.max_episode_steps and not t:
                trunc[j] = True
        self._done = term | trunc
        return self._obs.copy(), rewards, term, trunc, stack_infos(infos)

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()
