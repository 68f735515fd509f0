"""AirfoilFlutter-v2's design measurements: docs/v2_flap_design.md (+ docs/v2_flap_design/design.json
and its figures).

The flutter speed of the configuration; the uncontrolled cycle over the envelope; the damper's
authority on the panel model (held settings and the on-off law, still air, against U/U_F) and the
c_max that leaves a semi-active law room; the turbulence's effect; the observation box; the best
constant and the switching law's weights on tuning seeds 1000-1049; the discrimination table on
the evaluation seeds 10000-10099 (paired 95 % intervals) with the fatigue weight ±50 %; per speed
band. About 10 minutes on 2 cores.

    python scripts/v2_flap_design.py            # everything, writes the page
    python scripts/v2_flap_design.py --quick    # a smoke run (few seeds), not for the docs
    python scripts/v2_flap_design.py --page-only
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, "scripts"))

import gymnasium as gym  # noqa: E402
from v2_design import _public, episodes, log, paired, per_band, summary  # noqa: E402

import flutter_env  # noqa: E402, F401
from agents.policies import make_policy  # noqa: E402
from flutter_env.envs.v2.config import (  # noqa: E402
    DEFAULT_FATIGUE_WEIGHT,
    EVALUATION_EPISODES,
    EVALUATION_SEED,
)
from flutter_env.envs.v2.flap_config import (  # noqa: E402
    DEFAULT_C_MAX_FRACTION,
    DEFAULT_SUBSTEPS,
    DT,
    FLAP,
    FLAP_FLUTTER_SPEED,
    flap_model,
    flap_system,
    hinge_critical_damping,
    measure_flap_flutter_speed,
    static_state,
)
from flutter_env.models.unsteady.flap_fast import FlapRun  # noqa: E402
from flutter_env.theory.flap import flap_flutter_speed  # noqa: E402

ENV = "AirfoilFlutter-v2"
TUNING_SEED = 1000
AUTHORITY_SPEEDS = (1.0, 1.05, 1.1, 1.2, 1.3, 1.4, 1.5)
HELD = (0.0, 0.1, 0.2, 0.3, 0.35, 0.4, 0.45, 0.5)
C_MAX_CANDIDATES = (0.35, 0.4, 0.45, 0.5)
AUTHORITY_TIME = 1200.0  # time units from the kick: about 65 cycles
KICK = 0.06


def run(policy, seeds, **kw):
    return episodes(policy, seeds, env_id=ENV, **kw)


def authority():
    """Still air, from each speed's static equilibrium with the pitch raised by KICK: the pitch and
    flap half peak-to-peak over the last 150 time units and its trend (that over the 150 before)
    for each held damper setting and, at each candidate c_max, the on-off law (on when
    β̇ (α - α_eq) > 0) at that c_max. One compiled run, every case an environment."""
    system = flap_system()
    UF = FLAP_FLUTTER_SPEED
    cases = [("held", c) for c in HELD] + [("switch", c) for c in C_MAX_CANDIDATES]
    L = len(cases)
    m = flap_model(UF, system)
    m.reset(q=(0.0, system.section.alpha0, 0.0))
    N = len(AUTHORITY_SPEEDS) * L
    r = FlapRun(m, N)
    for i, u in enumerate(AUTHORITY_SPEEDS):
        for j in range(L):
            e = i * L + j
            r.load(e, m)
            r.set_speed(e, u * UF)
            static_state(r, e)
    eq = r.q.copy()
    r.q[:, 1] += KICK
    crit = np.array(
        [hinge_critical_damping(system, m.b, m.rho, m.U_inf, AUTHORITY_SPEEDS[e // L] * UF) for e in range(N)]
    )
    frac = np.array([cases[e % L][1] for e in range(N)])
    switching = np.array([cases[e % L][0] == "switch" for e in range(N)])
    n_steps = int(round(AUTHORITY_TIME / (DEFAULT_SUBSTEPS * DT)))
    last = int(round(150.0 / (DEFAULT_SUBSTEPS * DT)))
    rec = np.zeros((n_steps, N, 3))
    for k in range(n_steps):
        on = (r.q[:, 1] - eq[:, 1]) * r.qd[:, 2] > 0
        r.hinge_c[:] = np.where(~switching | on, frac * crit, 0.0)
        r.run(DEFAULT_SUBSTEPS, r.status == 0)
        rec[k] = r.q
    amp = 0.5 * (rec[-last:].max(axis=0) - rec[-last:].min(axis=0))
    prev = 0.5 * (rec[-2 * last : -last].max(axis=0) - rec[-2 * last : -last].min(axis=0))
    rows = []
    for i, u in enumerate(AUTHORITY_SPEEDS):
        for j, (kind, c) in enumerate(cases):
            e = i * L + j
            rows.append(
                {
                    "U_ratio": u,
                    "law": kind,
                    "c_fraction": c,
                    "pitch_deg": float(np.degrees(amp[e, 1])),
                    "flap_deg": float(np.degrees(amp[e, 2])),
                    "trend": float(amp[e, 1] / prev[e, 1]) if prev[e, 1] > 0 else 0.0,
                    "status": int(r.status[e]),
                }
            )
    return rows


def _amp(rows, u, law, c):
    return next(x["pitch_deg"] for x in rows if x["U_ratio"] == u and x["law"] == law and x["c_fraction"] == c)


def sizing(rows):
    """Per candidate c_max: the held maximum's cut at 1.1 (item 4's criterion b), the speeds of the
    envelope where it leaves ≥ 1° or ≥ 20 % (criterion c), and the on-off law's room: the share of
    the mean-square pitch amplitude over 1.0-1.4 it removes beyond the held maximum,
    (ms(held) - ms(switch))/(ms(off) - ms(switch))."""
    env_speeds = [u for u in AUTHORITY_SPEEDS if 1.0 <= u <= 1.4]
    out = []
    for c in C_MAX_CANDIDATES:
        off = np.array([_amp(rows, u, "held", 0.0) for u in env_speeds])
        held = np.array([_amp(rows, u, "held", c) for u in env_speeds])
        sw = np.array([_amp(rows, u, "switch", c) for u in env_speeds])
        a11, h11 = _amp(rows, 1.1, "held", 0.0), _amp(rows, 1.1, "held", c)
        room = [u for u, o, h in zip(env_speeds, off, held, strict=True) if h >= 1.0 or h >= 0.2 * o]
        ms = [float(np.sum(x**2)) for x in (off, held, sw)]
        out.append(
            {
                "c_max": c,
                "cut_at_1.1": 1.0 - h11 / a11,
                "room_speeds": room,
                "ms_off": ms[0],
                "ms_held": ms[1],
                "ms_switch": ms[2],
                "switch_share": (ms[1] - ms[2]) / (ms[0] - ms[2]),
            }
        )
    return out


def cycle_table():
    env = gym.make(ENV)
    ref = env.unwrapped.envelope_ref
    rows = [
        {
            "U_ratio": p.U_ratio,
            "cycle": p.cycle,
            "pitch_deg": float(np.degrees(p.amplitude_q[1])),
            "flap_deg": float(np.degrees(p.amplitude_q[2])),
            "plunge": float(p.amplitude_q[0]),
            "frequency": p.frequency,
            "lift_eq": p.lift_eq,
            "alpha_eq_deg": float(np.degrees(p.q_eq[1])),
            "beta_eq_deg": float(np.degrees(p.q_eq[2])),
        }
        for p in ref.points
    ]
    period = ref.period
    env.close()
    return rows, period


def box_check(seeds, speeds):
    out = {}
    for policy in ("uncontrolled", "constant:1", "semi-active"):
        worst, ends, where = 0.0, 0, None
        for u in speeds:
            venv = gym.make_vec(ENV, num_envs=len(seeds), vectorization_mode="vector_entry_point", U_ratio=u)
            obs, _ = venv.reset(seed=list(seeds))
            pols = [make_policy(policy, venv.envs[j], seed=s) for j, s in enumerate(seeds)]
            live = np.ones(len(seeds), dtype=bool)
            while live.any():
                acts = np.stack([pols[j](obs[j]) if live[j] else -np.ones(1, np.float32) for j in range(len(seeds))])
                obs, _, term, trunc, info = venv.step(acts)
                mx = np.abs(obs[live]).max()
                if mx > worst:
                    worst, where = float(mx), u
                for j in np.flatnonzero(live & term):
                    if info["termination_reason"][j] == "observation_limit":
                        ends += 1
                live &= ~(term | trunc)
            venv.close()
        out[policy] = {"max_abs_observation": worst, "at_U_ratio": where, "observation_limit_ends": ends}
        log(f"  box {policy}: max |obs| {worst:.2f} (U/U_F {where}), observation_limit ends {ends}")
    return out


def switching_specs():
    """The on-off law's switching directions searched: s = cos θ α + sin θ x, x = β, α̇ or h (scaled
    as the observation), θ every 45°, and -α (the reverse)."""
    specs = {}
    for name, slot in (("beta", 2), ("alpha_dot", 3), ("h", 0)):
        for deg in (45, 90, 135, 225, 270, 315):
            t = math.radians(deg)
            w = [0.0, 0.0, 0.0, 0.0]
            w[1] = round(math.cos(t), 4) + 0.0
            w[slot] = round(math.sin(t), 4) + 0.0
            specs[f"{name} {deg}"] = ",".join(f"{x:g}" for x in w)
    specs["alpha 0"] = "0,1,0,0"
    specs["alpha 180"] = "0,-1,0,0"
    return specs


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="few seeds (a smoke run, not for the docs)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "v2_flap_design"))
    ap.add_argument("--page-only", action="store_true", help="rewrite the page from the recorded JSON")
    args = ap.parse_args(argv)
    page_path = os.path.join(ROOT, "docs", "v2_flap_design.md")
    if args.page_only:
        with open(os.path.join(args.out, "design.json")) as fh:
            write_page(json.load(fh), page_path)
        return 0
    n_sweep = 6 if args.quick else 50
    n_tune = 6 if args.quick else 50
    n_eval = 8 if args.quick else EVALUATION_EPISODES
    n_box = 2 if args.quick else 5
    t0 = time.perf_counter()
    res = {"quick": args.quick, "c_max_fraction": DEFAULT_C_MAX_FRACTION}

    log("1. the flutter speed (growth rates on the compiled flap path; Theodorsen and Jones)")
    uf, rates = measure_flap_flutter_speed()
    lin = flap_system(beta_alpha=0.0)
    res["flutter"] = {
        "measured": uf,
        "recorded": FLAP_FLUTTER_SPEED,
        "rates": [{"U_star": u, "rate": g, "omega": w} for u, g, w in rates],
        "theodorsen": flap_flutter_speed(lin, "theodorsen").speed,
        "jones": flap_flutter_speed(lin, "jones").speed,
        "flap": {k: getattr(FLAP, k) for k in ("c", "x_beta", "r_beta2", "omega_ratio", "zeta_beta")},
    }

    log("2. the uncontrolled cycle over the envelope (the reference grid, still air)")
    res["cycles"], res["period"] = cycle_table()

    log("3. the damper's authority on the panel model (still air, held settings and the on-off law)")
    rows = authority()
    res["authority"] = rows
    res["sizing"] = sizing(rows)

    log("4. turbulence: the p90 pitch amplitude at U/U_F = 1.1 and the pitch-limit ends over the envelope")
    sweep = []
    for sigma in (0.0, 0.005, 0.01, 0.02, 0.04, 0.06, 0.08):
        kw = {"U_ratio": 1.1, "gust": None} if sigma == 0 else {"U_ratio": 1.1, "gust_options": {"intensity": sigma}}
        amps = np.degrees([r["lco_amplitude"] for r in run("uncontrolled", range(n_sweep), **kw)])
        row = {"intensity": sigma, "p90_pitch_amplitude_deg": float(np.percentile(amps, 90))}
        if sigma > 0:
            over = run("uncontrolled", range(n_sweep), gust_options={"intensity": sigma})
            row["pitch_limit_ends"] = int(sum(r["termination_reason"] == "pitch_limit" for r in over))
            row["observation_limit_ends"] = int(sum(r["termination_reason"] == "observation_limit" for r in over))
            row["episodes"] = len(over)
        sweep.append(row)
    for row in sweep:
        row["p90_ratio"] = row["p90_pitch_amplitude_deg"] / sweep[0]["p90_pitch_amplitude_deg"]
    res["turbulence"] = sweep

    log("5. the observation box at U/U_F 0.9-1.5 in turbulence")
    res["box"] = box_check(list(range(n_box)), (0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5))
    res["box_seeds"] = n_box

    log("6. tuning seeds: the best constant setting and the switching direction")
    tune = range(TUNING_SEED, TUNING_SEED + n_tune)
    consts = {a: summary(run(f"constant:{a:g}", tune)) for a in (-1.0, -0.5, 0.0, 0.5, 1.0)}
    best_a = max(consts, key=lambda a: consts[a]["reward"])
    specs = switching_specs()
    laws = {name: summary(run(f"semi-active:{w}", tune)) for name, w in specs.items()}
    best_law = max(laws, key=lambda k: laws[k]["reward"])
    res["tuning"] = {
        "seeds": [TUNING_SEED, TUNING_SEED + n_tune - 1],
        "constants": {f"{a:g}": _public(s) for a, s in consts.items()},
        "best_constant": best_a,
        "laws": {k: {"weights": specs[k], **_public(s)} for k, s in laws.items()},
        "best_law": best_law,
        "best_weights": specs[best_law],
    }

    log("7. the discrimination table on the evaluation seeds")
    ev = range(EVALUATION_SEED, EVALUATION_SEED + n_eval)
    pol = {
        "U (uncontrolled)": "uncontrolled",
        f"X (constant:{best_a:g})": f"constant:{best_a:g}",
        "B (semi-active)": f"semi-active:{specs[best_law]}",
    }
    recs = {name: run(spec, ev) for name, spec in pol.items()}
    tables = {}
    for label, w in (("w_f", DEFAULT_FATIGUE_WEIGHT), ("w_f -50 %", 0.5 * DEFAULT_FATIGUE_WEIGHT),
                     ("w_f +50 %", 1.5 * DEFAULT_FATIGUE_WEIGHT)):  # fmt: skip
        rows_w = {name: summary(r, w_f=w) for name, r in recs.items()}
        U, X, B = (rows_w[n] for n in rows_w)
        span = B["reward"] - U["reward"]
        tables[label] = {
            "w_f": w,
            "rows": {n: _public(s) for n, s in rows_w.items()},
            "B_minus_U": paired(B, U),
            "B_minus_X": paired(B, X),
            "criterion": 0.2 * span,
            "X_discriminated": B["reward"] - X["reward"] >= 0.2 * span,
        }
    res["discrimination"] = {
        "seeds": [EVALUATION_SEED, EVALUATION_SEED + n_eval - 1],
        "policies": pol,
        "tables": tables,
    }
    res["per_band"] = per_band(recs)
    res["wall_time_s"] = time.perf_counter() - t0
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "design.json" if not args.quick else "design_quick.json")
    with open(path, "w") as fh:
        json.dump(res, fh, indent=2, default=float)
    log(f"wrote {path} ({res['wall_time_s']:.0f} s)")
    if not args.quick:
        write_page(res, page_path)
    return 0


def write_page(res, path):
    figures(res, os.path.join(os.path.dirname(path), "v2_flap_design"))
    with open(path, "w") as fh:
        fh.write(page(res))
    log(f"wrote {path}")


def figures(res, folder):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log('figures skipped: pip install "flutter-env[plot]"')
        return
    os.makedirs(folder, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    rows = res["authority"]
    for i, c in enumerate(HELD):
        y = [_amp(rows, u, "held", c) for u in AUTHORITY_SPEEDS]
        ax.plot(AUTHORITY_SPEEDS, y, "o-", ms=3, lw=1, color=plt.cm.viridis(i / len(HELD)), label=f"held {c:g}")
    c = res["c_max_fraction"]
    ax.plot(AUTHORITY_SPEEDS, [_amp(rows, u, "switch", c) for u in AUTHORITY_SPEEDS], "s--", color="tab:red",
            label=f"on-off, c_max {c:g}")  # fmt: skip
    ax.set_xlabel("U/U_F")
    ax.set_ylabel("pitch half peak-to-peak (deg)")
    ax.set_title("AirfoilFlutter-v2: the hinge damper's authority (still air, panel model)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "authority.png"), dpi=110)
    plt.close(fig)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    for i, (name, bands) in enumerate(res["per_band"].items()):
        x = [float(b.split("-")[0]) + 0.05 for b in bands]
        for ax, key in zip(axes, ("reward", "pitch_amplitude_deg"), strict=True):
            ax.plot(x, [bands[b][key] for b in bands], "o-", color=f"C{i}", label=name)
    for ax, label in zip(axes, ("mean reward per step", "pitch amplitude (deg)"), strict=True):
        ax.set_xlabel("U/U_F (band centre)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("AirfoilFlutter-v2, evaluation seeds, default weights and turbulence", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(folder, "reward_by_band.png"), dpi=110)
    plt.close(fig)


def _f(x, fmt="+.4f"):
    return format(x, fmt)


def page(res) -> str:
    L = []
    add = L.append
    fl = res["flutter"]
    add("# AirfoilFlutter-v2: the design measurements")
    add("")
    add(
        "Written by `python scripts/v2_flap_design.py` (do not edit by hand; "
        f"{res['wall_time_s'] / 60:.0f} minutes on this 2-core machine). The task: v1's section "
        "(Lee, Price & Wong, β_α = 40, α0 = 3°) on NACA 0002 with a hinged flap aft of x/c = 0.75 "
        f"(x_β = {fl['flap']['x_beta']:g}, r_β² = {fl['flap']['r_beta2']:g}, ω_β/ω_α = {fl['flap']['omega_ratio']:g}, "
        f"ζ_β = {fl['flap']['zeta_beta']:g}; docs/flap_design/flap_design.md chose it), its hinge damper the "
        "action, over U/U_F 1.0-1.4 in von Kármán turbulence, with `AirfoilFlutterForcing-v2`'s reward "
        "(docs/v2_design.md). The flow: the compiled flap path (the transpiration form on the fixed "
        "contour, 80 panels, U∞Δt/b = 0.1, 20 b of wake slots and the far wake's filter)."
    )
    add("")
    add("## 1. The flutter speed")
    add("")
    add(
        f"U_F/(b ω_α) = **{fl['measured']:.4f}** (recorded `FLAP_FLUTTER_SPEED` = {fl['recorded']:g}): the zero of the "
        "flutter mode's growth rate, linear section (β_α = 0), from the static equilibrium with a 0.005 rad "
        f"kick. Theodorsen's thin plate gives {fl['theodorsen']:.4f}, Jones's {fl['jones']:.4f}; the panel "
        f"model is {100 * (fl['measured'] / fl['theodorsen'] - 1):+.1f} % off Theodorsen (thickness, and the "
        "transpiration form's first order: −2.1 % in the design study)."
    )
    add("")
    add("| U* | growth rate (1/time) | ω (1/time) | ω/ω_α |")
    add("|---|---|---|---|")
    for r in fl["rates"]:
        add(f"| {r['U_star']:g} | {r['rate']:+.3e} | {r['omega']:.4f} | {r['omega'] * r['U_star']:.4f} |")
    add("")
    add("## 2. The uncontrolled cycle over the envelope (still air)")
    add("")
    add(
        f"The reference grid (`flap_reference`): half peak-to-peak after 1000 time units from a 0.06 rad kick; the "
        f"fatigue window is the cycle's period at U/U_F = 1.1, {res['period']:.2f} time units."
    )
    add("")
    add("| U/U_F | cycle | pitch (deg) | flap (deg) | plunge (b) | ω (1/time) | α_eq (deg) | β_eq (deg) | L_eq |")
    add("|---|---|---|---|---|---|---|---|---|")
    for r in res["cycles"]:
        add(
            f"| {r['U_ratio']:g} | {'yes' if r['cycle'] else 'no'} | {r['pitch_deg']:.2f} | {r['flap_deg']:.2f} | "
            f"{r['plunge']:.3f} | {r['frequency']:.4f} | {r['alpha_eq_deg']:.3f} | {r['beta_eq_deg']:.3f} | "
            f"{r['lift_eq']:.4f} |"
        )
    add("")
    add("## 3. The damper's authority and c_max")
    add("")
    add(
        "Still air, from each speed's static equilibrium with a 0.06 rad kick, the pitch's half peak-to-peak over "
        f"the last 150 of {AUTHORITY_TIME:.0f} time units (its trend, that over the 150 before: below 1, still "
        "decaying); held settings c as fractions of the flap's critical damping 2 I_β ω_β, and the on-off law "
        "(`semi-active`: c_max when β̇ (α − α_eq) > 0, else off) at each candidate c_max."
    )
    add("")
    add(
        "| U/U_F | "
        + " | ".join(f"held {c:g}" for c in HELD)
        + " | "
        + " | ".join(f"on-off {c:g}" for c in C_MAX_CANDIDATES)
        + " |"
    )
    add("|---|" + "---|" * (len(HELD) + len(C_MAX_CANDIDATES)))
    rows = res["authority"]
    for u in AUTHORITY_SPEEDS:
        cells = []
        for law, cs in (("held", HELD), ("switch", C_MAX_CANDIDATES)):
            for c in cs:
                x = next(x for x in rows if x["U_ratio"] == u and x["law"] == law and x["c_fraction"] == c)
                tr = "" if x["trend"] > 0.99 else f" ({x['trend']:.2f})"
                cells.append(f"{x['pitch_deg']:.2f}{tr}")
        add(f"| {u:g} | " + " | ".join(cells) + " |")
    add("")
    add(
        "Sizing c_max (the v2 issue's item 4: (b) the held maximum cuts the cycle at 1.1 by ≥ 50 %; (c) somewhere "
        "in 1.0-1.4 it leaves ≥ 1° or ≥ 20 %; and the room a semi-active law has: the share of the mean-square "
        "amplitude over 1.0, 1.05, 1.1, 1.2, 1.3, 1.4 the on-off law removes beyond the held maximum, "
        "(ms_held − ms_on-off)/(ms_off − ms_on-off), which the discrimination criterion asks to be ≥ 0.2):"
    )
    add("")
    add("| c_max | cut at 1.1 (b) | room at (c) | ms off | ms held | ms on-off | on-off share |")
    add("|---|---|---|---|---|---|---|")
    for s in res["sizing"]:
        mark = " ← the default" if abs(s["c_max"] - res["c_max_fraction"]) < 1e-9 else ""
        add(
            f"| {s['c_max']:g}{mark} | {100 * s['cut_at_1.1']:.0f} % | "
            f"{', '.join(f'{u:g}' for u in s['room_speeds']) or '—'} | "
            f"{s['ms_off']:.1f} | {s['ms_held']:.1f} | {s['ms_switch']:.1f} | {s['switch_share']:.3f} |"
        )
    add("")
    add(
        "A larger c_max quenches more with the damper held on and leaves a switching law less to add; "
        "a smaller one fails (b). The default is the largest candidate that leaves the on-off law a share ≥ 0.2 "
        "with (b) and (c) met."
    )
    add("")
    add("![authority](v2_flap_design/authority.png)")
    add("")
    add("## 4. Turbulence (uncontrolled)")
    add("")
    add(
        "The p90 over seeds 0-49 of the episode's pitch amplitude at U/U_F = 1.1 and the episodes over the "
        "envelope that ended (on the pitch limit, on the observation box: the gust shakes the flap's rate past "
        "it); L = 10 b; the default, σ_w/U∞ = 0.02, is twice the forcing id's: at its 0.01 the p90 rises "
        "by less than the 10 % the v2 issue asks):"
    )
    add("")
    add("| σ_w/U∞ | p90 at 1.1 | ratio to still air | pitch-limit ends | observation-box ends |")
    add("|---|---|---|---|---|")
    for r in res["turbulence"]:
        ends = f"{r['pitch_limit_ends']}/{r['episodes']}" if "episodes" in r else "-"
        box = f"{r['observation_limit_ends']}/{r['episodes']}" if "observation_limit_ends" in r else "-"
        add(f"| {r['intensity']:g} | {r['p90_pitch_amplitude_deg']:.3f}° | ×{r['p90_ratio']:.3f} | {ends} | {box} |")
    add("")
    add("## 5. The observation box")
    add("")
    add(f"Seeds 0-{res['box_seeds'] - 1} at each U/U_F of 0.9, 1.0, ..., 1.5, default turbulence:")
    add("")
    add("| policy | max abs observation | at U/U_F | observation_limit ends |")
    add("|---|---|---|---|")
    for p, b in res["box"].items():
        add(f"| {p} | {b['max_abs_observation']:.2f} | {b['at_U_ratio']:g} | {b['observation_limit_ends']} |")
    add("")
    tu = res["tuning"]
    add(f"## 6. Tuning (seeds {tu['seeds'][0]}-{tu['seeds'][1]})")
    add("")
    add("| constant a | mean reward | fatigue | pitch amplitude |")
    add("|---|---|---|---|")
    for a, s in tu["constants"].items():
        add(
            f"| {a} | {_f(s['reward'])} ± {s['reward_ci95']:.4f} | {s['fatigue']:.3f} | "
            f"{s['pitch_amplitude_deg']:.2f}° |"
        )
    add("")
    add("The on-off law's switching function s = w · (h, α, β, α̇) (scaled as the observation), s = cos θ α + sin θ x:")
    add("")
    add("| direction | weights | mean reward | fatigue | duty | pitch amplitude |")
    add("|---|---|---|---|---|---|")
    for k, s in sorted(tu["laws"].items(), key=lambda kv: -kv[1]["reward"]):
        add(
            f"| {k} | {s['weights']} | {_f(s['reward'])} ± {s['reward_ci95']:.4f} | {s['fatigue']:.3f} | "
            f"{s['effort']:.2f} | {s['pitch_amplitude_deg']:.2f}° |"
        )
    add("")
    add(f"Best constant: a = {tu['best_constant']:g}; best direction: {tu['best_law']} (weights {tu['best_weights']}).")
    add("")
    d = res["discrimination"]
    add(f"## 7. Discrimination (evaluation seeds {d['seeds'][0]}-{d['seeds'][1]})")
    add("")
    add(
        "Mean reward per step ± 95 % CI over the episodes (speeds uniform over 1.0-1.4, default turbulence); "
        "paired differences by seed. The fatigue weight's ±50 % re-weights the same episodes (exact: the reward is "
        "linear in it; no episode terminated). `lqr`, designed for the segment's force, does not apply to a "
        "hinge damper (the policy refuses the id); B is the on-off law with the tuned weights."
    )
    add("")
    t = d["tables"]
    names = list(t["w_f"]["rows"])
    add("| policy | R, w_f | R, w_f −50 % | R, w_f +50 % | mean ΔC_L | mean fatigue | effort | pitch amplitude |")
    add("|---|---|---|---|---|---|---|---|")
    for n in names:
        r0, r1, r2 = (t[k]["rows"][n] for k in ("w_f", "w_f -50 %", "w_f +50 %"))
        add(
            f"| {n} | {_f(r0['reward'])} ± {r0['reward_ci95']:.4f} | {_f(r1['reward'])} | {_f(r2['reward'])} | "
            f"{_f(r0['lift_gain'])} | {r0['fatigue']:.3f} | {r0['effort']:.3f} | {r0['pitch_amplitude_deg']:.2f}° |"
        )
    add("")
    for k, v in t.items():
        add(
            f"- {k} = {v['w_f']:.3g}: R(B) − R(U) = {_f(v['B_minus_U']['mean'])} ± {v['B_minus_U']['ci95']:.4f}; "
            f"R(B) − R(X) = {_f(v['B_minus_X']['mean'])} ± {v['B_minus_X']['ci95']:.4f}; criterion 0.2 (R(B) − R(U)) = "
            f"{v['criterion']:.4f}: **{'met' if v['X_discriminated'] else 'not met'}**"
        )
    add("")
    add("Per speed band (default weights):")
    add("")
    bands = list(next(iter(res["per_band"].values())))
    add("| policy | " + " | ".join(f"R {b}" for b in bands) + " | " + " | ".join(f"pitch {b}" for b in bands) + " |")
    add("|---|" + "---|" * (2 * len(bands)))
    for n, bb in res["per_band"].items():
        add(
            f"| {n} | " + " | ".join(_f(bb[b]["reward"]) for b in bands) + " | "
            + " | ".join(f"{bb[b]['pitch_amplitude_deg']:.2f}°" for b in bands) + " |"
        )  # fmt: skip
    add("")
    add("![reward by band](v2_flap_design/reward_by_band.png)")
    add("")
    return "\n".join(L)


if __name__ == "__main__":
    sys.exit(main())
