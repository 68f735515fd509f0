"""Gusts: Sears's and Küssner's functions (flutter_env.theory.gusts) and continuous
turbulence as shaping filters (flutter_env.aero.turbulence).

The strong checks are limits and internal consistency: Sears's function against its
closed Hankel form and its Laplace continuation; Küssner's function by a second,
independent inversion (another formula, another quadrature, another evaluation of S)
and against its Laplace transform; the turbulence filters' discretisation against the
folded continuous spectrum, and long simulated records against the spectra with
tolerances set by the statistics of the estimates (run with ``-s`` to see the tables).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import expm
from scipy.signal import welch
from scipy.special import fresnel, hankel2e, kve

from flutter_env.aero.turbulence import (
    KINDS,
    VON_KARMAN_A,
    VON_KARMAN_DRIFT,
    TurbulenceFilter,
    discretize,
    dryden_spectrum,
    filter_spectrum,
    shaping_filter,
    von_karman_spectrum,
)
from flutter_env.theory.gusts import kussner_function, kussner_jones, sears_function, sears_sparks

TABLE_K = np.array([0.05, 0.1, 0.2, 0.5, 1.0])
TABLE_S = np.array([1.0, 2.0, 4.0, 6.0, 10.0, 20.0])


# ---------------------------------------------------------------------------
# Sears's function
# ---------------------------------------------------------------------------


def test_sears_function_is_its_closed_hankel_form_and_has_its_limits():
    k = np.geomspace(1e-6, 1e6, 121)
    closed = 2.0 / (np.pi * k * (hankel2e(0, k) - 1j * hankel2e(1, k))) * np.exp(1j * k)  # 2/(πk[H₀⁽²⁾ − iH₁⁽²⁾])
    S = sears_function(k)
    assert np.all(np.isfinite(S))
    # to rounding: the phases e^{±ik} carry an error of about k·ε
    assert np.all(np.abs(S - closed) <= 1e-12 * np.maximum(1.0, k / 1e3) * np.abs(closed))
    assert sears_function(0.0) == 1.0 and sears_function(np.inf) == 0.0
    assert sears_function(np.inf, reference="leading_edge") == 0.0
    # large k: S_LE ≈ e^{−iπ/4}/√(2πk), S ≈ e^{i(k − π/4)}/√(2πk) (a decaying spiral)
    big = np.array([1e4, 1e6])
    np.testing.assert_allclose(
        sears_function(big, "leading_edge") * np.sqrt(2 * np.pi * big), np.exp(-0.25j * np.pi), atol=1e-3
    )
    np.testing.assert_allclose(
        sears_function(big) * np.sqrt(2 * np.pi * big), np.exp(1j * (big - 0.25 * np.pi)), atol=1e-3
    )


def test_the_two_references_differ_by_the_phase_of_one_semichord():
    k = np.concatenate([[0.0], np.geomspace(1e-6, 100.0, 41)])
    mid, lead = sears_function(k), sears_function(k, reference="leading_edge")
    np.testing.assert_allclose(np.abs(mid), np.abs(lead), rtol=1e-14)
    np.testing.assert_allclose(lead, mid * np.exp(-1j * k), rtol=1e-14)
    # low k: both → 1 and the gust at the leading edge leads the one at mid-chord by k
    # (S − S_LE)/k = S (1 − e^{−ik})/k = i + O(k ln k)
    small = np.array([1e-7, 1e-6, 1e-5])
    np.testing.assert_allclose(mid[:1], 1.0)
    lead_by = (sears_function(small) - sears_function(small, "leading_edge")) / small
    assert np.all(np.abs(lead_by - 1j) < 2 * small * np.abs(np.log(small)))
    # the leading-edge transfer is causal's continuation: S_LE(p) = 1/(p [K₀(p) + K₁(p)] e^{p}) at p = ik
    p = 1j * k[1:]
    np.testing.assert_allclose(lead[1:], 1.0 / (p * (kve(0, p) + kve(1, p))), rtol=1e-12)

    print("\n   k     | S_mid re     im       |S|     phase(rad) | S_LE re     im      phase | Liepmann |S|")
    for kk, sm, sl in zip(TABLE_K, sears_function(TABLE_K), sears_function(TABLE_K, "leading_edge"), strict=True):
        liepmann = 1.0 / math.sqrt(1.0 + 2.0 * math.pi * kk)
        print(
            f"  {kk:5.2f}  | {sm.real:8.5f} {sm.imag:8.5f} {abs(sm):8.5f} {np.angle(sm):8.5f}  |"
            f" {sl.real:8.5f} {sl.imag:8.5f} {np.angle(sl):8.5f} | {liepmann:7.4f}"
        )


@pytest.mark.parametrize("bad", [-1.0, np.nan, True, "1", 1j, [0.1, -0.2]])
def test_sears_function_refuses_bad_frequencies(bad):
    with pytest.raises(ValueError, match="reduced frequency k"):
        sears_function(bad)


@pytest.mark.parametrize("bad", ["trailing_edge", "", None, 1])
def test_sears_function_refuses_an_unknown_reference(bad):
    with pytest.raises(ValueError, match="reference"):
        sears_function(0.5, reference=bad)


# ---------------------------------------------------------------------------
# Küssner's function
# ---------------------------------------------------------------------------


def _kussner_by_cosine_gauss_legendre(s_values, sign=-1, k_max=4000.0):
    """ψ(s) = 1 + (2/π) ∫₀^∞ Im H(k) cos(ks)/k dk, H = S_mid e^{sign·ik} from the public J/C form,
    composite 16-point Gauss-Legendre (geometric panels to k = ½, then width ¼), and the tail
    beyond k_max from H's asymptote Im S_LE ≈ −1/(2√(πk)) in Fresnel integrals (sign = −1)."""
    x, w = np.polynomial.legendre.leggauss(16)
    edges = np.concatenate([np.geomspace(1e-12, 0.5, 60), np.arange(0.75, k_max + 1e-9, 0.25)])
    lo, hi = edges[:-1, None], edges[1:, None]
    k = (0.5 * (hi - lo) * x + 0.5 * (hi + lo)).ravel()
    weights = (0.5 * (hi - lo) * w).ravel()
    H = sears_function(k) * np.exp(sign * 1j * k)
    g = weights * H.imag / k
    out = []
    for s in s_values:
        total = np.sum(g * np.cos(k * s))
        if sign == -1:  # −(1/(2√π)) ∫_K^∞ k^{−3/2} cos(ks) dk, X = Ks
            X = k_max * s
            fresnel_s, _ = fresnel(math.sqrt(2 * X / math.pi))
            tail = 2 * X**-0.5 * math.cos(X) - 2 * math.sqrt(2 * math.pi) * (0.5 - fresnel_s)
            total += -(1 / (2 * math.sqrt(math.pi))) * math.sqrt(s) * tail
        out.append(1.0 + 2.0 / math.pi * total)
    return np.array(out)


