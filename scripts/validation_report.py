"""The report of ``validate_unsteady.py``: the tables of docs/unsteady_validation.md (in
Markdown) and its figures, both from a run's record (the JSON the script writes), so a
record can be redrawn without running anything again (``--from-json``)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from validation_gusts import gust_figures, gust_tables

from flutter_env.analysis import (
    MeasuredCirculation,
    flutter_speed,
    theodorsen_function,
    theodorsen_loads,
    wagner_function,
)
from flutter_env.analysis.panel_loads import WAGNER_S
from flutter_env.structure import SectionParameters
from flutter_env.theory import jones_wagner_function

from validation_tools import (
    CK_DS,
    CK_N,
    FLUTTER,
    FLUTTER_SETS,
    MAIN_THICKNESS,
    THEODORSEN_K,
    WAGNER_DS,
    WAGNER_N,
    MeasuredAerodynamics,
    log,
)

__all__ = ["figures", "own_circulation_of", "own_measured_loads_of", "tables"]

SETS = FLUTTER_SETS

# ---------------------------------------------------------------------------


def _pct(x, digits=2):
    return f"{100 * x:+.{digits}f} %"


def tables(record) -> str:
    """The tables of docs/unsteady_validation.md, in Markdown, from a run's record."""
    lines = []
    w = record["wagner"]
    lines += ["### Wagner", "", "| s | exact Φ(s) | Jones | panel L/L∞ | error | zero thickness (Δs = 0.05) |"]
    lines += ["|---|---|---|---|---|---|"]
    zero = record["wagner_details"]["thickness_series"]["error_at_zero_thickness"]
    for r, z in zip(w, zero, strict=True):
        lines.append(
            f"| {r['s']:g} | {r['exact']:.5f} | {r['jones']:.5f} | {r['lift_ratio']:.5f} | {_pct(r['error'])} "
            f"| {_pct(z)} |"
        )
    conv = record["wagner_details"]["convergence"]
    if "ds" in conv:
        lines += [
            "",
            "| t/c | order in Δs (s = 0.5 … 20) | error of the Δs → 0 limit (s = 0.5 … 20) |",
            "|---|---|---|",
        ]
        for t in [k for k in conv["ds"] if k.isdigit()]:
            c = conv["ds"][t]
            lines.append(
                f"| {t} % | {', '.join(f'{p:.2f}' for p in c['order'])} | "
                f"{', '.join(_pct(e) for e in c['limit_error'])} |"
            )
        lines.append(
            "| 0 (extrapolated) | | " + ", ".join(_pct(e) for e in conv["ds"]["limit_error_at_zero_thickness"]) + " |"
        )
    lines += ["", "### Theodorsen", ""]
    lines += [
        "| t/c | k | motion | \\|L\\|/(ρU²bA): panel / Theodorsen | lift phase: panel / Theodorsen | C (own a₀) "
        "| \\|C\\| error | phase error | C (2π) | \\|C\\| error (2π) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in record["theodorsen"]:
        A = math.radians(0.5) if r["motion"] == "pitch" else math.radians(0.5) / r["k"]
        h, al = (-1j * A, 0.0) if r["motion"] == "plunge" else (0.0, -1j * A)
        L_t = complex(theodorsen_loads(h, al, r["k"], -0.5)[0])
        lines.append(
            f"| {100 * r['thickness']:g} % | {r['k']:g} | {r['motion']} | {r['lift_amplitude'] / A:.4f} / "
            f"{abs(L_t) / A:.4f} | {r['lift_phase_deg']:+.2f}° / {math.degrees(np.angle(L_t / -1j)):+.2f}° "
            f"| {r['C_real']:.4f}{r['C_imag']:+.4f}i | {_pct(r['magnitude_error'])} "
            f"| {r['phase_error_deg']:+.2f}° | {r['C_2pi_real']:.4f}{r['C_2pi_imag']:+.4f}i "
            f"| {_pct(r['magnitude_error_2pi'])} |"
        )
    zt = record["theodorsen_details"].get("zero_thickness")
    if zt:
        lines += [
            "",
            "| k | motion | |C| error at zero thickness | slope per 1 % t/c | phase error at zero thickness "
            "| slope per 1 % t/c |",
            "|---|---|---|---|---|---|",
        ]
        for z in zt:
            lines.append(
                f"| {z['k']:g} | {z['motion']} | {_pct(z['magnitude_error_at_zero_thickness'])} "
                f"| {_pct(z['magnitude_slope_per_unit_tc'] / 100)} | {z['phase_error_deg_at_zero_thickness']:+.2f}° "
                f"| {z['phase_slope_deg_per_unit_tc'] / 100:+.3f}° |"
            )
    lines += ["", "### Flutter", ""]
    lines += [
        "| set | Theodorsen p-k | determinant (independent) | Jones | panel (growth rates) | panel vs Theodorsen "
        "| p-k, own C(k) | panel vs own-C p-k | p-k, own loads | panel vs own-loads p-k "
        "| ω_F/ω_α panel / Theodorsen |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in record["flutter"]:
        lines.append(
            f"| {r['name']} | {r['theodorsen']['speed']:.5f} | {r['independent']['speed']:.5f} "
            f"| {r['jones']['speed']:.5f} | {r['unsteady']['speed']:.5f} | {_pct(r['unsteady_vs_independent'])} "
            f"| {r['pk_own_C']['speed']:.5f} | {_pct(r['unsteady_vs_pk_own_C'], 3)} "
            f"| {r['pk_own_loads']['speed']:.5f} | {_pct(r['unsteady_vs_pk_own_loads'], 3)} "
            f"| {r['unsteady']['frequency']:.4f} / {r['theodorsen']['frequency']:.4f} |"
        )
    lines += ["", "### LCO", ""]
    lines += [
        "| U/U_F | panel A (rad) | status, cycles | Jones A (time int.) | Jones HB | panel vs Jones "
        "| DF Jones | DF Theodorsen | DF own C(k) | DF own loads | panel plunge / Jones | panel ω/ω_α / Jones |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in record["lco"]:
        u, j, d = r["unsteady"], r["jones"], r["describing_function"]
        hb = "" if j["harmonic_balance"] is None else f"{j['harmonic_balance']:.5f}"
        lines.append(
            f"| {r['U_ratio']:g} | {u['pitch_amplitude']:.5f} | {u['status']}, {u['cycles']} | "
            f"{j['pitch_amplitude']:.5f} | {hb} | {_pct(r['pitch_vs_jones'])} | {d['jones']:.5f} | "
            f"{d['theodorsen']:.5f} | {d['own_C']:.5f} | {d['own_loads']:.5f} "
            f"| {u['plunge_amplitude']:.4f} / {j['plunge_amplitude']:.4f} "
            f"| {u['frequency']:.4f} / {j['frequency']:.4f} |"
        )
    causes = record["lco_details"].get("causes")
    if causes:
        lines += ["", "| cause (U/U_F = 1.1) | setting | panel A (rad) | vs reference |", "|---|---|---|---|"]
        ref = causes["reference"]["pitch_amplitude"]
        lines.append(f"| reference | NACA 0002, n = 80, Δt = 0.1, body wake, β_α = 3 | {ref:.5f} | |")
        a = causes["amplitude"]
        for b, amp, jas in zip(a["beta"][1:], a["pitch_amplitude"][1:], a["jones_A_sqrt_beta"][1:], strict=True):
            lines.append(
                f"| amplitude | β_α = {b:g}: A√β_α = {amp * math.sqrt(b):.5f} (Jones {jas:.5f}) | {amp:.5f} "
                f"| A√β_α {_pct(amp * math.sqrt(b) / (ref * math.sqrt(3)) - 1)} |"
            )
        th = causes["thickness"]
        for t, uf, amp in zip(th["thickness"][1:], th["flutter_speed"][1:], th["pitch_amplitude"][1:], strict=True):
            lines.append(
                f"| thickness | t/c = {100 * t:g} % (own U_F = {uf:.4f}) | {amp:.5f} | {_pct(amp / ref - 1)} |"
            )
        w = causes["wake"]["truncated"]
        lines.append(
            f"| wake | truncated at {w['wake_length']:g} semichords, no far wake (same speed) "
            f"| {w['pitch_amplitude']:.5f} "
            f"| {_pct(w['pitch_amplitude'] / ref - 1)} |"
        )
        for label, setting, amp in (
            ("time step", "Δt = 0.05", causes["dt"]["pitch_amplitude"][1]),
            ("panels", "n = 120", causes["n"]["pitch_amplitude"][1]),
        ):
            lines.append(f"| {label} | {setting} | {amp:.5f} | {_pct(amp / ref - 1)} |")
    sweep = record["lco_details"].get("sweep")
    if sweep:
        lines += ["", "| sweep | U/U_F | panel A (rad) | status, cycles | Jones A (rad) | panel vs Jones |"]
        lines.append("|---|---|---|---|---|---|")
        for r in sweep:
            lines.append(
                f"| {r['direction']} | {r['U_ratio']:g} | {r['pitch_amplitude']:.5f} | {r['status']}, {r['cycles']} "
                f"| {r['jones']:.5f} | {_pct(r['pitch_amplitude'] / r['jones'] - 1)} |"
            )
    lines += gust_tables(record)
    return "\n".join(lines) + "\n"


def figures(record, out: Path):
    """Every figure of docs/unsteady_validation.md from a run's record."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    for draw in FIGURES:
        name = draw(plt, record, out)
        if name:
            log(f"wrote {out / name}")
    for name in gust_figures(plt, record, lambda fig, name: _save(plt, fig, out, name)):
        log(f"wrote {out / name}")


def _save(plt, fig, out: Path, name: str) -> str:
    fig.tight_layout()
    fig.savefig(out / name, dpi=120)
    plt.close(fig)
    return name


def _loglog_fit(ax, x, y, colour, label):
    """Points and their least-squares power law on log-log axes; returns the order."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = y > 0
    p, c = np.polyfit(np.log(x[keep]), np.log(y[keep]), 1)
    ax.loglog(x[keep], y[keep], "o", color=colour)
    xx = np.geomspace(x[keep].min(), x[keep].max(), 20)
    ax.loglog(xx, np.exp(c) * xx**p, "-", color=colour, linewidth=1, label=f"{label}: order {p:.2f}")
    return p


def fig_wagner(plt, record, out):
    det = record["wagner_details"]
    curves = det["curves"]
    s = np.array(curves["s"])
    # the first two steps carry the start's apparent-mass impulse (~1/Δs, then its rebound): off the scale
    shown = s > 2.5 * WAGNER_DS
    s = s[shown]
    exact = wagner_function(s)
    jones = jones_wagner_function(s)
    thick = [k for k in curves if k != "s"]
    colours = plt.cm.viridis(np.linspace(0, 0.85, len(thick)))
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8))
    left.plot(s, exact, "k-", linewidth=2, label="Wagner, exact")
    left.plot(s, jones, "k--", linewidth=1, label="R. T. Jones's approximation")
    right.plot(s, 100 * (jones / exact - 1), "k--", linewidth=1, label="R. T. Jones's approximation")
    for t, c in zip(thick, colours, strict=True):
        v = np.array(curves[t])[shown]
        left.plot(s, v, color=c, linewidth=1, label=f"panel, NACA 00{int(t):02d}")
        right.plot(s, 100 * (v / exact - 1), color=c, linewidth=1.2, label=f"panel, NACA 00{int(t):02d}")
    zero = det["thickness_series"]["error_at_zero_thickness"]
    right.plot(WAGNER_S, 100 * np.array(zero), "rs", markerfacecolor="none", label="extrapolated to zero thickness")
    lim = det["convergence"].get("ds", {}).get("limit_error_at_zero_thickness")
    if lim is not None:
        right.plot(WAGNER_S, 100 * np.array(lim), "rD", label=r"$\Delta s \to 0$, then zero thickness")
    for ax in (left, right):
        for sv in WAGNER_S:
            ax.axvline(sv, color="0.85", linewidth=0.6, zorder=0)
        ax.set_xlabel("s = U t / b (semichords travelled)")
    right.axhspan(-2, 2, color="0.93", zorder=0)
    right.axhline(0, color="k", linewidth=0.6)
    right.set_ylim(-6, 2)
    left.set_ylabel(r"$L(s)/L_\infty$")
    right.set_ylabel(r"$L(s)/L_\infty$ over exact Wagner $\Phi(s)$ $-$ 1  (%)")
    left.set_title(
        r"Impulsive start at 1$\degree$: lift over the section's own steady lift"
        f"\n(from s = {3 * WAGNER_DS:g}: the first two steps carry the start's apparent-mass impulse)",
        fontsize=10,
    )
    right.set_title(rf"Error (n = {WAGNER_N}, $\Delta s$ = {WAGNER_DS}); grey band: $\pm$2 %", fontsize=10)
    left.legend(fontsize=8, loc="lower right")
    right.legend(fontsize=8, loc="lower right")
    left.set_ylim(0.45, 1.0)
    return _save(plt, fig, out, "wagner.png")


def fig_wagner_convergence(plt, record, out):
    conv = record["wagner_details"]["convergence"]
    if "ds" not in conv:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.3))
    ds = np.array(conv["ds"]["ds"])
    exact = wagner_function(WAGNER_S)
    series = conv["ds"][str(MAIN_THICKNESS)]
    vals = np.array(series["lift_ratio"])
    for j, c in zip((1, 2, 3), ("tab:blue", "tab:orange", "tab:green"), strict=True):
        err = np.abs(vals[:, j] - series["richardson_limit"][j]) / exact[j]
        _loglog_fit(axes[0], ds, err, c, f"s = {WAGNER_S[j]:g}")
    axes[0].set_xlabel(r"$\Delta s = U\Delta t/b$")
    axes[0].set_ylabel(r"|L/L$_\infty$ $-$ its Richardson limit| / $\Phi$")
    axes[0].set_title(f"Time step, NACA 00{MAIN_THICKNESS:02d}, n = {WAGNER_N}", fontsize=10)
    axes[0].legend(fontsize=8)
    th = record["wagner_details"]["thickness_series"]
    tc = 100 * np.array(th["thickness"])
    errs = {t: np.array(v) / exact - 1 for t, v in th["lift_ratio"].items()}
    ds_t = [int(t) for t in conv["ds"] if t.isdigit()]
    for j, c in zip((1, 2, 3), ("tab:blue", "tab:orange", "tab:green"), strict=True):
        y = 100 * np.array([errs[str(int(t))][j] for t in tc])
        axes[1].plot(tc, y, "o", color=c, label=rf"s = {WAGNER_S[j]:g}, $\Delta s$ = {WAGNER_DS}")
        xx = np.linspace(0, tc.max(), 10)
        axes[1].plot(
            xx,
            100 * (th["error_at_zero_thickness"][j] + th["error_slope_per_unit_tc"][j] * xx / 100),
            "-",
            color=c,
            linewidth=0.8,
        )
        lim = [100 * conv["ds"][str(t)]["limit_error"][j] for t in ds_t]
        axes[1].plot(ds_t, lim, "D", color=c, markerfacecolor="none", label=rf"s = {WAGNER_S[j]:g}, $\Delta s \to 0$")
        z = 100 * conv["ds"]["limit_error_at_zero_thickness"][j]
        axes[1].plot([0], [z], "*", color=c, markersize=11)
    axes[1].axhline(0, color="k", linewidth=0.6)
    axes[1].set_xlabel("thickness t/c (%)")
    axes[1].set_ylabel(r"$L/L_\infty$ over $\Phi$ $-$ 1 (%)")
    axes[1].set_title("Thickness: linear; stars: zero thickness of the $\\Delta s \\to 0$ limits", fontsize=10)
    axes[1].legend(fontsize=7, ncol=2)
    n = np.array(conv["n"]["n"])
    vals = np.array(conv["n"]["lift_ratio"])
    for j, c in zip((1, 2, 3), ("tab:blue", "tab:orange", "tab:green"), strict=True):
        err = np.abs(vals[:-1, j] - vals[-1, j]) / exact[j]
        _loglog_fit(axes[2], n[:-1], err, c, f"s = {WAGNER_S[j]:g}")
    axes[2].set_xlabel("panels n")
    axes[2].set_ylabel(r"|L/L$_\infty$(n) $-$ L/L$_\infty$(n = 240)| / $\Phi$")
    axes[2].set_title(rf"Panels, NACA 00{MAIN_THICKNESS:02d}, $\Delta s$ = {WAGNER_DS}", fontsize=10)
    axes[2].legend(fontsize=8)
    fig.suptitle("Wagner lift: convergence", fontsize=11)
    return _save(plt, fig, out, "wagner_convergence.png")


