"""Every parameter of the flutter model (paper §5–6) in one validated, frozen
dataclass, and the geometry of the moving points and their rods.

The defaults are the "paper" model of docs/design.md: one moving point at knot 2
of the paper-default airfoil, rods to the adjacent nodes (i = 1), E = m = ρ = 1,
Δt = 0.01, p∞ = 0, the paper's pressure expression and tributary-length force.
Every other reading of the paper is an option with its own name.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._checks import integer, real_number
from ..aero.inflow import Gust
from ..geometry import Airfoil
from ..structure.section import SectionParameters

__all__ = [
    "AERO_MODELS",
    "DT_MIN",
    "FIDELITIES",
    "ConfigError",
    "FlutterConfig",
    "PHYSICAL_RANGES",
    "PRESSURE_MODELS",
    "SOLVERS",
    "STRUCTURES",
    "WAKE_MODELS",
]

PRESSURE_MODELS = ("paper", "bernoulli")
AERO_MODELS = ("quasi_steady", "unsteady")
STRUCTURES = ("segment", "typical_section")
WAKE_MODELS = ("body", "inertial", "free")
PHI_GAUGES = ("paper", "infinity")
SOLVERS = ("fast", "dense")
#: How the unsteady model treats the segment's deformation: "exact" moves the panels (the
#: reference); "transpiration" keeps the undeformed contour and carries the deformation in the
#: wall condition (first order: the turned normal, the wall's velocity and the transpiration
#: velocity d(U_t δn)/ds; flutter_env.models.unsteady.transpiration).
FIDELITIES = ("exact", "transpiration")
SPEED_READINGS = ("gamma", "velocity")
FORCE_SCALES = ("tributary", "c3_chord2", "c3_chord1")
NORMAL_READINGS = ("bisector", "chord", "undeformed")

#: Accepted (low, high) of the physical parameters, in the model's units (the
#: paper's values are 1, or 0 for p∞). Six decades around the paper's setting:
#: beyond them the model's squared quantities (ρU∞², |γ|², E/ℓ) leave the range in
#: which its forces and the env's rewards are representable, and no regime of the
#: paper lies there. U∞ = 0 (no flow) is allowed for the model; the environments
#: need U∞ ≥ 1e-3 (their rewards are relative to the lift L0 ∝ ρU∞²).
PHYSICAL_RANGES = {
    "U_inf": (0.0, 1e3),
    "E": (1e-3, 1e3),
    "mass": (1e-3, 1e3),
    "rho": (1e-3, 1e3),
    "p_inf": (-1e3, 1e3),
}
#: Smallest Δt: below it one time unit is over 10^6 steps (see
#: flutter_env._checks.MAX_STEPS_PER_CALL), and the backward difference dφ/dt
#: (φ ~ 1) carries round-off of 1e-16/Δt > 1e-10.
DT_MIN = 1e-6
#: max_displacement is accepted within [MAX_DISPLACEMENT_RANGE[0], MAX_DISPLACEMENT_RANGE[1]] × chord.
MAX_DISPLACEMENT_RANGE = (1e-6, 1.0)


class ConfigError(ValueError):
    """An invalid flutter-model parameter; the message names it and its value."""


def _default_airfoil() -> Airfoil:
    return Airfoil.paper_default()


def _real(name, value, *, positive=False, nonnegative=False, **bounds):
    return real_number(name, value, positive=positive, nonnegative=nonnegative, error=ConfigError, **bounds)


def _index_tuple(name, value) -> tuple:
    """A tuple of integer indices (knots or nodes), each checked to be an integer."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ConfigError(f"{name} must be a tuple of integer indices, got {value!r}")
    return tuple(integer(f"{name}[{j}]", v, error=ConfigError) for j, v in enumerate(value))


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
        NACA sections). Overrides ``moving_knots`` when given. Indices must be
        integers (not 30.7 or "5").
    half_width : int
        i: the rods join ξ to the fixed nodes z_{δ-i} and z_{δ+i}; for i > 1
        the nodes between lie on the straight rods.
    U_inf, alpha : float
        Free-stream speed in [0, 1e3] and angle of attack (radians, |α| ≤ π/2).
    E : float
        Rod modulus (Hooke's law in relative elongation, §5.2), in [1e-3, 1e3].
    mass : float
        m, the inertia of the moving point (eq. 21), in [1e-3, 1e3].
    rho, p_inf : float
        Density in [1e-3, 1e3] and far-field pressure in [-1e3, 1e3]
        (f∞ = U∞²/2 + p∞/ρ). The ranges (``PHYSICAL_RANGES``) are six decades
        around the paper's setting U∞ = E = m = ρ = 1, p∞ = 0.
    dt : float
        Leapfrog time step Δt (eqs. 17–18), in [1e-6, the stability limit
        ``dt_limit``): below ``DT_MIN`` = 1e-6 a time unit costs over 10^6
        steps and dφ/dt is dominated by round-off.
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
        (+1 is the docs/design.md reading, -ρ dφ/dt); the integer +1 or -1.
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
    aero : {"quasi_steady", "unsteady"}
        The flow model. "quasi_steady" (default) is the paper's: the panel
        system re-solved for each geometry, no wake (docs/design.md points 1-8).
        "unsteady" is :mod:`flutter_env.aero.unsteady`: a shed wake (Kelvin),
        the unsteady Kutta condition, the moving wall, fixed-point ∂φ/∂t.
    structure : {"segment", "typical_section"}
        "segment" (default): the rigid airfoil with its elastic segment.
        "typical_section": the airfoil on plunge and pitch springs
        (``section``, ``U_star``), the segment riding on it as the actuator
        (needs ``aero="unsteady"``).
    section : SectionParameters or None
        The typical section's parameters (Theodorsen's notation; μ, x_α, r_α²
        of the whole section, the points' masses included). Default, for
        ``structure="typical_section"``: Lee, Price & Wong's.
    U_star : float or None
        The section's reduced speed U∞/(b ω_α) (b the semichord), in [0.1, 100].
    p_in : float or None
        Unsteady flow: the pressure inside the airfoil behind the segment
        (the point's load is (p - p_in) n ℓ); None: p∞ (a vented interior).
    pretension : float
        Unsteady flow: a tension T0 ≥ 0 in each rod at rest (added to E·strain).
    wake : {"body", "inertial", "free"}
        Unsteady flow: the wake model (:mod:`flutter_env.aero.wake`).
    wake_slots : int
        Unsteady flow, body-frame wake: slots kept explicitly (each U∞Δt long);
        beyond them the far wake is the exponential state-space filter of
        :mod:`flutter_env.aero.far_wake` (``far_wake="exponential"``) or
        nothing (``"none"``: circulation to infinity).
    far_wake : {"exponential", "none"}
    gust : Gust or None
        Unsteady flow: a frozen vertical gust the airfoil flies through
        (:class:`flutter_env.aero.inflow.Gust`: step, sine, 1-cos or a sampled record);
        None (default): still air. The quasi-steady model has no wake and so no gust
        response; a gust there is refused.
    fidelity : {"exact", "transpiration"}
        Unsteady flow: "exact" (default) re-solves the panel system about the moved
        contour (the reference, any deformation the rods allow); "transpiration" keeps
        the undeformed contour, its matrix factored once, and puts the segment's
        deformation into the wall condition and the pressure to first order (the
        deformed panels' normals, the wall's velocity and the transpiration velocity
        d(U_t δn)/ds at the fixed collocation points; the body-frame wake only): about
        8× faster batched (docs/transpiration.md), valid for small deformations (each moved panel
        turned by at most :data:`~flutter_env.models.unsteady.transpiration.MAX_ROTATION`;
        beyond it a run stops with an error that points at "exact").
    max_displacement : float or None
        A run stops with an error when a point moves farther than this from
        ξ*. Default: the shorter rest length of its rods. Given, it must lie
        in [1e-6, 1] × the chord (``MAX_DISPLACEMENT_RANGE``).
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
    pressure: str | None = None
    solver: str = "fast"
    phi_gauge: str = "paper"
    dphi_sign: int = 1
    speed: str = "gamma"
    force_scale: str = "tributary"
    normal: str = "bisector"
    max_displacement: float | None = None
    stability_check: str = "raise"
    aero: str = "quasi_steady"
    structure: str = "segment"
    section: object | None = None
    U_star: float | None = None
    p_in: float | None = None
    pretension: float = 0.0
    wake: str = "body"
    wake_slots: int = 40
    far_wake: str = "exponential"
    gust: object | None = None
    fidelity: str = "exact"

    def __post_init__(self):
        if self.aero not in AERO_MODELS:
            raise ConfigError(f"aero must be one of {AERO_MODELS}, got {self.aero!r}")
        if self.structure not in STRUCTURES:
            raise ConfigError(f"structure must be one of {STRUCTURES}, got {self.structure!r}")
        if self.pressure is None:  # each flow model's default reading of the point's load
            object.__setattr__(self, "pressure", "paper" if self.aero == "quasi_steady" else "bernoulli")
        self._check_unsteady()
        if not isinstance(self.airfoil, Airfoil):
            raise ConfigError(f"airfoil must be a flutter_env.geometry.Airfoil, got {type(self.airfoil).__name__}")
        for name, (low, high) in PHYSICAL_RANGES.items():
            object.__setattr__(self, name, _real(name, getattr(self, name), low=low, high=high))
        object.__setattr__(
            self, "dt", _real("dt", self.dt, low=DT_MIN, why="smaller steps make any run unboundedly long")
        )
        object.__setattr__(self, "alpha", _real("alpha", self.alpha))
        if abs(self.alpha) > np.pi / 2:
            raise ConfigError(f"alpha is in radians and must lie in [-π/2, π/2], got {self.alpha!r}")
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
        sign = integer("dphi_sign", self.dphi_sign, error=ConfigError)
        if sign not in (1, -1):
            raise ConfigError(f"dphi_sign must be the integer +1 or -1, got {self.dphi_sign!r}")
        object.__setattr__(self, "dphi_sign", sign)
        object.__setattr__(self, "half_width", integer("half_width", self.half_width, low=1, error=ConfigError))
        object.__setattr__(self, "moving_knots", _index_tuple("moving_knots", self.moving_knots))
        if self.moving_nodes is not None:
            object.__setattr__(self, "moving_nodes", _index_tuple("moving_nodes", self.moving_nodes))
        if self.max_displacement is not None:
            chord = self.airfoil.chord
            lo, hi = (f * chord for f in MAX_DISPLACEMENT_RANGE)
            object.__setattr__(
                self,
                "max_displacement",
                _real(
                    "max_displacement",
                    self.max_displacement,
                    low=lo,
                    high=hi,
                    why=f"{MAX_DISPLACEMENT_RANGE[0]:g} to {MAX_DISPLACEMENT_RANGE[1]:g} chord, chord {chord:g}",
                ),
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
                warnings.warn(msg, stacklevel=3)

    def _check_unsteady(self):
        if self.fidelity not in FIDELITIES:
            raise ConfigError(f"fidelity must be one of {FIDELITIES}, got {self.fidelity!r}")
        if self.aero == "quasi_steady":
            if self.fidelity != "exact":
                raise ConfigError(
                    'fidelity="transpiration" needs aero="unsteady": the paper\'s quasi-steady model solves'
                    " the steady flow about the deformed shape itself"
                )
            if self.gust is not None:
                raise ConfigError(
                    'gust needs aero="unsteady": the paper\'s quasi-steady model has no wake and no gust'
                    " response (its flow is the steady one about the current shape)"
                )
            if self.structure != "segment":
                raise ConfigError(
                    f'structure="{self.structure}" needs aero="unsteady" (the quasi-steady flow has no wake)'
                )
            return
        if self.gust is not None and not isinstance(self.gust, Gust):
            raise ConfigError(f"gust must be a flutter_env.aero.inflow.Gust or None, got {self.gust!r}")
        if self.wake not in WAKE_MODELS:
            raise ConfigError(f"wake must be one of {WAKE_MODELS}, got {self.wake!r}")
        if self.fidelity == "transpiration" and self.wake != "body":
            raise ConfigError(
                f'fidelity="transpiration" needs wake="body" (its wake is the flat body-frame one about the'
                f" undeformed contour), got wake={self.wake!r}"
            )
        if self.far_wake not in ("exponential", "none"):
            raise ConfigError(f'far_wake must be "exponential" or "none", got {self.far_wake!r}')
        if self.far_wake == "exponential" and self.wake != "body":
            object.__setattr__(self, "far_wake", "none")
        object.__setattr__(self, "wake_slots", integer("wake_slots", self.wake_slots, low=1, error=ConfigError))
        object.__setattr__(self, "pretension", _real("pretension", self.pretension, low=0.0, high=1e3))
        if self.p_in is not None:
            object.__setattr__(self, "p_in", _real("p_in", self.p_in, low=-1e3, high=1e3))
        if self.normal != "bisector" or self.force_scale != "tributary":
            raise ConfigError(
                "normal and force_scale are readings of the quasi-steady model's point load; on the unsteady flow"
                ' the load is the tributary one along the bisector (normal="bisector", force_scale="tributary")'
            )
        if self.phi_gauge != "paper" or self.speed != "gamma" or self.dphi_sign != 1:
            raise ConfigError(
                "phi_gauge, speed and dphi_sign are readings of the quasi-steady model's pressure;"
                " the unsteady flow has one potential (gauge-fixed at infinity) and one surface speed"
            )
        if self.structure == "typical_section":
            sec = self.section if self.section is not None else SectionParameters.lee_price_wong()
            if not isinstance(sec, SectionParameters):
                raise ConfigError(f"section must be a SectionParameters, got {type(sec).__name__}")
            object.__setattr__(self, "section", sec)
            if self.U_star is None:
                raise ConfigError('structure="typical_section" needs U_star, the reduced speed U∞/(b ω_α)')
            object.__setattr__(self, "U_star", _real("U_star", self.U_star, low=0.1, high=100.0))
        elif self.section is not None or self.U_star is not None:
            raise ConfigError('section and U_star belong to structure="typical_section"')

    @property
    def semichord(self) -> float:
        return 0.5 * self.airfoil.chord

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
