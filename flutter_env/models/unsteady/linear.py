"""Linear stability of the flutter model on the unsteady flow (``aero="unsteady"``):
the one-step map with the flow's memory, its eigenvalues, and the structural
modes among them.

The map. One step of the model is a map x ↦ M(x) of its whole state
(:mod:`flutter_env.models.unsteady.map`): the points (ξ, v), the section (q, q̇),
the lagged loads, and the flow's memory — the bound circulation, the wake
slots, the far wake's moments and φ at t_n and t_{n-1} (BDF2). Its fixed point
x* is the static equilibrium (:func:`~flutter_env.models.unsteady.map.static_equilibrium`).
The Jacobian ∂M/∂x at x* is taken by central differences, one environment of
the compiled path per perturbed component (2n one-step evaluations in one
batched call, n ≈ 570 for the default segment), with steps ``rel_step`` times
each block's size (default 1e-4: the rates agree to 1e-4 of themselves for
steps 3e-5 to 3e-4; at 1e-5 rounding moves them by 2e-3) (lengths by the displacement bound, velocities by it times
the fastest rod frequency, loads by E, circulations and potentials by U∞b;
the flow's blocks enter the step linearly or quadratically, so central
differences are exact for them up to rounding). Each eigenvalue μ gives a
growth rate σ = ln|μ|/Δt and an angular frequency ω = |arg μ|/Δt (per time unit).

Which modes are structural. Most eigenvalues belong to the flow's memory
(the wake's shift register, the far-wake filter, BDF2's history): real or
complex, inside the unit circle, a few at |μ| = 1 (what Kelvin's theorem
conserves). The structural modes are chosen by their participation factors
(I. J. Pérez-Arriaga, G. C. Verghese & F. C. Schweppe, IEEE Trans. PAS 101,
1982): for a right eigenvector r and left eigenvector l of μ, p_j = l̄_j r_j /
(lᴴ r) is the share of state j in the mode; Σ_j p_j = 1, and p does not depend
on the units of the states (a diagonal scaling multiplies r_j and divides l_j).
The structural share of a mode is Σ_S |p_j| / Σ_j |p_j|, S the structural
states (ξ, v, and the section's q, q̇): in [0, 1], and unlike Re Σ_S p_j it
stays large for both of two modes near coalescence (the section near flutter,
where their eigenvectors are nearly parallel and the signed sums reach +2 and
-1). The modes are taken in decreasing structural share, a complex pair as
one, until they span as many dimensions as the structure has states (4 per
point, 4 for the section): the structure's own modes, continued into the
flow. ``selection_margin`` (the smallest share taken less the largest left
out) says how clear the choice was: measured 0.99 for the default segment
(shares 1.000 and 0.9997 against 0.01), 0.29 for the Lee-Price-Wong section
near flutter (its modes share 0.41-0.45 with the far wake's slow real modes,
whose time scale is the section's: the reduced frequency is about 0.1). For
U∞ → 0 the chosen frequencies tend to the in-vacuo ones (the rods'
√(λ(K)/m), the section's with the fluid's apparent mass), which the tests check.

Speeds (:func:`speed_config`). A sweep over U∞ (``critical_speed``) keeps the
structure fixed: E, m, and for the typical section ω_α (so U_star =
U∞/(b ω_α) moves with U∞), and uses the configuration's Δt, shortened where
U∞Δt would exceed the wake's bound 0.1 b.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
from scipy.optimize import brentq, linear_sum_assignment

from ..._repr import short_repr
from ...errors import SimulationError
from ...signals import matrix_pencil
from ..config import FlutterConfig
from ..modes import LinearModes
from . import fast as uf
from .map import OneStepMap, StateLayout, StaticEquilibrium, _state_scales, static_equilibrium
from .model import UnsteadyFlutterModel

__all__ = [
    "SAMPLES_PER_PERIOD",
    "SimulatedRate",
    "UnsteadyLinearModes",
    "WAKE_STEP_BOUND",
    "map_jacobian",
    "mode_state",
    "participation_factors",
    "select_structural",
    "simulated_rate",
    "speed_config",
    "structural_share",
    "unsteady_linear_modes",
]

#: U∞Δt ≤ WAKE_STEP_BOUND · b (the body-frame wake's slot length; aero.unsteady's max_step)
WAKE_STEP_BOUND = 0.1


# ---------------------------------------------------------------------------
# Configurations along a speed sweep
# ---------------------------------------------------------------------------


def speed_config(config: FlutterConfig, U_inf: float, dt: float | None = None) -> FlutterConfig:
    """``config`` at free-stream speed ``U_inf`` with the structure held (module docstring):
    for the typical section U_star = U∞/(b ω_α) with the ω_α of ``config``; Δt = ``dt``,
    or the configuration's shortened to WAKE_STEP_BOUND·b/U∞ where U∞Δt would exceed it."""
    if config.aero != "unsteady":
        raise ValueError(f'speed_config is for aero="unsteady" configurations, got aero={config.aero!r}')
    U = float(U_inf)
    if not (np.isfinite(U) and U > 0):
        raise ValueError(
            f"U_inf must be finite and > 0 on the unsteady flow (the wake's slots are U∞Δt long), got {U_inf!r}"
        )
    b = config.semichord
    if dt is None:
        dt = min(config.dt, WAKE_STEP_BOUND * b / U)
    changes = {"U_inf": U, "dt": float(dt)}
    if config.structure == "typical_section":
        omega_alpha = config.U_inf / (b * config.U_star)
        changes["U_star"] = U / (b * omega_alpha)
    return config.replace(**changes)


