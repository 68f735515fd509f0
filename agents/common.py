"""Shared pieces of the agents' commands: the env ids they accept, making an env from
an id and keyword arguments, and the checks of command-line arguments (every failure an
:class:`~agents.errors.AgentError` naming the argument).

The policies are in :mod:`agents.policies` (``make_policy`` turns a specification string
into a callable obs -> action).
"""

from __future__ import annotations

import argparse
import difflib
import importlib
import json
import os
import sys
import warnings
from pathlib import Path

import gymnasium as gym

import flutter_env  # noqa: F401  (registers the ids)
from flutter_env.errors import SimulationError

from .errors import AgentError

ENV_IDS = (
    "AirfoilFlutter-v0",
    "AirfoilFlutterForcing-v0",
    "AirfoilFlutter-v1",
    "AirfoilFlutterForcing-v1",
    "AirfoilFlutter-v2",
    "AirfoilFlutterForcing-v2",
)
#: The env classes every id the agents accept must make (the paper's model, v0; the typical
#: section, v1; the section over the flight envelope, v2).
ENTRY_POINTS = tuple(env for env, _ in flutter_env.ENTRY_POINTS.values())


def flutter_env_ids() -> list[str]:
    """Every registered id whose entry point is one of flutter-env's env classes
    (the built-in ids first, then any registered by the user)."""
    extra = sorted(k for k, spec in gym.registry.items() if spec.entry_point in ENTRY_POINTS and k not in ENV_IDS)
    return list(ENV_IDS) + extra


def check_env_id(env_id: str) -> str:
    """Return ``env_id`` if it is a registered flutter-env environment, else raise
    with close matches (an id of another package, e.g. CartPole-v1, is refused:
    the agents read flutter-env's observations, actions and infos)."""
    if not isinstance(env_id, str):
        raise AgentError(f"an environment id must be a string, got {env_id!r}")
    ours = flutter_env_ids()
    if env_id in ours:
        return env_id
    if env_id in gym.registry:
        raise AgentError(
            f"{env_id!r} is not a flutter-env environment (its entry point is"
            f" {gym.registry[env_id].entry_point!r}); flutter-env provides {', '.join(ours)}"
        )
    close = difflib.get_close_matches(env_id, ours, n=3, cutoff=0.5)
    hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    raise AgentError(f"unknown environment id {env_id!r}{hint} (flutter-env provides {', '.join(ours)})")


#: Gymnasium's note when an older version of a registered id is made
OUT_OF_DATE = r".*is out of date\. You should consider upgrading to version"
_told: set = set()


def quiet_version_notes() -> None:
    """Gymnasium warns at every ``make`` of an id whose newer version is registered (v0 beside
    v1): the commands say once what the versions are instead of repeating its warning."""
    warnings.filterwarnings("ignore", message=OUT_OF_DATE, category=DeprecationWarning)


def _version_note(env_id: str) -> None:
    if env_id in _told or "PYTEST_CURRENT_TEST" in os.environ:
        return
    if env_id.endswith("-v0"):
        what = "the paper's model, kept for its reproduction; -v1 is another model"
    elif env_id == "AirfoilFlutterForcing-v1":
        what = "the fixed-speed task of the v1 control study; -v2 is the flight-envelope task"
    elif env_id == "AirfoilFlutter-v1":
        what = "the segment damper of the v1 control study; -v2 is the flap's hinge damper over the flight envelope"
    else:
        return
    _told.add(env_id)
    print(
        f"note: {env_id} is {what} (Gymnasium calls the older version out of date: CHANGELOG.md, 'Version policy')",
        file=sys.stderr,
    )


def make_env(env_id: str, env_kwargs: dict | None = None) -> gym.Env:
    """``gym.make`` of a checked id; bad keyword arguments raise AgentError naming them."""
    check_env_id(env_id)
    quiet_version_notes()
    _version_note(env_id)
    kwargs = {} if env_kwargs is None else env_kwargs
    if not isinstance(kwargs, dict):
        raise AgentError(f"env_kwargs must be a dict of keyword arguments, got {kwargs!r}")
    try:
        return gym.make(env_id, **kwargs)
    except TypeError as exc:  # an unknown keyword: gym.make passes them to the class
        raise AgentError(f"env_kwargs {kwargs!r} do not fit {env_id!r}: {exc}") from None
    except ValueError as exc:  # a bad value: the env's own message names it
        raise AgentError(f"env_kwargs for {env_id!r}: {exc}") from None
    except SimulationError as exc:  # a configuration without a model to run (e.g. no static equilibrium)
        raise AgentError(f"env_kwargs for {env_id!r} give no environment to run: {exc}") from None


def parse_env_kwargs(text: str, flag: str = "--env-kwargs") -> dict:
    """The JSON object given to a command-line ``flag``, or AgentError naming the flag."""
    try:
        kwargs = json.loads(text)
    except json.JSONDecodeError as exc:
        raise AgentError(f"{flag} must be a JSON object, e.g. '{{\"U_inf\": 1.2}}'; got {text!r} ({exc})") from None
    if not isinstance(kwargs, dict):
        raise AgentError(f"{flag} must be a JSON object, got {text!r}")
    return kwargs


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0 (seeds, counts)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


#: The largest seed: numpy's and stable-baselines3's seeds are 32-bit.
MAX_SEED = 2**32 - 1


def seed_int(text: str) -> int:
    """argparse type: a seed, an integer in [0, 2^32 - 1]."""
    value = nonnegative_int(text)
    if value > MAX_SEED:
        raise argparse.ArgumentTypeError(f"must be an integer in [0, {MAX_SEED}] (a 32-bit seed), got {text!r}")
    return value


def check_writable(path, flag: str) -> Path:
    """Refuse, before any work, an output file that cannot be written: its folder
    missing or read-only, or the path a folder or a read-only file."""
    p = Path(path)
    folder = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise AgentError(f"{flag} {str(p)!r} is a folder, not a file")
    if not folder.is_dir():
        raise AgentError(f"{flag} {str(p)!r}: the folder {str(folder)!r} does not exist")
    if not os.access(folder, os.W_OK | os.X_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise AgentError(f"{flag} {str(p)!r} is not writable")
    return p


def check_writable_folder(path, flag: str) -> Path:
    """Refuse, before any work, an output folder that cannot be made or written."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise AgentError(f"{flag} {str(p)!r} exists and is not a folder")
    existing = p
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        raise AgentError(f"{flag} {str(p)!r} cannot be made: {str(existing)!r} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise AgentError(f"{flag} {str(p)!r} cannot be written (no write access to {str(existing)!r})")
    return p


#: names that lived here before 0.2 (CHANGELOG.md): name -> their module now
_MOVED = {
    "AgentError": "agents.errors",
    **{
        name: "agents.policies"
        for name in (
            "ALGORITHMS",
            "ENV_ID_ATTRIBUTE",
            "OBS_PER_POINT",
            "FeedbackPolicy",
            "PPOPolicy",
            "make_policy",
            "neutral_action",
            "parse_feedback",
            "resolve_model_path",
        )
    },
}


def __getattr__(name):
    if name in _MOVED:
        warnings.warn(
            f"agents.common.{name} has moved to {_MOVED[name]}.{name}; the old name goes in the next release"
            " (CHANGELOG.md)",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module 'agents.common' has no attribute {name!r}")
