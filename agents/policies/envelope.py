"""Classical controllers of the v2 envelope (``AirfoilFlutterForcing-v2``):

- ``lqr[:q_h,q_alpha,r]`` on a v2 env: v1's LQR (:mod:`.lqr`, Jones's model with the actuator as
  a quasi-static input), designed once at the nominal speed U/U_F = 1.1 about the unpushed
  equilibrium and applied at every speed: what the v1 study shipped.
- ``scheduled-lqr[:q_h,q_alpha,r]``: the LQR about the unpushed equilibrium, designed at each
  speed of :data:`SCHEDULE` and interpolated on the observed airspeed (no trim).
- ``trim-lqr[:trim,q_h,q_alpha,r]``: a trimmed push plus the LQR about the pushed equilibrium,
  both scheduled over the speed (defaults: trim 0.75, q_h = 0, q_α = 1, r = 0.03, the tuning's
  best): at each design speed of :data:`SCHEDULE` (U/U_F 0.9 to 1.5)
  the static equilibrium of the section under the push a = ``trim`` held (the full model's,
  :meth:`UnsteadyFlutterModel.equilibrium`), the actuator's authority about it and the LQR
  there; at the episode's speed (read from the observation's air-data channel) the gains and
  the pushed equilibrium interpolated linearly between the design speeds. a = clip(trim - K x̂).

What the designs ignore: the segment's own dynamics (its modes are over 16 times the flutter
frequency), the cubic spring beyond its slope at the equilibrium, the turbulence (no disturbance
model: that is LQG's, issue 23), and the transpiration engine's 6-7 % more authority than
the exact engine it is measured on.
"""

from __future__ import annotations

import math

import numpy as np

from flutter_env.envs.base import config_key
from flutter_env.envs.v2.config import AIR_DATA_CENTRE, AIR_DATA_SCALE
from flutter_env.errors import SimulationError
from flutter_env.models import FlutterModel

from ..errors import AgentError
from .lqr import advance_lag, design_lqr

__all__ = [
    "SCHEDULE",
    "DEFAULT_TRIM",
    "DEFAULT_TRIM_WEIGHTS",
    "EnvelopeLQR",
    "is_envelope_env",
    "parse_trim_lqr",
    "pushed_design",
]

#: The design speeds (U/U_F) of the scheduled designs.
SCHEDULE = (0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5)
#: trim-lqr's default push and weights (q_h, q_α, r): the best of docs/v2_design.md's search on the
#: tuning seeds (trims 0.5, 0.75, 1 by four weightings; the pitch alone, a cheap action).
DEFAULT_TRIM = 0.75
DEFAULT_TRIM_WEIGHTS = {"q_h": 0.0, "q_alpha": 1.0, "r": 0.03}

_DESIGNS: dict = {}


def is_envelope_env(env) -> bool:
    """Whether ``env`` is ``AirfoilFlutterForcing-v2``'s (the morphing segment over the envelope)."""
    from flutter_env.envs.v2.env import EnvelopeFlutterEnv

    return isinstance(env.unwrapped, EnvelopeFlutterEnv)


def _authority(cfg, alpha, F_max, trim):
    """(ΔC_L, ΔC_M about the elastic axis) per unit action about the push ``trim``: the segment's
    static equilibria on the rigid airfoil held at ``alpha`` under the actions trim ± 1/2 (a
    secant over the unit of action around the trim), their difference."""
    held = cfg.replace(structure="segment", section=None, U_star=None, alpha=float(alpha))
    model = FlutterModel(held)
    qc = 0.5 * cfg.rho * cfg.U_inf**2 * 2.0
    out = []
    for a in (trim + 0.5, trim - 0.5):
        f = -1j * a * F_max
        eq = model.equilibrium(force=f, full=True)
        model.set_state_vector(eq.state)
        model.advance(1, force=f)
        out.append((model.state.lift / qc, model.state.moment / (qc * 2.0)))
    return out[0][0] - out[1][0], out[0][1] - out[1][1]


def pushed_design(base, U_ratio, trim):
    """At a design speed: the configuration there, the static equilibrium (h, α) under the push
    ``trim`` held (the full model's) and the actuator's authority about it; cached."""
    key = (config_key(base.config), float(U_ratio), float(trim), base.F_max)
    hit = _PUSHED.get(key)
    if hit is not None:
        return hit
    cfg = base.config.replace(U_star=float(U_ratio) * base.flutter_speed)
    model = FlutterModel(cfg)
    try:
        eq = model.equilibrium(force=-1j * trim * base.F_max, full=True)
        dCL, dCM = _authority(cfg, float(eq.q[1]), base.F_max, trim)
    except SimulationError as exc:
        raise AgentError(f"no static equilibrium under the push {trim:g} at U/U_F = {U_ratio:g} ({exc})") from None
    hit = _PUSHED[key] = (cfg, np.array(eq.q, dtype=float), dCL, dCM)
    return hit


