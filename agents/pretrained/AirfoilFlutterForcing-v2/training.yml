# agents.train's options of the run of AirfoilFlutterForcing-v2, seed 2
AirfoilFlutterForcing-v2: {vectorization: batched, eval_freq: 65536, eval_episodes: 4}
