"""The compiled path of the typical section with a hinged trailing-edge flap: whole control
steps of N environments in one call (:func:`~flutter_env.models.unsteady.kernel_flap.advance_flap`),
with the numbers of the dense :class:`~flutter_env.models.unsteady.flap_model.FlapSectionModel`
in its transpiration form (body-frame wake) to rounding.

The transpiration form keeps the contour undeformed: the flap's deflection β turns the
normals of its panels (−β aft of the hinge, the hinge panel's own angle) where the wall
condition meets the onset flow and where the pressure acts, the wall moves at −iβ̇ (z − z_h)
at the fixed nodes, and the hinge moment is the pressures' moment on the deflected flap. The
Kelvin-eliminated matrix A_u is then fixed, so its inverse is folded into the node-potential
matrix once (Q B_u) and a substep is one product per block of environments plus the wake's
fixed influences: no matrix is ever updated. docs/flap_design/flap_design.md measures this
form against the exact (moving-contour) flow: the coupled flutter speed within 2.1 % on
NACA 0002 and the limit cycles within 0.1° where the flap is free.

Each environment carries its own springs and structural damping (``sec_par``, set by
:meth:`FlapRun.set_speed` for another flight speed), a commanded hinge damper (``hinge_c``,
dimensional, added to the structure's: the semi-active actuator) and its own gust.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..._numba import BLOCK, KERNEL_FAMILIES, run_blocks
from ...aero.panel import node_potential_matrix, paper_constant_weights
from ...structure.flap import FlapBody
from .arrays import PITCH_RANGE, flow_arrays
from .fast import assign_gust
from .flap_model import FlapSectionModel
from .kernel_flap import advance_flap
from .transpiration import MAX_ROTATION

__all__ = ["FGeometry", "FlapRun", "flap_geometry"]

FGeometry = namedtuple(
    "FGeometry",
    [
        "base",  # (n+1,) the undeformed nodes (body frame)
        "zc0",  # (n,) the panels' midpoints
        "e0",  # (n,) their directions
        "L0",  # (n,) their lengths
        "u0",  # (n+1,) Kelvin's column (the fast path's u)
        "ell0",  # the newest wake slot's length U∞Δt
        "QB",  # (n+1, n+1) Q B_u: the sheet's node potentials per unit right-hand side
        "wc",  # (n+1,) B_uᵀ c: the body circulation per unit right-hand side
        "B_u",  # (n+1, n+1)
        "A_u",
        "Kw",  # (n, N_w) the slots' normal influence per unit circulation
        "Pw",  # (n+1, N_w) their node potentials
        "rates",  # (r,) the far wake's
        "Cn",
        "Cp",
        "log_src",  # (n+1,) ln(|z - z_s|/R_s): the interior source's potential per unit Q/2π
        "z_src",
        "z_ref",  # the pitch axis
        "z_h",  # the hinge
        "aft",  # (n+1,) bool: the node turns with the flap
        "R",  # the panels with a node aft of the hinge (sorted)
        "share",  # (n,) each panel's share aft of the hinge
        "t0",  # (n,) that part's ends as fractions of the panel
        "t1",
        "max_rotation",
        "U",
        "rho",
        "p_inf",
        "dt",
        "M",  # (3, 3) the mass matrix
        "Minv",
        "beta",  # the cubic pitch spring's coefficient
        "freeplay",
        "alpha0",
        "pitch_max",
    ],
)


def flap_geometry(model: FlapSectionModel) -> FGeometry:
    """The compiled path's arrays of a :class:`FlapSectionModel` (transpiration fidelity,
    body-frame wake)."""
    if not isinstance(model, FlapSectionModel):
        raise TypeError(f"model must be a FlapSectionModel, got {type(model).__name__}")
    if model.fidelity != "transpiration":
        raise ValueError(
            f'the compiled flap path is the transpiration form: fidelity="transpiration", got {model.fidelity!r}'
        )
    flow = model.flow
    z = flow.base
    fa = flow_arrays(flow, z)
    Q = node_potential_matrix(z, flow.lower) - paper_constant_weights(z)[None, :]
    QB = Q @ fa.B_u
    hinge = model.hinge
    share = np.asarray(hinge.share, dtype=float)
    R = np.flatnonzero(hinge.moving[:-1] | hinge.moving[1:]).astype(np.int64)
    body = model.body
    sec = body.params
    return FGeometry(
        base=np.ascontiguousarray(z, dtype=complex),
        zc0=np.ascontiguousarray(fa.zc),
        e0=np.ascontiguousarray(fa.e),
        L0=np.ascontiguousarray(fa.L),
        u0=np.ascontiguousarray(fa.u0),
        ell0=float(fa.h),
        QB=np.ascontiguousarray(QB),
        wc=np.ascontiguousarray(fa.B_u.T @ fa.c0),
        B_u=np.ascontiguousarray(fa.B_u),
        A_u=np.ascontiguousarray(fa.A_u),
        Kw=np.ascontiguousarray(fa.Kw),
        Pw=np.ascontiguousarray(fa.Pw),
        rates=np.ascontiguousarray(fa.rates),
        Cn=np.ascontiguousarray(fa.Cn),
        Cp=np.ascontiguousarray(fa.Cp),
        log_src=np.ascontiguousarray(np.log(np.abs(z - flow.z_src) / flow.R_src)),
        z_src=complex(flow.z_src),
        z_ref=complex(flow.z_ref),
        z_h=complex(hinge.z_h),
        aft=np.ascontiguousarray(hinge.moving, dtype=np.bool_),
        R=R,
        share=np.ascontiguousarray(share),
        t0=np.ascontiguousarray(hinge._t0, dtype=float),
        t1=np.ascontiguousarray(hinge._t1, dtype=float),
        max_rotation=float(MAX_ROTATION),
        U=float(flow.config.U_inf),
        rho=float(flow.config.rho),
        p_inf=float(flow.config.p_inf),
        dt=float(flow.config.dt),
        M=np.ascontiguousarray(body.M),
        Minv=np.ascontiguousarray(np.linalg.inv(body.M)),
        beta=float(sec.beta_alpha),
        freeplay=float(sec.freeplay),
        alpha0=float(sec.alpha0),
        pitch_max=PITCH_RANGE,
    )


def _body_row(body: FlapBody) -> np.ndarray:
    return np.concatenate([[body.k_h, body.k_alpha, body.K[2, 2]], body.C.ravel()])


class FlapRun:
    """The compiled flap path's arrays for N environments of one :class:`FlapSectionModel`
    (transpiration fidelity, body-frame wake). :meth:`load` copies a dense model's state into
    an environment; :meth:`run` advances the active ones."""

    def __init__(self, model: FlapSectionModel, N: int, pitch_max: float | None = None):
        self.geo = flap_geometry(model)
        if pitch_max is not None:
            if not 0.0 < pitch_max <= PITCH_RANGE:
                raise ValueError(f"pitch_max must lie in (0, {PITCH_RANGE}] rad, got {pitch_max!r}")
            self.geo = self.geo._replace(pitch_max=float(pitch_max))
        self._system = model.system
        self._scales = (model.b, model.rho, model.U_inf)
        self.N = N = int(N)
        n1 = self.geo.base.size
        NW = self.geo.Pw.shape[1]
        self.q = np.zeros((N, 3))
        self.qd = np.zeros((N, 3))
        self.qdd = np.zeros((N, 3))
        self.rhs = np.zeros((N, n1))
        self.circ = np.zeros(N)
        self.G = np.zeros((N, NW))
        self.mom = np.zeros((N, self.geo.rates.size))
        self.phi1 = np.zeros((N, n1))
        self.phi0 = np.zeros((N, n1))
        self.nstep = np.zeros(N, dtype=np.int64)
        self.sec_force = np.zeros((N, 3))
        self.lift = np.zeros(N)
        self.moment = np.zeros(N)
        self.sec_par = np.tile(_body_row(model.body), (N, 1))
        self.hinge_c = np.zeros(N)
        self.gust_code = np.zeros(N, dtype=np.int64)
        self.gust_par = np.zeros((N, 7))
        self.gust_samples = np.zeros((N, 2))
        self.status = np.zeros(N, dtype=np.int64)
        self.n_done = np.zeros(N, dtype=np.int64)
        self.fail = np.zeros((N, 4))
        self._rec = 0

    def set_speed(self, e: int, U_star: float) -> None:
        """Environment e flies at U/(b ω_α) = ``U_star`` (U∞ and the flow fixed: the springs
        and structural damping of ω_α = U∞/(b U_star); the mass matrix does not change). Its
        acceleration is made consistent with the new springs (and the environment's hinge damper
        as it is set now)."""
        U_star = float(U_star)
        if not (math.isfinite(U_star) and U_star > 0):
            raise ValueError(f"U_star must be a finite number > 0, got {U_star!r}")
        b, rho, U_inf = self._scales
        body = FlapBody(self._system, b, rho, U_inf / (b * U_star))
        self.sec_par[e] = _body_row(body)
        self.qdd[e] = self._accel(e)

    def _accel(self, e: int) -> np.ndarray:
        g, sp = self.geo, self.sec_par[e]
        C = sp[3:].reshape(3, 3)
        q, qd = self.q[e], self.qd[e]
        s = q[1] - g.alpha0
        d = s - g.freeplay if s > g.freeplay else (s + g.freeplay if s < -g.freeplay else 0.0)
        springs = np.array([sp[0] * q[0], sp[1] * (d + g.beta * d**3), sp[2] * q[2]])
        r = self.sec_force[e] - C @ qd - springs
        r[2] -= self.hinge_c[e] * qd[2]
        return g.Minv @ r

    def set_gust(self, e: int, gust) -> None:
        """Environment e's gust: a :class:`~flutter_env.aero.inflow.Gust` or None."""
        assign_gust(self, e, gust)

    def load(self, e: int, model: FlapSectionModel) -> None:
        """Copy a dense model's state (its flow included) into environment e."""
        fl = model.flow.state
        self.q[e], self.qd[e], self.qdd[e] = model.q, model.qd, model.a
        self.sec_force[e] = model.F
        self.rhs[e] = self.geo.A_u @ fl.gamma
        self.circ[e] = fl.circulation
        self.G[e] = fl.wake_G
        if self.mom.shape[1]:
            self.mom[e] = fl.far_moments
        hist = fl.phi_hist
        self.phi1[e] = hist[0]
        self.phi0[e] = hist[1] if len(hist) > 1 else hist[0]
        self.nstep[e] = fl.n if len(hist) > 1 else 0
        self.lift[e], self.moment[e] = model.last.lift, model.last.moment

    def _records(self, n_sub: int) -> None:
        if self._rec < n_sub:
            N = self.N
            self.rec_q = np.zeros((N, n_sub, 3))
            self.rec_qd = np.zeros((N, n_sub, 3))
            self.rec_lift = np.zeros((N, n_sub))
            self.rec_hinge = np.zeros((N, n_sub))
            self._rec = n_sub

    def run(self, n_sub: int, active: np.ndarray) -> None:
        """Advance the ``active`` environments (bool (N,)) by up to ``n_sub`` substeps; each
        stops early at a failure (``status``, ``fail``); ``n_done`` says how far each came."""
        self._records(n_sub)
        run_blocks(
            advance_flap,
            (self.N + BLOCK - 1) // BLOCK,
            self.geo,
            int(n_sub),
            np.asarray(active, dtype=np.bool_),
            self.q,
            self.qd,
            self.qdd,
            self.rhs,
            self.circ,
            self.G,
            self.mom,
            self.phi1,
            self.phi0,
            self.nstep,
            self.sec_force,
            self.lift,
            self.moment,
            self.sec_par,
            self.hinge_c,
            self.gust_code,
            self.gust_par,
            self.gust_samples,
            self.rec_q,
            self.rec_qd,
            self.rec_lift,
            self.rec_hinge,
            self.status,
            self.n_done,
            self.fail,
        )


KERNEL_FAMILIES[advance_flap] = "flap section, transpiration"
