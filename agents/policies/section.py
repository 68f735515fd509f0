"""The v1 envs' (typical section) observation layout and its hand-built linear law:
``feedback:<g_h,g_alpha,g_hdot,g_alphadot>[;b]`` on a v1 env is a linear law on the
section's block of the observation (the four entries after the points': (h - h̄)/A_h,
(α - ᾱ)/A_α, ḣ/(A_h ω_F), α̇/(A_α ω_F); a preview reading or v2's air data come after it),
a = clip(g · o + b, -1, 1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flutter_env.envs.v1 import SectionFlutterEnv

__all__ = ["SECTION_OBS", "SectionFeedbackPolicy", "is_section_env", "section_start"]

SECTION_OBS = 4  # the (h, α, ḣ, α̇) entries of a v1 or v2 observation, after the points' 6 each


def section_start(env) -> int:
    """Where the section's block starts in ``env``'s observation (after 6 entries per point)."""
    return 6 * int(env.unwrapped.k)


def is_section_env(env) -> bool:
    """Whether ``env`` is a v1 env (the typical section)."""
    return isinstance(env.unwrapped, SectionFlutterEnv)


@dataclass
class SectionFeedbackPolicy:
    """a = clip(g · o_section + bias, -1, 1)."""

    gains: np.ndarray
    bias: float = 0.0
    start: int = 12  # section_start of the env (2 points)

    def __call__(self, obs) -> np.ndarray:
        o = np.asarray(obs, dtype=float)[self.start : self.start + SECTION_OBS]
        g = np.zeros(SECTION_OBS)
        g[: self.gains.size] = self.gains
        return np.array([np.clip(float(g @ o) + self.bias, -1.0, 1.0)], dtype=np.float32)
