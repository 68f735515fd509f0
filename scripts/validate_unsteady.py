"""Validation of the unsteady panel method against classical unsteady theory.

    python scripts/validate_unsteady.py [--quick] [--json FILE] [--figures DIR]
                                        [--workers N | --scheduler ADDRESS]

Computes, on thin symmetric NACA 00tt sections of chord 2 (b = 1, U∞ = ρ = 1):

* ``wagner``: the lift after an impulsive start at 1°, L(s)/L∞ at s = 0.5, 1,
  2, 5, 10, 20, against the exact Wagner function (and R. T. Jones's
  approximation); its thickness series, extrapolated to zero thickness, and
  its convergence in Δs and in the number of panels n;
* ``theodorsen``: harmonic plunge and pitch about the quarter chord at k =
  0.05, 0.1, 0.2, 0.5, 1: the lift's amplitude and phase and C(k) with the
  non-circulatory lift removed, normalised by the section's own lift slope and
  by 2π; the thickness series; convergence in Δs, n, wake length and run length;
* ``flutter``: typical-section flutter speeds U_F/(b ω_α) of five parameter
  sets: Theodorsen's p-k (flutter_env.theory.theodorsen), an independent
  solution of Theodorsen's flutter determinant, the panel model coupled to
  the springs (zero of time-simulation growth rates), and the p-k method with
  the panel model's own measured C(k); for the textbook set the convergence of
  U_F in Δt, n, thickness and wake length;
* ``kussner``, ``sears``, ``section_gust``: the section in a vertical gust
  (scripts/validation_gusts.py): Küssner's lift on NACA 0002 entering a sharp-edged
  gust (front at the leading edge at s = 0) at s = 1, 2, 4, 6, 10, 20 and its
  convergence in Δs; Sears's function (first-harmonic lift in a sinusoidal gust at
  the mid-chord) at k = 0.05-1 on NACA 0001, 0002, 0004 (extrapolated to zero
  thickness) and 0012; the LPW section on linear springs at 0.7 of each model's own
  U_F in a sinusoidal gust, the panel model against the linear Theodorsen-Sears model;
* ``lco``: the Lee-Price-Wong section with the cubic pitch spring β_α = 3 at
  U/U_F = 1.05-1.2 (each model's own U_F), the panel model against the Jones
  model, and the measured causes of the difference (aerodynamic nonlinearity
  by the amplitude scaling with β, thickness, the wake (truncated, no far wake), time step, panels).

``--quick`` (under 3 minutes on 2 cores) runs a reduced set: Wagner at 2 and 4 %,
C(k) at four k, the textbook flutter speed, Küssner and Sears on NACA 0002 (three
cycles) and one LCO of the textbook section.
The figures of docs/unsteady_validation/ and its JSON were made by

    python scripts/validate_unsteady.py --figures docs/unsteady_validation \\
        --json docs/unsteady_validation/validation.json

Every independent run goes through flutter_env.analysis.parallel.map_points
(local processes, ``--workers``, default 2; or a Dask cluster, ``--scheduler``);
each worker uses one BLAS thread.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread per worker: the runs are parallel already

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from types import SimpleNamespace  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from validation_gusts import gust_part, gust_task
from validation_report import figures, own_circulation_of, own_measured_loads_of, tables

from flutter_env.analysis import (  # noqa: E402
    MeasuredCirculation,
    flutter_speed,
    harmonic_run,
    map_points,  # noqa: E402
    panel_flutter_speed,
    panel_section_lco,
    pk_with_circulation,
    section_growth_rate,
    section_lco,
    theodorsen_function,
    wagner_lift,
)
from flutter_env.analysis.panel_loads import WAGNER_S
from flutter_env.analysis.parallel import scheduler_executor  # noqa: E402
from flutter_env.geometry import thin_section
from flutter_env.structure import SectionParameters  # noqa: E402
from flutter_env.theory import flutter_determinant, jones_wagner_function, wagner_function

from validation_tools import (  # the settings of the validation runs, and its tools
    CK_CYCLES,
    CK_DS,
    CK_N,
    FLUTTER,
    FLUTTER_SETS,
    LCO_DT,
    MAIN_THICKNESS,
    OWN_C_K,
    SWEEP_UP,
    THEODORSEN_K,
    WAGNER_DS,
    WAGNER_N,
    MeasuredAerodynamics,
    convergence_order,
    describing_function_lco,
    log,
)

SETS = FLUTTER_SETS
T0 = time.time()


# ---------------------------------------------------------------------------
# Work items (module level: pickled by reference for the workers)
# ---------------------------------------------------------------------------


def task(item):
    kind, kw = item
    kw = dict(kw)
    if kind == "wagner":
        af = thin_section(kw["thickness"], kw["n"])
        return wagner_lift(af, kw["s"], ds=kw["ds"], **kw.get("config", {}))
    if kind == "harmonic":
        af = thin_section(kw.pop("thickness_pct"), kw.pop("n"))
        k, motion = kw.pop("k"), kw.pop("motion")
        return harmonic_run(af, k, motion, **kw)
    if kind == "flutter":
        return panel_flutter_speed(kw.pop("params"), workers=1, **kw)
    if kind == "growth":
        return section_growth_rate(kw.pop("params"), kw.pop("speed"), **kw)
    if kind == "lco":
        return panel_section_lco(kw.pop("params"), kw.pop("U_ratio"), **kw)
    if kind == "sweep":
        return lco_sweep_panel(kw.pop("params"), kw.pop("U_ratios"), **kw)
    return gust_task(kind, kw)


def lco_sweep_panel(params, U_ratios, *, initial_state=None, **options):
    """Panel-model limit cycles along ``U_ratios``, each started from the previous one's final
    structural state (the flow restarted steady about it); the first from ``initial_state``
    (default: panel_section_lco's, the Jones model's cycle)."""
    out, state = [], initial_state
    for u in U_ratios:
        r = panel_section_lco(params, u, initial_state=state, **options)
        out.append(r)
        state = r.final_state
    return out


#: Set by main: the local worker count (used when no executor is given), the thicknesses
#: of the C(k) series and whether the C(k) and flutter convergence studies run.
RUN = {"workers": 2, "ck_thicknesses": (1, 2, 4, 8), "convergence": True}


def run_all(items, executor, desc):
    return map_points(task, items, executor, workers=RUN["workers"], desc=desc)


# ---------------------------------------------------------------------------
# Wagner
# ---------------------------------------------------------------------------


def wagner_part(quick, executor):
    s = np.array(WAGNER_S)
    exact = wagner_function(s)
    thick = (2, 4) if quick else (1, 2, 4, 8, 12)
    ds_series = () if quick else (0.1, 0.05, 0.025, 0.0125)
    ds_thick = () if quick else (1, 2, 4)
    n_series = () if quick else (60, 80, 120, 160, 240)
    items = [("wagner", {"thickness": t, "n": WAGNER_N, "ds": WAGNER_DS, "s": s}) for t in thick]
    items += [("wagner", {"thickness": t, "n": WAGNER_N, "ds": d, "s": s}) for t in ds_thick for d in ds_series]
    items += [("wagner", {"thickness": MAIN_THICKNESS, "n": n, "ds": WAGNER_DS, "s": s}) for n in n_series]
    # the whole curve for the figure
    s_curve = np.round(np.arange(0.05, 20.0001, 0.05), 10)
    items += [("wagner", {"thickness": t, "n": WAGNER_N, "ds": WAGNER_DS, "s": s_curve}) for t in thick]
    out = run_all(items, executor, "Wagner")
    by_t = dict(zip(thick, out[: len(thick)], strict=True))
    i = len(thick)
    by_ds = {}
    for t in ds_thick:
        for d in ds_series:
            by_ds[t, d] = out[i]
            i += 1
    by_n = {}
    for n in n_series:
        by_n[n] = out[i]
        i += 1
    curves = dict(zip(thick, out[i:], strict=True))
    main = by_t[MAIN_THICKNESS]
    rows = [
        {
            "s": float(sv),
            "lift_ratio": float(v),
            "exact": float(e),
            "jones": float(jones_wagner_function(sv)),
            "error": float(v / e - 1),
            "thickness": MAIN_THICKNESS / 100,
            "n_panels": WAGNER_N,
            "ds": WAGNER_DS,
        }
        for sv, v, e in zip(s, main, exact, strict=True)
    ]
    for r in rows:
        log(
            f"Wagner NACA 00{MAIN_THICKNESS:02d}: s = {r['s']:5.1f}  L/L_inf = {r['lift_ratio']:.5f}  "
            f"exact {r['exact']:.5f}  ({100 * r['error']:+.2f} %)  Jones {r['jones']:.5f}"
        )
    # thickness series: linear fit of the error in t/c, intercept = zero thickness
    tc = np.array(thick) / 100
    errors = np.array([by_t[t] / exact - 1 for t in thick])  # (n_t, n_s)
    fit = np.polyfit(tc, errors, 1) if len(thick) >= 2 else None
    thickness = {
        "thickness": tc.tolist(),
        "lift_ratio": {str(t): by_t[t].tolist() for t in thick},
        "error_slope_per_unit_tc": fit[0].tolist(),
        "error_at_zero_thickness": fit[1].tolist(),
    }
    log(
        "Wagner error extrapolated to zero thickness: "
        + ", ".join(f"s={sv:g}: {100 * e:+.2f} %" for sv, e in zip(s, fit[1], strict=True))
    )
    conv = {}
    if ds_series:
        conv["ds"] = {"ds": list(ds_series)}
        for t in ds_thick:
            vals = np.array([by_ds[t, d] for d in ds_series])  # (n_ds, n_s)
            orders, limits = [], []
            for j in range(len(s)):
                p, lim = convergence_order(ds_series[-3:], vals[-3:, j])
                orders.append(p)
                limits.append(lim)
            conv["ds"][str(t)] = {
                "lift_ratio": vals.tolist(),
                "order": orders,
                "richardson_limit": limits,
                "limit_error": (np.array(limits) / exact - 1).tolist(),
            }
            log(
                f"Wagner {t} %: order in ds "
                + ", ".join(f"{p:.2f}" for p in orders)
                + "; Richardson-limit error "
                + ", ".join(f"{100 * e:+.2f}%" for e in conv["ds"][str(t)]["limit_error"])
            )
        # zero thickness of the ds -> 0 limits
        lim = np.array([conv["ds"][str(t)]["limit_error"] for t in ds_thick])
        f2 = np.polyfit(np.array(ds_thick) / 100, lim, 1)
        conv["ds"]["limit_error_at_zero_thickness"] = f2[1].tolist()
        log("Wagner error, ds -> 0 then t -> 0: " + ", ".join(f"{100 * e:+.2f}%" for e in f2[1]))
    if n_series:
        vals = np.array([by_n[n] for n in n_series])
        ref = vals[-1]
        conv["n"] = {"n": list(n_series), "lift_ratio": vals.tolist()}
        p, _ = convergence_order([1 / 60, 1 / 120, 1 / 240], [by_n[60][1], by_n[120][1], by_n[240][1]])
        conv["n"]["order_s1"] = p
        conv["n"]["max_change_from_n120_to_n240"] = float(np.max(np.abs(by_n[120] - ref) / ref))
        log(
            f"Wagner: order in n at s = 1: {p:.2f}; n = 120 vs 240 differ by "
            f"{conv['n']['max_change_from_n120_to_n240']:.1e}"
        )
    return rows, {
        "thickness_series": thickness,
        "convergence": conv,
        "curves": {"s": s_curve.tolist(), **{str(t): c.tolist() for t, c in curves.items()}},
    }


# ---------------------------------------------------------------------------
# Theodorsen
# ---------------------------------------------------------------------------


def _ck_row(r: object, thickness_pct) -> dict:
    Ct = complex(theodorsen_function(r.k))
    C, C2 = r.circulation, r.circulation_2pi
    return {
        "k": r.k,
        "motion": r.motion,
        "thickness": thickness_pct / 100,
        "C_real": C.real,
        "C_imag": C.imag,
        "C_2pi_real": C2.real,
        "C_2pi_imag": C2.imag,
        "magnitude_error": abs(C) / abs(Ct) - 1,
        "phase_error_deg": math.degrees(np.angle(C / Ct)),
        "magnitude_error_2pi": abs(C2) / abs(Ct) - 1,
        "phase_error_2pi_deg": math.degrees(np.angle(C2 / Ct)),
        "lift_amplitude": abs(r.lift),
        "lift_phase_deg": r.lift_phase_deg,
        "lift_slope_over_2pi": r.lift_slope / (2 * math.pi),
        "a": r.a,
        "amplitude": r.amplitude,
        "lift_real": r.lift.real,
        "lift_imag": r.lift.imag,
        "moment_real": r.moment.real,
        "moment_imag": r.moment.imag,
        "n_panels": r.n_panels,
        "ds": r.ds,
        "cycles": r.cycles,
        "wake_length": r.wake_length,
    }


def theodorsen_part(quick, executor):
    ks = (0.1, 0.2, 0.5, 1.0) if quick else THEODORSEN_K
    thick = (MAIN_THICKNESS,) if quick else RUN["ck_thicknesses"]
    n_main = FLUTTER["n_panels"] if quick else CK_N
    cycles = 3 if quick else CK_CYCLES

    def item(t, k, m, n=n_main, **kw):
        base = {"thickness_pct": t, "n": n, "k": k, "motion": m, "ds": CK_DS, "cycles": cycles, "thickness": t / 100}
        return ("harmonic", {**base, **kw})

    items = [item(t, k, m) for t in thick for k in ks for m in ("plunge", "pitch")]
    tags = [("main", t, k, m) for t in thick for k in ks for m in ("plunge", "pitch")]
    convergence = not quick and RUN["convergence"]
    if convergence:
        for k in (0.5, 1.0):
            for d in (0.1, 0.05, 0.025, 0.0125):
                items.append(item(MAIN_THICKNESS, k, "pitch", ds=d))
                tags.append(("ds", k, d))
            for n in (60, 120, 240):
                items.append(item(MAIN_THICKNESS, k, "pitch", n=n))
                tags.append(("n", k, n))
        # wake length: k = 0.2, eight cycles (251 semichords), the wake truncated at L
        for L in (5, 10, 20, 40, 80, 160, None):
            items.append(item(MAIN_THICKNESS, 0.2, "pitch", cycles=8, wake_length=L))
            tags.append(("wake", 0.2, L))
        items.append(item(MAIN_THICKNESS, 0.2, "pitch", cycles=8, wake_length=10, far_wake="exponential"))
        tags.append(("wake", 0.2, "far"))
        for c in (3, 6):
            items.append(item(MAIN_THICKNESS, 0.05, "pitch", cycles=c))
            tags.append(("cycles", 0.05, c))
    out = run_all(items, executor, "C(k)")
    res = dict(zip(tags, out, strict=True))
    rows = [_ck_row(res["main", t, k, m], t) for t in thick for k in ks for m in ("plunge", "pitch")]
    for r in rows:
        if r["thickness"] == MAIN_THICKNESS / 100:
            log(
                f"C(k) NACA 00{MAIN_THICKNESS:02d} {r['motion']:6s} k = {r['k']:4.2f}: "
                f"|C| {100 * r['magnitude_error']:+.2f} %,"
                f" phase {r['phase_error_deg']:+.2f} deg (2pi-normalised {100 * r['magnitude_error_2pi']:+.2f} %);"
                f" lift {r['lift_amplitude']:.5f} at {r['lift_phase_deg']:+.2f} deg"
            )
    extra = {}
    if len(thick) >= 2:
        fits = []
        tc = np.array(thick) / 100
        for k in ks:
            for m in ("plunge", "pitch"):
                mag = [
                    next(
                        r["magnitude_error"]
                        for r in rows
                        if r["k"] == k and r["motion"] == m and r["thickness"] == t / 100
                    )
                    for t in thick
                ]
                ph = [
                    next(
                        r["phase_error_deg"]
                        for r in rows
                        if r["k"] == k and r["motion"] == m and r["thickness"] == t / 100
                    )
                    for t in thick
                ]
                fm, fp = np.polyfit(tc, mag, 1), np.polyfit(tc, ph, 1)
                fits.append(
                    {
                        "k": k,
                        "motion": m,
                        "magnitude_error_at_zero_thickness": fm[1],
                        "magnitude_slope_per_unit_tc": fm[0],
                        "phase_error_deg_at_zero_thickness": fp[1],
                        "phase_slope_deg_per_unit_tc": fp[0],
                    }
                )
                log(f"C(k) {m:6s} k = {k:4.2f}, zero thickness: |C| {100 * fm[1]:+.2f} %, phase {fp[1]:+.2f} deg")
        extra["zero_thickness"] = fits
    if convergence:
        conv = {}
        Ct = {k: complex(theodorsen_function(k)) for k in (0.05, 0.2, 0.5, 1.0)}
        for k in (0.5, 1.0):
            d_list = (0.1, 0.05, 0.025, 0.0125)
            mags = [abs(res["ds", k, d].circulation) / abs(Ct[k]) - 1 for d in d_list]
            phs = [math.degrees(np.angle(res["ds", k, d].circulation / Ct[k])) for d in d_list]
            p, lim = convergence_order(d_list[-3:], mags[-3:])
            pp, limp = convergence_order(d_list[-3:], phs[-3:])
            n_list = (60, 120, 240)
            magn = [abs(res["n", k, n].circulation) / abs(Ct[k]) - 1 for n in n_list]
            pn, limn = convergence_order([1 / n for n in n_list], magn)  # h ~ 1/n
            conv[str(k)] = {
                "ds": list(d_list),
                "magnitude_error": mags,
                "phase_error_deg": phs,
                "order_ds": p,
                "limit_magnitude_error": lim,
                "order_ds_phase": pp,
                "limit_phase_error_deg": limp,
                "n": list(n_list),
                "magnitude_error_n": magn,
                "order_n": pn,
                "limit_n": limn,
            }
            log(
                f"C({k}) pitch: order in ds {p:.2f} (limit {100 * lim:+.2f} %), phase order {pp:.2f} "
                f"(limit {limp:+.2f} deg); order in n {pn:.2f} (limit {100 * limn:+.2f} %)"
            )
        full = res["wake", 0.2, None].circulation
        wl = []
        for L in (5, 10, 20, 40, 80, 160):
            r = res["wake", 0.2, L]
            wl.append({"wake_length": r.wake_length, "deviation": abs(r.circulation / full - 1)})
        far = res["wake", 0.2, "far"]
        p_w = np.polyfit(np.log([w["wake_length"] for w in wl]), np.log([w["deviation"] for w in wl]), 1)[0]
        conv["wake_length"] = {
            "k": 0.2,
            "truncated": wl,
            "order": p_w,
            "full_wake_length": res["wake", 0.2, None].wake_length,
            "far_wake_exponential_deviation": abs(far.circulation / full - 1),
        }
        log(
            f"C(0.2): truncated wake, deviation ~ L^{p_w:.2f}; far wake (10 slots + exponential) vs full: "
            f"{conv['wake_length']['far_wake_exponential_deviation']:.1e}"
        )
        c3, c4, c6 = (
            res["cycles", 0.05, 3].circulation,
            res["main", MAIN_THICKNESS, 0.05, "pitch"].circulation,
            res["cycles", 0.05, 6].circulation,
        )
        conv["cycles"] = {
            "k": 0.05,
            "cycles": [3, CK_CYCLES, 6],
            "C": [[c.real, c.imag] for c in (c3, c4, c6)],
            "change_4_to_6": abs(c4 / c6 - 1),
        }
        log(f"C(0.05): 3, 4, 6 cycles: {c3:.5f}, {c4:.5f}, {c6:.5f}")
        extra["convergence"] = conv
    return rows, extra


# ---------------------------------------------------------------------------
# Flutter
# ---------------------------------------------------------------------------


def own_circulation(quick, executor, theodorsen_rows):
    """The panel model's C(k) at the flutter resolution (2π-normalised, plunge and pitch averaged)."""
    if quick:  # the quick C(k) runs are at the flutter resolution already
        rows = [r for r in theodorsen_rows if r["n_panels"] == FLUTTER["n_panels"]]
        ks = sorted({r["k"] for r in rows})
    else:
        ks = list(OWN_C_K)
        items = [
            (
                "harmonic",
                {
                    "thickness_pct": FLUTTER["thickness"],
                    "n": FLUTTER["n_panels"],
                    "k": k,
                    "motion": m,
                    "ds": FLUTTER["dt"],
                    "cycles": CK_CYCLES,
                },
            )
            for k in ks
            for m in ("plunge", "pitch")
        ]
        rows = [_ck_row(r, FLUTTER["thickness"]) for r in run_all(items, executor, "own C(k)")]
    C = [np.mean([complex(r["C_2pi_real"], r["C_2pi_imag"]) for r in rows if r["k"] == k]) for k in ks]
    loads = _own_loads(rows)
    return (
        MeasuredCirculation(ks, C),
        [
            {"k": k, "C_2pi_real": c.real, "C_2pi_imag": c.imag, "transfer": _pairs(T)}
            for k, c, T in zip(ks, C, loads.transfer, strict=True)
        ],
        loads,
    )


