"""``AirfoilFlutter-v0`` and ``AirfoilFlutterForcing-v0``: the paper's model (Zelenyy &
Bunyakin 2017, §7's control study), exactly. Kept for reproduction: its flutter is a
convention of the quasi-steady model (docs/paper_reproduction.md).

- :mod:`.env`: :class:`AirfoilFlutterEnv` (one class, ``control="damping" | "forcing"``);
- :mod:`.vector`: :class:`AirfoilFlutterVectorEnv`, N airfoils in batched array operations;
- :mod:`.control`: the operating point, observation scales, action maps and starts.
"""

from .control import ObservationScales, OperatingPoint, operating_point
from .env import (
    DEFAULT_C_MAX,
    DEFAULT_CONTROL_COST_WEIGHT,
    DEFAULT_MAX_EPISODE_STEPS,
    DEFAULT_SUBSTEPS,
    DEFAULT_U_INF,
    AirfoilFlutterEnv,
)
from .vector import AirfoilFlutterVectorEnv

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
    "operating_point",
]
