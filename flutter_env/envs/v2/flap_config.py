"""The configuration of ``AirfoilFlutter-v2``: v1's typical section (Lee, Price & Wong, the
hardening pitch spring β_α = 40, α0 = 3°) with a hinged trailing-edge flap of 25 % chord on a
hinge spring, its hinge damper the semi-active actuator, on the compiled flap path
(:mod:`flutter_env.models.unsteady.flap_fast`); the defaults, :func:`flap_model` and
:func:`measure_flap_flutter_speed`. docs/flap_design/flap_design.md is the design study that
chose the flap (ω_β/ω_α = 0.4, c_max = half the hinge's critical damping); docs/v2_design.md
has the task's measured numbers (``scripts/v2_design.py``).

The section is NACA 0002 (not v1's 0012): the compiled path is the transpiration form of the
flap, which turns its panels' normals on the fixed contour, and on a thin section that form
gives the coupled flutter speed within 2.1 % of the moving contour's (the design study; the
turned normal alone misses a share of the hinge moment proportional to the thickness).
"""

from __future__ import annotations

import numpy as np

from ..._checks import real_number
from ...errors import SimulationError
from ...geometry import thin_section
from ...models.unsteady.flap_fast import FlapRun
from ...models.unsteady.flap_model import FlapSectionModel
from ...signals import matrix_pencil
from ...structure.flap import FlapParameters, FlapSection
from ...structure.section import SectionParameters
from ..v1.config import DEFAULT_ALPHA0, DEFAULT_BETA

__all__ = [
    "DEFAULT_C_MAX_FRACTION",
    "FLAP",
    "FLAP_QUIET_INTENSITY",
    "FLAP_TURBULENCE",
    "FLAP_TURBULENCE_ENDS",
    "FLAP_FLUTTER_SPEED",
    "flap_model",
    "flap_system",
    "measure_flap_flutter_speed",
]

#: The flap: hinge at c = 0.5 (25 % chord), mass-balanced, r_β² = 0.005, ω_β/ω_α = 0.4, 2 % structural
#: damping at the hinge (docs/flap_design/flap_design.md).
FLAP = FlapParameters(c=0.5, x_beta=0.0, r_beta2=0.005, omega_ratio=0.4, zeta_beta=0.02)
#: The hinge damper's largest setting as a fraction of the flap's critical damping 2 I_β ω_β: 0.45,
#: below the design study's 0.5, so that a damper that follows the motion has room over the
#: best constant (docs/v2_design.md measures both: at 0.5 the held maximum leaves the least room).
DEFAULT_C_MAX_FRACTION = 0.45
THICKNESS = 2  # NACA 0002
N_PANELS = 80
DT = 0.1  # U∞Δt/b
WAKE = {"wake_slots": 200, "far_wake": "exponential"}  # 20 b of explicit wake, then the far wake's filter
#: The damping id's default turbulence (von Kármán, L = 10 b): twice the forcing id's intensity. At
#: the forcing id's 0.01 the flap section's p90 pitch amplitude at U/U_F = 1.1 rose by 7 % over
#: still air, short of the v2 issue's 10 % (its faster cycle, ω_F b/U∞ ≈ 0.38 against 0.11, sits
#: where the von Kármán spectrum of L = 10 b has less power); at 0.02, by 13 % (docs/v2_flap_design.md).
FLAP_TURBULENCE = {"intensity": 0.02, "scale_length": 10.0}
#: Uncontrolled episodes over the default envelope that ended, by intensity (50 each, seeds 0-49,
#: docs/v2_flap_design.md): none up to 0.02; above it on the observation box (the gust shakes the
#: flap's rate past it), none on the pitch limit. Above the quiet intensity the env warns with them.
FLAP_TURBULENCE_ENDS = {0.005: (0, 50), 0.01: (0, 50), 0.02: (0, 50), 0.04: (3, 50), 0.06: (21, 50), 0.08: (38, 50)}
FLAP_QUIET_INTENSITY = 0.02
#: Control interval in substeps: 0.5 time units, about 36 control steps per flutter period at 1.1 U_F.
DEFAULT_SUBSTEPS = 5
#: U_F/(b ω_α) of this configuration (the flap on its structural damping, no hinge damper): the
#: zero of the flutter mode's growth rate measured by :func:`measure_flap_flutter_speed`
#: (scripts/v2_design.py; tests/test_flap_env.py re-measures it, slow). Theodorsen's thin plate
#: gives 2.733, Jones's 2.729 (docs/flap_design/flap_design.md).
FLAP_FLUTTER_SPEED = 2.6775


def flap_system(beta_alpha: float = DEFAULT_BETA, alpha0: float = DEFAULT_ALPHA0, flap: FlapParameters = FLAP):
    """The section with its flap (no added hinge damping: the damper is the action)."""
    section = SectionParameters.lee_price_wong(beta_alpha=beta_alpha, alpha0=alpha0)
    return FlapSection(section, flap)


