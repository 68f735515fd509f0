"""The fast flow engine: the dense engine's numbers from low-rank updates.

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

The engine factorises the undeformed panel system once
(``scipy.linalg.lu_factor``, and from it the inverse B = A_f⁻¹ for O(n²)
products) and keeps the undeformed node-potential matrix. Each step it
evaluates only the changed coefficients, as lists of (point, panel) pairs
(:mod:`flutter_env.aero.pairs`: the kernels of :mod:`flutter_env.aero.kernels`
for pairs instead of grids), new minus old (the old ones from the same pair
kernels, so that an unchanged coefficient cancels exactly), and solves by the
Sherman-Morrison-Woodbury formula

    γ₁ = y - Z K⁻¹ Vᵀ y,   y = B b₁,  Z = B U,  K = I + Vᵀ Z  (|R|+|C| square).

Accuracy guard. Every updated solve is checked against the new system itself:
the normwise backward error η = ‖b₁ - A₁γ₁‖∞ / (‖A_f‖∞‖γ₁‖∞ + ‖b₁‖∞) is
computed exactly in O(n²) from the row/column structure (A₁γ = A_fγ + U(Vᵀγ)).
When η exceeds ``residual_tol`` the engine takes one step of iterative
refinement with the same update. When that does not help, or when the
capacitance matrix K is ill-conditioned (cond₁ K > ``capacitance_cond_max``:
the update would amplify rounding errors by about as much, as it does for
large displacements), the update is refused: the engine tries its second
factorisation (from an earlier rebase), and otherwise re-factorises the full
system at the current geometry ("rebase") and keeps that as the second
factorisation. It never returns a γ that failed the check. The undeformed
factorisation is always tried first, so near the undeformed shape γ is a
function of the geometry alone: a run repeats bit for bit whatever the engine
computed before. The potential update evaluates every changed coefficient
afresh and is taken relative to the undeformed airfoil; it accumulates no
error and needs no rebase.

No O(n³) work happens per step except at a rebase. Per step: O(n·(|R|+|C|))
kernel evaluations and a few O(n²) matrix-vector products (B·W, A_f·γ for
the check, Q·γ). Measured against the dense engine: docs/benchmarks.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.linalg import lapack

from flutter_env.aero.engines import FlowSample, node_potentials
from flutter_env.aero.kernels import TWO_PI, nodal_from_panel, potential_coefficients
from flutter_env.aero.panel import (
    collocation_points,
    influence_matrix,
    outward_node_normals,
    panel_directions,
    right_hand_side,
)

from .pairs import LOWER_CUT, UPPER_CUT, PanelTable, normal_influence_pairs, potential_pairs

__all__ = ["FastEngine", "FastEngineStats"]

# structures (index sets, pair lists, slices of B) kept per set of changed nodes;
# a run uses one or two (the moving points displaced; all at rest), a few more
# when only some of several points move
_CACHE_SIZE = 16


@dataclass
class FastEngineStats:
    """Counters of a :class:`FastEngine` (for tests, benchmarks and diagnostics)."""

    evaluations: int = 0
    updates: int = 0  # γ solves by a low-rank update
    refinements: int = 0  # iterative-refinement steps taken
    refused: int = 0  # updates refused by the accuracy guard
    rebases: int = 0  # re-factorisations at the current geometry (the construction not counted)
    dense_potentials: int = 0  # node potentials evaluated in full (too many nodes changed)
    max_backward_error: float = 0.0  # largest accepted η
    last_backward_error: float = 0.0
    max_capacitance_cond: float = 1.0  # largest accepted cond₁ K (LAPACK's estimate)
    last_capacitance_cond: float = 1.0
    last_path: str = ""  # how the last γ came: "base", "second" (an update of one of them) or "rebase"
    rebase_reasons: list = field(default_factory=list)


def _panels_touching(nodes_idx: np.ndarray, n: int) -> np.ndarray:
    """Panels k (0..n-1) with an end (node k or k+1) in ``nodes_idx``."""
    p = np.concatenate([nodes_idx - 1, nodes_idx])
    return np.unique(p[(p >= 0) & (p < n)])


def _backward_error(res, gamma, b, norm_inf: float) -> float:
    """η = ‖res‖∞ / (‖A‖∞‖γ‖∞ + ‖b‖∞), 0 for an exact zero solution (U∞ = 0)."""
    r = float(np.abs(res).max())
    scale = norm_inf * float(np.abs(gamma).max()) + float(np.abs(b).max())
    if scale > 0:
        return r / scale
    return 0.0 if r == 0 else np.inf


def _node_normals_at(nodes: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Outward node normals at ``index``, the arithmetic of :func:`outward_node_normals`
    (bisector of the adjacent panels' outward normals), in O(len(index))."""
    n = nodes.size - 1
    prev = np.where(index == 0, n - 1, index - 1)  # the panel before the node (TE: the last)
    nxt = np.where(index == n, 0, index)  # the panel after it (TE: the first)
    return _normals_between(nodes, prev, nxt)


