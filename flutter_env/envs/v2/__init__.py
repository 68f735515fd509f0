"""``AirfoilFlutterForcing-v2``: v1's fluttering typical section and morphing trailing edge
over a flight envelope, in turbulence, with a reward that prices the cycle's fatigue.

- :mod:`.config`: the defaults and their checks;
- :mod:`.reference`: the static equilibria and uncontrolled cycles over the envelope (cached);
- :mod:`.env`: :class:`EnvelopeFlutterEnv`; :mod:`.vector`: :class:`EnvelopeFlutterVectorEnv`.
"""

from .config import DEFAULT_ENVELOPE, DEFAULT_FATIGUE_WEIGHT, SPEED_GRID
from .env import EnvelopeFlutterEnv
from .reference import EnvelopeReference, envelope_reference
from .vector import EnvelopeFlutterVectorEnv

__all__ = [
    "DEFAULT_ENVELOPE",
    "DEFAULT_FATIGUE_WEIGHT",
    "SPEED_GRID",
    "EnvelopeFlutterEnv",
    "EnvelopeFlutterVectorEnv",
    "EnvelopeReference",
    "envelope_reference",
]
