"""The compiled step of the unsteady flutter model on its undeformed contour (the
transpiration fidelity, one kernel family of its own): ``advance_transpiration`` advances N
environments of one configuration over whole control steps. Its arrays and the first-order
model are described in :mod:`flutter_env.models.unsteady.transpiration`, which builds them.

Per substep and environment: the mechanics' predictor (shared with the exact kernel), the
moved panels' directions (the wall condition's and the pressure's normals), the base flow's
right-hand side b0 with the fixed wake influences; for the block, the base flow's sheet
potentials (Q B_u) b0 in one fixed product; then the base flow's surface speed on the moved
panels, their rows' change Δb (the turned normal, the wall's velocity, the transpiration
velocity), b = b0 + Δb and its potentials and circulation by the precomputed columns; the
loads on the fixed panels with the turned normals, the points' loads on the deformed contour,
the section's corrector. No matrix changes, so there is no update to refuse and no fallback.
The run's ``gamma`` array holds b (γ = B_u b).
"""

from __future__ import annotations

import numpy as np

from ..._dense import copy1, row_dot, rows_dot
from ..._numba import BLOCK, jit
from ..._status import STATUS_OK, STATUS_TRANSPIRATION
from ...aero.inflow import onset_at, translation_velocity
from ...aero.kernels import TWO_PI
from ...structure.kernels import set_nodes
from .kernel import (
    _shift_wake,
    _source_strength,
    bdf2_rate,
    commit_points,
    correct_section,
    fixed_node_potentials,
    panel_gust,
    panel_pressure,
    point_loads,
    predict_mechanics,
    section_forces,
    step_checks,
)

__all__ = ["advance_transpiration"]


