"""Smoke test of scripts/steady_flow.py (slow: it traces ~30 streamlines)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "steady_flow.py"


@pytest.mark.slow
def test_steady_flow_script_writes_its_figures(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    spec = importlib.util.spec_from_file_location("steady_flow", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "figs"
    mod.main([str(out), "--airfoil", "naca2412", "--alpha-deg", "5", "--panels", "120", "--step", "0.002"])
    names = ("airfoil_knots.png", "streamlines.png", "phi_check.png", "cp.png")
    for name in names:
        p = out / name
        assert p.is_file() and p.stat().st_size > 10_000, name
    printed = capsys.readouterr().out
    assert all(f"wrote {out / name}" in printed for name in names)
