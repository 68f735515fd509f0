"""The compiled step of the typical section with a hinged flap on the undeformed contour (the
transpiration form of :class:`~flutter_env.models.unsteady.flap_model.FlapSectionModel`, one
kernel family): ``advance_flap`` advances N environments of one configuration over whole
control steps. :mod:`flutter_env.models.unsteady.flap_fast` builds its arrays and describes
the model; the numbers are the dense model's to rounding (tests/test_flap_fast.py).

Per substep and environment: velocity Verlet's predictor for (h, α, β); the flap's panels'
turn (−β on the flap, the hinge panel's own) and the wall's velocity at the fixed nodes
(−iβ̇ (z − z_h) aft of the hinge) with the interior source of its flux; the right-hand side
with the fixed wake influences; for the block, the sheet's node potentials (Q B_u) b in one
product; then Γ, φ, ∂φ/∂t (BDF2), the pressure at the fixed midpoints along the turned
normals, the lift, the pitching moment and the hinge moment (on the deflected flap, as the
dense model), and the corrector with the environment's springs, damping and commanded hinge
damping. No matrix changes: there is nothing to refuse and no fallback. The run's
``rhs`` array holds b (γ = B_u b).
"""

from __future__ import annotations

import numpy as np

from ..._dense import row_dot, rows_dot
from ..._numba import BLOCK, jit, jit_helper
from ..._status import STATUS_NON_FINITE, STATUS_OK, STATUS_PITCH, STATUS_TRANSPIRATION
from ...aero.inflow import onset_at, translation_velocity
from ...aero.kernels import TWO_PI
from .kernel import _restoring, _shift_wake, bdf2_rate, fixed_node_potentials, panel_gust, panel_pressure

__all__ = ["advance_flap"]


@jit_helper
def _flap_residual(g, sp, hinge_c, q, qd, F, out):
    """F − C q̇ − springs (the generalised forces left for M q̈); ``sp`` the environment's
    (k_h, k_α, k_β, C row by row), ``hinge_c`` its commanded hinge damping."""
    for i in range(3):
        acc = F[i]
        for j in range(3):
            acc -= sp[3 + 3 * i + j] * qd[j]
        out[i] = acc
    out[2] -= hinge_c * qd[2]
    out[0] -= sp[0] * q[0]
    out[1] -= _restoring(g, sp[1], q[1])
    out[2] -= sp[2] * q[2]


