"""The flows: potential flow about an airfoil by the linear-vortex panel method.

Steady (paper §3–4): :func:`solve` (the panel system with the Kutta condition, the
complex potential w± on D±, φ, Γ, the pressure and the lift), streamlines (:mod:`.streamlines`).
Unsteady: :class:`UnsteadyFlow` (:mod:`.unsteady`: a shed Kelvin wake, the unsteady Kutta
condition, the moving wall, fixed-point ∂φ/∂t; wake models in :mod:`.wake`, the far wake
in :mod:`.far_wake`). The onset velocity of both is defined once, in :mod:`.inflow`.
For a contour that deforms step by step, :mod:`.engines` (the dense reference) and
:mod:`.lowrank` (the compiled low-rank update of one factorisation) solve the steady
system again, the quasi-steady flow of the paper's model. Continuous turbulence (the Dryden
and von Kármán shaping filters, sampled exactly): :mod:`.turbulence`.
"""

from .contour import FlowError, points_inside
from .panel import (
    PanelSolution,
    influence_matrix,
    inward_normals,
    node_potential,
    outward_node_normals,
    right_hand_side,
    solve,
)
from .streamlines import Streamline, streamline
from .turbulence import TurbulenceFilter, dryden_spectrum, von_karman_spectrum
from .unsteady import Kinematics, UnsteadyConfig, UnsteadyFlow, UnsteadyStep, steady_loads

__all__ = [
    "FlowError",
    "Kinematics",
    "PanelSolution",
    "Streamline",
    "TurbulenceFilter",
    "UnsteadyConfig",
    "UnsteadyFlow",
    "UnsteadyStep",
    "dryden_spectrum",
    "influence_matrix",
    "inward_normals",
    "node_potential",
    "outward_node_normals",
    "points_inside",
    "right_hand_side",
    "solve",
    "steady_loads",
    "streamline",
    "von_karman_spectrum",
]
