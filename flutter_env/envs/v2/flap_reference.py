"""``AirfoilFlutter-v2``'s reference over the flight envelope and its batched core.

:func:`flap_reference`: at each speed of a grid, the static equilibrium (the reward's L0, the
point the observation is taken about) and the uncontrolled limit cycle where there is one (the
attractor starts, with the pitch history that precedes each, for the fatigue window), in one
compiled flap run whose environments fly at the grid's speeds (cached per process and on disk).
:class:`FlapBatch`: N environments in one :class:`~flutter_env.models.unsteady.flap_fast.FlapRun`,
one call per control step, and the snapshots of an environment's state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from ... import _cache
from ..._repr import short_repr
from ..._status import STATUS_NON_FINITE, STATUS_OK, STATUS_PITCH, STATUS_TRANSPIRATION
from ...errors import SimulationError
from ...models.unsteady.flap_fast import FlapRun
from ...signals import crossing_frequency
from .flap_config import DT, flap_model, hinge_critical_damping, static_state

__all__ = ["FlapBatch", "FlapEnvelopeReference", "FlapSpeedReference", "FlapStepResult", "flap_reference"]

#: The uncontrolled transient before a grid speed's cycle is sampled (time units: about 55 flutter
#: periods), the pitch kick it starts from (rad) and the window's length in nominal periods (the
#: first is the history the later starts' fatigue window begins with).
TRANSIENT = 1000.0
KICK = 0.06
WINDOW_PERIODS = 3.0
#: The speed whose cycle's period is the nominal one (the fatigue window's length).
NOMINAL_SPEED = 1.1

_FIELDS = ("q", "qd", "qdd", "rhs", "circ", "G", "mom", "phi1", "phi0", "nstep", "sec_force", "lift", "moment")

STATUS_REASON = {
    STATUS_PITCH: "pitch_limit",
    STATUS_TRANSPIRATION: "transpiration_range",
    STATUS_NON_FINITE: "non_finite",
}


def snapshot(run: FlapRun, e: int) -> dict:
    """Environment e's state in ``run`` (copies of its arrays)."""
    return {f: np.copy(getattr(run, f)[e]) for f in _FIELDS}


def restore(run: FlapRun, e: int, snap: dict) -> None:
    """Put a :func:`snapshot` into environment e of ``run``."""
    for f in _FIELDS:
        getattr(run, f)[e] = snap[f]


@dataclass(frozen=True)
@short_repr
class FlapSpeedReference:
    """One grid speed: its static equilibrium (lift, (h, α, β), the state as a snapshot) and, where
    the uncontrolled motion keeps a cycle, the states at every control step of the window's last
    periods (``snapshots``) with the pitch samples of one nominal period before each
    (``histories``), the cycle's half peak-to-peak (h, α, β) and angular frequency."""

    U_ratio: float
    lift_eq: float
    q_eq: np.ndarray
    equilibrium: dict
    cycle: bool
    amplitude_q: np.ndarray
    frequency: float
    snapshots: tuple
    histories: tuple


@dataclass(frozen=True)
@short_repr
class FlapEnvelopeReference:
    """The grid's :class:`FlapSpeedReference` s, the equilibrium between them (cubic splines in
    U/U_F) and the nominal period (the fatigue window, in substeps)."""

    speeds: tuple
    points: tuple
    history_length: int
    period: float

    def nearest(self, U_ratio: float) -> FlapSpeedReference:
        s = np.asarray(self.speeds)
        return self.points[int(np.argmin(np.abs(s - U_ratio)))]

    def equilibrium(self, U_ratio: float) -> dict:
        """The static equilibrium at ``U_ratio`` (between grid speeds, interpolated): lift_eq, q_eq."""
        s = np.asarray(self.speeds)
        out = {}
        for name in ("lift_eq", "q_eq"):
            y = np.array([getattr(p, name) for p in self.points])
            out[name] = CubicSpline(s, y, axis=0)(U_ratio)
        out["lift_eq"] = float(out["lift_eq"])
        return out


