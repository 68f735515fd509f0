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
for _id, _kwargs in (
    ("AirfoilFlutter-v0", {"control": "damping"}),
    ("AirfoilFlutterForcing-v0", {"control": "forcing"}),
):
    if _id not in _registry:
        _register(
            id=_id,
            entry_point="flutter_env.envs.airfoil_flutter:AirfoilFlutterEnv",
            vector_entry_point="flutter_env.envs.vector:AirfoilFlutterVectorEnv",
            kwargs=_kwargs,
            max_episode_steps=400,
        )
del _id, _kwargs
