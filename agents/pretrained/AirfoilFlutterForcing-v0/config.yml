# PPO run of AirfoilFlutterForcing-v0, seed 0 (see command.txt)
AirfoilFlutterForcing-v0:
  n_timesteps: 163840
  n_envs: 16
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
  env_kwargs: {}
  normalize: {norm_obs: true, norm_reward: true}
  eval_freq: 32768
  eval_episodes: 4
  vectorization: batched
  initial_action: null
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
