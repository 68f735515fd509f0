"""Gymnasium environments of active flutter control (paper §7).

``AirfoilFlutter-v0`` (damping control) and ``AirfoilFlutterForcing-v0``
(force control), the paper's model, and ``AirfoilFlutter-v1`` /
``AirfoilFlutterForcing-v1``, the typical section with a morphing trailing
edge on the unsteady flow, are registered by ``import flutter_env``; see
:class:`AirfoilFlutterEnv` and :class:`SectionFlutterEnv` for the spaces,
rewards and arguments, and :class:`AirfoilFlutterVectorEnv` /
:class:`SectionFlutterVectorEnv` (their ``vector_entry_point``) for N envs
stepped as one batch.
"""

from .airfoil_flutter import (
    DEFAULT_C_MAX,
    DEFAULT_CONTROL_COST_WEIGHT,
    DEFAULT_MAX_EPISODE_STEPS,
    DEFAULT_SUBSTEPS,
    DEFAULT_U_INF,
    AirfoilFlutterEnv,
)
from .control import ObservationScales, OperatingPoint, operating_point
from .section_flutter import SectionFlutterEnv, SectionFlutterVectorEnv, reference_cycle, v1_config
from .vector import AirfoilFlutterVectorEnv, make_sb3_vec_env

__all__ = [
    "DEFAULT_C_MAX",
    "DEFAULT_CONTROL_COST_WEIGHT",
    "DEFAULT_MAX_EPISODE_STEPS",
    "DEFAULT_SUBSTEPS",
    "DEFAULT_U_INF",
    "AirfoilFlutterEnv",
    "AirfoilFlutterVectorEnv",
    "ObservationScales",
    "OperatingPoint",
    "SectionFlutterEnv",
    "SectionFlutterVectorEnv",
    "make_sb3_vec_env",
    "operating_point",
    "reference_cycle",
    "v1_config",
]