def _ck_points(record):
    rows = record["theodorsen"]
    return sorted({r["thickness"] for r in rows}), rows


def fig_theodorsen(plt, record, out):
    thick, rows = _ck_points(record)
    colours = dict(zip(thick, plt.cm.viridis(np.linspace(0, 0.85, len(thick))), strict=True))
    kk = np.geomspace(0.005, 20, 400)
    C = theodorsen_function(kk)
    fig = plt.figure(figsize=(13, 8))
    grid = fig.add_gridspec(2, 3)
    cplx = fig.add_subplot(grid[:, 0])
    cplx.plot(C.real, C.imag, "k-", label="Theodorsen C(k)")
    for k in THEODORSEN_K:
        c = complex(theodorsen_function(k))
        cplx.annotate(f"k={k:g}", (c.real, c.imag), textcoords="offset points", xytext=(6, -10), fontsize=8)
    for t in thick:
        for m, mk in (("pitch", "o"), ("plunge", "^")):
            sel = [r for r in rows if r["thickness"] == t and r["motion"] == m]
            cplx.plot(
                [r["C_real"] for r in sel],
                [r["C_imag"] for r in sel],
                mk,
                color=colours[t],
                markerfacecolor="none" if m == "plunge" else colours[t],
                markersize=6,
                label=f"panel, {m}, t/c = {100 * t:g} %",
            )
    sel = [r for r in rows if r["thickness"] == MAIN_THICKNESS / 100 and r["motion"] == "pitch"]
    cplx.plot(
        [r["C_2pi_real"] for r in sel],
        [r["C_2pi_imag"] for r in sel],
        "x",
        color="tab:red",
        markersize=7,
        label=f"panel, pitch, {MAIN_THICKNESS} %, normalised by 2$\\pi$",
    )
    cplx.set_xlabel("Re C")
    cplx.set_ylabel("Im C")
    cplx.set_title("C(k): circulatory lift over its quasi-steady value\n(own lift slope unless marked)", fontsize=10)
    cplx.set_xlim(0.45, 1.05)
    cplx.set_ylim(-0.24, 0.01)
    cplx.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2 if len(thick) > 1 else 1)
    mag, ph = fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])
    emag, eph = fig.add_subplot(grid[0, 2]), fig.add_subplot(grid[1, 2])
    mag.semilogx(kk, np.abs(C), "k-")
    ph.semilogx(kk, np.degrees(np.angle(C)), "k-")
    for t in thick:
        for m, mk in (("pitch", "o"), ("plunge", "^")):
            sel = sorted((r for r in rows if r["thickness"] == t and r["motion"] == m), key=lambda r: r["k"])
            k = [r["k"] for r in sel]
            Cp = np.array([complex(r["C_real"], r["C_imag"]) for r in sel])
            face = "none" if m == "plunge" else colours[t]
            kw = {"color": colours[t], "markerfacecolor": face, "markersize": 5}
            mag.semilogx(k, np.abs(Cp), mk, **kw)
            ph.semilogx(k, np.degrees(np.angle(Cp)), mk, **kw)
            emag.semilogx(
                k, [100 * r["magnitude_error"] for r in sel], mk + "-", linewidth=0.7, label=f"{m}, {100 * t:g} %", **kw
            )
            eph.semilogx(k, [r["phase_error_deg"] for r in sel], mk + "-", linewidth=0.7, **kw)
    zero = record["theodorsen_details"].get("zero_thickness")
    if zero:
        for m, mk in (("pitch", "s"), ("plunge", "v")):
            sel = sorted((z for z in zero if z["motion"] == m), key=lambda z: z["k"])
            emag.semilogx(
                [z["k"] for z in sel],
                [100 * z["magnitude_error_at_zero_thickness"] for z in sel],
                mk,
                color="tab:red",
                markerfacecolor="none",
                markersize=8,
                label=f"{m}, zero thickness",
            )
            eph.semilogx(
                [z["k"] for z in sel],
                [z["phase_error_deg_at_zero_thickness"] for z in sel],
                mk,
                color="tab:red",
                markerfacecolor="none",
                markersize=8,
            )
    emag.axhspan(-3, 3, color="0.93", zorder=0)
    eph.axhspan(-2, 2, color="0.93", zorder=0)
    for ax in (emag, eph):
        ax.axhline(0, color="k", linewidth=0.6)
    mag.set_ylabel("|C|")
    ph.set_ylabel("phase of C (deg)")
    emag.set_ylabel("|C| / |C_Theodorsen| $-$ 1 (%)")
    eph.set_ylabel("phase error (deg)")
    for ax in (ph, eph):
        ax.set_xlabel("k = ω b / U")
    emag.set_title("Errors (grey: ±3 %, ±2°)", fontsize=10)
    mag.set_title(f"Theodorsen (line) and the panel model (n = {rows[0]['n_panels']}, Δs ≈ {CK_DS})", fontsize=10)
    emag.legend(fontsize=7, ncol=2)
    return _save(plt, fig, out, "theodorsen.png")


