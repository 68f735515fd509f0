#!/usr/bin/env python
"""Benchmarks of flutter-env: the flow engines, the batched envs, training and compile time.

Sections (``--sections``, default all):

(a) cost per substep of the dense reference and of the compiled fast path, for
    both flow models, at n = 120, 240, 480, 960 (the paper default airfoil with
    P = 15, 30, 60, 120 points per interval, n = 8 P), with the growth exponent
    fitted over n >= 240:
      quasi-steady: ``FlutterConfig(airfoil=..., solver="dense" | "fast")``, the
        paper model with the lift history, U∞ = 1;
      unsteady: the same airfoil and segment (moving knot 2) with
        ``aero="unsteady"`` (Kelvin wake, body-frame wake slots and far wake);
        and the v1 configuration (``flutter_env.envs.v1_config``: the NACA 0012
        typical section with its trailing-edge segment) at n = 120 and 240.
    dense = ``model.advance(k)`` on a ``solver="dense"`` config (numpy, the
    Python step per substep); fast = ``model.advance(k)`` on ``solver="fast"``
    (the compiled stepper, k substeps per call). Dense and fast blocks alternate;
    the ratio is taken block by block.
(b) batched env throughput: ``gym.make_vec(id, num_envs=N,
    vectorization_mode="vector_entry_point")`` for N = 1, 16, 64, 256, for
    AirfoilFlutter-v0 (n = 240, 10 substeps per env step), AirfoilFlutter-v1
    (n = 120, 20 substeps) and v1 at n_panels = 240, random actions, with the
    kernel thread pool at 1 and 2 threads (``flutter_env._numba.set_threads``,
    alternating blocks on the same vector env); aggregate substeps/s, v1 also in
    simulated limit-cycle periods per second, and the compiled kernel alone
    (``run.run(substeps, active)``, the stepper call inside ``venv.step``).
(c) env steps/s of one ``gym.make`` env (v0 and v1, alternating blocks).
(d) SB3 PPO training: env steps/s of ``PPO("MlpPolicy", VecNormalize(
    make_sb3_vec_env(id, n_envs=16)))`` with agents/hyperparams/ppo.yml's
    AirfoilFlutter-v0 settings (v1 has no entry there: the same settings), the
    share of it spent in the env, and the implied time for 163,840 steps.
(e) compile time: a subprocess with ``NUMBA_CACHE_DIR`` set to a fresh
    temporary directory runs the first call of every kernel family (stage by
    stage), then a second subprocess on the now warm cache runs the same
    stages; compile time = cold - warm, per stage.
(f) the wake models' cost per substep with an episode-long wake: the v1 section
    (``v1_config(n_panels=240)``: 190 panels after its regridding; Δt = 0.1, an episode = 800 time
    units = 8000 substeps) with the body-frame wake and its exponential far wake
    (the env default: fast and dense), the body-frame wake of 8000 explicit slots
    (the whole episode's wake, far_wake="none": fast and dense), and the
    Lagrangian wakes ("inertial", "free": the dense reference only; the fast
    path is the body-frame wake's), run over an episode first (with the
    far-wake merging), against the quasi-steady fast engine at n = 240.
(g) the fixed arithmetic of a substep, per environment on one thread, for v0
    (n = 240), v1 and v1 at n_panels = 240: the phases whose work the exact
    low-rank method fixes, each repeated alone by a compiled driver that calls
    the package's own helpers on the real structure and a displaced contour:
    the influence pairs of the moved panels (panel_columns + update_matrices),
    the changed node-potential pairs (potential_pair_change + scatter), the
    block products at a block of 16 (B_out·W and the n1² products: v0 only
    A·γ, the unsteady model B_u·b, A_u·γ and Q·γ), and for v1 the wake slots'
    influence at the moved points; against the whole compiled kernel per
    env-substep (N = 16: one block, one thread). Their sum bounds what two
    cores could reach if everything else cost nothing.
(h) the cost of a gust: one ``gym.make("AirfoilFlutterForcing-v1")`` env without a
    gust, with von Kármán turbulence (``gust="von_karman"``) and with a 1 - cos gust,
    blocks alternating, the ratio taken block by block; and the compiled kernel alone
    (``UnsteadyRun.run``, N = 16, 20 substeps) with and without a sampled gust.
(i) the transpiration engine against the exact one (``fidelity="transpiration"`` vs
    ``"exact"`` on AirfoilFlutterForcing-v1 with von Kármán turbulence, blocks alternating,
    ratios block by block): one ``gym.make`` env's step; the batched vector env at N = 256
    (2 kernel threads) and its compiled kernel alone; and the cold start (a subprocess with a
    fresh ``NUMBA_CACHE_DIR`` and ``FLUTTER_ENV_CACHE_DIR``: import, ``gym.make`` + ``reset`` +
    one ``step``, then the same in a second process on the warm caches) for the
    transpiration env, the exact one and AirfoilFlutter-v0, each in its own fresh cache.
(j) an AirfoilFlutterForcing-v2 env step against an AirfoilFlutterForcing-v1 step on the same
    engine (``fidelity="transpiration"``, von Kármán turbulence, v2's segment damping), random
    actions, blocks alternating, ratio block by block: one ``gym.make`` env and the batched
    vector env at N = 64 (v2's envs each at their own speed).
(k) an AirfoilFlutter-v2 env step (the flap on its own compiled path, ``models/unsteady/flap_fast``)
    against an AirfoilFlutter-v1 step on the transpiration engine with turbulence, as (j).

Timings on a shared machine are noisy: every figure is a median over
repeated blocks, compared things alternate block by block, ratios are taken
block by block. BLAS runs single-threaded unless ``--blas-threads`` says
otherwise (the dense reference's linear algebra is small, and BLAS threads
fight over the cores: a 10x slower dense step with OpenBLAS's default here).

    python scripts/benchmark.py --json bench.json --profile   # full run (~15-25 min)
    python scripts/benchmark.py --quick                        # a few minutes
    python scripts/benchmark.py --sections b --kernel-threads 1,2
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
import warnings


def _parse(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--quick", action="store_true", help="fewer steps and repeats (a few minutes)")
    p.add_argument("--json", metavar="PATH", help="write the results to PATH as JSON")
    p.add_argument(
        "--blas-threads",
        "--threads",
        dest="blas_threads",
        type=int,
        default=1,
        help="BLAS threads (default 1; 0 leaves the library default)",
    )
    p.add_argument("--kernel-threads", default="1,2", help="numba kernel thread counts for (b) (default 1,2)")
    p.add_argument("--profile", action="store_true", help="also profile a v1 vector-env step and a v1 substep")
    p.add_argument("--sizes", default="15,30,60,120", help="points per interval for (a) (n = 8 P)")
    p.add_argument("--sections", default="abcdefghijk", help="which sections to run, e.g. 'be' (default: abcdefghijk)")
    return p.parse_args(argv)


ARGS = _parse() if __name__ == "__main__" else None
if ARGS is not None and ARGS.blas_threads > 0:  # before numpy is imported
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(ARGS.blas_threads)

import numpy as np  # noqa: E402

from flutter_env.geometry import Airfoil  # noqa: E402
from flutter_env.models import FlutterConfig, FlutterModel  # noqa: E402

# a small start perturbation (below a quarter of the node spacing at n = 960)
PERTURBATION = 5e-4 + 2.5e-4j


def _median(x) -> float:
    return float(np.median(np.asarray(x, dtype=float)))


# -- (a) dense against fast, per substep ------------------------------------------------


def _paper_config(P: int, solver: str, aero: str) -> FlutterConfig:
    # the paper model at U∞ = 1 (its default airfoil, moving knot 2); a wide
    # displacement bound so that no run stops
    return FlutterConfig(
        airfoil=Airfoil.paper_default(points_per_interval=P), solver=solver, aero=aero, max_displacement=0.2
    )


def _start(model, case: str) -> None:
    if case == "v1":
        model.reset(section_state=(0.0, 0.06, 0.0, 0.0))
    else:
        model.reset(perturbation=PERTURBATION)


def _new_model(case: str, size: int, solver: str):
    t = time.perf_counter()
    if case == "v1":
        from flutter_env.envs import v1_config

        model = FlutterModel(v1_config(n_panels=size, solver=solver))
    else:
        model = FlutterModel(_paper_config(size, solver, case))
    _start(model, case)
    return model, time.perf_counter() - t


def _advance_block(model, case: str, steps: int) -> tuple[float, int]:
    """Wall seconds per substep of ``model.advance(steps)`` and the restarts a failed run needed."""
    restarts, done = 0, 0
    t = time.perf_counter()
    while done < steps:
        res = model.advance(steps - done)
        done += res.n_done
        if res.status != "ok":
            restarts += 1
            _start(model, case)
    return (time.perf_counter() - t) / steps, restarts


def bench_engines(case: str, sizes, quick: bool) -> dict:
    """(a) dense and fast cost per substep against n for one case ("quasi_steady",
    "unsteady": the paper airfoil with P per interval; "v1": v1_config(n_panels))."""
    out = {"case": case, "rows": []}
    repeats = 3 if quick else 7
    for size in sizes:
        dense, td = _new_model(case, size, "dense")
        fast, tf = _new_model(case, size, "fast")
        assert fast.compiled and not dense.compiled, (case, size)
        n = dense.base_nodes.size - 1
        # about the same wall time per block for each size (dense ~ n^2.2, fast ~ n)
        budget = 0.35 if quick else 1.0
        probe, _ = _advance_block(dense, case, 1)
        nd = max(1, int(budget / max(probe, 1e-6)))
        fprobe, _ = _advance_block(fast, case, 20)
        nf = max(20, int(0.3 * budget / max(fprobe, 1e-7)))
        d, f, restarts = [], [], 0
        for _ in range(repeats):
            wd, r1 = _advance_block(dense, case, nd)
            wf, r2 = _advance_block(fast, case, nf)
            d.append(wd)
            f.append(wf)
            restarts += r1 + r2
        d, f = np.array(d), np.array(f)
        row = {
            "n": int(n),
            "size": int(size),
            "dense_s": _median(d),
            "fast_s": _median(f),
            "ratio": _median(d / f),
            "ratio_range": [float((d / f).min()), float((d / f).max())],
            "dense_steps_per_block": nd,
            "fast_steps_per_block": nf,
            "dense_setup_s": td,
            "fast_setup_s": tf,
            "restarts": restarts,
        }
        out["rows"].append(row)
        print(
            f"  n = {n:4d}: dense {1e3 * row['dense_s']:9.3f} ms  fast {1e3 * row['fast_s']:8.4f} ms"
            f"  ratio {row['ratio']:7.1f}x ({row['ratio_range'][0]:.0f}-{row['ratio_range'][1]:.0f})",
            flush=True,
        )
    ns = np.array([r["n"] for r in out["rows"]], dtype=float)
    sel = ns >= 240
    for eng in ("dense", "fast"):
        t = np.array([r[f"{eng}_s"] for r in out["rows"]])
        if sel.sum() >= 2:
            out[f"{eng}_exponent"] = float(np.polyfit(np.log(ns[sel]), np.log(t[sel]), 1)[0])
    return out


def _print_engines(res: dict) -> None:
    if res["case"] == "v1":
        print("  (v1_config(n_panels=120 | 240) gives the regridded NACA 0012 with n = 102 | 190 panels)")
    print(f"\n  {'n':>5} {'dense ms':>10} {'fast ms':>9} {'fast/s':>8} {'ratio':>7} {'range':>11} {'setup d/f s':>12}")
    for r in res["rows"]:
        rng = f"{r['ratio_range'][0]:.0f}-{r['ratio_range'][1]:.0f}"
        print(
            f"  {r['n']:5d} {1e3 * r['dense_s']:10.3f} {1e3 * r['fast_s']:9.4f} {1 / r['fast_s']:8.0f}"
            f" {r['ratio']:7.1f} {rng:>11} {r['dense_setup_s']:5.2f}/{r['fast_setup_s']:<5.2f}"
        )
    if "dense_exponent" in res:
        print(f"  cost ~ n^p over n >= 240: dense p = {res['dense_exponent']:.2f}, fast p = {res['fast_exponent']:.2f}")


# -- (b) batched envs -------------------------------------------------------------------


VECTOR_CASES = (
    ("v0", "AirfoilFlutter-v0", {}),
    ("v1", "AirfoilFlutter-v1", {}),
    ("v1_n240", "AirfoilFlutter-v1", {"n_panels": 240}),
)


def _kernel_run(venv):
    """The compiled stepper's arrays inside a batched env (v0: the vector env's run; v1: its batch's)."""
    u = venv.unwrapped
    return u.batch.run if hasattr(u, "batch") else u._run


