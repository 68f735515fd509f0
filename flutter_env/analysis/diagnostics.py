"""Diagnostics of the model's readings that are not model options.

The gauge of φ. The complex potential of eqs. (12)–(13), with the paper's
integration constant omitted (as the aero layer implements it), carries an
additive constant that depends on the geometry: deforming the contour shifts
φ by (nearly) the same amount at every point of the field, far away as well
as at the moving point. The flow is unchanged by such a shift, but the
pressure of docs/design.md point 3 contains -ρ dφ/dt at the point alone (the rest
of the contour is rigid), so the rate of the shift acts on the point as a
force. :class:`ReferenceGaugeEngine` removes it: it wraps a flow engine and
subtracts φ(z_ref) - Re(U∞ e^{-iα} z_ref) at a fixed reference point z_ref in
the fluid (default 5 chords upstream), i.e. it measures φ from a fixed point
of the flow, as the Cauchy–Lagrange integral with a constant f∞ requires.
Used by the paper-reproduction report to show how much of the model's
stability comes from the gauge; it is a diagnostic, not a model reading.
"""

from __future__ import annotations

import numpy as np

from ..aero.kernels import TWO_PI, potential_coefficients

__all__ = ["ReferenceGaugeEngine", "potential_at", "gauge_constant"]


def potential_at(nodes, gamma, U_inf, alpha, z, branch="lower") -> np.ndarray:
    """φ = Re w±(z) at field points z of a contour with strengths γ."""
    z = np.atleast_1d(np.asarray(z, dtype=complex))
    pa, pb = potential_coefficients(z, nodes, branch)
    fs = U_inf * np.exp(-1j * alpha)
    w = fs * z + (1j / TWO_PI) * (pa @ gamma[:-1] + pb @ gamma[1:])
    return w.real


def gauge_constant(nodes, gamma, U_inf, alpha, z_ref=-10.0) -> float:
    """φ(z_ref) minus its free-stream part Re(U∞ e^{-iα} z_ref)."""
    fs = U_inf * np.exp(-1j * alpha)
    return float(potential_at(nodes, gamma, U_inf, alpha, z_ref)[0] - (fs * z_ref).real)


class ReferenceGaugeEngine:
    """A flow engine whose φ is measured from the fixed field point z_ref."""

    def __init__(self, inner, config, z_ref: complex = -10.0):
        self.inner = inner
        self.U_inf = config.U_inf
        self.alpha = config.alpha
        self.z_ref = complex(z_ref)
        self.name = f"{getattr(inner, 'name', 'engine')}+gauge"

    def evaluate(self, nodes, need_nodes=True):
        s = self.inner.evaluate(nodes, need_nodes)
        c = gauge_constant(nodes, s.gamma, self.U_inf, self.alpha, self.z_ref)
        s.phi_points = s.phi_points - c
        if s.phi_nodes is not None:
            s.phi_nodes = s.phi_nodes - c
        return s


def reference_gauge(engine, config):
    """engine_wrapper for :func:`~flutter_env.analysis.bifurcation_sweep`."""
    return ReferenceGaugeEngine(engine, config)


__all__ += ["reference_gauge"]
