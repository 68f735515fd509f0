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
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
import scipy.linalg

from ..._dense import copy1, row_dot, rows_dot
from ..._elementary import atan2, log
from ..._numba import BLOCK, jit, jit_helper, run_blocks
from ..._status import (
    STATUS_FALLBACK,
    STATUS_NON_FINITE,
    STATUS_OK,
    STATUS_PITCH,
)
from ...aero.inflow import onset_at, translation_velocity
from ...aero.kernels import TWO_PI
from ...aero.lowrank import (
    FastEngine,
    Structure,
    _apply_update,
    backward_error,
    capacitance_factor,
    panel_columns,
    paper_constant_real,
    potential_pair_change,
    scatter_potential_change,
    update_matrices,
)
from ...aero.panel import collocation_points, influence_matrix, panel_directions
from ...aero.unsteady import Kinematics
from ...aero.wake import panel_potential, panel_velocity
from ...structure.kernels import point_checks, set_nodes

__all__ = ["UnsteadyEngine", "UnsteadyRun", "advance_unsteady"]

#: |α - α0| (rad) beyond which the model stops a run: its wake and loads are linearised
#: about the body frame (UnsteadyFlutterModel._check); an env may stop earlier (pitch_max).
PITCH_RANGE = 0.5

UGeometry = namedtuple(
    "UGeometry",
    [
        "base",  # (n1,) undeformed nodes
        "zc0",  # (n,) collocation points
        "e0",  # (n,) panel directions
        "c0",  # (n1,) circulation weights
        "moving",
        "half_width",
        "lo",
        "hi",
        "rest",
        "bound",
        "U",
        "rho",
        "p_inf",
        "p_in",
        "dt",
        "ell0",  # slot length U∞Δt
        "z_ref",  # the pitch axis
        "z_src",  # the interior source
        "R_src",
        "u0",  # (n1,) u of the undeformed contour
        "A_u",  # (n1, n1)
        "B_u",  # (n1, n1)
        "Q",  # (n1, n1) node-potential matrix (paper constant included; the gauge is removed per step)
        "norm_inf",
        "panel_base",
        "Kw",  # (n, N) normal influence of the slots per unit circulation (undeformed collocation points)
        "Pw",  # (n1, N) their potential at the undeformed nodes per unit circulation
        "wa",  # (N,) slot start
        "wb",  # (N,) slot end
        "rates",  # (r,) far-wake rates (empty: no far wake)
        "Cn",  # (n, r)
        "Cp",  # (n1, r)
        "mass",
        "E",
        "pretension",
        "paper_load",  # bool: the paper's sign of the point's pressure
        "section",  # bool
        "M_s",  # (2, 2)
        "Minv_s",  # (2, 2)
        "C_s",  # (2, 2)
        "k_h",
        "k_alpha",
        "beta",
        "freeplay",
        "alpha0",
        "pitch_max",  # |α - α0| beyond which a run stops (STATUS_PITCH)
        "tol",
        "cond_max",
    ],
)

#: the unsteady structure: the fast engine's, with the Kutta row among the changed rows
UStructure = Structure


