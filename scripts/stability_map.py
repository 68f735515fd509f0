"""The stability map of the paper's elastic segment alone on the unsteady flow.

    python scripts/stability_map.py [--quick] [--du DU] [--damping C] [--json FILE]
                                    [--figure FILE] [--rates-figure FILE] [--table FILE]
                                    [--verify {flutter,all,none}] [--replot]
                                    [--workers N | --scheduler ADDRESS]

For every case — the moving point at knot 2 (the paper's) or knot 1 (nearer
the trailing edge) of the paper-default airfoil, half_width 1-3, E 0.2-20,
m 0.1-10, the load by Bernoulli's equation (p_in = p∞, vented) or by the
paper's sign — a sweep over U∞ (0.5-4, spacing ``--du``) of the structural
modes of the linearised one-step map at the static equilibrium
(flutter_env.models.unsteady.linear: the flow's memory in the state,
structural modes by participation), with a dashpot ``--damping`` c on the
point (default none). One Δt per case: 0.01, shortened to the wake's bound
U∞Δt ≤ 0.1 b at the largest U∞ and to 0.2/ω of the stiffest rod mode
(ω Δt ≤ 0.2, a tenth of leapfrog's limit).

Each grid speed gets a verdict by its largest structural growth rate
(linear_unsteady.verdicts): divergence (no equilibrium on the branch from the
unloaded segment, or a real structural eigenvalue μ > 1 with σ > 1e-4),
flutter (an oscillatory structural mode with σ > 1e-4 per time unit), stable
(every σ < -1e-4) or neutral (the largest σ within ±1e-4: an e-folding time
over 1e4 time units). Every zero crossing of an oscillatory mode's σ is
refined (Brent); the crossings that are not "weak" (|σ| ≥ 1e-4 at an end of
their bracket; with ``--verify all`` every one; the paper's setting's weak
ones too) are checked by time simulation: runs started on the mode at
U_H(1 ∓ 1 %), the simulated Hopf speed the zero of their fitted rates, within
2 % of the linear one and with the motion inside the displacement bound. The
fastest growth of each flutter region is checked the same way (σ and ω
simulated against linear, within 2 %).

Writes the JSON (every number), a PNG of the map, σ(U∞) of the paper's
setting and a Markdown table; ``--replot`` remakes the figures and the table
from an existing JSON (``--json``), the verdicts recomputed from its rates.
The files under docs/stability_map/ were made by the command in
docs/stability_map.md.

``--quick`` (about a minute): knot 2, half_width 1, E = m = 1, both loads, five
speeds, and one check of each kind.
Every case and every check is a work item of
flutter_env.analysis.parallel.map_points (local processes, ``--workers``,
or a Dask cluster, ``--scheduler``); each worker uses one BLAS thread.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread per worker: the cases are parallel already

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import itertools  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from flutter_env.analysis import map_points  # noqa: E402
from flutter_env.analysis.parallel import scheduler_executor  # noqa: E402
from flutter_env.errors import SimulationError  # noqa: E402
from flutter_env.models import FlutterConfig  # noqa: E402
from flutter_env.models.unsteady import speed_config, unsteady_linear_modes
from flutter_env.models.unsteady.linear import (
    NEUTRAL_RATE,
    SAMPLES_PER_PERIOD,
    WAKE_STEP_BOUND,
    hopf_points,
    regions,
    simulated_rate,
    speed_sweep,
    verdicts,
)

KNOTS = (2, 1)
HALF_WIDTHS = (1, 2, 3)
MODULI = (0.2, 1.0, 20.0)
MASSES = (0.1, 1.0, 10.0)
PRESSURES = ("bernoulli", "paper")
SPEEDS = tuple(np.round(np.arange(0.5, 4.0001, 0.25), 6))
QUICK_SPEEDS = (0.5, 1.0, 2.0, 3.0, 4.0)
DT_MAX = 0.01
ROD_STEP = 0.2  # ω_max Δt
VERIFY_OFFSET = 0.01  # the check's runs at U_H (1 ∓ this)
HOPF_TOLERANCE = 0.02
RUN_PERIODS = 40
RUN_LENGTH_MAX = 400.0  # time units, the Hopf checks' runs (|σ| ~ 1e-7 there)
RUN_SAMPLES = 4000  # samples of each check's record (at least SAMPLES_PER_PERIOD per fastest period: T capped)
RATE_RUN_LENGTH_MAX = 150.0  # time units, the rate checks' runs (σ > 1e-4)
PAPER_SETTING = (2, 1, 1.0, 1.0)  # knot, half_width, E, m: its weak crossings are checked too


def log(message: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {message}", flush=True)


@dataclasses.dataclass(frozen=True)
class Case:
    knot: int
    half_width: int
    E: float
    mass: float
    pressure: str

    @property
    def label(self) -> str:
        return f"knot {self.knot}, i={self.half_width}, E={self.E:g}, m={self.mass:g}, {self.pressure}"

    def config(self, U: float = 1.0, dt: float | None = None) -> FlutterConfig:
        cfg = FlutterConfig(
            aero="unsteady",
            moving_knots=(self.knot,),
            half_width=self.half_width,
            E=self.E,
            mass=self.mass,
            pressure=self.pressure,
            U_inf=U,
            stability_check="off",
        )
        return cfg.replace(dt=case_dt(cfg, max(SPEEDS)) if dt is None else dt, stability_check="raise")


def case_dt(cfg: FlutterConfig, U_max: float) -> float:
    """Δt of a case: DT_MAX, within the wake's bound at U_max and ω_max Δt ≤ ROD_STEP."""
    return float(min(DT_MAX, WAKE_STEP_BOUND * cfg.semichord / U_max, 0.5 * ROD_STEP * cfg.dt_limit))


