# PPO run of AirfoilFlutter-v0, seed 0 (see command.txt)
AirfoilFlutter-v0:
  n_timesteps: 30000
  n_envs: 8
  policy: MlpPolicy
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {}
  normalize: {norm_obs: true, norm_reward: true}
  eval_freq: 10000
  eval_episodes: 3
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
