"""Semi-active laws for ``AirfoilFlutter-v2``'s hinge damper.

A damper can only resist the flap's rotation: its moment is -c β̇ with 0 ≤ c ≤ c_max. An on-off
law switches it fully on when a switching function s of the state and the flap's rate agree in
sign, s β̇ > 0, and off otherwise (a = +1 or -1). :class:`SwitchingDamper` takes s as a weighted
sum of the observation's scaled deviations from the static equilibrium, s = w · (h, α, β, α̇);
its default is s = α - α_eq: the damper holds the flap while it turns the way the pitch's
deviation points (trailing edge down while pitched nose up above the equilibrium), and lets it
swing back freely. Among the switching directions in the (α, β), (α, α̇) and (α, h) planes
this one gave the smallest pitch cycles over U/U_F 1.1-1.4 (docs/v2_design.md; the weights
are searched there on seeds disjoint from the evaluation's).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from flutter_env.envs.v2.config import AIR_DATA_CENTRE, AIR_DATA_SCALE
from flutter_env.theory.flap import flap_state_space

from ..errors import AgentError

__all__ = ["DEFAULT_SWITCHING", "SwitchingDamper", "is_flap_env", "parse_switching"]

#: The switching function's default weights on (h, α, β, α̇), each scaled as the observation is.
DEFAULT_SWITCHING = (0.0, 1.0, 0.0, 0.0)
#: the observation's entries the weights read: (h, α, β, α̇) deviations; β̇ is entry 5
_ENTRIES = np.array([0, 1, 2, 4])
_FLAP_RATE = 5


def is_flap_env(env) -> bool:
    """Whether ``env`` is ``AirfoilFlutter-v2``'s (the flap and its hinge damper)."""
    from flutter_env.envs.v2.flap_env import FlapFlutterEnv

    return isinstance(env.unwrapped, FlapFlutterEnv)


def parse_switching(arg: str) -> tuple[float, ...]:
    """The weights of ``semi-active:w_h,w_alpha,w_beta,w_alpha_dot`` (default :data:`DEFAULT_SWITCHING`)."""
    if not arg:
        return DEFAULT_SWITCHING
    try:
        w = tuple(float(x) for x in arg.split(","))
    except ValueError:
        raise AgentError(f"semi-active takes four numbers w_h,w_alpha,w_beta,w_alpha_dot, got {arg!r}") from None
    if len(w) != 4 or not all(np.isfinite(w)) or not any(w):
        raise AgentError(
            f"semi-active takes four finite numbers w_h,w_alpha,w_beta,w_alpha_dot, not all zero, got {arg!r}"
        )
    return w


@dataclass
class SwitchingDamper:
    """On-off hinge damping: a = +1 (c = c_max) when s β̇ > 0, s = w · (h, α, β, α̇) of the
    observation, else a = -1 (off)."""

    weights: tuple = DEFAULT_SWITCHING

    def __post_init__(self):
        self._w = np.asarray(self.weights, dtype=float)

    def __call__(self, obs) -> np.ndarray:
        obs = np.asarray(obs, dtype=float)
        s = float(self._w @ obs[_ENTRIES])
        on = s * obs[_FLAP_RATE] > 0.0
        return np.array([1.0 if on else -1.0], dtype=np.float32)


