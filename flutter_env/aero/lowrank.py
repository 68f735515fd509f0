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

The compiled kernels are in two modules, one per kernel family:
:mod:`.lowrank_update` (γ: the update of the panel system, its accuracy guard and
refinement) and :mod:`.lowrank_potential` (φ: the change of the node potentials).
The arrays of one changed set (``Structure``) are what the compiled
time-stepper (:mod:`flutter_env.models.quasi_steady.stepper`) runs on; this module's
:class:`FastEngine` offers the same interface as the dense engine
(``evaluate``) on top of them. The numpy implementation this replaces is kept
as the test oracle (tests/oracle/fast.py); the two agree to rounding.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .engines import FlowSample, node_potentials
from .kernels import TWO_PI
from .lowrank_potential import potential_change
from .lowrank_update import UPDATE_ILL_CONDITIONED, UPDATE_REFINED, UPDATE_SINGULAR, Structure, solve_update
from .pairs import (
    LOWER_CUT,
    UPPER_CUT,
    PanelTable,
    normal_influence_pairs,
    potential_pairs,
)
from .panel import (
    collocation_points,
    influence_matrix,
    node_potential_matrix,
    outward_node_normals,
    panel_directions,
    right_hand_side,
)

__all__ = ["FastEngine", "FastEngineStats", "Structure", "solve_update", "potential_change"]

# structures kept per set of changed nodes; a run uses one or two (the moving
# points displaced; all at rest), a few more when only some of several points move
_CACHE_SIZE = 16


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
        self.Q = node_potential_matrix(nodes, lower)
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
