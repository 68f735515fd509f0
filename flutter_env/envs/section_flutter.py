"""``AirfoilFlutter-v1`` and ``AirfoilFlutterForcing-v1``: flutter that is physics.

A NACA 0012 typical section (chord 2, so b = 1) on plunge and pitch springs
with Lee, Price & Wong's structural parameters and a hardening cubic pitch
spring, in the unsteady panel flow (Kelvin wake, unsteady Kutta condition,
moving-wall condition, fixed-point ∂φ/∂t; :mod:`flutter_env.aero.unsteady`),
above its flutter speed: the uncontrolled motion is a bounded supercritical
limit cycle. The paper's elastic segment is its actuator: a morphing trailing
edge over x/c = 0.85-1 of both surfaces (:mod:`flutter_env.fsi.actuator`), one
moving point on each surface on rods to x/c = 0.85 and to the trailing edge,
driven together by one action. See :class:`SectionFlutterEnv` for the spaces,
reward and arguments, ``docs/section_flutter.md`` for the design and the
measured numbers, and ``scripts/v1_design.py`` for the script that measures
them.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .._checks import integer, real_number
from ..fsi import FlutterConfig, FlutterModel, SimulationError
from ..fsi import unsteady_fast as uf
from ..fsi.actuator import TrailingEdgeSegment, segment_airfoil
from ..fsi.section import SectionParameters
from . import control as ctl

__all__ = [
    "DEFAULT_U_RATIO",
    "V1_FLUTTER_SPEED",
    "SectionFlutterEnv",
    "SectionFlutterVectorEnv",
    "reference_cycle",
    "v1_config",
]

#: U_F/(b ω_α) of the v1 coupled model (segment on its structural damping, no
#: control): the zero of the flutter mode's growth rate, measured by
#: :func:`measure_flutter_speed` (scripts/v1_design.py; tests/test_section_env.py
#: re-measures it, slow). Lee-Price-Wong's section with Jones's Wagner
#: approximation gives 6.285 (thin plate); the panel model's NACA 0012 flutters lower.
V1_FLUTTER_SPEED = 6.171
#: The default operating point, U/U_F.
DEFAULT_U_RATIO = 1.1
#: Cubic pitch-spring coefficient β_α (rad⁻²): the default cycle's pitch amplitude ≈ 4.5°.
DEFAULT_BETA = 40.0
#: Mean angle of attack: the pitch spring's zero α0 (rad).
DEFAULT_ALPHA0 = math.radians(3.0)
DEFAULT_DT = 0.1  # U∞Δt/b = 0.1, the body-frame wake's bound
DEFAULT_SUBSTEPS = 20  # control interval 2.0 time units, ~37 control steps per period
DEFAULT_MAX_EPISODE_STEPS = 400  # 800 time units, ~11 limit-cycle periods
DEFAULT_N_PANELS = 120
DEFAULT_POINT_MASS = 5.0
DEFAULT_ROD_E = 0.5
DEFAULT_PRETENSION = 0.75
#: Structural damping of the segment (each point): ζ ≈ 3 % of its normal mode.
DEFAULT_SEGMENT_DAMPING = 0.5
#: Largest controllable damping per point (about the segment's critical damping 2 m ω_n ≈ 14).
DEFAULT_C_MAX = 15.0
#: Largest actuator force per point (along -y of the body frame; static deflection ≈ F/9.4).
DEFAULT_F_MAX = 0.25
DEFAULT_PITCH_LIMIT = math.radians(15.0)
DEFAULT_TERMINATION_PENALTY = 1.0
#: Uncontrolled transient before the reference cycle is sampled (time units) and its window.
REFERENCE_TRANSIENT = 600.0
REFERENCE_PERIODS = 3.0

CONTROL_MODES = ("damping", "forcing")
START_RULES = ("attractor", "perturbation")
TERMINATION_REASONS = (
    "pitch_limit",
    "divergence",
    "displacement_bound",
    "collapse",
    "non_finite",
    "observation_limit",
    "solver_error",
)
_STATUS_REASON = {
    uf.STATUS_NON_FINITE: "non_finite",
    uf.STATUS_BOUND: "displacement_bound",
    uf.STATUS_COLLAPSE: "collapse",
    uf.STATUS_PITCH: "pitch_limit",
}
# the per-environment arrays of an UnsteadyRun that make up its state
_FIELDS = (
    "xi",
    "v",
    "q",
    "qd",
    "qdd",
    "gamma",
    "circ",
    "G",
    "mom",
    "phi1",
    "phi0",
    "nstep",
    "point_load",
    "sec_force",
    "lift",
    "moment",
    "phi_pts",
    "dphi_pts",
)


def v1_config(
    U_ratio: float = DEFAULT_U_RATIO,
    beta_alpha: float = DEFAULT_BETA,
    alpha0: float = DEFAULT_ALPHA0,
    n_panels: int = DEFAULT_N_PANELS,
    dt: float = DEFAULT_DT,
    segment: TrailingEdgeSegment | None = None,
    point_mass: float = DEFAULT_POINT_MASS,
    rod_E: float = DEFAULT_ROD_E,
    pretension: float = DEFAULT_PRETENSION,
    flutter_speed: float = V1_FLUTTER_SPEED,
    **model_options,
) -> FlutterConfig:
    """The FlutterConfig of the v1 envs: the typical section with the trailing-edge
    segment at U∞ = 1, U_star = U_ratio · ``flutter_speed`` (U/(b ω_α))."""
    U_ratio = real_number("U_ratio", U_ratio, low=0.1, high=5.0)
    flutter_speed = real_number("flutter_speed", flutter_speed, positive=True, high=50.0)
    af, moving = segment_airfoil("0012", chord=2.0, n_panels=n_panels, segment=segment)
    seg = segment if segment is not None else TrailingEdgeSegment()
    section = model_options.pop("section", None)
    if section is None:
        section = SectionParameters.lee_price_wong(beta_alpha=float(beta_alpha), alpha0=float(alpha0))
    kw = dict(
        airfoil=af,
        moving_nodes=moving,
        half_width=seg.half_width,
        aero="unsteady",
        structure="typical_section",
        section=section,
        U_star=U_ratio * flutter_speed,
        U_inf=1.0,
        dt=dt,
        E=rod_E,
        mass=point_mass,
        pretension=pretension,
    )
    kw.update(model_options)
    return FlutterConfig(**kw)


# -- the uncontrolled reference cycle ---------------------------------------------


@dataclass(frozen=True)
class ReferenceCycle:
    """The static equilibrium and the uncontrolled limit cycle of one configuration:
    the reference of the v1 envs' rewards, observations and starts.

    lift_eq : the static equilibrium's lift (L0 of the reward); lift_rigid the steady
    lift of the undeformed airfoil held at α0. q_eq, xi_eq : the equilibrium's (h, α)
    and points. Means, half peak-to-peak amplitudes and the angular frequency ω of
    the cycle over its window; ``snapshots`` the states at every control step there.
    """

    lift_eq: float
    lift_rigid: float
    q_eq: np.ndarray
    xi_eq: np.ndarray
    xi_star: np.ndarray
    normal_stiffness: float
    mean_q: np.ndarray
    amplitude_q: np.ndarray
    mean_xi: np.ndarray
    mean_phi: np.ndarray
    std_phi: np.ndarray
    mean_lift: float
    lift_amplitude: float
    frequency: float
    snapshots: tuple
    transient: float
    window: float

    @property
    def period(self) -> float:
        return 2 * math.pi / self.frequency

    @property
    def pitch_amplitude(self) -> float:
        return float(self.amplitude_q[1])

    @property
    def plunge_amplitude(self) -> float:
        return float(self.amplitude_q[0])


def _snapshot(run, e: int) -> dict:
    return {f: np.copy(getattr(run, f)[e]) for f in _FIELDS}


def _restore(run, e: int, snap: dict) -> None:
    for f in _FIELDS:
        getattr(run, f)[e] = snap[f]


def _frequency(t, x) -> float:
    """Angular frequency from the upward zero crossings of x - mean (linear interpolation)."""
    y = x - x.mean()
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    if i.size < 2:
        return float("nan")
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return float(2 * math.pi * (i.size - 1) / (tc[-1] - tc[0]))


_REFERENCES: dict = {}


@dataclass(frozen=True)
class StaticReference:
    """The static equilibrium of one configuration (:meth:`UnsteadyFlutterModel.equilibrium`):
    its lift (L0 of the reward), (h, α), points, and the segment's normal stiffness there;
    ``lift_rigid`` the steady lift of the undeformed airfoil held at α0."""

    lift_eq: float
    lift_rigid: float
    q_eq: np.ndarray
    xi_eq: np.ndarray
    xi_star: np.ndarray
    normal_stiffness: float
    snapshots: tuple = ()


def static_reference(config: FlutterConfig) -> StaticReference:
    """The :class:`StaticReference` of ``config`` (cached per process); raises
    SimulationError (EquilibriumError) when there is none: static divergence."""
    key = ("static", ctl.config_key(config))
    if key in _REFERENCES:
        return _REFERENCES[key]
    model = FlutterModel(config)
    eq = model.equilibrium(full=True)
    k = model.k
    # the equilibrium's lift: the stepper's own at the fixed point
    model.set_state_vector(eq.state)
    model.advance(1)
    out = StaticReference(
        lift_eq=float(model.state.lift),
        lift_rigid=float(model.steady_lift),
        q_eq=np.array(eq.q, dtype=float),
        xi_eq=np.array(eq.xi),
        xi_star=np.array(model.xi_star),
        normal_stiffness=float(np.abs(np.diag(eq.stiffness)[k : 2 * k]).mean()),  # ∂F_y/∂y per point
    )
    _REFERENCES[key] = out
    return out


def reference_cycle(
    config: FlutterConfig,
    segment_damping: float = DEFAULT_SEGMENT_DAMPING,
    substeps: int = DEFAULT_SUBSTEPS,
    transient: float = REFERENCE_TRANSIENT,
    periods: float = REFERENCE_PERIODS,
) -> ReferenceCycle:
    """The :class:`ReferenceCycle` of ``config`` (cached per process): the static
    equilibrium (:meth:`UnsteadyFlutterModel.equilibrium`), then an uncontrolled run
    (the segment on its structural damping) from it with the pitch raised by 0.06 rad,
    ``transient`` time units, then ``periods`` periods sampled every control step.

    Raises SimulationError when there is no static equilibrium (static divergence)
    or the uncontrolled run leaves the model (no bounded cycle to start on)."""
    key = (ctl.config_key(config), float(segment_damping), int(substeps), float(transient), float(periods))
    if key in _REFERENCES:
        return _REFERENCES[key]
    st = static_reference(config)
    model = FlutterModel(config)
    k = model.k
    model.reset(perturbation=st.xi_eq - model.xi_star, section_state=(st.q_eq[0], st.q_eq[1] + 0.06, 0.0, 0.0))
    dt = config.dt
    c = np.full(k, float(segment_damping))
    res = model.advance(int(round(transient / dt)), damping=c)
    if res.status != "ok":
        raise SimulationError(f"the uncontrolled v1 run did not settle on a bounded cycle: {res.message}")
    # one period's guess from the transient's last part
    tail = slice(res.n_done // 2, None)
    w = _frequency(res.t[tail], res.q[tail, 1])
    if not np.isfinite(w):
        raise SimulationError(
            "the uncontrolled v1 run has no oscillation to sample (the section is below its flutter speed "
            f"or the cycle decayed): pitch {np.degrees(res.q[-1, 1]):.3g} deg at t = {res.t[-1]:.6g}"
        )
    interval = substeps * dt
    n_ctrl = int(math.ceil(periods * 2 * math.pi / w / interval))
    run = uf.UnsteadyRun(model, 1)
    run.load(0, model)
    run.damping[0] = c
    active = np.ones(1, dtype=bool)
    snaps, t_rec, q_rec, xi_rec, phi_rec, lift_rec = [], [], [], [], [], []
    for j in range(n_ctrl):
        snaps.append(_snapshot(run, 0))
        run.run(substeps, active)
        if int(run.status[0]) != uf.STATUS_OK:
            raise SimulationError(f"the uncontrolled v1 cycle left the compiled path (status {int(run.status[0])})")
        t_rec.append(transient + (j * substeps + np.arange(1, substeps + 1)) * dt)
        q_rec.append(run.rec_q[0, :substeps].copy())
        xi_rec.append(run.rec_xi[0, :substeps].copy())
        phi_rec.append(run.rec_phi[0, :substeps].copy())
        lift_rec.append(run.rec_lift[0, :substeps].copy())
    t = np.concatenate(t_rec)
    q = np.concatenate(q_rec)
    xi = np.concatenate(xi_rec)
    phi = np.concatenate(phi_rec)
    lift = np.concatenate(lift_rec)
    # a limit cycle keeps its amplitude over the window (a decaying transient does not)
    n_per = max(2, int(round(2 * math.pi / w / dt)))
    first, last = np.ptp(q[:n_per, 1]), np.ptp(q[-n_per:, 1])
    if not last >= 0.95 * first or last < 1e-5:
        raise SimulationError(
            f"the uncontrolled v1 run has no oscillation to sample that keeps its amplitude: pitch range "
            f"{math.degrees(first):.3g} deg over the window's first period, {math.degrees(last):.3g} deg over its "
            f"last (U_star = {config.U_star:.4g}; below the flutter speed the motion decays)"
        )
    ref = ReferenceCycle(
        lift_eq=st.lift_eq,
        lift_rigid=st.lift_rigid,
        q_eq=st.q_eq,
        xi_eq=st.xi_eq,
        xi_star=st.xi_star,
        normal_stiffness=st.normal_stiffness,
        mean_q=q.mean(axis=0),
        amplitude_q=0.5 * np.ptp(q, axis=0),
        mean_xi=xi.mean(axis=0),
        mean_phi=phi.mean(axis=0),
        std_phi=np.maximum(phi.std(axis=0), 1e-9),
        mean_lift=float(lift.mean()),
        lift_amplitude=float(0.5 * np.ptp(lift)),
        frequency=_frequency(t, q[:, 1]),
        snapshots=tuple(snaps),
        transient=float(transient),
        window=float(n_ctrl * interval),
    )
    _REFERENCES[key] = ref
    return ref


def measure_flutter_speed(
    U_stars=(6.05, 6.15, 6.25, 6.35), kick: float = 0.003, duration: float = 900.0, **design
) -> tuple[float, list]:
    """U_F/(b ω_α) of the v1 coupled model: the growth rate of the flutter mode at
    each U* of ``U_stars`` (uncontrolled runs from the static equilibrium with the
    pitch raised by ``kick`` rad, the segment on its structural damping; β_α = 0, so
    the motion is linear), fitted by the matrix pencil on α and h over the run less
    its first 150 time units; the zero of the rates by a quadratic through the bracketing
    speeds and the nearer neighbour (linear where there is none).

    Returns (U_F*, [(U*, rate, ω) ...]), rates and ω per time unit."""
    from ..analysis.section_unsteady import matrix_pencil

    damping = design.pop("segment_damping", DEFAULT_SEGMENT_DAMPING)
    rates = []
    for Us in U_stars:
        cfg = v1_config(U_ratio=Us / V1_FLUTTER_SPEED, beta_alpha=0.0, **design)
        model = FlutterModel(cfg)
        eq = model.equilibrium(full=True)
        model.reset(perturbation=eq.xi - model.xi_star, section_state=(eq.q[0], eq.q[1] + kick, 0.0, 0.0))
        res = model.advance(int(round(duration / cfg.dt)), damping=damping)
        if res.status != "ok":
            raise SimulationError(f"U* = {Us}: {res.message}")
        every = 10
        keep = slice(int(150 / cfg.dt), None, every)
        y = np.vstack([res.q[keep, 1] - eq.q[1], res.q[keep, 0] - eq.q[0]])
        y = y / np.abs(y).max(axis=1, keepdims=True)
        poles, _, _ = matrix_pencil(y, every * cfg.dt, order=4)
        osc = poles[(poles.imag > 0.02) & (poles.imag < 0.5)]
        p = osc[np.argmax(osc.real)]
        rates.append((float(Us), float(p.real), float(p.imag)))
    r = np.array([x[1] for x in rates])
    s = np.array([x[0] for x in rates])
    cross = np.flatnonzero((r[:-1] < 0) & (r[1:] >= 0))
    if cross.size == 0:
        raise ValueError(f"no zero crossing of the growth rate in U* = {list(U_stars)}: rates {r.tolist()}")
    i = int(cross[0])
    # a quadratic through the bracket and its nearer neighbour (the rate curves near the zero)
    j = [i - 1, i, i + 1] if i > 0 and (i + 2 >= s.size or abs(r[i - 1]) < abs(r[i + 2])) else [i, i + 1, i + 2]
    j = [m for m in j if 0 <= m < s.size]
    if len(j) == 3:
        roots = np.roots(np.polyfit(s[j], r[j], 2))
        roots = roots[np.isreal(roots)].real
        roots = roots[(roots >= s[i]) & (roots <= s[i + 1])]
        if roots.size == 1:
            return float(roots[0]), rates
    return float(s[i] - r[i] * (s[i + 1] - s[i]) / (r[i + 1] - r[i])), rates


# -- the batched core (one compiled call per control step for N environments) ------


@dataclass
class _StepResult:
    n_done: np.ndarray  # (N,) substeps done
    mean_lift: np.ndarray
    pitch_ms: np.ndarray  # ⟨((α - α_eq)/A_α)²⟩ over the substeps
    mean_force: np.ndarray  # (N, k) complex, the actuator's mean force
    mean_power: np.ndarray  # (N, k) ⟨Re(F̄ v)⟩ of the actuator
    cost: np.ndarray  # ⟨(|F|/F_max)²⟩ of the commanded force (forcing)
    reason: list
    message: list
    alpha_samples: np.ndarray  # (N, n_sub) α per substep (nan past n_done)


class _Batch:
    """N environments of one v1 configuration in one UnsteadyRun; each env has its own
    dense-reference model for the rare substep the compiled path hands back."""

    def __init__(self, config: FlutterConfig, N: int, pitch_limit: float):
        self.config = config
        self.N = N
        self.models = [FlutterModel(config) for _ in range(N)]
        if not self.models[0].compiled:
            raise ValueError("the v1 configuration must run on the compiled path (solver='fast', wake='body')")
        self.run = uf.UnsteadyRun(self.models[0], N, pitch_max=pitch_limit)
        self.k = self.models[0].k
        self.pitch_limit = pitch_limit

    def restore(self, e: int, snap: dict) -> None:
        _restore(self.run, e, snap)

    def snapshot(self, e: int) -> dict:
        return _snapshot(self.run, e)

    def load_model(self, e: int, model) -> None:
        self.run.load(e, model)

    def step(self, active, c_total, c_ctrl, force, substeps, alpha_eq, pitch_scale, F_max) -> _StepResult:
        run, N, k = self.run, self.N, self.k
        v_prev = run.v.copy()
        run.damping[:] = c_total
        run.force[:] = force
        run.run(substeps, active)
        n_done = run.n_done.copy()
        lift = np.full((N, substeps), np.nan)
        alpha = np.full((N, substeps), np.nan)
        vh = np.zeros((N, substeps + 1, k), dtype=complex)
        vh[:, 0] = v_prev
        reason = [None] * N
        message = [None] * N
        for e in np.flatnonzero(active):
            nd = int(n_done[e])
            lift[e, :nd] = run.rec_lift[e, :nd]
            alpha[e, :nd] = run.rec_q[e, :nd, 1]
            vh[e, 1 : nd + 1] = run.rec_v[e, :nd]
            code = int(run.status[e])
            if code == uf.STATUS_OK:
                continue
            model = self.models[e]
            run.store(e, model)
            if code == uf.STATUS_FALLBACK:
                # a refused low-rank update: the env's own model takes the rest of its substeps
                res = model.advance(substeps - nd, damping=c_total[e], force=force[e])
                m = res.n_done
                lift[e, nd : nd + m] = res.lift
                alpha[e, nd : nd + m] = res.q[:, 1]
                vh[e, nd + 1 : nd + m + 1] = res.v_half
                n_done[e] = nd + m
                self.run.load(e, model)
                if res.status != "ok":
                    reason[e], message[e] = _failure(model, res.reason, res.message, self.pitch_limit)
                continue
            if code == uf.STATUS_PITCH:
                a = float(run.q[e, 1])
                reason[e] = "pitch_limit"
                message[e] = (
                    f"the pitch left the inviscid model's range at t = {model.state.t:.6g}: |α - α0| would exceed "
                    f"{math.degrees(self.pitch_limit):.4g} deg (α = {math.degrees(a):.4g} deg)"
                )
                continue
            res = model._advance_dense(1, c_total[e], force[e], _records(model))
            reason[e] = _STATUS_REASON.get(code, "solver_error")
            message[e] = res.message or f"the compiled step stopped with status {code} at t = {model.state.t:.6g}"
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            # an env stopped before its first substep has an all-NaN row: np.where takes
            # its fallback there, and nanmean's "Mean of empty slice" is not news
            warnings.simplefilter("ignore", RuntimeWarning)
            mean_lift = np.where(n_done > 0, np.nanmean(np.where(np.isnan(lift), np.nan, lift), axis=1), run.lift)
            x = (alpha - alpha_eq) / pitch_scale
            pitch_ms = np.where(n_done > 0, np.nanmean(x**2, axis=1), 0.0)
        # the actuator's force and power at the substeps' time centres t_n
        vc = 0.5 * (vh[:, :-1] + vh[:, 1:])
        first = run.nstep - n_done == 0
        vc[first, 0] = vh[first, 0]
        valid = np.arange(substeps)[None, :] < n_done[:, None]
        applied = force[:, None, :] - c_ctrl[:, None, :] * vc
        applied = np.where(valid[:, :, None], applied, 0)
        cnt = np.maximum(n_done, 1)[:, None]
        mean_force = applied.sum(axis=1) / cnt
        mean_power = (np.conj(applied) * vc).real.sum(axis=1) / cnt
        cmd = np.abs(force) ** 2 / F_max**2
        cost = np.where(n_done > 0, cmd.mean(axis=1), 0.0)
        return _StepResult(
            n_done=n_done,
            mean_lift=np.nan_to_num(mean_lift, nan=0.0),
            pitch_ms=np.nan_to_num(pitch_ms, nan=0.0),
            mean_force=mean_force,
            mean_power=mean_power,
            cost=cost,
            reason=reason,
            message=message,
            alpha_samples=alpha,
        )


def _records(model):
    from ..fsi.unsteady_model import _UnsteadyRecords

    return _UnsteadyRecords(model.config.dt)


def _failure(model, reason, message, pitch_limit):
    if reason == "pitch_range":
        reason = "pitch_limit"
    if reason not in TERMINATION_REASONS:
        reason = "solver_error"
    return reason, message


# -- the env ---------------------------------------------------------------------


class SectionFlutterEnv(gym.Env):
    """
    ## Description

    Suppress, or exploit, the limit-cycle flutter of a typical section with a
    morphing trailing edge. The airfoil (NACA 0012, chord 2, b = 1) hangs on a
    plunge and a hardening pitch spring (Lee, Price & Wong's section: μ = 100,
    a = -0.5, x_α = 0.25, r_α² = 0.25, ω_h/ω_α = 0.2; pitch spring
    k_α(d + β_α d³), d = α - α0, β_α = 40, α0 = 3°) in the unsteady panel
    flow, at U = 1.1 U_F (U_F/(b ω_α) = 6.171, the coupled model's own). The
    uncontrolled motion is a supercritical limit cycle: pitch ±4.48° about
    2.84°, plunge ±0.21 b, C_L 0.342 ± 0.451, period 75 time units
    (docs/section_flutter.md). The actuator is the
    paper's elastic segment moved to the trailing edge: x/c = 0.85-1 of both
    surfaces, a moving point on each, on pre-tensioned rods, with structural
    damping c_s per point.

    - `AirfoilFlutter-v1` (`control="damping"`): a controllable damper on both
      points, force -c v with c = c_s + c_max (a + 1)/2.
    - `AirfoilFlutterForcing-v1` (`control="forcing"`): a force F = -i a F_max
      on both points (body frame, the actuator's reaction on the section), so
      a > 0 pushes the segment down. Its rear rods end at the fixed trailing
      edge, so the downward bump acts like a reflex: on the section held at its
      pitch it lowers C_L (-0.23 per unit action) and raises the nose-up moment
      (ΔC_M,c/4 = +0.06); on the free section that moment pitches the airfoil
      up and C_L rises (+0.18 static): a servo tab.

    Units: chord 2, U∞ = ρ = 1, so q∞ c = 1 and C_L = L.

    ## Action Space

    `Box(-1, 1, (1,), float32)`: a, one action for both points. Rate limit
    (`action_rate_limit`: the applied action moves at most this much per control
    step) and delay (`action_delay` control steps) are off by default.

    ## Observation Space

    `Box(-observation_limit, observation_limit, (6k + 4,), float32)`, k = 2
    points. Per point: the displacement x, y from the uncontrolled cycle's mean
    over D_s, the velocity over D_s ω_s, φ - φ̄ over its cycle's standard
    deviation, dφ/dt over that times ω_F; then the section: (h - h̄)/A_h,
    (α - ᾱ)/A_α, ḣ/(A_h ω_F), α̇/(A_α ω_F). D_s = F_max/k_n is the static
    deflection of full-scale force (k_n the segment's normal stiffness at the
    equilibrium), ω_s = √(k_n/m); bars, A and ω_F the reference cycle's means,
    half peak-to-peak amplitudes and angular frequency
    (:func:`reference_cycle`). φ is the single-valued, gauge-fixed potential of
    the unsteady flow at the point (zero at infinity).

    ## Rewards

    r = (L̄ - L0)/(q∞ c) - w_A ⟨((α - α_eq)/A_α)²⟩ - w_c ⟨(F/F_max)²⟩
    [- termination_penalty]. L̄ the step's mean lift, L0 the static
    equilibrium's lift (0.3316; the rigid airfoil held at α0 has 0.3609),
    w_A = `amplitude_penalty` (0), w_c = `control_cost_weight` (0). The
    uncontrolled cycle's mean lift is L0 + 0.007: on a nearly symmetric cycle
    the mean lift moves only at second order in the amplitude, so a user who
    wants the cycle suppressed, not exploited, turns w_A on (on the reference
    cycle the term is ≈ 0.5 w_A per step).

    ## Starting State

    `start="attractor"` (default): a state of the uncontrolled limit cycle,
    drawn from the reference window (3 periods at every control step after 600
    time units). `"perturbation"`: the static equilibrium with the pitch raised
    by a draw from `perturbation_range` (rad), random sign; the cycle is
    reached within about 300 time units.

    ## Episode End

    Termination: the pitch beyond `pitch_limit` (15°) from α0
    ("pitch_limit"; "divergence" when the section has no static equilibrium
    under the force held, a static divergence; a configuration without one
    even uncontrolled is refused when the env is made), a point beyond its
    rods' reach ("displacement_bound"), a collapsed rod, a non-finite state, an
    observation beyond ±`observation_limit` ("observation_limit") or a solver
    failure; `info["termination_reason"]` and `["termination_message"]` say
    which and why. Truncation: 400 control steps (800 time units, 10.8 cycle
    periods), registered.

    ## Arguments

    `control`, `U_ratio` (1.1, in [0.1, 5]), `beta_alpha` (40), `alpha0`
    (3°, rad), `substeps` (20), `dt` (0.1), `n_panels` (120), `segment`
    (TrailingEdgeSegment), `point_mass` (5), `rod_E` (0.5), `pretension`
    (0.75), `segment_damping` (0.5), `c_max` (15), `F_max` (0.25),
    `amplitude_penalty` (0), `control_cost_weight` (0), `termination_penalty`
    (1), `pitch_limit` (15°, rad, ≤ 0.5), `action_rate_limit` (None),
    `action_delay` (0), `start`, `perturbation_range` ((0.01, 0.08) rad),
    `observation_limit` (10), `observation_noise` (0), `render_mode`,
    `model_options` (further FlutterConfig fields). Bad values raise ValueError
    naming the argument.

    ## Version History

    * v1: the typical section with the trailing-edge segment on the unsteady flow.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        control: str = "damping",
        U_ratio: float = DEFAULT_U_RATIO,
        beta_alpha: float = DEFAULT_BETA,
        alpha0: float = DEFAULT_ALPHA0,
        substeps: int = DEFAULT_SUBSTEPS,
        dt: float = DEFAULT_DT,
        n_panels: int = DEFAULT_N_PANELS,
        segment: TrailingEdgeSegment | None = None,
        point_mass: float = DEFAULT_POINT_MASS,
        rod_E: float = DEFAULT_ROD_E,
        pretension: float = DEFAULT_PRETENSION,
        segment_damping: float = DEFAULT_SEGMENT_DAMPING,
        c_max: float = DEFAULT_C_MAX,
        F_max: float = DEFAULT_F_MAX,
        amplitude_penalty: float = 0.0,
        control_cost_weight: float = 0.0,
        termination_penalty: float = DEFAULT_TERMINATION_PENALTY,
        pitch_limit: float = DEFAULT_PITCH_LIMIT,
        action_rate_limit: float | None = None,
        action_delay: int = 0,
        start: str = "attractor",
        perturbation_range=(0.01, 0.08),
        observation_limit: float = 10.0,
        observation_noise: float = 0.0,
        render_mode: str | None = None,
        model_options: dict | None = None,
        _batch: bool = True,
    ):
        if control not in CONTROL_MODES:
            raise ValueError(f"control must be one of {CONTROL_MODES}, got {control!r}")
        if start not in START_RULES:
            raise ValueError(f"start must be one of {START_RULES}, got {start!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if segment is not None and not isinstance(segment, TrailingEdgeSegment):
            raise ValueError(f"segment must be a TrailingEdgeSegment, got {segment!r}")
        if model_options is not None and not isinstance(model_options, dict):
            raise ValueError(f"model_options must be a dict of FlutterConfig fields, got {model_options!r}")
        self.control = control
        self.substeps = integer("substeps", substeps, low=1, high=10_000)
        self.segment_damping = real_number("segment_damping", segment_damping, low=0.0, high=1e3)
        self.c_max = real_number("c_max", c_max, positive=True, high=1e3)
        self.F_max = real_number("F_max", F_max, positive=True, low=1e-4, high=10.0)
        self.amplitude_penalty = real_number("amplitude_penalty", amplitude_penalty, low=0.0, high=1e3)
        self.control_cost_weight = real_number("control_cost_weight", control_cost_weight, low=0.0, high=1e3)
        self.termination_penalty = real_number("termination_penalty", termination_penalty, low=0.0, high=1e6)
        self.pitch_limit = real_number("pitch_limit", pitch_limit, positive=True, high=uf.PITCH_RANGE)
        if action_rate_limit is not None:
            action_rate_limit = real_number("action_rate_limit", action_rate_limit, positive=True, high=2.0)
        self.action_rate_limit = action_rate_limit
        self.action_delay = integer("action_delay", action_delay, low=0, high=100)
        self.start = start
        try:
            lo, hi = perturbation_range
        except (TypeError, ValueError):
            raise ValueError(
                f"perturbation_range must be a pair (low, high) in rad, got {perturbation_range!r}"
            ) from None
        lo = real_number("perturbation_range[0]", lo, low=0.0, high=0.3)
        hi = real_number("perturbation_range[1]", hi, low=lo, high=0.3)
        self.perturbation_range = (lo, hi)
        self.observation_limit = real_number("observation_limit", observation_limit, low=1.0, high=1e6, low_open=True)
        self.observation_noise = real_number(
            "observation_noise", observation_noise, low=0.0, high=self.observation_limit
        )
        self.render_mode = render_mode
        self.config = v1_config(
            U_ratio=U_ratio,
            beta_alpha=beta_alpha,
            alpha0=alpha0,
            n_panels=n_panels,
            dt=dt,
            segment=segment,
            point_mass=point_mass,
            rod_E=rod_E,
            pretension=pretension,
            **(model_options or {}),
        )
        if self.c_max + self.segment_damping > 2 * self.config.mass / self.config.dt:
            raise ValueError(
                f"c_max + segment_damping = {self.c_max + self.segment_damping:g} exceeds 2m/Δt = "
                f"{2 * self.config.mass / self.config.dt:g}: the damper would reverse the velocity every step"
            )
        self.U_ratio = float(U_ratio)
        # the observation's reference (offsets, scales, the amplitude penalty's unit): the cycle at
        # the nominal U/U_F, whatever this env's U_ratio, so that one policy sees one scaling
        nominal = self.config.replace(U_star=DEFAULT_U_RATIO * V1_FLUTTER_SPEED)
        self.ref = reference_cycle(nominal, self.segment_damping, self.substeps)
        # this env's own: the static equilibrium (L0) and, for the attractor start, its cycle
        if start == "attractor":
            self.own = reference_cycle(self.config, self.segment_damping, self.substeps)
        else:
            self.own = static_reference(self.config)
        self.k = k = len(self.config.moving_nodes)
        self.n_points = k
        self.action_space = spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        n_obs = 6 * k + 4
        L = self.observation_limit
        self.observation_space = spaces.Box(-L, L, (n_obs,), dtype=np.float32)
        ref = self.ref
        D = self.F_max / ref.normal_stiffness
        w_s = math.sqrt(ref.normal_stiffness / self.config.mass)
        wF = ref.frequency
        self.scales = {
            "displacement": D,
            "velocity": D * w_s,
            # φ at a point moves with the section (the cycle's spread) and with the point
            # itself (|∇φ| ≈ U∞ over the displacement scale)
            "phi": ref.std_phi + self.config.U_inf * D,
            "dphi_dt": ref.std_phi * wF + self.config.U_inf * D * w_s,
            "plunge": ref.plunge_amplitude,
            "pitch": ref.pitch_amplitude,
            "plunge_rate": ref.plunge_amplitude * wF,
            "pitch_rate": ref.pitch_amplitude * wF,
        }
        self._batch = _Batch(self.config, 1, self.pitch_limit) if _batch else None
        self._needs_reset = True
        self._renderer = None
        self._hist = None

    # -- the pieces shared with the vector env ------------------------------------

    def controls(self, applied: float):
        """(c_total, c_ctrl, force) per point for one applied action."""
        k = self.k
        cs = np.full(k, self.segment_damping)
        if self.control == "damping":
            cc = np.full(k, self.c_max * (applied + 1.0) * 0.5)
            return cs + cc, cc, np.zeros(k, dtype=complex)
        return cs, np.zeros(k), np.full(k, -1j * self.F_max * applied)

    def _start_snapshot(self, options) -> dict:
        """The episode's start state, as a snapshot of the compiled run's arrays."""
        opts = {} if options is None else dict(options)
        unknown = sorted(set(opts) - {"pitch_kick"})
        if unknown:
            raise ValueError(f"reset options {unknown} are not known; known: ['pitch_kick']")
        ref = self.own
        if "pitch_kick" not in opts and self.start == "attractor":
            return ref.snapshots[int(self.np_random.integers(len(ref.snapshots)))]
        if "pitch_kick" in opts:
            kick = real_number("options['pitch_kick']", opts["pitch_kick"], low=-0.3, high=0.3)
        else:
            kick = float(self.np_random.uniform(*self.perturbation_range)) * (
                1.0 if self.np_random.random() < 0.5 else -1.0
            )
        model = FlutterModel(self.config)
        model.reset(perturbation=ref.xi_eq - ref.xi_star, section_state=(ref.q_eq[0], ref.q_eq[1] + kick, 0.0, 0.0))
        tmp = uf.UnsteadyRun(model, 1)
        tmp.load(0, model)
        return _snapshot(tmp, 0)

    def begin_episode(self):
        self._t = 0.0
        self._lift_sum = 0.0
        self._lift_count = 0
        self._applied = -1.0 if self.control == "damping" else 0.0
        self._queue = deque([self._applied] * self.action_delay)
        self._hist = {"t": [], "alpha": [], "lift": []}

    def apply_action(self, a: float) -> float:
        """The action that acts this control step: delayed, then rate-limited."""
        if self.action_delay:
            self._queue.append(a)
            a = self._queue.popleft()
        if self.action_rate_limit is not None:
            a = float(np.clip(a, self._applied - self.action_rate_limit, self._applied + self.action_rate_limit))
        self._applied = float(a)
        return self._applied

    def observation_of(self, run, e: int) -> np.ndarray:
        ref, s = self.ref, self.scales
        d = run.xi[e] - ref.mean_xi
        v = run.v[e]
        parts = []
        for p in range(self.k):
            parts += [
                d[p].real / s["displacement"],
                d[p].imag / s["displacement"],
                v[p].real / s["velocity"],
                v[p].imag / s["velocity"],
                (run.phi_pts[e, p] - ref.mean_phi[p]) / s["phi"][p],
                run.dphi_pts[e, p] / s["dphi_dt"][p],
            ]
        q, qd = run.q[e], run.qd[e]
        parts += [
            (q[0] - ref.mean_q[0]) / s["plunge"],
            (q[1] - ref.mean_q[1]) / s["pitch"],
            qd[0] / s["plunge_rate"],
            qd[1] / s["pitch_rate"],
        ]
        return np.array(parts, dtype=float)

    def _divergence(self, force) -> str | None:
        """Why there is no static equilibrium under the commanded ``force`` held, or None."""
        try:
            FlutterModel(self.config).equilibrium(force=force)
        except SimulationError as exc:
            return f"no static equilibrium under the action held (static divergence): {exc}"
        return None

    def finish_step(self, run, e, res: _StepResult, action_applied, c_ctrl, force_e) -> tuple:
        """Reward, termination and info of env e after a batched step."""
        ref = self.own
        nd = int(res.n_done[e])
        mean_lift = float(res.mean_lift[e])
        self._t += nd * self.config.dt
        self._lift_sum += mean_lift * nd
        self._lift_count += nd
        obs = self.observation_of(run, e)
        reason, message = res.reason[e], res.message[e]
        if reason is None and not np.all(np.abs(obs) < self.observation_limit):
            i = int(np.argmax(np.abs(obs)))
            reason = "observation_limit"
            message = (
                f"observation {i} is {obs[i]:.4g}, beyond ±{self.observation_limit:g} at t = {self._t:.6g}"
                " (scaled by the reference cycle)"
            )
        if reason == "pitch_limit" and self.control == "forcing" and np.any(force_e != 0):
            # beyond the limit with no static equilibrium under the action held: static divergence
            # (without a force the reference cycle's equilibrium exists: the pitch limit it is)
            why = self._divergence(force_e)
            if why is not None:
                reason = "divergence"
                message = f"{message}; {why}"
        terminated = reason is not None
        qc = 0.5 * self.config.rho * self.config.U_inf**2 * 2.0  # q∞ c (= 1: chord 2, ρ = U∞ = 1)
        gain = (mean_lift - ref.lift_eq) / qc
        amp_term = -self.amplitude_penalty * float(res.pitch_ms[e])
        ctl_term = -self.control_cost_weight * float(res.cost[e])
        reward = gain + amp_term + ctl_term - (self.termination_penalty if terminated else 0.0)
        q = run.q[e]
        info = {
            "lift": mean_lift,
            "lift_coefficient": mean_lift / qc,
            "lift_gain": gain,
            "steady_lift": ref.lift_eq,
            "pitch": float(q[1]),
            "plunge": float(q[0]),
            "displacement": run.xi[e] - ref.xi_star,
            "force": res.mean_force[e].copy(),
            "damping": np.asarray(c_ctrl, dtype=float).copy(),
            "actuator_power": res.mean_power[e].copy(),
            "applied_action": float(action_applied),
            "reward_lift": gain,
            "reward_amplitude": amp_term,
            "reward_control": ctl_term,
            "time": self._t,
            "U_ratio": self.U_ratio,
            "episode_mean_lift_gain": (self._lift_sum / max(self._lift_count, 1) - ref.lift_eq) / qc,
        }
        if terminated:
            info["termination_reason"] = reason
            info["termination_message"] = message
        self._hist["t"].append(self._t)
        self._hist["alpha"].append(float(q[1]))
        self._hist["lift"].append(mean_lift)
        return obs, float(reward), terminated, info

    def reset_info(self, run, e) -> dict:
        ref = self.own
        q = run.q[e]
        qc = 0.5 * self.config.rho * self.config.U_inf**2 * 2.0
        self._hist["t"].append(0.0)
        self._hist["alpha"].append(float(q[1]))
        self._hist["lift"].append(float(run.lift[e]))
        return {
            "lift": float(run.lift[e]),
            "lift_gain": (float(run.lift[e]) - ref.lift_eq) / qc,
            "steady_lift": ref.lift_eq,
            "pitch": float(q[1]),
            "plunge": float(q[0]),
            "displacement": run.xi[e] - ref.xi_star,
            "time": 0.0,
            "U_ratio": self.U_ratio,
            "episode_mean_lift_gain": 0.0,
        }

    def noisy(self, obs):
        if self.observation_noise > 0:
            obs = obs + self.observation_noise * self.np_random.standard_normal(obs.shape)
            obs = np.clip(obs, -self.observation_limit, self.observation_limit)
        return obs.astype(np.float32)

    # -- Gymnasium API ------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        snap = self._start_snapshot(options)
        self._batch.restore(0, snap)
        self.begin_episode()
        self._needs_reset = False
        run = self._batch.run
        return self.noisy(self.observation_of(run, 0)), self.reset_info(run, 0)

    def step(self, action):
        if self._needs_reset:
            raise ResetNeeded("call reset() before step() (the episode has ended or not begun)")
        a = float(ctl.check_action(action, self.action_space.shape)[0])
        applied = self.apply_action(a)
        c_tot, c_ctrl, force = self.controls(applied)
        res = self._batch.step(
            np.ones(1, dtype=bool),
            c_tot[None],
            c_ctrl[None],
            force[None],
            self.substeps,
            self.own.q_eq[1],
            self.ref.pitch_amplitude,
            self.F_max,
        )
        obs, reward, terminated, info = self.finish_step(self._batch.run, 0, res, applied, c_ctrl, force)
        if terminated:
            self._needs_reset = True
        return self.noisy(obs), reward, terminated, False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        if self._needs_reset and not self._hist:
            raise ResetNeeded("call reset() before render()")
        return _render_frame(self, self._batch.run, 0)

    def close(self):
        self._renderer = None


# -- rendering ----------------------------------------------------------------------


def _render_frame(env: SectionFlutterEnv, run, e: int, magnification: float = 10.0) -> np.ndarray:
    """An RGB frame: the section pitched and plunged in the inertial frame (the
    segment's displacement magnified), its wake slots coloured by their
    circulation, and the pitch and lift histories."""
    from .rendering import import_matplotlib

    import_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    model = env._batch.models[e] if env._batch is not None else FlutterModel(env.config)
    ref = env.own
    xi = ref.xi_star + magnification * (run.xi[e] - ref.xi_star)
    z = model.nodes_for(xi)
    h, alpha = run.q[e]
    z_ea = model.z_ea
    rot = np.exp(-1j * alpha)
    Z = z_ea + (z - z_ea) * rot - 1j * h  # body -> inertial (h down)
    base = z_ea + (model.base_nodes - z_ea) * rot - 1j * h
    fig = Figure(figsize=(8, 4.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.06, 0.42, 0.9, 0.5])
    ax.plot(base.real, base.imag, color="0.75", lw=1)
    ax.plot(Z.real, Z.imag, color="k", lw=1.2)
    pts = Z[list(model.moving)]
    ax.plot(pts.real, pts.imag, "o", color="tab:red", ms=4)
    G = run.G[e]
    dx = env.config.U_inf * env.config.dt
    # the body-frame wake: slots along the chord line behind the trailing edge, moving with the section
    zw = model.base_nodes[0] + dx * (np.arange(G.size) + 0.5)
    Zw = z_ea + (zw - z_ea) * rot - 1j * h
    gmax = max(np.abs(G).max(), 1e-12)
    ax.scatter(Zw.real, Zw.imag, c=G / gmax, cmap="coolwarm", vmin=-1, vmax=1, s=8)
    ax.set_aspect("equal")
    ax.set_xlim(-0.3, 2.4 + G.size * dx * 0.25)
    yc = -float(env.ref.mean_q[0])  # the elastic axis's mean height on the nominal cycle (h is down)
    ax.set_ylim(yc - 0.8, yc + 0.8)
    ax.set_title(
        f"{env.control}  t = {env._t:.0f}  α = {math.degrees(alpha):.2f}°  h = {h:.3f} b  (segment ×{magnification:g})",
        fontsize=9,
    )
    ax2 = fig.add_axes([0.06, 0.08, 0.42, 0.26])
    ax3 = fig.add_axes([0.56, 0.08, 0.42, 0.26])
    t = np.asarray(env._hist["t"])
    ax2.plot(t, np.degrees(env._hist["alpha"]), color="tab:blue", lw=1)
    ax2.set_ylabel("α (deg)", fontsize=8)
    ax3.plot(t, env._hist["lift"], color="tab:green", lw=1)
    ax3.axhline(ref.lift_eq, color="0.5", lw=0.8, ls="--")
    ax3.set_ylabel("C_L (step mean)", fontsize=8)
    for a in (ax2, ax3):
        a.tick_params(labelsize=7)
        a.set_xlabel("t", fontsize=8)
    canvas = fig.canvas
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


# -- the batched vector env ------------------------------------------------------------


class SectionFlutterVectorEnv(VectorEnv):
    """N v1 envs stepped in one compiled call per control step (the ``vector_entry_point``
    of the v1 ids). Each env keeps its own :class:`SectionFlutterEnv` for its seed,
    start draws, action delay and rate limit, and its own model for the rare substep
    the compiled path hands back; the trajectories equal N single envs' with the same
    seeds (tests/test_section_env.py). Autoreset: NEXT_STEP, as Gymnasium's default."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = DEFAULT_MAX_EPISODE_STEPS, **kwargs):
        self.num_envs = integer("num_envs", num_envs, low=1, high=4096)
        if max_episode_steps is not None:
            max_episode_steps = integer("max_episode_steps", max_episode_steps, low=1)
        self.max_episode_steps = max_episode_steps
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector env does not render; render a single env")
        self.envs = [SectionFlutterEnv(**kwargs, _batch=False) for _ in range(self.num_envs)]
        e0 = self.envs[0]
        self.batch = _Batch(e0.config, self.num_envs, e0.pitch_limit)
        self.single_action_space = e0.action_space
        self.single_observation_space = e0.observation_space
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._elapsed = np.zeros(self.num_envs, dtype=np.int64)
        self._done = np.zeros(self.num_envs, dtype=bool)
        self._obs = np.zeros((self.num_envs,) + self.single_observation_space.shape, dtype=np.float32)

    def _reset_envs(self, idx, seeds, options):
        infos = [None] * self.num_envs
        for j in idx:
            env = self.envs[j]
            gym.Env.reset(env, seed=None if seeds is None else seeds[j])
            snap = env._start_snapshot(options)
            self.batch.restore(j, snap)
            env.begin_episode()
            self._obs[j] = env.noisy(env.observation_of(self.batch.run, j))
            infos[j] = env.reset_info(self.batch.run, j)
            self._elapsed[j] = 0
            self._done[j] = False
        return infos

    def reset(self, *, seed=None, options=None):
        options = {} if options is None else dict(options)
        mask = options.pop("reset_mask", None)
        idx = range(self.num_envs) if mask is None else np.flatnonzero(np.asarray(mask, dtype=bool))
        if seed is None:
            seeds = None
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + j for j in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed must be an int or {self.num_envs} seeds, got {len(seeds)}")
        infos = self._reset_envs(idx, seeds, options or None)
        return self._obs.copy(), _stack([infos[j] if j in set(idx) else None for j in range(self.num_envs)])

    def step(self, actions):
        a = np.asarray(actions)
        shape = (self.num_envs,) + self.single_action_space.shape
        N = self.num_envs
        acts = ctl.check_action(a, shape, name="actions")
        rewards = np.zeros(N)
        term = np.zeros(N, dtype=bool)
        trunc = np.zeros(N, dtype=bool)
        infos = [None] * N
        resetting = np.flatnonzero(self._done)
        if resetting.size:
            rinfo = self._reset_envs(resetting, None, None)
            for j in resetting:
                infos[j] = rinfo[j]
        active = ~np.isin(np.arange(N), resetting)
        k = self.envs[0].k
        c_tot = np.zeros((N, k))
        c_ctrl = np.zeros((N, k))
        force = np.zeros((N, k), dtype=complex)
        applied = np.zeros(N)
        for j in np.flatnonzero(active):
            env = self.envs[j]
            applied[j] = env.apply_action(float(acts[j, 0]))
            c_tot[j], c_ctrl[j], force[j] = env.controls(applied[j])
        e0 = self.envs[0]
        res = self.batch.step(
            active, c_tot, c_ctrl, force, e0.substeps, e0.own.q_eq[1], e0.ref.pitch_amplitude, e0.F_max
        )
        for j in np.flatnonzero(active):
            obs, r, t, info = self.envs[j].finish_step(self.batch.run, j, res, applied[j], c_ctrl[j], force[j])
            self._obs[j] = self.envs[j].noisy(obs)
            rewards[j], term[j], infos[j] = r, t, info
            self._elapsed[j] += 1
            if self.max_episode_steps is not None and self._elapsed[j] >= self.max_episode_steps and not t:
                trunc[j] = True
        self._done = term | trunc
        return self._obs.copy(), rewards, term, trunc, _stack(infos)

    def close_extras(self, **kwargs):
        for env in self.envs:
            env.close()


def _stack(infos: list) -> dict:
    """Gymnasium's vector info: key -> array over envs, with the '_key' mask."""
    n = len(infos)
    out: dict = {}
    keys = []
    for inf in infos:
        for key in inf or {}:
            if key not in keys:
                keys.append(key)
    for key in keys:
        mask = np.array([inf is not None and key in inf for inf in infos])
        vals = [inf[key] if (inf is not None and key in inf) else None for inf in infos]
        sample = next(v for v in vals if v is not None)
        if isinstance(sample, str):
            arr = np.array([v if v is not None else "" for v in vals], dtype=object)
        elif isinstance(sample, np.ndarray):
            arr = np.zeros((n,) + sample.shape, dtype=sample.dtype)
            for j, v in enumerate(vals):
                if v is not None:
                    arr[j] = v
        else:
            arr = np.array([v if v is not None else 0 for v in vals])
        out[key] = arr
        out["_" + key] = mask
    return out
