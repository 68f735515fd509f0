"""The batched vector env (flutter_env.envs.v0.vector): same trajectories as N
single envs with the same seeds, Gymnasium 1.x vector conventions (NEXT_STEP
autoreset, masked infos, seeds), the per-env exact fallback, the batched
engine against the single one, and the stable-baselines3 adapter."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import flutter_env  # noqa: F401  (registers the ids)
from flutter_env.aero import influence_matrix, right_hand_side
from flutter_env.envs import AirfoilFlutterEnv, AirfoilFlutterVectorEnv
from flutter_env.models import FlutterConfig, FlutterModel

from rounding import EPS, assert_within, lift_term_size, potential_summand_size, solve_bound, trapezoid_weights

IDS = ("AirfoilFlutter-v0", "AirfoilFlutterForcing-v0")
# The vector env and a single env sum the same terms in different orders (batched
# against single Woodbury solves, BLAS blocking), so lifts agree to rounding of the
# size of the terms the lift adds, ρ Σ|W_j|(γ_j²/2 + 2Φ_j/Δt) (tests/rounding.py:
# about 1.5e3 at the default point, where L = 1.42), not of L: a lift gain
# (L̄ - L0)/L0 ~ 1e-4 inherits that rounding whole. The bound allows ULPS units of
# rounding of that size per step (measured differences: below 0.1).
ULPS = 4.0
# observations are float32 of float64 states that agree to rounding: one float32 ulp
OBS_RTOL = 2.0**-23


def make_vec(env_id, n, **kwargs):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


def run_vector(venv, actions, seed):
    obs, info = venv.reset(seed=seed)
    out = {"obs": [obs], "rew": [], "term": [], "trunc": [], "info": [info]}
    for a in actions:
        o, r, t, tr, inf = venv.step(a)
        for key, val in zip(("obs", "rew", "term", "trunc", "info"), (o, r, t, tr, inf), strict=True):
            out[key].append(val)
    return {k: (v if k == "info" else np.array(v)) for k, v in out.items()}


def _lift_bound(env) -> float:
    """ULPS rounding units of the size of the terms the lift of env's state adds."""
    m, st = env.model, env.model.state
    nodes = m.nodes_for(st.xi)
    cfg = m.config
    size = potential_summand_size(nodes, st.gamma, cfg.U_inf, cfg.alpha)
    return ULPS * EPS * lift_term_size(nodes, st.gamma, size, cfg.dt, cfg.rho, cfg.alpha)


def run_single(env_kwargs, actions, seed, max_steps):
    """One single env driven as the vector env's NEXT_STEP autoreset drives it;
    ``out["bound"]`` is the rounding bound of each step's lift (see ULPS)."""
    env = AirfoilFlutterEnv(**env_kwargs)
    obs, info = env.reset(seed=seed)
    out = {"obs": [obs], "rew": [], "term": [], "trunc": [], "info": [info], "bound": [_lift_bound(env)]}
    elapsed, done = 0, False
    for a in actions:
        if done:
            o, inf = env.reset()
            r, t, tr, elapsed, done = 0.0, False, False, 0, False
        else:
            o, r, t, tr, inf = env.step(a)
            elapsed += 1
            tr = tr or elapsed >= max_steps
            done = t or tr
        for key, val in zip(("obs", "rew", "term", "trunc", "info"), (o, r, t, tr, inf), strict=True):
            out[key].append(val)
        out["bound"].append(_lift_bound(env))
    return out


def assert_same(vec, j, single):
    """Env j of the vector run equals the single run: flags, reasons and messages
    exactly; observations to a float32 ulp; lifts, gains and rewards to the
    rounding bound of each step's lift (the running episode mean: the largest
    bound so far)."""
    np.testing.assert_allclose(vec["obs"][:, j], np.array(single["obs"]), rtol=OBS_RTOL, atol=0)
    np.testing.assert_array_equal(vec["term"][:, j], single["term"])
    np.testing.assert_array_equal(vec["trunc"][:, j], single["trunc"])
    bound = np.array(single["bound"])  # one per recorded state, the reset's first
    running = np.maximum.accumulate(bound)
    for s, (vi, si) in enumerate(zip(vec["info"][1:], single["info"][1:], strict=True)):
        L0 = abs(si["steady_lift"])
        tol = {
            "lift": bound[s + 1],
            "lift_gain": bound[s + 1] / L0,
            "episode_mean_lift_gain": running[s + 1] / L0,
            "U_inf": 0.0,
            "E": 0.0,
            "time": 1e-12,
        }
        assert abs(vec["rew"][s, j] - single["rew"][s]) <= bound[s + 1] / L0 + EPS, f"reward step {s}"
        if single["term"][s]:
            assert vi["_termination_reason"][j] and vi["termination_reason"][j] == si["termination_reason"]
            assert vi["termination_message"][j] == si["termination_message"]
        for key, atol in tol.items():
            assert vi["_" + key][j]
            np.testing.assert_allclose(vi[key][j], si[key], rtol=0, atol=atol, err_msg=f"{key} step {s}")