def test_kussner_function_limits():
    assert kussner_function(0.0) == 0.0 and kussner_function(np.inf) == 1.0
    # s → 0: ψ ≈ √(2s)/π (from S_LE ≈ e^{−iπ/4}/√(2πk)); s → ∞: ψ ≈ 1 − 1/s (from Re S_LE ≈ 1 − πk/2)
    early = np.array([1e-8, 1e-6])
    np.testing.assert_allclose(kussner_function(early), np.sqrt(2 * early) / np.pi, rtol=1e-6)
    late = np.array([1e5, 1e6])
    np.testing.assert_allclose(late * (1.0 - kussner_function(late)), 1.0, atol=3e-4)
    grid = np.concatenate([np.linspace(0.0, 4.0, 41), np.linspace(5.0, 40.0, 36)])
    psi = kussner_function(grid)
    assert np.all(np.diff(psi) > 0) and psi[-1] < 1.0
    assert psi.shape == grid.shape and kussner_function([[0.0, 1.0]]).shape == (1, 2)


def test_kussner_function_agrees_with_an_independent_inversion_and_needs_the_leading_edge_phase():
    s = np.array([0.1, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0, 20.0])
    psi = kussner_function(s)
    cosine = _kussner_by_cosine_gauss_legendre(s)
    print(f"\n  sine (QUADPACK) vs cosine (Gauss-Legendre) inversion: max |diff| = {np.max(np.abs(psi - cosine)):.1e}")
    # the sine and cosine forms agree only for a causal transfer function: 1e-6 is the claimed accuracy
    np.testing.assert_allclose(psi, cosine, atol=1e-6, rtol=0)
    # with S e^{+ik} (the phase referred to the trailing edge) they do not: that system is not causal
    wrong = _kussner_by_cosine_gauss_legendre(s, sign=+1)
    print(f"  with S e^(+ik) the two inversions differ by up to {np.max(np.abs(wrong - psi)):.3f}")
    assert np.max(np.abs(wrong - psi)) > 0.1