# ---------------------------------------------------------------------------
# Jacobian, participation, selection
# ---------------------------------------------------------------------------


def map_jacobian(step_map: OneStepMap, x0, rel_step: float = 1e-4, damping=None, force=None) -> np.ndarray:
    """∂M/∂x at x0 by central differences, all 2n evaluations in one batched call
    (steps: ``rel_step`` times each state's size, module docstring)."""
    rel_step = float(rel_step)
    if not (np.isfinite(rel_step) and 0 < rel_step < 1e-2):
        raise ValueError(f"rel_step must lie in (0, 1e-2), got {rel_step!r}")
    x0 = np.asarray(x0, dtype=float)
    n = step_map.layout.n
    h = rel_step * _state_scales(step_map.model, step_map.layout)
    X = np.vstack([x0 + np.diag(h), x0 - np.diag(h)])
    Y = step_map(X, damping=damping, force=force)
    return (Y[:n] - Y[n:]).T / (2.0 * h)


def participation_factors(J: np.ndarray):
    """Eigenvalues μ, right and left eigenvectors (columns, lᴴ r = 1) and the
    participation factors P[j, i] = l̄_ji r_ji of state j in mode i (module docstring).

    A defective eigenvalue (a Jordan block: lᴴ r = 0, e.g. the flow's repeated μ = 0 of
    the history copies) has no participation factors: its column of P is NaN, and
    :func:`structural_share` gives it share 0."""
    mu, left, right = scipy.linalg.eig(J, left=True, right=True)
    norm = np.sum(np.conj(left) * right, axis=0)
    defective = np.abs(norm) <= 1e-12 * np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0)
    left = left / np.conj(np.where(defective, 1.0, norm))
    P = np.conj(left) * right
    P[:, defective] = np.nan
    return mu, right, left, P


def structural_share(P: np.ndarray, layout: StateLayout) -> np.ndarray:
    """Σ_S |P_ji| / Σ_j |P_ji| per mode i, S the structural states (module docstring); 0 for a
    defective eigenvalue (no participation factors, :func:`participation_factors`)."""
    A = np.abs(P)
    share = A[layout.mask("structure")].sum(axis=0) / A.sum(axis=0)
    return np.where(np.isnan(share), 0.0, share)


def select_structural(mu: np.ndarray, participation: np.ndarray, n_structural: int, imag_tol: float = 1e-12):
    """Indices of the structural eigenvalues: by decreasing structural participation
    (per eigenvalue, shape (n,)), a complex-conjugate pair as one, until they span
    ``n_structural`` dimensions. Returns (indices, margin): margin is the smallest
    participation taken less the largest left out."""
    mu = np.asarray(mu)
    part = np.asarray(participation, dtype=float)
    n = mu.size
    if not 0 < n_structural <= n:
        raise ValueError(f"n_structural must lie in 1..{n}, got {n_structural!r}")
    is_real = np.abs(mu.imag) <= imag_tol * np.maximum(1.0, np.abs(mu))
    # one entry per mode: a real eigenvalue, or the upper member of a pair (its conjugate beside it)
    used = np.zeros(n, dtype=bool)
    modes = []
    for i in range(n):
        if used[i]:
            continue
        if is_real[i]:
            modes.append((i,))
            used[i] = True
            continue
        cand = np.flatnonzero(~used & ~is_real)
        cand = cand[cand != i]
        j = cand[np.argmin(np.abs(mu[cand] - np.conj(mu[i])))]
        used[i] = used[j] = True
        modes.append((i, j) if mu[i].imag > 0 else (j, i))
    score = np.array([part[list(m)].mean() for m in modes])
    order = np.argsort(-score, kind="stable")
    taken, dims = [], 0
    for o in order:
        size = len(modes[o])
        if dims + size <= n_structural:
            taken.append(o)
            dims += size
        if dims == n_structural:
            break
    left_out = np.setdiff1d(np.arange(len(modes)), taken)
    margin = float(score[taken].min() - (score[left_out].max() if left_out.size else 0.0))
    idx = np.array([i for o in taken for i in modes[o]], dtype=int)
    return idx, margin


