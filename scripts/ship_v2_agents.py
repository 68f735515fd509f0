"""Ship the v2 control study's best learned agents: per v2 id and algorithm (PPO, SAC) the seed with
the best mean reward on the protocol (docs/v2_control_study/results.json) goes to
agents/pretrained/<id>/ (PPO) or agents/pretrained/<id>-sac/ (SAC): its model, its observation
statistics, its training record, and its evaluation on the protocol (evaluation.json, which the
slow test reproduces).

    python scripts/ship_v2_agents.py [--results docs/v2_control_study/results.json]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

PPO_FILES = ("model.zip", "vecnormalize.pkl", "summary.json", "config.yml", "training.yml", "evaluations.npz",
             "command.txt", "training_curve.png")  # fmt: skip


def ship_ppo(run: Path, dest: Path) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    for name in PPO_FILES:
        if (run / name).exists():
            shutil.copy2(run / name, dest / name)


def ship_sac(model: Path, env_id: str, dest: Path) -> None:
    """An rl-zoo3 run: ``<run>/<env id>.zip`` and ``<run>/<env id>/vecnormalize.pkl``; the env id
    recorded in a one-key config.yml (what the policy loader reads) with the zoo's arguments."""
    dest.mkdir(parents=True, exist_ok=True)
    shutil.copy2(model, dest / "model.zip")
    stats = model.parent / env_id / "vecnormalize.pkl"
    shutil.copy2(stats, dest / "vecnormalize.pkl")
    if (model.parent / "evaluations.npz").exists():
        shutil.copy2(model.parent / "evaluations.npz", dest / "evaluations.npz")
    (dest / "config.yml").write_text(
        f"# rl-zoo3 SAC run {model.parent.name} (agents/hyperparams/sac.yml), shipped by scripts/ship_v2_agents.py\n"
        f"{env_id}: {{algo: sac, run: {model.parent.name}}}\n"
    )


def main(argv=None) -> int:
    from agents.evaluate import evaluate

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--results", default=str(ROOT / "docs" / "v2_control_study" / "results.json"))
    ap.add_argument("--algos", nargs="+", default=["ppo", "sac"], choices=["ppo", "sac"])
    args = ap.parse_args(argv)
    os.chdir(ROOT)  # (the specs' paths are the repository's)
    res = json.loads(Path(args.results).read_text())
    for env_id, d in res["ids"].items():
        for algo in args.algos:
            specs = [s for s in d["rows"] if s.startswith(f"{algo}:")]
            if not specs:
                print(f"{env_id}: no {algo} agent in the results", file=sys.stderr)
                continue
            best = max(specs, key=lambda s: d["rows"][s]["reward"])
            path = Path(best.partition(":")[2])
            dest = ROOT / "agents" / "pretrained" / (env_id if algo == "ppo" else f"{env_id}-sac")
            if algo == "ppo":
                ship_ppo(ROOT / path, dest)
            else:
                ship_sac(ROOT / path, env_id, dest)
            rel = dest.relative_to(ROOT)
            out = evaluate(env_id, f"{algo}:{rel}", verbose=False)
            out.pop("wall_time_s", None)
            (dest / "evaluation.json").write_text(json.dumps(out, indent=2, default=float))
            print(
                f"{env_id} {algo}: shipped {best} to {rel}: {out['mean_reward']:+.4f} ± {out['mean_reward_ci95']:.4f}"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