@jit
def advance_transpiration(
    blk_lo,
    blk_hi,
    g,
    tr,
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
    """Advance the ``active`` environments by up to ``n_sub`` substeps in place: the
    arrays and records of :func:`~flutter_env.models.unsteady.kernel.advance_unsteady`;
    ``tr`` the moved panels (``R``, sorted) and the rotation limit (``max_rotation``).
    ``stats`` (N, 3): the largest panel rotation (rad) so far, then zeros."""
    N = xi.shape[0]
    n1 = g.base.size
    n = n1 - 1
    k = g.moving.size
    R = tr.R
    rp = R.size
    NW = G.shape[1]
    nr = g.rates.size
    dt = g.dt
    for blk in range(blk_lo, blk_hi):
        e0 = blk * BLOCK
        e1 = min(N, e0 + BLOCK)
        nb = e1 - e0
        nodes = np.empty((nb, n1), dtype=np.complex128)
        ed = np.empty((nb, rp), dtype=np.complex128)  # the moved panels' deformed directions
        th = np.empty((nb, rp))  # their turns (rad)
        W0R = np.empty((nb, rp), dtype=np.complex128)  # the base flow's onset on them
        WfR = np.empty((nb, rp), dtype=np.complex128)  # and the deformed wall's (its velocity, the source)
        phb = np.empty(n1)  # the base flow's node potentials (the moved panels' nodes)
        U0 = np.empty(rp)
        flux = np.zeros(n1)
        G0 = np.empty(NW)
        Bb = np.empty((nb, n1))
        Yb = np.empty((n1, nb))
        Gam = np.empty((nb, n1))  # each environment's right-hand side b
        QGb = np.empty((nb, n1))  # and its sheet potentials Q γ
        Gsum = np.empty(nb)  # and its body circulation Γ
        Gn = np.empty((nb, NW))
        mn = np.empty((nb, max(nr, 1)))
        vz = np.empty((nb, n1), dtype=np.complex128)
        xi_new = np.empty((nb, k), dtype=np.complex128)
        v_new = np.empty((nb, k), dtype=np.complex128)
        q_new = np.empty((nb, 2))
        qd_half = np.empty((nb, 2))
        qd_pred = np.empty((nb, 2))
        Qsrc = np.empty(nb)
        Fp = np.empty(k, dtype=np.complex128)
        Frod = np.empty(k, dtype=np.complex128)
        Fact = np.empty((nb, k), dtype=np.complex128)
        G_new = np.empty(NW)
        m_new = np.empty(nr)
        phi = np.empty(n1)
        dph = np.empty(n1)
        pan_p = np.empty(n)
        pan_u2 = np.empty(n)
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
            # -- phase A: mechanics predictor, the deformed directions, the right-hand side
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
                nd = nodes[b]
                # the moved panels' directions and their turn from the undeformed ones
                worst = 0.0
                wj = 0
                for j in range(rp):
                    kk = R[j]
                    d = nd[kk + 1] - nd[kk]
                    ee = d / abs(d)
                    ed[b, j] = ee
                    turn = ee * np.conj(g.e0[kk])
                    th[b, j] = np.arctan2(turn.imag, turn.real)
                    ang = abs(th[b, j])
                    if ang > worst:
                        worst = ang
                        wj = kk
                if worst > stats[e, 0]:
                    stats[e, 0] = worst
                if worst > tr.max_rotation:  # (a non-finite state goes on to step_checks: non_finite)
                    status[e] = STATUS_TRANSPIRATION
                    fail[e, 0] = (nstep[e] + 1) * dt
                    fail[e, 1] = wj
                    fail[e, 2] = worst
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                _shift_wake(g, G[e], mom[e], G_new, m_new)
                for w in range(NW):
                    Gn[b, w] = G_new[w]
                for i in range(nr):
                    mn[b, i] = m_new[i]
                # the source of the deforming wall (its flux through the fixed contour)
                Qs = _source_strength(R, g.base, vz[b])
                Qsrc[b] = Qs
                rhs = Bb[b]
                a_new = q_new[b, 1]
                rot = np.exp(1j * a_new)
                onset0 = translation_velocity(g.U, rot, qd_pred[b, 0])
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                rot_in = np.exp(-1j * a_new)
                # the base flow's right-hand side (the undeformed wall at rest), and on the moved
                # panels the deformed wall's onset (its velocity and the source added)
                slot = 0
                for l in range(n):
                    zc = g.zc0[l]
                    W = onset_at(onset0, qd_pred[b, 1], zc, g.z_ref)
                    if gc != 0:  # the gust's mean over the (fixed) panel, in body components
                        wg = panel_gust(
                            g, gc, gp, gust_samples[e], g.base[l], g.base[l + 1], q_new[b, 0], rot_in, t_new
                        )
                        W = W + 1j * wg * rot
                    if slot < rp and R[slot] == l:
                        W0R[b, slot] = W
                        Wf = W - 0.5 * (vz[b, l] + vz[b, l + 1])
                        if Qs != 0.0:
                            Wf = Wf + (Qs / TWO_PI) / np.conj(zc - g.z_src)
                        WfR[b, slot] = Wf
                        slot += 1
                    val = -(g.e0[l] * np.conj(W)).imag
                    acc = row_dot(g.Kw[l], G_new)  # (slot 0 is empty until the solve)
                    for i in range(nr):
                        acc += g.Cn[l, i] * m_new[i]
                    rhs[l] = val - acc + g.u0[l] * circ[e]
                rhs[n] = circ[e] / g.ell0
            if not any_run:
                break
            # -- phase B: the base flow's sheet potentials Q γ0 = (Q B_u) b0 for the block (γ
            # itself is never formed: the state keeps b, γ = B_u b)
            rows_dot(tr.QB, Bb, Yb)
            # -- phase B2: its surface speed on the moved panels, the transpiration velocity
            # d(U_t δn)/ds there; b = b0 + Q_s b_src + Δb_R, Q γ and Γ by the same columns
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                bv = Gam[b]
                copy1(bv, Bb[b])
                G0b = row_dot(tr.wc, bv)
                for w in range(NW):
                    G0[w] = Gn[b, w]
                G0[0] = circ[e] - G0b
                gw0 = 0.0
                for w in range(NW):
                    gw0 += G0[w]
                if nr > 0:
                    gw0 += mn[b, 0]
                a_new = q_new[b, 1]
                h_new = q_new[b, 0]
                rot = np.exp(-1j * a_new)
                for jj in range(tr.RN.size):
                    i = tr.RN[jj]
                    val = Yb[i, b] + row_dot(g.Pw[i], G0)
                    for j in range(nr):
                        val += g.Cp[i, j] * mn[b, j]
                    Z = g.z_ref - 1j * h_new + (g.base[i] - g.z_ref) * rot
                    val += g.U * Z.real
                    val += (G0b + gw0) * a_new / TWO_PI
                    phb[i] = val
                adot = qd_pred[b, 1]
                hdot = qd_pred[b, 0]
                for j in range(rp):
                    l = R[j]
                    mid = g.zc0[l]
                    V = (-1j * hdot - 1j * adot * (mid - g.z_ref) * rot) * np.conj(rot)
                    U0[j] = (phb[l + 1] - phb[l]) / tr.L0[l] - (np.conj(V) * g.e0[l]).real
                nd = nodes[b]
                for jj in range(tr.RN.size):
                    i = tr.RN[jj]
                    dn = (np.conj(nd[i] - g.base[i]) * tr.n_node[i]).real
                    if dn == 0.0:
                        flux[i] = 0.0
                    else:
                        flux[i] = 0.5 * (U0[tr.slot_of[i - 1]] + U0[tr.slot_of[i]]) * dn
                Qs = Qsrc[b]
                qg = QGb[b]
                for i in range(n1):
                    qg[i] = Yb[i, b] + Qs * tr.Qg_src[i]
                    bv[i] += Qs * tr.b_src[i]
                Gb = G0b + Qs * tr.wc_src
                for j in range(rp):
                    l = R[j]
                    Wf = WfR[b, j]
                    W_t = (np.conj(Wf) * g.e0[l]).real
                    vx = (flux[l + 1] - flux[l]) / tr.L0[l] - th[b, j] * W_t
                    ee = ed[b, j]
                    db = -(ee * np.conj(Wf - vx * (1j * ee))).imag + (g.e0[l] * np.conj(W0R[b, j])).imag
                    bv[l] += db
                    Gb += db * tr.wc[l]
                    Qj = tr.QB_RT[j]
                    for i in range(n1):
                        qg[i] += db * Qj[i]
                Gsum[b] = Gb
            # -- phase C: the wake, φ, the pressure, the loads, the checks, the commit
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                bv = Gam[b]
                qg = QGb[b]
                nd = nodes[b]
                Gb = Gsum[b]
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
                Qs = Qsrc[b]
                fixed_node_potentials(g, qg, tr.log_src, G_new, m_new, Qs, Gb, gw, a_new, h_new, phi)
                bdf2_rate(nstep[e] == 0, phi, phi1[e], phi0[e], dt, dph)
                # the pressure at the fixed panels' midpoints, the moved ones' normals turned
                Fx = 0.0 + 0.0j
                Mom = 0.0
                adot = qd_pred[b, 1]
                hdot = qd_pred[b, 0]
                gc = gust_code[e]
                gp = gust_par[e]
                t_new = (nstep[e] + 1) * dt
                slot = 0
                for kk in range(n):
                    Lk = tr.L0[kk]
                    if slot < rp and R[slot] == kk:
                        ek = ed[b, slot]
                        vm = 0.5 * (vz[b, kk] + vz[b, kk + 1])
                        slot += 1
                    else:
                        ek = g.e0[kk]
                        vm = 0.0j
                    no = 1j * ek
                    mid = g.zc0[kk]
                    Vm = (-1j * hdot - 1j * adot * (mid - g.z_ref) * rot) + vm * rot
                    ut = (phi[kk + 1] - phi[kk]) / Lk
                    dmid = 0.5 * (dph[kk] + dph[kk + 1])
                    pk, u2 = panel_pressure(g, ek, no, mid, Vm, ut, dmid, rot, h_new, gc, gp, gust_samples[e], t_new)
                    pan_p[kk] = pk
                    pan_u2[kk] = u2
                    fk = -pk * no * Lk
                    Fx += fk
                    Mom += -(np.conj(mid - g.z_ref) * fk).imag
                F_in = Fx * rot
                # the points' loads (p - p_in) n_in ℓ on the deformed contour
                point_loads(g, nd, pan_p, pan_u2, dph, Fp)
                section_forces(g, F_in, Mom, Fp, xi_new[b], Fact[b], rot, Fsec)
                finite = np.isfinite(F_in.real) and np.isfinite(F_in.imag) and np.isfinite(Mom)
                code, fp, fval = step_checks(g, xi_new[b], v_new[b], q_new[b], finite)
                if code != STATUS_OK:
                    status[e] = code
                    fail[e, 0] = (nstep[e] + 1) * dt
                    fail[e, 1] = fp
                    fail[e, 2] = fval
                    fail[e, 3] = q_new[b, 1]
                    run[b] = False
                    continue
                if g.section:
                    correct_section(g, sec_par[e], q[e], qd[e], qdd[e], q_new[b], qd_half[b], Fsec, accel)
                commit_points(
                    g, e, s, xi_new[b], v_new[b], Fp, Fsec, phi, dph, xi, v, q, qd, point_load, sec_force, phi_pts,
                    dphi_pts, rec_v, rec_xi, rec_q, rec_qd, rec_phi, rec_dphi,
                )  # fmt: skip
                copy1(gamma[e], bv)  # (the transpiration run keeps b: γ = B_u b)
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
