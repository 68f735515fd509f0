"""The gust part of ``validate_unsteady.py``: Küssner's and Sears's functions and the
typical section in a sinusoidal gust (its runs, its tables and its figures), kept
beside the script as validation_report.py is.

Conventions (docs/unsteady_validation.md, "Gusts"): e^{iks}, s = U∞t/b, the gust
velocity positive up, the lift positive up. References: the exact thin-airfoil
functions of :mod:`flutter_env.theory.gusts` (Küssner's by the inverse Fourier
transform of Sears's), not the exponential fits. Normalisation: the section's own
steady response (L∞ = the steady lift at the angle w₀/U∞; Sears's first harmonic over
a₀ ρ U∞ b w₀), as Wagner's lift ratio is.
"""

from __future__ import annotations

import math

import numpy as np

from flutter_env.analysis.gust_loads import KUSSNER_S, SEARS_K, kussner_lift, sears_run, section_gust_run
from flutter_env.geometry import thin_section
from flutter_env.structure import SectionParameters
from flutter_env.theory import kussner_function, kussner_jones, sears_function, sears_sparks
from flutter_env.theory.gusts import section_gust_response

from validation_tools import FLUTTER, MAIN_THICKNESS, convergence_order, log

__all__ = ["GUST", "gust_figures", "gust_part", "gust_tables", "gust_task"]

#: The resolutions of the gust runs: panels, step, Sears's cycles, the gust's w₀/U∞;
#: the section's reduced frequencies, speed (of each model's own U_F), settling time.
GUST = {
    "n": 120,
    "ds": 0.05,
    # the sharp front: the step is 1/4 of the others' (the convergence in Δs is in the record)
    "kussner_ds": 0.0125,
    "cycles": 4,
    "w0": 0.01,
    "section_k": (0.03, 0.12, 0.35, 0.7),
    "section_U_ratio": 0.7,
    "section_settle": 600.0,
}
KUSSNER_DS = (0.1, 0.05, 0.025, 0.0125)
SEARS_THICKNESS = (1, 2, 4, 12)


def gust_task(kind, kw):
    """One run of the gust part (called by validate_unsteady.task in the workers)."""
    kw = dict(kw)
    if kind == "kussner":
        return kussner_lift(thin_section(kw["thickness"], kw["n"]), kw["s"], ds=kw["ds"], w0=kw["w0"])
    if kind == "sears":
        af = thin_section(kw.pop("thickness"), kw.pop("n"))
        return sears_run(af, kw.pop("k"), **kw)
    if kind == "section_gust":
        af = thin_section(kw.pop("thickness"), kw.pop("n"))
        return section_gust_run(kw.pop("params"), kw.pop("U_star"), kw.pop("k"), airfoil=af, **kw)
    raise ValueError(kind)


def _sears_row(r, thickness) -> dict:
    S = complex(sears_function(r.k))
    return {
        "k": r.k,
        "thickness": thickness / 100,
        "S_real": r.S.real,
        "S_imag": r.S.imag,
        "exact_real": S.real,
        "exact_imag": S.imag,
        "magnitude_error": abs(r.S) / abs(S) - 1,
        "phase_error_deg": math.degrees(np.angle(r.S / S)),
        "S_2pi_real": r.S_2pi.real,
        "S_2pi_imag": r.S_2pi.imag,
        "magnitude_error_2pi": abs(r.S_2pi) / abs(S) - 1,
        "lift_slope_over_2pi": r.lift_slope / (2 * math.pi),
        "ds": r.ds,
        "n_panels": r.n_panels,
        "cycles": r.cycles,
        "w0": r.w0,
    }


