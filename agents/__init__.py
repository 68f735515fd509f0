"""Training and evaluation of controllers for flutter-env (installed with the ``train`` extra).

``python -m agents.train`` trains stable-baselines3 PPO; ``python -m agents.evaluate``
evaluates any policy (:mod:`agents.policies`: uncontrolled, random, constant, feedback,
lqr, ppo, sac). Loading a PPO model file unpickles Python code: load only files you trust.
"""

from flutter_env import _moved

# old module paths of the agents (CHANGELOG.md)
_moved.register({"agents.section_policies": ("agents.policies.section", "agents.policies.lqr")})
