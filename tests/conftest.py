"""Shared fixtures: the paper's default airfoil and NACA sections with their
steady panel solutions (solved once per session)."""

from __future__ import annotations

import numpy as np
import pytest

from flutter_env.aero import solve
from flutter_env.geometry import Airfoil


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
