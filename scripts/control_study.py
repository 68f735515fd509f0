"""The control study on the v1 ids: every controller on the same starts, paired.

    python scripts/control_study.py [--episodes 20] [--out agents/results/v1] [--quick]
        [--policies-forcing SPEC ...] [--policies-damping SPEC ...] [--no-generalisation]

For each v1 id, each policy (uncontrolled, random, the best constant, feedback and
LQR of agents/results/v1/search.json, the PPO seeds and the SAC agent found under
runs/, or the specs given) runs ``--episodes`` episodes on seeds 0.. from the
attractor (the same starts for every policy; batched, agents.evaluate). Reported:
mean lift gain ± 95 % CI, the paired difference of every PPO seed against every
baseline (scipy.stats.ttest_rel's interval), the limit-cycle (pitch) amplitude over
the second half of each episode and its reduction against the uncontrolled one, the
actuator energy (∫ Σ|F·v| dt), training time and env steps from the run folders.

Generalisation (both ids): the uncontrolled, best-constant, LQR, PPO-seed-0 and SAC policies at
U/U_F = 0.9, 1.0, 1.1, 1.2, 1.3, 1.5 (start "perturbation": below U_F there is no
cycle to start on), 5 episodes each, with the reward's amplitude penalty w_A = 1
(the same trajectories give the penalty-free reward: the lift gain).

Writes results.json, results.md and figures (time histories and phase portraits of
uncontrolled, LQR and PPO from the same start; PPO learning curves) into ``--out``,
and each policy's episodes into ``--out``/episodes/ (a rerun reuses them).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

IDS = ("AirfoilFlutterForcing-v1", "AirfoilFlutter-v1")
#: laws evaluated besides the search's best: the pitch-proportional law that quenches the cycle
EXTRA = {"AirfoilFlutterForcing-v1": {"feedback:0,-0.5;0": "pitch feedback"}}
SPEEDS = (0.9, 1.0, 1.1, 1.2, 1.3, 1.5)


def _best(search: dict, env_id: str, prefix: str) -> str | None:
    rows = [r for r in search.get(env_id, []) if r["policy"].startswith(prefix)]
    if not rows:
        return None
    return max(rows, key=lambda r: r["mean_lift_gain"])["policy"]


def _trained(env_id: str, root: str = "runs/v1") -> dict:
    """PPO runs ``root``/<id>_seed<S>/ and rl-zoo3 SAC runs runs/zoo/sac/<id>_*/, with their cost."""
    out = {}
    for run in sorted(Path(root).glob(f"{env_id}_seed*")):
        if not (run / "model.zip").exists():
            continue
        summ = run / "summary.json"
        info = json.loads(summ.read_text()) if summ.exists() else {}
        out[f"ppo:{run}"] = {
            "label": f"PPO {run.name.split('_')[-1]}",
            "train_seconds": info.get("wall_time_s") or info.get("training_time_s"),
            "env_steps": info.get("total_timesteps") or info.get("timesteps"),
        }
    for run in sorted(Path("runs/zoo/sac").glob(f"{env_id}_*")):
        model = run / f"{env_id}.zip"
        if model.exists():
            seed = _zoo_seed(run / env_id / "args.yml")
            label = f"SAC seed {seed}" if seed is not None else f"SAC (zoo run {run.name.split('_')[-1]})"
            out[f"sac:{model}"] = {"label": label, **_zoo_cost(run)}
    return out


def _zoo_seed(args_yml: Path):
    """The seed an rl-zoo3 run recorded in its args.yml (None if absent)."""
    from agents.policies.learned import _zoo_yaml

    if not args_yml.exists():
        return None
    data = _zoo_yaml(args_yml.read_text()) or {}
    return data.get("seed") if isinstance(data, dict) else None


def _zoo_cost(run: Path) -> dict:
    """Training wall time and env steps of an rl-zoo3 run: its Monitor log's last row
    (``t``: seconds since the start, ``l``: episode lengths)."""
    log = run / "0.monitor.csv"
    if not log.exists():
        return {"train_seconds": None, "env_steps": None}
    rows = [r.split(",") for r in log.read_text().splitlines()[2:] if r.strip()]
    return {"train_seconds": float(rows[-1][2]), "env_steps": sum(int(r[1]) for r in rows)} if rows else {}


def _generalisation_cases(results: dict):
    """(id, U/U_F, policy) of the generalisation table: uncontrolled, the best constant,
    LQR, PPO seed 0 and the SAC agent of each id, at every speed of SPEEDS."""
    for env_id, rows in results["ids"].items():
        picks = ["uncontrolled"]
        picks += [s for s in rows if rows[s]["label"] in ("best constant", "LQR")]
        picks += [s for s in rows if s.startswith("ppo:")][:1]
        picks += [s for s in rows if s.startswith("sac:")][:1]
        for ur in SPEEDS:
            for spec in picks:
                yield env_id, ur, spec


def _cache_key(spec: str, episodes: int, kwargs: dict) -> dict:
    """What a policy's cached episodes depend on: the spec, the episodes and env options,
    the package version and, for a trained agent, its model file's content (a retrained
    run is evaluated again)."""
    import hashlib

    import flutter_env

    key = {"spec": spec, "episodes": episodes, "kwargs": kwargs, "version": flutter_env.__version__}
    kind, _, arg = spec.partition(":")
    if kind in ("ppo", "sac", "td3"):
        path = Path(arg)
        model = path / "model.zip" if path.is_dir() else path
        if model.exists():
            key["model_sha256"] = hashlib.sha256(model.read_bytes()).hexdigest()
    return key


def _summary(rec: list, base: dict | None) -> dict:
    from flutter_env.analysis import mean_ci95

    g = mean_ci95([r["mean_lift_gain"] for r in rec])
    amp = mean_ci95([np.degrees(r["lco_amplitude"]) for r in rec])
    out = {
        "mean_lift_gain": g.mean,
        "ci95": g.half_width,
        "pitch_amplitude_deg": amp.mean,
        "pitch_amplitude_ci95": amp.half_width,
        "actuator_energy": float(np.mean([r["actuator_energy"] for r in rec])),
        "terminated": int(sum(r["terminated"] for r in rec)),
        "gains": [r["mean_lift_gain"] for r in rec],
    }
    if base is not None:
        out["amplitude_reduction_pct"] = 100.0 * (1.0 - amp.mean / base["pitch_amplitude_deg"])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--out", default="agents/results/v1")
    ap.add_argument("--quick", action="store_true", help="3 episodes of 60 steps, no generalisation: a check")
    ap.add_argument("--no-generalisation", action="store_true")
    ap.add_argument(
        "--report-only",
        action="store_true",
        help="rewrite results.md from --out/results.json (labels and training costs re-read from runs/)",
    )
    args = ap.parse_args(argv)
    if args.report_only:
        path = Path(args.out) / "results.json"
        if not path.exists():
            ap.error(f"--report-only needs {path}")
        results = json.loads(path.read_text())
        for env_id, rows in results["ids"].items():
            for spec, meta in _trained(env_id).items():
                if spec in rows:
                    rows[spec].update(meta)
        for g in results.get("generalisation", {}).values():
            g["label"] = results["ids"][g["env_id"]][g["policy"]]["label"]
        path.write_text(json.dumps(results, indent=2) + "\n")
        (Path(args.out) / "results.md").write_text(_markdown(results))
        print(_markdown(results))
        return 0
    if args.episodes < 2:
        ap.error("--episodes must be >= 2 (the confidence intervals)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not os.access(out, os.W_OK):
        ap.error(f"--out {out} is not writable")

    from agents.evaluate import run_episodes_batched
    from flutter_env.analysis import paired_ci95

    episodes = 3 if args.quick else args.episodes
    kw = {"max_episode_steps": 60} if args.quick else {}
    search_path = out / "search.json"
    search = json.loads(search_path.read_text())["search"] if search_path.exists() else {}
    results: dict = {"episodes": episodes, "seeds": list(range(episodes)), "ids": {}}
    t_all = time.time()
    for env_id in IDS:
        policies = {"uncontrolled": {"label": "uncontrolled"}, "random": {"label": "random"}}
        for prefix, label in (("constant", "best constant"), ("feedback", "feedback"), ("lqr", "LQR")):
            spec = _best(search, env_id, prefix) or ("lqr" if prefix == "lqr" else None)
            if spec:
                policies[spec] = {"label": label}
        for spec, label in EXTRA.get(env_id, {}).items():
            policies.setdefault(spec, {"label": label})
        policies.update(_trained(env_id))
        rows = {}
        base = None
        cache = out / "episodes"
        cache.mkdir(exist_ok=True)
        for spec, meta in policies.items():
            t0 = time.time()
            # the episodes of a policy are kept (a rerun reuses them; delete the folder to redo)
            name = f"{env_id}__{spec.replace('/', '_').replace(':', '_').replace(';', '_').replace(',', '_')}.json"
            cached = cache / name
            key = _cache_key(spec, episodes, kw)
            if cached.exists() and json.loads(cached.read_text()).get("key") == key:
                rec = json.loads(cached.read_text())["records"]
            else:
                rec = run_episodes_batched(env_id, spec, list(range(episodes)), kw)
                cached.write_text(json.dumps({"key": key, "records": rec}) + "\n")
            row = _summary(rec, base)
            row.update(meta)
            row["eval_seconds"] = time.time() - t0
            rows[spec] = row
            if spec == "uncontrolled":
                base = row
            print(
                f"{env_id} {meta['label']:14s} {spec[:50]:50s} gain {row['mean_lift_gain']:+.4f} ± {row['ci95']:.4f}"
                f"  pitch amp {row['pitch_amplitude_deg']:.3f} deg  term {row['terminated']}",
                flush=True,
            )
        # paired differences of each learned agent against each baseline
        learned = [s for s in rows if s.startswith(("ppo:", "sac:"))]
        baselines = [s for s in rows if not s.startswith(("ppo:", "sac:"))]
        for s in learned:
            rows[s]["paired"] = {}
            for b in baselines:
                d = paired_ci95(rows[s]["gains"], rows[b]["gains"])
                rows[s]["paired"][b] = {"mean": d.mean, "ci95": d.half_width}
        results["ids"][env_id] = rows

    # the main table first: a failure in the generalisation below keeps it
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    if not (args.quick or args.no_generalisation):
        gen = {}
        for env_id, ur, spec in _generalisation_cases(results):
            rows = results["ids"][env_id]
            rec = run_episodes_batched(
                env_id,
                spec,
                list(range(5)),
                {"U_ratio": ur, "start": "perturbation", "amplitude_penalty": 1.0},
            )
            gen[f"{env_id}|{ur:g}|{spec}"] = {
                "env_id": env_id,
                "U_ratio": ur,
                "policy": spec,
                "label": rows[spec]["label"],
                "mean_lift_gain": float(np.mean([r["mean_lift_gain"] for r in rec])),
                "mean_reward_with_penalty": float(np.mean([r["mean_reward"] for r in rec])),
                "pitch_amplitude_deg": float(np.mean([np.degrees(r["lco_amplitude"]) for r in rec])),
                "terminated": int(sum(r["terminated"] for r in rec)),
            }
            g = gen[f"{env_id}|{ur:g}|{spec}"]
            print(
                f"{env_id} U/U_F {ur:g} {g['label']:14s} gain {g['mean_lift_gain']:+.4f} reward(w_A=1) "
                f"{g['mean_reward_with_penalty']:+.4f} amp {g['pitch_amplitude_deg']:.3f}",
                flush=True,
            )
        results["generalisation"] = gen
    results["wall_time_s"] = time.time() - t_all
    (out / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    (out / "results.md").write_text(_markdown(results))
    if not args.quick:
        _figures(out, results)
    print(_markdown(results))
    return 0


def _markdown(results: dict) -> str:
    lines = []
    for env_id, rows in results["ids"].items():
        lines += [
            f"**{env_id}** ({results['episodes']} episodes, seeds 0-{results['episodes'] - 1}, from the attractor)",
            "",
            "| policy | mean lift gain ΔC_L ± 95 % CI | pitch amplitude (deg) | reduction | actuator energy |"
            " training |",
            "|---|---|---|---|---|---|",
        ]
        for spec, r in rows.items():
            name = r["label"] if r["label"] == spec else f"{r['label']} (`{spec}`)"
            red = f"{r['amplitude_reduction_pct']:+.1f} %" if "amplitude_reduction_pct" in r else "—"
            tr = "—"
            if r.get("train_seconds"):
                tr = f"{r['train_seconds'] / 60:.1f} min, {r.get('env_steps') or '?'} steps"
            lines.append(
                f"| {name} | {r['mean_lift_gain']:+.4f} ± {r['ci95']:.4f} | {r['pitch_amplitude_deg']:.3f} | {red} |"
                f" {r['actuator_energy']:.3g} | {tr} |"
            )
        learned = {s: r for s, r in rows.items() if "paired" in r}
        if learned:
            lines += ["", "Paired differences of lift gain (learned − baseline, 95 % CI; * excludes zero):", ""]
            bases = list(next(iter(learned.values()))["paired"])
            lines.append("| agent | " + " | ".join(rows[b]["label"] for b in bases) + " |")
            lines.append("|---|" + "---|" * len(bases))
            for r in learned.values():
                cells = []
                for b in bases:
                    d = r["paired"][b]
                    star = " *" if abs(d["mean"]) > (d["ci95"] or 0) else ""
                    cells.append(f"{d['mean']:+.4f} ± {d['ci95']:.4f}{star}")
                lines.append(f"| {r['label']} | " + " | ".join(cells) + " |")
        lines.append("")
    gen_all = results.get("generalisation") or {}
    for env_id in dict.fromkeys(g["env_id"] for g in gen_all.values()):
        gen = {k: g for k, g in gen_all.items() if g["env_id"] == env_id}
        lines += [
            f"**Generalisation** ({env_id}, trained at U/U_F = 1.1; 5 episodes from the static"
            " equilibrium plus a pitch kick): mean lift gain / reward with the amplitude penalty w_A = 1 /"
            " pitch amplitude (deg, second half)",
            "",
        ]
        labels = list(dict.fromkeys(g["label"] for g in gen.values()))
        lines.append("| U/U_F | " + " | ".join(labels) + " |")
        lines.append("|---|" + "---|" * len(labels))
        for ur in SPEEDS:
            cells = []
            for lab in labels:
                g = next((g for g in gen.values() if g["U_ratio"] == ur and g["label"] == lab), None)
                cells.append(
                    "—"
                    if g is None
                    else f"{g['mean_lift_gain']:+.3f} / {g['mean_reward_with_penalty']:+.3f} / "
                    f"{g['pitch_amplitude_deg']:.2f}" + (f" ({g['terminated']}/5 ended)" if g["terminated"] else "")
                )
            lines.append(f"| {ur:g} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _figures(out: Path, results: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from agents.evaluate import run_episodes_batched

    env_id = "AirfoilFlutterForcing-v1"
    rows = results["ids"][env_id]
    picks = ["uncontrolled"] + [s for s in rows if rows[s]["label"] == "LQR"]
    picks += [s for s in rows if s.startswith("ppo:")][:1]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    fig2, ax2 = plt.subplots(figsize=(6, 5))
    for i, spec in enumerate(picks):
        rec = run_episodes_batched(env_id, spec, [0], {}, keep_history=True)[0]
        h = rec["history"]
        lab = rows[spec]["label"]
        pitch = np.degrees(np.asarray(h["displacement"], dtype=float))
        axes[0].plot(h["time"], pitch, color=f"C{i}", lw=0.9, label=lab)
        axes[1].plot(h["time"], h["lift"], color=f"C{i}", lw=0.9)
        axes[2].plot(h["time"], np.cumsum(h["lift_gain"]) / np.arange(1, len(h["lift_gain"]) + 1), color=f"C{i}")
        rate = np.gradient(pitch, h["time"])
        ax2.plot(pitch, rate, color=f"C{i}", lw=0.8, label=lab)
    axes[0].set_ylabel("pitch α (deg)")
    axes[1].set_ylabel("C_L (step mean)")
    axes[2].set_ylabel("running mean ΔC_L")
    axes[2].set_xlabel("time (b/U∞)")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{env_id}: the same start (seed 0)")
    fig.tight_layout()
    fig.savefig(out / "time_histories.png", dpi=110)
    ax2.set_xlabel("α (deg)")
    ax2.set_ylabel("dα/dt (deg per time unit)")
    ax2.set_title("phase portraits (seed 0)")
    ax2.legend(fontsize=8)
    fig2.tight_layout()
    fig2.savefig(out / "phase_portraits.png", dpi=110)
    plt.close(fig)
    plt.close(fig2)
    # learning curves (EvalCallback's evaluations.npz) of the PPO seeds
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, eid in zip(axes, IDS, strict=True):
        for run in sorted(Path("runs/v1").glob(f"{eid}_seed*")):
            f = run / "evaluations.npz"
            if f.exists():
                d = np.load(f)
                ax.plot(d["timesteps"], d["results"].mean(axis=1) / 400, "o-", label=run.name.split("_")[-1])
        ax.set_title(eid, fontsize=9)
        ax.set_xlabel("env steps")
        ax.set_ylabel("evaluation reward per step")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
