"""The compiled step of the unsteady flutter model (one kernel family): ``advance_unsteady``
advances N environments of one configuration over whole control steps, and its helpers
(the wake slots' influence, the section's and rods' forces, the wake's shift). The
algorithm and its arrays are described in :mod:`flutter_env.models.unsteady.fast`, which
builds them (:class:`~flutter_env.models.unsteady.fast.UnsteadyEngine`) and calls this."""

from __future__ import annotations

import numpy as np

from ..._dense import copy1, row_dot, rows_dot
from ..._elementary import atan2, log
from ..._numba import BLOCK, jit, jit_helper
from ..._status import (
    STATUS_FALLBACK,
    STATUS_NON_FINITE,
    STATUS_OK,
    STATUS_PITCH,
)
from ...aero.inflow import gust_at, gust_mean, onset_at, translation_velocity
from ...aero.kernels import TWO_PI
from ...aero.lowrank_potential import paper_constant_real, potential_pair_change, scatter_potential_change
from ...aero.lowrank_update import (
    _apply_update,
    backward_error,
    capacitance_factor,
    panel_columns,
    update_matrices,
)
from ...structure.kernels import point_checks, set_nodes

__all__ = ["advance_unsteady"]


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
def _restoring(g, k_alpha, a):
    """k_α F(α) (section.pitch_restoring_function: freeplay gap then cubic)."""
    s = a - g.alpha0
    dlt = g.freeplay
    d = 0.0
    if s > dlt:
        d = s - dlt
    elif s < -dlt:
        d = s + dlt
    return k_alpha * (d + g.beta * d * d * d)


@jit_helper
def _section_accel(g, sp, q, qd, F, out):
    r0 = F[0] - (sp[2] * qd[0] + sp[3] * qd[1]) - sp[0] * q[0]
    r1 = F[1] - (sp[4] * qd[0] + sp[5] * qd[1]) - _restoring(g, sp[1], q[1])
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


@jit_helper
def predict_mechanics(
    g, xi, v, q, qd, qdd, point_load, force, damping, first, xi_new, v_new, q_new, qd_half, qd_pred, Fact, Fp, Frod, vz
):
    """One environment's predictor (UnsteadyFlutterModel._step_dense): the points' leapfrog with
    the damper at the time centre and the frame's inertial forces, the section's velocity
    Verlet half step, the points' predicted velocity at t_{n+1} (the wall's, ``vz`` at the
    nodes) and the actuator's force there (``Fact``). ``first``: the run's first step."""
    k = g.moving.size
    dt = g.dt
    _rod_force(g, xi, Frod)
    alpha = q[1]
    for p in range(k):
        F = Frod[p] + point_load[p] + force[p]
        if g.section:
            rr = xi[p] - g.z_ref
            acc = -1j * qdd[0] * np.exp(1j * alpha) - (1j * qdd[1] + qd[1] ** 2) * rr - 2j * qd[1] * v[p]
            F = F - g.mass * acc
        Fp[p] = F
        cp = damping[p]
        if first:
            v_new[p] = v[p] + 0.5 * dt * (F - cp * v[p]) / g.mass
        else:
            hh = 0.5 * dt * cp / g.mass
            v_new[p] = (v[p] * (1.0 - hh) + dt * F / g.mass) / (1.0 + hh)
        xi_new[p] = xi[p] + dt * v_new[p]
    if g.section:
        for j in range(2):
            qd_half[j] = qd[j] + 0.5 * dt * qdd[j]
            q_new[j] = q[j] + dt * qd_half[j]
            qd_pred[j] = qd_half[j] + 0.5 * dt * qdd[j]
    else:
        for j in range(2):
            qd_half[j] = qd[j]
            q_new[j] = q[j]
            qd_pred[j] = qd[j]
    # the points' predicted velocity at t_{n+1} (the wall's)
    for p in range(k):
        a_pt = (Fp[p] - damping[p] * v_new[p]) / g.mass
        Fp[p] = v_new[p] + 0.5 * dt * a_pt
        Fact[p] = force[p] - damping[p] * Fp[p]
    _node_velocities(g, Fp, vz)


