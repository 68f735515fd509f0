"""The elastic airfoil segment of paper §5–6: rod tension, the Cauchy–Lagrange
load, the leapfrog integrator (eqs. 17–22) and the lift history (eqs. 25–26),
as fixed by docs/design.md ("paper" model, points 1–8).

Time stepping. The state at t_n holds ξ_n, the half-step velocity
v_{n-1/2} = (ξ_n - ξ_{n-1}) / Δt (0 at t = 0) and the flow about the geometry
of ξ_n. One :meth:`FlutterModel.step` computes the force F_n, advances
v_{n+1/2} = v_{n-1/2} + Δt F_n / m (v_{1/2} = v_0 + Δt/2 · F_0/m, eq. 22),
ξ_{n+1} = ξ_n + Δt v_{n+1/2} (eq. 17), and re-solves the flow; dφ/dt is the
backward difference (φ_{n+1} - φ_n) / Δt. A damping control -c·v enters at
the time centre, v_n = (v_{n-1/2} + v_{n+1/2}) / 2, which keeps the scheme
second order and unconditionally stable in c.

Two paths, one arithmetic. With the fast engine and the default readings
(``speed="gamma"``) the steps run in the compiled stepper
(:mod:`flutter_env.models.quasi_steady.stepper`): :meth:`FlutterModel.advance` takes any
number of substeps in one call, with no Python object per substep.
Otherwise (the dense reference engine, an engine a caller installed, such as
the paper report's reference-gauge wrapper, or ``speed="velocity"``) each
step is :meth:`FlutterModel.step_python`, which works with any engine's
``evaluate``. The two agree to rounding (tests/test_fast_engine.py).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from ..._checks import MAX_STEPS_PER_CALL
from ..._repr import short_repr
from ...aero.engines import DenseEngine, principal_value_speed
from ...aero.kernels import paper_constant
from ...aero.lowrank import FastEngine
from ...aero.panel import outward_node_normals
from ...errors import SimulationError
from ..base import FlutterModel, StepRecords, failure_reason, resolve_config
from ..config import FlutterConfig
from . import stepper

__all__ = ["Advance", "ModelState", "QuasiSteadyModel", "Trajectory", "make_engine"]


def make_engine(config):
    """The flow engine of ``config.solver``: the dense reference or the fast (compiled) one."""
    return DenseEngine(config) if config.solver == "dense" else FastEngine(config)


@dataclass
class ModelState:
    """Everything that determines the future of a run (copyable, picklable)."""

    t: float
    n: int
    xi: np.ndarray  # (k,) complex positions
    v_half: np.ndarray  # (k,) complex, v_{n-1/2}
    gamma: np.ndarray  # (n+1,)
    phi_points: np.ndarray  # (k,)
    dphi_dt_points: np.ndarray  # (k,)
    phi_nodes: np.ndarray | None  # (n+1,)
    dphi_dt_nodes: np.ndarray | None
    lift: float
    #: Ψ = Σ_j W_j φ_j (trapezoid weights of the lift), φ and W at the compiled
    #: stepper's watch nodes: what the next step's lift needs besides γ (None: not known)
    phi_weighted: float | None = None
    phi_watch: np.ndarray | None = None
    weight_watch: np.ndarray | None = None

    def copy(self) -> ModelState:
        return copy.deepcopy(self)


@dataclass
@short_repr
class Trajectory:
    """A recorded run. Arrays have one row per recorded time.

    t : (T,) times; xi, v : (T, k) complex positions and half-step velocities
    v(t - Δt/2); phi, dphi_dt : (T, k) φ and dφ/dt at the points; lift : (T,)
    L(t) (NaN-free: omitted runs raise). ``status`` is "ok" or "failed", with
    ``message`` saying why a failed run stopped.
    """

    t: np.ndarray
    xi: np.ndarray
    v: np.ndarray
    phi: np.ndarray
    dphi_dt: np.ndarray
    lift: np.ndarray
    xi_star: np.ndarray
    status: str = "ok"
    message: str = ""

    @property
    def displacement(self) -> np.ndarray:
        """ξ - ξ*, (T, k) complex."""
        return self.xi - self.xi_star

    def __len__(self) -> int:
        return self.t.size


class QuasiSteadyModel(FlutterModel, family="quasi_steady"):
    """The paper's flutter model: one or more moving points on an airfoil in the
    quasi-steady panel flow (``FlutterConfig(aero="quasi_steady")``, the default).

    Parameters
    ----------
    config : FlutterConfig
    compute_lift : bool
        Evaluate φ at every node each step for L(t) (costs one potential
        evaluation per node); off, ``lift`` is NaN-free but not computed (0).
    """

    def __init__(self, config: FlutterConfig | None = None, compute_lift: bool = True, **overrides):
        config = resolve_config(config, overrides)
        self._setup(config, compute_lift)
        self.engine = make_engine(config)
        self._f_inf = 0.5 * config.U_inf**2 + config.p_inf / config.rho
        self._steady = None
        self._run = None  # the compiled stepper's arrays (N = 1), built on first use
        self.state: ModelState | None = None
        self.reset()

    # -- geometry -------------------------------------------------------------

    def _segment_geometry(self, nodes):
        """Inward normal n_in and force length ℓ at each moving point.

        ``nodes`` is one contour, (n+1,), or a batch of contours of the same
        airfoil, (N, n+1) (the batched vector env); the results have shape
        ``nodes.shape[:-1] + (k,)``.
        """
        d = self.moving
        a = nodes[..., d] - nodes[..., d - 1]
        b = nodes[..., d + 1] - nodes[..., d]
        la, lb = np.abs(a), np.abs(b)
        cfg = self.config
        if cfg.normal == "bisector":
            s = -1j * (a / la + b / lb)  # sum of the two panels' inward normals
            n_in = s / np.abs(s)
        elif cfg.normal == "chord":
            c = self.segment.hi - self.segment.lo
            n_in = np.broadcast_to(-1j * c / np.abs(c), la.shape)
        else:
            n_in = np.broadcast_to(self.segment.undeformed_inward, la.shape)
        if cfg.force_scale == "tributary":
            ell = 0.5 * (la + lb)
        elif cfg.force_scale == "c3_chord2":
            ell = np.full(la.shape, 8.0)
        else:
            ell = np.full(la.shape, 1.0)
        return n_in, ell

    # -- forces ---------------------------------------------------------------

    def rod_energy(self, xi: np.ndarray) -> float:
        """Elastic energy Σ (E ℓ0 / 2) ε² whose negative gradient is :meth:`rod_force`."""
        return self.segment.rod_energy(xi)

    def pressure(self, nodes, gamma, dphi_dt_points, v_half) -> np.ndarray:
        """Pressure at each moving point (docs/design.md point 3, or "bernoulli")."""
        cfg = self.config
        if cfg.speed == "gamma":
            speed = np.abs(gamma[self.moving])
        else:
            speed = principal_value_speed(nodes, gamma, cfg.U_inf, cfg.alpha, self.moving)
        if cfg.pressure == "paper":
            return cfg.rho * (0.5 * speed**2 - cfg.dphi_sign * dphi_dt_points + self._f_inf)
        # bernoulli: ∂φ/∂t = dφ/dt - v·∇φ, ∇φ the surface velocity at the node
        tangent = -1j * outward_node_normals(nodes)[self.moving]
        grad_phi = gamma[self.moving] * tangent
        v_dot_grad = (np.conj(v_half) * grad_phi).real
        dphi_partial = dphi_dt_points - v_dot_grad
        return cfg.p_inf + cfg.rho * (0.5 * cfg.U_inf**2 - 0.5 * speed**2 - cfg.dphi_sign * dphi_partial)

    def aero_force(self, nodes, gamma, dphi_dt_points, v_half) -> np.ndarray:
        """F_dyn = p · n_in · ℓ (docs/design.md point 4)."""
        n_in, ell = self._segment_geometry(nodes)
        return self.pressure(nodes, gamma, dphi_dt_points, v_half) * n_in * ell

    def total_force(self, state: ModelState, force=None) -> np.ndarray:
        """Rods + aerodynamic load + commanded force at the state's time (no damping)."""
        nodes = self.nodes_for(state.xi)
        F = self.rod_force(state.xi) + self.aero_force(nodes, state.gamma, state.dphi_dt_points, state.v_half)
        if force is not None:
            F = F + force
        return F

    # -- lift -----------------------------------------------------------------

    def lift_of(self, nodes, gamma, dphi_dt_nodes) -> float:
        """L = ρ ∮ (|u|²/2 - dφ/dt) n_L ds (docs/design.md point 7), trapezoidal in
        the node values; n_L is the outward normal's component perpendicular to
        the free stream (n_y for α = 0): n_out ds = i dz on a clockwise contour."""
        f = 0.5 * gamma**2
        if dphi_dt_nodes is not None:
            f = f - dphi_dt_nodes
        dz = np.diff(nodes) * np.exp(-1j * self.config.alpha)
        return float(self.config.rho * np.sum(0.5 * (f[:-1] + f[1:]) * dz.real))

    @property
    def steady_lift(self) -> float:
        """L0: the lift of the undeformed airfoil in steady flow (same quadrature)."""
        if self._steady is None:
            s = self.engine.evaluate(self.base_nodes, need_nodes=False)
            self._steady = self.lift_of(self.base_nodes, s.gamma, None)
        return self._steady

    # -- state ----------------------------------------------------------------

    def _flow_state(self, t, n, xi, v_half, prev: ModelState | None) -> ModelState:
        nodes = self.nodes_for(xi)
        need = self.compute_lift
        s = self.engine.evaluate(nodes, need_nodes=need)
        if self.config.phi_gauge == "infinity":
            shift = paper_constant(nodes, s.gamma).real  # O(n): one constant over the field
            s.phi_points = s.phi_points - shift
            if s.phi_nodes is not None:
                s.phi_nodes = s.phi_nodes - shift
        dt = self.config.dt
        psi = phi_watch = w_watch = None
        if need and self.compiled:
            # what the compiled stepper's next lift needs (stepper module docstring)
            W = stepper.trapezoid_weights(nodes, self.config.alpha)
            watch = self._runner().st.C
            psi, phi_watch, w_watch = float(W @ s.phi_nodes), s.phi_nodes[watch].copy(), W[watch].copy()
        if prev is None:
            dpp = np.zeros(self.k)
            dpn = np.zeros(nodes.size) if need else None
            lift = self.lift_of(nodes, s.gamma, dpn) if need else 0.0
        else:
            dpp = (s.phi_points - prev.phi_points) / dt
            if not need:
                dpn, lift = None, 0.0
            elif prev.phi_nodes is not None:
                dpn = (s.phi_nodes - prev.phi_nodes) / dt
                lift = self.lift_of(nodes, s.gamma, dpn)
            else:
                # a state of the compiled stepper, which keeps Ψ and the watch nodes'
                # φ and W instead of φ at every node: Σ W dφ/dt from those (stepper docs)
                dpn = None
                old = prev.phi_weighted + float(w_watch @ prev.phi_watch - prev.weight_watch @ prev.phi_watch)
                lift = self.lift_of(nodes, s.gamma, None) - self.config.rho * (psi - old) / dt
        return ModelState(
            t=t,
            n=n,
            xi=xi,
            v_half=v_half,
            gamma=s.gamma,
            phi_points=s.phi_points,
            dphi_dt_points=dpp,
            phi_nodes=s.phi_nodes,
            dphi_dt_nodes=dpn,
            lift=lift,
            phi_weighted=psi,
            phi_watch=phi_watch,
            weight_watch=w_watch,
        )

    def reset(self, perturbation=0.0) -> ModelState:
        """Start at ξ(0) = ξ* + ξ̂ with v(0) = 0 (eqs. 19–20) and dφ/dt(0) = 0."""
        xh = self.segment.perturbation(perturbation)
        xi0 = self.xi_star + xh
        self.state = self._flow_state(0.0, 0, xi0, np.zeros(self.k, dtype=complex), None)
        self._check(self.state)
        return self.state

    def get_state(self) -> ModelState:
        return self.state.copy()

    def set_state(self, state: ModelState) -> None:
        if state.xi.shape != (self.k,):
            raise ValueError(f"state has {state.xi.shape} points, the model {self.k}")
        self.state = state.copy()

    def _check(self, st: ModelState) -> None:
        if not (np.all(np.isfinite(st.xi)) and np.all(np.isfinite(st.gamma)) and np.all(np.isfinite(st.v_half))):
            raise SimulationError(f"the state turned non-finite at t = {st.t:.6g} (ξ = {st.xi!r})")
        self.segment.check(st.t, st.xi)

    # -- time stepping --------------------------------------------------------

    def _controls(self, damping, force):
        if damping is None:
            c = np.zeros(self.k)
        else:
            c = np.asarray(damping, dtype=float)
            if c.ndim == 0:
                c = np.full(self.k, float(c))
            if c.shape != (self.k,) or not np.all(np.isfinite(c)) or np.any(c < 0):
                raise ValueError(f"damping must be finite, >= 0, scalar or shape ({self.k},); got {damping!r}")
        f = None if force is None else self.segment.points(force, "force")
        self._bound_controls(c, f)
        return c, f

    @property
    def compiled(self) -> bool:
        """Whether steps run in the compiled stepper (the fast engine and the readings it implements)."""
        return type(self.engine) is FastEngine and stepper.supports(self.config)

    def _runner(self) -> stepper.Run:
        run = self._run
        if run is None or run.engine is not self.engine:
            run = self._run = stepper.Run(self, 1)
            run.set_parameters(0, self.config)
        return run

    def step_python(self, damping=None, force=None) -> ModelState:
        """:meth:`step` by the Python path, with any engine's ``evaluate``."""
        c, f = self._controls(damping, force)
        return self._step_python(c, f)

    def _step_python(self, c, f) -> ModelState:
        st = self.state
        cfg = self.config
        dt, m = cfg.dt, cfg.mass
        F = self.total_force(st, f)
        if st.n == 0:
            # eq. (22): v(Δt/2) = v(0) + Δt/2 · a(0), with the damping force -c·v(0)
            # (zero after reset(), where v(0) = 0; not for a state set with v(0) ≠ 0)
            v_new = st.v_half + 0.5 * dt * (F - c * st.v_half) / m
        else:
            h = 0.5 * dt * c / m
            v_new = (st.v_half * (1.0 - h) + dt * F / m) / (1.0 + h)
        xi_new = st.xi + dt * v_new
        new = self._flow_state(st.t + dt, st.n + 1, xi_new, v_new, st)
        new.t = (st.n + 1) * dt
        self._check(new)
        self.state = new
        return new

    def advance(self, n_steps: int, damping=None, force=None, admissible=None) -> Advance:
        """Take up to ``n_steps`` steps with the control held, stopping at the
        first that fails a check (the state is then the last step's that passed).

        ``admissible``: None, or (limit, v_scale, phi_scale, dphi_scale, phi_eq)
        (per point, as the environments' admissible set): a step whose scaled
        velocity components, φ - φ_eq or dφ/dt lie beyond ±limit, or whose lift
        is not finite, fails with reason "admissible". Returns an :class:`Advance`.
        """
        c, f = self._controls(damping, force)
        if (
            isinstance(n_steps, bool)
            or not isinstance(n_steps, (int, np.integer))
            or not 0 <= n_steps <= MAX_STEPS_PER_CALL
        ):
            raise ValueError(f"n_steps must be an integer in [0, {MAX_STEPS_PER_CALL:,}], got {n_steps!r}")
        n_steps = int(n_steps)
        if not self.compiled:
            return self._advance_python(n_steps, c, f, admissible)
        run = self._runner()
        run.load(0, self.state)
        run.damping[0] = c
        run.force[0] = 0.0 if f is None else f
        if admissible is None:
            run.set_admissible(None, None, None, None)
        else:
            limit, vs, ps, ds, phi_eq = admissible
            run.set_admissible(limit, vs, ps, ds)
            run.phi_eq[0] = phi_eq
        rec = _Records(self.config.dt, self.compute_lift)
        active = np.ones(1, dtype=bool)
        remaining = n_steps
        while remaining > 0:
            run.run(remaining, active)
            nd = int(run.n_done[0])
            rec.add_run(run, nd)
            remaining -= nd
            code = int(run.status[0])
            if code == stepper.STATUS_OK:
                break
            self.state = run.state(0, ModelState, self.config.dt)
            if code == stepper.STATUS_FALLBACK:
                # the update was refused: this step by the exact path
                res = self._advance_python(1, c, f, admissible)
                rec.extend(res)
                if res.status != "ok":
                    return rec.result(res.status, res.reason, res.message, res.failed_state)
                run.load(0, self.state)
                remaining -= 1
                continue
            failed = self._failed_state(run, 0)
            reason, message = self._failure(code, run, failed, 0)
            return rec.result("failed", reason, message, failed)
        self.state = run.state(0, ModelState, self.config.dt)
        if not self.compute_lift:
            self.state.lift = 0.0
        return rec.result("ok", None, None, None)

    def _advance_python(self, n_steps, c, f, admissible) -> Advance:
        rec = _Records(self.config.dt, self.compute_lift)
        for _ in range(n_steps):
            prev = self.state
            try:
                new = self._step_python(c, f)
            except SimulationError as exc:
                return rec.result("failed", failure_reason(str(exc)), str(exc), None)
            except (np.linalg.LinAlgError, FloatingPointError, ValueError) as exc:
                self.state = prev
                return rec.result("failed", "solver_error", f"{type(exc).__name__}: {exc}", None)
            if admissible is not None and not _admissible(new, *admissible):
                self.state = prev
                return rec.result("failed", "admissible", None, new)
            rec.add_state(new)
        return rec.result("ok", None, None, None)

    def _failed_state(self, run, e: int) -> ModelState:
        """The state that failed a check in environment e of the compiled stepper
        (for messages; its γ is the last admissible state's)."""
        n = int(run.nstep[e]) + 1
        return ModelState(
            t=float(run.fail[e, 0]),
            n=n,
            xi=run.fail_xi[e].copy(),
            v_half=run.fail_v[e].copy(),
            gamma=run.gamma[e].copy(),
            phi_points=run.fail_phi[e].copy(),
            dphi_dt_points=run.fail_dphi[e].copy(),
            phi_nodes=None,
            dphi_dt_nodes=None,
            lift=float(run.fail[e, 3]),
        )

    def _failure(self, code, run, failed: ModelState, e: int) -> tuple[str, str | None]:
        """(reason, message) of a compiled step that failed in environment e: the Python checks' words."""
        t = failed.t
        p = int(run.fail[e, 1])
        value = float(run.fail[e, 2])
        if code == stepper.STATUS_NON_FINITE:
            return "non_finite", f"the state turned non-finite at t = {t:.6g} (ξ = {failed.xi!r})"
        if code == stepper.STATUS_BOUND:
            return "displacement_bound", (
                f"point {p} left the contour's neighbourhood at t = {t:.6g}: |ξ - ξ*| = {value:.4g}"
                f" exceeds the bound {self.segment.bound[p]:.4g} (the shorter rod's rest length)"
            )
        if code == stepper.STATUS_COLLAPSE:
            j, p = divmod(p, self.k)
            return "collapse", (
                f"point {p} collapsed onto its neighbour at t = {t:.6g}: rod {j} is at {value:.3g} of its rest length"
            )
        return "admissible", None

    def equilibrium(self, damping=None, force=None, tol: float = 1e-12, max_iter: int = 50) -> np.ndarray:
        """The static state (v = 0, dφ/dt = 0): ξ per point with zero net force.

        Newton's method with a finite-difference Jacobian (scipy's hybrid
        solver for the first guess) until |F| ≤ tol·(E + |F_aero|) or better.
        """
        from scipy.optimize import root

        _, f = self._controls(damping, force)
        engine = self.engine

        def resid(x):
            xi = x[: self.k] + 1j * x[self.k :]
            nodes = self.nodes_for(xi)
            s = engine.evaluate(nodes, need_nodes=False)
            F = self.rod_force(xi) + self.aero_force(nodes, s.gamma, np.zeros(self.k), np.zeros(self.k))
            if f is not None:
                F = F + f
            return np.concatenate([F.real, F.imag])

        # a first guess that breaks the zero normal stiffness of straight rods:
        # move along the undeformed inward normal until the rods carry the load
        x0 = np.concatenate([self.xi_star.real, self.xi_star.imag])
        sol = root(resid, x0, method="hybr", options={"xtol": 1e-14, "maxfev": 2000})
        x = sol.x
        scale = max(self.config.E, 1e-300)
        for _ in range(max_iter):
            r = resid(x)
            if np.max(np.abs(r)) <= tol * scale:
                break
            h = 1e-7 * np.max(self.segment.rest)
            J = np.empty((x.size, x.size))
            for j in range(x.size):
                dx = np.zeros_like(x)
                dx[j] = h
                J[:, j] = (resid(x + dx) - resid(x - dx)) / (2 * h)
            x = x - np.linalg.solve(J, r)
        r = resid(x)
        if np.max(np.abs(r)) > 1e3 * tol * scale:
            raise SimulationError(f"equilibrium not found: residual force {np.max(np.abs(r)):.3g}")
        xi = x[: self.k] + 1j * x[self.k :]
        if np.any(np.abs(xi - self.xi_star) > self.segment.bound):
            raise SimulationError(f"equilibrium {xi!r} lies outside the displacement bound")
        return xi

    def simulate(
        self,
        T: float,
        damping=None,
        force=None,
        record_every: int = 1,
        on_failure: str = "raise",
        progress: bool = False,
    ) -> Trajectory:
        """Run for time T from the current state and record every k-th step.

        The first row is the current state (t of the model now), then every
        step whose global index is a multiple of ``record_every``. Runs are
        deterministic and independent of how they are chunked. ``on_failure``:
        "raise" re-raises :class:`SimulationError`; "truncate" returns the
        trajectory up to the failure with ``status="failed"``.
        """
        n_steps = self._simulation_steps(T, record_every, on_failure)
        first = self.state
        chunks, status, message = self._advance_chunks(n_steps, damping, force, on_failure, progress)
        n = np.concatenate([[first.n]] + [r.n for r in chunks]).astype(np.int64)
        keep = np.concatenate([[True], (n[1:] % record_every) == 0])

        def column(name, first_value):
            rows = [np.asarray(first_value)[None, ...]] + [getattr(r, name) for r in chunks]
            return np.concatenate(rows)[keep]

        traj = Trajectory(
            t=column("t", first.t),
            xi=column("xi", first.xi),
            v=column("v_half", first.v_half),
            phi=column("phi", first.phi_points),
            dphi_dt=column("dphi_dt", first.dphi_dt_points),
            lift=column("lift", first.lift),
            xi_star=self.xi_star.copy(),
            status=status,
            message=message,
        )
        return traj


