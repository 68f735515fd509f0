"""The defaults of ``AirfoilFlutterForcing-v2``: v1's fluttering typical section and morphing
trailing edge, flown over a flight envelope in turbulence, with a reward that prices the
cycle's fatigue; the measurements that sized them are in docs/v2_design.md
(``scripts/v2_design.py``).
"""

from __future__ import annotations

import math

from ..._checks import real_number
from ..base import interval

__all__ = [
    "AIR_DATA_CENTRE",
    "AIR_DATA_SCALE",
    "DEFAULT_EFFORT_WEIGHT",
    "DEFAULT_ENVELOPE",
    "DEFAULT_FATIGUE_WEIGHT",
    "DEFAULT_SEGMENT_DAMPING",
    "DEFAULT_TURBULENCE",
    "EVALUATION_EPISODES",
    "EVALUATION_SEED",
    "FATIGUE_AMPLITUDE",
    "SCALE_SPEED",
    "SPEED_GRID",
    "SPEED_RANGE",
    "PITCH_LIMIT_ENDS",
    "QUIET_INTENSITY",
    "check_envelope",
    "check_weight",
    "intensity_warning",
]

#: U/U_F drawn uniformly per episode (the flight envelope). The top: the uncontrolled cycle at
#: 1.4 is ±9.9° in still air (±11.4° at 1.5) and stays inside the 15° pitch limit in the default
#: turbulence (docs/v2_design.md).
DEFAULT_ENVELOPE = (1.0, 1.4)
#: Where an envelope or a fixed U_ratio may lie: the speeds whose reference the env holds, which
#: the control study evaluates at (0.9 and 1.5 beyond the default envelope).
SPEED_RANGE = (0.9, 1.5)
#: The grid of flight speeds (U/U_F) whose static equilibria and uncontrolled cycles are computed
#: once per configuration: the starts (the nearest grid speed's cycle) and the equilibrium the
#: observation is taken about (interpolated between them).
SPEED_GRID = tuple(round(0.9 + 0.05 * i, 2) for i in range(13))
#: The section's observation scales (half peak-to-peak plunge and pitch, and their rates at the
#: cycle's frequency) are the uncontrolled cycle's at this U/U_F, the envelope's top: at the
#: nominal cycle's (v1's) a push held at 1.5 leaves the box through the plunge's offset
#: (measured: |obs| 10.1).
SCALE_SPEED = 1.4
#: The air-data channel: (U/U_F - centre)/scale, -1.5 to 1.5 over SPEED_RANGE.
AIR_DATA_CENTRE = 1.2
AIR_DATA_SCALE = 0.2
#: The default turbulence: von Kármán, σ_w/U∞ and L/b (docs/v2_design.md, the intensity sweep).
DEFAULT_TURBULENCE = {"intensity": 0.01, "scale_length": 10.0}
#: Uncontrolled episodes over the default envelope that left the pitch limit, by turbulence intensity
#: (von Kármán, L = 10 b; 50 episodes each, docs/v2_design.md): none up to 0.04. A larger intensity
#: warns with these rates.
PITCH_LIMIT_ENDS = {0.005: (0, 50), 0.01: (0, 50), 0.02: (0, 50), 0.04: (0, 50), 0.06: (8, 50), 0.08: (19, 50)}
#: The intensity above which the env warns (the largest measured with no pitch-limit end).
QUIET_INTENSITY = 0.04
#: The fatigue term's unit: the mean-square pitch deviation of a sinusoidal cycle of this
#: amplitude (rad), A²/2, so that a cycle the size of the uncontrolled one at U/U_F = 1.1 (4.5°)
#: has fatigue 1.
FATIGUE_AMPLITUDE = math.radians(4.5)
#: w_f: a fatigue of 1 (the uncontrolled cycle's size) costs about what the actuator's full push
#: gains in lift at U/U_F = 1.1 (measured: docs/v2_design.md), so that lift and fatigue trade.
DEFAULT_FATIGUE_WEIGHT = 0.17
#: The segment's structural damping per point (v1: 0.5, ζ ≈ 3 %): 5, ζ ≈ 0.36 of its normal mode.
#: Uniformly random actions in ±1 ring v1's lightly damped segment up beyond the transpiration
#: engine's range (measured on this id: 178 of 3,200 env steps ended in "transpiration_range" at 0.5,
#: 5 at 2, none at 5); the flutter speed moves by 0.03 % (U_F/(b ω_α) 6.1691 against v1's 6.171,
#: docs/v2_design.md).
DEFAULT_SEGMENT_DAMPING = 5.0
#: w_e: the optional effort term ⟨(F/F_max)²⟩ (off by default).
DEFAULT_EFFORT_WEIGHT = 0.0

