"""Compiled kernels of the low-rank update of the panel system (γ), one kernel family:
the changed rows and columns, the capacitance factorisation and solve
(Sherman-Morrison-Woodbury), the exact backward error and one step of iterative
refinement (the algorithm is in :mod:`flutter_env.aero.lowrank`'s docstring), and the
:data:`Structure` of a changed node set they run on."""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from .._dense import copy1, copy2, copy3, row_dot, rows_dot
from .._elementary import atan2, log
from .._numba import first_call, jit, jit_helper, jit_inline
from .kernels import TWO_PI
from .pairs import _local

__all__ = ["Structure", "UPDATE_OK", "solve_update", "update_workspace"]

_TINY = float(np.finfo(float).tiny)

#: kernel status codes of :func:`solve_update`
UPDATE_OK = 0
UPDATE_REFINED = 1
UPDATE_SINGULAR = 2
UPDATE_ILL_CONDITIONED = 3
UPDATE_BACKWARD_ERROR = 4


#: The arrays of one changed node set M against the undeformed airfoil (see the
#: module docstring): index sets, old pair coefficients, slices of B, and the
#: potential pairs. Built by :meth:`FastEngine.structure`; read-only.
Structure = namedtuple(
    "Structure",
    [
        # the panel system
        "M",  # (|M|,) changed nodes
        "R",  # (r,) changed rows = panels touching M
        "C",  # (c,) changed columns = end nodes of R
        "ia",  # (r,) position of R[j] in C
        "ib",  # (r,) position of R[j] + 1 in C
        "rows_out",  # (m,) the other rows
        "zcx_out",  # (m,) their collocation points, x and y
        "zcy_out",
        "tx_out",  # (m,) their directions / 2π, x and y
        "ty_out",
        "old_rows_a",  # (r, n) normal pairs of the rows R with every panel, undeformed
        "old_rows_b",
        "old_cols_a",  # (r, m) normal pairs of panel R[j] with the other rows, undeformed
        "old_cols_b",
        "col_cache",  # (2, m, c) ln|zc_l - z_c|, arg(zc_l - z_c): the other rows' collocation points vs C, undeformed
        "C_moved",  # positions in C of the moved nodes
        "C_moved_node",  # and their node indices
        "B_RT",  # (r, n1) B[:, R] transposed
        "B_out",  # (n1, m) B[:, rows_out]
        # the node potentials: P pairs (query node, panel)
        "pq",  # (P,) query node
        "pk",  # (P,) panel
        "pcut",  # (P,) branch cut angle
        "pbase",  # (12, P) undeformed kernel arguments: zx, zy, ax, ay, bx, by, cex, cey, L, cross, apx, apy
        "pold_a",  # (P,) undeformed coefficients
        "pold_b",
        "pmoved",  # (|pmoved|,) pairs whose query node moves
        "pcand",  # (|pcand|,) pairs whose query node's approach direction may change
        "pcand_of",  # (|pcand|,) their position in cand
        "ppanel",  # (|ppanel|,) pairs whose panel is one of R
        "ppanel_of",  # (|ppanel|,) its position in R
        "pnodal",  # pairs evaluated from node quantities (potential_pairs_nodal): 0 .. P' - 1
        "pat",  # the others: the query sits on the panel's end node (the approach direction matters)
        "pn_ia",  # (|pnodal|,) index of (query, panel start) in the node-quantity buffers
        "pn_ib",  # (|pnodal|,) index of (query, panel end)
        "node_cache",  # (2, Kc) ln|z_q - z_j| and arg(z_q - z_j) of the pairs of fixed nodes
        "panel_angle",  # (n,) arg(e) of the undeformed panels
        "cand",  # (nc,) nodes whose outward normal depends on a moved node
        "cand_prev",  # (nc,) the panel before each (TE: the last)
        "cand_next",  # (nc,) the panel after each (TE: the first)
    ],
)


