"""Property-based tests (hypothesis) over configurations, actions and contours:
any input is either refused with a ValueError or TypeError that names it, or
gives finite observations, rewards and infos (or, for a contour, a finite
flow solution of a simple closed curve).

The example counts keep the whole file to about a minute; ``derandomize``
makes every run draw the same examples (a failure in CI is reproducible).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from flutter_env import Airfoil, GeometryError
from flutter_env.aero import solve
from flutter_env.envs import AirfoilFlutterEnv
from flutter_env.errors import SimulationError
from flutter_env.geometry import validate_nodes
from flutter_env.models import FlutterConfig, FlutterModel

SETTINGS = dict(deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])

# numbers of every kind: ordinary, extreme, non-finite, and things that are not numbers
weird_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-1e4, max_value=1e4),
    st.sampled_from([0.0, -0.0, 1e-300, 1e300, -1.0, 5e-324, 1e-7, 2e3]),
    st.integers(min_value=-(10**12), max_value=10**12),
    st.booleans(),
    st.complex_numbers(max_magnitude=10),
    st.text(max_size=3),
    st.none(),
    st.tuples(st.floats(min_value=-2, max_value=2), st.floats(min_value=-2, max_value=2)),
)


def near(default: float, rel: float = 3.0):
    """Values around a default, to reach the accepted ranges as well."""
    return st.floats(min_value=default / rel, max_value=default * rel)


ENV_ARGUMENTS = {
    "U_inf": near(1.0),
    "E": near(1.0),
    "mass": near(1.0),
    "rho": near(1.0),
    "dt": st.floats(min_value=1e-4, max_value=0.05),
    "substeps": st.integers(min_value=-2, max_value=3),
    "c_max": st.floats(min_value=0.0, max_value=400.0),
    "F_max": st.one_of(st.none(), st.floats(min_value=1e-6, max_value=20.0)),
    "control_cost_weight": st.one_of(st.none(), st.floats(min_value=0.0, max_value=2e3)),
    "perturbation_range": st.tuples(st.floats(0.0, 1.0), st.floats(0.0, 1.0)),
    "U_inf_range": st.one_of(st.none(), st.tuples(near(1.0, 1.5), near(1.0, 1.5))),
    "E_range": st.one_of(st.none(), st.tuples(near(1.0, 1.5), near(1.0, 1.5))),
    "observation_noise": st.floats(min_value=0.0, max_value=20.0),
    "observation_limit": st.floats(min_value=0.5, max_value=1e7),
    "termination_penalty": st.floats(min_value=-1.0, max_value=1e7),
    "max_displacement": st.one_of(st.none(), st.floats(min_value=1e-7, max_value=3.0)),
    "include_lift_gain": st.booleans(),
    "tangential": st.booleans(),
}


@st.composite
def env_arguments(draw):
    """A few arguments, each either from its own neighbourhood or anything at all."""
    keys = draw(st.lists(st.sampled_from(sorted(ENV_ARGUMENTS)), min_size=1, max_size=4, unique=True))
    out = {}
    for k in keys:
        out[k] = draw(st.one_of(ENV_ARGUMENTS[k], weird_numbers) if draw(st.booleans()) else ENV_ARGUMENTS[k])
    if out.get("tangential") is True:
        out["control"] = "forcing"
    out.setdefault("substeps", 2)
    return out


def assert_finite_info(info: dict):
    for key, value in info.items():
        if isinstance(value, str):
            continue
        arr = np.asarray(value)
        assert arr.dtype.kind in "biufc", key
        assert np.all(np.isfinite(arr)), f"info[{key!r}] = {value!r}"


def assert_names_an_argument(exc: Exception, names):
    msg = str(exc)
    assert any(n in msg for n in names), f"the error names none of {sorted(names)}: {msg}"


@settings(max_examples=60, **SETTINGS)
@given(kwargs=env_arguments(), seed=st.integers(0, 2**31 - 1))
def test_any_env_arguments_are_refused_by_name_or_give_finite_episodes(kwargs, seed):
    try:
        env = AirfoilFlutterEnv(**kwargs)
    except (ValueError, TypeError) as exc:
        assert_names_an_argument(exc, kwargs)
        return
    obs, info = env.reset(seed=seed)
    assert env.observation_space.contains(obs) and np.all(np.isfinite(obs))
    assert_finite_info(info)
    rng = np.random.default_rng(seed)
    for _ in range(3):
        action = rng.uniform(-1, 1, size=env.action_space.shape).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(action)
        assert np.all(np.isfinite(obs)) and env.observation_space.contains(obs)
        assert math.isfinite(reward)
        assert_finite_info(info)
        if terminated:
            assert info["termination_reason"] and info["termination_message"]
            break


actions = st.one_of(
    st.lists(weird_numbers, min_size=0, max_size=3),
    weird_numbers,
    st.lists(st.floats(min_value=-1.0, max_value=1.0, width=32), min_size=1, max_size=1),
    st.builds(lambda v: np.array([v], dtype=np.float32), st.floats(min_value=-1.5, max_value=1.5, width=32)),
    st.builds(lambda v: np.array([v]), st.complex_numbers(max_magnitude=1)),
    st.builds(lambda v: np.array([v], dtype=bool), st.booleans()),
    st.builds(lambda v: np.array([[v]]), st.floats(-1, 1)),
)


@pytest.fixture(scope="module", params=["damping", "forcing"])
def small_env(request):
    env = AirfoilFlutterEnv(control=request.param, substeps=1)
    env.reset(seed=0)
    return env


@settings(max_examples=120, **SETTINGS)
@given(action=actions)
def test_any_action_is_refused_by_name_or_gives_a_finite_step(small_env, action):
    env = small_env
    try:
        obs, reward, terminated, truncated, info = env.step(action)
    except ValueError as exc:
        assert "action" in str(exc)
        return
    # accepted: it must have been a real array of the action's shape inside [-1, 1]
    a = np.asarray(action)
    assert a.dtype.kind in "iuf" and a.shape == env.action_space.shape and np.all(np.abs(a) <= 1)
    assert np.all(np.isfinite(obs)) and math.isfinite(reward)
    assert_finite_info(info)
    if terminated:
        env.reset(seed=1)


CONFIG_FIELDS = {
    "U_inf": near(1.0),
    "E": near(1.0),
    "mass": near(1.0),
    "rho": near(1.0),
    "p_inf": st.floats(min_value=-2e3, max_value=2e3),
    "alpha": st.floats(min_value=-2.0, max_value=2.0),
    "dt": st.floats(min_value=1e-7, max_value=0.3),
    "half_width": st.integers(min_value=0, max_value=3),
    "dphi_sign": st.sampled_from([1, -1, 0, 2]),
    "moving_knots": st.one_of(st.tuples(st.integers(0, 9)), st.tuples(st.integers(1, 7), st.integers(1, 7))),
    "max_displacement": st.one_of(st.none(), st.floats(min_value=1e-7, max_value=3.0)),
}


@st.composite
def config_fields(draw):
    keys = draw(st.lists(st.sampled_from(sorted(CONFIG_FIELDS)), min_size=1, max_size=4, unique=True))
    return {
        k: draw(st.one_of(CONFIG_FIELDS[k], weird_numbers) if draw(st.booleans()) else CONFIG_FIELDS[k]) for k in keys
    }


@settings(max_examples=60, **SETTINGS)
@given(fields=config_fields())
def test_any_config_is_refused_by_name_or_simulates_finitely(fields):
    try:
        cfg = FlutterConfig(**fields)
    except (ValueError, TypeError) as exc:
        # moving_knots/half_width problems name the knot or the rods
        assert_names_an_argument(exc, [*fields, "moving knot", "rods", "moving points"])
        return
    model = FlutterModel(cfg)
    n = 5
    traj = model.simulate(n * cfg.dt, on_failure="truncate")
    for name in ("t", "xi", "v", "phi", "dphi_dt", "lift"):
        assert np.all(np.isfinite(getattr(traj, name))), name
    if traj.status != "ok":
        assert traj.message  # the model says why it stopped


def brute_force_simple(z: np.ndarray, tol: float) -> bool:
    """An independent check that a closed polygon is simple: every pair of
    non-adjacent panels (all n² of them, no pruning) is farther apart than tol
    and does not cross."""
    p, q = z[:-1], z[1:]
    n = p.size

    def seg_dist(a, b, c, d):
        def pt(x, u, v):
            w = v - u
            t = min(max(((x - u) * np.conj(w)).real / abs(w) ** 2, 0.0), 1.0)
            return abs(x - (u + t * w))

        return min(pt(a, c, d), pt(b, c, d), pt(c, a, b), pt(d, a, b))

    def cross(u, v):
        return u.real * v.imag - u.imag * v.real

    for i in range(n):
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            a, b, c, d = p[i], q[i], p[j], q[j]
            if cross(b - a, c - a) * cross(b - a, d - a) < 0 and cross(d - c, a - c) * cross(d - c, b - c) < 0:
                return False
            if seg_dist(a, b, c, d) <= tol:
                return False
    return True


@st.composite
def contours(draw):
    """Polygons around a coarse airfoil: nodes moved at random, some onto other
    nodes or panels (touching), some collinear, and random star polygons."""
    kind = draw(st.sampled_from(["perturbed", "touching", "star", "line"]))
    if kind == "line":
        t = np.sort(np.array(draw(st.lists(st.floats(0, 3), min_size=3, max_size=6, unique=True))))
        line = (1 + 0.5j) * np.concatenate([t, t[::-1][1:]])
        return line
    if kind == "star":
        m = draw(st.integers(3, 12))
        r = np.array(draw(st.lists(st.floats(0.05, 2.0), min_size=m, max_size=m)))
        ang = -np.sort(np.array(draw(st.lists(st.floats(0, 2 * np.pi), min_size=m, max_size=m, unique=True))))
        z = r * np.exp(1j * ang)
        return np.concatenate([z, [z[0]]])
    z = Airfoil.paper_default(points_per_interval=4).nodes.copy()
    n = z.size - 1
    if kind == "touching":
        i = draw(st.integers(1, n - 1))
        j = draw(st.integers(0, n - 1))
        s = draw(st.sampled_from([0.0, 0.5, 1.0]))
        z[i] = z[j] + s * (z[j + 1] - z[j])
        return z
    h = float(np.min(np.abs(np.diff(z))))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(1, n - 1))
        z[i] += draw(st.floats(-2, 2)) * h + 1j * draw(st.floats(-2, 2)) * h
    return z


@settings(max_examples=120, **SETTINGS)
@given(z=contours())
def test_any_contour_is_refused_or_simple_with_a_finite_flow(z):
    try:
        nodes = validate_nodes(z)
    except GeometryError as exc:
        assert "nodes" in str(exc) or "panel" in str(exc)
        return
    scale = float(np.max(np.abs(nodes - nodes[0])))
    assert brute_force_simple(nodes, 1e-10 * scale), "an accepted contour touches or crosses itself"
    sol = solve(nodes)
    assert np.all(np.isfinite(sol.gamma))
    assert math.isfinite(sol.lift_kutta_joukowski) and math.isfinite(sol.lift_pressure)


def test_brute_force_oracle_sees_the_touching_reproducer():
    """The oracle of the contour property is itself able to fail."""
    z = Airfoil.paper_default(points_per_interval=4).nodes.copy()
    assert brute_force_simple(z, 1e-10)
    z[20] = z[6]
    assert not brute_force_simple(z, 1e-10)


def test_simulation_errors_of_accepted_configs_are_clean():
    """The one non-ValueError outcome the config property allows: a run that
    leaves its bound stops with the model's message (not NaN)."""
    model = FlutterModel(FlutterConfig(U_inf=40.0))
    with pytest.raises(SimulationError, match="left the contour's neighbourhood|collapsed|non-finite"):
        model.simulate(5.0)
