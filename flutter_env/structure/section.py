"""The classical typical section: a rigid airfoil on a plunge and a pitch spring.

Notation of Theodorsen (NACA Report 496, 1935), Bisplinghoff, Ashley & Halfman
(*Aeroelasticity*, 1955) and Hodges & Pierce (*Introduction to Structural
Dynamics and Aeroelasticity*, 2nd ed. 2011), their typical section:

* b semichord; the elastic axis (EA) lies a·b aft of mid-chord (−1 < a < 1);
* h plunge of the EA, positive DOWN; α pitch, positive NOSE UP;
* x_α = (x_CG − x_EA)/b, r_α² = I_α/(m b²) with I_α about the EA;
* ω_h, ω_α uncoupled natural frequencies, σ = ω_h/ω_α;
* μ = m/(π ρ b²), the section mass ratio;
* ζ_h, ζ_α viscous damping ratios: c_h = 2 m ζ_h ω_h, c_α = 2 I_α ζ_α ω_α.

Equations of motion (the typical-section equations of those texts, with viscous
damping added; L positive up, M_ea positive nose up)::

    m ḧ   + S_α α̈ + c_h ḣ + k_h h        = −L
    S_α ḧ + I_α α̈ + c_α α̇ + k_α F(α)     = M_ea

with S_α = m x_α b, k_h = m ω_h², k_α = I_α ω_α² and the pitch restoring
function F of :meth:`SectionParameters.pitch_restoring_function`.

Nondimensional form (τ = ω_α t, ξ = h/b, primes d/dτ): dividing the plunge row
by m b ω_α² and the pitch row by m b² ω_α² gives the matrices of
:meth:`SectionParameters.nondimensional_matrices`::

    M̄ = [[1, x_α], [x_α, r_α²]],  D̄ = diag(2 ζ_h σ, 2 ζ_α r_α²),  K̄ = diag(σ², r_α²),

with the aerodynamic forces −L/(m b ω_α²) and M_ea/(m b² ω_α²) on the right.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .._checks import real_number

__all__ = ["FixedBody", "SectionBody", "SectionParameters"]


@dataclass(frozen=True)
class SectionParameters:
    """Nondimensional parameters of the typical section (notation in the module docstring).

    Parameters
    ----------
    a : float
        Elastic-axis position, in semichords aft of mid-chord; −1 < a < 1 (on the chord).
    x_alpha : float
        Centre of gravity aft of the elastic axis, in semichords; |x_α| ≤ 2 (the
        centre of gravity on the chord, which is 2 semichords long).
    r_alpha2 : float
        Squared radius of gyration about the elastic axis, r_α² = I_α/(m b²), in
        [1e-4, 4] (a radius of gyration from 1/100 of a semichord to a chord); it
        must exceed x_α² (the inertia about the centre of gravity is positive).
    sigma : float
        Frequency ratio ω_h/ω_α in [1e-3, 100].
    mu : float
        Mass ratio m/(π ρ b²) in [1e-2, 1e10]: from a section of 1/100 of the air
        it displaces (aircraft wings have about 5-200) to the in-vacuo limit, where
        the air's loads are 1e-10 of the inertia.
    zeta_h, zeta_alpha : float
        Viscous damping ratios of plunge and pitch, in [0, 10] (10: ten times
        the critical damping).
    beta_alpha : float
        Cubic pitch-spring coefficient (rad⁻²): F = d + β_α d³, positive hardening;
        |β_α| ≤ 1e6 (at 1e6 the cubic doubles the linear spring at d = 1 mrad).
    freeplay : float
        Half-width δ (rad) of the pitch freeplay gap, in [0, 0.5] (the flows'
        validity, |α − α0| ≤ 0.5 rad).
    alpha0 : float
        Angle (rad) at which the pitch spring is unloaded (preload / mean offset),
        |α0| ≤ π/2.

    These ranges keep every matrix and the restoring moment k_α F(α) finite and
    cover the sections of the literature (Theodorsen, Hodges & Pierce, Lee, Price & Wong).

    Raises
    ------
    ValueError
        Naming the parameter and its value, for a non-finite, boolean or string
        value or one outside the ranges above.
    """

    a: float
    x_alpha: float
    r_alpha2: float
    sigma: float
    mu: float
    zeta_h: float = 0.0
    zeta_alpha: float = 0.0
    beta_alpha: float = 0.0
    freeplay: float = 0.0
    alpha0: float = 0.0

    def __post_init__(self):
        checked = {
            "a": real_number("a", self.a, low=-1.0, high=1.0, low_open=True, high_open=True, why="EA on the chord"),
            "x_alpha": real_number("x_alpha", self.x_alpha, low=-2.0, high=2.0, why="the CG on the chord"),
            "r_alpha2": real_number(
                "r_alpha2", self.r_alpha2, low=1e-4, high=4.0, why="a radius of gyration from b/100 to a chord"
            ),
            "sigma": real_number("sigma", self.sigma, low=1e-3, high=100.0, why="the frequency ratio omega_h/omega_a"),
            "mu": real_number("mu", self.mu, low=1e-2, high=1e10, why="the mass ratio m/(pi rho b^2)"),
            "zeta_h": real_number("zeta_h", self.zeta_h, low=0.0, high=10.0, why="a damping ratio"),
            "zeta_alpha": real_number("zeta_alpha", self.zeta_alpha, low=0.0, high=10.0, why="a damping ratio"),
            "beta_alpha": real_number(
                "beta_alpha", self.beta_alpha, low=-1e6, high=1e6, why="the cubic of the pitch spring, rad^-2"
            ),
            "freeplay": real_number(
                "freeplay", self.freeplay, low=0.0, high=0.5, why="rad; the flows are valid to |alpha - alpha0| <= 0.5"
            ),
            "alpha0": real_number("alpha0", self.alpha0, low=-math.pi / 2, high=math.pi / 2, why="rad"),
        }
        if checked["r_alpha2"] <= checked["x_alpha"] ** 2:
            raise ValueError(
                f"r_alpha2 must exceed x_alpha**2 (positive inertia about the centre of gravity), "
                f"got r_alpha2={self.r_alpha2!r} with x_alpha={self.x_alpha!r}"
            )
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------------ presets

    @classmethod
    def lee_price_wong(cls, **overrides) -> SectionParameters:
        """Lee, Price & Wong (Prog. Aerosp. Sci. 35, 1999) set: μ = 100, a = −0.5,
        x_α = 0.25, r_α = 0.5 (r_α² = 0.25), σ = ω̄ = 0.2, undamped; ``overrides``
        replace fields (e.g. ``beta_alpha=3.0`` for their hardening cubic case)."""
        return dataclasses.replace(cls(a=-0.5, x_alpha=0.25, r_alpha2=0.25, sigma=0.2, mu=100.0), **overrides)

    @classmethod
    def textbook(cls, **overrides) -> SectionParameters:
        """The textbook example set a = −0.2, x_α = 0.1, r_α² = 0.24, σ = 0.4, μ = 20
        (Hodges & Pierce's flutter example); ``overrides`` replace fields."""
        return dataclasses.replace(cls(a=-0.2, x_alpha=0.1, r_alpha2=0.24, sigma=0.4, mu=20.0), **overrides)

    # ------------------------------------------------------- structural matrices

    def mass(self, b: float, rho: float) -> float:
        """Section mass per unit span m = μ π ρ b² (kg/m for b in m, ρ in kg/m³)."""
        b = real_number("b", b, positive=True)
        rho = real_number("rho", rho, positive=True)
        return self.mu * np.pi * rho * b**2

    def mass_matrix(self, b: float, rho: float) -> np.ndarray:
        """[[m, S_α], [S_α, I_α]] in coordinates (h, α), S_α = m x_α b, I_α = m r_α² b²."""
        m = self.mass(b, rho)
        return m * np.array([[1.0, self.x_alpha * b], [self.x_alpha * b, self.r_alpha2 * b**2]])

    def damping_matrix(self, b: float, rho: float, omega_alpha: float) -> np.ndarray:
        """diag(c_h, c_α) = diag(2 m ζ_h ω_h, 2 I_α ζ_α ω_α), coordinates (h, α)."""
        m = self.mass(b, rho)
        w = real_number("omega_alpha", omega_alpha, positive=True)
        return np.diag([2.0 * m * self.zeta_h * self.sigma * w, 2.0 * m * self.r_alpha2 * b**2 * self.zeta_alpha * w])

    def stiffness_matrix(self, b: float, rho: float, omega_alpha: float) -> np.ndarray:
        """diag(k_h, k_α) = diag(m ω_h², I_α ω_α²): the linear springs, coordinates (h, α).

        The pitch entry is the slope of the restoring moment at the unloaded
        spring when there is no freeplay; the nonlinear moment is
        :meth:`restoring_moment`.
        """
        m = self.mass(b, rho)
        w = real_number("omega_alpha", omega_alpha, positive=True)
        return np.diag([m * (self.sigma * w) ** 2, m * self.r_alpha2 * b**2 * w**2])

    def nondimensional_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(M̄, D̄, K̄) of the module docstring: the dimensional matrices divided by m
        with b = ω_α = 1 (coordinates (ξ, α), time τ = ω_α t)."""
        mass = np.array([[1.0, self.x_alpha], [self.x_alpha, self.r_alpha2]])
        damping = np.diag([2.0 * self.zeta_h * self.sigma, 2.0 * self.zeta_alpha * self.r_alpha2])
        stiffness = np.diag([self.sigma**2, self.r_alpha2])
        return mass, damping, stiffness

    # ------------------------------------------------------ nonlinear pitch spring

    @property
    def is_linear(self) -> bool:
        """True when F(α) = α: no cubic, no freeplay, no preload."""
        return self.beta_alpha == 0.0 and self.freeplay == 0.0 and self.alpha0 == 0.0

    def pitch_restoring_function(self, alpha) -> np.ndarray:
        """F(α), the pitch restoring moment over k_α (vectorised, radians).

        With d the spring deflection after the freeplay gap,

            s = α − α0,   d = 0 for |s| ≤ δ,   d = s − δ·sign(s) for |s| > δ,

        the cubic acts on that deflection: F = d + β_α d³. So the freeplay is a
        gap in the spring and the spring beyond it is the cubic one; δ = 0 gives
        the plain cubic α + β_α α³ (shifted by α0), β_α = 0 the plain freeplay.
        """
        alpha = np.asarray(alpha, dtype=float)
        s = alpha - self.alpha0
        d = np.sign(s) * np.maximum(np.abs(s) - self.freeplay, 0.0)
        return d + self.beta_alpha * d**3

    def restoring_moment(self, alpha, b: float, rho: float, omega_alpha: float) -> np.ndarray:
        """Pitch spring moment k_α F(α) (N·m/m for SI inputs; vectorised in α)."""
        k_alpha = self.stiffness_matrix(b, rho, omega_alpha)[1, 1]
        return k_alpha * self.pitch_restoring_function(alpha)


# ------------------------------------------------------------------ the rigid part of a model


class SectionBody:
    """The typical section as the rigid body of a model: the springs of ``params`` about
    the elastic axis x = b(1 + a), advanced by velocity Verlet.

    The unsteady model (:class:`~flutter_env.models.unsteady.model.UnsteadyFlutterModel`)
    hangs the segment's points on it, so ``points`` (their rest positions, body frame) and
    ``point_mass`` (each) are taken out of the mass matrix: μ, x_α, r_α² describe the whole
    body. :class:`~flutter_env.models.unsteady.section_model.SectionModel`, the section
    alone on the flow, has no points.

    Coordinates q = (h, α) (plunge down, pitch nose up), generalised forces F = (-L, M_ea).

    Attributes
    ----------
    params, b, rho, omega_alpha : the section and its scales
    z_ref : complex, the elastic axis (the pitch axis of the flow)
    M, C : (2, 2) mass (less the points') and damping matrices; k_h, k_alpha the springs
    """

    moving = True

    def __init__(self, params: SectionParameters, b: float, rho: float, omega_alpha: float, point_mass=0.0, points=()):
        self.params = params
        self.b, self.rho, self.omega_alpha = b, rho, omega_alpha
        self.z_ref = complex(b * (1.0 + params.a), 0.0)
        M = params.mass_matrix(b, rho)
        for xs in points:  # the points' share of the section's inertia, at rest
            d = (xs - self.z_ref).real
            M = M - point_mass * np.array([[1.0, d], [d, abs(xs - self.z_ref) ** 2]])
        if np.any(np.linalg.eigvalsh(M) <= 0):
            raise ValueError(
                f"the moving points' mass {point_mass:g} exceeds the section's own (μ = {params.mu:g}): "
                "the rigid part's mass matrix is not positive definite"
            )
        self.M = M
        self.C = params.damping_matrix(b, rho, omega_alpha)
        K = params.stiffness_matrix(b, rho, omega_alpha)
        self.k_h, self.k_alpha = K[0, 0], K[1, 1]

    def rest_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(q, q̇) at rest with the pitch spring unloaded: (0, α0), (0, 0)."""
        return np.array([0.0, self.params.alpha0]), np.zeros(2)

    def elastic(self, q) -> np.ndarray:
        """The springs' generalised forces (k_h h, k_α F(α))."""
        M_a = self.params.restoring_moment(np.array([q[1]]), self.b, self.rho, self.omega_alpha)[0]
        return np.array([self.k_h * q[0], M_a])

    def accel(self, q, qd, F) -> np.ndarray:
        """q̈ = M⁻¹ (F - C q̇ - springs)."""
        return np.linalg.solve(self.M, F - self.C @ qd - self.elastic(q))

    def predict(self, q, qd, qdd, dt):
        """Velocity Verlet's explicit half: (q_{n+1}, q̇_{n+½}, q̇*), q̇* = q̇_{n+½} + ½Δt q̈_n the
        velocity extrapolated to t_{n+1} for the flow's wall condition."""
        qd_half = qd + 0.5 * dt * qdd
        return q + dt * qd_half, qd_half, qd_half + 0.5 * dt * qdd

    def correct(self, q, qd_half, F, dt):
        """Velocity Verlet's implicit half with the loads F_{n+1}: (q̇_{n+1}, q̈_{n+1}) from
        ½Δt⁻¹·2M(q̇_{n+1} - q̇_{n+½}) = F_{n+1} - C q̇_{n+1} - K(q_{n+1})."""
        lhs = 2.0 * self.M / dt + self.C
        qd = np.linalg.solve(lhs, 2.0 * self.M @ qd_half / dt + F - self.elastic(q))
        return qd, self.accel(q, qd, F)


class FixedBody:
    """The rigid airfoil held at the angle of attack ``alpha`` (the segment alone): no
    degrees of freedom; ``z_ref`` is the pitch axis of its flow (unused: it never pitches)."""

    moving = False

    def __init__(self, alpha: float, z_ref: complex):
        self.alpha = alpha
        self.z_ref = z_ref

    def rest_state(self) -> tuple[np.ndarray, np.ndarray]:
        return np.array([0.0, self.alpha]), np.zeros(2)
