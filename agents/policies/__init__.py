"""Policies for every env id, and the specification strings the commands take:

    uncontrolled          the neutral action (no damping, no force)
    random                uniform actions from the action space (seeded)
    constant:<v>          the same action v ∈ [-1, 1] for every actuator
    feedback:<g1,g2,...>  a linear law a = clip(g · obs + b) (:class:`FeedbackPolicy`; on v1 the
                          section's block, :class:`SectionFeedbackPolicy`)
    lqr[:q_h,q_alpha,r]   v1 and v2: LQR on Jones's model of the section (:mod:`.lqr`; on v2 designed
                          at the nominal U/U_F = 1.1, :mod:`.envelope`)
    trim-lqr[:trim,q_h,q_alpha,r]
                          v2: a trimmed push plus LQR about the pushed equilibrium, both scheduled
                          over the speed (:mod:`.envelope`)
    scheduled-lqr[:q_h,q_alpha,r]
                          v2: LQR about the unpushed equilibrium, scheduled over the speed
    semi-active[:w_h,w_alpha,w_beta,w_alpha_dot]
                          AirfoilFlutter-v2: the hinge damper on when s·β̇ > 0, s = w · the state's
                          deviations (default s = α - α_eq), else off (:mod:`.semi_active`)
    clipped-lqr[:q_h,q_alpha,r]
                          AirfoilFlutter-v2: clipped-optimal semi-active control, the damper set to
                          give the hinge moment of an LQR on Jones's flap model where it can
    trim-lqg[:trim,q_h,q_alpha,r]
                          AirfoilFlutterForcing-v2: trim-lqr's regulator on a Kalman filter whose
                          model holds the turbulence's shaping filter (:mod:`.lqg`)
    ppo:<path>            a stable-baselines3 PPO run folder or model .zip (sac:<path>, td3:<path>
                          for those algorithms' models, e.g. rl-zoo3 runs; :mod:`.learned`)

Loading a ``ppo:`` model unpickles code: only load files you trust.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from ..errors import AgentError
from .envelope import DEFAULT_TRIM, DEFAULT_TRIM_WEIGHTS, SCHEDULE, EnvelopeLQR, is_envelope_env, parse_trim_lqr
from .feedback import OBS_PER_POINT, FeedbackPolicy, neutral_action, parse_feedback
from .learned import ALGORITHMS, ENV_ID_ATTRIBUTE, PPOPolicy, resolve_model_path
from .lqg import EnvelopeLQG
from .lqr import LQRPolicy, actuator_authority, parse_lqr
from .section import SECTION_OBS, SectionFeedbackPolicy, is_section_env, section_start
from .semi_active import DEFAULT_SWITCHING, ClippedLQR, SwitchingDamper, is_flap_env, parse_switching

__all__ = [
    "ALGORITHMS",
    "DEFAULT_TRIM",
    "DEFAULT_TRIM_WEIGHTS",
    "SCHEDULE",
    "DEFAULT_SWITCHING",
    "ClippedLQR",
    "EnvelopeLQG",
    "EnvelopeLQR",
    "SwitchingDamper",
    "is_flap_env",
    "parse_switching",
    "is_envelope_env",
    "parse_trim_lqr",
    "ENV_ID_ATTRIBUTE",
    "OBS_PER_POINT",
    "SECTION_OBS",
    "FeedbackPolicy",
    "LQRPolicy",
    "PPOPolicy",
    "SectionFeedbackPolicy",
    "actuator_authority",
    "is_section_env",
    "make_policy",
    "neutral_action",
    "parse_feedback",
    "parse_lqr",
    "resolve_model_path",
]


def make_policy(spec: str, env: gym.Env, seed: int | None = None):
    """A callable obs -> action for a policy specification (see module doc)."""
    kind, _, arg = spec.partition(":")
    if not isinstance(spec, str):
        raise AgentError(f"a policy specification must be a string, got {spec!r}")
    if kind == "uncontrolled" and not arg:
        a0 = neutral_action(env)
        return lambda obs: a0
    if kind == "random" and not arg:
        # a child of the seed's SeedSequence: not the stream the env's np_random draws from the same seed
        rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
        low, high = env.action_space.low, env.action_space.high
        return lambda obs: rng.uniform(low, high).astype(np.float32)
    if kind == "constant":
        try:
            v = float(arg)
        except ValueError:
            raise AgentError(f"constant policy needs a number in [-1, 1], got {arg!r}") from None
        if not (np.isfinite(v) and -1.0 <= v <= 1.0):
            raise AgentError(f"constant action must lie in [-1, 1], got {v!r}")
        a = np.full(env.action_space.shape, v, dtype=np.float32)
        return lambda obs: a
    if kind == "feedback" and is_section_env(env):
        fb = parse_feedback(arg)
        if fb.gains.size > SECTION_OBS:
            raise AgentError(
                f"feedback on a v1 env takes at most {SECTION_OBS} gains (h, alpha, h_dot, alpha_dot), got {arg!r}"
            )
        return SectionFeedbackPolicy(gains=fb.gains, bias=fb.bias, start=section_start(env))
    if kind == "semi-active":
        if not is_flap_env(env):
            raise AgentError("semi-active switches a hinge damper: it needs AirfoilFlutter-v2 (the flap)")
        return SwitchingDamper(parse_switching(arg))
    if kind == "clipped-lqr":
        return ClippedLQR(env, **parse_lqr(arg))
    if kind in ("lqr", "trim-lqr", "scheduled-lqr", "trim-lqg") and is_flap_env(env):
        raise AgentError(
            f"{kind} is designed for the morphing segment's force (v1, AirfoilFlutterForcing-v2); AirfoilFlutter-v2's"
            " actuator is a hinge damper: use semi-active[:weights], constant:<v> or a learned agent"
        )
    if kind == "trim-lqg":
        if not is_envelope_env(env):
            raise AgentError("trim-lqg is scheduled over the flight envelope: it needs AirfoilFlutterForcing-v2")
        return EnvelopeLQG(env, **{"trim": DEFAULT_TRIM, **DEFAULT_TRIM_WEIGHTS, **parse_trim_lqr(arg)})
    if kind == "lqr" and is_envelope_env(env):
        return EnvelopeLQR(env, speeds=(1.1,), trim=0.0, **parse_lqr(arg))
    if kind == "scheduled-lqr":
        if not is_envelope_env(env):
            raise AgentError("scheduled-lqr is scheduled over the flight envelope: it needs a v2 env")
        return EnvelopeLQR(env, speeds=SCHEDULE, trim=0.0, **parse_lqr(arg))
    if kind == "trim-lqr":
        if not is_envelope_env(env):
            raise AgentError(
                "trim-lqr is scheduled over the flight envelope: it needs a v2 env (AirfoilFlutterForcing-v2)"
            )
        return EnvelopeLQR(
            env, speeds=SCHEDULE, **{"trim": DEFAULT_TRIM, **DEFAULT_TRIM_WEIGHTS, **parse_trim_lqr(arg)}
        )
    if kind == "lqr":
        if not is_section_env(env):
            raise AgentError(
                "lqr is designed on the typical section: it needs a v1 or v2 env (AirfoilFlutter[Forcing]-v1,"
                " AirfoilFlutterForcing-v2)"
            )
        return LQRPolicy(env, **parse_lqr(arg))
    if kind == "feedback":
        fb = parse_feedback(arg)
        base = env.unwrapped
        n_points = int(getattr(base, "n_points", 1))
        n_act = int(np.prod(env.action_space.shape))
        if n_act % n_points:
            raise AgentError(f"cannot split {n_act} actions over {n_points} moving points")
        per_point = n_act // n_points
        return lambda obs: fb(obs, n_points, per_point)
    if kind in ALGORITHMS:
        if not arg:
            raise AgentError(f"{kind} policy needs a path: {kind}:<run folder or model.zip>")
        return PPOPolicy(arg, env, algo=kind)
    raise AgentError(
        f"unknown policy {spec!r}; use uncontrolled, random, constant:<v>, feedback:<g1,g2,...>, lqr[:q_h,q_alpha,r]"
        " (v1, v2), trim-lqr[:trim,q_h,q_alpha,r] (v2), scheduled-lqr[:q_h,q_alpha,r] (v2),"
        " semi-active[:w_h,w_alpha,w_beta,w_alpha_dot] (AirfoilFlutter-v2), ppo:<path>, sac:<path> or td3:<path>"
    )
