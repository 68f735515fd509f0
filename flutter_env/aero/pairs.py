"""The panel kernels of :mod:`flutter_env.aero.kernels` for lists of
(point, panel) pairs, compiled: the building blocks of low-rank updates
(:mod:`flutter_env.aero.lowrank`), which need a few rows and columns of the
influence matrices, never the whole grid.

Two levels:

* scalar kernels, inlined into the compiled engines: :func:`normal_pair`
  (the normal-velocity coefficients Re(t·ca), Re(t·cb) of a panel's two end
  strengths at a point, for a direction t = unit direction / 2π; rows of
  eq. 8 when the point is a collocation point) and :func:`potential_pair`
  (-Im(pa)/2π and -Im(pb)/2π: the coefficients of φ = Re w± in the end
  strengths, on the branch given by the angle of its cut, with the direction
  from which a point that sits on the panel's end node approaches it);
* array functions with the numpy implementation's interface
  (:class:`PanelTable`, :func:`normal_influence_pairs`,
  :func:`potential_pairs`), for setting up the engines and for tests.

The formulas are those of the grid kernels, with the parts that are not used
dropped and the real and imaginary parts written out (derivations in the
docstrings). Logarithms and arctangents are the vectorisable ones of
:mod:`flutter_env._elementary`, and every choice is a select, so loops over
pairs vectorise. They agree with the grid kernels to rounding
(tests/test_fast_engine.py), and with the numpy implementation they replace
(tests/oracle/pairs.py) to rounding. Points on a panel take the fluid side
and points on a panel end take the given approach direction, as in the grid
kernels.
"""

from __future__ import annotations

import numpy as np

from .._elementary import atan2, log
from .._numba import jit, jit_helper, jit_inline
from .kernels import ON_PANEL_TOL, TWO_PI

__all__ = [
    "LOWER_CUT",
    "UPPER_CUT",
    "PanelTable",
    "normal_influence_pairs",
    "normal_pair",
    "potential_pair",
    "potential_pairs",
]

_TINY = float(np.finfo(float).tiny)
_M_INV_2PI = -1.0 / TWO_PI
_TOL = ON_PANEL_TOL
_TOL1 = 1.0 + ON_PANEL_TOL
#: ``cut`` of :func:`potential_pairs` for the lower-domain branch w- and the upper w+
LOWER_CUT = 0.5 * np.pi
UPPER_CUT = -0.5 * np.pi


class PanelTable:
    """Per-panel geometry of a contour, computed as the kernels do (d = b - a,
    L = |d|, e = d / L), in two arrays whose columns are gathered per pair:

    ``c`` (3, n) complex: start a, end b, conj(e);
    ``r`` (6, n) real: L, ON_PANEL_TOL·L, -ON_PANEL_TOL·L, L·(1 + ON_PANEL_TOL),
    L/2, Im(a conj e).
    """

    __slots__ = ("c", "r")

    def __init__(self, nodes: np.ndarray):
        a, b = nodes[:-1], nodes[1:]
        d = b - a
        L = np.abs(d)
        e = d / L
        ce = np.conj(e)
        c = self.c = np.empty((3, L.size), dtype=complex)
        c[0], c[1], c[2] = a, b, ce
        r = self.r = np.empty((6, L.size))
        r[0] = L
        np.multiply(L, ON_PANEL_TOL, out=r[1])
        np.negative(r[1], out=r[2])
        np.multiply(L, 1.0 + ON_PANEL_TOL, out=r[3])
        np.multiply(L, 0.5, out=r[4])
        r[5] = (a * ce).imag

    def take(self, k: np.ndarray):
        """The columns of the panels ``k``: (3, K) complex and (6, K) real."""
        return np.take(self.c, k, axis=1), np.take(self.r, k, axis=1)


