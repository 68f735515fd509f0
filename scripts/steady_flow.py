"""Steady flow about an airfoil: figures in the spirit of the paper's Figs. 3, 7, 10
and a pressure plot.

    python scripts/steady_flow.py OUTDIR [--airfoil paper|naca2412|naca0012|...] [--alpha-deg A]

Writes into OUTDIR (created if needed):

    airfoil_knots.png   the contour and its spline knots, knot 2 = ξδ* labelled (paper Fig. 3;
                        for a NACA section, the nodes only)
    streamlines.png     RK2 streamlines, eq. (9), around the airfoil (paper Fig. 7)
    phi_check.png       φ = Re w± against φ integrated by RK2 along the same streamline,
                        eq. (15), above (D+) and below (D-) the airfoil, and their
                        difference on a log axis (paper Fig. 10)
    cp.png              -Cp on the lower and upper surfaces against x/c
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

from flutter_env.aero import solve, streamline
from flutter_env.geometry import Airfoil


def _pyplot():
    try:
        import matplotlib
    except ImportError:  # pragma: no cover - depends on the environment
        sys.exit(
            "steady_flow.py needs matplotlib: pip install matplotlib "
            "(or install this package with the 'plot' extra: pip install -e '.[plot]')"
        )
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def make_airfoil(name: str, n_panels: int) -> Airfoil:
    name = name.lower().replace(" ", "")
    if name == "paper":
        return Airfoil.paper_default()
    m = re.fullmatch(r"naca(\d{4})", name)
    if m:
        return Airfoil.naca4(m.group(1), n_panels=n_panels)
    raise SystemExit(f"unknown airfoil {name!r}: use 'paper' or 'naca' followed by four digits, e.g. naca2412")


def _draw_body(ax, af, **kw):
    z = af.nodes
    ax.fill(z.real, z.imag, color="0.85", zorder=3)
    ax.plot(z.real, z.imag, color="k", lw=1.0, zorder=4, **kw)


def fig_airfoil(plt, af, path):
    fig, ax = plt.subplots(figsize=(9, 3.6))
    z = af.nodes
    ax.plot(z.real, z.imag, "-", color="C0", lw=1.0, label=f"spline contour, n = {af.n_panels} panels")
    ax.plot(z.real, z.imag, ".", color="C0", ms=2.5)
    ax.plot(z[0].real, z[0].imag, ">", color="C3", ms=7, label="trailing edge (node 0 = node n)")
    ax.annotate(
        "",
        xy=(z[8].real, z[8].imag),
        xytext=(z[0].real, z[0].imag),
        arrowprops=dict(arrowstyle="->", color="C3", lw=1.2),
    )
    if af.knots is not None:
        k = af.knots[:-1]
        ax.plot(k.real, k.imag, "o", mfc="none", mec="k", ms=8, label=f"knots ξ_0..ξ_{af.knots.size - 1}")
        for j, kj in enumerate(k):
            off = 0.03 if kj.imag >= 0 else -0.05
            ax.text(kj.real, kj.imag + off, str(j), ha="center", va="center", fontsize=9)
        xi = af.knots[2]
        ax.plot(xi.real, xi.imag, "o", color="C3", ms=8)
        ax.annotate(
            f"ξδ* = knot 2 = node {af.knot_indices[2]}\n({xi.real:.3f}, {xi.imag:.3f})",
            xy=(xi.real, xi.imag),
            xytext=(xi.real + 0.08 * af.chord, xi.imag - 0.08 * af.chord),
            arrowprops=dict(arrowstyle="->", color="C3"),
            color="C3",
            fontsize=9,
        )
        title = (
            f"{af.name}: complex cubic spline, {af.knots.size - 1} intervals,"
            f" {af.points_per_interval} points per interval (cf. paper Fig. 3)"
        )
    else:
        title = f"{af.name}: {af.n_panels} panels"
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="upper right", fontsize=8)
    ax.margins(0.08, 0.45)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def fig_streamlines(plt, af, sol, path, n_lines=25):
    z = af.nodes
    c = af.chord
    x_le, x_te = z.real.min(), z.real.max()
    y_mid = 0.5 * (z.imag.min() + z.imag.max())
    x0, x_end = x_le - 0.6 * c, x_te + 0.8 * c
    starts = x0 + 1j * (y_mid + np.linspace(-0.45, 0.45, n_lines) * c)
    step = float(f"{0.01 * c / max(sol.U_inf, 1e-12):.1g}")  # about a hundredth of a chord per step
    fig, ax = plt.subplots(figsize=(9, 4.2))
    for s0 in starts:
        sl = streamline(sol, s0, step=step, n_steps=int(4 * (x_end - x0) / (step * sol.U_inf)), x_max=x_end)
        ax.plot(sl.z.real, sl.z.imag, color="C0", lw=0.8)
    _draw_body(ax, af)
    ax.set_aspect("equal")
    ax.set_xlim(x0, x_end)
    ax.set_title(
        f"{af.name}, U∞ = {sol.U_inf:g}, α = {np.degrees(sol.alpha):g}°: RK2 streamlines, eq. (9),"
        f" Δt = {step:g} (cf. paper Fig. 7)",
        fontsize=10,
    )
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _passes(sol, sl, side):
    """True when the streamline stays on ``side`` (+1 above, -1 below) of the
    contour over the airfoil's x range."""
    z = sol.nodes
    le = int(np.argmax(np.abs(z - z[0])))
    lower, upper = z[: le + 1], z[le:]
    over = (sl.z.real > z.real.min()) & (sl.z.real < z.real.max())
    if not over.any():
        return False
    zs = sl.z[over]
    yl = np.interp(zs.real, lower.real[::-1], lower.imag[::-1])
    yu = np.interp(zs.real, upper.real, upper.imag)
    return bool(np.all(zs.imag > yu)) if side > 0 else bool(np.all(zs.imag < yl))


