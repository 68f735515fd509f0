"""``AirfoilFlutter-v1`` and ``AirfoilFlutterForcing-v1``: flutter that is physics.

A NACA 0012 typical section (chord 2, so b = 1) on plunge and pitch springs
with Lee, Price & Wong's structural parameters and a hardening cubic pitch
spring, in the unsteady panel flow (Kelvin wake, unsteady Kutta condition,
moving-wall condition, fixed-point ∂φ/∂t; :mod:`flutter_env.aero.unsteady`),
above its flutter speed: the uncontrolled motion is a bounded supercritical
limit cycle. The paper's elastic segment is its actuator: a morphing trailing
edge over x/c = 0.85-1 of both surfaces (:mod:`flutter_env.structure.actuator`), one
moving point on each surface on rods to x/c = 0.85 and to the trailing edge,
driven together by one action. See :class:`SectionFlutterEnv` for the spaces,
reward and arguments, ``docs/section_flutter.md`` for the design and the
measured numbers, and ``scripts/v1_design.py`` for the script that measures
them.
"""

from __future__ import annotations

import math
from collections import deque

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from ..._checks import real_number
from ...errors import SimulationError
from ...models import FlutterModel
from ...models.config import FIDELITIES
from ...models.unsteady import fast as uf
from ...structure.actuator import TrailingEdgeSegment
from ..base import check_action, choice, delayed_action, noisy_observation
from ..gusts import EpisodeGust, check_gust
from .batch import Batch, StepResult, restore, snapshot
from .config import (
    CONTROL_MODES,
    DEFAULT_ALPHA0,
    DEFAULT_BETA,
    DEFAULT_C_MAX,
    DEFAULT_DT,
    DEFAULT_F_MAX,
    DEFAULT_MAX_EPISODE_STEPS,
    DEFAULT_N_PANELS,
    DEFAULT_PITCH_LIMIT,
    DEFAULT_POINT_MASS,
    DEFAULT_PRETENSION,
    DEFAULT_ROD_E,
    DEFAULT_SEGMENT_DAMPING,
    DEFAULT_SUBSTEPS,
    DEFAULT_TERMINATION_PENALTY,
    DEFAULT_U_RATIO,
    START_RULES,
    V1_FLUTTER_SPEED,
    check_arguments,
    v1_config,
)
from .reference import NoCycleError, ReferenceCycle, reference_cycle, static_reference
from .render import render_frame

