"""``AirfoilFlutter-v1`` and ``AirfoilFlutterForcing-v1``: the fluttering typical section
on the unsteady flow, with the paper's segment as a morphing trailing edge.

- :mod:`.config`: the defaults and :func:`v1_config`;
- :mod:`.reference`: the static equilibrium and the uncontrolled limit cycle (cached);
- :mod:`.batch`: N environments in one compiled run;
- :mod:`.env`: :class:`SectionFlutterEnv`; :mod:`.vector`: :class:`SectionFlutterVectorEnv`;
- :mod:`.render`: the frames.
"""

from .config import DEFAULT_U_RATIO, V1_FLUTTER_SPEED, v1_config
from .env import SectionFlutterEnv
from .reference import ReferenceCycle, StaticReference, measure_flutter_speed, reference_cycle, static_reference
from .vector import SectionFlutterVectorEnv

__all__ = [
    "DEFAULT_U_RATIO",
    "V1_FLUTTER_SPEED",
    "ReferenceCycle",
    "SectionFlutterEnv",
    "SectionFlutterVectorEnv",
    "StaticReference",
    "measure_flutter_speed",
    "reference_cycle",
    "static_reference",
    "v1_config",
]