def test_kussner_function_has_the_laplace_transform_of_the_sears_function():
    # ∫₀^∞ ψ(s) e^{−ps} ds = S_LE(p)/p = 1/(p² [K₀(p) + K₁(p)] e^{p}); s = u², 48-point Gauss-Legendre in u
    x, w = np.polynomial.legendre.leggauss(12)
    edges = np.linspace(0.0, 8.6, 5)
    lo, hi = edges[:-1, None], edges[1:, None]
    u = (0.5 * (hi - lo) * x + 0.5 * (hi + lo)).ravel()
    weights = (0.5 * (hi - lo) * w).ravel()
    psi = kussner_function(u * u)
    for p in (0.5, 1.0, 2.0):
        transform = np.sum(weights * 2 * u * psi * np.exp(-p * u * u))
        assert transform == pytest.approx(1.0 / (p * p * (kve(0, p) + kve(1, p))), abs=1e-9)


def test_the_exponential_fits_are_as_far_off_as_documented():
    exact = kussner_function(TABLE_S)
    jones, sparks = kussner_jones(TABLE_S), sears_sparks(TABLE_S)
    print("\n   s    | psi exact   | Jones (err)        | Sears-Sparks (err)")
    for row in zip(TABLE_S, exact, jones, sparks, strict=True):
        s, e, j, sp = row
        print(f"  {s:5.1f} | {e:.6f}    | {j:.4f} ({j - e:+.4f})  | {sp:.4f} ({sp - e:+.4f})")
    grid = np.concatenate([np.linspace(0.0, 2.0, 41), np.linspace(2.5, 10.0, 16), np.linspace(12.0, 200.0, 48)])
    err_j = kussner_jones(grid) - kussner_function(grid)
    err_s = sears_sparks(grid) - kussner_function(grid)
    below_one, mid, beyond = grid < 1.0, (grid >= 2.0) & (grid <= 10.0), grid > 10.0
    print(
        f"  Jones: max |err| {np.max(np.abs(err_j[below_one])):.4f} (s < 1), {np.max(np.abs(err_j[mid])):.4f}"
        f" (2-10), {np.max(np.abs(err_j[beyond])):.4f} (10-200); Sears-Sparks: {np.max(np.abs(err_s[mid])):.4f}"
        f" (2-10), {np.max(np.abs(err_s[beyond])):.4f} (10-200)"
    )
    # the docstrings' numbers
    assert 0.09 < np.max(np.abs(err_j[below_one])) < 0.1
    assert np.max(np.abs(err_j[mid])) < 0.01 and np.max(np.abs(err_j[beyond])) < 0.036
    assert sears_sparks(0.0) == pytest.approx(0.08)
    assert np.max(np.abs(err_s[mid])) < 0.011 and np.max(np.abs(err_s[beyond])) < 0.013
    assert abs(err_s[grid == 1.0][0]) / exact[0] < 0.03
    assert kussner_jones(0.0) == 0.0 and kussner_jones(np.inf) == 1.0


