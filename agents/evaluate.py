"""Evaluate a policy on a flutter-env environment.

    python -m agents.evaluate --env AirfoilFlutter-v0 --policy uncontrolled --episodes 20 --seed 0 \
        [--json out.json] [--plot out.png] [--workers N | --scheduler ADDRESS]

Prints, and writes as JSON, the mean lift gain per episode with a 95 %
confidence interval (Student t over episodes), the mean reward per step
(the lift gain less the forcing env's control cost and any termination
penalty: what PPO maximises), the limit-cycle amplitude,
the actuator energy and the episode lengths. Episodes start from random
states drawn by the env from seeds seed, seed+1, ...; they are independent
and run in parallel (local processes, or a Dask cluster with --scheduler),
with the same results as one after the other.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import gymnasium as gym
import numpy as np

from flutter_env.analysis import lco_amplitude, map_points, mean_ci95
from flutter_env.analysis.parallel import scheduler_executor

from .common import (
    check_env_id,
    check_writable,
    make_env,
    parse_env_kwargs,
    positive_int,
    seed_int,
)
from .errors import AgentError
from .policies import make_policy

__all__ = ["evaluate", "run_episode", "main"]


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
        disp.append(info["pitch"] if "pitch" in info else np.asarray(info["displacement"]))
        t = float(info.get("time", t_prev))
        p = np.asarray(info.get("actuator_power", 0.0), dtype=float)
        energy += float(np.sum(np.abs(p))) * (t - t_prev)
        t_prev = t
        power.append(float(np.sum(p)))
        times.append(t)
        lifts.append(float(info["lift"]))
        if terminated:
            reason = str(info.get("termination_reason", ""))
    return _record(seed, gains, rewards, disp, energy, times, lifts, info, terminated, reason, keep_history)


def _record(seed, gains, rewards, disp, energy, times, lifts, info, terminated, reason, keep_history) -> dict:
    """One episode's summary (both the single-env and the batched path)."""
    mean_gain = float(info.get("episode_mean_lift_gain", np.mean(gains)))
    rec = {
        "seed": int(seed),
        "mean_lift_gain": mean_gain,
        "mean_reward": float(np.mean(rewards)),
        "length": len(gains),
        "terminated": bool(terminated),
        "termination_reason": reason,
        # v0: the segment's displacement; v1: the section's pitch (rad)
        "lco_amplitude": lco_amplitude(np.array(disp)),
        "actuator_energy": energy,
    }
    # the v2 reward's terms (their episode means) and the episode's flight speed
    for key in ("fatigue", "effort"):
        if f"episode_mean_{key}" in info:
            rec[f"mean_{key}"] = float(info[f"episode_mean_{key}"])
    if "air_data" in info:
        rec["U_ratio"] = float(info["U_ratio"])
    if keep_history:
        rec["history"] = {"time": times, "lift_gain": gains, "lift": lifts, "displacement": np.array(disp)}
    return rec


def run_episodes_batched(env_id: str, policy_spec: str, seeds, env_kwargs=None, keep_history: bool = False) -> list:
    """The episodes of ``seeds`` as one batched vector env (v1 ids): env j reset with seeds[j],
    each with its own policy; the same trajectories as one env per episode
    (tests/test_section_env.py), in one compiled call per control step."""
    seeds = [int(x) for x in seeds]
    N = len(seeds)
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **(env_kwargs or {}))
    try:
        obs, _ = venv.reset(seed=seeds)
        policies = [make_policy(policy_spec, venv.envs[j], seed=seeds[j]) for j in range(N)]
        live = np.ones(N, dtype=bool)
        hist = [dict(g=[], r=[], d=[], t=[], L=[], e=0.0, tp=0.0, info=None, term=False, reason="") for _ in range(N)]
        while live.any():
            idle = np.zeros(venv.single_action_space.shape)
            acts = np.stack([policies[j](obs[j]) if live[j] else idle for j in range(N)])
            obs, rew, term, trunc, info = venv.step(acts.astype(np.float32))
            for j in np.flatnonzero(live):
                h = hist[j]
                one = {k: v[j] for k, v in info.items() if not k.startswith("_") and info.get("_" + k, np.ones(N))[j]}
                h["g"].append(float(one["lift_gain"]))
                h["r"].append(float(rew[j]))
                h["d"].append(float(one["pitch"]))
                t = float(one["time"])
                h["e"] += float(np.sum(np.abs(np.asarray(one["actuator_power"], dtype=float)))) * (t - h["tp"])
                h["tp"] = t
                h["t"].append(t)
                h["L"].append(float(one["lift"]))
                h["info"] = one
                if term[j] or trunc[j]:
                    live[j] = False
                    h["term"] = bool(term[j])
                    h["reason"] = str(one.get("termination_reason", "")) if term[j] else ""
        return [
            _record(
                seeds[j],
                h["g"],
                h["r"],
                h["d"],
                h["e"],
                h["t"],
                h["L"],
                h["info"],
                h["term"],
                h["reason"],
                keep_history,
            )  # fmt: skip
            for j, h in enumerate(hist)
        ]
    finally:
        venv.close()


