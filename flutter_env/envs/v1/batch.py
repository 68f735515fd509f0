"""The batched core of the v1 envs: N environments of one configuration in one compiled
run (:class:`~flutter_env.models.unsteady.fast.UnsteadyRun`), one call per control step,
each with its own dense-reference model for the rare substep the compiled path hands back;
and the snapshots of a run's per-environment state (the envs' starts)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..._status import STATUS_FALLBACK, STATUS_OK, STATUS_PITCH
from ...models import FlutterConfig, FlutterModel
from ...models.unsteady import fast as uf
from .config import STATUS_REASON, TERMINATION_REASONS

__all__ = ["Batch", "StepResult", "restore", "snapshot"]

_FIELDS = (
    "xi",
    "v",
    "q",
    "qd",
    "qdd",
    "gamma",
    "circ",
    "G",
    "mom",
    "phi1",
    "phi0",
    "nstep",
    "point_load",
    "sec_force",
    "lift",
    "moment",
    "phi_pts",
    "dphi_pts",
)


def snapshot(run, e: int) -> dict:
    """Environment e's state in ``run`` (copies of its arrays)."""
    return {f: np.copy(getattr(run, f)[e]) for f in _FIELDS}


def restore(run, e: int, snap: dict) -> None:
    """Put a :func:`snapshot` into environment e of ``run``."""
    for f in _FIELDS:
        getattr(run, f)[e] = snap[f]


@dataclass
class StepResult:
    n_done: np.ndarray  # (N,) substeps done
    mean_lift: np.ndarray
    pitch_ms: np.ndarray  # ⟨((α - α_eq)/A_α)²⟩ over the substeps
    mean_force: np.ndarray  # (N, k) complex, the actuator's mean force
    mean_power: np.ndarray  # (N, k) ⟨Re(F̄ v)⟩ of the actuator
    cost: np.ndarray  # ⟨(|F|/F_max)²⟩ of the commanded force (forcing)
    reason: list
    message: list
    alpha_samples: np.ndarray  # (N, n_sub) α per substep (nan past n_done)


