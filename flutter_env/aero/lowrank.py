"""The fast flow engine: the dense engine's numbers from low-rank updates,
compiled.

A step of the flutter model moves only the moving points (and, for
``half_width`` i > 1, the nodes between them and the rod ends). Moving a set
M of nodes changes

* the panel system (eq. 8 plus the Kutta row) only in the rows R of the
  panels touching M (their collocation points and directions move) and in the
  columns C of those panels' end nodes (their influence on every collocation
  point changes): A₁ = A_f + U Vᵀ with U = [E_R, W], Vᵀ = [D_R; E_Cᵀ]
  (D_R the change of the rows R, W the change of the columns C outside the
  rows R), of rank |R| + |C| (5 for one point with i = 1);
* the right-hand side only in the rows R;
* the node-potential coefficients (φ_q = Re(U∞e^{-iα} z_q) + Σ_k qa γ_k + qb γ_{k+1},
  lower-surface nodes on w-, the others on w+, approached along the outward
  node normal, exactly as :func:`~flutter_env.aero.engines.node_potentials`)
  only in the rows M (the query point moves), in the columns of the panels
  touching M, and in the at-node entries (query q at the end of panel q - 1;
  at the trailing edge also query 0 at panel n - 1) of the nodes whose
  outward normal, the direction from which the kernel approaches a node,
  depends on a moved node.

The engine factorises the undeformed panel system once and keeps B = A_f⁻¹
and the undeformed node-potential matrix Q. Each step it evaluates only the
changed coefficients, as lists of (point, panel) pairs (the compiled kernels
of :mod:`flutter_env.aero.pairs`), new minus old (the old ones from the same
pair kernels, so that an unchanged coefficient cancels exactly), and solves by
the Sherman-Morrison-Woodbury formula

    γ₁ = y - Z K⁻¹ Vᵀ y,   y = B b₁,  Z = B U,  K = I + Vᵀ Z  (|R|+|C| square).

Accuracy guard. Every updated solve is checked against the new system itself:
the normwise backward error η = ‖b₁ - A₁γ₁‖∞ / (‖A_f‖∞‖γ₁‖∞ + ‖b₁‖∞) is
computed exactly in O(n²) from the row/column structure (A₁γ = A_fγ + U(Vᵀγ)).
When η exceeds ``residual_tol`` the kernel takes one step of iterative
refinement with the same update. When that does not help, or when the
capacitance matrix K is ill-conditioned (cond₁ K > ``capacitance_cond_max``,
computed exactly: the update would amplify rounding errors by about as much,
as it does for large displacements), the update is refused and the engine
solves the full system at the current geometry by a dense LU (and evaluates
φ in full): it never returns a γ that failed the check. Updates are always
taken against the undeformed factorisation, so γ is a function of the
geometry alone: a run repeats bit for bit whatever the engine computed
before. Within the model's default displacement bound cond₁ K stays below
about 2e3 (next to the trailing edge; about 30 at the paper's point).

The arrays of one changed set (``Structure``) are what the compiled
time-stepper (:mod:`flutter_env.models.quasi_steady.stepper`) runs on; this module's
:class:`FastEngine` offers the same interface as the dense engine
(``evaluate``) on top of them. The numpy implementation this replaces is kept
as the test oracle (tests/oracle/fast.py); the two agree to rounding.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .._dense import copy1, copy2, copy3, row_dot, rows_dot
from .._elementary import atan2, log
from .._numba import jit, jit_helper, jit_inline
from .engines import FlowSample, node_potentials
from .kernels import TWO_PI, nodal_from_panel, potential_coefficients
from .pairs import (
    LOWER_CUT,
    UPPER_CUT,
    PanelTable,
    _local,
    normal_influence_pairs,
    potential_pair,
    potential_pairs,
)
from .panel import (
    collocation_points,
    influence_matrix,
    outward_node_normals,
    panel_directions,
    right_hand_side,
)

_TINY = float(np.finfo(float).tiny)
_M_INV_2PI = -1.0 / TWO_PI

__all__ = ["FastEngine", "FastEngineStats", "Structure", "solve_update", "potential_change"]

# structures kept per set of changed nodes; a run uses one or two (the moving
# points displaced; all at rest), a few more when only some of several points move
_CACHE_SIZE = 16

#: kernel status codes of :func:`solve_update`
UPDATE_OK = 0
UPDATE_REFINED = 1
UPDATE_SINGULAR = 2
UPDATE_ILL_CONDITIONED = 3
UPDATE_BACKWARD_ERROR = 4


@dataclass
class FastEngineStats:
    """Counters of a :class:`FastEngine` (for tests, benchmarks and diagnostics)."""

    evaluations: int = 0
    updates: int = 0  # γ solves by a low-rank update
    refinements: int = 0  # iterative-refinement steps taken
    refused: int = 0  # updates refused by the accuracy guard (then solved densely)
    dense_solves: int = 0  # full LU solves at the current geometry (refusals, or too many nodes changed)
    dense_potentials: int = 0  # node potentials evaluated in full (too many nodes changed)
    max_backward_error: float = 0.0  # largest accepted η
    last_backward_error: float = 0.0
    max_capacitance_cond: float = 1.0  # largest accepted cond₁ K
    last_capacitance_cond: float = 1.0
    last_path: str = ""  # how the last γ came: "base", "update" or "dense"
    refusal_reasons: list = field(default_factory=list)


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


def _panels_touching(nodes_idx: np.ndarray, n: int) -> np.ndarray:
    """Panels k (0..n-1) with an end (node k or k+1) in ``nodes_idx``."""
    p = np.concatenate([nodes_idx - 1, nodes_idx])
    return np.unique(p[(p >= 0) & (p < n)])


class FastEngine:
    """Low-rank-update flow engine; same interface and numbers as :class:`~flutter_env.aero.engines.DenseEngine`.

    Parameters
    ----------
    config : FlutterConfig
    residual_tol : float
        Largest accepted normwise backward error η of an updated solve (a
        dense LU solve achieves about 1e-16, the update about 6e-16).
    capacitance_cond_max : float
        Refuse an update whose capacitance matrix K has a 1-norm condition
        number above this: the update amplifies rounding errors by about as
        much (measured at n = 240: γ differs from the dense solve by about
        1e-15·cond₁ K, 5e-10 at cond₁ K = 6e5).
    max_rank_fraction : float
        When more than this fraction of the n + 1 unknowns would enter an
        update (a geometry far from the undeformed one), solve by a dense
        LU instead (and φ in full).
    """

    name = "fast"

    def __init__(
        self,
        config,
        *,
        residual_tol: float = 1e-13,
        capacitance_cond_max: float = 1e4,
        max_rank_fraction: float = 0.25,
    ):
        af = config.airfoil
        self.U_inf = float(config.U_inf)
        self.alpha = float(config.alpha)
        self.fs = self.U_inf * np.exp(-1j * self.alpha)
        self.moving = np.asarray(config.moving_indices)
        nodes = np.array(af.nodes, dtype=complex)
        self.nodes = nodes
        n1 = nodes.size
        self.n = n1 - 1
        lower = np.zeros(n1, dtype=bool)
        lower[: af.leading_edge_index] = True
        self.lower_nodes = lower
        self.residual_tol = float(residual_tol)
        self.capacitance_cond_max = float(capacitance_cond_max)
        self.max_rank = max(1, int(max_rank_fraction * n1))
        # the undeformed panel system, factorised
        self.table = PanelTable(nodes)
        self.zc = collocation_points(nodes)
        self.t = panel_directions(nodes) / TWO_PI
        self.A = A = influence_matrix(nodes)
        self.lu = scipy.linalg.lu_factor(A, check_finite=False)
        self.B = np.ascontiguousarray(scipy.linalg.lu_solve(self.lu, np.eye(n1), check_finite=False))
        self.norm_inf = float(np.max(np.sum(np.abs(A), axis=1)))
        self.b, self.gamma0 = self.free_stream(self.U_inf)
        # the undeformed node potentials φ = φ_fs + Q γ
        self.approach = outward_node_normals(nodes)
        self.cut = np.where(lower, LOWER_CUT, UPPER_CUT)
        Q = np.empty((n1, n1))
        for br, sel in (("lower", lower), ("upper", ~lower)):
            pa, pb = potential_coefficients(nodes[sel], nodes, br, self.approach[sel])
            Q[sel] = nodal_from_panel(pa, pb).imag / -TWO_PI
        self.Q = np.ascontiguousarray(Q)
        self.phi_fs = np.ascontiguousarray((self.fs * nodes).real)
        # panel columns of the undeformed table, split for the kernels
        c, r = self.table.c, self.table.r
        #: (5, n): start x, y, conj(direction) x, y, length of the undeformed panels
        self.panel_base = np.ascontiguousarray(np.stack([c[0].real, c[0].imag, c[2].real, c[2].imag, r[0]]))
        self._structures: dict = {}
        self.stats = FastEngineStats()

    # -- set-up -----------------------------------------------------------------

    def free_stream(self, U_inf: float) -> tuple[np.ndarray, np.ndarray]:
        """The right-hand side b and the undeformed γ₀ = A_f⁻¹ b at free stream U_inf."""
        b = right_hand_side(self.nodes, float(U_inf), self.alpha)
        return b, scipy.linalg.lu_solve(self.lu, b, check_finite=False)

    def structure(self, changed: np.ndarray) -> Structure | None:
        """The :data:`Structure` of a changed node set (cached), or None when it
        is too large for an update."""
        changed = np.asarray(changed, dtype=np.int64)
        key = changed.tobytes()
        if key in self._structures:
            return self._structures[key]
        if len(self._structures) >= _CACHE_SIZE:
            self._structures.clear()
        st = self._build_structure(changed)
        self._structures[key] = st
        return st

    def _build_structure(self, M: np.ndarray) -> Structure | None:
        n, n1 = self.n, self.n + 1
        R = _panels_touching(M, n)
        C = np.unique(np.concatenate([R, R + 1]))
        r, c = R.size, C.size
        if r + c > self.max_rank or M.size + R.size > self.max_rank:
            return None
        out = np.ones(n, dtype=bool)
        out[R] = False
        rows_out = np.flatnonzero(out)
        m = rows_out.size
        # old normal pairs: (rows R) x (all panels), (other rows) x (panels R)
        pt = np.concatenate([np.repeat(R, n), np.repeat(rows_out, r)])
        pan = np.concatenate([np.tile(np.arange(n), r), np.tile(R, m)])
        old_a, old_b = normal_influence_pairs(self.zc[pt], self.t[pt], self.table.take(pan))
        nv1 = r * n
        B = self.B
        # potential pairs: rows M in full; the columns R at the other nodes; the at-node
        # entries (node s at the end of panel s - 1; node 0 at the end of panel n - 1) of
        # the nodes whose outward normal depends on a moved node
        cand = np.concatenate([R, R + 1])
        if np.any((R == 0) | (R == n - 1)):
            cand = np.concatenate([cand, [0, n]])  # the trailing-edge normal uses both end panels
        cand = np.unique(cand)
        moved = np.zeros(n1, dtype=bool)
        moved[M] = True
        inR = np.zeros(n, dtype=bool)
        inR[R] = True
        q = [np.repeat(M, n), np.repeat(np.flatnonzero(~moved), r)]
        k = [np.tile(np.arange(n), M.size), np.tile(R, n1 - M.size)]
        for s in cand:
            kk = s - 1 if s >= 1 else n - 1
            if not (moved[s] or inR[kk]):
                q.append(np.array([s]))
                k.append(np.array([kk]))
        q = np.concatenate(q).astype(np.int64)
        k = np.concatenate(k).astype(np.int64)
        # the pairs whose query sits on the panel's end node last, so that the others
        # (evaluated from node quantities, potential_pairs_nodal) are 0 .. P' - 1
        at = np.abs(self.nodes[q] - self.nodes[k + 1]) <= self.table.r[1][k]
        order = np.argsort(at, kind="stable")
        q, k, at = q[order], k[order], at[order]
        pcut = self.cut[q]
        pz0 = self.nodes[q].copy()
        pap0 = self.approach[q].copy()
        pold_a, pold_b = potential_pairs(pz0, self.table.take(k), pcut, pap0)
        cand_pos = {int(s): i for i, s in enumerate(cand)}
        pcand_of = np.array([cand_pos.get(int(s), -1) for s in q], dtype=np.int64)
        tab = self.table.take(k)
        (pa_, pb_, pce_), (pL_, *_mid, pcross_) = tab
        pbase = np.stack(
            [pz0.real, pz0.imag, pa_.real, pa_.imag, pb_.real, pb_.imag, pce_.real, pce_.imag, pL_, pcross_]
            + [pap0.real, pap0.imag]
        )
        r_of = {int(kk): j for j, kk in enumerate(R)}
        ppanel = np.flatnonzero(inR[k])
        # node quantities (ln|z_q - z_j|, arg(z_q - z_j)) of each pair's two ends: buffer
        # [moved query m vs node j | query j vs moved node m | fixed pairs, cached]
        mpos = {int(mm): i for i, mm in enumerate(M)}
        nM = M.size
        pnodal = np.flatnonzero(~at)
        cache_keys: dict = {}
        ia_l, ib_l = [], []
        for pidx in pnodal:
            qq = int(q[pidx])
            for end, out in ((int(k[pidx]), ia_l), (int(k[pidx]) + 1, ib_l)):
                if qq in mpos:
                    out.append(mpos[qq] * n1 + end)
                elif end in mpos:
                    out.append(nM * n1 + mpos[end] * n1 + qq)
                else:
                    key = (qq, end)
                    if key not in cache_keys:
                        cache_keys[key] = len(cache_keys)
                    out.append(2 * nM * n1 + cache_keys[key])
        node_cache = np.zeros((2, len(cache_keys)))
        for (qq, end), ci in cache_keys.items():
            dz = self.nodes[qq] - self.nodes[end]
            node_cache[0, ci] = 0.5 * np.log(max(dz.real**2 + dz.imag**2, np.finfo(float).tiny))
            node_cache[1, ci] = np.arctan2(dz.imag, dz.real)
        zc_out = self.zc[rows_out]
        t_out = self.t[rows_out]
        dz = zc_out[:, None] - self.nodes[C][None, :]
        col_cache = np.stack([0.5 * np.log(dz.real**2 + dz.imag**2), np.arctan2(dz.imag, dz.real)])
        c_moved = np.flatnonzero(moved[C])
        return Structure(
            M=M.astype(np.int64),
            R=R.astype(np.int64),
            C=C.astype(np.int64),
            ia=np.searchsorted(C, R).astype(np.int64),
            ib=np.searchsorted(C, R + 1).astype(np.int64),
            rows_out=rows_out.astype(np.int64),
            zcx_out=np.ascontiguousarray(zc_out.real),
            zcy_out=np.ascontiguousarray(zc_out.imag),
            tx_out=np.ascontiguousarray(t_out.real),
            ty_out=np.ascontiguousarray(t_out.imag),
            old_rows_a=np.ascontiguousarray(old_a[:nv1].reshape(r, n)),
            old_rows_b=np.ascontiguousarray(old_b[:nv1].reshape(r, n)),
            old_cols_a=np.ascontiguousarray(old_a[nv1:].reshape(m, r).T),
            old_cols_b=np.ascontiguousarray(old_b[nv1:].reshape(m, r).T),
            col_cache=np.ascontiguousarray(col_cache),
            C_moved=c_moved.astype(np.int64),
            C_moved_node=C[c_moved].astype(np.int64),
            B_RT=np.ascontiguousarray(B[:, R].T),
            B_out=np.ascontiguousarray(B[:, rows_out]),
            pq=q,
            pk=k,
            pcut=np.ascontiguousarray(pcut),
            pbase=np.ascontiguousarray(pbase),
            pold_a=pold_a,
            pold_b=pold_b,
            pmoved=np.flatnonzero(moved[q]).astype(np.int64),
            pcand=np.flatnonzero(pcand_of >= 0).astype(np.int64),
            pcand_of=pcand_of[pcand_of >= 0],
            ppanel=ppanel.astype(np.int64),
            ppanel_of=np.array([r_of[int(kk)] for kk in k[ppanel]], dtype=np.int64),
            pnodal=pnodal.astype(np.int64),
            pat=np.flatnonzero(at).astype(np.int64),
            pn_ia=np.array(ia_l, dtype=np.int64),
            pn_ib=np.array(ib_l, dtype=np.int64),
            node_cache=np.ascontiguousarray(node_cache),
            panel_angle=np.arctan2(-self.table.c[2].imag, self.table.c[2].real),
            cand=cand.astype(np.int64),
            cand_prev=np.where(cand == 0, n - 1, cand - 1).astype(np.int64),
            cand_next=np.where(cand == n, 0, cand).astype(np.int64),
        )

    # -- public -----------------------------------------------------------------

    def evaluate(self, nodes: np.ndarray, need_nodes: bool = True) -> FlowSample:
        nodes = np.asarray(nodes, dtype=complex)
        if nodes.shape != (self.n + 1,):
            raise ValueError(f"nodes must have shape ({self.n + 1},), got {nodes.shape}")
        self.stats.evaluations += 1
        gamma, st = self._gamma(nodes)
        index = None if need_nodes else self.moving
        phi = self._potentials(nodes, gamma, st, index)
        if need_nodes:
            return FlowSample(gamma=gamma, phi_points=phi[self.moving], phi_nodes=phi)
        return FlowSample(gamma=gamma, phi_points=phi, phi_nodes=None)

    def solve_gamma(self, nodes: np.ndarray) -> np.ndarray:
        """γ for the contour ``nodes``: an accepted update of the undeformed
        factorisation, or a dense solve."""
        return self._gamma(np.asarray(nodes, dtype=complex))[0]

    def potentials(self, nodes, gamma, index=None) -> np.ndarray:
        """φ at every node (``index`` None) or at the nodes ``index``."""
        nodes = np.asarray(nodes, dtype=complex)
        changed = np.flatnonzero(nodes != self.nodes)
        st = self.structure(changed) if changed.size else None
        if changed.size and st is None:
            return self._dense_potentials(nodes, gamma, index)
        return self._potentials(nodes, gamma, st, index)

    def dense_solve(self, nodes: np.ndarray) -> np.ndarray:
        """γ by a full LU solve of the panel system at ``nodes`` (the dense engine's)."""
        A = influence_matrix(nodes)
        b = right_hand_side(nodes, self.U_inf, self.alpha)
        self.stats.dense_solves += 1
        return scipy.linalg.solve(A, b, check_finite=False)

    # -- internals ----------------------------------------------------------------

    def _gamma(self, nodes: np.ndarray):
        changed = np.flatnonzero(nodes != self.nodes)
        stats = self.stats
        if changed.size == 0:
            stats.last_path = "base"
            return self.gamma0.copy(), None
        st = self.structure(changed)
        if st is None:
            stats.last_path = "dense"
            return self.dense_solve(nodes), None
        gamma = np.empty(self.n + 1)
        status, eta, cond = solve_update(
            nodes, st, self, self.b, self.gamma0, self.fs, self.residual_tol, self.capacitance_cond_max, gamma
        )
        if status <= UPDATE_REFINED:
            stats.updates += 1
            stats.refinements += status == UPDATE_REFINED
            stats.last_path = "update"
            stats.last_backward_error = eta
            stats.last_capacitance_cond = cond
            stats.max_backward_error = max(stats.max_backward_error, eta)
            stats.max_capacitance_cond = max(stats.max_capacitance_cond, cond)
            return gamma, st
        stats.refused += 1
        stats.refusal_reasons.append(refusal_reason(status, eta, cond))
        stats.last_path = "dense"
        return self.dense_solve(nodes), st

    def _potentials(self, nodes, gamma, st, index):
        if st is None and np.any(nodes != self.nodes):
            return self._dense_potentials(nodes, gamma, index)
        phi = self.phi_fs + self.Q @ gamma if index is None else self.phi_fs[index] + self.Q[index] @ gamma
        if st is None:
            return phi
        dphi = np.zeros(self.n + 1)
        potential_change(nodes, gamma, st, self, self.fs, dphi)
        return phi + (dphi if index is None else dphi[index])

    def _dense_potentials(self, nodes, gamma, index):
        self.stats.dense_potentials += 1
        idx = np.arange(self.n + 1) if index is None else np.asarray(index)
        return node_potentials(nodes, gamma, self.U_inf, self.alpha, idx, self.lower_nodes[idx])


def refusal_reason(status: int, eta: float, cond: float) -> str:
    if status == UPDATE_SINGULAR:
        return "singular capacitance matrix"
    if status == UPDATE_ILL_CONDITIONED:
        return f"capacitance condition {cond:.3g}"
    return f"backward error {eta:.3g}"


# -- compiled kernels ---------------------------------------------------------------
#
# The update is split into phases so that the batched stepper can do the two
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


def potential_change(nodes, gamma, st: Structure, engine: FastEngine, fs, dphi, work=None) -> None:
    """Add to ``dphi`` the change of the node potentials of ``nodes`` (changed set
    ``st.M``) from the undeformed coefficients (φ = φ_fs + Qγ + dphi)."""
    if work is None:
        work = potential_workspace(st, engine.n)
    fs = complex(fs)
    phi_fs = np.ascontiguousarray(engine.phi_fs if fs == engine.fs else (fs * engine.nodes).real)
    if not _potential_change_kernel(nodes, gamma, st, engine.panel_base, fs, phi_fs, dphi, work):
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