def cases(quick: bool) -> list:
    if quick:
        return [Case(2, 1, 1.0, 1.0, p) for p in PRESSURES]
    return [Case(*c) for c in itertools.product(KNOTS, HALF_WIDTHS, MODULI, MASSES, PRESSURES)]


def _finite(a):
    """JSON: NaN and ±inf as None."""
    a = np.asarray(a, dtype=float)
    return [None if not np.isfinite(x) else float(x) for x in a.ravel()]


def run_case(item) -> dict:
    """Work item: the sweep of one case, its Hopf points and verdicts."""
    case, speeds, damping = item
    t0 = time.time()
    cfg = case.config(U=float(speeds[0]), dt=case_dt(case.config(), max(speeds)))
    sweep = speed_sweep(cfg, speeds, dt=cfg.dt, damping=damping)
    hopf_error = None
    try:
        hopf = hopf_points(sweep, damping=damping)
    except (SimulationError, ValueError, np.linalg.LinAlgError) as exc:  # a refinement failed: say so, keep the sweep
        hopf, hopf_error = [], str(exc)
    log(f"{case.label}: {len(sweep.failures)} without equilibrium, {len(hopf)} crossing(s), {time.time() - t0:.0f} s")
    out = {
        "case": dataclasses.asdict(case),
        "label": case.label,
        "dt": float(cfg.dt),
        "U": _finite(sweep.U),
        "growth": [_finite(row) for row in sweep.growth],
        "frequency": [_finite(row) for row in sweep.frequency],
        "real_rate": _finite(sweep.real_rate),
        "real_positive": [bool(x) for x in sweep.real_positive],
        "max_growth": _finite(sweep.max_growth),
        "flow_rate": _finite(sweep.flow_rate),
        "displacement": _finite(sweep.displacement),
        "margin": _finite(sweep.margin),
        "failures": {str(k): v for k, v in sweep.failures.items()},
        "verdicts": verdicts(sweep),
        "regions": [{"verdict": v, "U_from": a, "U_to": b} for v, a, b in regions(sweep)],
        "hopf": [dataclasses.asdict(h) for h in hopf],
        "hopf_error": hopf_error,
        "time": time.time() - t0,
    }
    return out


