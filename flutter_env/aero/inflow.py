"""The onset velocity: the one place that says how the air arrives at the body.

In the body frame (x along the chord, the airfoil pitched by α and plunging by h, h
positive down) the air's velocity relative to the body at a point z is

    W(z) = U∞ e^{iα} + i ḣ e^{iα} + i α̇ (z - z_ref) + i w_g(X, t) e^{iα},

the free stream seen from the pitched frame, the plunge's relative velocity (the body
moving down, the air moving up relative to it), the pitch rate about the axis z_ref, and a
vertical gust w_g (positive up) at the point's inertial position X = Re(z_ref - ih +
(z - z_ref) e^{-iα}) (complex numbers as points and velocities, W = u + iv). The unsteady
flow's no-penetration condition is (W - v_wall)·n = 0 at every collocation point
(:class:`~flutter_env.aero.unsteady.UnsteadyFlow`, dense) and the compiled stepper
(:mod:`flutter_env.models.unsteady.kernel`) evaluates the same arithmetic with
:func:`translation_velocity`, :func:`onset_at`, :func:`gust_mean` and :func:`gust_at`.

**Gusts** (:class:`Gust`). A frozen vertical gust w_g(X, t) = w0 f(d), d = U∞(t - t0) -
(X - x_ref): a pattern convected past the airfoil at U∞, whose d = 0 passes x_ref at t0.
Profiles f: ``"step"`` (sharp-edged: 1 for d ≥ 0, the front at d = 0), ``"sine"``
(cos(κd), κ = k/b for a reduced frequency k: w0 cos ωt at x_ref, ω = kU∞/b),
``"one_minus_cosine"`` (½(1 - cos(πd/H)) for 0 ≤ d ≤ 2H, H the gradient distance: the
certification gust, its peak w0 at d = H), ``"sampled"`` (values w_j at d = d0 + jΔd,
interpolated linearly, 0 outside: any record, e.g. turbulence). The gust is not a
potential flow: it enters the wall condition, as its mean over each panel (the panel's
share of the flux: :func:`gust_mean`, exact for every profile; a sharp front sweeping
the chord then changes the condition of the panel it crosses continuously instead of
in one jump when it passes the collocation point, which would make the ∂φ/∂t of the
pressure a train of impulses), and the fluid's velocity in the pressure
(p = p∞ + ρ((U∞² + w_g²)/2 - |u|²/2 - ∂φ/∂t), u the fluid velocity, gust included, φ the
potential, which has no gust part), so a uniform gust is exactly a change of the free
stream's direction and speed.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .._checks import real_number
from .._numba import jit, jit_inline
from .contour import FlowError

__all__ = [
    "GUST_KINDS",
    "Gust",
    "gust_at",
    "gust_mean",
    "gust_velocity",
    "onset_at",
    "onset_velocity",
    "panel_gust",
    "translation_velocity",
]

#: The gust profiles and their kernel codes (0: no gust).
GUST_KINDS = {"step": 1, "sine": 2, "one_minus_cosine": 3, "sampled": 4}


@dataclass(frozen=True)
class Gust:
    """A frozen vertical gust (module docstring). Build it with the class methods.

    kind : one of :data:`GUST_KINDS`; amplitude : w0 (velocity, positive up); x_ref, t0 :
    where and when d = 0 passes; parameter : κ (sine, 1/length) or H (one_minus_cosine,
    length); samples, spacing, origin : the sampled profile (values, Δd, d0; w0 = 1).
    """

    kind: str
    amplitude: float = 1.0
    x_ref: float = 0.0
    t0: float = 0.0
    parameter: float = 0.0
    samples: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    spacing: float = 1.0
    origin: float = 0.0

    def __post_init__(self):
        if self.kind not in GUST_KINDS:
            raise FlowError(f"gust kind must be one of {tuple(GUST_KINDS)}, got {self.kind!r}")
        for name in ("amplitude", "x_ref", "t0", "parameter", "spacing", "origin"):
            object.__setattr__(self, name, real_number(f"gust {name}", getattr(self, name), error=FlowError))
        s = np.asarray(self.samples, dtype=float)
        if s.ndim != 1 or not np.all(np.isfinite(s)):
            raise FlowError("gust samples must be a 1-D array of finite numbers")
        object.__setattr__(self, "samples", np.ascontiguousarray(s))
        if self.kind == "sampled" and (s.size < 2 or not self.spacing > 0):
            raise FlowError(
                f"a sampled gust needs at least 2 samples and spacing > 0, got {s.size} and {self.spacing!r}"
            )
        if self.kind in ("sine", "one_minus_cosine") and not self.parameter > 0:
            what = "the wavenumber k/b" if self.kind == "sine" else "the gradient distance H"
            raise FlowError(f"a {self.kind} gust needs {what} > 0, got {self.parameter!r}")

    @classmethod
    def step(cls, amplitude: float, *, x_ref: float = 0.0, t0: float = 0.0) -> Gust:
        """A sharp-edged gust of ``amplitude`` whose front reaches x_ref at t0."""
        return cls("step", amplitude, x_ref, t0)

    @classmethod
    def sine(cls, amplitude: float, k: float, *, semichord: float = 1.0, x_ref: float = 0.0, t0: float = 0.0) -> Gust:
        """w0 cos(k U∞(t - t0)/b) at x_ref: a sinusoidal gust of reduced frequency k."""
        k = real_number("k", k, positive=True, error=FlowError)
        return cls(
            "sine", amplitude, x_ref, t0, k / real_number("semichord", semichord, positive=True, error=FlowError)
        )

    @classmethod
    def one_minus_cosine(cls, amplitude: float, H: float, *, x_ref: float = 0.0, t0: float = 0.0) -> Gust:
        """The discrete 1 - cos gust: peak ``amplitude`` at d = H, length 2H, starting at x_ref at t0."""
        return cls("one_minus_cosine", amplitude, x_ref, t0, H)

    @classmethod
    def sampled(cls, samples, spacing: float, *, origin: float = 0.0, x_ref: float = 0.0, t0: float = 0.0) -> Gust:
        """A record: w_j = samples[j] at d = origin + j·spacing, linear between, 0 outside."""
        return cls("sampled", 1.0, x_ref, t0, 0.0, np.asarray(samples, dtype=float), spacing, origin)

    def replace(self, **changes) -> Gust:
        return dataclasses.replace(self, **changes)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Gust):
            return NotImplemented
        names = ("kind", "amplitude", "x_ref", "t0", "parameter", "spacing", "origin")
        same = all(getattr(self, n) == getattr(other, n) for n in names)
        return same and np.array_equal(self.samples, other.samples)

    def __hash__(self) -> int:
        return hash((self.kind, self.amplitude, self.x_ref, self.t0, self.parameter, self.spacing, self.origin))

    @property
    def code(self) -> int:
        return GUST_KINDS[self.kind]

    @property
    def kernel_parameters(self) -> tuple:
        """(w0, x_ref, t0, parameter, origin, spacing): the kernels' arguments after the
        code and before the samples (:func:`gust_at`, :func:`gust_mean`)."""
        return (self.amplitude, self.x_ref, self.t0, self.parameter, self.origin, self.spacing)

    def velocity(self, X, t: float, U_inf: float) -> np.ndarray:
        """w_g at inertial x positions ``X`` at time t (free stream U∞)."""
        return gust_velocity(self, X, t, U_inf)


def onset_velocity(U_inf: float, alpha: float, h_dot: float, alpha_dot: float, z, z_ref: complex):
    """W(z) of the module docstring without a gust, at the points ``z`` (body frame)."""
    rot = np.exp(1j * alpha)
    return U_inf * rot + 1j * h_dot * rot + 1j * alpha_dot * (z - z_ref)


@jit_inline
def translation_velocity(U, rot, h_dot):
    """The part of W that is the same at every point: U∞ e^{iα} + i ḣ e^{iα} (rot = e^{iα})."""
    return U * rot + 1j * h_dot * rot


@jit_inline
def onset_at(translation, alpha_dot, z, z_ref):
    """W(z) = translation + i α̇ (z - z_ref), compiled (the kernels' per-point onset)."""
    return translation + 1j * alpha_dot * (z - z_ref)


@jit_inline
def gust_at(code, w0, x_ref, t0, parameter, origin, spacing, samples, X, t, U):
    """w_g(X, t) of the gust with kernel ``code`` (0: none), compiled; the arithmetic of
    :class:`Gust` (module docstring)."""
    if code == 0:
        return 0.0
    d = U * (t - t0) - (X - x_ref)
    if code == 1:
        return w0 if d >= 0.0 else 0.0
    if code == 2:
        return w0 * np.cos(parameter * d)
    if code == 3:
        if d < 0.0 or d > 2.0 * parameter:
            return 0.0
        return 0.5 * w0 * (1.0 - np.cos(np.pi * d / parameter))
    x = (d - origin) / spacing
    if x < 0.0 or x > samples.size - 1:
        return 0.0
    j = min(int(x), samples.size - 2)
    f = x - j
    return w0 * (samples[j] + f * (samples[j + 1] - samples[j]))


@jit_inline
def _ramp_integral(samples, x1, x2):
    """∫ of the samples' linear interpolant over [x1, x2] (sample-index units, inside the record)."""
    total = 0.0
    j = min(int(x1), samples.size - 2)
    while x1 < x2:
        u2 = min(x2, j + 1.0)
        f1 = samples[j] + (x1 - j) * (samples[j + 1] - samples[j])
        f2 = samples[j] + (u2 - j) * (samples[j + 1] - samples[j])
        total += 0.5 * (u2 - x1) * (f1 + f2)
        x1 = u2
        j += 1
    return total


@jit_inline
def gust_mean(code, w0, x_ref, t0, parameter, origin, spacing, samples, Xa, Xb, t, U):
    """The mean of w_g(X, t) over a panel whose ends are at inertial x ``Xa``, ``Xb``: the
    panel's share of the gust in the wall condition (module docstring), compiled. Exact for
    every profile (its integral over the panel's span of d)."""
    if code == 0:
        return 0.0
    da = U * (t - t0) - (Xa - x_ref)
    db = U * (t - t0) - (Xb - x_ref)
    d1 = min(da, db)
    d2 = max(da, db)
    width = d2 - d1
    if not width > 1e-12 * (1.0 + abs(d1)):  # a panel across the stream: the point value
        return gust_at(code, w0, x_ref, t0, parameter, origin, spacing, samples, 0.5 * (Xa + Xb), t, U)
    if code == 1:
        return w0 * max(0.0, d2 - max(d1, 0.0)) / width
    if code == 2:
        half = 0.5 * parameter * width
        sinc = np.sin(half) / half if half > 1e-8 else 1.0
        return w0 * np.cos(parameter * 0.5 * (d1 + d2)) * sinc
    if code == 3:
        lo = max(d1, 0.0)
        hi = min(d2, 2.0 * parameter)
        if hi <= lo:
            return 0.0
        k = np.pi / parameter
        return 0.5 * w0 * ((hi - lo) - (np.sin(k * hi) - np.sin(k * lo)) / k) / width
    x1 = max((d1 - origin) / spacing, 0.0)
    x2 = min((d2 - origin) / spacing, samples.size - 1.0)
    if x2 <= x1:
        return 0.0
    return w0 * _ramp_integral(samples, x1, x2) * spacing / width


@jit
def _gust_mean_array(code, w0, x_ref, t0, parameter, origin, spacing, samples, X, t, U, out):
    for i in range(out.size):
        out[i] = gust_mean(code, w0, x_ref, t0, parameter, origin, spacing, samples, X[i], X[i + 1], t, U)


def panel_gust(gust: Gust | None, X_nodes, t: float, U_inf: float) -> np.ndarray:
    """The mean of w_g over each panel between consecutive inertial x positions ``X_nodes``
    ((n + 1,) → (n,)) at time t: the compiled arithmetic of the kernels."""
    X = np.ascontiguousarray(np.asarray(X_nodes, dtype=float))
    out = np.zeros(X.size - 1)
    if gust is None:
        return out
    _gust_mean_array(gust.code, *gust.kernel_parameters, gust.samples, X, float(t), float(U_inf), out)
    return out


@jit
def _gust_array(code, w0, x_ref, t0, parameter, origin, spacing, samples, X, t, U, out):
    for i in range(X.size):
        out[i] = gust_at(code, w0, x_ref, t0, parameter, origin, spacing, samples, X[i], t, U)


def gust_velocity(gust: Gust | None, X, t: float, U_inf: float) -> np.ndarray:
    """w_g of ``gust`` (None: no gust) at the inertial x positions ``X`` at time t: the
    compiled arithmetic of the kernels, so the dense path and the kernel agree."""
    X = np.ascontiguousarray(np.asarray(X, dtype=float))
    out = np.zeros(X.shape)
    if gust is None:
        return out
    _gust_array(
        gust.code, *gust.kernel_parameters, gust.samples, X.reshape(-1), float(t), float(U_inf), out.reshape(-1)
    )
    return out
