"""The physics side of the flutter-control environments (paper §7), free of
Gymnasium: the operating point of a configuration (static equilibrium, the
reference lift L0), the physical scales that normalise observations, the map
from actions in [-1, 1] to dampings and forces, the observation vector, the
admissible set that ends an episode, the reward, and the start states
(perturbed equilibrium, or states on the uncontrolled attractor).

Everything here is a pure function of a :class:`~flutter_env.models.FlutterConfig`
and numbers; the two expensive ones (:func:`operating_point` and
:func:`attractor_states`) are cached per configuration at module level, so
every environment in a process shares them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...aero.panel import outward_node_normals
from ...errors import SimulationError
from ...models import FlutterConfig, FlutterModel, ModelState
from ..base import check_action, config_key

__all__ = [
    "CONTROL_MODES",
    "START_RULES",
    "OperatingPoint",
    "ObservationScales",
    "AdmissibleSet",
    "admissibility",
    "attractor_states",
    "check_action",
    "clear_caches",
    "config_key",
    "damping_from_action",
    "force_from_action",
    "lift_gain",
    "observation_bounds",
    "observation_vector",
    "operating_point",
    "perturbation_start",
    "step_reward",
]

CONTROL_MODES = ("damping", "forcing")
START_RULES = ("perturbation", "attractor")

# relative step of the central differences for the φ and lift sensitivities
_FD_STEP = 1e-4


# -- operating point ----------------------------------------------------------


@dataclass(frozen=True)
class OperatingPoint:
    """The static state of one configuration: the reference of observations and rewards.

    Attributes (k moving points)
    ----------------------------
    U_inf, E : float
        The configuration's free stream and rod modulus.
    xi_star : (k,) complex
        ξ*, the undeformed positions.
    xi_eq : (k,) complex
        The static equilibrium (v = 0, dφ/dt = 0) of the uncontrolled segment.
    phi_eq : (k,) float
        φ at each point in the equilibrium (the point's own branch w±).
    steady_lift : float
        L0, :attr:`FlutterModel.steady_lift`: the lift of the undeformed airfoil.
    equilibrium_lift : float
        The static lift in the equilibrium (same quadrature).
    inward_normal, tangent : (k,) complex
        Unit inward normal of the undeformed contour at ξ* (the actuators' fixed
        direction), and the unit tangent along the contour in node order
        (z_{δ+i} - z_{δ-i}, towards the leading edge on the lower surface).
    displacement_bound : (k,) float
        |ξ - ξ*| beyond which the model stops a run.
    rod_frequency : (k,) float
        ω_rod = sqrt(λ_max(K)/m), the axial frequency of the unstrained rods.
    phi_gradient, lift_gradient : (k,) complex
        ∂φ_p/∂x + i ∂φ_p/∂y and ∂L/∂x + i ∂L/∂y for a static move of point p
        from the equilibrium (central differences).
    aero_load : (k,) float
        |F_dyn| on each point in the equilibrium (= the rods' restoring force).
    """

    U_inf: float
    E: float
    xi_star: np.ndarray
    xi_eq: np.ndarray
    phi_eq: np.ndarray
    steady_lift: float
    equilibrium_lift: float
    inward_normal: np.ndarray
    tangent: np.ndarray
    displacement_bound: np.ndarray
    rod_frequency: np.ndarray
    phi_gradient: np.ndarray
    lift_gradient: np.ndarray
    aero_load: np.ndarray

    @property
    def n_points(self) -> int:
        return self.xi_star.size

    @property
    def equilibrium_offset(self) -> np.ndarray:
        """ξ_eq - ξ* (complex, per point)."""
        return self.xi_eq - self.xi_star


_OPERATING_POINTS: dict[tuple, OperatingPoint] = {}


def _compute_operating_point(config: FlutterConfig) -> OperatingPoint:
    model = FlutterModel(config, compute_lift=False)
    try:
        xi_eq = model.equilibrium()
    except SimulationError as exc:
        raise ValueError(
            f"U_inf = {config.U_inf:g}, E = {config.E:g}: the segment has no static equilibrium inside"
            f" the displacement bound D = {float(np.min(config.displacement_bound)):.4g} ({exc}); choose a"
            " lower U_inf or rho, a stiffer E, or a larger max_displacement"
        ) from exc
    engine = model.engine
    k = model.k
    bound = config.displacement_bound

    def flow_at(xi):
        nodes = model.nodes_for(xi)
        s = engine.evaluate(nodes, need_nodes=False)
        return s.phi_points, model.lift_of(nodes, s.gamma, None), nodes, s

    phi_eq, lift_eq, nodes_eq, s_eq = flow_at(xi_eq)
    phi_grad = np.zeros(k, dtype=complex)
    lift_grad = np.zeros(k, dtype=complex)
    for p in range(k):
        h = _FD_STEP * bound[p]
        for direction in (1.0, 1j):
            dxi = np.zeros(k, dtype=complex)
            dxi[p] = h * direction
            phi_p, lift_p, _, _ = flow_at(xi_eq + dxi)
            phi_m, lift_m, _, _ = flow_at(xi_eq - dxi)
            phi_grad[p] += direction * (phi_p[p] - phi_m[p]) / (2 * h)
            lift_grad[p] += direction * (lift_p - lift_m) / (2 * h)
    f_aero = model.aero_force(nodes_eq, s_eq.gamma, np.zeros(k), np.zeros(k))
    base = config.airfoil.nodes
    idx = np.asarray(config.moving_indices)
    i = config.half_width
    chord = base[idx + i] - base[idx - i]
    lam = np.array([np.linalg.eigvalsh(K).max() for K in config.rod_stiffness])
    return OperatingPoint(
        U_inf=config.U_inf,
        E=config.E,
        xi_star=model.xi_star.copy(),
        xi_eq=xi_eq,
        phi_eq=np.asarray(phi_eq, dtype=float).copy(),
        steady_lift=float(model.steady_lift),
        equilibrium_lift=float(lift_eq),
        inward_normal=-outward_node_normals(base)[idx],
        tangent=chord / np.abs(chord),
        displacement_bound=np.asarray(bound, dtype=float).copy(),
        rod_frequency=np.sqrt(lam / config.mass),
        phi_gradient=phi_grad,
        lift_gradient=lift_grad,
        aero_load=np.abs(f_aero),
    )


def operating_point(config: FlutterConfig) -> OperatingPoint:
    """The :class:`OperatingPoint` of ``config``, computed once per process and cached.

    Cost: the equilibrium's Newton iteration plus 4k + 1 flow solves.
    Raises ValueError when the configuration has no equilibrium inside the bound.
    """
    key = config_key(config)
    op = _OPERATING_POINTS.get(key)
    if op is None:
        op = _compute_operating_point(config)
        _OPERATING_POINTS[key] = op
    return op


def clear_caches() -> None:
    """Forget every cached operating point and attractor (tests, memory)."""
    _OPERATING_POINTS.clear()
    _ATTRACTORS.clear()


# -- observation --------------------------------------------------------------


@dataclass(frozen=True)
class ObservationScales:
    """Physical scales dividing each observed quantity (per point, model units).

    displacement : D, the displacement bound (the shorter rod's rest length), so
        the displacement components lie in [-1, 1] for every admissible state.
    velocity : D·ω_rod, the speed of an oscillation of amplitude D at the rods'
        axial frequency (the flutter mode is slower, so typical values are < 1).
    phi : D·|∇φ|, the change of φ at the point when it moves statically by D
        from the equilibrium (φ - φ_eq over this scale is about the displacement
        from the equilibrium over D).
    dphi_dt : D·|∇φ|·ω_rod.
    lift_gain : max_p D·|∇_p L| / |L0|, the relative change of the static lift
        when a point moves by D.
    """

    displacement: np.ndarray
    velocity: np.ndarray
    phi: np.ndarray
    dphi_dt: np.ndarray
    lift_gain: float

    @classmethod
    def from_operating_point(cls, op: OperatingPoint) -> ObservationScales:
        D = op.displacement_bound
        phi = D * np.abs(op.phi_gradient)
        lift = float(np.max(D * np.abs(op.lift_gradient)) / abs(op.steady_lift))
        return cls(
            displacement=D.copy(),
            velocity=D * op.rod_frequency,
            phi=phi,
            dphi_dt=phi * op.rod_frequency,
            lift_gain=lift,
        )


# the quantities of one point, in observation order
POINT_FIELDS = ("dx", "dy", "vx", "vy", "phi", "dphi_dt")


def observation_vector(
    state: ModelState, op: OperatingPoint, scales: ObservationScales, lift_gain_value=None
) -> np.ndarray:
    """The scaled observation (float64), per point [dx, dy, vx, vy, φ - φ_eq, dφ/dt]
    then, when ``lift_gain_value`` is given, the lift gain over its scale.

    The velocity is the model's state velocity v(t - Δt/2) (leapfrog half step).
    """
    d = (state.xi - op.xi_star) / scales.displacement
    v = state.v_half / scales.velocity
    phi = (state.phi_points - op.phi_eq) / scales.phi
    dphi = state.dphi_dt_points / scales.dphi_dt
    per_point = np.stack([d.real, d.imag, v.real, v.imag, phi, dphi], axis=1).ravel()
    if lift_gain_value is None:
        return per_point
    return np.concatenate([per_point, [lift_gain_value / scales.lift_gain]])


def observation_bounds(n_points: int, limit: float, include_lift_gain: bool) -> tuple[np.ndarray, np.ndarray]:
    """Box bounds: ±1 for the displacement components, ±limit for the rest."""
    one = np.array([1.0, 1.0, limit, limit, limit, limit])
    high = np.tile(one, n_points)
    if include_lift_gain:
        high = np.concatenate([high, [limit]])
    return -high, high


@dataclass(frozen=True)
class AdmissibleSet:
    """The fast membership test behind :func:`admissibility`, run at every substep.

    A state is inside when its lift is finite and each scaled velocity
    component, φ - φ_eq and dφ/dt lie within ±limit (NaN compares False, so a
    non-finite value is outside). The same arithmetic as
    :func:`observation_vector`, in plain Python over the few points: cheaper
    than numpy calls on arrays of length k. (The displacement bound is the
    model's own check.)
    """

    limit: float
    phi_eq: tuple
    velocity: tuple
    phi: tuple
    dphi_dt: tuple

    @classmethod
    def of(cls, op: OperatingPoint, scales: ObservationScales, limit: float) -> AdmissibleSet:
        return cls(
            limit=float(limit),
            phi_eq=tuple(op.phi_eq.tolist()),
            velocity=tuple(scales.velocity.tolist()),
            phi=tuple(scales.phi.tolist()),
            dphi_dt=tuple(scales.dphi_dt.tolist()),
        )

    def contains(self, state: ModelState) -> bool:
        if not math.isfinite(state.lift):
            return False
        lim = self.limit
        for v, phi, dphi, phi_eq, vs, ps, ds in zip(
            state.v_half.tolist(),
            state.phi_points.tolist(),
            state.dphi_dt_points.tolist(),
            self.phi_eq,
            self.velocity,
            self.phi,
            self.dphi_dt,
            strict=True,
        ):
            if not (
                abs(v.real / vs) <= lim
                and abs(v.imag / vs) <= lim
                and abs((phi - phi_eq) / ps) <= lim
                and abs(dphi / ds) <= lim
            ):
                return False
        return True


def admissibility(state: ModelState, op: OperatingPoint, scales: ObservationScales, limit: float) -> str | None:
    """None for an admissible state, else why not: a non-finite lift, φ or dφ/dt,
    or a scaled velocity, φ - φ_eq or dφ/dt beyond ``limit``. (The displacement
    bound and non-finite positions are the model's own checks.)"""
    obs = observation_vector(state, op, scales)
    if not (np.all(np.isfinite(obs)) and np.isfinite(state.lift)):
        return f"non_finite: the state turned non-finite at t = {state.t:.6g}"
    over = np.abs(obs) > limit
    if over.any():
        j = int(np.argmax(over))
        p, f = divmod(j, len(POINT_FIELDS))
        return (
            f"observation_limit: point {p} {POINT_FIELDS[f]} = {obs[j]:.4g} (scaled) is beyond the observation"
            f" limit ±{limit:g} at t = {state.t:.6g}"
        )
    return None


# -- actions ------------------------------------------------------------------


def damping_from_action(action: np.ndarray, c_max: float) -> np.ndarray:
    """c = c_max (a + 1) / 2 ∈ [0, c_max] per point (force -c·v)."""
    return c_max * (np.asarray(action, dtype=float) + 1.0) * 0.5


def force_from_action(action: np.ndarray, F_max: float, op: OperatingPoint, tangential: bool) -> np.ndarray:
    """The commanded force per point (complex): F_max·a along the fixed inward
    normal; with ``tangential`` the actions are (normal, tangent) pairs per point."""
    a = np.asarray(action, dtype=float)
    if tangential:
        a = a.reshape(op.n_points, 2)
        return F_max * (a[:, 0] * op.inward_normal + a[:, 1] * op.tangent)
    return F_max * a * op.inward_normal


# -- reward -------------------------------------------------------------------


def lift_gain(mean_lift: float, steady_lift: float) -> float:
    """(L̄ - L0) / |L0|."""
    return (mean_lift - steady_lift) / abs(steady_lift)


def step_reward(gain: float, control_cost: float, weight: float, terminated: bool, penalty: float) -> float:
    """r = gain - w·⟨(F/F_max)²⟩, minus the penalty on termination."""
    r = gain - weight * control_cost
    if terminated:
        r -= penalty
    return float(r)


# -- start states -------------------------------------------------------------


def perturbation_start(op: OperatingPoint, rng: np.random.Generator, size_range: tuple[float, float]) -> np.ndarray:
    """ξ̂ (eq. 19, measured from ξ*) for a start at the equilibrium plus a kick:
    ξ(0) = ξ_eq + s·r·n_in per point, r = u·D with u uniform in ``size_range``
    and s = ±1 with equal odds (v(0) = 0). r is capped at 0.9 of the room left
    to the displacement bound along the normal."""
    lo, hi = size_range
    k = op.n_points
    u = rng.uniform(lo, hi, size=k)
    sign = np.where(rng.random(size=k) < 0.5, -1.0, 1.0)
    offset = op.equilibrium_offset
    D = op.displacement_bound
    r = u * D
    for p in range(k):
        room = _room_along(offset[p], sign[p] * op.inward_normal[p], D[p])
        r[p] = min(r[p], 0.9 * room)
    return offset + sign * r * op.inward_normal


def _room_along(offset: complex, direction: complex, bound: float) -> float:
    """Largest s ≥ 0 with |offset + s·direction| ≤ bound (|direction| = 1)."""
    b = (np.conj(offset) * direction).real
    c = abs(offset) ** 2 - bound**2
    return float(-b + np.sqrt(max(b * b - c, 0.0)))


_ATTRACTORS: dict[tuple, tuple[ModelState, ...]] = {}


def attractor_states(
    config: FlutterConfig,
    *,
    record_every: int,
    transient: float,
    window: float,
    kick: float = 0.1,
) -> tuple[ModelState, ...]:
    """States on the uncontrolled attractor of ``config``, cached per process.

    The segment starts at the equilibrium plus ``kick``·D along the inward normal
    (v = 0), runs uncontrolled for ``transient``, then the state is stored every
    ``record_every`` steps over ``window``. Raises SimulationError when the
    uncontrolled run leaves the model's bounds: there is then no bounded
    attractor to start on. (Callers screen the states against their own
    admissible set, see :func:`admissibility`.)
    """
    key = (config_key(config), int(record_every), float(transient), float(window), float(kick))
    got = _ATTRACTORS.get(key)
    if got is not None:
        return got
    op = operating_point(config)
    model = FlutterModel(config)
    xi_hat = op.equilibrium_offset + kick * op.displacement_bound * op.inward_normal
    model.reset(xi_hat)
    dt = config.dt
    n_transient = int(round(transient / dt))
    n_window = max(int(round(window / dt)), 1)
    states = []
    where = f"start='attractor' at U_inf = {config.U_inf:g}, E = {config.E:g}"
    try:
        for _ in range(n_transient):
            model.step()
        for j in range(n_window):
            st = model.step()
            if j % record_every == 0:
                states.append(st)
    except SimulationError as exc:
        raise SimulationError(
            f"{where}: the uncontrolled run from the equilibrium failed ({exc}), so there is"
            f" no bounded attractor to start on; use start='perturbation' or a lower U_inf"
        ) from exc
    out = tuple(states)
    _ATTRACTORS[key] = out
    return out