def fig_theodorsen_convergence(plt, record, out):
    conv = record["theodorsen_details"].get("convergence")
    if not conv:
        return None
    fig, axes = plt.subplots(1, 3, figsize=(14, 4.3))
    for k, c in (("0.5", "tab:blue"), ("1.0", "tab:orange")):
        d = conv[k]
        err = np.abs(np.array(d["magnitude_error"]) - d["limit_magnitude_error"])
        _loglog_fit(axes[0], d["ds"], err, c, f"|C|, k = {k}")
        errp = np.abs(np.array(d["phase_error_deg"]) - d["limit_phase_error_deg"]) * math.pi / 180
        _loglog_fit(
            axes[0], d["ds"], errp, {"tab:blue": "tab:cyan", "tab:orange": "tab:red"}[c], f"phase (rad), k = {k}"
        )
        errn = np.abs(np.array(d["magnitude_error_n"][:-1]) - d["magnitude_error_n"][-1])
        axes[1].loglog(d["n"][:-1], errn, "o-", color=c, label=f"|C|, k = {k}: order {d['order_n']:.2f} (Richardson)")
    axes[0].set_xlabel(r"$\Delta s$")
    axes[0].set_ylabel("|error $-$ its Richardson limit|")
    axes[0].set_title(f"Time step, NACA 00{MAIN_THICKNESS:02d} pitch, n = {CK_N}", fontsize=10)
    axes[0].legend(fontsize=7)
    axes[1].set_xlabel("panels n")
    axes[1].set_ylabel("||C|(n) $-$ |C|(n = 240)| / |C_T|")
    axes[1].set_title(rf"Panels, NACA 00{MAIN_THICKNESS:02d} pitch, $\Delta s$ = {CK_DS}", fontsize=10)
    axes[1].legend(fontsize=7)
    w = conv["wake_length"]
    L = [x["wake_length"] for x in w["truncated"]]
    dev = [x["deviation"] for x in w["truncated"]]
    _loglog_fit(axes[2], L, dev, "tab:green", "wake truncated at L")
    axes[2].axhline(
        w["far_wake_exponential_deviation"],
        color="tab:purple",
        linestyle=":",
        label=f"10 slots + exponential far wake: {w['far_wake_exponential_deviation']:.0e}",
    )
    axes[2].set_xlabel("wake length L (semichords)")
    axes[2].set_ylabel("|C(L) / C(whole wake) $-$ 1|")
    axes[2].set_title(f"Wake length, k = {w['k']}, eight cycles ({w['full_wake_length']:.0f} semichords)", fontsize=10)
    axes[2].legend(fontsize=7)
    fig.suptitle("Theodorsen's function from the panel model: convergence", fontsize=11)
    return _save(plt, fig, out, "theodorsen_convergence.png")


