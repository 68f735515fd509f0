"""Search simple policies: a grid of constant actions and of hand-designed
feedback laws on both env ids, a few episodes each (seeds distinct from the
evaluation seeds 0..19), then evaluate the best of each family.

    python -m agents.search_baselines --episodes 2 --seed 1000 --out agents/results/search.json

The feedback laws (see agents/README.md) use the point's block of the
observation: index 1 is the scaled normal-ish displacement dy, index 3 the
scaled velocity vy (the point moves along its normal, x components stay small).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from .evaluate import evaluate

CONSTANTS = {
    # a = -1 (damping) and a = 0 (forcing) are the uncontrolled baseline, evaluated separately
    # damping: c = a + 1 (c_max = 2); the flutter's growth is neutral at c ≈ 0.32 (a ≈ -0.68)
    "AirfoilFlutter-v0": [-0.9, -0.85, -0.8, -0.75, -0.7, -0.6, -0.5, 0.0, 1.0],
    "AirfoilFlutterForcing-v0": [-1.0, -0.6, -0.3, -0.1, 0.3, 1.0],
}


def feedback_grid(env_id: str) -> list[str]:
    """Feedback specs: gains on (dx, dy, vx, vy, φ, dφ/dt), ';bias'."""
    if env_id == "AirfoilFlutter-v0":
        # bang-bang damping: a = clip(K·s - 0 ...): c = c_max while s > 0 (K > 0) or s < 0 (K < 0), else 0;
        # s = vy (moving one way) or dy (displaced one way); and proportional versions (|K| small, bias 0).
        out = []
        for k in (50.0, -50.0):
            out.append(f"feedback:0,0,0,{k:g};0")  # on vy
            out.append(f"feedback:0,{k:g};0")  # on dy
        # full damper while dy < θ (the equilibrium sits at dy = 0.24): a = clip(-50 (dy - θ))
        for theta in (0.05, 0.1, 0.15, 0.2):
            out.append(f"feedback:0,-50;{50 * theta:g}")
        return out
    out = []
    for k in (-10.0, -3.0, -1.0, -0.5, 0.5, 3.0):
        out.append(f"feedback:0,0,0,{k:g}")  # force ∝ ±normal velocity
    return out


def run_search(env_ids, episodes: int, seed: int) -> dict:
    out = {}
    for env_id in env_ids:
        rows = []
        specs = [f"constant:{v:g}" for v in CONSTANTS[env_id]] + feedback_grid(env_id)
        for spec in specs:
            t0 = time.perf_counter()
            r = evaluate(env_id, spec, episodes, seed, verbose=False)
            rows.append(
                {
                    "policy": spec,
                    "mean_lift_gain": r["mean_lift_gain"],
                    "ci95": r["ci95"],
                    "gains": [x["mean_lift_gain"] for x in r["records"]],
                    "terminated": sum(x["terminated"] for x in r["records"]),
                    "lco_amplitude": r["lco_amplitude"],
                }
            )
            print(
                f"{env_id:26s} {spec:28s} {r['mean_lift_gain']:+.3e} ± {r['ci95']:.1e}"
                f"  term {rows[-1]['terminated']}  amp {r['lco_amplitude']:.3g}  ({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
        out[env_id] = rows
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", nargs="+", default=list(CONSTANTS))
    ap.add_argument("--episodes", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--out", default="agents/results/search.json")
    args = ap.parse_args(argv)
    result = {"episodes": args.episodes, "seed": args.seed, "search": run_search(args.env, args.episodes, args.seed)}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