@jit_helper
def panel_gust(g, gc, gp, samples, za, zb, h_new, rot_in, t_new):
    """The gust's mean vertical velocity over the panel from ``za`` to ``zb`` (body frame) with
    the section at plunge ``h_new`` and e^{-iα} = ``rot_in`` (:func:`~flutter_env.aero.inflow.gust_mean`)."""
    Xa = (g.z_ref - 1j * h_new + (za - g.z_ref) * rot_in).real
    Xb = (g.z_ref - 1j * h_new + (zb - g.z_ref) * rot_in).real
    rec = samples[: int(gp[6])]
    return gust_mean(gc, gp[0], gp[1], gp[2], gp[3], gp[4], gp[5], rec, Xa, Xb, t_new, g.U)


@jit_helper
def bdf2_rate(first, phi, phi1, phi0, dt, dph):
    """∂φ/∂t at the nodes: BDF2 from φ at t_{n+1}, t_n, t_{n-1} (backward Euler on the first step)."""
    if not first:
        for i in range(phi.size):
            dph[i] = (3.0 * phi[i] - 4.0 * phi1[i] + phi0[i]) / (2.0 * dt)
    else:
        for i in range(phi.size):
            dph[i] = (phi[i] - phi1[i]) / dt


@jit_helper
def fixed_node_potentials(g, sheet, log_src, G_new, m_new, Qs, Gb, gw, a_new, h_new, phi):
    """φ at the undeformed nodes (UnsteadyFlow._node_potential): the sheet's ``sheet``, the wake
    slots', the far wake's, the interior source's (``log_src`` per unit Q/2π), the free stream's
    at the inertial positions and the circulation's branch term (Γ_b + Γ_w) α/2π."""
    nr = g.rates.size
    rot = np.exp(-1j * a_new)
    for i in range(phi.size):
        val = sheet[i] + row_dot(g.Pw[i], G_new)
        for j in range(nr):
            val += g.Cp[i, j] * m_new[j]
        if Qs != 0.0:
            val += (Qs / TWO_PI) * log_src[i]
        Z = g.z_ref - 1j * h_new + (g.base[i] - g.z_ref) * rot
        val += g.U * Z.real
        val += (Gb + gw) * a_new / TWO_PI
        phi[i] = val


@jit_helper
def panel_pressure(g, ek, no, mid, Vm, ut, dphi_mid, rot, h_new, gc, gp, samples, t_new):
    """(p, |u|²) at a panel's midpoint (UnsteadyFlow._loads): the fluid's tangential velocity
    ``ut`` from φ, its normal one the wall's (``Vm``, inertial), ∂φ/∂t at the fixed point;
    with a gust (code ``gc``) ∇φ·n is the wall's less the gust's and u = ∇φ + i w_g."""
    Vn = (np.conj(Vm) * (no * rot)).real
    if gc == 0:
        u = (ut * ek + Vn * no) * rot
        u2 = u.real * u.real + u.imag * u.imag
        dfix = dphi_mid - (np.conj(Vm) * u).real
        return g.p_inf + g.rho * (0.5 * g.U * g.U - 0.5 * u2 - dfix), u2
    Xm = (g.z_ref - 1j * h_new + (mid - g.z_ref) * rot).real
    wg = gust_at(gc, gp[0], gp[1], gp[2], gp[3], gp[4], gp[5], samples[: int(gp[6])], Xm, t_new, g.U)
    gn = (np.conj(1j * wg) * (no * rot)).real
    grad = (ut * ek + (Vn - gn) * no) * rot
    u = grad + 1j * wg
    u2 = u.real * u.real + u.imag * u.imag
    dfix = dphi_mid - (np.conj(Vm) * grad).real
    return g.p_inf + g.rho * (0.5 * (g.U * g.U + wg * wg) - 0.5 * u2 - dfix), u2


@jit_helper
def point_loads(g, nd, pan_p, pan_u2, dph, Fp):
    """The points' loads (p - p_in) n_in ℓ on the contour ``nd`` (UnsteadyFlutterModel._point_loads):
    p the length-weighted mean of its two panels' (or the paper's reading at the point)."""
    for p in range(g.moving.size):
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


