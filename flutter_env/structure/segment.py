"""The paper's elastic segment (§5.2): moving points of the contour on straight rods.

A :class:`Segment` is the deformable part of the airfoil that every model family
shares: k moving points ξ_p (node δ_p of the contour), each on two rods to the
fixed nodes z_{δ-i} and z_{δ+i} (i = ``half_width``; for i > 1 the nodes between
lie on the straight rods). It owns the contour's geometry as the points move
(:meth:`Segment.nodes_for`, :meth:`Segment.node_velocities`), the rods' force
(Hooke's law in the relative elongation, plus an optional pre-tension T0), and
the checks that end a run (a point beyond its rods' reach, a collapsed rod).

A model calls a structure through this interface: the quasi-steady model of the
paper (:mod:`flutter_env.models.quasi_steady`) moves the segment on the rigid
airfoil, the unsteady model (:mod:`flutter_env.models.unsteady`) also on a
typical section (:class:`~flutter_env.structure.section.SectionBody`). The
compiled steppers do the same arithmetic in :mod:`flutter_env.structure.kernels`.
"""

from __future__ import annotations

import numpy as np

from ..aero.panel import outward_node_normals
from ..errors import SimulationError

__all__ = ["Segment", "COLLAPSE_RATIO"]

#: A rod shorter than this fraction of its rest length has collapsed (the run stops).
COLLAPSE_RATIO = 0.05


