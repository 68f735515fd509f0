"""The typical section on the unsteady panel method: flutter from time-simulation
growth rates, and limit cycles with a nonlinear pitch spring.

The coupled model is :class:`~flutter_env.models.unsteady.section_model.SectionModel` (the
springs of :class:`~flutter_env.structure.section.SectionParameters` on
:class:`~flutter_env.aero.unsteady.UnsteadyFlow`, velocity Verlet), on a thin
symmetric section of chord 2 (b = 1), U∞ = ρ = 1. Speeds are U* = U/(b ω_α),
frequencies and rates in units of ω_α, time τ = ω_α t, as in
:mod:`flutter_env.theory.theodorsen` and :mod:`flutter_env.theory.section_lco`.

Growth rates (:func:`section_growth_rate`). From rest in the steady flow at a
small pitch α₀ (the flow steady about it), the section is run for a number of
periods of its flutter mode; the first period (the start's transient) is left
out and the pitch and plunge histories, sampled about 24 times a period, are
fitted by the matrix-pencil method (Y. Hua & T. K. Sarkar, IEEE Trans. ASSP 38,
1990; both channels in one pencil, so the poles are common): a sum of damped
exponentials e^{λ τ}. The oscillatory poles within the structural frequency
range (a fifth of the lowest to twice the highest in-vacuo frequency) that carry
at least 1e-3 of the largest amplitude are the structural modes; the flutter
mode is the least damped of them. Its rate Re λ is the p-k method's Re p, its
frequency Im λ = ω/ω_α.

Flutter speed (:func:`panel_flutter_speed`). Re λ(U*) is bracketed around a
guess (Theodorsen's p-k flutter speed), then refined by Brent's method until
the bracket is narrower than ``xtol``·U*; speed and frequency are interpolated
linearly between the two closest runs on either side of the zero. The
body-frame wake holds everything shed during each run (its slots: run length
/ U∞Δt), so it is not truncated.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from .._checks import real_number
from .._repr import short_repr
from ..geometry import thin_section
from ..models.unsteady.section_model import SectionModel
from ..signals import matrix_pencil
from ..structure.section import SectionParameters
from ..theory.section_lco import cycle_amplitudes, harmonic_balance_lco, last_cycle, settled_status
from ..theory.theodorsen import flutter_speed
from .panel_loads import MeasuredCirculation, harmonic_run
from .parallel import map_points

__all__ = [
    "GrowthRate",
    "PanelFlutterResult",
    "PanelLCOResult",
    "jones_cycle_state",
    "panel_circulation",
    "panel_flutter_speed",
    "panel_section_lco",
    "pk_with_circulation",
    "section_growth_rate",
]

DEFAULT_THICKNESS = 2  # percent: NACA 0002
DEFAULT_PANELS = 80
DEFAULT_DT = 0.05


@dataclass(frozen=True)
@short_repr
class GrowthRate:
    """Structural-mode growth rates of one time simulation (:func:`section_growth_rate`).

    Attributes
    ----------
    speed : float — U/(b ω_α).
    rate, frequency : float — the flutter mode (the least damped structural mode):
        Re λ/ω_α (> 0 unstable) and Im λ/ω_α.
    mode_rates, mode_frequencies : tuple of float — every structural mode found, by frequency.
    residual : float — the matrix-pencil fit's relative rms residual.
    settings : dict — dt, n_panels, thickness, wake, wake_length, periods, samples.
    """

    speed: float
    rate: float
    frequency: float
    mode_rates: tuple
    mode_frequencies: tuple
    residual: float
    settings: dict

    @property
    def damping(self) -> float:
        """g = 2 Re λ / Im λ, as the p-k method's."""
        return 2.0 * self.rate / self.frequency


def _in_vacuo(params: SectionParameters) -> np.ndarray:
    mass, _, stiffness = params.nondimensional_matrices()
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real))


def _settings(af, thickness, dt, wake, **extra) -> dict:
    """The resolution of a run, as results record it."""
    return {"dt": dt, "n_panels": int(af.nodes.size - 1), "thickness": thickness, "wake": wake, **extra}


def _airfoil(thickness, n_panels, airfoil):
    if airfoil is not None:
        return airfoil
    return thin_section(thickness, n_panels)