def _none_nan(a):
    return np.array([[np.nan if x is None else x for x in row] for row in a], dtype=float)


def reclassify(r: dict) -> dict:
    """A case's verdicts and regions recomputed from its stored rates (``--replot``)."""
    from flutter_env.models.unsteady.linear import SpeedSweep

    U = np.array(r["U"], dtype=float)
    real_rate = np.array([-np.inf if x is None else x for x in r["real_rate"]])
    if "real_positive" in r:
        real_positive = np.array(r["real_positive"], dtype=bool)
    elif np.all(np.isinf(real_rate)):
        real_positive = np.zeros(U.size, dtype=bool)  # an older record: no real structural eigenvalue at all
    else:
        raise ValueError(f"{r['label']}: the record has real structural eigenvalues but no real_positive")
    growth = _none_nan(r["growth"]) if r["growth"] and r["growth"][0] else np.full((U.size, 0), np.nan)
    sweep = SpeedSweep(
        config=None,
        U=U,
        dt=np.full(U.size, r["dt"]),
        growth=growth,
        frequency=np.full_like(growth, np.nan),
        real_rate=real_rate,
        real_positive=real_positive,
        flow_rate=np.zeros(U.size),
        displacement=np.zeros(U.size),
        margin=np.zeros(U.size),
        failures={float(k): v for k, v in r["failures"].items()},
    )
    r = dict(r)
    r["verdicts"] = verdicts(sweep)
    r["regions"] = [{"verdict": v, "U_from": a, "U_to": b} for v, a, b in regions(sweep)]
    return r


def _rate_at(case: Case, U: float, dt: float, frequency: float, damping: float, T_max: float = RUN_LENGTH_MAX):
    """σ_lin and σ_sim of the structural mode nearest ``frequency`` at U."""
    cfg = speed_config(case.config(U=U, dt=dt), U, dt=dt)
    lm = unsteady_linear_modes(cfg, damping)
    j = int(np.argmin(np.abs(lm.angular_frequency - frequency)))
    s = abs(lm.growth_rate[j])
    period = 2 * np.pi / lm.angular_frequency[j]
    fastest = 2 * np.pi / np.max(lm.angular_frequency)
    T = min(max(RUN_PERIODS * period, 2.0 / max(s, 1e-300)), T_max, RUN_SAMPLES * fastest / SAMPLES_PER_PERIOD)
    sim = simulated_rate(cfg, lm, j, T=T, samples=RUN_SAMPLES)
    return lm, j, sim


def verify_rate(item) -> dict:
    """Work item: a run on the fastest-growing mode of a flutter region, at the region's
    speed of largest σ: σ and ω simulated against linear (within 2 %)."""
    case, dt, U, frequency, damping = item
    t0 = time.time()
    try:
        lm, j, sim = _rate_at(case, U, dt, frequency, damping, RATE_RUN_LENGTH_MAX)
    except (SimulationError, ValueError) as exc:
        return {"case": dataclasses.asdict(case), "U": U, "error": str(exc), "time": time.time() - t0}
    return {
        "case": dataclasses.asdict(case),
        "label": case.label,
        "U": U,
        "linear_rate": sim.linear_rate,
        "simulated_rate": sim.rate,
        "rate_error": sim.rate_error,
        "linear_frequency": sim.linear_frequency,
        "simulated_frequency": sim.frequency,
        "frequency_error": sim.frequency_error,
        "T": sim.T,
        "max_displacement": sim.max_displacement,
        "bound": sim.bound,
        "passed": bool(sim.rate_error < HOPF_TOLERANCE and sim.frequency_error < HOPF_TOLERANCE),
        "time": time.time() - t0,
    }


