"""flutter-env: the airfoil-segment flutter model of Zelenyy & Bunyakin (2017), the
typical section on the unsteady panel flow, and Gymnasium environments for active
flutter control.

The package by floor (imports point down this list; docs/design.md):

- :mod:`.geometry` (contours), :mod:`.signals`, :mod:`.errors`;
- :mod:`.aero`: the steady and unsteady panel flows, the onset velocity;
- :mod:`.structure`: the elastic segment, the typical section, the actuator;
- :mod:`.models`: :class:`FlutterConfig` and one model family per flow model,
  built by :func:`make_model` (or ``FlutterModel(config)``);
- :mod:`.theory`: classical aeroelasticity without panels (Theodorsen, Jones, Wagner);
- :mod:`.analysis`: linear stability, critical speeds, limit cycles, sweeps;
- :mod:`.envs`: the Gymnasium environments, registered here on import.

``import flutter_env`` is cheap: it registers the ids and loads the names below on
first use (no kernel is compiled or loaded until a model first steps).
"""

from gymnasium.envs.registration import register as _register
from gymnasium.envs.registration import registry as _registry

from . import _moved  # noqa: F401  (old module paths: DeprecationWarning, CHANGELOG.md)
from ._cache import clear_cache
from ._threads import apply_torch_default as _apply_torch_default
from ._threads import configure_threads
from ._threads import set_blas_default as _set_blas_default
from .geometry import Airfoil, GeometryError

__version__ = "0.2.0"

#: public names loaded on first use: name -> module
_LAZY = {
    "FlutterConfig": "flutter_env.models.config",
    "FlutterModel": "flutter_env.models.base",
    "make_model": "flutter_env.models.base",
    "SimulationError": "flutter_env.errors",
    "AirfoilFlutterEnv": "flutter_env.envs.v0.env",
    "AirfoilFlutterVectorEnv": "flutter_env.envs.v0.vector",
    "SectionFlutterEnv": "flutter_env.envs.v1.env",
    "SectionFlutterVectorEnv": "flutter_env.envs.v1.vector",
}

__all__ = ["Airfoil", "GeometryError", "__version__", "clear_cache", "configure_threads", *_LAZY]

# thread defaults (flutter_env._threads): BLAS to one thread (or the user's variable) for
# this process and its workers, so results do not depend on where they are computed; torch
# to one intra-op thread when it is already imported (rl-zoo3 imports the env's package after
# torch): small policy networks beside the envs' own threads
_set_blas_default()
_apply_torch_default()


def __getattr__(name):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'flutter_env' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


# Gymnasium environments (Gymnasium >= 1.0 has no plugin entry points: register on
# import). The entry points are strings, so an env module loads only on make.
# Episode length: 400 control steps. gym.make_vec(id, num_envs=N,
# vectorization_mode="vector_entry_point") gives the batched vector env of the family.
#: the entry points of each family: (env, vector env)
ENTRY_POINTS = {
    "v0": ("flutter_env.envs.v0.env:AirfoilFlutterEnv", "flutter_env.envs.v0.vector:AirfoilFlutterVectorEnv"),
    "v1": ("flutter_env.envs.v1.env:SectionFlutterEnv", "flutter_env.envs.v1.vector:SectionFlutterVectorEnv"),
    "v2": ("flutter_env.envs.v2.env:EnvelopeFlutterEnv", "flutter_env.envs.v2.vector:EnvelopeFlutterVectorEnv"),
    "v2-flap": ("flutter_env.envs.v2.flap_env:FlapFlutterEnv", "flutter_env.envs.v2.flap_vector:FlapFlutterVectorEnv"),
}
for _id, _control, _family in (
    ("AirfoilFlutter-v0", "damping", "v0"),
    ("AirfoilFlutterForcing-v0", "forcing", "v0"),
    ("AirfoilFlutter-v1", "damping", "v1"),
    ("AirfoilFlutterForcing-v1", "forcing", "v1"),
    ("AirfoilFlutter-v2", "damping", "v2-flap"),
    ("AirfoilFlutterForcing-v2", "forcing", "v2"),
):
    if _id not in _registry:
        _register(
            id=_id,
            entry_point=ENTRY_POINTS[_family][0],
            vector_entry_point=ENTRY_POINTS[_family][1],
            kwargs={"control": _control},
            max_episode_steps=400,
        )
del _id, _control, _family
