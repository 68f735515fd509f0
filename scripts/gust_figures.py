#!/usr/bin/env python
"""Turbulence and the v1 limit cycle in it: the figures and numbers of docs/gusts.md.

    python scripts/gust_figures.py [--out docs/gusts] [--quick]

1. The turbulence records of the environments (``flutter_env.envs.gusts.EpisodeGust``,
   the record the flow reads): Dryden and von Kármán at σ_w/U∞ = 0.01, L/b = 10,
   U∞Δt = 0.1 b, 100 seeds of 500 L/U∞ (20 with ``--quick``); their variance over σ_w²,
   their Welch PSD against the target spectrum over Lω/U∞ = 0.1-10 (ten log bands),
   and where the v1 section's flutter frequency sits (Lω_F/U∞).
2. ``AirfoilFlutterForcing-v1`` uncontrolled (action 0) in still air and in von Kármán
   turbulence of σ_w/U∞ = 0.01 and 0.03 (the same start, seeds 0-3): the pitch and the
   lift, their ranges against the still-air cycle's.

Writes turbulence.png, lco_turbulence.png and gusts.json into ``--out``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy.signal import welch

import flutter_env  # noqa: F401
from flutter_env.aero.turbulence import TurbulenceFilter
from flutter_env.envs.gusts import EpisodeGust, check_gust
from flutter_env.envs.v1.config import DEFAULT_DT, DEFAULT_SUBSTEPS

L_B = 10.0  # the envs' default scale length (semichords)
SIGMA = 0.01


def turbulence_records(kind: str, seeds: int, length: float) -> tuple[np.ndarray, float]:
    """``seeds`` records of ``length`` L/U∞ each, as the envs draw them (past the fade-in)."""
    par = check_gust(kind, {"intensity": SIGMA, "scale_length": L_B}, 1e9)
    out = []
    for seed in range(seeds):
        g = EpisodeGust(kind, par, U=1.0, dt=DEFAULT_DT, x_le=0.0, x_te=2.0)
        g.reset(np.random.default_rng(seed), t_start=0.0)
        t_end = length * L_B + 20.0
        record = []
        t = 0.0
        while t < t_end:  # the rolling record, step by step as an env drives it
            g.ahead(t, t + 200.0)
            # the field reaching the leading edge over [t, t + 200): frozen, so read at t upstream
            times = t + DEFAULT_DT * np.arange(int(round(200.0 / DEFAULT_DT)))
            record.append(g.gust.velocity(-(times - t), t, 1.0))
            t += 200.0
        w = np.concatenate(record)
        out.append(w[int(round(20.0 / DEFAULT_DT)) :][: int(round(length * L_B / DEFAULT_DT))])  # past the fade-in
    return np.array(out), DEFAULT_DT


def turbulence_part(quick: bool) -> dict:
    seeds, length = (20, 500.0) if quick else (100, 500.0)  # 10,000 / 50,000 L/U of record
    res = {"sigma": SIGMA, "scale_length": L_B, "dt": DEFAULT_DT, "kinds": {}}
    for kind in ("dryden", "von_karman"):
        w, dt = turbulence_records(kind, seeds, length)
        f = TurbulenceFilter(kind, intensity=SIGMA, scale_length=L_B, dt=dt)
        T = L_B  # L/U∞
        nper = 2**15  # 328 L/U: bins of 0.019 in Lω/U
        freq, psd = welch(w, fs=1 / dt, window="hann", nperseg=nper, noverlap=nper // 2, axis=-1)
        omega, est = 2 * np.pi * freq, psd.mean(axis=0) / (2 * np.pi)
        x = omega * T
        band = (x >= 0.1) & (x <= 10.0)
        target = f.spectrum(omega[band])
        edges = np.geomspace(0.1, 10.0, 11)
        bands = []
        for lo, hi in zip(edges[:-1], edges[1:], strict=True):
            m = (x[band] >= lo) & (x[band] < hi)
            bands.append(
                {"lo": lo, "hi": hi, "error": float(est[band][m].mean() / target[m].mean() - 1), "bins": int(m.sum())}
            )
        res["kinds"][kind] = {
            "record_L_over_U": float(w.size * dt / T),
            "variance_over_sigma2": float(np.mean(w**2) / SIGMA**2),
            "filter_variance_over_sigma2": f.variance / SIGMA**2,
            "bands": bands,
            "largest_band_error": max(abs(b["error"]) for b in bands),
            "omega": omega[1:].tolist(),
            "psd": est[1:].tolist(),
            "sample": w[0, : int(400 / dt)].tolist(),
        }
        r = res["kinds"][kind]
        print(
            f"{kind}: {r['record_L_over_U']:,.0f} L/U of record; variance {r['variance_over_sigma2']:.4f} sigma^2"
            f" (filter {r['filter_variance_over_sigma2']:.4f}); Welch PSD over target, bands of L omega/U in"
            f" [0.1, 10]: " + ", ".join(f"{100 * b['error']:+.1f}%" for b in bands),
            flush=True,
        )
    from flutter_env.envs.v1.config import DEFAULT_SEGMENT_DAMPING, v1_config
    from flutter_env.envs.v1.reference import reference_cycle

    ref = reference_cycle(v1_config(), DEFAULT_SEGMENT_DAMPING, DEFAULT_SUBSTEPS)
    res["flutter_frequency"] = ref.frequency  # ω_F b/U∞ of the v1 cycle
    res["flutter_L_omega_over_U"] = ref.frequency * L_B
    print(
        f"the v1 cycle's frequency: omega b/U = {ref.frequency:.4f},"
        f" L omega/U = {ref.frequency * L_B:.3f} at L/b = {L_B:g}"
    )
    return res


def lco_part(quick: bool) -> dict:
    import gymnasium as gym

    seeds = range(2) if quick else range(4)
    runs = {}
    for label, kw in (
        ("still air", {}),
        ("von Karman 0.01", {"gust": "von_karman"}),
        ("von Karman 0.03", {"gust": "von_karman", "gust_options": {"intensity": 0.03}}),
    ):
        rows = []
        for seed in seeds:
            env = gym.make("AirfoilFlutterForcing-v1", **kw)
            _, info = env.reset(seed=seed)
            t, alpha, lift, w = [0.0], [info["pitch"]], [info["lift"]], [info.get("gust_velocity", 0.0)]
            while True:
                _, _, term, trunc, info = env.step(np.zeros(1, dtype=np.float32))
                t.append(info["time"])
                alpha.append(info["pitch"])
                lift.append(info["lift"])
                w.append(info.get("gust_velocity", 0.0))
                if term or trunc:
                    break
            rows.append(
                {
                    "seed": seed,
                    "t": t,
                    "pitch_deg": np.degrees(alpha).tolist(),
                    "lift": lift,
                    "gust": w,
                    "end": info.get("termination_reason", "truncated"),
                }
            )
            env.close()
        a = np.concatenate([np.array(r["pitch_deg"])[len(r["t"]) // 4 :] for r in rows])
        runs[label] = {
            "runs": rows,
            "pitch_range_deg": [float(a.min()), float(a.max())],
            "pitch_std_deg": float(a.std()),
            "ends": [r["end"] for r in rows],
        }
        print(
            f"{label}: pitch {a.min():.2f} to {a.max():.2f} deg (std {a.std():.2f}) after the first quarter;"
            f" episodes end {runs[label]['ends']}",
            flush=True,
        )
    return runs


def figures(res: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tur = res["turbulence"]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    ax = axes[0]
    for kind, c in (("dryden", "tab:blue"), ("von_karman", "tab:orange")):
        s = np.array(tur["kinds"][kind]["sample"]) / SIGMA
        ax.plot(np.arange(s.size) * tur["dt"], s, color=c, linewidth=0.8, label=kind.replace("_", " "))
    ax.set_xlabel("t U/b")
    ax.set_ylabel(r"$w_g/\sigma_w$")
    ax.set_title(f"A record at the leading edge (L/b = {L_B:g}, the same seed)", fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[1]
    T = L_B
    for kind, c in (("dryden", "tab:blue"), ("von_karman", "tab:orange")):
        r = tur["kinds"][kind]
        om = np.array(r["omega"])
        f = TurbulenceFilter(kind, intensity=SIGMA, scale_length=L_B, dt=tur["dt"])
        ax.loglog(
            om * T, np.array(r["psd"]) / (SIGMA**2 * T), color=c, linewidth=0.8, alpha=0.7, label=f"{kind}: Welch"
        )
        ax.loglog(om * T, f.spectrum(om) / (SIGMA**2 * T), "--", color=c, linewidth=1.5, label=f"{kind}: target")
    ax.axvspan(0.1, 10, color="0.93", zorder=0)
    ax.axvline(tur["flutter_L_omega_over_U"], color="k", linewidth=0.8)
    ax.text(tur["flutter_L_omega_over_U"] * 1.05, 2e-5, "v1 flutter", fontsize=8)
    ax.set_xlim(1e-2, 200)
    ax.set_ylim(1e-6, 1)
    ax.set_xlabel(r"$L\omega/U_\infty$")
    ax.set_ylabel(r"$\Phi_w U_\infty / (\sigma_w^2 L)$ (one-sided)")
    ax.set_title("PSD of the records against the target; grey: the checked band", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "turbulence.png", dpi=120)
    plt.close(fig)

    lco = res["lco"]
    fig, axes = plt.subplots(2, 1, figsize=(12, 6.5), sharex=True)
    for (label, r), c in zip(lco.items(), ("k", "tab:blue", "tab:red"), strict=True):
        run = r["runs"][0]
        axes[0].plot(run["t"], run["pitch_deg"], color=c, linewidth=1, label=label)
        axes[1].plot(run["t"], run["lift"], color=c, linewidth=0.8, label=label)
    axes[0].set_ylabel("pitch α (deg)")
    axes[1].set_ylabel("lift (per q∞c)")
    axes[1].set_xlabel("t U/b")
    axes[0].set_title(
        "AirfoilFlutterForcing-v1 uncontrolled: the limit cycle in still air and in von Kármán turbulence"
        f" (L/b = {L_B:g}; seed 0)",
        fontsize=10,
    )
    axes[0].legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "lco_turbulence.png", dpi=120)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("docs/gusts"))
    ap.add_argument("--quick", action="store_true", help="fewer seeds (under a minute)")
    args = ap.parse_args(argv)
    t0 = time.time()
    res = {"quick": args.quick, "turbulence": turbulence_part(args.quick), "lco": lco_part(args.quick)}
    args.out.mkdir(parents=True, exist_ok=True)
    figures(res, args.out)
    slim = json.loads(json.dumps(res))
    for r in slim["turbulence"]["kinds"].values():  # the curves are in the figure
        for key in ("omega", "psd", "sample"):
            r.pop(key)
    for r in slim["lco"].values():
        for run in r["runs"]:
            for key in ("t", "pitch_deg", "lift", "gust"):
                run.pop(key)
    slim["seconds"] = round(time.time() - t0, 1)
    (args.out / "gusts.json").write_text(json.dumps(slim, indent=1))
    print(f"wrote {args.out}/turbulence.png, lco_turbulence.png, gusts.json in {slim['seconds']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
