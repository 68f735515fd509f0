"""Streamlines by the paper's explicit second-order Runge–Kutta scheme
(eq. 9), with the velocity potential integrated along them (eq. 15).

In steady flow dφ/dt along a path moving with the fluid is |u|², so the same
RK2 step that advances the position advances φ:

    z_{m+1} = z_m + Δt/2 [U(z_m) + U(z_m + Δt U(z_m))]
    φ_{m+1} = φ_m + Δt/2 [|U(z_m)|² + |U(z_m + Δt U(z_m))|²]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .contour import FlowError, points_inside

__all__ = ["Streamline", "streamline"]


@dataclass(frozen=True)
class Streamline:
    """A traced streamline: pseudo-times ``t``, points ``z`` and the RK2 potential ``phi``.

    ``stopped`` says why tracing ended early ("" when all steps were taken).
    """

    t: np.ndarray
    z: np.ndarray
    phi: np.ndarray
    stopped: str = ""


def streamline(
    solution,
    start,
    step: float = 0.01,
    n_steps: int = 1000,
    phi0=None,
    branch: str | None = None,
    x_max: float | None = None,
) -> Streamline:
    """Trace a streamline from ``start`` with the RK2 scheme of eq. (9).

    Parameters
    ----------
    solution : PanelSolution
    start : complex
        A point outside the airfoil.
    step : float
        The pseudo-time step Δt (same time units as U∞).
    n_steps : int
        Maximum number of steps.
    phi0 : float, optional
        Initial potential. By default Re w±(start) on ``branch`` (by default
        "upper" when the start lies above the chord line through the TE, else
        "lower"), as in the paper's Fig. 10.
    x_max : float, optional
        Stop once Re z exceeds this.
    """
    z0 = complex(start)
    if not np.isfinite(z0):
        raise FlowError(f"streamline start {start!r} is not finite")
    if not (np.isfinite(step) and step > 0):
        raise FlowError(f"streamline step must be positive, got {step!r}")
    if int(n_steps) < 1:
        raise FlowError(f"n_steps must be >= 1, got {n_steps!r}")
    if points_inside(np.array([z0]), solution.nodes)[0]:
        raise FlowError(f"streamline start {start!r} lies inside the airfoil")
    if phi0 is None:
        if branch is None:
            branch = "upper" if z0.imag >= solution.nodes[0].imag else "lower"
        phi0 = float(solution.potential(z0, branch))
    zs = np.empty(int(n_steps) + 1, dtype=complex)
    ph = np.empty(int(n_steps) + 1)
    zs[0], ph[0] = z0, phi0
    stopped = ""
    m = 0
    for m in range(int(n_steps)):
        U1 = complex(solution.velocity(zs[m]))
        zp = zs[m] + step * U1
        U2 = complex(solution.velocity(zp))
        zs[m + 1] = zs[m] + 0.5 * step * (U1 + U2)
        ph[m + 1] = ph[m] + 0.5 * step * (abs(U1) ** 2 + abs(U2) ** 2)
        if not np.isfinite(zs[m + 1]):
            stopped = "non-finite velocity"
            break
        if x_max is not None and zs[m + 1].real > x_max:
            m += 1
            stopped = "x_max reached"
            break
    else:
        m = int(n_steps)
    k = m + 1 if stopped != "non-finite velocity" else m + 1
    if stopped == "non-finite velocity":
        k = m + 1
        zs, ph = zs[:k], ph[:k]
    else:
        zs, ph = zs[: m + 1], ph[: m + 1]
    t = step * np.arange(zs.size)
    return Streamline(t=t, z=zs, phi=ph, stopped=stopped)