def _flutter_peaks(r: dict) -> list:
    """(U, ω) of the fastest-growing oscillatory mode at the speed of largest σ of each
    flutter region of a case's result."""
    out = []
    U = np.array(r["U"])
    g = np.array([[np.nan if x is None else x for x in row] for row in r["growth"]])
    w = np.array([[np.nan if x is None else x for x in row] for row in r["frequency"]])
    for reg in r["regions"]:
        if reg["verdict"] != "flutter":
            continue
        inside = np.flatnonzero((U >= reg["U_from"]) & (U <= reg["U_to"]))
        gi = np.where(np.isnan(g[inside]), -np.inf, g[inside])
        i, j = np.unravel_index(np.argmax(gi), gi.shape)
        out.append((float(U[inside[i]]), float(w[inside[i], j])))
    return out


def verify_hopf(item) -> dict:
    """Work item: runs on the mode at U_H(1 ∓ VERIFY_OFFSET); the simulated Hopf speed."""
    case, dt, hopf, damping = item
    t0 = time.time()
    U_H, freq = hopf["U"], hopf["frequency"]
    rows = []
    try:
        for U in (U_H * (1 - VERIFY_OFFSET), U_H * (1 + VERIFY_OFFSET)):
            lm, j, sim = _rate_at(case, U, dt, freq, damping)
            rows.append(
                {
                    "U": U,
                    "linear_rate": sim.linear_rate,
                    "simulated_rate": sim.rate,
                    "linear_frequency": sim.linear_frequency,
                    "simulated_frequency": sim.frequency,
                    "T": sim.T,
                    "amplitude": sim.amplitude,
                    "max_displacement": sim.max_displacement,
                    "equilibrium_displacement": float(np.max(np.abs(lm.static.displacement))),
                    "bound": sim.bound,
                }
            )
    except (SimulationError, ValueError) as exc:
        return {"case": dataclasses.asdict(case), "hopf": hopf, "error": str(exc), "time": time.time() - t0}
    (Ua, sa), (Ub, sb) = ((r["U"], r["simulated_rate"]) for r in rows)
    U_sim = Ua + (Ub - Ua) * sa / (sa - sb) if sa != sb else float("nan")
    inside = all(r["max_displacement"] < r["bound"] for r in rows)
    return {
        "case": dataclasses.asdict(case),
        "label": case.label,
        "hopf": hopf,
        "runs": rows,
        "U_linear": U_H,
        "U_simulated": U_sim,
        "relative_difference": U_sim / U_H - 1.0,
        "sign_change": bool(sa * sb < 0),
        "inside_bound": inside,
        "passed": bool(sa * sb < 0 and abs(U_sim / U_H - 1.0) < HOPF_TOLERANCE and inside),
        "time": time.time() - t0,
    }


# ---------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------

COLOURS = {"neutral": "#d9d9d9", "stable": "#9ecae1", "flutter": "#fc9272", "divergence": "#6a51a3"}