def section_growth_rate(
    params: SectionParameters,
    speed: float,
    *,
    thickness: int = DEFAULT_THICKNESS,
    n_panels: int = DEFAULT_PANELS,
    airfoil=None,
    dt: float = DEFAULT_DT,
    periods: float = 6.0,
    frequency_guess: float | None = None,
    alpha0: float = 0.01,
    wake: str = "body",
    wake_length: float | None = None,
    flow_options: dict | None = None,
) -> GrowthRate:
    """Growth rate of the flutter mode of the panel-model section at U* = ``speed``.

    Parameters
    ----------
    params : SectionParameters (its linear part is used: β_α, freeplay, α0 are dropped).
    speed : float — U/(b ω_α).
    thickness, n_panels : the NACA 00tt section of chord 2 (``airfoil`` overrides them).
    dt : float — U∞Δt/b.
    periods : float — the run's length, in periods of ``frequency_guess``.
    frequency_guess : float — ω/ω_α of the flutter mode (default: the mean of the
        in-vacuo frequencies).
    alpha0 : float — the initial pitch (rad), the flow steady about it.
    wake, wake_length : the wake model, and the body-frame wake's length in
        semichords (default: all that is shed during the run).
    flow_options : dict — further UnsteadyConfig fields.
    """
    if not isinstance(params, SectionParameters):
        raise TypeError(f"params must be a SectionParameters, got {type(params).__name__}")
    speed = real_number("speed", speed, positive=True)
    dt = real_number("dt", dt, positive=True)
    periods = real_number("periods", periods, positive=True, low=2.5)
    linear = dataclasses.replace(params, beta_alpha=0.0, freeplay=0.0, alpha0=0.0)
    w_vac = _in_vacuo(linear)
    wf = (
        float(np.mean(w_vac))
        if frequency_guess is None
        else real_number("frequency_guess", frequency_guess, positive=True)
    )
    af = _airfoil(thickness, n_panels, airfoil)
    omega_alpha = 1.0 / speed  # U = b = 1
    period_t = 2 * math.pi / (wf * omega_alpha)
    T = periods * period_t
    n_steps = int(math.ceil(T / dt))
    slots = n_steps + 10 if wake_length is None else max(1, int(round(wake_length / dt)))
    opts = {"wake": wake, "wake_slots": slots, **(flow_options or {})}
    model = SectionModel(linear, speed, af, dt=dt, flow_options=opts)
    model.reset(alpha=alpha0)
    every = max(1, int(round(period_t / (24 * dt))))
    traj = model.simulate(n_steps * dt, record_every=every)
    tau = traj.t * omega_alpha
    keep = tau >= 2 * math.pi / wf  # leave out the first period
    signals = np.vstack([traj.alpha[keep] / alpha0, traj.h[keep] / alpha0])
    poles, amps, residual = matrix_pencil(signals, every * dt * omega_alpha)
    size = np.max(np.abs(amps), axis=0)
    structural = (poles.imag > 0.2 * w_vac[0]) & (poles.imag < 2.0 * w_vac[-1]) & (size >= 1e-3 * size.max())
    if not np.any(structural):
        raise RuntimeError(f"no structural mode found at U* = {speed:.6g} (poles {poles!r})")
    found = poles[structural]
    found = found[np.argsort(found.imag)]
    flutter = found[np.argmax(found.real)]
    return GrowthRate(
        speed=speed,
        rate=float(flutter.real),
        frequency=float(flutter.imag),
        mode_rates=tuple(float(p.real) for p in found),
        mode_frequencies=tuple(float(p.imag) for p in found),
        residual=residual,
        settings=_settings(
            af,
            None if airfoil is not None else thickness,
            dt,
            wake,
            wake_length=slots * dt,
            periods=periods,
            run_length=n_steps * dt,
            samples_per_period=period_t / (every * dt),
        ),
    )