@jit_helper
def _solve3(A, r, out):
    """out = A⁻¹ r for a 3×3 A (Cramer's rule: the matrices are small and well conditioned)."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    c10 = A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]
    c11 = A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]
    c12 = A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]
    c20 = A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]
    c21 = A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]
    c22 = A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    out[0] = (c00 * r[0] + c10 * r[1] + c20 * r[2]) / det
    out[1] = (c01 * r[0] + c11 * r[1] + c21 * r[2]) / det
    out[2] = (c02 * r[0] + c12 * r[1] + c22 * r[2]) / det


@jit
def advance_flap(
    blk_lo,
    blk_hi,
    g,
    n_sub,
    active,
    q,
    qd,
    qdd,
    rhs,
    circ,
    G,
    mom,
    phi1,
    phi0,
    nstep,
    sec_force,
    lift,
    moment,
    sec_par,
    hinge_c,
    gust_code,
    gust_par,
    gust_samples,
    rec_q,
    rec_qd,
    rec_lift,
    rec_hinge,
    status,
    n_done,
    fail,
):
    """Advance the ``active`` environments by up to ``n_sub`` substeps in place.

    State per environment e: ``q``, ``qd``, ``qdd`` (N, 3) the section's (h, α, β), rates and
    accelerations; ``rhs`` (N, n+1) the last solve's right-hand side b; ``circ`` the body
    circulation; ``G``, ``mom`` the wake slots and far-wake moments; ``phi1``, ``phi0`` φ at the
    nodes at t_n, t_{n−1}; ``nstep`` the step count; ``sec_force`` (N, 3) the last generalised
    forces (−L, M_ea, M_β), ``lift``, ``moment`` the last loads. Inputs: ``sec_par`` (N, 12)
    springs and damping, ``hinge_c`` (N,) the commanded hinge damper, the gust (``gust_code``,
    ``gust_par``, ``gust_samples``). Records per substep s: ``rec_q``, ``rec_qd`` (N, n_sub, 3),
    ``rec_lift``, ``rec_hinge`` (N, n_sub: the aerodynamic hinge moment). ``status``, ``n_done``
    and ``fail`` (time, −, value, α) as the other unsteady kernels."""
    N = q.shape[0]
    n1 = g.base.size
    n = n1 - 1
    R = g.R
    rp = R.size
    NW = G.shape[1]
    nr = g.rates.size
    dt = g.dt
    for blk in range(blk_lo, blk_hi):
        e0 = blk * BLOCK
        e1 = min(N, e0 + BLOCK)
        nb = e1 - e0
        ed = np.empty((nb, rp), dtype=np.complex128)  # the flap panels' turned directions
        vmR = np.empty((nb, rp), dtype=np.complex128)  # their mean wall velocity (body frame)
        nd = np.empty(n1, dtype=np.complex128)
        Bb = np.empty((nb, n1))
        Yb = np.empty((n1, nb))
        Gn = np.empty((nb, NW))
        mn = np.empty((nb, max(nr, 1)))
        Qsrc = np.empty(nb)
        q_new = np.empty((nb, 3))
        qd_half = np.empty((nb, 3))
        qd_pred = np.empty((nb, 3))
        G_new = np.empty(NW)
        m_new = np.empty(nr)
        phi = np.empty(n1)
        sheet = np.empty(n1)
        dph = np.empty(n1)
        pan_p = np.empty(n)
        res = np.empty(3)
        Fs = np.empty(3)
        lhs = np.empty((3, 3))
        sol = np.empty(3)
        run = np.zeros(nb, dtype=np.bool_)
        for b in range(nb):
            e = e0 + b
            run[b] = active[e]
            status[e] = STATUS_OK
            n_done[e] = 0
        for s in range(n_sub):
            any_run = False
            # -- phase A: the predictor, the flap's panels, the right-hand side
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                any_run = True
                for i in range(3):
                    qd_half[b, i] = qd[e, i] + 0.5 * dt * qdd[e, i]
                    q_new[b, i] = q[e, i] + dt * qd_half[b, i]
                    qd_pred[b, i] = qd_half[b, i] + 0.5 * dt * qdd[e, i]
                beta = q_new[b, 2]
                bdot = qd_pred[b, 2]
                turn_b = np.exp(-1j * beta)
                # the deflected nodes (for the panels' turns), the wall's velocity at the fixed ones
                worst = 0.0
                Qs = 0.0
                for j in range(rp):
                    kk = R[j]
                    za = g.base[kk]
                    zb = g.base[kk + 1]
                    va = 0.0j
                    vb = 0.0j
                    if g.aft[kk]:
                        va = -1j * bdot * (za - g.z_h)
                        za = g.z_h + (za - g.z_h) * turn_b
                    if g.aft[kk + 1]:
                        vb = -1j * bdot * (zb - g.z_h)
                        zb = g.z_h + (zb - g.z_h) * turn_b
                    d = zb - za
                    tr = (d / abs(d)) * np.conj(g.e0[kk])
                    ang = np.arctan2(tr.imag, tr.real)
                    if abs(ang) > worst:
                        worst = abs(ang)
                    ed[b, j] = g.e0[kk] * np.exp(1j * ang)
                    vm = 0.5 * (va + vb)
                    vmR[b, j] = vm
                    Qs += (np.conj(vm) * (1j * g.e0[kk])).real * g.L0[kk]
                Qsrc[b] = Qs
                if not (worst <= g.max_rotation):  # (a non-finite β lands here too)
                    status[e] = STATUS_TRANSPIRATION if np.isfinite(worst) else STATUS_NON_FINITE
                    fail[e, 0] = (nstep[e] + 1) * dt
                    fail[e, 2] = worst
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                _shift_wake(g, G[e], mom[e], G_new, m_new)
                for w in range(NW):
                    Gn[b, w] = G_new[w]
                for i in range(nr):
                    mn[b, i] = m_new[i]
                a_new = q_new[b, 1]
                rot = np.exp(1j * a_new)
                rot_in = np.exp(-1j * a_new)
                onset0 = translation_velocity(g.U, rot, qd_pred[b, 0])
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                bv = Bb[b]
                slot = 0
                for l in range(n):
                    zc = g.zc0[l]
                    W = onset_at(onset0, qd_pred[b, 1], zc, g.z_ref)
                    if gc != 0:  # the gust's mean over the (fixed) panel, in body components
                        wg = panel_gust(
                            g, gc, gp, gust_samples[e], g.base[l], g.base[l + 1], q_new[b, 0], rot_in, t_new
                        )
                        W = W + 1j * wg * rot
                    if Qs != 0.0:
                        W = W + (Qs / TWO_PI) / np.conj(zc - g.z_src)
                    ew = g.e0[l]
                    if slot < rp and R[slot] == l:
                        W = W - vmR[b, slot]
                        ew = ed[b, slot]
                        slot += 1
                    acc = row_dot(g.Kw[l], G_new)  # (slot 0 is empty until the solve)
                    for i in range(nr):
                        acc += g.Cn[l, i] * m_new[i]
                    bv[l] = -(ew * np.conj(W)).imag - acc + g.u0[l] * circ[e]
                bv[n] = circ[e] / g.ell0
            if not any_run:
                break
            # -- phase B: the sheet's node potentials (Q B_u) b for the block
            rows_dot(g.QB, Bb, Yb)
            # -- phase C: Γ, the wake's new slot, φ, the pressure, the loads, the corrector
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                bv = Bb[b]
                Gb = row_dot(g.wc, bv)
                for w in range(NW):
                    G_new[w] = Gn[b, w]
                for i in range(nr):
                    m_new[i] = mn[b, i]
                G_new[0] = circ[e] - Gb
                a_new = q_new[b, 1]
                h_new = q_new[b, 0]
                rot = np.exp(-1j * a_new)
                gw = 0.0
                for w in range(NW):
                    gw += G_new[w]
                if nr > 0:
                    gw += m_new[0]
                for i in range(n1):
                    sheet[i] = Yb[i, b]
                fixed_node_potentials(g, sheet, g.log_src, G_new, m_new, Qsrc[b], Gb, gw, a_new, h_new, phi)
                bdf2_rate(nstep[e] == 0, phi, phi1[e], phi0[e], dt, dph)
                Fx = 0.0 + 0.0j
                Mom = 0.0
                adot = qd_pred[b, 1]
                hdot = qd_pred[b, 0]
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                slot = 0
                for kk in range(n):
                    Lk = g.L0[kk]
                    if slot < rp and R[slot] == kk:
                        ek = ed[b, slot]
                        vm = vmR[b, slot]
                        slot += 1
                    else:
                        ek = g.e0[kk]
                        vm = 0.0j
                    no = 1j * ek
                    mid = g.zc0[kk]
                    Vm = (-1j * hdot - 1j * adot * (mid - g.z_ref) * rot) + vm * rot
                    ut = (phi[kk + 1] - phi[kk]) / Lk
                    dmid = 0.5 * (dph[kk] + dph[kk + 1])
                    pk, _ = panel_pressure(g, ek, no, mid, Vm, ut, dmid, rot, h_new, gc, gp, gust_samples[e], t_new)
                    pan_p[kk] = pk
                    fk = -pk * no * Lk
                    Fx += fk
                    Mom += -(np.conj(mid - g.z_ref) * fk).imag
                F_in = Fx * rot
                # the hinge moment on the deflected flap (FlapHinge.hinge_moment)
                turn_b = np.exp(-1j * q_new[b, 2])
                for i in range(n1):
                    nd[i] = g.z_h + (g.base[i] - g.z_h) * turn_b if g.aft[i] else g.base[i]
                Mh = 0.0
                for j in range(rp):
                    kk = R[j]
                    d = nd[kk + 1] - nd[kk]
                    fk = -pan_p[kk] * (1j * d) * g.share[kk]  # (−p n L on the part aft of the hinge)
                    mid = nd[kk] + 0.5 * (g.t0[kk] + g.t1[kk]) * d
                    Mh -= (np.conj(mid - g.z_h) * fk).imag
                Fs[0] = -F_in.imag
                Fs[1] = Mom
                Fs[2] = Mh
                finite = np.isfinite(Fs[0]) and np.isfinite(Fs[1]) and np.isfinite(Fs[2])
                for i in range(3):
                    if not np.isfinite(q_new[b, i]):
                        finite = False
                if not finite:
                    status[e] = STATUS_NON_FINITE
                    fail[e, 0] = t_new
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                if abs(q_new[b, 1] - g.alpha0) > g.pitch_max:
                    status[e] = STATUS_PITCH
                    fail[e, 0] = t_new
                    fail[e, 2] = abs(q_new[b, 1] - g.alpha0)
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                # the corrector: (2M/Δt + C) q̇ = 2M q̇_{n+½}/Δt + F − springs, then q̈
                sp = sec_par[e]
                hc = hinge_c[e]
                for i in range(3):
                    acc = Fs[i]
                    for j in range(3):
                        lhs[i, j] = 2.0 * g.M[i, j] / dt + sp[3 + 3 * i + j]
                        acc += 2.0 * g.M[i, j] * qd_half[b, j] / dt
                    sol[i] = acc
                lhs[2, 2] += hc
                sol[0] -= sp[0] * q_new[b, 0]
                sol[1] -= _restoring(g, sp[1], q_new[b, 1])
                sol[2] -= sp[2] * q_new[b, 2]
                for i in range(3):
                    q[e, i] = q_new[b, i]
                    res[i] = sol[i]
                _solve3(lhs, res, sol)
                for i in range(3):
                    qd[e, i] = sol[i]
                _flap_residual(g, sp, hc, q[e], qd[e], Fs, res)
                for i in range(3):
                    qdd[e, i] = g.Minv[i, 0] * res[0] + g.Minv[i, 1] * res[1] + g.Minv[i, 2] * res[2]
                    sec_force[e, i] = Fs[i]
                    rec_q[e, s, i] = q[e, i]
                    rec_qd[e, s, i] = qd[e, i]
                for i in range(n1):
                    rhs[e, i] = bv[i]
                    phi0[e, i] = phi1[e, i]
                    phi1[e, i] = phi[i]
                circ[e] = Gb
                for w in range(NW):
                    G[e, w] = G_new[w]
                for i in range(nr):
                    mom[e, i] = m_new[i]
                lift[e] = F_in.imag
                moment[e] = Mom
                rec_lift[e, s] = F_in.imag
                rec_hinge[e, s] = Mh
                nstep[e] += 1
                n_done[e] = s + 1