# ---------------------------------------------------------------------------
# Modes
# ---------------------------------------------------------------------------


@dataclass
@short_repr
class UnsteadyLinearModes(LinearModes):
    """:class:`~flutter_env.analysis.linear.LinearModes` of the unsteady model: its
    fields hold the **structural** modes only (module docstring), in the full state x
    (:class:`~flutter_env.models.unsteady.map.StateLayout`).

    Further attributes
    ------------------
    participation : (n_osc,) — the structural share of each oscillatory mode (:func:`structural_share`).
    real_participation : (n_real,) — that of each real structural eigenvalue.
    left_vectors : (n, n_osc) — left eigenvectors of the oscillatory modes (lᴴ r = 1).
    real_vectors : (n, n_real) — right eigenvectors of the real structural eigenvalues.
    flow_eigenvalues : complex — every eigenvalue not chosen (the flow's memory).
    selection_margin : float — smallest participation taken less the largest left out.
    layout : StateLayout
    static : StaticEquilibrium — the fixed point (ξ, the section's q, the full state).
    """

    participation: np.ndarray = field(default_factory=lambda: np.zeros(0))
    real_participation: np.ndarray = field(default_factory=lambda: np.zeros(0))
    left_vectors: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    real_vectors: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    flow_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    selection_margin: float = np.nan
    layout: StateLayout | None = field(default=None, repr=False)
    static: StaticEquilibrium | None = field(default=None, repr=False)

    @property
    def max_growth_rate(self) -> float:
        """The largest growth rate of the structural modes, oscillatory or real (1/time)."""
        rates = [*self.growth_rate]
        rates += [np.log(abs(m)) / self.dt for m in self.real_eigenvalues if m != 0]
        return float(max(rates)) if rates else -np.inf

    @property
    def max_flow_growth_rate(self) -> float:
        """ln(max |μ|)/Δt over the flow's own eigenvalues (≤ 0 for a stable wake)."""
        mu = np.abs(self.flow_eigenvalues)
        return float(np.log(mu.max()) / self.dt) if mu.size else -np.inf

    @property
    def real_growth_rate(self) -> np.ndarray:
        """ln|μ|/Δt of the real structural eigenvalues (a positive μ > 1: static divergence)."""
        return np.log(np.abs(self.real_eigenvalues)) / self.dt

    @property
    def section_equilibrium(self) -> np.ndarray:
        """The section's static (h, α) (zeros for the segment alone)."""
        return self.static.q.copy()

    def summary(self) -> str:
        rows = [
            f"U∞ = {self.U_inf:g}, Δt = {self.dt:g}, ξ_eq = {np.round(self.equilibrium, 8)}"
            f", selection margin {self.selection_margin:.3f}"
        ]
        for g, w, p in zip(self.growth_rate, self.angular_frequency, self.participation, strict=True):
            rows.append(f"  mode: growth {g:+.6e} /time, ω = {w:.6f} rad/time (structural share {p:.4f})")
        for mu, p in zip(self.real_eigenvalues, self.real_participation, strict=True):
            rows.append(f"  real μ = {mu:+.10f} (growth {np.log(abs(mu)) / self.dt:+.3e}, share {p:.4f})")
        rows.append(f"  flow modes: largest growth {self.max_flow_growth_rate:+.3e} /time")
        return "\n".join(rows)


