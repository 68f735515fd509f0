"""The agents package: policies, evaluation, PPO training and bad input."""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
yaml = pytest.importorskip("yaml")

from agents import evaluate as ev  # noqa: E402
from agents import train as tr  # noqa: E402
from agents.common import check_env_id  # noqa: E402
from agents.errors import AgentError  # noqa: E402
from agents.policies import PPOPolicy, make_policy, neutral_action  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DAMPING, FORCING = "AirfoilFlutter-v0", "AirfoilFlutterForcing-v0"
SHORT = {"max_episode_steps": 30}  # short episodes for the fast tests


def _baseline_script():
    spec = importlib.util.spec_from_file_location("evaluate_baseline", ROOT / "scripts" / "evaluate_baseline.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, mod)  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


# -- policies ---------------------------------------------------------------------


def test_neutral_action_is_no_control():
    damping, forcing = gym.make(DAMPING), gym.make(FORCING)
    np.testing.assert_array_equal(neutral_action(damping), [-1.0])  # c = c_max (a + 1) / 2 = 0
    np.testing.assert_array_equal(neutral_action(forcing), [0.0])  # F = 0
    # the neutral action applies no control: zero damping and zero force in the step's info
    for env in (damping, forcing):
        env.reset(seed=0)
        _, _, _, _, info = env.step(neutral_action(env))
        np.testing.assert_array_equal(info["damping"], [0.0])
        np.testing.assert_array_equal(info["force"], [0.0])


def test_feedback_policy_law():
    env = gym.make(FORCING)
    obs = np.array([0.1, 0.2, 0.0, 0.05, 0.3, -0.1], dtype=np.float32)
    pol = make_policy("feedback:0,1,0,-2;0.1", env)
    np.testing.assert_allclose(pol(obs), [np.float32(1 * 0.2 - 2 * 0.05 + 0.1)], rtol=1e-6)
    np.testing.assert_array_equal(make_policy("feedback:0,0,0,100", env)(obs), [1.0])  # clipped
    np.testing.assert_array_equal(make_policy("feedback:0,0,0,-100", env)(obs), [-1.0])


@pytest.mark.parametrize("env_id", [DAMPING, FORCING])
def test_uncontrolled_matches_evaluate_baseline_script(env_id):
    """Same seeds and config: the same episodes as scripts/evaluate_baseline.py's zero control."""
    script = _baseline_script()
    steps = 40
    ours = ev.evaluate(
        env_id, "uncontrolled", episodes=2, seed=3, env_kwargs={"max_episode_steps": steps}, verbose=False
    )
    for rec in ours["records"]:
        ep = script.run_episode(env_id, 1.0, rec["seed"], {}, steps)
        assert rec["length"] == ep.steps == steps
        assert rec["terminated"] == ep.terminated
        assert rec["mean_lift_gain"] == ep.episode_mean_lift_gain
    # and it is not the half-scale damper that a = 0 would be
    if env_id == DAMPING:
        half = ev.evaluate(
            env_id, "constant:0", episodes=1, seed=3, env_kwargs={"max_episode_steps": steps}, verbose=False
        )
        assert half["records"][0]["mean_lift_gain"] != ours["records"][0]["mean_lift_gain"]


def test_evaluate_cli_writes_json(tmp_path, capsys):
    out = tmp_path / "r.json"
    rc = ev.main(
        [
            "--env",
            FORCING,
            "--policy",
            "random",
            "--episodes",
            "2",
            "--seed",
            "5",
            "--json",
            str(out),
            "--env-kwargs",
            json.dumps(SHORT),
        ]
    )
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["episodes"] == 2 and len(data["records"]) == 2
    assert [r["seed"] for r in data["records"]] == [5, 6]
    assert np.isfinite(data["mean_lift_gain"]) and np.isfinite(data["ci95"])
    assert "mean lift gain" in capsys.readouterr().out


def test_mean_reward_of_a_constant_push_is_lift_gain_less_its_cost():
    """A constant forcing action a costs w·a² per step (|F|/F_max = |a|), so the
    mean reward per step is the mean lift gain less w·a²."""
    env = gym.make(FORCING, **SHORT)
    w = env.unwrapped.control_cost_weight
    env.close()
    assert w > 0
    res = ev.evaluate(FORCING, "constant:-0.5", episodes=2, seed=3, env_kwargs=SHORT, verbose=False)
    for rec in res["records"]:
        assert not rec["terminated"]
        assert rec["mean_reward"] == pytest.approx(rec["mean_lift_gain"] - w * 0.25, rel=0, abs=1e-12)
    assert res["mean_reward"] == pytest.approx(res["mean_lift_gain"] - w * 0.25, rel=0, abs=1e-12)


def test_report_table_pairs_on_seeds():
    from agents import report

    def fake(policy, gains):
        return {
            "env_id": DAMPING,
            "policy": policy,
            "episodes": len(gains),
            "mean_lift_gain": float(np.mean(gains)),
            "ci95": 0.0,
            "mean_reward": float(np.mean(gains)),
            "mean_reward_ci95": 0.0,
            "records": [{"seed": i, "mean_lift_gain": g, "terminated": False} for i, g in enumerate(gains)],
        }

    base = [1.0, 2.0, 3.0, 4.0]
    better = [g + 0.5 + 0.01 * i for i, g in enumerate(base)]  # paired Δ = 0.5..0.53: CI excludes 0
    text = report.table([fake("uncontrolled", base), fake("other", better)], ["uncontrolled"])
    row = next(line for line in text.splitlines() if line.startswith("| `other`"))
    assert "+5.15e-01" in row and row.rstrip().endswith("* |")


# -- bad input --------------------------------------------------------------------


def test_unknown_env_id_suggests_close_ids():
    with pytest.raises(
        AgentError, match=r"unknown environment id 'AirfoilFluter-v0'.*did you mean 'AirfoilFlutter-v0'"
    ):
        check_env_id("AirfoilFluter-v0")
    with pytest.raises(AgentError, match="AirfoilFlutterForcing-v1"):
        ev.evaluate("AirfoilFlutterForcing-v3", "uncontrolled", episodes=1)


def test_evaluate_cli_reports_errors(capsys):
    assert ev.main(["--env", "AirfoilFlutterForcng-v0", "--episodes", "1"]) == 2
    assert "did you mean 'AirfoilFlutterForcing-v0'" in capsys.readouterr().err


def test_only_flutter_env_ids_are_accepted(capsys):
    """CartPole-v1 is registered, but is not an env the agents can read."""
    with pytest.raises(AgentError, match=r"'CartPole-v1' is not a flutter-env environment .*gymnasium"):
        check_env_id("CartPole-v1")
    assert ev.main(["--env", "CartPole-v1", "--episodes", "1"]) == 2
    assert "is not a flutter-env environment" in capsys.readouterr().err
    # the suggestion names each close id once (it listed AirfoilFlutter-v0 twice)
    with pytest.raises(AgentError) as err:
        check_env_id("AirfoilFluter-v0")
    hint = str(err.value).split("did you mean ")[1].split("?")[0]
    assert hint.count("'AirfoilFlutter-v0'") == 1


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--env-kwargs", '{"bogus": 1}'], r"env_kwargs \{'bogus': 1\} do not fit 'AirfoilFlutter-v0'.*bogus"),
        (["--env-kwargs", "notjson"], r"--env-kwargs must be a JSON object.*'notjson'"),
        (["--env-kwargs", "[1, 2]"], r"--env-kwargs must be a JSON object, got '\[1, 2\]'"),
        (["--env-kwargs", '{"U_inf": 1e200}'], r"env_kwargs for 'AirfoilFlutter-v0': U_inf must lie in"),
        (["--policy", "constant:9"], r"constant action must lie in \[-1, 1\]"),
    ],
)
def test_evaluate_cli_names_bad_arguments(argv, message, capsys):
    assert ev.main(["--episodes", "1", *argv]) == 2
    err = capsys.readouterr().err
    assert re.search(message, err), err


