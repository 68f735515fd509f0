"""Shared fixtures: the paper's default airfoil and NACA sections with their
steady panel solutions (solved once per session)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from flutter_env.aero import solve
from flutter_env.geometry import Airfoil

# the validation script's own tools (scripts/validation_tools.py) are tested here too
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))


@pytest.fixture(scope="session")
def paper_airfoil() -> Airfoil:
    return Airfoil.paper_default()


@pytest.fixture(scope="session")
def paper_solution(paper_airfoil):
    """The paper default at U∞ = 1, α = 0 (the paper's setting)."""
    return solve(paper_airfoil.nodes, U_inf=1.0, alpha=0.0)


@pytest.fixture(scope="session")
def naca2412_solution():
    return solve(Airfoil.naca4("2412", n_panels=240).nodes, U_inf=1.0, alpha=np.radians(5.0))


@pytest.fixture(scope="session")
def dask_executor():
    """A Dask LocalCluster of 2 worker processes (1 thread each) and its
    concurrent.futures executor, shared by the tests of this session.

    The workers get this process's BLAS thread settings. Dask's nanny would pin them
    to 1 thread, and when this process runs threaded BLAS (the variables unset), its
    serial reference then sums in another order than the workers: the results differ
    in the last bits (measured: 1e-15 on lift gains, and a root moved within its
    tolerance). The same code, inputs and BLAS setup give the same numbers; that is
    what the sweeps' tests compare."""
    import os

    import dask
    from distributed import Client, LocalCluster

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    for var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
        environ.pop(var, None)
        if var in os.environ:
            environ[var] = os.environ[var]
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
        try:
            yield client.get_executor()
        finally:
            client.close()
            cluster.close()