def _vector_block(venv, rng, N: int, budget: float, min_steps: int = 2) -> tuple[float, float, int]:
    """Env steps per wall second and per CPU second (all threads) over about ``budget`` s, and the episode ends."""
    steps, ends = 0, 0
    t, c = time.perf_counter(), time.process_time()
    while True:
        _, _, term, trunc, _ = venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
        ends += int(np.count_nonzero(term | trunc))
        steps += 1
        el = time.perf_counter() - t
        if steps >= min_steps and el >= budget:
            return N * steps / el, N * steps / max(time.process_time() - c, 1e-9), ends


def _kernel_block(run, N: int, S: int, budget: float) -> float:
    """Substeps/s of the compiled stepper alone: run.run(S, all active), as venv.step calls it."""
    active = np.ones(N, dtype=bool)
    done, calls = 0, 0
    t = time.perf_counter()
    while True:
        run.run(S, active)
        done += int(run.n_done.sum())
        calls += 1
        el = time.perf_counter() - t
        if calls >= 2 and el >= budget:
            return done / el


def bench_vector(quick: bool, threads, sizes=(1, 16, 64, 256), cases=VECTOR_CASES) -> dict:
    """(b) aggregate throughput of the batched envs, kernel threads alternating block by block."""
    import gymnasium as gym

    import flutter_env  # noqa: F401
    from flutter_env import _numba

    default_threads = _numba.get_threads()
    threads = [t for t in threads if 1 <= t <= _numba._available_cpus()]
    repeats = 2 if quick else 4
    block = 1.0 if quick else 2.0
    out = {"threads": threads, "default_threads": default_threads, "repeats": repeats, "cases": {}}
    for name, env_id, kw in cases:
        rows = []
        out["cases"][name] = {"id": env_id, "kwargs": kw, "rows": rows}
        for N in sizes:
            t = time.perf_counter()
            venv = gym.make_vec(
                env_id, num_envs=N, vectorization_mode="vector_entry_point", max_episode_steps=None, **kw
            )
            venv.reset(seed=0)
            setup = time.perf_counter() - t
            e0 = venv.unwrapped.envs[0]
            S, dt = int(e0.substeps), float(e0.config.dt)
            n = int(e0.config.airfoil.nodes.size - 1)
            period = float(e0.ref.period) if hasattr(e0, "ref") else None
            rng = np.random.default_rng(0)
            for _ in range(2):  # warm-up (first-call dispatch, the thread pool)
                venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
            env_rate = {th: [] for th in threads}
            env_cpu = {th: [] for th in threads}
            ends = 0
            for _ in range(repeats):
                for th in threads:
                    _numba.set_threads(th)
                    r, rc, e = _vector_block(venv, rng, N, block)
                    env_rate[th].append(r)
                    env_cpu[th].append(rc)
                    ends += e
            run = _kernel_run(venv)
            kern = {th: [] for th in threads}
            for _ in range(repeats):
                for th in threads:
                    _numba.set_threads(th)
                    kern[th].append(_kernel_block(run, N, S, 0.5 * block))
            _numba.set_threads(default_threads)
            venv.close()
            row = {"num_envs": N, "n": n, "substeps": S, "dt": dt, "setup_s": setup, "episode_ends": ends}
            if period is not None:
                row["period"] = period
            for th in threads:
                es = _median(env_rate[th])
                row[f"t{th}"] = {
                    "env_steps_per_s": es,
                    "substeps_per_s": S * es,
                    "substeps_per_cpu_s": S * _median(env_cpu[th]),
                    "kernel_substeps_per_s": _median(kern[th]),
                }
                if period is not None:
                    row[f"t{th}"]["periods_per_s"] = S * es * dt / period
            rows.append(row)
            best = max(row[f"t{th}"]["substeps_per_s"] for th in threads)
            print(f"  {name} N = {N:3d}: best {best:8.0f} substeps/s (setup {setup:.1f} s)", flush=True)
        for th in threads:
            r1 = [r for r in rows if r["num_envs"] == 1]
            rN = [r for r in rows if r["num_envs"] == max(sizes)]
            if r1 and rN:
                out["cases"][name][f"scaling_t{th}"] = (
                    rN[0][f"t{th}"]["substeps_per_s"] / r1[0][f"t{th}"]["substeps_per_s"]
                )
    return out