def _normals_between(nodes, prev, nxt, table: PanelTable | None = None) -> np.ndarray:
    """Bisectors 1j·(e_prev + e_next)/|·| of the panels ``prev`` and ``nxt``
    (from a panel table, whose conj(e) row gives e exactly, when given)."""
    if table is None:
        a = nodes[prev + 1] - nodes[prev]
        b = nodes[nxt + 1] - nodes[nxt]
        s = 1j * (a / np.abs(a)) + 1j * (b / np.abs(b))
    else:
        ce = table.c[2]
        s = 1j * np.conj(ce[prev] + ce[nxt])  # = 1j e_prev + 1j e_next, exactly
    mag = np.abs(s)
    if (mag < 1e-12).any():  # a cusp: the reference function's own fallback
        index = np.where(nxt == 0, 0, nxt)
        return outward_node_normals(nodes)[index]
    return s / mag


class _Factorisation:
    """The panel system at one geometry (the dense engine's own matrices), factorised."""

    def __init__(self, nodes: np.ndarray, U_inf: float, alpha: float):
        self.nodes = nodes.copy()
        self.table = PanelTable(nodes)
        self.zc = collocation_points(nodes)
        self.t = panel_directions(nodes) / TWO_PI  # the normal-velocity direction of each row, / 2π
        self.A = A = influence_matrix(nodes)
        self.b = b = right_hand_side(nodes, U_inf, alpha)
        self.lu = scipy.linalg.lu_factor(A, check_finite=False)
        self.inv = scipy.linalg.lu_solve(self.lu, np.eye(nodes.size), check_finite=False)
        self.gamma = scipy.linalg.lu_solve(self.lu, b, check_finite=False)
        self.norm_inf = float(np.max(np.sum(np.abs(A), axis=1)))
        self.cache: dict = {}

    def structure(self, changed: np.ndarray, max_rank: int):
        """Index sets, pair lists and the old coefficients for a set of changed
        nodes (None: too many for an update)."""
        key = changed.tobytes()
        if key in self.cache:
            return self.cache[key]
        if len(self.cache) >= _CACHE_SIZE:  # each entry holds an (n+1) x n slice of B
            self.cache.clear()
        n = self.nodes.size - 1
        R = _panels_touching(changed, n)  # changed rows (panels)
        C = np.unique(np.concatenate([R, R + 1]))  # changed columns (their end nodes)
        r, c = R.size, C.size
        if r + c > max_rank:
            self.cache[key] = None
            return None
        out = np.ones(n, dtype=bool)
        out[R] = False
        rows_out = np.flatnonzero(out)  # rows whose collocation points stay
        m = rows_out.size
        # pairs: (collocation point of each row in R) x (every panel), then (each
        # other collocation point) x (each panel in R); the first r·n points are
        # replaced by the moved ones each step
        pt = np.concatenate([np.repeat(R, n), np.repeat(rows_out, r)])
        pan = np.concatenate([np.tile(np.arange(n), r), np.tile(R, m)])
        zp = self.zc[pt]
        tp = self.t[pt]
        old_a, old_b = normal_influence_pairs(zp, tp, self.table.take(pan))
        nv1 = r * n
        # scatter of the panel-split column changes into the columns C
        Sa = np.zeros((r, c))
        Sb = np.zeros((r, c))
        Sa[np.arange(r), np.searchsorted(C, R)] = 1.0
        Sb[np.arange(r), np.searchsorted(C, R + 1)] = 1.0
        Z = np.empty((n + 1, r + c))
        Z[:, :r] = self.inv[:, R]
        st = {
            "R": R,
            "R1": R + 1,
            "C": C,
            "r": r,
            "n": n,
            "rows_out": rows_out,
            "zp": zp,  # pair points and directions; [:nv1] change each step
            "tp": tp,
            "pan": pan,
            "nv1": nv1,
            "old_rows_a": old_a[:nv1].reshape(r, n),
            "old_rows_b": old_b[:nv1].reshape(r, n),
            "old_cols": np.concatenate([old_a[nv1:].reshape(m, r), old_b[nv1:].reshape(m, r)], axis=1),
            "S": np.concatenate([Sa, Sb]),
            "b_R": self.b[R],
            "B_R": Z[:, :r].copy(),
            "B_out": np.ascontiguousarray(self.inv[:, rows_out]),
            "Z": Z,
            "eye": np.eye(r + c),
        }
        self.cache[key] = st
        return st


