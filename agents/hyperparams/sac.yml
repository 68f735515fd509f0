# SAC (off-policy, stable-baselines3) for the v1 ids, in rl-zoo3's format:
#
#   python -m rl_zoo3.train --algo sac --env AirfoilFlutterForcing-v1 --gym-packages flutter_env \
#       --conf-file agents/hyperparams/sac.yml --seed 0 -f runs/zoo
#
# One env (rl-zoo3's DummyVecEnv), observations normalised (VecNormalize), a small
# network, 20,000 steps = 50 episodes: the comparison the control study asks for, at a
# budget of the same order of wall time as PPO's (each SAC step also takes a gradient step).
AirfoilFlutterForcing-v1:
  n_timesteps: 20000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: "dict(net_arch=[64, 64])"
  learning_starts: 1000
  buffer_size: 50000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
AirfoilFlutter-v1:
  n_timesteps: 20000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: "dict(net_arch=[64, 64])"
  learning_starts: 1000
  buffer_size: 50000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
# v2 (the flight envelope in turbulence, docs/v2_design.md, docs/v2_flap_design.md): the v1 settings
# at 100,000 steps (250 episodes; each step also a gradient step: about 10 minutes here), a replay
# buffer that holds them all.
AirfoilFlutterForcing-v2:
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: "dict(net_arch=[64, 64])"
  learning_starts: 4000
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
AirfoilFlutter-v2:
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs: "dict(net_arch=[64, 64])"
  learning_starts: 4000
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.01
  learning_rate: 0.0003
  train_freq: 1
  gradient_steps: 1
