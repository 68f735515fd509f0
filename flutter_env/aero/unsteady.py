"""The unsteady linear-vortex panel method: a time-stepping flow about a
moving, deforming airfoil with a shed wake (Basu & Hancock 1978; Katz &
Plotkin, *Low-Speed Aerodynamics*, 2nd ed., ch. 13).

Frames and motion. The airfoil's nodes z are given in its body frame (the
frame of the undeformed contour). The body frame moves in the inertial one
by pitch α (nose up, radians) about the reference point z_ref and plunge h
(positive down, Theodorsen's convention):

    Z = z_ref - i h + (z - z_ref) e^{-iα},

so a body point moves with V_b = -iḣ - iα̇ (Z - z_ref + ih). The free stream
is U∞ along +x in the inertial frame. Nodes may move in the body frame too
(a deforming segment), with given velocities.

Per step (t_n → t_{n+1}), the unknowns are the nodal sheet strengths γ and
the density s₀ of the newest wake element (slot 0, attached to the trailing
edge), from

* no penetration of the moving wall at every collocation point l (the
  wall's own velocity enters): Im(e_l V̄_rel) = 0 for the relative velocity
  u - V_wall = W_l + u_sheet + u_wake + u_source, W_l = (U∞ e^{iα} + iḣ e^{iα})
  + iα̇ (z_l - z_ref) - v_seg,l in body components;
* the unsteady Kutta condition, as continuity of the vortex sheet at the
  trailing edge: γ_1 + γ_{n+1} = s₀ (the sheet's strength at the trailing
  edge, both sides, equals the wake's; it is the linearised statement of
  equal pressure above and below, and γ_1 + γ_{n+1} = 0 in steady flow);
* Kelvin's theorem: Γ_b(t_{n+1}) + s₀ ℓ₀ = Γ_b(t_n), every change of the
  bound circulation Γ_b = Σ (γ_k + γ_{k+1}) L_k / 2 is shed.

A deforming body changes its area: the flux Q = ∮ v_wall·n ds leaves
through an interior point source (``source_point``) of strength Q, whose
velocity enters the wall condition and whose potential
(Q/2π) ln(|z - z_s| / R) (``source_gauge``, R) enters φ.

Potential and pressure. φ at a body node is the inertial-frame potential:
the free stream U∞ X, the sheet's w± (lower nodes on w-, upper on w+,
infinity gauge), the wake (cuts along +x) and the source, plus
(Γ_b + Γ_w) α / 2π, the change of the angles' origin when they are measured
in the rotating body frame (zero when all vorticity is on the body and in
the wake, as after a start from rest). φ is single-valued off the wake and
tends to the free-stream potential at infinity. The node-following
derivative dφ/dt is BDF2 (backward Euler on the first step), and the
pressure at each panel's midpoint is the unsteady Bernoulli equation with
∂φ/∂t at a fixed point of space:

    p = p∞ + ρ(U∞²/2 - |u|²/2 - ∂φ/∂t),   ∂φ/∂t = dφ/dt - V·u,

with the tangential velocity u_t = (φ_{k+1} - φ_k)/L_k from the node
potentials (exact for the discrete sheet, which carries an interior flow
when the body rotates or deforms) and the normal velocity that of the wall.
Forces and the moment about z_ref integrate p over the panels.

Time step: U∞Δt ≤ ``max_step`` semichords (default 0.1). The wake options
and the far-wake treatment: :mod:`flutter_env.aero.wake`.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from .._checks import real_number
from ..geometry import validate_nodes
from .contour import points_inside
from .far_wake import fit_far_wake
from .inflow import Gust, onset_velocity, panel_gust
from .kernels import TWO_PI, paper_constant, potential_coefficients, velocity_coefficients
from .panel import (
    FlowError,
    collocation_points,
    influence_matrix,
    node_branch_mask,
    node_potential,
    outward_node_normals,
    panel_directions,
    right_hand_side,
    solve,
)
from .wake import BodyWakeLayout, panel_potential, panel_velocity

__all__ = ["Kinematics", "UnsteadyConfig", "UnsteadyFlow", "UnsteadyStep", "WAKE_MODELS", "steady_loads"]

WAKE_MODELS = ("body", "inertial", "free")
#: The fastest motion the flow accepts, in units of U∞: |ḣ|, b|α̇| and the wall's velocity.
#: In one step (U∞Δt ≤ 0.1 b) the wall then moves at most a semichord; the validation's
#: motions reach about U∞ (harmonic pitch of 0.5° at k = 1: 0.009 U∞).
MOTION_LIMIT = 10.0


@dataclass(frozen=True)
class Kinematics:
    """The body frame's motion at one time: pitch α (rad, nose up), plunge h
    (positive down), and their rates."""

    alpha: float = 0.0
    h: float = 0.0
    alpha_dot: float = 0.0
    h_dot: float = 0.0


@dataclass(frozen=True)
class UnsteadyConfig:
    """Options of the unsteady panel method (non-dimensional units).

    U_inf, dt, rho, p_inf : free stream, time step, density, far pressure.
    z_ref : complex — the pitch axis (body frame).
    semichord : float or None — b for the time-step bound (None: half the
        TE-to-LE distance).
    max_step : float — the bound U∞Δt ≤ max_step · b.
    wake : "body" | "inertial" | "free".
    wake_angle : float — direction of the body-frame wake (rad, body frame).
    wake_slots : int — slots of the body-frame wake (its length: wake_slots·U∞Δt)
        kept explicitly; with ``far_wake="exponential"`` the wake beyond them is
        infinitely long, as a state-space filter (:mod:`flutter_env.aero.far_wake`),
        with ``far_wake="none"`` circulation leaving the last slot goes to G_∞.
    far_wake : "exponential" | "none" (body-frame wake only).
    far_fit_length : float — the distance (semichords) over which the far wake's kernels are fitted.
    merge_distance, max_distance : far wake of the Lagrangian wakes (semichords).
    core : float — regularisation radius of the free wake (semichords).
    source_point : complex or None — the interior source (None: the contour's centroid).
    source_gauge : float or None — R of the source potential ln(r/R) (None: the chord).
    """

    U_inf: float = 1.0
    dt: float = 0.05
    rho: float = 1.0
    p_inf: float = 0.0
    z_ref: complex = 0.5
    semichord: float | None = None
    max_step: float = 0.1
    wake: str = "body"
    wake_angle: float = 0.0
    wake_slots: int = 4000
    far_wake: str = "none"
    far_fit_length: float = 4000.0
    merge_distance: float = 20.0
    max_distance: float = 400.0
    core: float = 0.02
    source_point: complex | None = None
    source_gauge: float | None = None

    def __post_init__(self):
        for name in ("U_inf", "dt", "rho", "max_step"):
            object.__setattr__(self, name, real_number(name, getattr(self, name), positive=True, error=FlowError))
        object.__setattr__(self, "p_inf", real_number("p_inf", self.p_inf, error=FlowError))
        object.__setattr__(self, "wake_angle", real_number("wake_angle", self.wake_angle, error=FlowError))
        if abs(self.wake_angle) > 0.5:
            raise FlowError(f"wake_angle must lie within ±0.5 rad of the body's x axis, got {self.wake_angle!r}")
        if self.wake not in WAKE_MODELS:
            raise FlowError(f"wake must be one of {WAKE_MODELS}, got {self.wake!r}")
        v = self.wake_slots
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 1 <= v <= 200_000:
            raise FlowError(f"wake_slots must be an integer in [1, 200000], got {v!r}")
        if self.far_wake not in ("exponential", "none"):
            raise FlowError(f'far_wake must be "exponential" or "none", got {self.far_wake!r}')
        if self.far_wake == "exponential" and self.wake != "body":
            raise FlowError(f'far_wake="exponential" needs the body-frame wake, got wake={self.wake!r}')
        object.__setattr__(
            self, "far_fit_length", real_number("far_fit_length", self.far_fit_length, positive=True, error=FlowError)
        )
        for name in ("merge_distance", "max_distance", "core"):
            object.__setattr__(self, name, real_number(name, getattr(self, name), positive=True, error=FlowError))
        if self.semichord is not None:
            object.__setattr__(
                self, "semichord", real_number("semichord", self.semichord, positive=True, error=FlowError)
            )


@dataclass
class UnsteadyStep:
    """The flow at one time: strengths, wake, potentials, pressure and loads.

    gamma (n+1,), circulation Γ_b, shed (the circulation shed this step),
    phi (n+1,) φ at the nodes, dphi_dt (n+1,) their node-following derivative,
    cp_panel... see :meth:`UnsteadyFlow.step`.
    """

    t: float
    gamma: np.ndarray
    circulation: float
    shed: float
    phi: np.ndarray
    dphi_dt: np.ndarray
    pressure: np.ndarray  # (n,) at the panel midpoints
    speed2: np.ndarray  # (n,) |u|² of the fluid there (inertial)
    force: complex  # inertial Fx + i Fy
    moment: float  # about z_ref, nose up positive
    source: float  # Q
    impulse: complex  # the vorticity's linear impulse iρ Σ Γ Z (inertial; see UnsteadyFlow.impulse)

    @property
    def lift(self) -> float:
        return float(self.force.imag)

    @property
    def drag(self) -> float:
        return float(self.force.real)


@dataclass
class _State:
    t: float
    n: int
    kin: Kinematics
    nodes: np.ndarray
    gamma: np.ndarray
    circulation: float
    wake_vertices: np.ndarray  # body-frame (body wake) or inertial (Lagrangian wakes) positions
    wake_G: np.ndarray
    G_inf: float
    phi_hist: list = field(default_factory=list)  # φ at the nodes at t_n, t_{n-1}
    far_moments: np.ndarray | None = None  # the far wake's state (far_wake="exponential")
    G_released: float = 0.0  # circulation that left the wake during the run
    I_released: complex = 0.0  # its Σ G Z (inertial), convected at U∞


class UnsteadyFlow:
    """The unsteady panel method about one airfoil (see the module docstring).

    Parameters
    ----------
    nodes : complex array (n+1,) or Airfoil — the undeformed contour (body frame).
    config : UnsteadyConfig
    kinematics : Kinematics — the motion at t = 0.
    start : "rest" (an impulsive start: no circulation, no wake) or "steady"
        (the steady solution at t = 0, its starting vortex at infinity).
    """

    def __init__(
        self,
        nodes,
        config: UnsteadyConfig | None = None,
        kinematics: Kinematics | None = None,
        start: str = "steady",
        gust: Gust | None = None,
    ):
        if gust is not None and not isinstance(gust, Gust):
            raise FlowError(f"gust must be a flutter_env.aero.inflow.Gust or None, got {gust!r}")
        #: the vertical gust the flow is in (None: none); it may be replaced between steps
        self.gust = gust
        if hasattr(nodes, "nodes"):
            nodes = nodes.nodes
        self.base = validate_nodes(nodes)
        self.config = cfg = config if config is not None else UnsteadyConfig()
        kin = kinematics if kinematics is not None else Kinematics()
        if start not in ("rest", "steady"):
            raise FlowError(f'start must be "rest" or "steady", got {start!r}')
        z = self.base
        self.n = z.size - 1
        chord = float(np.max(np.abs(z - z[0])))
        self.semichord = cfg.semichord if cfg.semichord is not None else 0.5 * chord
        h = cfg.U_inf * cfg.dt
        if h > cfg.max_step * self.semichord * (1 + 1e-12):
            raise FlowError(
                f"time step too long: U∞Δt = {h:.4g} exceeds the bound {cfg.max_step:g} semichords"
                f" = {cfg.max_step * self.semichord:.4g} (dt = {cfg.dt!r}, U_inf = {cfg.U_inf!r})"
            )
        self.h = h
        self.z_ref = complex(cfg.z_ref)
        self.z_src = complex(cfg.source_point) if cfg.source_point is not None else _centroid(z)
        self.R_src = cfg.source_gauge if cfg.source_gauge is not None else chord
        self.lower = node_branch_mask(z)
        self.wake_dir = np.exp(1j * cfg.wake_angle)
        self.far = None
        if cfg.wake == "body":
            self.layout = BodyWakeLayout(h, cfg.wake_slots)
            self.far = self._fit_far_wake() if cfg.far_wake == "exponential" else None
            self._wake_A = z[0] + self.wake_dir * self.layout.starts
            self._wake_B = z[0] + self.wake_dir * (self.layout.starts + self.layout.lengths)
        self.state = self._initial_state(kin, start)

    # -- initial state ------------------------------------------------------------

    def _initial_state(self, kin: Kinematics, start: str) -> _State:
        z = self.base
        cfg = self.config
        if self.config.wake == "body":
            verts = self._wake_A.copy()  # (not used: the slots' panels are fixed)
            G = np.zeros(self.layout.size)
        else:
            verts = np.array([self._te_inertial(kin)])
            G = np.zeros(0)
        if start == "steady":
            A = influence_matrix(z)
            rhs = right_hand_side(z, cfg.U_inf, kin.alpha)
            gamma = scipy.linalg.solve(A, rhs, check_finite=False)
        else:
            gamma = np.zeros(z.size)
        circ = _circulation(z, gamma)
        st = _State(
            t=0.0,
            n=0,
            kin=kin,
            nodes=z.copy(),
            gamma=gamma,
            circulation=circ,
            wake_vertices=verts,
            wake_G=G,
            G_inf=-circ,
            far_moments=None if self.far is None else np.zeros(self.far.order),
        )
        st.phi_hist = [self._node_potential(st, z, gamma, kin, verts, G, 0.0, st.far_moments)]
        return st

    def _fit_far_wake(self):
        """The far wake's state-space representation about the undeformed contour."""
        z = self.base
        zc = collocation_points(z)
        e = panel_directions(z)
        h = self.h
        d = self.wake_dir
        te = z[0]

        def kernel(name, x):
            a = te + d * (x - 0.5 * h)
            b = te + d * (x + 0.5 * h)
            if name == "normal":
                return (e[:, None] * panel_velocity(zc[:, None], a, b)).imag / h
            return panel_potential(z[:, None], a, b) / h

        kernel.names = ("normal", "potential")
        return fit_far_wake(kernel, h, self.layout.size, self.config.far_fit_length * self.semichord)

    def _te_inertial(self, kin: Kinematics) -> complex:
        return self._to_inertial(self.base[0], kin)

    def _to_inertial(self, z, kin: Kinematics):
        return self.z_ref - 1j * kin.h + (z - self.z_ref) * np.exp(-1j * kin.alpha)

    def _to_body(self, Z, kin: Kinematics):
        return self.z_ref + (Z - self.z_ref + 1j * kin.h) * np.exp(1j * kin.alpha)

    # -- public ---------------------------------------------------------------------

    def copy(self) -> UnsteadyFlow:
        return copy.deepcopy(self)

    @property
    def t(self) -> float:
        return self.state.t

    def wake_body_positions(self) -> np.ndarray:
        """The wake's vertices in the body frame now."""
        st = self.state
        if self.config.wake == "body":  # the flat wake moves with a moved trailing edge (_ends)
            return st.wake_vertices + (st.nodes[0] - self.base[0])
        return self._to_body(st.wake_vertices, st.kin)

    def step(
        self, kinematics: Kinematics, nodes=None, node_velocity=None, panel_rotation=None, node_offset=None
    ) -> UnsteadyStep:
        """Advance to t + Δt with the body at ``kinematics`` (and, for a
        deforming body, its nodes at ``nodes`` with body-frame velocities
        ``node_velocity``, complex (n+1,)).

        ``panel_rotation`` (real (n,), rad, counterclockwise in the body frame): the
        transpiration form of a deformation. The contour stays at ``nodes`` (the undeformed
        one by default) and each panel's normal is turned by its angle where the wall
        condition meets the onset flow and where the pressure acts (first order in the
        angles: the matrix of the fixed contour is kept); ``node_velocity`` is the wall's
        motion at the fixed nodes.

        ``node_offset`` (real (n+1,), with ``panel_rotation``): each node's outward normal
        displacement δn. The turned normal alone meets the onset flow's tangential velocity
        W_t, where the displaced wall meets the fluid's own, U_t (on a thick section near its
        trailing edge about 15 % below U∞ on NACA 0012). With it the wall condition asks for
        the first-order transpiration velocity d(U_t δn)/ds at the fixed wall (the turned
        normal, and the displaced wall's sampling of the flow's gradient, δn ∂u_n/∂n =
        -δn ∂U_t/∂s by continuity), less the W_t dδn/ds the turned normal already gives; U_t
        is the undeformed body's surface speed relative to it in this step's flow (its base
        flow: the same onset, wake and gust), differenced node to node (flux form).
        """
        cfg = self.config
        old = self.state
        dt = cfg.dt
        z = self.base.copy() if nodes is None else np.asarray(nodes, dtype=complex)
        vz = np.zeros(z.size, dtype=complex) if node_velocity is None else np.asarray(node_velocity, dtype=complex)
        if z.shape != self.base.shape or vz.shape != self.base.shape:
            raise FlowError(f"nodes and node_velocity must have shape {self.base.shape}")
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(vz))):
            raise FlowError("nodes and node_velocity must be finite")
        turn = None
        if panel_rotation is not None:
            rot = np.asarray(panel_rotation, dtype=float)
            if rot.shape != (z.size - 1,) or not np.all(np.isfinite(rot)) or np.abs(rot).max(initial=0.0) > 0.5:
                raise FlowError(
                    f"panel_rotation must be {z.size - 1} finite angles of at most 0.5 rad (the transpiration "
                    "condition's range; use nodes for larger deformations)"
                )
            turn = np.exp(1j * rot)
        offset = None
        if node_offset is not None:
            offset = np.asarray(node_offset, dtype=float)
            if turn is None or offset.shape != z.shape or not np.all(np.isfinite(offset)):
                raise FlowError(f"node_offset must be {z.size} finite distances, given with panel_rotation")
        kin = kinematics
        for name in ("alpha", "h", "alpha_dot", "h_dot"):
            v = getattr(kin, name)
            if not np.isfinite(v):
                raise FlowError(f"kinematics.{name} must be finite, got {v!r}")
        self._check_motion(kin, vz)
        # 1. convect the wake to t_{n+1} and make room for the new element
        verts, G, G_inf, m = self._convect(old, kin)
        if not (np.all(np.isfinite(verts)) and np.all(np.isfinite(G)) and np.isfinite(G_inf)):
            raise FlowError(f"the wake state turned non-finite at t = {old.t:.6g}")
        released = G_inf - old.G_inf
        I_rel = old.I_released + old.G_released * cfg.U_inf * dt + released * self._wake_end_inertial(old, kin)
        # 2. the wall condition, the unsteady Kutta condition and Kelvin's theorem
        t_new = (old.n + 1) * dt  # the gust's clock: the step count, as the compiled path reads it
        surface = None
        if offset is not None:  # the undeformed body's surface speed in this step's flow (its base flow)
            g0, s00, _, v0 = self._solve(z, np.zeros_like(vz), kin, verts, G, old.circulation, m, t_new)
            G0 = G.copy()
            A0, B0 = self._ends(v0, z[0])
            G0[0] = s00 * abs(B0[0] - A0[0])
            phi0 = self._node_potential(None, z, g0, kin, v0, G0, 0.0, m)
            surface = (rot, offset, surface_speed(z, phi0, kin, self.z_ref))
        gamma, s0, Q, verts = self._solve(z, vz, kin, verts, G, old.circulation, m, t_new, turn, surface)
        G = G.copy()
        A, B = self._ends(verts, z[0])
        G[0] = s0 * abs(B[0] - A[0])
        circ = _circulation(z, gamma)
        self._check_wake(verts, G, z, kin)
        # 3. potentials, their derivative, the pressure and loads
        phi = self._node_potential(None, z, gamma, kin, verts, G, Q, m)
        hist = old.phi_hist
        if len(hist) >= 2:
            dphi = (3.0 * phi - 4.0 * hist[0] + hist[1]) / (2.0 * dt)
        else:
            dphi = (phi - hist[0]) / dt
        p, F, M = self._loads(z, vz, kin, phi, dphi, t_new, turn)
        if not (np.all(np.isfinite(gamma)) and np.all(np.isfinite(phi)) and np.isfinite(F) and np.isfinite(M)):
            raise FlowError(
                f"the flow turned non-finite at t = {old.t + dt:.6g} (kinematics {kin!r}); the state is left at"
                f" t = {old.t:.6g}"
            )
        new = _State(
            t=old.t + dt,
            n=old.n + 1,
            kin=kin,
            nodes=z,
            gamma=gamma,
            circulation=circ,
            wake_vertices=verts if cfg.wake == "body" else self._to_inertial(verts, kin),
            wake_G=G,
            G_inf=G_inf,
            far_moments=m,
            G_released=old.G_released + released,
            I_released=I_rel,
        )
        new.phi_hist = [phi, hist[0]]
        self.state = new
        return UnsteadyStep(
            t=new.t,
            gamma=gamma,
            circulation=circ,
            shed=float(G[0]),
            phi=phi,
            dphi_dt=dphi,
            pressure=p,
            speed2=self._last_speed2,
            force=F,
            moment=M,
            source=Q,
            impulse=self.impulse(new),
        )

    def impulse(self, st: _State | None = None) -> complex:
        """The linear impulse of all vorticity, I = iρ Σ Γ_j Z_j (clockwise Γ,
        inertial positions): the body sheet (γ linear along each panel), the wake
        elements at their midpoints and the vorticity that left the wake (followed
        at U∞). For a run started from rest (no vorticity parked at infinity) the
        force on the body and its interior fluid is -dI/dt, so the pressure force
        is F = -dI/dt + ρ A dV_c/dt for rigid motion (A the area, V_c the centroid's
        velocity): the impulse theorem the tests check the pressure loads against."""
        st = self.state if st is None else st
        kin = st.kin
        Z = self._to_inertial(st.nodes, kin)
        L = np.abs(np.diff(st.nodes))
        g0, g1 = st.gamma[:-1], st.gamma[1:]
        body = np.sum(L * (g0 * (Z[:-1] / 3 + Z[1:] / 6) + g1 * (Z[:-1] / 6 + Z[1:] / 3)))
        verts = st.wake_vertices if self.config.wake != "body" else None
        if self.config.wake == "body":
            A, B = self._ends(None, st.nodes[0])
            A, B = self._to_inertial(A, kin), self._to_inertial(B, kin)
        else:
            A, B = verts[:-1], verts[1:]
        wake = np.sum(st.wake_G * 0.5 * (A + B)) if st.wake_G.size else 0.0
        return complex(1j * self.config.rho * (body + wake + st.I_released))

    def _wake_end_inertial(self, st: _State, kin: Kinematics) -> complex:
        """Where vorticity leaving the wake is (inertial): the end of the last element."""
        if self.config.wake == "body":
            return complex(self._to_inertial(self._ends(None, st.nodes[0])[1][-1], kin))
        return complex(st.wake_vertices[-1]) + self.config.U_inf * self.config.dt

    # -- the wake ---------------------------------------------------------------------

    def _convect(self, old: _State, kin: Kinematics):
        """Wake vertices (body frame at t_{n+1}) and circulations, element 0 free for the new shedding."""
        cfg = self.config
        if cfg.wake == "body":
            G = old.wake_G.copy()
            leaving = self.layout.shift(G)
            if self.far is not None:  # into the far wake's moments, not to infinity
                return old.wake_vertices, G, old.G_inf, self.far.advance(old.far_moments, leaving)
            return old.wake_vertices, G, old.G_inf + leaving, None
        dt = cfg.dt
        P = old.wake_vertices.copy()  # inertial
        if self.gust is not None:  # the gust moves the Lagrangian wake with it (vertically, inertial)
            P = P + 1j * dt * self.gust.velocity(P.real, old.n * dt, cfg.U_inf)
        if cfg.wake == "inertial" or P.size == 1:
            P = P + cfg.U_inf * dt
        else:
            # the vertex that was at the trailing edge leaves it with the free stream (the
            # sheet's velocity is singular at its node); the others with the local flow
            u = self._free_velocity(old, P[1:])
            P = np.concatenate([[P[0] + cfg.U_inf * dt], P[1:] + dt * u])
        # a vertex must not pass through the wall in one step (old body-frame position to the new
        # one; it could land outside again, past a thin section, where the inside check sees nothing)
        # (vertex 0 starts at the trailing edge, on the contour: it is the shedding, not checked)
        crossed = _paths_cross_contour(
            self._to_body(old.wake_vertices[1:], old.kin), self._to_body(P[1:], kin), old.nodes
        )
        if crossed is not None:
            crossed += 1
            raise FlowError(
                f"a wake vortex passed through the body at t = {old.t:.6g}: vertex {crossed} crossed a panel"
                f" in one step (dt = {dt!r}: reduce it, or use a smoother motion)"
            )
        te = self._te_inertial(kin)
        P = np.concatenate([[te], P])
        G = np.concatenate([[0.0], old.wake_G])
        P, G, G_inf = self._far_wake(P, G, old.G_inf, te)
        return self._to_body(P, kin), G, G_inf, None

    def _far_wake(self, P, G, G_inf, te):
        cfg = self.config
        b = self.semichord
        dist = np.abs(P - te) / b
        # elements whose downstream vertex is beyond max_distance leave (circulation to G_∞)
        keep = np.flatnonzero(dist[1:] <= cfg.max_distance)
        if keep.size < G.size:
            last = keep[-1] + 1 if keep.size else 0
            G_inf = G_inf + float(np.sum(G[last:]))
            G = G[:last]
            P = P[: last + 1]
        # pairs of elements wholly beyond merge_distance, whose merged length stays
        # below a tenth of their distance, are merged (their shared vertex removed)
        if G.size > 2:
            out_P, out_G = [P[0]], []
            j = 0
            while j < G.size:
                if j + 1 < G.size and dist[j] > cfg.merge_distance and abs(P[j + 2] - P[j]) < 0.1 * abs(P[j] - te):
                    out_G.append(G[j] + G[j + 1])
                    out_P.append(P[j + 2])
                    j += 2
                else:
                    out_G.append(G[j])
                    out_P.append(P[j + 1])
                    j += 1
            P, G = np.array(out_P), np.array(out_G)
        return P, G, G_inf

    def _free_velocity(self, st: _State, P):
        """Inertial velocity at the wake vertices P (inertial): free stream, body
        sheet and the wake (regularised core)."""
        cfg = self.config
        kin = st.kin
        zb = self._to_body(P, kin)
        V = self._sheet_velocity(zb, st.nodes, st.gamma)
        verts = self._to_body(st.wake_vertices, kin)
        A, B = self._ends(verts, st.nodes[0])
        V = V + self._wake_velocity(zb, A, B, st.wake_G, core=cfg.core * self.semichord)
        # body-frame conjugate velocity to inertial physical velocity
        u_body = np.conj(V)
        return cfg.U_inf + u_body * np.exp(-1j * kin.alpha)

    def _check_wake(self, verts, G, z, kin):
        if not (np.all(np.isfinite(verts)) and np.all(np.isfinite(G))):
            raise FlowError("the wake state turned non-finite")
        if self.config.wake != "body" and verts.size > 2:
            inside = points_inside(verts[1:], z)
            if inside.any():
                raise FlowError(
                    f"the wake crosses the body: vertex {int(np.argmax(inside)) + 1} = {verts[1:][inside][0]!r}"
                    " lies inside the airfoil"
                )

    # -- the solve ----------------------------------------------------------------------

    def _check_motion(self, kin: Kinematics, vz) -> None:
        """Refuse a motion the method cannot follow (before any work; the state unchanged):
        the plunge and pitch velocities and the wall's own velocity at most
        :data:`MOTION_LIMIT` U∞ (b|α̇| for the pitch rate), |α| ≤ π and |h| ≤ 1e6 b."""
        cfg = self.config
        limit = MOTION_LIMIT * cfg.U_inf
        b = self.semichord
        for name, value in (("h_dot", kin.h_dot), ("alpha_dot", kin.alpha_dot * b)):
            if abs(value) > limit:
                shown = value if name == "h_dot" else value / b
                raise FlowError(
                    f"kinematics.{name} = {shown!r} is beyond the method's range: |ḣ| and b|α̇| must be at most"
                    f" {MOTION_LIMIT:g} U∞ = {limit:.6g} (the wall would move {MOTION_LIMIT:g} semichords per"
                    " convective time)"
                )
        if abs(kin.alpha) > np.pi:
            raise FlowError(f"kinematics.alpha = {kin.alpha!r} rad is beyond ±π")
        if abs(kin.h) > 1e6 * b:
            raise FlowError(f"kinematics.h = {kin.h!r} is beyond ±1e6 semichords")
        vmax = float(np.max(np.abs(vz))) if vz.size else 0.0
        if vmax > limit:
            raise FlowError(
                f"node_velocity reaches {vmax:.6g}, beyond {MOTION_LIMIT:g} U∞ = {limit:.6g}: a wall that fast is"
                " beyond the method's range"
            )

    def _onset(self, zc, kin: Kinematics):
        """W at points zc (body frame): the relative onset velocity of the rigid motion
        (:func:`~flutter_env.aero.inflow.onset_velocity`)."""
        return onset_velocity(self.config.U_inf, kin.alpha, kin.h_dot, kin.alpha_dot, zc, self.z_ref)

    def _panel_gust(self, z, kin: Kinematics, t: float):
        """The gust's mean velocity over each panel of the nodes z at time t
        (:func:`~flutter_env.aero.inflow.gust_mean`), in body components, i w̄_g e^{iα}."""
        w = panel_gust(self.gust, self._to_inertial(z, kin).real, t, self.config.U_inf)
        return 1j * w * np.exp(1j * kin.alpha)

    def _solve(self, z, vz, kin, verts, G, circ_old, m=None, t=0.0, turn=None, surface=None):
        """γ, s₀, Q and the wake vertices (element 0 attached to the trailing edge); ``turn``
        (e^{iθ} per panel) turns the normals the onset and the wall's velocity meet."""
        cfg = self.config
        n = self.n
        zc = collocation_points(z)
        e = panel_directions(z)
        # the wall's velocity at the collocation points (linear along each panel) and the source
        v_mid = 0.5 * (vz[:-1] + vz[1:])
        L = np.abs(np.diff(z))
        n_out = 1j * e
        Q = float(np.sum((np.conj(v_mid) * n_out).real * L))
        W = self._onset(zc, kin) - v_mid
        if self.gust is not None:
            W = W + self._panel_gust(z, kin, t)
        u_extra = W + (Q / TWO_PI) / np.conj(zc - self.z_src)  # physical source velocity Q (z - z_s)/(2π|z - z_s|²)
        if cfg.wake != "body":
            verts = verts.copy()
            verts[0] = z[0]  # the newest element starts at the (body-frame) trailing edge
        A, B = self._ends(verts, z[0])
        Kw = self._wake_normal_influence(z, zc, e, A, B)  # (n, N_w): Im(e_l V) per unit circulation
        e_wall = e if turn is None else e * turn  # transpiration: the deformed wall's direction
        if surface is not None:  # the first-order transpiration velocity (step's docstring)
            theta, dn, U = surface
            U_node = np.empty(z.size)
            U_node[1:-1] = 0.5 * (U[:-1] + U[1:])
            U_node[0], U_node[-1] = U[0], U[-1]
            W_t = (np.conj(u_extra) * e).real
            v_extra = np.diff(U_node * dn) / L - theta * W_t
            u_extra = u_extra - v_extra * (1j * e_wall)
        rhs_t = -(e_wall * np.conj(u_extra)).imag - Kw[:, 1:] @ G[1:]
        if m is not None:  # the far wake, at the undeformed collocation points (far_wake module)
            rhs_t = rhs_t - self.far.coefficients["normal"] @ m
        ell0 = abs(B[0] - A[0])
        K0 = Kw[:, 0] * ell0  # per unit density
        A = np.zeros((n + 2, n + 2))
        A[: n + 1, : n + 1] = influence_matrix(z)
        A[:n, n + 1] = K0
        A[n, n + 1] = -1.0  # unsteady Kutta: γ_1 + γ_{n+1} - s₀ = 0
        c = np.zeros(n + 1)
        c[:-1] += 0.5 * L
        c[1:] += 0.5 * L
        A[n + 1, : n + 1] = c
        A[n + 1, n + 1] = ell0  # Kelvin
        rhs = np.concatenate([rhs_t, [0.0, circ_old]])
        x = scipy.linalg.solve(A, rhs, check_finite=False)
        if not np.all(np.isfinite(x)):
            raise FlowError("the unsteady panel system is singular for this contour")
        return x[:-1], float(x[-1]), Q, verts

    # -- potentials and loads --------------------------------------------------------

    def _sheet_velocity(self, zb, nodes, gamma):
        ca, cb = velocity_coefficients(zb, nodes)
        return (1j / TWO_PI) * (ca @ gamma[:-1] + cb @ gamma[1:])

    def _wake_normal_influence(self, z, zc, e, A, B):
        """Im(e_l V_k(z_l)) per unit circulation of each wake element at the
        collocation points (the body-frame wake's about the undeformed contour
        is computed once)."""
        rigid = self.config.wake == "body" and np.array_equal(z, self.base)
        if rigid and getattr(self, "_Kw_base", None) is not None:
            return self._Kw_base
        V = panel_velocity(zc[:, None], A, B) / np.abs(B - A)
        K = (e[:, None] * V).imag
        if rigid:
            self._Kw_base = K
        return K

    def _wake_node_potential(self, z, A, B):
        """φ at the nodes per unit circulation of each wake element (cached for the
        body-frame wake about the undeformed contour)."""
        rigid = self.config.wake == "body" and np.array_equal(z, self.base)
        if rigid and getattr(self, "_Pw_base", None) is not None:
            return self._Pw_base
        P = panel_potential(z[:, None], A, B) / np.abs(B - A)
        if rigid:
            self._Pw_base = P
        return P

    def _ends(self, verts, te=None):
        """The wake elements' end points (body frame): the fixed slots of the
        body-frame wake, or the chain of the Lagrangian wake's vertices. ``te``: the
        trailing edge of a deformed contour; the body-frame wake, a straight line from
        the trailing edge, then moves with it (a flap moves the edge: measured against
        the inertial wake, shed at the moving edge, the flap's loads per unit angle agree
        within 0.3 % up to 10° and 3.3 % at 20°; attaching only the first element to the
        edge made the hinge moment 31 % high at 20°). The far wake's filter stays fitted
        about the undeformed edge (its kernels are far from the body)."""
        if self.config.wake == "body":
            if te is None or te == self.base[0]:
                return self._wake_A, self._wake_B
            shift = te - self.base[0]
            return self._wake_A + shift, self._wake_B + shift
        return verts[:-1], verts[1:]

    def _wake_velocity(self, zb, A, B, G, core=0.0):
        """Conjugate velocity of the wake elements at points zb (body frame); with
        ``core`` > 0, the elements are point vortices at their midpoints with a
        Lamb-Oseen-like core (for the free wake's self-induction)."""
        if G.size == 0:
            return np.zeros(zb.shape, dtype=complex)
        mid = 0.5 * (A + B)
        d = zb[:, None] - mid[None, :]
        r2 = np.abs(d) ** 2
        fac = r2 / (r2 + core**2) if core > 0 else 1.0
        return ((1j / TWO_PI) * fac / d) @ G

    def _node_potential(self, st, z, gamma, kin, verts, G, Q, m=None):
        """φ at every node: the inertial-frame potential (module docstring)."""
        cfg = self.config
        if st is not None:
            verts = st.wake_vertices if cfg.wake == "body" else self._to_body(st.wake_vertices, kin)
        approach = outward_node_normals(z)
        phi = np.empty(z.size)
        for br, sel in (("lower", self.lower), ("upper", ~self.lower)):
            pa, pb = potential_coefficients(z[sel], z, br, approach[sel])
            phi[sel] = ((1j / TWO_PI) * (pa @ gamma[:-1] + pb @ gamma[1:])).real
        phi -= paper_constant(z, gamma).real
        if G.size:
            A, B = self._ends(verts, z[0])
            phi += self._wake_node_potential(z, A, B) @ G
        gw = float(np.sum(G))
        if m is not None:  # the far wake, at the undeformed nodes; m[0] is its total circulation
            phi += self.far.coefficients["potential"] @ m
            gw += float(m[0])
        phi += (Q / TWO_PI) * np.log(np.abs(z - self.z_src) / self.R_src)
        Z = self._to_inertial(z, kin)
        phi += cfg.U_inf * Z.real
        phi += (_circulation(z, gamma) + gw) * kin.alpha / TWO_PI
        return phi

    def _loads(self, z, vz, kin, phi, dphi, t=0.0, turn=None):
        """Pressure at the panel midpoints, the force (inertial) and the moment about z_ref
        (with ``turn``, the normals turned as the transpiration condition's)."""
        cfg = self.config
        d = np.diff(z)
        L = np.abs(d)
        e = d / L if turn is None else d / L * turn
        n_out = 1j * e
        mid = 0.5 * (z[:-1] + z[1:])
        rot = np.exp(-1j * kin.alpha)  # body -> inertial components
        # inertial velocity of the midpoints: rigid motion plus the segment's (body components)
        V_mid = (-1j * kin.h_dot - 1j * kin.alpha_dot * (mid - self.z_ref) * rot) + 0.5 * (vz[:-1] + vz[1:]) * rot
        # the fluid velocity there: tangential from φ, normal that of the wall
        u_t = np.diff(phi) / L
        Vn = (np.conj(V_mid) * (n_out * rot)).real
        dphi_mid = 0.5 * (dphi[:-1] + dphi[1:])
        if self.gust is None:
            u = (u_t * e + Vn * n_out) * rot
            dphi_fixed = dphi_mid - (np.conj(V_mid) * u).real
            speed2 = np.abs(u) ** 2
            p = cfg.p_inf + cfg.rho * (0.5 * cfg.U_inf**2 - 0.5 * speed2 - dphi_fixed)
        else:
            # the gust's share: the fluid's normal velocity is still the wall's, so ∇φ·n is
            # the wall's less the gust's; the fluid's velocity is ∇φ plus the gust (inertial)
            w = self.gust.velocity(self._to_inertial(mid, kin).real, t, cfg.U_inf)
            g_n = (np.conj(1j * w) * (n_out * rot)).real
            grad = (u_t * e + (Vn - g_n) * n_out) * rot
            u = grad + 1j * w
            dphi_fixed = dphi_mid - (np.conj(V_mid) * grad).real
            speed2 = np.abs(u) ** 2
            p = cfg.p_inf + cfg.rho * (0.5 * (cfg.U_inf**2 + w * w) - 0.5 * speed2 - dphi_fixed)
        F_body = -np.sum(p * n_out * L)
        M = -float(np.sum((np.conj(mid - self.z_ref) * (-p * n_out * L)).imag))
        self._last_speed2 = speed2
        return p, complex(F_body * rot), M


