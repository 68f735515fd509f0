"""Gusts in the v1 envs (flutter_env.envs.gusts): the arguments, reproducibility from the
seed, the info and the preview sensor, the still air before a discrete gust, the rolling
turbulence record, and the vector env against single envs."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import flutter_env  # noqa: F401
from flutter_env.envs.gusts import EpisodeGust, check_gust
from flutter_env.envs.v1 import SectionFlutterEnv

EPISODE = 800.0  # the registered v1 episode: 400 control steps of 2 time units


@pytest.mark.parametrize(
    ("gust", "options", "message"),
    [
        ("gusty", None, r"gust must be one of \('dryden', 'von_karman', 'one_minus_cosine'\), got 'gusty'"),
        ("dryden", {"intensity": -0.01}, r"gust_options\['intensity'\] must lie in \[0, 0.1\], got -0.01"),
        ("dryden", {"intensity": math.nan}, r"gust_options\['intensity'\] must be finite, got nan"),
        ("von_karman", {"scale_length": 0.0}, r"gust_options\['scale_length'\] must lie in \[1, 10000\]"),
        ("von_karman", {"scale_length": "10"}, r"gust_options\['scale_length'\] must be a real number"),
        ("one_minus_cosine", {"H_range": (0.0, 5.0)}, r"gust_options\['H_range'\]\[0\] must lie in \[0.5, 10000\]"),
        ("one_minus_cosine", {"H_range": (5.0, 500.0)}, r"H = 500.*longer than the episode \(800 time units\)"),
        ("one_minus_cosine", {"H_range": (20.0, 5.0)}, r"gust_options\['H_range'\] must have low <= high"),
        ("one_minus_cosine", {"start_range": (0.0, 900.0)}, r"reaches past the episode's end"),
        ("one_minus_cosine", {"amplitude": 0.0}, r"amplitude'\] must be nonzero"),
        ("dryden", {"H_range": (1.0, 2.0)}, r"gust_options \['H_range'\] are not parameters of gust='dryden'"),
        ("dryden", {"preview": -1.0}, r"gust_options\['preview'\] must lie in \[0, 100\]"),
        (None, {"intensity": 0.01}, r"given without a gust"),
        ("dryden", [("intensity", 0.01)], r"gust_options must be a dict"),
    ],
)
def test_bad_gust_arguments_are_refused_naming_them(gust, options, message):
    with pytest.raises(ValueError, match=message):
        check_gust(gust, options, EPISODE)
    with pytest.raises(ValueError, match=message):  # and by the env, before any work
        SectionFlutterEnv(gust=gust, gust_options=options, _batch=False)


def test_without_a_gust_the_env_is_unchanged():
    env = gym.make("AirfoilFlutter-v1")
    obs, info = env.reset(seed=0)
    assert obs.shape == (16,) and "gust_velocity" not in info
    _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
    assert "gust_velocity" not in info


def _gusts(env, steps, action=0.0):
    out = []
    for _ in range(steps):
        obs, _, term, trunc, info = env.step(np.full(1, action, dtype=np.float32))
        out.append((obs.copy(), info.get("gust_velocity"), info["lift"]))
        assert not (term or trunc)
    return out


def test_turbulence_is_reproducible_from_the_seed_and_changes_with_it():
    a, b, c = (gym.make("AirfoilFlutterForcing-v1", gust="von_karman") for _ in range(3))
    a.reset(seed=5)
    b.reset(seed=5)
    c.reset(seed=6)
    ra, rb, rc = (_gusts(e, 30) for e in (a, b, c))
    np.testing.assert_array_equal([x[1] for x in ra], [x[1] for x in rb])
    np.testing.assert_array_equal(np.array([x[0] for x in ra]), np.array([x[0] for x in rb]))
    assert not np.allclose([x[1] for x in ra], [x[1] for x in rc])
    # the gust is felt: the lift differs from the still-air run of the same start
    d = gym.make("AirfoilFlutterForcing-v1")
    d.reset(seed=5)
    rd = _gusts(d, 30)
    assert np.max(np.abs(np.array([x[2] for x in ra]) - [x[2] for x in rd])) > 1e-3


def test_the_preview_sensor_reads_the_gust_that_reaches_the_midchord_later():
    """The frozen field: the reading p upstream of the leading edge reaches the mid-chord
    (b aft of it) (p + b)/U∞ later; p = 3 b is two control steps (2 × 20 × 0.1)."""
    env = gym.make("AirfoilFlutterForcing-v1", gust="dryden", gust_options={"preview": 3.0, "intensity": 0.02})
    obs, info = env.reset(seed=2)
    assert obs.shape == (17,)
    rec = _gusts(env, 20)
    preview = np.array([obs[-1]] + [x[0][-1] for x in rec])  # over the intensity
    mid = np.array([info["gust_velocity"]] + [x[1] for x in rec])
    np.testing.assert_allclose(preview[:-2] * 0.02, mid[2:], rtol=0, atol=1e-6)  # float32 observations
    assert np.std(mid) > 0.005


def test_a_discrete_gust_leaves_the_air_still_until_it_arrives():
    opts = {"start_range": (20.0, 20.0), "H_range": (10.0, 10.0), "amplitude": 0.03}
    a = gym.make("AirfoilFlutterForcing-v1", gust="one_minus_cosine", gust_options=opts)
    b = gym.make("AirfoilFlutterForcing-v1")
    a.reset(seed=1)
    b.reset(seed=1)
    ra, rb = _gusts(a, 30), _gusts(b, 30)
    # its front reaches the leading edge at t = 20 (control step 10); until then the same run, to the bit
    for k in range(10):
        np.testing.assert_array_equal(ra[k][0], rb[k][0])
        assert ra[k][1] == 0.0
    w = np.array([x[1] for x in ra])
    # at the mid-chord: 0.03 (1 − cos(π d/H))/2, d = t − 20 − 1, over 0 ≤ d ≤ 20
    t = 2.0 * np.arange(1, 31)
    d = t - 21.0
    expected = np.where((d >= 0) & (d <= 20), 0.015 * (1 - np.cos(np.pi * d / 10.0)), 0.0)
    np.testing.assert_allclose(w, expected, rtol=0, atol=1e-12)
    assert max(abs(ra[k][2] - rb[k][2]) for k in range(12, 30)) > 1e-3


def test_the_turbulence_record_rolls_without_changing_the_field():
    g = EpisodeGust(
        "von_karman",
        check_gust("von_karman", {"preview": 5.0}, EPISODE),
        U=1.0,
        dt=0.1,
        x_le=0.0,
        x_te=2.0,
    )
    rng = np.random.default_rng(0)
    g.reset(rng, t_start=100.0)
    X = np.linspace(-5.0, 2.0, 15)
    values = {}
    t = 100.0
    sizes = []
    for _ in range(40):  # 40 steps of 20 time units: the record rolls several times
        t_next = t + 20.0
        # (the record reaches the preview sensor 5 upstream at t, with a margin of 2)
        before = {tt: g.gust.velocity(X, tt, 1.0) for tt in np.linspace(t, t + 2.0, 3)}
        g.ahead(t, t_next)
        for tt, v in before.items():  # what was in the record is unchanged by the roll
            np.testing.assert_array_equal(g.gust.velocity(X, tt, 1.0), v)
        values[t] = g.velocity(-5.0, t_next)
        sizes.append(g.gust.samples.size)
        t = t_next
    assert max(sizes) < 3 * 4096 and len(set(sizes)) > 1  # bounded memory, and it did roll
    # the record still reaches behind the trailing edge (chord 2, margin 2) at the last t, and
    # what the trailing edge passed more than two chunks ago is gone
    passed = (t - 100.0) - 4.0
    assert passed - 2 * 4096 * 0.1 <= g.gust.origin <= passed


def test_the_turbulence_has_the_intensity_asked_for():
    """σ_w/U∞ = 0.02 over 40 records of 100 L/U∞ (the von Kármán filter's variance is 0.9623 σ²)."""
    par = check_gust("dryden", {"intensity": 0.02, "scale_length": 10.0}, EPISODE)
    w = []
    for seed in range(40):
        g = EpisodeGust("dryden", par, U=1.0, dt=0.1, x_le=0.0, x_te=2.0)
        g.reset(np.random.default_rng(seed), t_start=0.0)
        g.ahead(0.0, 1000.0)
        d = g.gust.origin + g.gust.spacing * np.arange(g.gust.samples.size)
        w.append(g.gust.samples[(d > 10.0) & (d < 1010.0)])  # past the fade-in
    std = np.std(np.concatenate(w))
    # 4000 L/U of record: the standard error of σ is about 2 %
    assert std == pytest.approx(0.02, rel=0.08)


def test_the_vector_env_equals_single_envs_in_turbulence():
    N = 3
    venv = gym.make_vec("AirfoilFlutterForcing-v1", num_envs=N, vectorization_mode="vector_entry_point", gust="dryden")
    obs, infos = venv.reset(seed=[10, 11, 12])
    singles = [gym.make("AirfoilFlutterForcing-v1", gust="dryden") for _ in range(N)]
    s_obs = [e.reset(seed=10 + j)[0] for j, e in enumerate(singles)]
    np.testing.assert_array_equal(obs, np.array(s_obs))
    rng = np.random.default_rng(0)
    for _ in range(8):
        acts = rng.uniform(-1, 1, (N, 1)).astype(np.float32)
        obs, r, _, _, infos = venv.step(acts)
        for j, e in enumerate(singles):
            o, rj, _, _, ij = e.step(acts[j])
            np.testing.assert_allclose(obs[j], o, rtol=0, atol=1e-6)
            assert infos["gust_velocity"][j] == ij["gust_velocity"]
    venv.close()
