"""Train a PPO controller (stable-baselines3) on a flutter-env environment.

    python -m agents.train --env AirfoilFlutter-v0 [--config agents/hyperparams/ppo.yml] \
        [--seed S] [--timesteps N] [--out runs/NAME] [--resume CHECKPOINT.zip]

The run folder keeps: model.zip (final), best_model.zip + best_vecnormalize.pkl (best evaluation),
vecnormalize.pkl (observation/reward normalisation), evaluations.npz,
checkpoints/, tb/ (TensorBoard), config.yml (the exact hyperparameters),
command.txt (the command line), training_curve.png and summary.json.
Ctrl-C saves the model and statistics before exiting (a process started
in the background with ``&`` ignores SIGINT: stop it with ``kill -INT`` only
if it was started in the foreground, else the run keeps only best_model.zip).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from .common import AgentError, check_env_id, resolve_model_path

__all__ = ["load_hyperparams", "train", "main"]

DEFAULT_CONFIG = Path(__file__).with_name("hyperparams") / "ppo.yml"


def load_hyperparams(path, env_id: str) -> dict:
    import yaml

    p = Path(path)
    if not p.exists():
        raise AgentError(f"hyperparameter file {str(p)!r} does not exist")
    with open(p) as fh:
        data = yaml.safe_load(fh) or {}
    if env_id not in data:
        raise AgentError(f"{str(p)!r} has no entry for {env_id!r} (it has {', '.join(map(repr, data)) or 'none'})")
    return dict(data[env_id])


VECTORIZATIONS = ("batched", "dummy")


def _make_vec(env_id, n_envs, seed, env_kwargs, vectorization="dummy"):
    """SB3 VecEnv of ``n_envs`` envs; env j's first reset is seeded ``seed + j``.

    ``"batched"``: flutter-env's AirfoilFlutterVectorEnv (all envs in shared array
    operations, the same trajectories as single envs, ~3x the throughput at 16
    envs) behind a VecMonitor; ``"dummy"``: SB3's DummyVecEnv of Monitor-wrapped
    single envs.
    """
    if vectorization == "batched":
        from stable_baselines3.common.vec_env import VecMonitor

        from flutter_env.envs import make_sb3_vec_env

        return VecMonitor(make_sb3_vec_env(env_id, n_envs=n_envs, seed=seed, **env_kwargs))
    from stable_baselines3.common.env_util import make_vec_env

    return make_vec_env(env_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs)


def _make_eval_env(env_id, seed, env_kwargs, vectorization):
    """One single (un-batched) env for EvalCallback, wrapped like the training env:
    SB3 copies the normalisation statistics by walking both wrapper stacks in step."""
    if vectorization == "batched":
        import gymnasium as gym
        from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

        env = VecMonitor(DummyVecEnv([lambda: gym.make(env_id, **env_kwargs)]))
        env.seed(seed)
        return env
    return _make_vec(env_id, 1, seed, env_kwargs, vectorization)


def _set_initial_action(model, value: float) -> None:
    """Start the policy's mean action near ``value`` in every state: set the bias
    of the last layer (its weights keep SB3's small initialisation, gain 0.01),
    e.g. -1, the damping env's no-control action, so that exploration starts
    from the uncontrolled flutter rather than from a half-strength damper."""
    import torch

    with torch.no_grad():
        model.policy.action_net.bias.fill_(value)


def _plot_curve(run: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    f = run / "evaluations.npz"
    if not f.exists():
        return
    d = np.load(f)
    r = d["results"]
    steps = d["timesteps"]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    m, s = r.mean(axis=1), r.std(axis=1)
    ax.plot(steps, m, "o-", ms=3)
    ax.fill_between(steps, m - s, m + s, alpha=0.25)
    ax.set_xlabel("environment steps")
    ax.set_ylabel("evaluation return\n(sum of rewards per episode)")
    ax.set_title(f"{run.name}: deterministic policy, mean ± sd over {r.shape[1]} episodes", fontsize=9)
    fig.tight_layout()
    fig.savefig(run / "training_curve.png", dpi=100)
    plt.close(fig)


def train(
    env_id: str,
    config_path=DEFAULT_CONFIG,
    seed: int = 0,
    timesteps: int | None = None,
    out: str | None = None,
    resume: str | None = None,
    progress_bar: bool = True,
    overrides: dict | None = None,
    argv=None,
) -> Path:
    """Train PPO and return the run folder."""
    import yaml
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback, CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecNormalize

    check_env_id(env_id)
    hp = load_hyperparams(config_path, env_id)
    if overrides:
        hp.update(overrides)
    n_timesteps = int(timesteps if timesteps is not None else hp.pop("n_timesteps", 100_000))
    hp.pop("n_timesteps", None)
    if n_timesteps < 1:
        raise AgentError(f"timesteps must be positive, got {n_timesteps}")
    n_envs = int(hp.pop("n_envs", 4))
    env_kwargs = dict(hp.pop("env_kwargs", {}) or {})
    norm = dict(hp.pop("normalize", {"norm_obs": True, "norm_reward": True}) or {})
    eval_freq = int(hp.pop("eval_freq", 5_000))
    eval_episodes = int(hp.pop("eval_episodes", 5))
    initial_action = hp.pop("initial_action", None)
    if initial_action is not None and not (
        isinstance(initial_action, (int, float)) and not isinstance(initial_action, bool) and -1 <= initial_action <= 1
    ):
        raise AgentError(f"initial_action must be a number in [-1, 1] or null, got {initial_action!r}")
    vectorization = hp.pop("vectorization", "batched")
    if vectorization not in VECTORIZATIONS:
        raise AgentError(f"vectorization must be one of {VECTORIZATIONS}, got {vectorization!r}")
    policy = hp.pop("policy", "MlpPolicy")
    policy_kwargs = hp.pop("policy_kwargs", None)  # a mapping, e.g. {net_arch: [64, 64]}
    if policy_kwargs is not None and not isinstance(policy_kwargs, dict):
        raise AgentError(f"policy_kwargs must be a mapping, got {policy_kwargs!r}")

    run = Path(out) if out else Path("runs") / f"{env_id}_seed{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
    run.mkdir(parents=True, exist_ok=True)
    # the same layout as the input file: ``--config RUN/config.yml`` repeats the run
    used = {
        "n_timesteps": n_timesteps,
        "n_envs": n_envs,
        "policy": policy,
        "policy_kwargs": policy_kwargs,
        "env_kwargs": env_kwargs,
        "normalize": norm,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "vectorization": vectorization,
        "initial_action": initial_action,
        **hp,
    }
    with open(run / "config.yml", "w") as fh:
        fh.write(f"# PPO run of {env_id}, seed {seed} (see command.txt)\n")
        yaml.safe_dump({env_id: used}, fh, sort_keys=False, default_flow_style=None)
    cmd = "python -m agents.train " + " ".join(shlex.quote(a) for a in (argv if argv is not None else sys.argv[1:]))
    (run / "command.txt").write_text(cmd + "\n")

    venv = _make_vec(env_id, n_envs, seed, env_kwargs, vectorization)
    eval_env = _make_eval_env(env_id, seed + 10_000, env_kwargs, vectorization)
    if resume:
        rpath = Path(resume)
        if not rpath.exists():
            raise AgentError(f"checkpoint {str(rpath)!r} does not exist")
        rpath, stats = resolve_model_path(str(rpath))
        if stats is None:
            raise AgentError(f"no VecNormalize statistics next to the checkpoint {str(rpath)!r}")
        try:
            venv = VecNormalize.load(str(stats), venv)
        except Exception as exc:
            raise AgentError(f"could not load the statistics {str(stats)!r}: {type(exc).__name__}: {exc}") from exc
        try:
            model = PPO.load(str(rpath), env=venv, device="cpu", tensorboard_log=str(run / "tb"))
        except Exception as exc:
            raise AgentError(f"could not load the checkpoint {str(rpath)!r}: {type(exc).__name__}: {exc}") from exc
        if model.observation_space.shape != venv.observation_space.shape:
            raise AgentError(
                f"checkpoint {str(rpath)!r} expects observations of shape {model.observation_space.shape},"
                f" {env_id!r} gives {venv.observation_space.shape}"
            )
    else:
        venv = VecNormalize(venv, gamma=hp.get("gamma", 0.99), **norm)
        model = PPO(
            policy,
            venv,
            seed=seed,
            verbose=0,
            device="cpu",
            tensorboard_log=str(run / "tb"),
            policy_kwargs=policy_kwargs,
            **hp,
        )
        if initial_action is not None:
            _set_initial_action(model, float(initial_action))
    eval_env = VecNormalize(eval_env, training=False, norm_reward=False, norm_obs=norm.get("norm_obs", True))

    class _SaveBestStats(BaseCallback):
        """Save the normalisation statistics with each new best model (best_vecnormalize.pkl)."""

        def _on_step(self) -> bool:
            venv.save(str(run / "best_vecnormalize.pkl"))
            return True

    callbacks = CallbackList(
        [
            EvalCallback(
                eval_env,
                best_model_save_path=str(run),
                log_path=str(run),
                eval_freq=max(eval_freq // n_envs, 1),
                n_eval_episodes=eval_episodes,
                deterministic=True,
                callback_on_new_best=_SaveBestStats(),
            ),
            CheckpointCallback(
                save_freq=max(eval_freq * 2 // n_envs, 1),
                save_path=str(run / "checkpoints"),
                name_prefix="ppo",
                save_vecnormalize=True,
            ),
        ]
    )
    if progress_bar:
        try:
            import rich  # noqa: F401
            import tqdm  # noqa: F401
        except ImportError:
            progress_bar = False
    t0 = time.perf_counter()
    interrupted = False
    try:
        model.learn(
            total_timesteps=n_timesteps, callback=callbacks, progress_bar=progress_bar, reset_num_timesteps=not resume
        )
    except KeyboardInterrupt:
        interrupted = True
        print("\ninterrupted: saving the model and statistics", file=sys.stderr)
    wall = time.perf_counter() - t0
    model.save(str(run / "model.zip"))
    venv.save(str(run / "vecnormalize.pkl"))
    summary = {
        "env_id": env_id,
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_time_s": wall,
        "interrupted": interrupted,
        "n_envs": n_envs,
        "resumed_from": str(resume) if resume else None,
    }
    ev = run / "evaluations.npz"
    if ev.exists():
        d = np.load(ev)
        summary["evaluations"] = {
            "timesteps": d["timesteps"].tolist(),
            "mean_return": d["results"].mean(axis=1).tolist(),
        }
    (run / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    _plot_curve(run)
    venv.close()
    eval_env.close()
    print(f"run folder: {run}  ({model.num_timesteps} steps in {wall:.0f} s)")
    return run


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="flutter-env-train", description=__doc__.split("\n\n")[0])
    ap.add_argument("--env", default="AirfoilFlutter-v0")
    ap.add_argument("--config", default=str(DEFAULT_CONFIG), help="hyperparameters YAML keyed by env id")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--timesteps", type=int, default=None, help="override n_timesteps of the config")
    ap.add_argument("--out", default=None, help="run folder (default runs/<env>_seed<S>_<time>)")
    ap.add_argument("--resume", default=None, help="a checkpoint .zip to continue from")
    ap.add_argument("--no-progress", action="store_true")
    args = ap.parse_args(argv)
    try:
        train(
            args.env,
            args.config,
            args.seed,
            args.timesteps,
            args.out,
            args.resume,
            progress_bar=not args.no_progress,
            argv=argv if argv is not None else sys.argv[1:],
        )
    except AgentError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
