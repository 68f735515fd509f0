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

from dataclasses import dataclass

import numpy as np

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