def unsteady_linear_modes(
    config: FlutterConfig,
    damping=0.0,
    *,
    model=None,
    equilibrium: StaticEquilibrium | None = None,
    rel_step: float = 1e-4,
    force=None,
    step_map: OneStepMap | None = None,
) -> UnsteadyLinearModes:
    """The structural modes of the linearised one-step map of an ``aero="unsteady"``
    configuration at its static equilibrium (module docstring).

    Parameters
    ----------
    config : FlutterConfig with ``aero="unsteady"`` and the body-frame wake.
    damping : float or (k,) array — the damping control c ≥ 0 held.
    model : UnsteadyFlutterModel, optional — a model of ``config`` to reuse.
    equilibrium : StaticEquilibrium, optional — the fixed point, if known.
    rel_step : float — the finite-difference step, relative to each state's size.
    force : complex or (k,) complex, optional — a constant commanded force, held.
    step_map : OneStepMap, optional — a batched map of ``model`` to reuse.
    """
    if not isinstance(config, FlutterConfig):
        raise ValueError(f"config must be a FlutterConfig, got {type(config).__name__}")
    if config.aero != "unsteady":
        raise ValueError(f'unsteady_linear_modes needs aero="unsteady", got aero={config.aero!r}')
    if config.wake != "body":
        raise ValueError(f'the linear analysis needs the body-frame wake (wake="body"), got wake={config.wake!r}')
    if model is None:
        model = UnsteadyFlutterModel(config, compute_lift=False)
    if step_map is None:
        layout_size = _state_size(model)
        step_map = OneStepMap(model, capacity=min(2 * layout_size, 2048))
    if equilibrium is None:
        equilibrium = static_equilibrium(model, force=force, step_map=step_map)
    elif not isinstance(equilibrium, StaticEquilibrium):
        raise ValueError(
            f"equilibrium must be a StaticEquilibrium (from UnsteadyFlutterModel.equilibrium(full=True)), "
            f"got {type(equilibrium).__name__}"
        )
    c = np.broadcast_to(np.asarray(0.0 if damping is None else damping, dtype=float), (model.k,)).copy()
    x0 = equilibrium.state
    resid = float(np.max(np.abs(step_map(x0, damping=c, force=force) - x0) / _state_scales(model, step_map.layout)))
    J = map_jacobian(step_map, x0, rel_step, damping=c, force=force)
    mu, right, left, P = participation_factors(J)
    layout = step_map.layout
    part = structural_share(P, layout)
    idx, margin = select_structural(mu, part, int(layout.mask("structure").sum()))
    chosen = np.zeros(mu.size, dtype=bool)
    chosen[idx] = True
    osc = chosen & (mu.imag > 1e-12 * np.maximum(1.0, np.abs(mu)))
    real = chosen & (np.abs(mu.imag) <= 1e-12 * np.maximum(1.0, np.abs(mu)))
    dt = config.dt
    o_idx = np.flatnonzero(osc)
    growth = np.log(np.abs(mu[o_idx])) / dt
    order = o_idx[np.argsort(-growth, kind="stable")]
    r_idx = np.flatnonzero(real)
    r_idx = r_idx[np.argsort(-np.abs(mu[r_idx]), kind="stable")]
    all_order = np.argsort(-np.abs(mu), kind="stable")
    return UnsteadyLinearModes(
        growth_rate=np.log(np.abs(mu[order])) / dt,
        angular_frequency=np.abs(np.angle(mu[order])) / dt,
        eigenvalues=mu[all_order],
        mode_eigenvalues=mu[order],
        mode_vectors=right[:, order],
        real_eigenvalues=mu[r_idx].real,
        equilibrium=equilibrium.xi.copy(),
        jacobian=J,
        fixed_point_residual=resid,
        dt=dt,
        U_inf=config.U_inf,
        damping=c,
        participation=part[order],
        real_participation=part[r_idx],
        left_vectors=left[:, order],
        real_vectors=right[:, r_idx],
        flow_eigenvalues=mu[~chosen],
        selection_margin=margin,
        layout=layout,
        static=equilibrium,
    )


def _state_size(model) -> int:
    run = uf.UnsteadyRun(model, 1)
    return StateLayout.of(model, run).n


# ---------------------------------------------------------------------------
# A run started on a mode
# ---------------------------------------------------------------------------