## The update is split into phases so that the batched stepper can do the two
# O(n²) products (B_out·W and A·γ) for a block of environments at once
# (:func:`flutter_env._dense.rows_dot`, one pass over the matrix per block):
#   A  update_matrices  (per env)  the changed rows D_R, columns W (transposed), db_R
#   B  ZW = B_out · Wᵀ  (per block)
#   C  capacitance_solve (per env)  K, cond₁ K, γ = y - Z K⁻¹ Vᵀ y
#   D  AG = A · γ        (per block)
#   E  backward_error    (per env)  η of γ against the new system
# and refinement, when η is too large, by :func:`refine` (per env).


@jit_helper
def panel_columns(nodes, R, base_ax, base_ay, base_cex, base_cey, base_L, ax, ay, cex, cey, L):
    """The panel geometry of ``nodes`` (start, conj(direction), length, split
    in real arrays), from the undeformed one with the panels R recomputed (the
    arithmetic of PanelTable)."""
    copy1(ax, base_ax)
    copy1(ay, base_ay)
    copy1(cex, base_cex)
    copy1(cey, base_cey)
    copy1(L, base_L)
    for j in range(R.size):
        k = R[j]
        a = nodes[k]
        d = nodes[k + 1] - a
        Lk = abs(d)
        ce = np.conj(d / Lk)
        ax[k] = a.real
        ay[k] = a.imag
        cex[k] = ce.real
        cey[k] = ce.imag
        L[k] = Lk


@jit_inline
def _normal_from_nodes(x, y, L, r_re, r_im, lam_re, lam_im):
    """Re(r·ca), Re(r·cb) (:func:`~flutter_env.aero.pairs.normal_pair`) from the
    panel-frame point (x, y) and λ = ln((z - a)/(z - b)), r = t conj(e)."""
    W_re = r_re * lam_re - r_im * lam_im
    W_im = r_re * lam_im + r_im * lam_re
    Q = (W_re * x - W_im * y) / L
    return (W_re - Q) + r_re, Q - r_re


@jit_inline
def _wrap(t):
    """An angle difference in (-2π, 2π) as the principal angle in (-π, π]."""
    t = t - TWO_PI if t > np.pi else t
    return t + TWO_PI if t <= -np.pi else t


