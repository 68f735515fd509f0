# agents.train's own options, keyed by environment id (rl-zoo3 does not read
# this file: it has its own --eval-freq and --eval-episodes, and vectorises with
# its --vec-env).
#
# - vectorization: "batched" trains on flutter-env's AirfoilFlutterVectorEnv
#   (16 airfoils in shared array operations: ~3x the env steps per second of 16
#   single envs on this machine, same trajectories); "dummy" on SB3's DummyVecEnv.
# - eval_freq, eval_episodes: the periodic deterministic evaluation (EvalCallback,
#   best_model.zip); checkpoints are saved every 2 evaluations.
AirfoilFlutter-v0:
  vectorization: batched
  eval_freq: 32768
  eval_episodes: 4
AirfoilFlutterForcing-v0:
  vectorization: batched
  eval_freq: 32768
  eval_episodes: 4
AirfoilFlutter-v1:
  vectorization: batched
  eval_freq: 16384
  eval_episodes: 2
AirfoilFlutterForcing-v1:
  vectorization: batched
  eval_freq: 16384
  eval_episodes: 2
AirfoilFlutterForcing-v2:
  vectorization: batched
  eval_freq: 65536
  eval_episodes: 4
AirfoilFlutter-v2:
  vectorization: batched
  eval_freq: 65536
  eval_episodes: 4
