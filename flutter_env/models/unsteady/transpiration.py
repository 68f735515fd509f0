"""The transpiration fidelity of the unsteady model: the segment's deformation carried by
the wall condition on the undeformed contour, so that the panel matrix never changes.

The exact path (:mod:`flutter_env.models.unsteady.fast`) moves the panels: every substep it
updates the factored matrix by a low-rank correction for the panels the segment touches.
For deformations of about a percent of the chord (the v1 segment moves by 0.027 b at full
force) aeroelastic codes keep the geometry fixed and move the boundary condition instead
(a *transpiration* condition): to first order in the deformation,

- the wall condition at the fixed collocation point of a moved panel is taken along the
  deformed panel's normal, with the wall's velocity there (the panel's mean node velocity);
- plus the first-order transpiration velocity: the displaced wall meets the fluid's own
  surface speed U_t, not the onset's tangential velocity W_t the turned normal meets, and
  samples the flow's gradient, δn ∂u_n/∂n = -δn ∂U_t/∂s (continuity). Together the fluid
  must cross the fixed wall at d(U_t δn)/ds; the turned normal gives W_t dδn/ds of it, so the
  condition adds the rest, U_t the undeformed body's surface speed in the step's own flow
  (its *base flow*: γ0 = B_u b0 with the same onset, wake and gust, which the block product
  gives anyway; the correction lives on the moved panels' rows, so γ = γ0 + B_u[:, R] Δb_R
  plus the interior source's column). Without it (``transpiration_form = "turned_normal"``,
  the ablation) the actuator's authority on NACA 0012 is 15 % high, an error proportional to
  the thickness: near the trailing edge U_t is about 15 % below U∞;
- the pressure of a moved panel acts along the deformed normal (its length and midpoint the
  undeformed ones);
- the points' own loads (the segment's forces) are read on the deformed contour, as in the
  exact path; the wake, the far-wake filter, the unsteady Kutta condition and ∂φ/∂t at
  the fixed nodes are the exact path's about the undeformed contour.

The matrix A_u (Kelvin eliminated) is inverted once and folded into the node-potential
matrix: a substep is one fixed product per block of environments, (Q B_u) b0 (the run keeps
the right-hand side b, γ = B_u b, which it hands to the dense model converted), plus the moved
rows' columns for the deformation's share of b (:mod:`.kernel_transpiration`). The
first-order model stops a run whose moved panel turns by more than :data:`MAX_ROTATION`
(status ``STATUS_TRANSPIRATION``; its message points at ``fidelity="exact"``).
docs/transpiration.md gives its error against the exact path, docs/benchmarks.md its speed.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ...aero.kernels import TWO_PI
from ...aero.panel import node_potential_matrix, paper_constant_weights
from ...errors import SimulationError
from .arrays import flow_geometry

__all__ = [
    "MAX_ROTATION",
    "TStructure",
    "TranspirationEngine",
    "check_rotation",
    "moved_panels",
    "node_normals",
    "node_offsets",
    "panel_rotations",
]

#: The largest turn (rad) of a moved panel the transpiration engine accepts, that of the flow's
#: transpiration condition (:meth:`~flutter_env.aero.unsteady.UnsteadyFlow.step`). The v1
#: segment's full push (F_max = 0.25) turns its steepest panel by 0.35 rad held and 0.40 rad
#: in the overshoot of a step. It is a bound on the condition's validity, not on its accuracy:
#: docs/transpiration.md measures the error grow with the turn (6 % at F_max/4, 7 % at F_max).
MAX_ROTATION = 0.5

TStructure = namedtuple(
    "TStructure",
    [
        "R",  # (r,) the panels the moving points touch, sorted
        "L0",  # (n,) the undeformed panels' lengths
        "max_rotation",
        "RN",  # the nodes of those panels, sorted
        "slot_of",  # (n,) each panel's index in R (-1: not moved)
        "n_node",  # (n+1,) the undeformed contour's outward node normals
        "QB",  # (n+1, n+1) Q B_u: the sheet's node potentials per unit right-hand side
        "wc",  # (n+1,) B_uᵀ c: the body circulation per unit right-hand side
        "QB_RT",  # (r, n+1) QB's columns R, as rows
        "b_src",  # (n+1,) the unit interior source's right-hand side off the moved panels
        "Qg_src",  # (n+1,) QB b_src
        "wc_src",  # wc·b_src
        "log_src",  # (n+1,) ln(|z - z_s|/R_s) at the nodes: the source's potential per unit 2π/Q
    ],
)


def moved_panels(model) -> np.ndarray:
    """The panels whose end nodes the segment moves (sorted)."""
    nodes = np.asarray(model.segment.changed_nodes(), dtype=np.int64)
    n = model.base_nodes.size - 1
    panels = set()
    for i in nodes:
        if i > 0:
            panels.add(int(i) - 1)
        if i < n:
            panels.add(int(i))
    return np.array(sorted(panels), dtype=np.int64)


def panel_rotations(base, nodes) -> np.ndarray:
    """Each panel's turn (rad, counterclockwise) from the contour ``base`` to ``nodes``."""
    return np.angle(np.diff(nodes) / np.diff(base))


