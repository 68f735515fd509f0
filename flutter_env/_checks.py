"""Argument checks shared by every layer: each error names the argument and its value."""

from __future__ import annotations

import numpy as np


def real_number(name: str, value, *, positive: bool = False, nonnegative: bool = False, error=ValueError) -> float:
    """``value`` as a finite float, or ``error`` naming ``name`` and the bad value.

    Booleans and strings are refused (``True`` is not a speed, ``"1"`` is not a number).
    """
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise error(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(v):
        raise error(f"{name} must be finite, got {value!r}")
    if positive and v <= 0:
        raise error(f"{name} must be positive, got {value!r}")
    if nonnegative and v < 0:
        raise error(f"{name} must be non-negative, got {value!r}")
    return v
