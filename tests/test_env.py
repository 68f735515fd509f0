"""The Gymnasium environments AirfoilFlutter-v0 / AirfoilFlutterForcing-v0:
API conformance (Gymnasium's and SB3's checkers, vector envs), determinism,
pickling, agreement with FlutterModel.simulate, rendering, input checks.

Episodes are short (few control steps of few substeps): the dense engine
costs tens of milliseconds per substep. The operating point (equilibrium) of
each configuration is computed once per process and shared.
"""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import data_equivalence

import flutter_env  # noqa: F401  (registers the ids)
from flutter_env.envs import AirfoilFlutterEnv
from flutter_env.envs.v0 import control as ctl
from flutter_env.models import FlutterModel

IDS = ("AirfoilFlutter-v0", "AirfoilFlutterForcing-v0")
FAST = dict(substeps=2)


def make(env_id="AirfoilFlutter-v0", max_episode_steps=4, **kwargs):
    return gym.make(env_id, max_episode_steps=max_episode_steps, **{**FAST, **kwargs})


def rollout(env, actions, seed):
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append((obs, r, term, trunc, info))
        if term or trunc:
            break
    return out


# -- registration ---------------------------------------------------------------


@pytest.mark.parametrize("env_id", IDS)
def test_registered_with_time_limit(env_id):
    spec = gym.spec(env_id)
    assert spec.entry_point == "flutter_env.envs.v0.env:AirfoilFlutterEnv"
    assert spec.max_episode_steps == flutter_env.envs.DEFAULT_MAX_EPISODE_STEPS
    assert spec.kwargs["control"] == ("damping" if env_id == IDS[0] else "forcing")


def test_module_prefixed_id_without_importing_first():
    """gym.make("flutter_env:...") in a fresh interpreter registers the ids by importing the module."""
    code = (
        "import sys, gymnasium as gym\n"
        "assert 'flutter_env' not in sys.modules\n"
        "env = gym.make('flutter_env:AirfoilFlutterForcing-v0', substeps=1)\n"
        "assert type(env.unwrapped).__name__ == 'AirfoilFlutterEnv', env\n"
        "assert env.unwrapped.control == 'forcing'\n"
        "assert env.spec.max_episode_steps == 400, env.spec\n"
        "print('ok')\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip().endswith("ok")


# -- checkers -------------------------------------------------------------------


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    env = make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=True)
    messages = [str(w.message) for w in caught]
    print(env_id, "gymnasium check_env warnings:", messages)
    assert messages == []


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env_render(env_id):
    pytest.importorskip("matplotlib")
    from gymnasium.utils.env_checker import check_env

    env = make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=False)
    # the checker also makes the env with render_mode="human"; on this headless machine matplotlib's
    # backend is Agg, and the env says so (the only warning left)
    messages = [str(w.message) for w in caught]
    print(env_id, "gymnasium check_env (render) warnings:", messages)
    assert all("needs an interactive matplotlib backend" in m for m in messages), messages


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env(env_id):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env

    env = make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, warn=True)
    messages = [str(w.message) for w in caught]
    print(env_id, "SB3 check_env warnings:", messages)
    assert messages == []


def test_check_env_tangential_and_lift_gain_noise():
    from gymnasium.utils.env_checker import check_env

    env = AirfoilFlutterEnv(control="forcing", tangential=True, include_lift_gain=True, observation_noise=0.1, **FAST)
    assert env.action_space.shape == (2,)
    assert env.observation_space.shape == (7,)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    assert [str(w.message) for w in caught] == []


# -- spaces and scales ----------------------------------------------------------