def node_normals(base) -> np.ndarray:
    """The contour's outward unit normal at each node (the mean of its panels' i·e; the end
    nodes their one panel's)."""
    d = np.diff(base)
    e = d / np.abs(d)
    n_node = np.empty(base.size, dtype=complex)
    n_node[1:-1] = 1j * (e[:-1] + e[1:])
    n_node[0], n_node[-1] = 1j * e[0], 1j * e[-1]
    return n_node / np.abs(n_node)


def node_offsets(base, nodes) -> np.ndarray:
    """Each node's outward normal displacement δn from ``base`` to ``nodes``."""
    return (np.conj(nodes - base) * node_normals(base)).real


def check_rotation(t: float, rotation: np.ndarray, limit: float = MAX_ROTATION) -> None:
    """Raise SimulationError when a panel turns beyond the transpiration engine's range."""
    worst = int(np.argmax(np.abs(rotation)))
    if abs(rotation[worst]) > limit:
        raise SimulationError(transpiration_message(t, worst, abs(rotation[worst]), limit))


def transpiration_message(t: float, panel: int, value: float, limit: float = MAX_ROTATION) -> str:
    return (
        f"the segment turned panel {panel} by {value:.4g} rad at t = {t:.6g}, beyond the transpiration"
        f' engine\'s first-order range of {limit:g} rad (MAX_ROTATION); use fidelity="exact" for'
        " deformations this large"
    )


class TranspirationEngine:
    """The precomputed arrays of one unsteady configuration on its undeformed contour
    (``model`` an :class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel`, body-frame
    wake): :func:`~flutter_env.models.unsteady.arrays.flow_geometry` with the node-potential
    matrix less the paper constant's linear form, and the moved panels."""

    def __init__(self, model):
        z = model.base_nodes
        lower = model.flow.lower
        Q = node_potential_matrix(z, lower) - paper_constant_weights(z)[None, :]
        self.geo = geo = flow_geometry(model, Q, np.zeros((5, 0)))
        R = moved_panels(model)
        n = z.size - 1
        moved = np.asarray(model.segment.changed_nodes())
        if moved.min() <= 0 or moved.max() >= n:
            raise ValueError(
                "the transpiration engine needs the segment's moved nodes inside the contour (not the trailing"
                ' edge, nodes 0 and n: a moving edge needs the wake displaced too); use fidelity="exact"'
            )
        slot_of = np.full(n, -1, dtype=np.int64)
        slot_of[R] = np.arange(R.size)
        RN = np.unique(np.concatenate([R, R + 1])).astype(np.int64)
        # the unit interior source's normal velocity at the fixed panels (the moved ones carry
        # it in their own row, along the turned normal)
        src = (1.0 / TWO_PI) / np.conj(geo.zc0 - geo.z_src)
        b_src = np.zeros(n + 1)
        b_src[:n] = -(geo.e0 * np.conj(src)).imag
        b_src[R] = 0.0
        QB = np.ascontiguousarray(geo.Q @ geo.B_u)
        self.st = TStructure(
            R=R,
            L0=np.ascontiguousarray(np.abs(np.diff(z))),
            max_rotation=float(MAX_ROTATION),
            RN=RN,
            slot_of=slot_of,
            n_node=np.ascontiguousarray(node_normals(z)),
            QB=QB,
            wc=np.ascontiguousarray(geo.B_u.T @ geo.c0),
            QB_RT=np.ascontiguousarray(QB[:, R].T),
            b_src=b_src,
            Qg_src=np.ascontiguousarray(QB @ b_src),
            wc_src=float(geo.c0 @ (geo.B_u @ b_src)),
            log_src=np.ascontiguousarray(np.log(np.abs(z - geo.z_src) / geo.R_src)),
        )
