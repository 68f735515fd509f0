"""Signal analysis shared by the models, the analysis and the environments: the
matrix-pencil fit of damped exponentials (Y. Hua & T. K. Sarkar, IEEE Trans. ASSP 38,
1990), which turns a simulated transient into its poles (growth rates and frequencies),
and the frequency of an oscillation from its zero crossings."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["crossing_frequency", "matrix_pencil"]


def matrix_pencil(signals, step: float, order: int | None = None, tol: float = 1e-8):
    """Poles and amplitudes of a sum of damped exponentials fitted to ``signals``.

    Parameters
    ----------
    signals : array (n_channels, N)
        Uniformly sampled channels, the same poles in all of them.
    step : float
        The sampling interval.
    order : int, optional
        The number of exponentials; default: the singular values of the pencil
        above ``tol`` of the largest (at most N/3).

    Returns
    -------
    poles : complex ndarray (M,) — λ with signal ≈ Σ c_m e^{λ_m t}.
    amplitudes : complex ndarray (n_channels, M) — c at the first sample.
    residual : float — the fit's rms residual over the signals' rms.
    """
    y = np.atleast_2d(np.asarray(signals, dtype=float))
    n_ch, N = y.shape
    L = N // 3
    if L < 4:
        raise ValueError(f"matrix_pencil needs at least 12 samples per channel, got {N}")
    rows = [np.lib.stride_tricks.sliding_window_view(ch, L + 1) for ch in y]
    H = np.vstack(rows)  # (n_ch (N - L), L + 1)
    _, s, Vh = np.linalg.svd(H, full_matrices=False)
    M = int(np.sum(s > tol * s[0])) if order is None else int(order)
    M = max(1, min(M, L))
    V = Vh[:M].conj().T  # (L + 1, M)
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    poles = np.log(z.astype(complex)) / step
    basis = z[None, :] ** np.arange(N)[:, None]  # (N, M)
    amps, *_ = np.linalg.lstsq(basis, y.T.astype(complex), rcond=None)
    fit = (basis @ amps).real.T
    residual = float(np.sqrt(np.mean((fit - y) ** 2)) / max(np.sqrt(np.mean(y**2)), 1e-300))
    return poles, amps.T, residual


def crossing_frequency(t, x) -> float:
    """Angular frequency from the upward zero crossings of x - mean (linear interpolation)."""
    y = x - x.mean()
    i = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    if i.size < 2:
        return float("nan")
    tc = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return float(2 * math.pi * (i.size - 1) / (tc[-1] - tc[0]))
