#!/usr/bin/env python
"""A sweep and a critical-speed grid on a Dask cluster: a local one by default, or the
scheduler at ``--scheduler ADDRESS`` (the remote form).

    pip install -e ".[cluster]"
    python scripts/dask_sweep.py                      # a LocalCluster of 2 worker processes
    python scripts/dask_sweep.py --scheduler tcp://HOST:8786

The same code runs on local processes (``executor=None``) with the same numbers: every
process computes with one BLAS thread by default, as Dask's workers do (flutter_env._threads).
"""

from __future__ import annotations

import argparse

from distributed import Client, LocalCluster

from flutter_env.analysis import bifurcation_sweep, critical_speed
from flutter_env.models import FlutterConfig


def run(executor, T: float = 20.0) -> tuple:
    cfg = FlutterConfig()
    sweep = bifurcation_sweep(cfg, [0.5, 1.0, 1.5], T, executor=executor, progress=False)
    crit = critical_speed(cfg, (0.25, 4.0), n_grid=6, executor=executor)
    return sweep, crit


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scheduler", metavar="ADDRESS", default=None, help="a running scheduler (default: a local one)")
    ap.add_argument("--time", type=float, default=20.0, help="length of each run (time units)")
    args = ap.parse_args(argv)
    if args.scheduler is None:
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, Client(cluster) as c:
            sweep, crit = run(c.get_executor(), args.time)
    else:
        with Client(args.scheduler, timeout=10) as c:
            sweep, crit = run(c.get_executor(), args.time)
    for p in sweep.points:
        print(f"U∞ = {p.U:g}: {p.verdict}, amplitude {p.amplitude:.4g}, period {p.period:.4g}")
    print(f"critical speed: {crit.U_crit}" + ("" if crit.U_crit is not None else f" ({crit.reason})"))
    return 0


if __name__ == "__main__":  # (Dask's worker processes import this file again: the guard is needed)
    raise SystemExit(main())
