"""``AirfoilFlutter-v2``'s ``vector_entry_point``: N flap envs, each at its own flight speed, in one
compiled flap run stepped once per control step."""

from __future__ import annotations

import numpy as np

from ..v1.vector import SectionFlutterVectorEnv
from .flap_env import FlapFlutterEnv
from .flap_reference import FlapBatch

__all__ = ["FlapFlutterVectorEnv"]


class FlapFlutterVectorEnv(SectionFlutterVectorEnv):
    """N :class:`FlapFlutterEnv` s in one :class:`~flutter_env.envs.v2.flap_reference.FlapBatch`
    (v1's vector env with the flap's batch); each keeps its own env for its seed, start, speed,
    gust, delay and rate limit, so the trajectories equal N single envs' with the same seeds
    (tests/test_flap_env.py). Autoreset: NEXT_STEP, as Gymnasium's default."""

    env_class = FlapFlutterEnv

    def _make_batch(self, e0):
        batch = FlapBatch(e0.system, e0.flutter_speed, self.num_envs, e0.pitch_limit)
        e0.check_observation_box(batch)
        return batch

    def _controls(self, active, applied):
        c = np.zeros(self.num_envs)
        for j in np.flatnonzero(active):
            c[j] = self.envs[j].damping_of(applied[j])
        return c

    def _batch_step(self, active, controls):
        return self.batch.step(active, controls, self.envs[0].substeps)

    def _finish(self, j, res, applied, controls):
        return self.envs[j].finish_step(self.batch.run, j, res, applied, controls[j])