def _control(env_id):
    return "damping" if env_id == IDS[0] else "forcing"


@pytest.mark.parametrize(
    "env_id, n, steps, seed, kwargs",
    [
        # autoreset by the time limit, twice per env
        ("AirfoilFlutter-v0", 4, 26, 3, dict(substeps=4, max_episode_steps=12)),
        # a FlutterConfig option the batched engine does not implement: per-env model steps
        ("AirfoilFlutter-v0", 2, 10, 5, dict(substeps=4, max_episode_steps=8, model_options={"phi_gauge": "infinity"})),
        # the other normal readings, which the batched path takes from FlutterModel._segment_geometry
        ("AirfoilFlutter-v0", 2, 10, 7, dict(substeps=4, max_episode_steps=8, model_options={"normal": "chord"})),
        ("AirfoilFlutter-v0", 2, 10, 8, dict(substeps=4, max_episode_steps=8, model_options={"normal": "undeformed"})),
        # per-env U∞ and E draws, tangential forcing, lift gain and noise in the observation,
        # terminations by the observation limit, then autoreset
        (
            "AirfoilFlutterForcing-v0",
            3,
            40,
            12,
            dict(
                substeps=10,
                U_inf=3.0,
                U_inf_range=(2.6, 3.2),
                E_range=(0.8, 1.2),
                observation_limit=2.0,
                include_lift_gain=True,
                observation_noise=0.05,
                tangential=True,
            ),
        ),
    ],
)
def test_same_trajectories_as_single_envs(env_id, n, steps, seed, kwargs):
    kwargs = dict(kwargs)
    max_steps = kwargs.pop("max_episode_steps", 400)
    venv = make_vec(env_id, n, max_episode_steps=max_steps, **kwargs)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, n) + venv.single_action_space.shape).astype(np.float32)
    vec = run_vector(venv, actions, seed)
    assert vec["term"].any() or vec["trunc"].any()  # the autoreset is exercised
    if env_id == IDS[1]:
        assert vec["term"].any()
        assert len({float(u) for u in vec["info"][0]["U_inf"]}) == n  # different U∞ per env
    for j in range(n):
        single = run_single({"control": _control(env_id), **kwargs}, actions[:, j], seed + j, max_steps)
        assert_same(vec, j, single)


def test_displacement_bound_termination_and_list_seeds():
    kwargs = dict(substeps=10, U_inf=3.5)
    venv = make_vec("AirfoilFlutter-v0", 2, **kwargs)
    seeds = [101, 7]
    actions = np.full((40, 2, 1), -1.0, dtype=np.float32)  # uncontrolled
    obs, _ = venv.reset(seed=seeds)
    vec = {"obs": [obs], "rew": [], "term": [], "trunc": [], "info": [{}]}
    for a in actions:
        o, r, t, tr, inf = venv.step(a)
        for key, val in zip(("obs", "rew", "term", "trunc", "info"), (o, r, t, tr, inf), strict=True):
            vec[key].append(val)
    vec = {k: (v if k == "info" else np.array(v)) for k, v in vec.items()}
    reasons = {
        r
        for inf in vec["info"][1:]
        for r, m in zip(inf.get("termination_reason", []), inf.get("_termination_reason", []), strict=True)
        if m
    }
    assert "displacement_bound" in reasons
    for j in range(2):
        single = run_single({"control": "damping", **kwargs}, actions[:, j], seeds[j], 400)
        np.testing.assert_allclose(vec["obs"][:, j], np.array(single["obs"]), rtol=OBS_RTOL, atol=0)
        L0 = abs(single["info"][0]["steady_lift"])
        np.testing.assert_allclose(vec["rew"][:, j], single["rew"], rtol=0, atol=max(single["bound"]) / L0 + EPS)
        np.testing.assert_array_equal(vec["term"][:, j], single["term"])


