"""The Gymnasium environments of active flutter control (paper §7): a thin
:class:`gymnasium.Env` over :class:`~flutter_env.models.FlutterModel` and the pure
functions of :mod:`flutter_env.envs.v0.control`. Registered on ``import flutter_env``
as ``AirfoilFlutter-v0`` (damping control) and ``AirfoilFlutterForcing-v0``
(force control)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.error import ResetNeeded

from ..._checks import MAX_STEPS_PER_CALL, integer, real_number, step_count
from ...errors import SimulationError
from ...models import FlutterConfig, FlutterModel, ModelState
from ...models.config import DT_MIN, PHYSICAL_RANGES, PRESSURE_MODELS, SOLVERS
from ..base import choice, flag, interval
from ..rendering import Frame, FrameRenderer, pressure_coefficient
from . import control as ctl

__all__ = [
    "AirfoilFlutterEnv",
    "DEFAULT_C_MAX",
    "DEFAULT_CONTROL_COST_WEIGHT",
    "DEFAULT_MAX_EPISODE_STEPS",
    "DEFAULT_SUBSTEPS",
    "DEFAULT_U_INF",
]

#: Default free stream (see the class docstring, "Default operating point").
DEFAULT_U_INF = 1.0
#: Leapfrog steps Δt per control step (control interval 0.1 at Δt = 0.01).
DEFAULT_SUBSTEPS = 10
#: Registered episode length in control steps (40 time units at the defaults).
DEFAULT_MAX_EPISODE_STEPS = 400
#: Largest damping c (model units of force per velocity).
DEFAULT_C_MAX = 2.0
#: Weight w of ⟨(F/F_max)²⟩ in the forcing env's reward.
DEFAULT_CONTROL_COST_WEIGHT = 1e-3
#: Reward subtracted on termination.
DEFAULT_TERMINATION_PENALTY = 1.0

_OPTION_KEYS = ("U_inf", "E", "perturbation", "state")


# -- argument checks (each names the argument) ---------------------------------

#: Accepted (low, high) of the env's arguments that are not FlutterConfig's
#: (whose ranges, PHYSICAL_RANGES, the env shares; U∞ must be positive here: the
#: rewards are relative to L0 ∝ ρU∞²). See the Arguments table.
ARGUMENT_RANGES = {
    "U_inf": (1e-3, PHYSICAL_RANGES["U_inf"][1]),
    "control_cost_weight": (0.0, 1e3),
    "observation_limit": (1.0, 1e6),
    "termination_penalty": (0.0, 1e6),
    "randomization_levels": (2, 1000),
    "render_magnification": (0.0, 1e4),
    "render_size": (64, 4096),
}
#: F_max is accepted within these multiples of its default, the static aerodynamic load.
F_MAX_RANGE = (1e-3, 1e3)


def _real(name, value, *, positive=False, nonnegative=False, **bounds):
    return real_number(name, value, positive=positive, nonnegative=nonnegative, **bounds)


def _physical(name, value, label=None):
    low, high = ARGUMENT_RANGES["U_inf"] if name == "U_inf" else PHYSICAL_RANGES[name]
    return _real(label or name, value, low=low, high=high)


def _integer(name, value, minimum, maximum=None):
    return integer(name, value, low=minimum, high=maximum)


class AirfoilFlutterEnv(gym.Env):
    """
    ## Description

    Active control of the flutter of an elastic airfoil segment, after
    Zelenyy & Bunyakin (2017). A point ξδ of the airfoil contour (by default
    knot 2, on the lower surface, `moving_knots=(2,)`) hangs on two elastic
    rods between fixed neighbouring nodes; the quasi-steady panel flow loads it
    with the paper's pressure p = ρ(|u|²/2 - dφ/dt + f∞) and the panel system is
    re-solved for the deformed contour at every leapfrog step Δt (paper §5–6,
    the "paper" model of docs/design.md). Left alone the point flutters: the
    equilibrium is an unstable focus and the motion grows into a limit cycle.
    The agent acts on each moving point, and is rewarded for the total lift
    L(t) (paper eqs. 25–26) relative to the steady lift of the undeformed
    airfoil, the "more effective increasing of total lift force" the paper's
    conclusion (§7) proposes as the aim of control.

    Two variants are registered (one class, `control=`):

    - `AirfoilFlutter-v0` (`control="damping"`): a controllable damper per
      point, force -c·v with c ≥ 0 (v at the leapfrog time centre). It can only
      remove energy.
    - `AirfoilFlutterForcing-v0` (`control="forcing"`): an actuator per point
      that pushes along the point's fixed inward normal (and, with
      `tangential=True`, along the contour tangent too).

    Units are the paper's non-dimensional ones: the chord is 2, time is in
    the same units as lengths and U∞.

    Both ids also have a batched vector version
    (:class:`flutter_env.envs.v0.vector.AirfoilFlutterVectorEnv`):
    `gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point")`
    steps N airfoils in shared array operations with the same per-env
    trajectories; `flutter_env.envs.make_sb3_vec_env` wraps it for
    stable-baselines3.

    ## Action Space

    `Box(-1, 1, (k,), float32)` for k moving points (`(2k,)` for forcing with
    `tangential=True`, ordered (normal, tangent) per point).

    - damping: c_p = c_max (a_p + 1) / 2 ∈ [0, c_max]; a = -1 is no control.
    - forcing: F_p = F_max (a_p n_p + b_p t_p), n_p the unit inward normal of the
      undeformed contour at ξ*_p (the actuator's fixed axis, positive into the
      airfoil), t_p the unit tangent along the contour in node order
      (towards the leading edge on the lower surface). a = 0 is no control.

    The action is held over the `substeps` leapfrog steps of a control step.
    Actions that are non-finite, of the wrong shape or outside [-1, 1] raise
    ValueError (SB3 and Gymnasium's samplers stay inside the box), as do
    actions that are not real numbers: booleans, complex numbers (whose
    imaginary part would be dropped) and strings
    (:func:`flutter_env.envs.v0.control.check_action`).

    ## Observation Space

    `Box(low, high, (6k,) or (6k + 1,), float32)`. Per moving point p, in order:

    | index  | quantity                     | scale (divides it)                         |
    |--------|------------------------------|--------------------------------------------|
    | 6p + 0 | x of ξ - ξ* (displacement)   | D, the displacement bound                  |
    | 6p + 1 | y of ξ - ξ*                  | D                                          |
    | 6p + 2 | x of the velocity v(t-Δt/2)  | D·ω_rod                                    |
    | 6p + 3 | y of the velocity            | D·ω_rod                                    |
    | 6p + 4 | φ(ξ) - φ_eq                  | Φ = D·\\|∇φ\\| at the equilibrium          |
    | 6p + 5 | dφ/dt at ξ                   | Φ·ω_rod                                    |
    | 6k     | last interval's lift gain    | G = D·\\|∇L\\|/\\|L0\\| (`include_lift_gain`) |

    D is the shorter rod's rest length (the model's displacement bound, 0.018
    for the default point); ω_rod = sqrt(λ_max(K)/m) the axial frequency of the
    unstrained rods (10.5 at E = m = 1); ∇φ and ∇L the gradients of φ at the
    point and of the static lift when the point moves from its static
    equilibrium ξ_eq (central differences); φ_eq is φ there. The scales are
    those of the registered (nominal) U∞ and E and stay fixed when U∞ or E are
    randomised per episode; ξ_eq and φ_eq follow the episode's U∞ and E.
    With these scales the observation is O(1) (measured over uncontrolled
    default episodes, 4 seeds): the equilibrium sits at dy = 0.24 and on the way
    into the limit cycle dy spans [-0.73, 0.83] (rms 0.39), vy ±0.3 (rms 0.14),
    φ - φ_eq [-0.67, 0.11] (rms 0.25), dφ/dt ±0.35 (rms 0.14), the lift gain
    over G [-0.82, 0.29] (rms 0.23; G = 0.0042). The x components stay below
    0.03: the point moves along its normal. (Φ = 0.36, ω_rod = 10.5.)

    Bounds: the displacement components lie in [-1, 1] for every state the
    model accepts; the others, and the lift gain, in ±`observation_limit`
    (default 10), and a state beyond those ends the episode (see Episode End),
    so every returned observation lies in the box. Gaussian noise of standard
    deviation `observation_noise` (in these scaled units, drawn from
    `self.np_random`) is added to the returned observation, which is then
    clipped to the box; termination and rewards use the noiseless state.

    ## Rewards

    Per control step:

    r = (L̄ - L0)/|L0| - w·⟨|F|²/F_max²⟩ [- penalty on termination]

    L̄ is the mean of the lift L(t) over the step's substeps, L0 the lift of the
    undeformed airfoil in steady flow (`FlutterModel.steady_lift`), ⟨·⟩ the
    mean over the points and substeps of the applied force (-c·v for damping).
    w (`control_cost_weight`) is 0 for damping (a damper is passive) and 1e-3
    for forcing: a static push does no work, yet is not free. At the default
    point the best full-scale static push (outward, against the load) raises
    the static lift by 2.3e-4 of L0, so at w = 1e-3 holding it costs about four
    times what it buys: lift must be earned from the dynamics. Lift gains are
    small: the equilibrium's static lift is 3.0e-4 below L0 and uncontrolled
    flutter costs more (about -6e-4 over a default episode, -9e-4 on the limit
    cycle), so consider normalising rewards for training (e.g. SB3's
    `VecNormalize`).

    `info` (every step and at reset): `lift` (L̄, the step's mean lift),
    `lift_gain` ((L̄ - L0)/|L0|), `steady_lift` (L0), `displacement` (ξ - ξ*,
    complex per point), `velocity` (v(t - Δt/2), complex), `phi`, `dphi_dt`
    (per point), `force` (the step's mean applied force, complex per point),
    `damping` (c per point; zeros for forcing), `actuator_power` (⟨F·v⟩ per
    point over the step, v at the time centre: < 0 where the actuator absorbs
    energy, always for damping), `reward_lift`, `reward_control`, `U_inf`, `E`,
    `time` (since the episode's start), `episode_mean_lift_gain` (the running
    time-mean of (L - L0)/|L0| over the episode so far: its value in the last
    step's info, whether the episode was terminated or truncated by the time
    limit, is the episode's mean lift gain; the env cannot see the TimeLimit
    wrapper, so it puts the running value in every step). On termination also
    `termination_reason` (one of "displacement_bound", "collapse",
    "non_finite", "observation_limit", "solver_error") and
    `termination_message` (the model's words).

    ## Starting State

    `start="perturbation"` (default): the paper's eqs. (19)–(22) with
    ξ(0) = ξ* + ξ̂, v(0) = 0, dφ/dt(0) = 0, and ξ̂ = (ξ_eq - ξ*) + s·r·n: the
    static equilibrium plus a kick along the inward normal, of size r = u·D with
    u uniform in `perturbation_range` (default (0.05, 0.2)) and a random sign
    s (r is capped at 0.9 of the room left to the displacement bound). The
    paper's own ξ̂ = 0 (release from the undeformed shape) is
    `reset(options={"perturbation": 0})`.

    `start="attractor"`: a state on the uncontrolled attractor at the episode's
    U∞ and E. Once per configuration and process the segment is run
    uncontrolled from the equilibrium plus 0.1·D along the normal for
    `attractor_transient` time units, then the state is stored at every control
    step over `attractor_window`; reset picks one at random. This costs
    (transient + window)/Δt model steps the first time (6400 at the defaults:
    seconds with the fast engine, minutes with the dense one); reset raises
    SimulationError when the uncontrolled run leaves the bound (no bounded
    attractor to start on).

    `U_inf_range` and `E_range` draw U∞ and E uniformly per episode;
    `randomization_levels=n` draws them from n equally spaced values instead
    (required with the attractor start, whose states are cached per value).
    Every new (U∞, E) costs one static-equilibrium solve, cached.

    `reset(options=...)` accepts `U_inf`, `E` (this episode's values), and
    `perturbation` (ξ̂ measured from ξ*, complex scalar or one per point) or
    `state` (a `ModelState` to start from).

    ## Episode End

    ### Termination
    When a substep would take a point farther than D from ξ* (the model's
    SimulationError), collapse a rod, turn the state non-finite, or put a scaled
    velocity, φ - φ_eq or dφ/dt beyond ±`observation_limit`. The step then
    ends at the last admissible substep (its observation is returned, L̄ is
    over the substeps done), `info["termination_reason"]` says why and the
    reward is reduced by `termination_penalty` (default 1, four times the
    magnitude of the return of a whole uncontrolled episode, about -0.24). Stepping a terminated
    episode without `reset()` raises `gymnasium.error.ResetNeeded`.

    ### Truncation
    Only by the registered time limit: `max_episode_steps=400` control steps
    (40 time units, about 25 flutter periods at the default point).

    ## Default operating point

    U∞ = `DEFAULT_U_INF` = 1 (E = m = ρ = 1, Δt = 0.01: the paper's setting
    for its Figs. 14, 16, 17), start "perturbation", chosen from the
    project's stability analysis (`flutter_env.analysis`,
    docs/paper_reproduction.md: no critical speed in [0.25, 10], the
    equilibrium is unstable at every U∞) and these uncontrolled runs from the
    equilibrium plus 0.1 D:

    - the equilibrium is an unstable focus at every U∞ tried, 0.25 to 3.5
      (growth rate 0.16 per time unit, period 2.1 at U∞ = 1);
    - at U∞ = 0.75 the motion along the normal settles on a limit cycle of
      -0.71 D to +0.77 D (period 1.53) by t ≈ 150 and stays there (t = 400);
    - at U∞ = 1 it settles on -0.78 D to +0.88 D (period 1.38) by t ≈ 70, but a
      slow secondary instability, a growing tangential (rod-axial) motion,
      builds up on the cycle and takes the point out of the bound at t ≈ 220;
    - at U∞ = 1.1 the same happens by t ≈ 100; at 1.25 and 1.5 the oscillation
      grows through the bound (t ≈ 38 and 18); at 3 and 3.5 a release from ξ*
      (the paper's ξ̂ = 0) reaches it within 3 time units.

    So the paper's U∞* ≈ 3.558 is not where this model's cycle is born. At
    U∞ = 1 an uncontrolled default episode (40 time units) starts near the
    equilibrium and grows to 90–94 % of the cycle's amplitude: the segment is
    on its way into the limit cycle, fast enough for a controller's effect to
    show within an episode and not ended by termination; `start="attractor"`
    starts on the cycle (sampled at t = 60–64, before the secondary growth
    matters). A higher U∞ ends uncontrolled episodes by termination; U∞ = 0.75
    has a cleaner cycle but needs about four times longer to reach it.

    ## Arguments

    | Parameter | Type | Default | Description |
    |---|---|---|---|
    | `control` | str | `"damping"` | `"damping"` (-c·v) or `"forcing"` (commanded force) |
    | `U_inf` | float | `DEFAULT_U_INF` (1.0) | free-stream speed U∞, in [1e-3, 1e3] (note 2) |
    | `E` | float | 1.0 | rod modulus E, in [1e-3, 1e3] |
    | `mass` | float | 1.0 | mass m of each moving point, in [1e-3, 1e3] |
    | `rho` | float | 1.0 | density ρ, in [1e-3, 1e3] |
    | `dt` | float | 0.01 | leapfrog step Δt, in [1e-6, the rods' stability limit) (note 3) |
    | `substeps` | int | 10 | leapfrog steps per control step (frame skip), control held; 1 to 10^6 (note 3) |
    | `moving_knots` | tuple of int | `(2,)` | spline knots that move (one action per point) |
    | `c_max` | float | 2.0 | largest damping c, in (0, 2m/Δt] (note 4); c/(2m) = 1 is 6× the default growth rate |
    | `F_max` | float or None | None | largest force per axis (forcing), the control cost's unit (note 1) |
    | `control_cost_weight` | float or None | None | w in [0, 1e3]; None: 0 for damping, 1e-3 for forcing |
    | `tangential` | bool | False | forcing only: a second action per point along the tangent |
    | `start` | str | `"perturbation"` | start rule, `"perturbation"` or `"attractor"` (see Starting State) |
    | `perturbation_range` | (float, float) | (0.05, 0.2) | kick size range, in units of D, within [0, 1) |
    | `attractor_transient` | float | 60.0 | uncontrolled run before the attractor is sampled (time units, >= 0) |
    | `attractor_window` | float | 4.0 | time span over which attractor states are stored (> 0; note 3) |
    | `pressure` | str | `"paper"` | pressure model of the point's load (`FlutterConfig.pressure`) |
    | `solver` | str or None | None | flow engine, `"dense"` or `"fast"`; None: `FlutterConfig`'s default |
    | `U_inf_range` | (float, float) or None | None | per-episode uniform draw of U∞ (ends within `U_inf`'s range) |
    | `E_range` | (float, float) or None | None | per-episode uniform draw of E; ends as `E` |
    | `randomization_levels` | int or None | None | draw U∞, E from this many (2-1000) equally spaced values |
    | `observation_noise` | float | 0.0 | std of Gaussian noise on the scaled observation, ≤ `observation_limit` |
    | `include_lift_gain` | bool | False | append the last control step's lift gain (over G) to the observation |
    | `observation_limit` | float | 10.0 | bound of the scaled velocity, φ, dφ/dt, lift gain; in (1, 1e6] |
    | `termination_penalty` | float | 1.0 | reward subtracted on termination, in [0, 1e6] |
    | `max_displacement` | float or None | None | D; None: the shorter rod's rest length; given: 1e-6 to 1 chord |
    | `model_options` | dict or None | None | further `FlutterConfig` fields (e.g. `airfoil`, `half_width`, `normal`) |
    | `render_mode` | str or None | None | `"rgb_array"` or `"human"` |
    | `render_magnification` | float | 20.0 | factor on the segment's displacement in frames, in (0, 1e4] |
    | `render_width`, `render_height` | int | 800, 450 | frame size in pixels, 64 to 4096 |

    Every argument is checked when the env is made: a value of the wrong type or
    outside its range raises ValueError naming the argument, its value and the
    range (`ARGUMENT_RANGES` and `FlutterConfig`'s `PHYSICAL_RANGES` hold them).

    Note 1: `F_max=None` takes the magnitude of the static aerodynamic load on
    the point at the nominal equilibrium (= the rods' restoring force there;
    0.0129 at the default point): full scale can hold the point against the
    flow, or double the load. A given F_max must lie within 1e-3 to 1e3 times
    this load (`F_MAX_RANGE`): smaller, the control cost's unit F_max² underflows;
    larger, a full push is 1000 times the flow's own load on the point.

    Note 2: the model is in the paper's non-dimensional units (U∞ = E = m = ρ = 1
    at its setting); U∞, E, m and ρ are accepted within six decades around them
    (1e-3 to 1e3). Beyond that the squared quantities (ρU∞², the reward's L0 ∝ ρU∞²,
    E/ℓ) under- or overflow, and no regime of the paper lies there.

    Note 3: no call does unbounded work. One `reset` or `step` takes at most
    `flutter_env._checks.MAX_STEPS_PER_CALL` = 10^6 leapfrog steps (about 10-20
    minutes with the fast engine): `substeps` ≤ 10^6, and the attractor run
    (`attractor_transient` + `attractor_window`)/Δt ≤ 10^6; Δt ≥ 1e-6, below
    which a time unit alone costs over 10^6 steps.

    Note 4: the damper acts at the leapfrog time centre, v ← v (1 - h)/(1 + h)
    with h = cΔt/(2m); for c > 2m/Δt (200 at the defaults) that factor is
    negative and the "damper" reverses the velocity every step, so c_max is
    capped there. (The rods' critical damping 2mω_rod is 21 at the defaults.)

    ## Version History

    * v0: Initial version (damping and forcing control, paper model, dense or fast engine).
      Kept, exactly, for the reproduction of the paper: its flutter is a convention of
      the quasi-steady model (docs/paper_reproduction.md). `AirfoilFlutter-v1` is another
      model (the typical section on the unsteady flow), not a fix of this one; Gymnasium
      calls v0 "out of date" whenever a newer version of the id is registered, which is
      its rule for ids, not a defect of v0.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 10}

    def __init__(
        self,
        control: str = "damping",
        U_inf: float = DEFAULT_U_INF,
        E: float = 1.0,
        mass: float = 1.0,
        rho: float = 1.0,
        dt: float = 0.01,
        substeps: int = DEFAULT_SUBSTEPS,
        moving_knots: tuple = (2,),
        c_max: float = DEFAULT_C_MAX,
        F_max: float | None = None,
        control_cost_weight: float | None = None,
        tangential: bool = False,
        start: str = "perturbation",
        perturbation_range: tuple = (0.05, 0.2),
        attractor_transient: float = 60.0,
        attractor_window: float = 4.0,
        pressure: str = "paper",
        solver: str | None = None,
        U_inf_range: tuple | None = None,
        E_range: tuple | None = None,
        randomization_levels: int | None = None,
        observation_noise: float = 0.0,
        include_lift_gain: bool = False,
        observation_limit: float = 10.0,
        termination_penalty: float = DEFAULT_TERMINATION_PENALTY,
        max_displacement: float | None = None,
        model_options: dict | None = None,
        render_mode: str | None = None,
        render_magnification: float = 20.0,
        render_width: int = 800,
        render_height: int = 450,
    ):
        self.control = choice("control", control, ctl.CONTROL_MODES)
        U_inf = _physical("U_inf", U_inf)
        E = _physical("E", E)
        mass = _physical("mass", mass)
        rho = _physical("rho", rho)
        dt = _real("dt", dt, low=DT_MIN, why="smaller steps make any run unboundedly long")
        self.substeps = _integer("substeps", substeps, 1, MAX_STEPS_PER_CALL)
        if isinstance(moving_knots, (str, bytes)) or not hasattr(moving_knots, "__iter__"):
            raise ValueError(f"moving_knots must be a tuple of knot indices, got {moving_knots!r}")
        moving_knots = tuple(moving_knots)
        # c ≤ 2m/Δt: the time-centred damper's factor (1 - cΔt/2m)/(1 + cΔt/2m) on v stays >= 0 (beyond, it
        # flips the velocity's sign every step instead of damping it)
        self.c_max = _real(
            "c_max",
            c_max,
            low=0.0,
            high=2.0 * mass / dt,
            low_open=True,
            why="at most 2·mass/dt, beyond which the time-centred damper reverses the velocity every step",
        )
        self._F_max_arg = None if F_max is None else _real("F_max", F_max, positive=True)
        if control_cost_weight is None:
            control_cost_weight = 0.0 if self.control == "damping" else DEFAULT_CONTROL_COST_WEIGHT
        self.control_cost_weight = _real(
            "control_cost_weight", control_cost_weight, low=0.0, high=ARGUMENT_RANGES["control_cost_weight"][1]
        )
        self.tangential = flag("tangential", tangential)
        if self.tangential and self.control != "forcing":
            raise ValueError("tangential=True needs control='forcing' (a damper acts along the velocity)")
        self.start = choice("start", start, ctl.START_RULES)
        self.perturbation_range = interval(
            "perturbation_range", perturbation_range, lambda n, v: _real(n, v, low=0.0, high=1.0, high_open=True)
        )
        if self.perturbation_range is None:
            raise ValueError("perturbation_range must be a pair (low, high) within [0, 1), got None")
        self.attractor_transient = _real("attractor_transient", attractor_transient, nonnegative=True)
        self.attractor_window = _real("attractor_window", attractor_window, positive=True)
        # the attractor run is one call: (transient + window)/dt steps, bounded like any call
        step_count("attractor_transient + attractor_window", self.attractor_transient + self.attractor_window, dt)
        pressure = choice("pressure", pressure, PRESSURE_MODELS)
        if solver is not None:
            solver = choice("solver", solver, SOLVERS)
        self.U_inf_range = interval("U_inf_range", U_inf_range, lambda n, v: _physical("U_inf", v, n))
        self.E_range = interval("E_range", E_range, lambda n, v: _physical("E", v, n))
        if randomization_levels is not None:
            randomization_levels = _integer(
                "randomization_levels", randomization_levels, *ARGUMENT_RANGES["randomization_levels"]
            )
        self.randomization_levels = randomization_levels
        if (
            self.start == "attractor"
            and (self.U_inf_range is not None or self.E_range is not None)
            and randomization_levels is None
        ):
            raise ValueError(
                "randomization_levels must be given with start='attractor' and U_inf_range or E_range: the"
                " attractor is computed and cached per (U_inf, E), which needs a finite set of values"
            )
        self.include_lift_gain = flag("include_lift_gain", include_lift_gain)
        lo, hi = ARGUMENT_RANGES["observation_limit"]
        self.observation_limit = _real("observation_limit", observation_limit, low=lo, high=hi, low_open=True)
        self.observation_noise = _real(
            "observation_noise",
            observation_noise,
            low=0.0,
            high=self.observation_limit,
            why="at most observation_limit",
        )
        self.termination_penalty = _real(
            "termination_penalty", termination_penalty, low=0.0, high=ARGUMENT_RANGES["termination_penalty"][1]
        )
        if max_displacement is not None:
            max_displacement = _real("max_displacement", max_displacement, positive=True)
        if model_options is None:
            model_options = {}
        if not isinstance(model_options, dict):
            raise ValueError(f"model_options must be a dict of FlutterConfig fields, got {model_options!r}")
        fields = dict(
            U_inf=U_inf,
            E=E,
            mass=mass,
            rho=rho,
            dt=dt,
            moving_knots=moving_knots,
            pressure=pressure,
            max_displacement=max_displacement,
        )
        clash = sorted(set(fields) & set(model_options))
        if clash or "solver" in model_options:
            raise ValueError(f"model_options repeats arguments of the env itself: {clash or ['solver']}")
        fields.update(model_options)
        if solver is not None:
            fields["solver"] = solver
        try:
            self.config = FlutterConfig(**fields)
        except TypeError as exc:
            raise ValueError(f"model_options: {exc}") from None
        # the ends of the randomisation ranges must be valid configurations too
        for name, rng_ in (("U_inf_range", self.U_inf_range), ("E_range", self.E_range)):
            if rng_ is not None:
                for v in rng_:
                    try:
                        self.config.replace(**{name[:-6]: v})
                    except ValueError as exc:
                        raise ValueError(f"{name}: {exc}") from None

        self.render_mode = render_mode
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        lo, hi = ARGUMENT_RANGES["render_magnification"]
        self.render_magnification = _real("render_magnification", render_magnification, low=lo, high=hi, low_open=True)
        self.render_width = _integer("render_width", render_width, *ARGUMENT_RANGES["render_size"])
        self.render_height = _integer("render_height", render_height, *ARGUMENT_RANGES["render_size"])
        self.render_shape = (self.render_height, self.render_width, 3)

        control_interval = self.substeps * self.config.dt
        self.control_interval = control_interval
        self.metadata = {**type(self).metadata, "render_fps": 1.0 / control_interval}

        # nominal operating point: the scales, F_max and the spaces
        self.nominal = ctl.operating_point(self.config)
        self.scales = ctl.ObservationScales.from_operating_point(self.nominal)
        k = self.config.n_points
        self.n_points = k
        F_load = float(np.max(self.nominal.aero_load))
        if self._F_max_arg is None:
            if not F_load > 0.0:
                raise ValueError(
                    "F_max=None takes the static aerodynamic load on the point, which is 0 here: give F_max"
                )
            self.F_max = F_load
        else:
            lo, hi = (f * F_load for f in F_MAX_RANGE)
            self.F_max = _real(
                "F_max",
                self._F_max_arg,
                low=lo,
                high=hi,
                why=f"{F_MAX_RANGE[0]:g} to {F_MAX_RANGE[1]:g} times the static aerodynamic load {F_load:.4g}",
            )
        n_act = 2 * k if self.tangential else k
        self.action_space = spaces.Box(-1.0, 1.0, shape=(n_act,), dtype=np.float32)
        low, high = ctl.observation_bounds(k, self.observation_limit, self.include_lift_gain)
        self.observation_space = spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
        self._obs_low, self._obs_high = low, high

        self._models: dict[tuple, FlutterModel] = {}
        self.model: FlutterModel | None = None
        self.op: ctl.OperatingPoint | None = None
        self._needs_reset = True
        self._terminated = False
        self._renderer = None
        self._clear_episode()

    # -- episode bookkeeping ----------------------------------------------------

    def _clear_episode(self):
        self._t0 = 0.0
        self._lift_sum = 0.0
        self._lift_count = 0
        self._last_gain = 0.0
        self._hist_t: list[float] = []
        self._hist_phi: list[np.ndarray] = []
        self._hist_lift: list[float] = []
        self._last_force = np.zeros(self.n_points, dtype=complex)

    def _draw_parameter(self, value, interval):
        if interval is None:
            return value
        lo, hi = interval
        if self.randomization_levels is None:
            return float(self.np_random.uniform(lo, hi))
        levels = np.linspace(lo, hi, self.randomization_levels)
        return float(levels[self.np_random.integers(levels.size)])

    def _model_for(self, config: FlutterConfig) -> FlutterModel:
        key = ctl.config_key(config)
        model = self._models.get(key)
        if model is None:
            model = FlutterModel(config)
            if self.randomization_levels is None and (self.U_inf_range or self.E_range):
                self._models.clear()  # continuous draws: keep only the current model
            self._models[key] = model
        return model

    # -- Gymnasium API ------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = {} if options is None else dict(options)
        unknown = sorted(set(options) - set(_OPTION_KEYS))
        if unknown:
            raise ValueError(f"reset options {unknown} are not known; known: {_OPTION_KEYS}")
        if "perturbation" in options and "state" in options:
            raise ValueError("reset options 'perturbation' and 'state' exclude each other")
        U = self._draw_parameter(self.config.U_inf, self.U_inf_range)
        E = self._draw_parameter(self.config.E, self.E_range)
        if "U_inf" in options:
            U = _physical("U_inf", options["U_inf"], "options['U_inf']")
        if "E" in options:
            E = _physical("E", options["E"], "options['E']")
        config = self.config if (U, E) == (self.config.U_inf, self.config.E) else self.config.replace(U_inf=U, E=E)
        self.model = self._model_for(config)
        self.op = ctl.operating_point(config)
        sc = self.scales
        self._admissible_args = (self.observation_limit, sc.velocity, sc.phi, sc.dphi_dt, self.op.phi_eq)
        if "state" in options:
            st = options["state"]
            if not isinstance(st, ModelState):
                raise ValueError(f"options['state'] must be a flutter_env.models.ModelState, got {type(st).__name__}")
            self.model.set_state(st)
        elif "perturbation" in options:
            self.model.reset(options["perturbation"])
        elif self.start == "perturbation":
            self.model.reset(ctl.perturbation_start(self.op, self.np_random, self.perturbation_range))
        else:
            states = ctl.attractor_states(
                config,
                record_every=self.substeps,
                transient=self.attractor_transient,
                window=self.attractor_window,
            )
            st = states[int(self.np_random.integers(len(states)))]
            why = ctl.admissibility(st, self.op, self.scales, self.observation_limit)
            if why is not None:
                raise SimulationError(f"start='attractor': a state on the attractor is not admissible ({why})")
            self.model.set_state(st)
        why = ctl.admissibility(self.model.state, self.op, self.scales, self.observation_limit)
        if why is not None:
            raise ValueError(f"the start state is not admissible: {why}")
        self._clear_episode()
        st = self.model.state
        self._t0 = st.t
        self._needs_reset = False
        self._terminated = False
        self._last_gain = ctl.lift_gain(st.lift, self.op.steady_lift)
        self._record(st, st.lift)
        zeros = np.zeros(self.n_points)
        info = self._info(st, st.lift, self._last_gain, np.zeros(self.n_points, dtype=complex), zeros, zeros)
        info["episode_mean_lift_gain"] = 0.0
        if self.render_mode == "human":
            self.render()
        return self._observation(st), info

    def step(self, action):
        if self._needs_reset:
            if self._terminated:
                raise ResetNeeded("the episode has terminated: call reset() before step()")
            raise ResetNeeded("call reset() before step()")
        a = self._check_action(action)
        model, op = self.model, self.op
        if self.control == "damping":
            damping = ctl.damping_from_action(a, self.c_max)
            force = None
        else:
            damping = None
            force = ctl.force_from_action(a, self.F_max, op, self.tangential)
        c = np.zeros(self.n_points) if damping is None else damping

        start = model.state
        limit, scales = self.observation_limit, self.scales
        reason = message = None
        with np.errstate(all="ignore"):
            # every substep in one compiled call (model.advance), ending at the last admissible one
            res = model.advance(self.substeps, damping=damping, force=force, admissible=self._admissible_args)
        if res.status != "ok":
            if res.reason == "admissible":
                new = res.failed_state
                why = ctl.admissibility(new, op, scales, limit) or (
                    f"observation_limit: a scaled quantity is at the limit ±{limit:g} at t = {new.t:.6g}"
                )
                reason, message = why.split(":", 1)[0], why
            else:
                reason, message = res.reason, res.message
        lifts = res.lift
        v_halves = [start.v_half, *res.v_half]
        n_done = len(lifts)
        st = model.state
        terminated = reason is not None
        mean_lift = float(np.mean(lifts)) if n_done else float(st.lift)
        gain = ctl.lift_gain(mean_lift, op.steady_lift)
        if n_done:
            # the applied force and the velocity at each substep's time centre t_n (v(0) at n = 0)
            vh = np.array(v_halves)
            v_centre = 0.5 * (vh[:-1] + vh[1:])
            if start.n == 0:
                v_centre[0] = vh[0]
            applied = -c * v_centre if force is None else np.broadcast_to(force, v_centre.shape)
            mean_force = applied.mean(axis=0)
            mean_power = (np.conj(applied) * v_centre).real.mean(axis=0)
            cost = float((applied.real**2 + applied.imag**2).mean()) / self.F_max**2
        else:
            mean_force = np.zeros(self.n_points, dtype=complex)
            mean_power = np.zeros(self.n_points)
            cost = 0.0
        reward = ctl.step_reward(gain, cost, self.control_cost_weight, terminated, self.termination_penalty)
        self._lift_sum += float(np.sum(lifts))
        self._lift_count += n_done
        self._last_gain = gain
        self._last_force = mean_force
        self._record(st, mean_lift)

        info = self._info(st, mean_lift, gain, mean_force, mean_power, c)
        info["reward_lift"] = gain
        info["reward_control"] = -self.control_cost_weight * cost
        info["episode_mean_lift_gain"] = self._episode_mean_gain()
        if terminated:
            info["termination_reason"] = reason
            info["termination_message"] = message
            self._terminated = True
            self._needs_reset = True
        if self.render_mode == "human":
            self.render()
        return self._observation(st), reward, terminated, False, info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "render() called without a render_mode; make the env with render_mode='rgb_array' or 'human'"
            )
            return None
        if self.model is None:
            raise ResetNeeded("call reset() before render()")
        if self._renderer is None:
            self._renderer = FrameRenderer(
                self.render_width,
                self.render_height,
                human=self.render_mode == "human",
                fps=self.metadata["render_fps"],
            )
        frame = self._frame()
        if self.render_mode == "rgb_array":
            return self._renderer.rgb(frame)
        self._renderer.show(frame)
        return None

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # -- helpers ------------------------------------------------------------------

    def _check_action(self, action) -> np.ndarray:
        return ctl.check_action(action, self.action_space.shape)

    def _observation(self, st: ModelState) -> np.ndarray:
        gain = self._last_gain if self.include_lift_gain else None
        obs = ctl.observation_vector(st, self.op, self.scales, gain)
        if self.include_lift_gain:
            obs[-1] = np.clip(obs[-1], -self.observation_limit, self.observation_limit)
        if self.observation_noise > 0:
            obs = obs + self.observation_noise * self.np_random.standard_normal(obs.shape)
            obs = np.clip(obs, self._obs_low, self._obs_high)
        return obs.astype(np.float32)

    def _episode_mean_gain(self) -> float:
        if self._lift_count == 0:
            return 0.0
        return ctl.lift_gain(self._lift_sum / self._lift_count, self.op.steady_lift)

    def _info(self, st, lift, gain, force, power, damping) -> dict:
        return {
            "lift": float(lift),
            "lift_gain": float(gain),
            "steady_lift": float(self.op.steady_lift),
            "displacement": st.xi - self.op.xi_star,
            "velocity": st.v_half.copy(),
            "phi": st.phi_points.copy(),
            "dphi_dt": st.dphi_dt_points.copy(),
            "force": np.asarray(force, dtype=complex).copy(),
            "damping": np.asarray(damping, dtype=float).copy(),
            "actuator_power": np.asarray(power, dtype=float).copy(),
            "U_inf": float(self.model.config.U_inf),
            "E": float(self.model.config.E),
            "time": float(st.t - self._t0),
        }

    def _record(self, st, lift):
        if self.render_mode is None:
            return
        self._hist_t.append(st.t - self._t0)
        self._hist_phi.append(st.phi_points.copy())
        self._hist_lift.append(float(lift))

    def _frame(self):
        model, st = self.model, self.model.state
        magnified = self.op.xi_star + self.render_magnification * (st.xi - self.op.xi_star)
        return Frame(
            base_nodes=model.base_nodes,
            nodes=model.nodes_for(magnified),
            moving=model.moving,
            cp=pressure_coefficient(st.gamma, self._frame_dphi_dt(model, st), model.config.U_inf),
            force=self._last_force,
            force_scale=self.F_max if self.control == "forcing" else self.c_max * float(np.max(self.scales.velocity)),
            magnification=self.render_magnification,
            time=st.t - self._t0,
            U_inf=model.config.U_inf,
            control=self.control,
            t_history=np.asarray(self._hist_t),
            phi_history=np.asarray(self._hist_phi).reshape(-1, self.n_points),
            phi_eq=self.op.phi_eq,
            lift_history=np.asarray(self._hist_lift),
            steady_lift=self.op.steady_lift,
        )

    def _frame_dphi_dt(self, model, st):
        """dφ/dt at the nodes for a frame's Cp: the model's own when it kept the
        node potentials, else the difference of φ since the last frame (the
        compiled stepper keeps only what the lift needs)."""
        if st.dphi_dt_nodes is not None:
            return st.dphi_dt_nodes
        nodes = model.nodes_for(st.xi)
        phi = model.engine.potentials(nodes, st.gamma)
        last = getattr(self, "_last_frame_phi", None)
        self._last_frame_phi = (st.t, phi)
        if last is None or st.t <= last[0]:
            return None
        return (phi - last[1]) / (st.t - last[0])

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_renderer"] = None  # matplotlib figures do not pickle; a new one is made on demand
        return state
