"""The flutter model on the unsteady panel flow (``FlutterConfig(aero="unsteady")``):
the paper's segment alone on the rigid airfoil, or riding on a typical section as
its actuator, with the loads of :class:`~flutter_env.aero.unsteady.UnsteadyFlow`
(Kelvin wake, unsteady Kutta condition, moving wall, fixed-point ∂φ/∂t).

- :mod:`.model`: :class:`UnsteadyFlutterModel`, the dense reference and its states;
- :mod:`.fast`: the compiled path (a batched, low-rank-updated step);
- :mod:`.map`: the step as a map of one real state vector, and the static equilibrium;
- :mod:`.linear`: its linearisation, structural modes, speed sweeps and Hopf points;
- :mod:`.section_model`: :class:`SectionModel`, the typical section alone on the flow
  (no segment), the model of the validation against Theodorsen and Jones.
"""

from .fast import PITCH_RANGE, UnsteadyRun
from .linear import UnsteadyLinearModes, speed_config, unsteady_linear_modes
from .map import EquilibriumError, OneStepMap, StateLayout, StaticEquilibrium, static_equilibrium
from .model import UnsteadyAdvance, UnsteadyFlutterModel, UnsteadyState, UnsteadyTrajectory
from .section_model import SectionModel, SectionTrajectory

__all__ = [
    "PITCH_RANGE",
    "EquilibriumError",
    "OneStepMap",
    "SectionModel",
    "SectionTrajectory",
    "StateLayout",
    "StaticEquilibrium",
    "UnsteadyAdvance",
    "UnsteadyFlutterModel",
    "UnsteadyLinearModes",
    "UnsteadyRun",
    "UnsteadyState",
    "UnsteadyTrajectory",
    "speed_config",
    "static_equilibrium",
    "unsteady_linear_modes",
]