def own_circulation_of(record):
    own = record["flutter_details"]["own_C"]
    return MeasuredCirculation([r["k"] for r in own], [complex(r["C_2pi_real"], r["C_2pi_imag"]) for r in own])


def own_measured_loads_of(record):
    own = record["flutter_details"]["own_C"]
    if not all("transfer" in r for r in own):
        return None
    T = [[[complex(*z) for z in row] for row in r["transfer"]] for r in own]
    return MeasuredAerodynamics([r["k"] for r in own], T)


def fig_flutter(plt, record, out):
    rows = {r["name"]: r for r in record["flutter"]}
    own = own_circulation_of(record)
    loads = own_measured_loads_of(record)
    names = [n for n in ("textbook", "LPW") if n in rows]
    fig, axes = plt.subplots(1, len(names) + 1, figsize=(5.2 * (len(names) + 1), 4.5))
    for ax, name in zip(axes, names, strict=False):
        r = rows[name]
        th_speed = r["theodorsen"]["speed"]
        speeds = th_speed * np.linspace(0.8, 1.2, 81)
        models = [(None, "k-", "p-k, Theodorsen C(k)"), (own, "b--", "p-k, panel model's own C(k)")]
        if loads is not None:
            models.append((loads, "g:", "p-k, panel model's own measured loads"))
        for circ, style, label in models:
            try:
                res = flutter_speed(SETS[name], speeds=speeds, circulation=circ)
            except ValueError:  # the p-k bracket lost on this grid: pk_with_circulation's grid
                res = flutter_speed(SETS[name], speeds=th_speed * np.arange(0.6, 1.6, 0.005), circulation=circ)
            mode = res.mode
            ax.plot(res.curve_speed[:, mode], res.curve_decay_rate[:, mode], style, linewidth=1.2, label=label)
        pts = list(r["unsteady"]["samples"])
        if name == "textbook" and "textbook_growth_curve" in record["flutter_details"]:
            pts += record["flutter_details"]["textbook_growth_curve"]
        pts = np.array(sorted(pts))
        ax.plot(
            pts[:, 0], pts[:, 1], "o", color="tab:red", markerfacecolor="none", label="panel model, time simulation"
        )
        ax.axhline(0, color="k", linewidth=0.6)
        ax.plot(r["unsteady"]["speed"], 0, "r*", markersize=12, label=f"panel U_F = {r['unsteady']['speed']:.4f}")
        ax.plot(th_speed, 0, "ks", markerfacecolor="none", markersize=8, label=f"Theodorsen U_F = {th_speed:.4f}")
        ax.set_xlim(speeds[0], speeds[-1])
        ax.set_xlabel(r"$U^* = U/(b\,\omega_\alpha)$")
        ax.set_ylabel(r"flutter mode's growth rate Re $\lambda/\omega_\alpha$")
        p = SETS[name]
        ax.set_title(
            f"{name}: a={p.a:g}, x_a={p.x_alpha:g}, r_a^2={p.r_alpha2:g}, sigma={p.sigma:g}, mu={p.mu:g}", fontsize=9
        )
        ax.legend(fontsize=7, loc="upper left")
    ax = axes[-1]
    x = np.arange(len(rows))
    bars = (
        ("unsteady_vs_independent", "tab:red", "panel (time simulation) vs Theodorsen"),
        ("unsteady_vs_pk_own_C", "tab:blue", "panel vs p-k with its own C(k)"),
        ("unsteady_vs_pk_own_loads", "tab:green", "panel vs p-k with its own measured loads"),
    )
    values = []
    for i, (key, colour, label) in enumerate(bars):
        v = [100 * r[key] for r in rows.values()]
        values += v
        ax.bar(x + 0.27 * (i - 1), v, 0.27, color=colour, label=label)
    ax.axhline(0, color="k", linewidth=0.6)
    ax.axhspan(-3, 3, color="0.93", zorder=0)
    ax.set_xticks(x, list(rows))
    ax.set_ylim(min(-1.0, min(values) - 0.3), max(0.5, max(values) + 0.3))
    ax.set_ylabel("flutter speed difference (%)")
    ax.set_title(
        f"U_F on NACA 00{FLUTTER['thickness']:02d}, n = {FLUTTER['n_panels']}, Δt = {FLUTTER['dt']} (grey: ±3 %)",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="lower left")
    return _save(plt, fig, out, "flutter.png")