class ClippedLQR:
    """Clipped-optimal semi-active control (Dyke, Spencer, Sain & Carlson 1996) of the hinge damper:
    an LQR designed on R. T. Jones's three-degree-of-freedom model of the flap section
    (:func:`flutter_env.theory.flap.flap_state_space`: Theodorsen's apparent mass and T-functions,
    Jones's two-lag circulatory lift; the linear pitch spring's slope at the equilibrium) at the
    episode's speed, with the hinge moment as its input; the damper is set to give that moment
    where it can, c = clip(-u*/β̇, 0, c_max) when u* opposes β̇, and off where it cannot (u* β̇ > 0).
    ``bang_bang``: c_max wherever it can (the original law). J = Σ q_h ξ² + q_α (α - α_eq)² + r u²
    in Jones's nondimensional units (ξ = h/b, u = M_β/(m b² ω_α²)), discrete over the control
    interval. The lag states are estimated by integrating their own equations, driven by the
    observed motion. What it ignores: the cubic spring beyond its slope, the panel model's thickness
    and the turbulence (the design is deterministic)."""

    def __init__(self, env, q_h: float = 0.0, q_alpha: float = 1.0, r: float = 1.0, bang_bang: bool = False):
        if not is_flap_env(env):
            raise AgentError("clipped-lqr sets a hinge damper: it needs AirfoilFlutter-v2 (the flap)")
        for name, v in (("q_h", q_h), ("q_alpha", q_alpha), ("r", r)):
            if not (np.isfinite(v) and v >= 0):
                raise AgentError(f"clipped-lqr weight {name} must be a finite number >= 0, got {v!r}")
        if not r > 0:
            raise AgentError(f"clipped-lqr weight r must be > 0, got {r!r}")
        self.base = env.unwrapped
        self.weights = (float(q_h), float(q_alpha), float(r))
        self.bang_bang = bool(bang_bang)
        self.U = None
        self.lag = np.zeros(2)

    def _design(self, U: float) -> None:
        base = self.base
        system = base.system
        sec = system.section
        V = U * base.flutter_speed
        alpha_eq = float(base.envelope_ref.equilibrium(U)["q_eq"][1])
        d = alpha_eq - sec.alpha0
        slope = 1.0 + 3.0 * sec.beta_alpha * d * d
        linear = dataclasses.replace(system, section=dataclasses.replace(sec, beta_alpha=0.0, freeplay=0.0))
        ss = flap_state_space(linear, V)
        A = np.array(ss.A) + np.outer(ss.pitch_spring_column, np.eye(8)[1]) * (slope - 1.0)
        B = np.array(ss.B)[:, 0]
        w_alpha = 1.0 / V  # ω_α = U∞/(b U*) with U∞ = b = 1
        dtau = base.substeps * 0.1 * w_alpha
        n = 8
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = A * dtau, B * dtau
        E = expm(M)
        Ad, Bd = E[:n, :n], E[:n, n : n + 1]
        q_h, q_a, r = self.weights
        Q = np.diag([q_h, q_a, 0, 0, 0, 0, 0, 0]) + 1e-9 * np.eye(n)
        P = solve_discrete_are(Ad, Bd, Q, np.array([[r]]))
        self.K = np.linalg.solve(r + Bd.T @ P @ Bd, Bd.T @ P @ Ad)[0]
        self.A_lag, self.B_lag = A[6:8, 6:8], A[6:8, 0:6]
        self.Phi = expm(self.A_lag * dtau)
        self.Gam = np.linalg.solve(self.A_lag, self.Phi - np.eye(2))
        self.w_alpha, self.U = w_alpha, U
        self.mass = sec.mass(1.0, 1.0)
        self.lag = np.zeros(2)

    def __call__(self, obs) -> np.ndarray:
        o = np.asarray(obs, dtype=float)
        U = round(AIR_DATA_CENTRE + AIR_DATA_SCALE * o[6], 9)
        if self.U != U:
            self._design(U)
        base, w = self.base, self.w_alpha
        x = o[:6] * base.scales  # (h, α, β) deviations and their rates per time unit
        q = np.array([x[0], x[1], x[2], x[3] / w, x[4] / w, x[5] / w])  # Jones's ξ = h/b, rates in τ
        u = -float(self.K @ np.concatenate([q, self.lag]))
        self.lag = self.Phi @ self.lag + self.Gam @ (self.B_lag @ q)
        bd = q[5]
        c_max = base.c_max / (self.mass * w)  # the damper's c̄ = c/(m b² ω_α)
        if u * bd >= 0.0 or bd == 0.0:
            frac = 0.0
        elif self.bang_bang:
            frac = 1.0
        else:
            frac = min(1.0, (-u / bd) / c_max)
        return np.array([2.0 * frac - 1.0], dtype=np.float32)