def phi_check_streamlines(sol, af, step):
    """The two Fig. 10 streamlines: (branch, streamline, φ from w±)."""
    z = af.nodes
    c = af.chord
    x_le, x_te = z.real.min(), z.real.max()
    y_mid = 0.5 * (z.imag.min() + z.imag.max())
    x0, x_end = x_le - 0.5 * c, x_te + 0.75 * c
    out = []
    for branch, side in (("upper", 1), ("lower", -1)):
        for off in (0.15, 0.3, 0.5):
            s0 = complex(x0, y_mid + side * off * c)
            n_steps = int(4 * (x_end - x0) / (step * sol.U_inf))
            sl = streamline(sol, s0, step=step, n_steps=n_steps, branch=branch, x_max=x_end)
            if _passes(sol, sl, side):
                break
        else:
            raise SystemExit(f"could not find a streamline passing the airfoil on the {branch} side")
        out.append((branch, sl, sol.potential(sl.z, branch)))
    return out


def fig_phi_check(plt, af, sol, path, step):
    lines = phi_check_streamlines(sol, af, step)
    fig, axs = plt.subplots(3, 1, figsize=(8, 9.5), gridspec_kw=dict(height_ratios=[1.1, 1.4, 1.1]))
    ax = axs[0]
    _draw_body(ax, af)
    for (branch, sl, _), col in zip(lines, ("C0", "C1"), strict=True):
        ax.plot(
            sl.z.real,
            sl.z.imag,
            color=col,
            lw=1.2,
            label=f"S{'+' if branch == 'upper' else '−'} ⊂ D{'+' if branch == 'upper' else '−'}, start {sl.z[0]:.2f}",
        )
        ax.plot(sl.z[0].real, sl.z[0].imag, "o", color=col)
    ax.set_aspect("equal")
    ax.legend(fontsize=8, loc="upper left")
    ax.set_title(
        f"{af.name}, α = {np.degrees(sol.alpha):g}°: streamlines of the φ check (cf. paper Fig. 10A)", fontsize=10
    )
    ax = axs[1]
    for (branch, sl, phi_w), col in zip(lines, ("C0", "C1"), strict=True):
        sgn = "+" if branch == "upper" else "−"
        every = max(1, sl.t.size // 40)
        ax.plot(sl.t, phi_w, "-", color=col, lw=1.5, label=f"φ{sgn} = Re w{sgn}(z(t)), eqs. (12)-(13)")
        ax.plot(
            sl.t[::every],
            sl.phi[::every],
            "x",
            color="k" if branch == "upper" else "C3",
            ms=5,
            label=f"φ by RK2 along S{sgn}, eq. (15)",
        )
    ax.set_xlabel("pseudo-time t along the streamline")
    ax.set_ylabel("φ")
    ax.legend(fontsize=8)
    ax.set_title(f"φ from w± against φ integrated by RK2, Δt = {step:g} (cf. paper Fig. 10B-C)", fontsize=10)
    ax = axs[2]
    for (branch, sl, phi_w), col in zip(lines, ("C0", "C1"), strict=True):
        sgn = "+" if branch == "upper" else "−"
        d = np.abs(sl.phi - phi_w)
        d[0] = np.nan  # identical by construction at the start
        ax.semilogy(sl.t, d, color=col, label=f"|φ_RK − φ{sgn}| along S{sgn} (max {np.nanmax(d):.2e})")
    ax.set_xlabel("pseudo-time t along the streamline")
    ax.set_ylabel("|difference|")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return [(b, float(np.max(np.abs(sl.phi - p)))) for b, sl, p in lines]


def fig_cp(plt, af, sol, path):
    z = af.nodes
    le = af.leading_edge_index
    x_le = z.real.min()
    c = z.real.max() - x_le
    xc = (z.real - x_le) / c
    cp = sol.cp
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(xc[: le + 1], -cp[: le + 1], "-", color="C1", lw=1.4, label="lower surface (nodes 0 .. LE)")
    ax.plot(xc[le:], -cp[le:], "-", color="C0", lw=1.4, label="upper surface (LE .. n)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("x / c")
    ax.set_ylabel("−Cp = (γ/U∞)² − 1")
    ax.set_title(
        f"{af.name}, α = {np.degrees(sol.alpha):g}°: surface pressure, n = {af.n_panels};"
        f" Cl (K-J) = {sol.cl:.4f}, Cl (pressure) = {sol.cl_pressure:.4f}",
        fontsize=10,
    )
    ax.legend(fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir", type=Path, help="directory for the PNG files (created if needed)")
    ap.add_argument("--airfoil", default="paper", help="'paper' (default) or nacaXXXX, e.g. naca2412")
    ap.add_argument("--alpha-deg", type=float, default=0.0, help="angle of attack in degrees (default 0)")
    ap.add_argument("--U-inf", type=float, default=1.0, help="free-stream speed (default 1)")
    ap.add_argument("--panels", type=int, default=240, help="panels of a NACA section (default 240)")
    ap.add_argument("--step", type=float, default=1e-3, help="RK2 step Δt of the φ check (default 0.001)")
    args = ap.parse_args(argv)

    plt = _pyplot()
    af = make_airfoil(args.airfoil, args.panels)
    sol = solve(af.nodes, U_inf=args.U_inf, alpha=np.radians(args.alpha_deg))
    step = args.step
    out = args.outdir
    out.mkdir(parents=True, exist_ok=True)
    print(f"{af.name}: n = {af.n_panels}, U∞ = {sol.U_inf:g}, α = {args.alpha_deg:g}°")
    print(
        f"  Γ = {sol.circulation:.6f}, lift ρU∞Γ = {sol.lift_kutta_joukowski:.6f},"
        f" pressure lift = {sol.lift_pressure:.6f}, Cl = {sol.cl:.5f}"
    )

    p = out / "airfoil_knots.png"
    fig_airfoil(plt, af, p)
    print(f"wrote {p}")
    p = out / "streamlines.png"
    fig_streamlines(plt, af, sol, p)
    print(f"wrote {p}")
    p = out / "phi_check.png"
    errs = fig_phi_check(plt, af, sol, p, step)
    print(f"wrote {p}  (Δt = {step:g}; max |φ_RK − Re w±|: " + ", ".join(f"{b} {e:.2e}" for b, e in errs) + ")")
    p = out / "cp.png"
    fig_cp(plt, af, sol, p)
    print(f"wrote {p}")


if __name__ == "__main__":
    main()
