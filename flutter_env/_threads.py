"""Thread defaults that fit flutter-env's work on a few cores.

Three libraries each start as many threads as there are cores: BLAS (numpy's OpenBLAS),
torch (intra-op), and the batched envs' kernel pool (flutter_env._numba). Beside one
another, or beside a second job, they spin against each other: measured on 2 cores, one
SAC gradient step took 314-518 ms with torch's default 2 threads against 7 ms with one, a
warm v1 make 9.5 s with 2 BLAS threads against 3.9 s with one. The matrices here are at
most a few hundred rows: BLAS threads buy nothing, and the small policy networks gain
nothing from intra-op threads while the envs use the cores.

So, by default, ``import flutter_env``:

- sets this process's BLAS to one thread (at run time, with threadpoolctl), and the workers
  of :func:`flutter_env.analysis.map_points` get the same, as Dask's workers do: a result
  is the same number bit for bit whether it was computed serially, in local processes or
  on a Dask cluster (a process-wide setting, so that per-process caches are too);
- sets torch to one intra-op thread when torch is already imported (as in rl-zoo3, which
  imports the env's package after torch); the project's training and evaluation commands
  do it themselves after they import torch;
- leaves the batched envs' kernel pool at :func:`flutter_env._numba.get_threads` threads.

Every default yields to the user's own setting: the BLAS library's variable
(``OPENBLAS_NUM_THREADS``, ``MKL_NUM_THREADS``, ``OMP_NUM_THREADS``: its count is then the
one used, also where the library was loaded before the variable was set, as a Dask
cluster sets it in its parent), ``OMP_NUM_THREADS`` for torch; ``FLUTTER_ENV_TORCH_THREADS``
and ``FLUTTER_ENV_BLAS_THREADS`` (a number, or ``default`` to keep the library's own);
``NUMBA_NUM_THREADS`` for the kernel pool; ``FLUTTER_ENV_THREADS=off`` leaves all of them
alone. :func:`configure_threads` sets them explicitly.
"""

from __future__ import annotations

import os
import sys

__all__ = ["blas_threads", "configure_threads", "torch_threads"]

_USER_BLAS_VARS = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS", "OMP_NUM_THREADS")


def _off() -> bool:
    return os.environ.get("FLUTTER_ENV_THREADS", "").strip().lower() in ("off", "0", "no", "false")


def _count(var: str, text: str) -> int:
    try:
        n = int(text.strip())
    except ValueError:
        raise ValueError(f"{var} must be a positive integer, got {text!r}") from None
    if n < 1:
        raise ValueError(f"{var} must be a positive integer, got {text!r}")
    return n


def _setting(var: str, user_vars: tuple[str, ...], default: int) -> int | None:
    """The thread count to set for one library: its FLUTTER_ENV_* variable (a number, or
    ``default``: leave the library's own), else the first of the library's own variables
    that is set (applied at run time too, so that a library loaded before the variable
    was set follows it), else ``default``; None when all defaults are off."""
    text = os.environ.get(var)
    if text is not None:
        return None if text.strip().lower() == "default" else _count(var, text)
    if _off():
        return None
    for user in user_vars:
        if os.environ.get(user, "").strip():
            return _count(user, os.environ[user])
    return default


def torch_threads() -> int | None:
    """The intra-op thread count flutter-env gives torch (None: leave torch's own)."""
    return _setting("FLUTTER_ENV_TORCH_THREADS", ("OMP_NUM_THREADS", "MKL_NUM_THREADS"), 1)


def blas_threads() -> int | None:
    """The BLAS thread count of flutter-env's own computations (None: leave BLAS's own)."""
    return _setting("FLUTTER_ENV_BLAS_THREADS", _USER_BLAS_VARS, 1)


def apply_torch_default() -> None:
    """Give torch its flutter-env thread count if torch is imported (a no-op otherwise)."""
    n = torch_threads()
    torch = sys.modules.get("torch")
    if n is not None and torch is not None and hasattr(torch, "set_num_threads"):
        torch.set_num_threads(n)


def set_blas_default() -> None:
    """Set this process's BLAS threads to flutter-env's count (at import, and in every
    worker process of the package's default pool)."""
    n = blas_threads()
    if n is not None:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=n, user_api="blas")


def configure_threads(*, torch: int | None = None, blas: int | None = None, kernels: int | None = None) -> None:
    """Set the threads of this process explicitly: torch's intra-op threads, BLAS threads
    and the batched envs' kernel threads (None: leave that one as it is)."""
    if torch is not None:
        import torch as _torch

        _torch.set_num_threads(int(torch))
    if blas is not None:
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=int(blas), user_api="blas")
    if kernels is not None:
        from ._numba import set_threads

        set_threads(int(kernels))