def test_guard_fallback_per_env_is_exact():
    """An env whose update the stepper's guard refuses takes its own model's path: same results.

    Env 1's right-hand side is made NaN inside the batched stepper, so its backward error is
    not finite and every one of its updates is refused; its substeps then run through its own
    FlutterModel (which has the right data), and the trajectories still equal single envs'.
    """
    kwargs = dict(substeps=3)
    n, steps, seed = 3, 8, 21
    venv = make_vec("AirfoilFlutter-v0", n, **kwargs)
    venv.reset(seed=seed)
    inner = venv.unwrapped
    assert inner._run is not None  # the compiled stepper is in use
    calls = []
    by_models = inner._substeps_by_models

    def counted(idx, *args, **kw):
        calls.append(list(np.asarray(idx)))
        return by_models(idx, *args, **kw)

    inner._substeps_by_models = counted
    inner._run.b0[1] = np.nan  # env 1's batched update can never pass the guard
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (steps, n, 1)).astype(np.float32)
    obs, _ = venv.reset(seed=seed)
    inner._run.b0[1] = np.nan  # (the reset reloaded it)
    vec = {"obs": [obs], "rew": [], "term": [], "trunc": [], "info": [{}]}
    for a in actions:
        o, r, t, tr, inf = venv.step(a)
        for key, val in zip(("obs", "rew", "term", "trunc", "info"), (o, r, t, tr, inf), strict=True):
            vec[key].append(val)
    vec = {k: (v if k == "info" else np.array(v)) for k, v in vec.items()}
    assert calls and all(c == [1] for c in calls)  # env 1, and only env 1, fell back, every step
    for j in range(n):
        single = run_single({"control": "damping", **kwargs}, actions[:, j], seed + j, 400)
        single["info"][0] = {}
        assert_same(vec, j, single)


def test_stepper_matches_oracle_engine():
    """One batched substep of five envs at different U∞ from the same states as the numpy
    oracle (tests/oracle: the model's Python step on the numpy fast engine): γ, ξ, φ at the
    point and the lift agree to rounding (bounds of tests/rounding.py)."""
    from oracle.fast import FastEngine as OracleEngine

    from flutter_env.analysis import state_at
    from flutter_env.models.quasi_steady import stepper

    rng = np.random.default_rng(0)
    N = 5
    Us = rng.uniform(0.5, 2.0, N)
    models = [FlutterModel(FlutterConfig(U_inf=float(u))) for u in Us]
    m0 = models[0]
    D = m0.config.displacement_bound[0]
    run = stepper.Run(m0, N)
    starts = []
    for j, m in enumerate(models):
        xi = m.xi_star + 0.3 * D * np.exp(2j * np.pi * rng.random())
        v = 0.05 * D * np.exp(2j * np.pi * rng.random())
        st0 = state_at(m, xi, v, n=3)  # φ at every node, Ψ and the watch nodes' values
        starts.append(st0)
        run.set_parameters(j, m.config)
        run.load(j, st0)
    run.run(1, np.ones(N, dtype=bool))
    assert np.all(run.status == stepper.STATUS_OK) and np.all(run.n_done == 1)
    d = m0.moving
    for j, m in enumerate(models):
        oracle = FlutterModel(m.config)
        oracle.engine = OracleEngine(m.config)
        oracle.state = starts[j].copy()
        new = oracle.step_python()
        nodes = oracle.nodes_for(new.xi)
        A, b = influence_matrix(nodes), right_hand_side(nodes, Us[j], 0.0)
        rel = solve_bound(A, b, run.gamma[j], new.gamma)
        gmax = np.abs(new.gamma).max()
        assert_within(run.xi[j], new.xi, 4 * EPS * np.abs(new.xi), f"ξ of env {j}")
        assert_within(run.gamma[j], new.gamma, rel * gmax, f"γ of env {j}")
        size = potential_summand_size(nodes, new.gamma, Us[j])
        q_rows = potential_summand_size(nodes, np.ones_like(new.gamma), 0.0)
        dt = m.config.dt
        phi_bound = q_rows[d] * rel * gmax + ULPS * EPS * size[d]
        assert_within(run.phi_pts[j], new.phi_points, phi_bound, f"φ of env {j}")
        assert_within(run.dphi_pts[j], new.dphi_dt_points, 2 * phi_bound / dt, f"dφ/dt of env {j}")
        # the lift: rounding of its terms, plus the γ difference through γ²/2 and through φ/Δt
        w = trapezoid_weights(nodes)
        through_gamma = rel * gmax * np.sum(w * (np.abs(new.gamma) + 2 * q_rows / dt))
        lift_bound = ULPS * EPS * lift_term_size(nodes, new.gamma, size, dt) + through_gamma
        assert_within(run.lift[j], new.lift, lift_bound, f"lift of env {j}")


