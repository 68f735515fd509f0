"""The package's layout: floors that import only downwards, public names where docs/design.md
says they are, old module paths that still import (with a DeprecationWarning), one model
factory for both families, a cheap top-level import, short reprs, and an executor that
works from standard input."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import flutter_env
from flutter_env._moved import MOVED

PACKAGE = Path(flutter_env.__file__).parent
ROOT = PACKAGE.parent

#: floor of each room (a module imports only from its own floor or below; the infrastructure
#: modules ``_*.py``, ``errors``, ``signals`` and ``geometry`` are floor 0)
FLOORS = {"aero": 1, "structure": 2, "models": 3, "theory": 3, "analysis": 4, "envs": 5, "fsi": 6}


def _room(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _floor(module: str) -> int:
    return FLOORS.get(_room(module), 0)


def _imports(path: Path, module: str):
    """(line, imported module) of every import in a file, function-level ones included."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            yield node.lineno, target
            for a in node.names:  # `from . import fast`: the submodule itself
                yield node.lineno, f"{target}.{a.name}"


def _package_modules():
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        yield path, ".".join(parts)


def test_every_import_points_down_or_across_its_floor():
    wrong = []
    for path, module in _package_modules():
        if module in ("flutter_env", "flutter_env._moved"):
            continue  # the package's face (lazy names) and the old paths' table
        for line, target in _imports(path, module):
            if not target.startswith("flutter_env.") or target == "flutter_env._moved":
                continue
            if _floor(target) > _floor(module):
                wrong.append(f"{path.relative_to(ROOT)}:{line} imports {target} (floor {_floor(target)})")
            if _room(module) == "theory" and _room(target) in ("aero", "models"):
                wrong.append(f"{path.relative_to(ROOT)}:{line}: classical theory imports the panel models ({target})")
    assert not wrong, "\n".join(wrong)


def test_model_families_do_not_import_each_other():
    for path, module in _package_modules():
        for family, other in (("quasi_steady", "unsteady"), ("unsteady", "quasi_steady")):
            if module.startswith(f"flutter_env.models.{family}"):
                for line, target in _imports(path, module):
                    assert not target.startswith(f"flutter_env.models.{other}"), f"{path}:{line} imports {target}"


def test_public_names_import_silently_from_their_documented_paths():
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        from flutter_env.aero import solve
        from flutter_env.analysis import linear_modes, typical_section_flutter, typical_section_lco
        from flutter_env.fsi import FlutterConfig, FlutterModel
        from flutter_env.geometry import Airfoil
        from flutter_env.models import FlutterConfig as Config
        from flutter_env.models import make_model

    assert FlutterConfig is Config and flutter_env.FlutterConfig is Config
    assert flutter_env.FlutterModel is FlutterModel and flutter_env.make_model is make_model
    assert all(callable(f) for f in (solve, linear_modes, typical_section_flutter, typical_section_lco))
    assert flutter_env.Airfoil is Airfoil


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_module_paths_import_with_a_deprecation_warning(old):
    code = (
        "import warnings, importlib\n"
        "warnings.simplefilter('always')\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        f"    m = importlib.import_module({old!r})\n"
        "msgs = [str(x.message) for x in w if issubclass(x.category, DeprecationWarning)]\n"
        "msgs = [m for m in msgs if 'has moved' in m]\n"
        "assert len(msgs) == 1, msgs\n"
        "print(msgs[0])\n"
        "names = [n for n in dir(m) if not n.startswith('__')]\n"
        "assert names, 'no names'\n"
        "print(len(names))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert MOVED[old][0] in out.stdout


def test_an_old_path_gives_the_same_objects_as_the_new():
    with pytest.warns(DeprecationWarning, match="flutter_env.models.unsteady.model"):
        import flutter_env.fsi.unsteady_model as old
    from flutter_env.models.unsteady import UnsteadyFlutterModel

    assert old.UnsteadyFlutterModel is UnsteadyFlutterModel
    with pytest.raises(AttributeError, match="moved to"):
        old.no_such_name  # noqa: B018


def test_flutter_model_builds_the_family_of_the_config():
    from flutter_env.envs.v1 import v1_config
    from flutter_env.models import FlutterConfig, FlutterModel, QuasiSteadyModel, UnsteadyFlutterModel, make_model

    qs = FlutterModel(FlutterConfig())
    un = FlutterModel(v1_config())
    assert type(qs) is QuasiSteadyModel and type(un) is UnsteadyFlutterModel
    assert isinstance(qs, FlutterModel) and isinstance(un, FlutterModel)
    assert (qs.family, un.family) == ("quasi_steady", "unsteady")
    assert type(make_model(v1_config())) is UnsteadyFlutterModel
    # overrides make or change the config, for either family
    assert type(FlutterModel(aero="unsteady", U_inf=1.0)) is UnsteadyFlutterModel
    with pytest.raises(TypeError, match="config must be a FlutterConfig"):
        FlutterModel({"aero": "unsteady"})


def test_the_top_level_import_loads_no_kernels():
    code = (
        "import sys, flutter_env\n"
        "assert 'numba' not in sys.modules, 'numba imported'\n"
        "assert not any(m.startswith('flutter_env.models') for m in sys.modules)\n"
        "import gymnasium as gym\n"
        "assert 'AirfoilFlutterForcing-v1' in gym.registry\n"
        "print(flutter_env.SectionFlutterEnv.__name__)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "SectionFlutterEnv"


def test_registered_entry_points_are_the_env_classes():
    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    from flutter_env.envs import AirfoilFlutterEnv, AirfoilFlutterVectorEnv, SectionFlutterEnv, SectionFlutterVectorEnv

    for env_id, env_cls, vec_cls in (
        ("AirfoilFlutter-v0", AirfoilFlutterEnv, AirfoilFlutterVectorEnv),
        ("AirfoilFlutterForcing-v1", SectionFlutterEnv, SectionFlutterVectorEnv),
    ):
        spec = gym.registry[env_id]
        assert load_env_creator(spec.entry_point) is env_cls
        assert load_env_creator(spec.vector_entry_point) is vec_cls


def test_analysis_results_have_short_reprs():
    from flutter_env.analysis import typical_section_flutter

    result = typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0)
    text = repr(result)
    assert len(text) < 400 and "<array 200x2 float64>" in text and "speed=6.25662" in text


def test_the_default_executor_runs_a_script_read_from_standard_input():
    script = (
        "import math\nfrom flutter_env.analysis import map_points\n"
        "print(map_points(math.sqrt, [1.0, 4.0, 9.0], workers=2))\n"
    )
    env = dict(os.environ)
    out = subprocess.run(
        [sys.executable, "-"], input=script, capture_output=True, text=True, cwd=ROOT, timeout=120, env=env
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[1.0, 2.0, 3.0]"
    assert "cannot import this session's main module" in out.stderr
