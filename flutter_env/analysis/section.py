"""The typical section's flutter and limit cycles, whichever aerodynamic model: the
facades that pick Theodorsen's or Jones's classical theory (:mod:`flutter_env.theory`)
or the unsteady panel method on the springs (:mod:`.panel_section`)."""

from __future__ import annotations

from ..structure.section import SectionParameters
from ..theory.section_lco import LCOResult, check_U_ratio, section_lco
from ..theory.theodorsen import METHODS, FlutterResult
from ..theory.theodorsen import flutter_speed as theory_flutter_speed
from .panel_section import panel_flutter_speed, panel_section_lco

__all__ = ["flutter_speed", "typical_section_flutter", "typical_section_lco"]

UNSTEADY_MESSAGE = (
    "flutter_speed(params, aero='unsteady') runs the unsteady panel model at its default resolution and takes no "
    "method, speeds, speed_max or circulation; for options use typical_section_flutter(..., aero='unsteady', "
    "**options) or flutter_env.analysis.panel_section.panel_flutter_speed"
)


def _pk_keywords(method, speeds, speed_max, circulation) -> bool:
    """Whether any keyword of the classical methods is given (the panel model takes none)."""
    return method not in (None, "growth") or speeds is not None or speed_max is not None or circulation is not None


def flutter_speed(
    params: SectionParameters,
    aero: str = "theodorsen",
    *,
    method: str | None = None,
    speeds=None,
    speed_max: float | None = None,
    n_speeds: int = 200,
    circulation=None,
) -> FlutterResult:
    """Flutter of the typical section ``params`` (its linear part: β_α, freeplay, α0 ignored).

    ``aero="theodorsen"`` or ``"jones"``: :func:`flutter_env.theory.theodorsen.flutter_speed`,
    with its keywords. ``aero="unsteady"``: the unsteady panel method coupled to the
    springs at its default resolution
    (:func:`~flutter_env.analysis.panel_section.panel_flutter_speed`, whose options
    :func:`typical_section_flutter` passes on); the other keywords do not apply to it.
    """
    if not isinstance(params, SectionParameters):
        raise TypeError(f"params must be a SectionParameters, got {type(params).__name__}")
    if aero == "unsteady":
        if _pk_keywords(method, speeds, speed_max, circulation):
            raise ValueError(UNSTEADY_MESSAGE)
        return panel_flutter_speed(params)
    if aero not in METHODS:
        raise ValueError(f"aero must be one of {(*METHODS, 'unsteady')}, got {aero!r}")
    return theory_flutter_speed(
        params, aero, method=method, speeds=speeds, speed_max=speed_max, n_speeds=n_speeds, circulation=circulation
    )


def typical_section_flutter(
    a: float,
    x_alpha: float,
    r_alpha2: float,
    sigma: float,
    mu: float,
    aero: str = "theodorsen",
    *,
    method: str | None = None,
    zeta_h: float = 0.0,
    zeta_alpha: float = 0.0,
    speeds=None,
    speed_max: float | None = None,
    n_speeds: int = 200,
    circulation=None,
    **options,
):
    """Flutter speed U_F/(b ω_α) and frequency ω_F/ω_α of the typical section.

    The parameters are those of :class:`~flutter_env.structure.section.SectionParameters`
    (checked there: −1 < a < 1, |x_α| ≤ 2, x_α² < r_α² ≤ 4, σ ∈ [1e-3, 100],
    μ ∈ [1e-2, 1e10], ζ_h, ζ_α ∈ [0, 10]); the rest as in
    :func:`~flutter_env.theory.theodorsen.flutter_speed`, which this calls, for
    "theodorsen" and "jones" (a FlutterResult; speeds and ``speed_max`` in
    [1e-3, 1e6] U/(b ω_α), ``n_speeds`` in [2, 10⁴]). ``aero="unsteady"``: the unsteady
    panel method on the springs, U_F from the zero crossing of time-simulation
    growth rates (:func:`~flutter_env.analysis.panel_section.panel_flutter_speed`,
    a PanelFlutterResult with the same ``speed`` and ``frequency``); ``options``
    go to it (thickness, n_panels, airfoil, dt, periods, wake, executor, ...,
    each checked there before any simulation). An unknown ``aero`` raises ValueError;
    an argument outside its range, a ValueError naming it, its value and the range.
    """
    params = SectionParameters(
        a=a, x_alpha=x_alpha, r_alpha2=r_alpha2, sigma=sigma, mu=mu, zeta_h=zeta_h, zeta_alpha=zeta_alpha
    )
    if aero == "unsteady":
        if _pk_keywords(method, speeds, speed_max, circulation):
            raise ValueError(
                "aero='unsteady' takes no method, speeds, speed_max or circulation (its U_F is the zero of "
                "time-simulation growth rates); its options go to panel_section.panel_flutter_speed"
            )
        return panel_flutter_speed(params, **options)
    if options:
        raise TypeError(f"options {sorted(options)} apply to aero='unsteady' only, not aero={aero!r}")
    return flutter_speed(
        params, aero, method=method, speeds=speeds, speed_max=speed_max, n_speeds=n_speeds, circulation=circulation
    )


def typical_section_lco(
    a: float,
    x_alpha: float,
    r_alpha2: float,
    sigma: float,
    mu: float,
    beta: float,
    U_ratio: float,
    aero: str = "jones",
    *,
    zeta_h: float = 0.0,
    zeta_alpha: float = 0.0,
    freeplay: float = 0.0,
    alpha0: float = 0.0,
    **options,
) -> LCOResult:
    """LCO of the typical section with pitch spring F = d + β d³ at U = U_ratio · U_F.

    The section parameters are those of :class:`SectionParameters` (``beta`` is
    β_α, |β_α| ≤ 1e6; freeplay in [0, 0.5] rad, |α0| ≤ π/2); ``U_ratio`` in [0.01, 10];
    U_F is each model's own linear flutter speed. Every argument is checked before
    any integration (the number of steps included: at most
    :data:`~flutter_env._checks.MAX_STEPS_PER_CALL`).

    * ``aero="jones"``: R. T. Jones's state-space section; ``options`` go to
      :func:`section_lco` (``initial_state``, ``tol``, ``max_time``, ``max_pitch``,
      ``harmonic_balance``); an LCOResult.
    * ``aero="unsteady"``: the unsteady panel method on the springs;
      ``options`` go to :func:`~flutter_env.analysis.panel_section.panel_section_lco`
      (``flutter_speed_value``, ``initial_state``, ``tol``, ``max_time``, thickness,
      resolution, wake); a PanelLCOResult with the same ``pitch_amplitude``,
      ``plunge_amplitude`` and ``frequency``.

    Any other ``aero`` raises ValueError.
    """
    if aero not in ("jones", "unsteady"):
        raise ValueError(f"aero must be 'jones' or 'unsteady' for LCO analysis, got {aero!r}")
    U_ratio = check_U_ratio("U_ratio", U_ratio)
    params = SectionParameters(
        a=a,
        x_alpha=x_alpha,
        r_alpha2=r_alpha2,
        sigma=sigma,
        mu=mu,
        zeta_h=zeta_h,
        zeta_alpha=zeta_alpha,
        beta_alpha=beta,
        freeplay=freeplay,
        alpha0=alpha0,
    )
    if aero == "unsteady":
        return panel_section_lco(params, U_ratio, **options)
    return section_lco(params, U_ratio, **options)
