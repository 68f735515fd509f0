"""Every parameter of the flutter model (paper §5–6) in one validated, frozen
dataclass, and the geometry of the moving points and their rods.

The defaults are the "paper" model of DESIGN.md: one moving point at knot 2
of the paper-default airfoil, rods to the adjacent nodes (i = 1), E = m = ρ = 1,
Δt = 0.01, p∞ = 0, the paper's pressure expression and tributary-length force.
Every other reading of the paper is an option with its own name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .._checks import real_number
from ..geometry import Airfoil

__all__ = ["FlutterConfig", "ConfigError", "PRESSURE_MODELS", "SOLVERS"]

PRESSURE_MODELS = ("paper", "bernoulli")
PHI_GAUGES = ("paper", "infinity")
SOLVERS = ("fast", "dense")
SPEED_READINGS = ("gamma", "velocity")
FORCE_SCALES = ("tributary", "c3_chord2", "c3_chord1")
NORMAL_READINGS = ("bisector", "chord", "undeformed")


class ConfigError(ValueError):
    """An invalid flutter-model parameter; the message names it and its value."""


def _default_airfoil() -> Airfoil:
    return Airfoil.paper_default()


def _real(name, value, *, positive=False, nonnegative=False):
    return real_number(name, value, positive=positive, nonnegative=nonnegative, error=ConfigError)


@dataclass(frozen=True)
class FlutterConfig:
    """Parameters of the elastic-segment flutter model (non-dimensional units).

    Attributes
    ----------
    airfoil : Airfoil
        The undeformed ("stationary", superscript *) airfoil. Default: the
        paper default (chord 2, n = 240).
    moving_knots : tuple of int
        Spline knots that move (each a point ξδ). Default ``(2,)``, the lower-
        surface point of the paper's Fig. 13. Knot 0 (the TE) cannot move.
    moving_nodes : tuple of int or None
        Node indices instead of knots (needed for airfoils without knots, e.g.
        NACA sections). Overrides ``moving_knots`` when given.
    half_width : int
        i: the rods join ξ to the fixed nodes z_{δ-i} and z_{δ+i}; for i > 1
        the nodes between lie on the straight rods.
    U_inf, alpha : float
        Free-stream speed and angle of attack (radians).
    E : float
        Rod modulus (Hooke's law in relative elongation, §5.2).
    mass : float
        m, the inertia of the moving point (eq. 21).
    rho, p_inf : float
        Density and far-field pressure (f∞ = U∞²/2 + p∞/ρ).
    dt : float
        Leapfrog time step Δt (eqs. 17–18).
    pressure : {"paper", "bernoulli"}
        "paper": p = ρ(|u|²/2 - dφ/dt + f∞) (the paper's eq. 23 continued);
        "bernoulli": p = p∞ + ρ(U∞²/2 - |u|²/2 - ∂φ/∂t), ∂φ/∂t = dφ/dt - v·∇φ.
    solver : {"fast", "dense"}
        Flow engine: "fast" (default) uses a low-rank update of a fixed
        factorisation, with the same numbers; "dense" re-solves the whole
        panel system every step (the reference).
    phi_gauge : {"paper", "infinity"}
        Reading option: the additive constant of φ. "paper" (default) is
        eqs. (12)–(13) as printed, whose constant moves with the geometry and
        so enters dφ/dt at the point; "infinity" drops it (φ's constant fixed
        far from the airfoil, as the Cauchy–Lagrange integral with a constant
        f∞ assumes). See docs/paper_reproduction.md.
    dphi_sign : {+1, -1}
        Reading option: the sign of the dφ/dt term in the point's pressure
        (+1 is the DESIGN.md reading, -ρ dφ/dt).
    speed : {"gamma", "velocity"}
        Reading option: |u(ξ)| as the nodal sheet strength |γ| (default) or as
        |V(ξ)| of eq. (7) taken at the sheet itself (the principal value, the
        mean of the fluid-side and inner velocities).
    force_scale : {"tributary", "c3_chord2", "c3_chord1"}
        Reading option: the length multiplying p·n (default: half the sum of
        the two adjacent panel lengths; or the paper's printed "c³" with c = 2
        or c = 1).
    normal : {"bisector", "chord", "undeformed"}
        Reading option: the inward normal at ξ: bisector of the adjacent
        panels' inward normals (default), normal to the chord joining the rod
        ends, or the fixed normal of the undeformed airfoil at ξ*.
    max_displacement : float or None
        A run stops with an error when a point moves farther than this from
        ξ*. Default: the shorter rest length of its rods.
    stability_check : {"raise", "warn", "off"}
        What to do when Δt exceeds the leapfrog limit of the stiffest rod mode.
    """

    airfoil: Airfoil = field(default_factory=_default_airfoil)
    moving_knots: tuple = (2,)
    moving_nodes: tuple | None = None
    half_width: int = 1
    U_inf: float = 1.0
    alpha: float = 0.0
    E: float = 1.0
    mass: float = 1.0
    rho: float = 1.0
    p_inf: float = 0.0
    dt: float = 0.01
    pressure: str = "paper"
    solver: str = "fast"
    phi_gauge: str = "paper"
    dphi_sign: int = 1
    speed: str = "gamma"
    force_scale: str = "tributary"
    normal: str = "bisector"
    max_displacement: float | None = None
    stability_check: str = "raise"

    def __post_init__(self):
        if not isinstance(self.airfoil, Airfoil):
            raise ConfigError(f"airfoil must be a flutter_env.geometry.Airfoil, got {type(self.airfoil).__name__}")
        for name in ("E", "mass", "rho", "dt"):
            object.__setattr__(self, name, _real(name, getattr(self, name), positive=True))
        object.__setattr__(self, "U_inf", _real("U_inf", self.U_inf, nonnegative=True))
        object.__setattr__(self, "alpha", _real("alpha", self.alpha))
        if abs(self.alpha) > np.pi / 2:
            raise ConfigError(f"alpha is in radians and must lie in [-π/2, π/2], got {self.alpha!r}")
        object.__setattr__(self, "p_inf", _real("p_inf", self.p_inf))
        for name, allowed in (
            ("pressure", PRESSURE_MODELS),
            ("phi_gauge", PHI_GAUGES),
            ("solver", SOLVERS),
            ("speed", SPEED_READINGS),
            ("force_scale", FORCE_SCALES),
            ("normal", NORMAL_READINGS),
            ("stability_check", ("raise", "warn", "off")),
        ):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        if self.dphi_sign not in (1, -1):
            raise ConfigError(f"dphi_sign must be +1 or -1, got {self.dphi_sign!r}")
        hw = self.half_width
        if isinstance(hw, bool) or not isinstance(hw, (int, np.integer)) or hw < 1:
            raise ConfigError(f"half_width must be an integer >= 1, got {hw!r}")
        object.__setattr__(self, "half_width", int(hw))
        object.__setattr__(self, "moving_knots", tuple(self.moving_knots))
        if self.moving_nodes is not None:
            object.__setattr__(self, "moving_nodes", tuple(int(i) for i in self.moving_nodes))
        if self.max_displacement is not None:
            object.__setattr__(
                self, "max_displacement", _real("max_displacement", self.max_displacement, positive=True)
            )
        idx = self.moving_indices  # validates the points and their rods
        if len(idx) == 0:
            raise ConfigError("moving_knots is empty: at least one moving point is needed")
        if self.stability_check != "off":
            limit = self.dt_limit
            if self.dt >= limit:
                msg = (
                    f"dt = {self.dt!r} is above the leapfrog stability limit {limit:.4g} of the stiffest"
                    f" rod mode (2/ω, ω² = k_max/m with k_max the rods' axial stiffness)"
                )
                if self.stability_check == "raise":
                    raise ConfigError(msg)
                import warnings

                warnings.warn(msg, stacklevel=3)

    # -- derived --------------------------------------------------------------

    def replace(self, **changes) -> FlutterConfig:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def n_points(self) -> int:
        return len(self.moving_indices)

    @property
    def moving_indices(self) -> tuple:
        """Node index δ of each moving point, validated."""
        af = self.airfoil
        n = af.n_panels
        if self.moving_nodes is not None:
            idx = list(self.moving_nodes)
            for i in idx:
                if not (0 < i < n):
                    raise ConfigError(f"moving node {i} is out of range 1..{n - 1} (node 0 is the trailing edge)")
        else:
            if af.knots is None:
                raise ConfigError(f"airfoil {af.name!r} has no spline knots: give moving_nodes (node indices) instead")
            m = af.knots.size - 1
            idx = []
            for k in self.moving_knots:
                if isinstance(k, bool) or not isinstance(k, (int, np.integer)):
                    raise ConfigError(f"moving knot {k!r} must be an integer knot index")
                if k == 0 or k == m:
                    raise ConfigError(f"moving knot {k} is the trailing edge, which cannot move")
                if not (0 < k < m):
                    raise ConfigError(f"moving knot {k} is out of range 1..{m - 1}")
                idx.append(int(af.knot_indices[k]))
        if len(set(idx)) != len(idx):
            raise ConfigError(f"moving points repeat: {idx}")
        i = self.half_width
        spans = sorted((d - i, d + i, d) for d in idx)
        for lo, hi, d in spans:
            if lo < 0 or hi > n:
                raise ConfigError(
                    f"rods of the point at node {d} with half_width {i} reach past the trailing edge"
                    f" (nodes {lo}..{hi}, valid 0..{n})"
                )
        for (lo1, hi1, d1), (lo2, hi2, d2) in zip(spans, spans[1:], strict=False):
            if hi1 > lo2:
                raise ConfigError(
                    f"rods of the moving points at nodes {d1} and {d2} overlap (nodes {lo1}..{hi1}"
                    f" and {lo2}..{hi2}); use points farther apart or a smaller half_width"
                )
        return tuple(idx)

    @property
    def rest_vectors(self) -> np.ndarray:
        """(k, 2) complex: z*_{δ-i} - ξ* and z*_{δ+i} - ξ* for each point."""
        z = self.airfoil.nodes
        i = self.half_width
        return np.array([[z[d - i] - z[d], z[d + i] - z[d]] for d in self.moving_indices])

    @property
    def rest_lengths(self) -> np.ndarray:
        return np.abs(self.rest_vectors)

    @property
    def displacement_bound(self) -> np.ndarray:
        """Per point: the largest |ξ - ξ*| before a run is stopped."""
        if self.max_displacement is not None:
            return np.full(self.n_points, self.max_displacement)
        return self.rest_lengths.min(axis=1)

    @property
    def rod_stiffness(self) -> np.ndarray:
        """(k, 2, 2) linear stiffness of the unstrained rods at ξ*: Σ (E/ℓ_j) t_j t_jᵀ."""
        out = []
        for vecs in self.rest_vectors:
            K = np.zeros((2, 2))
            for v in vecs:
                t = np.array([v.real, v.imag]) / abs(v)
                K += self.E / abs(v) * np.outer(t, t)
            out.append(K)
        return np.array(out)

    @property
    def dt_limit(self) -> float:
        """Leapfrog limit 2/ω_max of the stiffest rod mode (ω² = λ_max(K)/m)."""
        lam = max(np.linalg.eigvalsh(K).max() for K in self.rod_stiffness)
        return 2.0 / np.sqrt(lam / self.mass)