@dataclass(frozen=True)
@short_repr
class PanelFlutterResult:
    """Flutter of the panel-model section from time-simulation growth rates.

    Attributes
    ----------
    speed : float — U_F/(b ω_α).
    frequency : float — ω_F/ω_α.
    reduced_frequency : float — frequency/speed.
    method : str — "growth".
    aero : str — "unsteady".
    instability : str — "flutter".
    samples : tuple of GrowthRate — every run, in the order made.
    settings : dict — the resolution.
    """

    speed: float
    frequency: float
    reduced_frequency: float
    method: str
    aero: str
    instability: str
    samples: tuple
    settings: dict

    @property
    def found(self) -> bool:
        return True


class _Budget(Exception):
    """The run budget of :func:`panel_flutter_speed` is spent."""


def _rate_at(item):
    params, speed, options = item
    return section_growth_rate(params, speed, **options)


def panel_flutter_speed(
    params: SectionParameters,
    *,
    guess: float | None = None,
    bracket: float = 0.03,
    xtol: float = 2e-4,
    max_runs: int = 12,
    executor=None,
    workers: int | None = None,
    progress: bool = False,
    **options,
) -> PanelFlutterResult:
    """U_F of the panel-model section: the zero of the flutter mode's growth rate.

    Parameters
    ----------
    params : SectionParameters
    guess : float, optional
        Where to bracket (default: Theodorsen's p-k flutter speed of ``params``).
    bracket : float
        The first two runs at guess·(1 ∓ bracket), widened by half again until
        the rates differ in sign.
    xtol : float
        Relative width of the final bracket.
    max_runs : int
        At most this many simulations.
    executor, workers, progress
        :func:`~flutter_env.analysis.parallel.map_points` for the first two runs.
    options
        :func:`section_growth_rate`'s (thickness, n_panels, airfoil, dt, periods, wake, ...).

    Raises
    ------
    RuntimeError
        When no sign change is found within ``max_runs``.
    """
    if not isinstance(params, SectionParameters):
        raise TypeError(f"params must be a SectionParameters, got {type(params).__name__}")
    linear = dataclasses.replace(params, beta_alpha=0.0, freeplay=0.0, alpha0=0.0)
    reference = flutter_speed(linear, "theodorsen")
    if guess is None:
        if not reference.found:
            raise ValueError("Theodorsen's p-k finds no flutter for these parameters: give a guess")
        guess = reference.speed
    guess = real_number("guess", guess, positive=True)
    options.setdefault("frequency_guess", reference.frequency if reference.found else None)
    lo_hi = [guess * (1 - bracket), guess * (1 + bracket)]
    samples = map_points(
        _rate_at, [(linear, v, options) for v in lo_hi], executor, workers=workers, progress=progress, desc="U_F"
    )
    lo, hi = samples
    runs = 2
    while lo.rate * hi.rate > 0:
        if runs >= max_runs:
            raise RuntimeError(f"no sign change of the growth rate in [{lo.speed:.5g}, {hi.speed:.5g}]")
        width = hi.speed - lo.speed
        new = lo.speed - 0.5 * width if lo.rate > 0 else hi.speed + 0.5 * width
        sample = section_growth_rate(linear, new, **options)
        samples.append(sample)
        runs += 1
        lo, hi = (sample, lo) if new < lo.speed else (hi, sample)
        lo, hi = (lo, hi) if lo.speed < hi.speed else (hi, lo)
    # Brent's method on the rate (the endpoints' runs are reused)
    done = {lo.speed: lo, hi.speed: hi}

    def rate(v):
        if v not in done:
            if len(samples) >= max_runs:
                raise _Budget
            done[v] = section_growth_rate(linear, v, **options)
            samples.append(done[v])
        return done[v].rate

    try:
        brentq(rate, lo.speed, hi.speed, xtol=xtol * lo.speed, rtol=4 * np.finfo(float).eps, maxiter=max_runs)
    except _Budget:
        pass
    below = [g for g in samples if g.rate < 0]
    above = [g for g in samples if g.rate >= 0]
    lo, hi = max(below, key=lambda g: g.speed), min(above, key=lambda g: g.speed)
    if lo.speed > hi.speed:  # a non-monotone rate: keep the bracket around the first crossing
        lo = max((g for g in below if g.speed < hi.speed), key=lambda g: g.speed)
    w = lo.rate / (lo.rate - hi.rate)
    speed = lo.speed + w * (hi.speed - lo.speed)
    frequency = lo.frequency + w * (hi.frequency - lo.frequency)
    return PanelFlutterResult(
        speed=float(speed),
        frequency=float(frequency),
        reduced_frequency=float(frequency / speed),
        method="growth",
        aero="unsteady",
        instability="flutter",
        samples=tuple(samples),
        settings=dict(lo.settings, bracket=[lo.speed, hi.speed]),
    )


