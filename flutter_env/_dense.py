"""Small dense linear algebra for the compiled kernels.

The engines' O(n²) work is products of a fixed (n+1)-row matrix (B = A⁻¹,
A, Q) with a few vectors per environment. :func:`rows_dot` does them in one
pass over the matrix with a 2-row × 4-vector register block: 37 GFlop/s on
this project's 2-core machines for 48 vectors (OpenBLAS's dgemm: 37 for the
same shape, 7 for 3 vectors, where this gives 20). Being our own loop, it is
the same arithmetic on every CPU (no BLAS kernel dispatch), runs inside
numba's threads without BLAS's own thread pool, and allocates nothing.

``fastmath`` here allows only reassociation and contraction (FMA): sums are
accumulated in another order than a sequential loop, which changes results
by rounding relative to the size of the terms summed (the tests' bounds,
tests/rounding.py); no-NaN / no-inf assumptions are not made, so non-finite
values propagate.
"""

from __future__ import annotations

from ._numba import jit_helper

__all__ = ["copy1", "copy2", "copy3", "rows_dot", "row_dot"]

_FM = {"reassoc", "contract"}


@jit_helper(fastmath=_FM)
def row_dot(x, y):
    """Σ_l x[l] y[l] for contiguous 1-d arrays."""
    acc = 0.0
    for i in range(x.size):
        acc += x[i] * y[i]
    return acc


@jit_helper(fastmath=_FM)
def rows_dot(Mat, V, out):
    """out[i, j] = Σ_l Mat[i, l] V[j, l]: Mat (p, q) times the rows of V (s, q),
    into ``out`` (p, s). Mat and V must be C-contiguous."""
    p, q = Mat.shape
    s = V.shape[0]
    i = 0
    while i + 2 <= p:
        r0 = Mat[i]
        r1 = Mat[i + 1]
        j = 0
        while j + 4 <= s:
            v0 = V[j]
            v1 = V[j + 1]
            v2 = V[j + 2]
            v3 = V[j + 3]
            a00 = a01 = a02 = a03 = a10 = a11 = a12 = a13 = 0.0
            for k in range(q):
                x0 = r0[k]
                x1 = r1[k]
                y0 = v0[k]
                y1 = v1[k]
                y2 = v2[k]
                y3 = v3[k]
                a00 += x0 * y0
                a01 += x0 * y1
                a02 += x0 * y2
                a03 += x0 * y3
                a10 += x1 * y0
                a11 += x1 * y1
                a12 += x1 * y2
                a13 += x1 * y3
            out[i, j] = a00
            out[i, j + 1] = a01
            out[i, j + 2] = a02
            out[i, j + 3] = a03
            out[i + 1, j] = a10
            out[i + 1, j + 1] = a11
            out[i + 1, j + 2] = a12
            out[i + 1, j + 3] = a13
            j += 4
        while j < s:
            v = V[j]
            a0 = 0.0
            a1 = 0.0
            for k in range(q):
                a0 += r0[k] * v[k]
                a1 += r1[k] * v[k]
            out[i, j] = a0
            out[i + 1, j] = a1
            j += 1
        i += 2
    while i < p:
        r0 = Mat[i]
        for j in range(s):
            v = V[j]
            a = 0.0
            for k in range(q):
                a += r0[k] * v[k]
            out[i, j] = a
        i += 1
    return out


@jit_helper
def copy1(dst, src):
    """dst[:] = src for 1-D arrays of one length (a loop: numba's slice assignment
    compiles a shape-checking error path with string formatting, seconds of compile time)."""
    for i in range(dst.shape[0]):
        dst[i] = src[i]


@jit_helper
def copy2(dst, src):
    """dst[:, :] = src for 2-D arrays of one shape (see :func:`copy1`)."""
    for i in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            dst[i, j] = src[i, j]


@jit_helper
def copy3(dst, src):
    """dst[:, :, :] = src for 3-D arrays of one shape (see :func:`copy1`)."""
    for i in range(dst.shape[0]):
        for j in range(dst.shape[1]):
            for k in range(dst.shape[2]):
                dst[i, j, k] = src[i, j, k]
