"""The error a simulation raises when it cannot go on (every model family raises it).

Bad *input* raises ``ValueError`` subclasses that name the argument
(:class:`~flutter_env.models.config.ConfigError`, :class:`~flutter_env.geometry.GeometryError`,
:class:`~flutter_env.aero.contour.FlowError`); a run that starts well and then
leaves the model's validity raises :class:`SimulationError`.
"""

from __future__ import annotations

__all__ = ["SimulationError"]


class SimulationError(RuntimeError):
    """A run that cannot go on: a point collapsed onto a neighbour, left the
    contour's neighbourhood, the section's pitch left the model's range, or the
    state turned non-finite. The message says which, when and by how much."""
