"""The v2 control study: learned agents against the classical controllers on both v2 ids, paired.

    python scripts/v2_control_study.py [--episodes 100] [--out docs/v2_control_study] [--quick]
        [--no-generalisation] [--ids ID ...]

Every policy runs the v2 evaluation protocol (seeds 10000.., the same speeds, starts and
turbulence for every policy; batched, agents.evaluate): the classical baselines (uncontrolled,
random, the best constant of the design pages' tuning, and per id the scheduled designs:
`scheduled-lqr`, `trim-lqr`, `trim-lqg` on the forcing id; the on-off `semi-active` law and the
clipped-optimal `clipped-lqr` on the damping id) and the learned agents found under runs/ (PPO
runs runs/v2/<id>_seed<S>/, rl-zoo3 SAC runs runs/zoo/sac/<id>_*/). Reported per policy: the
mean reward per step ± 95 % CI, ΔC_L, the fatigue term, the pitch's RMS in the flutter band and
its cut against uncontrolled per U band, the actuator energy, terminations, training time and env
steps; the paired difference (scipy.stats.ttest_rel's interval) of every learned agent against
every classical one.

Generalisation (--no-generalisation skips it): every classical policy and each learned algorithm's
best seed on the protocol, on the first 20 protocol seeds at
U/U_F = 0.9 and 1.5 (beyond the envelope), with the turbulence at 0x, 2x and 3x its default
intensity, and with an actuator delay of one control step.

Writes results.json and figures into ``--out`` and the page docs/v2_control_study.md; each
policy's episodes are cached under runs/v2_study/ (a rerun reuses them).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from control_study import _trained  # noqa: E402

IDS = ("AirfoilFlutterForcing-v2", "AirfoilFlutter-v2")
CLASSICAL = {
    "AirfoilFlutterForcing-v2": {
        "uncontrolled": "uncontrolled",
        "random": "random",
        "constant:1": "best constant",
        "scheduled-lqr": "scheduled LQR",
        "trim-lqr": "trim + scheduled LQR",
        "trim-lqg": "trim + LQG",
    },
    "AirfoilFlutter-v2": {
        "uncontrolled": "uncontrolled",
        "random": "random",
        "constant:1": "best constant (damper held on)",
        "semi-active": "on-off semi-active",
        "clipped-lqr": "clipped-optimal LQR",
    },
}
BANDS = ((1.0, 1.1), (1.1, 1.2), (1.2, 1.3), (1.3, 1.4))
GENERALISATION = {
    "U/U_F 0.9": {"U_ratio": 0.9},
    "U/U_F 1.5": {"U_ratio": 1.5},
    "still air": {"gust": None},
    "turbulence 2x": {"turbulence_scale": 2.0},
    "turbulence 3x": {"turbulence_scale": 3.0},
    "action delay 1": {"action_delay": 1},
}
CACHE = ROOT / "runs" / "v2_study"
#: episodes per policy and case of the generalisation table (the protocol's first seeds)
GENERALISATION_EPISODES = 20


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def env_kwargs(env_id: str, case: dict) -> dict:
    """The env arguments of a generalisation case (the turbulence scaled from the id's default)."""
    kw = {k: v for k, v in case.items() if k != "turbulence_scale"}
    if "turbulence_scale" in case:
        import gymnasium as gym

        env = gym.make(env_id)
        sigma = float(env.unwrapped.gust_parameters["intensity"])
        env.close()
        kw["gust_options"] = {"intensity": case["turbulence_scale"] * sigma}
    return kw


def episodes(env_id: str, spec: str, seeds, kwargs: dict) -> list:
    """The episodes of a policy (cached on its spec, seeds, env arguments, the package's source and,
    for a trained agent, its model file)."""
    from agents.evaluate import run_episodes_batched
    from flutter_env._cache import source_digest

    key = {"id": env_id, "spec": spec, "seeds": list(seeds), "kwargs": kwargs, "source": source_digest()}
    kind, _, arg = spec.partition(":")
    if kind in ("ppo", "sac"):
        p = Path(arg)
        model = p / "model.zip" if p.is_dir() else p
        key["model"] = hashlib.sha256(model.read_bytes()).hexdigest()
    name = hashlib.sha256(json.dumps(key, sort_keys=True, default=str).encode()).hexdigest()[:20]
    path = CACHE / f"{name}.json"
    if path.exists():
        return json.loads(path.read_text())
    t = time.perf_counter()
    recs = run_episodes_batched(env_id, spec, list(seeds), kwargs, keep_history=True)
    log(f"  {env_id} {spec} {kwargs or ''}: {len(recs)} episodes in {time.perf_counter() - t:.0f} s")
    for r in recs:
        r["history"] = {k: np.asarray(v, dtype=float).tolist() for k, v in r["history"].items()}
    CACHE.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(recs))
    return recs