@jit_helper
def update_matrices(nodes, st, ax, ay, cex, cey, L, fs, b, D_R, WT, db_R, ta, tb, rowtab, coltab):
    """Phase A: the new-minus-old rows R, D_R (r, n1), the new-minus-old
    columns C outside the rows R, transposed, WT (c, m), and db_R (r,), for the
    contour ``nodes`` whose panel geometry is (ax, ay, cex, cey, L)
    (:func:`panel_columns`).

    The normal-velocity pairs come from node quantities: with λ = ln((z - a)/(z - b)),
    Re λ = ln|z - a| - ln|z - b| and Im λ = arg(z - a) - arg(z - b) (principal,
    -π on the point's own panel: the fluid side), so a moved collocation point
    needs one log and one atan2 per node (not per panel), and a fixed one per
    moved node (the others are the structure's cache, ``st.col_cache``).
    ``ta``, ``tb``: scratch of length ≥ max(n, m); ``rowtab`` (2, n1),
    ``coltab`` (2, m, c): scratch."""
    R, ia, ib = st.R, st.ia, st.ib
    r = R.size
    n = L.size
    n1 = n + 1
    m = st.rows_out.size
    D_R[:, :] = 0.0
    WT[:, :] = 0.0
    LNr, ANGr = rowtab[0], rowtab[1]
    for j in range(r):
        k0 = R[j]
        e_x = cex[k0]
        e_y = -cey[k0]  # e = conj(conj e)
        zx = 0.5 * (ax[k0] + nodes[k0 + 1].real)
        zy = 0.5 * (ay[k0] + nodes[k0 + 1].imag)
        tx = e_x / TWO_PI
        ty = e_y / TWO_PI
        for i in range(n1):
            dx = zx - nodes[i].real
            dy = zy - nodes[i].imag
            LNr[i] = 0.5 * log(dx * dx + dy * dy)
            ANGr[i] = atan2(dy, dx)
        for k in range(n):
            x, y = _local(zx, zy, ax[k], ay[k], cex[k], cey[k], L[k])
            lam_im = _wrap(ANGr[k] - ANGr[k + 1])
            lam_im = -np.pi if k == k0 else lam_im
            r_re = tx * cex[k] - ty * cey[k]
            r_im = tx * cey[k] + ty * cex[k]
            ta[k], tb[k] = _normal_from_nodes(x, y, L[k], r_re, r_im, LNr[k] - LNr[k + 1], lam_im)
        oa, ob = st.old_rows_a[j], st.old_rows_b[j]
        Dj = D_R[j]
        for k in range(n):
            Dj[k] += ta[k] - oa[k]
            Dj[k + 1] += tb[k] - ob[k]
        db_R[j] = -(e_x * fs.imag + e_y * fs.real) - b[k0]
    # the other collocation points against the panels R: the C nodes' quantities
    zx_o, zy_o, tx_o, ty_o = st.zcx_out, st.zcy_out, st.tx_out, st.ty_out
    copy3(coltab, st.col_cache)
    cm, cmn = st.C_moved, st.C_moved_node
    for q in range(cm.size):
        zq = nodes[cmn[q]]
        ci = cm[q]
        for l in range(m):
            dx = zx_o[l] - zq.real
            dy = zy_o[l] - zq.imag
            coltab[0, l, ci] = 0.5 * log(dx * dx + dy * dy)
            coltab[1, l, ci] = atan2(dy, dx)
    for j in range(r):
        k0 = R[j]
        pax, pay, pcx, pcy, pL = ax[k0], ay[k0], cex[k0], cey[k0], L[k0]
        ja, jb = ia[j], ib[j]
        for l in range(m):
            x, y = _local(zx_o[l], zy_o[l], pax, pay, pcx, pcy, pL)
            r_re = tx_o[l] * pcx - ty_o[l] * pcy
            r_im = tx_o[l] * pcy + ty_o[l] * pcx
            lam_re = coltab[0, l, ja] - coltab[0, l, jb]
            lam_im = _wrap(coltab[1, l, ja] - coltab[1, l, jb])
            ta[l], tb[l] = _normal_from_nodes(x, y, pL, r_re, r_im, lam_re, lam_im)
        ca, cb = st.old_cols_a[j], st.old_cols_b[j]
        wa, wb = WT[ja], WT[jb]
        for l in range(m):
            wa[l] += ta[l] - ca[l]
            wb[l] += tb[l] - cb[l]


@jit_helper
def invert_small(K, out):
    """out = K⁻¹ by Gauss-Jordan elimination with partial pivoting (K is the
    small capacitance matrix); returns False when a pivot is zero."""
    p = K.shape[0]
    W = K.copy()
    out[:, :] = 0.0
    for i in range(p):
        out[i, i] = 1.0
    for col in range(p):
        piv = col
        best = abs(W[col, col])
        for i in range(col + 1, p):
            if abs(W[i, col]) > best:
                best = abs(W[i, col])
                piv = i
        if best == 0.0:
            return False
        if piv != col:
            for j in range(p):
                W[col, j], W[piv, j] = W[piv, j], W[col, j]
                out[col, j], out[piv, j] = out[piv, j], out[col, j]
        d = 1.0 / W[col, col]
        for j in range(p):
            W[col, j] *= d
            out[col, j] *= d
        for i in range(p):
            if i != col:
                f = W[i, col]
                if f != 0.0:
                    for j in range(p):
                        W[i, j] -= f * W[col, j]
                        out[i, j] -= f * out[col, j]
    return True


@jit_helper
def _apply_update(st, D_R, ZT, Kinv, y, v, w, gamma):
    """gamma = y - Z K⁻¹ [D_R y; y[C]] with Z given transposed, ZT (r + c, n1)
    (v, w: scratch of length r + c; gamma may be y)."""
    R, C = st.R, st.C
    r = R.size
    p = r + C.size
    for j in range(r):
        v[j] = row_dot(D_R[j], y)
    for j in range(C.size):
        v[r + j] = y[C[j]]
    for i in range(p):
        acc = 0.0
        for j in range(p):
            acc += Kinv[i, j] * v[j]
        w[i] = acc
    if gamma is not y:
        copy1(gamma, y)
    for j in range(p):
        wj = w[j]
        zj = ZT[j]
        for i in range(gamma.size):
            gamma[i] -= zj[i] * wj