def gust_part(quick, run_all, flutter_rows):
    """(record entries) kussner, sears, section_gust and their details."""
    g = GUST
    s = np.array(KUSSNER_S)
    exact = kussner_function(s)
    ds_series = () if quick else KUSSNER_DS
    thick_s = (MAIN_THICKNESS,) if quick else SEARS_THICKNESS
    k_conv = () if quick else (0.5, 1.0)
    cycles = 3 if quick else g["cycles"]
    base = {"n": g["n"], "w0": g["w0"]}
    kds = g["kussner_ds"]
    s_curve = np.round(np.arange(kds, 20.0 + 0.5 * kds, kds), 10)
    items = [("kussner", {**base, "thickness": MAIN_THICKNESS, "ds": kds, "s": s})]
    items += [("kussner", {**base, "thickness": MAIN_THICKNESS, "ds": kds, "s": s_curve})]
    items += [("kussner", {**base, "thickness": MAIN_THICKNESS, "ds": d, "s": s}) for d in ds_series]
    items += [("kussner", {**base, "thickness": t, "ds": kds, "s": s}) for t in (1, 4) if not quick]
    sears_items = [
        ("sears", {**base, "thickness": t, "k": k, "ds": g["ds"], "cycles": cycles}) for t in thick_s for k in SEARS_K
    ]
    sears_items += [
        ("sears", {**base, "thickness": MAIN_THICKNESS, "k": k, "ds": d, "cycles": cycles})
        for k in k_conv
        for d in (0.1, 0.025)
    ]
    section = []
    if not quick:
        lpw = next(r for r in flutter_rows if r["name"] == "LPW")
        params = SectionParameters.lee_price_wong()  # the linear spring (β_α = 0)
        U_panel = g["section_U_ratio"] * lpw["unsteady"]["speed"]
        U_theory = g["section_U_ratio"] * lpw["theodorsen"]["speed"]
        section = [
            (
                "section_gust",
                {
                    "thickness": FLUTTER["thickness"],
                    "n": FLUTTER["n_panels"],
                    "params": params,
                    "U_star": U_panel,
                    "k": k,
                    "dt": FLUTTER["dt"],
                    "w0": g["w0"],
                    "settle": g["section_settle"],
                },
            )
            for k in g["section_k"]
        ]
    out = run_all(items + sears_items + section, "gusts")
    it = iter(out)
    main = next(it)
    curve = next(it)
    by_ds = {d: next(it) for d in ds_series}
    by_t = {MAIN_THICKNESS: main}
    if not quick:
        by_t.update({t: next(it) for t in (1, 4)})
    kussner = [
        {
            "s": float(sv),
            "lift_ratio": float(v),
            "exact": float(e),
            "error": float(v / e - 1),
            "jones": float(kussner_jones(sv)),
            "sears_sparks": float(sears_sparks(sv)),
            "thickness": MAIN_THICKNESS / 100,
            "n_panels": g["n"],
            "ds": kds,
            "w0": g["w0"],
        }
        for sv, v, e in zip(s, main, exact, strict=True)
    ]
    for r in kussner:
        log(
            f"Küssner NACA 00{MAIN_THICKNESS:02d}: s = {r['s']:4.1f}  L/L_inf = {r['lift_ratio']:.5f}  exact"
            f" {r['exact']:.5f} ({100 * r['error']:+.2f} %)  Jones {r['jones']:.5f}"
            f"  Sears-Sparks {r['sears_sparks']:.5f}"
        )
    kd = {"curve": {"s": s_curve.tolist(), "lift_ratio": curve.tolist()}}
    if ds_series:
        vals = np.array([by_ds[d] for d in ds_series])
        orders, limits = [], []
        for j in range(len(s)):
            p, lim = convergence_order(ds_series[-3:], vals[-3:, j])
            orders.append(p)
            limits.append(lim)
        kd["convergence_ds"] = {
            "ds": list(ds_series),
            "lift_ratio": vals.tolist(),
            "error": (vals / exact - 1).tolist(),
            "order": orders,
            "richardson_limit": limits,
            "limit_error": (np.array(limits) / exact - 1).tolist(),
            "asymptotic": _asymptotic(vals),  # (the tables and the figure recompute it from lift_ratio)
        }
        log(
            "Küssner: order in ds "
            + ", ".join(f"{p:.2f}" for p in orders)
            + "; Richardson-limit error "
            + ", ".join(f"{100 * e:+.2f}%" for e in kd["convergence_ds"]["limit_error"])
        )
    if len(by_t) > 1:
        ts = sorted(by_t)
        errors = np.array([by_t[t] / exact - 1 for t in ts])
        fit = np.polyfit(np.array(ts) / 100, errors, 1)
        kd["thickness_series"] = {
            "thickness": [t / 100 for t in ts],
            "error": errors.tolist(),
            "error_at_zero_thickness": fit[1].tolist(),
        }
    # Sears
    res = iter(out[len(items) :])
    sears_all = [_sears_row(next(res), t) for t in thick_s for k in SEARS_K]
    sears = [r for r in sears_all if r["thickness"] == MAIN_THICKNESS / 100]
    for r in sears_all:
        log(
            f"Sears NACA 00{round(100 * r['thickness']):02d} k = {r['k']:4.2f}:"
            f" S = {r['S_real']:+.5f}{r['S_imag']:+.5f}i"
            f" exact {r['exact_real']:+.5f}{r['exact_imag']:+.5f}i: |S| {100 * r['magnitude_error']:+.2f} %,"
            f" phase {r['phase_error_deg']:+.2f} deg"
        )
    sd = {"thickness_rows": [r for r in sears_all if r["thickness"] != MAIN_THICKNESS / 100]}
    if k_conv:
        conv = {}
        for k in k_conv:
            rows = [_sears_row(next(res), MAIN_THICKNESS) for _ in (0.1, 0.025)]
            mid = next(r for r in sears if r["k"] == k)
            series = [rows[0], mid, rows[1]]
            mags = [r["magnitude_error"] for r in series]
            p, lim = convergence_order([0.1, 0.05, 0.025], mags)
            conv[str(k)] = {
                "ds": [r["ds"] for r in series],
                "magnitude_error": mags,
                "phase_error_deg": [r["phase_error_deg"] for r in series],
                "order": p,
                "limit_magnitude_error": lim,
            }
            log(f"Sears k = {k}: |S| error over ds 0.1, 0.05, 0.025: " + ", ".join(f"{100 * m:+.2f}%" for m in mags))
        sd["convergence_ds"] = conv
    if len(thick_s) > 1:
        zero = []
        thin = [t for t in thick_s if t <= 4]
        for k in SEARS_K:
            rows = [next(r for r in sears_all if r["k"] == k and round(100 * r["thickness"]) == t) for t in thin]
            tc = np.array(thin) / 100
            fm = np.polyfit(tc, [r["magnitude_error"] for r in rows], 1)
            fp = np.polyfit(tc, [r["phase_error_deg"] for r in rows], 1)
            zero.append(
                {
                    "k": k,
                    "magnitude_error_at_zero_thickness": fm[1],
                    "phase_error_deg_at_zero_thickness": fp[1],
                    "magnitude_slope_per_unit_tc": fm[0],
                }
            )
            log(f"Sears k = {k}: zero thickness |S| {100 * fm[1]:+.2f} %, phase {fp[1]:+.2f} deg")
        sd["zero_thickness"] = zero
    # the typical section
    section_rows = []
    for r in res:
        th = section_gust_response(SectionParameters.lee_price_wong(), U_theory, r.k)
        row = {
            "k": r.k,
            "U_star_panel": r.U_star,
            "U_star_theory": U_theory,
            "plunge_panel": [r.plunge.real, r.plunge.imag],
            "pitch_panel": [r.pitch.real, r.pitch.imag],
            "plunge_theory": [th.plunge.real, th.plunge.imag],
            "pitch_theory": [th.pitch.real, th.pitch.imag],
            "plunge_error": abs(r.plunge) / abs(th.plunge) - 1,
            "pitch_error": abs(r.pitch) / abs(th.pitch) - 1,
            "plunge_phase_error_deg": math.degrees(np.angle(r.plunge / th.plunge)),
            "pitch_phase_error_deg": math.degrees(np.angle(r.pitch / th.pitch)),
            "settle": r.settle,
            "periods": r.periods,
            "dt": r.dt,
            "n_panels": r.n_panels,
        }
        section_rows.append(row)
        log(
            f"section in a gust, k = {r.k:g}: |h|/b per w0/U panel {abs(r.plunge):.4f} / theory {abs(th.plunge):.4f}"
            f" ({100 * row['plunge_error']:+.2f} %); |alpha| {abs(r.pitch):.4f} / {abs(th.pitch):.4f}"
            f" ({100 * row['pitch_error']:+.2f} %)"
        )
    return kussner, kd, sears, sd, section_rows