def mode_state(modes: UnsteadyLinearModes, amplitude: float, which: int = 0, phase: float = 0.0) -> np.ndarray:
    """A state on oscillatory mode ``which``: x* + Re(a e^{iθ} r̂), r̂ the right
    eigenvector scaled so that its largest ξ component has modulus 1, a = ``amplitude``
    (a length) and θ = ``phase``."""
    if not 0 <= which < modes.mode_vectors.shape[1]:
        raise ValueError(f"which must lie in 0..{modes.mode_vectors.shape[1] - 1}, got {which!r}")
    amplitude = float(amplitude)
    if not (np.isfinite(amplitude) and amplitude > 0):
        raise ValueError(f"amplitude must be finite and > 0, got {amplitude!r}")
    r = modes.mode_vectors[:, which]
    r = r / np.max(np.abs(r[modes.layout.slices["xi"]]))
    return modes.static.state + amplitude * (np.exp(1j * phase) * r).real


@dataclass(frozen=True)
@short_repr
class SimulatedRate:
    """The growth rate and frequency of a mode measured by time simulation (:func:`simulated_rate`).

    rate, frequency : σ (1/time) and ω (rad/time) of the fitted pole nearest the linear one.
    linear_rate, linear_frequency : the linear mode's.
    T, amplitude : the run's length and initial amplitude (length).
    max_displacement : the points' largest |ξ - ξ*| during the run, and ``bound`` the displacement bound.
    residual : the matrix-pencil fit's relative rms residual.
    poles : every fitted pole (σ + iω).
    """

    rate: float
    frequency: float
    linear_rate: float
    linear_frequency: float
    T: float
    amplitude: float
    max_displacement: float
    bound: float
    residual: float
    poles: tuple

    @property
    def rate_error(self) -> float:
        """|σ_sim - σ_lin| over the larger of |σ_lin| and 1e-12."""
        return abs(self.rate - self.linear_rate) / max(abs(self.linear_rate), 1e-12)

    @property
    def frequency_error(self) -> float:
        return abs(self.frequency - self.linear_frequency) / self.linear_frequency


#: samples per period of the fastest structural mode in :func:`simulated_rate`'s record (at least):
#: the second harmonics (the loads' quadratic part) stay below the Nyquist frequency
SAMPLES_PER_PERIOD = 6


