"""The design measurements of ``AirfoilFlutterForcing-v2``, written to docs/v2_design.md (and
.json): the uncontrolled cycle over the envelope, the turbulence intensity, the fatigue weight,
the observation box, the best constant and trim searched on tuning seeds, and the
discrimination table on the evaluation protocol's seeds with the fatigue weight at ±50 %.

    python scripts/v2_design.py                      # everything (about 20 minutes on 2 cores)
    python scripts/v2_design.py --quick              # a smoke run: few seeds (not for the docs)

Seeds: tuning 1000-1049 (the best constant, the trim), evaluation 10000-10099 (the protocol of
docs/v2_design.md: flutter_env.envs.v2.config.EVALUATION_SEED, EVALUATION_EPISODES), the
sweeps 0-49. Every policy sees the same starts, speeds and turbulence on the same seed (paired).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import gymnasium as gym  # noqa: E402

import flutter_env  # noqa: E402, F401
from agents.evaluate import run_episodes_batched  # noqa: E402
from agents.policies import make_policy  # noqa: E402
from flutter_env.analysis import mean_ci95  # noqa: E402
from flutter_env.envs.v2.config import (  # noqa: E402
    DEFAULT_FATIGUE_WEIGHT,
    EVALUATION_EPISODES,
    EVALUATION_SEED,
    SPEED_GRID,
)

ENV = "AirfoilFlutterForcing-v2"
TUNING_SEED = 1000


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def episodes(policy, seeds, env_id=ENV, **kw):
    t = time.perf_counter()
    recs = run_episodes_batched(env_id, policy, list(seeds), kw)
    log(f"  {policy:>16s} {kw}: {len(recs)} episodes in {time.perf_counter() - t:.0f} s")
    return recs


def summary(recs, w_f=None):
    """Mean reward (per step, pooled), its terms, amplitude and terminations; ``w_f`` re-weights the
    fatigue term (exact for episodes that do not terminate: the reward is linear in the weight)."""
    r = np.array([x["mean_reward"] for x in recs])
    fat = np.array([x["mean_fatigue"] for x in recs])
    if w_f is not None:
        r = r + (DEFAULT_FATIGUE_WEIGHT - w_f) * fat
    ci = mean_ci95(r)
    return {
        "reward": ci.mean,
        "reward_ci95": ci.half_width,
        "lift_gain": float(np.mean([x["mean_lift_gain"] for x in recs])),
        "fatigue": float(fat.mean()),
        "effort": float(np.mean([x["mean_effort"] for x in recs])),
        "pitch_amplitude_deg": float(np.degrees(np.mean([x["lco_amplitude"] for x in recs]))),
        "terminated": int(sum(x["terminated"] for x in recs)),
        "episodes": len(recs),
        "_rewards": r.tolist(),
    }


def paired(a, b):
    """Paired difference a - b of per-episode rewards: mean and 95 % half width (Student t)."""
    d = np.asarray(a["_rewards"]) - np.asarray(b["_rewards"])
    ci = mean_ci95(d)
    return {"mean": ci.mean, "ci95": ci.half_width}


def per_band(recs: dict) -> dict:
    """Each policy's summary per speed band of the envelope (1.0-1.1, ..., 1.3-1.4, the top
    band closed), at the default weights."""
    out = {}
    for name, r in recs.items():
        out[name] = {}
        for lo, hi in ((1.0, 1.1), (1.1, 1.2), (1.2, 1.3), (1.3, 1.4)):
            sel = [x for x in r if lo <= x["U_ratio"] < hi or (hi == 1.4 and x["U_ratio"] == 1.4)]
            if sel:
                s = summary(sel)
                out[name][f"{lo:g}-{hi:g}"] = {
                    k: s[k] for k in ("reward", "lift_gain", "fatigue", "pitch_amplitude_deg")
                } | {"episodes": len(sel)}
    return out


def cycle_table():
    env = gym.make(ENV)
    ref = env.unwrapped.envelope_ref
    rows = []
    for p in ref.points:
        rows.append(
            {
                "U_ratio": p.U_ratio,
                "cycle": p.cycle,
                "pitch_amplitude_deg": float(np.degrees(p.amplitude_q[1])),
                "plunge_amplitude": float(p.amplitude_q[0]),
                "frequency": p.frequency,
                "lift_eq": p.lift_eq,
                "alpha_eq_deg": float(np.degrees(p.q_eq[1])),
                "h_eq": float(p.q_eq[0]),
            }
        )
    env.close()
    return rows


def box_check(seeds, speeds):
    """The largest |observation| per policy over the speeds (fixed U_ratio, turbulence on), and the
    episodes that ended on observation_limit."""
    out = {}
    for policy in ("uncontrolled", "constant:1", "constant:-1", "lqr", "trim-lqr:0.75,1,1,1"):
        worst, ends, where = 0.0, 0, None
        for u in speeds:
            venv = gym.make_vec(ENV, num_envs=len(seeds), vectorization_mode="vector_entry_point", U_ratio=u)
            obs, _ = venv.reset(seed=list(seeds))
            pols = [make_policy(policy, venv.envs[j], seed=s) for j, s in enumerate(seeds)]
            live = np.ones(len(seeds), dtype=bool)
            while live.any():
                acts = np.stack([pols[j](obs[j]) if live[j] else np.zeros(1, np.float32) for j in range(len(seeds))])
                obs, _, term, trunc, info = venv.step(acts)
                m = np.abs(obs[live]).max()
                if m > worst:
                    worst, where = float(m), u
                for j in np.flatnonzero(live & term):
                    if info["termination_reason"][j] == "observation_limit":
                        ends += 1
                live &= ~(term | trunc)
            venv.close()
        out[policy] = {"max_abs_observation": worst, "at_U_ratio": where, "observation_limit_ends": ends}
        log(f"  box {policy}: max |obs| {worst:.2f} (U/U_F {where}), observation_limit ends {ends}")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few seeds (a smoke run, not for the docs)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "v2_design"))
    ap.add_argument("--page-only", action="store_true", help="rewrite docs/v2_design.md from the recorded JSON")
    args = ap.parse_args(argv)
    if args.page_only:
        with open(os.path.join(args.out, "design.json")) as fh:
            write_page(json.load(fh), os.path.join(ROOT, "docs", "v2_design.md"))
        return 0
    n_sweep = 6 if args.quick else 50
    n_tune = 6 if args.quick else 50
    n_eval = 8 if args.quick else EVALUATION_EPISODES
    n_box = 2 if args.quick else 5
    t0 = time.perf_counter()
    res = {"quick": args.quick}

    log("1. the uncontrolled cycle over the envelope (the reference grid, still air)")
    res["cycles"] = cycle_table()

    log("2. the fatigue weight: the full push's lift gain and the uncontrolled fatigue at U/U_F = 1.1, still air")
    still = {"U_ratio": 1.1, "gust": None}
    push = summary(episodes("constant:1", range(n_sweep // 5 or 1), **still))
    unc = summary(episodes("uncontrolled", range(n_sweep // 5 or 1), **still))
    res["sizing"] = {"push": push, "uncontrolled": unc}

    log("3. turbulence: the p90 pitch amplitude at U/U_F = 1.1 and the pitch-limit ends over the envelope")
    sweep = []
    for sigma in (0.0, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08):
        kw = {"U_ratio": 1.1, "gust": None} if sigma == 0 else {"U_ratio": 1.1, "gust_options": {"intensity": sigma}}
        at11 = episodes("uncontrolled", range(n_sweep), **kw)
        amps = np.degrees([r["lco_amplitude"] for r in at11])
        row = {"intensity": sigma, "p90_pitch_amplitude_deg": float(np.percentile(amps, 90))}
        if sigma > 0:
            env_kw = {"gust_options": {"intensity": sigma}}
            over = episodes("uncontrolled", range(n_sweep), **env_kw)
            row["pitch_limit_ends"] = int(sum(r["termination_reason"] == "pitch_limit" for r in over))
            row["episodes"] = len(over)
        sweep.append(row)
    p90_still = sweep[0]["p90_pitch_amplitude_deg"]
    for row in sweep:
        row["p90_ratio"] = row["p90_pitch_amplitude_deg"] / p90_still
    res["turbulence"] = sweep

    log("4. the observation box: uncontrolled, held pushes, lqr and trim-lqr at U/U_F 0.9-1.5 in turbulence")
    res["box"] = box_check(list(range(n_box)), (0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5))
    res["box_seeds"] = n_box

    log("5. tuning seeds: the best constant action and trim-lqr's trim and weights")
    tune = range(TUNING_SEED, TUNING_SEED + n_tune)
    consts = {}
    for a in (0.0, 0.25, 0.5, 0.75, 1.0):
        consts[a] = summary(episodes(f"constant:{a:g}", tune))
    best_a = max(consts, key=lambda a: consts[a]["reward"])
    trims = {}
    for tr in (0.5, 0.75, 1.0):
        for q_h, q_a, r in ((1, 1, 1), (0.1, 1, 0.1), (0, 1, 0.1), (0, 1, 0.03)):
            spec = f"{tr:g},{q_h:g},{q_a:g},{r:g}"
            trims[spec] = summary(episodes(f"trim-lqr:{spec}", tune))
    best_trim = max(trims, key=lambda t: trims[t]["reward"])
    res["tuning"] = {
        "seeds": [TUNING_SEED, TUNING_SEED + n_tune - 1],
        "constants": {f"{a:g}": _public(s) for a, s in consts.items()},
        "best_constant": best_a,
        "trims": {t: _public(s) for t, s in trims.items()},
        "best_trim": best_trim,
    }

    log("6. the discrimination table on the evaluation seeds")
    ev = range(EVALUATION_SEED, EVALUATION_SEED + n_eval)
    specs = {
        "U (uncontrolled)": "uncontrolled",
        f"X (constant:{best_a:g})": f"constant:{best_a:g}",
        "lqr (nominal design)": "lqr",
        "B (trim-lqr)": f"trim-lqr:{best_trim}",
    }
    recs = {name: episodes(spec, ev) for name, spec in specs.items()}
    tables = {}
    for label, w in (("w_f", DEFAULT_FATIGUE_WEIGHT), ("w_f -50 %", 0.5 * DEFAULT_FATIGUE_WEIGHT),
                     ("w_f +50 %", 1.5 * DEFAULT_FATIGUE_WEIGHT)):  # fmt: skip
        rows = {name: summary(r, w_f=w) for name, r in recs.items()}
        names = list(rows)
        U, X, L, B = (rows[n] for n in names)
        span = B["reward"] - U["reward"]
        tables[label] = {
            "w_f": w,
            "rows": {n: _public(s) for n, s in rows.items()},
            "B_minus_U": paired(B, U),
            "B_minus_X": paired(B, X),
            "B_minus_lqr": paired(B, L),
            "criterion": 0.2 * span,
            "X_discriminated": B["reward"] - X["reward"] >= 0.2 * span,
            "lqr_discriminated": B["reward"] - L["reward"] >= 0.2 * span,
        }
    res["discrimination"] = {
        "seeds": [EVALUATION_SEED, EVALUATION_SEED + n_eval - 1],
        "policies": specs,
        "tables": tables,
    }
    res["per_band"] = per_band(recs)  # at the default weight
    res["wall_time_s"] = time.perf_counter() - t0
    res["grid"] = list(SPEED_GRID)
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "design.json" if not args.quick else "design_quick.json")
    with open(path, "w") as fh:
        json.dump(res, fh, indent=2, default=float)
    log(f"wrote {path} ({res['wall_time_s']:.0f} s)")
    if not args.quick:
        write_page(res, os.path.join(ROOT, "docs", "v2_design.md"))
    return 0


def _public(s):
    return {k: v for k, v in s.items() if not k.startswith("_")}


def write_page(res, path):
    figure(res, os.path.join(os.path.dirname(path), "v2_design", "reward_by_band.png"))
    with open(path, "w") as fh:
        fh.write(page(res))
    log(f"wrote {path}")


def figure(res, path):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log('figure skipped: pip install "flutter-env[plot]"')
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    for i, (name, bands) in enumerate(res["per_band"].items()):
        x = [float(b.split("-")[0]) + 0.05 for b in bands]
        for ax, key in zip(axes, ("reward", "lift_gain", "fatigue"), strict=True):
            ax.plot(x, [bands[b][key] for b in bands], "o-", color=f"C{i}", label=name)
    for ax, label in zip(axes, ("mean reward per step", "mean ΔC_L", "mean fatigue"), strict=True):
        ax.set_xlabel("U/U_F (band centre)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("AirfoilFlutterForcing-v2, evaluation seeds, default weights and turbulence", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _f(x, fmt="+.4f"):
    return format(x, fmt) if x is not None else "-"


def page(res) -> str:
    L = []
    add = L.append
    add("# AirfoilFlutterForcing-v2: the design measurements")
    add("")
    add(
        "Written by `python scripts/v2_design.py` (this run: "
        f"{res['wall_time_s'] / 60:.0f} min on 2 cores; the numbers in `docs/v2_design/design.json`). "
        "v2 flies v1's typical section and morphing trailing edge (docs/section_flutter.md) at a speed "
        "drawn per episode from the envelope U/U_F 1.0-1.4, through von Kármán turbulence, on the "
        "transpiration engine (docs/transpiration.md), with the reward r = ΔC_L - w_f fatigue - w_e "
        "effort (the env's docstring, `help(flutter_env.envs.v2.EnvelopeFlutterEnv)`). Every table below "
        "is measured on the env itself, through `agents.evaluate`'s batched path."
    )
    add("")
    add("## 1. The uncontrolled motion over the envelope (still air)")
    add("")
    add(
        "The reference grid (`flutter_env.envs.v2.reference`): at each speed the static equilibrium and, "
        "after 600 time units from it with the pitch raised by 0.06 rad, the uncontrolled cycle (half "
        "peak-to-peak over its last period). The starts are drawn from the nearest grid speed's cycle; the "
        "equilibrium between grid speeds is interpolated (tests/test_v2_env.py checks it against the full "
        "model's at 1.03, 1.23 and 1.37: within 1e-6)."
    )
    add("")
    add(
        "| U/U_F | cycle | pitch amplitude (deg) | plunge amplitude (b) | ω (U∞/b) | L0 = C_L,eq | α_eq (deg)"
        " | h_eq (b) |"
    )
    add("|---|---|---|---|---|---|---|---|")
    for r in res["cycles"]:
        add(
            f"| {r['U_ratio']:.2f} | {'yes' if r['cycle'] else 'no (decays)'} | {r['pitch_amplitude_deg']:.2f} |"
            f" {r['plunge_amplitude']:.3f} | {_f(r['frequency'] if r['cycle'] else None, '.4f')} | {r['lift_eq']:.4f} |"
            f" {r['alpha_eq_deg']:.3f} | {r['h_eq']:.3f} |"
        )
    add("")
    sz = res["sizing"]
    add("## 2. The fatigue weight")
    add("")
    add(
        "fatigue = ⟨(α - ᾱ)²⟩/(A_F²/2) over the last flutter period (750 substeps), A_F = 4.5°: a cycle of "
        "the nominal uncontrolled size has fatigue 1, a steady offset none. The weight w_f is sized so that "
        "such a cycle costs what the actuator can gain in lift. Measured at U/U_F = 1.1 in still air "
        f"({sz['push']['episodes']} episodes each):"
    )
    add("")
    add("| policy | mean ΔC_L | mean fatigue | pitch amplitude (deg) |")
    add("|---|---|---|---|")
    for name, key in (("full push held (constant:1)", "push"), ("uncontrolled", "uncontrolled")):
        x = sz[key]
        add(f"| {name} | {x['lift_gain']:+.4f} | {x['fatigue']:.3f} | {x['pitch_amplitude_deg']:.2f} |")
    add("")
    add(
        f"w_f = {DEFAULT_FATIGUE_WEIGHT:g}: the push's ΔC_L to two digits (the uncontrolled cycle then costs "
        f"{DEFAULT_FATIGUE_WEIGHT * sz['uncontrolled']['fatigue']:.3f} per step). The held push's fatigue is not "
        "zero: the window starts with the uncontrolled cycle's last period, and the cycle takes a few periods to "
        "decay under the push. The effort weight w_e is 0 by default (reported in `info['effort']`)."
    )
    add("")
    add("## 3. The turbulence intensity")
    add("")
    add(
        "Uncontrolled episodes, von Kármán, L = 10 b, seeds 0-49: the 90th percentile of the pitch amplitude "
        "(half peak-to-peak over the episode) at U/U_F = 1.1, and over the envelope (speeds drawn as in "
        "training) the episodes that left the 15° pitch limit."
    )
    add("")
    add("| σ_w/U∞ | p90 pitch amplitude at 1.1 (deg) | over still air | pitch-limit ends over the envelope |")
    add("|---|---|---|---|")
    for r in res["turbulence"]:
        ends = f"{r['pitch_limit_ends']}/{r['episodes']}" if "episodes" in r else "-"
        add(f"| {r['intensity']:g} | {r['p90_pitch_amplitude_deg']:.3f} | ×{r['p90_ratio']:.3f} | {ends} |")
    add("")
    d = next(r for r in res["turbulence"] if r["intensity"] == 0.01)
    add(
        f"The default σ_w/U∞ = 0.01 raises the p90 amplitude by {100 * (d['p90_ratio'] - 1):.0f} % (criterion: ≥ 10 %)"
        f" and leaves the pitch limit in {d['pitch_limit_ends']} of {d['episodes']} envelope episodes (criterion: "
        "≤ 5 %). A larger intensity warns when made, with the rate measured here."
    )
    add("")
    add("## 4. The observation box")
    add("")
    add(
        "The largest |observation| (the box is ±10) over episodes at U/U_F 0.9, 1.0, ..., 1.5 (seeds 0-"
        f"{res['box_seeds'] - 1 if 'box_seeds' in res else 4}, default turbulence), and the episodes that ended "
        "on observation_limit:"
    )
    add("")
    add("| policy | largest |obs| | at U/U_F | observation_limit ends |")
    add("|---|---|---|---|")
    for name, b in res["box"].items():
        add(f"| {name} | {b['max_abs_observation']:.2f} | {b['at_U_ratio']:g} | {b['observation_limit_ends']} |")
    add("")
    t = res["tuning"]
    add("## 5. Tuning (seeds 1000-1049, disjoint from evaluation)")
    add("")
    add("| policy | mean reward per step | ± 95 % | mean ΔC_L | mean fatigue | pitch amplitude (deg) | terminated |")
    add("|---|---|---|---|---|---|---|")
    for a, x in t["constants"].items():
        add(
            f"| constant:{a} | {x['reward']:+.4f} | {x['reward_ci95']:.4f} | {x['lift_gain']:+.4f}"
            f" | {x['fatigue']:.3f} |"
            f" {x['pitch_amplitude_deg']:.2f} | {x['terminated']} |"
        )
    for a, x in t["trims"].items():
        add(
            f"| trim-lqr:{a} | {x['reward']:+.4f} | {x['reward_ci95']:.4f} | {x['lift_gain']:+.4f}"
            f" | {x['fatigue']:.3f} |"
            f" {x['pitch_amplitude_deg']:.2f} | {x['terminated']} |"
        )
    add("")
    add(
        f"The best constant: a = {t['best_constant']:g}; trim-lqr's best trim and weights (trim, q_h, q_α, r):"
        f" {t['best_trim']} (its default)."
    )
    add("")
    dis = res["discrimination"]
    add(f"## 6. The discrimination table (evaluation seeds {dis['seeds'][0]}-{dis['seeds'][1]})")
    add("")
    add(
        "R: the mean reward per step pooled over the envelope; paired differences on the same seeds (same "
        "speeds, starts and turbulence), Student-t 95 % intervals. B = trim + scheduled LQR (`trim-lqr`), "
        "X = the best constant, U = uncontrolled, lqr = v1's LQR designed at the nominal speed. The "
        "criterion: R(B) - R(X) ≥ 0.2 (R(B) - R(U)) and the same for lqr. The fatigue weight at ±50 % "
        "re-weights the same episodes (the reward is linear in it; no episode terminated)."
    )
    for label, tab in dis["tables"].items():
        add("")
        add(f"### {label} = {tab['w_f']:.3g}")
        add("")
        add("| policy | R | ± 95 % | mean ΔC_L | mean fatigue | mean effort | pitch amplitude (deg) | terminated |")
        add("|---|---|---|---|---|---|---|---|")
        for name, x in tab["rows"].items():
            add(
                f"| {name} | {x['reward']:+.4f} | {x['reward_ci95']:.4f} | {x['lift_gain']:+.4f} | {x['fatigue']:.3f} |"
                f" {x['effort']:.3f} | {x['pitch_amplitude_deg']:.2f} | {x['terminated']}/{x['episodes']} |"
            )
        add("")
        for key, name in (("B_minus_U", "R(B) - R(U)"), ("B_minus_X", "R(B) - R(X)"), ("B_minus_lqr", "R(B) - R(lqr)")):
            add(f"- {name} = {tab[key]['mean']:+.4f} ± {tab[key]['ci95']:.4f}")
        add(
            f"- criterion 0.2 (R(B) - R(U)) = {tab['criterion']:.4f}:"
            f" X {'met' if tab['X_discriminated'] else 'NOT met'},"
            f" lqr {'met' if tab['lqr_discriminated'] else 'NOT met'}"
        )
    add("")
    add("### Per speed band (default weights)")
    add("")
    add("![reward, lift gain and fatigue per speed band](v2_design/reward_by_band.png)")
    add("")
    bands = list(next(iter(res["per_band"].values())))
    add("| policy | " + " | ".join(f"R at {b}" for b in bands) + " |")
    add("|---|" + "---|" * len(bands))
    for name, pb in res["per_band"].items():
        add(f"| {name} | " + " | ".join(f"{pb[b]['reward']:+.4f} ({pb[b]['episodes']})" for b in bands) + " |")
    add("")
    add("## 7. The evaluation protocol")
    add("")
    add(
        "`python -m agents.evaluate --env AirfoilFlutterForcing-v2 --policy <spec> --json out.json` uses it by "
        "default: 100 episodes on seeds 10000-10099 (speeds drawn uniformly over the envelope by each seed, the "
        "same starts and turbulence for every policy), the metric the mean reward per step pooled over the "
        "episodes with its Student-t 95 % interval (`mean_reward`, `mean_reward_ci95`), with the episode means "
        "of ΔC_L, fatigue and effort beside it. Two policies compare by the paired difference of their "
        "per-episode rewards (`records[i]['mean_reward']`, same seed). Train and tune on other seeds (the "
        "tuning here used 1000-1049)."
    )
    add("")
    add("## 8. The damper with authority (the damping id's design) and what v2 does not have yet")
    add("")
    flap_path = os.path.join(ROOT, "docs", "flap_design", "design.json")
    if os.path.exists(flap_path):
        with open(flap_path) as fh:
            flap = json.load(fh)
        crit = flap["criteria"]["0.4"]["0.5"]
        add(
            "The measured design study of the damping actuator (`python scripts/flap_design.py --panel`, "
            "docs/flap_design/flap_design.md): a 25 % chord hinged flap (hinge at 3/4 chord, Theodorsen's "
            "c = 0.5; ω_β/ω_α = 0.4) on v1's section with a hinge damper of at most half its critical damping. "
            "The pitch amplitude (deg) of the cycle, uncontrolled and with the best constant damping in "
            "[0, c_max] (Jones's model; 0.00: the motion decayed):"
        )
        add("")
        add("| U/U_F | uncontrolled | best constant damping | at c/c_crit |")
        add("|---|---|---|---|")
        for u in crit["uncontrolled"]:
            add(f"| {u} | {crit['uncontrolled'][u]:.2f} | {crit['best'][u]:.2f} | {crit['best_damping'][u]:g} |")
        add("")
        add(
            f"At U/U_F = 1.1 the best constant cuts the cycle by {100 * crit['cut_at_1.1']:.0f} % (criterion ≥ 50 %); "
            f"a cycle of ≥ 1° is left at {', '.join(str(x) for x in crit['speeds_with_room'])} (room for a "
            "semi-active law). On the panel model (the dense path):"
        )
        add("")
        add("| engine | c/c_crit | U/U_F | pitch amplitude (deg) | flap amplitude (deg) |")
        add("|---|---|---|---|---|")
        for x in flap["panel_lco"]:
            add(
                f"| {x['fidelity']} | {x['hinge_damping']:g} | {x['U_ratio']:g} | {x['pitch_deg']:.2f} |"
                f" {x['flap_deg']:.2f} |"
            )
        add("")
    add(
        "The damping id's v2 (`AirfoilFlutter-v2`: this flap, its hinge damper the action, on the flap's compiled "
        "path) has its own design page, docs/v2_flap_design.md (`scripts/v2_flap_design.py`): there c_max is "
        "0.45 of the critical damping, the largest at which a semi-active law keeps room over the damper held on."
    )
    add("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