@jit_helper
def capacitance_factor(st, D_R, ZW, col, ZT, K, Kinv):
    """Phase C, first half: with ZW[:, col : col + c] = B_out·W (phase B), form
    Z = [B_R, B_out W] (transposed, into ZT (r + c, n1)), K = I + [D_R Z; Z[C]]
    and K⁻¹. Returns cond₁ K (inf for a singular or non-finite K)."""
    R, C = st.R, st.C
    r = R.size
    c = C.size
    p = r + c
    n1 = ZT.shape[1]
    copy2(ZT[:r], st.B_RT)
    for i in range(n1):
        for j in range(c):
            ZT[r + j, i] = ZW[i, col + j]
    for a in range(r):
        for j in range(p):
            K[a, j] = row_dot(D_R[a], ZT[j])
    for a in range(c):
        for j in range(p):
            K[r + a, j] = ZT[j, C[a]]
    for i in range(p):
        K[i, i] += 1.0
    if not invert_small(K, Kinv):
        return np.inf
    na = 0.0
    ni = 0.0
    for j in range(p):
        sa = 0.0
        si = 0.0
        for i in range(p):
            sa += abs(K[i, j])
            si += abs(Kinv[i, j])
        if not (np.isfinite(sa) and np.isfinite(si)):  # max() would skip a NaN
            return np.inf
        na = max(na, sa)
        ni = max(ni, si)
    cond = na * ni
    return cond if np.isfinite(cond) else np.inf


@jit_helper
def capacitance_solve(st, D_R, db_R, ZW, col, g0, ZT, K, Kinv, v, w, gamma):
    """Phase C: :func:`capacitance_factor`, then γ = y - Z K⁻¹ [D_R y; y[C]] with
    y = γ₀ + B_R db_R (into gamma). Returns cond₁ K (inf: γ is not set)."""
    cond = capacitance_factor(st, D_R, ZW, col, ZT, K, Kinv)
    if not np.isfinite(cond):
        return np.inf
    r = st.R.size
    n1 = g0.size
    # y = γ₀ + B_R db_R, in gamma, then the update in place
    copy1(gamma, g0)
    for j in range(r):
        dj = db_R[j]
        bj = st.B_RT[j]
        for i in range(n1):
            gamma[i] += bj[i] * dj
    _apply_update(st, D_R, ZT, Kinv, gamma, v, w, gamma)
    return cond


@jit_helper
def backward_error(st, b, db_R, D_R, WT, gamma, Ag, norm_inf, res):
    """Phase E: res = b₁ - A₁γ (A₁γ = Ag + E_R D_R γ + E_out W γ[C], Ag = A_f γ
    from phase D) and η = ‖res‖∞ / (‖A_f‖∞‖γ‖∞ + ‖b₁‖∞)."""
    R, C, rows_out = st.R, st.C, st.rows_out
    n1 = gamma.size
    bmax = 0.0
    for i in range(n1):
        res[i] = b[i] - Ag[i]
        bmax = max(bmax, abs(b[i]))
    for j in range(R.size):
        k = R[j]
        res[k] += db_R[j] - row_dot(D_R[j], gamma)
        bmax = max(bmax, abs(b[k] + db_R[j]))
    for j in range(C.size):
        gj = gamma[C[j]]
        wrow = WT[j]
        for i in range(rows_out.size):
            res[rows_out[i]] -= wrow[i] * gj
    rmax = 0.0
    gmax = 0.0
    finite = np.isfinite(bmax)
    for i in range(n1):
        a = abs(res[i])
        g = abs(gamma[i])
        finite = finite and np.isfinite(a) and np.isfinite(g)
        rmax = max(rmax, a)
        gmax = max(gmax, g)
    if not finite:  # a NaN or inf anywhere: the update is not trusted (max() would skip a NaN)
        return np.inf
    scale = norm_inf * gmax + bmax
    if scale > 0:
        return rmax / scale
    return 0.0 if rmax == 0 else np.inf