@pytest.mark.parametrize("flag", ["--seed", "--episodes"])
def test_evaluate_cli_refuses_negative_counts(flag, capsys):
    with pytest.raises(SystemExit) as exit_:
        ev.main([flag, "-1"])
    assert exit_.value.code == 2
    assert f"argument {flag}: must be an integer >= " in capsys.readouterr().err


def test_outputs_are_checked_before_any_work(tmp_path, capsys, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("the evaluation ran although its output cannot be written")

    monkeypatch.setattr(ev, "evaluate", no_work)
    missing = tmp_path / "missing" / "r.json"
    assert ev.main(["--json", str(missing)]) == 2
    assert f"--json '{missing}': the folder '{missing.parent}' does not exist" in capsys.readouterr().err
    assert ev.main(["--plot", str(tmp_path)]) == 2
    assert "is a folder, not a file" in capsys.readouterr().err
    (tmp_path / "file").write_text("")
    assert tr.main(["--out", str(tmp_path / "file"), "--timesteps", "64", "--no-progress"]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err
    from agents import search_baselines

    monkeypatch.setattr(search_baselines, "run_search", no_work)
    assert search_baselines.main(["--out", str(tmp_path / "file" / "s.json")]) == 2
    assert "exists and is not a folder" in capsys.readouterr().err


@pytest.mark.parametrize(
    "spec, message",
    [
        ("bogus", "unknown policy 'bogus'"),
        ("uncontrolled:1", "unknown policy"),
        ("constant:abc", "constant policy needs a number"),
        ("constant:1.5", r"must lie in \[-1, 1\]"),
        ("feedback:a,b", "comma-separated numbers"),
        ("feedback:1,2,3,4,5,6,7", "at most 6 gains"),
        ("ppo:", "ppo policy needs a path"),
        ("ppo:/nonexistent/model.zip", "does not exist"),
    ],
)
def test_bad_policy_specs(spec, message):
    env = gym.make(DAMPING)
    with pytest.raises(AgentError, match=message):
        make_policy(spec, env)


# -- training -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    """A PPO run of 1024 steps on short damping episodes, through the CLI."""
    base = tmp_path_factory.mktemp("train")
    hp = tr.load_hyperparams(tr.DEFAULT_CONFIG, DAMPING)
    hp.update(n_envs=2, n_steps=64, batch_size=64, n_epochs=2, eval_freq=256, eval_episodes=1, env_kwargs=SHORT)
    cfg = base / "tiny.yml"
    cfg.write_text(yaml.safe_dump({DAMPING: hp}))
    run = base / "run"
    argv = [
        "--env",
        DAMPING,
        "--config",
        str(cfg),
        "--seed",
        "1",
        "--timesteps",
        "1024",
        "--out",
        str(run),
        "--no-progress",
    ]
    assert tr.main(argv) == 0
    return run


def test_training_run_folder_is_complete(tiny_run):
    for name in (
        "model.zip",
        "best_model.zip",
        "vecnormalize.pkl",
        "best_vecnormalize.pkl",
        "evaluations.npz",
        "config.yml",
        "command.txt",
        "summary.json",
    ):
        assert (tiny_run / name).is_file(), name
    assert sorted(p.name for p in (tiny_run / "checkpoints").iterdir()) == [
        "ppo_1024_steps.zip",
        "ppo_512_steps.zip",
        "ppo_vecnormalize_1024_steps.pkl",
        "ppo_vecnormalize_512_steps.pkl",
    ]  # every 2 evaluations
    summary = json.loads((tiny_run / "summary.json").read_text())
    assert summary["timesteps"] >= 1024 and summary["env_id"] == DAMPING and not summary["interrupted"]
    evals = np.load(tiny_run / "evaluations.npz")
    assert evals["timesteps"].tolist() == [256, 512, 768, 1024]
    assert "--timesteps 1024" in (tiny_run / "command.txt").read_text()
    # config.yml is a valid --config for the same env and records what was used
    used = tr.load_hyperparams(tiny_run / "config.yml", DAMPING)
    assert used["n_timesteps"] == 1024 and used["n_envs"] == 2 and used["env_kwargs"] == SHORT


def test_trained_model_reloads_and_is_deterministic(tiny_run):
    a = ev.evaluate(DAMPING, f"ppo:{tiny_run}", episodes=1, seed=0, env_kwargs=SHORT, verbose=False)
    b = ev.evaluate(DAMPING, f"ppo:{tiny_run / 'model.zip'}", episodes=1, seed=0, env_kwargs=SHORT, verbose=False)
    assert a["records"][0]["length"] == 30
    assert a["records"][0]["mean_lift_gain"] == b["records"][0]["mean_lift_gain"]
    pol = PPOPolicy(str(tiny_run / "best_model.zip"), gym.make(DAMPING))
    assert pol.stats_path.name == "best_vecnormalize.pkl" and pol.norm_obs
    pol = PPOPolicy(str(tiny_run / "checkpoints" / "ppo_1024_steps.zip"), gym.make(DAMPING))
    assert pol.stats_path.name == "ppo_vecnormalize_1024_steps.pkl"


def test_model_for_another_env_is_refused(tiny_run, tmp_path):
    # the other id has the same spaces: the run's config.yml tells
    with pytest.raises(AgentError, match="trained on 'AirfoilFlutter-v0'.*not on 'AirfoilFlutterForcing-v0'"):
        make_policy(f"ppo:{tiny_run}", gym.make(FORCING))
    # a model file without its run folder, on an env with another observation space
    lone = tmp_path / "lone"
    lone.mkdir()
    shutil.copy(tiny_run / "model.zip", lone / "model.zip")
    with pytest.raises(AgentError, match=r"expects observations in another observation space.*\(6,\) against \(7,"):
        make_policy(f"ppo:{lone}", gym.make(DAMPING, include_lift_gain=True))
    with pytest.raises(AgentError, match=r"trained on 'AirfoilFlutter-v0' \(the model file\), not on 'AirfoilFlutterF"):
        make_policy(f"ppo:{lone}", gym.make(FORCING))  # the file itself names its env id
    # the same shapes but other bounds (a looser observation_limit): refused too (shapes alone missed it)
    with pytest.raises(AgentError, match=r"another observation space.*low bounds .*-10.0.* against .*-20.0"):
        make_policy(f"ppo:{lone}", gym.make(DAMPING, observation_limit=20.0))


def test_model_without_env_id_warns_and_is_checked_on_spaces(tiny_run, tmp_path):
    """A model file from elsewhere (no env id in it, no config.yml beside it):
    the spaces are all that can be checked, and a warning says so."""
    from stable_baselines3 import PPO

    from agents.policies import ENV_ID_ATTRIBUTE

    model = PPO.load(str(tiny_run / "model.zip"), device="cpu")
    assert getattr(model, ENV_ID_ATTRIBUTE) == DAMPING
    delattr(model, ENV_ID_ATTRIBUTE)
    bare = tmp_path / "bare"
    bare.mkdir()
    model.save(str(bare / "model.zip"))
    shutil.copy(tiny_run / "vecnormalize.pkl", bare / "vecnormalize.pkl")
    with pytest.warns(UserWarning, match="records no env id.*make sure it was trained on 'AirfoilFlutterForcing-v0'"):
        make_policy(f"ppo:{bare}", gym.make(FORCING))
    with pytest.raises(AgentError, match=r"acts in another action space.*shape \(1,\) against \(2,\)"):
        make_policy(f"ppo:{bare}", gym.make(FORCING, tangential=True))


def test_ppo_policy_normalises_with_vecnormalize(tiny_run):
    """The observation goes through the saved VecNormalize's own normalize_obs."""
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = gym.make(DAMPING, **SHORT)
    pol = PPOPolicy(str(tiny_run), env)
    vn = VecNormalize.load(str(tiny_run / "vecnormalize.pkl"), DummyVecEnv([lambda: gym.make(DAMPING, **SHORT)]))
    obs, _ = env.reset(seed=0)
    expected, _ = pol.model.predict(vn.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(pol(obs), np.clip(expected, -1, 1))
    assert not np.array_equal(vn.normalize_obs(obs), obs)  # the statistics do change the input


def test_missing_or_corrupt_checkpoint(tiny_run, tmp_path):
    env = gym.make(DAMPING)
    with pytest.raises(AgentError, match="no model.zip or best_model.zip in the folder"):
        make_policy(f"ppo:{tmp_path}", env)
    with pytest.raises(AgentError, match="is not a stable-baselines3 .zip"):
        make_policy(f"ppo:{tiny_run / 'config.yml'}", env)
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "model.zip").write_bytes(b"not a zip file")
    with pytest.raises(AgentError, match=r"could not load the PPO model .*model.zip"):
        make_policy(f"ppo:{bad}", env)
    stats = tmp_path / "stats"
    stats.mkdir()
    shutil.copy(tiny_run / "model.zip", stats / "model.zip")
    (stats / "vecnormalize.pkl").write_bytes(b"\x80\x04garbage")
    with pytest.raises(AgentError, match=r"could not read the normalisation statistics .*vecnormalize.pkl"):
        make_policy(f"ppo:{stats}", env)
    with pytest.raises(AgentError, match="checkpoint .* does not exist"):
        tr.train(
            DAMPING,
            seed=0,
            timesteps=64,
            out=str(tmp_path / "r"),
            resume=str(tmp_path / "none.zip"),
            progress_bar=False,
            overrides={"n_envs": 1, "env_kwargs": SHORT},
        )


def test_training_bad_input(tmp_path):
    with pytest.raises(AgentError, match=r"did you mean [^?]*'AirfoilFlutter-v0'"):
        tr.train("AirfoilFlutter-v9", out=str(tmp_path / "x"))
    with pytest.raises(AgentError, match="does not exist"):
        tr.train(DAMPING, config_path=tmp_path / "none.yml", out=str(tmp_path / "x"))
    cfg = tmp_path / "c.yml"
    cfg.write_text(yaml.safe_dump({FORCING: {"n_timesteps": 10}}))
    with pytest.raises(AgentError, match="has no entry for 'AirfoilFlutter-v0'"):
        tr.train(DAMPING, config_path=cfg, out=str(tmp_path / "x"))
    with pytest.raises(AgentError, match=r"env_kwargs \{'bogus': 1\} do not fit 'AirfoilFlutter-v0'"):
        tr.train(DAMPING, out=str(tmp_path / "x"), overrides={"env_kwargs": {"bogus": 1}})
    with pytest.raises(AgentError, match=r"seed must be an integer in \[0, 4294967295\] \(a 32-bit seed\), got -1"):
        tr.train(DAMPING, seed=-1, out=str(tmp_path / "x"))
    with pytest.raises(AgentError, match=r"\['frame_stack'\] are rl-zoo3 options that agents.train does not"):
        tr.train(DAMPING, out=str(tmp_path / "x"), overrides={"frame_stack": 4})
    with pytest.raises(AgentError, match="callback 'agents.callbacks.Nothing' cannot be imported"):
        tr.train(DAMPING, out=str(tmp_path / "x"), overrides={"callback": "agents.callbacks.Nothing"})
    assert not (tmp_path / "x").exists()  # refused before the run folder is made


@pytest.mark.parametrize(
    "override, message",
    [
        ({"vectorization": "subproc"}, "vectorization must be one of"),
        ({"initial_action": 2.0}, "initial_action must be a number in \\[-1, 1\\]"),
        ({"initial_action": "low"}, "initial_action must be a number"),
    ],
)
def test_training_bad_options(tmp_path, override, message):
    with pytest.raises(AgentError, match=message):
        tr.train(DAMPING, timesteps=64, out=str(tmp_path / "x"), progress_bar=False, overrides=override)


def _tiny_params(tmp_path, vectorization, **extra):
    hp = dict(n_envs=2, n_steps=32, batch_size=32, n_epochs=1, eval_freq=10_000, env_kwargs=SHORT)
    run = tr.train(
        DAMPING,
        seed=3,
        timesteps=64,
        out=str(tmp_path / vectorization),
        progress_bar=False,
        overrides=dict(hp, vectorization=vectorization, **extra),
    )
    from stable_baselines3 import PPO

    model = PPO.load(str(run / "model.zip"), device="cpu")
    return np.concatenate([p.detach().numpy().ravel() for p in model.policy.parameters()])


def test_batched_and_dummy_training_agree(tmp_path):
    """The batched vector env gives the same trajectories as single envs, so the
    same seed trains (to rounding) the same network either way."""
    a = _tiny_params(tmp_path, "batched")
    b = _tiny_params(tmp_path, "dummy")
    assert np.max(np.abs(a - b)) < 1e-5 * np.max(np.abs(a))


def test_initial_action_sets_the_policy_mean(tmp_path):
    from stable_baselines3 import PPO

    from agents.callbacks import InitialAction

    env = gym.make(DAMPING, **SHORT)
    obs = np.random.default_rng(0).normal(size=(50, env.observation_space.shape[0])).astype(np.float32)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=32, n_epochs=1, device="cpu", seed=0)
    before, _ = model.predict(obs, deterministic=True)
    assert np.all(np.abs(before) < 0.1)  # SB3's start: mean action ~0, a half-strength damper
    # the callback sets it when training starts (the first update moves it a little)
    model.learn(total_timesteps=1, callback=InitialAction(-1.0))
    mean, _ = model.predict(obs, deterministic=True)
    assert np.all(np.abs(mean + 1.0) < 0.1)  # the output layer's weights start at gain 0.01
    # a resumed run (steps already taken) is left alone
    bias = model.policy.action_net.bias.detach().clone()
    cb = InitialAction(1.0)
    cb.init_callback(model)
    cb.on_training_start({}, {})
    assert model.policy.action_net.bias.detach().equal(bias)
    with pytest.raises(ValueError, match=r"InitialAction value must be a number in \[-1, 1\], got 2"):
        InitialAction(2)


def test_resume_from_checkpoint(tiny_run, tmp_path):
    ckpt = tiny_run / "checkpoints" / "ppo_1024_steps.zip"
    hp = tr.load_hyperparams(tiny_run / "config.yml", DAMPING)
    cfg = tmp_path / "c.yml"
    cfg.write_text(yaml.safe_dump({DAMPING: hp}))
    run = tr.train(
        DAMPING,
        config_path=cfg,
        seed=1,
        timesteps=128,
        out=str(tmp_path / "resumed"),
        resume=str(ckpt),
        progress_bar=False,
    )
    summary = json.loads((run / "summary.json").read_text())
    assert summary["timesteps"] >= 1024 + 128 and summary["resumed_from"] == str(ckpt)


# -- rl-zoo3 ---------------------------------------------------------------------------


def test_rl_zoo3_trains_with_our_hyperparameter_file(tmp_path):
    """rl-zoo3 reads agents/hyperparams/ppo.yml as it is (zoo keys: n_envs,
    normalize, policy_kwargs, callback) and trains one rollout of 16 x 256 steps;
    the model it saves loads as a ppo: policy with its statistics and env id."""
    pytest.importorskip("rl_zoo3")
    import subprocess

    cmd = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        "ppo",
        "--env",
        DAMPING,
        "--gym-packages",
        "flutter_env",
        "--conf-file",
        str(ROOT / "agents" / "hyperparams" / "ppo.yml"),
        "-n",
        "4096",
        "--seed",
        "0",
        "--log-folder",
        str(tmp_path),
        "--env-kwargs",
        "substeps:2",
        "max_episode_steps:64",
        "--eval-freq",
        "-1",
        "--save-freq",
        "-1",
    ]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "Normalization activated: {'norm_obs': True, 'norm_reward': True, 'gamma': 0.99}" in done.stdout
    run = tmp_path / "ppo" / f"{DAMPING}_1"
    model_file = run / f"{DAMPING}.zip"
    assert model_file.is_file() and (run / DAMPING / "vecnormalize.pkl").is_file()
    env = gym.make(DAMPING, substeps=2, max_episode_steps=64)
    pol = PPOPolicy(str(model_file), env)
    assert pol.trained_env_id == DAMPING  # from the zoo run's args.yml
    assert pol.stats_path == run / DAMPING / "vecnormalize.pkl" and pol.norm_obs
    assert pol.model.num_timesteps == 4096
    # the zoo ran our InitialAction callback: one update later the mean action is still near a = -1
    obs = np.random.default_rng(0).normal(size=(50, 6)).astype(np.float32)
    mean, _ = pol.model.predict(obs, deterministic=True)
    assert np.all(np.abs(mean + 1.0) < 0.2)
    with pytest.raises(AgentError, match="trained on 'AirfoilFlutter-v0' \\(its run folder\\)"):
        PPOPolicy(str(model_file), gym.make(FORCING))


