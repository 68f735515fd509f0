# agents.train's options of the run of AirfoilFlutter-v2, seed 0
AirfoilFlutter-v2: {vectorization: batched, eval_freq: 65536, eval_episodes: 4}
