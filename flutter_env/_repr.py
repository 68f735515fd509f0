"""Short reprs for result objects: arrays by their shape, long sequences by their length.

A result of an analysis (a flutter speed with its curves, a sweep with its points) is
often printed whole at a prompt; its arrays would fill hundreds of lines. ``@short_repr``
on a dataclass keeps its scalars and says what the rest is.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["short_repr"]

_MAX_ITEMS = 4


def _describe(value) -> str:
    if isinstance(value, np.ndarray):
        if value.size <= _MAX_ITEMS and value.ndim <= 1:
            return np.array2string(value, precision=6, separator=", ")
        return f"<array {'x'.join(map(str, value.shape))} {value.dtype}>"
    if isinstance(value, (list, tuple)) and len(value) > _MAX_ITEMS:
        return f"<{type(value).__name__} of {len(value)}>"
    if isinstance(value, dict) and len(value) > _MAX_ITEMS:
        return f"<dict of {len(value)}>"
    if isinstance(value, float):
        return f"{value:.6g}"
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _short_repr(self) -> str:
    parts = [f"{f.name}={_describe(getattr(self, f.name))}" for f in dataclasses.fields(self) if f.repr]
    return f"{type(self).__name__}({', '.join(parts)})"


def short_repr(cls):
    """Class decorator (after ``@dataclass``): the short ``__repr__`` of the module docstring."""
    cls.__repr__ = _short_repr
    return cls
