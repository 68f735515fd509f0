#!/usr/bin/env python
"""Benchmarks of the flow engines (flutter_env.fsi): dense against fast.

Sections:

(a) substeps per second (FlutterModel.step, the paper model with the lift
    history) of the dense and the fast engine at n = 240, measured in the
    same run in interleaved blocks, and their ratio;
(b) cost per substep for n = 120, 240, 480, 960 (the paper default airfoil
    with P = 15, 30, 60, 120 points per interval) for both engines, with the
    growth exponent fitted between n = 240 and 960;
(c) vector-env throughput: the batched AirfoilFlutterVectorEnv
    (gym.make_vec(..., vectorization_mode="vector_entry_point")) for
    N = 1, 8, 64, 256 at n = 240, aggregate substeps/s and env steps/s,
    against one single env in the same run;
(d) the inviscid solve of AeroSandbox at the same n, when it is importable
    (skipped with a message otherwise; it is not a dependency).

Timings on a shared machine are noisy: every figure is the median over
repeated blocks, dense and fast blocks alternate, and ratios are taken
block by block. BLAS runs single-threaded unless ``--threads`` says otherwise
(the per-step linear algebra is small, and threads fight over two cores).

    python scripts/benchmark.py            # full run (a few minutes)
    python scripts/benchmark.py --quick    # under 5 minutes
    python scripts/benchmark.py --json out.json --profile
    python scripts/benchmark.py --sections c    # only the vector env
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time


def _parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer steps and repeats (under 5 minutes)")
    p.add_argument("--json", metavar="PATH", help="write the results to PATH as JSON")
    p.add_argument("--threads", type=int, default=1, help="BLAS threads (default 1; 0 leaves the library default)")
    p.add_argument("--profile", action="store_true", help="also print a cProfile summary of a step of each engine")
    p.add_argument("--sizes", default="15,30,60,120", help="points per interval for (b) (n = 8 P)")
    p.add_argument("--sections", default="abcd", help="which sections to run, e.g. 'c' (default: abcd)")
    return p.parse_args(argv)


ARGS = _parse() if __name__ == "__main__" else None
if ARGS is not None and ARGS.threads > 0:  # before numpy is imported
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(ARGS.threads)

import numpy as np  # noqa: E402

from flutter_env.fsi import FlutterConfig, FlutterModel  # noqa: E402
from flutter_env.geometry import Airfoil  # noqa: E402


def _config(P: int = 30, solver: str = "fast") -> FlutterConfig:
    # the paper model at U∞ = 1; a wide displacement bound so that no run stops
    return FlutterConfig(airfoil=Airfoil.paper_default(points_per_interval=P), solver=solver, max_displacement=0.2)


def _block(model: FlutterModel, steps: int) -> tuple[float, float]:
    """Wall and CPU seconds per step over ``steps`` steps."""
    w, c = time.perf_counter(), time.process_time()
    for _ in range(steps):
        model.step()
    return (time.perf_counter() - w) / steps, (time.process_time() - c) / steps


def _new_model(P: int, solver: str) -> tuple[FlutterModel, float]:
    t = time.perf_counter()
    model = FlutterModel(_config(P, solver))
    return model, time.perf_counter() - t


def bench_ratio(quick: bool, compute_lift: bool = True) -> dict:
    """(a) dense and fast substeps per second at n = 240, interleaved."""
    repeats = 5 if quick else 15
    nd, nf = (4, 200) if quick else (15, 1000)
    dense = FlutterModel(_config(30, "dense"), compute_lift=compute_lift)
    fast = FlutterModel(_config(30, "fast"), compute_lift=compute_lift)
    _block(dense, 2)
    _block(fast, 20)
    rows = []
    for _ in range(repeats):
        wd, cd = _block(dense, nd)
        wf, cf = _block(fast, nf)
        rows.append((wd, cd, wf, cf))
    a = np.array(rows)
    med = np.median(a, axis=0)
    return {
        "n": dense.base_nodes.size - 1,
        "compute_lift": compute_lift,
        "repeats": repeats,
        "dense_step_s": float(med[0]),
        "fast_step_s": float(med[2]),
        "dense_step_cpu_s": float(med[1]),
        "fast_step_cpu_s": float(med[3]),
        "dense_steps_per_s": float(1.0 / med[0]),
        "fast_steps_per_s": float(1.0 / med[2]),
        "ratio": float(np.median(a[:, 0] / a[:, 2])),
        "ratio_cpu": float(np.median(a[:, 1] / a[:, 3])),
        "ratio_range": [float(np.min(a[:, 0] / a[:, 2])), float(np.max(a[:, 0] / a[:, 2]))],
        "fast_engine": {
            "updates": fast.engine.stats.updates,
            "rebases": fast.engine.stats.rebases,
            "max_backward_error": fast.engine.stats.max_backward_error,
        },
    }


def bench_scaling(quick: bool, sizes) -> dict:
    """(b) cost per substep against n for both engines."""
    out = {"n": [], "dense_step_s": [], "fast_step_s": [], "dense_setup_s": [], "fast_setup_s": []}
    for P in sizes:
        dense, td = _new_model(P, "dense")
        fast, tf = _new_model(P, "fast")
        n = dense.base_nodes.size - 1
        # about the same wall time per block for each size
        nd = max(2, int((4 if quick else 12) * (240 / n) ** 2))
        nf = max(20, int((150 if quick else 400) * (240 / n)))
        repeats = 3 if quick else 7
        _block(dense, 1)
        _block(fast, 5)
        d, f = [], []
        for _ in range(repeats):
            d.append(_block(dense, nd)[0])
            f.append(_block(fast, nf)[0])
        out["n"].append(n)
        out["dense_step_s"].append(float(np.median(d)))
        out["fast_step_s"].append(float(np.median(f)))
        out["dense_setup_s"].append(td)
        out["fast_setup_s"].append(tf)
        print(f"  n = {n:4d}: dense {1e3 * np.median(d):9.2f} ms   fast {1e3 * np.median(f):7.3f} ms", flush=True)
    ns = np.array(out["n"], dtype=float)
    for eng in ("dense", "fast"):
        t = np.array(out[f"{eng}_step_s"])
        if 240 in out["n"] and 960 in out["n"]:
            i, j = out["n"].index(240), out["n"].index(960)
            out[f"{eng}_exponent_240_960"] = float(np.log(t[j] / t[i]) / np.log(ns[j] / ns[i]))
        sel = ns >= 240
        if sel.sum() >= 2:
            out[f"{eng}_exponent_fit"] = float(np.polyfit(np.log(ns[sel]), np.log(t[sel]), 1)[0])
    return out


# -- (c) vector env -----------------------------------------------------------------------


def _single_env_rate(steps: int) -> tuple[float, float]:
    """Control steps per second (wall, CPU) of one AirfoilFlutterEnv (damping, random actions)."""
    from flutter_env.envs import AirfoilFlutterEnv

    env = AirfoilFlutterEnv()
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    env.step(rng.uniform(-1, 1, 1))
    t, c = time.perf_counter(), time.process_time()
    for _ in range(steps):
        env.step(rng.uniform(-1, 1, 1))
    return steps / (time.perf_counter() - t), steps / (time.process_time() - c)


def bench_vector_env(quick: bool, sizes=(1, 8, 64, 256)) -> dict:
    """(c) throughput of the batched vector env (gym.make_vec(..., "vector_entry_point"))
    for N envs at n = 240 (AirfoilFlutter-v0 defaults: U∞ = 1, 10 substeps per control
    step, random actions), against one single env measured in the same run (before and
    after the vector runs; the median of the two)."""
    import gymnasium as gym

    import flutter_env  # noqa: F401

    single_steps = 20 if quick else 60
    before = _single_env_rate(single_steps)
    out = {"n": 240, "substeps": 10, "rows": []}
    for N in sizes:
        t = time.perf_counter()
        venv = gym.make_vec(
            "AirfoilFlutter-v0", num_envs=N, vectorization_mode="vector_entry_point", max_episode_steps=None
        )
        venv.reset(seed=0)
        setup = time.perf_counter() - t
        solves0 = sum(e.model.engine.stats.evaluations for e in venv.unwrapped.envs)
        rng = np.random.default_rng(0)
        venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))  # warm-up
        budget = (4.0 if quick else 12.0) * max(1.0, N / 64)  # seconds of stepping
        steps, t, cpu = 0, time.perf_counter(), time.process_time()
        while True:
            venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
            steps += 1
            el = time.perf_counter() - t
            if el >= budget or steps >= 400:
                break
        env_steps = N * steps / el
        env_steps_cpu = N * steps / (time.process_time() - cpu)
        fallbacks = sum(e.model.engine.stats.evaluations for e in venv.unwrapped.envs) - solves0
        out["rows"].append(
            {
                "num_envs": N,
                "env_steps_per_s": env_steps,
                "substeps_per_s": 10 * env_steps,
                "env_steps_per_cpu_s": env_steps_cpu,
                "vector_steps": steps,
                "setup_s": setup,
                "fallback_solves": int(fallbacks),
            }
        )
        venv.close()
    after = _single_env_rate(single_steps)
    out["single_env_steps_per_s"] = float(np.median([before[0], after[0]]))
    out["single_env_steps_per_cpu_s"] = float(np.median([before[1], after[1]]))
    out["single_env_range"] = [before[0], after[0]]
    return out


def _print_vector(c: dict) -> None:
    if "skipped" in c:
        print("  " + c["skipped"])
        return
    s = c["single_env_steps_per_s"]
    sc = c["single_env_steps_per_cpu_s"]
    lo, hi = c["single_env_range"]
    print(f"  n = {c['n']}, {c['substeps']} substeps per env step, AirfoilFlutter-v0 defaults, random actions")
    print(
        f"  single AirfoilFlutterEnv: {s:.1f} env steps/s = {10 * s:.0f} substeps/s wall"
        f" (before/after: {lo:.1f}/{hi:.1f}); {10 * sc:.0f} substeps per CPU second"
    )
    print(
        f"\n  {'N':>5} {'substeps/s':>11} {'env steps/s':>12} {'x single':>9}"
        f" {'substeps/CPU s':>15} {'x single (CPU)':>15} {'setup s':>8} {'fallbacks':>10}"
    )
    for r in c["rows"]:
        print(
            f"  {r['num_envs']:5d} {r['substeps_per_s']:11.0f} {r['env_steps_per_s']:12.1f}"
            f" {r['env_steps_per_s'] / s:9.2f} {10 * r['env_steps_per_cpu_s']:15.0f}"
            f" {r['env_steps_per_cpu_s'] / sc:15.2f} {r['setup_s']:8.1f} {r['fallback_solves']:10d}"
        )


# -- (d) AeroSandbox ------------------------------------------------------------------------


def bench_aerosandbox(quick: bool, n: int = 240) -> dict:
    """(d) AeroSandbox's inviscid solve at the same n (skipped when not importable)."""
    try:
        import aerosandbox as asb
    except Exception as exc:  # noqa: BLE001
        return {"skipped": f"AeroSandbox is not importable ({type(exc).__name__}); not installed on purpose"}
    z = Airfoil.paper_default(points_per_interval=n // 8).nodes[::-1]  # counter-clockwise for asb
    coords = np.column_stack([z.real, z.imag])
    try:
        af = asb.Airfoil(name="paper default", coordinates=coords)
        op = asb.OperatingPoint(velocity=1.0, alpha=0.0)
        asb.AirfoilInviscid(airfoil=af, op_point=op)  # warm up
        reps = 3 if quick else 10
        t = time.perf_counter()
        for _ in range(reps):
            res = asb.AirfoilInviscid(airfoil=af, op_point=op)
        return {"n": n, "solve_s": (time.perf_counter() - t) / reps, "Cl": float(np.asarray(res.Cl).ravel()[0])}
    except Exception as exc:  # noqa: BLE001
        return {"skipped": f"AeroSandbox found but its inviscid solve failed ({type(exc).__name__}: {exc})"}


def profile_steps(steps: int = 30) -> None:
    import cProfile
    import pstats

    for solver, k in (("dense", 5), ("fast", steps * 10)):
        model = FlutterModel(_config(30, solver))
        model.step()
        pr = cProfile.Profile()
        pr.enable()
        for _ in range(k):
            model.step()
        pr.disable()
        print(f"\n-- cProfile, {k} steps of the {solver} engine (n = 240), by own time --")
        pstats.Stats(pr).sort_stats("tottime").print_stats(8)


def _machine() -> dict:
    return {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "library default"),
    }