def test_spaces_and_scales():
    env = AirfoilFlutterEnv(**FAST)
    assert env.action_space == gym.spaces.Box(-1, 1, (1,), np.float32)
    box = env.observation_space
    assert box.dtype == np.float32 and box.shape == (6,)
    assert np.all(np.isfinite(box.low)) and np.all(np.isfinite(box.high))
    np.testing.assert_array_equal(box.high, [1, 1, 10, 10, 10, 10])
    op, sc = env.nominal, env.scales
    D = env.config.displacement_bound
    np.testing.assert_allclose(sc.displacement, D, rtol=0)
    np.testing.assert_allclose(sc.velocity, D * op.rod_frequency, rtol=1e-15)
    # ω_rod from the rods' axial stiffness: 2E/ℓ over m for nearly collinear rods
    assert op.rod_frequency[0] == pytest.approx(np.sqrt(np.linalg.eigvalsh(env.config.rod_stiffness[0]).max()))
    # the equilibrium is a static balance: uncontrolled, released there with v = 0, it stays put to first order
    obs, _ = env.reset(seed=0, options={"perturbation": op.equilibrium_offset})
    np.testing.assert_allclose(
        obs[:2], [op.equilibrium_offset[0].real / D[0], op.equilibrium_offset[0].imag / D[0]], rtol=1e-6
    )
    assert obs[4] == pytest.approx(0.0, abs=1e-6)
    obs, *_ = env.step(np.array([-1.0], dtype=np.float32))
    assert np.all(np.abs(obs[2:]) < 1e-6), obs  # force balance: no velocity, no change of φ
    # the start rule's kick is along the inward normal within the documented range
    for seed in range(5):
        env.reset(seed=seed)
        kick = (env.model.state.xi - op.xi_eq) / op.inward_normal
        assert abs(kick.imag[0]) < 1e-12
        assert 0.05 * D[0] - 1e-15 <= abs(kick.real[0]) <= 0.2 * D[0] + 1e-15


def test_forcing_direction_and_actuator_power():
    env = AirfoilFlutterEnv(control="forcing", **FAST)
    env.reset(seed=1)
    _, r, _, _, info = env.step(np.array([1.0], dtype=np.float32))
    np.testing.assert_allclose(info["force"], env.F_max * env.nominal.inward_normal, rtol=1e-15)
    assert env.F_max == pytest.approx(env.nominal.aero_load[0])
    # a full push costs w·1 in the reward
    assert info["reward_control"] == pytest.approx(-flutter_env.envs.DEFAULT_CONTROL_COST_WEIGHT, rel=1e-12)
    assert r == pytest.approx(info["lift_gain"] + info["reward_control"], rel=1e-12)
    assert info["actuator_power"].shape == (1,)


def test_damping_absorbs_power_and_costs_nothing_by_default():
    env = AirfoilFlutterEnv(control="damping", **FAST)
    env.reset(seed=2)
    for _ in range(3):
        _, r, _, _, info = env.step(np.array([1.0], dtype=np.float32))
        assert np.all(info["damping"] == env.c_max)
        assert np.all(info["actuator_power"] <= 0.0)
        assert r == info["lift_gain"]
    assert np.any(info["actuator_power"] < 0.0)


def test_two_moving_points():
    """One action and six observations per point; each point's kick along its own normal."""
    env = AirfoilFlutterEnv(control="forcing", tangential=True, moving_knots=(2, 6), **FAST)
    assert env.action_space.shape == (4,)
    assert env.observation_space.shape == (12,)
    obs, info = env.reset(seed=0)
    assert info["displacement"].shape == (2,)
    assert env.observation_space.contains(obs)
    n = env.nominal.inward_normal
    assert n[0].imag > 0.9 and n[1].imag < -0.9  # lower surface: up; upper surface: down
    _, _, _, _, info = env.step(np.array([1.0, 0.0, 0.0, -1.0], dtype=np.float32))
    np.testing.assert_allclose(
        info["force"], env.F_max * np.array([n[0], -env.nominal.tangent[1]]), rtol=1e-15, atol=1e-18
    )


# -- determinism, copies --------------------------------------------------------


@pytest.mark.parametrize("env_id", IDS)
def test_same_seed_same_actions_identical(env_id):
    rng = np.random.default_rng(7)
    actions = rng.uniform(-1, 1, size=(4, 1)).astype(np.float32)
    a = rollout(make(env_id, observation_noise=0.05), actions, seed=11)
    b = rollout(make(env_id, observation_noise=0.05), actions, seed=11)
    assert len(a) == len(b) == 5
    assert data_equivalence(a, b, exact=True)
    c = rollout(make(env_id, observation_noise=0.05), actions, seed=12)
    assert not data_equivalence(a[0][0], c[0][0], exact=True)


