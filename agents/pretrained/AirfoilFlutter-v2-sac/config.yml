# rl-zoo3 SAC run AirfoilFlutter-v2_1 (agents/hyperparams/sac.yml), shipped by scripts/ship_v2_agents.py
AirfoilFlutter-v2: {algo: sac, run: AirfoilFlutter-v2_1}