def _pairs(matrix):
    """A complex matrix as nested [re, im] pairs (JSON)."""
    return [[[z.real, z.imag] for z in row] for row in np.asarray(matrix, dtype=complex)]


def _own_loads(rows):
    """The panel model's whole measured load model (MeasuredAerodynamics) from the C(k) rows
    of its quarter-chord plunge and pitch runs."""
    runs = [
        SimpleNamespace(
            k=r["k"],
            motion=r["motion"],
            a=r["a"],
            amplitude=r["amplitude"],
            lift=complex(r["lift_real"], r["lift_imag"]),
            moment=complex(r["moment_real"], r["moment_imag"]),
        )
        for r in rows
    ]
    return MeasuredAerodynamics.from_runs(runs)


def flutter_part(quick, executor, theodorsen_rows):
    names = ("textbook",) if quick else tuple(SETS)
    own, own_rows, own_loads = own_circulation(quick, executor, theodorsen_rows)
    items = [("flutter", {"params": SETS[name], **FLUTTER}) for name in names]
    tags = [("main", name) for name in names]
    convergence = not quick and RUN["convergence"]
    if not quick:  # the LCO's flutter speed: LPW at the LCO time step
        items.append(("flutter", {"params": SETS["LPW"], **FLUTTER, "dt": LCO_DT, "bracket": 0.01}))
        tags.append(("LPW_dt", LCO_DT))
    if convergence:
        for dt in (0.1, 0.025):
            items.append(("flutter", {"params": SETS["textbook"], **FLUTTER, "dt": dt, "bracket": 0.01}))
            tags.append(("dt", dt))
        for n in (40, 160):
            items.append(("flutter", {"params": SETS["textbook"], **FLUTTER, "n_panels": n, "bracket": 0.01}))
            tags.append(("n", n))
        for t in (1, 4, 8):
            items.append(("flutter", {"params": SETS["textbook"], **FLUTTER, "thickness": t, "bracket": 0.01}))
            tags.append(("thickness", t))
        for L in (12.5, 25, 50, 100):
            items.append(("flutter", {"params": SETS["textbook"], **FLUTTER, "wake_length": L, "bracket": 0.01}))
            tags.append(("wake", L))
        # the growth-rate curve of the textbook section
        uf_t = flutter_speed(SETS["textbook"]).speed
        for f in (0.85, 0.9, 0.95, 1.05, 1.1, 1.15):
            items.append(("growth", {"params": SETS["textbook"], "speed": f * uf_t, **FLUTTER}))
            tags.append(("curve", f))
    out = dict(zip(tags, run_all(items, executor, "flutter"), strict=True))
    rows = []
    for name in names:
        p = SETS[name]
        th = flutter_speed(p)
        ind = flutter_determinant(p)
        jo = flutter_speed(p, "jones")
        un = out["main", name]
        pk = pk_with_circulation(p, own, around=th.speed)
        pk_loads = pk_with_circulation(p, own_loads, around=th.speed)
        row = {
            "name": name,
            "params": dataclasses.asdict(p),
            "theodorsen": {"speed": th.speed, "frequency": th.frequency},
            "independent": {"speed": ind[0], "frequency": ind[1], "method": "Theodorsen's flutter determinant"},
            "jones": {"speed": jo.speed, "frequency": jo.frequency},
            "unsteady": {
                "speed": un.speed,
                "frequency": un.frequency,
                "runs": len(un.samples),
                "samples": [[g.speed, g.rate, g.frequency] for g in un.samples],
                "settings": un.settings,
            },
            "pk_own_C": {"speed": pk.speed, "frequency": pk.frequency},
            "pk_own_loads": {"speed": pk_loads.speed, "frequency": pk_loads.frequency},
        }
        row["theodorsen_vs_independent"] = th.speed / ind[0] - 1
        row["unsteady_vs_independent"] = un.speed / ind[0] - 1
        row["unsteady_vs_pk_own_C"] = un.speed / pk.speed - 1
        row["unsteady_vs_theodorsen_pk"] = un.speed / th.speed - 1
        row["unsteady_vs_pk_own_loads"] = un.speed / pk_loads.speed - 1
        rows.append(row)
        log(
            f"flutter {name:8s}: Theodorsen p-k {th.speed:.5f}, determinant {ind[0]:.5f} "
            f"({row['theodorsen_vs_independent']:+.1e});"
            f" panel {un.speed:.5f} ({100 * row['unsteady_vs_independent']:+.2f} %), p-k with own C(k) {pk.speed:.5f}"
            f" (panel {100 * row['unsteady_vs_pk_own_C']:+.3f} %), with its own loads {pk_loads.speed:.5f}"
            f" (panel {100 * row['unsteady_vs_pk_own_loads']:+.3f} %);"
            f" frequency {un.frequency:.4f} vs {th.frequency:.4f}"
        )
    extra = {"own_C": own_rows}
    if not quick:
        extra["LPW_dt_0.1"] = out["LPW_dt", LCO_DT].speed
    if convergence:
        base = out["main", "textbook"].speed
        conv = {}
        for key, values in (
            ("dt", (0.1, 0.05, 0.025)),
            ("n", (40, 80, 160)),
            ("thickness", (1, 2, 4, 8)),
            ("wake", (12.5, 25, 50, 100, None)),
        ):
            speeds = []
            for v in values:
                if (
                    (key == "dt" and v == 0.05)
                    or (key == "n" and v == 80)
                    or (key == "thickness" and v == 2)
                    or (key == "wake" and v is None)
                ):
                    speeds.append(base)
                else:
                    speeds.append(out[key, v].speed)
            conv[key] = {"values": [None if v is None else v for v in values], "speed": speeds}
        p, lim = convergence_order((0.1, 0.05, 0.025), conv["dt"]["speed"])
        conv["dt"].update(order=p, limit=lim)
        pn, limn = convergence_order((1 / 40, 1 / 80, 1 / 160), conv["n"]["speed"])  # h ~ 1/n
        conv["n"].update(order=pn, limit=limn)
        ft = np.polyfit(np.array([1, 2, 4, 8]) / 100, conv["thickness"]["speed"], 1)
        conv["thickness"].update(slope_per_unit_tc=ft[0], zero_thickness=ft[1])
        conv["wake"]["deviation"] = [abs(s / base - 1) for s in conv["wake"]["speed"][:-1]]
        log(
            f"U_F textbook: dt order {p:.2f} (limit {lim:.5f}), n order {pn:.2f} (limit {limn:.5f}),"
            f" zero thickness {ft[1]:.5f}, truncated wakes {conv['wake']['deviation']}"
        )
        conv["LPW_dt_0.1"] = out["LPW_dt", LCO_DT].speed
        extra["convergence"] = conv
        curve = [[g.speed, g.rate, g.frequency] for g in (out["curve", f] for f in (0.85, 0.9, 0.95, 1.05, 1.1, 1.15))]
        extra["textbook_growth_curve"] = curve
    return rows, extra, (own, own_loads)