@jit_helper
def section_forces(g, F_in, Mom, Fp, xi_new, Fact, rot, Fsec):
    """The section's generalised forces (UnsteadyFlutterModel._section_forces) into ``Fsec``:
    the aerodynamic force less the points' shares, the rods' reactions at their ends, the
    actuator's reaction on its line of action through the point."""
    if not g.section:
        Fsec[0] = 0.0
        Fsec[1] = 0.0
        return
    Fs = F_in
    Ms = Mom
    for p in range(g.moving.size):
        fpi = Fp[p] * rot
        Fs -= fpi
        Ms -= -(np.conj((xi_new[p] - g.z_ref) * rot) * fpi).imag
        for j in range(2):
            zj = g.lo[p] if j == 0 else g.hi[p]
            dvec = zj - xi_new[p]
            rr_ = abs(dvec)
            T = (g.E * (rr_ / g.rest[p, j] - 1.0) + g.pretension) * dvec / rr_
            Rr = -T * rot
            Fs += Rr
            Ms += -(np.conj((zj - g.z_ref) * rot) * Rr).imag
        Ra = -Fact[p] * rot
        Fs += Ra
        Ms += -(np.conj((xi_new[p] - g.z_ref) * rot) * Ra).imag
    Fsec[0] = -Fs.imag
    Fsec[1] = Ms


@jit_helper
def correct_section(g, sp, q, qd, qdd, q_new, qd_half, Fsec, accel):
    """The section's velocity Verlet corrector (SectionBody.correct), in place; ``sp`` the
    environment's springs and damping (k_h, k_α, C_s row by row: UnsteadyRun.sec_par)."""
    dt = g.dt
    lhs00 = 2.0 * g.M_s[0, 0] / dt + sp[2]
    lhs01 = 2.0 * g.M_s[0, 1] / dt + sp[3]
    lhs10 = 2.0 * g.M_s[1, 0] / dt + sp[4]
    lhs11 = 2.0 * g.M_s[1, 1] / dt + sp[5]
    r0 = (2.0 / dt) * (g.M_s[0, 0] * qd_half[0] + g.M_s[0, 1] * qd_half[1]) + Fsec[0]
    r1 = (2.0 / dt) * (g.M_s[1, 0] * qd_half[0] + g.M_s[1, 1] * qd_half[1]) + Fsec[1]
    r0 -= sp[0] * q_new[0]
    r1 -= _restoring(g, sp[1], q_new[1])
    det = lhs00 * lhs11 - lhs01 * lhs10
    qd[0] = (lhs11 * r0 - lhs01 * r1) / det
    qd[1] = (lhs00 * r1 - lhs10 * r0) / det
    q[0] = q_new[0]
    q[1] = q_new[1]
    _section_accel(g, sp, q, qd, Fsec, accel)
    qdd[0] = accel[0]
    qdd[1] = accel[1]


@jit_helper
def step_checks(g, xi_new, v_new, q_new, finite):
    """The checks of UnsteadyFlutterModel._check on a substep's new state: (status, point,
    value); ``finite`` False for a non-finite load computed before."""
    for p in range(g.moving.size):
        if not (np.isfinite(xi_new[p].real) and np.isfinite(xi_new[p].imag)):
            finite = False
        if not (np.isfinite(v_new[p].real) and np.isfinite(v_new[p].imag)):
            finite = False
    for j in range(2):
        if not np.isfinite(q_new[j]):
            finite = False
    if not finite:
        return STATUS_NON_FINITE, 0, 0.0
    code, fp, fval = point_checks(g, xi_new)
    if code == STATUS_OK and g.section and abs(q_new[1] - g.alpha0) > g.pitch_max:
        return STATUS_PITCH, fp, abs(q_new[1] - g.alpha0)
    return code, fp, fval


