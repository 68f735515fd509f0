"""The compiled-kernel conventions (flutter_env._numba): cache keys and helper kernels."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import flutter_env
from flutter_env import _numba
from flutter_env._dense import copy1, row_dot
from flutter_env.aero import lowrank_update

PACKAGE = os.path.dirname(flutter_env.__file__)


def _modules_with_kernels() -> set[str]:
    found = set()
    for root, _, files in os.walk(PACKAGE):
        for name in files:
            if not name.endswith(".py"):
                continue
            path = os.path.join(root, name)
            with open(path, encoding="utf-8") as f:
                src = f.read()
            if re.search(r"^@(jit|jit_helper|jit_inline)\b", src, re.MULTILINE):
                found.add(os.path.relpath(path, PACKAGE).replace(os.sep, "/"))
    return found


def test_kernel_modules_list_every_module_with_kernels():
    # a kernel module missing from the list would not enter the cache key: a change to it
    # would leave stale machine code in its callers' cache entries
    found = _modules_with_kernels()
    assert found, "no kernel modules found (the scan is broken)"
    assert found == set(_numba.KERNEL_MODULES)


def test_helper_kernel_called_from_python_raises_a_clear_error():
    x = np.ones(3)
    with pytest.raises(TypeError, match=r"flutter_env\._dense\.row_dot is a compiled helper"):
        row_dot(x, x)
    with pytest.raises(TypeError, match="call it from a compiled kernel"):
        copy1(x, x)


def test_helpers_are_compiled_without_a_python_wrapper():
    for d in (row_dot, lowrank_update.capacitance_factor, lowrank_update.update_matrices):
        assert isinstance(d, _numba._HelperDispatcher)
        assert d.targetoptions.get("no_cpython_wrapper") is True
