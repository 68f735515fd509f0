# PPO run of AirfoilFlutterForcing-v1, seed 0 (see command.txt); rl-zoo3's format
AirfoilFlutterForcing-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  n_envs: 16
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs:
    log_std_init: -1.0
    net_arch: [64, 64]
  env_kwargs: {fidelity: transpiration}
  callback:
  - agents.callbacks.InitialAction: {value: 0.8}
  batch_size: 512
  clip_range: 0.2
  ent_coef: 0.0
  gae_lambda: 0.95
  gamma: 0.99
  learning_rate: 0.0003
  n_epochs: 10
  n_steps: 256
