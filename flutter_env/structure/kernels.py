"""Compiled helpers of the segment (:class:`~flutter_env.structure.segment.Segment`):
the same arithmetic for the steppers' kernels, on their geometry tuples (fields
``moving``, ``half_width``, ``lo``, ``hi``, ``base``, ``bound``, ``rest``)."""

from __future__ import annotations

import numpy as np

from .._numba import jit_helper
from .._status import STATUS_BOUND, STATUS_COLLAPSE, STATUS_OK

__all__ = ["point_checks", "set_nodes"]


@jit_helper
def set_nodes(geo, xi, nodes):
    """The contour with the moving points at ξ (rods straight for i > 1): the
    arithmetic of Segment.nodes_for."""
    i = geo.half_width
    for p in range(geo.moving.size):
        d = geo.moving[p]
        x = xi[p]
        nodes[d] = x
        if i > 1:
            lo, hi = geo.lo[p], geo.hi[p]
            for s in range(1, i):
                f = s / i
                nodes[d - i + s] = lo + (x - lo) * f
                nodes[d + s] = x + (hi - x) * f


@jit_helper
def point_checks(geo, xi):
    """The rods' checks of Segment.check on the points ξ: (status, point, value):
    STATUS_BOUND (|ξ - ξ*| beyond the bound), STATUS_COLLAPSE (a rod below 5 % of
    its rest length; point + k·rod) or STATUS_OK."""
    k = geo.moving.size
    for p in range(k):
        disp = abs(xi[p] - geo.base[geo.moving[p]])
        if disp > geo.bound[p]:
            return STATUS_BOUND, p, disp
    for j in range(2):
        worst = np.inf
        wp = 0
        for p in range(k):
            zj = geo.lo[p] if j == 0 else geo.hi[p]
            ratio = abs(zj - xi[p]) / geo.rest[p, j]
            if ratio < worst:
                worst = ratio
                wp = p
        if worst < 0.05:
            return STATUS_COLLAPSE, wp + k * j, worst
    return STATUS_OK, 0, 0.0
