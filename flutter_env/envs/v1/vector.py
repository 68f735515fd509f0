"""The v1 ids' ``vector_entry_point``: N envs stepped in one compiled call per control step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ..._checks import integer
from ..base import check_action, reset_mask, stack_infos, vector_seeds
from .batch import Batch
from .config import DEFAULT_MAX_EPISODE_STEPS
from .env import SectionFlutterEnv

__all__ = ["SectionFlutterVectorEnv"]


class SectionFlutterVectorEnv(VectorEnv):
    """N v1 envs stepped in one compiled call per control step (the ``vector_entry_point``
    of the v1 ids). Each env keeps its own :class:`SectionFlutterEnv` for its seed,
    start draws, action delay and rate limit, and its own model for the rare substep
    the compiled path hands back; the trajectories equal N single envs' with the same
    seeds (tests/test_section_env.py). Autoreset: NEXT_STEP, as Gymnasium's default."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    #: the single env each of the N keeps (the v2 vector env: the envelope's)
    env_class = SectionFlutterEnv

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS, **kwargs):
        self.num_envs = integer("num_envs", num_envs, low=1, high=4096)
        if max_episode_steps is not None:
            max_episode_steps = integer("max_episode_steps", max_episode_steps, low=1)
        self.max_episode_steps = max_episode_steps
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; render a single env")
        self.envs = [self.env_class(**kwargs, _batch=False) for _ in range(self.num_envs)]
        e0 = self.envs[0]
        self.batch = self._make_batch(e0)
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
            snap = env._start_snapshot(options)
            self.batch.restore(j, snap)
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
        return self._obs.copy(), stack_infos([infos[j] if j in set(idx) else None for j in range(self.num_envs)])

    def step(self, actions):
        if not self._was_reset:
            raise ResetNeeded("call reset() before step()")
        a = np.asarray(actions)
        shape = (self.num_envs,) + self.single_action_space.shape
        N = self.num_envs
        acts = check_action(a, shape, name="actions")
        rewards = np.zeros(N)
        term = np.zeros(N, dtype=bool)
        trunc = np.zeros(N, dtype=bool)
        infos = [None] * N
        resetting = np.flatnonzero(self._done)
        if resetting.size:
            rinfo = self._reset_envs(resetting, None, None)
            for j in resetting:
                infos[j] = rinfo[j]
        active = ~np.isin(np.arange(N), resetting)
        applied = np.zeros(N)
        for j in np.flatnonzero(active):
            applied[j] = self.envs[j].apply_action(float(acts[j, 0]))
        controls = self._controls(active, applied)
        for j in np.flatnonzero(active):
            self.envs[j].gust_ahead(self.batch, j)
        res = self._batch_step(active, controls)
        for j in np.flatnonzero(active):
            obs, r, t, info = self._finish(j, res, applied[j], controls)
            self._obs[j] = self.envs[j].noisy(obs)
            rewards[j], term[j], infos[j] = r, t, info
            self._elapsed[j] += 1
            if self.max_episode_steps is not None and self._elapsed[j] >= self.max_episode_steps and not t:
                trunc[j] = True
        self._done = term | trunc
        return self._obs.copy(), rewards, term, trunc, stack_infos(infos)

    # -- the family's batch (the flap's vector env overrides these four) ----------------

    def _make_batch(self, e0):
        """The batch of the N envs, its observation box checked on env 0's starts."""
        batch = Batch(e0.config, self.num_envs, e0.pitch_limit)
        e0.check_observation_box(batch.run)
        return batch

    def _controls(self, active, applied):
        """Each active env's actuator inputs for its applied action: (c_total, c_ctrl, force)."""
        N, k = self.num_envs, self.envs[0].k
        c_tot = np.zeros((N, k))
        c_ctrl = np.zeros((N, k))
        force = np.zeros((N, k), dtype=complex)
        for j in np.flatnonzero(active):
            c_tot[j], c_ctrl[j], force[j] = self.envs[j].controls(applied[j])
        return c_tot, c_ctrl, force

    def _batch_step(self, active, controls):
        e0 = self.envs[0]
        c_tot, c_ctrl, force = controls
        return self.batch.step(
            active, c_tot, c_ctrl, force, e0.substeps, e0.own.q_eq[1], e0.ref.pitch_amplitude, e0.F_max
        )

    def _finish(self, j, res, applied, controls):
        _, c_ctrl, force = controls
        return self.envs[j].finish_step(self.batch.run, j, res, applied, c_ctrl[j], force[j])

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()
