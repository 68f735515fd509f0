"""The design numbers of AirfoilFlutter-v1 / AirfoilFlutterForcing-v1, measured.

    python scripts/v1_design.py [--json FILE] [--figure FILE] [--quick]

Prints, and writes as JSON (default docs/section_flutter/design.json) with a
figure of the cycles (default docs/section_flutter/cycles.png):

* the coupled model's flutter speed U_F/(b ω_α) (growth-rate zero,
  flutter_env.envs.v1.reference.measure_flutter_speed) against the
  constant V1_FLUTTER_SPEED the envs use, and Theodorsen's / Jones's 6.285
  for the same structure on a thin plate;
* the uncontrolled limit cycle at the default U/U_F = 1.1 (reference_cycle):
  pitch and plunge amplitudes, frequency, mean and amplitude of C_L, the
  static equilibrium's lift;
* the time scales: the segment's modes (the equilibrium's stiffness over m),
  the flutter frequency, U∞Δt/b, the control interval, control steps per
  period, periods per episode;
* the actuator's authority, ΔC_L and ΔC_M (quarter chord) per unit action:
  static (the static equilibrium under a held force, on the section held at
  its equilibrium pitch and on the free section) and at the flutter frequency
  (a(t) = sin ω_F t on the held section, first harmonic of the response);
* what full-scale damping and full-scale constant forcing do to the cycle
  (1,500 time units from the cycle);
* the uncontrolled cycle's pitch amplitude at U/U_F = 1.02-1.5, swept up and
  then down, each speed continued from the last state (1,200 time units each;
  figure lco_sweep.png beside the other);
* the cost of an env step of v1 against v0 (one process, same run).

``--quick`` shortens the runs (for a check that the script works).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np


def _first_harmonic(t, x, w):
    """Complex amplitude X of x ≈ x̄ + Re(X e^{iωt}) over whole periods (least squares)."""
    A = np.column_stack([np.ones_like(t), np.cos(w * t), np.sin(w * t)])
    c, *_ = np.linalg.lstsq(A, x, rcond=None)
    return complex(c[1], -c[2])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--json", default="docs/section_flutter/design.json", help="JSON output (default: %(default)s)")
    p.add_argument("--figure", default="docs/section_flutter/cycles.png", help="PNG output (default: %(default)s)")
    p.add_argument("--quick", action="store_true", help="short runs: a check of the script, not the numbers")
    args = p.parse_args(argv)
    for path in (args.json, args.figure):
        d = os.path.dirname(os.path.abspath(path))
        os.makedirs(d, exist_ok=True)
        if not os.access(d, os.W_OK):
            p.error(f"cannot write to {d}")

    import gymnasium as gym

    import flutter_env  # noqa: F401 (registers the ids)
    from flutter_env.envs.v1 import env as sf
    from flutter_env.models import FlutterConfig, FlutterModel

    T_ctrl = 300.0 if args.quick else 1500.0
    out: dict = {}
    t0 = time.time()

    # -- flutter speed
    print("flutter speed (growth-rate zero) ...", flush=True)
    UF, rates = sf.measure_flutter_speed(duration=400.0 if args.quick else 900.0)
    out["flutter_speed"] = {
        "measured": UF,
        "constant": sf.V1_FLUTTER_SPEED,
        "relative_difference": UF / sf.V1_FLUTTER_SPEED - 1,
        "thin_plate_jones": 6.285,
        "rates": [{"U_star": u, "rate": r, "omega": w} for u, r, w in rates],
    }

    # -- the reference cycle
    cfg = sf.v1_config()
    ref = sf.reference_cycle(cfg)
    om = ref.frequency
    qc = 0.5 * cfg.rho * cfg.U_inf**2 * 2.0
    out["cycle"] = {
        "U_ratio": sf.DEFAULT_U_RATIO,
        "U_star": cfg.U_star,
        "pitch_amplitude_deg": math.degrees(ref.pitch_amplitude),
        "plunge_amplitude_b": ref.plunge_amplitude,
        "mean_pitch_deg": math.degrees(ref.mean_q[1]),
        "mean_plunge_b": ref.mean_q[0],
        "omega": om,
        "period": ref.period,
        "omega_over_omega_alpha": om * cfg.U_star,
        "mean_CL": ref.mean_lift / qc,
        "CL_amplitude": ref.lift_amplitude / qc,
        "CL_equilibrium": ref.lift_eq / qc,
        "CL_rigid_alpha0": ref.lift_rigid / qc,
        "equilibrium_pitch_deg": math.degrees(ref.q_eq[1]),
    }

    # -- time scales
    model = FlutterModel(cfg)
    eq = model.equilibrium(full=True)
    k = model.k
    K = -eq.stiffness[: 2 * k, : 2 * k]
    w_seg = np.sqrt(np.sort(np.linalg.eigvals(K).real) / cfg.mass)
    interval = sf.DEFAULT_SUBSTEPS * cfg.dt
    out["time_scales"] = {
        "segment_modes_omega": w_seg.tolist(),
        "flutter_omega": om,
        "fastest_segment_over_flutter": float(w_seg.max() / om),
        "omega_alpha": 1.0 / cfg.U_star,
        "omega_h": 0.2 / cfg.U_star,
        "U_dt_over_b": cfg.U_inf * cfg.dt,
        "dt": cfg.dt,
        "omega_seg_dt": float(w_seg.max() * cfg.dt),
        "control_interval": interval,
        "control_steps_per_period": ref.period / interval,
        "episode_time": sf.DEFAULT_MAX_EPISODE_STEPS * interval,
        "periods_per_episode": sf.DEFAULT_MAX_EPISODE_STEPS * interval / ref.period,
        "segment_damping_ratio": float(sf.DEFAULT_SEGMENT_DAMPING / (2 * cfg.mass * w_seg.max())),
    }

    # -- authority, static: the section held at its equilibrium pitch (the rigid airfoil) and free
    print("actuator authority ...", flush=True)
    Fm = sf.DEFAULT_F_MAX
    held = FlutterConfig(
        airfoil=cfg.airfoil,
        moving_nodes=cfg.moving_nodes,
        half_width=cfg.half_width,
        aero="unsteady",
        alpha=float(ref.q_eq[1]),
        U_inf=1.0,
        dt=cfg.dt,
        E=cfg.E,
        mass=cfg.mass,
        pretension=cfg.pretension,
    )
    static = {}
    for name, c in (("held", held), ("free", cfg)):
        m = FlutterModel(c)
        rows = []
        for a in (-1.0, -0.5, 0.0, 0.5, 1.0):
            e = m.equilibrium(force=-1j * a * Fm, full=True)
            m.set_state_vector(e.state)
            m.advance(1, force=-1j * a * Fm)
            rows.append((a, m.state.lift / qc, m.state.moment / (qc * 2.0)))
        rows = np.array(rows)
        sl = np.polyfit(rows[:, 0], rows[:, 1], 1)[0]
        sm = np.polyfit(rows[:, 0], rows[:, 2], 1)[0]
        static[name] = {
            "dCL_per_action": float(sl),
            "dCM_per_action": float(sm),
            "CL_at_actions": rows[:, 1].tolist(),
            "CM_at_actions": rows[:, 2].tolist(),
        }
    # at the flutter frequency, on the held section
    m = FlutterModel(held)
    e = m.equilibrium(full=True)
    m.set_state_vector(e.state)
    n_per = int(round(2 * math.pi / om / held.dt))
    n_tot = (2 if args.quick else 6) * n_per
    L, M, t = [], [], []
    for j in range(n_tot):
        a = math.sin(om * (j + 0.5) * held.dt)
        r = m.advance(1, damping=sf.DEFAULT_SEGMENT_DAMPING, force=-1j * a * Fm)
        L.append(r.lift[0])
        M.append(m.state.moment)
        t.append(r.t[0])
    t, L, M = np.array(t), np.array(L) / qc, np.array(M) / (2 * qc)
    keep = t >= t[-1] - (n_tot - n_per) * held.dt  # after the first period
    XL = _first_harmonic(t[keep], L[keep], om)
    XM = _first_harmonic(t[keep], M[keep], om)
    # the action a = sin ωt = Re(-i e^{iωt})
    out["authority"] = {
        "F_max": Fm,
        "static": static,
        "at_flutter_frequency": {
            "omega": om,
            "dCL_per_action": abs(XL),
            "dCL_phase_deg": math.degrees(np.angle(XL / -1j)),
            "dCM_per_action": abs(XM),
            "dCM_phase_deg": math.degrees(np.angle(XM / -1j)),
        },
        "target_fraction_of_CL_amplitude": abs(XL) / (ref.lift_amplitude / qc),
        "static_fraction_of_CL_amplitude": abs(static["held"]["dCL_per_action"]) / (ref.lift_amplitude / qc),
    }

    # -- what full damping and full constant forcing do to the cycle
    print("control effects on the cycle ...", flush=True)
    effects = {}
    traces = {}
    n_steps = int(T_ctrl / interval)
    for env_id, a, label in (
        ("AirfoilFlutter-v1", -1.0, "uncontrolled"),
        ("AirfoilFlutter-v1", 1.0, "full damping"),
        ("AirfoilFlutterForcing-v1", 1.0, "forcing +1 (segment pushed down)"),
        ("AirfoilFlutterForcing-v1", -1.0, "forcing -1 (segment pulled up)"),
    ):
        env = gym.make(env_id, max_episode_steps=n_steps)
        env.reset(seed=0)
        pitch, lift, tt = [], [], []
        status = "truncated"
        for _ in range(n_steps):
            _, _, term, trunc, info = env.step(np.array([a], dtype=np.float32))
            pitch.append(info["pitch"])
            lift.append(info["lift"])
            tt.append(info["time"])
            if term:
                status = info["termination_reason"]
                break
        pitch, lift = np.degrees(pitch), np.array(lift) / qc
        tail = slice(len(pitch) // 2, None)
        effects[label] = {
            "status": status,
            "pitch_amplitude_deg_last_half": float(0.5 * np.ptp(pitch[tail])),
            "mean_pitch_deg_last_half": float(np.mean(pitch[tail])),
            "mean_CL_last_half": float(np.mean(lift[tail])),
            "lift_gain_last_half": float(np.mean(lift[tail]) - ref.lift_eq / qc),
        }
        traces[label] = (np.array(tt), pitch, lift)
        env.close()
    out["control_effects"] = {"duration": T_ctrl, **effects}

    # -- the cycle's amplitude against U/U_F, swept up and then down (continuation)
    print("limit-cycle sweep up and down ...", flush=True)
    ratios = [1.02, 1.05, 1.1, 1.15, 1.2, 1.3, 1.4, 1.5]
    sweep = {"U_ratio": ratios, "up": [], "down": []}
    snap = None
    for direction, seq in (("up", ratios), ("down", ratios[::-1])):
        for ur in seq:
            amp, snap = _cycle_at(sf, ur, snap, 300.0 if args.quick else 1200.0)
            sweep[direction].append(amp)
    sweep["down"] = sweep["down"][::-1]
    out["lco_sweep"] = sweep

    # -- cost of an env step, v1 against v0 (same process)
    print("cost per env step ...", flush=True)
    cost = {}
    for env_id in ("AirfoilFlutter-v0", "AirfoilFlutter-v1"):
        env = gym.make(env_id)
        env.reset(seed=0)
        a = env.action_space.sample() * 0 - 1
        env.step(a)
        n = 50 if args.quick else 200
        t1 = time.perf_counter()
        for _ in range(n):
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
        cost[env_id] = (time.perf_counter() - t1) / n
        env.close()
    out["cost_per_env_step_s"] = cost
    out["cost_ratio_v1_over_v0"] = cost["AirfoilFlutter-v1"] / cost["AirfoilFlutter-v0"]
    out["wall_time_s"] = time.time() - t0

    with open(args.json, "w") as fh:
        json.dump(out, fh, indent=2)
    _figure(args.figure, traces, ref, qc)
    _sweep_figure(os.path.join(os.path.dirname(args.figure), "lco_sweep.png"), out["lco_sweep"])
    _print(out)
    return 0


def _cycle_at(sf, U_ratio, snap, duration):
    """Pitch amplitude (deg, half peak-to-peak over the last fifth) after ``duration``
    uncontrolled time units at ``U_ratio``, from the state ``snap`` (a run's arrays; None:
    the static equilibrium with the pitch raised by 0.02 rad); and the final state."""
    from flutter_env.models import FlutterModel
    from flutter_env.models.unsteady import fast as uf

    cfg = sf.v1_config(U_ratio=U_ratio)
    model = FlutterModel(cfg)
    run = uf.UnsteadyRun(model, 1)
    if snap is None:
        st = sf.static_reference(cfg)
        model.reset(perturbation=st.xi_eq - st.xi_star, section_state=(st.q_eq[0], st.q_eq[1] + 0.02, 0.0, 0.0))
        run.load(0, model)
    else:
        sf._restore(run, 0, snap)
    run.damping[0] = sf.DEFAULT_SEGMENT_DAMPING
    n = int(duration / cfg.dt)
    run.run(n, np.ones(1, dtype=bool))
    if int(run.status[0]) != uf.STATUS_OK:
        return float("nan"), None
    alpha = run.rec_q[0, n - n // 5 : n, 1]
    return float(np.degrees(0.5 * np.ptp(alpha))), sf._snapshot(run, 0)


def _sweep_figure(path, sweep):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(sweep["U_ratio"], sweep["up"], "o-", label="swept up")
    ax.plot(sweep["U_ratio"], sweep["down"], "s--", mfc="none", label="swept down")
    ax.set_xlabel("U / U_F")
    ax.set_ylabel("pitch amplitude (deg)")
    ax.set_title("AirfoilFlutter-v1: uncontrolled limit cycle (β_α = 40)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _figure(path, traces, ref, qc):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    for label, (t, pitch, lift) in traces.items():
        ax1.plot(t, pitch, lw=1, label=label)
        ax2.plot(t, lift, lw=1, label=label)
    ax2.axhline(ref.lift_eq / qc, color="0.4", ls="--", lw=0.8, label="static equilibrium C_L")
    ax1.set_ylabel("pitch α (deg), end of each control step")
    ax2.set_ylabel("C_L, mean over each control step")
    ax2.set_xlabel("time (b/U∞)")
    ax1.set_title("AirfoilFlutter-v1: the uncontrolled limit cycle and constant full-scale actions", fontsize=10)
    ax1.legend(fontsize=8, loc="upper right")
    ax2.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _print(out):
    f = out["flutter_speed"]
    c = out["cycle"]
    ts = out["time_scales"]
    au = out["authority"]
    print("\n## Flutter speed")
    print(
        f"U_F/(b ω_α) measured {f['measured']:.4f}, constant {f['constant']:.4f} "
        f"({100 * f['relative_difference']:+.2f} %); thin plate (Jones) 6.285"
    )
    print("\n## Uncontrolled limit cycle at U/U_F = 1.1")
    for key, val in c.items():
        print(f"| {key} | {val:.5g} |")
    print("\n## Time scales")
    for key, val in ts.items():
        print(f"| {key} | {np.round(val, 5).tolist() if isinstance(val, list) else f'{val:.4g}'} |")
    print(f"\n## Actuator authority (per unit action, F_max = {au['F_max']:g} per point)")
    for name, s in au["static"].items():
        print(f"| static, section {name} | ΔC_L {s['dCL_per_action']:+.4f} | ΔC_M {s['dCM_per_action']:+.4f} |")
    af = au["at_flutter_frequency"]
    print(
        f"| at ω_F = {af['omega']:.4f}, held | |ΔC_L| {af['dCL_per_action']:.4f} ({af['dCL_phase_deg']:+.1f}°) | "
        f"|ΔC_M| {af['dCM_per_action']:.4f} ({af['dCM_phase_deg']:+.1f}°) |"
    )
    print(
        f"target (≥ 20 % of the cycle's C_L amplitude): {100 * au['target_fraction_of_CL_amplitude']:.0f} % "
        f"at ω_F, {100 * au['static_fraction_of_CL_amplitude']:.0f} % static"
    )
    print("\n## Constant full-scale actions on the cycle")
    for label, e in out["control_effects"].items():
        if isinstance(e, dict):
            print(
                f"| {label} | {e['status']} | pitch amp {e['pitch_amplitude_deg_last_half']:.3f}° | "
                f"mean C_L {e['mean_CL_last_half']:.4f} | gain {e['lift_gain_last_half']:+.4f} |"
            )
    sw = out["lco_sweep"]
    print("\n## Limit-cycle pitch amplitude (deg) against U/U_F")
    print("| U/U_F | " + " | ".join(f"{u:g}" for u in sw["U_ratio"]) + " |")
    print("| up | " + " | ".join(f"{a:.3f}" for a in sw["up"]) + " |")
    print("| down | " + " | ".join(f"{a:.3f}" for a in sw["down"]) + " |")
    print("\n## Cost per env step")
    for key, val in out["cost_per_env_step_s"].items():
        print(f"| {key} | {1e3 * val:.2f} ms |")
    print(f"v1/v0 = {out['cost_ratio_v1_over_v0']:.2f}; wall time {out['wall_time_s']:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