# ---------------------------------------------------------------------------
# LCO
# ---------------------------------------------------------------------------


def lco_part(quick, executor, flutter_rows, flutter_extra, own_models):
    own, own_loads = own_models
    rows, extra = [], {}
    if quick:
        p = SectionParameters.textbook(beta_alpha=3.0)
        uf = next(r for r in flutter_rows if r["name"] == "textbook")["unsteady"]["speed"]
        ratios = (1.1,)
        items = [("lco", {"params": p, "U_ratio": 1.1, "flutter_speed_value": uf, **FLUTTER})]
        tags = [("main", 1.1)]
        name = "textbook"
    else:
        p = SectionParameters.lee_price_wong(beta_alpha=3.0)
        uf = flutter_extra["LPW_dt_0.1"]
        uf05 = next(r for r in flutter_rows if r["name"] == "LPW")["unsteady"]["speed"]
        ratios = (1.05, 1.1, 1.15, 1.2)
        base = {"thickness": FLUTTER["thickness"], "n_panels": FLUTTER["n_panels"], "dt": LCO_DT}
        items = [("lco", {"params": p, "U_ratio": u, "flutter_speed_value": uf, **base}) for u in ratios]
        tags = [("main", u) for u in ratios]
        for beta in (12.0, 48.0):
            items.append(
                (
                    "lco",
                    {
                        "params": dataclasses.replace(p, beta_alpha=beta),
                        "U_ratio": 1.1,
                        "flutter_speed_value": uf,
                        **base,
                    },
                )
            )
            tags.append(("beta", beta))
        # swept up from the Jones model's cycle at the first speed, then down from the last
        sweep_ratios = SWEEP_UP + SWEEP_UP[-2::-1]
        items.append(("sweep", {"params": p, "U_ratios": sweep_ratios, "flutter_speed_value": uf, **base}))
        tags.append(("sweep", "up-down"))
        items.append(("lco", {"params": p, "U_ratio": 1.1, "flutter_speed_value": uf05, **base, "dt": 0.05}))
        tags.append(("dt", 0.05))
        items.append(("lco", {"params": p, "U_ratio": 1.1, "flutter_speed_value": uf, **base, "n_panels": 120}))
        tags.append(("n", 120))
        # the wake: 200 slots (20 semichords) without the far wake beyond them, at the same speed
        items.append(("lco", {"params": p, "U_ratio": 1.1, "flutter_speed_value": uf, **base, "far_wake": "none"}))
        tags.append(("wake", "truncated"))
        # thickness: each its own U_F, then the cycle
        for t in (4, 8):
            items.append(
                ("flutter", {"params": SectionParameters.lee_price_wong(), **base, "thickness": t, "bracket": 0.01})
            )
            tags.append(("uf_thickness", t))
        name = "LPW"
    out = dict(zip(tags, run_all(items, executor, "LCO"), strict=True))
    if not quick:
        second = []
        tags2 = []
        for t in (4, 8):
            second.append(
                (
                    "lco",
                    {
                        "params": p,
                        "U_ratio": 1.1,
                        "flutter_speed_value": out["uf_thickness", t].speed,
                        **base,
                        "thickness": t,
                    },
                )
            )
            tags2.append(("thickness", t))
        out.update(zip(tags2, run_all(second, executor, "LCO causes"), strict=True))
    for u in ratios:
        r = out["main", u]
        jones = section_lco(p, u)
        hb = jones.stable_harmonic_balance
        df_j = describing_function_lco(p, u, aero="jones", method="pk")[0]
        df_t = describing_function_lco(p, u)[0]
        df_own = describing_function_lco(p, u, circulation=own)[0]
        df_loads = describing_function_lco(p, u, circulation=own_loads)[0]
        row = {
            "section": name,
            "U_ratio": u,
            "unsteady": {
                "pitch_amplitude": r.pitch_amplitude,
                "plunge_amplitude": r.plunge_amplitude,
                "frequency": r.frequency,
                "status": r.status,
                "cycles": r.cycles,
                "time": r.time,
                "flutter_speed": r.flutter_speed,
                "settings": r.settings,
            },
            "jones": {
                "pitch_amplitude": jones.pitch_amplitude,
                "plunge_amplitude": jones.plunge_amplitude,
                "frequency": jones.frequency,
                "status": jones.status,
                "harmonic_balance": None if hb is None else hb.pitch_amplitude,
                "flutter_speed": jones.flutter_speed,
            },
            "describing_function": {"jones": df_j, "theodorsen": df_t, "own_C": df_own, "own_loads": df_loads},
            "pitch_vs_jones": r.pitch_amplitude / jones.pitch_amplitude - 1,
        }
        rows.append(row)
        log(
            f"LCO {name} U/U_F = {u:.2f}: panel {r.pitch_amplitude:.5f} rad ({r.status}, {r.cycles} cycles), Jones "
            f"{jones.pitch_amplitude:.5f} ({100 * row['pitch_vs_jones']:+.2f} %); DF: Jones {df_j:.5f}, "
            f"Theodorsen {df_t:.5f}, own C(k) {df_own:.5f}, own loads {df_loads:.5f}"
        )
    if not quick:
        ref = out["main", 1.1].pitch_amplitude
        causes = {"reference": {"U_ratio": 1.1, "pitch_amplitude": ref, "beta": 3.0}}
        scaled = [(3.0, ref)] + [(b, out["beta", b].pitch_amplitude) for b in (12.0, 48.0)]
        inv = np.array([1 / b for b, _ in scaled])
        a_sqrt_b = np.array([a * math.sqrt(b) for b, a in scaled])
        fit = np.polyfit(inv, a_sqrt_b, 1)
        causes["amplitude"] = {
            "beta": [b for b, _ in scaled],
            "pitch_amplitude": [a for _, a in scaled],
            "A_sqrt_beta": a_sqrt_b.tolist(),
            "A_sqrt_beta_linear_aero_limit": fit[1],
            "effect_at_beta3": a_sqrt_b[0] / fit[1] - 1,
            "jones_A_sqrt_beta": [
                section_lco(dataclasses.replace(p, beta_alpha=b), 1.1).pitch_amplitude * math.sqrt(b) for b, _ in scaled
            ],
        }
        causes["thickness"] = {
            "thickness": [0.02, 0.04, 0.08],
            "flutter_speed": [uf, out["uf_thickness", 4].speed, out["uf_thickness", 8].speed],
            "pitch_amplitude": [ref, out["thickness", 4].pitch_amplitude, out["thickness", 8].pitch_amplitude],
        }
        causes["wake"] = {
            "truncated": {
                "wake_length": 200 * LCO_DT,
                "pitch_amplitude": out["wake", "truncated"].pitch_amplitude,
                "status": out["wake", "truncated"].status,
            },
            "body": {"flutter_speed": uf, "pitch_amplitude": ref},
        }
        causes["dt"] = {
            "dt": [0.1, 0.05],
            "pitch_amplitude": [ref, out["dt", 0.05].pitch_amplitude],
            "flutter_speed": [uf, uf05],
        }
        causes["n"] = {"n": [80, 120], "pitch_amplitude": [ref, out["n", 120].pitch_amplitude]}
        sweep = out["sweep", "up-down"]
        extra["sweep"] = [
            {
                "U_ratio": r.U_ratio,
                "direction": "up" if i < len(SWEEP_UP) else "down",
                "pitch_amplitude": r.pitch_amplitude,
                "plunge_amplitude": r.plunge_amplitude,
                "frequency": r.frequency,
                "status": r.status,
                "cycles": r.cycles,
                "jones": section_lco(p, r.U_ratio).pitch_amplitude,
            }
            for i, r in enumerate(sweep)
        ]
        for r in extra["sweep"]:
            log(
                f"LCO sweep {r['direction']:4s} U/U_F = {r['U_ratio']:.2f}: panel {r['pitch_amplitude']:.5f} rad "
                f"({r['status']}, {r['cycles']} cycles), Jones {r['jones']:.5f}"
            )
        extra["causes"] = causes
        log(
            f"LCO causes at 1.1: A sqrt(beta) {a_sqrt_b.round(5).tolist()} -> linear-aero limit {fit[1]:.5f} "
            f"(amplitude effect {100 * causes['amplitude']['effect_at_beta3']:+.2f} %); thickness "
            f"{causes['thickness']['pitch_amplitude']}; truncated wake "
            f"{causes['wake']['truncated']['pitch_amplitude']:.5f};"
            f" dt 0.05 {out['dt', 0.05].pitch_amplitude:.5f}; n 120 {out['n', 120].pitch_amplitude:.5f}"
        )
    return rows, extra


