# rl-zoo3 SAC run AirfoilFlutterForcing-v2_1 (agents/hyperparams/sac.yml), shipped by scripts/ship_v2_agents.py
AirfoilFlutterForcing-v2: {algo: sac, run: AirfoilFlutterForcing-v2_1}
