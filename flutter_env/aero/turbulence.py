"""Continuous vertical turbulence: the Dryden and von Kármán spectra and their shaping
filters, sampled exactly at any time step.

Spectra (vertical component; MIL-F-8785C, 1980; MIL-HDBK-1797, 1997; Hoblit,
*Gust Loads on Aircraft*, 1988). With T = L/U∞ (L the scale length, U∞ the speed
at which the frozen field is carried past, σ_w the rms gust velocity) and ω the
temporal angular frequency (rad per unit time)::

    Dryden       Φ_w(ω) = σ_w² (T/π) (1 + 3 (Tω)²) / (1 + (Tω)²)²
    von Kármán   Φ_w(ω) = σ_w² (T/π) (1 + (8/3)(a Tω)²) / (1 + (a Tω)²)^{11/6},
                 a = Γ(1/3) / (√π Γ(5/6)) = 1.33898…  (the handbooks' "1.339")

Both are **one-sided**: ∫₀^∞ Φ_w(ω) dω = σ_w² (the tests check it by quadrature;
a is the value that makes the von Kármán form integrate to σ_w² exactly, the
rounded 1.339 gives 1 − 1.1e-5). With U∞ = 1 they are the spatial spectra in the
wavenumber Ω = ω/U∞ (rad per unit length), Φ(Ω) = U∞ Φ(ω). The environments use
lengths in semichords (b = 1).

Shaping filters: w = H(s) n with n unit white noise, E[n(t) n(t')] = δ(t − t')
(two-sided spectral density 1/(2π), one-sided 1/π), so Φ_w(ω) = |H(iω)|²/π::

    Dryden (exact)          H(s) = σ_w √T (1 + √3 T s) / (1 + T s)²
    von Kármán (3rd order)  H(s) = σ_w √T (1 + 2.7478 T s + 0.3398 (T s)²)
                                          / (1 + 2.9958 T s + 1.9754 (T s)² + 0.1539 (T s)³)

The von Kármán filter is the third-order rational approximation given with
MIL-HDBK-1797's spectra (after C. W. Campbell, AIAA J. 24, 1986; the same
coefficients drive MATLAB's continuous von Kármán model), written here for the
handbook's "2 L_w" = L. Measured against the exact spectrum
(:data:`VON_KARMAN_DRIFT`): its PSD is within −4.5 % … +1.5 % of it for
Tω in [0.1, 10], the largest deviation −4.5 % at Tω ≈ 5.6; beyond Tω ≈ 10 it falls
off like ω⁻² instead of ω^{−5/3}, so its variance is 0.9623 σ_w², not σ_w².

Sampling (:class:`TurbulenceFilter`): the state-space filter ẋ = A x + B n,
w = C x is advanced by its exact discretisation x_{k+1} = Φ x_k + G z_k,
z_k ~ N(0, I), Φ = e^{AΔt}, G Gᵀ = Q = ∫₀^Δt e^{As} B Bᵀ e^{Aᵀs} ds (Van Loan,
IEEE Trans. Autom. Control 23, 1978), started from the stationary covariance P
(A P + P Aᵀ + B Bᵀ = 0): the samples have exactly the covariance of the continuous
process at the sample times, whatever Δt. Their spectrum is the continuous one
folded about the Nyquist frequency (:meth:`TurbulenceFilter.sampled_spectrum`).
Folding widens the von Kármán filter's deficit near the top of the band, since the
exact spectrum's heavier tail folds more power back: at Δt = 0.1 T the sampled filter
is 8.4 % below the folded exact spectrum for Tω in [6.3, 10] (measured in the tests);
at the environments' U∞Δt ≤ 0.1 b and L ≥ 10 b (Δt ≤ 0.01 T) the folding is negligible.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import LinAlgError, cholesky, eigh, expm, solve_continuous_lyapunov

from .._checks import MAX_STEPS_PER_CALL, integer, real_number

__all__ = [
    "KINDS",
    "TurbulenceFilter",
    "discretize",
    "dryden_spectrum",
    "filter_spectrum",
    "shaping_filter",
    "von_karman_spectrum",
]

KINDS = ("dryden", "von_karman")

#: a = Γ(1/3)/(√π Γ(5/6)) of the von Kármán spectrum: ∫₀^∞ Φ_w dω = σ_w² exactly.
VON_KARMAN_A = math.gamma(1.0 / 3.0) / (math.sqrt(math.pi) * math.gamma(5.0 / 6.0))

#: H(s)/(σ_w √T) as (numerator, denominator) coefficients in ascending powers of T s.
DRYDEN_RATIONAL = ((1.0, math.sqrt(3.0)), (1.0, 2.0, 1.0))
VON_KARMAN_RATIONAL = ((1.0, 2.7478, 0.3398), (1.0, 2.9958, 1.9754, 0.1539))

#: The third-order von Kármán filter's PSD over the exact spectrum, minus 1, for Tω in
#: [0.1, 10] (measured on 2,001 log-spaced points; the tests recompute it):
#: (most negative, most positive, Tω of the largest |deviation|).
VON_KARMAN_DRIFT = (-0.0451, 0.0145, 5.64)


def _frequency(omega) -> np.ndarray:
    """ω as a float array, checked: real, ≥ 0, not NaN (+inf allowed)."""
    if isinstance(omega, (bool, np.bool_, str, bytes)):
        raise ValueError(f"omega must be a real number or array, got {omega!r}")
    arr = np.asarray(omega)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise ValueError(f"omega must be real, got {omega!r}")
    arr = arr.astype(float)
    bad = np.isnan(arr) | (arr < 0)
    if bad.any():
        raise ValueError(f"omega must be >= 0 and not NaN, got {arr[bad].ravel()[0]!r}")
    return arr


def _parameters(intensity, scale_length, U_inf) -> tuple[float, float, float]:
    sigma = real_number("intensity", intensity, nonnegative=True)
    length = real_number("scale_length", scale_length, positive=True)
    speed = real_number("U_inf", U_inf, positive=True)
    return sigma, length, speed


def _kind(kind) -> str:
    if not isinstance(kind, str) or kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    return kind


def dryden_spectrum(omega, intensity, scale_length, U_inf=1.0) -> np.ndarray:
    """The Dryden vertical spectrum σ_w² (T/π)(1 + 3(Tω)²)/(1 + (Tω)²)², T = L/U∞, one-sided.

    Parameters
    ----------
    omega : array_like
        Temporal angular frequency ≥ 0 (rad per unit time); with ``U_inf = 1`` the
        wavenumber Ω (rad per unit length) of the spatial spectrum.
    intensity : float
        σ_w ≥ 0, the rms vertical gust velocity (same units as ``U_inf``).
    scale_length : float
        L > 0, in the length units of U∞ t.
    U_inf : float
        The speed > 0 the frozen field is carried past at.

    Returns
    -------
    ndarray
        Φ_w(ω), with ∫₀^∞ Φ_w dω = σ_w² (MIL-F-8785C; Hoblit 1988).
    """
    omega = _frequency(omega)
    sigma, length, speed = _parameters(intensity, scale_length, U_inf)
    T = length / speed
    x2 = (T * omega) ** 2
    with np.errstate(invalid="ignore", over="ignore"):
        out = sigma**2 * (T / math.pi) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2
    return np.where(np.isinf(omega), 0.0, out)


def von_karman_spectrum(omega, intensity, scale_length, U_inf=1.0) -> np.ndarray:
    """The von Kármán vertical spectrum σ_w² (T/π)(1 + (8/3)(aTω)²)/(1 + (aTω)²)^{11/6}, one-sided.

    a = :data:`VON_KARMAN_A` = 1.33898 (the handbooks' 1.339, made exact), T = L/U∞.
    Arguments as :func:`dryden_spectrum`; ∫₀^∞ Φ_w dω = σ_w² (MIL-HDBK-1797; Hoblit 1988).
    """
    omega = _frequency(omega)
    sigma, length, speed = _parameters(intensity, scale_length, U_inf)
    T = length / speed
    x2 = (VON_KARMAN_A * T * omega) ** 2
    with np.errstate(invalid="ignore", over="ignore"):
        out = sigma**2 * (T / math.pi) * (1.0 + (8.0 / 3.0) * x2) / (1.0 + x2) ** (11.0 / 6.0)
    return np.where(np.isinf(omega), 0.0, out)


def shaping_filter(kind, intensity, scale_length, U_inf=1.0):
    """The continuous shaping filter (A, B, C, D) of a turbulence model, driven by unit white noise.

    ẋ = A x + B n, w = C x + D n with E[n(t) n(t')] = δ(t − t'), so that the
    one-sided PSD of w is |C (iωI − A)⁻¹ B + D|²/π (:func:`filter_spectrum`). The
    realisation is the controllable canonical form of H(s) of the module docstring,
    in the time scale T = L/U∞: A = A₁/T, B = B₁/√T, C = σ_w C₁ with (A₁, B₁, C₁) the
    form for T = 1, so that the stationary state covariance does not depend on T.

    Parameters
    ----------
    kind : {"dryden", "von_karman"}
        Dryden (second order, exact) or von Kármán (third-order approximation).
    intensity, scale_length, U_inf : float
        σ_w ≥ 0, L > 0, U∞ > 0 (as :func:`dryden_spectrum`).

    Returns
    -------
    (A, B, C, D) : ndarrays of shapes (p, p), (p, 1), (1, p), (1, 1); p = 2 or 3
    """
    kind = _kind(kind)
    sigma, length, speed = _parameters(intensity, scale_length, U_inf)
    T = length / speed
    numerator, denominator = DRYDEN_RATIONAL if kind == "dryden" else VON_KARMAN_RATIONAL
    order = len(denominator) - 1
    lead = denominator[-1]
    A1 = np.zeros((order, order))
    A1[:-1, 1:] = np.eye(order - 1)
    A1[-1, :] = -np.asarray(denominator[:-1]) / lead
    B1 = np.zeros((order, 1))
    B1[-1, 0] = 1.0
    C1 = np.zeros((1, order))
    C1[0, : len(numerator)] = np.asarray(numerator) / lead
    return A1 / T, B1 / math.sqrt(T), sigma * C1, np.zeros((1, 1))


def filter_spectrum(A, B, C, D, omega) -> np.ndarray:
    """One-sided PSD |C (iωI − A)⁻¹ B + D|²/π of a single-output filter driven by unit white noise.

    ``B`` may have several columns (independent unit noises); their powers add.
    """
    omega = _frequency(omega)
    A, B, C, D = (np.atleast_2d(np.asarray(m, dtype=float)) for m in (A, B, C, D))
    flat = omega.ravel()
    pencil = 1j * flat[:, None, None] * np.eye(A.shape[0]) - A
    response = C @ np.linalg.solve(pencil, np.broadcast_to(B, (flat.size,) + B.shape)) + D
    power = np.sum(np.abs(response) ** 2, axis=(1, 2)) / math.pi
    return power.reshape(omega.shape)


def discretize(A, B, dt) -> tuple[np.ndarray, np.ndarray]:
    """Exact discretisation of ẋ = A x + B n (n unit white noise) over a step Δt (Van Loan 1978).

    With M = [[−A, B Bᵀ], [0, Aᵀ]] h and e^M = [[·, F₁₂], [0, F₂₂]]:
    Φ(h) = F₂₂ᵀ = e^{Ah} and Q(h) = Φ F₁₂ = ∫₀^h e^{As} B Bᵀ e^{Aᵀs} ds, so that
    x(t + h) = Φ x(t) + η, η ~ N(0, Q) independent of x(t). e^M holds e^{−Ah}, which
    overflows for a long step, so it is taken for h = Δt/2ʲ with ‖A‖h ≤ 1 and
    doubled j times: Φ(2h) = Φ(h)², Q(2h) = Q(h) + Φ(h) Q(h) Φ(h)ᵀ (exact).

    Returns
    -------
    (Phi, Q) : ndarrays (p, p), Q symmetric
    """
    dt = real_number("dt", dt, positive=True)
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    p = A.shape[0]
    norm = float(np.linalg.norm(A, 1)) * dt
    doublings = max(0, math.ceil(math.log2(norm))) if norm > 1.0 else 0
    h = dt / 2.0**doublings
    M = np.zeros((2 * p, 2 * p))
    M[:p, :p] = -A
    M[:p, p:] = B @ B.T
    M[p:, p:] = A.T
    F = expm(M * h)
    Phi = F[p:, p:].T
    Q = Phi @ F[:p, p:]
    Q = 0.5 * (Q + Q.T)
    for _ in range(doublings):
        Q = Q + Phi @ Q @ Phi.T
        Q = 0.5 * (Q + Q.T)
        Phi = Phi @ Phi
    return Phi, Q


def _square_root(Q: np.ndarray) -> np.ndarray:
    """A factor G with G Gᵀ = Q: Cholesky, or for a numerically semi-definite Q (tiny Δt)
    the symmetric square root with the rounding-level negative eigenvalues set to 0."""
    try:
        return cholesky(Q, lower=True)
    except LinAlgError:
        values, vectors = eigh(Q)
        return vectors * np.sqrt(np.clip(values, 0.0, None))


class TurbulenceFilter:
    """Samples of the vertical gust velocity w_g of Dryden or von Kármán turbulence.

    The shaping filter of :func:`shaping_filter` advanced by its exact
    discretisation (module docstring): each step is x ← Φ x + G z, w = C x, a few
    multiply-adds, with z drawn from the caller's ``numpy.random.Generator``.
    One filter or ``n_envs`` independent copies advanced together.

    Parameters
    ----------
    kind : {"dryden", "von_karman"}
        The spectrum (:data:`KINDS`).
    intensity : float
        σ_w ≥ 0, the rms gust velocity, absolute (same units as ``U_inf``; for a
        ratio σ_w/U∞ = 0.05 pass ``0.05 * U_inf``). The Dryden samples have variance
        σ_w², the third-order von Kármán ones 0.9623 σ_w² (:attr:`variance`).
    scale_length : float
        L > 0, in the length units of U∞ t (semichords in the environments).
    U_inf : float
        Free-stream speed > 0.
    dt : float
        Sample interval > 0 (time units of length over ``U_inf``); any value, the
        discretisation is exact.
    n_envs : int or None
        None: one filter, ``step`` returns a float. An int N ≥ 1: N independent
        filters, state (N, order), ``step`` returns (N,).

    Attributes
    ----------
    A, B, C, D : ndarray
        The continuous filter (:func:`shaping_filter`).
    transition, noise_factor : ndarray
        Φ = e^{AΔt} and G with G Gᵀ = Q, (order, order): Q's Cholesky factor, or its
        symmetric square root for a step so short that Q is singular to rounding.
    stationary_covariance : ndarray
        P of the state, A P + P Aᵀ + B Bᵀ = 0.
    time_constant : float
        T = L/U∞.

    Notes
    -----
    A draw takes ``order`` standard normals per filter and step, in the order of
    ``rng.standard_normal(state.shape)``; :meth:`sample` draws them all at once, so
    ``sample(n, rng)`` gives the same numbers as ``n`` calls of :meth:`step`.
    """

    def __init__(self, kind="dryden", *, intensity, scale_length, U_inf=1.0, dt, n_envs=None):
        self.kind = _kind(kind)
        self.intensity, self.scale_length, self.U_inf = _parameters(intensity, scale_length, U_inf)
        self.dt = real_number("dt", dt, positive=True)
        self.n_envs = None if n_envs is None else integer("n_envs", n_envs, low=1, high=MAX_STEPS_PER_CALL)
        self.time_constant = self.scale_length / self.U_inf
        self.A, self.B, self.C, self.D = shaping_filter(self.kind, self.intensity, self.scale_length, self.U_inf)
        self.order = self.A.shape[0]
        self.transition, Q = discretize(self.A, self.B, self.dt)
        self.noise_factor = _square_root(Q)
        P = solve_continuous_lyapunov(self.A, -self.B @ self.B.T)
        self.stationary_covariance = 0.5 * (P + P.T)
        self._stationary_factor = cholesky(self.stationary_covariance, lower=True)
        self._output = self.C[0].copy()
        self._state = None
        self._blocks = {}
        for name in ("A", "B", "C", "D", "transition", "noise_factor", "stationary_covariance"):
            getattr(self, name).setflags(write=False)

    def __repr__(self) -> str:
        batch = "" if self.n_envs is None else f", n_envs={self.n_envs}"
        return (
            f"TurbulenceFilter({self.kind!r}, intensity={self.intensity:g}, scale_length={self.scale_length:g}, "
            f"U_inf={self.U_inf:g}, dt={self.dt:g}{batch})"
        )

    # -- properties ---------------------------------------------------------

    @property
    def variance(self) -> float:
        """The stationary variance of w, C P Cᵀ (σ_w² for Dryden, 0.9623 σ_w² for the von Kármán filter)."""
        return float(self._output @ self.stationary_covariance @ self._output)

    @property
    def state(self) -> np.ndarray:
        """A copy of the filter state, (order,) or (n_envs, order); None before :meth:`reset`."""
        return None if self._state is None else self._state.copy()

    @state.setter
    def state(self, value) -> None:
        shape = (self.order,) if self.n_envs is None else (self.n_envs, self.order)
        arr = np.array(value, dtype=float)
        if arr.shape != shape or not np.isfinite(arr).all():
            raise ValueError(f"state must be a finite array of shape {shape}, got {value!r}")
        self._state = arr

    @property
    def value(self):
        """The current gust velocity w = C x (float, or (n_envs,))."""
        self._require_state()
        return self._emit(self._state)

    # -- spectra ------------------------------------------------------------

    def spectrum(self, omega) -> np.ndarray:
        """The target one-sided spectrum Φ_w(ω) (exact Dryden or von Kármán)."""
        function = dryden_spectrum if self.kind == "dryden" else von_karman_spectrum
        return function(omega, self.intensity, self.scale_length, self.U_inf)

    def filter_spectrum(self, omega) -> np.ndarray:
        """The continuous filter's own one-sided PSD |H(iω)|²/π (= :meth:`spectrum` for Dryden)."""
        return filter_spectrum(self.A, self.B, self.C, self.D, omega)

    def sampled_spectrum(self, omega) -> np.ndarray:
        """One-sided PSD of the sampled sequence, (Δt/π) |C (e^{iωΔt} I − Φ)⁻¹ G|², 0 ≤ ω ≤ π/Δt.

        The continuous :meth:`filter_spectrum` folded about the Nyquist frequency
        π/Δt, Σₙ Φ(|ω + 2πn/Δt|): what a periodogram of the samples estimates, in the
        same units (``scipy.signal.welch(…, fs=1/dt)`` over 2π).
        """
        omega = _frequency(omega)
        if (omega > math.pi / self.dt * (1.0 + 1e-12)).any():
            raise ValueError(f"omega must be <= the Nyquist frequency pi/dt = {math.pi / self.dt:g}")
        flat = omega.ravel()
        z = np.exp(1j * flat * self.dt)
        pencil = z[:, None, None] * np.eye(self.order) - self.transition
        response = self.C @ np.linalg.solve(
            pencil, np.broadcast_to(self.noise_factor, (flat.size,) + (self.order,) * 2)
        )
        power = self.dt / math.pi * np.sum(np.abs(response) ** 2, axis=(1, 2))
        return power.reshape(omega.shape)

    # -- sampling -----------------------------------------------------------

    def reset(self, rng, mask=None):
        """Draw the state from the stationary distribution N(0, P); returns the gust velocity now.

        Parameters
        ----------
        rng : numpy.random.Generator
        mask : array_like of bool, shape (n_envs,), optional
            Batched filters only: redraw just these copies (the others keep their
            state). The first call must reset all.
        """
        _check_rng(rng)
        if mask is None:
            shape = (self.order,) if self.n_envs is None else (self.n_envs, self.order)
            self._state = rng.standard_normal(shape) @ self._stationary_factor.T
        else:
            if self.n_envs is None:
                raise ValueError("mask is for a batched filter (n_envs given), got a mask for a single one")
            mask = np.asarray(mask)
            if mask.dtype != bool or mask.shape != (self.n_envs,):
                raise ValueError(f"mask must be a boolean array of shape ({self.n_envs},), got {mask!r}")
            self._require_state()
            count = int(mask.sum())
            self._state[mask] = rng.standard_normal((count, self.order)) @ self._stationary_factor.T
        return self._emit(self._state)

    def step(self, rng):
        """Advance one Δt; returns the gust velocity at the new time (float, or (n_envs,))."""
        _check_rng(rng)
        self._require_state()
        noise = rng.standard_normal(self._state.shape)
        self._state = self._state @ self.transition.T + noise @ self.noise_factor.T
        return self._emit(self._state)

    def sample(self, n, rng) -> np.ndarray:
        """The next ``n`` gust velocities, (n,) or (n, n_envs); the state ends after the last.

        Equal to ``n`` calls of :meth:`step` (the same draws), evaluated in blocks:
        within a block of b steps the outputs are C (Φ^{j+1} x₀ + Σ_{m≤j} Φ^{j−m} G z_m),
        one matrix product with a block-Toeplitz matrix of powers of Φ (b = 64 for a
        few filters, 16 or 8 for many), some 0.2 µs a sample for one filter, 0.01 µs
        for hundreds, besides drawing the normals.
        """
        _check_rng(rng)
        n = integer("n", n, low=0, high=MAX_STEPS_PER_CALL)
        self._require_state()
        batch = 1 if self.n_envs is None else self.n_envs
        p = self.order
        x = self._state.reshape(batch, p)
        out = np.empty((n, batch))
        block = 64 if batch < 16 else (16 if batch < 1000 else 8)  # measured fastest
        chunk = block * max(1, (1 << 16) // (block * batch * p))
        for start in range(0, n, chunk):
            m = min(chunk, n - start)
            noise = rng.standard_normal((m, batch, p)) @ self.noise_factor.T
            x, out[start : start + m] = self._propagate(x, noise, block)
        self._state = x.reshape(self._state.shape)
        return out[:, 0] if self.n_envs is None else out

    # -- helpers ------------------------------------------------------------

    def _propagate(self, x, noise, block):
        """States after each of m steps from x (batch, p) driven by noise (m, batch, p); returns (x_m, w)."""
        m, batch, p = noise.shape
        w = np.empty((m, batch))
        if block == 1:
            Phi_T = self.transition.T
            for j in range(m):
                x = x @ Phi_T + noise[j]
                w[j] = x @ self._output
            return x, w
        column = x.T  # (p, batch)
        for start in range(0, m, block):
            b = min(block, m - start)
            outputs, last = self._block_maps(b)
            v = np.empty((p + b * p, batch))
            v[:p] = column
            v[p:] = noise[start : start + b].transpose(0, 2, 1).reshape(b * p, batch)
            w[start : start + b] = outputs @ v
            column = last @ v
        return column.T, w

    def _block_maps(self, b):
        """The maps of [x₀; G z₀; …; G z_{b−1}] to the b outputs w₁ … w_b, (b, p + b p), and to x_b, (p, p + b p).

        x_{j+1} = Φ^{j+1} x₀ + Σ_{m≤j} Φ^{j−m} G z_m: a block row [Φ^{j+1}, Φ^j, …, Φ⁰, 0, …].
        """
        if b not in self._blocks:
            p = self.order
            powers = [np.eye(p)]
            for _ in range(b):
                powers.append(powers[-1] @ self.transition)
            rows = np.zeros((b, p, p + b * p))
            for j in range(b):
                rows[j, :, :p] = powers[j + 1]
                for k in range(j + 1):
                    rows[j, :, p + k * p : p + (k + 1) * p] = powers[j - k]
            self._blocks[b] = (np.einsum("a,jac->jc", self._output, rows), rows[-1].copy())
        return self._blocks[b]

    def _emit(self, state):
        w = state @ self._output
        return float(w) if self.n_envs is None else w

    def _require_state(self):
        if self._state is None:
            raise RuntimeError("call reset(rng) before drawing from the filter")


def _check_rng(rng):
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator (np.random.default_rng(seed)), got {rng!r}")