# -- shipped agents ---------------------------------------------------------------------


PRETRAINED = ROOT / "agents" / "pretrained"


@pytest.mark.slow
@pytest.mark.parametrize("env_id", [DAMPING, FORCING, "AirfoilFlutter-v1", "AirfoilFlutterForcing-v1"])
def test_pretrained_agent_reproduces_its_evaluation(env_id):
    folder = PRETRAINED / env_id
    recorded = json.loads((folder / "evaluation.json").read_text())
    assert recorded["env_id"] == env_id and recorded["episodes"] >= 20
    got = ev.evaluate(env_id, f"ppo:{folder}", episodes=2, seed=recorded["seed"], verbose=False)
    for mine, theirs in zip(got["records"], recorded["records"][:2], strict=True):
        assert mine["seed"] == theirs["seed"]
        assert mine["length"] == theirs["length"]
        # The gain (L̄ - L0)/|L0| is a difference of O(1) terms, so its rounding scales with 1, not
        # with the (small) gain, and the closed loop (the policy reads float32 observations)
        # carries a rounding difference through the episode. The bound is empirical: with the
        # same code, another host's compiled kernels gave gains 1e-13-3e-13 apart for the v0 and
        # v1 ids and up to 5.1e-11 for AirfoilFlutterForcing-v1 (the numpy engine against the
        # compiled one: up to 2e-12). 1e-9 is 20x the largest: any change that moves an
        # episode's mean lift by more than 1e-9 of L0 still fails here.
        assert mine["mean_lift_gain"] == pytest.approx(theirs["mean_lift_gain"], rel=0, abs=1e-9)