def simulated_rate(
    config: FlutterConfig,
    modes: UnsteadyLinearModes,
    which: int = 0,
    *,
    T: float | None = None,
    amplitude: float | None = None,
    samples: int = 1500,
    model=None,
) -> SimulatedRate:
    """Start a run on linear mode ``which`` (:func:`mode_state`, the model's own
    :meth:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel.simulate`) and measure
    its growth rate and frequency: the points' and the section's records, sampled
    ``samples`` times over T, fitted by the matrix-pencil method
    (:func:`~flutter_env.signals.matrix_pencil`); the pole nearest the
    linear one (by frequency) is the mode's.

    T defaults to 40 periods of the mode; ``amplitude`` to 1e-4 of the displacement bound
    (the linear regime: the loads' nonlinearity enters at the amplitude squared). A record
    with fewer than SAMPLES_PER_PERIOD samples per period of the fastest structural mode
    raises ValueError (aliased, its poles could be taken for the mode's).
    """

    if model is None:
        model = UnsteadyFlutterModel(config, compute_lift=False)
    lin_rate = float(modes.growth_rate[which])
    lin_freq = float(modes.angular_frequency[which])
    dt = config.dt
    bound = float(np.min(model.segment.bound))
    T = 40 * 2 * np.pi / lin_freq if T is None else float(T)
    amplitude = 1e-4 * bound if amplitude is None else float(amplitude)
    n_steps = max(1, int(round(T / dt)))
    every = max(1, n_steps // samples)
    n_steps = every * (n_steps // every)
    fastest = 2 * np.pi / float(np.max(modes.angular_frequency))
    if every * dt > fastest / SAMPLES_PER_PERIOD:
        raise ValueError(
            f"{samples} samples over T = {T:g} lie {every * dt:g} apart, more than 1/{SAMPLES_PER_PERIOD} of the"
            f" fastest structural period {fastest:g}: the record would alias the modes (and their second"
            f" harmonics); raise samples to {int(np.ceil(n_steps * dt * SAMPLES_PER_PERIOD / fastest))} or shorten T"
        )
    model.set_state_vector(mode_state(modes, amplitude, which))
    traj = model.simulate(n_steps * dt, damping=modes.damping, record_every=every, on_failure="truncate")
    if traj.status != "ok":
        raise SimulationError(f"the run on mode {which} failed: {traj.message}")
    disp = traj.xi[1:] - modes.static.xi[None, :]
    channels = [disp.real.T, disp.imag.T]
    if model.section:
        channels.append(((traj.q[1:] - modes.static.q[None, :]) / np.array([model.b, 1.0])).T)
    Y = np.vstack(channels)
    poles, _, residual = matrix_pencil(Y / np.max(np.abs(Y)), every * dt)
    cand = poles[poles.imag > 0]
    if cand.size == 0:
        raise SimulationError(f"no oscillatory pole in the run on mode {which} (poles {poles!r})")
    p = cand[np.argmin(np.abs(cand.imag - lin_freq))]
    return SimulatedRate(
        rate=float(p.real),
        frequency=float(p.imag),
        linear_rate=lin_rate,
        linear_frequency=lin_freq,
        T=n_steps * dt,
        amplitude=amplitude,
        max_displacement=float(np.max(np.abs(traj.xi - model.xi_star[None, :]))),
        bound=bound,
        residual=residual,
        poles=tuple(complex(z) for z in poles),
    )


# ---------------------------------------------------------------------------
# Sweeps over U∞: mode tracks, Hopf points, verdicts
# ---------------------------------------------------------------------------

#: |σ| below this (per time unit) is "neutral": an e-folding time over 1e4 time units
NEUTRAL_RATE = 1e-4

VERDICTS = ("flutter", "divergence", "stable", "neutral")


@dataclass
@short_repr
class SpeedSweep:
    """Structural modes of one configuration over a U∞ grid (:func:`speed_sweep`).

    Attributes
    ----------
    config : FlutterConfig — the configuration swept (its structure held, :func:`speed_config`).
    U, dt : (n_U,) — the speeds and the step used at each.
    growth, frequency : (n_U, n_tracks) — σ and ω of each oscillatory structural mode,
        followed from speed to speed by frequency (NaN where a track has no mode).
    real_rate : (n_U,) — the largest ln|μ|/Δt of the real structural eigenvalues (-inf: none).
    real_positive : (n_U,) bool — whether a real structural μ > 1 (divergence) is among them.
    flow_rate : (n_U,) — the largest growth rate of the flow's own modes.
    displacement : (n_U,) — max |ξ_eq - ξ*| over the displacement bound.
    margin : (n_U,) — the structural selection margin.
    failures : dict U -> message — speeds without a static equilibrium.
    modes : list — the UnsteadyLinearModes per speed (None where failed), when kept.
    equilibria : list — the StaticEquilibrium per speed (None where failed).
    """

    config: FlutterConfig
    U: np.ndarray
    dt: np.ndarray
    growth: np.ndarray
    frequency: np.ndarray
    real_rate: np.ndarray
    real_positive: np.ndarray
    flow_rate: np.ndarray
    displacement: np.ndarray
    margin: np.ndarray
    failures: dict = field(default_factory=dict)
    modes: list = field(default_factory=list, repr=False)
    equilibria: list = field(default_factory=list, repr=False)

    @property
    def max_growth(self) -> np.ndarray:
        """Per speed, the largest structural growth rate (oscillatory or real; NaN: no equilibrium)."""
        g = np.where(np.isnan(self.growth), -np.inf, self.growth).max(axis=1, initial=-np.inf)
        out = np.maximum(g, self.real_rate)
        out[[U in self.failures for U in self.U]] = np.nan
        return out


def _track(rows):
    """Follow oscillatory modes (rows: per speed a list of (σ, ω)) by frequency: the
    assignment of least total |Δω|/ω between neighbouring speeds."""
    tracks = []  # each a dict U index -> (σ, ω)
    last = []  # track index -> last (σ, ω)
    for i, row in enumerate(rows):
        if row is None:
            continue
        if not last:
            for s, w in row:
                tracks.append({i: (s, w)})
                last.append(len(tracks) - 1)
            continue
        prev = [tracks[t][max(tracks[t])] for t in last]
        cost = np.array([[abs(w - pw) / max(w, pw, 1e-300) for (_, w) in row] for (_, pw) in prev])
        a, b = linear_sum_assignment(cost) if cost.size else (np.zeros(0, int), np.zeros(0, int))
        new_last = []
        for ta, rb in zip(a, b, strict=True):
            tracks[last[ta]][i] = row[rb]
            new_last.append(last[ta])
        for rb in set(range(len(row))) - set(b.tolist()):
            tracks.append({i: row[rb]})
            new_last.append(len(tracks) - 1)
        # tracks without a mode here stay in ``last`` (a pair may turn real and return)
        last = new_last + [t for t in last if t not in new_last]
    n = len(rows)
    growth = np.full((n, len(tracks)), np.nan)
    freq = np.full((n, len(tracks)), np.nan)
    for j, tr in enumerate(tracks):
        for i, (s, w) in tr.items():
            growth[i, j], freq[i, j] = s, w
    order = np.argsort([-np.nanmean(freq[:, j]) for j in range(len(tracks))])
    return growth[:, order], freq[:, order]


def speed_sweep(
    config: FlutterConfig,
    U_values,
    *,
    dt: float | None = None,
    damping=0.0,
    rel_step: float = 1e-4,
    keep_modes: bool = False,
    progress=None,
) -> SpeedSweep:
    """The structural modes of ``config`` at each U∞ of ``U_values`` (increasing), the
    structure held (:func:`speed_config`) with one Δt for the whole sweep (``dt``, or the
    configuration's shortened to the wake's bound at the largest U∞), each equilibrium
    continued from the previous speed's. A speed without an equilibrium is recorded in
    ``failures`` (static divergence, or the bound reached)."""
    U_values = np.asarray(U_values, dtype=float)
    if U_values.ndim != 1 or U_values.size == 0 or np.any(np.diff(U_values) <= 0) or U_values[0] <= 0:
        raise ValueError(f"U_values must be a non-empty increasing sequence of speeds > 0, got {U_values!r}")
    if dt is None:
        dt = min(config.dt, WAKE_STEP_BOUND * config.semichord / float(U_values[-1]))
    rows, modes, eqs, failures = [], [], [], {}
    n = U_values.size
    real_rate = np.full(n, -np.inf)
    real_pos = np.zeros(n, dtype=bool)
    flow_rate = np.full(n, np.nan)
    disp = np.full(n, np.nan)
    margin = np.full(n, np.nan)
    guess = None
    for i, U in enumerate(U_values):
        cfg = speed_config(config, U, dt=dt)
        model = UnsteadyFlutterModel(cfg, compute_lift=False)
        step_map = OneStepMap(model, capacity=2 * _state_size(model))
        try:
            eq = static_equilibrium(model, step_map=step_map, guess=guess)
            lm = unsteady_linear_modes(cfg, damping, model=model, equilibrium=eq, rel_step=rel_step, step_map=step_map)
        except SimulationError as exc:
            failures[float(U)] = str(exc)
            rows.append(None)
            modes.append(None)
            eqs.append(None)
            guess = None
            if progress is not None:
                progress()
            continue
        guess = eq
        rows.append(list(zip(lm.growth_rate.tolist(), lm.angular_frequency.tolist(), strict=True)))
        if lm.real_eigenvalues.size:
            real_rate[i] = float(np.max(lm.real_growth_rate))
            real_pos[i] = bool(np.any(lm.real_eigenvalues > 1.0))
        flow_rate[i] = lm.max_flow_growth_rate
        disp[i] = float(np.max(np.abs(eq.xi - model.xi_star) / model.segment.bound))
        margin[i] = lm.selection_margin
        if not keep_modes:
            lm.jacobian = None
            lm.mode_vectors = lm.left_vectors = lm.real_vectors = None
        modes.append(lm)
        eqs.append(eq)
        if progress is not None:
            progress()
    growth, freq = _track(rows)
    return SpeedSweep(
        config=config,
        U=U_values,
        dt=np.full(n, dt),
        growth=growth,
        frequency=freq,
        real_rate=real_rate,
        real_positive=real_pos,
        flow_rate=flow_rate,
        displacement=disp,
        margin=margin,
        failures=failures,
        modes=modes if keep_modes else [],
        equilibria=eqs,
    )


@dataclass(frozen=True)
@short_repr
class HopfPoint:
    """A structural pair whose growth rate crosses zero (:func:`hopf_points`).

    U : float — the refined speed (Brent's method on the mode's σ).
    frequency : float — ω there (rad/time).
    track : int — the mode's column in the sweep.
    direction : "destabilising" (σ < 0 below U, > 0 above) or "restabilising".
    bracket : (U_a, U_b) — the grid speeds around it.
    rates : (σ_a, σ_b) — the mode's rates there.
    weak : bool — |σ| < NEUTRAL_RATE at both ends (a crossing of a neutral mode).
    """

    U: float
    frequency: float
    track: int
    direction: str
    bracket: tuple
    rates: tuple
    weak: bool


def _mode_rate_near(config, U, dt, frequency, damping, rel_step, guess):
    """σ, ω of the structural oscillatory mode nearest ``frequency`` at speed U (the
    equilibrium continued from ``guess``)."""
    cfg = speed_config(config, U, dt=dt)
    model = UnsteadyFlutterModel(cfg, compute_lift=False)
    step_map = OneStepMap(model, capacity=2 * _state_size(model))
    eq = static_equilibrium(model, step_map=step_map, guess=guess)
    lm = unsteady_linear_modes(cfg, damping, model=model, equilibrium=eq, rel_step=rel_step, step_map=step_map)
    j = int(np.argmin(np.abs(lm.angular_frequency - frequency)))
    return float(lm.growth_rate[j]), float(lm.angular_frequency[j])


def hopf_points(sweep: SpeedSweep, *, damping=0.0, rel_step: float = 1e-4, xtol: float = 1e-4) -> list:
    """Every zero crossing of an oscillatory structural mode's σ between neighbouring
    speeds of ``sweep``, refined by Brent's method to ``xtol``·U (relative)."""
    out = []
    U = sweep.U
    for j in range(sweep.growth.shape[1]):
        g, w = sweep.growth[:, j], sweep.frequency[:, j]
        for i in range(U.size - 1):
            ga, gb = g[i], g[i + 1]
            if not (np.isfinite(ga) and np.isfinite(gb)) or ga * gb > 0 or ga == gb:
                continue
            a, b = float(U[i]), float(U[i + 1])
            guess = sweep.equilibria[i]
            w_ab = (w[i], w[i + 1])

            def rate(u, a=a, b=b, w_ab=w_ab, guess=guess, dt=sweep.dt[i]):
                wf = w_ab[0] + (w_ab[1] - w_ab[0]) * (u - a) / (b - a)
                return _mode_rate_near(sweep.config, u, dt, wf, damping, rel_step, guess)[0]

            if ga == 0.0:
                root = a
            elif gb == 0.0:
                root = b
            else:
                root = float(brentq(rate, a, b, xtol=xtol * a))
            wf = w[i] + (w[i + 1] - w[i]) * (root - a) / (b - a)
            _, freq = _mode_rate_near(sweep.config, root, sweep.dt[i], wf, damping, rel_step, guess)
            out.append(
                HopfPoint(
                    U=root,
                    frequency=freq,
                    track=j,
                    direction="destabilising" if gb > ga else "restabilising",
                    bracket=(a, b),
                    rates=(float(ga), float(gb)),
                    weak=bool(max(abs(ga), abs(gb)) < NEUTRAL_RATE),
                )
            )
    return sorted(out, key=lambda h: h.U)


def verdicts(sweep: SpeedSweep, neutral: float = NEUTRAL_RATE) -> list:
    """Per speed, by the largest structural growth rate: "divergence" (no equilibrium on the
    branch from the unloaded segment, or a real structural μ > 1 growing faster than
    ``neutral``), "flutter" (an oscillatory structural mode with σ > ``neutral``), "stable"
    (every σ < -``neutral``), or "neutral" (the largest σ within ±``neutral``: an e-folding
    time over 1/``neutral``)."""
    out = []
    for i, U in enumerate(sweep.U):
        if float(U) in sweep.failures or (sweep.real_positive[i] and sweep.real_rate[i] > neutral):
            out.append("divergence")
            continue
        g = sweep.growth[i][np.isfinite(sweep.growth[i])]
        rates = np.concatenate([g, [sweep.real_rate[i]] if np.isfinite(sweep.real_rate[i]) else []])
        if np.any(g > neutral):
            out.append("flutter")
        elif rates.size and np.all(rates < -neutral):
            out.append("stable")
        else:
            out.append("neutral")
    return out


def regions(sweep: SpeedSweep, neutral: float = NEUTRAL_RATE) -> list:
    """Maximal U∞ intervals of one verdict: (verdict, U_first, U_last) on the grid."""
    v = verdicts(sweep, neutral)
    out = []
    for i, x in enumerate(v):
        if out and out[-1][0] == x:
            out[-1] = (x, out[-1][1], float(sweep.U[i]))
        else:
            out.append((x, float(sweep.U[i]), float(sweep.U[i])))
    return out


__all__ += ["HopfPoint", "NEUTRAL_RATE", "SpeedSweep", "VERDICTS", "hopf_points", "regions", "speed_sweep", "verdicts"]
