"""The flutter model on the unsteady flow (``FlutterConfig(aero="unsteady")``):
the paper's elastic segment, alone on the rigid airfoil or riding on a typical
section, with the loads of :class:`~flutter_env.aero.unsteady.UnsteadyFlow`.

Only the flow model changes against the quasi-steady model (docs/design.md, "The
unsteady model"): the moving points hang on the same rods (point 2, with an
optional pre-tension T0), carry the tributary-length load of point 4, are
integrated by the same leapfrog (point 6) with the same control force
(point 8). The load at a point is (p - p_in) n_in ℓ with p the pressure there,
the length-weighted mean of its two panels' midpoint pressures, by the
unsteady Bernoulli equation (``pressure="bernoulli"``, the default) or by the
paper's expression ρ(|u|²/2 - dφ/dt + f∞) (``"paper"``), and p_in the
interior pressure (default p∞: a vented interior).

``structure="typical_section"``. The airfoil hangs on plunge and pitch springs
about the elastic axis x = b(1 + a) (Theodorsen's notation, :mod:`.section`),
with U∞/(bω_α) = ``U_star``; the section's μ, x_α, r_α² describe the whole
body, the points' masses (at their rest positions) included, so the rigid part
carries the rest. The points ride on the section: their body-frame equations
of motion carry the frame's inertial forces,

    m ξ̈ = F - m(-iḧ e^{iα} - (iα̈ + α̇²)(ξ - z_ea) - 2iα̇ ξ̇),

and the rods' reactions act on the section at the rod ends, the actuator's (the
commanded force and the damper, at t_{n+1}) through the point, with the
aerodynamic loads of every panel except the points' own shares: the two
bodies together feel the whole pressure force. The section is advanced by
velocity Verlet (one flow solve per step, :mod:`.section_model`), the points
by leapfrog, the frame's accelerations lagged by one step in the points'
inertial forces (the points are light: O(1/100) of the section).

This module is the dense reference (numpy, the whole panel system per step);
the compiled fast path gives its numbers (:mod:`flutter_env.models.unsteady.fast`).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from ..._checks import MAX_STEPS_PER_CALL
from ..._repr import short_repr
from ...aero.inflow import Gust
from ...aero.unsteady import Kinematics, UnsteadyConfig, UnsteadyFlow, steady_loads
from ...errors import SimulationError
from ...structure.section import FixedBody, SectionBody
from ..base import FlutterModel, StepRecords, failure_reason, resolve_config
from ..config import ConfigError, FlutterConfig
from . import fast as uf
from .map import OneStepMap, static_equilibrium
from .transpiration import check_rotation, node_offsets, panel_rotations

__all__ = ["UnsteadyAdvance", "UnsteadyFlutterModel", "UnsteadyState", "UnsteadyTrajectory"]


@dataclass
class UnsteadyState:
    """The model's state: time, step, the points (body frame) and the section."""

    t: float
    n: int
    xi: np.ndarray  # (k,) complex
    v_half: np.ndarray  # (k,) complex, v_{n-1/2} (body frame)
    q: np.ndarray  # (2,) h (down), α
    qd: np.ndarray  # (2,)
    qdd: np.ndarray  # (2,)
    point_load: np.ndarray  # (k,) complex, the aerodynamic load on the points (body frame)
    section_force: np.ndarray  # (2,) generalised forces on the section (plunge down, pitch nose up)
    lift: float  # the airfoil's lift (inertial, up)
    moment: float  # about the elastic axis (nose up)
    phi_points: np.ndarray  # (k,)
    dphi_dt_points: np.ndarray  # (k,)
    flow: object  # the UnsteadyFlow's own state

    def copy(self) -> UnsteadyState:
        return copy.deepcopy(self)


