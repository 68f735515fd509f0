"""The package's disk cache of computed references (the v1 envs' static equilibria and
uncontrolled limit cycles), so that a new process, a vector env and every evaluation
worker start in a second or two instead of rebuilding them.

Where: ``$FLUTTER_ENV_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/flutter-env`` (by default
``~/.cache/flutter-env``), one file per entry under a folder per kind. Keys: everything
the value depends on (the caller's key, e.g. the configuration by value) and a digest of
the package's own source files, so any change of the code misses the cache; a value is
the exact object computed (pickled: it loads bit for bit). Clear it with
:func:`clear_cache` (``python -c "import flutter_env; flutter_env.clear_cache()"``) or by
deleting the folder; ``FLUTTER_ENV_CACHE_DIR=off`` turns it off. Where the folder cannot
be written (a read-only home), the cache is off and nothing else changes. The compiled
kernels have numba's own cache (next to the modules, or ``NUMBA_CACHE_DIR``; a read-only
install falls back to numba's per-user directory).
"""

from __future__ import annotations

import hashlib
import os
import pickle
import shutil
import tempfile
from pathlib import Path

__all__ = ["cache_dir", "clear_cache", "load", "source_digest", "store"]

_PACKAGE = Path(__file__).resolve().parent
_digest: str | None = None


def cache_dir() -> Path | None:
    """The cache folder, or None when the cache is off."""
    env = os.environ.get("FLUTTER_ENV_CACHE_DIR")
    if env is not None:
        return None if env.strip().lower() in ("", "off", "0", "none") else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "flutter-env"


def source_digest() -> str:
    """A digest of every source file of the package (the cache's version)."""
    global _digest
    if _digest is None:
        h = hashlib.sha256()
        for path in sorted(_PACKAGE.rglob("*.py")):
            h.update(str(path.relative_to(_PACKAGE)).encode() + b"\0" + path.read_bytes())
        _digest = h.hexdigest()[:16]
    return _digest


def _path(kind: str, key) -> Path | None:
    root = cache_dir()
    if root is None:
        return None
    name = hashlib.sha256(pickle.dumps((source_digest(), key), protocol=4)).hexdigest()[:32]
    return root / kind / f"{name}.pkl"


def load(kind: str, key):
    """The value stored under (kind, key), or None (absent, unreadable, the cache off)."""
    path = _path(kind, key)
    if path is None or not path.is_file():
        return None
    try:
        with open(path, "rb") as f:
            stored_key, value = pickle.load(f)
    except Exception:  # a truncated or foreign file: computed again (and overwritten)
        return None
    return value if stored_key == (source_digest(), key) else None


def store(kind: str, key, value) -> bool:
    """Write ``value`` under (kind, key), atomically; False when the cache cannot be written."""
    path = _path(kind, key)
    if path is None:
        return False
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with os.fdopen(fd, "wb") as f:
            pickle.dump(((source_digest(), key), value), f, protocol=4)
        os.replace(tmp, path)
    except OSError:
        return False
    return True


def clear_cache() -> Path | None:
    """Delete the cache folder (returns it; None when the cache is off)."""
    root = cache_dir()
    if root is not None and root.exists():
        shutil.rmtree(root)
    return root
