"""The panel kernels of :mod:`flutter_env.aero.kernels` for lists of
(point, panel) pairs: the building blocks of low-rank updates
(:mod:`flutter_env.aero.lowrank`), which need a few rows and columns of the
influence matrices, never the whole grid.

Each function returns, for pairs p = 0..K-1 of a point z_p and a panel k_p
(columns of a :class:`PanelTable`, gathered per pair), exactly the real
quantities that the dense engine takes from the grid kernels:

* :func:`normal_influence_pairs`: Re(t_p·ca) and Re(t_p·cb) for directions
  t_p (unit directions / 2π), as :func:`~flutter_env.aero.kernels.normal_influence`
  (rows of eq. 8 when the points are collocation points);
* :func:`potential_pairs`: -Im(pa)/2π and -Im(pb)/2π of
  :func:`~flutter_env.aero.kernels.potential_coefficients`, i.e. the
  coefficients of φ = Re w± in the nodal strengths, on a branch chosen per
  pair and with the node-approach direction per pair.

The formulas are those of the grid kernels, with the parts that are not used
dropped and the real and imaginary parts written out where that saves work
(derivations in the docstrings). They agree with the grid kernels to
rounding (tests/test_fast_engine.py compares them on every node-panel pair of
deformed contours, straight-rod contours with collinear nodes included, and
on field points). Points on a panel take the fluid side and points on a
panel end take the given approach direction, as in the grid kernels.
"""

from __future__ import annotations

import numpy as np

from flutter_env.aero.kernels import ON_PANEL_TOL, TWO_PI

__all__ = ["LOWER_CUT", "UPPER_CUT", "PanelTable", "normal_influence_pairs", "potential_pairs"]

_TINY = np.finfo(float).tiny
_M_INV_2PI = -1.0 / TWO_PI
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


def _local(z, a, ce, tol, ntol, lhi):
    """Panel-frame coordinates ζ = (z - a) conj(e) = x + iy; points on the panel
    (within ON_PANEL_TOL) get y = +0, the fluid side, and -0 becomes +0
    (as kernels._local)."""
    zl = (z - a) * ce
    x = zl.real
    y = zl.imag
    on = (np.abs(y) <= tol) & (x >= ntol) & (x <= lhi)
    y = np.where(on, 0.0, y) + 0.0
    return x, y


def normal_influence_pairs(z, t, panels):
    """Normal-velocity coefficients of the two end strengths of each pair's panel.

    Parameters: points ``z`` (K,) complex; directions ``t`` (K,) complex, unit
    directions divided by 2π; ``panels``, the gathered columns of a
    :class:`PanelTable` (:meth:`PanelTable.take`). Returns (Aa, Ab), each (K,):
    Re(t·ca) and Re(t·cb) (so, with |t| = 1/2π, the normal velocity along t
    is Σ Aa γ_k + Ab γ_{k+1}), as :func:`~flutter_env.aero.kernels.normal_influence`.

    With r = t conj(e), λ = ln(ζ/(ζ-L)) and W = rλ: Re(r ca) = Re W - Q + Re r,
    Re(r cb) = Q - Re r, Q = Re(W ζ)/L; -Im λ = arctan2(yL, x(x - L) + y²),
    which is π on the panel itself (y = +0).
    """
    (a, _, ce), (L, tol, ntol, lhi, _, _) = panels
    x, y = _local(z, a, ce, tol, ntol, lhi)
    yy = y * y
    r2a = x * x + yy
    xm = x - L
    r2b = xm * xm + yy
    lam = 0.5 * np.log(r2a / r2b) - 1j * np.arctan2(y * L, r2a - L * x)
    r = t * ce
    W = r * lam
    W_re = W.real
    Q = (W_re * x - W.imag * y) / L
    r_re = r.real
    return (W_re - Q) + r_re, Q - r_re


def potential_pairs(z, panels, cut, approach=None):
    """Coefficients of φ = Re w± in the end strengths of each pair's panel.

    Parameters: points ``z`` (K,) complex; ``panels``, the gathered columns of
    a :class:`PanelTable`; ``cut`` (K,): the branch per pair as the angle of
    its cut, :data:`LOWER_CUT` (+π/2) for w- (ln-, domain D-) and
    :data:`UPPER_CUT` (-π/2) for w+ (ln+, D+); ``approach`` (K,) complex: the
    direction from which a point that sits on the panel's end node approaches
    it (as in :func:`~flutter_env.aero.kernels.potential_coefficients`), or None.

    Returns (qa, qb), each (K,): -Im(pa)/2π and -Im(pb)/2π, so that the
    panel's contribution to φ is qa γ_k + qb γ_{k+1}.

    Writing ζ = x + iy, ln|ζ| = la, ln|ζ - L| = lb, Arg ζ = ta,
    Arg(ζ - L) = tb, dF = F(ζ) - F(ζ - L) with F(q) = q ln q - q, dH the same
    difference of H(q) = q² ln q / 2 - q² / 4, θ = Arg±(z - z_{k+1}) - tb and
    c = Im(z_k conj e), the kernel's pa and pb have

        Im pa = Im dF - C + Lθ/2 + c,   Im pb = C + Lθ/2 - c,
        C = (x Im dF + y Re dF - Im dH) / L,
        Re dF = P - y (ta - tb) - L,   Im dF = x ta - (x - L) tb + y (la - lb),
        Im dH = ((x² - y²) ta - ((x - L)² - y²) tb) / 2 + y P - yL/2,
        P = x la - (x - L) lb.

    A point at a panel end (ζ = 0 or L) has a zero factor in front of each
    logarithm, so ln(max(r², tiny)) stands in for the kernel's guarded log.
    """
    (a, b, ce), (L, tol, ntol, lhi, half_L, cross) = panels
    x, y = _local(z, a, ce, tol, ntol, lhi)
    xm = x - L
    xx = x * x
    xmxm = xm * xm
    yy = y * y
    la = 0.5 * np.log(np.maximum(xx + yy, _TINY))
    lb = 0.5 * np.log(np.maximum(xmxm + yy, _TINY))
    ta = np.arctan2(y, x)
    tb = np.arctan2(y, xm)
    P = x * la - xm * lb
    dF_re = P - y * (ta - tb) - L
    dF_im = x * ta - xm * tb + y * (la - lb)
    dH_im = 0.5 * ((xx - yy) * ta - (xmxm - yy) * tb) + y * P - half_L * y
    C = (x * dF_im + y * dF_re - dH_im) / L
    # θ: the branch's argument of z - z_{k+1} (of the approach direction at that node)
    v = z - b
    if approach is not None:
        at_node = np.abs(v) <= tol
        if at_node.any():
            v = np.where(at_node, approach, v)
            apl = approach * ce
            tb = np.where(at_node, np.arctan2(apl.imag, apl.real), tb)
    th = np.arctan2(v.imag, v.real)
    th = np.where(th <= cut, th + TWO_PI, th)
    circ = half_L * (th - tb)
    im_pa = dF_im - C + circ + cross
    im_pb = C + circ - cross
    return im_pa * _M_INV_2PI, im_pb * _M_INV_2PI
