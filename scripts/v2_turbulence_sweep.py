#!/usr/bin/env python
"""Toward v2's default turbulence: the uncontrolled section's pitch amplitude in von Kármán
turbulence, by intensity and airspeed (a measurement for the v2 issue's item 3).

    python scripts/v2_turbulence_sweep.py [--episodes 50] [--out docs/v2_design]

AirfoilFlutterForcing-v1 with no force (the uncontrolled section, the segment on its
structural damping), ``fidelity="transpiration"`` (docs/transpiration.md: the uncontrolled
cycle within 0.3 % of the exact engine), 400-step episodes from the attractor, seeds
0..episodes-1 (each seed draws the start and the turbulence), at U/U_F = 1.0, 1.1, 1.2, 1.3,
1.4 and σ_w/U∞ = 0 (still air), 0.005, 0.01, 0.02, 0.04 (scale length 10 b, the gust
issue's default). Per cell: the pitch's half peak-to-peak over the episode's second half
(its 50th and 90th percentiles over the seeds, deg) and the share of episodes that end at the
pitch limit (15°). The issue's criteria: the intensity raises the 90th percentile at 1.1 by
≥ 10 % over still air, and the uncontrolled section stays inside the pitch limit in ≥ 95 %
of episodes over the envelope. Writes turbulence_sweep.json and turbulence_sweep.md.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

U_RATIOS = (1.0, 1.1, 1.2, 1.3, 1.4)
INTENSITIES = (0.0, 0.005, 0.01, 0.02, 0.04)


def cell(U_ratio: float, intensity: float, episodes: int) -> dict:
    import gymnasium as gym

    import flutter_env  # noqa: F401

    kw = {"U_ratio": U_ratio, "fidelity": "transpiration", "observation_limit": 100.0}
    if intensity > 0:
        kw.update(gust="von_karman", gust_options={"intensity": intensity})
    v = gym.make_vec("AirfoilFlutterForcing-v1", num_envs=episodes, vectorization_mode="vector_entry_point", **kw)
    v.reset(seed=list(range(episodes)))
    steps = 400
    pitch = np.full((episodes, steps), np.nan)
    live = np.ones(episodes, dtype=bool)
    ends = {}
    zero = np.zeros((episodes, 1), dtype=np.float32)
    for s in range(steps):
        _, _, term, trunc, info = v.step(zero)
        pitch[live, s] = info["pitch"][live]
        for j in np.flatnonzero(term & live):
            r = str(info["termination_reason"][j])
            ends[r] = ends.get(r, 0) + 1
        live &= ~(term | trunc)
        if not live.any():
            break
    v.close()
    half = pitch[:, steps // 2 :]
    amp = np.degrees(0.5 * (np.nanmax(half, axis=1) - np.nanmin(half, axis=1)))
    amp = amp[np.isfinite(amp)]
    return {
        "U_ratio": U_ratio,
        "intensity": intensity,
        "episodes": episodes,
        "p50_deg": float(np.percentile(amp, 50)) if amp.size else math.nan,
        "p90_deg": float(np.percentile(amp, 90)) if amp.size else math.nan,
        "ends": ends,
        "pitch_limit_share": ends.get("pitch_limit", 0) / episodes,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--out", default=str(ROOT / "docs" / "v2_design"))
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows = []
    for U in U_RATIOS:
        for s in INTENSITIES:
            rows.append(cell(U, s, args.episodes))
            r = rows[-1]
            print(
                f"U/U_F {U:.1f} σ {s:.3f}: p50 {r['p50_deg']:.3f}° p90 {r['p90_deg']:.3f}° ends {r['ends']}"
                f" ({time.perf_counter() - t0:.0f} s)",
                flush=True,
            )
    res = {"episodes": args.episodes, "rows": rows, "seconds": time.perf_counter() - t0}
    (out / "turbulence_sweep.json").write_text(json.dumps(res, indent=1))
    still = {r["U_ratio"]: r for r in rows if r["intensity"] == 0.0}
    lines = [
        "# The uncontrolled section in von Kármán turbulence (toward v2's default intensity)",
        "",
        f"Written by `python scripts/v2_turbulence_sweep.py` ({res['seconds']:.0f} s on 2 cores):"
        f' AirfoilFlutterForcing-v1, no force, `fidelity="transpiration"`, {args.episodes} episodes of 400'
        " steps per cell from the attractor (seeds 0 onward), scale length 10 b. Pitch amplitude: half"
        " peak-to-peak over the second half of each episode; its percentiles over the seeds.",
        "",
        "| U/U_F | σ_w/U∞ | p50 (deg) | p90 (deg) | p90 / still air | ended at the pitch limit |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = r["p90_deg"] / still[r["U_ratio"]]["p90_deg"]
        lines.append(
            f"| {r['U_ratio']:.1f} | {r['intensity']:g} | {r['p50_deg']:.3f} | {r['p90_deg']:.3f} | {ratio:.3f} |"
            f" {100 * r['pitch_limit_share']:.0f} % |"
        )
    lines.append("")
    (out / "turbulence_sweep.md").write_text("\n".join(lines))
    print(f"wrote {out / 'turbulence_sweep.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
