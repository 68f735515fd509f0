"""Compiled kernels of the change of the node potentials φ = φ_fs + Q γ when a few nodes
move (the pairs of :data:`~flutter_env.aero.lowrank_update.Structure`), one kernel
family, and the real part of the paper's constant of φ
(:func:`~flutter_env.aero.kernels.paper_constant`)."""

from __future__ import annotations

import numpy as np

from .._dense import copy1, copy2
from .._elementary import atan2, log
from .._numba import first_call, jit, jit_helper
from .kernels import TWO_PI
from .lowrank_update import Structure, _panel_buffers, panel_columns
from .pairs import _local, potential_pair

__all__ = ["paper_constant_real", "potential_change", "potential_pair_change", "scatter_potential_change"]

_TINY = float(np.finfo(float).tiny)
_M_INV_2PI = -1.0 / TWO_PI


@jit_helper
def candidate_normals(nodes, cand_prev, cand_next, out):
    """Outward normals 1j·(e_prev + e_next)/|·| of the candidate nodes (the
    arithmetic of outward_node_normals); returns False at a cusp."""
    for i in range(cand_prev.size):
        p, q = cand_prev[i], cand_next[i]
        dp = nodes[p + 1] - nodes[p]
        dq = nodes[q + 1] - nodes[q]
        s = 1j * np.conj(np.conj(dp / abs(dp)) + np.conj(dq / abs(dq)))
        mag = abs(s)
        if mag < 1e-12:
            return False
        out[i] = s / mag
    return True


@jit_helper
def potential_pair_change(nodes, gamma, st, ax, ay, cex, cey, L, ap_cand, args, qa, qb, arg_e, buf, work):
    """The changed node-potential pairs of ``nodes``: their kernel arguments
    (``args``, 12 × P: the undeformed ones, ``st.pbase``, which the caller
    copies in once, patched here where the query node moved, its approach
    direction or its panel changed) and coefficients
    (qa, qb): the pairs whose query sits on the panel's end node by
    :func:`~flutter_env.aero.pairs.potential_pair` (the approach direction
    matters there), the others by :func:`potential_pairs_nodal`. Returns False
    at a cusp (a normal the update needs is undefined). ``arg_e`` (n,), ``buf``,
    ``work``: scratch (:func:`potential_workspace`)."""
    if not candidate_normals(nodes, st.cand_prev, st.cand_next, ap_cand):
        return False
    pq, pk = st.pq, st.pk
    for i in range(st.pmoved.size):
        p = st.pmoved[i]
        z = nodes[pq[p]]
        args[0, p] = z.real
        args[1, p] = z.imag
    for i in range(st.pcand.size):
        p = st.pcand[i]
        ap = ap_cand[st.pcand_of[i]]
        args[10, p] = ap.real
        args[11, p] = ap.imag
    for i in range(st.ppanel.size):
        p = st.ppanel[i]
        k = pk[p]
        b = nodes[k + 1]
        args[2, p] = ax[k]
        args[3, p] = ay[k]
        args[4, p] = b.real
        args[5, p] = b.imag
        args[6, p] = cex[k]
        args[7, p] = cey[k]
        args[8, p] = L[k]
        args[9, p] = ax[k] * cey[k] + ay[k] * cex[k]  # Im(a conj e)
    copy1(arg_e, st.panel_angle)
    for j in range(st.R.size):
        k = st.R[j]
        arg_e[k] = atan2(-cey[k], cex[k])
    cut = st.pcut
    # a bool, not the literal True: one compiled potential_pair for this and aero.pairs
    use_approach = cut.size >= 0
    for i in range(st.pat.size):
        p = st.pat[i]
        qa[p], qb[p] = potential_pair(
            args[0, p],
            args[1, p],
            args[2, p],
            args[3, p],
            args[4, p],
            args[5, p],
            args[6, p],
            args[7, p],
            args[8, p],
            args[9, p],
            cut[p],
            args[10, p],
            args[11, p],
            use_approach,
        )
    potential_pairs_nodal(nodes, st, args, arg_e, buf, work, qa, qb)
    return True


@jit_helper
def _local_angle(t, y):
    """A global angle difference as the angle in the panel frame: wrapped into
    (-π, π] and given the sign of the local y (y = +0: [0, π]), so that the
    angles of ζ and ζ - L, which share y, take one branch."""
    t = t - TWO_PI if t > np.pi else t
    t = t + TWO_PI if t <= -np.pi else t
    a = abs(t)
    return a if y >= 0.0 else -a