def surface_speed(z, phi, kin: Kinematics, z_ref) -> np.ndarray:
    """The fluid's tangential velocity along each panel of the contour z relative to the body
    (the potential φ at the nodes, less the rigid motion's velocity)."""
    d = np.diff(z)
    L = np.abs(d)
    e = d / L
    mid = 0.5 * (z[:-1] + z[1:])
    rot = np.exp(-1j * kin.alpha)
    V = (-1j * kin.h_dot - 1j * kin.alpha_dot * (mid - z_ref) * rot) * np.conj(rot)  # body components
    return np.diff(phi) / L - (np.conj(V) * e).real


def _paths_cross_contour(p, q, z):
    """The index of the first straight path p_i -> q_i that crosses a panel z_k -> z_{k+1}
    (a proper crossing: the endpoints strictly on opposite sides of each other's line), or None."""
    p, q = np.asarray(p)[:, None], np.asarray(q)[:, None]
    a, b = z[None, :-1], z[None, 1:]

    def side(o, u, w):  # sign of cross(u - o, w - o)
        return np.sign(((u - o).conj() * (w - o)).imag)

    hit = (side(p, q, a) * side(p, q, b) < 0) & (side(a, b, p) * side(a, b, q) < 0)
    rows = np.flatnonzero(hit.any(axis=1))
    return int(rows[0]) if rows.size else None


