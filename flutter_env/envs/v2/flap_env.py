"""``AirfoilFlutter-v2``: semi-active flutter suppression with a hinge damper over a flight
envelope, in turbulence, with the reward of ``AirfoilFlutterForcing-v2``.

v1's typical section with a hinged trailing-edge flap (25 % chord, on a hinge spring at 0.4 of
the pitch frequency): the free flap lowers the flutter speed from 6.2 to 2.68 U/(b ω_α), and a
damper on its hinge, whose setting is the action, takes part in the flutter. See
:class:`FlapFlutterEnv` for the spaces, reward and arguments, docs/v2_design.md for the
measurements that sized them and ``scripts/v2_design.py`` for the script that makes them.
"""

from __future__ import annotations

import math
import warnings
from collections import deque

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from ..._checks import integer, real_number
from ..base import check_action, choice, delayed_action, noisy_observation, push_samples
from ..gusts import EpisodeGust, check_gust
from ..v1.config import DEFAULT_ALPHA0, DEFAULT_BETA, DEFAULT_MAX_EPISODE_STEPS, DEFAULT_PITCH_LIMIT
from .config import (
    AIR_DATA_CENTRE,
    AIR_DATA_SCALE,
    DEFAULT_EFFORT_WEIGHT,
    DEFAULT_ENVELOPE,
    DEFAULT_FATIGUE_WEIGHT,
    FATIGUE_AMPLITUDE,
    SCALE_SPEED,
    SPEED_GRID,
    SPEED_RANGE,
    check_envelope,
    check_weight,
    episode_start,
    intensity_warning,
)
from .flap_config import (
    DEFAULT_C_MAX_FRACTION,
    DEFAULT_SUBSTEPS,
    DT,
    FLAP_FLUTTER_SPEED,
    FLAP_QUIET_INTENSITY,
    FLAP_TURBULENCE,
    FLAP_TURBULENCE_ENDS,
    N_PANELS,
    flap_system,
)
from .flap_reference import FlapBatch, flap_reference, restore

__all__ = ["FlapFlutterEnv"]

V2_GUSTS = (None, "dryden", "von_karman", "one_minus_cosine")