class UnsteadyEngine:
    """The precomputed arrays of one unsteady configuration (fast path).

    ``model``: an :class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel`
    (body-frame wake); its flow's wake layout, far wake and options are used.
    """

    def __init__(self, model):
        cfg = model.config
        flow = model.flow
        if flow.config.wake != "body":
            raise ValueError("the fast path needs the body-frame wake (wake='body')")
        z = model.base_nodes
        n1 = z.size
        n = n1 - 1
        self.n = n
        # (its airfoil, moving points, potential matrix and structure only). Rank up to half the
        # unknowns: two points of a segment on both surfaces change 26 rows and columns. The
        # capacitance bound is 1e8, not 1e4: a segment whose rods end at the trailing edge
        # changes the Kutta row's neighbours, and cond₁ K reaches 1.2e4 there while the
        # backward error η (checked every step, the guard that matters) stays at 1e-15.
        self.qs = qs = FastEngine(cfg, max_rank_fraction=0.5, capacitance_cond_max=1e8)
        zc = collocation_points(z)
        e = panel_directions(z)
        L = np.abs(np.diff(z))
        c0 = np.zeros(n1)
        c0[:-1] += 0.5 * L
        c0[1:] += 0.5 * L
        h = flow.h
        A_w, B_w = flow._wake_A, flow._wake_B
        Kw = (e[:, None] * panel_velocity(zc[:, None], A_w, B_w)).imag / h  # per unit circulation
        Pw = panel_potential(z[:, None], A_w, B_w) / h
        K0 = Kw[:, 0] * h  # per unit density
        u0 = np.concatenate([-K0 / h, [1.0 / h]])
        A = influence_matrix(z)
        A_u = A + np.outer(u0, c0)
        B_u = scipy.linalg.inv(A_u, check_finite=False)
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
        far = flow.far
        if far is not None:
            rates, Cn, Cp = far.rates, far.coefficients["normal"], far.coefficients["potential"]
        else:
            rates, Cn, Cp = np.zeros(0), np.zeros((n, 0)), np.zeros((n1, 0))
        sec_on = model.section
        if sec_on:
            body = model.body
            sec = body.params
            M_s, C_s = body.M, body.C
            k_h, k_alpha = body.k_h, body.k_alpha
            beta, freeplay, alpha0 = sec.beta_alpha, sec.freeplay, sec.alpha0
        else:
            M_s = np.eye(2)
            C_s = np.zeros((2, 2))
            k_h = k_alpha = beta = freeplay = alpha0 = 0.0
        self.geo = UGeometry(
            base=z.copy(),
            zc0=zc,
            e0=e,
            c0=c0,
            moving=model.moving.astype(np.int64),
            half_width=int(cfg.half_width),
            lo=model.segment.lo.copy(),
            hi=model.segment.hi.copy(),
            rest=np.ascontiguousarray(model.segment.rest, dtype=float),
            bound=np.asarray(model.segment.bound, dtype=float).copy(),
            U=float(flow.config.U_inf),
            rho=float(cfg.rho),
            p_inf=float(cfg.p_inf),
            p_in=float(model.p_in),
            dt=float(cfg.dt),
            ell0=float(h),
            z_ref=complex(flow.z_ref),
            z_src=complex(flow.z_src),
            R_src=float(flow.R_src),
            u0=u0,
            A_u=np.ascontiguousarray(A_u),
            B_u=np.ascontiguousarray(B_u),
            Q=qs.Q,
            norm_inf=float(np.max(np.sum(np.abs(A_u), axis=1))),
            panel_base=qs.panel_base,
            Kw=np.ascontiguousarray(Kw),
            Pw=np.ascontiguousarray(Pw),
            wa=A_w.copy(),
            wb=B_w.copy(),
            rates=np.ascontiguousarray(rates),
            Cn=np.ascontiguousarray(Cn),
            Cp=np.ascontiguousarray(Cp),
            mass=float(cfg.mass),
            E=float(cfg.E),
            pretension=float(cfg.pretension),
            paper_load=cfg.pressure == "paper",
            section=bool(sec_on),
            M_s=np.ascontiguousarray(M_s),
            Minv_s=np.ascontiguousarray(np.linalg.inv(M_s)),
            C_s=np.ascontiguousarray(C_s),
            k_h=float(k_h),
            k_alpha=float(k_alpha),
            beta=float(beta),
            freeplay=float(freeplay),
            alpha0=float(alpha0),
            pitch_max=PITCH_RANGE,
            tol=float(qs.residual_tol),
            cond_max=float(qs.capacitance_cond_max),
        )


def displaced_structure(model, engine: FastEngine):
    """The fast engine's structure of the nodes a displaced segment moves."""
    return engine.structure(model.segment.changed_nodes())


# -- compiled kernels ---------------------------------------------------------------------


@jit_helper
def _slot_velocity(zx, zy, ax, ay, bx, by):
    """Conjugate velocity at z of a unit-density uniform vortex panel a→b:
    (i/2π)(1/e) ln((z - a)/(z - b)) (principal log)."""
    dx, dy = bx - ax, by - ay
    L = np.sqrt(dx * dx + dy * dy)
    ex, ey = dx / L, dy / L
    pax, pay = zx - ax, zy - ay
    pbx, pby = zx - bx, zy - by
    lre = 0.5 * log((pax * pax + pay * pay) / (pbx * pbx + pby * pby))
    lim = atan2(pay, pax) - atan2(pby, pbx)
    lim = lim - TWO_PI if lim > np.pi else lim
    lim = lim + TWO_PI if lim <= -np.pi else lim
    # (i/2π) λ / e = (i/2π) λ conj(e)
    wre = lre * ex + lim * ey
    wim = lim * ex - lre * ey
    return complex(-wim / TWO_PI, wre / TWO_PI)


@jit_helper
def _angle_0_2pi(y, x):
    th = atan2(y, x)
    return th + TWO_PI if th <= 0.0 else th