@jit_helper
def potential_pairs_nodal(nodes, st, args, arg_e, buf, work, qa, qb):
    """(qa, qb) of the pairs ``st.pnodal`` from node quantities: the
    logarithms and angles of z_q - z_j are evaluated once per (query, node)
    (the moved nodes against every node, each step; the fixed pairs from the
    structure's cache), then each pair combines two of them with its panel's
    angle. Same formulas as :func:`~flutter_env.aero.pairs.potential_pair`
    (ta = Arg ζ, tb = Arg(ζ - L) in the panel frame from global angles,
    branch-consistent by the sign of y), with a fifth of its logs and atan2s.
    ``args``: the patched kernel arguments (12, P); ``arg_e`` (n,): the panels'
    angles; ``buf`` (2, 2|M|(n+1) + Kc) and ``work`` (5, |pnodal|): scratch."""
    M = st.M
    n1 = nodes.size
    nM = M.size
    off = nM * n1
    LN, ANG = buf[0], buf[1]
    for mi in range(nM):
        zm = nodes[M[mi]]
        for j in range(n1):
            dz = zm - nodes[j]
            dx, dy = dz.real, dz.imag
            ln = 0.5 * log(max(dx * dx + dy * dy, _TINY))
            LN[mi * n1 + j] = ln
            LN[off + mi * n1 + j] = ln
            ANG[mi * n1 + j] = atan2(dy, dx)
            ANG[off + mi * n1 + j] = atan2(-dy, -dx)
    nc = st.node_cache.shape[1]
    for i in range(nc):
        LN[2 * off + i] = st.node_cache[0, i]
        ANG[2 * off + i] = st.node_cache[1, i]
    npn = st.pnodal.size  # the pairs 0 .. npn - 1
    ia, ib = st.pn_ia, st.pn_ib
    la_, lb_, ga_, gb_, ae_ = work[0], work[1], work[2], work[3], work[4]
    pk = st.pk
    for p in range(npn):
        la_[p] = LN[ia[p]]
        lb_[p] = LN[ib[p]]
        ga_[p] = ANG[ia[p]]
        gb_[p] = ANG[ib[p]]
        ae_[p] = arg_e[pk[p]]
    zx, zy, pax, pay, pcx, pcy, pL, cross = args[0], args[1], args[2], args[3], args[6], args[7], args[8], args[9]
    cut = st.pcut
    for p in range(npn):
        x, y = _local(zx[p], zy[p], pax[p], pay[p], pcx[p], pcy[p], pL[p])
        L = pL[p]
        la = la_[p]
        lb = lb_[p]
        ta = _local_angle(ga_[p] - ae_[p], y)
        tb = _local_angle(gb_[p] - ae_[p], y)
        xm = x - L
        xx = x * x
        xmxm = xm * xm
        yy = y * y
        P = x * la - xm * lb
        dF_re = P - y * (ta - tb) - L
        dF_im = x * ta - xm * tb + y * (la - lb)
        dH_im = 0.5 * ((xx - yy) * ta - (xmxm - yy) * tb) + y * P - 0.5 * L * y
        C = (x * dF_im + y * dF_re - dH_im) / L
        th = gb_[p]
        th = th + TWO_PI if th <= cut[p] else th
        circ = 0.5 * L * (th - tb)
        qa[p] = (dF_im - C + circ + cross[p]) * _M_INV_2PI
        qb[p] = (C + circ - cross[p]) * _M_INV_2PI


@jit_helper
def scatter_potential_change(nodes, gamma, st, qa, qb, fs, phi_fs, dphi):
    """dphi[q] += Σ over the changed pairs of (new - old)·γ, plus the free-stream
    change of the moved nodes (φ = φ_fs + Qγ + dphi)."""
    pq, pk, oa, ob = st.pq, st.pk, st.pold_a, st.pold_b
    for p in range(pq.size):
        k = pk[p]
        dphi[pq[p]] += (qa[p] - oa[p]) * gamma[k] + (qb[p] - ob[p]) * gamma[k + 1]
    for j in range(st.M.size):
        i = st.M[j]
        dphi[i] += (fs * nodes[i]).real - phi_fs[i]


@jit
def _potential_change_kernel(nodes, gamma, st, base, fs, phi_fs, dphi, work):
    ax, ay, cex, cey, L, ap_cand, args, qa, qb, arg_e, buf, nwork = work
    panel_columns(nodes, st.R, base[0], base[1], base[2], base[3], base[4], ax, ay, cex, cey, L)
    copy2(args, st.pbase)
    if not potential_pair_change(nodes, gamma, st, ax, ay, cex, cey, L, ap_cand, args, qa, qb, arg_e, buf, nwork):
        return False
    scatter_potential_change(nodes, gamma, st, qa, qb, fs, phi_fs, dphi)
    return True


def potential_workspace(st: Structure, n: int) -> tuple:
    """Buffers of :func:`potential_change` for a structure."""
    P = st.pq.size
    return (
        *_panel_buffers(n),
        np.empty(st.cand.size, dtype=complex),
        np.empty((12, P)),
        np.empty(P),
        np.empty(P),
        *nodal_buffers(st, n),
    )


def nodal_buffers(st: Structure, n: int) -> tuple:
    """``arg_e``, ``buf`` and ``work`` of :func:`potential_pairs_nodal`."""
    size = 2 * st.M.size * (n + 1) + st.node_cache.shape[1]
    return np.empty(n), np.empty((2, size)), np.empty((5, st.pnodal.size))


def potential_change(nodes, gamma, st: Structure, engine, fs, dphi, work=None) -> None:
    """Add to ``dphi`` the change of the node potentials of ``nodes`` (changed set
    ``st.M``) from the undeformed coefficients (φ = φ_fs + Qγ + dphi); ``engine`` the
    :class:`~flutter_env.aero.lowrank.FastEngine` of the undeformed contour."""
    if work is None:
        work = potential_workspace(st, engine.n)
    fs = complex(fs)
    phi_fs = np.ascontiguousarray(engine.phi_fs if fs == engine.fs else (fs * engine.nodes).real)
    with first_call("potential update"):
        ok = _potential_change_kernel(nodes, gamma, st, engine.panel_base, fs, phi_fs, dphi, work)
    if not ok:
        raise FloatingPointError("a cusp at a node whose normal the update needs (the contour folds back)")


@jit_helper
def paper_constant_real(nodes, gamma):
    """Re of :func:`~flutter_env.aero.kernels.paper_constant`, compiled: Re((i/2π) Σ_k c_k)."""
    acc = 0.0 + 0.0j
    for k in range(nodes.size - 1):
        a = nodes[k]
        d = nodes[k + 1] - a
        L = abs(d)
        zk_over_e = a * np.conj(d / L)
        acc += gamma[k] * (0.75 * L + zk_over_e) + gamma[k + 1] * (0.25 * L - zk_over_e)
    return ((1j / TWO_PI) * acc).real
