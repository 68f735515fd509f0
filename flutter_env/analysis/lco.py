"""Limit-cycle detection on a recorded trajectory (paper §6.1, Fig. 15).

The oscillation of a signal s(t) (the point's displacement along its dominant
direction, or φ at the point) is summarised by its *envelope*: the signal is
cut into consecutive windows of a whole number of dominant periods (up to
``periods_per_window``, at least two windows in the analysis span; a shorter
record is refused), and in each window the half peak-to-peak excursion
(max - min) / 2 is the amplitude. Windows rather than individual peaks keep
the envelope meaningful when two modes (the point's motion along its rods and
across them) beat against each other.

Verdict (the documented criterion). Over the *analysis span*, the last
``tail`` fraction of the record (default: its second half), let a_first and
a_last be the envelope in its first and last windows and r = a_last / a_first:

* "growing"  if r > 1 + rel_tol,
* "decaying" if r < 1 - rel_tol, or if a_last is below the floor ``amp_floor``
  (the motion has died out),
* "settled"  otherwise: the amplitude changed by at most ``rel_tol`` (default
  2 %) over the span while staying above the floor: a limit cycle (or, for
  very weakly damped linear motion, an oscillation slower to change than the
  record can tell, which the reported ``growth_rate`` then shows).

``growth_rate`` is the least-squares slope of ln(envelope) against time over
the span (1/time), comparable with :func:`~flutter_env.analysis.linear_modes`.
``period`` is 2π over the angular frequency of the largest peak of the Hann-
windowed spectrum of the span, refined by a parabola through the log
magnitudes of the three bins around it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._repr import short_repr

__all__ = [
    "OscillationAnalysis",
    "dominant_direction",
    "lco_amplitude",
    "principal_component",
    "signal_of",
    "envelope",
    "dominant_period",
    "analyse_oscillation",
]

VERDICTS = ("growing", "decaying", "settled")


@dataclass
@short_repr
class OscillationAnalysis:
    """Summary of the oscillation of one signal (see the module docstring).

    verdict : "growing" | "decaying" | "settled"
    amplitude : envelope in the last window (half peak-to-peak)
    period : dominant period over the analysis span (NaN if none)
    growth_rate : slope of ln(envelope) over the span (1/time)
    relative_change : r - 1, the envelope change over the span
    mean : mean of the signal over the last window
    envelope_t, envelope_amp : the whole record's envelope (window centres)
    n_periods : how many dominant periods the span holds
    criterion : the verdict's rule, with the numbers
    """

    verdict: str
    amplitude: float
    period: float
    growth_rate: float
    relative_change: float
    mean: float
    envelope_t: np.ndarray = field(repr=False)
    envelope_amp: np.ndarray = field(repr=False)
    n_periods: float = np.nan
    criterion: str = ""


def dominant_direction(d: np.ndarray) -> complex:
    """Unit complex direction of largest variance of the complex samples d
    (principal axis of the cloud of points), sign fixed so that its largest
    component is positive."""
    d = np.asarray(d, dtype=complex).ravel()
    X = np.stack([d.real - d.real.mean(), d.imag - d.imag.mean()])
    C = X @ X.T
    w, V = np.linalg.eigh(C)
    u = V[:, -1]
    if u[np.argmax(np.abs(u))] < 0:
        u = -u
    return complex(u[0], u[1])


def principal_component(d: np.ndarray, tail: float = 0.5) -> np.ndarray:
    """Complex samples d (a point's displacement ξ - ξ*) projected on their
    dominant direction over the last ``tail`` fraction of the record (the
    x-axis when that span has fewer than 3 samples)."""
    d = np.asarray(d, dtype=complex).ravel()
    n0 = int(len(d) * (1 - tail))
    u = dominant_direction(d[n0:]) if len(d) - n0 >= 3 else 1.0
    return (d * np.conj(u)).real


def lco_amplitude(displacement, tail: float = 0.5) -> float:
    """The limit-cycle amplitude of a recorded displacement, the one definition
    the package reports: half the peak-to-peak range, over the last ``tail``
    fraction of the samples, of the displacement projected on its dominant
    direction there (:func:`principal_component`). A (T, k) record of k points
    gives the largest of their amplitudes; fewer than 2 samples in the span, 0.

    (Unlike :func:`analyse_oscillation`'s amplitude, the last window of the
    envelope, this is the excursion over the whole span, and needs no period.)
    """
    d = np.asarray(displacement, dtype=complex)
    if d.ndim == 1:
        d = d[:, None]
    n0 = int(d.shape[0] * (1 - tail))
    if d.shape[0] - n0 < 2:
        return 0.0
    return float(max(0.5 * np.ptp(principal_component(d[:, j], tail)[n0:]) for j in range(d.shape[1])))


def signal_of(traj, signal: str = "displacement", point: int = 0, tail: float = 0.5) -> np.ndarray:
    """A real signal from a :class:`~flutter_env.models.Trajectory`:

    "displacement": (ξ - ξ*) of ``point`` projected on its dominant direction
    over the last ``tail`` of the record; "x", "y": its components; "phi": φ
    at the point; "lift": L(t).
    """
    if signal == "phi":
        return np.asarray(traj.phi[:, point], dtype=float)
    if signal == "lift":
        return np.asarray(traj.lift, dtype=float)
    d = traj.displacement[:, point]
    if signal == "x":
        return d.real.copy()
    if signal == "y":
        return d.imag.copy()
    if signal == "displacement":
        return principal_component(d, tail)
    raise ValueError(f'signal must be "displacement", "x", "y", "phi" or "lift", got {signal!r}')


def dominant_period(t: np.ndarray, s: np.ndarray) -> float:
    """2π / (angular frequency of the largest spectral peak of s), NaN if the
    signal is constant or too short."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    if s.size < 8:
        return np.nan
    dt = float(np.median(np.diff(t)))
    x = (s - s.mean()) * np.hanning(s.size)
    if not np.any(x):
        return np.nan
    F = np.abs(np.fft.rfft(x))
    F[0] = 0.0
    k = int(np.argmax(F))
    if k == 0 or F[k] == 0:
        return np.nan
    if 0 < k < F.size - 1 and F[k - 1] > 0 and F[k + 1] > 0:
        a, b, c = np.log(F[k - 1]), np.log(F[k]), np.log(F[k + 1])
        den = a - 2 * b + c
        delta = 0.5 * (a - c) / den if den != 0 else 0.0
    else:
        delta = 0.0
    f = (k + delta) / (s.size * dt)
    return 1.0 / f if f > 0 else np.nan


def envelope(t: np.ndarray, s: np.ndarray, window: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Half peak-to-peak amplitude and mean of s in consecutive windows of
    length ``window`` (time), with the windows' centre times. The last
    partial window is dropped unless it is the only one."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    if t.size == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    edges = np.arange(t[0], t[-1] + 1e-12 * max(1.0, abs(t[-1])), window)
    if edges.size < 2:
        edges = np.array([t[0], t[-1]])
    idx = np.searchsorted(t, edges)
    tc, amp, mean = [], [], []
    for i0, i1 in zip(idx[:-1], idx[1:], strict=True):
        if i1 - i0 < 2:
            continue
        seg = s[i0:i1]
        tc.append(0.5 * (t[i0] + t[i1 - 1]))
        amp.append(0.5 * (seg.max() - seg.min()))
        mean.append(0.5 * (seg.max() + seg.min()))
    return np.array(tc), np.array(amp), np.array(mean)


def analyse_oscillation(
    t,
    s,
    *,
    tail: float = 0.5,
    rel_tol: float = 0.02,
    periods_per_window: float = 3.0,
    amp_floor: float | None = None,
    period: float | None = None,
) -> OscillationAnalysis:
    """Envelope, amplitude, period and verdict of the signal s(t) (module
    docstring). ``period`` overrides the spectral estimate used to size the
    windows; ``amp_floor`` defaults to 1e-9 · max(1, max|s|)."""
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    if t.shape != s.shape or t.ndim != 1:
        raise ValueError(f"t and s must be 1-D arrays of one length, got {t.shape} and {s.shape}")
    if not (0 < tail <= 1):
        raise ValueError(f"tail must lie in (0, 1], got {tail!r}")
    if t.size < 8:
        raise ValueError(f"the record is too short to analyse ({t.size} samples)")
    if amp_floor is None:
        amp_floor = 1e-9 * max(1.0, float(np.max(np.abs(s))))
    n0 = int(t.size * (1 - tail))
    ts, ss = t[n0:], s[n0:]
    P = dominant_period(ts, ss) if period is None else float(period)
    span = ts[-1] - ts[0]
    if not np.isfinite(P) or P <= 0:
        window = span / 4  # no oscillation to speak of: four windows over the span
    else:
        # whole periods per window (so that each holds as many maxima as minima),
        # at least two windows in the span
        n_w = min(float(periods_per_window), np.floor(span / (2 * P)))
        if n_w < 1:
            raise ValueError(
                f"the analysis span ({span:.4g}) holds fewer than two periods ({P:.4g}): record a longer run"
            )
        window = P * n_w
    et, ea, em = envelope(t, s, window)
    if et.size == 0:
        raise ValueError("the record is too short to analyse (no complete window)")
    sel = et >= ts[0]
    if sel.sum() < 2:
        sel = np.zeros_like(sel)
        sel[-2:] = True
    ts_e, ta_e = et[sel], ea[sel]
    a_first, a_last = float(ta_e[0]), float(ta_e[-1])
    pos = ta_e > 0
    if pos.sum() >= 2:
        slope = float(np.polyfit(ts_e[pos], np.log(ta_e[pos]), 1)[0])
    else:
        slope = -np.inf if a_last == 0 else np.nan
    r = a_last / a_first if a_first > 0 else (np.inf if a_last > 0 else 1.0)
    if a_last < amp_floor:
        verdict = "decaying"
    elif r > 1 + rel_tol:
        verdict = "growing"
    elif r < 1 - rel_tol:
        verdict = "decaying"
    else:
        verdict = "settled"
    crit = (
        f"envelope {a_first:.4g} -> {a_last:.4g} over t = {ts_e[0]:.4g}..{ts_e[-1]:.4g}"
        f" (r - 1 = {r - 1:+.3g}, tolerance ±{rel_tol:g}, floor {amp_floor:.3g}): {verdict}"
    )
    return OscillationAnalysis(
        verdict=verdict,
        amplitude=a_last,
        period=float(P),
        growth_rate=slope,
        relative_change=float(r - 1),
        mean=float(em[sel][-1]),
        envelope_t=et,
        envelope_amp=ea,
        n_periods=float(span / P) if np.isfinite(P) and P > 0 else np.nan,
        criterion=crit,
    )


def analyse_trajectory(traj, signal: str = "displacement", point: int = 0, **kw) -> OscillationAnalysis:
    """:func:`analyse_oscillation` of :func:`signal_of` a trajectory."""
    tail = kw.get("tail", 0.5)
    return analyse_oscillation(traj.t, signal_of(traj, signal, point, tail), **kw)


__all__ += ["analyse_trajectory", "VERDICTS"]
