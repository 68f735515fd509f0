"""The linear-quadratic regulator of the v1 envs (the typical section with a morphing
trailing edge): ``lqr[:q_h,q_alpha,r]`` is a linear-quadratic regulator designed on R. T. Jones's
state-space model of the same section (:func:`flutter_env.theory.jones_state_space`:
Theodorsen's apparent mass plus Jones's two-lag circulatory lift, at the env's
U/(b ω_α)), with the actuator as a quasi-static input: per unit action the lift and
moment coefficients the segment makes on the section held at its equilibrium pitch
(measured from the env's own model, :func:`actuator_authority`; the segment's
modes are 16 times faster than the flutter). The design is discrete (zero-order
hold over the env's control interval) about the static equilibrium, with
J = Σ q_h (Δh/A_h)² + q_α (Δα/A_α)² + r a². The two lag (wake) states are not
observed: they are estimated by integrating their own equations, driven by the
observed plunge and pitch (a model-based observer; the lag dynamics are stable, so
the estimate forgets its start). Forcing: a = clip(-K x̂). Damping (the input is
c ≥ 0 times the points' velocity, bilinear): clipped-optimal semi-active control
(Dyke et al. 1996), the full damper when the LQR force it would need opposes the
points' velocity, none otherwise.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.linalg import expm, solve_discrete_are

from flutter_env.errors import SimulationError
from flutter_env.models import FlutterModel
from flutter_env.theory import jones_state_space

from ..errors import AgentError
from .section import SECTION_OBS

__all__ = ["LQRPolicy", "actuator_authority", "advance_lag", "design_lqr", "parse_lqr", "section_design_model"]


_AUTHORITY: dict = {}


def actuator_authority(base) -> tuple[float, float]:
    """(ΔC_L, ΔC_M about the elastic axis) per unit action of the env ``base``'s actuator on
    the section held at its equilibrium pitch: the static equilibrium of the segment under
    the held force ±F_max on the rigid airfoil (half the difference of the two)."""
    cfg = base.config
    key = (id(cfg), base.F_max)
    hit = _AUTHORITY.get(key)
    if hit is not None and hit[0] is cfg:  # the entry holds its config: an id is never reused under it
        return hit[1]
    held = cfg.replace(structure="segment", section=None, U_star=None, alpha=float(base.own.q_eq[1]))
    model = FlutterModel(held)
    qc = 0.5 * cfg.rho * cfg.U_inf**2 * 2.0  # q∞ c
    out = []
    for a in (1.0, -1.0):
        f = -1j * a * base.F_max
        eq = model.equilibrium(force=f, full=True)
        model.set_state_vector(eq.state)
        model.advance(1, force=f)
        out.append((model.state.lift / qc, model.state.moment / (qc * 2.0)))
    dCL = 0.5 * (out[0][0] - out[1][0])
    dCM = 0.5 * (out[0][1] - out[1][1])
    _AUTHORITY[key] = (cfg, (dCL, dCM))
    return dCL, dCM


def section_design_model(cfg, alpha_eq, dCL, dCM):
    """Jones's model of the section of ``cfg`` (its U_star; the units b = U∞ = 1 of the envs)
    linearised about the pitch ``alpha_eq`` (the cubic spring's slope there), with the actuator
    as the input column B (ΔC_L, ΔC_M per unit action): (A, B, the JonesStateSpace)."""
    sec = cfg.section
    linear = dataclasses.replace(sec, beta_alpha=0.0, freeplay=0.0)
    U, b = cfg.U_inf, 1.0
    w_alpha = U / (b * cfg.U_star)
    sys = jones_state_space(linear, U, b=b, omega_alpha=w_alpha)
    # the pitch spring's slope at the equilibrium (the cubic stiffens it: 1 + 3 β d²)
    d = float(alpha_eq) - sec.alpha0
    slope = 1.0 + 3.0 * sec.beta_alpha * d * d
    A = np.array(sys.A) + np.outer(sys.pitch_spring_column, np.eye(6)[1]) * (slope - 1.0)
    Bu = np.array(sys.B) @ np.array([dCL, dCM])
    return A, Bu, sys


def design_lqr(cfg, alpha_eq, dCL, dCM, dt, A_h, A_alpha, q_h=1.0, q_alpha=1.0, r=1.0) -> dict:
    """The discrete LQR of the module docstring for the section of ``cfg`` (its U_star) about
    the pitch ``alpha_eq`` (the cubic spring's slope there), the actuator's (ΔC_L, ΔC_M) per unit
    action, the control interval ``dt``, J = Σ q_h (Δh/A_h)² + q_α (Δα/A_α)² + r a². Returns K,
    the closed loop's eigenvalues and the lag states' equations discretised over ``dt``."""
    A, Bu, _ = section_design_model(cfg, alpha_eq, dCL, dCM)
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * dt, Bu * dt
    E = expm(M)
    Ad, Bd = E[:n, :n], E[:n, n : n + 1]
    ctrb = np.hstack([np.linalg.matrix_power(Ad, j) @ Bd for j in range(n)])
    if np.linalg.matrix_rank(ctrb, tol=1e-10 * np.abs(ctrb).max()) < n:
        unstable = np.abs(np.linalg.eigvals(Ad)) >= 1
        if unstable.any():
            raise AgentError("lqr: the design model has an unstable mode the actuator cannot reach (uncontrollable)")
    Q = np.diag([q_h / A_h**2, q_alpha / A_alpha**2, 0, 0, 0, 0])
    try:
        P = solve_discrete_are(Ad, Bd, Q, np.array([[r]]))
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise AgentError(f"lqr: the Riccati equation has no stabilising solution ({exc})") from None
    K = np.linalg.solve(r + Bd.T @ P @ Bd, Bd.T @ P @ Ad)[0]
    # the lag states' own equations, discretised over the interval (q held linearly)
    A_lag, B_lag = A[4:6, 4:6], A[4:6, 0:4]
    Phi = expm(A_lag * dt)
    return {
        "K": K,
        "closed_loop": np.linalg.eigvals(Ad - Bd @ K[None, :]),
        "A_lag": A_lag,
        "B_lag": B_lag,
        "dt": dt,
        "Phi": Phi,
        "Gam": np.linalg.solve(A_lag, (Phi - np.eye(2))),  # ∫ e^{A s} ds
    }


def advance_lag(d: dict, lag, q, q_prev) -> np.ndarray:
    """The lag (wake) states' estimate one control interval on (``d``: :func:`design_lqr`'s
    A_lag, B_lag, Phi, Gam), driven by the section's (h, α, ḣ, α̇) ``q`` and ``q_prev``; the
    first call (``lag`` None) starts from the quasi-steady lag."""
    if lag is None:
        # start from the quasi-steady lag: ẋ = 0, x = -A_lag⁻¹ B_lag q
        return -np.linalg.solve(d["A_lag"], d["B_lag"] @ q)
    qm = 0.5 * (q + q_prev)  # the motion over the interval, at its midpoint
    return d["Phi"] @ lag + d["Gam"] @ (d["B_lag"] @ qm)


class LQRPolicy:
    """The LQR of the module docstring for a v1 env (one per episode: it keeps the lag estimate)."""

    def __init__(self, env, q_h: float = 1.0, q_alpha: float = 1.0, r: float = 1.0):
        for name, v in (("q_h", q_h), ("q_alpha", q_alpha), ("r", r)):
            if not (np.isfinite(v) and v >= 0):
                raise AgentError(f"lqr weight {name} must be a finite number >= 0, got {v!r}")
        if not r > 0:
            raise AgentError(f"lqr weight r must be > 0 (the cost of the action), got {r!r}")
        base = env.unwrapped
        self.base = base
        cfg = base.config
        try:
            dCL, dCM = actuator_authority(base)
        except SimulationError as exc:
            raise AgentError(f"lqr: no static equilibrium to linearise about ({exc})") from None
        ref = base.ref
        d = design_lqr(
            cfg, float(base.own.q_eq[1]), dCL, dCM, base.substeps * cfg.dt,
            ref.plunge_amplitude, ref.pitch_amplitude, q_h, q_alpha, r,
        )  # fmt: skip
        self.K, self.closed_loop = d["K"], d["closed_loop"]
        self.A_lag, self.B_lag, self.dt, self.Phi, self.Gam = d["A_lag"], d["B_lag"], d["dt"], d["Phi"], d["Gam"]
        self.q_eq = np.array([base.own.q_eq[0], base.own.q_eq[1]])
        self.lag = None
        self.q_prev = None
        self.last = 0.0

    def _section_state(self, obs) -> np.ndarray:
        """(Δh, Δα, ḣ, α̇) about the equilibrium from the scaled observation."""
        ref, s = self.base.ref, self.base.scales
        i = 6 * self.base.k
        o = np.asarray(obs, dtype=float)[i : i + SECTION_OBS]
        h = o[0] * s["plunge"] + ref.mean_q[0]
        a = o[1] * s["pitch"] + ref.mean_q[1]
        return np.array([h - self.q_eq[0], a - self.q_eq[1], o[2] * s["plunge_rate"], o[3] * s["pitch_rate"]])

    def _estimate(self, q) -> np.ndarray:
        d = {"A_lag": self.A_lag, "B_lag": self.B_lag, "Phi": self.Phi, "Gam": self.Gam}
        self.lag = advance_lag(d, self.lag, q, self.q_prev)
        self.q_prev = q
        return np.concatenate([q, self.lag])

    def force_action(self, obs) -> float:
        x = self._estimate(self._section_state(obs))
        return float(-self.K @ x)

    def __call__(self, obs) -> np.ndarray:
        u = self.force_action(obs)
        if self.base.control == "forcing":
            a = float(np.clip(u, -1.0, 1.0))
        else:
            # clipped-optimal: the damper where the wanted force -i u F_max opposes the points' velocity
            o = np.asarray(obs, dtype=float)
            vy = np.mean([o[6 * p + 3] for p in range(self.base.k)])  # scaled normal (y) velocity
            wanted = -u  # the force's y component, in units of F_max
            a = 1.0 if wanted * vy < 0 else -1.0
        self.last = a
        return np.array([a], dtype=np.float32)


def parse_lqr(arg: str) -> dict:
    """The weights of an ``lqr:q_h,q_alpha,r`` specification (empty: the defaults)."""
    if not arg:
        return {}
    try:
        vals = [float(v) for v in arg.split(",")]
    except ValueError:
        raise AgentError(f"lqr weights must be 'q_h,q_alpha,r' (numbers), got {arg!r}") from None
    if len(vals) != 3 or not all(math.isfinite(v) for v in vals):
        raise AgentError(f"lqr weights must be three finite numbers 'q_h,q_alpha,r', got {arg!r}")
    return dict(zip(("q_h", "q_alpha", "r"), vals, strict=True))
