#!/usr/bin/env python
"""The transpiration engine's error against the exact (moved-panel) engine on the v1 section.

    python scripts/transpiration_error.py            # about 3 minutes on 2 cores
    python scripts/transpiration_error.py --replot   # the page again from docs/transpiration.json

Writes docs/transpiration.md and docs/transpiration.json. Rows, each at F_max/4, F_max/2 and
F_max (F_max = 0.25 per point, the v1 default):

1. static authority: ΔC_L and ΔC_M of a held push (every point, -y of the body frame) on the
   v1 airfoil held at α0 = 3° (``structure="segment"``, the segment damped at c = 10 so that
   it settles), each engine against its own unpushed state;
2. harmonic authority: the first harmonic of C_L and C_M under F sin(ω_F t), ω_F the
   uncontrolled cycle's frequency, fitted over 4 periods after 2;
3. the uncontrolled limit cycle of AirfoilFlutterForcing-v1 (its reference cycle: pitch
   amplitude, frequency, mean lift);
4. 400-step episodes of AirfoilFlutterForcing-v1 (seeds 0-2, one batched vector env per
   engine) under the shipped PPO agent and under the best constant (a full push): the mean
   lift gain;
5. the static authority at F_max/16 on NACA 0004 and 0012, with the segment's patch refined
   (``half_width`` 3, 6, 12) and with the turned normals alone (the ablation): the reason;
6. the range: episode ends of 64 batched forcing-id envs over 100 steps of uniformly random
   actions in ±1 and in ±0.5 (seed 0), on each engine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, ROOT)

DOCS = os.path.join(ROOT, "docs")
OUT_JSON = os.path.join(DOCS, "transpiration.json")
OUT_MD = os.path.join(DOCS, "transpiration.md")
F_MAX = 0.25
FORCES = (F_MAX / 4, F_MAX / 2, F_MAX)
SEEDS = (0, 1, 2)
FIDELITIES = ("exact", "transpiration")


def _fixed_config(fidelity, naca="0012", half_width=3):
    from flutter_env.envs.v1.config import DEFAULT_ALPHA0, v1_config
    from flutter_env.structure import TrailingEdgeSegment, segment_airfoil

    seg = TrailingEdgeSegment(half_width=half_width)
    base = v1_config(segment=seg)
    af, moving = segment_airfoil(naca, chord=2.0, n_panels=120, segment=seg)
    return base.replace(
        airfoil=af,
        moving_nodes=moving,
        structure="segment",
        section=None,
        U_star=None,
        alpha=DEFAULT_ALPHA0,
        fidelity=fidelity,
    )


def static_authority(fidelity, F, naca="0012", steps=800, form="first_order", half_width=3):
    from flutter_env.models import FlutterModel

    out = []
    for f in (0.0, F):
        m = FlutterModel(_fixed_config(fidelity, naca, half_width))
        m.transpiration_form = form
        force, damping = np.full(m.k, -1j * f), np.full(m.k, 10.0)
        r = m.advance(steps - 50, force=force, damping=damping)
        lifts, moments = [], []
        for _ in range(50):  # the last 50 steps' mean of both
            r = m.advance(1, force=force, damping=damping)
            if r.status != "ok":
                raise RuntimeError(f"static run {fidelity} F = {f}: {r.message}")
            lifts.append(m.state.lift)
            moments.append(m.state.moment)
        out.append((np.mean(lifts), np.mean(moments)))
    return out[1][0] - out[0][0], 0.5 * (out[1][1] - out[0][1])  # C_L = L, C_M = M / (q∞ c²) = M / 2


def harmonic_authority(fidelity, F, omega, periods=(2, 4)):
    from flutter_env.models import FlutterModel

    m = FlutterModel(_fixed_config(fidelity))
    dt = m.config.dt
    n_tr = int(round(periods[0] * 2 * math.pi / omega / dt))
    n_fit = int(round(periods[1] * 2 * math.pi / omega / dt))
    lift, mom, t = [], [], []
    c = np.full(m.k, 0.5)  # the v1 segment's structural damping
    for i in range(n_tr + n_fit):
        ti = (i + 0.5) * dt
        r = m.advance(1, force=np.full(m.k, -1j * F * math.sin(omega * ti)), damping=c)
        if r.status != "ok":
            raise RuntimeError(f"harmonic run {fidelity} F = {F}: {r.message}")
        if i >= n_tr:
            lift.append(r.lift[-1])
            mom.append(0.5 * m.state.moment)
            t.append(m.state.t)
    t = np.array(t)
    X = np.column_stack([np.ones_like(t), np.cos(omega * t), np.sin(omega * t)])
    out = []
    for y in (np.array(lift), np.array(mom)):
        a, b, s = np.linalg.lstsq(X, y, rcond=None)[0]
        out.append(complex(s, b))  # the phasor against the force's sin(ω t)
    return out


def cycle(fidelity):
    from flutter_env.envs.v1.config import DEFAULT_SEGMENT_DAMPING, DEFAULT_SUBSTEPS, v1_config
    from flutter_env.envs.v1.reference import reference_cycle

    ref = reference_cycle(v1_config(fidelity=fidelity), DEFAULT_SEGMENT_DAMPING, DEFAULT_SUBSTEPS)
    return {
        "pitch_amplitude_deg": math.degrees(float(ref.amplitude_q[1])),
        "frequency": float(ref.frequency),
        "mean_lift": float(ref.mean_lift),
        "lift_eq": float(ref.lift_eq),
    }


def episodes(fidelity, F, policy):
    from agents.evaluate import run_episodes_batched

    recs = run_episodes_batched("AirfoilFlutterForcing-v1", policy, SEEDS, {"F_max": F, "fidelity": fidelity})
    return {
        "gains": [r["mean_lift_gain"] for r in recs],
        "mean_gain": float(np.mean([r["mean_lift_gain"] for r in recs])),
        "terminations": [r["termination_reason"] for r in recs if r["terminated"]],
    }


def random_ends(fidelity, scale, N=64, steps=100):
    import collections

    import gymnasium as gym

    v = gym.make_vec("AirfoilFlutterForcing-v1", num_envs=N, vectorization_mode="vector_entry_point", fidelity=fidelity)
    v.reset(seed=0)
    rng = np.random.default_rng(0)
    ends = collections.Counter()
    for _ in range(steps):
        _, _, term, _, info = v.step((scale * rng.uniform(-1, 1, (N, 1))).astype(np.float32))
        for j in np.flatnonzero(term):
            ends[str(info["termination_reason"][j])] += 1
    v.close()
    return {"env_steps": N * steps, "ends": dict(ends)}


def measure() -> dict:
    t0 = time.perf_counter()
    res = {"forces": list(FORCES), "seeds": list(SEEDS)}
    res["cycle"] = {f: cycle(f) for f in FIDELITIES}
    print(f"cycles done ({time.perf_counter() - t0:.0f} s)", flush=True)
    omega = res["cycle"]["exact"]["frequency"]
    res["omega"] = omega
    res["static"], res["harmonic"], res["episodes"] = [], [], []
    for F in FORCES:
        row = {"F": F}
        for fid in FIDELITIES:
            row[fid] = static_authority(fid, F)
        res["static"].append(row)
        hrow = {"F": F}
        for fid in FIDELITIES:
            L, M = harmonic_authority(fid, F, omega)
            hrow[fid] = {"CL": [L.real, L.imag], "CM": [M.real, M.imag]}
        res["harmonic"].append(hrow)
        for policy in ("ppo:agents/pretrained/AirfoilFlutterForcing-v1", "constant:1"):
            erow = {"F": F, "policy": policy}
            for fid in FIDELITIES:
                erow[fid] = episodes(fid, F, policy)
            res["episodes"].append(erow)
        print(f"F = {F:g} done ({time.perf_counter() - t0:.0f} s)", flush=True)
    res["thickness"] = []
    for naca in ("0004", "0012"):
        for hw in (3, 6, 12) if naca == "0012" else (3,):
            row = {"naca": naca, "half_width": hw}
            row["exact"] = static_authority("exact", F_MAX / 16, naca, half_width=hw)[0]
            row["transpiration"] = static_authority("transpiration", F_MAX / 16, naca, half_width=hw)[0]
            row["turned_normal"] = static_authority(
                "transpiration", F_MAX / 16, naca, form="turned_normal", half_width=hw
            )[0]
            res["thickness"].append(row)
    res["static_turned_normal"] = [static_authority("transpiration", F, form="turned_normal") for F in FORCES]
    res["random_ends"] = [{"scale": a, **{fid: random_ends(fid, a) for fid in FIDELITIES}} for a in (1.0, 0.5)]
    res["seconds"] = time.perf_counter() - t0
    return res


def _ends(ends: dict) -> str:
    return ", ".join(f"{n} {k}" for k, n in sorted(ends.items())) or "none"


def _pct(a, b):
    return 100.0 * (a / b - 1.0)


def write_page(res: dict) -> str:
    F = res["forces"]
    lines = [
        "# The transpiration engine against the exact engine",
        "",
        "Written by `python scripts/transpiration_error.py` (numbers in docs/transpiration.json;"
        f' {res["seconds"]:.0f} s on 2 cores). `fidelity="transpiration"`'
        " (:mod:`flutter_env.models.unsteady.transpiration`) keeps the undeformed contour and puts"
        " the segment's deformation into the wall condition (the moved panels' turned normals, the"
        " wall's velocity and the first-order transpiration velocity) and the pressure (the turned"
        ' normals); `"exact"` moves the panels.'
        " Sections 1-4 and 6 are the v1 configuration (NACA 0012, the segment over x/c = 0.85-1 of"
        " both surfaces); section 5 varies the section and the segment's patch. F is the force per"
        " point, F_max = 0.25 the v1 default.",
        "",
        "Targets (the fixed-geometry issue): authority within 1 % at F_max/4 and 3 % at F_max; the"
        " uncontrolled cycle within 1 %; episode gains within 3 % or 0.003.",
        "",
        "## 1. Static authority (airfoil held at 3°, a held push)",
        "",
        "The last column: the turned normals alone (no transpiration velocity; the ablation).",
        "",
        "| F | ΔC_L exact | ΔC_L transp. | error | ΔC_M exact | ΔC_M transp. | error | ΔC_L turned normal |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r, tn in zip(res["static"], res["static_turned_normal"], strict=True):
        (le, me), (lt, mt) = r["exact"], r["transpiration"]
        cells = [f"{le:.5f}", f"{lt:.5f}", f"{_pct(lt, le):+.1f} %", f"{me:.5f}", f"{mt:.5f}", f"{_pct(mt, me):+.1f} %"]
        cells.append(f"{tn[0]:.5f} ({_pct(tn[0], le):+.1f} %)")
        lines.append(f"| {r['F']:g} | " + " | ".join(cells) + " |")
    lines += [
        "",
        f"## 2. Harmonic authority at the flutter frequency (ω_F = {res['omega']:.4f})",
        "",
        "The first harmonic of C_L and C_M under the force F sin(ω_F t) per point: its amplitude"
        " and phase (deg, against the force); the error is |H_t - H_e|/|H_e|.",
        "",
        "| F | C_L exact | C_L transp. | error | C_M exact | C_M transp. | error |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in res["harmonic"]:
        cells = []
        for key in ("CL", "CM"):
            he = complex(*r["exact"][key])
            ht = complex(*r["transpiration"][key])
            cells += [
                f"{abs(he):.5f} ∠{math.degrees(np.angle(he)):.1f}°",
                f"{abs(ht):.5f} ∠{math.degrees(np.angle(ht)):.1f}°",
                f"{100 * abs(ht - he) / abs(he):.1f} %",
            ]
        lines.append(f"| {r['F']:g} | " + " | ".join(cells) + " |")
    ce, ct = res["cycle"]["exact"], res["cycle"]["transpiration"]
    lines += [
        "",
        "## 3. The uncontrolled limit cycle (AirfoilFlutterForcing-v1 at U/U_F = 1.1)",
        "",
        "| | exact | transpiration | error |",
        "|---|---|---|---|",
        *[
            f"| {label} | {ce[key]:.5f} | {ct[key]:.5f} | {_pct(ct[key], ce[key]):+.2f} % |"
            for label, key in (
                ("pitch amplitude (deg)", "pitch_amplitude_deg"),
                ("frequency", "frequency"),
                ("mean lift", "mean_lift"),
                ("static lift L0", "lift_eq"),
            )
        ],
        "",
        "## 4. Episodes on AirfoilFlutterForcing-v1 (400 steps, seeds " + ", ".join(str(s) for s in res["seeds"]) + ")",
        "",
        "Mean lift gain per episode, averaged over the seeds; the PPO agent is the shipped one"
        " (trained at F_max = 0.25 on the exact engine), at other F_max its actions scale with it.",
        "",
        "| F_max | policy | exact | transpiration | error | terminations (transp.) |",
        "|---|---|---|---|---|---|",
    ]
    for r in res["episodes"]:
        ge, gt = r["exact"]["mean_gain"], r["transpiration"]["mean_gain"]
        pol = "PPO (shipped)" if r["policy"].startswith("ppo") else r["policy"]
        term = ", ".join(r["transpiration"]["terminations"]) or "none"
        lines.append(
            f"| {r['F']:g} | {pol} | {ge:+.5f} | {gt:+.5f} | {gt - ge:+.5f} ({_pct(gt, ge):+.1f} %) | {term} |"
        )
    lines += [
        "",
        "## 5. Why: a thick section, and three panels per side of the segment",
        "",
        f"Static authority at F = {F[-1] / 16:g} (a deflection of about 0.002 b); `half_width` is the"
        " number of panels per side of each point's hat (the v1 segment has 3; refining it refines"
        " the patch the segment spans):",
        "",
        "| section | half_width | ΔC_L exact | first order | error | turned normal | error |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in res["thickness"]:
        lines.append(
            f"| NACA {r['naca']} | {r['half_width']} | {r['exact']:.5f} | {r['transpiration']:.5f} |"
            f" {_pct(r['transpiration'], r['exact']):+.1f} % | {r['turned_normal']:.5f} |"
            f" {_pct(r['turned_normal'], r['exact']):+.1f} % |"
        )
    errs_L = [abs(_pct(r["transpiration"][0], r["exact"][0])) for r in res["static"]]
    errs_M = [abs(_pct(r["transpiration"][1], r["exact"][1])) for r in res["static"]]
    n_ok = 0
    for r in res["episodes"]:
        ge, gt = r["exact"]["mean_gain"], r["transpiration"]["mean_gain"]
        n_ok += abs(gt - ge) <= max(0.003, 0.03 * abs(ge))
    lines += [
        "",
        "Turning the normals alone leaves the wall condition meeting the onset flow's tangential"
        " velocity (U∞ and the rigid motion), where the displaced wall meets the fluid's own surface"
        " speed U_t, and leaves out the displaced wall's sampling of the flow's gradient. On a thin"
        " section the two coincide (thin-airfoil theory); on NACA 0012 near its trailing edge U_t is"
        " about 15 % below U∞, and that is the turned normals' error: independent of the force and"
        " of the panels, proportional to the thickness (three times NACA 0004's, as the flap's was:"
        " docs/flap_design/fidelity.md). The engine's condition is the first-order transpiration"
        " velocity d(U_t δn)/ds (U_t the undeformed body's surface speed in the step's flow, δn the"
        " nodes' normal displacement, differenced node to node): derived, not fitted. What is left"
        " is its discretisation on the segment's coarse patch: it shrinks to 0.6 of itself each"
        " time the patch's panels are halved (the half_width rows) while the exact engine moves"
        " by 0.6 %, and it grows with the"
        " force (rows 1-2: the patch's panels turn by up to 0.35 rad at F_max, past where the"
        " first order holds on a panel this long).",
        "",
        "## 6. The range under random actions",
        "",
        "Episode ends of 64 batched envs of the forcing id over 100 steps of uniformly random"
        " actions (F_max = 0.25; seed 0): the segment's resonance, driven by actions that jump"
        " every control step, turns its panels beyond the transpiration engine's 0.5 rad.",
        "",
        "| actions | env steps | exact | transpiration |",
        "|---|---|---|---|",
        *[
            f"| ±{r['scale']:g} | {r['exact']['env_steps']} | {_ends(r['exact']['ends'])} |"
            f" {_ends(r['transpiration']['ends'])} |"
            for r in res.get("random_ends", [])
        ],
        "",
        "**Verdict.** The transpiration engine is the first-order model it is meant to be (its"
        " compiled kernel equals its dense step to rounding; tests/test_transpiration.py), and it"
        " holds the uncontrolled cycle within the 1 % target; on the v1 segment (three panels per"
        f" side on a 12 % section) its actuator authority is {min(errs_L):.1f}-{max(errs_L):.1f} % high in"
        f" lift ({min(errs_M):.1f}-{max(errs_M):.1f} % in moment), which misses"
        " the 1 % / 3 % targets; the episode gains are within the 3 % / 0.003 target in"
        f" {n_ok} of {len(res['episodes'])} rows (section 4). The v1 ids keep the exact engine as their"
        " default. What would meet the targets: a finer segment patch (half_width 12: 2 % at"
        " small force, a contour of 138 panels instead of 102: the fixed n² product grows by"
        " (139/103)² = 1.8, the per-panel arithmetic by 1.35; not measured),"
        " or the exact discrete system linearised about the undeformed contour (the first-order"
        " change of the moved rows and columns of the panel matrix and of the node potentials per"
        " unit displacement of each point: four real degrees of freedom for the v1 segment), or"
        " the exact engine itself.",
        "",
    ]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--replot", action="store_true", help="write the page from docs/transpiration.json")
    args = ap.parse_args(argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    if args.replot:
        with open(OUT_JSON) as f:
            res = json.load(f)
    else:
        res = measure()
        with open(OUT_JSON, "w") as f:
            json.dump(res, f, indent=1)
    with open(OUT_MD, "w") as f:
        f.write(write_page(res))
    print(f"wrote {os.path.relpath(OUT_MD, ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