@pytest.mark.parametrize("function", [kussner_function, kussner_jones, sears_sparks])
@pytest.mark.parametrize("bad", [-0.5, np.nan, True, "2", 2j])
def test_kussner_functions_refuse_bad_distances(function, bad):
    with pytest.raises(ValueError, match="distance s"):
        function(bad)


# ---------------------------------------------------------------------------
# Turbulence: spectra and filters
# ---------------------------------------------------------------------------


def test_the_spectra_are_one_sided_with_variance_sigma_squared():
    sigma, L, U = 0.7, 3.0, 1.5
    for spectrum in (dryden_spectrum, von_karman_spectrum):
        total = sum(
            quad(lambda w, f=spectrum: float(f(w, sigma, L, U)), lo, hi, limit=200, epsabs=0, epsrel=1e-12)[0]
            for lo, hi in ((0, 1), (1, 100), (100, np.inf))
        )
        assert total == pytest.approx(sigma**2, rel=1e-8)
        assert spectrum(0.0, sigma, L, U) == pytest.approx(sigma**2 * L / (np.pi * U))
        assert spectrum(np.inf, sigma, L, U) == 0.0
    # the handbooks' rounded 1.339 in place of a = 1.33898…
    rounded = quad(lambda x: (1 + 8 / 3 * (1.339 * x) ** 2) / (1 + (1.339 * x) ** 2) ** (11 / 6) / np.pi, 0, np.inf)[0]
    print(f"\n  von Karman a = {VON_KARMAN_A:.6f}; with 1.339 the spectrum integrates to 1 - {1 - rounded:.2e}")
    assert VON_KARMAN_A == pytest.approx(1.339, abs=1e-3) and 1e-6 < 1 - rounded < 1e-4
    # the spatial form: U = 1 and ω the wavenumber; Φ(Ω) = U Φ(ω = UΩ)
    Omega = np.array([0.01, 0.3, 2.0])
    np.testing.assert_allclose(dryden_spectrum(Omega, sigma, L), U * dryden_spectrum(U * Omega, sigma, L, U))


def test_the_filters_reproduce_their_spectra_and_the_von_karman_drift_is_as_documented():
    sigma, L, U = 0.7, 3.0, 1.5
    T = L / U
    x = np.geomspace(0.1, 10.0, 2001)  # Tω
    for kind in KINDS:
        f = TurbulenceFilter(kind, intensity=sigma, scale_length=L, U_inf=U, dt=0.1)
        np.testing.assert_allclose(f.filter_spectrum(x / T), filter_spectrum(*shaping_filter(kind, sigma, L, U), x / T))
        # the filter's own PSD integrates to its Lyapunov variance
        total = quad(lambda w, f=f: float(f.filter_spectrum(w)), 0, np.inf, limit=400, epsrel=1e-10)[0]
        assert total == pytest.approx(f.variance, rel=1e-7)
    dryden = TurbulenceFilter("dryden", intensity=sigma, scale_length=L, U_inf=U, dt=0.1)
    np.testing.assert_allclose(dryden.filter_spectrum(x / T), dryden.spectrum(x / T), rtol=1e-12)
    assert dryden.variance == pytest.approx(sigma**2, rel=1e-12)

    vk = TurbulenceFilter("von_karman", intensity=sigma, scale_length=L, U_inf=U, dt=0.1)
    drift = vk.filter_spectrum(x / T) / vk.spectrum(x / T) - 1.0
    worst = x[np.argmax(np.abs(drift))]
    print(
        f"\n  3rd-order von Karman filter vs exact, T*omega in [0.1, 10]: {drift.min():+.4f} ... {drift.max():+.4f},"
        f" largest |drift| at T*omega = {worst:.2f}; variance {vk.variance / sigma**2:.4f} sigma^2"
    )
    assert (drift.min(), drift.max()) == pytest.approx(VON_KARMAN_DRIFT[:2], abs=2e-4)
    assert worst == pytest.approx(VON_KARMAN_DRIFT[2], abs=0.05)
    assert np.max(np.abs(drift)) < 0.15  # so the simulated PSD may be held to the exact spectrum too
    assert vk.variance / sigma**2 == pytest.approx(0.9623, abs=1e-4)