def _circulation(z, gamma) -> float:
    L = np.abs(np.diff(z))
    return float(np.sum(0.5 * (gamma[:-1] + gamma[1:]) * L))


def _centroid(z) -> complex:
    """The area centroid of a closed polygon (nodes clockwise)."""
    x, y = z.real, z.imag
    cross = x[:-1] * y[1:] - x[1:] * y[:-1]
    A = 0.5 * np.sum(cross)
    cx = np.sum((x[:-1] + x[1:]) * cross) / (6 * A)
    cy = np.sum((y[:-1] + y[1:]) * cross) / (6 * A)
    return complex(cx, cy)


def steady_loads(nodes, U_inf: float, alpha: float = 0.0, rho: float = 1.0, p_inf: float = 0.0):
    """The steady flow about a contour by the unsteady model's own discretisation:
    (pressure at the panel midpoints, |u|² there, φ at the nodes), with the
    tangential velocity from the node potentials as in :meth:`UnsteadyFlow.step`
    (the body at rest, no shed vorticity, the starting vortex at infinity)."""
    s = solve(nodes, U_inf, alpha, rho)
    z = s.nodes
    phi = node_potential(z, s.gamma, U_inf, alpha) - paper_constant(z, s.gamma).real
    # the free stream of the body frame at angle alpha, as the inertial potential of a body
    # pitched by alpha: U∞ Re(Z) with Z = z e^{-iα} (about any point: a constant)
    phi = phi - (U_inf * np.exp(-1j * alpha) * z).real + U_inf * (z * np.exp(-1j * alpha)).real
    phi = phi + s.circulation * alpha / TWO_PI  # the angles' origin in the pitched body frame
    d = np.diff(z)
    L = np.abs(d)
    u_t = np.diff(phi) / L
    speed2 = u_t**2
    p = p_inf + rho * (0.5 * U_inf**2 - 0.5 * speed2)
    return p, speed2, phi