#: The evaluation protocol of the v2 ids (agents.evaluate's defaults on them): episodes on seeds
#: EVALUATION_SEED, +1, ... (disjoint from the tuning seeds 1000-1049 and from training's), the
#: metric the mean reward per step pooled over the envelope, with a Student-t 95 % interval over
#: episodes; policies compared by paired differences on the same seeds.
EVALUATION_SEED = 10_000
EVALUATION_EPISODES = 100


def check_envelope(envelope) -> tuple[float, float]:
    """``envelope`` as (low, high) within :data:`SPEED_RANGE`, low ≤ high, or ValueError naming it."""
    if envelope is None:
        raise ValueError("envelope must be a pair (low, high) of U/U_F, got None")
    why = (
        f"the speeds whose reference the v2 envs hold are U/U_F {SPEED_RANGE[0]} to {SPEED_RANGE[1]}: below, the"
        " section is far from flutter; above, the uncontrolled cycle leaves the attached-flow model"
    )
    lo, hi = interval(
        "envelope", envelope, lambda name, v: real_number(name, v, low=SPEED_RANGE[0], high=SPEED_RANGE[1], why=why)
    )
    return float(lo), float(hi)


def intensity_warning(
    intensity: float,
    ends: dict = PITCH_LIMIT_ENDS,
    quiet: float = QUIET_INTENSITY,
    page: str = "docs/v2_design.md",
    what: str = "left the pitch limit",
    reason: str = "pitch_limit",
) -> str | None:
    """The warning for a turbulence intensity above ``quiet``, with the measured rates ``ends``
    (intensity: (episodes that ``what``, episodes); by default the forcing id's pitch-limit ends)."""
    if intensity <= quiet:
        return None
    rates = ", ".join(f"{n} of {m} at {s:g}" for s, (n, m) in ends.items() if s > quiet)
    above = (
        f" and in {rates} (von Kármán, {page}); many episodes will end on {reason}"
        if rates
        else f" (von Kármán, {page}); larger intensities were not measured: episodes may end on {reason}"
    )
    return (
        f"gust_options intensity = {intensity:g} is above {quiet:g}: measured over the default envelope,"
        f" the uncontrolled section {what} in none of 50 episodes up to {quiet:g}" + above
    )


def check_weight(name: str, value) -> float:
    """A reward weight: a finite number ≥ 0 (at most 1e3), or ValueError naming it."""
    return real_number(name, value, low=0.0, high=1e3, why="a reward weight: finite and >= 0")


def episode_start(env, options):
    """The envelope's draw at reset, shared by the v2 envs: the speed (``options["U_ratio"]``, else
    the env's ``fixed_U_ratio``, else uniform over its ``envelope``), set as the env's flight, and
    the grid speed's reference nearest it; with a start state of its cycle (a snapshot, its pitch
    history kept as ``env._start_history``) where the grid speed keeps a cycle, else None (the
    caller kicks the equilibrium)."""
    opts = {} if options is None else dict(options)
    unknown = sorted(set(opts) - {"U_ratio"})
    if unknown:
        raise ValueError(f"reset options {unknown} are not known; known: ['U_ratio']")
    if "U_ratio" in opts:
        u = real_number("options['U_ratio']", opts["U_ratio"], low=SPEED_RANGE[0], high=SPEED_RANGE[1])
    elif env.fixed_U_ratio is not None:
        u = env.fixed_U_ratio
    else:
        u = float(env.np_random.uniform(*env.envelope))
    env._set_flight(u)
    sp = env.envelope_ref.nearest(u)
    if sp.cycle:
        j = int(env.np_random.integers(len(sp.snapshots)))
        env._start_history = sp.histories[j]
        return sp, sp.snapshots[j]
    return sp, None
