"""Flow engines for the flutter model: given the current (deformed) nodes,
return the panel strengths γ and the velocity potential φ at the nodes.

:class:`DenseEngine` is the reference: it assembles and LU-solves the whole
(n+1)×(n+1) panel system at every call (quasi-steady, no wake: docs/design.md
point 5). A fast engine must return the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .kernels import TWO_PI, nodal_from_panel, potential_coefficients, velocity_coefficients
from .panel import influence_matrix, outward_node_normals, right_hand_side

__all__ = ["DenseEngine", "FlowSample", "node_potentials", "principal_value_speed"]


@dataclass
class FlowSample:
    """The flow about one geometry.

    gamma : (n+1,) nodal strengths.
    phi_points : (k,) φ at the moving points (their own branch).
    phi_nodes : (n+1,) φ at every node, or None when not asked for.
    """

    gamma: np.ndarray
    phi_points: np.ndarray
    phi_nodes: np.ndarray | None


def node_potentials(nodes, gamma, U_inf, alpha, index, lower) -> np.ndarray:
    """φ = Re w± at the nodes ``index`` (fluid-side limits), w- where ``lower``.

    ``lower`` is a boolean array over ``index`` (True: lower surface, w-).
    """
    index = np.asarray(index)
    lower = np.asarray(lower, dtype=bool)
    approach = outward_node_normals(nodes)[index]
    fs = U_inf * np.exp(-1j * alpha)
    out = np.empty(index.size)
    for br, sel in (("lower", lower), ("upper", ~lower)):
        if not sel.any():
            continue
        zq = nodes[index[sel]]
        pa, pb = potential_coefficients(zq, nodes, br, approach[sel])
        w = fs * zq + (1j / TWO_PI) * (pa @ gamma[:-1] + pb @ gamma[1:])
        out[sel] = w.real
    return out


def principal_value_speed(nodes, gamma, U_inf, alpha, index, eps=1e-7) -> np.ndarray:
    """|V| of eq. (7) at nodes on the sheet itself: the mean of the velocities
    just outside and just inside (the Cauchy principal value of the sheet
    integral), a reading option for the paper's |u(ξ)|."""
    nrm = outward_node_normals(nodes)[index]
    L = np.abs(np.diff(nodes))
    h = eps * np.minimum(L[np.asarray(index) - 1], L[np.asarray(index)])
    zq = np.concatenate([nodes[index] + h * nrm, nodes[index] - h * nrm])
    ca, cb = velocity_coefficients(zq, nodes)
    V = U_inf * np.exp(-1j * alpha) + (1j / TWO_PI) * (ca @ gamma[:-1] + cb @ gamma[1:])
    k = len(index)
    return np.abs(0.5 * (V[:k] + V[k:]))


class DenseEngine:
    """Re-assemble and LU-solve the full panel system for every geometry."""

    name = "dense"

    def __init__(self, config):
        af = config.airfoil
        self.U_inf = config.U_inf
        self.alpha = config.alpha
        self.moving = np.asarray(config.moving_indices)
        lower_nodes = np.zeros(af.nodes.size, dtype=bool)
        lower_nodes[: af.leading_edge_index] = True
        self.lower_nodes = lower_nodes
        self.all_index = np.arange(af.nodes.size)

    def solve_gamma(self, nodes: np.ndarray) -> np.ndarray:
        A = influence_matrix(nodes)
        rhs = right_hand_side(nodes, self.U_inf, self.alpha)
        return scipy.linalg.solve(A, rhs, check_finite=False)

    def evaluate(self, nodes: np.ndarray, need_nodes: bool = True) -> FlowSample:
        gamma = self.solve_gamma(nodes)
        if need_nodes:
            phi_nodes = node_potentials(nodes, gamma, self.U_inf, self.alpha, self.all_index, self.lower_nodes)
            phi_points = phi_nodes[self.moving]
        else:
            phi_nodes = None
            phi_points = node_potentials(
                nodes, gamma, self.U_inf, self.alpha, self.moving, self.lower_nodes[self.moving]
            )
        return FlowSample(gamma=gamma, phi_points=phi_points, phi_nodes=phi_nodes)


# Re-exported for engines that assemble parts of the system themselves.
__all__ += ["nodal_from_panel"]