def fig_flutter_convergence(plt, record, out):
    conv = record["flutter_details"].get("convergence")
    if not conv:
        return None
    fig, axes = plt.subplots(1, 4, figsize=(16, 4))
    d = conv["dt"]
    err = np.abs(np.array(d["speed"]) - d["limit"]) / d["limit"]
    _loglog_fit(axes[0], d["values"], err, "tab:blue", "U_F")
    axes[0].set_xlabel(r"$U\Delta t/b$")
    axes[0].set_ylabel("|U_F $-$ Richardson limit| / limit")
    axes[0].set_title(f"Time step (limit {d['limit']:.5f})", fontsize=10)
    axes[0].legend(fontsize=8)
    d = conv["n"]
    err = np.abs(np.array(d["speed"][:-1]) - d["limit"]) / d["limit"]
    axes[1].loglog(d["values"][:-1], err, "o-", color="tab:blue", label=f"order {d['order']:.2f} (Richardson)")
    axes[1].set_xlabel("panels n")
    axes[1].set_ylabel("|U_F $-$ Richardson limit| / limit")
    axes[1].set_title(f"Panels (limit {d['limit']:.5f})", fontsize=10)
    axes[1].legend(fontsize=8)
    d = conv["thickness"]
    tc = np.array(d["values"], float)
    axes[2].plot(tc, d["speed"], "o", color="tab:blue", label="panel model")
    xx = np.linspace(0, tc.max(), 10)
    axes[2].plot(
        xx,
        d["zero_thickness"] + d["slope_per_unit_tc"] * xx / 100,
        "-",
        color="tab:blue",
        linewidth=0.8,
        label=f"linear fit: {d['zero_thickness']:.5f} at zero thickness",
    )
    th = next(r for r in record["flutter"] if r["name"] == "textbook")["theodorsen"]["speed"]
    axes[2].axhline(th, color="k", linestyle="--", label=f"Theodorsen {th:.5f}")
    axes[2].set_xlabel("thickness t/c (%)")
    axes[2].set_ylabel(r"$U_F/(b\,\omega_\alpha)$")
    axes[2].set_title("Thickness", fontsize=10)
    axes[2].legend(fontsize=8)
    d = conv["wake"]
    _loglog_fit(axes[3], d["values"][:-1], d["deviation"], "tab:green", "truncated wake")
    axes[3].set_xlabel("wake length L (semichords)")
    axes[3].set_ylabel("|U_F(L) / U_F(whole wake) $-$ 1|")
    axes[3].set_title("Wake length (runs of 126 semichords)", fontsize=10)
    axes[3].legend(fontsize=8)
    fig.suptitle(
        "Textbook section: convergence of the panel model's flutter speed (NACA 0002, n = 80, Δt = 0.05 unless varied)",
        fontsize=11,
    )
    return _save(plt, fig, out, "flutter_convergence.png")


