"""LQG for the v2 envelope: ``trim-lqg[:trim,q_h,q_alpha,r]`` is trim-lqr's regulator
(:mod:`.envelope`) on a state estimated by a Kalman filter whose model includes the turbulence.

The design model, per design speed of :data:`~.envelope.SCHEDULE`: Jones's section about the
pushed equilibrium (:func:`~.lqr.section_design_model`; states h, α, ḣ, α̇ and the two lag
states), the actuator as a quasi-static input, and the vertical gust w_g as a uniform upwash
added to the three-quarter-chord downwash Q = ḣ + U α + b(½ − a) α̇ (so the gust's lift builds
up through Wagner's lag, Jones's two-term fit, where the flow's is Küssner's: an approximation
of the design model, not of the env), w_g the output of the env's own turbulence shaping filter
(:func:`flutter_env.aero.turbulence.shaping_filter`, its intensity and scale length) driven by
unit white noise. Discretised exactly over the control interval (zero-order hold; the noise by
Van Loan's formula); the filter's gain from the discrete Riccati equation with the section's
four observed states as the measurement. The regulator is the LQR of the augmented model
(J = Σ q_h (Δh/A_h)² + q_α (Δα/A_α)² + r a²): with the disturbance states stable and
uncontrollable, its gain adds a feedforward of the estimated gust. Scheduling: the pushed
equilibrium and the actuator's authority about it are computed at the design speeds and
interpolated at the episode's speed (the air-data channel); the filter and the regulator are
designed at that speed itself (a few milliseconds). Interpolating the designed matrices
between design speeds instead failed at the envelope's top (measured: two of 30 tuning
episodes near U/U_F 1.33-1.37 fell into a cycle of fatigue > 1.5 that the design at their own
speed does not).

What the design ignores: the segment's dynamics, the cubic spring beyond its slope, Küssner's
function (Wagner's lag in its place) and the gust's travel along the chord.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from flutter_env.aero.turbulence import discretize, shaping_filter
from flutter_env.envs.v2.config import AIR_DATA_CENTRE, AIR_DATA_SCALE

from ..errors import AgentError
from .envelope import SCHEDULE, is_envelope_env, pushed_design
from .lqr import section_design_model

__all__ = ["EnvelopeLQG", "design_lqg"]

#: The measurement noise of the filter, per observed state, in units of the observation's scale
#: (the observation is exact to float32; a small noise keeps the filter's Riccati equation regular).
MEASUREMENT_NOISE = 1e-3
#: Process noise on the section's states (per unit time, relative): the design model's own error.
MODEL_NOISE = 1e-4


def design_lqg(cfg, alpha_eq, dCL, dCM, dt, scales, turbulence, q_h=1.0, q_alpha=1.0, r=1.0) -> dict:
    """The discrete LQG of the module docstring: Ad, Bd, the filter's gain L, the regulator's K
    over the augmented state (section, lags, shaping filter). ``turbulence``: (kind, σ_w, L/b)."""
    A_s, B_s, _ = section_design_model(cfg, alpha_eq, dCL, dCM)
    kind, sigma, length = turbulence
    try:
        A_w, B_w, C_w, _ = shaping_filter(kind, max(float(sigma), 1e-12), float(length), cfg.U_inf)
    except ValueError as exc:
        raise AgentError(f"lqg: the turbulence model has no state-space form here ({exc})") from None
    b, a = 1.0, cfg.section.a
    # the gust as upwash on Q: its direct lift and the lag states' drive (jones_state_space's columns)
    amplitudes = np.array([0.165, 0.335])
    rates = np.array([0.0455, 0.3])
    circulation = 2.0 * np.pi * cfg.U_inf * b
    lift_arm = np.array([-1.0, b * (a + 0.5)])
    total_mass_inverse = np.linalg.inv(
        cfg.section.mass_matrix(b, 1.0) + np.pi * b**2 * np.array([[1.0, -b * a], [-b * a, b**2 * (0.125 + a**2)]])
    )
    g = np.zeros(6)
    g[2:4] = total_mass_inverse @ (circulation * (1.0 - amplitudes.sum()) * lift_arm)
    g[4:6] = rates / b
    ns, nw = 6, A_w.shape[0]
    n = ns + nw
    A = np.zeros((n, n))
    A[:ns, :ns] = A_s
    A[:ns, ns:] = np.outer(g, C_w[0])
    A[ns:, ns:] = A_w
    Bu = np.concatenate([B_s, np.zeros(nw)])
    G = np.zeros((n, nw + ns))
    G[ns:, :nw] = B_w
    G[:ns, nw:] = math.sqrt(MODEL_NOISE) * np.diag([scales["plunge"], scales["pitch"], scales["plunge_rate"],
                                                     scales["pitch_rate"], 1e-3, 1e-3])  # fmt: skip
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * dt, Bu * dt
    E = expm(M)
    Ad, Bd = E[:n, :n], E[:n, n : n + 1]
    _, Qd = discretize(A, G, dt)
    Cm = np.zeros((4, n))
    Cm[:, :4] = np.eye(4)
    R = np.diag(
        (MEASUREMENT_NOISE * np.array([scales["plunge"], scales["pitch"], scales["plunge_rate"], scales["pitch_rate"]]))
        ** 2
    )
    # detectability (the Popov-Belevitch-Hautus test): every mode with |λ| ≥ 1 seen by the measurement
    for lam in np.linalg.eigvals(Ad):
        if abs(lam) >= 1.0:
            pbh = np.vstack([lam * np.eye(n) - Ad, Cm])
            if np.linalg.matrix_rank(pbh, tol=1e-9 * max(1.0, np.abs(pbh).max())) < n:
                raise AgentError(
                    f"lqg: the design model's mode at |λ| = {abs(lam):.4g} is not seen by the measurement"
                    " (undetectable)"
                )
    try:
        P = solve_discrete_are(Ad.T, Cm.T, Qd + 1e-14 * np.eye(n), R)
        Q = np.zeros((n, n))
        Q[0, 0], Q[1, 1] = q_h / scales["plunge"] ** 2, q_alpha / scales["pitch"] ** 2
        S = solve_discrete_are(Ad, Bd, Q, np.array([[r]]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AgentError(f"lqg: a Riccati equation has no stabilising solution ({exc})") from None
    L = P @ Cm.T @ np.linalg.inv(Cm @ P @ Cm.T + R)
    K = np.linalg.solve(r + Bd.T @ S @ Bd, Bd.T @ S @ Ad)[0]
    return {"Ad": Ad, "Bd": Bd[:, 0], "C": Cm, "L": L, "K": K, "C_w": np.concatenate([np.zeros(ns), C_w[0]])}


class EnvelopeLQG:
    """trim + LQG (module docstring) for a v2 env; one per episode (it keeps the estimate)."""

    def __init__(self, env, trim: float = 0.75, q_h: float = 1.0, q_alpha: float = 1.0, r: float = 1.0,
                 speeds=SCHEDULE):  # fmt: skip
        if not is_envelope_env(env):
            raise AgentError("trim-lqg needs a v2 env (AirfoilFlutterForcing-v2)")
        base = env.unwrapped
        if base.gust not in ("dryden", "von_karman") and base.gust is not None:
            raise AgentError(
                f"lqg: the gust {base.gust!r} has no state-space form (a discrete gust is not a stationary"
                " process); the filter's disturbance model needs dryden or von_karman turbulence (or None)"
            )
        for name, v in (("q_h", q_h), ("q_alpha", q_alpha), ("r", r)):
            if not (math.isfinite(v) and v >= 0):
                raise AgentError(f"lqg weight {name} must be a finite number >= 0, got {v!r}")
        if not r > 0:
            raise AgentError(f"lqg weight r must be > 0 (the cost of the action), got {r!r}")
        if not (math.isfinite(trim) and -1.0 <= trim <= 1.0):
            raise AgentError(f"trim must be an action in [-1, 1], got {trim!r}")
        self.base = base
        self.trim = float(trim)
        if base.gust is None:
            turbulence = ("von_karman", 0.0, 10.0)
        else:
            p = base.gust_parameters
            turbulence = (base.gust, p["intensity"], p["scale_length"])
        self.speeds = np.array(sorted(float(u) for u in speeds))
        pushed = [pushed_design(base, u, self.trim) for u in self.speeds]
        # the trim's equilibrium and the authority about it, at the design speeds (interpolated
        # at the flight's); the filter and the regulator designed at the flight's own speed
        self.q_push = np.array([p[1] for p in pushed])
        self.authority = np.array([(p[2], p[3]) for p in pushed])
        self.turbulence = turbulence
        self.weights = (q_h, q_alpha, r)
        self.air = 6 * base.k + 4
        self.design = None
        self.x = None
        self.last = 0.0

    def _design_for(self, U: float) -> dict:
        """The LQG at the flight speed U (cached per policy: one episode flies one speed)."""
        if self.design is not None and self.design["U"] == U:
            return self.design
        base, s = self.base, self.speeds
        q = np.array([np.interp(U, s, self.q_push[:, j]) for j in range(2)])
        dCL, dCM = (float(np.interp(U, s, self.authority[:, j])) for j in range(2))
        cfg = base.config.replace(U_star=float(U) * base.flutter_speed)
        d = design_lqg(cfg, float(q[1]), dCL, dCM, base.substeps * cfg.dt, base.scales, self.turbulence,
                       *self.weights)  # fmt: skip
        self.design = {**d, "q": q, "U": U}
        return self.design

    def __call__(self, obs) -> np.ndarray:
        base = self.base
        o = np.asarray(obs, dtype=float)
        U = AIR_DATA_CENTRE + AIR_DATA_SCALE * o[self.air]
        d = self._design_for(U)
        s = base.scales
        eq = base.envelope_ref.equilibrium(U)["q_eq"]
        i = 6 * base.k
        y = np.array(
            [
                o[i] * s["plunge"] + eq[0] - d["q"][0],
                o[i + 1] * s["pitch"] + eq[1] - d["q"][1],
                o[i + 2] * s["plunge_rate"],
                o[i + 3] * s["pitch_rate"],
            ]
        )
        if self.x is None:
            # the first estimate: the measured section states, the lags quasi-steady, no gust
            self.x = np.zeros(d["Ad"].shape[0])
            self.x[:4] = y
        else:
            # predict with the action applied over the last interval, then correct with y
            self.x = d["Ad"] @ self.x + d["Bd"] * (self.last - self.trim)
        self.x = self.x + d["L"] @ (y - d["C"] @ self.x)
        u = self.trim - float(d["K"] @ self.x)
        self.last = float(np.clip(u, -1.0, 1.0))
        return np.array([self.last], dtype=np.float32)
