"""The flutter models, one family per flow model, and the configuration they share.

- :class:`FlutterConfig` (:mod:`.config`): every parameter, validated;
- :class:`FlutterModel` (:mod:`.base`): the interface of every family, and the factory:
  ``FlutterModel(config)`` (or :func:`make_model`) builds the family of ``config.aero``;
- :mod:`.quasi_steady`: the paper's model (Zelenyy & Bunyakin 2017), the quasi-steady flow;
- :mod:`.unsteady`: the segment and the typical section on the unsteady panel flow;
- :mod:`.modes`: the result of a linearisation, shared by both.
"""

from ..errors import SimulationError
from .base import FlutterModel, make_model
from .config import ConfigError, FlutterConfig
from .modes import LinearModes
from .quasi_steady import ModelState, QuasiSteadyModel, Trajectory
from .unsteady import EquilibriumError, SectionModel, UnsteadyFlutterModel, UnsteadyState, UnsteadyTrajectory

__all__ = [
    "ConfigError",
    "EquilibriumError",
    "FlutterConfig",
    "FlutterModel",
    "LinearModes",
    "ModelState",
    "QuasiSteadyModel",
    "SectionModel",
    "SimulationError",
    "Trajectory",
    "UnsteadyFlutterModel",
    "UnsteadyState",
    "UnsteadyTrajectory",
    "make_model",
]
