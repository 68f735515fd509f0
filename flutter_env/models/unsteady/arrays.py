"""The compiled paths' arrays of one unsteady configuration about its undeformed contour,
shared by the exact engine (:mod:`.fast`) and the transpiration engine
(:mod:`.transpiration`): :data:`UGeometry` and :func:`flow_geometry`."""

from __future__ import annotations

from collections import namedtuple

import numpy as np
import scipy.linalg

from ...aero.panel import collocation_points, influence_matrix, panel_directions
from ...aero.wake import panel_potential, panel_velocity

__all__ = ["PITCH_RANGE", "FlowArrays", "UGeometry", "flow_arrays", "flow_geometry"]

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


FlowArrays = namedtuple(
    "FlowArrays", ["zc", "e", "L", "c0", "h", "u0", "A_u", "B_u", "Kw", "Pw", "A_w", "B_w", "rates", "Cn", "Cp"]
)


def flow_arrays(flow, z) -> FlowArrays:
    """The arrays of an :class:`~flutter_env.aero.unsteady.UnsteadyFlow` (body-frame wake) about
    the contour z that every compiled path reads: collocation points, directions, lengths,
    circulation weights c, the newest slot's length h and Kelvin's column u, the
    Kelvin-eliminated matrix A_u = A + u cᵀ and its inverse, the slots' normal influence Kw and
    node potential Pw per unit circulation (their ends A_w, B_w), the far wake's rates and
    coefficients (empty without one)."""
    if flow.config.wake != "body":
        raise ValueError("the compiled paths need the body-frame wake (wake='body')")
    n1 = z.size
    n = n1 - 1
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
    far = flow.far
    if far is not None:
        rates, Cn, Cp = far.rates, far.coefficients["normal"], far.coefficients["potential"]
    else:
        rates, Cn, Cp = np.zeros(0), np.zeros((n, 0)), np.zeros((n1, 0))
    return FlowArrays(zc, e, L, c0, h, u0, A_u, B_u, Kw, Pw, A_w, B_w, rates, Cn, Cp)


def flow_geometry(model, Q, panel_base, tol=0.0, cond_max=0.0) -> UGeometry:
    """The compiled paths' arrays of one unsteady configuration about its undeformed
    contour (``model`` an :class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel`,
    body-frame wake): the Kelvin-eliminated matrix A_u and its inverse, the wake slots' and
    the far wake's influences, the section's matrices; ``Q`` the sheet's node potentials
    per unit γ, ``panel_base`` the fast engine's panel columns (the exact path's pair
    kernels; the transpiration path passes an empty array)."""
    cfg = model.config
    flow = model.flow
    z = model.base_nodes
    fa = flow_arrays(flow, z)
    zc, e, c0, h, u0, A_u, B_u = fa.zc, fa.e, fa.c0, fa.h, fa.u0, fa.A_u, fa.B_u
    Kw, Pw, A_w, B_w, rates, Cn, Cp = fa.Kw, fa.Pw, fa.A_w, fa.B_w, fa.rates, fa.Cn, fa.Cp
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
    return UGeometry(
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
        Q=np.ascontiguousarray(Q),
        norm_inf=float(np.max(np.sum(np.abs(A_u), axis=1))),
        panel_base=np.ascontiguousarray(panel_base),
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
        tol=float(tol),
        cond_max=float(cond_max),
    )