@jit_helper
def _slot_potential(zx, zy, ax, ay, bx, by):
    """φ at z of a unit-density uniform panel a→b, arg on (0, 2π]:
    -(1/2π) Im[(F(z - a) - F(z - b))/e], F(q) = q ln q - q."""
    dx, dy = bx - ax, by - ay
    L = np.sqrt(dx * dx + dy * dy)
    ex, ey = dx / L, dy / L
    qax, qay = zx - ax, zy - ay
    qbx, qby = zx - bx, zy - by
    la = 0.5 * log(max(qax * qax + qay * qay, 2.2250738585072014e-308))
    ta = _angle_0_2pi(qay, qax)
    lb = 0.5 * log(max(qbx * qbx + qby * qby, 2.2250738585072014e-308))
    tb = _angle_0_2pi(qby, qbx)
    # F(q) = q (ln|q| + iθ) - q
    fa_re = qax * la - qay * ta - qax
    fa_im = qax * ta + qay * la - qay
    fb_re = qbx * lb - qby * tb - qbx
    fb_im = qbx * tb + qby * lb - qby
    dre, dim = fa_re - fb_re, fa_im - fb_im
    # Im(d / e) = Im(d conj e) = dim ex - dre ey
    return -(dim * ex - dre * ey) / TWO_PI


@jit_helper
def _restoring(g, a):
    """k_α F(α) (section.pitch_restoring_function: freeplay gap then cubic)."""
    s = a - g.alpha0
    dlt = g.freeplay
    d = 0.0
    if s > dlt:
        d = s - dlt
    elif s < -dlt:
        d = s + dlt
    return g.k_alpha * (d + g.beta * d * d * d)


@jit_helper
def _section_accel(g, q, qd, F, out):
    r0 = F[0] - (g.C_s[0, 0] * qd[0] + g.C_s[0, 1] * qd[1]) - g.k_h * q[0]
    r1 = F[1] - (g.C_s[1, 0] * qd[0] + g.C_s[1, 1] * qd[1]) - _restoring(g, q[1])
    out[0] = g.Minv_s[0, 0] * r0 + g.Minv_s[0, 1] * r1
    out[1] = g.Minv_s[1, 0] * r0 + g.Minv_s[1, 1] * r1


@jit_helper
def _rod_force(g, xi, out):
    for p in range(g.moving.size):
        x = xi[p]
        F = 0.0 + 0.0j
        for j in range(2):
            zj = g.lo[p] if j == 0 else g.hi[p]
            d = zj - x
            r = abs(d)
            F += (g.E * (r / g.rest[p, j] - 1.0) + g.pretension) * d / r
        out[p] = F


@jit_helper
def _node_velocities(g, v, out):
    out[:] = 0.0
    i = g.half_width
    for p in range(g.moving.size):
        d = g.moving[p]
        out[d] = v[p]
        for s in range(1, i):
            f = s / i
            out[d - i + s] = v[p] * f
            out[d + s] = v[p] * (1.0 - f)


@jit_helper
def _source_strength(R, nodes, vz):
    """Q = Σ over the moved panels of Re(conj(v_mid)·i dz): the flux the deforming wall
    pushes out (the interior source's strength; the other panels do not move)."""
    Qs = 0.0
    for j in range(R.size):
        kk = R[j]
        vm = 0.5 * (vz[kk] + vz[kk + 1])
        Qs += (np.conj(vm) * (1j * (nodes[kk + 1] - nodes[kk]))).real
    return Qs


@jit_helper
def _shift_wake(g, G, mom, G_new, m_new):
    """The wake one step on: every slot's circulation one slot down (slot 0 empty), what
    leaves the last slot into the far wake's moments (BodyWakeLayout.shift, FarWake.advance)."""
    NW = G.size
    leaving = G[NW - 1]
    for w in range(NW - 1, 0, -1):
        G_new[w] = G[w - 1]
    G_new[0] = 0.0
    for i in range(g.rates.size):
        m_new[i] = g.rates[i] * mom[i] + leaving