def _folded(spectrum, omega, dt, images=4000):
    """Σₙ Φ(|ω + n ω_s|), |n| ≤ images, plus the two tails from Φ's ω⁻² (or ω^{−5/3}) decay."""
    ws = 2 * np.pi / dt
    n = np.arange(-images, images + 1)
    total = np.array([spectrum(np.abs(o + n * ws)).sum() for o in omega])
    far = (images + 0.5) * ws
    slope = -math.log(spectrum(2 * far) / spectrum(far)) / math.log(2.0)  # local power law
    return total + 2 * spectrum(far) * far / (slope - 1) / ws


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", [1e-6, 1e-3, 0.1, 1.0, 100.0, 1e4])
def test_the_discretisation_is_exact_for_any_step(kind, h):
    T = 2.0
    f = TurbulenceFilter(kind, intensity=1.3, scale_length=2.0 * T, U_inf=2.0, dt=h * T)
    Phi, Q = discretize(f.A, f.B, f.dt)
    np.testing.assert_allclose(Phi, expm(f.A * f.dt), rtol=1e-10, atol=1e-14)
    P = f.stationary_covariance
    np.testing.assert_allclose(f.noise_factor @ f.noise_factor.T, Q, rtol=1e-10, atol=1e-15)
    # stationarity: P = Φ P Φᵀ + Q (exact covariance at the sample times)
    np.testing.assert_allclose(Phi @ P @ Phi.T + Q, P, rtol=0, atol=1e-10 * np.abs(P).max())
    # the sampled sequence's PSD is the continuous filter's folded about the Nyquist frequency; for steps
    # much longer than T the samples are independent and it is white, (Δt/π) × variance
    omega = np.linspace(0.0, np.pi / f.dt, 7)
    folded = _folded(f.filter_spectrum, omega, f.dt) if h <= 1.0 else np.full(7, f.dt / np.pi * f.variance)
    np.testing.assert_allclose(f.sampled_spectrum(omega), folded, rtol=2e-6, atol=0)


@pytest.mark.parametrize("kind", KINDS)
def test_sample_is_step_by_step_and_reproducible(kind):
    for n_envs in (None, 3, 40, 1500):
        f = TurbulenceFilter(kind, intensity=0.5, scale_length=4.0, U_inf=2.0, dt=0.05, n_envs=n_envs)
        rng = np.random.default_rng(7)
        start = f.reset(rng)
        steps = np.array([f.step(rng) for _ in range(150)])
        end = f.state
        rng = np.random.default_rng(7)
        assert np.all(f.reset(rng) == start)
        np.testing.assert_allclose(f.sample(150, rng), steps, rtol=0, atol=1e-13)
        np.testing.assert_allclose(f.state, end, rtol=0, atol=1e-13)
        shape = () if n_envs is None else (n_envs,)
        assert np.shape(start) == shape and steps.shape == (150,) + shape and f.sample(0, rng).shape == (0,) + shape
    # a masked reset redraws only those copies
    f = TurbulenceFilter(kind, intensity=0.5, scale_length=4.0, dt=0.05, n_envs=4)
    rng = np.random.default_rng(1)
    f.reset(rng)
    before = f.state
    f.reset(rng, mask=np.array([False, True, False, False]))
    after = f.state
    assert np.all(after[[0, 2, 3]] == before[[0, 2, 3]]) and np.all(after[1] != before[1])
    # the state can be saved and restored
    saved = f.state
    first = f.sample(5, np.random.default_rng(3))
    f.state = saved
    np.testing.assert_array_equal(f.sample(5, np.random.default_rng(3)), first)
    with pytest.raises(ValueError, match="state"):
        f.state = np.zeros(3)
    # zero intensity: calm air
    calm = TurbulenceFilter(kind, intensity=0.0, scale_length=4.0, dt=0.05)
    rng = np.random.default_rng(0)
    assert calm.reset(rng) == 0.0 and np.all(calm.sample(10, rng) == 0.0)