def test_pickle_and_deepcopy_continue_identically():
    env = make("AirfoilFlutterForcing-v0", max_episode_steps=10, observation_noise=0.05)
    env.reset(seed=3)
    env.step(np.array([0.5], dtype=np.float32))
    clones = [pickle.loads(pickle.dumps(env)), copy.deepcopy(env)]
    actions = [np.array([v], dtype=np.float32) for v in (-0.3, 0.8, 0.0)]
    ref = [env.step(a) for a in actions]
    for clone in clones:
        got = [clone.step(a) for a in actions]
        assert data_equivalence(ref, got, exact=True)


def test_pickle_with_renderer():
    pytest.importorskip("matplotlib")
    env = AirfoilFlutterEnv(render_mode="rgb_array", **FAST)
    env.reset(seed=0)
    env.render()
    clone = pickle.loads(pickle.dumps(env))
    assert clone._renderer is None
    assert clone.render().shape == env.render_shape


# -- vector envs ----------------------------------------------------------------


@pytest.mark.parametrize("mode", ["sync", "async"])
def test_make_vec(mode):
    envs = gym.make_vec(
        "flutter_env:AirfoilFlutter-v0", num_envs=2, vectorization_mode=mode, substeps=1, max_episode_steps=2
    )
    try:
        obs, info = envs.reset(seed=5)
        assert obs.shape == (2, 6) and obs.dtype == np.float32
        assert not np.array_equal(obs[0], obs[1])  # seeds 5 and 6
        for _ in range(3):  # past the time limit: autoreset
            obs, r, term, trunc, info = envs.step(envs.action_space.sample())
            assert obs.shape == (2, 6) and r.shape == (2,)
            assert envs.single_observation_space.contains(obs[0])
        assert "lift_gain" in info and info["lift_gain"].shape == (2,)
    finally:
        envs.close()


def test_sb3_subproc_vec_env():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(
        "flutter_env:AirfoilFlutterForcing-v0",
        n_envs=2,
        seed=0,
        vec_env_cls=SubprocVecEnv,
        env_kwargs=dict(substeps=1, max_episode_steps=2),
    )
    try:
        obs = venv.reset()
        assert obs.shape == (2, 6)
        dones_seen = False
        for _ in range(3):
            obs, r, dones, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
            dones_seen |= bool(dones.any())
            assert len(infos) == 2 and "episode_mean_lift_gain" in infos[0]
        assert dones_seen
        assert "TimeLimit.truncated" in infos[0]
    finally:
        venv.close()


# -- physics agreement ------------------------------------------------------------


@pytest.mark.parametrize(("env_id", "zero"), [("AirfoilFlutter-v0", -1.0), ("AirfoilFlutterForcing-v0", 0.0)])
def test_zero_control_reproduces_simulate(env_id, zero):
    S, N = 3, 4
    env = gym.make(env_id, substeps=S, max_episode_steps=N)
    env.reset(seed=9)
    inner = env.unwrapped
    start = inner.model.get_state()
    infos = []
    for _ in range(N):
        _, _, term, trunc, info = env.step(np.full((1,), zero, dtype=np.float32))
        infos.append(info)
    assert trunc and not term
    model = FlutterModel(inner.model.config)
    model.set_state(start)
    traj = model.simulate(N * S * inner.config.dt)
    lifts = traj.lift[1:].reshape(N, S)
    for j, info in enumerate(infos):
        assert info["lift"] == np.mean(lifts[j])  # exact: the same arithmetic
        assert np.array_equal(info["displacement"], traj.xi[(j + 1) * S] - model.xi_star)
        assert np.array_equal(info["phi"], traj.phi[(j + 1) * S])
        assert np.all(info["force"] == 0) and np.all(info["actuator_power"] == 0)
    # the episode mean is the time mean of L over every substep
    # the env sums the lifts step by step, np.mean pairwise: the two orders of the n sums
    # differ by at most 2(n - 1) ε Σ|L| (divided by n for the mean, by |L0| for the gain)
    lifts_all = traj.lift[1:]
    bound = 2 * (lifts_all.size - 1) * np.finfo(float).eps * np.mean(np.abs(lifts_all)) / abs(model.steady_lift)
    expected = (np.mean(lifts_all) - model.steady_lift) / abs(model.steady_lift)
    assert abs(infos[-1]["episode_mean_lift_gain"] - expected) <= bound
    assert infos[-1]["time"] == pytest.approx(N * S * inner.config.dt, rel=1e-12)