def flap_reference(system, flutter_speed: float, speeds, substeps: int) -> FlapEnvelopeReference:
    """The :class:`FlapEnvelopeReference` of the flap ``system`` (each grid speed at U/U_F ·
    ``flutter_speed``): the static equilibria, then one compiled run of every grid speed from its
    equilibrium with the pitch raised by :data:`KICK`, uncontrolled (the hinge on its structural
    damping), for :data:`TRANSIENT` time units, then :data:`WINDOW_PERIODS` nominal periods
    sampled every control step (``substeps``)."""
    key = (repr(system), float(flutter_speed), tuple(float(u) for u in speeds), int(substeps), TRANSIENT, KICK,
           WINDOW_PERIODS, NOMINAL_SPEED)  # fmt: skip
    hit = _REFERENCES.get(key)
    if hit is None:
        hit = _cache.load("v2_flap_reference", key)
    if hit is None:
        hit = _flap_reference(system, flutter_speed, speeds, substeps)
        _cache.store("v2_flap_reference", key, hit)
    _REFERENCES[key] = hit
    return hit


_REFERENCES: dict = {}


def _flap_reference(system, flutter_speed, speeds, substeps):
    speeds = tuple(float(u) for u in speeds)
    N = len(speeds)
    model = flap_model(flutter_speed, system)
    model.reset(q=(0.0, system.section.alpha0, 0.0))
    run = FlapRun(model, N)
    for e, u in enumerate(speeds):
        run.load(e, model)
        run.set_speed(e, u * flutter_speed)
        static_state(run, e)
    statics = [snapshot(run, e) for e in range(N)]
    run.q[:, 1] += KICK
    active = np.ones(N, dtype=bool)
    n_transient = int(round(TRANSIENT / (substeps * DT)))
    tail = int(round(200.0 / (substeps * DT)))  # the transient's last 200 time units: the periods
    arec = np.zeros((N, tail * substeps))

    def advance(j):
        run.run(substeps, active)
        bad = np.flatnonzero(run.status != STATUS_OK)
        if bad.size:
            e = int(bad[0])
            raise SimulationError(
                f"the uncontrolled run at U/U_F = {speeds[e]:g} stopped (status {int(run.status[e])} at t ="
                f" {run.fail[e, 0]:.6g}): no reference cycle there"
            )

    for j in range(n_transient):
        advance(j)
        if j >= n_transient - tail:
            i = (j - (n_transient - tail)) * substeps
            arec[:, i : i + substeps] = run.rec_q[:, :substeps, 1]
    t_tail = (np.arange(arec.shape[1]) + 1) * DT
    nominal = int(np.argmin(np.abs(np.asarray(speeds) - NOMINAL_SPEED)))
    w_nom = crossing_frequency(t_tail, arec[nominal])
    if not np.isfinite(w_nom):
        raise SimulationError(f"no cycle at U/U_F = {speeds[nominal]:g}: the nominal period is undefined")
    period = 2.0 * math.pi / w_nom
    n_ctrl = int(math.ceil(WINDOW_PERIODS * period / (substeps * DT)))
    n_hist = int(round(period / DT))
    qrec = np.zeros((N, n_ctrl * substeps, 3))
    snaps = [[] for _ in range(N)]
    for j in range(n_ctrl):
        for e in range(N):
            snaps[e].append(snapshot(run, e))
        advance(j)
        qrec[:, j * substeps : (j + 1) * substeps] = run.rec_q[:, :substeps]
    t = (np.arange(qrec.shape[1]) + 1) * DT
    first_start = int(math.ceil(n_hist / substeps))
    points = []
    for e, u in enumerate(speeds):
        a = qrec[e, :, 1]
        first, last = np.ptp(a[:n_hist]), np.ptp(a[-n_hist:])
        w = crossing_frequency(t, a)
        cycle = bool(last >= 0.95 * first and last > 1e-5 and np.isfinite(w))
        if cycle:
            keep = range(first_start, n_ctrl)
            snap_e = tuple(snaps[e][j] for j in keep)
            hist_e = tuple(a[j * substeps - n_hist : j * substeps].copy() for j in keep)
            amp = 0.5 * np.ptp(qrec[e, -n_hist:], axis=0)
        else:
            snap_e, hist_e, amp, w = (), (), np.zeros(3), float("nan")
        st = statics[e]
        points.append(
            FlapSpeedReference(
                U_ratio=u,
                lift_eq=float(st["lift"]),
                q_eq=np.array(st["q"], dtype=float),
                equilibrium=st,
                cycle=cycle,
                amplitude_q=amp,
                frequency=float(w),
                snapshots=snap_e,
                histories=hist_e,
            )
        )
    return FlapEnvelopeReference(speeds=speeds, points=tuple(points), history_length=n_hist, period=period)