def _print_vector(b: dict) -> None:
    ths = b["threads"]
    print(f"  kernel threads {ths} alternating per block ({b['repeats']} blocks each); random actions")
    for name, c in b["cases"].items():
        rows = c["rows"]
        if not rows:
            continue
        r0 = rows[0]
        print(f"\n  {name}: {c['id']} {c['kwargs'] or ''} n = {r0['n']}, {r0['substeps']} substeps/env step")
        hdr = f"  {'N':>4}"
        for th in ths:
            hdr += f" {f'substeps/s {th}t':>15} {f'per CPU s {th}t':>15} {f'kernel {th}t':>10}"
        if "period" in r0:
            hdr += f" {'periods/s':>10}"
        hdr += f" {'setup s':>8} {'ends':>5}"
        print(hdr)
        for r in rows:
            line = f"  {r['num_envs']:4d}"
            for th in ths:
                x = r[f"t{th}"]
                line += (
                    f" {x['substeps_per_s']:15.0f} {x['substeps_per_cpu_s']:15.0f} {x['kernel_substeps_per_s']:10.0f}"
                )
            if "period" in r:
                line += f" {max(r[f't{th}']['periods_per_s'] for th in ths):10.2f}"
            line += f" {r['setup_s']:8.1f} {r['episode_ends']:5d}"
            print(line)
        sc = ", ".join(f"{th} threads {c[f'scaling_t{th}']:.2f}x" for th in ths if f"scaling_t{th}" in c)
        if "period" in r0:
            print(f"  limit-cycle period {r0['period']:.2f} time units = {r0['period'] / r0['dt']:.0f} substeps")
        print(f"  scaling N = 1 -> {rows[-1]['num_envs']} (aggregate substeps/s): {sc}")


# -- (c) single env ---------------------------------------------------------------------


def bench_single(quick: bool) -> dict:
    """(c) env steps/s of one gym.make env, v0 and v1 alternating block by block."""
    import gymnasium as gym

    import flutter_env  # noqa: F401

    envs = {"v0": gym.make("AirfoilFlutter-v0"), "v1": gym.make("AirfoilFlutter-v1")}
    rng = np.random.default_rng(0)
    for env in envs.values():
        env.reset(seed=0)
        for _ in range(3):
            env.step(env.action_space.sample())
    repeats = 3 if quick else 6
    block = 1.0 if quick else 2.0
    rates = {k: [] for k in envs}
    cpu = {k: [] for k in envs}
    for _ in range(repeats):
        for name, env in envs.items():
            steps = 0
            t, c = time.perf_counter(), time.process_time()
            while True:
                _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
                if term or trunc:
                    env.reset()
                steps += 1
                el = time.perf_counter() - t
                if el >= block:
                    break
            rates[name].append(steps / el)
            cpu[name].append(steps / max(time.process_time() - c, 1e-9))
    out = {}
    for name, env in envs.items():
        S = int(env.unwrapped.substeps)
        out[name] = {
            "env_steps_per_s": _median(rates[name]),
            "substeps": S,
            "range": [min(rates[name]), max(rates[name])],
            "env_steps_per_cpu_s": _median(cpu[name]),
        }
        out[name]["substeps_per_s"] = S * out[name]["env_steps_per_s"]
        env.close()
    return out


# -- (h) the cost of a gust -------------------------------------------------------------


def bench_gust(quick: bool) -> dict:
    """(h) a v1 env step and the compiled kernel with and without a gust, alternating blocks."""
    import gymnasium as gym

    import flutter_env  # noqa: F401
    from flutter_env.aero.inflow import Gust
    from flutter_env.envs import v1_config
    from flutter_env.models.unsteady import fast as uf

    envs = {
        "none": gym.make("AirfoilFlutterForcing-v1"),
        "von_karman": gym.make("AirfoilFlutterForcing-v1", gust="von_karman"),
        "one_minus_cosine": gym.make("AirfoilFlutterForcing-v1", gust="one_minus_cosine"),
    }
    rng = np.random.default_rng(0)
    for env in envs.values():
        env.reset(seed=0)
        env.step(env.action_space.sample())
    repeats = 4 if quick else 10
    steps = 10 if quick else 25
    times = {k: [] for k in envs}
    for _ in range(repeats):
        for name, env in envs.items():
            t = time.perf_counter()
            for _ in range(steps):
                _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 1).astype(np.float32))
                if term or trunc:
                    env.reset()
            times[name].append((time.perf_counter() - t) / steps)
    out = {"env": {}, "kernel": {}}
    base = np.asarray(times["none"])
    for name in envs:
        ratio = np.asarray(times[name]) / base
        out["env"][name] = {"s_per_step": _median(times[name]), "ratio": _median(ratio)}
        envs[name].close()
    # the kernel alone: N = 16 envs of one v1 model, with and without a sampled gust
    model = FlutterModel(v1_config())
    _start(model, "v1")
    N, S = 16, 20
    runs = {}
    for name in ("none", "sampled"):
        run = uf.UnsteadyRun(model, N)
        for e in range(N):
            run.load(e, model)
            if name == "sampled":
                run.set_gust(e, Gust.sampled(0.01 * rng.standard_normal(20_000), 0.1, origin=-4.0))
        runs[name] = run
    active = np.ones(N, dtype=bool)
    kt = {k: [] for k in runs}
    for run in runs.values():
        run.run(S, active)
    for _ in range(repeats):
        for name, run in runs.items():
            for e in range(N):  # the same start every block
                run.load(e, model)
            t = time.perf_counter()
            run.run(S, active)
            kt[name].append((time.perf_counter() - t) / (N * S))
    kb = np.asarray(kt["none"])
    for name in runs:
        out["kernel"][name] = {
            "us_per_env_substep": 1e6 * _median(kt[name]),
            "ratio": _median(np.asarray(kt[name]) / kb),
        }
    return out


def _print_gust(r: dict) -> None:
    for name, x in r["env"].items():
        print(f"  env step, gust {name:<17} {1e3 * x['s_per_step']:8.2f} ms   ratio to none {x['ratio']:.3f}")
    for name, x in r["kernel"].items():
        print(f"  kernel, gust {name:<20} {x['us_per_env_substep']:8.1f} us/env-substep   ratio {x['ratio']:.3f}")


# -- (d) PPO ----------------------------------------------------------------------------


def _ppo_settings() -> tuple[dict, dict, dict]:
    from agents.train import load_hyperparams

    path = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "agents", "hyperparams", "ppo.yml")
    hp = load_hyperparams(path, "AirfoilFlutter-v0")
    norm = hp.pop("normalize", None) or {}
    pk = hp.pop("policy_kwargs", None) or {}
    if isinstance(pk, str):
        pk = eval(pk, {"dict": dict})  # rl-zoo3 writes policy_kwargs as a Python expression
    for key in ("n_timesteps", "policy", "env_kwargs", "callback", "n_envs"):
        hp.pop(key, None)
    return hp, norm, pk