def flap_model(U_star: float, system: FlapSection | None = None, gust=None) -> FlapSectionModel:
    """The dense model of the configuration at U/(b ω_α) = ``U_star`` (the transpiration form,
    the compiled path's reference), at rest at the pitch spring's zero."""
    system = flap_system() if system is None else system
    return FlapSectionModel(
        system,
        U_star,
        thin_section(THICKNESS, N_PANELS),
        dt=DT,
        flow_options=dict(WAKE),
        fidelity="transpiration",
        gust=gust,
    )


def static_state(run: FlapRun, e: int, transient: float = 400.0) -> None:
    """Settle environment e of ``run`` on its static equilibrium: the section's damping raised to
    critical in every coordinate (the springs and the flow unchanged, so the fixed point is the
    same) and the motion run out for ``transient`` time units; the damping is then restored."""
    keep = run.sec_par[e].copy()
    M = run.geo.M
    K = np.diag(keep[:3])
    run.sec_par[e, 3:] = (2.0 * np.sqrt(np.diag(K) * np.diag(M)) * np.eye(3)).ravel()
    active = np.zeros(run.N, dtype=bool)
    active[e] = True
    run.run(int(round(transient / run.geo.dt)), active)
    run.sec_par[e] = keep
    if run.status[e] != 0:
        raise SimulationError(f"the static equilibrium's run stopped with status {int(run.status[e])}")
    run.qd[e] = 0.0


def measure_flap_flutter_speed(
    U_stars=(2.55, 2.6, 2.65, 2.7, 2.75, 2.8), kick: float = 0.005, duration: float = 600.0, flap: FlapParameters = FLAP
) -> tuple[float, list]:
    """U_F/(b ω_α) of the configuration: the growth rate of the flutter mode at each U* of
    ``U_stars`` (one compiled run, every speed an environment; from the static equilibrium with
    the pitch raised by ``kick`` rad; β_α = 0, so the motion is linear), fitted by the matrix
    pencil on α, h and β over the run less its first 100 time units; the zero by linear
    interpolation between the bracketing speeds; ``flap`` another flap's. Returns (U_F*, [(U*,
    rate, ω) ...]), rates and ω per time unit."""
    speeds = [real_number("U_star", u, positive=True) for u in U_stars]
    model = flap_model(speeds[0], flap_system(beta_alpha=0.0, flap=flap))
    model.reset(q=(0.0, model.system.section.alpha0, 0.0))
    run = FlapRun(model, len(speeds))
    for e, u in enumerate(speeds):
        run.load(e, model)
        run.set_speed(e, u)
        static_state(run, e)
    eq = run.q.copy()
    run.q[:, 1] += kick
    n = int(round(duration / DT))
    every = 10
    rows = np.zeros((len(speeds), n // every, 3))
    chunk = 500
    done = 0
    while done < n:
        m = min(chunk, n - done)
        run.run(m, np.ones(len(speeds), dtype=bool))
        if np.any(run.status != 0):
            raise SimulationError(f"the flutter-speed runs stopped: status {run.status.tolist()}")
        for j in range(m):
            if (done + j + 1) % every == 0 and (done + j + 1) // every - 1 < rows.shape[1]:
                rows[:, (done + j + 1) // every - 1] = run.rec_q[:, j] - eq
        done += m
    skip = int(100.0 / (every * DT))
    out = []
    for e, u in enumerate(speeds):
        y = rows[e, skip:].T
        y = y / np.abs(y).max(axis=1, keepdims=True)
        poles, _, _ = matrix_pencil(y, every * DT, order=6)
        osc = poles[(poles.imag > 0.05) & (poles.imag < 1.0)]
        p = osc[np.argmax(osc.real)]
        out.append((u, float(p.real), float(p.imag)))
    r = np.array([x[1] for x in out])
    s = np.array(speeds)
    cross = np.flatnonzero((r[:-1] < 0) & (r[1:] >= 0))
    if cross.size == 0:
        raise ValueError(f"no zero crossing of the growth rate in U* = {speeds}: rates {r.tolist()}")
    i = int(cross[0])
    return float(s[i] - r[i] * (s[i + 1] - s[i]) / (r[i + 1] - r[i])), out


def hinge_critical_damping(system: FlapSection, b: float, rho: float, U_inf: float, U_star: float) -> float:
    """The flap's critical damping 2 I_β ω_β at U/(b ω_α) = ``U_star`` in the model's units."""
    omega_alpha = U_inf / (b * U_star)
    m = system.section.mass(b, rho)
    return m * b * b * omega_alpha * system.critical_hinge_damping()
