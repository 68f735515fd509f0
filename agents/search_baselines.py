"""Search simple policies: a grid of constant actions and of hand-designed
feedback laws on both env ids, a few episodes each (seeds distinct from the
evaluation seeds 0..19), then evaluate the best of each family.

    python -m agents.search_baselines --episodes 2 --seed 1000 --out agents/results/search.json \
        [--workers N | --scheduler ADDRESS]

Every (env, policy) pair is an independent work item: they run in parallel on
local processes, or on a Dask cluster with --scheduler, with the same results.

The feedback laws (see agents/README.md) use the point's block of the
observation: index 1 is the scaled normal-ish displacement dy, index 3 the
scaled velocity vy (the point moves along its normal, x components stay small).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from flutter_env.analysis import map_points
from flutter_env.analysis.parallel import scheduler_executor

from .common import check_env_id, check_writable_folder, positive_int, seed_int
from .errors import AgentError
from .evaluate import add_executor_arguments, evaluate

CONSTANTS = {
    # a = -1 (damping) and a = 0 (forcing) are the uncontrolled baseline, evaluated separately
    # damping: c = a + 1 (c_max = 2); the flutter's growth is neutral at c ≈ 0.32 (a ≈ -0.68)
    "AirfoilFlutter-v0": [-0.9, -0.85, -0.8, -0.75, -0.7, -0.6, -0.5, 0.0, 1.0],
    "AirfoilFlutterForcing-v0": [-1.0, -0.6, -0.3, -0.1, 0.3, 1.0],
    # v1: damping c = 0.5 + 15 (a + 1)/2 per point; forcing a > 0 pushes the segment down (servo tab: C_L up)
    "AirfoilFlutter-v1": [-0.5, 0.0, 1.0],
    "AirfoilFlutterForcing-v1": [-0.5, 0.5, 0.8, 1.0],
}
#: LQR weights (q_h, q_alpha, r) tried on the v1 ids
LQR_GRID = ["lqr:1,1,1", "lqr:1,10,0.1", "lqr:0,1,0.01", "lqr:1,1,10"]


def feedback_grid(env_id: str) -> list[str]:
    """Feedback specs: gains on (dx, dy, vx, vy, φ, dφ/dt), ';bias' (v0); on the section's
    (h, α, ḣ, α̇) block (v1)."""
    if env_id == "AirfoilFlutter-v1":
        # bang-bang damper on the pitch rate or the pitch (either sign), and a proportional one
        return [
            "feedback:0,0,0,50;0",
            "feedback:0,0,0,-50;0",
            "feedback:0,50;0",
            "feedback:0,-50;0",
            "feedback:0,0,0,1;0",
            "lqr:1,1,1",
        ]
    if env_id == "AirfoilFlutterForcing-v1":
        # pitch-rate and pitch feedback about no push and about a push of 0.7
        out = []
        for bias in (0.0, 0.7):
            for k in (-1.0, -0.3, 0.3, 1.0):
                out.append(f"feedback:0,0,0,{k:g};{bias:g}")
            out.append(f"feedback:0,-0.5;{bias:g}")
        return out + LQR_GRID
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


def _search_item(task) -> dict:
    """One policy of the search, its episodes one after the other (a work item)."""
    env_id, spec, episodes, seed, env_kwargs = task
    r = evaluate(env_id, spec, episodes, seed, env_kwargs, verbose=False, workers=1)
    return {
        "policy": spec,
        "mean_lift_gain": r["mean_lift_gain"],
        "ci95": r["ci95"],
        "gains": [x["mean_lift_gain"] for x in r["records"]],
        "terminated": sum(x["terminated"] for x in r["records"]),
        "lco_amplitude": r["lco_amplitude"],
    }


def run_search(
    env_ids, episodes: int, seed: int, executor=None, workers: int | None = None, env_kwargs: dict | None = None
) -> dict:
    """Every constant and feedback law of each id, ``episodes`` episodes each from ``seed``
    (``env_kwargs`` for gym.make: the defaults when None).

    The (id, policy) pairs run on ``executor`` (or local processes, ``workers``
    of them; see :func:`~flutter_env.analysis.parallel.map_points`)."""
    for env_id in env_ids:
        check_env_id(env_id)
        if env_id not in CONSTANTS:
            raise AgentError(f"no search grid for {env_id!r}; the grids are for {', '.join(CONSTANTS)}")
    tasks = [
        (env_id, spec, episodes, seed, env_kwargs)
        for env_id in env_ids
        for spec in [f"constant:{v:g}" for v in CONSTANTS[env_id]] + feedback_grid(env_id)
    ]
    rows = map_points(_search_item, tasks, executor, workers=workers, desc="baseline search")
    out = {env_id: [] for env_id in env_ids}
    for (env_id, spec, *_), row in zip(tasks, rows, strict=True):
        out[env_id].append(row)
        print(
            f"{env_id:26s} {spec:28s} {row['mean_lift_gain']:+.3e} ± {row['ci95']:.1e}"
            f"  term {row['terminated']}  amp {row['lco_amplitude']:.3g}",
            flush=True,
        )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", nargs="+", default=[k for k in CONSTANTS if k.endswith("-v0")])
    ap.add_argument("--episodes", type=positive_int, default=2)
    ap.add_argument("--seed", type=seed_int, default=1000)
    ap.add_argument("--out", default="agents/results/search.json")
    ap.add_argument("--max-steps", type=positive_int, default=None, help="episode length (default: the registered)")
    add_executor_arguments(ap)
    args = ap.parse_args(argv)
    try:
        out = Path(args.out)
        check_writable_folder(out.parent, "--out")
        if out.is_dir():
            raise AgentError(f"--out {args.out!r} is a folder, not a file")
        with scheduler_executor(args.scheduler, args.workers) as executor:
            kw = {"max_episode_steps": args.max_steps} if args.max_steps else None
            search = run_search(args.env, args.episodes, args.seed, executor, args.workers, env_kwargs=kw)
    except (AgentError, ValueError, ImportError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    result = {"episodes": args.episodes, "seed": args.seed, "max_steps": args.max_steps, "search": search}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
