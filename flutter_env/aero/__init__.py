"""Steady potential flow about an airfoil: the linear-vortex panel method of
Zelenyy & Bunyakin (2017) §3, the complex potential w± of §4, streamlines."""

from .panel import (
    FlowError,
    PanelSolution,
    influence_matrix,
    inward_normals,
    node_potential,
    outward_node_normals,
    points_inside,
    right_hand_side,
    solve,
)
from .streamlines import Streamline, streamline

__all__ = [
    "FlowError",
    "PanelSolution",
    "Streamline",
    "influence_matrix",
    "inward_normals",
    "node_potential",
    "outward_node_normals",
    "points_inside",
    "right_hand_side",
    "solve",
    "streamline",
]