class UnsteadyFlutterModel(FlutterModel, family="unsteady"):
    """The segment (and the typical section) on the unsteady flow; the dense reference
    and, where the configuration allows, the compiled path (module docstring).

    ``FlutterModel(config)`` builds it for ``config.aero == "unsteady"``. Its rigid part,
    ``body``, is a :class:`~flutter_env.structure.section.SectionBody` on springs
    (``structure="typical_section"``) or the fixed airfoil
    (:class:`~flutter_env.structure.section.FixedBody`, ``structure="segment"``).
    """

    def __init__(self, config: FlutterConfig | None = None, compute_lift: bool = True, **overrides):
        self._setup(resolve_config(config, overrides), compute_lift)
        cfg = self.config
        self.b = b = cfg.semichord
        self.section = cfg.structure == "typical_section"
        if self.section:
            self.omega_alpha = cfg.U_inf / (b * cfg.U_star)
            self.body = SectionBody(cfg.section, b, cfg.rho, self.omega_alpha, cfg.mass, self.xi_star)
            self.M_s, self.C_s, self.k_h = self.body.M, self.body.C, self.body.k_h
        else:
            self.body = FixedBody(cfg.alpha, complex(0.5 * b, 0.0))  # (its pitch axis: unused)
        self.z_ea = self.body.z_ref
        self.p_in = cfg.p_inf if cfg.p_in is None else cfg.p_in
        self.flow_config = UnsteadyConfig(
            U_inf=max(cfg.U_inf, 1e-12),
            dt=cfg.dt,
            rho=cfg.rho,
            p_inf=cfg.p_inf,
            z_ref=self.z_ea,
            semichord=b,
            wake=cfg.wake,
            wake_slots=cfg.wake_slots,
            far_wake=cfg.far_wake,
        )
        self._gust = cfg.gust
        self.state: UnsteadyState | None = None
        self._steady = None
        self._run = None  # the compiled path's arrays (N = 1), built on first use
        self._transpiration_form = "first_order"
        self.reset()

    # -- geometry and loads -------------------------------------------------------------

    def node_velocities(self, v: np.ndarray) -> np.ndarray:
        """Body-frame velocities of every node when the points move with v (rod nodes linear)."""
        return self.segment.node_velocities(v)

    def _point_loads(self, nodes, p_panel, speed2, dphi_nodes):
        """(p - p_in) n_in ℓ at each point, p the length-weighted mean of its panels'."""
        cfg = self.config
        d = self.moving
        a = nodes[d] - nodes[d - 1]
        b = nodes[d + 1] - nodes[d]
        la, lb = np.abs(a), np.abs(b)
        s = -1j * (a / la + b / lb)
        n_in = s / np.abs(s)
        ell = 0.5 * (la + lb)
        w_a, w_b = la / (la + lb), lb / (la + lb)
        if cfg.pressure == "bernoulli":
            p = w_a * p_panel[d - 1] + w_b * p_panel[d]
        else:  # the paper's sign: ρ(|u|²/2 - dφ/dt + f∞) at the point
            u2 = w_a * speed2[d - 1] + w_b * speed2[d]
            f_inf = 0.5 * cfg.U_inf**2 + cfg.p_inf / cfg.rho
            p = cfg.rho * (0.5 * u2 - dphi_nodes[d] + f_inf)
        return (p - self.p_in) * n_in * ell

    def _section_forces(self, xi, q, F_inertial, M_ea, point_load, actuator=None) -> np.ndarray:
        """Generalised forces on the rigid part (plunge down, pitch nose up): the aerodynamic
        force and moment less the points' shares, plus the rods' reactions at the rod ends and
        the actuator's (``actuator``: its force on each point, body frame) on its line of action
        through the point (the pair of forces has no moment: the actuator is internal)."""
        rot = np.exp(-1j * q[1])  # body -> inertial
        F = F_inertial
        M = M_ea
        z_ea = self.z_ea
        seg = self.segment
        for p in range(self.k):
            Fp = point_load[p] * rot  # the point's share of the aerodynamic force (inertial)
            F -= Fp
            M -= -((np.conj((xi[p] - z_ea) * rot) * Fp).imag)
            for j, ends in enumerate((seg.lo, seg.hi)):
                zj = ends[p]
                dvec = zj - xi[p]
                r = abs(dvec)
                T = (self.config.E * (r / seg.rest[p, j] - 1.0) + self.config.pretension) * dvec / r
                R = -T * rot  # the reaction on the section, at the rod end (inertial)
                F += R
                M += -((np.conj((zj - z_ea) * rot) * R).imag)
            if actuator is not None:
                Ra = -actuator[p] * rot
                F += Ra
                M += -((np.conj((xi[p] - z_ea) * rot) * Ra).imag)
        return np.array([-F.imag, M])

    def _elastic(self, q) -> np.ndarray:
        return self.body.elastic(q)

    def _section_accel(self, q, qd, Fs) -> np.ndarray:
        return self.body.accel(q, qd, Fs)

    # -- state ------------------------------------------------------------------------

    def _sample(self, t, n, xi, v, q, qd, qdd, flow, step, actuator=None) -> UnsteadyState:
        nodes = self.nodes_for(xi)
        load = self._point_loads(nodes, step.pressure, step.speed2, step.dphi_dt)
        Fs = self._section_forces(xi, q, step.force, step.moment, load, actuator) if self.section else np.zeros(2)
        return UnsteadyState(
            t=t,
            n=n,
            xi=xi.copy(),
            v_half=v.copy(),
            q=q.copy(),
            qd=qd.copy(),
            qdd=qdd.copy(),
            point_load=load,
            section_force=Fs,
            lift=step.lift if self.compute_lift else 0.0,
            moment=step.moment,
            phi_points=step.phi[self.moving].copy(),
            dphi_dt_points=step.dphi_dt[self.moving].copy(),
            flow=flow.state,
        )

    def reset(self, perturbation=0.0, section_state=None) -> UnsteadyState:
        """Start at ξ = ξ* + ξ̂ (v = 0) and, for the typical section, (h, α, ḣ, α̇) =
        ``section_state`` (default: at rest at the spring's zero α0), in the steady flow
        about the initial shape (no shed vorticity; its starting vortex at infinity)."""
        cfg = self.config
        xh = self.segment.perturbation(perturbation)
        xi = self.xi_star + xh
        if self.section and section_state is not None:
            q = np.array(section_state[:2], dtype=float)
            qd = np.array(section_state[2:], dtype=float)
        else:  # at rest (the section with its spring unloaded; the rigid airfoil at its angle)
            q, qd = self.body.rest_state()
        kin = Kinematics(alpha=q[1], h=q[0], alpha_dot=qd[1], h_dot=qd[0])
        flow = UnsteadyFlow(self.base_nodes, self.flow_config, kin, start="steady", gust=self._gust)
        if np.any(xh != 0):
            # the steady flow about the perturbed shape: one step with the shape changed, then
            # forget the shed vorticity (a start from a steady state of that shape)
            flow = UnsteadyFlow(self.base_nodes, self.flow_config, kin, start="steady", gust=self._gust)
        probe = flow.copy()
        nodes = self.nodes_for(xi)
        still = np.zeros(self.base_nodes.size)
        if cfg.fidelity == "transpiration":  # the initial loads of the engine's own wall condition
            rotation = panel_rotations(self.base_nodes, nodes)
            check_rotation(0.0, rotation)
            step = probe.step(
                kin, node_velocity=still, panel_rotation=rotation, node_offset=node_offsets(self.base_nodes, nodes)
            )
        else:
            step = probe.step(kin, nodes=nodes, node_velocity=still)
        self.flow = flow
        qdd = np.zeros(2)
        st = self._sample(0.0, 0, xi, np.zeros(self.k, dtype=complex), q, qd, qdd, flow, step)
        if self.section:
            st.qdd = self._section_accel(q, qd, st.section_force)
        self.state = st
        return st

    @property
    def transpiration_form(self) -> str:
        """The transpiration fidelity's wall condition: ``"first_order"`` (default: the
        transpiration velocity d(U_t δn)/ds, the compiled path's) or ``"turned_normal"`` (the
        turned normals alone, the ablation of docs/transpiration.md; dense steps only)."""
        return self._transpiration_form

    @transpiration_form.setter
    def transpiration_form(self, form: str) -> None:
        if form not in ("first_order", "turned_normal"):
            raise ValueError(f'transpiration_form must be "first_order" or "turned_normal", got {form!r}')
        if form != "first_order" and self.config.fidelity != "transpiration":
            raise ValueError('transpiration_form "turned_normal" belongs to fidelity="transpiration"')
        self._transpiration_form = form

    @property
    def gust(self):
        """The vertical gust the model flies through (:class:`~flutter_env.aero.inflow.Gust`, or
        None); ``config.gust`` at first. Assigning one takes effect from the next step, the state
        unchanged (the gust's clock is the step count: t = n Δt), and lasts through :meth:`reset`."""
        return self._gust

    @gust.setter
    def gust(self, gust) -> None:
        if gust is not None and not isinstance(gust, Gust):
            raise ConfigError(f"gust must be a flutter_env.aero.inflow.Gust or None, got {gust!r}")
        self._gust = gust
        self.flow.gust = gust

    def get_state(self) -> UnsteadyState:
        st = self.state.copy()
        st.flow = copy.deepcopy(self.flow.state)
        return st

    def set_state(self, state: UnsteadyState) -> None:
        self.state = state.copy()
        self.flow.state = copy.deepcopy(state.flow)

    @property
    def steady_lift(self) -> float:
        """L0: the steady lift of the undeformed airfoil at the spring's zero α0 (its own pressure integration)."""
        if self._steady is None:
            a0 = self.config.section.alpha0 if self.section else self.config.alpha
            p, _, _ = steady_loads(self.base_nodes, self.config.U_inf, a0, self.config.rho, self.config.p_inf)
            z = self.base_nodes
            d = np.diff(z)
            F = -np.sum(p * 1j * d) * np.exp(-1j * a0)
            self._steady = float(F.imag)
        return self._steady

    # -- static equilibrium (fsi.unsteady_map) --------------------------------------------

    def equilibrium(self, damping=None, force=None, full: bool = False, tol: float = 1e-12):
        """The static equilibrium on the branch from the unloaded segment
        (:func:`~flutter_env.models.unsteady.map.static_equilibrium`): the points at rest
        under the steady load of their own deformed shape (either load form), the rods
        (and for the typical section the springs, its (h, α) included) holding them.

        Returns ξ per point (complex, shape (k,)), or with ``full=True`` the
        :class:`~flutter_env.models.unsteady.map.StaticEquilibrium` (the section's (h, α),
        the whole state vector, residuals). ``damping`` does no work at rest (it is
        checked only); ``force`` is a constant commanded force, held. The model's own
        state is left as it was. Raises
        :class:`~flutter_env.models.unsteady.map.EquilibriumError` (a SimulationError)
        when the branch folds or leaves the displacement bound: static divergence.
        """
        if self.config.wake != "body":
            raise ValueError(
                f'equilibrium() needs the body-frame wake (wake="body"), got wake={self.config.wake!r}:'
                " a Lagrangian wake has no steady state in the body frame to linearise about"
            )
        self._controls(damping, force)
        kept = self.get_state()
        try:
            eq = static_equilibrium(self, force=force, tol=tol)
        finally:
            self.set_state(kept)
        return eq if full else eq.xi.copy()

    def set_state_vector(self, x) -> None:
        """Make ``x`` (the state vector of :class:`~flutter_env.models.unsteady.map.StateLayout`:
        points, section, lagged loads, the flow's memory) the current state; a run goes on
        from it with the regular step (leapfrog, BDF2)."""
        OneStepMap(self, capacity=1).to_model(x)

    # -- stepping --------------------------------------------------------------------------

    def _controls(self, damping, force):
        c = np.zeros(self.k) if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (self.k,))
        if not (np.all(np.isfinite(c)) and np.all(c >= 0)):
            raise ValueError(f"damping must be finite and >= 0, got {damping!r}")
        f = np.zeros(self.k, dtype=complex) if force is None else np.broadcast_to(np.asarray(force, complex), (self.k,))
        if not np.all(np.isfinite(f)):
            raise ValueError(f"force must be finite, got {force!r}")
        self._bound_controls(c, f)
        return np.array(c, dtype=float), np.array(f, dtype=complex)

    def _frame_force(self, st: UnsteadyState) -> np.ndarray:
        """-m × the body frame's acceleration at the points (body components)."""
        if not self.section:
            return np.zeros(self.k, dtype=complex)
        h_dd, a_dd = st.qdd
        a_d = st.qd[1]
        alpha = st.q[1]
        m = self.config.mass
        r = st.xi - self.z_ea
        acc = -1j * h_dd * np.exp(1j * alpha) - (1j * a_dd + a_d**2) * r - 2j * a_d * st.v_half
        return -m * acc

    @property
    def compiled(self) -> bool:
        """Whether steps run in the compiled path (:mod:`.unsteady_fast`): ``solver="fast"``,
        the body-frame wake, and a segment that changes few enough panels for the low-rank update."""
        if not self._compiled_config():
            return False
        return self._runner() is not None

    def _compiled_config(self) -> bool:
        return (
            self.config.solver == "fast"
            and self.config.wake == "body"
            and not (self.config.fidelity == "transpiration" and self.transpiration_form != "first_order")
        )

    def _runner(self):
        if self._run is None:
            try:
                self._run = uf.UnsteadyRun(self, 1)
            except ValueError:  # too many changed panels for the update
                self._run = False
        return self._run or None

    def advance(self, n_steps: int, damping=None, force=None) -> UnsteadyAdvance:
        """Take up to ``n_steps`` steps with the control held, stopping at the first that
        fails a check (the state is then the last step's that passed). The compiled path
        where :attr:`compiled`, else the dense reference; the records of every step."""
        c, f = self._controls(damping, force)
        if (
            isinstance(n_steps, bool)
            or not isinstance(n_steps, (int, np.integer))
            or not 0 <= n_steps <= MAX_STEPS_PER_CALL
        ):
            raise ValueError(f"n_steps must be an integer in [0, {MAX_STEPS_PER_CALL:,}], got {n_steps!r}")
        n_steps = int(n_steps)
        rec = _UnsteadyRecords(self.config.dt)
        run = self._runner() if self._compiled_config() else None
        if run is None:
            return self._advance_dense(n_steps, c, f, rec)
        run.load(0, self)
        run.set_gust(0, self._gust)
        run.damping[0] = c
        run.force[0] = f
        active = np.ones(1, dtype=bool)
        remaining = n_steps
        while remaining > 0:
            run.run(remaining, active)
            nd = int(run.n_done[0])
            rec.add_run(run, nd)
            remaining -= nd
            code = int(run.status[0])
            if code == uf.STATUS_OK:
                break
            run.store(0, self)
            # a refused update, or a failed check (the dense step words it): this step densely
            res = self._advance_dense(1, c, f, _UnsteadyRecords(self.config.dt))
            rec.extend(res)
            if res.status != "ok":
                return rec.result(res.status, res.reason, res.message)
            run.load(0, self)
            remaining -= 1
        run.store(0, self)
        return rec.result("ok", None, None)

    def advance_dense(self, n_steps: int, damping=None, force=None) -> UnsteadyAdvance:
        """:meth:`advance` by the dense reference alone (numpy, the whole panel system per
        step), whatever the configuration: the step the compiled path hands back."""
        c, f = self._controls(damping, force)
        return self._advance_dense(int(n_steps), c, f, _UnsteadyRecords(self.config.dt))

    def _advance_dense(self, n_steps, c, f, rec) -> UnsteadyAdvance:
        for _ in range(n_steps):
            try:
                new = self._step_dense(c, f)
            except SimulationError as exc:
                return rec.result("failed", failure_reason(str(exc)), str(exc))
            except (np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
                return rec.result("failed", "solver_error", f"{type(exc).__name__}: {exc}")
            rec.add_state(new)
        return rec.result("ok", None, None)

    def step_python(self, damping=None, force=None) -> UnsteadyState:
        """:meth:`step` by the dense reference (numpy, the whole panel system)."""
        c, f = self._controls(damping, force)
        return self._step_dense(c, f)

    def simulate(
        self,
        T: float,
        damping=None,
        force=None,
        record_every: int = 1,
        on_failure: str = "raise",
        progress: bool = False,
    ) -> UnsteadyTrajectory:
        """Run for time T from the current state and record every k-th step (the first row
        is the current state); as :meth:`FlutterModel.simulate`, with the section's q, q̇."""
        n_steps = self._simulation_steps(T, record_every, on_failure)
        rec = _UnsteadyRecords(self.config.dt)
        rec.add_state(self.state)
        chunks, status, message = self._advance_chunks(n_steps, damping, force, on_failure, progress)
        for res in chunks:
            rec.extend(res)
        out = rec.result(status, None, message)
        keep = (out.n % record_every == 0) | (np.arange(out.n.size) == 0)
        return UnsteadyTrajectory(
            t=out.t[keep],
            xi=out.xi[keep],
            v=out.v_half[keep],
            phi=out.phi[keep],
            dphi_dt=out.dphi_dt[keep],
            lift=out.lift[keep],
            q=out.q[keep],
            qd=out.qd[keep],
            xi_star=self.xi_star.copy(),
            status=status,
            message=message,
        )

    def _step_dense(self, c, f) -> UnsteadyState:
        cfg = self.config
        st = self.state
        dt, m = cfg.dt, cfg.mass
        # the points: leapfrog, damping at the time centre
        F = self.rod_force(st.xi) + st.point_load + f + self._frame_force(st)
        if st.n == 0:
            v_new = st.v_half + 0.5 * dt * (F - c * st.v_half) / m
        else:
            h = 0.5 * dt * c / m
            v_new = (st.v_half * (1.0 - h) + dt * F / m) / (1.0 + h)
        xi_new = st.xi + dt * v_new
        # the section: velocity Verlet
        if self.section:
            q, qd_half, qd_pred = self.body.predict(st.q, st.qd, st.qdd, dt)
        else:
            q, qd_half, qd_pred = st.q, st.qd, st.qd
        kin = Kinematics(alpha=q[1], h=q[0], alpha_dot=qd_pred[1], h_dot=qd_pred[0])
        a_pt = (F - c * v_new) / m
        v_pred = v_new + 0.5 * dt * a_pt  # the points' velocity at t_{n+1}, predicted
        v_wall = self.node_velocities(v_pred)
        nodes = self.nodes_for(xi_new)
        if cfg.fidelity == "transpiration":  # the undeformed contour, the deformation in the wall condition
            rotation = panel_rotations(self.base_nodes, nodes)
            check_rotation((st.n + 1) * dt, rotation)
            offset = node_offsets(self.base_nodes, nodes) if self.transpiration_form == "first_order" else None
            step = self.flow.step(kin, node_velocity=v_wall, panel_rotation=rotation, node_offset=offset)
        else:
            step = self.flow.step(kin, nodes=nodes, node_velocity=v_wall)
        # the actuator (commanded force and damper) pushes on the section as on the point
        actuator = f - c * v_pred
        new = self._sample((st.n + 1) * dt, st.n + 1, xi_new, v_new, q, st.qd, st.qdd, self.flow, step, actuator)
        if self.section:
            new.qd, new.qdd = self.body.correct(q, qd_half, new.section_force, dt)
        self._check(new)
        self.state = new
        return new

    def _check(self, st: UnsteadyState) -> None:
        if not (np.all(np.isfinite(st.xi)) and np.all(np.isfinite(st.v_half)) and np.all(np.isfinite(st.q))):
            raise SimulationError(f"the state turned non-finite at t = {st.t:.6g} (ξ = {st.xi!r}, q = {st.q!r})")
        self.segment.check(st.t, st.xi)
        if self.section and abs(st.q[1] - self.config.section.alpha0) > uf.PITCH_RANGE:
            raise SimulationError(
                f"the section's pitch left the model's range at t = {st.t:.6g}: |α - α0| = "
                f"{abs(st.q[1] - self.config.section.alpha0):.3g} rad > {uf.PITCH_RANGE:g}"
                " (the wake and loads are linearised)"
            )


@dataclass
@short_repr
class UnsteadyAdvance:
    """What :meth:`UnsteadyFlutterModel.advance` did: ``n_done`` steps with, per step,
    the index ``n``, time ``t``, the points' ``xi``, ``v_half``, ``phi``, ``dphi_dt``
    (n_done, k), the ``lift``, the section's ``q`` and ``qd`` (n_done, 2); ``status``
    "ok" or "failed" with the ``reason`` and the model's ``message``."""

    n_done: int
    n: np.ndarray
    t: np.ndarray
    xi: np.ndarray
    v_half: np.ndarray
    phi: np.ndarray
    dphi_dt: np.ndarray
    lift: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    status: str
    reason: str | None
    message: str | None


@dataclass
@short_repr
class UnsteadyTrajectory:
    """A recorded run of the unsteady model (:meth:`UnsteadyFlutterModel.simulate`):
    the fields of :class:`~flutter_env.models.quasi_steady.model.Trajectory` plus the section's q = (h, α), q̇."""

    t: np.ndarray
    xi: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    dphi_dt: np.ndarray
    lift: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    xi_star: np.ndarray
    status: str = "ok"
    message: str = ""

    @property
    def displacement(self) -> np.ndarray:
        return self.xi - self.xi_star[None, :]

    def __len__(self) -> int:
        return self.t.size


class _UnsteadyRecords(StepRecords):
    """Per-step records of an advance, with the section's q and q̇."""

    COLUMNS = (
        *StepRecords.COLUMNS,
        ("q", "rec_q", "q", (0, 2), float),
        ("qd", "rec_qd", "qd", (0, 2), float),
    )

    def result(self, status, reason, message) -> UnsteadyAdvance:
        cols = self.columns()
        n = cols[0]
        return UnsteadyAdvance(n.size, n, n * self.dt, *cols[1:], status=status, reason=reason, message=message)
