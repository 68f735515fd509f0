"""PPO training and evaluation for flutter-env (installed with the ``train`` extra).

``python -m agents.train`` trains stable-baselines3 PPO; ``python -m agents.evaluate``
evaluates any policy (uncontrolled, random, constant, feedback, ppo). Loading a
PPO model file unpickles Python code: load only files you trust.
"""