def bench_ppo(quick: bool, ids=("AirfoilFlutter-v0", "AirfoilFlutter-v1"), n_envs: int = 16) -> dict:
    """(d) SB3 PPO env steps/s on the batched SB3 VecEnv (16 envs), VecNormalize as in training."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnvWrapper, VecMonitor, VecNormalize

    from flutter_env.envs import make_sb3_vec_env

    class Timed(VecEnvWrapper):
        def __init__(self, venv):
            super().__init__(venv)
            self.seconds = 0.0

        def reset(self):
            return self.venv.reset()

        def step_async(self, actions):
            self._t = time.perf_counter()
            self.venv.step_async(actions)

        def step_wait(self):
            out = self.venv.step_wait()
            self.seconds += time.perf_counter() - self._t
            return out

    hp, norm, pk = _ppo_settings()
    rollout = n_envs * int(hp.get("n_steps", 2048))
    rollouts = 1 if quick else 2
    out = {"n_envs": n_envs, "hyperparameters": hp, "torch_threads": torch.get_num_threads(), "ids": {}}
    for env_id in ids:
        timed = Timed(VecMonitor(make_sb3_vec_env(env_id, n_envs=n_envs, seed=0)))
        venv = VecNormalize(timed, gamma=hp.get("gamma", 0.99), **norm)
        model = PPO("MlpPolicy", venv, seed=0, verbose=0, device="cpu", policy_kwargs=pk, **hp)
        total = rollouts * rollout
        timed.seconds = 0.0
        t, c = time.perf_counter(), time.process_time()
        model.learn(total_timesteps=total, progress_bar=False)
        wall = time.perf_counter() - t
        cpu = time.process_time() - c
        rate = model.num_timesteps / wall
        out["ids"][env_id] = {
            "timesteps": int(model.num_timesteps),
            "wall_s": wall,
            "env_steps_per_s": rate,
            "cpu_s": cpu,
            "env_steps_per_cpu_s": model.num_timesteps / cpu,
            "env_share": timed.seconds / wall,
            "env_only_steps_per_s": model.num_timesteps / timed.seconds,
            "time_163840_s": 163840 / rate,
        }
        venv.close()
        print(f"  {env_id}: {rate:.0f} env steps/s -> 163,840 steps in {163840 / rate / 60:.1f} min", flush=True)
    return out


# -- (e) compile time -------------------------------------------------------------------

_COMPILE_CHILD = r"""
import json, os, resource, sys, time, warnings
warnings.filterwarnings("ignore")
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
stages = []
def stage(name, fn):
    w, c = time.perf_counter(), cpu()
    fn()
    stages.append({"stage": name, "wall_s": time.perf_counter() - w, "cpu_s": cpu() - c})
def imports():
    global np, gym, FlutterConfig, FlutterModel, Airfoil
    import numpy as np, gymnasium as gym
    import flutter_env
    from flutter_env.fsi import FlutterConfig, FlutterModel
    from flutter_env.geometry import Airfoil
    import flutter_env.envs
def model(aero):
    m = FlutterModel(FlutterConfig(airfoil=Airfoil.paper_default(points_per_interval=15), aero=aero))
    m.reset(perturbation=1e-3); m.advance(3)
def single(env_id):
    e = gym.make(env_id); e.reset(seed=0); e.step(e.action_space.sample())
def vector(env_id):
    v = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point")
    v.reset(seed=0); v.step(v.action_space.sample())
t0 = time.perf_counter()
from numba.core import event
with event.install_recorder("numba:compile") as rec:
    stage("import", imports)
    for name, fn, arg in [("qs_model", model, "quasi_steady"), ("v0_env", single, "AirfoilFlutter-v0"),
                          ("v0_vector", vector, "AirfoilFlutter-v0"), ("unsteady_model", model, "unsteady"),
                          ("v1_env", single, "AirfoilFlutter-v1"), ("v1_vector", vector, "AirfoilFlutter-v1")]:
        stage(name, lambda: fn(arg))
# compile time per function, exclusive of the callees it compiled (numba's compile events)
own, stack = {}, []
for ts, ev in rec.buffer:
    d = ev.data["dispatcher"]
    f = d.py_func
    key = f.__module__ + ":" + f.__qualname__
    if ev.status == event.EventStatus.START:
        stack.append([key, ts, 0.0])
    else:
        k, t_start, inner = stack.pop()
        total = ts - t_start
        own[k] = own.get(k, 0.0) + total - inner
        if stack:
            stack[-1][2] += total
print(json.dumps({"stages": stages, "total_wall_s": time.perf_counter() - t0, "total_cpu_s": cpu(),
                  "functions": sorted(own.items(), key=lambda kv: -kv[1])}))
