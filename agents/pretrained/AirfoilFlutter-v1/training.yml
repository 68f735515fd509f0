# agents.train's options of the run of AirfoilFlutter-v1, seed 0
AirfoilFlutter-v1: {vectorization: batched, eval_freq: 16384, eval_episodes: 2}
