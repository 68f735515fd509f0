"""Airfoil contours: the paper's complex cubic spline (§2), NACA 4-digit
sections, user coordinates, and the paper's default airfoil.

Every contour is stored in one convention (docs/design.md): points are complex
numbers z = x + iy; the nodes run clockwise, starting at the trailing edge
(TE) and going along the lower surface first; ``nodes[0] == nodes[-1]`` is
the TE; panel k joins nodes k and k+1 (0-based), so n panels have n + 1 nodes.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.linalg import solve_banded

from ._checks import real_number

__all__ = [
    "Airfoil",
    "GeometryError",
    "MAX_PANELS",
    "PAPER_DEFAULT_KNOTS",
    "spline_coefficients",
    "evaluate_spline",
    "signed_area",
    "thin_section",
]

#: Knots of the paper's default airfoil (docs/design.md): chord 2 from the LE at
#: (0, 0) to the TE at (2, 0); knot 2 is the oscillating point ξδ* of Fig. 13.
PAPER_DEFAULT_KNOTS = np.array(
    [
        2.0,
        1.6 - 0.06j,
        1.169 - 0.089j,
        0.5 - 0.09j,
        0.0,
        0.45 + 0.44j,
        1.2 + 0.46j,
        1.65 + 0.25j,
        2.0,
    ]
)


class GeometryError(ValueError):
    """A contour, knot list or airfoil code that cannot describe an airfoil."""


# ---------------------------------------------------------------------------
# The complex cubic spline of §2
# ---------------------------------------------------------------------------


def spline_coefficients(knots: np.ndarray) -> tuple[np.ndarray, ...]:
    """Coefficients (a_k, b_k, c_k, d_k), k = 1..m, of the paper's spline.

    On the interval [p_{k-1}, p_k] (h_k = 1, p_k = k) the spline is
    s_k(p) = a_k + b_k (p - p_k) + c_k (p - p_k)^2 + d_k (p - p_k)^3
    (paper eq. 1). The c_k solve the tridiagonal system of eq. (3),
    c_{k-2} + 4 c_{k-1} + c_k = 3 (ξ_k - 2 ξ_{k-1} + ξ_{k-2}), k = 2..m,
    with c_0 = c_m = 0, by a banded solver applied to the real and the
    imaginary parts separately (the matrix is real). Then a_k = ξ_k,
    d_k = (c_k - c_{k-1}) / 3 and b_k = ξ_k - ξ_{k-1} + c_k - d_k, which give
    interpolation at both ends of every interval and continuous first and
    second derivatives at every interior knot.

    The paper recomputes c_m from the contact condition c_m = 3 d_1 h_1 - c_1;
    with c_0 = 0 that gives d_1 = c_1 / 3 and hence c_m = 0 again, so the
    natural end condition stands at both sides of the trailing edge.

    Returns arrays of length m indexed k - 1 (interval k is entry k - 1), and
    ``c_full`` of length m + 1 holding c_0..c_m.
    """
    xi = np.asarray(knots, dtype=complex)
    m = xi.size - 1
    rhs = 3.0 * (xi[2:] - 2.0 * xi[1:-1] + xi[:-2])  # k = 2..m, unknowns c_1..c_{m-1}
    size = m - 1
    bands = np.zeros((3, size))
    bands[0, 1:] = 1.0  # super-diagonal
    bands[1, :] = 4.0
    bands[2, :-1] = 1.0  # sub-diagonal
    c_inner = solve_banded((1, 1), bands, rhs.real) + 1j * solve_banded((1, 1), bands, rhs.imag)
    c_full = np.concatenate(([0.0], c_inner, [0.0]))
    c = c_full[1:]
    c_prev = c_full[:-1]
    a = xi[1:]
    d = (c - c_prev) / 3.0
    b = xi[1:] - xi[:-1] + c - d
    return a, b, c, d, c_full


def evaluate_spline(knots: np.ndarray, p: np.ndarray, derivative: int = 0) -> np.ndarray:
    """The spline S(p) (or its first or second derivative) at parameters p in [0, m]."""
    a, b, c, d, _ = spline_coefficients(knots)
    m = len(a)
    p = np.asarray(p, dtype=float)
    if np.any((p < 0) | (p > m)) or not np.all(np.isfinite(p)):
        raise GeometryError(f"spline parameter outside [0, {m}]: {p[(p < 0) | (p > m)]!r}")
    k = np.clip(np.ceil(p).astype(int), 1, m)  # interval index, 1-based
    t = p - k  # p - p_k, in [-1, 0]
    ak, bk, ck, dk = a[k - 1], b[k - 1], c[k - 1], d[k - 1]
    if derivative == 0:
        return ak + t * (bk + t * (ck + t * dk))
    if derivative == 1:
        return bk + t * (2.0 * ck + 3.0 * t * dk)
    if derivative == 2:
        return 2.0 * ck + 6.0 * t * dk
    raise ValueError(f"derivative must be 0, 1 or 2, got {derivative!r}")


# ---------------------------------------------------------------------------
# Contour checks
# ---------------------------------------------------------------------------


def signed_area(nodes: np.ndarray) -> float:
    """Shoelace area of a closed contour: positive when counter-clockwise."""
    z = np.asarray(nodes, dtype=complex)
    return 0.5 * float(np.sum(z[:-1].real * z[1:].imag - z[1:].real * z[:-1].imag))


#: Most panels a contour may have: every matrix of the panel method is (n+1)²
#: float64 (134 MB at the cap) and the flow engines keep a few of them, so memory
#: stays within a few GB. The paper uses n = 240, the benchmarks up to 960.
MAX_PANELS = 4096

#: Largest |z| of a node, and the smallest size (largest distance from the first
#: node) of a contour: 12 decades of coordinates, inside which products of
#: coordinates (areas, kernels) stay representable with digits to spare.
MAX_COORDINATE = 1e6
MIN_SIZE = 1e-6

#: Two non-adjacent panels closer than this (times the contour's size) touch.
_TOUCH_TOL = 1e-10


def _candidate_pairs(z: np.ndarray, pad: float) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i, j), i < j, of non-adjacent panels whose bounding boxes, grown by
    ``pad``, overlap: a sweep over the panels sorted by their left ends (a few
    pairs per panel on an airfoil, never an n × n table)."""
    p, q = z[:-1], z[1:]
    n = p.size
    xlo, xhi = np.minimum(p.real, q.real) - pad, np.maximum(p.real, q.real) + pad
    ylo, yhi = np.minimum(p.imag, q.imag) - pad, np.maximum(p.imag, q.imag) + pad
    order = np.argsort(xlo, kind="stable")
    xs = xlo[order]
    # panel order[a] overlaps in x every order[b], b > a, with xlo[order[b]] <= xhi[order[a]]
    stop = np.searchsorted(xs, xhi[order], side="right")
    counts = np.maximum(stop - np.arange(n) - 1, 0)
    first = np.repeat(np.arange(n), counts)
    offset = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
    a, b = order[first], order[first + 1 + offset]
    i, j = np.minimum(a, b), np.maximum(a, b)
    keep = (ylo[i] <= yhi[j]) & (ylo[j] <= yhi[i]) & (j - i > 1) & ~((i == 0) & (j == n - 1))
    i, j = i[keep], j[keep]
    rank = np.lexsort((j, i))  # row-major order, so that the first pair reported is well defined
    return i[rank], j[rank]


