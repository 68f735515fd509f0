"""What the environments share: argument checks that name the argument, the action
check, the configuration key of the per-process caches, and Gymnasium's vector info.

Every env family (:mod:`.v0`, the paper's model; :mod:`.v1`, the typical section)
checks its arguments with these before any work, so a bad value fails at ``make``
with a ValueError that names it.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .._checks import integer, real_number

__all__ = [
    "delayed_action",
    "noisy_observation",
    "push_samples",
    "check_action",
    "choice",
    "config_key",
    "flag",
    "integer",
    "interval",
    "real_number",
    "reset_mask",
    "stack_infos",
    "vector_seeds",
]


def flag(name, value):
    """``value`` if it is a bool (numpy's too), else ValueError naming ``name``."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def choice(name, value, allowed):
    """``value`` if it is one of the strings ``allowed``, else ValueError naming ``name``."""
    if not isinstance(value, str) or value not in allowed:
        raise ValueError(f"{name} must be one of {allowed}, got {value!r}")
    return value


def interval(name, value, check):
    """None, or a pair (low, high) with low <= high, each end passed through ``check(label, v)``."""
    if value is None:
        return None
    if isinstance(value, (str, bytes)):
        raise ValueError(f"{name} must be None or a pair (low, high), got {value!r}")
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be None or a pair (low, high), got {value!r}") from None
    lo, hi = check(f"{name}[0]", lo), check(f"{name}[1]", hi)
    if lo > hi:
        raise ValueError(f"{name} must have low <= high, got {value!r}")
    return (lo, hi)


def config_key(config) -> tuple:
    """A hashable key that identifies a configuration by value (the airfoil by its nodes)."""
    out = []
    for f in dataclasses.fields(config):
        v = getattr(config, f.name)
        if f.name == "airfoil":
            v = (v.nodes.tobytes(), v.name)
        out.append((f.name, v))
    return tuple(out)


def check_action(action, shape: tuple, name: str = "action") -> np.ndarray:
    """``action`` as a float array of ``shape`` within [-1, 1], or ValueError.

    Only real numbers count: booleans (``True`` is not 1.0), complex numbers (the
    imaginary part would be dropped) and strings are refused, as are non-finite
    entries, another shape and entries outside [-1, 1].
    """
    try:
        raw = np.asarray(action)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of shape {shape}, got {action!r}") from None
    kind = raw.dtype.kind
    if kind == "b":
        raise ValueError(f"{name} must be real numbers, not booleans, got {action!r}")
    if kind == "c":
        raise ValueError(f"{name} must be real, got complex {action!r}")
    if kind not in "iuf":
        raise ValueError(f"{name} must be an array of real numbers of shape {shape}, got {action!r}")
    a = raw.astype(float)
    if a.shape != tuple(shape):
        raise ValueError(f"{name} must have shape {tuple(shape)}, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite, got {action!r}")
    if np.any(np.abs(a) > 1.0):
        raise ValueError(f"{name} must lie in [-1, 1], got {action!r}")
    return a


def stack_infos(infos: list) -> dict:
    """Gymnasium's vector info: key -> array over envs, with the '_key' mask."""
    n = len(infos)
    out: dict = {}
    keys = []
    for inf in infos:
        for key in inf or {}:
            if key not in keys:
                keys.append(key)
    for key in keys:
        mask = np.array([inf is not None and key in inf for inf in infos])
        vals = [inf[key] if (inf is not None and key in inf) else None for inf in infos]
        sample = next(v for v in vals if v is not None)
        if isinstance(sample, str):
            arr = np.array([v if v is not None else "" for v in vals], dtype=object)
        elif isinstance(sample, np.ndarray):
            arr = np.zeros((n,) + sample.shape, dtype=sample.dtype)
            for j, v in enumerate(vals):
                if v is not None:
                    arr[j] = v
        else:
            arr = np.array([v if v is not None else 0 for v in vals])
        out[key] = arr
        out["_" + key] = mask
    return out


def vector_seeds(seed, n: int) -> list:
    """The per-env seeds of a vector env's ``reset(seed=...)``: None (every env unseeded),
    an int s ≥ 0 (env j gets s + j) or a sequence of ``n`` ints ≥ 0 or None."""
    if seed is None:
        return [None] * n
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)):
        return [integer("seed", seed, low=0) + j for j in range(n)]
    if isinstance(seed, (str, bytes)) or not hasattr(seed, "__len__"):
        raise ValueError(f"seed must be None, an integer >= 0 or a sequence of {n} of them, got {seed!r}")
    seeds = list(seed)
    if len(seeds) != n:
        raise ValueError(f"seed must be None, an integer >= 0 or a sequence of {n} of them, got {len(seeds)} seeds")
    return [None if s is None else integer(f"seed[{j}]", s, low=0) for j, s in enumerate(seeds)]


def reset_mask(mask, n: int) -> np.ndarray | None:
    """A vector env's ``options["reset_mask"]``: None, or a boolean array of shape (n,)."""
    if mask is None:
        return None
    arr = np.asarray(mask)
    if arr.dtype != bool or arr.shape != (n,):
        raise ValueError(
            f"options['reset_mask'] must be a boolean array of shape ({n},), got {mask!r}"
            f" (dtype {arr.dtype}, shape {arr.shape})"
        )
    return arr


def push_samples(window: np.ndarray, pos: int, samples: np.ndarray) -> int:
    """Write ``samples`` into the ring buffer ``window`` from position ``pos`` (the oldest kept
    sample) on; return the new position. More samples than the window holds keep the last ones."""
    n = window.size
    m = samples.size
    if m >= n:
        window[:] = samples[-n:]
        return 0
    end = pos + m
    if end <= n:
        window[pos:end] = samples
    else:
        window[pos:] = samples[: n - pos]
        window[: end - n] = samples[n - pos :]
    return end % n


def delayed_action(env, a: float) -> float:
    """The action that acts this control step for an env with ``action_delay`` (its FIFO
    ``_queue``), then ``action_rate_limit`` about the last applied one (``_applied``), which it
    updates."""
    if env.action_delay:
        env._queue.append(a)
        a = env._queue.popleft()
    if env.action_rate_limit is not None:
        a = float(np.clip(a, env._applied - env.action_rate_limit, env._applied + env.action_rate_limit))
    env._applied = float(a)
    return env._applied


def noisy_observation(env, obs) -> np.ndarray:
    """``obs`` with the env's Gaussian ``observation_noise`` (its own generator), clipped to the
    box, as float32."""
    if env.observation_noise > 0:
        obs = obs + env.observation_noise * env.np_random.standard_normal(obs.shape)
        obs = np.clip(obs, -env.observation_limit, env.observation_limit)
    return obs.astype(np.float32)
