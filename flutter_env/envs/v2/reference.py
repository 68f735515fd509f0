"""The v2 envs' reference over the flight envelope: at each speed of a grid, the static
equilibrium (the reward's L0, the point the observation is taken about) and the
uncontrolled limit cycle where there is one (the attractor starts, with the pitch history
that precedes each, for the fatigue window), computed once per configuration in one
compiled run whose environments fly at the grid's speeds (cached per process and on disk).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ... import _cache
from ..._repr import short_repr
from ..._status import STATUS_OK
from ...errors import SimulationError
from ...models import FlutterConfig, FlutterModel
from ...models.unsteady import fast as uf
from ...signals import crossing_frequency
from ..base import config_key
from ..v1.batch import snapshot
from ..v1.reference import static_reference

__all__ = ["EnvelopeReference", "SpeedReference", "envelope_reference"]

#: The uncontrolled transient before a grid speed's cycle is sampled (time units), the pitch kick
#: it starts from (rad) and the window's length in nominal periods (the first one is the history
#: the later starts' fatigue window begins with).
TRANSIENT = 600.0
KICK = 0.06
WINDOW_PERIODS = 3.0


@dataclass(frozen=True)
@short_repr
class SpeedReference:
    """One grid speed: its static equilibrium (lift, (h, α), points, φ and dφ/dt at the points)
    and, where the uncontrolled motion keeps a cycle, the states at every control step of the
    window's last periods (``snapshots``) with the pitch samples of one period before each
    (``histories``), the cycle's half peak-to-peak (h, α) and angular frequency."""

    U_ratio: float
    lift_eq: float
    q_eq: np.ndarray
    xi_eq: np.ndarray
    phi_eq: np.ndarray
    cycle: bool
    amplitude_q: np.ndarray
    frequency: float
    snapshots: tuple
    histories: tuple


@dataclass(frozen=True)
@short_repr
class EnvelopeReference:
    """The grid's :class:`SpeedReference` s, and the equilibrium between them (cubic splines in
    U/U_F: the static equilibrium is a smooth function of the speed below divergence)."""

    speeds: tuple
    points: tuple
    history_length: int

    def nearest(self, U_ratio: float) -> SpeedReference:
        s = np.asarray(self.speeds)
        return self.points[int(np.argmin(np.abs(s - U_ratio)))]

    def equilibrium(self, U_ratio: float) -> dict:
        """The static equilibrium at ``U_ratio`` (between grid speeds, interpolated): lift_eq, q_eq,
        xi_eq, phi_eq."""
        s = np.asarray(self.speeds)
        out = {}
        for name in ("lift_eq", "q_eq", "xi_eq", "phi_eq"):
            y = np.array([getattr(p, name) for p in self.points])
            out[name] = CubicSpline(s, y, axis=0)(U_ratio)
        out["lift_eq"] = float(out["lift_eq"])
        return out


def envelope_reference(
    config: FlutterConfig,
    flutter_speed: float,
    speeds,
    segment_damping: float,
    substeps: int,
    period: float,
) -> EnvelopeReference:
    """The :class:`EnvelopeReference` of ``config`` (its U_star is ignored: each grid speed flies
    at U/U_F · ``flutter_speed``): the static equilibria, then one compiled run of every grid
    speed from its equilibrium with the pitch raised by :data:`KICK`, uncontrolled (the segment on
    ``segment_damping``), for :data:`TRANSIENT` time units, then :data:`WINDOW_PERIODS` periods of
    ``period`` sampled every control step (``substeps``)."""
    key = (config_key(config), float(flutter_speed), tuple(float(u) for u in speeds), float(segment_damping),
           int(substeps), float(period), TRANSIENT, KICK, WINDOW_PERIODS)  # fmt: skip
    hit = _REFERENCES.get(key)
    if hit is None:
        hit = _cache.load("v2_reference", key)
    if hit is None:
        hit = _envelope_reference(config, flutter_speed, speeds, segment_damping, substeps, period)
        _cache.store("v2_reference", key, hit)
    _REFERENCES[key] = hit
    return hit