def _point_segment_distance(x, a, b):
    d = b - a
    t = np.clip(((x - a) * np.conj(d)).real / (d.real**2 + d.imag**2), 0.0, 1.0)
    return np.abs(x - (a + t * d))


def _contour_defect(z: np.ndarray, scale: float) -> tuple[str, int, int, float] | None:
    """The first defect of a closed contour that is not a simple curve, or None:
    ("cross", i, j, 0) for non-adjacent panels that properly cross,
    ("touch", i, j, distance) for non-adjacent panels that meet or come within
    _TOUCH_TOL·scale of each other without crossing (a node on another panel,
    two nodes at the same point, collinear panels overlapping). (Adjacent panels
    that turn back onto each other by 180° always put a node on a non-adjacent
    panel too, unless the contour encloses no area, which is checked before.)

    Panels i and j cross when the ends of each lie strictly on opposite sides of
    the other: with o1 = cross(d_i, p_j - p_i) and o2 = cross(d_i, q_j - p_i),
    o1·o2 < 0 at (i, j) and at (j, i).
    """
    p, q = z[:-1], z[1:]
    d = q - p
    tol = _TOUCH_TOL * scale
    i, j = _candidate_pairs(z, tol)

    def straddles(a, b):  # the ends of panel b lie on opposite sides of panel a
        o1 = d[a].real * (p[b].imag - p[a].imag) - d[a].imag * (p[b].real - p[a].real)
        o2 = d[a].real * (q[b].imag - p[a].imag) - d[a].imag * (q[b].real - p[a].real)
        return o1 * o2 < 0

    hit = straddles(i, j) & straddles(j, i)
    if hit.any():
        k = int(np.argmax(hit))
        return "cross", int(i[k]), int(j[k]), 0.0
    if i.size:
        dist = np.minimum.reduce(
            [
                _point_segment_distance(p[i], p[j], q[j]),
                _point_segment_distance(q[i], p[j], q[j]),
                _point_segment_distance(p[j], p[i], q[i]),
                _point_segment_distance(q[j], p[i], q[i]),
            ]
        )
        near = dist <= tol
        if near.any():
            k = int(np.argmax(near))
            return "touch", int(i[k]), int(j[k]), float(dist[k])
    return None