@jit_inline
def _local(zx, zy, ax, ay, cex, cey, L):
    """Panel-frame coordinates ζ = (z - a) conj(e) = x + iy; a point on the panel
    (within ON_PANEL_TOL of its length) gets y = +0, the fluid side (and -0 becomes +0)."""
    dx = zx - ax
    dy = zy - ay
    x = dx * cex - dy * cey
    y = dx * cey + dy * cex
    tol = _TOL * L
    on = (abs(y) <= tol) & (x >= -tol) & (x <= L * _TOL1)
    return x, (0.0 if on else y) + 0.0


@jit_helper
def normal_pair(zx, zy, tx, ty, ax, ay, cex, cey, L):
    """Re(t·ca), Re(t·cb) of the panel from a = (ax, ay) of length L and
    conj(direction) = (cex, cey) at the point (zx, zy), direction t = (tx, ty).

    Panel frame ζ = (z - a) conj(e) = x + iy (y = +0 on the panel: the fluid
    side); with r = t conj(e), λ = ln(ζ/(ζ - L)) and W = rλ:
    Re(r ca) = Re W - Q + Re r, Re(r cb) = Q - Re r, Q = Re(W ζ)/L, and
    -Im λ = arctan2(yL, x(x - L) + y²), which is π on the panel itself.
    """
    x, y = _local(zx, zy, ax, ay, cex, cey, L)
    yy = y * y
    r2a = x * x + yy
    xm = x - L
    r2b = xm * xm + yy
    lam_re = 0.5 * log(r2a / r2b)
    lam_im = -atan2(y * L, r2a - L * x)
    r_re = tx * cex - ty * cey
    r_im = tx * cey + ty * cex
    W_re = r_re * lam_re - r_im * lam_im
    W_im = r_re * lam_im + r_im * lam_re
    Q = (W_re * x - W_im * y) / L
    return (W_re - Q) + r_re, Q - r_re


@jit_helper
def potential_pair(zx, zy, ax, ay, bx, by, cex, cey, L, cross, cut, apx, apy, use_approach):
    """-Im(pa)/2π, -Im(pb)/2π of the panel from a to b (length L, conj(e) =
    (cex, cey), cross = Im(a conj e)) at the point (zx, zy), on the branch whose
    cut has angle ``cut``; a point on the end node b approaches it along
    (apx, apy) when ``use_approach``.

    With ζ = x + iy, la = ln|ζ|, lb = ln|ζ - L|, ta = Arg ζ, tb = Arg(ζ - L),
    P = x la - (x - L) lb, θ = Arg±(z - b) - tb:

        Im pa = Im dF - C + Lθ/2 + cross,   Im pb = C + Lθ/2 - cross,
        C = (x Im dF + y Re dF - Im dH)/L,
        Re dF = P - y (ta - tb) - L,   Im dF = x ta - (x - L) tb + y (la - lb),
        Im dH = ((x² - y²) ta - ((x - L)² - y²) tb)/2 + y P - yL/2.

    A point at a panel end has a zero factor in front of each logarithm, so
    ln(max(r², tiny)) stands in for the grid kernel's guarded log.
    """
    x, y = _local(zx, zy, ax, ay, cex, cey, L)
    tol = _TOL * L
    xm = x - L
    xx = x * x
    xmxm = xm * xm
    yy = y * y
    la = 0.5 * log(max(xx + yy, _TINY))
    lb = 0.5 * log(max(xmxm + yy, _TINY))
    ta = atan2(y, x)
    tb = atan2(y, xm)
    P = x * la - xm * lb
    dF_re = P - y * (ta - tb) - L
    dF_im = x * ta - xm * tb + y * (la - lb)
    dH_im = 0.5 * ((xx - yy) * ta - (xmxm - yy) * tb) + y * P - 0.5 * L * y
    C = (x * dF_im + y * dF_re - dH_im) / L
    vx = zx - bx
    vy = zy - by
    at_node = use_approach & ((vx * vx + vy * vy) <= tol * tol)
    vx = apx if at_node else vx
    vy = apy if at_node else vy
    tb = atan2(apx * cey + apy * cex, apx * cex - apy * cey) if at_node else tb
    th = atan2(vy, vx)
    th = th + TWO_PI if th <= cut else th
    circ = 0.5 * L * (th - tb)
    im_pa = dF_im - C + circ + cross
    im_pb = C + circ - cross
    return im_pa * _M_INV_2PI, im_pb * _M_INV_2PI


