"""The gusts of the environments: continuous turbulence or a discrete 1 - cos gust per
episode, drawn from the env's seeded generator at reset, as the
:class:`~flutter_env.aero.inflow.Gust` the flow flies through.

Units are the envs' (b = 1, U∞ = 1): gust velocities over U∞, lengths in semichords,
times in b/U∞. The field is frozen and convected at U∞: its value reaching the leading
edge (x_ref, inertial, the airfoil at rest) at time t is at d = U∞(t - t0), t0 the
episode's start (:mod:`flutter_env.aero.inflow`).

``gust="dryden"`` or ``"von_karman"``: vertical turbulence (:mod:`flutter_env.aero.turbulence`)
of rms ``intensity`` σ_w/U∞ and scale length ``scale_length`` L/b, for the whole episode.
Its record is a time series of the shaping filter sampled every Δt (the model's step)
and read at d = U∞(t - t0) - (X - x_ref) by linear interpolation; it is drawn ahead in
chunks as the episode goes on and forgotten behind the trailing edge, so an episode of
any length costs a fixed memory, and the draws come from a generator spawned from the
env's at reset (observation noise does not change the gust an episode sees). The
field's front reaches the leading edge at the episode's start and is faded in over its
first :data:`RAMP` semichords: the air over the chord at reset is the start state's.

``gust="one_minus_cosine"``: one discrete gust w0 (1 - cos(π d/H))/2 over 0 ≤ d ≤ 2H of
peak ``amplitude`` w0/U∞, its gradient distance H drawn uniformly from ``H_range`` and the
time its front reaches the leading edge from ``start_range`` (after the episode's start).

``preview``: a sensor's distance upstream of the leading edge (semichords); the
observation then ends with the gust velocity there over ``intensity`` (or ``amplitude``).
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import real_number
from ..aero.inflow import Gust
from ..aero.turbulence import TurbulenceFilter
from .base import choice, interval

__all__ = ["GUSTS", "GUST_DEFAULTS", "EpisodeGust", "check_gust"]

GUSTS = (None, "dryden", "von_karman", "one_minus_cosine")

#: The parameters of each gust and their defaults (gust_options overrides them).
GUST_DEFAULTS = {
    "dryden": {"intensity": 0.01, "scale_length": 10.0, "preview": None},
    "von_karman": {"intensity": 0.01, "scale_length": 10.0, "preview": None},
    "one_minus_cosine": {"amplitude": 0.02, "H_range": (5.0, 30.0), "start_range": (50.0, 400.0), "preview": None},
}

#: Accepted ranges (low, high, why).
GUST_RANGES = {
    "intensity": (0.0, 0.1, "σ_w/U∞; beyond 10 % the gust's angle leaves the attached-flow loads"),
    "scale_length": (1.0, 1e4, "L/b, semichords"),
    "amplitude": (-0.2, 0.2, "w0/U∞; beyond 20 % the gust's angle leaves the attached-flow loads"),
    "H": (0.5, 1e4, "the gradient distance H, semichords"),
    "start": (0.0, 1e7, "time units b/U∞ after the episode's start"),
    "preview": (0.0, 100.0, "semichords upstream of the leading edge"),
}

# the record's chunk (samples drawn at a time) and the margin kept behind the trailing edge (b)
CHUNK = 4096
MARGIN = 2.0
#: the turbulence's fade-in behind its front, which enters at the leading edge at the start (b)
RAMP = 4.0


def check_gust(gust, options, episode_time: float) -> dict:
    """The gust's parameters: the defaults of ``gust`` updated by ``options``, each checked
    (ValueError naming it); {} for ``gust=None`` (and options must then be None)."""
    if gust is not None:
        choice("gust", gust, GUSTS[1:])
    if gust is None:
        if options:
            raise ValueError(f"gust_options {options!r} given without a gust (gust=None)")
        return {}
    if options is not None and not isinstance(options, dict):
        raise ValueError(f"gust_options must be a dict, got {options!r}")
    par = dict(GUST_DEFAULTS[gust])
    unknown = sorted(set(options or {}) - set(par))
    if unknown:
        raise ValueError(f"gust_options {unknown} are not parameters of gust={gust!r}; known: {sorted(par)}")
    par.update(options or {})

    def ranged(name, value, key=None, **kw):
        low, high, why = GUST_RANGES[key or name]
        return real_number(name, value, low=low, high=high, why=why, **kw)

    if gust in ("dryden", "von_karman"):
        par["intensity"] = ranged("gust_options['intensity']", par["intensity"], "intensity")
        par["scale_length"] = ranged("gust_options['scale_length']", par["scale_length"], "scale_length")
    else:
        par["amplitude"] = ranged("gust_options['amplitude']", par["amplitude"], "amplitude")
        if par["amplitude"] == 0.0:
            raise ValueError("gust_options['amplitude'] must be nonzero (a 1 - cos gust of peak 0 is no gust)")
        par["H_range"] = interval("gust_options['H_range']", par["H_range"], lambda n, v: ranged(n, v, "H"))
        par["start_range"] = interval(
            "gust_options['start_range']", par["start_range"], lambda n, v: ranged(n, v, "start")
        )
        if par["H_range"] is None or par["start_range"] is None:
            raise ValueError("gust_options['H_range'] and ['start_range'] must be pairs (low, high)")
        if 2.0 * par["H_range"][1] > episode_time:
            raise ValueError(
                f"gust_options['H_range'] = {par['H_range']!r}: a gust of H = {par['H_range'][1]:g} lasts"
                f" 2H/U∞ = {2 * par['H_range'][1]:g}, longer than the episode ({episode_time:g} time units)"
            )
        if par["start_range"][1] >= episode_time:
            raise ValueError(
                f"gust_options['start_range'] = {par['start_range']!r} reaches past the episode's end"
                f" ({episode_time:g} time units): the gust would never arrive"
            )
    if par["preview"] is not None:
        par["preview"] = ranged("gust_options['preview']", par["preview"], "preview")
    return par


class EpisodeGust:
    """The gust of one env's episodes: drawn at :meth:`reset`, kept ahead of the airfoil by
    :meth:`ahead` (turbulence). ``gust`` is the current :class:`Gust` (None before reset).

    ``x_le``, ``x_te``: the leading and trailing edges' inertial x at rest; ``dt``: the
    model's step (the turbulence's sample interval U∞Δt); ``U``: U∞.
    """

    def __init__(self, kind: str, par: dict, *, U: float, dt: float, x_le: float, x_te: float):
        self.kind, self.par = kind, par
        self.U, self.dt, self.x_le, self.x_te = float(U), float(dt), float(x_le), float(x_te)
        self.preview = par.get("preview")
        self.scale = par["intensity"] * self.U if "intensity" in par else abs(par["amplitude"]) * self.U
        if kind in ("dryden", "von_karman"):
            # σ_w absolute; samples every Δt of the stream passing a fixed point
            self.filter = TurbulenceFilter(
                kind, intensity=par["intensity"] * self.U, scale_length=par["scale_length"], U_inf=self.U, dt=self.dt
            )
        else:
            self.filter = None
        self.gust: Gust | None = None
        self._rng = None
        self._t0 = 0.0
        self._first = 0  # index of the record's first sample (d = first·Δd - span)

    # -- the record -----------------------------------------------------------------

    @property
    def spacing(self) -> float:
        return self.U * self.dt

    def _span(self) -> float:
        """d behind the leading edge the record keeps: the chord and the margin."""
        return (self.x_te - self.x_le) + MARGIN

    def reset(self, rng: np.random.Generator, t_start: float) -> Gust:
        """Draw a new episode's gust, the episode starting at model time ``t_start``."""
        self._t0 = float(t_start)
        if self.filter is None:
            lo, hi = self.par["H_range"]
            H = float(rng.uniform(lo, hi))
            s0, s1 = self.par["start_range"]
            start = float(rng.uniform(s0, s1))
            self.gust = Gust.one_minus_cosine(self.par["amplitude"] * self.U, H, x_ref=self.x_le, t0=self._t0 + start)
            return self.gust
        # an own stream for the gust (the env's generator then draws only the start and noise)
        self._rng = np.random.default_rng(rng.integers(0, 2**63))
        self.filter.reset(self._rng)
        n = int(math.ceil(self._span() / self.spacing)) + CHUNK
        first = self.filter.value
        samples = np.concatenate([[first], self.filter.sample(n - 1, self._rng)])
        # the field enters at the leading edge at the start, faded in over RAMP: the air over
        # the chord at reset is still (the start state's), and there is no impulsive onset
        d = -self._span() + self.spacing * np.arange(n)
        samples *= np.where(d <= 0.0, 0.0, np.where(d >= RAMP, 1.0, 0.5 * (1.0 - np.cos(np.pi * d / RAMP))))
        self._first = 0
        self.gust = Gust.sampled(samples, self.spacing, origin=-self._span(), x_ref=self.x_le, t0=self._t0)
        return self.gust

    def ahead(self, t_now: float, t_end: float) -> bool:
        """Make the record reach the leading edge (and the preview sensor) until model time
        ``t_end``, dropping what the trailing edge passed before ``t_now``; True when the
        gust changed (a new record to hand to the flow)."""
        if self.filter is None:
            return False
        g = self.gust
        need_hi = self.U * (t_end - self._t0) + (self.preview or 0.0) + MARGIN
        end = g.origin + (g.samples.size - 1) * g.spacing
        if need_hi <= end:
            return False
        more = max(CHUNK, int(math.ceil((need_hi - end) / g.spacing)))
        fresh = self.filter.sample(more, self._rng)
        need_lo = self.U * (t_now - self._t0) - self._span()
        drop = max(0, min(g.samples.size - 2, int(math.floor((need_lo - g.origin) / g.spacing))))
        self._first += drop
        samples = np.concatenate([g.samples[drop:], fresh])
        origin = -self._span() + self._first * g.spacing  # from the index: no drift
        self.gust = g.replace(samples=samples, origin=origin)
        return True

    # -- readings -------------------------------------------------------------------

    def velocity(self, x: float, t: float) -> float:
        """w_g (absolute) at inertial x and model time t; 0 before reset."""
        if self.gust is None:
            return 0.0
        return float(self.gust.velocity(np.array([float(x)]), t, self.U)[0])

    def at_midchord(self, t: float) -> float:
        return self.velocity(0.5 * (self.x_le + self.x_te), t)

    def preview_reading(self, t: float) -> float:
        """The preview sensor's reading over the gust's scale (intensity or amplitude)."""
        return self.velocity(self.x_le - self.preview, t) / self.scale if self.scale > 0 else 0.0