def test_termination_at_the_displacement_bound():
    """At U∞ = 3.5 a release from the undeformed shape (paper ξ̂ = 0) overshoots the bound
    (equilibrium at 0.56 D) before t = 0.5: the episode ends cleanly and says why."""
    env = AirfoilFlutterEnv(substeps=20)
    obs, info = env.reset(seed=0, options={"U_inf": 3.5, "perturbation": 0.0})
    assert info["U_inf"] == 3.5
    steps = 0
    for _ in range(10):
        obs, r, term, trunc, info = env.step(np.array([-1.0], dtype=np.float32))
        steps += 1
        assert env.observation_space.contains(obs)
        if term:
            break
    assert term and not trunc, info
    assert info["termination_reason"] == "displacement_bound"
    assert "exceeds the bound" in info["termination_message"]
    assert r == pytest.approx(info["lift_gain"] - env.termination_penalty)
    assert 1 < steps < 5
    with pytest.raises(ResetNeeded, match="terminated"):
        env.step(np.array([-1.0], dtype=np.float32))
    obs, info = env.reset(seed=1)
    assert info["U_inf"] == 1.0
    env.step(np.array([-1.0], dtype=np.float32))


def test_observation_limit_ends_at_last_admissible_state():
    """A start state whose stored φ is 2Φ off makes the first backward difference dφ/dt about
    2Φ/Δt = 19 Φ·ω_rod, beyond the observation limit 10: the step ends before that substep."""
    env = AirfoilFlutterEnv(substeps=5)
    env.reset(seed=0)
    state = env.model.get_state()
    state.phi_points = state.phi_points - 2.0 * env.scales.phi
    obs0, info0 = env.reset(seed=0, options={"state": state})
    assert obs0[4] == pytest.approx((state.phi_points[0] - env.nominal.phi_eq[0]) / env.scales.phi[0], rel=1e-6)
    obs, r, term, trunc, info = env.step(np.array([-1.0], dtype=np.float32))
    assert term and not trunc
    assert info["termination_reason"] == "observation_limit"
    assert "dphi_dt" in info["termination_message"]
    assert "beyond the observation limit" in info["termination_message"]
    np.testing.assert_array_equal(obs, obs0)  # the last admissible state: the start
    assert info["time"] == 0.0
    assert r == pytest.approx(info0["lift_gain"] - env.termination_penalty)
    with pytest.raises(ResetNeeded):
        env.step(np.array([-1.0], dtype=np.float32))


def test_start_on_the_attractor_cached_and_seeded():
    kw = dict(start="attractor", attractor_transient=0.05, attractor_window=0.1, **FAST)
    e1 = AirfoilFlutterEnv(**kw)
    n_cached = len(ctl._ATTRACTORS)
    o1, i1 = e1.reset(seed=4)
    assert len(ctl._ATTRACTORS) >= max(n_cached, 1)
    n_cached = len(ctl._ATTRACTORS)
    e2 = AirfoilFlutterEnv(**kw)
    o2, _ = e2.reset(seed=4)
    assert len(ctl._ATTRACTORS) == n_cached  # reused, not recomputed
    np.testing.assert_array_equal(o1, o2)
    states = ctl.attractor_states(e1.config, record_every=2, transient=0.05, window=0.1)
    assert len(states) == 5
    assert any(np.array_equal(e1.model.state.xi, s.xi) for s in states)
    assert i1["time"] == 0.0
    e1.step(np.array([-1.0], dtype=np.float32))


def test_randomised_U_inf_levels():
    env = AirfoilFlutterEnv(U_inf_range=(1.0, 1.2), randomization_levels=2, **FAST)
    seen = set()
    for seed in range(6):
        _, info = env.reset(seed=seed)
        seen.add(info["U_inf"])
        assert info["steady_lift"] == pytest.approx(1.4186449 * info["U_inf"] ** 2, rel=1e-6)
    assert seen == {1.0, 1.2}
    # scales stay those of the nominal configuration
    assert env.scales.displacement[0] == env.config.displacement_bound[0]


# -- rendering --------------------------------------------------------------------