__all__ = ["SectionFlutterEnv"]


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
    time units). Below the flutter speed (U_ratio < 1, or where the uncontrolled
    motion keeps no oscillation) the attractor is the static equilibrium itself,
    and the start is the perturbation start (`env.unwrapped.start_state` says which:
    "cycle" or "equilibrium"). `"perturbation"`: the static equilibrium with the pitch
    raised by a draw from `perturbation_range` (rad), random sign; above U_F the cycle
    is reached within about 300 time units. `reset(options={"pitch_kick": k})` starts
    from the equilibrium kicked by k rad, |k| below the room the pitch limit leaves
    (about 0.257 rad at the defaults).

    ## Episode End

    Termination: the pitch beyond `pitch_limit` (15°) from α0
    ("pitch_limit"; "divergence" when the section has no static equilibrium
    under the force held, a static divergence; a configuration without one
    even uncontrolled is refused when the env is made), a point beyond its
    rods' reach ("displacement_bound"), a collapsed rod, a non-finite state, an
    observation beyond ±`observation_limit` ("observation_limit"), a solver
    failure or, with `fidelity="transpiration"`, a panel turned beyond that engine's
    range ("transpiration_range"); `info["termination_reason"]` and `["termination_message"]` say
    which and why. Truncation: 400 control steps (800 time units, 10.8 cycle
    periods), registered.

    ## Arguments

    | Parameter | Default | Accepted | Meaning |
    |---|---|---|---|
    | `control` | `"damping"` | `"damping"`, `"forcing"` | the actuator (the two ids) |
    | `U_ratio` | 1.1 | [0.3, 1.5] | U/U_F (note 1) |
    | `beta_alpha` | 40 | [10, 1000] | cubic pitch spring β_α, rad⁻² (below 10 the cycle exceeds ±9°) |
    | `alpha0` | 3° | ±10° (rad) | the pitch spring's zero |
    | `substeps` | 20 | 1 to 10^4 | steps Δt per control step |
    | `dt` | 0.1 | [0.01, 0.1] | Δt: U∞Δt ≤ 0.1 b (the wake's slot); ≥ 0.01 keeps the reference below 10^5 steps |
    | `n_panels` | 120 | even, [60, 400] | cosine-spaced panels before the segment's patch (the contour: 102) |
    | `segment` | `TrailingEdgeSegment()` | a TrailingEdgeSegment | the actuator's span, surfaces, rods |
    | `point_mass` | 5 | [1e-3, 1e3] | mass of each moving point (within the section's μ) |
    | `rod_E` | 0.5 | [1e-3, 1e3] | rod modulus |
    | `pretension` | 0.75 | (0, 1e3] | rod pre-tension T0 (0: no normal stiffness, the statics fold) |
    | `segment_damping` | 0.5 | [0, 1e3] | structural damping c_s per point |
    | `c_max` | 15 | (0, 1e3] | largest controlled damping (c_max + c_s ≤ 2m/Δt) |
    | `F_max` | 0.25 | [1e-4, 10] | largest actuator force (the displacement scale F_max/k_n; note 2) |
    | `amplitude_penalty` | 0 | [0, 1e3] | w_A |
    | `control_cost_weight` | 0 | [0, 1e3] | w_c |
    | `termination_penalty` | 1 | [0, 1e6] | reward subtracted on termination |
    | `pitch_limit` | 15° | (0, 0.5] rad | |α - α0| that ends an episode |
    | `action_rate_limit` | None | (0, 2] | largest change of the applied action per step |
    | `action_delay` | 0 | 0 to 100 | control steps of delay |
    | `start` | `"attractor"` | `"attractor"`, `"perturbation"` | Starting State |
    | `perturbation_range` | (0.01, 0.08) | low ≤ high, both below the kick room | pitch kick (rad) |
    | `observation_limit` | 10 | (1, 1e6] | the observation box |
    | `observation_noise` | 0 | [0, observation_limit] | Gaussian noise on the scaled observation |
    | `render_mode` | None | None, `"rgb_array"` | |
    | `model_options` | None | a dict | further FlutterConfig fields (e.g. `section`), not the env's own |
    | `gust` | None | None, `"dryden"`, `"von_karman"`, `"one_minus_cosine"` | each episode's gust (Gusts) |
    | `gust_options` | None | a dict | the gust's parameters (Gusts) |
    | `fidelity` | `"exact"` | `"exact"`, `"transpiration"` | the flow engine (Fidelity) |

    `gust` and `gust_options` are checked with the rest (a negative or non-finite
    intensity, L ≤ 0, H ≤ 0 or longer than the episode, an unknown option: ValueError).
    Every argument is checked before any work (type first: strings, booleans and None
    are not numbers; then the range): a bad one raises ValueError naming it
    (:data:`flutter_env.envs.v1.config.ARGUMENT_RANGES` has the ranges and reasons).

    Note 1: the observations are scaled by the nominal cycle (U/U_F = 1.1) whatever the
    env's speed, so that one policy sees one scaling. Over [0.3, 1.5] the uncontrolled
    motion stays inside the box up to U/U_F = 1.4 (measured: largest |obs| 8.2 over 8
    perturbation starts; 6.4 on the cycle); at 1.5 the cycle reaches 8.3 and two of three
    perturbation transients cross ±10 (they end with "observation_limit"). Outside [0.3, 1.5]
    the offsets from the nominal cycle alone leave the box (|obs| 18.9 at 0.1, 19 at 2.0).
    Note 2: a configuration whose uncontrolled start states lie beyond 0.9 of the box
    (e.g. F_max = 1e-4: the cycle's point motion over F_max/k_n reaches 121) is refused at
    make, naming the scaling.

    ## Gusts

    `gust=None` (default): still air, every number as before. Otherwise each episode flies
    through a frozen vertical gust field convected at U∞ (:mod:`flutter_env.envs.gusts`),
    drawn from the env's seeded generator at reset; its front reaches the leading edge at
    the episode's start. `info["gust_velocity"]` is w_g/U∞ at the mid-chord at the step's
    end. `gust_options` (defaults in :data:`flutter_env.envs.gusts.GUST_DEFAULTS`):

    - `"dryden"`, `"von_karman"`: continuous turbulence for the whole episode (MIL-HDBK-1797
      spectra; :mod:`flutter_env.aero.turbulence`), `intensity` σ_w/U∞ (0.01, in [0, 0.1]),
      `scale_length` L/b (10, in [1, 1e4]: the v1 flutter frequency sits at Lω_F/U∞ = 0.84).
    - `"one_minus_cosine"`: one discrete gust w0(1 - cos(πd/H))/2 of `amplitude` w0/U∞
      (0.02, |·| ≤ 0.2), H drawn from `H_range` (5, 30) semichords and its arrival from
      `start_range` (50, 400) time units after the start (2H and the start within the
      registered 800-unit episode).
    - `preview` (all): None, or a distance (semichords, ≤ 100) upstream of the leading edge
      where a sensor reads the gust; the observation then gains a last entry, its reading
      over `intensity` (or `amplitude`).

    ## Fidelity

    `fidelity="exact"` (the default, with which the shipped agents and the recorded
    evaluations were made) moves the segment's panels; `"transpiration"` keeps the
    undeformed contour and carries the deformation in the wall condition
    (:mod:`flutter_env.models.unsteady.transpiration`): about 8× faster batched, with the
    uncontrolled cycle within 0.3 % of the exact engine and the actuator's authority
    6–7 % higher in lift (docs/transpiration.md). A panel turned beyond
    its first-order range ends the episode ("transpiration_range", the message points
    at the exact engine): a held push stays inside it, actions that jump every step at
    full scale do not always (docs/transpiration.md, section 6).

    ## Version History

    * v1: the typical section with the trailing-edge segment on the unsteady flow: the
      physical model (the paper's v0 stays as it was, for reproduction). Its control study
      (agents/README.md) found that neither v1 task needs a controller; harder tasks get a
      new version of the ids rather than a change of these.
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
        gust: str | None = None,
        gust_options: dict | None = None,
        fidelity: str = "exact",
        _batch: bool = True,
    ):
        # every argument, before any work (config.check_arguments: type first, then range)
        choice("control", control, CONTROL_MODES)
        choice("start", start, START_RULES)
        choice("fidelity", fidelity, FIDELITIES)
        if model_options and "fidelity" in model_options:
            raise ValueError("fidelity is the env's own argument: pass fidelity=..., not model_options['fidelity']")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        a = check_arguments(
            U_ratio=U_ratio,
            beta_alpha=beta_alpha,
            alpha0=alpha0,
            substeps=substeps,
            dt=dt,
            n_panels=n_panels,
            segment=segment,
            point_mass=point_mass,
            rod_E=rod_E,
            pretension=pretension,
            segment_damping=segment_damping,
            c_max=c_max,
            F_max=F_max,
            amplitude_penalty=amplitude_penalty,
            control_cost_weight=control_cost_weight,
            termination_penalty=termination_penalty,
            pitch_limit=pitch_limit,
            action_rate_limit=action_rate_limit,
            action_delay=action_delay,
            observation_limit=observation_limit,
            model_options=model_options,
        )
        # the gust's parameters; "longer than the episode" against the registered episode
        self.gust_parameters = check_gust(gust, gust_options, DEFAULT_MAX_EPISODE_STEPS * a["substeps"] * a["dt"])
        self.gust = gust
        self.control = control
        self.substeps = a["substeps"]
        self.segment_damping = a["segment_damping"]
        self.c_max = a["c_max"]
        self.F_max = a["F_max"]
        self.amplitude_penalty = a["amplitude_penalty"]
        self.control_cost_weight = a["control_cost_weight"]
        self.termination_penalty = a["termination_penalty"]
        self.pitch_limit = a["pitch_limit"]
        self.action_rate_limit = a["action_rate_limit"]
        self.action_delay = a["action_delay"]
        self.start = start
        if isinstance(perturbation_range, (str, bytes)):
            raise ValueError(f"perturbation_range must be a pair (low, high) in rad, got {perturbation_range!r}")
        try:
            lo, hi = perturbation_range
        except (TypeError, ValueError):
            raise ValueError(
                f"perturbation_range must be a pair (low, high) in rad, got {perturbation_range!r}"
            ) from None
        lo = real_number("perturbation_range[0]", lo, low=0.0, high=0.3)
        hi = real_number("perturbation_range[1]", hi, low=lo, high=0.3)
        self.perturbation_range = (lo, hi)
        self.observation_limit = a["observation_limit"]
        self.observation_noise = real_number(
            "observation_noise", observation_noise, low=0.0, high=self.observation_limit
        )
        self.render_mode = render_mode
        if a["c_max"] + a["segment_damping"] > 2 * a["point_mass"] / a["dt"]:
            raise ValueError(
                f"c_max + segment_damping = {a['c_max'] + a['segment_damping']:g} exceeds 2m/Δt = "
                f"{2 * a['point_mass'] / a['dt']:g}: the damper would reverse the velocity every step"
            )
        self.config = v1_config(
            U_ratio=a["U_ratio"],
            beta_alpha=a["beta_alpha"],
            alpha0=a["alpha0"],
            n_panels=a["n_panels"],
            dt=a["dt"],
            segment=segment,
            point_mass=a["point_mass"],
            rod_E=a["rod_E"],
            pretension=a["pretension"],
            fidelity=fidelity,
            **(model_options or {}),
        )
        self.fidelity = fidelity
        self.U_ratio = a["U_ratio"]
        # the observation's reference (offsets, scales, the amplitude penalty's unit): the cycle at
        # the nominal U/U_F, whatever this env's U_ratio, so that one policy sees one scaling
        nominal = self.config.replace(U_star=DEFAULT_U_RATIO * V1_FLUTTER_SPEED)
        self.ref = reference_cycle(nominal, self.segment_damping, self.substeps)
        # this env's own: the static equilibrium (L0) and, for the attractor start, its cycle;
        # below the flutter speed the motion decays and the attractor is the equilibrium itself
        self.own = static_reference(self.config)
        if start == "attractor" and self.U_ratio >= 1.0:  # (below U_F the motion decays: no run needed)
            try:
                self.own = reference_cycle(self.config, self.segment_damping, self.substeps)
            except NoCycleError:
                pass  # the start: the equilibrium with a pitch kick (Starting State)
        self.start_state = "cycle" if isinstance(self.own, ReferenceCycle) else "equilibrium"
        self.kick_room = kick_room = self.pitch_limit - abs(float(self.own.q_eq[1]) - self.config.section.alpha0)
        kicked = start == "perturbation" or self.start_state == "equilibrium"
        if kicked and self.perturbation_range[1] >= kick_room:
            raise ValueError(
                f"perturbation_range {self.perturbation_range!r} reaches the pitch limit: the static equilibrium"
                f" is {abs(float(self.own.q_eq[1]) - self.config.section.alpha0):.4g} rad from α0 and pitch_limit"
                f" is {self.pitch_limit:.4g} rad, so a kick must stay below {kick_room:.4g} rad"
            )
        self.k = k = len(self.config.moving_nodes)
        self.n_points = k
        self.action_space = spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        x = self.config.airfoil.nodes.real
        self.episode_gust = (
            EpisodeGust(gust, self.gust_parameters, U=self.config.U_inf, dt=self.config.dt, x_le=x.min(), x_te=x.max())
            if gust is not None
            else None
        )
        self.preview = self.episode_gust is not None and self.episode_gust.preview is not None
        n_obs = 6 * k + 4 + (1 if self.preview else 0)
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
        self._batch = Batch(self.config, 1, self.pitch_limit) if _batch else None
        self._needs_reset = True
        self._renderer = None
        self._hist = None
        if self._batch is not None:
            self.check_observation_box(self._batch.run)

    def check_observation_box(self, run) -> None:
        """Refuse a configuration whose uncontrolled start states are not inside the observation
        box (their scaled observations beyond 0.9 of ``observation_limit``): every episode would
        end at once. The states: the cycle's (the attractor start) or the static equilibrium's."""
        snaps = list(self.own.snapshots) if self.start_state == "cycle" else []
        if not snaps or self.start == "perturbation":
            snaps.append(self._start_snapshot({"pitch_kick": 0.0}))
        worst, where = 0.0, 0
        for snap in snaps:
            restore(run, 0, snap)
            obs = np.abs(self.observation_of(run, 0))
            if obs.max() > worst:
                worst, where = float(obs.max()), int(np.argmax(obs))
        limit = 0.9 * self.observation_limit
        if worst > limit:
            raise ValueError(
                f"the uncontrolled start states' observation {where} reaches {worst:.4g}, beyond 0.9 of"
                f" observation_limit = {self.observation_limit:g}: every episode would end at once. The"
                " observations are scaled by the nominal cycle (U_ratio = 1.1) and F_max (the displacement"
                f" scale F_max/k_n); here U_ratio = {self.U_ratio:g}, F_max = {self.F_max:g}: choose them"
                " nearer the defaults or a larger observation_limit"
            )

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
        if "pitch_kick" not in opts and self.start_state == "cycle" and self.start == "attractor":
            return ref.snapshots[int(self.np_random.integers(len(ref.snapshots)))]
        if "pitch_kick" in opts:
            kick = real_number(
                "options['pitch_kick']",
                opts["pitch_kick"],
                low=-self.kick_room,
                high=self.kick_room,
                low_open=True,
                high_open=True,
                why=f"the start's pitch must lie within pitch_limit = {self.pitch_limit:.4g} rad of α0",
            )
        else:
            kick = float(self.np_random.uniform(*self.perturbation_range)) * (
                1.0 if self.np_random.random() < 0.5 else -1.0
            )
        model = FlutterModel(self.config)
        model.reset(perturbation=ref.xi_eq - ref.xi_star, section_state=(ref.q_eq[0], ref.q_eq[1] + kick, 0.0, 0.0))
        tmp = uf.UnsteadyRun(model, 1)
        tmp.load(0, model)
        return snapshot(tmp, 0)

    def begin_episode(self):
        self._t = 0.0
        self._lift_sum = 0.0
        self._lift_count = 0
        self._applied = -1.0 if self.control == "damping" else 0.0
        self._queue = deque([self._applied] * self.action_delay)
        self._hist = {"t": [], "alpha": [], "lift": []}

    def apply_action(self, a: float) -> float:
        """The action that acts this control step: delayed, then rate-limited."""
        return delayed_action(self, a)

    def point_observation(self, run, e: int, xi_0, phi_0) -> list:
        """The points' entries of env e's observation, about the points ``xi_0`` and potentials
        ``phi_0`` (v1: the nominal cycle's means)."""
        s = self.scales
        d = run.xi[e] - xi_0
        v = run.v[e]
        parts = []
        for p in range(self.k):
            parts += [
                d[p].real / s["displacement"],
                d[p].imag / s["displacement"],
                v[p].real / s["velocity"],
                v[p].imag / s["velocity"],
                (run.phi_pts[e, p] - phi_0[p]) / s["phi"][p],
                run.dphi_pts[e, p] / s["dphi_dt"][p],
            ]
        return parts

    def observation_of(self, run, e: int) -> np.ndarray:
        ref, s = self.ref, self.scales
        parts = self.point_observation(run, e, ref.mean_xi, ref.mean_phi)
        q, qd = run.q[e], run.qd[e]
        parts += [
            (q[0] - ref.mean_q[0]) / s["plunge"],
            (q[1] - ref.mean_q[1]) / s["pitch"],
            qd[0] / s["plunge_rate"],
            qd[1] / s["pitch_rate"],
        ]
        if self.preview:
            parts.append(self.episode_gust.preview_reading(run.nstep[e] * self.config.dt))
        return np.array(parts, dtype=float)

    def begin_flight(self, batch, e: int) -> None:
        """After the start state is in env e of ``batch``: the episode's flight condition (v1: the
        configuration's own speed, nothing to do; the v2 envelope sets its drawn speed here)."""

    def begin_gust(self, batch, e: int) -> None:
        """Draw the episode's gust (its clock: the model's t = nΔt at the start) into env e."""
        if self.episode_gust is not None:
            batch.set_gust(e, self.episode_gust.reset(self.np_random, batch.run.nstep[e] * self.config.dt))

    def gust_ahead(self, batch, e: int) -> None:
        """Before a step: the turbulence record reaches past the step's end."""
        g = self.episode_gust
        if g is not None:
            t = batch.run.nstep[e] * self.config.dt
            if g.ahead(t, t + self.substeps * self.config.dt):
                batch.set_gust(e, g.gust)

    def gust_info(self, run, e: int, info: dict) -> dict:
        if self.episode_gust is not None:
            t = run.nstep[e] * self.config.dt
            info["gust_velocity"] = self.episode_gust.at_midchord(t) / self.config.U_inf
        return info

    def _divergence(self, force) -> str | None:
        """Why there is no static equilibrium under the commanded ``force`` held, or None."""
        try:
            FlutterModel(self.config).equilibrium(force=force)
        except SimulationError as exc:
            return f"no static equilibrium under the action held (static divergence): {exc}"
        return None

    def finish_step(self, run, e, res: StepResult, action_applied, c_ctrl, force_e) -> tuple:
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
            # the time-mean over the substeps done so far; an episode stopped before its first
            # substep has only the state it stopped at, whose gain this step reports too
            "episode_mean_lift_gain": (self._lift_sum / self._lift_count - ref.lift_eq) / qc
            if self._lift_count
            else gain,
        }
        self.gust_info(run, e, info)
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
        info = {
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
        return self.gust_info(run, e, info)

    def noisy(self, obs):
        return noisy_observation(self, obs)

    # -- Gymnasium API ------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        snap = self._start_snapshot(options)
        self._batch.restore(0, snap)
        self.begin_flight(self._batch, 0)
        self.begin_gust(self._batch, 0)
        self.begin_episode()
        self._needs_reset = False
        run = self._batch.run
        return self.noisy(self.observation_of(run, 0)), self.reset_info(run, 0)

    def step(self, action):
        if self._needs_reset:
            raise ResetNeeded("call reset() before step() (the episode has ended or not begun)")
        a = float(check_action(action, self.action_space.shape)[0])
        applied = self.apply_action(a)
        c_tot, c_ctrl, force = self.controls(applied)
        self.gust_ahead(self._batch, 0)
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
        return render_frame(self, self._batch.run, 0)

    def close(self):
        self._renderer = None
