"""Old module paths of modules that moved (release 0.2, CHANGELOG.md): they still import,
for one release, with a DeprecationWarning that names the new path.

An old path is an alias module: its attributes are looked up, in order, in the modules
its code now lives in (some old modules were split). Nothing else of the package uses
them. The public names of docs/design.md (``flutter_env.fsi.FlutterConfig``,
``flutter_env.fsi.FlutterModel``, ``flutter_env.aero.solve``, ``flutter_env.analysis.*``)
are re-exported by their packages and import without a warning.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings

__all__ = ["MOVED", "register"]

#: old module path -> the module(s) its names live in now, searched in order
MOVED: dict[str, tuple[str, ...]] = {
    "flutter_env.fsi.actuator": ("flutter_env.structure.actuator",),
    "flutter_env.fsi.config": ("flutter_env.models.config",),
    "flutter_env.fsi.engines": ("flutter_env.aero.engines",),
    "flutter_env.fsi.fast": ("flutter_env.aero.lowrank",),
    "flutter_env.fsi.model": ("flutter_env.models.quasi_steady.model", "flutter_env.models.base"),
    "flutter_env.fsi.section": ("flutter_env.structure.section",),
    "flutter_env.fsi.section_model": ("flutter_env.models.unsteady.section_model",),
    "flutter_env.fsi.stepper": ("flutter_env.models.quasi_steady.stepper",),
    "flutter_env.fsi.unsteady_fast": ("flutter_env.models.unsteady.fast",),
    "flutter_env.fsi.unsteady_map": ("flutter_env.models.unsteady.map",),
    "flutter_env.fsi.unsteady_model": ("flutter_env.models.unsteady.model",),
    "flutter_env.analysis.jones": ("flutter_env.theory.jones",),
    "flutter_env.analysis.linear_unsteady": ("flutter_env.models.unsteady.linear",),
    "flutter_env.analysis.section_lco": ("flutter_env.analysis.section", "flutter_env.theory.section_lco"),
    "flutter_env.analysis.section_unsteady": ("flutter_env.analysis.panel_section", "flutter_env.signals"),
    "flutter_env.analysis.theodorsen": ("flutter_env.analysis.section", "flutter_env.theory.theodorsen"),
    "flutter_env.analysis.unsteady_validation": (
        "flutter_env.analysis.panel_loads",
        "flutter_env.theory.wagner",
        "flutter_env.theory.theodorsen",
        "flutter_env.geometry",
    ),
    "flutter_env.envs.airfoil_flutter": ("flutter_env.envs.v0.env",),
    "flutter_env.envs.control": ("flutter_env.envs.v0.control", "flutter_env.envs.base"),
    "flutter_env.envs.section_flutter": (
        "flutter_env.envs.v1.env",
        "flutter_env.envs.v1.config",
        "flutter_env.envs.v1.reference",
        "flutter_env.envs.v1.vector",
    ),
    "flutter_env.envs.vector": ("flutter_env.envs.v0.vector", "flutter_env.envs.sb3"),
}


class _MovedModule(types.ModuleType):
    """An old module path: attribute lookups go to the new modules."""

    def __init__(self, name: str, targets: tuple[str, ...]):
        super().__init__(name, f"moved to {', '.join(targets)} (CHANGELOG.md)")
        self.__dict__["_targets"] = targets

    def __getattr__(self, attr: str):
        if attr.startswith("__"):
            raise AttributeError(attr)
        for target in self._targets:
            module = importlib.import_module(target)
            if hasattr(module, attr):
                return getattr(module, attr)
        raise AttributeError(
            f"module {self.__name__!r} has no attribute {attr!r}: the module moved to"
            f" {', '.join(self._targets)} (CHANGELOG.md)"
        )

    def __dir__(self):
        names = set()
        for target in self._targets:
            names.update(dir(importlib.import_module(target)))
        return sorted(names)


class _Finder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    def find_spec(self, fullname, path=None, target=None):
        if fullname in MOVED:
            return importlib.util.spec_from_loader(fullname, self)
        return None

    def create_module(self, spec):
        return _MovedModule(spec.name, MOVED[spec.name])

    def exec_module(self, module):
        new = ", ".join(module._targets)
        warnings.warn(
            f"{module.__name__} has moved to {new}; import from there (or from the package's public names)."
            " The old path goes away in the next release (CHANGELOG.md).",
            DeprecationWarning,
            stacklevel=2,
        )


def register(moves: dict[str, tuple[str, ...]]) -> None:
    """Add old paths (another package of the project, e.g. ``agents``) to :data:`MOVED`."""
    MOVED.update(moves)


if not any(isinstance(f, _Finder) for f in sys.meta_path):
    sys.meta_path.insert(0, _Finder())