@jit
def _normal_pairs(zr, zi, tr, ti, ar, ai, cer, cei, L, out_a, out_b):
    for p in range(zr.size):
        out_a[p], out_b[p] = normal_pair(zr[p], zi[p], tr[p], ti[p], ar[p], ai[p], cer[p], cei[p], L[p])


@jit
def _potential_pairs(zr, zi, ar, ai, br, bi, cer, cei, L, cross, cut, apr, api, use_approach, out_a, out_b):
    for p in range(zr.size):
        out_a[p], out_b[p] = potential_pair(
            zr[p],
            zi[p],
            ar[p],
            ai[p],
            br[p],
            bi[p],
            cer[p],
            cei[p],
            L[p],
            cross[p],
            cut[p],
            apr[p],
            api[p],
            use_approach,
        )


def _parts(z) -> tuple[np.ndarray, np.ndarray]:
    z = np.asarray(z, dtype=complex)
    return np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag)


def normal_influence_pairs(z, t, panels):
    """Normal-velocity coefficients of the two end strengths of each pair's panel.

    Parameters: points ``z`` (K,) complex; directions ``t`` (K,) complex, unit
    directions divided by 2π; ``panels``, the gathered columns of a
    :class:`PanelTable` (:meth:`PanelTable.take`). Returns (Aa, Ab), each (K,):
    Re(t·ca) and Re(t·cb) (so, with |t| = 1/2π, the normal velocity along t
    is Σ Aa γ_k + Ab γ_{k+1}), as :func:`~flutter_env.aero.kernels.normal_influence`.
    """
    (a, _, ce), (L, *_rest) = panels
    K = np.size(z)
    out_a, out_b = np.empty(K), np.empty(K)
    _normal_pairs(*_parts(z), *_parts(t), *_parts(a), *_parts(ce), np.ascontiguousarray(L), out_a, out_b)
    return out_a, out_b


def potential_pairs(z, panels, cut, approach=None):
    """Coefficients of φ = Re w± in the end strengths of each pair's panel.

    Parameters: points ``z`` (K,) complex; ``panels``, the gathered columns of
    a :class:`PanelTable`; ``cut`` (K,): the branch per pair as the angle of
    its cut, :data:`LOWER_CUT` (+π/2) for w- (ln-, domain D-) and
    :data:`UPPER_CUT` (-π/2) for w+ (ln+, D+); ``approach`` (K,) complex: the
    direction from which a point that sits on the panel's end node approaches
    it (as in :func:`~flutter_env.aero.kernels.potential_coefficients`), or None.

    Returns (qa, qb), each (K,): -Im(pa)/2π and -Im(pb)/2π, so that the
    panel's contribution to φ is qa γ_k + qb γ_{k+1} (see :func:`potential_pair`).
    """
    (a, b, ce), (L, _tol, _ntol, _lhi, _half, cross) = panels
    K = np.size(z)
    use = approach is not None
    ap = np.ones(K, dtype=complex) if approach is None else np.broadcast_to(np.asarray(approach, dtype=complex), (K,))
    cut = np.ascontiguousarray(np.broadcast_to(np.asarray(cut, dtype=float), (K,)))
    out_a, out_b = np.empty(K), np.empty(K)
    _potential_pairs(
        *_parts(z),
        *_parts(a),
        *_parts(b),
        *_parts(ce),
        np.ascontiguousarray(L),
        np.ascontiguousarray(cross),
        cut,
        *_parts(ap),
        use,
        out_a,
        out_b,
    )
    return out_a, out_b