@jit_helper
def commit_points(
    g, e, s, xi_new, v_new, Fp, Fsec, phi, dph, xi, v, q, qd, point_load, sec_force, phi_pts, dphi_pts,
    rec_v, rec_xi, rec_q, rec_qd, rec_phi, rec_dphi,
):  # fmt: skip
    """Environment e's points, their loads and φ, the section's forces, and substep s's records."""
    k = g.moving.size
    for p in range(k):
        xi[e, p] = xi_new[p]
        v[e, p] = v_new[p]
        point_load[e, p] = Fp[p]
        d = g.moving[p]
        dphi_pts[e, p] = dph[d]
        phi_pts[e, p] = phi[d]
        rec_v[e, s, p] = v_new[p]
        rec_xi[e, s, p] = xi_new[p]
    sec_force[e, 0] = Fsec[0]
    sec_force[e, 1] = Fsec[1]
    rec_q[e, s, 0] = q[e, 0]
    rec_q[e, s, 1] = q[e, 1]
    rec_qd[e, s, 0] = qd[e, 0]
    rec_qd[e, s, 1] = qd[e, 1]
    for p in range(k):
        rec_phi[e, s, p] = phi_pts[e, p]
        rec_dphi[e, s, p] = dphi_pts[e, p]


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
    gust_code,
    gust_par,
    gust_samples,
    sec_par,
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
    t_{n-1} (BDF2); the step index; the loads of the last solve; the gust
    (``gust_code`` (N,): 0 none, else :data:`~flutter_env.aero.inflow.GUST_KINDS`;
    ``gust_par`` (N, 7): w0, x_ref, t0, parameter, origin, spacing, the record's
    length; ``gust_samples`` (N, M), read at t_{n+1} = (step + 1)Δt); ``sec_par`` (N, 6): each
    environment's section springs and damping (UnsteadyRun.set_speed: its own flight speed). Records per
    substep: lift, v, ξ, q. ``fail`` (N, 4): the failing state's t, point, value, pitch;
    ``stats`` (N, 3): largest η, cond₁ K, refinements."""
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
                predict_mechanics(
                    g,
                    xi[e],
                    v[e],
                    q[e],
                    qd[e],
                    qdd[e],
                    point_load[e],
                    force[e],
                    damping[e],
                    nstep[e] == 0,
                    xi_new[b],
                    v_new[b],
                    q_new[b],
                    qd_half[b],
                    qd_pred[b],
                    Fact[b],
                    Fp,
                    Frod,
                    vz[b],
                )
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
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                rot_in = np.exp(-1j * a_new)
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
                    if gc != 0:  # the gust's mean over the panel (inflow.py), in body components
                        wg = panel_gust(g, gc, gp, gust_samples[e], nd[l], nd[l + 1], q_new[b, 0], rot_in, t_new)
                        W = W + 1j * wg * rot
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
                bdf2_rate(nstep[e] == 0, phi, phi1[e], phi0[e], dt, dph)
                # the pressure at the panel midpoints and the loads
                Fx = 0.0 + 0.0j
                Mom = 0.0
                adot = qd_pred[b, 1]
                hdot = qd_pred[b, 0]
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                for kk in range(n):
                    dvec = nd[kk + 1] - nd[kk]
                    Lk = abs(dvec)
                    ek = dvec / Lk
                    no = 1j * ek
                    mid = 0.5 * (nd[kk] + nd[kk + 1])
                    Vm = (-1j * hdot - 1j * adot * (mid - g.z_ref) * rot) + 0.5 * (vz[b, kk] + vz[b, kk + 1]) * rot
                    ut = (phi[kk + 1] - phi[kk]) / Lk
                    dmid = 0.5 * (dph[kk] + dph[kk + 1])
                    pk, u2 = panel_pressure(g, ek, no, mid, Vm, ut, dmid, rot, h_new, gc, gp, gust_samples[e], t_new)
                    pan_p[kk] = pk
                    pan_u2[kk] = u2
                    fk = -pk * no * Lk
                    Fx += fk
                    Mom += -(np.conj(mid - g.z_ref) * fk).imag
                F_in = Fx * rot
                # the points' loads (p - p_in) n_in ℓ
                point_loads(g, nd, pan_p, pan_u2, dph, Fp)
                # the section's generalised forces
                section_forces(g, F_in, Mom, Fp, xi_new[b], Fact[b], rot, Fsec)
                # the checks (UnsteadyFlutterModel._check)
                code, fp, fval = step_checks(g, xi_new[b], v_new[b], q_new[b], True)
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
                    correct_section(g, sec_par[e], q[e], qd[e], qdd[e], q_new[b], qd_half[b], Fsec, accel)
                commit_points(
                    g, e, s, xi_new[b], v_new[b], Fp, Fsec, phi, dph, xi, v, q, qd, point_load, sec_force, phi_pts,
                    dphi_pts, rec_v, rec_xi, rec_q, rec_qd, rec_phi, rec_dphi,
                )  # fmt: skip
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