@pytest.mark.parametrize("control", ["damping", "forcing"])
def test_render_rgb_array(control):
    pytest.importorskip("matplotlib")
    env = AirfoilFlutterEnv(control=control, render_mode="rgb_array", **FAST)
    assert env.metadata["render_fps"] == pytest.approx(1.0 / (2 * 0.01))
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.array([0.7], dtype=np.float32))
    frame = env.render()
    assert frame.shape == env.render_shape == (450, 800, 3)
    assert frame.dtype == np.uint8
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10
    # the airfoil outline is drawn dark: check the pixels where the contour lands
    ax = env._renderer.fig.axes[0]
    z = env.model.base_nodes[::10]
    xy = ax.transData.transform(np.stack([z.real, z.imag], axis=1))
    H = frame.shape[0]
    dark = 0
    for x, y in xy:
        col, row = int(round(x)), int(round(H - y))
        patch = frame[max(row - 2, 0) : row + 3, max(col - 2, 0) : col + 3]
        dark += bool((patch.max(axis=2) < 80).any())
    assert dark >= 0.9 * len(xy), f"{dark} of {len(xy)} contour points are dark"
    # an image far from the contour (the figure corner) is background
    assert frame[2, 2].min() > 200
    env.close()


def test_render_without_mode_warns_and_returns_none():
    env = AirfoilFlutterEnv(**FAST)
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="render_mode"):
        assert env.render() is None


# -- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(control="lqr"), "control"),
        (dict(U_inf=-1.0), "U_inf"),
        (dict(U_inf=float("nan")), "U_inf"),
        (dict(E=0.0), "E"),
        (dict(mass="heavy"), "mass"),
        (dict(rho=-1), "rho"),
        (dict(dt=0.0), "dt"),
        (dict(dt=0.5), "dt"),  # above the leapfrog limit of the rods
        (dict(substeps=0), "substeps"),
        (dict(substeps=2.5), "substeps"),
        (dict(moving_knots=(0,)), "moving knot"),
        (dict(moving_knots=5), "moving_knots"),
        (dict(c_max=0.0), "c_max"),
        (dict(F_max=-2.0), "F_max"),
        (dict(control_cost_weight=-1e-3), "control_cost_weight"),
        (dict(tangential=True), "tangential"),
        (dict(start="rest"), "start"),
        (dict(perturbation_range=(0.1, 1.5)), "perturbation_range"),
        (dict(perturbation_range=(0.3, 0.1)), "perturbation_range"),
        (dict(attractor_window=0.0), "attractor_window"),
        (dict(pressure="euler"), "pressure"),
        (dict(solver="magic"), "solver"),
        (dict(U_inf_range=(2.0,)), "U_inf_range"),
        (dict(U_inf_range=(-1.0, 2.0)), "U_inf_range"),
        (dict(E_range=(1.0, "x")), "E_range"),
        (dict(E_range=(1.0, 1e6)), "E_range"),  # the stiff end puts dt above the rods' leapfrog limit
        (dict(randomization_levels=1), "randomization_levels"),
        (dict(start="attractor", U_inf_range=(1.0, 2.0)), "randomization_levels"),
        (dict(observation_noise=-0.1), "observation_noise"),
        (dict(include_lift_gain="yes"), "include_lift_gain"),
        (dict(observation_limit=1.0), "observation_limit"),
        (dict(termination_penalty=-1.0), "termination_penalty"),
        (dict(max_displacement=0.0), "max_displacement"),
        (dict(model_options={"U_inf": 2.0}), "model_options"),
        (dict(model_options={"bogus": 1}), "model_options"),
        (dict(render_mode="ascii"), "render_mode"),
        (dict(render_magnification=0), "render_magnification"),
    ],
)
def test_bad_arguments_raise_naming_them(kwargs, name):
    with pytest.raises(ValueError, match=name):
        AirfoilFlutterEnv(**kwargs)


@pytest.mark.parametrize(
    ("action", "match"),
    [
        (np.array([np.nan], dtype=np.float32), "finite"),
        (np.array([np.inf], dtype=np.float32), "finite"),
        (np.array([0.1, 0.2], dtype=np.float32), "shape"),
        (np.array(0.3, dtype=np.float32), "shape"),
        (np.array([1.5], dtype=np.float32), r"\[-1, 1\]"),
        (np.array([-1.01], dtype=np.float32), r"\[-1, 1\]"),
        ("push", "action"),
    ],
)
@pytest.mark.parametrize("control", ["damping", "forcing"])
def test_bad_actions_raise(action, match, control):
    env = AirfoilFlutterEnv(control=control, **FAST)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action") as err:
        env.step(action)
    assert err.match(match)
    # the episode is untouched and goes on
    env.step(np.zeros(1, dtype=np.float32))