def flutter_band_rms(rec: dict, omega: float, dt: float) -> float:
    """The pitch's RMS in the flutter band (0.6-1.6 ω_F, a 4th-order Butterworth band-pass run
    forward and back) over the episode's second half, sampled every control step ``dt``."""
    from scipy.signal import butter, sosfiltfilt

    a = np.asarray(rec["history"]["displacement"], dtype=float)
    a = a[a.size // 2 :]
    if a.size < 16 or not np.all(np.isfinite(a)):
        return float("nan")
    nyq = np.pi / dt
    lo, hi = 0.6 * omega / nyq, min(1.6 * omega / nyq, 0.95)
    sos = butter(4, [lo, hi], btype="band", output="sos")
    return float(np.sqrt(np.mean(sosfiltfilt(sos, a - a.mean()) ** 2)))


def summarise(env_id: str, recs: list, base: list | None, ref) -> dict:
    from flutter_env.analysis import mean_ci95

    r = mean_ci95([x["mean_reward"] for x in recs])
    out = {
        "reward": r.mean,
        "reward_ci95": r.half_width,
        "lift_gain": float(np.mean([x["mean_lift_gain"] for x in recs])),
        "fatigue": float(np.mean([x["mean_fatigue"] for x in recs])),
        "pitch_amplitude_deg": float(np.degrees(np.nanmean([x["lco_amplitude"] for x in recs]))),
        "actuator_energy": float(np.mean([x["actuator_energy"] for x in recs])),
        "terminated": int(sum(x["terminated"] for x in recs)),
        "rewards": [x["mean_reward"] for x in recs],
    }
    dt = ref["dt"]
    rms = [flutter_band_rms(x, ref["omega"](x["U_ratio"]), dt) for x in recs]
    out["band_rms_deg"] = {}
    for lo, hi in BANDS:
        sel = [i for i, x in enumerate(recs) if lo <= x["U_ratio"] < hi or (hi == 1.4 and x["U_ratio"] == 1.4)]
        if not sel:
            continue
        k = f"{lo:g}-{hi:g}"
        entry = {
            "rms_deg": float(np.degrees(np.nanmean([rms[i] for i in sel]))),
            "reward": float(np.mean([recs[i]["mean_reward"] for i in sel])),
            "episodes": len(sel),
        }
        if base is not None:
            b = np.degrees(np.nanmean([base["rms"][i] for i in sel]))
            entry["cut_pct"] = 100.0 * (1.0 - entry["rms_deg"] / b)
        out["band_rms_deg"][k] = entry
    out["rms"] = rms
    return out


def reference(env_id: str) -> dict:
    """The id's control step and the uncontrolled cycle's frequency per speed (still air: the
    grid's reference), for the flutter band."""
    import gymnasium as gym

    env = gym.make(env_id)
    u = env.unwrapped
    dt = u.substeps * (u.config.dt if hasattr(u, "config") else 0.1)
    pts = [(p.U_ratio, p.frequency) for p in u.envelope_ref.points if p.cycle]
    env.close()
    s = np.array([x[0] for x in pts])
    w = np.array([x[1] for x in pts])
    return {"dt": dt, "omega": lambda U: float(np.interp(U, s, w))}


def still_amplitude(env_id: str) -> dict:
    """The uncontrolled cycle's amplitude without turbulence per band (the bands the ≥ 90 % cut is
    asked for: those of ≥ 2°), from the reference grid."""
    import gymnasium as gym

    env = gym.make(env_id)
    pts = env.unwrapped.envelope_ref.points
    env.close()
    out = {}
    for lo, hi in BANDS:
        amps = [np.degrees(p.amplitude_q[1]) for p in pts if lo <= p.U_ratio <= hi]
        out[f"{lo:g}-{hi:g}"] = float(np.mean(amps)) if amps else 0.0
    return out


def spillover(env_id: str, spec: str, seeds=(10000, 10001, 10002)) -> dict:
    """The v1 study's spillover, measured: the share of the action's power, and of the segment's
    first point's displacement, above 0.8 of the control loop's Nyquist frequency over the
    episode after its first 50 steps (a sampled loop that excites the segment's fast modes rings at
    Nyquist). Mean over ``seeds``."""
    import gymnasium as gym

    from agents.policies import make_policy

    act, seg = [], []
    for seed in seeds:
        env = gym.make(env_id)
        pol = make_policy(spec, env, seed=seed)
        obs, _ = env.reset(seed=seed)
        a, y = [], []
        for _ in range(400):
            u = pol(obs)
            obs, _, term, trunc, info = env.step(u)
            a.append(float(np.asarray(u).ravel()[0]))
            y.append(float(np.asarray(info["displacement"]).ravel()[0].imag))
            if term or trunc:
                break
        env.close()
        f = np.fft.rfftfreq(len(a) - 50)
        for series, out in ((a, act), (y, seg)):
            x = np.asarray(series[50:]) - np.mean(series[50:])
            P = np.abs(np.fft.rfft(x)) ** 2
            out.append(float(P[f > 0.4].sum() / max(P[1:].sum(), 1e-300)))
    return {"action": float(np.mean(act)), "segment": float(np.mean(seg)), "seeds": list(seeds)}


def generalised(rows: dict) -> list:
    """The policies of the generalisation table: every classical one and, per learned algorithm, its
    best seed on the protocol."""
    out = [s for s in rows if not s.startswith(("ppo:", "sac:"))]
    for algo in ("ppo:", "sac:"):
        seeds = [s for s in rows if s.startswith(algo)]
        if seeds:
            out.append(max(seeds, key=lambda s: rows[s]["reward"]))
    return out


def main(argv=None) -> int:
    from flutter_env.analysis import paired_ci95
    from flutter_env.envs.v2.config import EVALUATION_EPISODES, EVALUATION_SEED

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--episodes", type=int, default=EVALUATION_EPISODES)
    ap.add_argument("--out", default=str(ROOT / "docs" / "v2_control_study"))
    ap.add_argument("--quick", action="store_true", help="8 episodes, no generalisation (a smoke run)")
    ap.add_argument("--no-generalisation", action="store_true")
    ap.add_argument("--ids", nargs="+", default=list(IDS))
    ap.add_argument("--summary", action="store_true", help="print the README's compact tables from the results")
    ap.add_argument("--figures-only", action="store_true", help="redraw the figures and the page from results.json")
    args = ap.parse_args(argv)
    if args.figures_only:
        res = json.loads((Path(args.out) / "results.json").read_text())
        figures(Path(args.out), res)
        (ROOT / "docs" / "v2_control_study.md").write_text(page(res))
        return 0
    if args.summary:
        res = json.loads((Path(args.out) / "results.json").read_text())
        for env_id in res["ids"]:
            print(compact_table(res, env_id) + "\n")
        return 0
    n = 8 if args.quick else args.episodes
    seeds = range(EVALUATION_SEED, EVALUATION_SEED + n)
    t0 = time.perf_counter()
    os.chdir(ROOT)
    res = {"episodes": n, "seeds": [seeds[0], seeds[-1]], "ids": {}}
    for env_id in args.ids:
        log(f"{env_id}: the protocol's episodes")
        ref = reference(env_id)
        pols = dict(CLASSICAL[env_id])
        trained = _trained(env_id, root="runs/v2")
        for spec, info in trained.items():
            if spec.startswith("ppo:"):
                info["label"] = "PPO seed " + spec.rsplit("_seed", 1)[-1]
            pols[spec] = info["label"]
        recs = {spec: episodes(env_id, spec, seeds, {}) for spec in pols}
        base_rms = [flutter_band_rms(x, ref["omega"](x["U_ratio"]), ref["dt"]) for x in recs["uncontrolled"]]
        rows = {}
        for spec, label in pols.items():
            s = summarise(env_id, recs[spec], {"rms": base_rms} if spec != "uncontrolled" else None, ref)
            s["label"] = label
            if spec in trained:
                s["train_seconds"] = trained[spec].get("train_seconds")
                s["env_steps"] = trained[spec].get("env_steps")
            rows[spec] = s
        learned = [s for s in rows if s.startswith(("ppo:", "sac:"))]
        classical = [s for s in rows if s not in learned]
        paired = {}
        for a in learned:
            for b in classical:
                d = paired_ci95(rows[a]["rewards"], rows[b]["rewards"])
                paired[f"{a} - {b}"] = {"mean": d.mean, "ci95": d.half_width}
        gen = {}
        if not (args.no_generalisation or args.quick):
            gseeds = range(EVALUATION_SEED, EVALUATION_SEED + GENERALISATION_EPISODES)
            for case, kw in GENERALISATION.items():
                kwargs = env_kwargs(env_id, kw)
                gen[case] = {}
                for spec in generalised(rows):
                    g = episodes(env_id, spec, gseeds, kwargs)
                    r = np.array([x["mean_reward"] for x in g])
                    gen[case][spec] = {
                        "reward": float(r.mean()),
                        "fatigue": float(np.mean([x["mean_fatigue"] for x in g])),
                        "terminated": int(sum(x["terminated"] for x in g)),
                    }
        spill = {}
        if env_id == "AirfoilFlutterForcing-v2" and not args.quick:
            picks = [p for p in ("scheduled-lqr", "trim-lqr", "trim-lqg") if p in rows]
            if learned:
                picks.append(max(learned, key=lambda p: rows[p]["reward"]))
            spill = {p: spillover(env_id, p) for p in picks}
        for s in rows.values():
            s.pop("rms")
        res["ids"][env_id] = {
            "rows": rows,
            "paired": paired,
            "generalisation": gen,
            "spillover": spill,
            "still_air_amplitude_deg": still_amplitude(env_id),
        }
        log(f"{env_id}: done ({time.perf_counter() - t0:.0f} s)")
    res["wall_time_s"] = time.perf_counter() - t0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    name = "results_quick.json" if args.quick else "results.json"
    (out / name).write_text(json.dumps(res, indent=1, default=float))
    log(f"wrote {out / name}")
    if not args.quick:
        figures(out, res)
        (ROOT / "docs" / "v2_control_study.md").write_text(page(res))
        log("wrote docs/v2_control_study.md")
    return 0


def figures(out: Path, res: dict) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log('figures skipped: pip install "flutter-env[plot]"')
        return
    ids = list(res["ids"])
    fig, axes = plt.subplots(1, len(ids), figsize=(6 * len(ids), 3.8), squeeze=False)
    for ax, env_id in zip(axes[0], ids, strict=True):
        for i, s in enumerate(res["ids"][env_id]["rows"].values()):
            bands = s["band_rms_deg"]
            x = [float(b.split("-")[0]) + 0.05 for b in bands]
            ax.plot(x, [bands[b]["reward"] for b in bands], "o-", color=f"C{i % 10}", lw=1, ms=3, label=s["label"])
        ax.set_title(env_id, fontsize=9)
        ax.set_xlabel("U/U_F (band centre)")
        ax.set_ylabel("mean reward per step")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "reward_by_band.png", dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, len(ids), figsize=(6 * len(ids), 3.8), squeeze=False)
    for ax, env_id in zip(axes[0], ids, strict=True):
        for run in sorted(Path("runs/v2").glob(f"{env_id}_seed*")):
            f = run / "evaluations.npz"
            if f.exists():
                d = np.load(f)
                ax.plot(d["timesteps"], d["results"].mean(axis=1) / 400, "o-", ms=3, label=f"PPO {run.name[-5:]}")
        for run in sorted(Path("runs/zoo/sac").glob(f"{env_id}_*")):
            f = run / "evaluations.npz"
            if f.exists():
                d = np.load(f)
                name = f"SAC run {run.name.split('_')[-1]}"
                ax.plot(d["timesteps"], d["results"].mean(axis=1) / 400, "s--", ms=3, label=name)
        for spec, s in res["ids"][env_id]["rows"].items():
            if spec in ("trim-lqr", "semi-active", "constant:1"):
                ax.axhline(s["reward"], color="0.5", lw=0.8, ls=":")
                ax.text(0, s["reward"], s["label"], fontsize=6, va="bottom")
        ax.set_xscale("symlog", linthresh=1e4)
        ax.set_title(f"{env_id}: deterministic evaluations during training", fontsize=9)
        ax.set_xlabel("env steps")
        ax.set_ylabel("mean reward per step")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "learning_curves.png", dpi=110)
    plt.close(fig)
    time_histories(out, res)


