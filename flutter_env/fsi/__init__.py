"""The fluid-structure model's public names at their first home (kept: silent re-exports
of :mod:`flutter_env.models` and :mod:`flutter_env.structure`, where they live now).

``flutter_env.fsi.FlutterConfig`` and ``flutter_env.fsi.FlutterModel`` are public names
(docs/design.md); the modules that were under this package have moved, and their old
paths import for one more release with a DeprecationWarning (CHANGELOG.md).
"""

from ..errors import SimulationError
from ..models import FlutterConfig, FlutterModel, ModelState, Trajectory
from ..models.config import ConfigError
from ..structure.section import SectionParameters

__all__ = [
    "ConfigError",
    "FlutterConfig",
    "FlutterModel",
    "ModelState",
    "SimulationError",
    "Trajectory",
    "SectionParameters",
]
