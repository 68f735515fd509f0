"""The configuration of ``AirfoilFlutter-v1`` and ``AirfoilFlutterForcing-v1``: a NACA 0012
typical section (chord 2, so b = 1) on plunge and pitch springs with Lee, Price & Wong's
structural parameters and a hardening cubic pitch spring, in the unsteady panel flow, above
its flutter speed, with the paper's elastic segment as a morphing trailing edge over
x/c = 0.85-1 of both surfaces (:mod:`flutter_env.structure.actuator`); the defaults and
:func:`v1_config`. docs/section_flutter.md has the design and the measured numbers
(``scripts/v1_design.py``).
"""

from __future__ import annotations

import math

from ..._checks import integer, real_number
from ..._status import STATUS_BOUND, STATUS_COLLAPSE, STATUS_NON_FINITE, STATUS_PITCH, STATUS_TRANSPIRATION
from ...models import FlutterConfig
from ...structure.actuator import TrailingEdgeSegment, segment_airfoil
from ...structure.section import SectionParameters

__all__ = [
    "ARGUMENT_RANGES",
    "DEFAULT_U_RATIO",
    "V1_FLUTTER_SPEED",
    "check_arguments",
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
    "transpiration_range",
)
STATUS_REASON = {
    STATUS_TRANSPIRATION: "transpiration_range",
    STATUS_NON_FINITE: "non_finite",
    STATUS_BOUND: "displacement_bound",
    STATUS_COLLAPSE: "collapse",
    STATUS_PITCH: "pitch_limit",
}
# the per-environment arrays of an UnsteadyRun that make up its state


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
    beta_alpha = real_number("beta_alpha", beta_alpha, low=-1e6, high=1e6)
    alpha0 = real_number("alpha0", alpha0, low=-0.5, high=0.5)
    n_panels = integer("n_panels", n_panels, low=6, high=MAX_N_PANELS)
    af, moving = segment_airfoil("0012", chord=2.0, n_panels=n_panels, segment=segment)
    seg = segment if segment is not None else TrailingEdgeSegment()
    section = model_options.pop("section", None)
    if section is None:
        section = SectionParameters.lee_price_wong(beta_alpha=beta_alpha, alpha0=alpha0)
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


#: The most panels of a v1 contour's cosine spacing (the compiled path factors (n+1)² matrices).
MAX_N_PANELS = 400

#: The accepted (low, high) of the v1 envs' numeric arguments, and why (measured where the
#: reason is a measurement; docs/section_flutter.md).
ARGUMENT_RANGES = {
    "U_ratio": (
        0.3,
        1.5,
        "outside it the observation box, scaled by the nominal cycle at 1.1, does not hold the uncontrolled"
        " motion (measured: |obs| up to 18.9 at 0.1, 19 on the cycle at 2.0; 8.2 at 1.4)",
    ),
    "beta_alpha": (10.0, 1e3, "below 10 the uncontrolled cycle exceeds ±9° at U/U_F = 1.1 (±12° at β = 5)"),
    "alpha0": (-0.1745, 0.1745, "±10°: the inviscid, attached-flow loads"),
    "substeps": (1, 10_000, "a step of at most 10^4 substeps"),
    "dt": (
        0.01,
        0.1,
        "U∞Δt ≤ 0.1 b, the body wake's slot; at least 0.01 so that the reference cycle (about 830 time"
        " units) stays below 10^5 steps",
    ),
    "n_panels": (
        60,
        MAX_N_PANELS,
        "an even count: below 60 the segment's uniform patch is over half the contour and the compiled"
        " path's low-rank update does not apply",
    ),
    "point_mass": (1e-3, 1e3, ""),
    "rod_E": (1e-3, 1e3, ""),
    "pretension": (
        0.0,
        1e3,
        "> 0: straight rods without tension hold no stiffness against a normal displacement (measured:"
        " with 0 the static branch folds at 12 % of the aerodynamic load)",
    ),
    "segment_damping": (0.0, 1e3, ""),
    "c_max": (0.0, 1e3, "> 0"),
    "F_max": (1e-4, 10.0, ""),
    "amplitude_penalty": (0.0, 1e3, ""),
    "control_cost_weight": (0.0, 1e3, ""),
    "termination_penalty": (0.0, 1e6, ""),
    "pitch_limit": (0.0, 0.5, "> 0, at most the model's range |α - α0| ≤ 0.5 rad"),
    "action_rate_limit": (0.0, 2.0, "> 0"),
    "action_delay": (0, 100, ""),
    "observation_limit": (1.0, 1e6, "> 1"),
}

#: model_options the v1 envs set themselves, or need as they are, and why.
FIXED_MODEL_OPTIONS = {
    "aero": "the v1 envs are the unsteady model",
    "structure": "the v1 envs are the typical section",
    "airfoil": "the airfoil is meshed for the segment (n_panels, segment)",
    "moving_nodes": "the moving points are the segment's",
    "half_width": "the rods' panels are the segment's (segment=TrailingEdgeSegment(...))",
    "U_inf": "the v1 envs are in units with U∞ = 1 (q∞c = 1 in the reward); the speed is U_ratio",
    "U_star": "the speed is U_ratio (U/U_F)",
    "dt": "an argument of the env",
    "E": "the env's rod_E",
    "mass": "the env's point_mass",
    "pretension": "an argument of the env",
    "solver": "the v1 envs run on the compiled path (solver='fast')",
    "wake": "the v1 envs run on the body-frame wake (the compiled path's)",
}


def _ranged(name, value, kind=real_number, open_low=False):
    low, high, why = ARGUMENT_RANGES[name]
    if kind is integer:
        return integer(name, value, low=low, high=high, why=why)
    return real_number(name, value, low=low, high=high, low_open=open_low, why=why)


def check_arguments(**args) -> dict:
    """The v1 envs' arguments, checked before any work (type first, no coercion; then the
    range of :data:`ARGUMENT_RANGES`): the values to use, or ValueError naming the argument."""
    out = dict(args)
    for name in ("U_ratio", "beta_alpha", "alpha0", "dt", "point_mass", "rod_E", "F_max", "segment_damping"):
        out[name] = _ranged(name, args[name])
    for name in ("amplitude_penalty", "control_cost_weight", "termination_penalty"):
        out[name] = _ranged(name, args[name])
    for name in ("pretension", "c_max", "pitch_limit", "observation_limit"):
        out[name] = _ranged(name, args[name], open_low=True)
    for name in ("substeps", "n_panels", "action_delay"):
        out[name] = _ranged(name, args[name], kind=integer)
    if out["n_panels"] % 2:
        raise ValueError(
            f"n_panels must be an even integer (each surface gets n_panels/2 panels), got {args['n_panels']!r}"
        )
    if args["action_rate_limit"] is not None:
        out["action_rate_limit"] = _ranged("action_rate_limit", args["action_rate_limit"], open_low=True)
    if args["segment"] is not None and not isinstance(args["segment"], TrailingEdgeSegment):
        raise ValueError(f"segment must be a TrailingEdgeSegment, got {args['segment']!r}")
    opts = args["model_options"]
    if opts is not None:
        if not isinstance(opts, dict):
            raise ValueError(f"model_options must be a dict of FlutterConfig fields, got {opts!r}")
        fixed = sorted(set(opts) & set(FIXED_MODEL_OPTIONS))
        if fixed:
            raise ValueError(f"model_options {fixed!r} cannot be set: {FIXED_MODEL_OPTIONS[fixed[0]]}")
    return out
