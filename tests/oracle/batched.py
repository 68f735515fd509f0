"""The fast engine's low-rank update for N geometries at once.

:class:`BatchedFastEngine` evaluates the flow (γ and φ at every node) about N
contours that each differ from the same undeformed airfoil in the same set M
of nodes (the moving points of N copies of one configuration, every point
displaced), in one set of array operations:

* the changed rows and columns of the panel system and of the node-potential
  matrix come from one call of each pair kernel
  (:mod:`flutter_env.aero.pairs`) on the N environments' pair lists
  concatenated;
* the N Woodbury solves against the shared undeformed factorisation are
  batched: one (n+1) × (n+1-|R|) by (n+1-|R|) × N|C| product for B·W, stacked
  (N, r, r) capacitance matrices for ``np.linalg.solve``, one product with
  A_f for all N residuals;
* the node potentials are one product Q·Γ plus one ``bincount`` of the
  changed pairs.

The arithmetic is that of :class:`~flutter_env.aero.lowrank.FastEngine` (the same
pair lists, old coefficients and formulas, per environment), so γ and φ agree
with the single engine's to rounding. The panel matrix A_f, its LU
factorisation, B = A_f⁻¹ and the potential matrix Q depend on the geometry
only; the free stream U∞ enters the right-hand side b (linear in U∞), the
undeformed γ₀ = B b, and the free-stream part of φ, which are kept per
environment (:meth:`set_free_stream`).

Guard. The single engine accepts an update when its capacitance condition
estimate (LAPACK's, a lower bound of cond₁ K) is at most
``capacitance_cond_max`` and its backward error at most ``residual_tol``
(after one refinement step), and otherwise tries a second factorisation or
re-factorises. The batched engine accepts an environment's update only when
the exact cond₁ K is at most ``capacitance_cond_max`` and the backward error
at most a tenth of ``residual_tol`` (no refinement): then the single engine
accepts the same update. Every other environment is reported in the ``ok``
mask as not done, and the caller solves it by the single, exact path (its
own :class:`FastEngine`, which refines, uses its second factorisation or
rebases as it would alone). So a batched result is never one the single
engine would have refused.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from flutter_env.aero.kernels import TWO_PI
from flutter_env.aero.panel import right_hand_side

from .fast import FastEngine
from .pairs import normal_influence_pairs, potential_pairs

__all__ = ["BatchedFastEngine"]


def _panel_columns(nodes: np.ndarray, panels: np.ndarray, tol: float):
    """:class:`~flutter_env.aero.pairs.PanelTable` columns of ``panels`` for
    each of N contours (same arithmetic): (3, N, len) complex, (6, N, len) real."""
    a = nodes[:, panels]
    b = nodes[:, panels + 1]
    d = b - a
    L = np.abs(d)
    e = d / L
    ce = np.conj(e)
    c = np.empty((3,) + L.shape, dtype=complex)
    c[0], c[1], c[2] = a, b, ce
    r = np.empty((6,) + L.shape)
    r[0] = L
    np.multiply(L, tol, out=r[1])
    np.negative(r[1], out=r[2])
    np.multiply(L, 1.0 + tol, out=r[3])
    np.multiply(L, 0.5, out=r[4])
    r[5] = (a * ce).imag
    return c, r


class _PairBuffers:
    """Per-environment copies (N, K) of a pair list's panel columns, patched
    each call where the pair's panel is one of the changed panels R: a block
    ``pan[start : start + r·count] == tile(R, count)`` by one broadcast
    assignment, the few other such pairs by index."""

    def __init__(self, base_cols, pan: np.ndarray, R: np.ndarray, N: int, start: int, count: int):
        c0, r0 = base_cols
        K = pan.size
        self.c = np.empty((3, N, K), dtype=complex)
        self.r = np.empty((6, N, K))
        self.c[:] = c0[:, None, :]
        self.r[:] = r0[:, None, :]
        stop = start + R.size * count
        if count and not np.array_equal(pan[start:stop], np.tile(R, count)):
            start = stop = count = 0
        self.block = (start, stop, count)
        hit = np.isin(pan, R)
        hit[start:stop] = False
        self.pos = np.flatnonzero(hit)
        self.src = np.searchsorted(R, pan[hit])

    def patch(self, cR, rR):
        """Write the changed panels' columns (3, N, r) and (6, N, r) into the pairs."""
        start, stop, count = self.block
        r = cR.shape[2]
        if count:  # one strided write per changed panel (long inner loops: fast)
            for j in range(r):
                self.c[:, :, start + j : stop : r] = cR[:, :, j : j + 1]
                self.r[:, :, start + j : stop : r] = rR[:, :, j : j + 1]
        if self.pos.size:
            self.c[:, :, self.pos] = cR[:, :, self.src]
            self.r[:, :, self.pos] = rR[:, :, self.src]
        return self.c, self.r


#: pairs per kernel call: blocks of whole environments small enough that the
#: kernels' temporaries stay in cache (measured: 2x faster than one call at N = 256)
CHUNK_PAIRS = 8192


