# PPO hyperparameters for flutter-env, keyed by environment id, in rl-zoo3's
# format: usable as it is by
#
#   python -m rl_zoo3.train --algo ppo --env AirfoilFlutter-v0 --gym-packages flutter_env \
#       --conf-file agents/hyperparams/ppo.yml
#
# and by agents.train. n_timesteps, policy, n_envs, normalize (VecNormalize's
# arguments), policy_kwargs, env_kwargs and callback are rl-zoo3's keys; every
# other key goes to stable_baselines3.PPO. agents.train's own options (the
# batched vector env, the evaluation schedule) are in training.yml.
#
# - callback agents.callbacks.InitialAction: the policy's mean action at the
#   start of training (the bias of its output layer). For damping, a = 0 (SB3's
#   default start) is a half-strength damper that quenches the flutter whatever
#   the state, so a policy that starts there never sees the oscillating states
#   in which one-sided damping raises the mean lift (measured: no progress in
#   80k steps, with or without gSDE); starting from a = -1 (no damping) it does.
# - log_std_init -1 (std 0.37): for forcing, std 1 spends ~6e-4 per step on the
#   control cost, more than the whole flutter loss, and PPO first learns to stop
#   pushing; for damping, std 0.37 around a = -1 keeps the mean damping low
#   enough for the flutter to grow.
# - 163,840 steps = 40 rollouts of 16 x 256 steps: 15-25 min on this 2-core
#   machine with two runs side by side (110-220 env steps/s each, depending on
#   how much CPU the host steals); the evaluation curves flatten after ~100k.
AirfoilFlutter-v0:
  n_timesteps: 163840
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  callback:
    - agents.callbacks.InitialAction: {value: -1.0}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
AirfoilFlutterForcing-v0:
  n_timesteps: 163840
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
# v1 (the typical section with a morphing trailing edge, on the unsteady flow): the v0
# settings, with 65,536 steps = 16 rollouts of 16 x 256 (410 control steps per episode
# of 400: each rollout spans most of an episode of every env) so that an agent trains in
# about 5 minutes on this machine (the batched v1 env runs ~230 env steps/s at N = 16,
# docs/benchmarks.md); the evaluation curves (agents/results/v1/) show where it stands.
AirfoilFlutter-v1:
  n_timesteps: 65536
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  callback:
    - agents.callbacks.InitialAction: {value: -1.0}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
# Forcing v1: exploration starts at the best constant's side (a = +0.8; the constant
# a = +1 gains +0.157 and the static authority is +0.175, agents/results/v1/): from
# a = 0 a 65k-step run got only half of the constant's gain (+0.087).
AirfoilFlutterForcing-v1:
  n_timesteps: 65536
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  callback:
    - agents.callbacks.InitialAction: {value: 0.8}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
# v2 (the flight envelope in turbulence, the fatigue-priced reward; docs/v2_design.md): v1's
# forcing settings at 1,000,000 steps (the transpiration engine's budget, about 10-15 minutes
# here); exploration starts at trim-lqr's push (0.75, the tuning's best trim).
AirfoilFlutterForcing-v2:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  callback:
    - agents.callbacks.InitialAction: {value: 0.75}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
# v2 damping (the flap's hinge damper over the envelope; docs/v2_flap_design.md): the forcing
# id's settings; exploration starts at a = 0 (half the damper, between the best constant, a = 1,
# and the on-off law's two settings); std 0.37 as for forcing.
AirfoilFlutter-v2:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
