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

from ..._checks import real_number
from ..._status import STATUS_BOUND, STATUS_COLLAPSE, STATUS_NON_FINITE, STATUS_PITCH
from ...models import FlutterConfig
from ...structure.actuator import TrailingEdgeSegment, segment_airfoil
from ...structure.section import SectionParameters

__all__ = [
    "DEFAULT_U_RATIO",
    "V1_FLUTTER_SPEED",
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
STATUS_REASON = {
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
