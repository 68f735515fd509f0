#!/usr/bin/env python
"""Reproduce Zelenyy & Bunyakin (2017) §5–6 (Figs. 14–17) with flutter_env.

    python scripts/reproduce_paper.py OUTDIR [--quick] [--workers N | --scheduler ADDRESS]

Writes PNG analogues of the paper's figures, a growth-rate-versus-U∞ plot
from the linearised one-step map, a bifurcation diagram, the table of
reading options, ``results.json`` (every number) and ``tables.md`` (the
tables of docs/paper_reproduction.md) into OUTDIR.

Runs use the fast engine (solver="fast", which matches the dense reference
to round-off). Every time simulation and critical-speed grid is independent
and they run in parallel (flutter_env.analysis.map_points) over ``--workers``
local processes (default: CPU count), or on a Dask cluster with
``--scheduler ADDRESS``, with the same results. Full run: about 7 minutes on
2 idle cores (18 minutes on a loaded machine); --quick: about 1–2 minutes
(short runs, coarse grids: the numbers are indicative only). A progress bar
shows the jobs; the console gets a short summary, the details go to the files.
"""

from __future__ import annotations

import os

# one BLAS thread per process: the runs are parallel over processes instead
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from flutter_env.aero import solve  # noqa: E402
from flutter_env.aero.engines import node_potentials  # noqa: E402
from flutter_env.analysis import (  # noqa: E402
    analyse_oscillation,
    critical_speed,
    map_points,
    reference_gauge,
    run_point,
)
from flutter_env.analysis.parallel import scheduler_executor  # noqa: E402
from flutter_env.models import FlutterConfig, FlutterModel  # noqa: E402

PAPER_U_CRIT = 3.558
REGIME_U = (3.0, PAPER_U_CRIT, 4.0)
E_VALUES = (0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0)

# (label, FlutterConfig changes, engine wrapper name)
READINGS = [
    ("docs/design.md reading (default)", {}, None),
    ("dphi_sign=-1", {"dphi_sign": -1}, None),
    ('speed="velocity"', {"speed": "velocity"}, None),
    ('force_scale="c3_chord2"', {"force_scale": "c3_chord2"}, None),
    ('force_scale="c3_chord1"', {"force_scale": "c3_chord1"}, None),
    ('normal="chord"', {"normal": "chord"}, None),
    ('normal="undeformed"', {"normal": "undeformed"}, None),
    ("half_width=2", {"half_width": 2}, None),
    ("half_width=3", {"half_width": 3}, None),
    ('pressure="bernoulli"', {"pressure": "bernoulli"}, None),
    ('phi_gauge="infinity"', {"phi_gauge": "infinity"}, None),
    ("diagnostic: default, φ measured from a fixed upstream point", {}, "gauge"),
]
WRAPPERS = {None: None, "gauge": reference_gauge}

# the paper's numbers, read off its figures (axis ranges and labels)
PAPER = {
    "fig14A_U1_path": {"x": (1.16924, 1.16938), "y": (-0.09, -0.078)},
    "fig14B_U1_late_path": {"x": (1.16926, 1.16936), "y": (-0.0834, -0.0834)},
    "fig14C_U1_phi": (0.7307, 0.7310),
    "fig15A_U3_path": {"x": (1.1693, 1.1694), "y": (-0.082, -0.081)},
    "fig15B_U3.558_path": {"x": (1.1691, 1.1695), "y": (-0.081, -0.080)},
    "fig15C_U4_path": {"x": (1.1685, 1.17), "y": (-0.080, -0.079)},
    "fig15_phi": {"3": (0.7340, 0.7341), "3.558": (0.7366, 0.7367), "4": (0.738, 0.739)},
    "regimes": {"3": "decaying", "3.558": "settled (limit cycle)", "4": "growing"},
    "U_crit": PAPER_U_CRIT,
    "fig16B_steady_phi": 0.718,
    "fig16A_mean_phi_labels": [0.745, 0.735, 0.731, 0.728, 0.725, 0.723, 0.722],
    "fig17_lift_range": (1.403, 1.443),
    "fig17_lift_change_percent": 3.0,
}