def _band_factor(m):
    """Variance of the mean of m adjacent Hann-window periodogram bins, over that of one bin:
    [m + 2(m−1)(2/3)² + 2(m−2)(1/6)²]/m² (the correlations of adjacent Hann bins, locally white spectrum)."""
    return (m + 2 * (m - 1) * 4 / 9 + 2 * max(m - 2, 0) / 36) / m**2


@pytest.mark.parametrize("kind", KINDS)
def test_simulated_records_have_the_variance_and_spectrum(kind):
    """10 seeds × 200 copies × 4,096 samples at Δt = 0.1 T: 819,200 T of record.

    Each copy starts stationary, so its record is one independent Welch segment (Hann,
    no overlap, no detrending: the mean is known to be 0). Per frequency bin the estimate
    is a mean of K = 2,000 independent χ²₂/2 variables: relative standard error
    1/√K = 2.2 %; over a band of m adjacent bins √(_band_factor(m)/K): 1.5 % for the
    lowest of the ten log-spaced bands of Tω in [0.1, 10] (4 bins), 0.2 % for the highest
    (240 bins); the tables print these next to the scatter measured across the records.

    The samples are exact, so their expected PSD is the sampled one, the filter's
    continuous PSD folded about the Nyquist frequency 31.4/T (``sampled_spectrum``):
    every band within 5 measured standard errors of it, every band and every bin within
    15 % (6.7 standard errors of a bin). Against the target spectrum (folded alike):
    every band within 15 %, and for Dryden every bin. The third-order von Kármán
    filter's own deviation from the target is printed per band (deterministic): the
    continuous drift of at most 4.5 % grows to 8.4 % in the top band at this Δt, as the
    exact spectrum's ω^{−5/3} tail folds more power back than the filter's ω⁻²; bin by
    bin against that target the printed maximum (about 13 %) is this drift plus the
    bins' noise and is not asserted. The variance: the mean of the records' mean squares,
    standard error from their scatter (0.12 %), within 5 of them of the filter's and
    within 5 % of σ_w² (the von Kármán filter's is 0.9623 σ_w²).
    """
    sigma, L, U = 0.3, 5.0, 2.0
    T = L / U
    dt, n_steps, n_envs, seeds = 0.1 * T, 4096, 200, range(10)
    records = []
    for seed in seeds:
        f = TurbulenceFilter(kind, intensity=sigma, scale_length=L, U_inf=U, dt=dt, n_envs=n_envs)
        rng = np.random.default_rng(seed)
        f.reset(rng)
        records.append(f.sample(n_steps, rng).T)
    w = np.concatenate(records)
    K = w.shape[0]
    assert K * n_steps * dt / T >= 2000

    mean_squares = np.mean(w**2, axis=1)
    variance, variance_se = mean_squares.mean(), mean_squares.std(ddof=1) / math.sqrt(K)
    print(
        f"\n  {kind}: {K * n_steps * dt / T:,.0f} T of record; variance {variance / sigma**2:.4f} sigma^2"
        f" (filter {f.variance / sigma**2:.4f}, standard error {variance_se / variance:.2%})"
    )
    assert abs(variance - f.variance) < 5 * variance_se
    assert abs(variance / sigma**2 - 1) < 0.05

    freq, psd = welch(w, fs=1 / dt, window="hann", nperseg=n_steps, noverlap=0, detrend=False, axis=-1)
    omega, estimate = 2 * np.pi * freq, psd / (2 * np.pi)  # per Hz → per rad/time, one-sided
    x = omega * T
    in_band = (x >= 0.1) & (x <= 10.0)
    sampled = f.sampled_spectrum(omega[in_band])
    target = _folded(f.spectrum, omega[in_band], dt)
    edges = np.geomspace(0.1, 10.0, 11)
    print("   T*omega band   bins  est/filter-1  z      s.e. (expected)  est/target-1  filter/target-1")
    worst_filter = worst_target = 0.0
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        band = (x[in_band] >= lo) & (x[in_band] < hi)
        m = int(band.sum())
        per_record = estimate[:, in_band][:, band].mean(axis=1)
        mean, se = per_record.mean(), per_record.std(ddof=1) / math.sqrt(K)
        err_filter = mean / sampled[band].mean() - 1
        err_target = mean / target[band].mean() - 1
        z = (mean - sampled[band].mean()) / se
        drift = sampled[band].mean() / target[band].mean() - 1  # deterministic: the filter's, aliasing included
        print(
            f"   [{lo:5.2f}, {hi:5.2f})  {m:4d}   {err_filter:+.4f}      {z:+5.2f}  {se / mean:.4f}"
            f" ({math.sqrt(_band_factor(m) / K):.4f})  {err_target:+.4f}       {drift:+.4f}"
        )
        assert abs(z) < 5
        worst_filter, worst_target = max(worst_filter, abs(err_filter)), max(worst_target, abs(err_target))
    # bin by bin: relative standard error 1/√K = 2.2 %; over the ~750 bins the largest deviation is expected near
    # 3.5 of them (7.7 %), so 15 % (6.7 of them) holds against the filter's sampled PSD
    per_bin = estimate[:, in_band].mean(axis=0)
    bin_filter = np.max(np.abs(per_bin / sampled - 1))
    bin_target = per_bin / target - 1
    where = x[in_band][np.argmax(np.abs(bin_target))]
    print(
        f"   largest |error| of the bands: {worst_filter:.4f} against the filter, {worst_target:.4f} against the"
        f" target; of the {per_bin.size} bins: {bin_filter:.4f} against the filter (s.e. {1 / math.sqrt(K):.4f}),"
        f" {np.max(np.abs(bin_target)):.4f} against the target (at T*omega = {where:.2f})"
    )
    assert worst_filter < 0.15 and worst_target < 0.15 and bin_filter < 0.15
    if kind == "dryden":  # the filter is the spectrum: the target is the filter
        assert np.max(np.abs(bin_target)) < 0.15