@dataclass
@short_repr
class Advance:
    """What :meth:`FlutterModel.advance` did: ``n_done`` steps, with per step
    (arrays of length n_done) the step index ``n``, time ``t``, ``xi``,
    ``v_half`` (v_{n+1/2} after the step, (n_done, k)), ``phi`` and ``dphi_dt``
    at the points and the ``lift``; ``status`` "ok" or "failed", with the
    ``reason`` ("displacement_bound", "collapse", "non_finite",
    "simulation_error", "solver_error" or "admissible"), the model's ``message`` (None for
    "admissible": the caller words it) and the ``failed_state`` (the state
    that failed the check; None when the model's own check failed in Python).
    A flow solve that raised (LinAlgError, FloatingPointError, ValueError) ends
    the advance with reason "solver_error"."""

    n_done: int
    n: np.ndarray
    t: np.ndarray
    xi: np.ndarray
    v_half: np.ndarray
    phi: np.ndarray
    dphi_dt: np.ndarray
    lift: np.ndarray
    status: str
    reason: str | None
    message: str | None
    failed_state: ModelState | None


class _Records(StepRecords):
    """Per-step records of an advance, from the compiled stepper's arrays or from states."""

    def __init__(self, dt: float, compute_lift: bool = True):
        super().__init__(dt)
        self.compute_lift = compute_lift

    def result(self, status, reason, message, failed) -> Advance:
        n, xi, v, phi, dphi, lift = self.columns()
        return Advance(
            n_done=int(n.size),
            n=n,
            t=n * self.dt,
            xi=xi,
            v_half=v,
            phi=phi,
            dphi_dt=dphi,
            lift=lift if self.compute_lift else np.zeros_like(lift),
            status=status,
            reason=reason,
            message=message,
            failed_state=failed,
        )


def _admissible(st: ModelState, limit, v_scale, phi_scale, dphi_scale, phi_eq) -> bool:
    """The environments' admissible set (the arithmetic of envs.control.AdmissibleSet)."""
    if not np.isfinite(st.lift):
        return False
    for p in range(st.xi.size):
        v = st.v_half[p]
        if not (
            abs(v.real / v_scale[p]) <= limit
            and abs(v.imag / v_scale[p]) <= limit
            and abs((st.phi_points[p] - phi_eq[p]) / phi_scale[p]) <= limit
            and abs(st.dphi_dt_points[p] / dphi_scale[p]) <= limit
        ):
            return False
    return True
