"""What the flow modules below the panel method share: the flow error and the
inside-the-contour test (so that :mod:`~flutter_env.aero.streamlines` and
:mod:`~flutter_env.aero.panel` do not import each other)."""

from __future__ import annotations

import numpy as np

__all__ = ["FlowError", "points_inside"]


class FlowError(ValueError):
    """Bad input to a flow solution or evaluation (e.g. a point inside the airfoil)."""


def points_inside(z: np.ndarray, nodes: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """True for points strictly inside the contour (even-odd rule, vectorised).

    Points within ``tol``·chord of the contour count as outside (on it).
    """
    z = np.asarray(z, dtype=complex).ravel()
    a = nodes[:-1][None, :]
    b = nodes[1:][None, :]
    zz = z[:, None]
    cond = (a.imag > zz.imag) != (b.imag > zz.imag)
    with np.errstate(divide="ignore", invalid="ignore"):
        xcross = a.real + (zz.imag - a.imag) * (b.real - a.real) / (b.imag - a.imag)
    crossings = np.sum(cond & (zz.real < xcross), axis=1)
    inside = (crossings % 2) == 1
    if inside.any():
        scale = float(np.max(np.abs(nodes - nodes[0])))
        d = b - a
        t = np.clip(((zz - a) * np.conj(d)).real / (np.abs(d) ** 2), 0.0, 1.0)
        dist = np.min(np.abs(zz - (a + t * d)), axis=1)
        inside &= dist > tol * scale
    return inside