def fig_lco(plt, record, out):
    from flutter_env.analysis import harmonic_balance_lco

    rows = record["lco"]
    name = rows[0]["section"]
    p = (
        SectionParameters.lee_price_wong(beta_alpha=3.0)
        if name == "LPW"
        else SectionParameters.textbook(beta_alpha=3.0)
    )
    causes = record["lco_details"].get("causes")
    fig, axes = plt.subplots(1, 2 if causes else 1, figsize=(13 if causes else 6.5, 4.8), squeeze=False)
    ax = axes[0, 0]
    sweep = record["lco_details"].get("sweep")
    ur = np.linspace(1.005, 1.32 if sweep else 1.25, 40)
    hb = []
    for u in ur:
        b = [x for x in harmonic_balance_lco(p, float(u)) if x.stable]
        hb.append(b[-1].pitch_amplitude if b else np.nan)
    ax.plot(ur, np.degrees(hb), "k-", label="Jones, harmonic balance (3 harmonics)")
    u = [r["U_ratio"] for r in rows]
    ax.plot(
        u,
        [math.degrees(r["jones"]["pitch_amplitude"]) for r in rows],
        "ks",
        markerfacecolor="none",
        markersize=8,
        label="Jones, time integration",
    )
    ax.plot(
        u,
        [math.degrees(r["describing_function"]["own_C"]) for r in rows],
        "b^",
        markerfacecolor="none",
        label="describing function, panel model's own C(k)",
    )
    ax.plot(
        u,
        [math.degrees(r["describing_function"]["own_loads"]) for r in rows],
        "gv",
        markerfacecolor="none",
        label="describing function, panel model's own measured loads",
    )
    ax.plot(
        u,
        [math.degrees(r["unsteady"]["pitch_amplitude"]) for r in rows],
        "ro",
        label="panel model, time simulation (from Jones's cycle)",
    )
    if sweep:
        for direction, marker, shift in (("up", ">", -0.004), ("down", "<", 0.004)):
            pts = [r for r in sweep if r["direction"] == direction]
            ax.plot(
                [r["U_ratio"] + shift for r in pts],
                [math.degrees(r["pitch_amplitude"]) for r in pts],
                marker,
                color="tab:orange",
                markersize=6,
                label=f"panel model, swept {direction} (each from the last cycle; offset ±0.004 in U/U_F)",
            )
    for r in rows:
        ax.annotate(
            f"{100 * r['pitch_vs_jones']:+.1f} %",
            (r["U_ratio"], math.degrees(r["unsteady"]["pitch_amplitude"])),
            textcoords="offset points",
            xytext=(6, -12),
            fontsize=8,
            color="tab:red",
        )
    ax.set_xlabel("U/U_F (each model's own U_F)")
    ax.set_ylabel("pitch amplitude (deg, half peak-to-peak)")
    ax.set_title(f"{name} section, cubic pitch spring β_α = 3", fontsize=10)
    ax.legend(fontsize=7.5, loc="lower right")
    ax.set_ylim(bottom=0)
    if causes:
        ax = axes[0, 1]
        a = causes["amplitude"]
        inv = 1 / np.array(a["beta"])
        ax.plot(inv, a["A_sqrt_beta"], "ro", label="panel model (body wake)")
        xx = np.linspace(0, inv.max(), 10)
        fit = np.polyfit(inv, a["A_sqrt_beta"], 1)
        ax.plot(xx, np.polyval(fit, xx), "r-", linewidth=0.8, label=f"linear fit, limit {fit[1]:.4f}")
        ax.plot(inv, a["jones_A_sqrt_beta"], "ks", markerfacecolor="none", label="Jones (linear aerodynamics)")
        # the other causes at β_α = 3, spread sideways of 1/3 to stay apart
        w = causes["wake"]["truncated"]
        others = [
            (w["pitch_amplitude"], "gD", f"wake truncated at {w['wake_length']:g} b, no far wake"),
            (causes["n"]["pitch_amplitude"][1], "bx", f"n = {causes['n']['n'][1]} panels"),
            (causes["dt"]["pitch_amplitude"][1], "c+", f"Δt = {causes['dt']['dt'][1]:g}"),
        ]
        th = causes["thickness"]
        for t, amp in zip(th["thickness"][1:], th["pitch_amplitude"][1:], strict=True):
            others.append((amp, "v", f"t/c = {100 * t:g} % (own U_F)"))
        purple = iter(("tab:purple", "tab:pink"))
        for i, (amp, style, label) in enumerate(others):
            kw = {"color": next(purple), "markerfacecolor": "none"} if style == "v" else {}
            ax.plot([1 / 3 - 0.04 + 0.02 * i], [amp * math.sqrt(3)], style, markersize=7, label=label, **kw)
        ax.set_xlabel(r"$1/\beta_\alpha$  (amplitude$^2$ $\propto$ $1/\beta_\alpha$)")
        ax.set_ylabel(r"$A\sqrt{\beta_\alpha}$ (rad): constant if the aerodynamics is linear")
        ax.set_title(
            "U/U_F = 1.1: the amplitude (β_α = 3, 12, 48) and, at β_α = 3 (1/β_α = 1/3, spread),\n"
            "the wake, panels, time step and thickness",
            fontsize=9,
        )
        ax.legend(fontsize=7, loc="lower left")
    return _save(plt, fig, out, "lco.png")


FIGURES = [
    fig_wagner,
    fig_wagner_convergence,
    fig_theodorsen,
    fig_theodorsen_convergence,
    fig_flutter,
    fig_flutter_convergence,
    fig_lco,
]
