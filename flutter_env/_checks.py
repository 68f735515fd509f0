"""Argument checks shared by every layer: each error names the argument, its
value and what is allowed, and the bounds on work that every layer enforces."""

from __future__ import annotations

import numbers

import numpy as np

#: The most leapfrog steps Δt any single call may take (an env's ``reset`` or
#: ``step``, an attractor run, one point of a sweep): about 10-20 minutes with
#: the fast engine at n = 240 panels, so no argument can make a call run for hours.
MAX_STEPS_PER_CALL = 1_000_000


def _range_text(low, high, low_open=False, high_open=False) -> str:
    """'lie in [a, b]', 'be >= a' or 'be <= b'."""

    def fmt(v):
        return str(v) if isinstance(v, int) else f"{v:g}"

    if high is None:
        return f"be {'>' if low_open else '>='} {fmt(low)}"
    if low is None:
        return f"be {'<' if high_open else '<='} {fmt(high)}"
    return f"lie in {'(' if low_open else '['}{fmt(low)}, {fmt(high)}{')' if high_open else ']'}"


def real_number(
    name: str,
    value,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    why: str = "",
    error=ValueError,
) -> float:
    """``value`` as a finite float, or ``error`` naming ``name`` and the bad value.

    Booleans, strings and complex numbers are refused (``True`` is not a speed,
    ``"1"`` is not a number, ``1+0j`` is not real). ``low``/``high`` bound the
    value (inclusive unless ``low_open``/``high_open``); ``why`` is appended to
    the message of a value outside them (the reason for the range).
    """
    if isinstance(value, (bool, np.bool_, str, bytes, complex, np.complexfloating)) or (
        isinstance(value, np.ndarray) and value.ndim > 0
    ):
        raise error(f"{name} must be a real number, got {value!r}")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        raise error(f"{name} must be finite, got an integer beyond the float range (~1.8e308)") from None
    except (TypeError, ValueError):
        raise error(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(v):
        raise error(f"{name} must be finite, got {value!r}")
    if positive and v <= 0:
        raise error(f"{name} must be positive, got {value!r}")
    if nonnegative and v < 0:
        raise error(f"{name} must be non-negative, got {value!r}")
    below = low is not None and (v <= low if low_open else v < low)
    above = high is not None and (v >= high if high_open else v > high)
    if below or above:
        reason = f" ({why})" if why else ""
        raise error(f"{name} must {_range_text(low, high, low_open, high_open)}, got {value!r}{reason}")
    return v


def integer(
    name: str, value, *, low: int | None = None, high: int | None = None, why: str = "", error=ValueError
) -> int:
    """``value`` as an int within [low, high], or ``error`` naming ``name``.

    Only integral types count: ``2.0``, ``"5"`` and ``True`` are refused (a
    node index of 30.7 is a mistake, not node 30).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise error(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if (low is not None and v < low) or (high is not None and v > high):
        reason = f" ({why})" if why else ""
        allowed = _range_text(low, high).split(" ", 1)[1]  # ">= a", "<= b" or "in [a, b]"
        raise error(f"{name} must be an integer {allowed}, got {value!r}{reason}")
    return v


def step_count(name: str, duration: float, dt: float, *, error=ValueError) -> int:
    """The number of steps Δt in ``duration``, refused beyond :data:`MAX_STEPS_PER_CALL`."""
    n = duration / dt
    if n > MAX_STEPS_PER_CALL:
        raise error(
            f"{name} = {duration:g} is {n:.3g} steps of dt = {dt:g}; a single call may take at most"
            f" {MAX_STEPS_PER_CALL:,} steps (flutter_env._checks.MAX_STEPS_PER_CALL)"
        )
    return int(round(n))