def main(args) -> dict:
    t0 = time.perf_counter()
    res = {"machine": _machine(), "quick": bool(args.quick)}
    m = res["machine"]
    print(f"machine: {m['cpus']} CPUs, {m['platform']}, BLAS threads {m['blas_threads']}")
    sections = set(args.sections)
    if "a" in sections:
        print("\n(a) substeps per second at n = 240 (FlutterModel.step, U∞ = 1)")
        for lift in (True, False):
            a = bench_ratio(args.quick, compute_lift=lift)
            res["ratio" if lift else "ratio_no_lift"] = a
            print("  with the lift history (φ at every node):" if lift else "  without it (compute_lift=False):")
            print(f"    dense {a['dense_steps_per_s']:8.1f} steps/s  ({1e3 * a['dense_step_s']:.2f} ms)")
            print(f"    fast  {a['fast_steps_per_s']:8.1f} steps/s  ({1e3 * a['fast_step_s']:.3f} ms)")
            print(
                f"    fast / dense = {a['ratio']:.1f}x (wall; per-block range {a['ratio_range'][0]:.1f}-"
                f"{a['ratio_range'][1]:.1f}), {a['ratio_cpu']:.1f}x (CPU time)"
            )
    if "b" in sections:
        print("\n(b) cost per substep against n")
        sizes = [int(s) for s in args.sizes.split(",")]
        b = bench_scaling(args.quick, sizes)
        res["scaling"] = b
        print(f"\n  {'n':>5} {'dense ms':>10} {'fast ms':>9} {'ratio':>7} {'setup dense s':>14} {'setup fast s':>13}")
        for i, n in enumerate(b["n"]):
            d, f = b["dense_step_s"][i], b["fast_step_s"][i]
            sd, sf = b["dense_setup_s"][i], b["fast_setup_s"][i]
            print(f"  {n:5d} {1e3 * d:10.2f} {1e3 * f:9.3f} {d / f:7.1f} {sd:14.3f} {sf:13.3f}")
        for eng in ("dense", "fast"):
            if f"{eng}_exponent_240_960" in b:
                print(
                    f"  {eng}: cost ~ n^{b[f'{eng}_exponent_240_960']:.2f} between n = 240 and 960"
                    f" (least squares over n >= 240: n^{b[f'{eng}_exponent_fit']:.2f})"
                )
    if "c" in sections:
        print("\n(c) vector-env throughput")
        c = bench_vector_env(args.quick)
        res["vector_env"] = c
        _print_vector(c)
    if "d" in sections:
        print("\n(d) AeroSandbox inviscid solve")
        d = bench_aerosandbox(args.quick)
        res["aerosandbox"] = d
        print("  " + (d["skipped"] if "skipped" in d else f"n = {d['n']}: {1e3 * d['solve_s']:.1f} ms per solve"))
    res["total_s"] = time.perf_counter() - t0
    print(f"\ntotal {res['total_s']:.0f} s")
    if args.profile:
        profile_steps()
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
        print(f"wrote {args.json}")
    return res


if __name__ == "__main__":
    main(ARGS)
    sys.exit(0)