def time_histories(out: Path, res: dict, seed: int = 10004) -> None:
    """Uncontrolled, trim + LQR, trim + LQG (forcing) or the on-off law (damping), and the best
    learned agent on the same start and turbulence: protocol seed ``seed`` (10004 flies at
    U/U_F = 1.336, the protocol's first seed above 1.3)."""
    import matplotlib.pyplot as plt

    from agents.evaluate import run_episodes_batched

    ids = list(res["ids"])
    fig, axes = plt.subplots(len(ids), 1, figsize=(10, 3.2 * len(ids)), squeeze=False)
    for ax, env_id in zip(axes[:, 0], ids, strict=True):
        rows = res["ids"][env_id]["rows"]
        learned = [s for s in rows if s.startswith(("ppo:", "sac:"))]
        classical = [s for s in rows if s not in learned and s != "uncontrolled"]
        picks = ["uncontrolled"] + [p for p in ("trim-lqr", "trim-lqg") if p in rows]
        best = max(classical, key=lambda s: rows[s]["reward"])
        if best not in picks:
            picks.append(best)
        if learned:
            picks.append(max(learned, key=lambda s: rows[s]["reward"]))
        for i, spec in enumerate(picks):
            rec = run_episodes_batched(env_id, spec, [seed], {}, keep_history=True)[0]
            h = rec["history"]
            ax.plot(h["time"], np.degrees(h["displacement"]), color=f"C{i}", lw=0.9, label=rows[spec]["label"])
        ax.set_title(f"{env_id}: seed {seed}, U/U_F = {rec['U_ratio']:.3f}, default turbulence", fontsize=9)
        ax.set_xlabel("time (b/U∞)")
        ax.set_ylabel("pitch α (deg)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "time_histories.png", dpi=110)
    plt.close(fig)


def compact_table(res: dict, env_id: str) -> str:
    """The README's table of one id: reward, its paired difference from the best classical policy,
    ΔC_L, fatigue, the smallest flutter-band cut over the bands, actuator energy, training cost."""
    rows = res["ids"][env_id]["rows"]
    paired = res["ids"][env_id]["paired"]
    classical = [s for s in rows if not s.startswith(("ppo:", "sac:"))]
    best = max(classical, key=lambda s: rows[s]["reward"])
    L = [
        f"| policy | reward ± 95 % CI | − {rows[best]['label']} (paired) | ΔC_L | fatigue | band RMS cut (worst band) "
        "| actuator energy | training |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for spec, s in rows.items():
        cuts = [b.get("cut_pct") for b in s["band_rms_deg"].values() if "cut_pct" in b]
        d = paired.get(f"{spec} - {best}")
        diff = f"{_f(d['mean'])} ± {d['ci95']:.4f}" if d else ("—" if spec == best else "")
        train = f"{s['train_seconds'] / 60:.0f} min" if s.get("train_seconds") else "—"
        L.append(
            f"| {s['label']} | {_f(s['reward'])} ± {s['reward_ci95']:.4f} | {diff} | {_f(s['lift_gain'])} | "
            f"{s['fatigue']:.3f} | {(f'{min(cuts):.0f} %') if cuts else '—'} | {s['actuator_energy']:.3g} | {train} |"
        )
    return "\n".join(L)


def _f(x, fmt="+.4f"):
    return "—" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, fmt)


def page(res: dict) -> str:
    L = []
    add = L.append
    add("# The v2 control study")
    add("")
    add(
        f"Written by `python scripts/v2_control_study.py` (do not edit by hand; {res['wall_time_s'] / 60:.0f} "
        f"minutes on this 2-core machine). The v2 protocol: {res['episodes']} episodes on seeds "
        f"{res['seeds'][0]}-{res['seeds'][1]}, the same speeds (uniform over U/U_F 1.0-1.4), starts and "
        "turbulence for every policy; mean reward per step ± 95 % CI; the pitch's RMS in the flutter band "
        "(0.6-1.6 ω_F, band-passed, the episode's second half) and its cut against uncontrolled per band; "
        "paired differences by seed (scipy.stats.ttest_rel)."
    )
    add("")
    for env_id, d in res["ids"].items():
        rows = d["rows"]
        add(f"## {env_id}")
        add("")
        bands = list(next(iter(rows.values()))["band_rms_deg"])
        add(
            "| policy | reward | ΔC_L | fatigue | pitch amplitude | "
            + " | ".join(f"band RMS cut {b}" for b in bands)
            + " | actuator energy | terminated | training |"
        )
        add("|---|---|---|---|---|" + "---|" * len(bands) + "---|---|---|")
        for spec, s in rows.items():
            cuts = " | ".join(
                _f(s["band_rms_deg"][b].get("cut_pct"), ".0f") + (" %" if "cut_pct" in s["band_rms_deg"][b] else "")
                for b in bands
            )
            train = (
                f"{s['train_seconds'] / 60:.0f} min, {s['env_steps']:,} steps"
                if s.get("train_seconds") and s.get("env_steps")
                else "—"
            )
            add(
                f"| {s['label']} (`{spec}`) | {_f(s['reward'])} ± {s['reward_ci95']:.4f} | {_f(s['lift_gain'])} | "
                f"{s['fatigue']:.3f} | {s['pitch_amplitude_deg']:.2f}° | {cuts} | {s['actuator_energy']:.3g} | "
                f"{s['terminated']} | {train} |"
            )
        add("")
        amps = d["still_air_amplitude_deg"]
        add(
            "Uncontrolled cycle without turbulence per band (the bands where a ≥ 90 % cut is asked: ≥ 2°): "
            + ", ".join(f"{b}: {a:.2f}°" for b, a in amps.items())
            + "."
        )
        add("")
        if d["paired"]:
            add("Paired differences, learned − classical (reward per step, 95 % CI):")
            add("")
            classical = [s for s in rows if not s.startswith(("ppo:", "sac:"))]
            learned = [s for s in rows if s.startswith(("ppo:", "sac:"))]
            add("| learned | " + " | ".join(rows[c]["label"] for c in classical) + " |")
            add("|---|" + "---|" * len(classical))
            for a in learned:
                cells = []
                for c in classical:
                    p = d["paired"][f"{a} - {c}"]
                    cells.append(f"{_f(p['mean'])} ± {p['ci95']:.4f}")
                add(f"| {rows[a]['label']} | " + " | ".join(cells) + " |")
            add("")
        if d.get("spillover"):
            add(
                "Spillover (the v1 study's Nyquist-frequency oscillation of the sampled loop): the share of the "
                "action's power and of the segment's displacement above 0.8 of the loop's Nyquist frequency "
                "(seeds 10000-10002, after the first 50 steps):"
            )
            add("")
            add("| policy | action | segment displacement |")
            add("|---|---|---|")
            for p, v in d["spillover"].items():
                add(f"| {rows[p]['label']} | {100 * v['action']:.2f} % | {100 * v['segment']:.2f} % |")
            add("")
        if d["generalisation"]:
            add(
                f"Generalisation ({GENERALISATION_EPISODES} episodes, seeds from the protocol's first; mean reward per "
                "step, terminations):"
            )
            add("")
            cases = list(d["generalisation"])
            add("| policy | " + " | ".join(cases) + " |")
            add("|---|" + "---|" * len(cases))
            for spec in d["generalisation"][cases[0]]:
                cells = []
                for c in cases:
                    g = d["generalisation"][c][spec]
                    cells.append(f"{_f(g['reward'])}" + (f" ({g['terminated']} ended)" if g["terminated"] else ""))
                add(f"| {rows[spec]['label']} | " + " | ".join(cells) + " |")
            add("")
    add("![reward by band](v2_control_study/reward_by_band.png)")
    add("")
    add("![learning curves](v2_control_study/learning_curves.png)")
    add("")
    add("![time histories](v2_control_study/time_histories.png)")
    add("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
