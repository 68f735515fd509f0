#!/usr/bin/env python
"""The thread defaults measured: the same commands with flutter-env's defaults
(one BLAS thread, one torch intra-op thread; flutter_env/_threads.py) and without them
(``FLUTTER_ENV_THREADS=off``: every library's own, as before 0.2), alone and two side
by side (as the control study runs its trainings, and as any user with a second job does).

    python scripts/bench_threads.py [--only sac,ppo,sweep,make] [--json FILE]

Rows (each a fresh process; no thread variable is set unless the row says so):
  sac:   rl-zoo3's SAC on AirfoilFlutterForcing-v1 (agents/hyperparams/sac.yml), ``--sac-steps``
         steps (default 4,096: 3,096 of them with a gradient step, the sac.yml learning_starts
         being 1,000), two runs side by side: env steps/s per run, start-up included;
  ppo:   agents.train (PPO, batched vector env) on AirfoilFlutterForcing-v1, 4,096 steps,
         alone and two side by side: env steps/s per run;
  sweep: a bifurcation sweep of the paper's model (4 runs, executor=None), wall time;
  make:  a warm AirfoilFlutterForcing-v1 make + reset + step in a new process, with the
         reference cache (flutter_env._cache) and without it.
The two settings alternate run by run (before, after, before, ...) so that the host's
drift hits both; the table gives each figure's median and range.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BEFORE = {"FLUTTER_ENV_THREADS": "off"}
AFTER: dict = {}
THREAD_VARS = (
    "OMP_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "MKL_NUM_THREADS",
    "NUMBA_NUM_THREADS",
    "FLUTTER_ENV_THREADS",
    "FLUTTER_ENV_BLAS_THREADS",
    "FLUTTER_ENV_TORCH_THREADS",
)


def _env(extra: dict) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in THREAD_VARS}
    env.update(extra)
    return env


def _run_side_by_side(cmds: list[list[str]], extra: dict, cwd) -> list[float]:
    """Wall seconds of each command, all started together."""
    t0 = time.perf_counter()
    procs = [
        subprocess.Popen(c, cwd=cwd, env=_env(extra), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE) for c in cmds
    ]
    out = []
    for p in procs:
        _, err = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"{p.args} failed: {err.decode()[-2000:]}")
        out.append(time.perf_counter() - t0)
    return out


def sac(extra: dict, steps: int = 4096) -> list[float]:
    with tempfile.TemporaryDirectory() as logs:
        cmd = [
            sys.executable, "-m", "rl_zoo3.train", "--algo", "sac", "--env", "AirfoilFlutterForcing-v1",
            "--gym-packages", "flutter_env", "--conf-file", str(ROOT / "agents/hyperparams/sac.yml"),
            "-n", str(steps), "--eval-freq", "-1", "--log-interval", "-1", "-f", logs,
        ]  # fmt: skip
        walls = _run_side_by_side([[*cmd, "--seed", str(s)] for s in (0, 1)], extra, logs)
    return [steps / w for w in walls]


def ppo(extra: dict, side_by_side: bool, steps: int = 4096) -> list[float]:
    with tempfile.TemporaryDirectory() as runs:
        cmds = [
            [sys.executable, "-m", "agents.train", "--env", "AirfoilFlutterForcing-v1", "--seed", str(s),
             "--timesteps", str(steps), "--out", f"{runs}/run{s}", "--no-progress"]
            for s in ((0, 1) if side_by_side else (0,))
        ]  # fmt: skip
        walls = _run_side_by_side(cmds, extra, ROOT)
    return [steps / w for w in walls]


SWEEP = (
    "import time; t = time.perf_counter()\n"
    "from flutter_env.analysis import bifurcation_sweep\n"
    "from flutter_env.models import FlutterConfig\n"
    "if __name__ == '__main__':\n"
    "    bifurcation_sweep(FlutterConfig(), [0.5, 1.0, 1.5, 2.0], 20.0, progress=False)\n"
    "    print(time.perf_counter() - t)\n"
)
MAKE = (
    "import time; t = time.perf_counter()\n"
    "import gymnasium as gym, flutter_env\n"
    "env = gym.make('AirfoilFlutterForcing-v1'); env.reset(seed=0); env.step([0.0])\n"
    "print(time.perf_counter() - t)\n"
)


def _python(code: str, extra: dict) -> float:
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as f:
        f.write(code)
    try:
        out = subprocess.run([sys.executable, f.name], cwd=ROOT, env=_env(extra), capture_output=True, text=True)
    finally:
        os.unlink(f.name)
    if out.returncode != 0:
        raise RuntimeError(out.stderr[-2000:])
    return float(out.stdout.strip().splitlines()[-1])


def summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", default="sac,ppo,sweep,make", help="rows to run (default: %(default)s)")
    ap.add_argument("--repeats", type=int, default=2, help="alternating pairs per row (default: %(default)s)")
    ap.add_argument("--sac-steps", type=int, default=4096, help="SAC steps per run (default: %(default)s)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows = {}
    only = set(args.only.split(","))
    settings = (("before", BEFORE), ("after", AFTER))
    cells: dict = {}

    def add(name, values):
        cells.setdefault(name, []).extend(values)
        print(f"{name}: {', '.join(f'{v:.3g}' for v in values)}", flush=True)

    if "make" in only:
        _python(MAKE, AFTER)  # the disk cache and numba's, warm
        for _ in range(args.repeats):
            add("make s, cache on, defaults", [_python(MAKE, AFTER)])
            add("make s, cache off, threads off", [_python(MAKE, {**BEFORE, "FLUTTER_ENV_CACHE_DIR": "off"})])
    for _ in range(args.repeats):
        for label, extra in settings:
            if "sweep" in only:
                add(f"sweep s, {label}", [_python(SWEEP, extra)])
            if "ppo" in only:
                add(f"ppo fps alone, {label}", ppo(extra, False))
                add(f"ppo fps side by side, {label}", ppo(extra, True))
            if "sac" in only:
                add(f"sac fps side by side, {label}", sac(extra, args.sac_steps))
    for name, values in cells.items():
        rows[name] = summary(values)
    print("\n| measurement | median | range | runs |\n|---|---|---|---|")
    for name, s in rows.items():
        print(f"| {name} | {s['median']:.3g} | {s['min']:.3g}-{s['max']:.3g} | {s['n']} |")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