def _episode(task) -> dict:
    """One episode from scratch (a work item: top level, picklable arguments):
    its own env and policy, so that it runs the same in any process."""
    env_id, policy_spec, seed, env_kwargs, keep_history = task
    env = make_env(env_id, env_kwargs)
    try:
        return run_episode(env, make_policy(policy_spec, env, seed=seed), seed, keep_history=keep_history)
    finally:
        env.close()


def protocol_defaults(env_id: str) -> tuple[int, int]:
    """(episodes, first seed) when the caller gives none: the v2 ids' evaluation protocol
    (flutter_env.envs.v2.config: 100 episodes on seeds 10000-10099), else 20 from seed 0."""
    if env_id.endswith("-v2"):
        from flutter_env.envs.v2.config import EVALUATION_EPISODES, EVALUATION_SEED

        return EVALUATION_EPISODES, EVALUATION_SEED
    return 20, 0


def evaluate(
    env_id: str,
    policy_spec: str,
    episodes: int | None = None,
    seed: int | None = None,
    env_kwargs=None,
    keep_history: bool = False,
    verbose: bool = True,
    executor=None,
    workers: int | None = None,
) -> dict:
    """Run ``episodes`` episodes of a policy (seeds seed, seed + 1, ...) and summarise them.

    The episodes are independent work items of
    :func:`~flutter_env.analysis.parallel.map_points`: ``executor`` (any
    ``concurrent.futures.Executor``, e.g. a Dask ``client.get_executor()``) or,
    by default, local processes (``workers`` of them; 1: in this process). Each
    episode makes its own env and policy (a ``random`` policy draws from a
    generator seeded by the episode's seed), so the results do not depend on
    where or in which order the episodes run. ``episodes`` and ``seed`` default to
    :func:`protocol_defaults` (on the v2 ids, their evaluation protocol).
    """
    check_env_id(env_id)
    default_episodes, default_seed = protocol_defaults(env_id)
    episodes = default_episodes if episodes is None else episodes
    seed = default_seed if seed is None else seed
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)):
        raise AgentError(f"episodes must be an integer >= 1, got {episodes!r}")
    episodes = int(episodes)
    if episodes < 1:
        raise AgentError(f"episodes must be >= 1, got {episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise AgentError(f"seed must be an integer >= 0, got {seed!r}")
    env_kwargs = dict(env_kwargs or {})
    # the env arguments and the policy are checked here, once, before any episode runs
    env = make_env(env_id, env_kwargs)
    try:
        make_policy(policy_spec, env, seed=seed)
    finally:
        env.close()
    tasks = [(env_id, policy_spec, int(seed) + i, env_kwargs, keep_history) for i in range(episodes)]
    t0 = time.perf_counter()
    if env_id.endswith(("-v1", "-v2")) and executor is None and workers in (None, 1):
        records = run_episodes_batched(env_id, policy_spec, [t[2] for t in tasks], env_kwargs, keep_history)
    else:
        desc = f"{policy_spec} episodes"
        records = map_points(_episode, tasks, executor, workers=workers, progress=verbose, desc=desc)
    wall = time.perf_counter() - t0
    if verbose:
        for i, rec in enumerate(records):
            print(
                f"  episode {i + 1:3d}/{episodes}: mean lift gain {rec['mean_lift_gain']:+.4e}"
                f"  length {rec['length']}  LCO amplitude {_amplitude_text(env_id, rec['lco_amplitude'])}",
                file=sys.stderr,
            )
    gains = mean_ci95([r["mean_lift_gain"] for r in records])
    rewards = mean_ci95([r["mean_reward"] for r in records])
    return {
        "env_id": env_id,
        "policy": policy_spec,
        "episodes": len(records),
        "seed": seed,
        "mean_lift_gain": gains.mean,
        "ci95": gains.half_width,
        "mean_reward": rewards.mean,
        "mean_reward_ci95": rewards.half_width,
        "lco_amplitude": float(np.mean([r["lco_amplitude"] for r in records])),
        **{
            f"mean_{key}": float(np.mean([r[f"mean_{key}"] for r in records]))
            for key in ("fatigue", "effort")
            if all(f"mean_{key}" in r for r in records)
        },
        "actuator_energy": float(np.mean([r["actuator_energy"] for r in records])),
        "episode_length": float(np.mean([r["length"] for r in records])),
        "wall_time_s": wall,
        "records": records,
    }


def _amplitude_text(env_id: str, amplitude: float) -> str:
    """The LCO amplitude with its unit: the section's pitch in degrees (v1, recorded in rad),
    the segment's displacement in the model's lengths (v0)."""
    if env_id.endswith("-v0"):
        return f"{amplitude:.4g} (segment displacement, model lengths)"
    return f"{np.degrees(amplitude):.3f} deg of pitch"


def _matplotlib():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise AgentError("--plot needs matplotlib: pip install 'flutter-env[plot]'") from None
    return plt


def _plot(result: dict, path: str) -> None:
    plt = _matplotlib()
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


def add_executor_arguments(ap: argparse.ArgumentParser) -> None:
    """--workers and --scheduler, the parallel options of every command line."""
    ap.add_argument(
        "--workers", type=positive_int, default=None, help="local processes (default: the CPU count; 1: serial)"
    )
    ap.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="run on a Dask cluster, e.g. tcp://host:8786 (needs the cluster extra)",
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="flutter-env-evaluate", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="AirfoilFlutter-v0", help="environment id (default: %(default)s)")
    ap.add_argument(
        "--policy",
        default="uncontrolled",
        help="uncontrolled | random | constant:<v> | feedback:<gains> | lqr[:q_h,q_alpha,r] (v1, v2)"
        " | trim-lqr[:trim,q_h,q_alpha,r] (v2) | semi-active[:w_h,w_alpha,w_beta,w_alpha_dot] (AirfoilFlutter-v2)"
        " | ppo:<path> | sac:<path> | td3:<path> (default: %(default)s)",
    )
    ap.add_argument(
        "--episodes", type=positive_int, default=None, help="default 20; on the v2 ids their protocol's 100"
    )
    ap.add_argument(
        "--seed",
        type=seed_int,
        default=None,
        help="seed of the first episode (>= 0; default 0, on the v2 ids their protocol's 10000)",
    )
    ap.add_argument("--json", help="write the results here")
    ap.add_argument("--plot", help="write a PNG of the first episodes here")
    ap.add_argument("--env-kwargs", default="{}", help="JSON dict of keyword arguments for gym.make")
    add_executor_arguments(ap)
    args = ap.parse_args(argv)
    try:
        kwargs = parse_env_kwargs(args.env_kwargs)
        # outputs are checked before the work, not after it
        if args.json:
            check_writable(args.json, "--json")
        if args.plot:
            check_writable(args.plot, "--plot")
            _matplotlib()
        with scheduler_executor(args.scheduler, args.workers) as executor:
            result = evaluate(
                args.env,
                args.policy,
                args.episodes,
                args.seed,
                kwargs,
                keep_history=bool(args.plot),
                executor=executor,
                workers=args.workers,
            )
    except (AgentError, ValueError, ImportError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(
        f"{result['env_id']}  policy {result['policy']}: mean lift gain {result['mean_lift_gain']:+.4e}"
        f" ± {result['ci95']:.2e} (95 % CI, {result['episodes']} episodes);"
        f" mean reward per step {result['mean_reward']:+.4e} ± {result['mean_reward_ci95']:.2e};"
        + (
            f" mean fatigue {result['mean_fatigue']:.4g}; mean effort {result['mean_effort']:.4g};"
            if "mean_fatigue" in result
            else ""
        )
        + f" LCO amplitude {_amplitude_text(result['env_id'], result['lco_amplitude'])};"
        f" actuator energy {result['actuator_energy']:.4g};"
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
