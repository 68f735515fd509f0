# agents.train's options of the run of AirfoilFlutterForcing-v1, seed 0
AirfoilFlutterForcing-v1: {vectorization: batched, eval_freq: 16384, eval_episodes: 2}