# ---------------------------------------------------------------------------
# jobs (top level, picklable)
# ---------------------------------------------------------------------------


def job(kind: str, key, cfg: FlutterConfig, params: dict):
    t0 = time.time()
    if kind == "linear":
        # serial inside the job: the jobs themselves are what runs in parallel
        res = critical_speed(cfg, params["grid"], engine_wrapper=WRAPPERS[params.get("wrapper")], xtol=1e-4, workers=1)
        osc = critical_speed_from(res, "oscillatory")
        out = dict(
            U_crit=res.U_crit,
            reason=res.reason,
            crossings=res.crossings,
            U=res.U_grid.tolist(),
            max_growth=res.growth_grid.tolist(),
            osc_growth=osc,
            modes=[
                None
                if m is None
                else dict(
                    growth=m.growth_rate.tolist(),
                    omega=m.angular_frequency.tolist(),
                    real=m.real_eigenvalues.tolist(),
                    xi_eq=[m.equilibrium[0].real, m.equilibrium[0].imag],
                )
                for m in res.modes
            ],
            skipped=res.skipped,
        )
    elif kind == "run":
        p = run_point(
            cfg,
            cfg.U_inf,
            params["T"],
            perturbation=params.get("perturbation", 0.0),
            from_equilibrium=params.get("from_equilibrium", False),
            signal=params.get("signal", "displacement"),
            record_every=params.get("record_every", 1),
            keep_trajectory=params.get("keep", False),
            engine_wrapper=WRAPPERS[params.get("wrapper")],
        )
        tr = p.trajectory
        out = dict(
            U=p.U,
            verdict=p.verdict,
            amplitude=p.amplitude,
            period=p.period,
            growth_rate=p.growth_rate,
            failed=p.failed,
            message=p.message,
            t_end=p.t_end,
            xi_min=[p.xi_min.real, p.xi_min.imag] if np.isfinite(p.xi_min) else None,
            xi_max=[p.xi_max.real, p.xi_max.imag] if np.isfinite(p.xi_max) else None,
            xi_mean=[p.xi_mean.real, p.xi_mean.imag] if np.isfinite(p.xi_mean) else None,
            phi_range=[p.phi_min, p.phi_max],
            criterion=p.analysis.criterion if p.analysis is not None else "",
            traj=None
            if tr is None
            else dict(t=tr.t, xi=tr.xi[:, 0], phi=tr.phi[:, 0], lift=tr.lift, xi_star=tr.xi_star[0]),
        )
    else:
        raise ValueError(kind)
    out["seconds"] = time.time() - t0
    return kind, key, out


def job_task(j):
    """A work item of map_points: one job from its arguments."""
    return job(*j)


def critical_speed_from(res, which):
    """Largest oscillatory growth per grid point of a CriticalSpeed result."""
    return [None if m is None else (float(m.growth_rate[0]) if m.growth_rate.size else None) for m in res.modes]