V2_SHIPPED = [
    ("AirfoilFlutterForcing-v2", "ppo", "AirfoilFlutterForcing-v2"),
    ("AirfoilFlutterForcing-v2", "sac", "AirfoilFlutterForcing-v2-sac"),
    ("AirfoilFlutter-v2", "ppo", "AirfoilFlutter-v2"),
    ("AirfoilFlutter-v2", "sac", "AirfoilFlutter-v2-sac"),
]


@pytest.mark.slow
@pytest.mark.parametrize("env_id, algo, folder", V2_SHIPPED, ids=[f for _, _, f in V2_SHIPPED])
def test_pretrained_v2_agent_reproduces_its_protocol_evaluation(env_id, algo, folder):
    """The v2 agents shipped by scripts/ship_v2_agents.py: their first two protocol episodes again.
    The reward adds the fatigue (a variance of O(0.1) rad samples) to the lift gain: the same
    rounding argument as above, bound 1e-9."""
    path = PRETRAINED / folder
    recorded = json.loads((path / "evaluation.json").read_text())
    assert recorded["env_id"] == env_id and recorded["episodes"] == 100 and recorded["seed"] == 10000
    got = ev.evaluate(env_id, f"{algo}:{path}", episodes=2, seed=recorded["seed"], verbose=False)
    for mine, theirs in zip(got["records"], recorded["records"][:2], strict=True):
        assert mine["seed"] == theirs["seed"] and mine["length"] == theirs["length"]
        assert mine["mean_reward"] == pytest.approx(theirs["mean_reward"], rel=0, abs=1e-9)
        assert mine["mean_fatigue"] == pytest.approx(theirs["mean_fatigue"], rel=0, abs=1e-9)