# ---------------------------------------------------------------------------
# The p-k check with the panel model's own C(k)
# ---------------------------------------------------------------------------


def _harmonic_at(item):
    airfoil, k, motion, options = item
    return harmonic_run(airfoil, k, motion, **options)


def panel_circulation(
    k_values,
    *,
    thickness: int = DEFAULT_THICKNESS,
    n_panels: int = DEFAULT_PANELS,
    airfoil=None,
    dt: float = DEFAULT_DT,
    motions=("plunge", "pitch"),
    executor=None,
    workers: int | None = None,
    progress: bool = False,
    **options,
):
    """The panel model's own circulation function from harmonic runs.

    At each k of ``k_values`` (ascending) :func:`~flutter_env.analysis.panel_loads.harmonic_run`
    for each of ``motions`` at the flutter runs' resolution; the circulatory lift
    over 2π ρ U b Q (the 2π-normalised C, which carries the section's own lift
    slope) is averaged over the motions and interpolated by
    :class:`~flutter_env.analysis.panel_loads.MeasuredCirculation`.

    Returns
    -------
    (MeasuredCirculation, list of HarmonicRun)
    """
    af = _airfoil(thickness, n_panels, airfoil)
    k_values = [float(k) for k in k_values]
    opts = {"ds": dt, "thickness": None if airfoil is not None else thickness / 100.0, **options}
    items = [(af, k, m, opts) for k in k_values for m in motions]
    runs = map_points(_harmonic_at, items, executor, workers=workers, progress=progress, desc="C(k)")
    C = np.array([np.mean([r.circulation_2pi for r in runs if r.k == k]) for k in k_values])
    return MeasuredCirculation(k_values, C), runs


def pk_with_circulation(params: SectionParameters, circulation, *, around: float | None = None):
    """Theodorsen's p-k flutter point with ``circulation`` for C(k) (the same load
    structure, apparent mass and quarter-chord circulatory lift), on speeds from
    0.6 to 1.6 times ``around`` (default: Theodorsen's own U_F) in steps of 0.5 %."""
    linear = dataclasses.replace(params, beta_alpha=0.0, freeplay=0.0, alpha0=0.0)
    if around is None:
        around = flutter_speed(linear, "theodorsen").speed
    speeds = around * np.arange(0.6, 1.6, 0.005)
    return flutter_speed(linear, "theodorsen", method="pk", speeds=speeds, circulation=circulation)


# ---------------------------------------------------------------------------
# Limit cycles
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
@short_repr
class PanelLCOResult:
    """A limit cycle of the panel-model section (:func:`panel_section_lco`).

    Attributes
    ----------
    U_ratio, speed, flutter_speed : float — U/U_F, U/(b ω_α) and the panel model's own U_F/(b ω_α).
    status : str — "lco", "decayed", "unbounded" or "not_converged" (criteria of
        :mod:`~flutter_env.theory.section_lco`).
    pitch_amplitude : float — half peak-to-peak of α over the last cycle (rad).
    plunge_amplitude : float — half peak-to-peak of h/b over the last two cycles.
    frequency : float or None — ω/ω_α from the last maxima of α.
    pitch_mean : float — mean of the last cycle's maximum and minimum of α.
    time : float — τ = ω_α t run.
    cycles : int — cycles of α counted.
    amplitudes : tuple of float — every cycle's pitch amplitude.
    initial_state, final_state : ndarray (4,) — (ξ, α, ξ', α') at the start and end
        (ξ = h/b, primes d/dτ).
    settings : dict — the resolution.
    """

    U_ratio: float
    speed: float
    flutter_speed: float
    status: str
    pitch_amplitude: float
    plunge_amplitude: float
    frequency: float | None
    pitch_mean: float
    time: float
    cycles: int
    amplitudes: tuple
    initial_state: np.ndarray
    final_state: np.ndarray
    settings: dict

    @property
    def found(self) -> bool:
        return self.status == "lco"