_REFERENCES: dict = {}


def _envelope_reference(config, flutter_speed, speeds, segment_damping, substeps, period):
    speeds = tuple(float(u) for u in speeds)
    N = len(speeds)
    dt = config.dt
    statics, models = [], []
    for u in speeds:
        cfg = config.replace(U_star=u * flutter_speed)
        try:
            statics.append(static_reference(cfg))
        except SimulationError as exc:
            raise SimulationError(f"no static equilibrium at U/U_F = {u:g} (static divergence): {exc}") from None
        models.append(FlutterModel(cfg))
    run = uf.UnsteadyRun(models[0], N)
    phi_eq = []
    for e, (u, st, m) in enumerate(zip(speeds, statics, models, strict=True)):
        m.reset(perturbation=st.xi_eq - m.xi_star, section_state=(st.q_eq[0], st.q_eq[1], 0.0, 0.0))
        phi_eq.append(np.array(m.state.phi_points, dtype=float))
        m.reset(perturbation=st.xi_eq - m.xi_star, section_state=(st.q_eq[0], st.q_eq[1] + KICK, 0.0, 0.0))
        run.load(e, m)
        run.set_speed(e, u * flutter_speed)
    run.damping[:] = float(segment_damping)
    active = np.ones(N, dtype=bool)
    n_ctrl = int(math.ceil(WINDOW_PERIODS * period / (substeps * dt)))
    n_hist = int(round(period / dt))
    n_transient = int(round(TRANSIENT / (substeps * dt)))
    qrec = np.zeros((N, n_ctrl * substeps, 2))
    snaps = [[] for _ in range(N)]
    for j in range(n_transient + n_ctrl):
        if j >= n_transient:
            for e in range(N):
                snaps[e].append(snapshot(run, e))
        run.run(substeps, active)
        bad = np.flatnonzero(run.status != STATUS_OK)
        if bad.size:
            e = int(bad[0])
            raise SimulationError(
                f"the uncontrolled run at U/U_F = {speeds[e]:g} left the compiled path (status {int(run.status[e])}"
                f" at t = {run.fail[e, 0]:.6g}): no reference cycle there"
            )
        if j >= n_transient:
            i = (j - n_transient) * substeps
            qrec[:, i : i + substeps] = run.rec_q[:, :substeps]
    t = (np.arange(qrec.shape[1]) + 1) * dt
    points = []
    first_start = int(math.ceil(n_hist / substeps))  # a start needs one period of history before it
    for e, (u, st) in enumerate(zip(speeds, statics, strict=True)):
        a = qrec[e, :, 1]
        n_per = max(2, n_hist)
        first, last = np.ptp(a[:n_per]), np.ptp(a[-n_per:])
        w = crossing_frequency(t, a)
        cycle = bool(last >= 0.95 * first and last > 1e-5 and np.isfinite(w))
        if cycle:
            keep = range(first_start, n_ctrl)
            snap_e = tuple(snaps[e][j] for j in keep)
            hist_e = tuple(a[j * substeps - n_hist : j * substeps].copy() for j in keep)
            amp = 0.5 * np.ptp(qrec[e, -n_per:], axis=0)
        else:
            snap_e, hist_e, amp, w = (), (), np.array([0.0, 0.0]), float("nan")
        points.append(
            SpeedReference(
                U_ratio=u,
                lift_eq=float(st.lift_eq),
                q_eq=np.array(st.q_eq, dtype=float),
                xi_eq=np.array(st.xi_eq),
                phi_eq=phi_eq[e],
                cycle=cycle,
                amplitude_q=amp,
                frequency=float(w),
                snapshots=snap_e,
                histories=hist_e,
            )
        )
    return EnvelopeReference(speeds=speeds, points=tuple(points), history_length=n_hist)
