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


def episodes(policy, seeds, **kw):
    t = time.perf_counter()
    recs = run_episodes_batched(ENV, policy, list(seeds), kw)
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
    for policy in ("uncontrolled", "constant:1", "constant:-1", "lqr", "trim-lqr"):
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

    log("5. tuning seeds: the best constant action and trim-lqr's trim")
    tune = range(TUNING_SEED, TUNING_SEED + n_tune)
    consts = {}
    for a in (0.0, 0.25, 0.5, 0.75, 1.0):
        consts[a] = summary(episodes(f"constant:{a:g}", tune))
    best_a = max(consts, key=lambda a: consts[a]["reward"])
    trims = {}
    for tr in (0.25, 0.5, 0.75, 1.0):
        trims[tr] = summary(episodes(f"trim-lqr:{tr:g}", tune))
    best_trim = max(trims, key=lambda t: trims[t]["reward"])
    res["tuning"] = {
        "seeds": [TUNING_SEED, TUNING_SEED + n_tune - 1],
        "constants": {f"{a:g}": _public(s) for a, s in consts.items()},
        "best_constant": best_a,
        "trims": {f"{t:g}": _public(s) for t, s in trims.items()},
        "best_trim": best_trim,
    }

    log("6. the discrimination table on the evaluation seeds")
    ev = range(EVALUATION_SEED, EVALUATION_SEED + n_eval)
    specs = {
        "U (uncontrolled)": "uncontrolled",
        f"X (constant:{best_a:g})": f"constant:{best_a:g}",
        "lqr (nominal design)": "lqr",
        "B (trim-lqr)": f"trim-lqr:{best_trim:g}" if best_trim != 0.5 else "trim-lqr",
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
    # per speed band, at the default weight
    bands = [(1.0, 1.1), (1.1, 1.2), (1.2, 1.3), (1.3, 1.4)]
    per_band = {}
    for name, r in recs.items():
        per_band[name] = {}
        for lo, hi in bands:
            sel = [x for x in r if lo <= x["U_ratio"] < hi or (hi == 1.4 and x["U_ratio"] == 1.4)]
            if sel:
                s = summary(sel)
                per_band[name][f"{lo:g}-{hi:g}"] = {
                    k: s[k] for k in ("reward", "lift_gain", "fatigue", "pitch_amplitude_deg")
                } | {"episodes": len(sel)}
    res["per_band"] = per_band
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
    with open(path, "w") as fh:
        fh.write(page(res))
    log(f"wrote {path}")


def page(res) -> str:
    return "# v2 design\n"


if __name__ == "__main__":
    sys.exit(main())