def validate_nodes(nodes: np.ndarray, *, name: str = "nodes") -> np.ndarray:
    """Check a contour against the package convention and return it as complex.

    Raises :class:`GeometryError` for non-finite points, an open contour, fewer
    than 3 or more than :data:`MAX_PANELS` panels, zero-length panels, a contour
    that encloses no area (collinear points), a counter-clockwise orientation, or
    a contour that is not a simple closed curve (panels that cross or touch),
    naming the offending value.
    """
    z = np.asarray(nodes)
    if z.ndim != 1:
        raise GeometryError(f"{name} must be a 1-D complex array, got shape {z.shape}")
    if z.dtype.kind not in "biufc":
        raise GeometryError(f"{name} must be numbers (complex points), got an array of dtype {z.dtype}")
    z = z.astype(complex)
    bad = ~np.isfinite(z)
    if bad.any():
        i = int(np.argmax(bad))
        raise GeometryError(f"{name}[{i}] = {z[i]!r} is not finite")
    if z.size < 4:
        raise GeometryError(f"{name} needs at least 4 points (3 panels), got {z.size}")
    if z.size - 1 > MAX_PANELS:
        raise GeometryError(
            f"{name} has {z.size - 1} panels, more than MAX_PANELS = {MAX_PANELS} (the panel matrices"
            " grow as n²: memory would run to many GB)"
        )
    far = np.abs(z) > MAX_COORDINATE
    if far.any():
        i = int(np.argmax(far))
        raise GeometryError(
            f"{name}[{i}] = {z[i]!r} lies farther than {MAX_COORDINATE:g} from the origin (the panel"
            " method's products of coordinates would overflow or lose all precision)"
        )
    scale = float(np.max(np.abs(z - z[0])))
    if scale == 0.0:
        raise GeometryError(f"{name} are all the same point {z[0]!r}")
    if scale < MIN_SIZE:
        raise GeometryError(
            f"{name} span only {scale:.3g} (the largest distance from {name}[0]); a contour must be at"
            f" least {MIN_SIZE:g} across"
        )
    if abs(z[-1] - z[0]) > 1e-12 * scale:
        raise GeometryError(
            f"{name} must be closed (first point is the trailing edge and last point"
            f" repeats it): {name}[0] = {z[0]!r}, {name}[-1] = {z[-1]!r}"
        )
    lengths = np.abs(np.diff(z))
    if np.any(lengths <= 1e-14 * scale):
        i = int(np.argmin(lengths))
        raise GeometryError(f"panel {i} of {name} has zero length: point {z[i]!r} is repeated")
    area = signed_area(z)
    if abs(area) <= 1e-12 * scale**2:
        raise GeometryError(
            f"{name} enclose no area (signed area {area:.3g}, size {scale:.3g}): the points are collinear"
            " or the contour runs back over itself"
        )
    if area > 0:
        raise GeometryError(
            f"{name} run counter-clockwise (signed area {area:.6g} > 0); the convention"
            " is clockwise from the trailing edge along the lower surface first"
            " (reverse the array)"
        )
    defect = _contour_defect(z, scale)
    if defect is not None:
        kind, i, j, value = defect
        pi = f"panel {i} ({complex(z[i]):.6g} -> {complex(z[i + 1]):.6g})"
        pj = f"panel {j} ({complex(z[j]):.6g} -> {complex(z[j + 1]):.6g})"
        if kind == "cross":
            raise GeometryError(f"{name} self-intersect: {pi} crosses {pj}")
        raise GeometryError(
            f"{name} touch themselves without crossing: {pi} and {pj} are {value:.3g} apart"
            " (a contour must be a simple closed curve)"
        )
    return z


