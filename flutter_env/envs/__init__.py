"""Gymnasium environments of active flutter control, one family per version.

``AirfoilFlutter-v0`` (damping control) and ``AirfoilFlutterForcing-v0`` (force
control) are the paper's model (:mod:`.v0`); ``AirfoilFlutter-v1`` /
``AirfoilFlutterForcing-v1`` the typical section with a morphing trailing edge on the
unsteady flow (:mod:`.v1`); ``AirfoilFlutterForcing-v2`` that section over a flight envelope in
turbulence with a fatigue-priced reward, and ``AirfoilFlutter-v2`` the section with a hinged flap
whose hinge damper is the action, over the same envelope (:mod:`.v2`). All are registered by
``import flutter_env``; see :class:`AirfoilFlutterEnv`, :class:`SectionFlutterEnv`,
:class:`EnvelopeFlutterEnv` and :class:`FlapFlutterEnv` for the spaces, rewards and arguments,
and their vector envs (:class:`AirfoilFlutterVectorEnv`, :class:`SectionFlutterVectorEnv`,
:class:`EnvelopeFlutterVectorEnv`, :class:`FlapFlutterVectorEnv`: the ``vector_entry_point`` s)
for N envs stepped as one batch. What the families
share is in :mod:`.base`; :func:`make_sb3_vec_env` (:mod:`.sb3`) wraps any of the
vector envs for stable-baselines3.
"""

from .sb3 import make_sb3_vec_env
from .v0 import (
    DEFAULT_C_MAX,
    DEFAULT_CONTROL_COST_WEIGHT,
    DEFAULT_MAX_EPISODE_STEPS,
    DEFAULT_SUBSTEPS,
    DEFAULT_U_INF,
    AirfoilFlutterEnv,
    AirfoilFlutterVectorEnv,
    ObservationScales,
    OperatingPoint,
    operating_point,
)
from .v1 import SectionFlutterEnv, SectionFlutterVectorEnv, reference_cycle, v1_config
from .v2 import EnvelopeFlutterEnv, EnvelopeFlutterVectorEnv, FlapFlutterEnv, FlapFlutterVectorEnv

__all__ = [
    "DEFAULT_C_MAX",
    "DEFAULT_CONTROL_COST_WEIGHT",
    "DEFAULT_MAX_EPISODE_STEPS",
    "DEFAULT_SUBSTEPS",
    "DEFAULT_U_INF",
    "AirfoilFlutterEnv",
    "AirfoilFlutterVectorEnv",
    "EnvelopeFlutterEnv",
    "EnvelopeFlutterVectorEnv",
    "FlapFlutterEnv",
    "FlapFlutterVectorEnv",
    "ObservationScales",
    "OperatingPoint",
    "SectionFlutterEnv",
    "SectionFlutterVectorEnv",
    "make_sb3_vec_env",
    "operating_point",
    "reference_cycle",
    "v1_config",
]
