"""Analysis of the flutter models (paper §6): linear stability of the one-step map and
the critical speed (either model family), limit-cycle detection, bifurcation sweeps and
the executor that runs them; the typical section's flutter and limit cycles with any
aerodynamic model (the facades of :mod:`.section` over :mod:`flutter_env.theory` and the
panel method on the springs, :mod:`.panel_section`); the panel method's measured loads
(:mod:`.panel_loads`; in gusts :mod:`.gust_loads`); paired statistics.

The classical references (Theodorsen, Jones, Wagner) live in :mod:`flutter_env.theory`
and are re-exported here under their old names."""

from ..theory.jones import JonesStateSpace, jones_circulation_function, jones_eigenvalues, jones_state_space
from ..theory.section_lco import (
    HarmonicBalanceLCO,
    LCOResult,
    LCOSweep,
    describing_function,
    harmonic_balance_lco,
    jones_flutter_speed,
    lco_sweep,
    section_lco,
)
from ..theory.theodorsen import (
    FlutterResult,
    aerodynamic_matrix,
    flutter_determinant,
    theodorsen_function,
    theodorsen_loads,
)
from ..theory.wagner import jones_wagner_function, wagner_function
from .diagnostics import ReferenceGaugeEngine, gauge_constant, reference_gauge
from .gust_loads import SearsRun, SectionGustRun, kussner_lift, sears_run, section_gust_run
from .lco import (
    OscillationAnalysis,
    analyse_oscillation,
    analyse_trajectory,
    dominant_direction,
    dominant_period,
    envelope,
    lco_amplitude,
    principal_component,
    signal_of,
)
from .linear import (
    CriticalSpeed,
    LinearModes,
    critical_speed,
    growth_rate_curve,
    linear_modes,
    mode_initial_state,
    one_step_map,
    state_at,
    step_jacobian,
)
from .panel_loads import MeasuredCirculation, harmonic_run, wagner_lift
from .panel_section import (
    GrowthRate,
    PanelFlutterResult,
    PanelLCOResult,
    panel_circulation,
    panel_flutter_speed,
    panel_section_lco,
    pk_with_circulation,
    section_growth_rate,
)
from .parallel import map_points
from .section import flutter_speed, typical_section_flutter, typical_section_lco
from .stats import mean_ci95, paired_ci95
from .sweep import SweepPoint, SweepResult, bifurcation_sweep, run_point

__all__ = [
    "CriticalSpeed",
    "FlutterResult",
    "GrowthRate",
    "HarmonicBalanceLCO",
    "JonesStateSpace",
    "LCOResult",
    "LCOSweep",
    "LinearModes",
    "MeasuredCirculation",
    "OscillationAnalysis",
    "PanelFlutterResult",
    "PanelLCOResult",
    "ReferenceGaugeEngine",
    "SearsRun",
    "SectionGustRun",
    "SweepPoint",
    "SweepResult",
    "# the unsteady panel model on the typical section, and its validation",
    "# typical section",
    "aerodynamic_matrix",
    "analyse_oscillation",
    "analyse_trajectory",
    "bifurcation_sweep",
    "critical_speed",
    "describing_function",
    "dominant_direction",
    "dominant_period",
    "envelope",
    "flutter_determinant",
    "flutter_speed",
    "gauge_constant",
    "growth_rate_curve",
    "harmonic_balance_lco",
    "harmonic_run",
    "jones_circulation_function",
    "jones_eigenvalues",
    "jones_flutter_speed",
    "jones_state_space",
    "jones_wagner_function",
    "kussner_lift",
    "lco_amplitude",
    "lco_sweep",
    "linear_modes",
    "map_points",
    "mean_ci95",
    "mode_initial_state",
    "one_step_map",
    "paired_ci95",
    "panel_circulation",
    "panel_flutter_speed",
    "panel_section_lco",
    "pk_with_circulation",
    "principal_component",
    "reference_gauge",
    "run_point",
    "sears_run",
    "section_growth_rate",
    "section_gust_run",
    "section_lco",
    "signal_of",
    "state_at",
    "step_jacobian",
    "theodorsen_function",
    "theodorsen_loads",
    "typical_section_flutter",
    "typical_section_lco",
    "wagner_function",
    "wagner_lift",
]