# ---------------------------------------------------------------------------
# The airfoil
# ---------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Airfoil:
    """A closed airfoil contour in the package convention.

    Attributes
    ----------
    nodes : complex ndarray, shape (n + 1,)
        Panel end points, clockwise from the trailing edge along the lower
        surface; ``nodes[0] == nodes[-1]``.
    knots : complex ndarray or None
        The spline knots ξ_0..ξ_m (ξ_0 = ξ_m = TE) when built from knots.
    knot_indices : int ndarray or None
        Node index of each knot (knot j is node j·P).
    name : str
        A label for plots and messages.
    """

    nodes: np.ndarray
    knots: np.ndarray | None = None
    knot_indices: np.ndarray | None = None
    name: str = "airfoil"
    points_per_interval: int | None = field(default=None)

    def __post_init__(self):
        z = validate_nodes(self.nodes)
        z.setflags(write=False)
        object.__setattr__(self, "nodes", z)
        if self.knots is not None:
            k = np.asarray(self.knots, dtype=complex).copy()
            k.setflags(write=False)
            object.__setattr__(self, "knots", k)
            ki = np.asarray(self.knot_indices, dtype=int).copy()
            ki.setflags(write=False)
            object.__setattr__(self, "knot_indices", ki)

    # -- derived geometry ---------------------------------------------------

    @property
    def n_panels(self) -> int:
        return self.nodes.size - 1

    @property
    def trailing_edge(self) -> complex:
        return complex(self.nodes[0])

    @property
    def leading_edge_index(self) -> int:
        """Index of the node farthest from the trailing edge."""
        return int(np.argmax(np.abs(self.nodes - self.nodes[0])))

    @property
    def chord(self) -> float:
        """Distance from the trailing edge to the leading-edge node."""
        return float(np.abs(self.nodes[self.leading_edge_index] - self.nodes[0]))

    @property
    def panel_lengths(self) -> np.ndarray:
        return np.abs(np.diff(self.nodes))

    def is_lower(self, index: int) -> bool:
        """True for nodes on the lower surface (TE up to, not including, the LE)."""
        return 0 <= index < self.leading_edge_index

    # -- constructors -------------------------------------------------------

    @classmethod
    def from_knots(cls, knots, points_per_interval: int = 30, name: str = "spline") -> Airfoil:
        """The paper's complex cubic spline (§2) through control points.

        Parameters
        ----------
        knots : sequence of complex
            ξ_0, ξ_1, ..., ξ_m with ξ_0 = ξ_m the trailing edge, listed
            clockwise (lower surface first). At least 4 distinct points.
        points_per_interval : int
            P ≥ 1 nodes per spline interval: nodes s_k(p_{k-1} + j/P),
            j = 0..P-1, k = 1..m, then ξ_m; knot j is node j·P. The contour
            has m·P panels, at most :data:`MAX_PANELS` (checked before any
            node is computed: memory stays bounded).
        """
        if isinstance(points_per_interval, bool) or not isinstance(points_per_interval, (int, np.integer)):
            raise GeometryError(f"points_per_interval must be an integer, got {points_per_interval!r}")
        if points_per_interval < 1:
            raise GeometryError(f"points_per_interval must be >= 1, got {points_per_interval}")
        xi = np.asarray(knots)
        if xi.ndim != 1:
            raise GeometryError(f"knots must be a 1-D sequence of complex numbers, got shape {xi.shape}")
        if xi.dtype.kind not in "iufc":
            raise GeometryError(f"knots must be numbers (complex points), got {knots!r}")
        xi = xi.astype(complex)
        bad = ~np.isfinite(xi)
        if bad.any():
            i = int(np.argmax(bad))
            raise GeometryError(f"knot {i} = {xi[i]!r} is not finite")
        if xi.size < 2 or xi[0] != xi[-1]:
            first = xi[0] if xi.size else None
            last = xi[-1] if xi.size else None
            raise GeometryError(
                f"knots must be closed: the first knot (the trailing edge) must equal the last,"
                f" got {first!r} and {last!r}"
            )
        same = np.flatnonzero(xi[1:] == xi[:-1])
        if same.size:
            i = int(same[0])
            raise GeometryError(f"knots {i} and {i + 1} repeat the same point {xi[i]!r}")
        distinct = np.unique(xi[:-1]).size
        if distinct < 4:
            raise GeometryError(f"need at least 4 distinct knots, got {distinct}: {xi.tolist()!r}")
        m = xi.size - 1
        P = int(points_per_interval)
        if m * P > MAX_PANELS:
            raise GeometryError(
                f"{m} knot intervals × points_per_interval {P} = {m * P} panels, more than MAX_PANELS ="
                f" {MAX_PANELS}: use at most points_per_interval = {max(MAX_PANELS // m, 1)} for {m + 1} knots"
            )
        p = np.arange(m * P) / P  # p_{k-1} + j/P, j = 0..P-1, k = 1..m
        nodes = np.concatenate([evaluate_spline(xi, p), [xi[-1]]])
        nodes[np.arange(m) * P] = xi[:-1]  # exact at the knots (a_k = ξ_k)
        return cls(
            nodes=nodes,
            knots=xi,
            knot_indices=np.arange(m + 1) * P,
            name=name,
            points_per_interval=P,
        )

    @classmethod
    def paper_default(cls, points_per_interval: int = 30) -> Airfoil:
        """The default airfoil of docs/design.md: 8 intervals, P = 30, n = 240 panels."""
        return cls.from_knots(PAPER_DEFAULT_KNOTS, points_per_interval, name="paper default")

    @classmethod
    def naca4(cls, code: str, n_panels: int | None = None, chord: float = 1.0, stations=None) -> Airfoil:
        """A NACA 4-digit section with cosine spacing and a closed trailing edge.

        The thickness uses the closed-TE coefficient -0.1036 for x^4. The
        leading edge is at (0, 0), the trailing edge at (chord, 0); n_panels
        (default 240) must be even (the leading edge is a node). ``stations``:
        instead of the cosine spacing, the nodes' x/c on each surface, strictly
        increasing from 0 to 1 (n_panels is then 2·(len(stations) - 1); e.g. a
        uniform patch for a segment, :func:`flutter_env.structure.actuator.segment_stations`).
        """
        code = str(code).strip()
        if not re.fullmatch(r"\d{4}", code):
            raise GeometryError(f"NACA 4-digit code must be four digits, got {code!r}")
        mc, pc, tc = int(code[0]) / 100.0, int(code[1]) / 10.0, int(code[2:]) / 100.0
        if tc == 0.0:
            raise GeometryError(f"NACA code {code!r} has zero thickness")
        if (mc == 0.0) != (pc == 0.0):
            raise GeometryError(
                f"NACA code {code!r}: camber {mc} and its position {pc} must be both zero or both non-zero"
            )
        if stations is not None:
            x = np.asarray(stations, dtype=float)
            if x.ndim != 1 or x.size < 4 or not np.all(np.isfinite(x)):
                raise GeometryError(f"stations must be a 1-D array of at least 4 finite x/c values, got {stations!r}")
            if x[0] != 0.0 or x[-1] != 1.0 or np.any(np.diff(x) <= 0):
                raise GeometryError("stations must increase strictly from exactly 0 (LE) to exactly 1 (TE)")
            if n_panels is not None and n_panels != 2 * (x.size - 1):
                raise GeometryError(
                    f"n_panels = {n_panels!r} contradicts the {x.size} stations (2·(stations - 1) = {2 * (x.size - 1)})"
                )
            n_panels = 2 * (x.size - 1)
        elif n_panels is None:
            n_panels = 240
        if isinstance(n_panels, bool) or not isinstance(n_panels, (int, np.integer)):
            raise GeometryError(f"n_panels must be an even integer, got {n_panels!r}")
        if n_panels < 6 or n_panels % 2:
            raise GeometryError(f"n_panels must be an even integer >= 6, got {n_panels}")
        if n_panels > MAX_PANELS:
            raise GeometryError(f"n_panels must be at most MAX_PANELS = {MAX_PANELS}, got {n_panels}")
        chord = real_number("chord", chord, low=MIN_SIZE, high=MAX_COORDINATE, error=GeometryError)
        half = n_panels // 2
        if stations is None:
            beta = np.linspace(0.0, np.pi, half + 1)
            x = 0.5 * (1.0 - np.cos(beta))  # 0 (LE) .. 1 (TE)
        yt = 5 * tc * (0.2969 * np.sqrt(x) - 0.1260 * x - 0.3516 * x**2 + 0.2843 * x**3 - 0.1036 * x**4)
        if mc > 0:
            fore = x < pc
            yc = np.where(fore, mc / pc**2 * (2 * pc * x - x**2), mc / (1 - pc) ** 2 * (1 - 2 * pc + 2 * pc * x - x**2))
            dyc = np.where(fore, 2 * mc / pc**2 * (pc - x), 2 * mc / (1 - pc) ** 2 * (pc - x))
        else:
            yc = np.zeros_like(x)
            dyc = np.zeros_like(x)
        theta = np.arctan(dyc)
        upper = (x - yt * np.sin(theta)) + 1j * (yc + yt * np.cos(theta))
        lower = (x + yt * np.sin(theta)) + 1j * (yc - yt * np.cos(theta))
        upper[-1] = lower[-1] = 1.0 + 0j  # exact closed TE (yt(1) is ~1e-17)
        # lower: TE -> LE (reverse), upper: LE -> TE; the LE node is shared
        nodes = np.concatenate([lower[::-1], upper[1:]]) * chord
        return cls(nodes=nodes, name=f"NACA {code}")

    @classmethod
    def from_coordinates(cls, xy, name: str | None = None) -> Airfoil:
        """A user airfoil from an (N, 2) array, complex points, Selig ``.dat`` text,
        or a Selig file (a ``pathlib.Path``, a one-line string naming an existing file,
        or an open file object).

        The points may run either way round and may start at either surface's
        trailing edge (Selig files start at the upper TE). They are re-ordered
        to the package convention (clockwise from the TE, lower surface first)
        and closed: an open (blunt) trailing edge is closed by replacing its two
        end points by their midpoint.
        """
        label = name
        if isinstance(xy, str) and "\n" not in xy.strip():
            # one line cannot hold 4 coordinates: it names a file, or it is a mistake
            if not os.path.isfile(xy.strip()):
                raise GeometryError(f"{xy!r} is neither coordinate text (one line) nor an existing file")
            xy = Path(xy.strip())
        if isinstance(xy, os.PathLike):
            try:
                xy = Path(xy).read_text()
            except (OSError, UnicodeDecodeError) as exc:
                raise GeometryError(f"cannot read the coordinate file {str(xy)!r}: {exc}") from None
        elif hasattr(xy, "read"):
            xy = xy.read()
        if isinstance(xy, bytes):
            try:
                xy = xy.decode()
            except UnicodeDecodeError as exc:
                raise GeometryError(f"coordinate text is not UTF-8: {exc}") from None
        if isinstance(xy, str):
            lines = [ln.strip() for ln in xy.strip().splitlines() if ln.strip()]
            rows = []
            for i, line in enumerate(lines):
                parts = line.replace(",", " ").split()
                try:
                    vals = [float(v) for v in parts]
                except ValueError:
                    if i == 0 and not rows:
                        label = label or line  # Selig header: the airfoil name
                        continue
                    raise GeometryError(f"line {i + 1} of the coordinate text is not two numbers: {line!r}") from None
                if len(vals) != 2:
                    raise GeometryError(f"line {i + 1} of the coordinate text is not two numbers: {line!r}")
                rows.append(vals)
            pts = np.asarray(rows, dtype=float)
            if pts.size and np.all(pts[0] > 1.5) and pts.shape[0] > 1:
                # Lednicer-style point counts on the first data line are not supported
                raise GeometryError(
                    f"first data line {pts[0].tolist()!r} looks like Lednicer point counts; use Selig format"
                )
            z = pts[:, 0] + 1j * pts[:, 1] if pts.size else np.zeros(0, complex)
        else:
            arr = np.asarray(xy)
            if arr.dtype.kind not in "iufc":
                raise GeometryError(
                    "coordinates must be an (N, 2) array of numbers, complex points, Selig text, or a path or"
                    f" file to read it from; got {type(xy).__name__} {xy!r:.80}"
                )
            if np.iscomplexobj(arr) and arr.ndim == 1:
                z = arr.astype(complex)
            elif arr.ndim == 2 and arr.shape[1] == 2 and not np.iscomplexobj(arr):
                arr = arr.astype(float)
                z = arr[:, 0] + 1j * arr[:, 1]
            else:
                raise GeometryError(f"coordinates must be an (N, 2) array or complex points, got shape {arr.shape}")
        bad = ~np.isfinite(z)
        if bad.any():
            i = int(np.argmax(bad))
            raise GeometryError(f"coordinate {i} = {z[i]!r} is not finite")
        if z.size < 4:
            raise GeometryError(f"need at least 4 coordinates, got {z.size}")
        scale = float(np.max(np.abs(z - z[0])))
        if abs(z[-1] - z[0]) > 1e-12 * scale:
            gap = abs(z[-1] - z[0])
            if gap > 0.05 * scale:
                raise GeometryError(
                    f"coordinates do not form a closed contour: first {z[0]!r}, last {z[-1]!r}"
                    f" (gap {gap:.3g} is over 5 % of the size)"
                )
            te = 0.5 * (z[0] + z[-1])
            z = np.concatenate([[te], z[1:-1], [te]])
        else:
            z = z.copy()
            z[-1] = z[0]
        # drop exact consecutive duplicates
        keep = np.concatenate([[True], np.abs(np.diff(z)) > 1e-14 * scale])
        z = z[keep]
        if signed_area(z) > 0:
            z = z[::-1]  # clockwise from the TE is lower surface first
        return cls(nodes=z, name=label or "airfoil")


def thin_section(thickness: int, n_panels: int = 120) -> Airfoil:
    """The symmetric NACA 00tt section of chord 2 (b = 1), ``thickness`` in percent (1-30):
    the thin sections of the unsteady flow's validation against thin-airfoil theory."""
    if isinstance(thickness, bool) or not isinstance(thickness, (int, np.integer)) or not 1 <= thickness <= 30:
        raise ValueError(f"thickness must be an integer percentage in [1, 30], got {thickness!r}")
    return Airfoil.naca4(f"00{int(thickness):02d}", n_panels=n_panels, chord=2.0)
