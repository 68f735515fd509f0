"""Zero-control baseline of the flutter environments: uncontrolled episodes over
many seeds and a list of U∞, summarised as JSON (mean lift gain with a 95 %
confidence interval, limit-cycle amplitude and frequency, episode length) and
PNGs (time histories, phase portraits, amplitude against U∞).

Zero control is a = -1 for AirfoilFlutter-v0 (c = 0) and a = 0 for
AirfoilFlutterForcing-v0 (F = 0); both give the uncontrolled model.

    python scripts/evaluate_baseline.py --u-inf 0.5 1.0 1.5 --seeds 20 --out runs/baseline
    python scripts/evaluate_baseline.py --env AirfoilFlutter-v1 --u-ratio 1.05 1.1 1.2 --seeds 20 \
        --out docs/baseline_v1      # v1: the typical section (U/U_F instead of U∞)
    python scripts/evaluate_baseline.py --env AirfoilFlutterForcing-v2 --u-ratio 0.9 1.0 1.1 1.2 1.3 1.4 1.5 \
        --seeds 50 --out docs/baseline_v2   # v2: with the default turbulence and in still air
    python scripts/evaluate_baseline.py --u-inf 1.0 --seeds 2 --max-steps 20 --substeps 5   # a quick check
    python scripts/evaluate_baseline.py ... --scheduler tcp://host:8786   # the episodes on a Dask cluster

The episodes are independent and run in parallel (--workers local processes,
or a Dask cluster with --scheduler), with the same results as one by one.

The LCO amplitude and frequency come from the last `--tail` fraction of each
episode (default: the last half): amplitude is flutter_env.analysis.lco_amplitude
(half the peak-to-peak range of the displacement along its dominant direction,
also over the displacement bound D), frequency the inverse of the mean period
between upward crossings of its mean, growth the relative change of the
amplitude from the first to the second half of the tail (about 0 once the
oscillation is on the cycle). An episode that terminates
(a point left the displacement bound) has no LCO: its amplitude and frequency
are NaN, and the summary counts it under "terminated".
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from flutter_env.analysis import lco_amplitude, map_points, mean_ci95, principal_component
from flutter_env.analysis.parallel import scheduler_executor


@dataclass
class Episode:
    """One uncontrolled episode, sampled at every control step."""

    U_inf: float
    seed: int
    t: list = field(default_factory=list)
    displacement_normal: list = field(default_factory=list)  # (ξ - ξ*)·n_in of point 0
    displacement_x: list = field(default_factory=list)  # ξ - ξ* of point 0, x and y
    displacement_y: list = field(default_factory=list)
    velocity_normal: list = field(default_factory=list)
    phi: list = field(default_factory=list)
    lift_gain: list = field(default_factory=list)
    steps: int = 0
    terminated: bool = False
    termination_reason: str | None = None
    episode_mean_lift_gain: float = float("nan")
    wall_time: float = 0.0
    displacement_bound: float = float("nan")  # D of point 0


def zero_action(env_id: str, shape) -> np.ndarray:
    value = -1.0 if env_id.endswith("AirfoilFlutter-v0") else 0.0
    return np.full(shape, value, dtype=np.float32)


def run_episode(env_id: str, U_inf: float, seed: int, env_kwargs: dict, max_steps: int | None) -> Episode:
    import gymnasium as gym

    import flutter_env  # noqa: F401  (registers the ids)

    make_kwargs = dict(env_kwargs, U_inf=U_inf)
    if max_steps is not None:
        make_kwargs["max_episode_steps"] = max_steps
    env = gym.make(env_id, **make_kwargs)
    inner = env.unwrapped
    t0 = time.perf_counter()
    _, info = env.reset(seed=seed)
    n_in = inner.op.inward_normal[0]
    ep = Episode(U_inf=U_inf, seed=seed, displacement_bound=float(inner.op.displacement_bound[0]))

    def record(info):
        ep.t.append(info["time"])
        ep.displacement_normal.append(float((np.conj(n_in) * info["displacement"][0]).real))
        ep.displacement_x.append(float(info["displacement"][0].real))
        ep.displacement_y.append(float(info["displacement"][0].imag))
        ep.velocity_normal.append(float((np.conj(n_in) * info["velocity"][0]).real))
        ep.phi.append(float(info["phi"][0]))
        ep.lift_gain.append(info["lift_gain"])

    record(info)
    a = zero_action(env_id, env.action_space.shape)
    while True:
        _, _, terminated, truncated, info = env.step(a)
        ep.steps += 1
        record(info)
        if terminated or truncated:
            break
    ep.terminated = bool(terminated)
    ep.termination_reason = info.get("termination_reason")
    ep.episode_mean_lift_gain = float(info["episode_mean_lift_gain"])
    ep.wall_time = time.perf_counter() - t0
    env.close()
    return ep


def run_episode_task(job) -> Episode:
    """A work item of the sweep: one episode from its arguments (picklable)."""
    return run_episode(*job)


def lco_metrics(t, d, tail: float = 0.5) -> tuple[float, float, float]:
    """(amplitude, frequency, growth) of the displacement d(t) (complex) over its last ``tail`` fraction.

    Amplitude: :func:`flutter_env.analysis.lco_amplitude`; frequency: 1 / mean
    period between upward crossings of the mean of the displacement along its
    dominant direction (NaN with fewer than two crossings); growth: the
    relative change of the amplitude from the first to the second half of the
    tail (about 0 on a limit cycle, > 0 while the oscillation still grows).
    """
    t = np.asarray(t, dtype=float)
    d = np.asarray(d, dtype=complex)
    nan = float("nan")
    if t.size < 8:
        return nan, nan, nan
    n0 = int(t.size * (1 - tail))
    amplitude = lco_amplitude(d, tail)
    ts, dt_ = t[n0:], d[n0:]
    half = dt_.size // 2
    first, second = lco_amplitude(dt_[:half], 1.0), lco_amplitude(dt_[half:], 1.0)
    growth = second / first - 1.0 if first > 0 else nan
    xs = principal_component(d, tail)[n0:]
    y = xs - xs.mean()
    up = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if up.size < 2:
        return amplitude, nan, growth
    # linear interpolation of the crossing times
    tc = ts[up] - y[up] * (ts[up + 1] - ts[up]) / (y[up + 1] - y[up])
    return amplitude, float(1.0 / np.mean(np.diff(tc))), growth


def mean_ci(values) -> dict:
    """Mean and 95 % confidence half-width (flutter_env.analysis.mean_ci95) of the finite values, for JSON."""
    m = mean_ci95(values)
    return {
        "mean": m.mean if m.n else None,
        "ci95": m.half_width if m.n > 1 else None,
        "n": m.n,
    }


def summarise(episodes: list[Episode], tail: float) -> dict:
    by_u: dict[float, list[Episode]] = {}
    for ep in episodes:
        by_u.setdefault(ep.U_inf, []).append(ep)
    out = {}
    for U in sorted(by_u):
        eps = by_u[U]
        amps, freqs, growths = [], [], []
        for ep in eps:
            if ep.terminated:
                a = f = g = float("nan")
            else:
                a, f, g = lco_metrics(ep.t, np.array(ep.displacement_x) + 1j * np.array(ep.displacement_y), tail)
            amps.append(a)
            freqs.append(f)
            growths.append(g)
        out[f"{U:g}"] = {
            "U_inf": U,
            "episodes": len(eps),
            "terminated": int(sum(ep.terminated for ep in eps)),
            "termination_reasons": sorted({ep.termination_reason for ep in eps if ep.termination_reason}),
            "episode_mean_lift_gain": mean_ci([ep.episode_mean_lift_gain for ep in eps]),
            "displacement_bound": eps[0].displacement_bound,
            "lco_amplitude": mean_ci(amps),
            "lco_amplitude_over_bound": mean_ci(np.asarray(amps) / eps[0].displacement_bound),
            "lco_frequency": mean_ci(freqs),
            "lco_amplitude_growth": mean_ci(growths),
            "episode_length_steps": mean_ci([ep.steps for ep in eps]),
            "episode_length_time": mean_ci([ep.t[-1] for ep in eps]),
            "wall_time_per_episode_s": mean_ci([ep.wall_time for ep in eps]),
        }
    return out


def plot(episodes: list[Episode], summary: dict, out_dir: str, per_u: int = 3) -> list[str]:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print('plots skipped: pip install "flutter-env[plot]"', file=sys.stderr)
        return []
    us = sorted({ep.U_inf for ep in episodes})
    files = []

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for i, U in enumerate(us):
        eps = [ep for ep in episodes if ep.U_inf == U][:per_u]
        for j, ep in enumerate(eps):
            kw = dict(color=f"C{i}", lw=0.8, alpha=1.0 if j == 0 else 0.5, label=f"U∞ = {U:g}" if j == 0 else None)
            axes[0].plot(ep.t, ep.displacement_normal, **kw)
            axes[1].plot(ep.t, ep.phi, **kw)
            axes[2].plot(ep.t, ep.lift_gain, **kw)
    axes[0].set_ylabel("(ξ - ξ*)·n_in")
    axes[1].set_ylabel("φ(ξ, t)")
    axes[2].set_ylabel("(L̄ - L0)/|L0|")
    axes[2].set_xlabel("t")
    axes[0].legend(fontsize=8)
    fig.suptitle("uncontrolled episodes (first seeds)")
    fig.tight_layout()
    files.append(os.path.join(out_dir, "time_histories.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 5))
    for i, U in enumerate(us):
        ep = next(ep for ep in episodes if ep.U_inf == U)
        ax.plot(ep.displacement_normal, ep.velocity_normal, color=f"C{i}", lw=0.8, label=f"U∞ = {U:g}")
        ax.plot(ep.displacement_normal[0], ep.velocity_normal[0], "o", color=f"C{i}", ms=4)
    ax.set_xlabel("(ξ - ξ*)·n_in")
    ax.set_ylabel("v·n_in")
    ax.set_title("phase portraits (first seed; dot: start)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.append(os.path.join(out_dir, "phase_portrait.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    for key in ("lco_amplitude", "episode_mean_lift_gain"):
        ax = ax1 if key == "lco_amplitude" else ax2
        xs, ys, es = [], [], []
        for s in summary.values():
            m = s[key]
            if m["mean"] is not None:
                xs.append(s["U_inf"])
                ys.append(m["mean"])
                es.append(m["ci95"] or 0.0)
        ax.errorbar(xs, ys, yerr=es, fmt="o-", capsize=3)
    for s in summary.values():
        if s["terminated"]:
            ax1.annotate(
                f"{s['terminated']}/{s['episodes']}\nterminated",
                (s["U_inf"], 0.02),
                xycoords=("data", "axes fraction"),
                fontsize=7,
                ha="center",
                color="tab:red",
            )
    ax1.set_ylabel("LCO amplitude along n_in\n(non-terminated episodes)")
    ax2.set_ylabel("episode mean lift gain")
    ax2.set_xlabel("U∞")
    fig.suptitle("zero control: mean ± 95 % CI over seeds")
    fig.tight_layout()
    files.append(os.path.join(out_dir, "amplitude_vs_U.png"))
    fig.savefig(files[-1], dpi=110)
    plt.close(fig)
    return files


def write_summary(args, argv, t0, summary, env=None, **settings) -> None:
    """baseline.json: the env, its ``settings``, the seeds, the command, the wall time and the summary."""
    result = {
        "env": args.env if env is None else env,
        **settings,
        "seeds": args.seeds,
        "tail": args.tail,
        "command": " ".join([os.path.basename(sys.argv[0]), *(argv if argv is not None else sys.argv[1:])]),
        "wall_time_s": time.perf_counter() - t0,
        "summary": summary,
    }
    with open(os.path.join(args.out, "baseline.json"), "w") as f:
        json.dump(result, f, indent=2)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def run_v1(args, argv) -> int:
    """The v1 baseline: uncontrolled episodes (the segment on its structural damping) from
    the attractor at each U/U_F, batched per speed (agents.evaluate's batched path, the
    same trajectories as single envs); pitch amplitude, frequency and lift gain."""
    from agents.evaluate import run_episodes_batched

    t0 = time.perf_counter()
    summary, histories = {}, {}
    for ur in args.u_ratio:
        kw = {"U_ratio": ur}
        if args.start is not None:
            kw["start"] = args.start
        recs = run_episodes_batched(args.env, "uncontrolled", list(range(args.seeds)), kw, keep_history=True)
        amps, freqs, growths = [], [], []
        for r in recs:
            h = r["history"]
            if r["terminated"]:
                amps.append(float("nan"))
                freqs.append(float("nan"))
                growths.append(float("nan"))
                continue
            a, f, g = lco_metrics(h["time"], np.asarray(h["displacement"], dtype=complex), args.tail)
            amps.append(a)
            freqs.append(f)
            growths.append(g)
        summary[f"{ur:g}"] = {
            "U_ratio": ur,
            "episodes": len(recs),
            "terminated": int(sum(r["terminated"] for r in recs)),
            "episode_mean_lift_gain": mean_ci([r["mean_lift_gain"] for r in recs]),
            "pitch_amplitude_deg": mean_ci(np.degrees(amps)),
            "lco_frequency": mean_ci(freqs),
            "lco_amplitude_growth": mean_ci(growths),
        }
        histories[ur] = recs[0]["history"]
    write_summary(args, argv, t0, summary)
    try:
        plt = _pyplot()

        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
        for i, (ur, h) in enumerate(histories.items()):
            ax1.plot(h["time"], np.degrees(h["displacement"]), color=f"C{i}", lw=0.9, label=f"U/U_F = {ur:g}")
            ax2.plot(h["time"], h["lift"], color=f"C{i}", lw=0.9)
        ax1.set_ylabel("pitch α (deg)")
        ax2.set_ylabel("C_L (step mean)")
        ax2.set_xlabel("time (b/U∞)")
        ax1.legend(fontsize=8)
        fig.suptitle(f"{args.env}: uncontrolled episodes (seed 0)")
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "time_histories.png"), dpi=110)
        plt.close(fig)
    except ImportError:
        print('plots skipped: pip install "flutter-env[plot]"', file=sys.stderr)
    for ur, s in summary.items():
        g, a, f = s["episode_mean_lift_gain"], s["pitch_amplitude_deg"], s["lco_frequency"]
        print(
            f"U/U_F = {ur}: mean lift gain {g['mean']:+.4f} ± {g['ci95'] or 0:.1e}, pitch amplitude "
            f"{a['mean'] if a['mean'] is not None else float('nan'):.3f} deg, frequency "
            f"{f['mean'] if f['mean'] is not None else float('nan'):.5f}, terminated {s['terminated']}/{s['episodes']}"
        )
    print("wrote", os.path.join(args.out, "baseline.json"))
    return 0


def run_v2(args, argv) -> int:
    """The v2 baseline: uncontrolled episodes at each U/U_F (fixed), with the default turbulence
    and in still air, batched per speed; mean ΔC_L, the fatigue term, the pitch amplitude's
    distribution over episodes (half peak-to-peak over the tail), terminations."""
    from agents.evaluate import run_episodes_batched

    t0 = time.perf_counter()
    summary, histories = {}, {}
    for air, extra in (("turbulence", {}), ("still air", {"gust": None})):
        summary[air] = {}
        for ur in args.u_ratio:
            recs = run_episodes_batched(
                args.env, "uncontrolled", list(range(args.seeds)), {"U_ratio": ur, **extra}, keep_history=True
            )
            amps = []
            for r in recs:
                h = r["history"]
                pitch = np.asarray(h["displacement"], dtype=float)
                tail = pitch[int(len(pitch) * (1 - args.tail)) :]
                amps.append(0.5 * float(np.ptp(tail)) if not r["terminated"] else float("nan"))
            a = np.degrees(np.array(amps))
            fin = a[np.isfinite(a)]
            summary[air][f"{ur:g}"] = {
                "U_ratio": ur,
                "episodes": len(recs),
                "terminated": int(sum(r["terminated"] for r in recs)),
                "termination_reasons": sorted({r["termination_reason"] for r in recs if r["terminated"]}),
                "episode_mean_lift_gain": mean_ci([r["mean_lift_gain"] for r in recs]),
                "mean_fatigue": mean_ci([r["mean_fatigue"] for r in recs]),
                "mean_reward": mean_ci([r["mean_reward"] for r in recs]),
                "pitch_amplitude_deg": {
                    "p10": float(np.percentile(fin, 10)) if fin.size else None,
                    "median": float(np.median(fin)) if fin.size else None,
                    "p90": float(np.percentile(fin, 90)) if fin.size else None,
                    "values": [float(x) for x in a],
                },
            }
            histories[(air, ur)] = recs[0]["history"]
            s = summary[air][f"{ur:g}"]
            pa = {k: float("nan") if v is None else v for k, v in s["pitch_amplitude_deg"].items() if k != "values"}
            print(
                f"{air:>10s} U/U_F = {ur:g}: mean ΔC_L {s['episode_mean_lift_gain']['mean']:+.4f}, fatigue"
                f" {s['mean_fatigue']['mean']:.3f}, pitch amplitude p10/median/p90"
                f" {pa['p10']:.2f}/{pa['median']:.2f}/{pa['p90']:.2f} deg,"
                f" terminated {s['terminated']}/{s['episodes']}",
                flush=True,
            )
    write_summary(args, argv, t0, summary)
    try:
        plt = _pyplot()

        fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
        for ax, air in zip(axes, summary, strict=True):
            data = [
                [x for x in summary[air][f"{u:g}"]["pitch_amplitude_deg"]["values"] if np.isfinite(x)]
                for u in args.u_ratio
            ]
            ax.boxplot(data, whis=(10, 90))
            ax.set_xticks(range(1, len(args.u_ratio) + 1), [f"{u:g}" for u in args.u_ratio])
            ax.set_title(f"{args.env}, uncontrolled, {air}", fontsize=9)
            ax.set_xlabel("U/U_F")
        axes[0].set_ylabel(f"pitch amplitude over the last {args.tail:.0%} (deg)")
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "pitch_amplitude.png"), dpi=110)
        plt.close(fig)
        fig, ax = plt.subplots(figsize=(9, 4))
        for i, ur in enumerate(args.u_ratio):
            h = histories[("turbulence", ur)]
            ax.plot(h["time"], np.degrees(h["displacement"]), color=f"C{i}", lw=0.8, label=f"U/U_F = {ur:g}")
        ax.set_xlabel("time (b/U∞)")
        ax.set_ylabel("pitch α (deg)")
        ax.legend(fontsize=7, ncol=4)
        ax.set_title(f"{args.env}: uncontrolled episodes in turbulence (seed 0)", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "time_histories.png"), dpi=110)
        plt.close(fig)
    except ImportError:
        print('plots skipped: pip install "flutter-env[plot]"', file=sys.stderr)
    print("wrote", os.path.join(args.out, "baseline.json"))
    return 0


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--env", default="AirfoilFlutter-v0", help="registered id (default: %(default)s)")
    p.add_argument("--u-inf", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0], help="list of U∞ (v0)")
    p.add_argument("--u-ratio", type=float, nargs="+", default=[1.05, 1.1, 1.2], help="list of U/U_F (v1)")
    p.add_argument("--seeds", type=int, default=20, help="episodes per U∞ (seeds 0..N-1)")
    p.add_argument("--max-steps", type=int, default=None, help="episode length (default: the registered one)")
    p.add_argument("--substeps", type=int, default=None, help="leapfrog steps per control step")
    p.add_argument("--solver", default=None, help='"dense" or "fast" (default: FlutterConfig\'s)')
    p.add_argument("--start", default=None, help='"perturbation" or "attractor"')
    p.add_argument("--tail", type=float, default=0.5, help="fraction of each episode used for the LCO metrics")
    p.add_argument("--workers", type=int, default=None, help="local processes (default: the CPU count; 1: serial)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run the episodes on a Dask cluster")
    p.add_argument("--out", default="runs/baseline", help="output folder")
    args = p.parse_args(argv)
    if args.seeds < 1 or (args.workers is not None and args.workers < 1):
        p.error("--seeds and --workers must be >= 1")

    os.makedirs(args.out, exist_ok=True)
    if args.env.endswith("-v1"):
        return run_v1(args, argv)
    if args.env.endswith("-v2"):
        return run_v2(args, argv)
    env_id = args.env if ":" in args.env else f"flutter_env:{args.env}"
    env_kwargs = {}
    for key in ("substeps", "solver", "start"):
        if getattr(args, key) is not None:
            env_kwargs[key] = getattr(args, key)
    os.makedirs(args.out, exist_ok=True)
    jobs = [(env_id, U, seed, env_kwargs, args.max_steps) for U in args.u_inf for seed in range(args.seeds)]
    t0 = time.perf_counter()
    with scheduler_executor(args.scheduler, args.workers) as executor:
        episodes = map_points(run_episode_task, jobs, executor, workers=args.workers, desc="baseline episodes")
    summary = summarise(episodes, args.tail)
    write_summary(args, argv, t0, summary, env=env_id, env_kwargs=env_kwargs, max_episode_steps=args.max_steps)
    with open(os.path.join(args.out, "episodes.json"), "w") as f:
        json.dump([asdict(ep) for ep in episodes], f)
    files = plot(episodes, summary, args.out)
    for U, s in summary.items():
        g = s["episode_mean_lift_gain"]
        a = s["lco_amplitude"]
        print(
            f"U∞ = {U}: mean lift gain {g['mean']:.3e} ± {g['ci95'] or 0:.1e}, LCO amplitude"
            f" {a['mean'] if a['mean'] is not None else float('nan'):.3e}"
            f" ({s['lco_amplitude_over_bound']['mean'] or float('nan'):.3f} D), terminated"
            f" {s['terminated']}/{s['episodes']}"
        )
    print("wrote", os.path.join(args.out, "baseline.json"), *files)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
