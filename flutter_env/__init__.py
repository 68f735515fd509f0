"""flutter-env: the airfoil-segment flutter model of Zelenyy & Bunyakin (2017)
as a physics library and a Gymnasium environment for active flutter control."""

from gymnasium.envs.registration import register as _register
from gymnasium.envs.registration import registry as _registry

from .geometry import Airfoil, GeometryError

__version__ = "0.1.0"
__all__ = ["Airfoil", "GeometryError", "__version__"]

# Gymnasium environments (Gymnasium >= 1.0 has no plugin entry points: register
# on import). The entry point is a string, so the env module loads only on make.
# Episode length: 400 control steps (= flutter_env.envs.DEFAULT_MAX_EPISODE_STEPS).
# gym.make_vec(id, num_envs=N, vectorization_mode="vector_entry_point") gives the
# batched AirfoilFlutterVectorEnv (flutter_env/envs/vector.py).
_V0 = ("flutter_env.envs.airfoil_flutter:AirfoilFlutterEnv", "flutter_env.envs.vector:AirfoilFlutterVectorEnv")
# v1: the typical section with a morphing trailing-edge segment on the unsteady flow
# (flutter_env/envs/section_flutter.py): 400 control steps of 2 time units, ~11 cycle periods.
_V1 = (
    "flutter_env.envs.section_flutter:SectionFlutterEnv",
    "flutter_env.envs.section_flutter:SectionFlutterVectorEnv",
)
for _id, _control, (_entry, _vector) in (
    ("AirfoilFlutter-v0", "damping", _V0),
    ("AirfoilFlutterForcing-v0", "forcing", _V0),
    ("AirfoilFlutter-v1", "damping", _V1),
    ("AirfoilFlutterForcing-v1", "forcing", _V1),
):
    if _id not in _registry:
        _register(
            id=_id,
            entry_point=_entry,
            vector_entry_point=_vector,
            kwargs={"control": _control},
            max_episode_steps=400,
        )
del _id, _control, _entry, _vector, _V0, _V1