class Batch:
    """N environments of one v1 configuration in one UnsteadyRun; each env has its own
    dense-reference model for the rare substep the compiled path hands back."""

    def __init__(self, config: FlutterConfig, N: int, pitch_limit: float):
        self.config = config
        self.N = N
        first = FlutterModel(config)
        if not first.compiled:
            raise ValueError("the v1 configuration must run on the compiled path (solver='fast', wake='body')")
        # each env's dense model, made when first needed (a substep handed back, a failure's
        # message, a frame): a model costs about 0.1 s to make
        self._models = [first] + [None] * (N - 1)
        self._speeds = [config.U_star] * N
        self._gusts = [None] * N
        self.run = uf.UnsteadyRun(first, N, pitch_max=pitch_limit)
        self.k = first.k
        self.pitch_limit = pitch_limit

    def model(self, e: int):
        """Environment e's dense model (at its speed, with its gust)."""
        m = self._models[e]
        if m is None or m.config.U_star != self._speeds[e]:
            cfg = self.config if self._speeds[e] == self.config.U_star else self.config.replace(U_star=self._speeds[e])
            m = self._models[e] = FlutterModel(cfg)
        m.gust = self._gusts[e]
        return m

    def set_speed(self, e: int, U_star: float) -> None:
        """Environment e flies at U/(b ω_α) = ``U_star`` (the v2 envelope): the compiled run's
        springs (:meth:`UnsteadyRun.set_speed`) and its dense model's speed."""
        self.run.set_speed(e, U_star)
        self._speeds[e] = float(U_star)

    def restore(self, e: int, snap: dict) -> None:
        restore(self.run, e, snap)

    def snapshot(self, e: int) -> dict:
        return snapshot(self.run, e)

    def set_gust(self, e: int, gust) -> None:
        """Environment e's gust (a :class:`~flutter_env.aero.inflow.Gust` or None), for the
        compiled run and the env's own dense model alike."""
        self.run.set_gust(e, gust)
        self._gusts[e] = gust

    def load_model(self, e: int, model) -> None:
        self.run.load(e, model)

    def step(self, active, c_total, c_ctrl, force, substeps, alpha_eq, pitch_scale, F_max) -> StepResult:
        run, N, k = self.run, self.N, self.k
        v_prev = run.v.copy()
        run.damping[:] = c_total
        run.force[:] = force
        run.run(substeps, active)
        n_done = run.n_done.copy()
        lift = np.full((N, substeps), np.nan)
        alpha = np.full((N, substeps), np.nan)
        vh = np.zeros((N, substeps + 1, k), dtype=complex)
        vh[:, 0] = v_prev
        reason = [None] * N
        message = [None] * N
        for e in np.flatnonzero(active):
            nd = int(n_done[e])
            lift[e, :nd] = run.rec_lift[e, :nd]
            alpha[e, :nd] = run.rec_q[e, :nd, 1]
            vh[e, 1 : nd + 1] = run.rec_v[e, :nd]
            code = int(run.status[e])
            if code == STATUS_OK:
                continue
            model = self.model(e)
            run.store(e, model)
            if code == STATUS_FALLBACK:
                # a refused low-rank update: the env's own model takes the rest of its substeps
                res = model.advance(substeps - nd, damping=c_total[e], force=force[e])
                m = res.n_done
                lift[e, nd : nd + m] = res.lift
                alpha[e, nd : nd + m] = res.q[:, 1]
                vh[e, nd + 1 : nd + m + 1] = res.v_half
                n_done[e] = nd + m
                self.run.load(e, model)
                if res.status != "ok":
                    reason[e], message[e] = _failure(model, res.reason, res.message, self.pitch_limit)
                continue
            if code == STATUS_PITCH:
                a = float(run.q[e, 1])
                reason[e] = "pitch_limit"
                message[e] = (
                    f"the pitch left the inviscid model's range at t = {model.state.t:.6g}: |α - α0| would exceed "
                    f"{math.degrees(self.pitch_limit):.4g} deg (α = {math.degrees(a):.4g} deg)"
                )
                continue
            res = model.advance_dense(1, damping=c_total[e], force=force[e])
            reason[e] = STATUS_REASON.get(code, "solver_error")
            message[e] = res.message or f"the compiled step stopped with status {code} at t = {model.state.t:.6g}"
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            # an env stopped before its first substep has an all-NaN row: np.where takes
            # its fallback there, and nanmean's "Mean of empty slice" is not news
            warnings.simplefilter("ignore", RuntimeWarning)
            mean_lift = np.where(n_done > 0, np.nanmean(np.where(np.isnan(lift), np.nan, lift), axis=1), run.lift)
            x = (alpha - alpha_eq) / pitch_scale
            pitch_ms = np.where(n_done > 0, np.nanmean(x**2, axis=1), 0.0)
        # the actuator's force and power at the substeps' time centres t_n
        vc = 0.5 * (vh[:, :-1] + vh[:, 1:])
        first = run.nstep - n_done == 0
        vc[first, 0] = vh[first, 0]
        valid = np.arange(substeps)[None, :] < n_done[:, None]
        applied = force[:, None, :] - c_ctrl[:, None, :] * vc
        applied = np.where(valid[:, :, None], applied, 0)
        cnt = np.maximum(n_done, 1)[:, None]
        mean_force = applied.sum(axis=1) / cnt
        mean_power = (np.conj(applied) * vc).real.sum(axis=1) / cnt
        cmd = np.abs(force) ** 2 / F_max**2
        cost = np.where(n_done > 0, cmd.mean(axis=1), 0.0)
        return StepResult(
            n_done=n_done,
            mean_lift=np.nan_to_num(mean_lift, nan=0.0),
            pitch_ms=np.nan_to_num(pitch_ms, nan=0.0),
            mean_force=mean_force,
            mean_power=mean_power,
            cost=cost,
            reason=reason,
            message=message,
            alpha_samples=alpha,
        )


def _failure(model, reason, message, pitch_limit):
    if reason == "pitch_range":
        reason = "pitch_limit"
    if reason not in TERMINATION_REASONS:
        reason = "solver_error"
    return reason, message
