"""The onset velocity: the one place that says how the air arrives at the body.

In the body frame (x along the chord, the airfoil pitched by α and plunging by h, h
positive down) the air's velocity relative to the body at a point z is

    W(z) = U∞ e^{iα} + i ḣ e^{iα} + i α̇ (z - z_ref),

the free stream seen from the pitched frame, the plunge's relative velocity (the body
moving down, the air moving up relative to it) and the pitch rate about the axis z_ref
(complex numbers as points and velocities, W = u + iv). The unsteady flow's no-penetration
condition is (W - v_wall)·n = 0 at every collocation point
(:class:`~flutter_env.aero.unsteady.UnsteadyFlow`, dense) and the compiled stepper
(:mod:`flutter_env.models.unsteady.fast`) evaluates the same arithmetic with
:func:`translation_velocity` and :func:`onset_at`. A disturbance of the onset (a gust) is
added here, once, for both.
"""

from __future__ import annotations

import numpy as np

from .._numba import jit_inline

__all__ = ["onset_at", "onset_velocity", "translation_velocity"]


def onset_velocity(U_inf: float, alpha: float, h_dot: float, alpha_dot: float, z, z_ref: complex):
    """W(z) of the module docstring at the points ``z`` (body frame)."""
    rot = np.exp(1j * alpha)
    return U_inf * rot + 1j * h_dot * rot + 1j * alpha_dot * (z - z_ref)


@jit_inline
def translation_velocity(U, rot, h_dot):
    """The part of W that is the same at every point: U∞ e^{iα} + i ḣ e^{iα} (rot = e^{iα})."""
    return U * rot + 1j * h_dot * rot


@jit_inline
def onset_at(translation, alpha_dot, z, z_ref):
    """W(z) = translation + i α̇ (z - z_ref), compiled (the kernels' per-point onset)."""
    return translation + 1j * alpha_dot * (z - z_ref)
