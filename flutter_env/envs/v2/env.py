"""``AirfoilFlutterForcing-v2``: flutter control over a flight envelope, in turbulence, with a
reward that prices the limit cycle's fatigue.

v1's typical section and morphing trailing edge (:mod:`flutter_env.envs.v1`), flown at a speed
drawn per episode from the envelope and observed as an air-data channel, through von Kármán
turbulence by default; the reward is the mean lift gain less the fatigue of the pitch
oscillation over the last flutter period. See :class:`EnvelopeFlutterEnv` for the spaces,
reward and arguments, docs/v2_design.md for the measurements that sized them and
``scripts/v2_design.py`` for the script that makes them.
"""

from __future__ import annotations

import warnings

import numpy as np
from gymnasium import spaces

from ..._checks import real_number
from ...errors import SimulationError
from ...models import FlutterModel
from ...models.unsteady import fast as uf
from ..base import choice, push_samples
from ..v1.batch import Batch, restore, snapshot
from ..v1.config import DEFAULT_MAX_EPISODE_STEPS, DEFAULT_U_RATIO
from ..v1.env import SectionFlutterEnv
from ..v1.render import render_frame
from .config import (
    AIR_DATA_CENTRE,
    AIR_DATA_SCALE,
    DEFAULT_EFFORT_WEIGHT,
    DEFAULT_ENVELOPE,
    DEFAULT_FATIGUE_WEIGHT,
    DEFAULT_SEGMENT_DAMPING,
    DEFAULT_TURBULENCE,
    FATIGUE_AMPLITUDE,
    SCALE_SPEED,
    SPEED_GRID,
    SPEED_RANGE,
    check_envelope,
    check_weight,
    episode_start,
    intensity_warning,
)
from .reference import envelope_reference

__all__ = ["EnvelopeFlutterEnv"]

#: v2's gust argument: v1's kinds, "von_karman" by default (None: still air).
V2_GUSTS = (None, "dryden", "von_karman", "one_minus_cosine")