def test_turbulence_refuses_bad_input():
    good = dict(intensity=0.1, scale_length=5.0, U_inf=1.0, dt=0.05)
    cases = [
        ("intensity", -0.1),
        ("intensity", np.nan),
        ("intensity", np.inf),
        ("intensity", True),
        ("intensity", "0.1"),
        ("scale_length", 0.0),
        ("scale_length", -5.0),
        ("U_inf", 0.0),
        ("U_inf", -1.0),
        ("dt", 0.0),
        ("dt", -0.01),
        ("dt", np.nan),
        ("n_envs", 0),
        ("n_envs", 2.0),
    ]
    for name, value in cases:
        with pytest.raises(ValueError, match=name):
            TurbulenceFilter("dryden", **{**good, name: value})
    for kind in ("gaussian", "Dryden", None):
        with pytest.raises(ValueError, match="kind"):
            TurbulenceFilter(kind, **good)
    with pytest.raises(ValueError, match="scale_length"):
        dryden_spectrum(1.0, 0.1, -1.0)
    with pytest.raises(ValueError, match="omega"):
        von_karman_spectrum(-1.0, 0.1, 1.0)
    with pytest.raises(ValueError, match="kind"):
        shaping_filter("karman", 0.1, 1.0)
    f = TurbulenceFilter("von_karman", **good)
    with pytest.raises(RuntimeError, match="reset"):
        f.step(np.random.default_rng(0))
    with pytest.raises(TypeError, match="rng"):
        f.reset(np.random.RandomState(0))
    f.reset(np.random.default_rng(0))
    with pytest.raises(ValueError, match="n must"):
        f.sample(-1, np.random.default_rng(0))
    with pytest.raises(ValueError, match="mask"):
        f.reset(np.random.default_rng(0), mask=np.array([True]))
    with pytest.raises(ValueError, match="Nyquist"):
        f.sampled_spectrum(2 * np.pi / f.dt)
