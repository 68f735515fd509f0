"""Flutter and limit cycles of the classical typical section: figures and numbers.

    python scripts/typical_section.py OUT_DIR [--quick]

Writes to OUT_DIR:

* ``flutter_curves.png``: V-g and V-ω curves of the Lee-Price-Wong (LPW) and
  textbook sections by the p-k and k methods (Theodorsen's C(k)) and the
  eigenvalues of R. T. Jones's state-space model, flutter points marked;
* ``lco.png``: LCO pitch amplitude against U/U_F, swept up and down by time
  integration, with the harmonic balance: LPW with the hardening cubic
  β_α = 3 (their cubic case), and the textbook section with a freeplay gap;
* ``typical_section.json``: every number plotted, the flutter table and the
  command that made it.

``--quick`` uses fewer speeds (about a minute on one core); the figures in
docs/typical_section/ were made without it.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import platform
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402

from flutter_env.analysis import (  # noqa: E402
    flutter_speed,
    harmonic_balance_lco,
    jones_circulation_function,
    jones_flutter_speed,
    lco_sweep,
    section_lco,
    theodorsen_function,
)
from flutter_env.structure import SectionParameters  # noqa: E402

SECTIONS = {"LPW": SectionParameters.lee_price_wong(), "textbook": SectionParameters.textbook()}
SPEED_RANGE = {"LPW": 10.0, "textbook": 3.5}
METHODS = (("theodorsen", "pk", "p-k (Theodorsen)", "-"), ("theodorsen", "k", "k (Theodorsen)", "--"))
JONES = ("jones", "eigen", "Jones state space", ":")
BETA = 3.0  # LPW's hardening cubic: M = k_α (α + 3 α³)
FREEPLAY = 0.01  # rad, textbook section, no cubic


def log(message: str) -> None:
    print(f"[{time.strftime('%H:%M:%S')}] {message}", flush=True)


def flutter_part(quick: bool):
    table, curves = {}, {}
    n = 120 if quick else 300
    for name, params in SECTIONS.items():
        speeds = np.linspace(SPEED_RANGE[name] / n, SPEED_RANGE[name], n)
        for aero, method, label, _ in (*METHODS, JONES):
            result = flutter_speed(params, aero, method=method, speeds=speeds)
            table[f"{name}/{aero}/{method}"] = {
                "speed": result.speed,
                "frequency": result.frequency,
                "reduced_frequency": result.reduced_frequency,
                "instability": result.instability,
            }
            curves[name, aero, method] = result
            log(f"flutter {name:8s} {label:18s} U_F/(b w_a) = {result.speed:.6f}  w_F/w_a = {result.frequency:.6f}")
    return table, curves


def plot_flutter(curves, path: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex="col")
    colours = ("tab:blue", "tab:red")
    for col, name in enumerate(SECTIONS):
        damping_ax, frequency_ax = axes[0, col], axes[1, col]
        for aero, method, _, style in (*METHODS, JONES):
            result = curves[name, aero, method]
            for mode in range(result.curve_speed.shape[1]):
                keep = result.curve_speed[:, mode] <= SPEED_RANGE[name]
                kwargs = {"color": colours[mode], "linestyle": style, "linewidth": 1.4}
                damping_ax.plot(result.curve_speed[keep, mode], result.curve_damping[keep, mode], **kwargs)
                frequency_ax.plot(result.curve_speed[keep, mode], result.curve_frequency[keep, mode], **kwargs)
        pk = curves[name, "theodorsen", "pk"]
        jones = curves[name, JONES[0], JONES[1]]
        for result, marker in ((pk, "o"), (jones, "s")):
            damping_ax.plot(result.speed, 0.0, marker, color="k", markerfacecolor="none", markersize=8)
            frequency_ax.plot(result.speed, result.frequency, marker, color="k", markerfacecolor="none", markersize=8)
        damping_ax.axhline(0.0, color="k", linewidth=0.6)
        damping_ax.set_ylim(-0.8, 0.4)
        damping_ax.set_ylabel("damping g  (g > 0 unstable)")
        frequency_ax.set_ylabel(r"frequency $\omega/\omega_\alpha$")
        frequency_ax.set_xlabel(r"speed $U/(b\,\omega_\alpha)$")
        frequency_ax.set_ylim(bottom=0.0)
        p = SECTIONS[name]
        damping_ax.set_title(
            f"{name}: a={p.a:g}, x_a={p.x_alpha:g}, r_a^2={p.r_alpha2:g}, sigma={p.sigma:g}, mu={p.mu:g}\n"
            f"U_F = {pk.speed:.4f} (p-k, k)   {jones.speed:.4f} (Jones)",
            fontsize=10,
        )
        damping_ax.set_xlim(0.0, SPEED_RANGE[name])
    handles = [plt.Line2D([], [], color="k", linestyle=style, label=label) for *_, label, style in (*METHODS, JONES)]
    handles += [
        plt.Line2D([], [], color=c, label=f"mode {i + 1} ({'plunge' if i == 0 else 'pitch'} at U = 0)")
        for i, c in enumerate(colours)
    ]
    handles += [
        plt.Line2D([], [], marker="o", color="k", linestyle="none", markerfacecolor="none", label="flutter (p-k = k)"),
        plt.Line2D([], [], marker="s", color="k", linestyle="none", markerfacecolor="none", label="flutter (Jones)"),
    ]
    fig.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.025), ncol=4, fontsize=9, frameon=False)
    fig.text(
        0.5,
        0.005,
        "p-k curves end where a heavily damped mode has no consistent p-k root; Jones frequencies fall to 0 "
        "where a root turns real (aperiodic)",
        ha="center",
        fontsize=8,
        color="0.3",
    )
    fig.suptitle("Typical section: V-g and V-$\\omega$ (p-k damping 2 Re p / Im p; k method: required structural g)")
    fig.tight_layout(rect=(0, 0.1, 1, 0.96))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def sweep_record(sweep) -> dict:
    rows = []
    for point, direction in zip(sweep.points, sweep.direction, strict=True):
        hb = point.stable_harmonic_balance
        rows.append(
            {
                "direction": direction,
                "U_ratio": point.U_ratio,
                "status": point.status,
                "pitch_amplitude": point.pitch_amplitude,
                "plunge_amplitude": point.plunge_amplitude,
                "frequency": point.frequency,
                "pitch_mean": point.pitch_mean,
                "time": point.time,
                "harmonic_balance_pitch_amplitude": None if hb is None else hb.pitch_amplitude,
                "describing_function_pitch_amplitude": None if hb is None else hb.describing_function_amplitude,
            }
        )
    return {"points": rows}


def harmonic_balance_curve(params, ratios, uf) -> dict:
    stable, unstable = [], []
    for ratio in ratios:
        for branch in harmonic_balance_lco(params, float(ratio), flutter_speed_value=uf, max_pitch=1.0):
            row = [float(ratio), branch.pitch_amplitude, branch.describing_function_amplitude, branch.n_harmonics]
            (stable if branch.stable else unstable).append(row)
    return {
        "stable": stable,
        "unstable": unstable,
        "columns": ["U_ratio", "pitch_amplitude", "describing_function", "n_harmonics"],
    }


def lco_part(quick: bool):
    out = {}
    cubic = SectionParameters.lee_price_wong(beta_alpha=BETA)
    uf = jones_flutter_speed(cubic)
    ratios = (
        [0.95, 1.02, 1.05, 1.1, 1.2, 1.35, 1.5]
        if quick
        else [0.9, 0.95, 1.01, 1.02, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.5]
    )
    log(f"LCO: LPW, beta_alpha = {BETA:g}, Jones U_F/(b w_a) = {uf:.6f}; sweeping {len(ratios)} speeds up and down")
    sweep = lco_sweep(cubic, ratios, "both", flutter_speed_value=uf, progress=_progress)
    hb_ratios = np.linspace(1.0005, 1.5, 25 if quick else 60)
    out["cubic"] = {
        "params": dataclasses.asdict(cubic),
        "flutter_speed": uf,
        "sweep": sweep_record(sweep),
        "harmonic_balance": harmonic_balance_curve(cubic, hb_ratios, uf),
    }
    gap = SectionParameters.textbook(freeplay=FREEPLAY)
    uf_gap = jones_flutter_speed(gap)
    gap_ratios = list(np.round(np.arange(0.4 if quick else 0.3, 0.951, 0.1 if quick else 0.05), 3))
    log(f"LCO: textbook, freeplay {FREEPLAY:g} rad, U_F/(b w_a) = {uf_gap:.6f}: up from rest, down from the cycle")
    up = lco_sweep(
        gap,
        gap_ratios,
        "up",
        initial_state=[0, FREEPLAY / 2, 0, 0, 0, 0],
        flutter_speed_value=uf_gap,
        progress=_progress,
    )
    top = section_lco(gap, max(gap_ratios), flutter_speed_value=uf_gap, harmonic_balance=False)
    down = lco_sweep(
        gap, gap_ratios, "down", initial_state=top.final_state, flutter_speed_value=uf_gap, progress=_progress
    )
    out["freeplay"] = {
        "params": dataclasses.asdict(gap),
        "flutter_speed": uf_gap,
        "sweep_up_from_rest": sweep_record(up),
        "sweep_down_from_cycle": sweep_record(down),
        "harmonic_balance": harmonic_balance_curve(gap, np.linspace(0.25, 0.99, 25 if quick else 60), uf_gap),
    }
    return out


def checks_part(flutter_table) -> dict:
    """Numbers the document quotes besides the tables."""
    k = np.geomspace(1e-4, 1e3, 4000)
    error = np.abs(jones_circulation_function(k) - theodorsen_function(k))
    balanced = dataclasses.replace(SectionParameters.textbook(), x_alpha=-0.05)
    divergence = flutter_speed(balanced, "jones")
    exact = math.sqrt(balanced.mu * balanced.r_alpha2 / (2 * (balanced.a + 0.5)))
    cubic = SectionParameters.lee_price_wong(beta_alpha=BETA)
    uf = jones_flutter_speed(cubic)
    eps = np.array([0.005, 0.01, 0.02])
    amps = [section_lco(cubic, 1 + e, flutter_speed_value=uf, harmonic_balance=False).pitch_amplitude for e in eps]
    slopes = np.diff(np.log(amps)) / np.diff(np.log(eps))
    shift = {
        name: flutter_table[f"{name}/jones/eigen"]["speed"] / flutter_table[f"{name}/theodorsen/pk"]["speed"] - 1
        for name in SECTIONS
    }
    out = {
        "max_abs_jones_minus_theodorsen_C": float(error.max()),
        "k_of_max_error": float(k[np.argmax(error)]),
        "jones_flutter_speed_shift": shift,
        "mass_balanced_textbook_jones": {
            "instability": divergence.instability,
            "speed": divergence.speed,
            "exact": exact,
        },
        "onset_square_root_law": {"epsilon": eps.tolist(), "pitch_amplitude": amps, "log_slopes": slopes.tolist()},
    }
    log(f"max |C_J - C| = {out['max_abs_jones_minus_theodorsen_C']:.4f} at k = {out['k_of_max_error']:.3f}")
    log(f"Jones shifts U_F by {shift['LPW']:+.4%} (LPW), {shift['textbook']:+.4%} (textbook)")
    log(
        f"mass-balanced textbook (x_a = -0.05): Jones {divergence.instability} at {divergence.speed:.6f}, "
        f"static V_D {exact:.6f}"
    )
    log(f"LCO onset: d ln A / d ln(U/U_F - 1) = {slopes[0]:.4f}, {slopes[1]:.4f}")
    return out


def _progress(point) -> None:
    hb = point.stable_harmonic_balance
    extra = "" if hb is None else f"  HB {hb.pitch_amplitude:.5f} rad ({hb.n_harmonics} harmonics)"
    log(f"  U/U_F = {point.U_ratio:5.3f}  {point.status:13s} pitch amplitude {point.pitch_amplitude:.5f} rad{extra}")


def plot_lco(lco, path: Path) -> None:
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 5))
    cubic = lco["cubic"]
    hb = np.array(cubic["harmonic_balance"]["stable"])
    left.plot(hb[:, 0], np.degrees(hb[:, 1]), "k-", label="harmonic balance, harmonics 1, 3, 5")
    left.plot(hb[:, 0], np.degrees(hb[:, 2]), "k--", linewidth=0.9, label="describing function (1 harmonic)")
    _plot_sweep(left, cubic["sweep"]["points"], scale=180 / math.pi)
    left.axvline(1.0, color="0.6", linewidth=0.8)
    uf = cubic["flutter_speed"]
    left.set_xlabel(rf"$U/U_F$  ($U_F$: linear Jones flutter speed, {uf:.4f} $b\omega_\alpha$)")
    left.set_ylabel("pitch amplitude (deg, half peak-to-peak)")
    left.set_title(r"LPW section, cubic pitch spring $\beta_\alpha = 3$ (supercritical)", fontsize=10)
    left.legend(fontsize=8, loc="upper left")
    left.set_ylim(bottom=0.0)

    gap = lco["freeplay"]
    delta = gap["params"]["freeplay"]
    for key, style, label in (
        ("stable", "k-", "harmonic balance, stable"),
        ("unstable", "k:", "harmonic balance, unstable"),
    ):
        rows = np.array(gap["harmonic_balance"][key])
        if rows.size:
            right.plot(rows[:, 0], rows[:, 1] / delta, style, label=label)
    rest_level = 0.6  # where the points that came to rest are drawn on the log axis
    for points, marker, colour, label in (
        (gap["sweep_up_from_rest"]["points"], "^", "tab:blue", "time integration, up from rest"),
        (gap["sweep_down_from_cycle"]["points"], "v", "tab:red", "time integration, down from the cycle"),
    ):
        cycles = [p for p in points if p["status"] == "lco"]
        rest = [p for p in points if p["status"] == "decayed"]
        unsettled = [p for p in points if p["status"] not in ("lco", "decayed")]
        face = colour if marker == "^" else "none"
        style = {"color": colour, "markerfacecolor": face, "markersize": 8, "linestyle": "none"}
        if cycles:
            x, y = [p["U_ratio"] for p in cycles], [p["pitch_amplitude"] / delta for p in cycles]
            right.plot(x, y, marker, label=label + ": cycle", **style)
        if rest:
            x = [p["U_ratio"] for p in rest]
            right.plot(
                x, [rest_level] * len(rest), marker, alpha=0.6, label=label + ": at rest (drawn at 0.6)", **style
            )
        if unsettled:
            right.plot(
                [p["U_ratio"] for p in unsettled],
                [p["pitch_amplitude"] / delta for p in unsettled],
                "x",
                color=colour,
                linestyle="none",
                label=label + ": not settled (last cycle)",
            )
    right.axhline(1.0, color="0.6", linewidth=0.8)
    right.text(0.27, 1.05, "gap edge", color="0.4", fontsize=8)
    right.set_yscale("log")
    right.set_ylim(0.45, 120)
    uf = gap["flutter_speed"]
    right.set_xlabel(rf"$U/U_F$  ($U_F$ = {uf:.4f} $b\omega_\alpha$, without the gap)")
    right.set_ylabel(r"pitch amplitude / freeplay half-width $\delta$")
    right.set_title(rf"Textbook section, freeplay $\delta$ = {delta:g} rad, linear spring beyond it", fontsize=10)
    right.legend(fontsize=8, loc="upper left")
    fig.suptitle("Limit cycles of the Jones typical section: time integration (markers) and harmonic balance (lines)")
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _plot_sweep(ax, points, *, scale):
    styles = {
        "up": ("^", "tab:blue", "time integration, swept up"),
        "down": ("v", "tab:red", "time integration, swept down"),
    }
    for direction, (marker, colour, label) in styles.items():
        rows = [p for p in points if p["direction"] == direction]
        converged = [p for p in rows if p["status"] in ("lco", "decayed")]
        ax.plot(
            [p["U_ratio"] for p in converged],
            [p["pitch_amplitude"] * scale for p in converged],
            marker,
            color=colour,
            markerfacecolor="none" if direction == "down" else colour,
            markersize=8 if direction == "down" else 6,
            linestyle="none",
            label=label,
        )
        other = [p for p in rows if p["status"] not in ("lco", "decayed")]
        if other:
            ax.plot(
                [p["U_ratio"] for p in other],
                [p["pitch_amplitude"] * scale for p in other],
                "x",
                color=colour,
                linestyle="none",
                label=f"{direction}: not settled (last cycle)",
            )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--quick", action="store_true", help="fewer speeds (about a minute)")
    args = parser.parse_args(argv)
    args.out_dir.mkdir(parents=True, exist_ok=True)
    start = time.time()
    k = np.array([0.1, 0.5, 1.0])
    log("C(k) at k = 0.1, 0.5, 1: " + ", ".join(f"{c.real:.4f}{c.imag:+.4f}i" for c in theodorsen_function(k)))
    table, curves = flutter_part(args.quick)
    plot_flutter(curves, args.out_dir / "flutter_curves.png")
    log(f"wrote {args.out_dir / 'flutter_curves.png'}")
    checks = checks_part(table)
    lco = lco_part(args.quick)
    plot_lco(lco, args.out_dir / "lco.png")
    log(f"wrote {args.out_dir / 'lco.png'}")
    record = {
        "command": "python scripts/typical_section.py " + " ".join(sys.argv[1:] if argv is None else argv),
        "versions": {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__},
        "theodorsen_function": {str(kk): [c.real, c.imag] for kk, c in zip(k, theodorsen_function(k), strict=True)},
        "flutter": table,
        "checks": checks,
        "lco": lco,
        "seconds": None,
    }
    record["seconds"] = round(time.time() - start, 1)
    (args.out_dir / "typical_section.json").write_text(json.dumps(record, indent=1))
    log(f"wrote {args.out_dir / 'typical_section.json'} ({record['seconds']} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
