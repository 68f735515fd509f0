"""The compiled-kernel conventions of flutter-env (numba).

Every hot kernel of the package is compiled by numba with the same options:

- ``cache=True``: the machine code is written next to the module (or to
  ``NUMBA_CACHE_DIR``) on first use, so a second process, a test worker or a
  SubprocVecEnv worker loads it instead of compiling;
- ``error_model="numpy"``: division follows IEEE 754 (no ZeroDivisionError
  branch), which lets LLVM vectorise the kernels' inner loops; kernels check
  their inputs and results instead;
- ``nogil=True``: threads of the caller may run kernels side by side.

There is one code path: numba is a hard dependency, and when it is missing or
cannot compile, importing the package fails with a message naming what is
missing (there is no slower numpy fallback; the numpy implementation of the
fast engine lives on under ``tests/oracle`` as the test oracle).

Threads. The batched kernels run over blocks of environments; :func:`run_blocks`
splits the blocks among threads of a small pool (the kernels are compiled with
``nogil=True``, so the threads run side by side) and :func:`set_threads` sets
how many (default: the CPUs this process may use, at most ``NUMBA_NUM_THREADS``).
numba's own ``parallel=True``/``prange`` would do the same, but it compiles a
kernel two to three times slower (its parfor passes over the whole loop body:
measured 68 s against 44 s of compile CPU time for the batched stepper), and the
pool survives a fork (a child process makes its own), which Gymnasium's
AsyncVectorEnv and SB3's SubprocVecEnv need.

Compile time. numba compiles a kernel on its first call and ``cache=True``
stores it, so a process pays it once per machine and version. Kernels called
from Python are ``@jit``; ``inline="always"`` (numba's IR inlining, which
re-types the callee at each call site: 30 % more compile time when every
scalar helper had it) is kept for the few-line functions of the innermost
loops (the elementary log and atan2, the panel-frame transform), where it is
worth 15-20 % of the batched env's speed. Helpers that only kernels call are
``@jit_helper``: compiled without numba's Python wrapper, which unboxes each of
their big namedtuple arguments (20-50 arrays) and was most of a small helper's
compile time. Arguments of one type at every call site (an int64 column, not
the literal 0; a computed bool, not the literal True; contiguous arrays) keep
each helper to one compiled signature. Array copies are loops (:func:`flutter_env._dense.copy1`),
not slice assignments, whose shape check compiles an error path with string
formatting (about 8 s of compile time in all).
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
import sys
import threading
import time

try:
    import numba
except ImportError as exc:  # pragma: no cover - exercised only without numba
    raise ImportError(
        "flutter-env needs numba for its compiled kernels (the fast flow engine, the batched env): "
        "pip install 'numba>=0.59' (numba was not importable: " + str(exc) + ")"
    ) from exc
from numba.core import caching as _caching
from numba.core.registry import CPUDispatcher

__all__ = [
    "BLOCK",
    "KERNEL_MODULES",
    "jit",
    "jit_inline",
    "jit_helper",
    "run_blocks",
    "set_threads",
    "get_threads",
    "compiled_signatures",
    "compile_notice",
    "first_call",
]

#: Every module of the package that defines compiled kernels, relative to the package.
#: A kernel's cache entry is valid only for these files exactly as they are (below);
#: tests/test_compiled.py checks that the list is complete.
KERNEL_MODULES = (
    "_elementary.py",
    "_dense.py",
    "aero/pairs.py",
    "aero/inflow.py",
    "aero/lowrank_update.py",
    "aero/lowrank_potential.py",
    "structure/kernels.py",
    "models/quasi_steady/stepper.py",
    "models/unsteady/kernel.py",
    "models/unsteady/kernel_transpiration.py",
    "models/unsteady/kernel_flap.py",
)

#: Modules without kernels whose module-level constants kernels read (compiled in as
#: literals): they enter the cache key too.
KERNEL_CONSTANTS = ("_status.py",)

#: environments per block of the batched steppers (one pass over B and A per block and substep)
BLOCK = 16

# Cache keys. numba keys a cached kernel on its own source file only, so a kernel
# that inlines or calls kernels of another module (the stepper calls the fast
# engine's, which call the pair kernels, which call the elementary functions)
# would load stale machine code after that other module changed. The locators
# below key every kernel of the package on the hash of all KERNEL_MODULES together.
_PACKAGE = os.path.dirname(os.path.abspath(__file__))


def _kernels_digest() -> bytes:
    h = hashlib.sha256()
    # this file too: numba's own cache key ignores the compile options it sets
    # (jit_helper's missing Python wrapper, _OPTIONS), so a change here must miss the cache
    for rel in (*KERNEL_MODULES, *KERNEL_CONSTANTS, "_numba.py"):
        with open(os.path.join(_PACKAGE, rel), "rb") as f:
            h.update(rel.encode() + b"\0" + f.read())
    return h.digest()


_DIGEST = _kernels_digest()


def _package_locator(base):
    class Locator(base):
        def get_source_stamp(self):
            return (super().get_source_stamp(), _DIGEST)

        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.abspath(py_file).startswith(_PACKAGE + os.sep):
                return None
            return super().from_function(py_func, py_file)

    Locator.__name__ = Locator.__qualname__ = "FlutterEnv" + base.__name__
    return Locator


_locators = [_package_locator(c) for c in (_caching.UserProvidedCacheLocator, _caching.InTreeCacheLocator)]
_locators.append(_package_locator(_caching.UserWideCacheLocator))
_caching.CacheImpl._locator_classes[:0] = _locators

_OPTIONS = {"cache": True, "error_model": "numpy", "nogil": True}

#: ``@jit``: a compiled function with the package's options, callable from Python and from kernels.
jit = functools.partial(numba.njit, **_OPTIONS)


class _HelperDispatcher(CPUDispatcher):
    """The dispatcher of a :func:`jit_helper` function: compiled without a Python entry point,
    so a call from Python raises (numba's own dispatcher would jump to a missing wrapper)."""

    def __call__(self, *args, **kwargs):
        f = self.py_func
        raise TypeError(
            f"{f.__module__}.{f.__qualname__} is a compiled helper without a Python entry point "
            "(flutter_env._numba.jit_helper): call it from a compiled kernel"
        )


def jit_helper(fn=None, **options):
    """``@jit_helper``: a compiled function that only compiled kernels call.

    It is compiled without numba's Python (and C-callback) wrapper, which unboxes every
    argument from Python objects: for the kernels' big namedtuple arguments (the
    engines' geometry and structure, 20-50 arrays each) that wrapper was most of a
    helper's compile time (a fresh cache compiled about 20 % faster in all;
    docs/benchmarks.md). A call from Python raises TypeError."""

    def decorate(f):
        d = numba.njit(no_cpython_wrapper=True, no_cfunc_wrapper=True, **dict(_OPTIONS, **options))(f)
        if type(d) is CPUDispatcher:
            d.__class__ = _HelperDispatcher
            return d
        if callable(getattr(d, "py_func", None)):  # pragma: no cover - another dispatcher class: keep the wrapper
            return numba.njit(**dict(_OPTIONS, **options))(f)
        return d  # pragma: no cover - NUMBA_DISABLE_JIT: the plain function

    return decorate(fn) if fn is not None else decorate


#: ``@jit_inline``: a tiny scalar kernel of the innermost loops, inlined into its callers (see the module docstring).
jit_inline = functools.partial(numba.njit, inline="always", **_OPTIONS)

_threads: int | None = None
_pool = None
_pool_key = None


def _available_cpus() -> int:
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        n = os.cpu_count() or 1
    return max(1, min(n, numba.config.NUMBA_NUM_THREADS))


def set_threads(n: int) -> None:
    """Use ``n`` threads in the batched kernels (1 ≤ n ≤ the CPUs available, at most NUMBA_NUM_THREADS)."""
    global _threads
    top = _available_cpus()
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= top:
        raise ValueError(f"threads must be an integer in 1..{top}, got {n!r}")
    _threads = n


def get_threads() -> int:
    """The number of threads the batched kernels use now."""
    return _threads if _threads is not None else _available_cpus()


def _get_pool(workers: int):
    global _pool, _pool_key
    key = (os.getpid(), workers)
    if _pool is None or _pool_key != key:  # a forked child builds its own pool
        from concurrent.futures import ThreadPoolExecutor

        _pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="flutter-env")
        _pool_key = key
    return _pool