class EnvelopeFlutterEnv(SectionFlutterEnv):
    """
    ## Description

    Fly v1's fluttering typical section (NACA 0012, chord 2, b = 1; Lee, Price & Wong's
    section with a hardening pitch spring, β_α = 40, α0 = 3°; the unsteady panel flow; the
    morphing trailing edge over x/c = 0.85-1 as the actuator, a force F = -i a F_max on both of
    its points) at a speed U/U_F drawn per episode from the flight envelope (1.0-1.4 by default)
    through von Kármán turbulence (σ_w/U∞ = 0.01, L = 10 b), and trade lift against the
    fatigue of the flutter cycle. Uncontrolled, the section flutters in a limit cycle whose
    pitch amplitude grows from ±3.1° at 1.05 to ±9.9° at 1.4 (still air); a push held all
    episode raises the lift and, at the lower speeds, quenches the cycle by pre-loading the
    hardening spring, but not at the higher ones: there the cycle takes feedback.

    Units: chord 2, U∞ = ρ = 1, so q∞ c = 1 and C_L = L; the speed changes the section's
    springs (ω_α = U∞/(b U*)), not U∞.

    ## Action Space

    `Box(-1, 1, (1,), float32)`: a, one action for both points (a > 0 pushes the segment down:
    a servo tab whose held push raises C_L). Rate limit and delay: off by default, as v1.

    ## Observation Space

    `Box(-observation_limit, observation_limit, (6k + 5,), float32)`, k = 2 points. v1's
    entries, taken about the static equilibrium at the episode's speed instead of the nominal
    cycle's mean (the equilibrium between the grid's speeds by cubic interpolation), with one
    scaling at every speed (so that one policy sees one scaling): per point the
    displacement x, y over D_s, the velocity over D_s ω_s, φ over its cycle's spread, dφ/dt;
    then (h - h_eq)/A_h, (α - α_eq)/A_α, ḣ/(A_h ω), α̇/(A_α ω), with A and ω the uncontrolled
    cycle's at U/U_F = 1.4 (0.473 b, 9.9°, 0.0776: at the nominal cycle's a push held at 1.5
    leaves the box through the plunge's offset); last the air data
    (U/U_F - 1.2)/0.2, -1.5 to 1.5 over U/U_F 0.9-1.5 (and a preview sensor's reading after it,
    if `gust_options` asks for one).

    ## Rewards

    r = ΔC_L - w_f fatigue - w_e effort [- termination cost], per control step:

    - ΔC_L = (L̄ - L0(U))/(q∞ c): the step's mean lift over the static equilibrium's at the
      episode's speed (`info["lift_gain"]`).
    - fatigue = ⟨(α - ᾱ)²⟩/(A_F²/2) over the last flutter period (750 substeps, 75 time
      units, the nominal cycle's; ᾱ the window's mean), A_F = 4.5°: a cycle of the nominal
      uncontrolled size has fatigue 1; a steady offset (a held push) has none
      (`info["fatigue"]`). The window starts with the history that precedes the start state
      (the uncontrolled cycle's, or the equilibrium's).
    - effort = ⟨(F/F_max)²⟩ = a² (`info["effort"]`), weight w_e = `effort_weight` (0).
    - w_f = `fatigue_weight` (0.17): what the full push held gains in lift at U/U_F = 1.1, so a
      cycle of the uncontrolled size costs about what the actuator can gain
      (docs/v2_design.md).
    - termination cost (`termination_penalty=None`, the default): the steps the registered
      episode had left times w_f times the largest fatigue inside the pitch limit,
      2 (pitch_limit/A_F)²: ending an episode never pays. A number replaces the rule.

    ## Starting State

    The episode's speed U/U_F: `U_ratio` if given, else uniform over `envelope`. The state: a
    state of the uncontrolled cycle at the grid speed (0.9, 0.95, ..., 1.5) nearest U, drawn
    from its last two reference periods (with its pitch history for the fatigue window), or,
    where the grid speed keeps no cycle (U/U_F ≤ 1.0), its static equilibrium with the pitch
    raised by a draw from `perturbation_range`, random sign; then the section's springs are
    set to U itself, so the first steps are a short transient to U's own cycle.

    ## Episode End

    As v1 (`info["termination_reason"]`: "pitch_limit", "divergence", "displacement_bound",
    "collapse", "non_finite", "observation_limit", "solver_error", "transpiration_range").
    Truncation: 400 control steps (800 time units), registered.

    ## Arguments

    | Parameter | Default | Accepted | Meaning |
    |---|---|---|---|
    | `control` | `"forcing"` | `"forcing"` | the actuator (the id) |
    | `U_ratio` | None | None or [0.9, 1.5] | a fixed U/U_F instead of the envelope's draw |
    | `envelope` | (1.0, 1.4) | low ≤ high in [0.9, 1.5] | the per-episode draw of U/U_F |
    | `gust` | `"von_karman"` | v1's gusts or None | each episode's gust (None: still air) |
    | `gust_options` | None | a dict | over `DEFAULT_TURBULENCE` (σ_w/U∞ 0.01, L/b 10; v1's Gusts) |
    | `fatigue_weight` | 0.17 | [0, 1e3] | w_f |
    | `effort_weight` | 0 | [0, 1e3] | w_e |
    | `termination_penalty` | None | None or [0, 1e6] | None: the rule of Rewards |
    | `segment_damping` | 5 | [0, 1e3] | the segment's structural damping per point (v1: 0.5; note 1) |
    | `fidelity` | `"transpiration"` | `"exact"`, `"transpiration"` | the flow engine (v1's Fidelity) |

    and v1's remaining arguments with v1's defaults and ranges (`substeps`, `F_max`,
    `pitch_limit`, `action_rate_limit`, `action_delay`, `observation_limit`,
    `observation_noise`, `render_mode`, the section's and the segment's parameters). A bad
    argument raises ValueError naming it; a turbulence intensity above 0.04 warns with the
    rates at which the uncontrolled section left the pitch limit when it was measured (none of
    50 envelope episodes up to 0.04, 8 at 0.06, 19 at 0.08).

    Note 1: v1's segment (ζ ≈ 3 %) rings up under actions that jump every step, beyond the
    transpiration engine's range (uniformly random actions in ±1: 178 of 3,200 steps ended in
    "transpiration_range"); at 5 (ζ ≈ 0.36) none did, and the flutter speed moved by 0.03 %.

    ## Version History

    * v2: v1's section over a flight envelope, in turbulence, with a fatigue-priced reward and
      the transpiration engine by default (v1's control study found that neither v1 task needs
      a controller). The damping id's v2 is `AirfoilFlutter-v2` (a hinged flap's damper:
      :class:`~flutter_env.envs.v2.flap_env.FlapFlutterEnv`).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        control: str = "forcing",
        U_ratio: float | None = None,
        envelope=DEFAULT_ENVELOPE,
        gust: str | None = "von_karman",
        gust_options: dict | None = None,
        fatigue_weight: float = DEFAULT_FATIGUE_WEIGHT,
        effort_weight: float = DEFAULT_EFFORT_WEIGHT,
        termination_penalty: float | None = None,
        fidelity: str = "transpiration",
        perturbation_range=(0.01, 0.08),
        _batch: bool = True,
        **v1_arguments,
    ):
        choice("control", control, ("forcing",))
        if gust is not None:
            choice("gust", gust, V2_GUSTS[1:])
        for name in ("start", "amplitude_penalty", "control_cost_weight"):
            if name in v1_arguments:
                raise ValueError(
                    f"{name} is a v1 argument the v2 envs do not take (the start is the envelope's; the reward's"
                    " terms are fatigue_weight and effort_weight)"
                )
        if U_ratio is not None:
            U_ratio = real_number(
                "U_ratio", U_ratio, low=SPEED_RANGE[0], high=SPEED_RANGE[1], why="the speeds the v2 reference holds"
            )
        self.envelope = check_envelope(envelope)
        self.fatigue_weight = check_weight("fatigue_weight", fatigue_weight)
        self.effort_weight = check_weight("effort_weight", effort_weight)
        if termination_penalty is not None:
            termination_penalty = real_number("termination_penalty", termination_penalty, low=0.0, high=1e6)
        v1_arguments.setdefault("segment_damping", DEFAULT_SEGMENT_DAMPING)
        if gust in ("dryden", "von_karman"):
            gust_options = {**DEFAULT_TURBULENCE, **(gust_options or {})}
        super().__init__(
            control="forcing",
            U_ratio=DEFAULT_U_RATIO,
            gust=gust,
            gust_options=gust_options,
            fidelity=fidelity,
            start="perturbation",
            perturbation_range=perturbation_range,
            termination_penalty=0.0 if termination_penalty is None else termination_penalty,
            _batch=False,
            **v1_arguments,
        )
        if gust in ("dryden", "von_karman"):
            why = intensity_warning(float(self.gust_parameters["intensity"]))
            if why is not None:
                warnings.warn(why, UserWarning, stacklevel=2)
        self.fixed_U_ratio = U_ratio
        self._eq_models = {}  # the grid speeds' models for the equilibrium starts
        # (v1's own termination_penalty stays 0 under the rule: v1's reward is not used)
        self.termination_rule = termination_penalty is None
        self.flutter_speed = self.config.U_star / DEFAULT_U_RATIO
        self.envelope_ref = envelope_reference(
            self.config, self.flutter_speed, SPEED_GRID, self.segment_damping, self.substeps, self.ref.period
        )
        top = self.envelope_ref.nearest(SCALE_SPEED)
        A_h, A_a = (float(x) for x in top.amplitude_q)
        self.scales.update(plunge=A_h, pitch=A_a, plunge_rate=A_h * top.frequency, pitch_rate=A_a * top.frequency)
        self.fatigue_unit = 0.5 * FATIGUE_AMPLITUDE**2
        self.fatigue_bound = 2.0 * (self.pitch_limit / FATIGUE_AMPLITUDE) ** 2
        n_obs = self.observation_space.shape[0] + 1
        L = self.observation_limit
        self.observation_space = spaces.Box(-L, L, (n_obs,), dtype=np.float32)
        self.U_ratio = U_ratio if U_ratio is not None else 0.5 * sum(self.envelope)
        self._set_flight(self.U_ratio)
        self._window = np.zeros(self.envelope_ref.history_length)
        self._pos = 0
        self._start_history = None
        self._batch = Batch(self.config, 1, self.pitch_limit) if _batch else None
        if self._batch is not None:
            self.check_observation_box(self._batch.run)

    # -- the flight condition -------------------------------------------------------

    def _set_flight(self, U_ratio: float) -> None:
        self.U_ratio = float(U_ratio)
        self.flight = self.envelope_ref.equilibrium(self.U_ratio)
        self.air_data = (self.U_ratio - AIR_DATA_CENTRE) / AIR_DATA_SCALE

    def check_observation_box(self, run) -> None:
        """Refuse a configuration whose uncontrolled start states at the envelope's ends lie beyond
        0.9 of the observation box (every episode there would end at once)."""
        worst, where, at = 0.0, 0, None
        for u in sorted(
            {self.envelope[0], self.envelope[1], *(() if self.fixed_U_ratio is None else (self.fixed_U_ratio,))}
        ):
            self._set_flight(u)
            sp = self.envelope_ref.nearest(u)
            snaps = list(sp.snapshots) or [self._equilibrium_snapshot(sp, 0.0)]
            for snap in snaps:
                restore(run, 0, snap)
                obs = np.abs(self.observation_of(run, 0))
                if obs.max() > worst:
                    worst, where, at = float(obs.max()), int(np.argmax(obs)), u
        self._set_flight(self.fixed_U_ratio if self.fixed_U_ratio is not None else 0.5 * sum(self.envelope))
        if worst > 0.9 * self.observation_limit:
            raise ValueError(
                f"the uncontrolled start states at U/U_F = {at:g} reach {worst:.4g} in observation {where}, beyond"
                f" 0.9 of observation_limit = {self.observation_limit:g}: every episode there would end at once;"
                " choose a larger observation_limit or settings nearer the defaults"
            )

    def _equilibrium_snapshot(self, sp, kick: float) -> dict:
        """Grid speed ``sp``'s static equilibrium with the pitch raised by ``kick``, as a snapshot
        (the model and its one-env run kept per grid speed: each costs about 0.1 s to make)."""
        hit = self._eq_models.get(sp.U_ratio)
        if hit is None:
            model = FlutterModel(self.config.replace(U_star=sp.U_ratio * self.flutter_speed))
            hit = self._eq_models[sp.U_ratio] = (model, uf.UnsteadyRun(model, 1))
        model, tmp = hit
        model.reset(perturbation=sp.xi_eq - model.xi_star, section_state=(sp.q_eq[0], sp.q_eq[1] + kick, 0.0, 0.0))
        tmp.load(0, model)
        return snapshot(tmp, 0)

    def _start_snapshot(self, options) -> dict:
        sp, start = episode_start(self, options)
        if start is not None:
            return start
        kick = float(self.np_random.uniform(*self.perturbation_range)) * (
            1.0 if self.np_random.random() < 0.5 else -1.0
        )
        self._start_history = np.full(self.envelope_ref.history_length, float(sp.q_eq[1]))
        return self._equilibrium_snapshot(sp, kick)

    def _divergence(self, force) -> str | None:
        try:
            FlutterModel(self.config.replace(U_star=self.U_ratio * self.flutter_speed)).equilibrium(force=force)
        except SimulationError as exc:
            return (
                f"no static equilibrium under the action held at U/U_F = {self.U_ratio:.4g} (static divergence): {exc}"
            )
        return None

    def begin_flight(self, batch, e: int) -> None:
        batch.set_speed(e, self.U_ratio * self.flutter_speed)

    def begin_episode(self):
        super().begin_episode()
        self._window = np.array(self._start_history, dtype=float)
        self._pos = 0
        self._steps = 0
        self._fatigue_sum = 0.0
        self._effort_sum = 0.0
        self._gain_sum = 0.0

    # -- observation and reward -----------------------------------------------------

    def observation_of(self, run, e: int) -> np.ndarray:
        s, fl = self.scales, self.flight
        parts = self.point_observation(run, e, fl["xi_eq"], fl["phi_eq"])
        q, qd = run.q[e], run.qd[e]
        parts += [
            (q[0] - fl["q_eq"][0]) / s["plunge"],
            (q[1] - fl["q_eq"][1]) / s["pitch"],
            qd[0] / s["plunge_rate"],
            qd[1] / s["pitch_rate"],
            self.air_data,
        ]
        if self.preview:
            parts.append(self.episode_gust.preview_reading(run.nstep[e] * self.config.dt))
        return np.array(parts, dtype=float)

    def _push_window(self, samples) -> float:
        """Add the step's pitch samples to the last-period window; the fatigue over it."""
        self._pos = push_samples(self._window, self._pos, samples)
        return float(np.var(self._window)) / self.fatigue_unit

    def finish_step(self, run, e, res, action_applied, c_ctrl, force_e) -> tuple:
        obs, _, terminated, info = super().finish_step(run, e, res, action_applied, c_ctrl, force_e)
        nd = int(res.n_done[e])
        qc = 0.5 * self.config.rho * self.config.U_inf**2 * 2.0
        L0 = self.flight["lift_eq"]
        gain = (float(res.mean_lift[e]) - L0) / qc
        fatigue = (
            self._push_window(res.alpha_samples[e, :nd]) if nd else float(np.var(self._window)) / self.fatigue_unit
        )
        effort = float(res.cost[e])
        reward = gain - self.fatigue_weight * fatigue - self.effort_weight * effort
        if terminated:
            reward -= self.termination_cost()
        self._steps += 1
        self._gain_sum += gain
        self._fatigue_sum += fatigue
        self._effort_sum += effort
        info.update(
            lift_gain=gain,
            steady_lift=L0,
            fatigue=fatigue,
            effort=effort,
            reward_lift=gain,
            reward_fatigue=-self.fatigue_weight * fatigue,
            reward_effort=-self.effort_weight * effort,
            U_ratio=self.U_ratio,
            air_data=self.air_data,
            displacement=run.xi[e] - self.flight["xi_eq"],
            episode_mean_lift_gain=(self._lift_sum / self._lift_count - L0) / qc if self._lift_count else gain,
            episode_mean_fatigue=self._fatigue_sum / self._steps,
            episode_mean_effort=self._effort_sum / self._steps,
        )
        for key in ("reward_amplitude", "reward_control"):
            info.pop(key, None)
        return obs, float(reward), terminated, info

    def termination_cost(self) -> float:
        """The reward an ending episode pays (Rewards): by default the registered episode's
        remaining steps at w_f times the largest fatigue inside the pitch limit."""
        if not self.termination_rule:
            return float(self.termination_penalty)  # (the number given)
        left = max(DEFAULT_MAX_EPISODE_STEPS - self._steps, 0)
        return left * self.fatigue_weight * self.fatigue_bound

    def reset_info(self, run, e) -> dict:
        info = super().reset_info(run, e)
        qc = 0.5 * self.config.rho * self.config.U_inf**2 * 2.0
        L0 = self.flight["lift_eq"]
        info.update(
            lift_gain=(float(run.lift[e]) - L0) / qc,
            steady_lift=L0,
            U_ratio=self.U_ratio,
            air_data=self.air_data,
            displacement=run.xi[e] - self.flight["xi_eq"],
            fatigue=float(np.var(self._window)) / self.fatigue_unit,
        )
        return info

    def render(self):
        if self.render_mode is None:
            return super().render()
        if self._needs_reset and not self._hist:
            return super().render()
        g = self.episode_gust
        w = None
        if g is not None:
            w = g.at_midchord(self._batch.run.nstep[0] * self.config.dt) / self.config.U_inf
        return render_frame(
            self,
            self._batch.run,
            0,
            y_centre=-float(self.flight["q_eq"][0]),
            reference_lift=self.flight["lift_eq"],
            airspeed=self.U_ratio,
            gust_velocity=w,
            action=self._applied,
        )