class FlapFlutterEnv(gym.Env):
    """
    ## Description

    Suppress the flutter of a typical section with a hinged trailing-edge flap by setting the
    damping of its hinge (a semi-active damper: it can only resist the flap's rotation), at a
    speed U/U_F drawn per episode from the flight envelope (1.0-1.4 by default), through von
    Kármán turbulence (σ_w/U∞ = 0.02, L = 10 b: twice the forcing id's, sized so that it raises
    the cycle's p90 amplitude at 1.1 by ≥ 10 %). The section is v1's (Lee, Price & Wong's
    structure, hardening cubic pitch spring β_α = 40, α0 = 3°) on NACA 0002, chord 2 (b = 1),
    in the unsteady panel flow, with a flap aft of x/c = 0.75: mass-balanced, r_β² = 0.005, a
    hinge spring at ω_β = 0.4 ω_α with 2 % structural damping. The free flap takes part in the
    flutter (U_F/(b ω_α) = 2.678; locked, 6.2): uncontrolled, the section keeps a limit cycle
    whose pitch amplitude grows from ±2.9° at 1.05 to ±9.1° at 1.4 (still air), with the flap
    swinging ±6° to ±17°. The damper at its largest setting held quenches the cycle at 1.1 and
    leaves most of it at 1.3-1.4; a setting that follows the motion does better (docs/v2_design.md).

    Units: chord 2, U∞ = ρ = 1, so q∞ c = 1 and C_L = L; the speed changes the section's springs
    (ω_α = U∞/(b U*)), not U∞. The compiled flap path (the transpiration form of the flap on the
    fixed contour: :mod:`flutter_env.models.unsteady.flap_fast`).

    ## Action Space

    `Box(-1, 1, (1,), float32)`: a, the hinge damper's setting c = c_max (a + 1)/2 (-1: off),
    c_max = `c_max_fraction` (0.45) of the flap's critical damping 2 I_β ω_β. The damper's
    moment on the flap is -c β̇. Rate limit and delay: off by default.

    ## Observation Space

    `Box(-observation_limit, observation_limit, (7,), float32)`: (h - h_eq)/A_h,
    (α - α_eq)/A_α, (β - β_eq)/A_β, ḣ/(A_h ω), α̇/(A_α ω), β̇/(A_β ω), the air data
    (U/U_F - 1.2)/0.2; the deviations from the static equilibrium at the episode's speed (cubic
    interpolation between the grid's speeds), A and ω the uncontrolled cycle's at U/U_F = 1.4,
    the same at every speed (and a preview sensor's reading after them, if `gust_options` asks
    for one).

    ## Rewards

    As `AirfoilFlutterForcing-v2`'s: r = ΔC_L - w_f fatigue - w_e effort [- termination cost],
    per control step; ΔC_L the step's mean lift over the static equilibrium's at the episode's
    speed; fatigue = ⟨(α - ᾱ)²⟩/(A_F²/2) over the last flutter period (the nominal cycle's at
    U/U_F = 1.1, 16.4 time units), A_F = 4.5°; effort = ((a + 1)/2)² = (c/c_max)²; w_f = 0.17,
    w_e = 0 (the forcing id's weights: one scale across the v2 tasks). Held at any setting, a damper
    cannot trim (the classical laws leave ΔC_L within ±0.013), but a law that resists the flap's
    swing one way and not the other rectifies it into a mean deflection, and so into lift (the
    learned agents gain +0.04 to +0.05 that way: docs/v2_control_study.md). The termination cost (default): the
    registered episode's remaining steps times w_f times the largest fatigue inside the pitch
    limit, so ending never pays.

    ## Starting State

    The episode's speed U/U_F: `U_ratio` if given, else uniform over `envelope`. The state: a
    state of the uncontrolled cycle at the grid speed (0.9, 0.95, ..., 1.5) nearest U, drawn from
    its last two reference periods (with its pitch history for the fatigue window), or, where the
    grid speed keeps no cycle, its static equilibrium with the pitch raised by a draw from
    `perturbation_range`, random sign; then the springs are set to U's.

    ## Episode End

    Termination (`info["termination_reason"]`): "pitch_limit" (|α - α0| beyond `pitch_limit`,
    15°), "transpiration_range" (a flap panel turned beyond the first-order form's 0.5 rad),
    "non_finite", "observation_limit". Truncation: 400 control steps (200 time units, about 11
    cycles), registered.

    ## Arguments

    | Parameter | Default | Accepted | Meaning |
    |---|---|---|---|
    | `control` | `"damping"` | `"damping"` | the actuator (the id) |
    | `U_ratio` | None | None or [0.9, 1.5] | a fixed U/U_F instead of the envelope's draw |
    | `envelope` | (1.0, 1.4) | low ≤ high in [0.9, 1.5] | the per-episode draw of U/U_F |
    | `gust` | `"von_karman"` | v1's gusts or None | each episode's gust (None: still air) |
    | `gust_options` | None | a dict | over `FLAP_TURBULENCE` (σ_w/U∞ 0.02, L/b 10) |
    | `fatigue_weight` | 0.17 | [0, 1e3] | w_f |
    | `effort_weight` | 0 | [0, 1e3] | w_e |
    | `termination_penalty` | None | None or [0, 1e6] | None: the rule of Rewards |
    | `c_max_fraction` | 0.45 | (0, 1] | c_max over the flap's critical damping |
    | `substeps` | 5 | [1, 100] | flow steps (U∞Δt/b = 0.1) per control step |
    | `pitch_limit` | 15° | (0, 0.5] rad | the termination's pitch |
    | `beta_alpha`, `alpha0` | 40, 3° | as v1 | the pitch spring |
    | `action_rate_limit` | None | None or (0, 2] | the largest change of a per step |
    | `action_delay` | 0 | [0, 10] | control steps between an action and its effect |
    | `observation_limit` | 10 | (1, 1e3] | the box; leaving it ends the episode |
    | `observation_noise` | 0 | [0, limit] | Gaussian noise on the observation |
    | `perturbation_range` | (0.01, 0.08) | 0 ≤ low ≤ high < the pitch limit | the equilibrium starts' kick |

    ## Version History

    * v2: first version (v0 and v1's damping ids damp the paper's segment, which cannot take
      part in the flutter: v1's control study measured that every policy ties the uncontrolled
      one there).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        control: str = "damping",
        U_ratio: float | None = None,
        envelope=DEFAULT_ENVELOPE,
        gust: str | None = "von_karman",
        gust_options: dict | None = None,
        fatigue_weight: float = DEFAULT_FATIGUE_WEIGHT,
        effort_weight: float = DEFAULT_EFFORT_WEIGHT,
        termination_penalty: float | None = None,
        c_max_fraction: float = DEFAULT_C_MAX_FRACTION,
        substeps: int = DEFAULT_SUBSTEPS,
        pitch_limit: float = DEFAULT_PITCH_LIMIT,
        beta_alpha: float = DEFAULT_BETA,
        alpha0: float = DEFAULT_ALPHA0,
        action_rate_limit: float | None = None,
        action_delay: int = 0,
        observation_limit: float = 10.0,
        observation_noise: float = 0.0,
        perturbation_range=(0.01, 0.08),
        render_mode: str | None = None,
        _batch: bool = True,
    ):
        choice("control", control, ("damping",))
        if gust is not None:
            choice("gust", gust, V2_GUSTS[1:])
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if U_ratio is not None:
            U_ratio = real_number(
                "U_ratio", U_ratio, low=SPEED_RANGE[0], high=SPEED_RANGE[1], why="the speeds the v2 reference holds"
            )
        self.control = control
        self.envelope = check_envelope(envelope)
        self.fatigue_weight = check_weight("fatigue_weight", fatigue_weight)
        self.effort_weight = check_weight("effort_weight", effort_weight)
        if termination_penalty is not None:
            termination_penalty = real_number("termination_penalty", termination_penalty, low=0.0, high=1e6)
        self.termination_penalty = termination_penalty
        self.c_max_fraction = real_number(
            "c_max_fraction", c_max_fraction, low=0.0, high=1.0, low_open=True, why="of the flap's critical damping"
        )
        self.substeps = integer("substeps", substeps, low=1, high=100)
        self.pitch_limit = real_number("pitch_limit", pitch_limit, low=0.0, high=0.5, low_open=True, why="rad")
        beta_alpha = real_number("beta_alpha", beta_alpha, low=-1e6, high=1e6)
        alpha0 = real_number("alpha0", alpha0, low=-0.5, high=0.5)
        if action_rate_limit is not None:
            action_rate_limit = real_number("action_rate_limit", action_rate_limit, low=0.0, high=2.0, low_open=True)
        self.action_rate_limit = action_rate_limit
        self.action_delay = integer("action_delay", action_delay, low=0, high=10)
        self.observation_limit = real_number("observation_limit", observation_limit, low=1.0, high=1e3, low_open=True)
        self.observation_noise = real_number("observation_noise", observation_noise, low=0.0, high=observation_limit)
        if isinstance(perturbation_range, (str, bytes)):
            raise ValueError(f"perturbation_range must be a pair (low, high) in rad, got {perturbation_range!r}")
        try:
            lo, hi = perturbation_range
        except (TypeError, ValueError):
            raise ValueError(
                f"perturbation_range must be a pair (low, high) in rad, got {perturbation_range!r}"
            ) from None
        lo = real_number("perturbation_range[0]", lo, low=0.0, high=self.pitch_limit, high_open=True)
        hi = real_number("perturbation_range[1]", hi, low=lo, high=self.pitch_limit, high_open=True)
        self.perturbation_range = (lo, hi)
        self.render_mode = render_mode
        if gust in ("dryden", "von_karman"):
            gust_options = {**FLAP_TURBULENCE, **(gust_options or {})}
        self.gust = gust
        self.gust_parameters = check_gust(gust, gust_options, DEFAULT_MAX_EPISODE_STEPS * self.substeps * DT)
        if gust in ("dryden", "von_karman"):
            why = intensity_warning(
                float(self.gust_parameters["intensity"]),
                FLAP_TURBULENCE_ENDS,
                FLAP_QUIET_INTENSITY,
                "docs/v2_flap_design.md",
                what="ended (on the observation box; none left the pitch limit)",
                reason="observation_limit",
            )
            if why is not None:
                warnings.warn(why, UserWarning, stacklevel=2)
        self.system = flap_system(beta_alpha=beta_alpha, alpha0=alpha0)
        self.flutter_speed = FLAP_FLUTTER_SPEED
        self.envelope_ref = flap_reference(self.system, self.flutter_speed, SPEED_GRID, self.substeps)
        top = self.envelope_ref.nearest(SCALE_SPEED)
        A_h, A_a, A_b = (float(x) for x in top.amplitude_q)
        w = top.frequency
        self.scales = np.array([A_h, A_a, A_b, A_h * w, A_a * w, A_b * w])
        self.fatigue_unit = 0.5 * FATIGUE_AMPLITUDE**2
        self.fatigue_bound = 2.0 * (self.pitch_limit / FATIGUE_AMPLITUDE) ** 2
        self.fixed_U_ratio = U_ratio
        x_le, x_te = 0.0, 2.0  # (the section's chord: thin_section at chord 2)
        self.episode_gust = (
            EpisodeGust(gust, self.gust_parameters, U=1.0, dt=DT, x_le=x_le, x_te=x_te) if gust is not None else None
        )
        self.preview = self.episode_gust is not None and self.episode_gust.preview is not None
        self.action_space = spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        L = self.observation_limit
        self.observation_space = spaces.Box(-L, L, (7 + (1 if self.preview else 0),), dtype=np.float32)
        self._set_flight(U_ratio if U_ratio is not None else 0.5 * sum(self.envelope))
        self._window = np.zeros(self.envelope_ref.history_length)
        self._pos = 0
        self._start_history = None
        self._hist = None
        self._needs_reset = True
        self._batch = FlapBatch(self.system, self.flutter_speed, 1, self.pitch_limit) if _batch else None
        if self._batch is not None:
            self.check_observation_box(self._batch)

    # -- the flight condition -------------------------------------------------------

    def _set_flight(self, U_ratio: float) -> None:
        self.U_ratio = float(U_ratio)
        self.flight = self.envelope_ref.equilibrium(self.U_ratio)
        self.air_data = (self.U_ratio - AIR_DATA_CENTRE) / AIR_DATA_SCALE

    def check_observation_box(self, batch) -> None:
        """Refuse a configuration whose uncontrolled start states at the envelope's ends lie beyond
        0.9 of the observation box (every episode there would end at once)."""
        worst, where, at = 0.0, 0, None
        speeds = {self.envelope[0], self.envelope[1]}
        if self.fixed_U_ratio is not None:
            speeds.add(self.fixed_U_ratio)
        for u in sorted(speeds):
            self._set_flight(u)
            sp = self.envelope_ref.nearest(u)
            for snap in list(sp.snapshots) or [sp.equilibrium]:
                restore(batch.run, 0, snap)
                obs = np.abs(self.observation_of(batch.run, 0))
                if obs.max() > worst:
                    worst, where, at = float(obs.max()), int(np.argmax(obs)), u
        self._set_flight(self.fixed_U_ratio if self.fixed_U_ratio is not None else 0.5 * sum(self.envelope))
        if worst > 0.9 * self.observation_limit:
            raise ValueError(
                f"the uncontrolled start states at U/U_F = {at:g} reach {worst:.4g} in observation {where}, beyond"
                f" 0.9 of observation_limit = {self.observation_limit:g}: every episode there would end at once;"
                " choose a larger observation_limit or settings nearer the defaults"
            )

    def _start_snapshot(self, options) -> dict:
        sp, start = episode_start(self, options)
        if start is not None:
            return start
        kick = float(self.np_random.uniform(*self.perturbation_range)) * (
            1.0 if self.np_random.random() < 0.5 else -1.0
        )
        snap = {k: np.copy(v) for k, v in sp.equilibrium.items()}
        snap["q"][1] += kick
        self._start_history = np.full(self.envelope_ref.history_length, float(sp.q_eq[1]))
        return snap

    def begin_flight(self, batch, e: int) -> None:
        batch.set_speed(e, self.U_ratio * self.flutter_speed)
        self.c_max = self.c_max_fraction * batch.critical_damping(e)

    def begin_gust(self, batch, e: int) -> None:
        if self.episode_gust is not None:
            batch.set_gust(e, self.episode_gust.reset(self.np_random, batch.run.nstep[e] * DT))

    def gust_ahead(self, batch, e: int) -> None:
        g = self.episode_gust
        if g is not None:
            t = batch.run.nstep[e] * DT
            if g.ahead(t, t + self.substeps * DT):
                batch.set_gust(e, g.gust)

    def begin_episode(self) -> None:
        self._t = 0.0
        self._steps = 0
        self._lift_sum = 0.0
        self._lift_count = 0
        self._fatigue_sum = 0.0
        self._effort_sum = 0.0
        self._applied = -1.0
        self._queue = deque([self._applied] * self.action_delay)
        self._window = np.array(self._start_history, dtype=float)
        self._pos = 0
        self._hist = {"t": [], "alpha": [], "beta": [], "damping": []}

    def apply_action(self, a: float) -> float:
        """The action that acts this control step: delayed, then rate-limited."""
        return delayed_action(self, a)

    def damping_of(self, applied: float) -> float:
        """The hinge damper's coefficient (model units) for an applied action."""
        return self.c_max * 0.5 * (applied + 1.0)

    # -- observation and reward -----------------------------------------------------

    def observation_of(self, run, e: int) -> np.ndarray:
        q_eq = self.flight["q_eq"]
        x = np.concatenate([run.q[e] - q_eq, run.qd[e]]) / self.scales
        parts = [*x, self.air_data]
        if self.preview:
            parts.append(self.episode_gust.preview_reading(run.nstep[e] * DT))
        return np.array(parts, dtype=float)

    def _push_window(self, samples) -> float:
        """Add the step's pitch samples to the last-period window; the fatigue over it."""
        self._pos = push_samples(self._window, self._pos, samples)
        return float(np.var(self._window)) / self.fatigue_unit

    def termination_cost(self) -> float:
        if self.termination_penalty is not None:
            return float(self.termination_penalty)
        left = max(DEFAULT_MAX_EPISODE_STEPS - self._steps, 0)
        return left * self.fatigue_weight * self.fatigue_bound

    def finish_step(self, run, e: int, res, applied: float, c: float) -> tuple:
        nd = int(res.n_done[e])
        mean_lift = float(res.mean_lift[e])
        self._t += nd * DT
        self._lift_sum += mean_lift * nd
        self._lift_count += nd
        obs = self.observation_of(run, e)
        reason, message = res.reason[e], res.message[e]
        if reason is None and not np.all(np.abs(obs) < self.observation_limit):
            i = int(np.argmax(np.abs(obs)))
            reason = "observation_limit"
            message = f"observation {i} is {obs[i]:.4g}, beyond ±{self.observation_limit:g} at t = {self._t:.6g}"
        terminated = reason is not None
        L0 = self.flight["lift_eq"]
        qc = 1.0  # q∞ c (chord 2, ρ = U∞ = 1)
        gain = (mean_lift - L0) / qc
        fatigue = (
            self._push_window(res.alpha_samples[e, :nd]) if nd else float(np.var(self._window)) / self.fatigue_unit
        )
        effort = (0.5 * (applied + 1.0)) ** 2
        reward = gain - self.fatigue_weight * fatigue - self.effort_weight * effort
        if terminated:
            reward -= self.termination_cost()
        self._steps += 1
        self._fatigue_sum += fatigue
        self._effort_sum += effort
        q = run.q[e]
        info = {
            "lift": mean_lift,
            "lift_gain": gain,
            "steady_lift": L0,
            "fatigue": fatigue,
            "effort": effort,
            "reward_lift": gain,
            "reward_fatigue": -self.fatigue_weight * fatigue,
            "reward_effort": -self.effort_weight * effort,
            "pitch": float(q[1]),
            "plunge": float(q[0]),
            "flap": float(q[2]),
            "damping": float(c),
            "damping_fraction": float(c / self.c_max) * self.c_max_fraction,
            "hinge_moment": float(res.mean_hinge[e]),
            "actuator_power": float(res.mean_power[e]),  # the damper's mean dissipated power c β̇²
            "applied_action": float(applied),
            "time": self._t,
            "U_ratio": self.U_ratio,
            "air_data": self.air_data,
            "episode_mean_lift_gain": (self._lift_sum / self._lift_count - L0) / qc if self._lift_count else gain,
            "episode_mean_fatigue": self._fatigue_sum / self._steps,
            "episode_mean_effort": self._effort_sum / self._steps,
        }
        self._gust_info(run, e, info)
        if terminated:
            info["termination_reason"] = reason
            info["termination_message"] = message
        self._hist["t"].append(self._t)
        self._hist["alpha"].append(float(q[1]))
        self._hist["beta"].append(float(q[2]))
        self._hist["damping"].append(float(c / self.c_max) if self.c_max > 0 else 0.0)
        return obs, float(reward), terminated, info

    def _gust_info(self, run, e, info) -> dict:
        if self.episode_gust is not None:
            info["gust_velocity"] = self.episode_gust.at_midchord(run.nstep[e] * DT)
        return info

    def reset_info(self, run, e: int) -> dict:
        q = run.q[e]
        L0 = self.flight["lift_eq"]
        self._hist["t"].append(0.0)
        self._hist["alpha"].append(float(q[1]))
        self._hist["beta"].append(float(q[2]))
        self._hist["damping"].append(0.0)
        info = {
            "lift": float(run.lift[e]),
            "lift_gain": float(run.lift[e]) - L0,
            "steady_lift": L0,
            "pitch": float(q[1]),
            "plunge": float(q[0]),
            "flap": float(q[2]),
            "fatigue": float(np.var(self._window)) / self.fatigue_unit,
            "time": 0.0,
            "U_ratio": self.U_ratio,
            "air_data": self.air_data,
            "episode_mean_lift_gain": 0.0,
        }
        return self._gust_info(run, e, info)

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
        c = self.damping_of(applied)
        self.gust_ahead(self._batch, 0)
        res = self._batch.step(np.ones(1, dtype=bool), np.array([c]), self.substeps)
        obs, reward, terminated, info = self.finish_step(self._batch.run, 0, res, applied, c)
        if terminated:
            self._needs_reset = True
        return self.noisy(obs), reward, terminated, False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; make the env with render_mode='rgb_array'")
            return None
        if self._needs_reset and not self._hist:
            raise ResetNeeded("call reset() before render()")
        return render_flap_frame(self, self._batch.run, 0)

    def close(self):
        pass


