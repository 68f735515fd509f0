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

    Dask's own defaults, as a user gets them: its nanny pins every worker to one BLAS
    thread, as the package's local workers and its serial path do (flutter_env._threads),
    so the sweeps' tests can compare the executors exactly."""
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    try:
        yield client.get_executor()
    finally:
        client.close()
        cluster.close()