class Segment:
    """The moving points of a configuration and their rods.

    Parameters
    ----------
    config : FlutterConfig
        Its airfoil, ``moving_indices``, ``half_width``, ``rest_lengths``,
        ``displacement_bound``, ``E`` and (unsteady flow) ``pretension``.

    Attributes
    ----------
    base_nodes : (n+1,) complex, the undeformed contour
    moving : (k,) int, the node index δ of each point
    xi_star : (k,) complex, the points' rest positions ξ*
    lo, hi : (k,) complex, the fixed rod ends z_{δ-i}, z_{δ+i}
    rest : (k, 2) rest lengths of the two rods
    bound : (k,) the largest |ξ - ξ*| a run accepts
    undeformed_inward : (k,) unit inward normal of the undeformed contour at ξ*
    """

    def __init__(self, config):
        self.base_nodes = config.airfoil.nodes.copy()
        self.moving = np.asarray(config.moving_indices)
        self.k = self.moving.size
        self.half_width = i = config.half_width
        self.xi_star = self.base_nodes[self.moving].copy()
        self.lo = self.base_nodes[self.moving - i]
        self.hi = self.base_nodes[self.moving + i]
        self.rest = config.rest_lengths  # (k, 2)
        self.bound = config.displacement_bound
        self.E = config.E
        # the rods' pre-tension T0 is a parameter of the unsteady model only (the paper's rods
        # are unstrained at rest)
        self.pretension = config.pretension if config.aero == "unsteady" else 0.0
        self.undeformed_inward = -outward_node_normals(self.base_nodes)[self.moving]

    # -- geometry ---------------------------------------------------------------------

    def nodes_for(self, xi: np.ndarray) -> np.ndarray:
        """The contour with the moving points at ξ (rods straight for i > 1)."""
        z = self.base_nodes.copy()
        i = self.half_width
        for p, d in enumerate(self.moving):
            x = xi[p]
            z[d] = x
            if i > 1:
                f = np.arange(1, i) / i
                z[d - i + 1 : d] = self.lo[p] + (x - self.lo[p]) * f
                z[d + 1 : d + i] = x + (self.hi[p] - x) * f
        return z

    def node_velocities(self, v: np.ndarray) -> np.ndarray:
        """Velocities of every node when the points move with v (the rod nodes linearly)."""
        out = np.zeros(self.base_nodes.size, dtype=complex)
        i = self.half_width
        for p, d in enumerate(self.moving):
            out[d] = v[p]
            if i > 1:
                f = np.arange(1, i) / i
                out[d - i + 1 : d] = v[p] * f
                out[d + 1 : d + i] = v[p] * (1.0 - f)
        return out

    def changed_nodes(self) -> np.ndarray:
        """The nodes that move with the points (a displaced segment against the undeformed
        contour): the node set of a low-rank update of the panel system."""
        nodes = self.nodes_for(self.xi_star + 0.5 * self.bound * self.undeformed_inward)
        return np.flatnonzero(nodes != self.base_nodes)

    # -- forces -----------------------------------------------------------------------

    def rod_tension(self, xi: np.ndarray, j: int) -> np.ndarray:
        """The force of rod j (0: to z_{δ-i}, 1: to z_{δ+i}) on each point:
        (E (|z_j - ξ| / ℓ_j - 1) + T0) (z_j - ξ)/|z_j - ξ|."""
        zj = self.lo if j == 0 else self.hi
        d = zj - xi
        r = np.abs(d)
        return (self.E * (r / self.rest[:, j] - 1.0) + self.pretension) * d / r

    def rod_force(self, xi: np.ndarray) -> np.ndarray:
        """T_res (§5.2): Σ_j E (|z_j - ξ| / |z_j - ξ*| - 1) (z_j - ξ)/|z_j - ξ|, plus the
        pre-tension T0 along each rod."""
        out = np.zeros(self.k, dtype=complex)
        for j in range(2):
            out += self.rod_tension(xi, j)
        return out

    def rod_energy(self, xi: np.ndarray) -> float:
        """Elastic energy Σ (E ℓ0 / 2) ε² whose negative gradient is :meth:`rod_force`
        (without pre-tension)."""
        tot = 0.0
        for j, zj in enumerate((self.lo, self.hi)):
            eps = np.abs(zj - xi) / self.rest[:, j] - 1.0
            tot += float(np.sum(0.5 * self.E * self.rest[:, j] * eps**2))
        return tot

    # -- checks -----------------------------------------------------------------------

    def perturbation(self, value, name: str = "perturbation") -> np.ndarray:
        """A displacement ξ̂ from ξ* per point (a complex scalar for all, or one per point),
        checked finite and inside the displacement bound."""
        arr = self.points(value, name)
        too_far = np.abs(arr) >= self.bound
        if too_far.any():
            p = int(np.argmax(too_far))
            raise ValueError(
                f"{name} {arr[p]!r} of point {p} would reach or cross a neighbouring node:"
                f" |ξ̂| must stay below {self.bound[p]:.6g}"
            )
        return arr

    def points(self, value, name: str) -> np.ndarray:
        """``value`` as one complex number per point (a scalar is broadcast), finite."""
        arr = np.asarray(value, dtype=complex)
        if arr.ndim == 0:
            arr = np.full(self.k, complex(arr))
        if arr.shape != (self.k,):
            raise ValueError(f"{name} must be a complex scalar or have shape ({self.k},), got shape {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite, got {value!r}")
        return arr

    def check(self, t: float, xi: np.ndarray) -> None:
        """Raise :class:`~flutter_env.errors.SimulationError` when a point at ξ is beyond its
        displacement bound or a rod has collapsed below 5 % of its rest length."""
        disp = np.abs(xi - self.xi_star)
        far = disp > self.bound
        if far.any():
            p = int(np.argmax(far))
            raise SimulationError(
                f"point {p} left the contour's neighbourhood at t = {t:.6g}: |ξ - ξ*| = {disp[p]:.4g}"
                f" exceeds the bound {self.bound[p]:.4g} (the shorter rod's rest length)"
            )
        for j, zj in enumerate((self.lo, self.hi)):
            r = np.abs(zj - xi) / self.rest[:, j]
            if np.any(r < COLLAPSE_RATIO):
                p = int(np.argmin(r))
                raise SimulationError(
                    f"point {p} collapsed onto its neighbour at t = {t:.6g}: rod {j} is at"
                    f" {r[p]:.3g} of its rest length"
                )
