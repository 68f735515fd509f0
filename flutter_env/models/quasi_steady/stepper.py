"""The compiled time stepper of the quasi-steady flutter model: whole control
steps (every substep, every environment) in one call.

:func:`advance` runs S leapfrog substeps of N copies of one configuration
(the N environments of the vector env, or N = 1 for :class:`FlutterModel`)
on the fast engine's low-rank update (:mod:`flutter_env.aero.lowrank`), with the
arithmetic of the model's Python step (:meth:`FlutterModel.step_python`,
docs/design.md points 1-8): rod force, the pressure at the point (paper or
Bernoulli reading), the tributary-length force, the commanded force and
damping, leapfrog (eq. 22's half first step), the new contour, γ by the
guarded Woodbury update, φ at the points and dφ/dt, the lift L(t) and the
model's checks (finite state, displacement bound, rod collapse), and, for
the environments, the admissible set (scaled velocity, φ - φ_eq, dφ/dt).

The lift without every node potential. L = ρ Σ_j W_j (γ_j²/2 - dφ_j/dt),
W_j the trapezoid weights of Re(Δz e^{-iα}), needs only Ψ = Σ_j W_j φ_j of
each state: Σ_j W_j dφ_j/dt = (Ψ_new - Σ_j W_j^new φ_j^old)/Δt, and W^new
differs from W^old only at the nodes of the changed panels (the "watch"
nodes, whose φ each state keeps). With φ = φ_fs + Qγ + δφ (δφ from the
changed pairs), Ψ = W·φ_fs + (QᵀW)·γ + W·δφ, and QᵀW = QᵀW₀ (once) plus
the rows of Q of the watch nodes: O(n) per substep instead of Qγ's O(n²).
The sums are ordered differently from the Python step's, so the two agree
to rounding of the size of the terms summed (tests).

Blocks. Environments are stepped in blocks of :data:`BLOCK` (numba
``prange`` over blocks); in each substep the block's O(n²) products (B_out·W
for the update, A·γ for the backward error) are one pass over the matrix
for all of its environments (:func:`flutter_env._dense.rows_dot`).

An environment stops early with a status code: a termination (its state is
the last admissible substep's, and ``fail`` holds the failing state's
numbers for the message), or ``FALLBACK`` (the update was refused, or its
contour does not differ from the undeformed one in exactly the structure's
nodes): the caller takes that substep by the exact Python path and calls
again for the rest.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

from ..._dense import copy1, row_dot, rows_dot
from ..._numba import BLOCK, KERNEL_FAMILIES, jit, jit_helper, run_blocks
from ..._status import (
    STATUS_ADMISSIBLE,
    STATUS_BOUND,
    STATUS_COLLAPSE,
    STATUS_FALLBACK,
    STATUS_NON_FINITE,
    STATUS_OK,
)
from ...aero.lowrank_potential import paper_constant_real, potential_pair_change, scatter_potential_change
from ...aero.lowrank_update import backward_error, capacitance_solve, panel_columns, refine, update_matrices
from ...structure.kernels import point_checks, set_nodes

__all__ = [
    "BLOCK",
    "Geometry",
    "advance",
    "STATUS_OK",
    "STATUS_FALLBACK",
    "STATUS_NON_FINITE",
    "STATUS_BOUND",
    "STATUS_COLLAPSE",
    "STATUS_ADMISSIBLE",
]


# readings, as integers for the kernel
PRESSURE_PAPER, PRESSURE_BERNOULLI = 0, 1
NORMAL_BISECTOR, NORMAL_CHORD, NORMAL_UNDEFORMED = 0, 1, 2
FORCE_TRIBUTARY, FORCE_C3_CHORD2, FORCE_C3_CHORD1 = 0, 1, 2

#: Everything of one configuration the kernel needs besides the structure and
#: the per-environment arrays (built by :func:`geometry_of`).
Geometry = namedtuple(
    "Geometry",
    [
        "base",  # (n1,) undeformed nodes
        "moving",  # (k,) node index of each point
        "half_width",  # i
        "lo",  # (k,) rod ends z_{δ-i}, z_{δ+i}
        "hi",
        "rest",  # (k, 2) rest lengths
        "bound",  # (k,) displacement bound
        "inward0",  # (k,) undeformed inward normal at ξ*
        "chord_normal",  # (k,) -i (hi - lo)/|hi - lo|
        "watch",  # (nw,) nodes whose trapezoid weight changes (the end nodes of the changed panels)
        "watch_of_point",  # (k,) position of each moving node in ``watch``
        "W0",  # (n1,) undeformed trapezoid weights
        "QtW0",  # (n1,) Qᵀ W0
        "Q",  # (n1, n1) node-potential matrix
        "A",  # (n1, n1) undeformed panel matrix
        "B",  # (n1, n1) its inverse
        "norm_inf",
        "panel_base",  # (5, n) undeformed panel columns
        "rot",  # e^{-iα}
        "dt",
        "mass",
        "rho",
        "p_inf",
        "pressure",  # PRESSURE_*
        "normal",  # NORMAL_*
        "force_scale",  # FORCE_*
        "dphi_sign",
        "gauge_infinity",  # bool
        "tol",  # residual_tol
        "cond_max",  # capacitance_cond_max
    ],
)


@jit_helper
def _trapezoid_weight(nodes, j, rot):
    """W_j = ½(Re(Δz_{j-1} e^{-iα}) + Re(Δz_j e^{-iα})), Δz_k = z_{k+1} - z_k."""
    n = nodes.size - 1
    w = 0.0
    if j >= 1:
        w += 0.5 * ((nodes[j] - nodes[j - 1]) * rot).real
    if j < n:
        w += 0.5 * ((nodes[j + 1] - nodes[j]) * rot).real
    return w


@jit_helper
def _outward_normal_at(nodes, j):
    """The outward normal at node j (outward_node_normals' bisector, interior nodes)."""
    a = nodes[j] - nodes[j - 1]
    b = nodes[j + 1] - nodes[j]
    s = 1j * (a / abs(a)) + 1j * (b / abs(b))
    return s / abs(s)


@jit_helper
def _forces(geo, xi, v, gamma, dphi, nodes, E, f_inf, U, force, out):
    """FlutterModel.total_force: rods + p·n_in·ℓ + commanded force, per point."""
    rho = geo.rho
    for p in range(geo.moving.size):
        x = xi[p]
        F = 0.0 + 0.0j
        for j in range(2):
            zj = geo.lo[p] if j == 0 else geo.hi[p]
            d = zj - x
            r = abs(d)
            F += E * (r / geo.rest[p, j] - 1.0) * d / r
        dm = geo.moving[p]
        speed = abs(gamma[dm])
        if geo.pressure == PRESSURE_PAPER:
            pr = rho * (0.5 * speed**2 - geo.dphi_sign * dphi[p] + f_inf)
        else:
            tangent = -1j * _outward_normal_at(nodes, dm)
            grad = gamma[dm] * tangent
            vdg = (np.conj(v[p]) * grad).real
            pr = geo.p_inf + rho * (0.5 * U**2 - 0.5 * speed**2 - geo.dphi_sign * (dphi[p] - vdg))
        a = nodes[dm] - nodes[dm - 1]
        b = nodes[dm + 1] - nodes[dm]
        la, lb = abs(a), abs(b)
        if geo.normal == NORMAL_BISECTOR:
            s = -1j * (a / la + b / lb)
            n_in = s / abs(s)
        elif geo.normal == NORMAL_CHORD:
            n_in = geo.chord_normal[p]
        else:
            n_in = geo.inward0[p]
        if geo.force_scale == FORCE_TRIBUTARY:
            ell = 0.5 * (la + lb)
        elif geo.force_scale == FORCE_C3_CHORD2:
            ell = 8.0
        else:
            ell = 1.0
        out[p] = F + pr * n_in * ell + force[p]


@jit_helper
def _potential_terms(geo, nodes, gamma, dphi, phi_fs, phi_w, W_w):
    """φ at the watch nodes and Ψ = Σ W_j φ_j of ``nodes`` (φ = φ_fs + Qγ + δφ);
    ``W_w`` receives the watch nodes' new weights."""
    Q, watch = geo.Q, geo.watch
    n1 = nodes.size
    psi = row_dot(geo.QtW0, gamma)
    for j in range(n1):
        psi += geo.W0[j] * (phi_fs[j] + dphi[j])
    for s in range(watch.size):
        j = watch[s]
        qg = row_dot(Q[j], gamma)
        w = _trapezoid_weight(nodes, j, geo.rot)
        W_w[s] = w
        dw = w - geo.W0[j]
        psi += dw * (qg + phi_fs[j] + dphi[j])
        phi_w[s] = phi_fs[j] + qg + dphi[j]
    return psi


@jit_helper
def _lift_gamma_term(geo, nodes, gamma, W_w):
    """Σ_j W_j γ_j²/2 with the new weights (W0 outside the watch nodes)."""
    acc = 0.0
    for j in range(nodes.size):
        acc += geo.W0[j] * gamma[j] * gamma[j]
    for s in range(geo.watch.size):
        j = geo.watch[s]
        acc += (W_w[s] - geo.W0[j]) * gamma[j] * gamma[j]
    return 0.5 * acc


@jit
def advance(
    blk_lo,
    blk_hi,
    geo,
    st,
    n_sub,
    active,
    xi,
    v,
    gamma,
    phi_pts,
    dphi_pts,
    psi,
    phi_watch,
    W_watch,
    lift,
    nstep,
    fs,
    U,
    E,
    f_inf,
    b0,
    g0,
    phi_fs,
    damping,
    force,
    check_admissible,
    limit,
    v_scale,
    phi_scale,
    dphi_scale,
    phi_eq,
    rec_lift,
    rec_v,
    rec_xi,
    rec_phi,
    rec_dphi,
    status,
    n_done,
    fail,
    fail_xi,
    fail_v,
    fail_phi,
    fail_dphi,
    stats,
):
    """Advance the ``active`` environments by up to ``n_sub`` substeps in place.

    Per environment e (arrays with a leading axis N): state ξ, v_{n-1/2},
    γ, φ and dφ/dt at the points, Ψ, φ and W at the watch nodes, L, n; free
    stream (fs = U∞e^{-iα}, U∞), E, f∞, b and γ₀ of the undeformed system at
    its U∞, φ_fs; controls (damping c ≥ 0, commanded force), held over the
    call. Admissible set (``check_admissible``): |v|/v_scale, |φ - φ_eq|/phi_scale,
    |dφ/dt|/dphi_scale ≤ ``limit`` per component and a finite lift. Records
    per substep: the lift, v_{n+1/2}, ξ, φ and dφ/dt at the points. Returns via ``status`` (STATUS_*),
    ``n_done`` (substeps taken), ``fail`` (N, 4): the failing state's t,
    point, value, lift, and its ξ, v, φ, dφ/dt per point (``fail_xi``, ...);
    ``stats`` (N, 3): the largest η and cond₁ K accepted, refinements taken.
    """
    N = xi.shape[0]
    n1 = geo.base.size
    n = n1 - 1
    k = geo.moving.size
    r = st.R.size
    c = st.C.size
    m = st.rows_out.size
    P = st.pq.size
    nw = geo.watch.size
    pr = r + c
    big = max(n, m)
    dt, mass = geo.dt, geo.mass
    for blk in range(blk_lo, blk_hi):
        e0 = blk * BLOCK
        e1 = min(N, e0 + BLOCK)
        nb = e1 - e0
        # block workspace (allocated once per call, not per substep)
        nodes_old = np.empty((nb, n1), dtype=np.complex128)
        nodes_new = np.empty((nb, n1), dtype=np.complex128)
        cols = np.empty((nb, 5, n))
        D_R = np.empty((nb, r, n1))
        WT = np.empty((nb * c, m))
        db_R = np.empty((nb, r))
        ZW = np.empty((n1, nb * c))
        Zs = np.empty((nb, pr, n1))
        K = np.empty((pr, pr))
        Kinv = np.empty((nb, pr, pr))
        vv = np.empty(pr)
        ww = np.empty(pr)
        G = np.empty((nb, n1))
        AG = np.empty((n1, nb))
        Ag = np.empty(n1)
        res = np.empty(n1)
        tmp = np.empty(n1)
        tmp2 = np.empty(n1)
        ta = np.empty(big)
        tb = np.empty(big)
        rowtab = np.empty((2, n1))
        coltab = np.empty((2, m, c))
        dphi = np.empty(n1)
        ap_cand = np.empty(st.cand.size, dtype=np.complex128)
        args = st.pbase.copy()  # patched in place each substep (potential_pair_change)
        qa = np.empty(P)
        qb = np.empty(P)
        arg_e = np.empty(n)
        nbuf = np.empty((2, 2 * st.M.size * n1 + st.node_cache.shape[1]))
        nwork = np.empty((5, st.pnodal.size))
        Ft = np.empty(k, dtype=np.complex128)
        v_new = np.empty((nb, k), dtype=np.complex128)
        xi_new = np.empty((nb, k), dtype=np.complex128)
        phi_w = np.empty(nw)
        W_w = np.empty(nw)
        dp_new = np.empty(k)
        run = np.zeros(nb, dtype=np.bool_)
        for b in range(nb):
            e = e0 + b
            run[b] = active[e]
            status[e] = STATUS_OK
            n_done[e] = 0
            copy1(nodes_old[b], geo.base)
            set_nodes(geo, xi[e], nodes_old[b])
        for s in range(n_sub):
            any_run = False
            # phase A: forces, leapfrog, new contour, the changed rows and columns
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                any_run = True
                _forces(geo, xi[e], v[e], gamma[e], dphi_pts[e], nodes_old[b], E[e], f_inf[e], U[e], force[e], Ft)
                for p in range(k):
                    c_p = damping[e, p]
                    if nstep[e] == 0:
                        v_new[b, p] = v[e, p] + 0.5 * dt * (Ft[p] - c_p * v[e, p]) / mass
                    else:
                        h = 0.5 * dt * c_p / mass
                        v_new[b, p] = (v[e, p] * (1.0 - h) + dt * Ft[p] / mass) / (1.0 + h)
                    xi_new[b, p] = xi[e, p] + dt * v_new[b, p]
                copy1(nodes_new[b], geo.base)
                set_nodes(geo, xi_new[b], nodes_new[b])
                # the structure's node set must be exactly the changed one
                same = True
                for j in range(st.M.size):
                    if nodes_new[b, st.M[j]] == geo.base[st.M[j]]:
                        same = False
                if not same:
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                cb = cols[b]
                pbase = geo.panel_base
                panel_columns(
                    nodes_new[b],
                    st.R,
                    pbase[0],
                    pbase[1],
                    pbase[2],
                    pbase[3],
                    pbase[4],
                    cb[0],
                    cb[1],
                    cb[2],
                    cb[3],
                    cb[4],
                )
                update_matrices(
                    nodes_new[b],
                    st,
                    cb[0],
                    cb[1],
                    cb[2],
                    cb[3],
                    cb[4],
                    fs[e],
                    b0[e],
                    D_R[b],
                    WT[b * c : (b + 1) * c],
                    db_R[b],
                    ta,
                    tb,
                    rowtab,
                    coltab,
                )
            if not any_run:
                break
            # phase B: B_out · W for the block
            rows_dot(st.B_out, WT, ZW)
            # phase C: the capacitance solves
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                cond = capacitance_solve(st, D_R[b], db_R[b], ZW, b * c, g0[e], Zs[b], K, Kinv[b], vv, ww, G[b])
                if not (cond <= geo.cond_max):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                elif cond > stats[e, 1]:
                    stats[e, 1] = cond
            # phase D: A · γ for the block
            rows_dot(geo.A, G, AG)
            # phase E: backward error, potentials, lift, checks
            for b in range(nb):
                if not run[b]:
                    continue
                e = e0 + b
                g = G[b]
                WTb = WT[b * c : (b + 1) * c]
                for i in range(n1):
                    Ag[i] = AG[i, b]
                eta = backward_error(st, b0[e], db_R[b], D_R[b], WTb, g, Ag, geo.norm_inf, res)
                if not (eta <= geo.tol) and np.isfinite(eta):
                    eta = refine(
                        st,
                        geo.A,
                        geo.B,
                        b0[e],
                        db_R[b],
                        D_R[b],
                        WTb,
                        Zs[b],
                        Kinv[b],
                        geo.norm_inf,
                        g,
                        vv,
                        ww,
                        res,
                        Ag,
                        tmp,
                        tmp2,
                    )
                    stats[e, 2] += 1.0
                if not (eta <= geo.tol):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                if eta > stats[e, 0]:
                    stats[e, 0] = eta
                cb = cols[b]
                nd = nodes_new[b]
                if not potential_pair_change(
                    nd, g, st, cb[0], cb[1], cb[2], cb[3], cb[4], ap_cand, args, qa, qb, arg_e, nbuf, nwork
                ):
                    status[e] = STATUS_FALLBACK
                    run[b] = False
                    continue
                dphi[:] = 0.0
                scatter_potential_change(nd, g, st, qa, qb, fs[e], phi_fs[e], dphi)
                psi_new = _potential_terms(geo, nd, g, dphi, phi_fs[e], phi_w, W_w)
                if geo.gauge_infinity:
                    shift = paper_constant_real(nd, g)
                    sum_w = 0.0
                    for j in range(n1):
                        sum_w += geo.W0[j]
                    for q in range(nw):
                        sum_w += W_w[q] - geo.W0[geo.watch[q]]
                    psi_new -= shift * sum_w
                    for q in range(nw):
                        phi_w[q] -= shift
                t_new = (nstep[e] + 1) * dt
                # the lift, ρ (Σ W γ²/2 - Σ W dφ/dt)
                L_new = _lift_gamma_term(geo, nd, g, W_w)
                psi_old = psi[e]
                for q in range(nw):
                    psi_old += (W_w[q] - W_watch[e, q]) * phi_watch[e, q]
                L_new -= (psi_new - psi_old) / dt
                L_new *= geo.rho
                for p in range(k):
                    dp_new[p] = (phi_w[geo.watch_of_point[p]] - phi_pts[e, p]) / dt
                # the model's checks (FlutterModel._check), in its order
                code = STATUS_OK
                fp = 0
                fval = 0.0
                finite = True
                for p in range(k):
                    x, vn = xi_new[b, p], v_new[b, p]
                    if not (
                        np.isfinite(x.real) and np.isfinite(x.imag) and np.isfinite(vn.real) and np.isfinite(vn.imag)
                    ):
                        finite = False
                for j in range(n1):
                    if not np.isfinite(g[j]):
                        finite = False
                if not finite:
                    code = STATUS_NON_FINITE
                if code == STATUS_OK:
                    code, fp, fval = point_checks(geo, xi_new[b])
                if code == STATUS_OK and check_admissible:
                    inside = np.isfinite(L_new)
                    for p in range(k):
                        vp = v_new[b, p]
                        ph = phi_w[geo.watch_of_point[p]]
                        if not (
                            abs(vp.real / v_scale[p]) <= limit
                            and abs(vp.imag / v_scale[p]) <= limit
                            and abs((ph - phi_eq[e, p]) / phi_scale[p]) <= limit
                            and abs(dp_new[p] / dphi_scale[p]) <= limit
                        ):
                            inside = False
                    if not inside:
                        code = STATUS_ADMISSIBLE
                if code != STATUS_OK:
                    status[e] = code
                    fail[e, 0] = t_new
                    fail[e, 1] = fp
                    fail[e, 2] = fval
                    fail[e, 3] = L_new
                    for p in range(k):
                        fail_xi[e, p] = xi_new[b, p]
                        fail_v[e, p] = v_new[b, p]
                        fail_phi[e, p] = phi_w[geo.watch_of_point[p]]
                        fail_dphi[e, p] = dp_new[p]
                    run[b] = False
                    continue
                # commit the substep
                for p in range(k):
                    phi_pts[e, p] = phi_w[geo.watch_of_point[p]]
                    dphi_pts[e, p] = dp_new[p]
                    xi[e, p] = xi_new[b, p]
                    v[e, p] = v_new[b, p]
                    rec_v[e, s, p] = v_new[b, p]
                    rec_xi[e, s, p] = xi_new[b, p]
                    rec_phi[e, s, p] = phi_pts[e, p]
                    rec_dphi[e, s, p] = dp_new[p]
                copy1(gamma[e], g)
                psi[e] = psi_new
                for q in range(nw):
                    phi_watch[e, q] = phi_w[q]
                    W_watch[e, q] = W_w[q]
                lift[e] = L_new
                rec_lift[e, s] = L_new
                nstep[e] += 1
                n_done[e] = s + 1
                copy1(nodes_old[b], nodes_new[b])


# -- the Python side -----------------------------------------------------------------


def trapezoid_weights(nodes: np.ndarray, alpha: float) -> np.ndarray:
    """W_j of the lift quadrature: ½(Re(Δz_{j-1}e^{-iα}) + Re(Δz_j e^{-iα}))."""
    dx = (np.diff(nodes) * np.exp(-1j * alpha)).real
    w = np.zeros(nodes.size)
    w[:-1] += 0.5 * dx
    w[1:] += 0.5 * dx
    return w


_PRESSURE = {"paper": PRESSURE_PAPER, "bernoulli": PRESSURE_BERNOULLI}
_NORMAL = {"bisector": NORMAL_BISECTOR, "chord": NORMAL_CHORD, "undeformed": NORMAL_UNDEFORMED}
_FORCE = {"tributary": FORCE_TRIBUTARY, "c3_chord2": FORCE_C3_CHORD2, "c3_chord1": FORCE_C3_CHORD1}


def supports(config) -> bool:
    """Whether the compiled stepper implements the configuration's readings."""
    return config.speed == "gamma"


def displaced_structure(model, engine):
    """The fast engine's structure for the node set that differs from the
    undeformed airfoil when every moving point is displaced (None: too many)."""
    return engine.structure(model.segment.changed_nodes())


def geometry_of(model, engine, st) -> Geometry:
    """The :data:`Geometry` of a model and its fast engine (for structure ``st``)."""
    cfg = model.config
    base = model.base_nodes
    watch = st.C.copy()
    pos = {int(j): i for i, j in enumerate(watch)}
    W0 = trapezoid_weights(base, cfg.alpha)
    seg = model.segment
    chord = seg.hi - seg.lo
    return Geometry(
        base=base.copy(),
        moving=model.moving.astype(np.int64),
        half_width=int(cfg.half_width),
        lo=seg.lo.copy(),
        hi=seg.hi.copy(),
        rest=np.ascontiguousarray(seg.rest, dtype=float),
        bound=np.asarray(seg.bound, dtype=float).copy(),
        inward0=seg.undeformed_inward.copy(),
        chord_normal=-1j * chord / np.abs(chord),
        watch=watch,
        watch_of_point=np.array([pos[int(d)] for d in model.moving], dtype=np.int64),
        W0=W0,
        QtW0=np.ascontiguousarray(engine.Q.T @ W0),
        Q=engine.Q,
        A=engine.A,
        B=engine.B,
        norm_inf=float(engine.norm_inf),
        panel_base=engine.panel_base,
        rot=complex(np.exp(-1j * cfg.alpha)),
        dt=float(cfg.dt),
        mass=float(cfg.mass),
        rho=float(cfg.rho),
        p_inf=float(cfg.p_inf),
        pressure=_PRESSURE[cfg.pressure],
        normal=_NORMAL[cfg.normal],
        force_scale=_FORCE[cfg.force_scale],
        dphi_sign=float(cfg.dphi_sign),
        gauge_infinity=cfg.phi_gauge == "infinity",
        tol=float(engine.residual_tol),
        cond_max=float(engine.capacitance_cond_max),
    )


class Run:
    """The compiled stepper's arrays for N environments of one configuration.

    ``model``: a :class:`~flutter_env.models.FlutterModel` of the configuration
    on the fast engine (its engine's factorisation is shared, read only).
    Environment e's state is loaded from a ModelState (:meth:`load`) and read
    back as one (:meth:`state`); :meth:`run` advances the selected ones.
    """

    def __init__(self, model, N: int):
        engine = model.engine
        st = displaced_structure(model, engine)
        if st is None:
            raise ValueError("the moving points change too many nodes for a low-rank update")
        self.engine = engine
        self.st = st
        self.geo = geometry_of(model, engine, st)
        self.N = N = int(N)
        k, n1, nw = model.k, model.base_nodes.size, st.C.size
        self.k, self.n1, self.nw = k, n1, nw
        self.xi = np.zeros((N, k), dtype=complex)
        self.v = np.zeros((N, k), dtype=complex)
        self.gamma = np.zeros((N, n1))
        self.phi_pts = np.zeros((N, k))
        self.dphi_pts = np.zeros((N, k))
        self.psi = np.zeros(N)
        self.phi_watch = np.zeros((N, nw))
        self.W_watch = np.zeros((N, nw))
        self.lift = np.zeros(N)
        self.nstep = np.zeros(N, dtype=np.int64)
        self.fs = np.zeros(N, dtype=complex)
        self.U = np.zeros(N)
        self.E = np.zeros(N)
        self.f_inf = np.zeros(N)
        self.b0 = np.zeros((N, n1))
        self.g0 = np.zeros((N, n1))
        self.phi_fs = np.zeros((N, n1))
        self.damping = np.zeros((N, k))
        self.force = np.zeros((N, k), dtype=complex)
        self.check_admissible = False
        self.limit = np.inf
        self.v_scale = np.ones(k)
        self.phi_scale = np.ones(k)
        self.dphi_scale = np.ones(k)
        self.phi_eq = np.zeros((N, k))
        self.status = np.zeros(N, dtype=np.int64)
        self.n_done = np.zeros(N, dtype=np.int64)
        self.fail = np.zeros((N, 4))
        self.fail_xi = np.zeros((N, k), dtype=complex)
        self.fail_v = np.zeros((N, k), dtype=complex)
        self.fail_phi = np.zeros((N, k))
        self.fail_dphi = np.zeros((N, k))
        self.stats = np.zeros((N, 3))
        self._rec_size = 0
        self._alpha = model.config.alpha
        self._free = {}

    def set_parameters(self, e: int, config) -> None:
        """Environment e's free stream, E and f∞ (the engine's b, γ₀ at its U∞)."""
        U = float(config.U_inf)
        got = self._free.get(U)
        if got is None:
            b, g = self.engine.free_stream(U)
            fs = U * np.exp(-1j * self._alpha)
            got = (fs, b, g, (fs * self.engine.nodes).real)
            if len(self._free) > 4 * self.N + 64:
                self._free.clear()
            self._free[U] = got
        self.fs[e], self.b0[e], self.g0[e], self.phi_fs[e] = got
        self.U[e] = U
        self.E[e] = config.E
        self.f_inf[e] = 0.5 * config.U_inf**2 + config.p_inf / config.rho

    def load(self, e: int, state) -> None:
        """Copy a ModelState into environment e's arrays."""
        self.xi[e] = state.xi
        self.v[e] = state.v_half
        self.gamma[e] = state.gamma
        self.phi_pts[e] = state.phi_points
        self.dphi_pts[e] = state.dphi_dt_points
        self.lift[e] = state.lift
        self.nstep[e] = state.n
        if state.phi_weighted is None:
            self.psi[e] = np.nan  # the next lift is not defined (compute_lift was off)
            self.phi_watch[e] = np.nan
            self.W_watch[e] = np.nan
        else:
            self.psi[e] = state.phi_weighted
            self.phi_watch[e] = state.phi_watch
            self.W_watch[e] = state.weight_watch

    def state(self, e: int, model_state_cls, dt: float):
        """Environment e's state as a ModelState (node potentials not kept: None)."""
        n = int(self.nstep[e])
        return model_state_cls(
            t=n * dt,
            n=n,
            xi=self.xi[e].copy(),
            v_half=self.v[e].copy(),
            gamma=self.gamma[e].copy(),
            phi_points=self.phi_pts[e].copy(),
            dphi_dt_points=self.dphi_pts[e].copy(),
            phi_nodes=None,
            dphi_dt_nodes=None,
            lift=float(self.lift[e]),
            phi_weighted=float(self.psi[e]),
            phi_watch=self.phi_watch[e].copy(),
            weight_watch=self.W_watch[e].copy(),
        )

    def set_admissible(self, limit, v_scale, phi_scale, dphi_scale) -> None:
        """The admissible set of the environments (None: no check)."""
        if limit is None:
            self.check_admissible = False
            return
        self.check_admissible = True
        self.limit = float(limit)
        self.v_scale = np.ascontiguousarray(v_scale, dtype=float)
        self.phi_scale = np.ascontiguousarray(phi_scale, dtype=float)
        self.dphi_scale = np.ascontiguousarray(dphi_scale, dtype=float)

    def _records(self, n_sub: int):
        if self._rec_size < n_sub:
            N, k = self.N, self.k
            self.rec_lift = np.zeros((N, n_sub))
            self.rec_v = np.zeros((N, n_sub, k), dtype=complex)
            self.rec_xi = np.zeros((N, n_sub, k), dtype=complex)
            self.rec_phi = np.zeros((N, n_sub, k))
            self.rec_dphi = np.zeros((N, n_sub, k))
            self._rec_size = n_sub

    def run(self, n_sub: int, active: np.ndarray) -> None:
        """Advance the ``active`` environments by up to ``n_sub`` substeps
        (results in ``status``, ``n_done``, the records and ``fail``)."""
        self._records(n_sub)
        run_blocks(
            advance,
            (self.xi.shape[0] + BLOCK - 1) // BLOCK,
            self.geo,
            self.st,
            int(n_sub),
            active,
            self.xi,
            self.v,
            self.gamma,
            self.phi_pts,
            self.dphi_pts,
            self.psi,
            self.phi_watch,
            self.W_watch,
            self.lift,
            self.nstep,
            self.fs,
            self.U,
            self.E,
            self.f_inf,
            self.b0,
            self.g0,
            self.phi_fs,
            self.damping,
            self.force,
            self.check_admissible,
            self.limit,
            self.v_scale,
            self.phi_scale,
            self.dphi_scale,
            self.phi_eq,
            self.rec_lift,
            self.rec_v,
            self.rec_xi,
            self.rec_phi,
            self.rec_dphi,
            self.status,
            self.n_done,
            self.fail,
            self.fail_xi,
            self.fail_v,
            self.fail_phi,
            self.fail_dphi,
            self.stats,
        )


KERNEL_FAMILIES[advance] = "quasi-steady model"  # (its first call says so when it compiles: _numba.compile_notice)
