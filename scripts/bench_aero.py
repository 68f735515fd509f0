"""Time the steady panel solve and the node potential at n = 240 (paper default).

    python scripts/bench_aero.py [--repeat 20]

Prints median and minimum wall times; nothing is asserted (timings depend on
the machine and its load).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from flutter_env.aero import influence_matrix, solve
from flutter_env.geometry import Airfoil, validate_nodes


def _time(fn, repeat):
    t = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t.append(time.perf_counter() - t0)
    return np.median(t) * 1e3, np.min(t) * 1e3


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=20)
    args = ap.parse_args(argv)
    af = Airfoil.paper_default()
    z = af.nodes
    sol = solve(z)
    sol.node_potential()  # warm up
    rows = [
        ("solve (n = 240)", lambda: solve(z)),
        ("  validate_nodes", lambda: validate_nodes(z)),
        ("  influence_matrix", lambda: influence_matrix(z)),
        ("node_potential()", sol.node_potential),
        ("velocity(1 point)", lambda: sol.velocity(0.3 + 0.5j)),
    ]
    for name, fn in rows:
        med, mn = _time(fn, args.repeat)
        print(f"{name:22s} median {med:8.3f} ms   min {mn:8.3f} ms")


if __name__ == "__main__":
    main()