# ---------------------------------------------------------------------------
# Tables
# ---------------------------------------------------------------------------


def _asymptotic(values) -> list[str]:
    """Per column of (resolutions × points), coarse to fine, what the three finest say:
    "converged" (they agree to 1e-4), "asymptotic" (they change monotonically, each change
    under 0.8 of the one before: Richardson's estimate means something) or "not"."""
    v = np.asarray(values)[-3:]
    d1, d2 = v[1] - v[0], v[2] - v[1]
    out = []
    for a, b, x in zip(d1, d2, v[2], strict=True):
        if max(abs(a), abs(b)) < 1e-4 * abs(x):
            out.append("converged")
        elif a * b > 0 and abs(b) < 0.8 * abs(a):
            out.append("asymptotic")
        else:
            out.append("not")
    return out


def _pct(x, digits=2):
    return f"{100 * x:+.{digits}f} %"


def gust_tables(record) -> list[str]:
    """The Markdown of the gust tables (empty for a record without them)."""
    if "kussner" not in record:
        return []
    lines = ["", "### Küssner", ""]
    kd = record["kussner_details"]
    zero = kd.get("thickness_series", {}).get("error_at_zero_thickness")
    head = "| s | exact ψ(s) | Jones | Sears–Sparks | panel L/L∞ | error |"
    head += " zero thickness |" if zero else ""
    lines += [head, "|---|---|---|---|---|---|" + ("---|" if zero else "")]
    for i, r in enumerate(record["kussner"]):
        line = (
            f"| {r['s']:g} | {r['exact']:.5f} | {r['jones']:.5f} | {r['sears_sparks']:.5f} | {r['lift_ratio']:.5f}"
            f" | {_pct(r['error'])} |"
        )
        lines.append(line + (f" {_pct(zero[i])} |" if zero else ""))
    conv = kd.get("convergence_ds")
    if conv:
        lines += ["", "| Δs | " + " | ".join(f"s = {r['s']:g}" for r in record["kussner"]) + " |"]
        lines += ["|---|" + "---|" * len(record["kussner"])]
        for d, err in zip(conv["ds"], conv["error"], strict=True):
            lines.append(f"| {d:g} | " + " | ".join(_pct(e) for e in err) + " |")
        asym = _asymptotic(conv["lift_ratio"])
        finest = conv["error"][-1]
        order = {"asymptotic": lambda p, e: f"{p:.2f}", "converged": lambda p, e: "converged", "not": lambda p, e: "—"}
        limit = {"asymptotic": lambda x, e: _pct(x), "converged": lambda x, e: _pct(e), "not": lambda x, e: "—"}
        cols = list(zip(conv["order"], conv["limit_error"], finest, asym, strict=True))
        lines.append("| order | " + " | ".join(order[a](p, e) for p, _, e, a in cols) + " |")
        lines.append("| Δs → 0 (Richardson) | " + " | ".join(limit[a](x, e) for _, x, e, a in cols) + " |")
        lines.append("")
        lines.append(
            "(—: the three finest are not in the asymptotic range: their changes do not shrink by 0.8 or more"
            " per halving; converged: they agree to 1e-4)"
        )
    lines += ["", "### Sears", ""]
    lines += [
        "| t/c | k | exact S(k) | panel S (own a₀) | \\|S\\| error | phase error | panel S (2π) | \\|S\\| error (2π) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    rows = record["sears"] + record["sears_details"].get("thickness_rows", [])
    for r in rows:
        lines.append(
            f"| {100 * r['thickness']:g} % | {r['k']:g} | {r['exact_real']:.4f}{r['exact_imag']:+.4f}i"
            f" | {r['S_real']:.4f}{r['S_imag']:+.4f}i | {_pct(r['magnitude_error'])} | {r['phase_error_deg']:+.2f}°"
            f" | {r['S_2pi_real']:.4f}{r['S_2pi_imag']:+.4f}i | {_pct(r['magnitude_error_2pi'])} |"
        )
    zt = record["sears_details"].get("zero_thickness")
    if zt:
        lines += [
            "",
            "| k | \\|S\\| error at zero thickness (1, 2, 4 %) | slope per 1 % t/c | phase error at zero thickness |",
        ]
        lines += ["|---|---|---|---|"]
        for z in zt:
            lines.append(
                f"| {z['k']:g} | {_pct(z['magnitude_error_at_zero_thickness'])}"
                f" | {_pct(z['magnitude_slope_per_unit_tc'] / 100)} | {z['phase_error_deg_at_zero_thickness']:+.2f}° |"
            )
    conv = record["sears_details"].get("convergence_ds")
    if conv:
        lines += ["", "| k | \\|S\\| error at Δs = 0.1, 0.05, 0.025 | phase error |", "|---|---|---|"]
        for k, c in conv.items():
            lines.append(
                f"| {k} | {', '.join(_pct(m) for m in c['magnitude_error'])}"
                f" | {', '.join(f'{p:+.2f}°' for p in c['phase_error_deg'])} |"
            )
    if record.get("section_gust"):
        lines += ["", "### The typical section in a gust", ""]
        lines += [
            "| k | \\|ĥ\\|/b per w₀/U∞: panel / Theodorsen–Sears | error | \\|α̂\\| per w₀/U∞: panel / theory | error "
            "| phase errors h, α |",
            "|---|---|---|---|---|---|",
        ]
        for r in record["section_gust"]:
            hp, ht = complex(*r["plunge_panel"]), complex(*r["plunge_theory"])
            ap, at = complex(*r["pitch_panel"]), complex(*r["pitch_theory"])
            lines.append(
                f"| {r['k']:g} | {abs(hp):.4f} / {abs(ht):.4f} | {_pct(r['plunge_error'])}"
                f" | {abs(ap):.4f} / {abs(at):.4f} | {_pct(r['pitch_error'])}"
                f" | {r['plunge_phase_error_deg']:+.2f}°, {r['pitch_phase_error_deg']:+.2f}° |"
            )
    return lines


# ---------------------------------------------------------------------------
# Figures
# ---------------------------------------------------------------------------


def gust_figures(plt, record, save):
    """The Küssner and Sears figures (none for a record without them)."""
    if "kussner" not in record:
        return []
    names = []
    kd = record["kussner_details"]
    s = np.array(kd["curve"]["s"])
    v = np.array(kd["curve"]["lift_ratio"])
    exact = kussner_function(s)
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8))
    left.plot(s, exact, "k-", linewidth=2, label="Küssner, exact (from Sears's function)")
    left.plot(s, kussner_jones(s), "k--", linewidth=1, label="R. T. Jones's fit")
    left.plot(s, sears_sparks(s), "k:", linewidth=1, label="Sears–Sparks fit")
    left.plot(s, v, color="tab:blue", linewidth=1.2, label=f"panel, NACA 00{MAIN_THICKNESS:02d}")
    keep = s >= 0.5
    right.plot(s[keep], 100 * (v[keep] / exact[keep] - 1), color="tab:blue", label=f"panel, Δs = {GUST['kussner_ds']}")
    right.plot(s[keep], 100 * (kussner_jones(s[keep]) / exact[keep] - 1), "k--", linewidth=1, label="Jones's fit")
    right.plot(s[keep], 100 * (sears_sparks(s[keep]) / exact[keep] - 1), "k:", linewidth=1, label="Sears–Sparks fit")
    conv = kd.get("convergence_ds")
    if conv:
        ok = np.array([a == "asymptotic" for a in _asymptotic(conv["lift_ratio"])])
        right.plot(
            np.array(KUSSNER_S)[ok], 100 * np.array(conv["limit_error"])[ok], "rD", label=r"panel, $\Delta s \to 0$"
        )
    right.axhspan(-3, 3, color="0.93", zorder=0)
    right.axhline(0, color="k", linewidth=0.6)
    right.set_ylim(-12, 12)
    for ax in (left, right):
        ax.set_xlabel("s = U t / b (semichords the front has travelled past the leading edge)")
    left.set_ylabel(r"$L(s)/L_\infty$")
    right.set_ylabel(r"over exact $\psi(s)$ $-$ 1  (%)")
    left.set_title("Sharp-edged gust: lift over the section's steady lift at the angle w0/U", fontsize=10)
    right.set_title("Error; grey band: ±3 %", fontsize=10)
    left.legend(fontsize=8, loc="lower right")
    right.legend(fontsize=8, loc="upper right")
    names.append(save(fig, "kussner.png"))
    # Sears: the complex plane and the errors against k
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8))
    kk = np.geomspace(0.01, 3.0, 300)
    S = sears_function(kk)
    left.plot(S.real, S.imag, "k-", linewidth=1.5, label="Sears, exact")
    rows = record["sears"] + record["sears_details"].get("thickness_rows", [])
    thick = sorted({r["thickness"] for r in rows})
    colours = plt.cm.viridis(np.linspace(0, 0.85, len(thick)))
    for t, c in zip(thick, colours, strict=True):
        rr = sorted((r for r in rows if r["thickness"] == t), key=lambda r: r["k"])
        left.plot(
            [r["S_real"] for r in rr],
            [r["S_imag"] for r in rr],
            "o",
            color=c,
            label=f"panel, NACA 00{round(100 * t):02d}",
        )
        right.plot(
            [r["k"] for r in rr],
            [100 * r["magnitude_error"] for r in rr],
            "o-",
            color=c,
            label=f"|S|, 00{round(100 * t):02d}",
        )
    for r in record["sears"]:
        left.annotate(
            f"k = {r['k']:g}", (r["exact_real"], r["exact_imag"]), fontsize=7, xytext=(4, 4), textcoords="offset points"
        )
    zt = record["sears_details"].get("zero_thickness")
    if zt:
        right.plot(
            [z["k"] for z in zt],
            [100 * z["magnitude_error_at_zero_thickness"] for z in zt],
            "rD",
            label="|S|, zero thickness",
        )
    right.set_xscale("log")
    right.axhspan(-3, 3, color="0.93", zorder=0)
    right.axhline(0, color="k", linewidth=0.6)
    left.set_xlabel("Re S")
    left.set_ylabel("Im S")
    left.set_aspect("equal")
    left.set_title("Sinusoidal gust at the mid-chord: S(k), lift over a₀ρUb w0", fontsize=10)
    right.set_xlabel("k")
    right.set_ylabel(r"$|S|$ over exact $-$ 1  (%)")
    right.set_title("Error of |S| (own lift slope); grey band: ±3 %", fontsize=10)
    left.legend(fontsize=8)
    right.legend(fontsize=8)
    names.append(save(fig, "sears.png"))
    return names