class _PairSet:
    """(node, panel) pairs of the node potentials whose coefficients change, with
    their old (undeformed) coefficients and per-pair buffers of the query
    point and approach direction, patched each step where they change."""

    def __init__(self, ref: _PotentialReference, q, k, moved: np.ndarray, cand: np.ndarray):
        self.q, self.k, self.k1 = q, k, k + 1
        self.cut = ref.cut[q]
        self.z = ref.nodes[q]  # buffers
        self.ap = ref.approach[q]
        self.moved_pos = np.flatnonzero(moved[q])  # pairs whose node moves
        self.moved_node = q[self.moved_pos]
        in_cand = np.isin(q, cand)
        self.cand_pos = np.flatnonzero(in_cand)  # pairs whose node's normal may change
        self.cand_idx = np.searchsorted(cand, q[in_cand])
        self.old_a, self.old_b = potential_pairs(self.z, ref.table.take(k), self.cut, self.ap)

    def coefficients(self, nodes, table: PanelTable, ap_cand):
        self.z[self.moved_pos] = nodes[self.moved_node]
        self.ap[self.cand_pos] = ap_cand[self.cand_idx]
        return potential_pairs(self.z, table.take(self.k), self.cut, self.ap)

    def change(self, nodes, table: PanelTable, ap_cand, gamma, size: int) -> np.ndarray:
        """Σ over the pairs of (new - old) coefficients times γ, per node (length ``size``)."""
        qa, qb = self.coefficients(nodes, table, ap_cand)
        contrib = (qa - self.old_a) * gamma[self.k] + (qb - self.old_b) * gamma[self.k1]
        return np.bincount(self.q, weights=contrib, minlength=size)


class _PotentialReference:
    """The node potentials of the undeformed airfoil, φ = φ_fs + Q γ, with the
    branch of each node fixed (lower-surface nodes on w-) and the approach
    direction the outward node normal, as the dense engine evaluates them."""

    def __init__(self, nodes: np.ndarray, lower: np.ndarray, fs: complex):
        n1 = nodes.size
        self.nodes = nodes.copy()
        self.lower = lower
        self.approach = outward_node_normals(nodes)
        self.cut = np.where(lower, LOWER_CUT, UPPER_CUT)
        self.table = PanelTable(nodes)
        Q = np.empty((n1, n1))
        for br, sel in (("lower", lower), ("upper", ~lower)):
            if sel.any():
                pa, pb = potential_coefficients(nodes[sel], nodes, br, self.approach[sel])
                Q[sel] = nodal_from_panel(pa, pb).imag / -TWO_PI
        self.Q = Q
        self.phi_fs = (fs * nodes).real
        self.cache: dict = {}

    def structure(self, M: np.ndarray, max_rank: int, rows: np.ndarray | None = None):
        """The changing pairs for the moved nodes M (None: too many), all of
        them or (``rows``) those of some nodes only; and the candidate nodes
        whose normal may change."""
        key = (M.tobytes(), None if rows is None else rows.tobytes())
        if key in self.cache:
            return self.cache[key]
        if len(self.cache) >= _CACHE_SIZE:
            self.cache.clear()
        n = self.nodes.size - 1
        P = _panels_touching(M, n)
        if M.size + P.size > max_rank:
            self.cache[key] = None
            return None
        # nodes whose outward normal depends on a moved node
        cand = np.concatenate([P, P + 1])
        if np.any((P == 0) | (P == n - 1)):
            cand = np.concatenate([cand, [0, n]])  # the trailing-edge normal uses both end panels
        cand = np.unique(cand)
        moved = np.zeros(n + 1, dtype=bool)
        moved[M] = True
        inP = np.zeros(n, dtype=bool)
        inP[P] = True
        # rows M in full; the columns P at the other nodes; the at-node entries
        # (node s at the end of panel s - 1; node 0 at the end of panel n - 1) of the candidates
        q = [np.repeat(M, n), np.repeat(np.flatnonzero(~moved), P.size)]
        k = [np.tile(np.arange(n), M.size), np.tile(P, n + 1 - M.size)]
        for s in cand:
            kk = s - 1 if s >= 1 else n - 1
            if not (moved[s] or inP[kk]):
                q.append(np.array([s]))
                k.append(np.array([kk]))
        q = np.concatenate(q)
        k = np.concatenate(k)
        if rows is not None:
            sel = np.isin(q, rows)
            q, k = q[sel], k[sel]
        prev = np.where(cand == 0, n - 1, cand - 1)  # the panels on either side of each candidate
        nxt = np.where(cand == n, 0, cand)
        st = (_PairSet(self, q, k, moved, cand), prev, nxt)
        self.cache[key] = st
        return st


