# PPO run of AirfoilFlutter-v2, seed 0 (see command.txt); rl-zoo3's format
AirfoilFlutter-v2:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0
  env_kwargs: {}
  callback: null
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
