"""The v2 id's ``vector_entry_point``: N envs, each at its own flight speed, stepped in one
compiled call per control step."""

from __future__ import annotations

from ..v1.vector import SectionFlutterVectorEnv
from .env import EnvelopeFlutterEnv

__all__ = ["EnvelopeFlutterVectorEnv"]


class EnvelopeFlutterVectorEnv(SectionFlutterVectorEnv):
    """N :class:`EnvelopeFlutterEnv` s in one compiled run (v1's vector env, each environment
    flying at the speed its episode drew: :meth:`UnsteadyRun.set_speed`); the trajectories
    equal N single envs' with the same seeds (tests/test_v2_env.py). Autoreset: NEXT_STEP."""

    env_class = EnvelopeFlutterEnv
