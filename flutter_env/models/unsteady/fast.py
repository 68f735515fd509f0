"""The compiled fast path of the flutter model on the unsteady flow: whole
control steps of N environments in one call, with the numbers of the dense
reference (:class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel` on
:class:`~flutter_env.aero.unsteady.UnsteadyFlow`, body-frame wake) to rounding.

The flow system. Per step the unknowns are γ and the density s₀ of the newest
wake slot; eliminating s₀ by Kelvin's theorem (s₀ = (Γ_old - c·γ)/ℓ₀,
c the circulation weights) leaves A_u γ = b_u with

    A_u = A + u cᵀ,  u = [-K₀/ℓ₀ (the tangency rows); 1/ℓ₀ (the Kutta row)],
    b_u = b + u Γ_old,

A the steady panel matrix, K₀ the newest slot's normal influence. For the
undeformed contour A_u is constant: it is inverted once (B_u). Moving points
change A in the rows R and columns C of the panels they touch (the fast
engine's :data:`~flutter_env.aero.lowrank.Structure`, whose pair kernels this
reuses), and u cᵀ in the same rows (K₀ at the moved collocation points), in
the columns C (c: the moved panels' lengths) and in the Kutta row: a
low-rank update of rank |R| + 1 + |C|, solved by Woodbury with the same
accuracy guard as the quasi-steady engine. The right-hand side changes every
step (the rigid motion's onset, the wake): y = B_u b_u is one product per
environment, and the block's products (B_u·b, B_out·W, A_u·γ for the guard,
Q·γ for the potentials) are one pass over each matrix per block of
environments (:func:`~flutter_env._dense.rows_dot`).

The wake: the explicit slots (``wake_slots``) act through precomputed
influence columns (recomputed, for the moved collocation points and nodes,
each step), the far wake through its state-space moments
(:mod:`flutter_env.aero.far_wake`), at the undeformed points as in the
reference.

The compiled step itself is :mod:`.kernel` (``advance_unsteady``); this module builds
its arrays (:class:`UnsteadyEngine`) and runs it (:class:`UnsteadyRun`). The status
codes (``STATUS_*``, :mod:`flutter_env._status`) are re-exported here.
"""

from __future__ import annotations

import math

import numpy as np

from ..._numba import BLOCK, KERNEL_FAMILIES, run_blocks
from ..._status import (
    STATUS_ADMISSIBLE,
    STATUS_BOUND,
    STATUS_COLLAPSE,
    STATUS_FALLBACK,
    STATUS_NON_FINITE,
    STATUS_OK,
    STATUS_PITCH,
    STATUS_TRANSPIRATION,
)
from ...aero.lowrank import FastEngine
from ...aero.lowrank_update import Structure
from ...aero.unsteady import Kinematics
from ...structure.section import SectionBody
from .arrays import PITCH_RANGE, UGeometry, flow_geometry
from .kernel import advance_unsteady
from .kernel_transpiration import advance_transpiration
from .transpiration import TranspirationEngine

__all__ = [
    "PITCH_RANGE",
    "STATUS_ADMISSIBLE",
    "STATUS_BOUND",
    "STATUS_COLLAPSE",
    "STATUS_FALLBACK",
    "STATUS_NON_FINITE",
    "STATUS_OK",
    "STATUS_PITCH",
    "STATUS_TRANSPIRATION",
    "UGeometry",
    "UnsteadyEngine",
    "UnsteadyRun",
    "advance_unsteady",
]

#: the unsteady structure: the fast engine's, with the Kutta row among the changed rows
UStructure = Structure