def _extrema(tau, x, xdot):
    """Maxima and minima of x from the sign changes of ẋ: (τ, value) by a parabola through three samples."""
    maxima, minima = [], []
    s = np.sign(xdot)
    for i in np.nonzero(s[:-1] * s[1:] < 0)[0]:
        j = min(max(i, 1), x.size - 2)
        y0, y1, y2 = x[j - 1], x[j], x[j + 1]
        den = y0 - 2 * y1 + y2
        off = 0.5 * (y0 - y2) / den if den != 0 else 0.0
        off = float(np.clip(off, -1.0, 1.0))
        value = y1 - 0.25 * (y0 - y2) * off
        t = tau[j] + off * (tau[j + 1] - tau[j])
        (maxima if xdot[i] > 0 else minima).append((float(t), float(value)))
    return maxima, minima


def jones_cycle_state(params: SectionParameters, U_ratio: float) -> np.ndarray | None:
    """(ξ, α, ξ', α') on the Jones model's stable harmonic-balance cycle at ``U_ratio``
    (its own U_F), at the pitch maximum; None when it has none."""
    branches = [b for b in harmonic_balance_lco(params, U_ratio) if b.stable]
    if not branches:
        return None
    return np.asarray(branches[-1].state(0.0)[:4], dtype=float)


