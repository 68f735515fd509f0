"""Evaluate a policy on a flutter-env environment.

    python -m agents.evaluate --env AirfoilFlutter-v0 --policy uncontrolled --episodes 20 --seed 0 \
        [--json out.json] [--plot out.png]

Prints, and writes as JSON, the mean lift gain per episode with a 95 %
confidence interval (Student t over episodes), the mean reward per step
(the lift gain less the forcing env's control cost and any termination
penalty: what PPO maximises), the limit-cycle amplitude,
the actuator energy and the episode lengths. Episodes start from random
states drawn by the env from seeds seed, seed+1, ...
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import gymnasium as gym
import numpy as np

from .common import AgentError, check_env_id, make_policy

__all__ = ["evaluate", "run_episode", "mean_ci95", "main"]


def mean_ci95(values) -> tuple[float, float]:
    """Mean and the half-width of its 95 % confidence interval (Student t)."""
    from scipy import stats

    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return float("nan"), float("nan")
    if x.size == 1:
        return float(x[0]), float("inf")
    half = stats.t.ppf(0.975, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size)
    return float(x.mean()), float(half)


def lco_amplitude(displacement: np.ndarray) -> float:
    """Half the peak-to-peak range of the displacement along its principal
    direction over the second half of the episode (0 for a point at rest)."""
    d = np.asarray(displacement)
    if d.ndim == 1:
        d = d[:, None]
    d = d[d.shape[0] // 2 :]
    if d.shape[0] < 2:
        return 0.0
    amps = []
    for j in range(d.shape[1]):
        xy = np.column_stack([d[:, j].real, d[:, j].imag])
        xy = xy - xy.mean(axis=0)
        _, _, vt = np.linalg.svd(xy, full_matrices=False)
        s = xy @ vt[0]
        amps.append(0.5 * float(s.max() - s.min()))
    return float(max(amps))


def run_episode(env: gym.Env, policy, seed: int, keep_history: bool = False) -> dict:
    obs, info = env.reset(seed=seed)
    gains, disp, power, times, lifts, rewards = [], [], [], [], [], []
    t_prev = float(info.get("time", 0.0))
    energy = 0.0
    terminated = truncated = False
    reason = ""
    while not (terminated or truncated):
        action = policy(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        gains.append(float(info["lift_gain"]))
        rewards.append(float(reward))
        disp.append(np.asarray(info["displacement"]))
        t = float(info.get("time", t_prev))
        p = np.asarray(info.get("actuator_power", 0.0), dtype=float)
        energy += float(np.sum(np.abs(p))) * (t - t_prev)
        t_prev = t
        power.append(float(np.sum(p)))
        times.append(t)
        lifts.append(float(info["lift"]))
        if terminated:
            reason = str(info.get("termination_reason", ""))
    mean_gain = float(info.get("episode_mean_lift_gain", np.mean(gains)))
    rec = {
        "seed": int(seed),
        "mean_lift_gain": mean_gain,
        "mean_reward": float(np.mean(rewards)),
        "length": len(gains),
        "terminated": bool(terminated),
        "termination_reason": reason,
        "lco_amplitude": lco_amplitude(np.array(disp)),
        "actuator_energy": energy,
    }
    if keep_history:
        rec["history"] = {"time": times, "lift_gain": gains, "lift": lifts, "displacement": np.array(disp)}
    return rec


def evaluate(
    env_id: str,
    policy_spec: str,
    episodes: int = 20,
    seed: int = 0,
    env_kwargs=None,
    keep_history: bool = False,
    verbose: bool = True,
) -> dict:
    """Run ``episodes`` episodes of a policy and summarise them."""
    check_env_id(env_id)
    if int(episodes) < 1:
        raise AgentError(f"episodes must be >= 1, got {episodes!r}")
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        policy = make_policy(policy_spec, env, seed=seed)
        records = []
        t0 = time.perf_counter()
        for i in range(int(episodes)):
            rec = run_episode(env, policy, seed + i, keep_history=keep_history)
            records.append(rec)
            if verbose:
                print(
                    f"  episode {i + 1:3d}/{episodes}: mean lift gain {rec['mean_lift_gain']:+.4e}"
                    f"  length {rec['length']}  LCO amplitude {rec['lco_amplitude']:.3g}",
                    file=sys.stderr,
                    flush=True,
                )
    finally:
        env.close()
    gains = [r["mean_lift_gain"] for r in records]
    mean, ci = mean_ci95(gains)
    mean_r, ci_r = mean_ci95([r["mean_reward"] for r in records])
    return {
        "env_id": env_id,
        "policy": policy_spec,
        "episodes": len(records),
        "seed": seed,
        "mean_lift_gain": mean,
        "ci95": ci,
        "mean_reward": mean_r,
        "mean_reward_ci95": ci_r,
        "lco_amplitude": float(np.mean([r["lco_amplitude"] for r in records])),
        "actuator_energy": float(np.mean([r["actuator_energy"] for r in records])),
        "episode_length": float(np.mean([r["length"] for r in records])),
        "wall_time_s": time.perf_counter() - t0,
        "records": records,
    }


def _plot(result: dict, path: str) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise AgentError("--plot needs matplotlib: pip install 'flutter-env[plot]'") from None
    recs = [r for r in result["records"] if "history" in r]
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for r in recs[:5]:
        h = r["history"]
        axes[0].plot(h["time"], h["lift_gain"], lw=0.8, label=f"seed {r['seed']}")
        d = np.asarray(h["displacement"])
        axes[1].plot(h["time"], np.abs(d).max(axis=1) if d.ndim > 1 else np.abs(d), lw=0.8)
    axes[0].set_ylabel("lift gain (L̄ − L₀)/|L₀|")
    axes[1].set_ylabel("|ξ − ξ*|")
    axes[1].set_xlabel("time (chord/U units of the paper)")
    axes[0].set_title(
        f"{result['env_id']}, policy {result['policy']}\nmean lift gain "
        f"{result['mean_lift_gain']:+.4g} ± {result['ci95']:.2g} (95 % CI, {result['episodes']} episodes)",
        fontsize=10,
    )
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _jsonable(result: dict) -> dict:
    out = dict(result)
    out["records"] = [{k: v for k, v in r.items() if k != "history"} for r in result["records"]]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="flutter-env-evaluate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="AirfoilFlutter-v0", help="environment id")
    ap.add_argument(
        "--policy", default="uncontrolled", help="uncontrolled | random | constant:<v> | feedback:<gains> | ppo:<path>"
    )
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--plot", help="write a PNG of the first episodes here")
    ap.add_argument("--env-kwargs", default="{}", help="JSON dict of keyword arguments for gym.make")
    args = ap.parse_args(argv)
    try:
        kwargs = json.loads(args.env_kwargs)
        if not isinstance(kwargs, dict):
            raise AgentError(f"--env-kwargs must be a JSON object, got {args.env_kwargs!r}")
        result = evaluate(args.env, args.policy, args.episodes, args.seed, kwargs, keep_history=bool(args.plot))
    except (AgentError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(
        f"{result['env_id']}  policy {result['policy']}: mean lift gain {result['mean_lift_gain']:+.4e}"
        f" ± {result['ci95']:.2e} (95 % CI, {result['episodes']} episodes);"
        f" mean reward per step {result['mean_reward']:+.4e} ± {result['mean_reward_ci95']:.2e};"
        f" LCO amplitude {result['lco_amplitude']:.4g}; actuator energy {result['actuator_energy']:.4g};"
        f" mean length {result['episode_length']:.1f} steps"
    )
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(_jsonable(result), fh, indent=2)
        print(f"wrote {args.json}")
    if args.plot:
        _plot(result, args.plot)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