def gauge_evidence(base: FlutterConfig, U: float = 1.0) -> dict:
    """Why the default reading is unstable: the φ of eqs. (12)-(13) shifts by
    a geometry-dependent constant, the same at the point and far away, and
    the rate of that shift, in -ρ dφ/dt, is a negative damping of the point.

    Returns the shift of φ between ξ* and ξ_eq at the point and at far field
    points, the normal derivative ∂φ(ξ)/∂n at ξ_eq with and without the
    gauge (φ from a fixed upstream point), the damping C_nn = dphi_sign·ρ·ℓ·∂φ/∂n
    it implies and the growth rate -C_nn/(2m) of a motion along the normal,
    beside the linear_modes growth rate of the normal (slow) mode.
    """
    from flutter_env.analysis import linear_modes
    from flutter_env.analysis.diagnostics import potential_at

    cfg = base.replace(U_inf=U)
    m = FlutterModel(cfg, compute_lift=False)
    xe = m.equilibrium()
    ns, ne = m.nodes_for(m.xi_star), m.nodes_for(xe)
    ss, se = m.engine.evaluate(ns, False), m.engine.evaluate(ne, False)
    far = np.array([-10.0 + 0j, 1.0 - 10j, 12.0 + 0.5j, 1.0 + 10j])
    far_shift = potential_at(ne, se.gamma, U, cfg.alpha, far) - potential_at(ns, ss.gamma, U, cfg.alpha, far)
    n_in, ell = m._segment_geometry(ne)
    out = dict(
        U=U,
        phi_point_shift=float(se.phi_points[0] - ss.phi_points[0]),
        phi_far_shift=far_shift.tolist(),
        far_points=[[z.real, z.imag] for z in far],
        circulation_change=float(solve(ne, U_inf=U).circulation - solve(ns, U_inf=U).circulation),
    )
    h = 1e-6
    for label, eng, wrap in (
        ("paper_gauge", m.engine, None),
        ("fixed_point_gauge", reference_gauge(m.engine, cfg), reference_gauge),
    ):

        def phi(z, eng=eng):
            return eng.evaluate(m.nodes_for(np.array([z])), False).phi_points[0]

        dn = (phi(xe[0] + h * n_in[0]) - phi(xe[0] - h * n_in[0])) / (2 * h)
        c_nn = cfg.dphi_sign * cfg.rho * ell[0] * dn
        lm = linear_modes(cfg, engine_wrapper=wrap)
        slow = int(np.argmin(lm.angular_frequency))
        out[label] = dict(
            dphi_dn=float(dn),
            C_nn=float(c_nn),
            predicted_normal_growth=float(-c_nn / (2 * cfg.mass)),
            linear_modes_slow_mode_growth=float(lm.growth_rate[slow]),
            linear_modes_slow_mode_omega=float(lm.angular_frequency[slow]),
        )
    return out


# ---------------------------------------------------------------------------
# plots
# ---------------------------------------------------------------------------


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_fig14(r, xi_eq, out, name="fig14_U1.png", title="Fig. 14 analogue: U∞ = 1, E = 1"):
    plt = _plt()
    tr = r["traj"]
    t, xi, phi = tr["t"], tr["xi"], tr["phi"]
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.2))
    ax[0].plot(xi.real, xi.imag, lw=0.5)
    ax[0].plot(tr["xi_star"].real, tr["xi_star"].imag, "k+", ms=10, label="ξδ*")
    ax[0].plot(xi_eq.real, xi_eq.imag, "rx", ms=8, label="equilibrium")
    ax[0].set(xlabel="x", ylabel="y", title=f"A: path of ξδ, t = 0..{t[-1]:.0f}")
    ax[0].legend(fontsize=8)
    late = t >= t[-1] - 5
    ax[1].plot(xi.real[late], xi.imag[late], lw=0.8)
    ax[1].set(xlabel="x", ylabel="y", title=f"B: path, t = {t[late][0]:.0f}..{t[-1]:.0f}")
    ax[2].plot(t, phi, lw=0.5)
    ax[2].set(xlabel="t", ylabel="φ(ξδ, t)", title="C: φ at the point (inset: the last 5 time units)")
    ins = ax[2].inset_axes([0.55, 0.1, 0.4, 0.35])
    ins.plot(t[late], phi[late], lw=0.8)
    ins.tick_params(labelsize=6)
    fig.suptitle(f"{title} (run status: {'failed' if r['failed'] else 'ok'})")
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def plot_fig15(runs, out, name="fig15_regimes.png", title="Fig. 15 analogue"):
    plt = _plt()
    keys = list(runs)
    fig, ax = plt.subplots(len(keys), 2, figsize=(12, 3.2 * len(keys)), squeeze=False)
    for i, k in enumerate(keys):
        r = runs[k]
        tr = r["traj"]
        if tr is None:
            continue
        ax[i, 0].plot(tr["t"], tr["phi"], lw=0.5)
        ax[i, 0].set(xlabel="t", ylabel="φ(ξδ, t)")
        status = f"blew up at t = {r['t_end']:.3g}" if r["failed"] else r["verdict"]
        ax[i, 0].set_title(f"{k}: {status}", fontsize=9)
        ax[i, 1].plot(tr["xi"].real, tr["xi"].imag, lw=0.5)
        ax[i, 1].plot(tr["xi_star"].real, tr["xi_star"].imag, "k+", ms=10)
        ax[i, 1].set(xlabel="x", ylabel="y")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def plot_fig16(runs, cfg, out):
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
    for E, r in runs.items():
        tr = r["traj"]
        if tr is None:
            continue
        t = tr["t"]
        sel = t >= t[-1] - 18
        lab = f"E = {E:g}" + (" (blew up)" if r["failed"] else "")
        ax[0].plot(t[sel], tr["phi"][sel], lw=0.7, label=lab)
    ax[0].set(xlabel="t", ylabel="φ(ξδ, t)", title="A: φ at the point, U∞ = 1")
    ax[0].legend(fontsize=7)
    nodes = cfg.airfoil.nodes
    s = solve(nodes, U_inf=cfg.U_inf)
    idx = np.arange(nodes.size)
    arc = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(nodes)))])
    phi_lo = node_potentials(nodes, s.gamma, cfg.U_inf, 0.0, idx, np.ones(idx.size, bool))
    phi_up = node_potentials(nodes, s.gamma, cfg.U_inf, 0.0, idx, np.zeros(idx.size, bool))
    d = cfg.moving_indices[0]
    ax[1].plot(arc, phi_lo, label="φ- = Re w- (lower branch)")
    ax[1].plot(arc, phi_up, label="φ+ = Re w+ (upper branch)")
    ax[1].plot(arc[d], phi_lo[d], "ko", label=f"ξδ*: s = {arc[d]:.4f}, φ = {phi_lo[d]:.4f}")
    ax[1].set(xlabel="arc length s from the TE (lower surface first)", ylabel="φ±(s)", title="B: steady airfoil")
    ax[1].legend(fontsize=7)
    fig.suptitle("Fig. 16 analogue")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig16_E.png"), dpi=110)
    plt.close(fig)