@dataclass
class FlapStepResult:
    n_done: np.ndarray  # (N,) substeps done
    mean_lift: np.ndarray
    mean_hinge: np.ndarray  # the aerodynamic hinge moment's mean
    mean_power: np.ndarray  # the damper's mean dissipated power c β̇²
    reason: list
    message: list
    alpha_samples: np.ndarray  # (N, n_sub) α per substep (nan past n_done)


class FlapBatch:
    """N environments of the flap configuration in one :class:`FlapRun`, each at its own speed
    (:meth:`set_speed`) with its own gust and hinge damper."""

    def __init__(self, system, flutter_speed: float, N: int, pitch_limit: float):
        self.system = system
        self.flutter_speed = float(flutter_speed)
        self.N = int(N)
        model = flap_model(flutter_speed, system)
        model.reset(q=(0.0, system.section.alpha0, 0.0))
        self._scales = (model.b, model.rho, model.U_inf)
        self.run = FlapRun(model, self.N, pitch_max=pitch_limit)
        self.pitch_limit = pitch_limit
        self.U_star = np.full(self.N, self.flutter_speed)

    def set_speed(self, e: int, U_star: float) -> None:
        """Environment e flies at ``U_star`` from its start state, the damper off (the starts'
        own: their accelerations are made consistent with the new springs and no damper)."""
        self.run.hinge_c[e] = 0.0
        self.run.set_speed(e, U_star)
        self.U_star[e] = float(U_star)

    def critical_damping(self, e: int) -> float:
        """The flap's critical damping 2 I_β ω_β at environment e's speed (model units)."""
        b, rho, U_inf = self._scales
        return hinge_critical_damping(self.system, b, rho, U_inf, float(self.U_star[e]))

    def set_gust(self, e: int, gust) -> None:
        self.run.set_gust(e, gust)

    def restore(self, e: int, snap: dict) -> None:
        restore(self.run, e, snap)

    def step(self, active, hinge_c, substeps: int) -> FlapStepResult:
        run, N = self.run, self.N
        run.hinge_c[:] = hinge_c
        run.run(substeps, active)
        n_done = run.n_done.copy()
        valid = np.arange(substeps)[None, :] < n_done[:, None]
        lift = np.where(valid, run.rec_lift[:, :substeps], 0.0)
        hinge = np.where(valid, run.rec_hinge[:, :substeps], 0.0)
        bd = np.where(valid, run.rec_qd[:, :substeps, 2], 0.0)
        alpha = np.where(valid, run.rec_q[:, :substeps, 1], np.nan)
        cnt = np.maximum(n_done, 1)
        mean_lift = np.where(n_done > 0, lift.sum(axis=1) / cnt, run.lift)
        reason = [None] * N
        message = [None] * N
        for e in np.flatnonzero(active):
            code = int(run.status[e])
            if code == STATUS_OK:
                continue
            reason[e] = STATUS_REASON.get(code, "solver_error")
            t, value, a = run.fail[e, 0], run.fail[e, 2], run.fail[e, 3]
            if code == STATUS_PITCH:
                message[e] = (
                    f"the pitch left the limit at t = {t:.6g}: |α - α0| = {math.degrees(value):.4g} deg exceeds"
                    f" {math.degrees(self.pitch_limit):.4g} deg (α = {math.degrees(a):.4g} deg)"
                )
            elif code == STATUS_TRANSPIRATION:
                message[e] = (
                    f"the flap turned a panel by {value:.4g} rad at t = {t:.6g}, beyond the transpiration form's"
                    " range of 0.5 rad (MAX_ROTATION)"
                )
            else:
                message[e] = f"the state turned non-finite at t = {t:.6g} (α = {a!r})"
        return FlapStepResult(
            n_done=n_done,
            mean_lift=mean_lift,
            mean_hinge=hinge.sum(axis=1) / cnt,
            mean_power=(hinge_c[:, None] * bd * bd).sum(axis=1) / cnt,
            reason=reason,
            message=message,
            alpha_samples=alpha,
        )