"""

COMPILE_STAGES = {
    "import": "import flutter_env, .fsi, .envs (numba itself, kernel modules' import-time work)",
    "qs_model": "quasi-steady FlutterModel.advance (fast engine + compiled stepper)",
    "v0_env": "gym.make('AirfoilFlutter-v0') reset + step",
    "v0_vector": "gym.make_vec v0 (N = 2) reset + step (batched path)",
    "unsteady_model": "unsteady FlutterModel.advance (unsteady compiled path)",
    "v1_env": "gym.make('AirfoilFlutter-v1') reset + step (includes its reference cycle)",
    "v1_vector": "gym.make_vec v1 (N = 2) reset + step",
}


def bench_compile() -> dict:
    """(e) first-import compile time with an empty NUMBA_CACHE_DIR, then the same on the warm cache."""
    out = {}
    with tempfile.TemporaryDirectory(prefix="flutter-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONWARNINGS="ignore")
        for label in ("cold", "warm"):
            t = time.perf_counter()
            p = subprocess.run(
                [sys.executable, "-c", _COMPILE_CHILD], env=env, capture_output=True, text=True, timeout=1800
            )
            wall = time.perf_counter() - t
            if p.returncode != 0:
                out[label] = {"error": p.stderr[-2000:]}
                print(f"  {label}: failed\n{p.stderr[-2000:]}")
                continue
            res = json.loads(p.stdout.strip().splitlines()[-1])
            res["process_wall_s"] = wall
            out[label] = res
            print(f"  {label} cache: {res['total_wall_s']:.1f} s wall, {res['total_cpu_s']:.1f} s CPU", flush=True)
        out["cache_files"] = sum(len(f) for _, _, f in os.walk(cache))
    return out


def _print_compile(e: dict) -> None:
    if "stages" not in e.get("cold", {}) or "stages" not in e.get("warm", {}):
        return
    print(f"\n  {'stage':<15} {'cold wall':>10} {'cold CPU':>9} {'warm wall':>10} {'compile':>8}  what")
    for c, w in zip(e["cold"]["stages"], e["warm"]["stages"], strict=True):
        print(
            f"  {c['stage']:<15} {c['wall_s']:10.2f} {c['cpu_s']:9.2f} {w['wall_s']:10.2f}"
            f" {c['wall_s'] - w['wall_s']:8.2f}  {COMPILE_STAGES[c['stage']]}"
        )
    funcs = e["cold"].get("functions", [])
    if funcs:
        tot = sum(t for _, t in funcs)
        by_mod = {}
        for name, t in funcs:
            mod = name.split(":", 1)[0]
            by_mod[mod] = by_mod.get(mod, 0.0) + t
        print(f"\n  numba compile events (wall, exclusive of callees): {tot:.1f} s, {len(funcs)} functions; by module:")
        for mod, t in sorted(by_mod.items(), key=lambda kv: -kv[1])[:8]:
            print(f"    {t:7.2f} s  {mod}")
        print("  slowest functions:")
        for name, t in funcs[:10]:
            print(f"    {t:7.2f} s  {name}")
    cw, ww = e["cold"]["total_wall_s"], e["warm"]["total_wall_s"]
    print(f"  {'total':<15} {cw:10.2f} {e['cold']['total_cpu_s']:9.2f} {ww:10.2f} {cw - ww:8.2f}")
    print(f"  (cache files written: {e['cache_files']})")


# -- (f) the wake models ---------------------------------------------------------------

WAKE_CASES = (
    ("body, far wake (env default)", "fast", {}),
    ("body, far wake (env default)", "dense", {}),
    ("body, 8000 slots", "fast", {"wake_slots": 8000, "far_wake": "none"}),
    ("body, 8000 slots", "dense", {"wake_slots": 8000, "far_wake": "none"}),
    ("inertial", "dense", {"wake": "inertial"}),
    ("free", "dense", {"wake": "free"}),
)


def bench_wakes(quick: bool) -> dict:
    """(f) seconds per substep of each wake model at n = 240 after an episode (quick: 1/8 of one)."""
    from flutter_env.envs import v1_config

    episode = 1000 if quick else 8000  # substeps of Δt = 0.1
    rows = []
    qs, _ = _new_model("quasi_steady", 30, "fast")
    qs.advance(50)
    qs_cost = _median([_advance_block(qs, "quasi_steady", 200)[0] for _ in range(3)])
    for label, solver, kw in WAKE_CASES:
        cfg = v1_config(n_panels=240, solver=solver, **kw)
        model = FlutterModel(cfg)
        _start(model, "v1")
        lagrangian = cfg.wake != "body"
        t = time.perf_counter()
        if lagrangian:  # the wake's length, and its cost, grow over the episode
            res = model.advance(episode)
            if res.status != "ok":
                raise RuntimeError(f"(f) {label}: the episode stopped: {res.message}")
        else:
            model.advance(20)
        pre = time.perf_counter() - t
        k = 20 if (solver == "dense" and "wake_slots" in kw) else (50 if solver == "dense" else 2000)
        blocks = [_advance_block(model, "v1", k) for _ in range(3)]
        if any(restarts for _, restarts in blocks):  # a restart empties the wake: the cost would be too low
            raise RuntimeError(f"(f) {label}: a run failed during the timing blocks")
        cost = _median([c for c, _ in blocks])
        flow = getattr(model, "flow", None)
        n_w = int(flow.state.wake_G.size) if flow is not None and hasattr(flow, "state") else cfg.wake_slots
        n = int(model.base_nodes.size - 1)
        rows.append(
            {"wake": label, "solver": solver, "s_per_substep": cost, "wake_elements": n_w, "n": n, "prerun_s": pre}
        )
        print(
            f"  {label:<30} {solver:<5} {1e3 * cost:9.3f} ms/substep  (n = {n}, wake elements {n_w};"
            f" {cost / qs_cost:7.1f}x the quasi-steady fast engine)",
            flush=True,
        )
    print(f"  quasi-steady fast engine, paper model n = 240: {1e3 * qs_cost:.3f} ms/substep")
    return {"episode_substeps": episode, "quasi_steady_fast_s_per_substep": qs_cost, "rows": rows}


# -- profile ----------------------------------------------------------------------------


def _kernel_us(config, N: int = 16, S: int = 20, repeats: int = 5) -> dict:
    """Median µs per env-substep of the unsteady compiled kernel alone (UnsteadyRun.run, N envs, S substeps)."""
    from flutter_env.models.unsteady import fast as uf

    model = FlutterModel(config)
    _start(model, "v1" if config.structure == "typical_section" else "unsteady")
    run = uf.UnsteadyRun(model, N)
    for e in range(N):
        run.load(e, model)
    active = np.ones(N, dtype=bool)
    run.run(S, active)
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        run.run(S, active)
        ts.append((time.perf_counter() - t) / int(max(run.n_done.sum(), 1)))
    st = run.engine.st
    return {
        "us_per_env_substep": 1e6 * _median(ts),
        "n": int(model.base_nodes.size - 1),
        "rank": int(st.R.size + st.C.size),  # |R| (panel rows + the Kutta row) + |C|
        "moved_nodes": int(st.M.size),
        "wake_slots": int(run.G.shape[1]),
        "refinements": float(run.stats[:, 2].sum()),
        "fallbacks": int(np.count_nonzero(run.status != uf.STATUS_OK)),
    }


def profile_v1(quick: bool, N: int = 64) -> dict:
    """Where a v1 substep's time goes: cProfile of the batched env step (the Python
    share against the compiled call), then the compiled kernel alone under variations
    of the configuration (wake slots, far wake, n, the segment's rank)."""
    import cProfile
    import io
    import pstats

    import gymnasium as gym

    import flutter_env  # noqa: F401
    from flutter_env.envs import v1_config

    steps = 5 if quick else 15
    venv = gym.make_vec(
        "AirfoilFlutter-v1", num_envs=N, vectorization_mode="vector_entry_point", max_episode_steps=None
    )
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
    pr = cProfile.Profile()
    pr.enable()
    for _ in range(steps):
        venv.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
    pr.disable()
    venv.close()
    s = io.StringIO()
    st = pstats.Stats(pr, stream=s).strip_dirs()  # no machine paths in the output
    st.sort_stats("tottime").print_stats(10)
    total = st.total_tt
    runb = sum(v[3] for k, v in st.stats.items() if k[2] == "run_blocks")
    print(f"\n-- cProfile: {steps} steps of the v1 vector env, N = {N} (by own time) --")
    print("\n".join(line for line in s.getvalue().splitlines() if line.strip())[-2500:])
    print(
        f"  the compiled stepper call (run_blocks, cumulative) {runb:.2f} s of {total:.2f} s"
        f" = {100 * runb / total:.0f} % of the env step"
    )
    variants = [
        ("v1 default (n_panels 120)", v1_config()),
        ("v1, wake_slots = 10", v1_config(wake_slots=10)),
        ("v1, wake_slots = 80", v1_config(wake_slots=80)),
        ("v1, far_wake = none", v1_config(far_wake="none")),
        ("v1, n_panels 240", v1_config(n_panels=240)),
        ("paper segment, P = 15", _paper_config(15, "fast", "unsteady")),
        ("paper segment, P = 30", _paper_config(30, "fast", "unsteady")),
    ]
    rows = []
    print("\n-- the unsteady compiled kernel alone (UnsteadyRun.run, N = 16, 20 substeps per call) --")
    print(f"  {'configuration':<28} {'us/env-substep':>14} {'n':>4} {'rank':>5} {'moved nodes':>11} {'slots':>6}")
    for label, cfg in variants:
        r = _kernel_us(cfg, repeats=3 if quick else 7)
        r["label"] = label
        rows.append(r)
        print(
            f"  {label:<28} {r['us_per_env_substep']:14.1f} {r['n']:4d} {r['rank']:5d}"
            f" {r['moved_nodes']:11d} {r['wake_slots']:6d}",
            flush=True,
        )
    return {"N": N, "steps": steps, "total_s": total, "run_blocks_cum_s": runb, "kernel_variants": rows}


# -- (g) where a substep's time goes: the kernels' fixed arithmetic ---------------------


def _phase_kernels():
    """Compiled drivers that repeat one phase of a substep ``reps`` times on a real structure
    (the package's own helpers, called as the steppers call them)."""
    import numba

    from flutter_env._dense import copy2, rows_dot
    from flutter_env.aero.lowrank_potential import potential_pair_change, scatter_potential_change
    from flutter_env.aero.lowrank_update import panel_columns, update_matrices
    from flutter_env.models.unsteady.kernel import _slot_potential, _slot_velocity

    # the package's kernel options (flutter_env._numba), without the cache: this file is not a kernel module
    njit = functools.partial(numba.njit, error_model="numpy", nogil=True)

    @njit
    def geometry(reps, nodes, st, base, b, work):
        ax, ay, cex, cey, L, D_R, WT, db_R, ZW, Z, K, Kinv, v, w, res, Ag, ta, tb, tmp, tmp2, rowtab, coltab = work
        for _ in range(reps):
            panel_columns(nodes, st.R, base[0], base[1], base[2], base[3], base[4], ax, ay, cex, cey, L)
            update_matrices(nodes, st, ax, ay, cex, cey, L, 0.0j, b, D_R, WT, db_R, ta, tb, rowtab, coltab)

    @njit
    def potentials(reps, nodes, gamma, st, base, pwork, phi_fs, dphi):
        ax, ay, cex, cey, L, ap_cand, args, qa, qb, arg_e, buf, nwork = pwork
        panel_columns(nodes, st.R, base[0], base[1], base[2], base[3], base[4], ax, ay, cex, cey, L)
        copy2(args, st.pbase)  # once, as the steppers do (the changed pairs' arguments are rewritten each time)
        for _ in range(reps):
            potential_pair_change(nodes, gamma, st, ax, ay, cex, cey, L, ap_cand, args, qa, qb, arg_e, buf, nwork)
            scatter_potential_change(nodes, gamma, st, qa, qb, 0.0j, phi_fs, dphi)

    @njit
    def products(reps, B_out, WT, ZW, mats, V, out):
        for _ in range(reps):
            rows_dot(B_out, WT, ZW)
            for i in range(mats.shape[0]):
                rows_dot(mats[i], V, out)

    @njit
    def slots(reps, zc, zn, wa, wb):
        acc = 0.0j
        for _ in range(reps):
            for j in range(zc.size):
                for w in range(wa.size):
                    acc += _slot_velocity(zc[j].real, zc[j].imag, wa[w].real, wa[w].imag, wb[w].real, wb[w].imag)
            for j in range(zn.size):
                for w in range(wa.size):
                    acc += _slot_potential(zn[j].real, zn[j].imag, wa[w].real, wa[w].imag, wb[w].real, wb[w].imag)
        return acc

    return geometry, potentials, products, slots


def _per_call_us(fn, args, reps: int, repeats: int) -> float:
    fn(1, *args)  # compile
    ts = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn(reps, *args)
        ts.append((time.perf_counter() - t) / reps)
    return 1e6 * _median(ts)


def bench_floor(quick: bool) -> dict:
    """(g) Per substep of one environment (one thread): the time of the phases whose arithmetic
    the exact low-rank method fixes (the influence pairs of the moved panels, the node-potential
    pairs, the block products at a block of 16, the wake slots at the moved points), against
    the whole compiled kernel per env-substep (N = 16, one block, one thread)."""
    import gymnasium as gym

    import flutter_env.envs  # noqa: F401
    from flutter_env._numba import get_threads, set_threads
    from flutter_env.aero.lowrank_potential import potential_workspace
    from flutter_env.aero.lowrank_update import update_workspace
    from flutter_env.envs import v1_config
    from flutter_env.models.quasi_steady import stepper
    from flutter_env.models.unsteady.fast import UnsteadyEngine

    geometry, potentials, products, slots = _phase_kernels()
    reps, repeats = (200, 3) if quick else (1000, 5)
    nb = stepper.BLOCK
    rng = np.random.default_rng(0)
    out = {}
    threads = get_threads()
    set_threads(1)
    try:
        cases = [("v0", "AirfoilFlutter-v0", None), ("v1", None, 120), ("v1_n240", None, 240)]
        for name, env_id, npan in cases:
            if env_id is not None:
                env = gym.make(env_id)
                env.reset(seed=0)
                model = env.unwrapped.model
                engine = model.engine
                sq = st = stepper.displaced_structure(model, engine)
                # the quasi-steady stepper's right-hand side is fixed (γ₀ = B b precomputed) and its
                # lift reads Qᵀ W γ (a fixed vector): its only n1² product per substep is the guard's A·γ
                mats, base = np.ascontiguousarray(engine.A[None]), engine.panel_base
                wa = None
                venv = gym.make_vec(env_id, num_envs=nb, vectorization_mode="vector_entry_point")
                venv.reset(seed=0)
                kernel = 1e6 / _kernel_block(_kernel_run(venv), nb, 10, 2.0 if quick else 5.0)
                venv.close()
            else:
                model = FlutterModel(v1_config(n_panels=npan))
                ue = UnsteadyEngine(model)
                st, sq = ue.st, ue.st_qs
                g = ue.geo
                # y = B_u b_u (the right-hand side changes), A_u·γ (the guard), Q·γ (the potentials)
                mats, base = np.ascontiguousarray(np.stack([g.B_u, g.A_u, g.Q])), g.panel_base
                wa, wb = g.wa, g.wb
                kernel = _kernel_us(v1_config(n_panels=npan), N=nb, repeats=repeats)["us_per_env_substep"]
            bound = model.config.displacement_bound
            nodes = model.nodes_for(model.xi_star + 0.3 * bound * model._undeformed_inward)
            n1 = nodes.size
            gamma = rng.standard_normal(n1)
            work = update_workspace(sq, n1)
            t_geo = _per_call_us(geometry, (nodes, sq, base, np.zeros(n1), work), reps, repeats)
            t_pot = _per_call_us(
                potentials,
                (nodes, gamma, sq, base, potential_workspace(sq, n1 - 1), np.zeros(n1), np.zeros(n1)),
                reps,
                repeats,
            )
            c, m = st.C.size, st.rows_out.size
            WT = rng.standard_normal((nb * c, m))
            V = rng.standard_normal((nb, n1))
            t_prod = (
                _per_call_us(
                    products,
                    (st.B_out, WT, np.empty((n1, nb * c)), mats, V, np.empty((n1, nb))),
                    max(reps // nb, 10),
                    repeats,
                )
                / nb
            )
            row = {
                "n": int(n1 - 1),
                "rank": int(st.R.size + c),
                "moved_nodes": int(st.M.size),
                # the work counts: normal-velocity pairs of update_matrices (the rows R against every
                # panel, the other rows against the panels R) and the changed node-potential pairs
                "normal_pairs": int(sq.R.size * (n1 - 1) + sq.R.size * sq.rows_out.size),
                "potential_pairs": int(sq.pq.size),
                "geometry_us": t_geo,
                "potential_pairs_us": t_pot,
                "products_us": t_prod,
                "kernel_us": kernel,
            }
            fixed = t_geo + t_pot + t_prod
            if wa is not None:
                R_p = sq.R
                zc = 0.5 * (nodes[R_p] + nodes[R_p + 1])
                zn = nodes[st.M]
                row["slots_us"] = _per_call_us(slots, (zc, zn, wa, wb), reps, repeats)
                row["slot_evaluations"] = int((zc.size + zn.size) * wa.size)
                fixed += row["slots_us"]
            row["fixed_us"] = fixed
            row["fixed_share"] = fixed / kernel
            row["ceiling_2_cores"] = 2e6 / fixed
            row["kernel_2_cores"] = 2e6 / kernel
            out[name] = row
            print(
                f"  {name:8s} n = {row['n']:3d}, rank {row['rank']:2d} ({row['normal_pairs']} normal pairs,"
                f" {row['potential_pairs']} potential pairs"
                + (f", {row['slot_evaluations']} slot evaluations" if "slot_evaluations" in row else "")
                + ")\n"
                f"           geometry {t_geo:6.1f} µs, potential pairs"
                f" {t_pot:6.1f}, products {t_prod:6.1f}"
                + (f", wake slots {row['slots_us']:6.1f}" if "slots_us" in row else "")
                + f" = {fixed:6.1f} µs fixed; whole kernel {kernel:6.1f} µs ({100 * row['fixed_share']:.0f} %);"
                f" 2 cores: at most {row['ceiling_2_cores']:,.0f} substeps/s if all else were free"
                f" (the kernel now: {row['kernel_2_cores']:,.0f})",
                flush=True,
            )
    finally:
        set_threads(threads)
    return out


def _machine() -> dict:
    import numba

    m = {
        "python": platform.python_version(),
        "numpy": np.__version__,
        "numba": numba.__version__,
        "platform": platform.platform(),
        "cpus": os.cpu_count(),
        "processor": platform.processor() or platform.machine(),
        "blas_threads": os.environ.get("OPENBLAS_NUM_THREADS", "library default"),
    }
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    m["cpu_model"] = line.split(":", 1)[1].strip()
                    break
        m["load_average"] = list(os.getloadavg())
    except OSError:
        pass
    return m


# -- (i) the transpiration engine ------------------------------------------------------

_START_CHILD = r"""
import json, sys, time, warnings
warnings.filterwarnings("ignore")
t0 = time.perf_counter()
import numpy as np, gymnasium as gym
import flutter_env
t1 = time.perf_counter()
env = gym.make(sys.argv[1], **json.loads(sys.argv[2]))
env.reset(seed=0)
env.step(env.action_space.sample())
t2 = time.perf_counter()
print(json.dumps({"import_s": t1 - t0, "make_reset_step_s": t2 - t1, "total_s": t2 - t0}))
"""

START_CASES = (
    ("v1 forcing, transpiration", "AirfoilFlutterForcing-v1", {"fidelity": "transpiration"}),
    ("v1 forcing, exact", "AirfoilFlutterForcing-v1", {}),
    ("v0", "AirfoilFlutter-v0", {}),
)


def bench_start() -> dict:
    """Cold (fresh caches) and warm start of one env per case, each case in its own caches."""
    out = {}
    for name, env_id, kw in START_CASES:
        with tempfile.TemporaryDirectory(prefix="flutter-start-") as cache:
            env = dict(
                os.environ,
                NUMBA_CACHE_DIR=os.path.join(cache, "numba"),
                FLUTTER_ENV_CACHE_DIR=os.path.join(cache, "ref"),
                PYTHONWARNINGS="ignore",
            )
            row = {}
            for label in ("cold", "warm"):
                t = time.perf_counter()
                p = subprocess.run(
                    [sys.executable, "-c", _START_CHILD, env_id, json.dumps(kw)],
                    env=env,
                    capture_output=True,
                    text=True,
                    timeout=1800,
                )
                if p.returncode != 0:
                    row[label] = {"error": p.stderr[-2000:]}
                    continue
                row[label] = json.loads(p.stdout.strip().splitlines()[-1])
                row[label]["process_s"] = time.perf_counter() - t
            out[name] = row
            c, w = row.get("cold", {}), row.get("warm", {})
            print(
                f"  {name}: cold {c.get('total_s', float('nan')):.1f} s (make+reset+step"
                f" {c.get('make_reset_step_s', float('nan')):.1f} s), warm {w.get('total_s', float('nan')):.2f} s",
                flush=True,
            )
    return out


def bench_transpiration(quick: bool) -> dict:
    """(i) the transpiration engine's speed against the exact engine's, in the same run."""
    import gymnasium as gym

    import flutter_env  # noqa: F401
    from flutter_env import _numba

    repeats = 2 if quick else 4
    block = 1.0 if quick else 2.5
    kw = {"gust": "von_karman"}
    out = {"kwargs": kw, "repeats": repeats}
    # one env
    envs = {f: gym.make("AirfoilFlutterForcing-v1", fidelity=f, **kw) for f in ("exact", "transpiration")}
    rng = np.random.default_rng(0)
    for e in envs.values():
        e.reset(seed=0)
        e.step(np.array([0.3], dtype=np.float32))
    ms = {f: [] for f in envs}
    for _ in range(repeats):
        for f, e in envs.items():
            steps, t = 0, time.perf_counter()
            while time.perf_counter() - t < 0.5 * block:
                _, _, term, trunc, _ = e.step(np.array([0.5 * rng.uniform(-1, 1)], dtype=np.float32))
                steps += 1
                if term or trunc:
                    e.reset(seed=steps)
            ms[f].append(1e3 * (time.perf_counter() - t) / steps)
    ratios = [a / b for a, b in zip(ms["exact"], ms["transpiration"], strict=True)]
    out["single"] = {
        "exact_ms": _median(ms["exact"]),
        "transpiration_ms": _median(ms["transpiration"]),
        "ratio": _median(ratios),
    }
    print(
        f"  one env: exact {out['single']['exact_ms']:.2f} ms, transpiration {out['single']['transpiration_ms']:.2f}"
        f" ms per env step (20 substeps): x{out['single']['ratio']:.1f}",
        flush=True,
    )
    # N = 256, 2 kernel threads (actions within half the range: the transpiration engine's validity)
    N = 256
    threads = min(2, _numba._available_cpus())
    default_threads = _numba.get_threads()
    _numba.set_threads(threads)
    venvs = {}
    for f in ("exact", "transpiration"):
        v = gym.make_vec(
            "AirfoilFlutterForcing-v1",
            num_envs=N,
            vectorization_mode="vector_entry_point",
            max_episode_steps=None,
            fidelity=f,
            **kw,
        )
        v.reset(seed=0)
        for _ in range(2):
            v.step((0.5 * rng.uniform(-1, 1, (N, 1))).astype(np.float32))
        venvs[f] = v
    env_rate = {f: [] for f in venvs}
    kern_rate = {f: [] for f in venvs}
    for _ in range(repeats):
        for f, v in venvs.items():
            steps, t = 0, time.perf_counter()
            while steps < 2 or time.perf_counter() - t < block:
                v.step((0.5 * rng.uniform(-1, 1, (N, 1))).astype(np.float32))
                steps += 1
            env_rate[f].append(20 * N * steps / (time.perf_counter() - t))
        for f, v in venvs.items():
            kern_rate[f].append(_kernel_block(_kernel_run(v), N, 20, 0.5 * block))
    for v in venvs.values():
        v.close()
    _numba.set_threads(default_threads)
    out["batched"] = {
        "num_envs": N,
        "threads": threads,
        "env_substeps_per_s": {f: _median(r) for f, r in env_rate.items()},
        "kernel_substeps_per_s": {f: _median(r) for f, r in kern_rate.items()},
        "env_ratio": _median([a / b for a, b in zip(env_rate["transpiration"], env_rate["exact"], strict=True)]),
        "kernel_ratio": _median([a / b for a, b in zip(kern_rate["transpiration"], kern_rate["exact"], strict=True)]),
        "env_range": {f: [min(r), max(r)] for f, r in env_rate.items()},
    }
    b = out["batched"]
    print(
        f"  N = {N} ({threads} threads): env exact {b['env_substeps_per_s']['exact']:.0f}, transpiration"
        f" {b['env_substeps_per_s']['transpiration']:.0f} substeps/s (x{b['env_ratio']:.2f}); kernel alone"
        f" exact {b['kernel_substeps_per_s']['exact']:.0f}, transpiration"
        f" {b['kernel_substeps_per_s']['transpiration']:.0f} (x{b['kernel_ratio']:.2f})",
        flush=True,
    )
    out["start"] = bench_start()
    return out


def bench_v2(quick: bool) -> dict:
    """(j) an AirfoilFlutterForcing-v2 env step against an AirfoilFlutterForcing-v1 step on the same
    engine (transpiration) with the same turbulence, blocks alternating: one env, and N = 64 batched."""
    v1_kw = {"fidelity": "transpiration", "gust": "von_karman", "segment_damping": 5.0}
    return bench_pair(quick, "AirfoilFlutterForcing-v1", v1_kw, "AirfoilFlutterForcing-v2")


def bench_flap_v2(quick: bool) -> dict:
    """(k) an AirfoilFlutter-v2 env step (the flap on its compiled path) against an AirfoilFlutter-v1
    step on the transpiration engine with turbulence, blocks alternating: one env, and N = 64 batched."""
    v1_kw = {"fidelity": "transpiration", "gust": "von_karman"}
    return bench_pair(quick, "AirfoilFlutter-v1", v1_kw, "AirfoilFlutter-v2")


def bench_pair(quick: bool, v1_id: str, v1_kw: dict, v2_id: str) -> dict:
    """A v2 id's env step against a v1 id's (``v1_kw`` its arguments), random actions, blocks
    alternating, ratios block by block: one ``gym.make`` env, and the vector envs at N = 64."""
    import gymnasium as gym

    import flutter_env  # noqa: F401

    repeats = 2 if quick else 5
    block = 1.0 if quick else 2.5
    rng = np.random.default_rng(0)
    out = {"v1_id": v1_id, "v2_id": v2_id, "v1_kwargs": v1_kw, "repeats": repeats}
    envs = {"v1": gym.make(v1_id, **v1_kw), "v2": gym.make(v2_id)}
    for e in envs.values():
        e.reset(seed=0)
        e.step(np.array([0.3], dtype=np.float32))
    ms = {k: [] for k in envs}
    for _ in range(repeats):
        for k, e in envs.items():
            steps, t = 0, time.perf_counter()
            while time.perf_counter() - t < 0.5 * block:
                _, _, term, trunc, _ = e.step(np.array([rng.uniform(-1, 1)], dtype=np.float32))
                steps += 1
                if term or trunc:
                    e.reset(seed=steps)
            ms[k].append(1e3 * (time.perf_counter() - t) / steps)
    out["single"] = {
        "v1_ms": _median(ms["v1"]),
        "v2_ms": _median(ms["v2"]),
        "ratio": _median([b / a for a, b in zip(ms["v1"], ms["v2"], strict=True)]),
    }
    N = 64
    venvs = {
        "v1": gym.make_vec(v1_id, num_envs=N, vectorization_mode="vector_entry_point", **v1_kw),
        "v2": gym.make_vec(v2_id, num_envs=N, vectorization_mode="vector_entry_point"),
    }
    for v in venvs.values():
        v.reset(seed=0)
        v.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
    rate = {k: [] for k in venvs}
    for _ in range(repeats):
        for k, v in venvs.items():
            steps, t = 0, time.perf_counter()
            while steps < 2 or time.perf_counter() - t < block:
                v.step(rng.uniform(-1, 1, (N, 1)).astype(np.float32))
                steps += 1
            rate[k].append(N * steps / (time.perf_counter() - t))
    for v in venvs.values():
        v.close()
    out["batched"] = {
        "num_envs": N,
        "env_steps_per_s": {k: _median(r) for k, r in rate.items()},
        "cost_ratio": _median([a / b for a, b in zip(rate["v1"], rate["v2"], strict=True)]),
    }
    b = out["batched"]
    print(
        f"  one env: v1 {out['single']['v1_ms']:.2f} ms, v2 {out['single']['v2_ms']:.2f} ms per env step:"
        f" v2/v1 x{out['single']['ratio']:.2f}; N = {N}: v1 {b['env_steps_per_s']['v1']:.0f}, v2"
        f" {b['env_steps_per_s']['v2']:.0f} env steps/s: v2/v1 cost x{b['cost_ratio']:.2f}",
        flush=True,
    )
    return out


def _target(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main(args) -> dict:
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    warnings.filterwarnings("ignore", message="Mean of empty slice")
    t0 = time.perf_counter()
    res = {"machine": _machine(), "quick": bool(args.quick), "command": " ".join(sys.argv)}
    m = res["machine"]
    print(
        f"machine: {m['cpus']} CPUs ({m.get('cpu_model', m['processor'])}), {m['platform']}, python {m['python']},"
        f" numpy {m['numpy']}, numba {m['numba']}, BLAS threads {m['blas_threads']},"
        f" load {m.get('load_average', '?')}"
    )
    sections = set(args.sections)
    sizes = [int(s) for s in args.sizes.split(",")]

    def save():  # after every section: a later failure keeps what was measured
        if args.json:
            with open(args.json, "w") as fh:
                json.dump(res, fh, indent=2)

    if "a" in sections:
        res["engines"] = {}
        for case, label in (("quasi_steady", "quasi-steady"), ("unsteady", "unsteady (paper segment)")):
            print(f"\n(a) {label}: dense vs fast per substep (model.advance, paper default airfoil, U∞ = 1)")
            res["engines"][case] = bench_engines(case, sizes, args.quick)
            _print_engines(res["engines"][case])
        print("\n(a) unsteady, the v1 configuration (v1_config(n_panels=n)): dense vs fast per substep")
        res["engines"]["v1"] = bench_engines("v1", [120, 240], args.quick)
        _print_engines(res["engines"]["v1"])
        save()
    if "b" in sections:
        print("\n(b) batched envs: aggregate substeps per second")
        threads = [int(t) for t in args.kernel_threads.split(",")]
        res["vector"] = bench_vector(args.quick, threads)
        _print_vector(res["vector"])
        save()
    if "c" in sections:
        print("\n(c) one gym.make env")
        res["single"] = bench_single(args.quick)
        for name, r in res["single"].items():
            print(
                f"  {name}: {r['env_steps_per_s']:.1f} env steps/s ({r['range'][0]:.0f}-{r['range'][1]:.0f})"
                f" = {r['substeps_per_s']:.0f} substeps/s ({r['substeps']} per env step);"
                f" {r['env_steps_per_cpu_s']:.1f} env steps per CPU second"
            )
        save()
    if "d" in sections:
        print("\n(d) SB3 PPO training (16 batched envs, VecNormalize, ppo.yml's v0 settings)")
        res["ppo"] = bench_ppo(args.quick)
        for env_id, r in res["ppo"]["ids"].items():
            print(
                f"  {env_id}: {r['timesteps']} steps in {r['wall_s']:.1f} s = {r['env_steps_per_s']:.0f} env steps/s;"
                f" {r['env_steps_per_cpu_s']:.0f} per CPU second;"
                f" env {100 * r['env_share']:.0f} % of the wall time ({r['env_only_steps_per_s']:.0f} steps/s alone);"
                f" 163,840 steps -> {r['time_163840_s'] / 60:.1f} min"
            )
        save()
    if "e" in sections:
        print("\n(e) compile time (fresh NUMBA_CACHE_DIR, then the same stages on the warm cache)")
        res["compile"] = bench_compile()
        _print_compile(res["compile"])
        save()
    if "f" in sections:
        print("\n(f) wake models, an episode-long wake (v1 section at n_panels = 240, dt = 0.1)")
        res["wakes"] = bench_wakes(args.quick)
        save()
    if "g" in sections:
        print("\n(g) the fixed arithmetic of a substep (one env, one thread) against the whole kernel")
        res["floor"] = bench_floor(args.quick)
        save()
    if "h" in sections:
        print("\n(h) the cost of a gust (AirfoilFlutterForcing-v1, blocks alternating)")
        res["gust"] = bench_gust(args.quick)
        _print_gust(res["gust"])
        save()
    if "i" in sections:
        print("\n(i) the transpiration engine against the exact engine (AirfoilFlutterForcing-v1, turbulence)")
        res["transpiration"] = bench_transpiration(args.quick)
        save()
    if "j" in sections:
        print("\n(j) an AirfoilFlutterForcing-v2 step against a v1 step on the same engine (transpiration, turbulence)")
        res["v2"] = bench_v2(args.quick)
        save()
    if "k" in sections:
        print("\n(k) an AirfoilFlutter-v2 step (the flap's compiled path) against a v1 damping step (transpiration)")
        res["flap_v2"] = bench_flap_v2(args.quick)
        save()
    if args.profile:
        res["profile_v1"] = profile_v1(args.quick)
        save()
    # -- the targets
    print("\ntargets:")
    eng = res.get("engines", {})
    for case, goal in (("quasi_steady", 100.0), ("unsteady", 50.0), ("v1", 50.0)):
        rows = [r for r in eng.get(case, {}).get("rows", []) if (r["size"] if case == "v1" else r["n"]) == 240]
        if rows:
            ratio = rows[0]["ratio"]
            print(f"  {case}: fast/dense at n = 240 {ratio:.1f}x >= {goal:.0f}x: {_target(ratio >= goal)}")
    for name, c in res.get("vector", {}).get("cases", {}).items():
        r = [x for x in c["rows"] if x["num_envs"] == 256]
        if r:
            best = max(r[0][f"t{th}"]["substeps_per_s"] for th in res["vector"]["threads"])
            print(f"  {name}: {best:.0f} substeps/s at N = 256 >= 50,000: {_target(best >= 5e4)}")
    if "v2" in res:
        for name, key in (("one env", "single"), ("N = 64", "batched")):
            x = res["v2"][key]["ratio" if key == "single" else "cost_ratio"]
            print(f"  v2 step / v1 step ({name}, same engine): x{x:.2f} <= 1.2: {_target(x <= 1.2)}")
    if "flap_v2" in res:
        for name, key in (("one env", "single"), ("N = 64", "batched")):
            x = res["flap_v2"][key]["ratio" if key == "single" else "cost_ratio"]
            print(f"  AirfoilFlutter-v2 step / AirfoilFlutter-v1 step ({name}): x{x:.2f} <= 1.2: {_target(x <= 1.2)}")
    for env_id, r in res.get("ppo", {}).get("ids", {}).items():
        t = r["time_163840_s"]
        print(f"  PPO {env_id}: 163,840 steps in {t / 60:.1f} min <= 5 min: {_target(t <= 300)}")
    for name, x in res.get("gust", {}).get("env", {}).items():
        if name != "none":
            print(f"  gust {name}: v1 env step x{x['ratio']:.3f} <= 1.15: {_target(x['ratio'] <= 1.15)}")
    cold = res.get("compile", {}).get("cold", {})
    if "stages" in cold:
        warm = res["compile"]["warm"]["total_wall_s"]
        c = cold["total_wall_s"] - warm
        print(f"  compile: {c:.1f} s (cold {cold['total_wall_s']:.1f} s - warm {warm:.1f} s) < 15 s: {_target(c < 15)}")
    tr = res.get("transpiration")
    if tr:
        b = tr["batched"]
        rate = b["env_substeps_per_s"]["transpiration"]
        print(f"  transpiration, N = 256: x{b['env_ratio']:.2f} the exact env >= 8: {_target(b['env_ratio'] >= 8)}")
        print(f"  transpiration, N = 256: {rate:.0f} substeps/s >= 50,000: {_target(rate >= 5e4)}")
        one = tr["single"]["transpiration_ms"]
        print(f"  transpiration, one env step {one:.2f} ms <= 1 ms: {_target(one <= 1.0)}")
        cold = tr["start"].get("v1 forcing, transpiration", {}).get("cold", {}).get("total_s")
        warm = tr["start"].get("v1 forcing, transpiration", {}).get("warm", {}).get("total_s")
        if cold is not None and warm is not None:
            print(
                f"  transpiration cold start {cold:.1f} s <= 20 s: {_target(cold <= 20)}; warm {warm:.2f} s <= 2 s:"
                f" {_target(warm <= 2)}"
            )
    res["total_s"] = time.perf_counter() - t0
    print(f"\ntotal {res['total_s']:.0f} s")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(res, fh, indent=2)
        print(f"wrote {args.json}")
    return res


if __name__ == "__main__":
    main(ARGS)
    sys.exit(0)