def test_step_before_reset_and_bad_reset_options():
    env = AirfoilFlutterEnv(**FAST)
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(1, dtype=np.float32))
    with pytest.raises(ValueError, match="bogus"):
        env.reset(options={"bogus": 1})
    with pytest.raises(ValueError, match="U_inf"):
        env.reset(options={"U_inf": -2.0})
    with pytest.raises(ValueError, match="perturbation"):
        env.reset(options={"perturbation": 0.1})  # beyond the displacement bound


# -- cost ---------------------------------------------------------------------------


_OVERHEAD_SCRIPT = """
import json, time, numpy as np
from flutter_env.envs import AirfoilFlutterEnv
from flutter_env.fsi import FlutterModel
S, N = {S}, {N}
env = AirfoilFlutterEnv(control="forcing", substeps=S)
env.reset(seed=0)
env.step(np.zeros(1, dtype=np.float32))
inner_step = env.model.advance  # the env takes a control step's substeps in one call
inside = dict(cpu=0.0, wall=0.0)

def timed_step(*args, **kwargs):
    c0, w0 = time.process_time(), time.perf_counter()
    try:
        return inner_step(*args, **kwargs)
    finally:
        inside["cpu"] += time.process_time() - c0
        inside["wall"] += time.perf_counter() - w0

env.model.advance = timed_step
model = FlutterModel(env.config)
model.set_state(env.model.get_state())
zero_force = np.zeros(1, dtype=complex)
bare, total = dict(cpu=0.0, wall=0.0), dict(cpu=0.0, wall=0.0)
for _ in range(N):  # interleaved, so that the machine's load hits both alike
    c0, w0 = time.process_time(), time.perf_counter()
    model.advance(S, force=zero_force)
    c1, w1 = time.process_time(), time.perf_counter()
    env.step(np.zeros(1, dtype=np.float32))
    c2, w2 = time.process_time(), time.perf_counter()
    for d, x, y in ((bare, (c0, w0), (c1, w1)), (total, (c1, w1), (c2, w2))):
        d["cpu"] += y[0] - x[0]
        d["wall"] += y[1] - x[1]
print(json.dumps(dict(solver=env.config.solver, bare=bare, env=total, inside=inside, substeps=N * S)))
"""


def test_step_overhead_is_measured():
    """Prints the env's cost per substep against the model's own stepping (target: ≤ 20 % overhead).

    The overhead is the time spent in env.step outside FlutterModel.advance (timed by a wrapper around
    it). Measured in a child process with one BLAS thread, in CPU time: on this loaded machine wall
    time mostly measures waiting for a core, and idle BLAS worker threads spin, charging CPU time to
    whatever runs next. Wall-clock figures and a bare model stepping alongside are printed too.
    """
    import json
    import os

    env_vars = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    code = _OVERHEAD_SCRIPT.format(S=flutter_env.envs.DEFAULT_SUBSTEPS, N=8)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600, env=env_vars)
    assert res.returncode == 0, res.stderr
    m = json.loads(res.stdout.strip().splitlines()[-1])
    n = m["substeps"]
    for clock in ("cpu", "wall"):
        bare, env_t, inside = (1e3 * m[k][clock] / n for k in ("bare", "env", "inside"))
        print(
            f"\n[{clock}] solver={m['solver']}, {flutter_env.envs.DEFAULT_SUBSTEPS} substeps: bare model step"
            f" {bare:.3f} ms; env per substep {env_t:.3f} ms, of which {env_t - inside:.3f} ms outside the"
            f" model's step = {100 * (env_t - inside) / inside:.1f} % overhead",
            end="",
        )
    print()
    assert 0 < m["inside"]["wall"] < m["env"]["wall"]


def test_gymnasium_still_says_v0_is_older_than_v1():
    """The project does not hide Gymnasium's versioning note for users (only the test run
    and its own commands quiet it): making v0 beside a registered v1 gives it."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        gym.make("AirfoilFlutter-v0").close()
    assert any("is out of date" in str(w.message) for w in caught)