def plot_map(results: list, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    knots = sorted({r["case"]["knot"] for r in results}, reverse=True)
    pressures = [p for p in PRESSURES if any(r["case"]["pressure"] == p for r in results)]
    fig, axes = plt.subplots(
        len(knots),
        len(pressures),
        figsize=(
            6.2 * len(pressures),
            0.32 * max(9, len(results) // max(1, len(knots) * len(pressures))) * len(knots) + 2,
        ),
        squeeze=False,
    )
    code = {v: i for i, v in enumerate(COLOURS)}
    cmap = ListedColormap(list(COLOURS.values()))
    for a, knot in enumerate(knots):
        for b, pressure in enumerate(pressures):
            ax = axes[a, b]
            rows = [r for r in results if r["case"]["knot"] == knot and r["case"]["pressure"] == pressure]
            rows.sort(key=lambda r: (r["case"]["half_width"], r["case"]["E"], r["case"]["mass"]))
            U = np.array(rows[0]["U"])
            mid = 0.5 * (U[1:] + U[:-1])
            edges = np.concatenate(
                [
                    [U[0] - (mid[0] - U[0]) if U.size > 1 else U[0] - 0.5],
                    mid,
                    [U[-1] + (U[-1] - mid[-1]) if U.size > 1 else U[0] + 0.5],
                ]
            )
            grid = np.array([[code[v] for v in r["verdicts"]] for r in rows])
            ax.pcolormesh(
                edges,
                np.arange(len(rows) + 1) - 0.5,
                grid,
                cmap=cmap,
                vmin=-0.5,
                vmax=len(COLOURS) - 0.5,
                shading="flat",
            )
            ax.set_ylim(len(rows) - 0.5, -0.5)
            for y, r in enumerate(rows):
                for h in r["hopf"]:
                    if h["weak"]:
                        ax.plot(h["U"], y, "k|", markersize=7)
                    else:
                        up = h["direction"] == "destabilising"
                        ax.plot(h["U"], y, "k^" if up else "kv", markersize=6, markerfacecolor="k" if up else "w")
                for U_fail in r["failures"]:
                    ax.plot(float(U_fail), y, "wx", markersize=5)
            for y in range(1, len(rows)):  # a line between the half-widths
                if rows[y]["case"]["half_width"] != rows[y - 1]["case"]["half_width"]:
                    ax.axhline(y - 0.5, color="k", linewidth=0.8)
            ax.set_yticks(range(len(rows)))
            ax.set_yticklabels(
                [f"i={r['case']['half_width']} E={r['case']['E']:g} m={r['case']['mass']:g}" for r in rows], fontsize=7
            )
            ax.set_xlabel("U∞")
            ax.set_title(f"knot {knot}, load: {pressure}", fontsize=10)
    handles = [Patch(color=c, label=v) for v, c in COLOURS.items()]
    handles += [
        plt.Line2D([], [], color="k", marker="|", linestyle="none", label="σ crosses 0 (|σ| < 1e-4 both sides)"),
        plt.Line2D([], [], color="k", marker="^", linestyle="none", label="Hopf point, destabilising"),
        plt.Line2D(
            [], [], color="k", marker="v", markerfacecolor="w", linestyle="none", label="Hopf point, restabilising"
        ),
        plt.Line2D([], [], color="0.4", marker="x", linestyle="none", label="no static equilibrium"),
    ]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(
        "The segment alone on the unsteady flow: verdict per U∞"
        f" (flutter/divergence: σ > {NEUTRAL_RATE:g} per time unit)",
        fontsize=11,
    )
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_rates(results: list, path: Path) -> None:
    """σ(U∞) of every structural mode of the paper's setting (knot 2, i = 1, E = m = 1)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base = [
        r
        for r in results
        if (r["case"]["knot"], r["case"]["half_width"], r["case"]["E"], r["case"]["mass"]) == (2, 1, 1.0, 1.0)
    ]
    if not base:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for r in base:
        U = np.array(r["U"])
        g = np.array([[np.nan if x is None else x for x in row] for row in r["growth"]])
        w = np.array([[np.nan if x is None else x for x in row] for row in r["frequency"]])
        style = "-" if r["case"]["pressure"] == "bernoulli" else "--"
        for j in range(g.shape[1]):
            label = f"{r['case']['pressure']}: mode ω≈{np.nanmean(w[:, j]):.2g}"
            axes[0].plot(U, g[:, j], style, marker="o", markersize=3, label=label)
            axes[1].plot(U, w[:, j], style, marker="o", markersize=3, label=label)
        for h in r["hopf"]:
            axes[0].plot(h["U"], 0.0, "k|" if h["weak"] else "kD", markersize=9 if h["weak"] else 5)
    axes[0].axhspan(-NEUTRAL_RATE, NEUTRAL_RATE, color="0.9", zorder=0, label="|σ| < 1e-4 (neutral)")
    axes[0].axhline(0.0, color="k", linewidth=0.6)
    axes[0].set_ylabel("growth rate σ (1/time)")
    axes[1].set_ylabel("angular frequency ω (rad/time)")
    for ax in axes:
        ax.set_xlabel("U∞")
        ax.legend(fontsize=7)
    fig.suptitle(
        "The paper's setting (knot 2, i = 1, E = m = ρ = 1): structural modes on the unsteady flow", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _region_text(r: dict) -> str:
    parts = []
    for reg in r["regions"]:
        span = f"{reg['U_from']:g}" if reg["U_from"] == reg["U_to"] else f"{reg['U_from']:g}–{reg['U_to']:g}"
        parts.append(f"{reg['verdict']} {span}")
    return "; ".join(parts)


def table(results: list, checks: list, rate_checks: list) -> str:
    lines = [
        "| knot | i | E | m | load | Δt | verdict per U∞ region | largest σ (1/time) at U∞"
        " | Hopf points U_H (ω) | max ξ-displacement / bound |",
        "|---:|---:|---:|---:|---|---:|---|---|---|---:|",
    ]
    for r in results:
        c = r["case"]
        mg = np.array([np.nan if x is None else x for x in r["max_growth"]])
        i = int(np.nanargmax(mg)) if np.any(np.isfinite(mg)) else None
        largest = "—" if i is None else f"{mg[i]:+.2e} at {r['U'][i]:g}"
        hopf = (
            ", ".join(
                f"{h['U']:.4g} ({h['frequency']:.3g}{', weak' if h['weak'] else ''}"
                f"{', ↓' if h['direction'] == 'restabilising' else ''})"
                for h in r["hopf"]
            )
            or "—"
        )
        disp = np.array([np.nan if x is None else x for x in r["displacement"]])
        dmax = f"{np.nanmax(disp):.3f}" if np.any(np.isfinite(disp)) else "—"
        lines.append(
            f"| {c['knot']} | {c['half_width']} | {c['E']:g} | {c['mass']:g} | {c['pressure']} | {r['dt']:.3g} |"
            f" {_region_text(r)} | {largest} | {hopf} | {dmax} |"
        )
    text = "\n".join(lines)
    if checks:
        rows = [
            "| case | U_H linear | U_H simulated | difference | runs σ_lin / σ_sim at U_H(1∓1 %)"
            " | inside bound | passed |",
            "|---|---:|---:|---:|---|---|---|",
        ]
        for v in checks:
            if "error" in v:
                rows.append(f"| {v['case']} | {v['hopf']['U']:.5g} | — | — | {v['error']} | — | no |")
                continue
            runs = "; ".join(f"{r['linear_rate']:+.3e} / {r['simulated_rate']:+.3e}" for r in v["runs"])
            rows.append(
                f"| {v['label']} | {v['U_linear']:.5g} | {v['U_simulated']:.5g} |"
                f" {100 * v['relative_difference']:+.3f} % |"
                f" {runs} | {'yes' if v['inside_bound'] else 'no'} | {'yes' if v['passed'] else 'no'} |"
            )
        text += "\n\nTime-simulation checks of the Hopf points\n\n" + "\n".join(rows)
    if rate_checks:
        rows = [
            "| case | U∞ | σ linear | σ simulated | rate error | ω error | run T | passed |",
            "|---|---:|---:|---:|---:|---:|---:|---|",
        ]
        for v in rate_checks:
            if "error" in v:
                rows.append(f"| {v['case']} | {v['U']:g} | — | — | — | — | — | no: {v['error']} |")
                continue
            rows.append(
                f"| {v['label']} | {v['U']:g} | {v['linear_rate']:+.4e} | {v['simulated_rate']:+.4e} |"
                f" {100 * v['rate_error']:.3f} % | {v['frequency_error']:.1e} | {v['T']:.4g} |"
                f" {'yes' if v['passed'] else 'no'} |"
            )
        text += "\n\nTime-simulation checks of the flutter regions' growth rates\n\n" + "\n".join(rows)
    return text + "\n"


def write(args, speeds, results, checks, rate_checks, t_map, t_all, argv, partial=False) -> None:
    """The JSON, the figures and the table (``partial``: the sweeps only, before the checks)."""
    record = {
        "command": "python " + " ".join([Path(sys.argv[0]).name, *(argv if argv is not None else sys.argv[1:])]),
        "quick": args.quick,
        "partial": partial,
        "settings": {
            "speeds": [float(u) for u in speeds],
            "dt_max": DT_MAX,
            "rod_step": ROD_STEP,
            "wake_step_bound": WAKE_STEP_BOUND,
            "neutral_rate": NEUTRAL_RATE,
            "verify_offset": VERIFY_OFFSET,
            "hopf_tolerance": HOPF_TOLERANCE,
            "verify": args.verify,
            "damping": args.damping,
        },
        "cases": results,
        "checks": checks,
        "rate_checks": rate_checks,
        "time": {"sweeps": t_map, "total": t_all},
        "platform": {"python": platform.python_version(), "machine": platform.machine(), "numpy": np.__version__},
    }
    for target in (args.json, args.figure, args.rates_figure, args.table):
        if target:
            Path(target).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(record, indent=1))
    plot_map(results, Path(args.figure))
    plot_rates(results, Path(args.rates_figure))
    if args.table:
        Path(args.table).write_text(table(results, checks, rate_checks))
    log(f"wrote {args.json}, {args.figure}, {args.rates_figure}" + (f", {args.table}" if args.table else ""))


def run_checks(args, todo, results, executor, progress):
    """The time-simulation checks of the sweeps' results (module docstring)."""
    items, rate_items = [], []
    for case, r in zip(todo, results, strict=True):
        paper = (case.knot, case.half_width, case.E, case.mass) == PAPER_SETTING
        for h in r["hopf"]:
            if args.verify == "all" or (args.verify == "flutter" and (not h["weak"] or paper)):
                items.append((case, r["dt"], h, args.damping))
        if args.verify != "none":
            rate_items += [(case, r["dt"], U, w, args.damping) for U, w in _flutter_peaks(r)]
    if args.quick:  # one of each kind (a Hopf point before a weak crossing): the checks' paths, at small cost
        items, rate_items = sorted(items, key=lambda it: it[2]["weak"])[:1], rate_items[:1]
    log(f"checking {len(items)} Hopf point(s) and {len(rate_items)} flutter region(s) by simulation")
    checks = map_points(verify_hopf, items, executor, workers=args.workers, progress=progress, desc="Hopf checks")
    rate_checks = map_points(
        verify_rate, rate_items, executor, workers=args.workers, progress=progress, desc="rate checks"
    )
    return checks, rate_checks


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument(
        "--quick", action="store_true", help="knot 2, i = 1, E = m = 1, both loads, five speeds (about a minute)"
    )
    p.add_argument(
        "--json", metavar="FILE", default="docs/figures/stability_map.json", help="the numbers (%(default)s)"
    )
    p.add_argument("--figure", metavar="FILE", default="docs/figures/stability_map.png", help="the map (%(default)s)")
    p.add_argument(
        "--rates-figure",
        metavar="FILE",
        default="docs/figures/stability_map_rates.png",
        help="σ(U∞) of the paper's setting (%(default)s)",
    )
    p.add_argument("--table", metavar="FILE", default=None, help="also write the Markdown tables to FILE")
    p.add_argument(
        "--verify",
        choices=("flutter", "all", "none"),
        default="flutter",
        help="which crossings to check by simulation: the non-weak ones (default), all, none",
    )
    p.add_argument(
        "--du", type=float, default=0.25, help="the U∞ grid's spacing over 0.5-4 (%(default)s; not with --quick)"
    )
    p.add_argument(
        "--damping",
        type=float,
        default=0.0,
        help="a dashpot c >= 0 on the moving point, held in every sweep and run (%(default)s)",
    )
    p.add_argument(
        "--replot",
        action="store_true",
        help="remake the figures and the table from --json (verdicts recomputed), no computation",
    )
    p.add_argument(
        "--recheck",
        action="store_true",
        help="rerun the time-simulation checks of the sweeps in --json (the sweeps kept), then replot",
    )
    p.add_argument("--workers", type=int, default=None, help="local processes (default: the CPU count; 1: serial)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run the work items on a Dask cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = p.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        p.error(f"--workers must be >= 1, got {args.workers}")
    if not (np.isfinite(args.du) and 0.01 <= args.du <= 3.5):
        p.error(f"--du must lie in [0.01, 3.5], got {args.du}")
    if not (np.isfinite(args.damping) and args.damping >= 0):
        p.error(f"--damping must be finite and >= 0, got {args.damping}")
    if args.replot or args.recheck:
        record = json.loads(Path(args.json).read_text())
        results = [reclassify(r) for r in record["cases"]]
        record["cases"] = results
        if args.recheck:
            t0 = time.time()
            todo = [Case(**r["case"]) for r in results]
            args.damping = record["settings"].get("damping", 0.0)
            with scheduler_executor(args.scheduler, args.workers) as executor:
                record["checks"], record["rate_checks"] = run_checks(
                    args, todo, results, executor, not args.no_progress
                )
            record["time"]["checks_rerun"] = time.time() - t0
            record["settings"]["run_samples"] = RUN_SAMPLES
            record["settings"]["samples_per_period"] = SAMPLES_PER_PERIOD
            record["recheck_command"] = "python " + " ".join(
                [Path(sys.argv[0]).name, *(argv if argv is not None else sys.argv[1:])]
            )
            _log_checks(record["checks"], record["rate_checks"])
        Path(args.json).write_text(json.dumps(record, indent=1))
        plot_map(results, Path(args.figure))
        plot_rates(results, Path(args.rates_figure))
        if args.table:
            Path(args.table).write_text(table(results, record["checks"], record["rate_checks"]))
        log(
            f"replotted {args.json} into {args.figure}, {args.rates_figure}" + (f", {args.table}" if args.table else "")
        )
        return 0
    todo = cases(args.quick)
    speeds = QUICK_SPEEDS if args.quick else tuple(np.round(np.arange(SPEEDS[0], SPEEDS[-1] + 1e-9, args.du), 6))
    t0 = time.time()
    log(f"{len(todo)} cases × {len(speeds)} speeds (U∞ {speeds[0]:g}–{speeds[-1]:g})")
    progress = not args.no_progress
    with scheduler_executor(args.scheduler, args.workers) as executor:
        results = map_points(
            run_case,
            [(c, speeds, args.damping) for c in todo],
            executor,
            workers=args.workers,
            progress=progress,
            desc="cases",
        )
        t_map = time.time() - t0
        log(f"sweeps done in {t_map:.0f} s")
        write(args, speeds, results, [], [], t_map, t_map, argv, partial=True)
        checks, rate_checks = run_checks(args, todo, results, executor, progress)
    t_all = time.time() - t0
    for r in results:
        log(f"{r['label']:45s} {_region_text(r)}")
    _log_checks(checks, rate_checks)
    write(args, speeds, results, checks, rate_checks, t_map, t_all, argv)
    log(f"total {t_all:.0f} s")
    return 0


def _log_checks(checks, rate_checks) -> None:
    for v in rate_checks:
        if "error" in v:
            log(f"rate check failed: {v['case']} at U = {v['U']:.5g}: {v['error']}")
        else:
            log(
                f"rate check {v['label']} at U = {v['U']:g}: σ {v['linear_rate']:+.4e} (linear) vs"
                f" {v['simulated_rate']:+.4e} (simulated), ω error {v['frequency_error']:.1e}, passed: {v['passed']}"
            )
    for v in checks:
        if "error" in v:
            log(f"check failed: {v['case']} at U_H = {v['hopf']['U']:.5g}: {v['error']}")
        else:
            log(
                f"check {v['label']}: U_H {v['U_linear']:.5g} (linear) vs {v['U_simulated']:.5g} (simulated),"
                f" {100 * v['relative_difference']:+.3f} %, passed: {v['passed']}"
            )


if __name__ == "__main__":
    sys.exit(main())