class UnsteadyEngine:
    """The precomputed arrays of one unsteady configuration (fast path).

    ``model``: an :class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel`
    (body-frame wake); its flow's wake layout, far wake and options are used.
    """

    def __init__(self, model):
        cfg = model.config
        if model.flow.config.wake != "body":
            raise ValueError("the fast path needs the body-frame wake (wake='body')")
        # (its airfoil, moving points, potential matrix and structure only). Rank up to half the
        # unknowns: two points of a segment on both surfaces change 26 rows and columns. The
        # capacitance bound is 1e8, not 1e4: a segment whose rods end at the trailing edge
        # changes the Kutta row's neighbours, and cond₁ K reaches 1.2e4 there while the
        # backward error η (checked every step, the guard that matters) stays at 1e-15.
        self.qs = qs = FastEngine(cfg, max_rank_fraction=0.5, capacitance_cond_max=1e8)
        self.geo = flow_geometry(model, qs.Q, qs.panel_base, tol=qs.residual_tol, cond_max=qs.capacitance_cond_max)
        self.n = n = self.geo.zc0.size
        B_u = self.geo.B_u
        # the structure of the moved nodes, with the Kutta row n among the changed rows
        st = displaced_structure(model, qs)
        if st is None:
            raise ValueError("the moving points change too many nodes for a low-rank update")
        R_ext = np.concatenate([st.R, [n]]).astype(np.int64)
        self.st = st._replace(
            R=R_ext,
            B_RT=np.ascontiguousarray(B_u[:, R_ext].T),
            B_out=np.ascontiguousarray(B_u[:, st.rows_out]),
        )
        self.st_qs = st  # the panel rows only, for the pair kernels


def _section_row(k_h, k_alpha, C) -> np.ndarray:
    return np.array([k_h, k_alpha, C[0, 0], C[0, 1], C[1, 0], C[1, 1]], dtype=float)


def assign_gust(run, e: int, gust) -> None:
    """Environment e's gust in a compiled run's arrays (``gust_code``, ``gust_par``,
    ``gust_samples``): a :class:`~flutter_env.aero.inflow.Gust` or None. A sampled gust's
    record longer than the others' widens every environment's buffer."""
    if gust is None:
        run.gust_code[e] = 0
        run.gust_par[e] = 0.0
        return
    run.gust_code[e] = gust.code
    run.gust_par[e] = (*gust.kernel_parameters, gust.samples.size)
    samples = gust.samples
    if samples.size > run.gust_samples.shape[1]:
        wider = np.zeros((run.N, samples.size))
        wider[:, : run.gust_samples.shape[1]] = run.gust_samples
        run.gust_samples = wider
    run.gust_samples[e] = 0.0
    run.gust_samples[e, : samples.size] = samples


def displaced_structure(model, engine: FastEngine):
    """The fast engine's structure of the nodes a displaced segment moves."""
    return engine.structure(model.segment.changed_nodes())


