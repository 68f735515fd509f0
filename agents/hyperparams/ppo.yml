# PPO hyperparameters for flutter-env, keyed by environment id.
#
# Keys other than n_timesteps, n_envs, vectorization, initial_action, env_kwargs,
# normalize, eval_freq, eval_episodes, policy and policy_kwargs go to
# stable_baselines3.PPO.
#
# - vectorization: "batched" trains on flutter-env's AirfoilFlutterVectorEnv
#   (16 airfoils in shared array operations: ~3x the env steps per second of 16
#   single envs on this machine, same trajectories); "dummy" on SB3's DummyVecEnv.
# - initial_action: the policy's mean action at the start of training (the bias
#   of its output layer), null for SB3's default (~0). For damping, a = 0 is a
#   half-strength damper that quenches the flutter whatever the state, so a
#   policy that starts there never sees the oscillating states in which one-sided
#   damping raises the mean lift (measured: no progress in 80k steps, with or
#   without gSDE); starting from a = -1 (no damping) it does.
# - log_std_init -1 (std 0.37): for forcing, std 1 spends ~6e-4 per step on the
#   control cost, more than the whole flutter loss, and PPO first learns to stop
#   pushing; for damping, std 0.37 around a = -1 keeps the mean damping low
#   enough for the flutter to grow.
# - 163,840 steps = 40 rollouts of 16 x 256 steps: 15-25 min on this 2-core
#   machine with two runs side by side (110-220 env steps/s each, depending on
#   how much CPU the host steals); the evaluation curves flatten after ~100k.
AirfoilFlutter-v0:
  n_timesteps: 163840
  n_envs: 16
  vectorization: batched
  initial_action: -1.0
  policy: MlpPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  normalize: {norm_obs: true, norm_reward: true}
  eval_freq: 32768
  eval_episodes: 4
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
  n_envs: 16
  vectorization: batched
  initial_action: null
  policy: MlpPolicy
  policy_kwargs: {net_arch: [64, 64], log_std_init: -1.0}
  normalize: {norm_obs: true, norm_reward: true}
  eval_freq: 32768
  eval_episodes: 4
  n_steps: 256
  batch_size: 512
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