@jit_helper
def refine(st, A, B, b, db_R, D_R, WT, Z, Kinv, norm_inf, gamma, v, w, res, Ag, tmp, tmp2):
    """One step of iterative refinement with the same update, from the residual
    ``res`` of γ; returns the new η (tmp, tmp2: scratch of length n + 1)."""
    n1 = gamma.size
    for i in range(n1):
        tmp[i] = row_dot(B[i], res)
    _apply_update(st, D_R, Z, Kinv, tmp, v, w, tmp2)
    for i in range(n1):
        gamma[i] += tmp2[i]
    for i in range(n1):
        Ag[i] = row_dot(A[i], gamma)
    return backward_error(st, b, db_R, D_R, WT, gamma, Ag, norm_inf, res)


@jit
def _solve_update_kernel(nodes, st, base, A, B, norm_inf, b, g0, fs, tol, cond_max, gamma, work):
    """Phases A-E (and a refinement) for one contour; returns (status, η, cond₁ K)."""
    ax, ay, cex, cey, L, D_R, WT, db_R, ZW, Z, K, Kinv, v, w, res, Ag, ta, tb, tmp, tmp2, rowtab, coltab = work
    panel_columns(nodes, st.R, base[0], base[1], base[2], base[3], base[4], ax, ay, cex, cey, L)
    update_matrices(nodes, st, ax, ay, cex, cey, L, fs, b, D_R, WT, db_R, ta, tb, rowtab, coltab)
    rows_dot(st.B_out, WT, ZW)
    # (column 0 as an int64, not the literal 0: one compiled capacitance_solve for this
    # kernel and the batched stepper, which passes a computed column)
    cond = capacitance_solve(st, D_R, db_R, ZW, np.int64(0), g0, Z, K, Kinv, v, w, gamma)
    if not np.isfinite(cond):
        return UPDATE_SINGULAR, np.inf, cond
    if not cond <= cond_max:
        return UPDATE_ILL_CONDITIONED, np.inf, cond
    for i in range(gamma.size):
        Ag[i] = row_dot(A[i], gamma)
    eta = backward_error(st, b, db_R, D_R, WT, gamma, Ag, norm_inf, res)
    if eta <= tol:
        return UPDATE_OK, eta, cond
    if not np.isfinite(eta):
        return UPDATE_BACKWARD_ERROR, eta, cond
    eta = refine(st, A, B, b, db_R, D_R, WT, Z, Kinv, norm_inf, gamma, v, w, res, Ag, tmp, tmp2)
    if eta <= tol:
        return UPDATE_REFINED, eta, cond
    return UPDATE_BACKWARD_ERROR, eta, cond


def _panel_buffers(n: int) -> tuple:
    """The five per-panel arrays of :func:`panel_columns`."""
    return tuple(np.empty(n) for _ in range(5))


def update_workspace(st: Structure, n1: int) -> tuple:
    """Buffers of one contour's update (allocated once per run)."""
    r, c, m = st.R.size, st.C.size, st.rows_out.size
    n = n1 - 1
    big = max(n, m)
    p = r + c
    return (
        *_panel_buffers(n),
        np.empty((r, n1)),
        np.empty((c, m)),
        np.empty(r),
        np.empty((n1, c)),
        np.empty((p, n1)),
        np.empty((p, p)),
        np.empty((p, p)),
        np.empty(p),
        np.empty(p),
        np.empty(n1),
        np.empty(n1),
        np.empty(big),
        np.empty(big),
        np.empty(n1),
        np.empty(n1),
        np.empty((2, n1)),
        np.empty((2, m, c)),
    )


def solve_update(nodes, st, engine, b, g0, fs, tol, cond_max, gamma, work=None):
    """γ of the contour ``nodes`` (changed set ``st.M``) by the guarded Woodbury
    update of the engine's factorisation, into ``gamma``; returns (status, η, cond₁ K)."""
    if work is None:
        work = update_workspace(st, engine.n + 1)
    with first_call("panel update"):
        status, eta, cond = _solve_update_kernel(
            nodes,
            st,
            engine.panel_base,
            engine.A,
            engine.B,
            engine.norm_inf,
            b,
            g0,
            complex(fs),
            float(tol),
            float(cond_max),
            gamma,
            work,
        )
    return int(status), float(eta), float(cond)