class UnsteadyRun:
    """The compiled path's arrays for N environments of one unsteady configuration."""

    def __init__(self, model, N: int, pitch_max: float | None = None):
        self.fidelity = model.config.fidelity
        if self.fidelity == "transpiration":
            self.engine = TranspirationEngine(model)
            self.geo, self.st, self.sq = self.engine.geo, self.engine.st, None
            self.kernel = advance_transpiration
        else:
            self.engine = UnsteadyEngine(model)
            self.geo, self.st, self.sq = self.engine.geo, self.engine.st, self.engine.st_qs
            self.kernel = advance_unsteady
        if pitch_max is not None:
            if not 0.0 < pitch_max <= PITCH_RANGE:
                raise ValueError(f"pitch_max must lie in (0, {PITCH_RANGE}] rad, got {pitch_max!r}")
            self.geo = self.geo._replace(pitch_max=float(pitch_max))
        self.N = N = int(N)
        k = model.k
        n1 = model.base_nodes.size
        NW = self.geo.wa.size
        nr = self.geo.rates.size
        self.k, self.n1 = k, n1
        self.xi = np.zeros((N, k), dtype=complex)
        self.v = np.zeros((N, k), dtype=complex)
        self.q = np.zeros((N, 2))
        self.qd = np.zeros((N, 2))
        self.qdd = np.zeros((N, 2))
        self.gamma = np.zeros((N, n1))
        self.circ = np.zeros(N)
        self.G = np.zeros((N, NW))
        self.mom = np.zeros((N, nr))
        self.phi1 = np.zeros((N, n1))
        self.phi0 = np.zeros((N, n1))
        self.nstep = np.zeros(N, dtype=np.int64)
        self.point_load = np.zeros((N, k), dtype=complex)
        self.sec_force = np.zeros((N, 2))
        self.lift = np.zeros(N)
        self.moment = np.zeros(N)
        self.phi_pts = np.zeros((N, k))
        self.dphi_pts = np.zeros((N, k))
        self.damping = np.zeros((N, k))
        self.force = np.zeros((N, k), dtype=complex)
        # the gust per environment (none: code 0; set_gust)
        self.gust_code = np.zeros(N, dtype=np.int64)
        self.gust_par = np.zeros((N, 7))
        self.gust_samples = np.zeros((N, 2))
        # each environment's section springs and damping (k_h, k_α, C_s row by row): the
        # configuration's, or another flight speed's (set_speed)
        self.sec_par = np.zeros((N, 6))
        self.sec_par[:] = _section_row(self.geo.k_h, self.geo.k_alpha, self.geo.C_s)
        self._body = (model.config, model.b, model.xi_star) if model.section else None
        self.status = np.zeros(N, dtype=np.int64)
        self.n_done = np.zeros(N, dtype=np.int64)
        self.fail = np.zeros((N, 4))
        self.stats = np.zeros((N, 3))
        self._rec = 0

    def set_speed(self, e: int, U_star: float) -> None:
        """Environment e flies at U/(b ω_α) = ``U_star``: with U∞ and the flow fixed, the section's
        springs and structural damping are those of ω_α = U∞/(b U_star) (its mass matrix is
        independent of the speed). The configuration's own U_star gives the same numbers bit
        for bit. The section's acceleration is made consistent with the new springs (from the
        last solve's section force, as a model's reset does)."""
        if self._body is None:
            raise ValueError("set_speed needs the typical section (structure='typical_section')")
        cfg, b, points = self._body
        U_star = float(U_star)
        if not (math.isfinite(U_star) and U_star > 0):
            raise ValueError(f"U_star must be a finite number > 0, got {U_star!r}")
        body = SectionBody(cfg.section, b, cfg.rho, cfg.U_inf / (b * U_star), cfg.mass, points)
        self.sec_par[e] = _section_row(body.k_h, body.k_alpha, body.C)
        self.qdd[e] = body.accel(self.q[e], self.qd[e], self.sec_force[e])

    def set_gust(self, e: int, gust) -> None:
        """Environment e's gust: a :class:`~flutter_env.aero.inflow.Gust` or None. A sampled
        gust's record longer than the others' widens every environment's buffer."""
        assign_gust(self, e, gust)

    def load(self, e: int, model) -> None:
        """Copy a dense model's state (its flow included) into environment e."""
        st, fl = model.state, model.flow.state
        self.xi[e], self.v[e] = st.xi, st.v_half
        self.q[e], self.qd[e], self.qdd[e] = st.q, st.qd, st.qdd
        # (the transpiration run keeps the right-hand side b = A_u γ instead of γ)
        self.gamma[e] = self.geo.A_u @ fl.gamma if self.fidelity == "transpiration" else fl.gamma
        self.circ[e] = fl.circulation
        self.G[e] = fl.wake_G
        if self.mom.shape[1]:
            self.mom[e] = fl.far_moments
        hist = fl.phi_hist
        self.phi1[e] = hist[0]
        self.phi0[e] = hist[1] if len(hist) > 1 else hist[0]
        self.nstep[e] = st.n if len(hist) > 1 else 0
        self.point_load[e] = st.point_load
        self.sec_force[e] = st.section_force
        self.lift[e], self.moment[e] = st.lift, st.moment
        self.phi_pts[e], self.dphi_pts[e] = st.phi_points, st.dphi_dt_points

    def store(self, e: int, model) -> None:
        """Write environment e's state into a dense model (its flow state included),
        so that the dense step continues from it (a refused update, a failure's message)."""
        st = model.state.copy()
        fl = st.flow
        n = int(self.nstep[e])
        dt = model.config.dt
        st.t, st.n = n * dt, n
        st.xi, st.v_half = self.xi[e].copy(), self.v[e].copy()
        st.q, st.qd, st.qdd = self.q[e].copy(), self.qd[e].copy(), self.qdd[e].copy()
        st.point_load = self.point_load[e].copy()
        st.section_force = self.sec_force[e].copy()
        st.lift, st.moment = float(self.lift[e]), float(self.moment[e])
        st.phi_points, st.dphi_dt_points = self.phi_pts[e].copy(), self.dphi_pts[e].copy()
        steps = n - fl.n
        fl.I_released = fl.I_released + steps * fl.G_released * self.geo.U * dt  # (nothing leaves to G_∞)
        fl.t, fl.n = n * dt, n
        # (the kinematics of the last step: the corrected rates; the body-frame wake does not read them)
        fl.kin = Kinematics(
            alpha=float(self.q[e, 1]), h=float(self.q[e, 0]), alpha_dot=float(self.qd[e, 1]), h_dot=float(self.qd[e, 0])
        )
        # (the transpiration engine's flow stays on the undeformed contour)
        fl.nodes = model.base_nodes.copy() if self.fidelity == "transpiration" else model.nodes_for(self.xi[e])
        fl.gamma = self.geo.B_u @ self.gamma[e] if self.fidelity == "transpiration" else self.gamma[e].copy()
        fl.circulation = float(self.circ[e])
        fl.wake_G = self.G[e].copy()
        if fl.far_moments is not None:
            fl.far_moments = self.mom[e].copy()
        fl.phi_hist = [self.phi1[e].copy(), self.phi0[e].copy()] if n > 0 else [self.phi1[e].copy()]
        model.set_state(st)

    def _records(self, n_sub):
        if self._rec < n_sub:
            N, k = self.N, self.k
            self.rec_lift = np.zeros((N, n_sub))
            self.rec_v = np.zeros((N, n_sub, k), dtype=complex)
            self.rec_xi = np.zeros((N, n_sub, k), dtype=complex)
            self.rec_q = np.zeros((N, n_sub, 2))
            self.rec_qd = np.zeros((N, n_sub, 2))
            self.rec_phi = np.zeros((N, n_sub, k))
            self.rec_dphi = np.zeros((N, n_sub, k))
            self._rec = n_sub

    def run(self, n_sub: int, active: np.ndarray) -> None:
        self._records(n_sub)
        head = (self.geo, self.st) if self.sq is None else (self.geo, self.st, self.sq)
        run_blocks(
            self.kernel,
            (self.N + BLOCK - 1) // BLOCK,
            *head,
            int(n_sub),
            active,
            self.xi,
            self.v,
            self.q,
            self.qd,
            self.qdd,
            self.gamma,
            self.circ,
            self.G,
            self.mom,
            self.phi1,
            self.phi0,
            self.nstep,
            self.point_load,
            self.sec_force,
            self.lift,
            self.moment,
            self.phi_pts,
            self.dphi_pts,
            self.damping,
            self.force,
            self.gust_code,
            self.gust_par,
            self.gust_samples,
            self.sec_par,
            self.rec_lift,
            self.rec_v,
            self.rec_xi,
            self.rec_q,
            self.rec_qd,
            self.rec_phi,
            self.rec_dphi,
            self.status,
            self.n_done,
            self.fail,
            self.stats,
        )


# (a family's first call says so when it compiles: _numba.compile_notice)
KERNEL_FAMILIES[advance_unsteady] = "unsteady model"
KERNEL_FAMILIES[advance_transpiration] = "unsteady model, transpiration"
