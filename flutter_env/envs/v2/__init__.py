"""The v2 ids: flutter control over a flight envelope, in turbulence, with a reward that prices
the cycle's fatigue.

``AirfoilFlutterForcing-v2``: v1's section and morphing trailing edge.

- :mod:`.config`: the defaults and their checks (shared by both ids);
- :mod:`.reference`: the static equilibria and uncontrolled cycles over the envelope (cached);
- :mod:`.env`: :class:`EnvelopeFlutterEnv`; :mod:`.vector`: :class:`EnvelopeFlutterVectorEnv`.

``AirfoilFlutter-v2``: v1's section with a hinged flap, its hinge damper the action.

- :mod:`.flap_config`: the flap, the flow and the measured flutter speed;
- :mod:`.flap_reference`: its envelope reference and batched core;
- :mod:`.flap_env`: :class:`FlapFlutterEnv`; :mod:`.flap_vector`: :class:`FlapFlutterVectorEnv`.
"""

from .config import DEFAULT_ENVELOPE, DEFAULT_FATIGUE_WEIGHT, SPEED_GRID
from .env import EnvelopeFlutterEnv
from .flap_env import FlapFlutterEnv
from .flap_vector import FlapFlutterVectorEnv
from .reference import EnvelopeReference, envelope_reference
from .vector import EnvelopeFlutterVectorEnv

__all__ = [
    "DEFAULT_ENVELOPE",
    "DEFAULT_FATIGUE_WEIGHT",
    "SPEED_GRID",
    "EnvelopeFlutterEnv",
    "EnvelopeFlutterVectorEnv",
    "EnvelopeReference",
    "FlapFlutterEnv",
    "FlapFlutterVectorEnv",
    "envelope_reference",
]