@jit
def advance_unsteady(
    blk_lo,
    blk_hi,
    g,
    st,
    sq,
    n_sub,
    active,
    xi,
    v,
    q,
    qd,
    qdd,
    gamma,
    circ,
    G,
    mom,
    phi1,
    phi0,
    nstep,
    point_load,
    sec_force,
    lift,
    moment,
    phi_pts,
    dphi_pts,
    damping,
    force,
    rec_lift,
    rec_v,
    rec_xi,
    rec_q,
    rec_qd,
    rec_phi,
    rec_dphi,
    status,
    n_done,
    fail,
    stats,
):
    """Advance the ``active`` environments by up to ``n_sub`` substeps in place
    (the step of UnsteadyFlutterModel.step, module docstring). Per environment:
    the points ξ, v_{n-1/2}; the section q, q̇, q̈; γ, Γ_b; the explicit slots'
    circulations G and the far wake's moments; φ at the nodes at t_n and
    t_{n-1} (BDF2); the step index; the loads of the last solve. Records per
    substep: lift, v, ξ, q. ``fail`` (N, 4): the failing state's t, point,
    value, pitch; ``stats`` (N, 3): largest η, cond₁ K, refinements."""
    N = xi.shape[0]
    n1 = g.base.size
    n = n1 - 1
    k = g.moving.size
    R, C = st.R, st.C
    r = R.size  # the panel rows R and the Kutta row
    rp = r - 1
    c = C.size
    m = st.rows_out.size
    P = st.pq.size
    NW = G.shape[1]
    nr = g.rates.size
    pr = r + c
    dt = g.dt
    big = max(n, m)
    for blk in range(blk_lo, blk_hi):
        e0 = blk * BLOCK
        e1 = min(N, e0 + BLOCK)
        nb = e1 - e0
        nodes = np.empty((nb, n1), dtype=np.complex128)
        cols = np.empty((nb, 5, n))
        D_R = np.empty((nb, r, n1))
        WT = np.empty((nb * c, m))
        dbr = np.zeros(r)  # (the Kutta row too: backward_error reads r entries)
        ZW = np.empty((n1, nb * c))
        Bb = np.empty((nb, n1))
        Yb = np.empty((n1, nb))
        Zs = np.empty((nb, pr, n1))
        K = np.empty((pr, pr))
        Kinv = np.empty((nb, pr, pr))
        vv = np.empty(pr)
        ww = np.empty(pr)
        Gam = np.empty((nb, n1))
        AG = np.empty((n1, nb))
        QG = np.empty((n1, nb))
        Ag = np.empty(n1)
        res = np.empty(n1)
        tmp = np.empty(n1)
        tmp2 = np.empty(n1)
        ta = np.empty(big)
        tb = np.empty(big)
        rowtab = np.empty((2, n1))
        coltab = np.empty((2, m, c))
        dphi = np.empty(n1)
        zero_n1 = np.zeros(n1)
        ap_cand = np.empty(sq.cand.size, dtype=np.complex128)
        args = sq.pbase.copy()
        qa = np.empty(P)
        qb = np.empty(P)
        arg_e = np.empty(n)
        nbuf = np.empty((2, 2 * sq.M.size * n1 + sq.node_cache.shape[1]))
        nwork = np.empty((5, sq.pnodal.size))
        c_new = np.empty((nb, n1))
        u_R = np.empty((nb, rp))
        Kw_R = np.empty((nb, rp, NW))
        vz = np.empty((nb, n1), dtype=np.complex128)
        xi_new = np.empty((nb, k), dtype=np.complex128)
        v_new = np.empty((nb, k), dtype=np.complex128)
        q_new = np.empty((nb, 2))
        qd_half = np.empty((nb, 2))
        qd_pred = np.empty((nb, 2))
        Fp = np.empty(k, dtype=np.complex128)
        Frod = np.empty(k, dtype=np.complex128)
        Fact = np.empty((nb, k), dtype=np.complex128)  # the actuator's force on each point at t_{n+1}
        phi = np.empty(n1)
        dph = np.empty(n1)
        pan_p = np.empty(n)
        pan_u2 = np.empty(n)
        G_new = np.empty(NW)
        m_new = np.empty(nr)
        accel = np.empty(2)
        Fsec = np.empty(2)
        run = np.zeros(nb, dtype=np.bool_)
        for b in range(nb):
            e = e0 + b
            run[b] = active[e]
            status[e] = STATUS_OK
            n_done[e] = 0
        for s in range(n_sub):
            any_run = False
            # -- phase A: mechanics predictor, the new contour, matrices and right-hand side
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                any_run = True
                _rod_force(g, xi[e], Frod)
                alpha = q[e, 1]
                for p in range(k):
                    F = Frod[p] + point_load[e, p] + force[e, p]
                    if g.section:
                        rr = xi[e, p] - g.z_ref
                        acc = (
                            -1j * qdd[e, 0] * np.exp(1j * alpha)
                            - (1j * qdd[e, 1] + qd[e, 1] ** 2) * rr
                            - 2j * qd[e, 1] * v[e, p]
                        )
                        F = F - g.mass * acc
                    Fp[p] = F
                    cp = damping[e, p]
                    if nstep[e] == 0:
                        v_new[b, p] = v[e, p] + 0.5 * dt * (F - cp * v[e, p]) / g.mass
                    else:
                        hh = 0.5 * dt * cp / g.mass
                        v_new[b, p] = (v[e, p] * (1.0 - hh) + dt * F / g.mass) / (1.0 + hh)
                    xi_new[b, p] = xi[e, p] + dt * v_new[b, p]
                if g.section:
                    for j in range(2):
                        qd_half[b, j] = qd[e, j] + 0.5 * dt * qdd[e, j]
                        q_new[b, j] = q[e, j] + dt * qd_half[b, j]
                        qd_pred[b, j] = qd_half[b, j] + 0.5 * dt * qdd[e, j]
                else:
                    for j in range(2):
                        qd_half[b, j] = qd[e, j]
                        q_new[b, j] = q[e, j]
                        qd_pred[b, j] = qd[e, j]
                # the points' predicted velocity at t_{n+1} (the wall's)
                for p in range(k):
                    a_pt = (Fp[p] - damping[e, p] * v_new[b, p]) / g.mass
                    Fp[p] = v_new[b, p] + 0.5 * dt * a_pt
                    Fact[b, p] = force[e, p] - damping[e, p] * Fp[p]
                _node_velocities(g, Fp, vz[b])
                copy1(nodes[b], g.base)
                set_nodes(g, xi_new[b], nodes[b])
                same = True
                for j in range(st.M.size):
                    if nodes[b, st.M[j]] == g.base[st.M[j]]:
                        same = False
                if not same:
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                nd = nodes[b]
                cb = cols[b]
                pb = g.panel_base
                panel_columns(nd, sq.R, pb[0], pb[1], pb[2], pb[3], pb[4], cb[0], cb[1], cb[2], cb[3], cb[4])
                WTb = WT[b * c : (b + 1) * c]
                update_matrices(
                    nd, sq, cb[0], cb[1], cb[2], cb[3], cb[4], 0.0j, zero_n1, D_R[b], WTb, dbr, ta, tb, rowtab, coltab
                )
                # the circulation weights of the new contour (those of the nodes C change)
                cn = c_new[b]
                copy1(cn, g.c0)
                Lb = cb[4]
                for j in range(c):
                    i = C[j]
                    acc = 0.5 * Lb[i] if i < n else 0.0
                    if i > 0:
                        acc += 0.5 * Lb[i - 1]
                    cn[i] = acc
                # the moved collocation points: slot influences, u
                for j in range(rp):
                    kk = st.R[j]
                    zc = 0.5 * (nd[kk] + nd[kk + 1])
                    ee = complex(cb[2][kk], -cb[3][kk])
                    for w in range(NW):
                        V = _slot_velocity(zc.real, zc.imag, g.wa[w].real, g.wa[w].imag, g.wb[w].real, g.wb[w].imag)
                        Kw_R[b, j, w] = (ee * V).imag / g.ell0
                    u_R[b, j] = -Kw_R[b, j, 0]  # -K0/ℓ0 with K0 = Kw·ℓ0
                # D_R of A_u: the panel rows, then the Kutta row
                for j in range(rp):
                    kk = st.R[j]
                    Dj = D_R[b, j]
                    for i in range(n1):
                        Dj[i] += u_R[b, j] * cn[i] - g.u0[kk] * g.c0[i]
                Dk = D_R[b, rp]
                for i in range(n1):
                    Dk[i] = (cn[i] - g.c0[i]) / g.ell0
                for j in range(c):
                    dc = cn[C[j]] - g.c0[C[j]]
                    wr = WTb[j]
                    for l in range(m):
                        wr[l] += g.u0[st.rows_out[l]] * dc
                # the wake: shift the slots, the far moments
                _shift_wake(g, G[e], mom[e], G_new, m_new)
                # the source of a deforming body
                Qs = _source_strength(sq.R, nd, vz[b])
                # the right-hand side b_u
                rhs = Bb[b]
                a_new = q_new[b, 1]
                rot = np.exp(1j * a_new)
                onset0 = translation_velocity(g.U, rot, qd_pred[b, 0])
                slot = 0
                for l in range(n):
                    moved = slot < rp and st.R[slot] == l
                    if moved:
                        zc = 0.5 * (nd[l] + nd[l + 1])
                        ee = complex(cb[2][l], -cb[3][l])
                        vm = 0.5 * (vz[b, l] + vz[b, l + 1])
                    else:
                        zc = g.zc0[l]
                        ee = g.e0[l]
                        vm = 0.0j
                    W = onset_at(onset0, qd_pred[b, 1], zc, g.z_ref) - vm
                    if Qs != 0.0:
                        W = W + (Qs / TWO_PI) / np.conj(zc - g.z_src)
                    val = -(ee * np.conj(W)).imag
                    acc = 0.0
                    if moved:
                        for w in range(1, NW):
                            acc += Kw_R[b, slot, w] * G_new[w]
                        uu = u_R[b, slot]
                        slot += 1
                    else:
                        for w in range(1, NW):
                            acc += g.Kw[l, w] * G_new[w]
                        uu = g.u0[l]
                    for i in range(nr):
                        acc += g.Cn[l, i] * m_new[i]
                    rhs[l] = val - acc + uu * circ[e]
                rhs[n] = circ[e] / g.ell0
            if not any_run:
                break
            # -- phase B: the block's products with B_out and B_u
            rows_dot(st.B_out, WT, ZW)
            rows_dot(g.B_u, Bb, Yb)
            # -- phase C: capacitance and γ
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                cond = capacitance_factor(st, D_R[b], ZW, b * c, Zs[b], K, Kinv[b])
                if not (cond <= g.cond_max):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                if cond > stats[e, 1]:
                    stats[e, 1] = cond
                for i in range(n1):
                    tmp[i] = Yb[i, b]
                _apply_update(st, D_R[b], Zs[b], Kinv[b], tmp, vv, ww, Gam[b])
            # -- phase D: A_u·γ (the guard) and Q·γ (the potentials)
            rows_dot(g.A_u, Gam, AG)
            rows_dot(g.Q, Gam, QG)
            # -- phase E
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                gm = Gam[b]
                WTb = WT[b * c : (b + 1) * c]
                for i in range(n1):
                    Ag[i] = AG[i, b]
                dbr[:] = 0.0
                eta = backward_error(st, Bb[b], dbr, D_R[b], WTb, gm, Ag, g.norm_inf, res)
                if not (eta <= g.tol) and np.isfinite(eta):
                    for i in range(n1):
                        tmp[i] = row_dot(g.B_u[i], res)
                    _apply_update(st, D_R[b], Zs[b], Kinv[b], tmp, vv, ww, tmp2)
                    for i in range(n1):
                        gm[i] += tmp2[i]
                    for i in range(n1):
                        Ag[i] = row_dot(g.A_u[i], gm)
                    eta = backward_error(st, Bb[b], dbr, D_R[b], WTb, gm, Ag, g.norm_inf, res)
                    stats[e, 2] += 1.0
                if not (eta <= g.tol):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                if eta > stats[e, 0]:
                    stats[e, 0] = eta
                nd = nodes[b]
                cb = cols[b]
                # Γ, the newest slot
                cn = c_new[b]
                Gb = row_dot(cn, gm)
                _shift_wake(g, G[e], mom[e], G_new, m_new)
                G_new[0] = circ[e] - Gb
                # the node potentials (body sheet, infinity gauge)
                if not potential_pair_change(
                    nd, gm, sq, cb[0], cb[1], cb[2], cb[3], cb[4], ap_cand, args, qa, qb, arg_e, nbuf, nwork
                ):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                dphi[:] = 0.0
                scatter_potential_change(nd, gm, sq, qa, qb, 0.0j, zero_n1, dphi)
                shift = paper_constant_real(nd, gm)
                a_new = q_new[b, 1]
                h_new = q_new[b, 0]
                rot = np.exp(-1j * a_new)
                gw = 0.0
                for w in range(NW):
                    gw += G_new[w]
                if nr > 0:
                    gw += m_new[0]
                Qs = _source_strength(sq.R, nd, vz[b])
                Mm = st.M
                for i in range(n1):
                    val = QG[i, b] + dphi[i] - shift
                    moved_node = False
                    for j in range(Mm.size):
                        if Mm[j] == i:
                            moved_node = True
                    if moved_node:
                        zi = nd[i]
                        for w in range(NW):
                            val += (
                                G_new[w]
                                * _slot_potential(
                                    zi.real, zi.imag, g.wa[w].real, g.wa[w].imag, g.wb[w].real, g.wb[w].imag
                                )
                                / g.ell0
                            )
                    else:
                        for w in range(NW):
                            val += g.Pw[i, w] * G_new[w]
                    for j in range(nr):
                        val += g.Cp[i, j] * m_new[j]
                    if Qs != 0.0:
                        val += (Qs / TWO_PI) * np.log(abs(nd[i] - g.z_src) / g.R_src)
                    Z = g.z_ref - 1j * h_new + (nd[i] - g.z_ref) * rot
                    val += g.U * Z.real
                    val += (Gb + gw) * a_new / TWO_PI
                    phi[i] = val
                # BDF2 (backward Euler on the first step)
                if nstep[e] >= 1:
                    for i in range(n1):
                        dph[i] = (3.0 * phi[i] - 4.0 * phi1[e, i] + phi0[e, i]) / (2.0 * dt)
                else:
                    for i in range(n1):
                        dph[i] = (phi[i] - phi1[e, i]) / dt
                # the pressure at the panel midpoints and the loads
                Fx = 0.0 + 0.0j
                Mom = 0.0
                adot = qd_pred[b, 1]
                hdot = qd_pred[b, 0]
                for kk in range(n):
                    dvec = nd[kk + 1] - nd[kk]
                    Lk = abs(dvec)
                    ek = dvec / Lk
                    no = 1j * ek
                    mid = 0.5 * (nd[kk] + nd[kk + 1])
                    Vm = (-1j * hdot - 1j * adot * (mid - g.z_ref) * rot) + 0.5 * (vz[b, kk] + vz[b, kk + 1]) * rot
                    ut = (phi[kk + 1] - phi[kk]) / Lk
                    Vn = (np.conj(Vm) * (no * rot)).real
                    u = (ut * ek + Vn * no) * rot
                    u2 = u.real * u.real + u.imag * u.imag
                    dfix = 0.5 * (dph[kk] + dph[kk + 1]) - (np.conj(Vm) * u).real
                    pk = g.p_inf + g.rho * (0.5 * g.U * g.U - 0.5 * u2 - dfix)
                    pan_p[kk] = pk
                    pan_u2[kk] = u2
                    fk = -pk * no * Lk
                    Fx += fk
                    Mom += -(np.conj(mid - g.z_ref) * fk).imag
                F_in = Fx * rot
                # the points' loads (p - p_in) n_in ℓ
                for p in range(k):
                    d = g.moving[p]
                    aa = nd[d] - nd[d - 1]
                    bb = nd[d + 1] - nd[d]
                    la, lb = abs(aa), abs(bb)
                    sv = -1j * (aa / la + bb / lb)
                    n_in = sv / abs(sv)
                    ell = 0.5 * (la + lb)
                    wa_, wb_ = la / (la + lb), lb / (la + lb)
                    if g.paper_load:
                        u2p = wa_ * pan_u2[d - 1] + wb_ * pan_u2[d]
                        pp = g.rho * (0.5 * u2p - dph[d] + 0.5 * g.U * g.U + g.p_inf / g.rho)
                    else:
                        pp = wa_ * pan_p[d - 1] + wb_ * pan_p[d]
                    Fp[p] = (pp - g.p_in) * n_in * ell
                # the section's generalised forces
                if g.section:
                    Fs = F_in
                    Ms = Mom
                    for p in range(k):
                        fpi = Fp[p] * rot
                        Fs -= fpi
                        Ms -= -(np.conj((xi_new[b, p] - g.z_ref) * rot) * fpi).imag
                        for j in range(2):
                            zj = g.lo[p] if j == 0 else g.hi[p]
                            dvec = zj - xi_new[b, p]
                            rr_ = abs(dvec)
                            T = (g.E * (rr_ / g.rest[p, j] - 1.0) + g.pretension) * dvec / rr_
                            Rr = -T * rot
                            Fs += Rr
                            Ms += -(np.conj((zj - g.z_ref) * rot) * Rr).imag
                        # the actuator's reaction, on its line of action through the point
                        Ra = -Fact[b, p] * rot
                        Fs += Ra
                        Ms += -(np.conj((xi_new[b, p] - g.z_ref) * rot) * Ra).imag
                    Fsec[0] = -Fs.imag
                    Fsec[1] = Ms
                else:
                    Fsec[0] = 0.0
                    Fsec[1] = 0.0
                # the checks (UnsteadyFlutterModel._check)
                code = STATUS_OK
                fp = 0
                fval = 0.0
                finite = True
                for p in range(k):
                    if not (np.isfinite(xi_new[b, p].real) and np.isfinite(xi_new[b, p].imag)):
                        finite = False
                    if not (np.isfinite(v_new[b, p].real) and np.isfinite(v_new[b, p].imag)):
                        finite = False
                for j in range(2):
                    if not np.isfinite(q_new[b, j]):
                        finite = False
                if not finite:
                    code = STATUS_NON_FINITE
                if code == STATUS_OK:
                    code, fp, fval = point_checks(g, xi_new[b])
                if code == STATUS_OK and g.section and abs(q_new[b, 1] - g.alpha0) > g.pitch_max:
                    code = STATUS_PITCH
                    fval = abs(q_new[b, 1] - g.alpha0)
                if code != STATUS_OK:
                    status[e] = code
                    fail[e, 0] = (nstep[e] + 1) * dt
                    fail[e, 1] = fp
                    fail[e, 2] = fval
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                # commit: the section's corrector, then the state
                if g.section:
                    lhs00 = 2.0 * g.M_s[0, 0] / dt + g.C_s[0, 0]
                    lhs01 = 2.0 * g.M_s[0, 1] / dt + g.C_s[0, 1]
                    lhs10 = 2.0 * g.M_s[1, 0] / dt + g.C_s[1, 0]
                    lhs11 = 2.0 * g.M_s[1, 1] / dt + g.C_s[1, 1]
                    r0 = (2.0 / dt) * (g.M_s[0, 0] * qd_half[b, 0] + g.M_s[0, 1] * qd_half[b, 1]) + Fsec[0]
                    r1 = (2.0 / dt) * (g.M_s[1, 0] * qd_half[b, 0] + g.M_s[1, 1] * qd_half[b, 1]) + Fsec[1]
                    r0 -= g.k_h * q_new[b, 0]
                    r1 -= _restoring(g, q_new[b, 1])
                    det = lhs00 * lhs11 - lhs01 * lhs10
                    qd[e, 0] = (lhs11 * r0 - lhs01 * r1) / det
                    qd[e, 1] = (lhs00 * r1 - lhs10 * r0) / det
                    q[e, 0] = q_new[b, 0]
                    q[e, 1] = q_new[b, 1]
                    _section_accel(g, q[e], qd[e], Fsec, accel)
                    qdd[e, 0] = accel[0]
                    qdd[e, 1] = accel[1]
                for p in range(k):
                    xi[e, p] = xi_new[b, p]
                    v[e, p] = v_new[b, p]
                    point_load[e, p] = Fp[p]
                    d = g.moving[p]
                    dphi_pts[e, p] = dph[d]
                    phi_pts[e, p] = phi[d]
                    rec_v[e, s, p] = v_new[b, p]
                    rec_xi[e, s, p] = xi_new[b, p]
                sec_force[e, 0] = Fsec[0]
                sec_force[e, 1] = Fsec[1]
                rec_q[e, s, 0] = q[e, 0]
                rec_q[e, s, 1] = q[e, 1]
                rec_qd[e, s, 0] = qd[e, 0]
                rec_qd[e, s, 1] = qd[e, 1]
                for p in range(k):
                    rec_phi[e, s, p] = phi_pts[e, p]
                    rec_dphi[e, s, p] = dphi_pts[e, p]
                copy1(gamma[e], gm)
                circ[e] = Gb
                for w in range(NW):
                    G[e, w] = G_new[w]
                for i in range(nr):
                    mom[e, i] = m_new[i]
                for i in range(n1):
                    phi0[e, i] = phi1[e, i]
                    phi1[e, i] = phi[i]
                lift[e] = F_in.imag
                moment[e] = Mom
                rec_lift[e, s] = F_in.imag
                nstep[e] += 1
                n_done[e] = s + 1


class UnsteadyRun:
    """The compiled path's arrays for N environments of one unsteady configuration."""

    def __init__(self, model, N: int, pitch_max: float | None = None):
        self.engine = UnsteadyEngine(model)
        self.geo, self.st, self.sq = self.engine.geo, self.engine.st, self.engine.st_qs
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
        self.status = np.zeros(N, dtype=np.int64)
        self.n_done = np.zeros(N, dtype=np.int64)
        self.fail = np.zeros((N, 4))
        self.stats = np.zeros((N, 3))
        self._rec = 0

    def load(self, e: int, model) -> None:
        """Copy a dense model's state (its flow included) into environment e."""
        st, fl = model.state, model.flow.state
        self.xi[e], self.v[e] = st.xi, st.v_half
        self.q[e], self.qd[e], self.qdd[e] = st.q, st.qd, st.qdd
        self.gamma[e] = fl.gamma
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
        fl.nodes = model.nodes_for(self.xi[e])
        fl.gamma = self.gamma[e].copy()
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
        run_blocks(
            advance_unsteady,
            (self.N + BLOCK - 1) // BLOCK,
            self.geo,
            self.st,
            self.sq,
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