def panel_section_lco(
    params: SectionParameters,
    U_ratio: float,
    *,
    flutter_speed_value: float | None = None,
    initial_state=None,
    tol: float = 1e-3,
    max_time: float = 3000.0,
    max_pitch: float = 1.0,
    thickness: int = DEFAULT_THICKNESS,
    n_panels: int = DEFAULT_PANELS,
    airfoil=None,
    dt: float = 0.1,
    wake: str = "body",
    wake_slots: int = 200,
    far_wake: str | None = None,
    flow_options: dict | None = None,
    progress=None,
) -> PanelLCOResult:
    """Time-integrate the panel-model section with the nonlinear pitch spring of
    ``params`` at U = ``U_ratio`` · U_F until its limit cycle settles.

    Parameters
    ----------
    params : SectionParameters — with β_α, freeplay, α0 as wanted.
    U_ratio : float — U/U_F, U_F the panel model's own linear flutter speed.
    flutter_speed_value : float, optional — that U_F/(b ω_α) (default: computed by
        :func:`panel_flutter_speed` at the same resolution, which is slow).
    initial_state : array_like (4,) or None — (ξ, α, ξ', α') at τ = 0, the flow steady
        about α. Default: the Jones model's cycle at the same U/U_F
        (:func:`jones_cycle_state`), else α = α0 + δ + 0.05.
    tol : float — the amplitude criterion of :mod:`~flutter_env.theory.section_lco`
        (``_converged``), relative.
    max_time : float — the longest τ = ω_α t.
    max_pitch : float — |α − α0| beyond which the motion is "unbounded".
    thickness, n_panels, airfoil, dt : the section and U∞Δt/b (0.1 by default: the
        cycles of a typical section are long, k ≲ 0.3).
    wake, wake_slots, far_wake : the wake: for the body-frame wake, ``wake_slots``
        explicit slots and, by default, the infinitely long far wake beyond them
        (``far_wake="exponential"``); "none" truncates it there.
    flow_options : dict — further UnsteadyConfig fields.
    progress : callable, optional — called with (τ, amplitudes so far) after each chunk.
    """
    if not isinstance(params, SectionParameters):
        raise TypeError(f"params must be a SectionParameters, got {type(params).__name__}")
    U_ratio = real_number("U_ratio", U_ratio, positive=True)
    tol = real_number("tol", tol, positive=True)
    max_time = real_number("max_time", max_time, positive=True)
    max_pitch = real_number("max_pitch", max_pitch, positive=True)
    af = _airfoil(thickness, n_panels, airfoil)
    if far_wake is None:
        far_wake = "exponential" if wake == "body" else "none"
    opts = {"wake": wake, "wake_slots": int(wake_slots), **(flow_options or {})}
    if wake == "body":
        opts["far_wake"] = far_wake
    if flutter_speed_value is None:
        flutter_speed_value = panel_flutter_speed(
            params, airfoil=af, dt=dt, flow_options={k: v for k, v in opts.items() if k != "wake"}, wake=wake
        ).speed
    uf = real_number("flutter_speed_value", flutter_speed_value, positive=True)
    speed = U_ratio * uf
    omega_alpha = 1.0 / speed  # b = U = 1
    if initial_state is None:
        initial_state = jones_cycle_state(params, U_ratio)
        if initial_state is None:
            initial_state = [0.0, params.alpha0 + params.freeplay + 0.05, 0.0, 0.0]
    x0 = np.asarray(initial_state, dtype=float)
    if x0.shape != (4,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"initial_state must be 4 finite numbers (xi, alpha, xi', alpha'), got {initial_state!r}")
    model = SectionModel(params, speed, af, dt=dt, flow_options=opts)
    model.reset(h=x0[0], alpha=x0[1], h_dot=x0[2] * omega_alpha, alpha_dot=x0[3] * omega_alpha)
    start = x0.copy()
    start.setflags(write=False)

    linear = dataclasses.replace(params, beta_alpha=0.0, freeplay=0.0, alpha0=0.0)
    w_guess = float(np.mean(_in_vacuo(linear)))
    chunk_tau = 4 * 2 * math.pi / w_guess
    maxima, minima, h_max, h_min = [], [], [], []
    amps: list[float] = []
    peak, tau_done, status = 0.0, 0.0, "not_converged"
    last = (model.t * omega_alpha, model.q[1], model.qd[1], model.q[0], model.qd[0])
    while tau_done < max_time:
        span = min(chunk_tau, max_time - tau_done)
        traj = model.simulate(span / omega_alpha)
        tau = np.concatenate([[last[0]], traj.t[1:] * omega_alpha])
        alpha = np.concatenate([[last[1]], traj.alpha[1:]])
        alpha_dot = np.concatenate([[last[2]], traj.alpha_dot[1:]])
        h = np.concatenate([[last[3]], traj.h[1:]])
        h_dot = np.concatenate([[last[4]], traj.h_dot[1:]])
        last = (tau[-1], alpha[-1], alpha_dot[-1], h[-1], h_dot[-1])
        tau_done = float(tau[-1])
        for store, (mx, mn) in (
            ((maxima, minima), _extrema(tau, alpha, alpha_dot)),
            ((h_max, h_min), _extrema(tau, h, h_dot)),
        ):
            store[0].extend(mx)
            store[1].extend(mn)
        maxima.sort()
        minima.sort()
        amps = cycle_amplitudes(maxima, minima)
        if progress is not None:
            progress(tau_done, amps)
        if np.max(np.abs(alpha - params.alpha0)) > max_pitch:
            status = "unbounded"
            break
        peak = max([peak, *amps])
        verdict = settled_status(amps, peak, tol)
        if verdict is not None:
            status = verdict
            break
    frequency, pitch_amp, pitch_mean, plunge_amp = last_cycle(
        maxima, minima, sorted(h_max), sorted(h_min), amps, status
    )
    plunge_amp /= model.b
    if pitch_mean is None:
        pitch_mean = float(model.q[1])
    final = np.array(
        [model.q[0] / model.b, model.q[1], model.qd[0] / (model.b * omega_alpha), model.qd[1] / omega_alpha]
    )
    final.setflags(write=False)
    return PanelLCOResult(
        U_ratio=U_ratio,
        speed=speed,
        flutter_speed=uf,
        status=status,
        pitch_amplitude=float(pitch_amp),
        plunge_amplitude=float(plunge_amp),
        frequency=frequency,
        pitch_mean=float(pitch_mean),
        time=tau_done,
        cycles=len(amps),
        amplitudes=tuple(float(a) for a in amps),
        initial_state=start,
        final_state=final,
        settings=_settings(
            af,
            None if airfoil is not None else thickness,
            dt,
            wake,
            wake_slots=int(wake_slots),
            far_wake=far_wake if wake == "body" else None,
            tol=tol,
        ),
    )