def plot_fig17(r, L0, out):
    plt = _plt()
    tr = r["traj"]
    fig, ax = plt.subplots(figsize=(8, 4))
    ax.plot(tr["t"][1:], np.abs(tr["lift"][1:]), lw=0.5, label="|L(t)|, eq. (26)")
    ax.axhline(L0, color="r", label=f"steady airfoil L0 = {L0:.4f}")
    ax.set(xlabel="t", ylabel="|L(t)|", title="Fig. 17 analogue: U∞ = 1, E = 1")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig17_lift.png"), dpi=110)
    plt.close(fig)


def plot_growth(lin, out):
    plt = _plt()
    fig, ax = plt.subplots(1, 2, figsize=(13, 4.5))
    for label, style in (
        ("docs/design.md reading (default)", "-"),
        ("dphi_sign=-1", "--"),
        ("diagnostic: default, φ measured from a fixed upstream point", ":"),
    ):
        r = lin[label]
        U = np.array(r["U"])
        short = label.split(" (")[0].replace("diagnostic: default, φ measured from a fixed upstream point", "gauge")
        # modes ordered by frequency: 0 = across the rods (slow), 1 = along the rods (fast)
        for j, (c, name) in enumerate((("C0", "across the rods"), ("C1", "along the rods"))):
            g, w = [], []
            for m in r["modes"]:
                if not m or len(m["omega"]) < 2:
                    g.append(np.nan)
                    w.append(np.nan)
                    continue
                k = int(np.argsort(m["omega"])[j])
                g.append(m["growth"][k])
                w.append(m["omega"][k])
            ax[0].plot(U, g, style, color=c, label=f"{short}: {name}")
            ax[1].plot(U, w, style, color=c, label=f"{short}: {name}")
    ax[0].axhline(0, color="k", lw=0.5)
    ax[0].axvline(PAPER_U_CRIT, color="gray", lw=0.5, ls="--")
    ax[0].set_yscale("symlog", linthresh=1e-4)
    ax[0].set(xlabel="U∞", ylabel="growth rate ln|μ|/Δt", title="linear modes: growth rate")
    ax[1].set(xlabel="U∞", ylabel="angular frequency |arg μ|/Δt", title="linear modes: frequency")
    ax[0].legend(fontsize=6)
    ax[1].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_growth_rates.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(9, 5))
    for k, (label, r) in enumerate(lin.items()):
        ax.plot(
            r["U"],
            r["max_growth"],
            ls=("-", "--", ":")[k // 10],  # 10 colours in the cycle: tell the rest apart by line style
            label=label.replace("diagnostic: default, φ measured from a fixed upstream point", "gauge diagnostic"),
        )
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(PAPER_U_CRIT, color="gray", lw=0.5, ls="--")
    ax.set_yscale("symlog", linthresh=1e-4)
    ax.set(
        xlabel="U∞", ylabel="largest growth rate (all eigenvalues)", title="reading options: largest linear growth rate"
    )
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_readings_growth.png"), dpi=110)
    plt.close(fig)


def plot_bifurcation(bif, out):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 5))
    marks = {"growing": "^", "decaying": "v", "settled": "o"}
    for start, color in (("xi_star", "C0"), ("equilibrium", "C1")):
        rows = sorted(bif[start].values(), key=lambda r: r["U"])
        for r in rows:
            if r["failed"]:
                ax.plot(r["U"], 0.0185, "x", color=color, ms=9)
            elif np.isfinite(r["amplitude"]):
                ax.plot(r["U"], r["amplitude"], marks[r["verdict"]], color=color, ms=7)
        ok = [r for r in rows if not r["failed"] and np.isfinite(r["amplitude"])]
        ax.plot(
            [r["U"] for r in ok],
            [r["amplitude"] for r in ok],
            "-",
            color=color,
            lw=0.6,
            label=f"start at {'ξ* (paper)' if start == 'xi_star' else 'equilibrium + 1e-4 i'}",
        )
    ax.axhline(0.018, color="k", lw=0.5, ls="--")
    ax.text(0.02, 0.0187, "× : left the neighbourhood (rod length)", transform=ax.get_yaxis_transform(), fontsize=7)
    ax.set_yscale("log")
    ax.set(
        xlabel="U∞",
        ylabel="envelope amplitude of the displacement (last window)",
        title="bifurcation diagram (▲ growing, ▼ decaying, ● settled)",
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig_bifurcation.png"), dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------------------
# main
# ---------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--quick", action="store_true", help="short runs and coarse grids (a few minutes)")
    ap.add_argument("--workers", type=int, default=None, help="local processes (default: the CPU count)")
    ap.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run the jobs on a Dask cluster")
    args = ap.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    out = args.outdir
    os.makedirs(out, exist_ok=True)
    solver = "fast"  # the default engine; it matches the dense reference to round-off
    q = args.quick
    T_fig14 = 30.0 if q else 105.0
    T_fig16 = 30.0 if q else 105.0
    T_fig17 = 20.0 if q else 100.0
    T_regime = 20.0 if q else 200.0
    T_bif = 20.0 if q else 200.0
    lin_grid = np.arange(1.0, 10.01, 1.0) if q else np.round(np.arange(0.25, 10.001, 0.25), 3)
    bif_U = [1.0, 3.0, 4.0] if q else [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.25, 3.5, 3.558, 3.75, 4.0]
    base = FlutterConfig(solver=solver)
    t_start = time.time()

    jobs = []
    for label, changes, wrapper in READINGS:
        cfg = base.replace(**changes)
        jobs.append(("linear", label, cfg, dict(grid=lin_grid, wrapper=wrapper)))
        for U in REGIME_U:
            keep = label.startswith("docs/design.md") or label == "dphi_sign=-1" or wrapper == "gauge"
            jobs.append(
                (
                    "run",
                    ("regime", label, U),
                    cfg.replace(U_inf=U),
                    dict(T=T_regime, record_every=5, keep=keep, wrapper=wrapper),
                )
            )
    jobs.append(("run", ("fig14",), base.replace(U_inf=1.0), dict(T=T_fig14, keep=True)))
    jobs.append(("run", ("fig14", "dphi_sign=-1"), base.replace(U_inf=1.0, dphi_sign=-1), dict(T=T_fig14, keep=True)))
    for E in E_VALUES:
        jobs.append(("run", ("fig16", E), base.replace(U_inf=1.0, E=E), dict(T=T_fig16, record_every=2, keep=True)))
    jobs.append(("run", ("fig17",), base.replace(U_inf=1.0), dict(T=T_fig17, signal="lift", record_every=2, keep=True)))
    for U in bif_U:
        jobs.append(("run", ("bif", "xi_star", U), base.replace(U_inf=U), dict(T=T_bif, record_every=5)))
        jobs.append(
            (
                "run",
                ("bif", "equilibrium", U),
                base.replace(U_inf=U),
                dict(T=T_bif, record_every=5, from_equilibrium=True, perturbation=1e-4j),
            )
        )
    # longest first, so that the pool stays busy
    jobs.sort(key=lambda j: 0 if j[0] == "linear" else -j[3]["T"])

    results = {}
    # the kernels first, here: on a fresh install they compile once (a message says so) and
    # the workers then load them from numba's cache instead of each compiling its own
    print(f"reproduce_paper: {len(jobs)} jobs into {out}; first the compiled kernels (loaded from numba's cache,"
          " or compiled once on a fresh install)", flush=True)  # fmt: skip
    t0 = time.time()
    FlutterModel(base).simulate(10 * base.dt)
    if time.time() - t0 > 3.0:
        print(f"kernels ready ({time.time() - t0:.0f} s); running {len(jobs)} jobs", flush=True)
    with scheduler_executor(args.scheduler, args.workers) as executor:
        done = map_points(job_task, jobs, executor, workers=args.workers, desc=f"reproduce_paper: {len(jobs)} jobs")
    for kind, key, res in done:
        results[key if kind == "run" else ("linear", key)] = res

    lin = {label: results[("linear", label)] for label, _, _ in READINGS}
    regime = {label: {U: results[("regime", label, U)] for U in REGIME_U} for label, _, _ in READINGS}
    bif = {s: {U: results[("bif", s, U)] for U in bif_U} for s in ("xi_star", "equilibrium")}

    # ---- numbers -----------------------------------------------------------
    summary = {"solver": solver, "quick": q, "T_regime": T_regime, "T_bif": T_bif}
    m1 = FlutterModel(base.replace(U_inf=1.0), compute_lift=False)
    L0 = m1.steady_lift
    eqs = {}
    for U in (1.0, 3.0, PAPER_U_CRIT, 4.0):
        from flutter_env.analysis import linear_modes

        lm = linear_modes(base.replace(U_inf=U))
        eqs[U] = dict(
            xi_eq=[lm.equilibrium[0].real, lm.equilibrium[0].imag],
            growth=lm.growth_rate.tolist(),
            omega=lm.angular_frequency.tolist(),
        )
    summary["equilibria_default"] = {str(k): v for k, v in eqs.items()}
    summary["xi_star"] = [m1.xi_star[0].real, m1.xi_star[0].imag]
    summary["steady_phi_at_xi_star"] = float(m1.state.phi_points[0])
    r17 = results[("fig17",)]
    lift = np.asarray(r17["traj"]["lift"])[1:]
    summary["lift"] = dict(
        L0=L0,
        min=float(lift.min()),
        max=float(lift.max()),
        mean=float(lift.mean()),
        range_percent=float(100 * (lift.max() - lift.min()) / L0),
        max_dev_percent=float(100 * np.max(np.abs(lift - L0)) / L0),
        failed=r17["failed"],
        t_end=r17["t_end"],
    )
    fig16 = {E: results[("fig16", E)] for E in E_VALUES}
    mean_phi = {}
    for E, r in fig16.items():
        tr = r["traj"]
        t = np.asarray(tr["t"])
        sel = t >= t[-1] - 18
        mean_phi[str(E)] = dict(
            mean=float(np.mean(tr["phi"][sel])),
            failed=r["failed"],
            t_end=r["t_end"],
            xi_eq=None,
        )
        try:
            xe = FlutterModel(base.replace(U_inf=1.0, E=E), compute_lift=False).equilibrium()
            mean_phi[str(E)]["xi_eq"] = [xe[0].real, xe[0].imag]
        except Exception as exc:
            mean_phi[str(E)]["xi_eq"] = str(exc)
    summary["fig16_mean_phi"] = mean_phi
    r14 = results[("fig14",)]
    tr14 = r14["traj"]
    t14 = np.asarray(tr14["t"])
    xi14 = np.asarray(tr14["xi"])
    late = t14 >= t14[-1] - 5
    summary["fig14"] = dict(
        failed=r14["failed"],
        t_end=r14["t_end"],
        path_x=[float(xi14.real.min()), float(xi14.real.max())],
        path_y=[float(xi14.imag.min()), float(xi14.imag.max())],
        late_x=[float(xi14.real[late].min()), float(xi14.real[late].max())],
        late_y=[float(xi14.imag[late].min()), float(xi14.imag[late].max())],
        phi=[float(np.min(tr14["phi"])), float(np.max(tr14["phi"]))],
        verdict=r14["verdict"],
        growth_rate=r14["growth_rate"],
    )
    an = analyse_oscillation(t14, np.asarray(tr14["phi"]))
    r14m = results[("fig14", "dphi_sign=-1")]
    t14m, xi14m = np.asarray(r14m["traj"]["t"]), np.asarray(r14m["traj"]["xi"])
    late_m = t14m >= t14m[-1] - 5
    summary["fig14_dphi_minus"] = dict(
        failed=r14m["failed"],
        path_x=[float(xi14m.real.min()), float(xi14m.real.max())],
        path_y=[float(xi14m.imag.min()), float(xi14m.imag.max())],
        late_x=[float(xi14m.real[late_m].min()), float(xi14m.real[late_m].max())],
        late_y=[float(xi14m.imag[late_m].min()), float(xi14m.imag[late_m].max())],
        verdict=r14m["verdict"],
        growth_rate=r14m["growth_rate"],
    )
    summary["gauge_evidence"] = {str(U): gauge_evidence(base, U) for U in (1.0, 3.0)}
    summary["fig14"]["phi_verdict"] = an.verdict
    summary["fig14"]["phi_growth_rate"] = an.growth_rate

    def jsonable(o):
        if isinstance(o, dict):
            return {str(k): jsonable(v) for k, v in o.items() if k != "traj"}
        if isinstance(o, (list, tuple)):
            return [jsonable(v) for v in o]
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        if isinstance(o, np.ndarray):
            return o.tolist()
        if isinstance(o, complex):
            return [o.real, o.imag]
        if isinstance(o, float) and not np.isfinite(o):
            return None
        return o

    dump = dict(
        summary=summary,
        paper=PAPER,
        linear=lin,
        regime={lab: {str(U): r for U, r in v.items()} for lab, v in regime.items()},
        bifurcation={s: {str(U): r for U, r in v.items()} for s, v in bif.items()},
        fig16=fig16,
        fig14=r14,
        fig17=r17,
    )
    with open(os.path.join(out, "results.json"), "w") as fh:
        json.dump(jsonable(dump), fh, indent=1)

    # ---- tables ------------------------------------------------------------
    lines = [
        "| reading | U∞* (linear, [0.25, 10]) | leading growth at U∞ = 1 / 3 / 4 | U∞ = 3 | U∞ = 3.558 | U∞ = 4 |",
        "|---|---|---|---|---|---|",
    ]

    def g_at(r, U):
        try:
            i = [round(u, 3) for u in r["U"]].index(round(U, 3))
        except ValueError:
            return "–"
        v = r["max_growth"][i]
        if v is None or not np.isfinite(v):
            return "no eq."
        m = r["modes"][i]
        osc = max(m["growth"]) if m and m["growth"] else -np.inf
        kind = "" if np.isclose(v, osc, rtol=1e-9, atol=0) else " (divergence)"
        return f"{v:+.3g}{kind}"

    def regime_cell(r):
        if r["failed"]:
            return f"blows up (t = {r['t_end']:.3g})"
        return f"{r['verdict']} (σ = {r['growth_rate']:+.2g}, A = {r['amplitude']:.2g})"

    for label, _, _ in READINGS:
        r = lin[label]
        crit = f"{r['U_crit']:.4f}" if r["U_crit"] is not None else f"none in [0.25, 10]: {r['reason']}"
        if r["crossings"]:
            crit += "; crossings " + ", ".join(f"{u:.3f} ({k})" for u, k in r["crossings"])
        cells = [regime_cell(regime[label][U]) for U in REGIME_U]
        lines.append(
            f"| {label} | {crit} | {g_at(r, 1.0)} / {g_at(r, 3.0)} / {g_at(r, 4.0)} | " + " | ".join(cells) + " |"
        )
    tables = ["## Reading options\n", *lines, ""]
    tables.append("## Bifurcation sweep\n")
    tables.append("| U∞ | from ξ* (paper) | from equilibrium + 1e-4 i |")
    tables.append("|---|---|---|")
    for U in bif_U:
        tables.append(f"| {U:g} | {regime_cell(bif['xi_star'][U])} | {regime_cell(bif['equilibrium'][U])} |")
    with open(os.path.join(out, "tables.md"), "w") as fh:
        fh.write("\n".join(tables) + "\n")

    # ---- figures -----------------------------------------------------------
    xe1 = complex(*eqs[1.0]["xi_eq"])
    plot_fig14(r14, xe1, out)
    plot_fig14(
        results[("fig14", "dphi_sign=-1")],
        xe1,
        out,
        name="fig14_U1_dphi_minus.png",
        title="Fig. 14 analogue, reading dphi_sign=-1: U∞ = 1, E = 1",
    )
    plot_fig15(
        {f"U∞ = {U:g}": regime["dphi_sign=-1"][U] for U in REGIME_U},
        out,
        name="fig15_regimes_dphi_minus.png",
        title="Fig. 15 analogue, reading dphi_sign=-1",
    )
    plot_fig15({f"U∞ = {U:g}": regime["docs/design.md reading (default)"][U] for U in REGIME_U}, out)
    plot_fig15(
        {f"U∞ = {U:g}": regime["diagnostic: default, φ measured from a fixed upstream point"][U] for U in REGIME_U},
        out,
        name="fig15_regimes_gauge.png",
        title="Fig. 15 analogue, diagnostic: φ measured from a fixed upstream point",
    )
    plot_fig16(fig16, base.replace(U_inf=1.0), out)
    plot_fig17(r17, L0, out)
    plot_growth(lin, out)
    plot_bifurcation(bif, out)
    summary["wall_seconds"] = time.time() - t_start
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(jsonable(summary), fh, indent=1)
    print("\n".join(short_summary(summary, lin, regime, out)))


def short_summary(summary: dict, lin: dict, regime: dict, out: str) -> list[str]:
    """The few lines the console gets; every number is in OUTDIR's files."""
    default = "docs/design.md reading (default)"
    r = lin[default]
    crit = f"{r['U_crit']:.4f}" if r["U_crit"] is not None else f"none ({r['reason']})"
    unstable = [lab for lab, v in lin.items() if v["U_crit"] is None and "unstable at every" in (v["reason"] or "")]
    cells = []
    for U in REGIME_U:
        x = regime[default][U]
        cells.append(f"U∞ = {U:g}: " + (f"blows up at t = {x['t_end']:.3g}" if x["failed"] else x["verdict"]))
    lift = summary["lift"]
    return [
        f"reproduce_paper{' --quick' if summary['quick'] else ''}: done in {summary['wall_seconds']:.0f} s",
        f"  critical speed U∞* of the default reading: {crit} (paper: {PAPER_U_CRIT})",
        f"  readings unstable at every U∞ of the grid: {len(unstable)} of {len(lin)}",
        "  default reading, regimes: " + "; ".join(cells),
        f"  lift at U∞ = 1: range {lift['range_percent']:.2g} % of L0 = {lift['L0']:.4f} (paper: about 3 %)",
        f"  files in {out}: tables.md (the tables), summary.json and results.json (every number), *.png",
    ]


if __name__ == "__main__":
    main()
