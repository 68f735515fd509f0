"""The v1 envs' reference: the static equilibrium of a configuration and its uncontrolled
limit cycle (the reward's L0, the observations' offsets and scales, the attractor starts),
each cached per process; and the measurement of the coupled model's flutter speed."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ... import _cache
from ..._repr import short_repr
from ..._status import STATUS_OK
from ...errors import SimulationError
from ...models import FlutterConfig, FlutterModel
from ...models.unsteady import fast as uf
from ...signals import crossing_frequency, matrix_pencil
from ..base import config_key
from .batch import snapshot
from .config import (
    DEFAULT_SEGMENT_DAMPING,
    DEFAULT_SUBSTEPS,
    REFERENCE_PERIODS,
    REFERENCE_TRANSIENT,
    V1_FLUTTER_SPEED,
    v1_config,
)

__all__ = [
    "NoCycleError",
    "ReferenceCycle",
    "StaticReference",
    "measure_flutter_speed",
    "reference_cycle",
    "static_reference",
]


class NoCycleError(SimulationError):
    """The uncontrolled motion has no limit cycle to sample: it decays to the static
    equilibrium (below the flutter speed) or keeps changing over the window."""


@dataclass(frozen=True)
@short_repr
class ReferenceCycle:
    """The static equilibrium and the uncontrolled limit cycle of one configuration:
    the reference of the v1 envs' rewards, observations and starts.

    lift_eq : the static equilibrium's lift (L0 of the reward); lift_rigid the steady
    lift of the undeformed airfoil held at α0. q_eq, xi_eq : the equilibrium's (h, α)
    and points. Means, half peak-to-peak amplitudes and the angular frequency ω of
    the cycle over its window; ``snapshots`` the states at every control step there.
    """

    lift_eq: float
    lift_rigid: float
    q_eq: np.ndarray
    xi_eq: np.ndarray
    xi_star: np.ndarray
    normal_stiffness: float
    mean_q: np.ndarray
    amplitude_q: np.ndarray
    mean_xi: np.ndarray
    mean_phi: np.ndarray
    std_phi: np.ndarray
    mean_lift: float
    lift_amplitude: float
    frequency: float
    snapshots: tuple
    transient: float
    window: float

    @property
    def period(self) -> float:
        return 2 * math.pi / self.frequency

    @property
    def pitch_amplitude(self) -> float:
        return float(self.amplitude_q[1])

    @property
    def plunge_amplitude(self) -> float:
        return float(self.amplitude_q[0])


_REFERENCES: dict = {}


@dataclass(frozen=True)
@short_repr
class StaticReference:
    """The static equilibrium of one configuration (:meth:`UnsteadyFlutterModel.equilibrium`):
    its lift (L0 of the reward), (h, α), points, and the segment's normal stiffness there;
    ``lift_rigid`` the steady lift of the undeformed airfoil held at α0."""

    lift_eq: float
    lift_rigid: float
    q_eq: np.ndarray
    xi_eq: np.ndarray
    xi_star: np.ndarray
    normal_stiffness: float
    snapshots: tuple = ()


def static_reference(config: FlutterConfig) -> StaticReference:
    """The :class:`StaticReference` of ``config`` (cached per process and on disk); raises
    SimulationError (EquilibriumError) when there is none: static divergence."""
    key = ("static", config_key(config))
    if key in _REFERENCES:
        return _REFERENCES[key]
    cached = _cache.load("v1_reference", key)
    if cached is not None:
        _REFERENCES[key] = cached
        return cached
    model = FlutterModel(config)
    eq = model.equilibrium(full=True)
    k = model.k
    # the equilibrium's lift: the stepper's own at the fixed point
    model.set_state_vector(eq.state)
    model.advance(1)
    out = StaticReference(
        lift_eq=float(model.state.lift),
        lift_rigid=float(model.steady_lift),
        q_eq=np.array(eq.q, dtype=float),
        xi_eq=np.array(eq.xi),
        xi_star=np.array(model.xi_star),
        normal_stiffness=float(np.abs(np.diag(eq.stiffness)[k : 2 * k]).mean()),  # ∂F_y/∂y per point
    )
    _REFERENCES[key] = out
    _cache.store("v1_reference", key, out)
    return out


def reference_cycle(
    config: FlutterConfig,
    segment_damping: float = DEFAULT_SEGMENT_DAMPING,
    substeps: int = DEFAULT_SUBSTEPS,
    transient: float = REFERENCE_TRANSIENT,
    periods: float = REFERENCE_PERIODS,
) -> ReferenceCycle:
    """The :class:`ReferenceCycle` of ``config`` (cached per process and on disk,
    :mod:`flutter_env._cache`): the static
    equilibrium (:meth:`UnsteadyFlutterModel.equilibrium`), then an uncontrolled run
    (the segment on its structural damping) from it with the pitch raised by 0.06 rad,
    ``transient`` time units, then ``periods`` periods sampled every control step.

    Raises SimulationError when there is no static equilibrium (static divergence)
    or the uncontrolled run leaves the model (no bounded cycle to start on)."""
    key = (config_key(config), float(segment_damping), int(substeps), float(transient), float(periods))
    cached = _REFERENCES.get(key)
    if cached is None:
        cached = _cache.load("v1_reference", key)
    if cached is not None:
        _REFERENCES[key] = cached
        if isinstance(cached, NoCycleError):
            raise cached
        return cached
    try:
        ref = _reference_cycle(config, segment_damping, substeps, transient, periods)
    except NoCycleError as exc:  # (remembered too: it is a measured property of the configuration)
        _REFERENCES[key] = exc
        _cache.store("v1_reference", key, exc)
        raise
    _REFERENCES[key] = ref
    _cache.store("v1_reference", key, ref)
    return ref


def _reference_cycle(config, segment_damping, substeps, transient, periods) -> ReferenceCycle:
    st = static_reference(config)
    model = FlutterModel(config)
    k = model.k
    model.reset(perturbation=st.xi_eq - model.xi_star, section_state=(st.q_eq[0], st.q_eq[1] + 0.06, 0.0, 0.0))
    dt = config.dt
    c = np.full(k, float(segment_damping))
    res = model.advance(int(round(transient / dt)), damping=c)
    if res.status != "ok":
        raise SimulationError(f"the uncontrolled v1 run did not settle on a bounded cycle: {res.message}")
    # one period's guess from the transient's last part
    tail = slice(res.n_done // 2, None)
    w = crossing_frequency(res.t[tail], res.q[tail, 1])
    if not np.isfinite(w):
        raise NoCycleError(
            "the uncontrolled v1 run has no oscillation to sample (the section is below its flutter speed "
            f"or the cycle decayed): pitch {np.degrees(res.q[-1, 1]):.3g} deg at t = {res.t[-1]:.6g}"
        )
    interval = substeps * dt
    n_ctrl = int(math.ceil(periods * 2 * math.pi / w / interval))
    run = uf.UnsteadyRun(model, 1)
    run.load(0, model)
    run.damping[0] = c
    active = np.ones(1, dtype=bool)
    snaps, t_rec, q_rec, xi_rec, phi_rec, lift_rec = [], [], [], [], [], []
    for j in range(n_ctrl):
        snaps.append(snapshot(run, 0))
        run.run(substeps, active)
        if int(run.status[0]) != STATUS_OK:
            raise SimulationError(f"the uncontrolled v1 cycle left the compiled path (status {int(run.status[0])})")
        t_rec.append(transient + (j * substeps + np.arange(1, substeps + 1)) * dt)
        q_rec.append(run.rec_q[0, :substeps].copy())
        xi_rec.append(run.rec_xi[0, :substeps].copy())
        phi_rec.append(run.rec_phi[0, :substeps].copy())
        lift_rec.append(run.rec_lift[0, :substeps].copy())
    t = np.concatenate(t_rec)
    q = np.concatenate(q_rec)
    xi = np.concatenate(xi_rec)
    phi = np.concatenate(phi_rec)
    lift = np.concatenate(lift_rec)
    # a limit cycle keeps its amplitude over the window (a decaying transient does not)
    n_per = max(2, int(round(2 * math.pi / w / dt)))
    first, last = np.ptp(q[:n_per, 1]), np.ptp(q[-n_per:, 1])
    if not last >= 0.95 * first or last < 1e-5:
        raise NoCycleError(
            f"the uncontrolled v1 run has no oscillation to sample that keeps its amplitude: pitch range "
            f"{math.degrees(first):.3g} deg over the window's first period, {math.degrees(last):.3g} deg over its "
            f"last (U_star = {config.U_star:.4g}; below the flutter speed the motion decays)"
        )
    ref = ReferenceCycle(
        lift_eq=st.lift_eq,
        lift_rigid=st.lift_rigid,
        q_eq=st.q_eq,
        xi_eq=st.xi_eq,
        xi_star=st.xi_star,
        normal_stiffness=st.normal_stiffness,
        mean_q=q.mean(axis=0),
        amplitude_q=0.5 * np.ptp(q, axis=0),
        mean_xi=xi.mean(axis=0),
        mean_phi=phi.mean(axis=0),
        std_phi=np.maximum(phi.std(axis=0), 1e-9),
        mean_lift=float(lift.mean()),
        lift_amplitude=float(0.5 * np.ptp(lift)),
        frequency=crossing_frequency(t, q[:, 1]),
        snapshots=tuple(snaps),
        transient=float(transient),
        window=float(n_ctrl * interval),
    )
    return ref


def measure_flutter_speed(
    U_stars=(6.05, 6.15, 6.25, 6.35), kick: float = 0.003, duration: float = 900.0, **design
) -> tuple[float, list]:
    """U_F/(b ω_α) of the v1 coupled model: the growth rate of the flutter mode at
    each U* of ``U_stars`` (uncontrolled runs from the static equilibrium with the
    pitch raised by ``kick`` rad, the segment on its structural damping; β_α = 0, so
    the motion is linear), fitted by the matrix pencil on α and h over the run less
    its first 150 time units; the zero of the rates by a quadratic through the bracketing
    speeds and the nearer neighbour (linear where there is none).

    Returns (U_F*, [(U*, rate, ω) ...]), rates and ω per time unit."""
    damping = design.pop("segment_damping", DEFAULT_SEGMENT_DAMPING)
    rates = []
    for Us in U_stars:
        cfg = v1_config(U_ratio=Us / V1_FLUTTER_SPEED, beta_alpha=0.0, **design)
        model = FlutterModel(cfg)
        eq = model.equilibrium(full=True)
        model.reset(perturbation=eq.xi - model.xi_star, section_state=(eq.q[0], eq.q[1] + kick, 0.0, 0.0))
        res = model.advance(int(round(duration / cfg.dt)), damping=damping)
        if res.status != "ok":
            raise SimulationError(f"U* = {Us}: {res.message}")
        every = 10
        keep = slice(int(150 / cfg.dt), None, every)
        y = np.vstack([res.q[keep, 1] - eq.q[1], res.q[keep, 0] - eq.q[0]])
        y = y / np.abs(y).max(axis=1, keepdims=True)
        poles, _, _ = matrix_pencil(y, every * cfg.dt, order=4)
        osc = poles[(poles.imag > 0.02) & (poles.imag < 0.5)]
        p = osc[np.argmax(osc.real)]
        rates.append((float(Us), float(p.real), float(p.imag)))
    r = np.array([x[1] for x in rates])
    s = np.array([x[0] for x in rates])
    cross = np.flatnonzero((r[:-1] < 0) & (r[1:] >= 0))
    if cross.size == 0:
        raise ValueError(f"no zero crossing of the growth rate in U* = {list(U_stars)}: rates {r.tolist()}")
    i = int(cross[0])
    # a quadratic through the bracket and its nearer neighbour (the rate curves near the zero)
    j = [i - 1, i, i + 1] if i > 0 and (i + 2 >= s.size or abs(r[i - 1]) < abs(r[i + 2])) else [i, i + 1, i + 2]
    j = [m for m in j if 0 <= m < s.size]
    if len(j) == 3:
        roots = np.roots(np.polyfit(s[j], r[j], 2))
        roots = roots[np.isreal(roots)].real
        roots = roots[(roots >= s[i]) & (roots <= s[i + 1])]
        if roots.size == 1:
            return float(roots[0]), rates
    return float(s[i] - r[i] * (s[i + 1] - s[i]) / (r[i + 1] - r[i])), rates