class FastEngine:
    """Low-rank-update flow engine; same interface and numbers as :class:`DenseEngine`.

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
        1e-15·cond₁ K, 5e-10 at cond₁ K = 6e5). Within the model's default
        displacement bound cond₁ K stays below about 2e3 (next to the trailing
        edge; about 30 at the paper's point); it passes 1e4 only for
        displacements of tens of rod lengths.
    max_rank_fraction : float
        When more than this fraction of the n + 1 unknowns would enter an
        update (a geometry far from the factorised one), solve by a fresh
        factorisation instead (and φ in full).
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
        lower = np.zeros(af.nodes.size, dtype=bool)
        lower[: af.leading_edge_index] = True
        self.lower_nodes = lower
        self.n = af.nodes.size - 1
        self.residual_tol = float(residual_tol)
        self.capacitance_cond_max = float(capacitance_cond_max)
        self.max_rank = max(1, int(max_rank_fraction * (self.n + 1)))
        base = np.array(af.nodes, dtype=complex)
        self._base = _Factorisation(base, self.U_inf, self.alpha)
        self._second: _Factorisation | None = None
        self._pot = _PotentialReference(base, lower, self.fs)
        self.stats = FastEngineStats()

    # -- public -----------------------------------------------------------------

    def evaluate(self, nodes: np.ndarray, need_nodes: bool = True) -> FlowSample:
        nodes = np.asarray(nodes, dtype=complex)
        if nodes.shape != (self.n + 1,):
            raise ValueError(f"nodes must have shape ({self.n + 1},), got {nodes.shape}")
        self.stats.evaluations += 1
        table = PanelTable(nodes)
        gamma = self.solve_gamma(nodes, table)
        if need_nodes:
            phi_nodes = self.potentials(nodes, gamma, table)
            phi_points = phi_nodes[self.moving]
        else:
            phi_nodes = None
            phi_points = self.potentials(nodes, gamma, table, self.moving)
        return FlowSample(gamma=gamma, phi_points=phi_points, phi_nodes=phi_nodes)

    def rebase(self, nodes: np.ndarray, reason: str = "requested") -> np.ndarray:
        """Factorise the full panel system at ``nodes`` (the second factorisation); return γ there."""
        self._second = _Factorisation(np.array(nodes, dtype=complex), self.U_inf, self.alpha)
        self.stats.rebases += 1
        self.stats.rebase_reasons.append(reason)
        return self._second.gamma.copy()

    # -- γ ----------------------------------------------------------------------

    def solve_gamma(self, nodes: np.ndarray, table: np.ndarray | None = None) -> np.ndarray:
        """γ for the contour ``nodes``: an accepted update of a factorisation, or a rebase."""
        if table is None:
            table = PanelTable(nodes)
        reason = "many nodes changed"
        for path, f in (("base", self._base), ("second", self._second)):
            if f is None:
                continue
            changed = np.flatnonzero(nodes != f.nodes)
            if changed.size == 0:
                self.stats.last_path = path
                return f.gamma.copy()
            st = f.structure(changed, self.max_rank)
            if st is None:
                continue
            gamma, reason = self._update(f, st, nodes, table)
            if gamma is not None:
                self.stats.updates += 1
                self.stats.last_path = path
                return gamma
            self.stats.refused += 1
        self.stats.last_path = "rebase"
        return self.rebase(nodes, reason)

    def _update(self, f: _Factorisation, st: dict, nodes: np.ndarray, table: np.ndarray):
        """The updated γ and None, or None and the reason of a refusal."""
        R, C, r, n = st["R"], st["C"], st["r"], st["n"]
        # the rows R: new collocation points and directions (from the panel table:
        # the arithmetic of collocation_points and panel_directions)
        cR = table.c[:, R]
        zcR = 0.5 * (cR[0] + cR[1])
        eR = np.conj(cR[2])
        nv1 = st["nv1"]
        zp, tp = st["zp"], st["tp"]
        zp[:nv1].reshape(r, n)[:] = zcR[:, None]
        tp[:nv1].reshape(r, n)[:] = (eR / TWO_PI)[:, None]
        Aa, Ab = normal_influence_pairs(zp, tp, table.take(st["pan"]))
        D_R = np.zeros((r, n + 1))  # new minus old rows R
        D_R[:, :-1] = Aa[:nv1].reshape(r, n) - st["old_rows_a"]
        D_R[:, 1:] += Ab[:nv1].reshape(r, n) - st["old_rows_b"]
        m = n - r
        # the columns C outside the rows R: the panel-split changes, summed into nodes
        dcols = np.concatenate([Aa[nv1:].reshape(m, r), Ab[nv1:].reshape(m, r)], axis=1)
        dcols -= st["old_cols"]
        W_out = dcols @ st["S"]
        db_R = -(eR * self.fs).imag - st["b_R"]
        # Woodbury: Z = B [E_R, W], K = I + Vᵀ Z
        Z = st["Z"]
        Z[:, r:] = st["B_out"] @ W_out
        K = np.concatenate([D_R @ Z, Z[C]])
        K += st["eye"]
        lu, piv, info = lapack.dgetrf(K)
        if info != 0:
            return None, "singular capacitance matrix"
        rcond, _ = lapack.dgecon(lu, float(np.abs(K).sum(axis=0).max()), norm="1")
        condK = 1.0 / rcond if rcond > 0 else np.inf
        if not condK <= self.capacitance_cond_max:
            return None, f"capacitance condition {condK:.3g}"
        B_R = st["B_R"]
        y = f.gamma + B_R @ db_R
        s, _ = lapack.dgetrs(lu, piv, np.concatenate([D_R @ y, y[C]]))
        gamma = y - Z @ s
        # backward error against A₁ = A_f + E_R D_R + W E_Cᵀ and b₁
        rows_out = st["rows_out"]
        b1 = f.b.copy()
        b1[R] += db_R
        res = b1 - f.A @ gamma
        res[R] -= D_R @ gamma
        res[rows_out] -= W_out @ gamma[C]
        eta = _backward_error(res, gamma, b1, f.norm_inf)
        if not eta <= self.residual_tol:
            if np.isfinite(eta):  # one step of iterative refinement
                By = f.inv @ res
                s, _ = lapack.dgetrs(lu, piv, np.concatenate([D_R @ By, By[C]]))
                gamma = gamma + (By - Z @ s)
                self.stats.refinements += 1
                res = b1 - f.A @ gamma
                res[R] -= D_R @ gamma
                res[rows_out] -= W_out @ gamma[C]
                eta = _backward_error(res, gamma, b1, f.norm_inf)
            if not eta <= self.residual_tol:
                return None, f"backward error {eta:.3g}"
        stats = self.stats
        stats.last_backward_error = eta
        stats.last_capacitance_cond = condK
        if eta > stats.max_backward_error:
            stats.max_backward_error = eta
        if condK > stats.max_capacitance_cond:
            stats.max_capacitance_cond = condK
        return gamma, None

    # -- φ ----------------------------------------------------------------------

    def potentials(self, nodes, gamma, table=None, index=None) -> np.ndarray:
        """φ at every node (``index`` None) or at the nodes ``index``: the
        undeformed coefficients plus the changed ones, new minus old."""
        ref = self._pot
        n1 = self.n + 1
        M = np.flatnonzero(nodes != ref.nodes)
        if index is None:
            phi = ref.phi_fs + ref.Q @ gamma
        else:
            phi = ref.phi_fs[index] + ref.Q[index] @ gamma
        if M.size == 0:
            return phi
        st = ref.structure(M, self.max_rank, None if index is None else index)
        if st is None:
            self.stats.dense_potentials += 1
            idx = np.arange(n1) if index is None else index
            return node_potentials(nodes, gamma, self.U_inf, self.alpha, idx, self.lower_nodes[idx])
        pairs, prev, nxt = st
        if table is None:
            table = PanelTable(nodes)
        dphi = pairs.change(nodes, table, _normals_between(nodes, prev, nxt, table), gamma, n1)
        dphi[M] += (self.fs * nodes[M]).real - ref.phi_fs[M]
        if index is None:
            return phi + dphi
        return phi + dphi[index]
