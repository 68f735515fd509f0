"""The morphing trailing-edge segment: the paper's elastic segment as the
typical section's actuator, defined by chord fractions.

A segment spans x/c ∈ [x1, x2] of one or both surfaces. Its moving point sits
at the middle, x = (x1 + x2)/2, on rods to the nodes at x1 and x2 (the rod
ends; with ``x2 = 1`` the rear one is the trailing edge, which stays put), and
``half_width`` panels of equal length lie under each rod: the contour is
meshed with a uniform patch over the span (cosine spacing elsewhere), so the
segment's extent is the chord fraction asked for whatever the panel count. A
node count alone would not do: near the trailing edge the cosine-spaced
panels are 1e-4 of the chord long.

With both surfaces (the default) the two points, driven together, bend the
segment's camber line: the morphing trailing edge. Moving both down by δ
changes the static C_L of a NACA 0012 at chord 2 by about -8.8 δ for the
span 0.85-1 (measured by ``scripts/v1_design.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import integer, real_number
from ..geometry import Airfoil

__all__ = ["TrailingEdgeSegment", "segment_stations", "segment_airfoil"]

SURFACES = ("lower", "upper")


@dataclass(frozen=True)
class TrailingEdgeSegment:
    """A segment over x/c ∈ ``span`` of ``surfaces``, ``half_width`` panels per rod.

    span : (x1, x2), 0 < x1 < x2 ≤ 1 (chord fractions from the leading edge).
    surfaces : a tuple of "lower", "upper" (one moving point on each).
    half_width : panels under each rod (FlutterConfig.half_width), ≥ 1.
    """

    span: tuple = (0.85, 1.0)
    surfaces: tuple = SURFACES
    half_width: int = 3

    def __post_init__(self):
        try:
            x1, x2 = self.span
        except (TypeError, ValueError):
            raise ValueError(f"span must be a pair (x1, x2) of chord fractions, got {self.span!r}") from None
        x1 = real_number("span[0]", x1, low=0.0, low_open=True, high=1.0, high_open=True)
        x2 = real_number("span[1]", x2, low=0.0, low_open=True, high=1.0)
        if not x2 - x1 >= 0.01:
            raise ValueError(f"span must have x2 - x1 >= 0.01 of the chord, got {self.span!r}")
        object.__setattr__(self, "span", (x1, x2))
        surfaces = tuple(self.surfaces) if not isinstance(self.surfaces, str) else (self.surfaces,)
        if not surfaces or len(set(surfaces)) != len(surfaces) or any(s not in SURFACES for s in surfaces):
            raise ValueError(f"surfaces must be distinct names among {SURFACES}, got {self.surfaces!r}")
        object.__setattr__(self, "surfaces", tuple(s for s in SURFACES if s in surfaces))
        object.__setattr__(self, "half_width", integer("half_width", self.half_width, low=1, high=50))

    @property
    def chord_fraction(self) -> float:
        return self.span[1] - self.span[0]


def segment_stations(n_panels: int, segment: TrailingEdgeSegment) -> np.ndarray:
    """x/c of the nodes of each surface: cosine spacing with a uniform patch of
    2·half_width panels over the segment's span (cosine nodes closer than half
    a patch panel to the patch are dropped). Returns the stations (0 .. 1); their
    count sets the panel count, n_panels/2 + 1 up to the few dropped."""
    half = integer("n_panels", n_panels, low=6) // 2
    x1, x2 = segment.span
    i = segment.half_width
    beta = np.linspace(0.0, np.pi, half + 1)
    x = 0.5 * (1.0 - np.cos(beta))
    patch = np.linspace(x1, x2, 2 * i + 1)
    h = (x2 - x1) / (2 * i)
    keep = x[(x < x1 - 0.5 * h) | (x > x2 + 0.5 * h)]
    xs = np.unique(np.concatenate([keep, patch]))
    xs[0], xs[-1] = 0.0, 1.0
    return xs


def segment_airfoil(
    code: str = "0012", chord: float = 2.0, n_panels: int = 120, segment: TrailingEdgeSegment | None = None
) -> tuple[Airfoil, tuple]:
    """A NACA 4-digit airfoil meshed for ``segment`` and the moving node of each of
    its surfaces: (airfoil, moving_nodes) for FlutterConfig (with half_width =
    segment.half_width)."""
    seg = segment if segment is not None else TrailingEdgeSegment()
    xs = segment_stations(n_panels, seg)
    af = Airfoil.naca4(code, chord=chord, stations=xs)
    z = af.nodes
    le = af.leading_edge_index
    xmid = 0.5 * (seg.span[0] + seg.span[1]) * chord
    moving = []
    for s in seg.surfaces:
        idx = np.arange(0, le) if s == "lower" else np.arange(le + 1, z.size - 1)
        d = int(idx[np.argmin(np.abs(z[idx].real - xmid))])
        if abs(z[d].real - xmid) > 1e-9 * chord:  # (the patch puts a node there exactly)
            raise AssertionError(f"no node at the segment's middle x = {xmid:g} on the {s} surface")
        moving.append(d)
    af = Airfoil(nodes=af.nodes, name=f"NACA {code}, segment {seg.span[0]:g}-{seg.span[1]:g}")
    return af, tuple(moving)