def _normal_chunked(zp, tp, cols, step):
    N, K = zp.shape
    Aa, Ab = np.empty((N, K)), np.empty((N, K))
    c, r = cols
    for s in range(0, N, step):
        e = min(s + step, N)
        k = (e - s) * K
        a, b = normal_influence_pairs(
            zp[s:e].reshape(k), tp[s:e].reshape(k), (c[:, s:e].reshape(3, k), r[:, s:e].reshape(6, k))
        )
        Aa[s:e], Ab[s:e] = a.reshape(e - s, K), b.reshape(e - s, K)
    return Aa, Ab


def _potential_chunked(z, cut, ap, cols, step):
    N, K = z.shape
    qa, qb = np.empty((N, K)), np.empty((N, K))
    c, r = cols
    for s in range(0, N, step):
        e = min(s + step, N)
        k = (e - s) * K
        a, b = potential_pairs(
            z[s:e].reshape(k), (c[:, s:e].reshape(3, k), r[:, s:e].reshape(6, k)), cut[:k], ap[s:e].reshape(k)
        )
        qa[s:e], qb[s:e] = a.reshape(e - s, K), b.reshape(e - s, K)
    return qa, qb


class BatchedFastEngine:
    """Batched flow evaluation for N contours with the same changed nodes.

    Parameters
    ----------
    engine : FastEngine
        A fast engine of the configuration (any U∞): its undeformed
        factorisation and potential reference are shared, read only.
    changed : array of int
        The node set M that differs from the undeformed airfoil in every
        contour passed to :meth:`evaluate`.
    num : int
        N, the number of contours per call.
    """

    def __init__(self, engine: FastEngine, changed: np.ndarray, num: int):
        from ..aero.kernels import ON_PANEL_TOL

        self._tol = ON_PANEL_TOL
        self.engine = engine
        self.N = N = int(num)
        self.M = M = np.asarray(changed, dtype=int)
        f = engine._base
        self._f = f
        self.n = n = engine.n
        self.n1 = n1 = n + 1
        self.alpha = engine.alpha
        st = f.structure(M, engine.max_rank)
        pst = engine._pot.structure(M, engine.max_rank, None)
        if st is None or pst is None:
            raise ValueError("too many changed nodes for a low-rank update")
        self.st = st
        R, C = st["R"], st["C"]
        self.R, self.C, self.r, self.c = R, C, st["r"], C.size
        self.rows_out = st["rows_out"]
        self.m = self.rows_out.size
        self.nv1 = st["nv1"]
        self._zp = np.tile(st["zp"], (N, 1))
        self._tp = np.tile(st["tp"], (N, 1))
        self._normal = _PairBuffers(f.table.take(st["pan"]), st["pan"], R, N, self.nv1, self.m)
        self._nstep = max(1, CHUNK_PAIRS // st["pan"].size)
        self._eye = np.eye(self.r + self.c)
        self._cap = engine.capacitance_cond_max
        self._tol_eta = 0.1 * engine.residual_tol
        # potentials
        pairs, prev, nxt = pst
        ref = engine._pot
        self._ref = ref
        self._pairs = pairs
        self._prev, self._nxt = prev, nxt
        P = pairs.q.size
        self._pz = np.tile(ref.nodes[pairs.q], (N, 1))
        self._pap = np.tile(ref.approach[pairs.q], (N, 1))
        self._pcut = np.tile(pairs.cut, N)
        self._pot_cols = _PairBuffers(ref.table.take(pairs.k), pairs.k, R, N, M.size * n, n1 - M.size)
        self._pstep = max(1, CHUNK_PAIRS // max(P, 1))
        self._bins = (pairs.q[None, :] + n1 * np.arange(N)[:, None]).ravel()
        self._P = P
        self.fs = np.zeros(N, dtype=complex)
        self.b0 = np.zeros((N, n1))
        self.g0 = np.zeros((N, n1))
        self.phi_fs = np.zeros((N, n1))
        self._by_U: dict = {}

    def set_free_stream(self, i: int, U_inf: float) -> None:
        """Use U∞ for contour ``i``: its b, γ₀ and free-stream φ, as the single engine computes them."""
        U = float(U_inf)
        got = self._by_U.get(U)
        if got is None:
            f = self._f
            nodes = f.nodes
            b = right_hand_side(nodes, U, self.alpha)
            g = scipy.linalg.lu_solve(f.lu, b, check_finite=False)
            fs = U * np.exp(-1j * self.alpha)
            got = (fs, b, g, (fs * nodes).real)
            if len(self._by_U) > 4 * self.N + 64:
                self._by_U.clear()
            self._by_U[U] = got
        self.fs[i], self.b0[i], self.g0[i], self.phi_fs[i] = got

    def evaluate(self, nodes: np.ndarray):
        """γ (N, n+1) and φ at every node (N, n+1) for the N contours, and
        ``ok`` (N,): False where the update is not accepted (or M is not the
        contour's changed set); those rows must be solved by the single engine."""
        st, N, n, n1, r, m = self.st, self.N, self.n, self.n1, self.r, self.m
        R, C, nv1 = self.R, self.C, self.nv1
        base = self._f.nodes
        ok = np.all(nodes[:, self.M] != base[self.M], axis=1)
        cR, rR = _panel_columns(nodes, R, self._tol)
        zcR = 0.5 * (cR[0] + cR[1])
        eR = np.conj(cR[2])
        zp, tp = self._zp, self._tp
        zp[:, :nv1].reshape(N, r, n)[:] = zcR[:, :, None]
        tp[:, :nv1].reshape(N, r, n)[:] = (eR / TWO_PI)[:, :, None]
        Aa, Ab = _normal_chunked(zp, tp, self._normal.patch(cR, rR), self._nstep)
        D_R = np.zeros((N, r, n1))
        D_R[:, :, :-1] = Aa[:, :nv1].reshape(N, r, n) - st["old_rows_a"]
        D_R[:, :, 1:] += Ab[:, :nv1].reshape(N, r, n) - st["old_rows_b"]
        dcols = np.concatenate([Aa[:, nv1:].reshape(N, m, r), Ab[:, nv1:].reshape(N, m, r)], axis=2)
        dcols -= st["old_cols"]
        W_out = dcols @ st["S"]  # (N, m, c)
        c = self.c
        db_R = -(eR * self.fs[:, None]).imag - self.b0[:, R]
        Z = np.empty((N, n1, r + c))
        Z[:, :, :r] = st["B_R"]
        BW = st["B_out"] @ W_out.transpose(1, 0, 2).reshape(m, N * c)  # one product for all N
        Z[:, :, r:] = BW.reshape(n1, N, c).transpose(1, 0, 2)
        K = np.concatenate([D_R @ Z, Z[:, C, :]], axis=1)
        K += self._eye
        y = self.g0 + (st["B_R"] @ db_R.T).T
        rhs = np.concatenate([np.einsum("nij,nj->ni", D_R, y), y[:, C]], axis=1)
        with np.errstate(all="ignore"):
            try:
                Kinv = np.linalg.inv(K)
                s = np.linalg.solve(K, rhs[:, :, None])[:, :, 0]
            except np.linalg.LinAlgError:
                Kinv = np.full_like(K, np.nan)
                s = np.full_like(rhs, np.nan)
            cond = np.abs(K).sum(axis=1).max(axis=1) * np.abs(Kinv).sum(axis=1).max(axis=1)
            gamma = y - np.einsum("nij,nj->ni", Z, s)
            b1 = self.b0.copy()
            b1[:, R] += db_R
            res = b1 - gamma @ self._f.A.T
            res[:, R] -= np.einsum("nij,nj->ni", D_R, gamma)
            res[:, self.rows_out] -= np.einsum("nij,nj->ni", W_out, gamma[:, C])
            scale = self._f.norm_inf * np.abs(gamma).max(axis=1) + np.abs(b1).max(axis=1)
            eta = np.abs(res).max(axis=1) / scale
        ok &= (cond <= self._cap * (1.0 - 1e-8)) & (eta <= self._tol_eta)
        phi, pok = self._potentials(nodes, gamma, cR, rR)
        ok &= pok
        return gamma, phi, ok

    def _potentials(self, nodes, gamma, cR, rR):
        pairs, N, n1 = self._pairs, self.N, self.n1
        z, ap = self._pz, self._pap
        z[:, pairs.moved_pos] = nodes[:, pairs.moved_node]
        # outward normals of the candidate nodes (fast._normals_between with a table)
        prev, nxt = self._prev, self._nxt
        ce_prev = np.conj((nodes[:, prev + 1] - nodes[:, prev]) / np.abs(nodes[:, prev + 1] - nodes[:, prev]))
        ce_nxt = np.conj((nodes[:, nxt + 1] - nodes[:, nxt]) / np.abs(nodes[:, nxt + 1] - nodes[:, nxt]))
        s = 1j * np.conj(ce_prev + ce_nxt)
        mag = np.abs(s)
        pok = ~(mag < 1e-12).any(axis=1)  # a cusp: the single engine's own fallback
        with np.errstate(all="ignore"):
            ap_cand = s / mag
        ap[:, pairs.cand_pos] = ap_cand[:, pairs.cand_idx]
        qa, qb = _potential_chunked(z, self._pcut, ap, self._pot_cols.patch(cR, rR), self._pstep)
        contrib = (qa - pairs.old_a) * gamma[:, pairs.k] + (qb - pairs.old_b) * gamma[:, pairs.k1]
        dphi = np.bincount(self._bins, weights=contrib.ravel(), minlength=N * n1).reshape(N, n1)
        M = self.M
        dphi[:, M] += (self.fs[:, None] * nodes[:, M]).real - self.phi_fs[:, M]
        phi = self.phi_fs + gamma @ self._ref.Q.T
        return phi + dphi, pok
