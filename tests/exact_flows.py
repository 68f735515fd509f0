"""Exact potential flows used as references by the aero tests.

Kármán–Trefftz airfoils: the circle |ζ - μ| = R through ζ = b is mapped by

    z = n b [(ζ + b)^n + (ζ - b)^n] / [(ζ + b)^n - (ζ - b)^n],   n = 2 - τ/π,

to an airfoil with a trailing edge of included angle τ at z = n b (ζ = b) and
z ~ ζ at infinity (so U∞, α and Γ are the same in both planes). Writing
f = ((ζ + b)/(ζ - b))^n = exp(n Log((ζ + b)/(ζ - b))) with the principal Log
(its cut is the segment (-b, b), inside the circle), the map is single-valued
outside the circle and

    dz/dζ = 4 n² b² f / ((ζ² - b²) (f - 1)²).

The flow about the circle with clockwise circulation Γ (package sign) is

    F(ζ) = U e^{-iα} (ζ - μ) + U e^{iα} R² / (ζ - μ) + (iΓ / 2π) Log(ζ - μ),

and the Kutta condition (a stagnation point at ζ = b = μ + R e^{-iβ}) gives
Γ = 4π U R sin(α + β). The conjugate velocity in the airfoil plane is
V = (dF/dζ) / (dz/dζ).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class KarmanTrefftz:
    mu: complex = -0.1 + 0.1j  # circle centre (thickness from -Re μ, camber from Im μ)
    tau: float = np.radians(10.0)  # trailing-edge included angle
    b: float = 1.0
    U: float = 1.0
    alpha: float = np.radians(5.0)

    @property
    def n(self) -> float:
        return 2.0 - self.tau / np.pi

    @property
    def R(self) -> float:
        return abs(self.b - self.mu)

    @property
    def beta(self) -> float:
        """The trailing-edge point is ζ = μ + R e^{-iβ}."""
        return -float(np.angle(self.b - self.mu))

    @property
    def circulation(self) -> float:
        return 4.0 * np.pi * self.U * self.R * np.sin(self.alpha + self.beta)

    @property
    def trailing_edge(self) -> complex:
        return complex(self.n * self.b)

    def circle_points(self, n_panels: int) -> np.ndarray:
        """ζ on the circle, uniform in angle, clockwise from the TE (ζ = b), closed."""
        t = 2.0 * np.pi * np.arange(n_panels + 1) / n_panels
        zeta = self.mu + self.R * np.exp(1j * (-self.beta - t))
        zeta[0] = zeta[-1] = self.b
        return zeta

    def map(self, zeta) -> np.ndarray:
        zeta = np.asarray(zeta, dtype=complex)
        f = np.exp(self.n * np.log((zeta + self.b) / (zeta - self.b)))
        return self.n * self.b * (f + 1.0) / (f - 1.0)

    def dmap(self, zeta) -> np.ndarray:
        zeta = np.asarray(zeta, dtype=complex)
        f = np.exp(self.n * np.log((zeta + self.b) / (zeta - self.b)))
        return 4.0 * self.n**2 * self.b**2 * f / ((zeta**2 - self.b**2) * (f - 1.0) ** 2)

    def dF(self, zeta) -> np.ndarray:
        """dF/dζ of the circle flow."""
        q = np.asarray(zeta, dtype=complex) - self.mu
        U = self.U
        return (
            U * np.exp(-1j * self.alpha)
            - U * np.exp(1j * self.alpha) * self.R**2 / q**2
            + 1j * self.circulation / (2.0 * np.pi * q)
        )

    def nodes(self, n_panels: int) -> tuple[np.ndarray, np.ndarray]:
        """Airfoil nodes in package order (clockwise from the TE, lower surface
        first, closed) and the circle points they are the images of."""
        zeta = self.circle_points(n_panels)
        with np.errstate(divide="ignore", invalid="ignore"):
            z = self.map(zeta)
        z[0] = z[-1] = self.trailing_edge
        return z, zeta

    def conj_velocity(self, zeta) -> np.ndarray:
        """V = u - iv at the image of ζ (not at the TE, where both factors vanish)."""
        return self.dF(zeta) / self.dmap(zeta)