def test_vector_conventions():
    n = 3
    venv = make_vec("AirfoilFlutterForcing-v0", n, substeps=2, max_episode_steps=2)
    env = venv.unwrapped
    assert isinstance(env, AirfoilFlutterVectorEnv)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.num_envs == n
    assert venv.observation_space.shape == (n,) + venv.single_observation_space.shape
    assert venv.action_space.shape == (n,) + venv.single_action_space.shape
    obs, info = venv.reset(seed=5)
    assert obs.dtype == np.float32 and obs.shape == venv.observation_space.shape
    assert venv.observation_space.contains(obs)
    assert info["_lift"].all() and info["lift"].shape == (n,) and info["displacement"].shape == (n, 1)
    a = np.zeros((n, 1), dtype=np.float32)
    _, r, t, tr, info = venv.step(a)
    assert not tr.any() and info["_reward_lift"].all()
    _, r, t, tr, info = venv.step(a)
    assert tr.all()  # the time limit
    obs2, r, t, tr, info = venv.step(a)  # NEXT_STEP: this step resets
    assert (r == 0).all() and not t.any() and not tr.any()
    assert "_reward_lift" not in info or not info["_reward_lift"].any()
    assert (info["time"] == 0).all()
    # same seeds, same starts; a masked reset leaves the others alone
    o1, _ = venv.reset(seed=9)
    o2, _ = venv.reset(seed=9)
    np.testing.assert_array_equal(o1, o2)
    venv.step(a)
    before = env._xi.copy()
    o3, info = venv.reset(options={"reset_mask": np.array([True, False, False])})
    np.testing.assert_array_equal(env._xi[1:], before[1:])
    assert info["_lift"].tolist() == [True, False, False]
    with pytest.raises(ValueError):
        venv.step(np.full((n, 1), 2.0, dtype=np.float32))
    venv.close()


def test_sb3_adapter_ppo():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecEnv

    from flutter_env.envs import make_sb3_vec_env

    venv = make_sb3_vec_env("AirfoilFlutter-v0", n_envs=2, seed=0, substeps=2, max_episode_steps=50)
    assert isinstance(venv, VecEnv) and venv.num_envs == 2
    obs = venv.reset()
    assert obs.shape == (2, 6)
    # a time-limit end: SB3's auto-reset with the terminal observation
    dones_seen = 0
    for _ in range(50):
        obs, rew, done, infos = venv.step(np.zeros((2, 1), dtype=np.float32))
        dones_seen += int(done.sum())
    assert dones_seen == 2 and "terminal_observation" in infos[0] and infos[0]["TimeLimit.truncated"]
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=64, seed=0, device="cpu")
    model.learn(256)
    assert model.num_timesteps >= 256


@pytest.mark.parametrize("env_id", ["AirfoilFlutter-v0", "AirfoilFlutterForcing-v1"])
def test_kernel_threads_do_not_change_the_numbers(env_id):
    """The batched kernels split the envs into blocks of 16 over a thread pool: one thread and
    two give the same observations and rewards, bit for bit (each env's arithmetic is the same).
    34 envs are three blocks, so two threads do split them."""
    from flutter_env import _numba
    from flutter_env.models.quasi_steady.stepper import BLOCK

    assert 34 > 2 * BLOCK
    if _numba._available_cpus() < 2:
        pytest.skip("needs 2 CPUs and NUMBA_NUM_THREADS >= 2")
    before = _numba.get_threads()
    runs = []
    try:
        for threads in (1, 2):
            _numba.set_threads(threads)
            venv = gym.make_vec(env_id, num_envs=34, vectorization_mode="vector_entry_point")
            obs, _ = venv.reset(seed=3)
            rng = np.random.default_rng(0)
            out = [obs]
            for _ in range(3):
                obs, rew, *_ = venv.step(rng.uniform(-1, 1, (34, 1)).astype(np.float32))
                out += [obs, rew]
            if hasattr(venv.unwrapped, "_run"):  # v0: the compiled batch ran (not the per-env fallback)
                assert venv.unwrapped._run is not None
            venv.close()
            runs.append(out)
    finally:
        _numba.set_threads(before)
    for a, b in zip(*runs, strict=True):
        np.testing.assert_array_equal(a, b)
