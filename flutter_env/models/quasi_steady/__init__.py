"""The paper's model (Zelenyy & Bunyakin 2017, §5–6): the elastic segment on the rigid
airfoil in the quasi-steady panel flow, re-solved for the deformed contour every
leapfrog step, loaded by the paper's pressure ρ(|u|²/2 - dφ/dt + f∞).

- :mod:`.model`: :class:`QuasiSteadyModel` (its states, trajectories, advances);
- :mod:`.stepper`: the compiled leapfrog over batches of environments (the fast path);
- :mod:`.linear`: the one-step map (ξ, v) ↦ (ξ', v') and its linearisation.

Its flow engines (the dense reference and the low-rank update) live in
:mod:`flutter_env.aero.engines` and :mod:`flutter_env.aero.lowrank`.
"""

from .linear import mode_initial_state, one_step_map, quasi_steady_linear_modes, state_at, step_jacobian
from .model import Advance, ModelState, QuasiSteadyModel, Trajectory, make_engine

__all__ = [
    "Advance",
    "ModelState",
    "QuasiSteadyModel",
    "Trajectory",
    "make_engine",
    "mode_initial_state",
    "one_step_map",
    "quasi_steady_linear_modes",
    "state_at",
    "step_jacobian",
]