def render_flap_frame(env: FlapFlutterEnv, run, e: int) -> np.ndarray:
    """An RGB frame: the section pitched and plunged in the inertial frame with its flap deflected,
    the wake slots coloured by their circulation, the gust's velocity (an arrow ahead of the
    leading edge), the airspeed and the damper's setting in the title; the pitch and flap
    histories and the damper's setting below."""
    from ..rendering import import_matplotlib

    import_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from ...geometry import thin_section
    from ...structure.flap import FlapHinge

    nodes = thin_section(2, N_PANELS).nodes
    hinge = FlapHinge(nodes, 1.0, env.system.flap.c)
    h, alpha, beta = run.q[e]
    z_ea = 1.0 + env.system.section.a
    rot = np.exp(-1j * alpha)
    Z = z_ea + (hinge.nodes_for(beta) - z_ea) * rot - 1j * h
    fig = Figure(figsize=(8, 4.5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0.06, 0.42, 0.9, 0.5])
    ax.plot(Z.real, Z.imag, color="k", lw=1.4)
    zh = z_ea + (hinge.z_h - z_ea) * rot - 1j * h
    ax.plot([zh.real], [zh.imag], "o", color="tab:red", ms=4)
    G = run.G[e]
    zw = nodes[0] + DT * (np.arange(G.size) + 0.5)
    Zw = z_ea + (zw - z_ea) * rot - 1j * h
    gmax = max(np.abs(G).max(), 1e-12)
    ax.scatter(Zw.real, Zw.imag, c=G / gmax, cmap="coolwarm", vmin=-1, vmax=1, s=6)
    yc = -float(env.flight["q_eq"][0])
    ax.set_aspect("equal")
    ax.set_xlim(-0.3, 2.4 + G.size * DT * 0.25)
    ax.set_ylim(yc - 0.8, yc + 0.8)
    c_frac = env._hist["damping"][-1] if env._hist and env._hist["damping"] else 0.0
    title = (
        f"U/U_F = {env.U_ratio:.3f}  t = {env._t:.0f}  α = {math.degrees(alpha):.2f}°  β = {math.degrees(beta):.2f}°"
        f"  h = {h:.3f} b (down)  damper {c_frac:.2f} c_max"
    )
    if env.episode_gust is not None:
        w = env.episode_gust.at_midchord(run.nstep[e] * DT)
        ax.annotate(
            "", xy=(-0.15, yc + 20.0 * w), xytext=(-0.15, yc),
            arrowprops={"arrowstyle": "->", "color": "tab:purple", "lw": 1.5},
        )  # fmt: skip
        title += f"  w_g/U∞ = {w:+.4f}"
    ax.set_title(title, fontsize=8)
    t = np.asarray(env._hist["t"])
    ax2 = fig.add_axes([0.06, 0.08, 0.42, 0.26])
    ax3 = fig.add_axes([0.56, 0.08, 0.42, 0.26])
    ax2.plot(t, np.degrees(env._hist["alpha"]), color="tab:blue", lw=1, label="α")
    ax2.plot(t, np.degrees(env._hist["beta"]), color="tab:orange", lw=1, label="β")
    ax2.legend(fontsize=7, loc="upper right")
    ax2.set_ylabel("deg", fontsize=8)
    ax3.step(t, env._hist["damping"], where="pre", color="tab:green", lw=1)
    ax3.set_ylim(-0.05, 1.05)
    ax3.set_ylabel("c / c_max", fontsize=8)
    for a in (ax2, ax3):
        a.tick_params(labelsize=7)
        a.set_xlabel("t", fontsize=8)
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