#: kernel -> the family its first call compiles (compile_notice), registered by the steppers
KERNEL_FAMILIES: dict = {}


def run_blocks(kernel, n_blocks: int, *args) -> None:
    """Call ``kernel(lo, hi, *args)`` over the blocks [0, n_blocks), split into
    contiguous ranges among :func:`get_threads` threads (this thread takes the first)."""
    family = KERNEL_FAMILIES.get(kernel)
    if family is not None and family not in _noticed:
        with compile_notice(family):
            kernel(0, 0, *args)  # (an empty range: compiles or loads the kernel, runs nothing)
    t = min(get_threads(), n_blocks)
    if t <= 1:
        kernel(0, n_blocks, *args)
        return
    pool = _get_pool(t - 1)
    bounds = [(n_blocks * i) // t for i in range(t + 1)]
    futures = [pool.submit(kernel, bounds[i], bounds[i + 1], *args) for i in range(1, t)]
    try:
        kernel(bounds[0], bounds[1], *args)
    finally:
        for f in futures:
            f.result()


def compiled_signatures(dispatcher) -> list:
    """The signatures a numba dispatcher has compiled (empty: it never ran compiled)."""
    return list(getattr(dispatcher, "signatures", []))


#: Seconds a family's first compiled call may take before it says what it is doing.
NOTICE_AFTER = 2.0
#: Rough cold compile times on 2 cores (docs/benchmarks.md), for the message.
#: measured cold on a fresh clone, 2 cores (the README's table)
COMPILE_ESTIMATES = {
    "quasi-steady model": "15 s",
    "unsteady model": "30 s",
    "unsteady model, transpiration": "10 s",
    "flap section, transpiration": "10 s",
    "panel update": "10 s",
    "potential update": "5 s",
}
_noticed: set = set()


def first_call(family: str):
    """``compile_notice(family)`` for the family's first call in this process, else nothing.
    Wrap the call of the family's compiled kernel itself (not a caller that may return
    before it: the first call spends the notice)."""
    return contextlib.nullcontext() if family in _noticed else compile_notice(family)


@contextlib.contextmanager
def compile_notice(family: str):
    """Around the first compiled call of a kernel ``family`` in this process: when it takes
    longer than :data:`NOTICE_AFTER` seconds (numba compiling, not loading its cache), say on
    stderr what is happening, how long it takes and that it happens once; and when it is done."""
    if family in _noticed:
        yield
        return
    _noticed.add(family)
    t0 = time.perf_counter()
    said = []

    def say():
        said.append(True)
        where = os.environ.get("NUMBA_CACHE_DIR") or "next to the package's modules"
        print(
            f"flutter-env: compiling the {family}'s kernels (numba, about"
            f" {COMPILE_ESTIMATES.get(family, 'a minute')} on 2 cores; once: cached {where})...",
            file=sys.stderr,
            flush=True,
        )

    timer = threading.Timer(NOTICE_AFTER, say)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        if said:
            print(f"flutter-env: the {family}'s kernels are ready ({time.perf_counter() - t0:.0f} s)", file=sys.stderr)