# ---------------------------------------------------------------------------
# Figures


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a reduced set, under 3 minutes on 2 cores")
    ap.add_argument("--json", type=Path, default=None, help="write every number here")
    ap.add_argument("--figures", type=Path, default=None, help="write the PNG figures into this directory")
    ap.add_argument("--workers", type=int, default=2, help="local worker processes (default 2)")
    ap.add_argument("--scheduler", metavar="ADDRESS", default=None, help="run the cases on a Dask cluster")
    ap.add_argument(
        "--ck-thicknesses",
        default="1,2,4,8",
        metavar="T,T,...",
        help="t/c (%%) of the full run's C(k) series (default 1,2,4,8; must include 2)",
    )
    ap.add_argument(
        "--no-convergence",
        action="store_true",
        help="leave out the convergence studies of C(k) (Δs, n, wake, run length) and U_F (Δt, n, t, wake)",
    )
    ap.add_argument("--replot", type=Path, default=None, metavar="JSON", help="only draw the figures of a saved run")
    ap.add_argument(
        "--resume",
        type=Path,
        default=None,
        metavar="JSON",
        help="take the parts already in this record (e.g. a run's .partial.json) and run the rest",
    )
    args = ap.parse_args(argv)
    if args.workers < 1:
        ap.error(f"--workers must be >= 1, got {args.workers}")
    try:
        ck_thick = tuple(sorted({int(t) for t in args.ck_thicknesses.split(",")}))
    except ValueError:
        ap.error(f"--ck-thicknesses must be integers separated by commas, got {args.ck_thicknesses!r}")
    if MAIN_THICKNESS not in ck_thick or not all(1 <= t <= 30 for t in ck_thick):
        ap.error(f"--ck-thicknesses must lie in 1..30 and include {MAIN_THICKNESS}, got {args.ck_thicknesses!r}")
    RUN.update(workers=args.workers, ck_thicknesses=ck_thick, convergence=not args.no_convergence)
    if args.replot is not None:
        if args.figures is None:
            ap.error("--replot needs --figures DIR")
        record = json.loads(args.replot.read_text())
        figures(record, args.figures)
        (args.figures / "tables.md").write_text(tables(record))
        return 0
    record = {
        "command": "python scripts/validate_unsteady.py " + " ".join(sys.argv[1:] if argv is None else argv),
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__},
        "quick": args.quick,
        "run": {**RUN, "ck_thicknesses": list(RUN["ck_thicknesses"])},
    }
    if args.resume is not None:
        done = json.loads(args.resume.read_text())
        same = {k: v for k, v in done.get("run", record["run"]).items() if k != "workers"}  # (no number depends on it)
        if done.get("quick") != args.quick or same != {k: v for k, v in record["run"].items() if k != "workers"}:
            ap.error(f"--resume {args.resume}: that run's options differ from these")
        command = record["command"]
        record = {**done, **{k: v for k, v in record.items() if k not in done}}
        # the parts in the record keep the command and time that made them; this run's are added
        record["resumed_from"] = args.resume.name
        record["resumed_by"] = command
        record["seconds_before_resume"] = done.get("seconds_before_resume", done.get("seconds"))

    def checkpoint():  # the parts done so far, should a later one fail
        if args.json is not None:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            args.json.with_suffix(".partial.json").write_text(json.dumps(record, indent=1, default=float))

    with scheduler_executor(args.scheduler, args.workers) as executor:
        if "wagner" not in record:
            record["wagner"], record["wagner_details"] = wagner_part(args.quick, executor)
            checkpoint()
        if "theodorsen" not in record:
            record["theodorsen"], record["theodorsen_details"] = theodorsen_part(args.quick, executor)
            checkpoint()
        if "flutter" not in record:
            record["flutter"], record["flutter_details"], own = flutter_part(args.quick, executor, record["theodorsen"])
            checkpoint()
        else:
            own = (own_circulation_of(record), own_measured_loads_of(record))
        if "kussner" not in record:
            (
                record["kussner"],
                record["kussner_details"],
                record["sears"],
                record["sears_details"],
                record["section_gust"],
            ) = gust_part(args.quick, lambda items, desc: run_all(items, executor, desc), record["flutter"])
            checkpoint()
        if "lco" not in record:
            record["lco"], record["lco_details"] = lco_part(
                args.quick, executor, record["flutter"], record["flutter_details"], own
            )
    if args.json is not None:
        args.json.with_suffix(".partial.json").unlink(missing_ok=True)
    record["seconds"] = round(time.time() - T0, 1)
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(record, indent=1, default=float))
        log(f"wrote {args.json}")
    if args.figures is not None:
        figures(record, args.figures)
        (args.figures / "tables.md").write_text(tables(record))
    print(tables(record))
    log(f"done in {record['seconds']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