_PUSHED: dict = {}


def _design_at(base, U_ratio, trim, weights):
    """One design speed: (pushed equilibrium (h, α), the LQR's dict)."""
    key = (config_key(base.config), float(U_ratio), float(trim), tuple(weights), base.F_max, base.substeps)
    hit = _DESIGNS.get(key)
    if hit is not None:
        return hit
    cfg, q_push, dCL, dCM = pushed_design(base, U_ratio, trim)
    s = base.scales
    d = design_lqr(cfg, float(q_push[1]), dCL, dCM, base.substeps * cfg.dt, s["plunge"], s["pitch"], *weights)
    out = (q_push, d)
    _DESIGNS[key] = out
    return out


class EnvelopeLQR:
    """The LQR of the module docstring for a v2 env (one per episode: it keeps the lag estimate).
    ``speeds``: the design speeds (one: a fixed design); ``trim``: the push held."""

    def __init__(self, env, speeds=SCHEDULE, trim: float = 0.0, q_h: float = 1.0, q_alpha: float = 1.0, r: float = 1.0):
        base = env.unwrapped
        if not is_envelope_env(env):
            raise AgentError("EnvelopeLQR needs a v2 env (AirfoilFlutterForcing-v2)")
        for name, v in (("q_h", q_h), ("q_alpha", q_alpha), ("r", r)):
            if not (math.isfinite(v) and v >= 0):
                raise AgentError(f"lqr weight {name} must be a finite number >= 0, got {v!r}")
        if not r > 0:
            raise AgentError(f"lqr weight r must be > 0 (the cost of the action), got {r!r}")
        if not (math.isfinite(trim) and -1.0 <= trim <= 1.0):
            raise AgentError(f"trim must be an action in [-1, 1], got {trim!r}")
        self.base = base
        self.trim = float(trim)
        self.speeds = np.array(sorted(float(u) for u in speeds))
        designs = [_design_at(base, u, self.trim, (q_h, q_alpha, r)) for u in self.speeds]
        self.q_push = np.array([d[0] for d in designs])
        self.K = np.array([d[1]["K"] for d in designs])
        self.designs = [d[1] for d in designs]
        self.air = 6 * base.k + 4  # the air-data entry, after the points' and the section's
        self._flight = None
        self.lag = None
        self.q_prev = None
        self.last = 0.0

    def _at(self, U):
        """The design at speed U: linear between the design speeds (held beyond them); the lag
        model of the nearest."""
        s = self.speeds
        if s.size == 1:
            return self.K[0], self.q_push[0], self.designs[0]
        K = np.array([np.interp(U, s, self.K[:, j]) for j in range(self.K.shape[1])])
        q = np.array([np.interp(U, s, self.q_push[:, j]) for j in range(2)])
        return K, q, self.designs[int(np.argmin(np.abs(s - U)))]

    def __call__(self, obs) -> np.ndarray:
        base = self.base
        o = np.asarray(obs, dtype=float)
        U = AIR_DATA_CENTRE + AIR_DATA_SCALE * o[self.air]
        if self._flight is None or self._flight[0] != U:
            # (an episode flies one speed: the schedule's design and the equilibrium there, once)
            self._flight = (U, *self._at(U), base.envelope_ref.equilibrium(U)["q_eq"])
        _, K, q_push, d, eq = self._flight
        s = base.scales
        i = 6 * base.k
        x = np.array(
            [
                o[i] * s["plunge"] + eq[0] - q_push[0],
                o[i + 1] * s["pitch"] + eq[1] - q_push[1],
                o[i + 2] * s["plunge_rate"],
                o[i + 3] * s["pitch_rate"],
            ]
        )
        self.lag = advance_lag(d, self.lag, x, self.q_prev)
        self.q_prev = x
        u = self.trim - float(K @ np.concatenate([x, self.lag]))
        a = float(np.clip(u, -1.0, 1.0))
        self.last = a
        return np.array([a], dtype=np.float32)


def parse_trim_lqr(arg: str) -> dict:
    """``trim,q_h,q_alpha,r`` (each optional from the right; empty: the defaults)."""
    if not arg:
        return {}
    try:
        vals = [float(v) for v in arg.split(",")]
    except ValueError:
        raise AgentError(f"trim-lqr takes 'trim[,q_h,q_alpha,r]' (numbers), got {arg!r}") from None
    if not 1 <= len(vals) <= 4 or not all(math.isfinite(v) for v in vals):
        raise AgentError(f"trim-lqr takes one to four finite numbers 'trim[,q_h,q_alpha,r]', got {arg!r}")
    return dict(zip(("trim", "q_h", "q_alpha", "r"), vals, strict=False))
