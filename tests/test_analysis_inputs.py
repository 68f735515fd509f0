"""Bad input to the typical-section analyses: a clear error naming the argument, never
a NaN that travels on, never unbounded work.

Property tests (hypothesis) over any input — floats with ±inf, NaN, huge, tiny and
negative values, integers, booleans, strings, None, complex numbers:

* the circulation and indicial functions (C(k), C_J(k), Φ(s) and Jones's Φ) either
  refuse the input with a ValueError naming it or return finite values, and accept
  exactly the documented inputs;
* the expensive analyses only have their argument checks exercised: the entry points
  of the real work (the p-k loop, the time integrations, the panel model) are replaced
  by a sentinel, so an input outside its documented range must be refused, with its
  name in the message, before the sentinel is reached, and within the deadline.

Then the reproducers of the hardening issue, each with its message and time.
"""

from __future__ import annotations

import dataclasses
import math
import re
import time
from datetime import timedelta
from importlib import import_module

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.special import hankel2e

from flutter_env._checks import MAX_STEPS_PER_CALL
from flutter_env.analysis.panel_loads import harmonic_run
from flutter_env.analysis.panel_section import panel_flutter_speed, panel_section_lco, section_growth_rate
from flutter_env.analysis.section import flutter_speed, typical_section_flutter, typical_section_lco
from flutter_env.geometry import thin_section
from flutter_env.structure.section import SectionParameters
from flutter_env.theory.jones import jones_circulation_function
from flutter_env.theory.section_lco import harmonic_balance_lco, lco_sweep, section_lco
from flutter_env.theory.theodorsen import theodorsen_function
from flutter_env.theory.wagner import jones_wagner_function, wagner_function

# the modules themselves (the packages export functions of the same names)
panel_loads = import_module("flutter_env.analysis.panel_loads")
panel_section = import_module("flutter_env.analysis.panel_section")
section_lco_module = import_module("flutter_env.theory.section_lco")
theodorsen_module = import_module("flutter_env.theory.theodorsen")

LPW = SectionParameters.lee_price_wong()
CUBIC = SectionParameters.lee_price_wong(beta_alpha=3.0)
SECTION = dict(a=-0.5, x_alpha=0.25, r_alpha2=0.25, sigma=0.2, mu=100.0)
UF = 6.2851  # Jones's U_F of LPW (its panel model's is within a few percent)
AIRFOIL = thin_section(2, 40)

CHECKS = settings(
    max_examples=60,
    deadline=timedelta(milliseconds=5000),  # the bound; the work itself takes minutes
    suppress_health_check=[HealthCheck.too_slow],
    derandomize=True,
)

# -- any input -----------------------------------------------------------------------

SPECIAL = st.sampled_from(
    [0, 0.0, -0.0, 1, -1, 2, 1e-310, 5e-324, 1e-300, 1e300, -1e300, 1.7e308, 10**300, math.inf, -math.inf]
    + [math.nan, np.float64(math.nan), np.float32(0.5), np.int64(3), np.bool_(True), "1", "", b"1", [1.0], 1 + 0j]
)
ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-50, max_value=50),
    st.floats(min_value=-1e-2, max_value=1e-2),
    st.integers(min_value=-(10**6), max_value=10**6),
    st.integers(min_value=10**6, max_value=10**30),
    st.booleans(),
    st.text(max_size=4),
    st.none(),
    st.complex_numbers(max_magnitude=10),
    SPECIAL,
)


def _is_real(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def real_in(low, high, low_open=False, high_open=False, none_ok=False):
    """The documented range of a real argument: a predicate 'accepted'."""

    def accepted(v):
        if v is None:
            return none_ok
        if not _is_real(v):
            return False
        try:
            x = float(v)
        except OverflowError:
            return False
        if not math.isfinite(x):
            return False
        return (x > low if low_open else x >= low) and (x < high if high_open else x <= high)

    return accepted


def int_in(low, high):
    def accepted(v):
        return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) and low <= v <= high

    return accepted


def _names(message: str, name: str) -> bool:
    """The message names the argument: ``name must``, ``name =``, ``name=``, ``name *`` or ``name**``."""
    return re.search(rf"(?<![A-Za-z_']){re.escape(name)}(?![A-Za-z_'])( must| ?=| ?\*)", message) is not None


class Work(Exception):
    """The real work would start here: every check has passed."""


def _work(*args, **kwargs):
    raise Work


@pytest.fixture(scope="module")
def no_work():
    """The entry points of the real work replaced by the sentinel (the Theodorsen reference of
    the panel model's bracket, computed once, kept)."""
    reference = {LPW: theodorsen_module.flutter_speed(LPW, "theodorsen")}

    def cached(params, aero="theodorsen", **kwargs):
        if aero == "theodorsen" and not kwargs and params in reference:
            return reference[params]
        raise Work

    thin_section(2, 80)  # compiled once, outside the deadline
    with pytest.MonkeyPatch.context() as mp:
        for name in ("_pk_flutter", "_k_flutter", "_jones_flutter"):
            mp.setattr(theodorsen_module, name, _work)
        mp.setattr(section_lco_module, "solve_ivp", _work)
        mp.setattr(section_lco_module, "_oscillatory_growth", _work)
        mp.setattr(panel_section, "SectionModel", _work)
        mp.setattr(panel_section, "map_points", _work)
        mp.setattr(panel_section, "flutter_speed", cached)
        yield


def _check(call, name, value, accepted, message_name=None):
    """``call`` with one argument ``name`` = ``value``: refused naming it, or (only when the
    value is in its documented range) let through to the work."""
    try:
        call()
    except Work:
        assert accepted(value), f"{name}={value!r} is outside its range but was let through to the work"
    except (ValueError, TypeError) as exc:
        assert _names(str(exc), message_name or name), f"{name}={value!r}: the message does not name it: {exc}"
    else:
        raise AssertionError(f"{name}={value!r}: returned without reaching the work")


# -- the circulation and indicial functions --------------------------------------------


def _k_accepted(v) -> bool:
    if not _is_real(v):
        return False
    try:
        x = float(v)
    except OverflowError:
        return False
    return x >= 0 and not math.isnan(x)  # +inf is C(∞) = 1/2


ARRAYS = st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 5)), max_size=4)


@CHECKS
@given(k=st.one_of(ANY, ARRAYS))
def test_circulation_functions_are_finite_or_refuse_k(k):
    accepted = all(_k_accepted(v) for v in k) if isinstance(k, list) else _k_accepted(k)
    for function in (theodorsen_function, jones_circulation_function):
        try:
            out = function(k)
        except ValueError as exc:
            assert not accepted, f"{function.__name__}({k!r}) refused an accepted k: {exc}"
            assert "reduced frequency k" in str(exc)
        else:
            assert accepted, f"{function.__name__}({k!r}) accepted a bad k"
            assert out.shape == np.shape(np.asarray(k, dtype=float))
            assert np.all(np.isfinite(out)), f"{function.__name__}({k!r}) = {out!r}"
            # F from C(∞) = 1/2 to C(0) = 1, G between -0.2 and 0 (to rounding)
            assert np.all((out.real >= 0.5 - 1e-12) & (out.real <= 1.0) & (out.imag >= -0.2) & (out.imag <= 1e-12))


def _s_accepted(v) -> bool:
    if not _is_real(v):
        return False
    try:
        x = float(v)
    except OverflowError:
        return False
    return math.isfinite(x) and x >= 0


@CHECKS
@given(s=st.one_of(ANY, ARRAYS.map(lambda v: v[:2])))
def test_wagner_functions_are_finite_or_refuse_s(s):
    accepted = all(_s_accepted(v) for v in s) if isinstance(s, list) else _s_accepted(s)
    for function in (wagner_function, jones_wagner_function):
        try:
            out = np.asarray(function(s))
        except ValueError as exc:
            assert not accepted, f"{function.__name__}({s!r}) refused an accepted s: {exc}"
            assert str(exc).startswith("s must")
        else:
            assert accepted, f"{function.__name__}({s!r}) accepted a bad s"
            assert np.all(np.isfinite(out)) and np.all((out >= 0.5 - 1e-9) & (out <= 1.0 + 1e-12))


def test_theodorsen_function_keeps_the_hankel_values_and_joins_its_limits():
    """Where the scaled Hankel functions are finite the numbers are theirs, bit for bit;
    beyond (k < 1e-308, k > 1e15) C = 1 and C = 1/2 - i/(8k) join them."""
    k = np.geomspace(1e-300, 1e15, 2001)
    h1, h0 = hankel2e(1, k), hankel2e(0, k)
    np.testing.assert_array_equal(theodorsen_function(k), h1 / (h1 + 1j * h0))
    big = np.geomspace(1e8, 1e15, 50)
    np.testing.assert_allclose(theodorsen_function(big), 0.5 - 0.125j / big, rtol=0, atol=5e-16)
    assert theodorsen_function(1e16) == 0.5 - 0.125e-16j
    assert theodorsen_function(np.finfo(float).max) == pytest.approx(0.5, abs=1e-300)
    assert theodorsen_function([1e-310, 5e-324]).tolist() == [1.0, 1.0]


# -- the expensive analyses: their checks only -------------------------------------------

FLUTTER_ARGS = {
    "a": real_in(-1, 1, True, True),
    "x_alpha": lambda v: real_in(-0.5, 0.5, True, True)(v),  # also r_alpha2 = 0.25 > x_alpha²
    "r_alpha2": real_in(0.0625, 4, low_open=True),
    "sigma": real_in(1e-3, 100),
    "mu": real_in(1e-2, 1e10),
    "zeta_h": real_in(0, 10),
    "zeta_alpha": real_in(0, 10),
    "speed_max": real_in(1e-3, 1e6, none_ok=True),
    "n_speeds": int_in(2, 10_000),
}


@CHECKS
@given(name=st.sampled_from(sorted(FLUTTER_ARGS)), value=ANY, aero=st.sampled_from(["theodorsen", "jones"]))
def test_typical_section_flutter_refuses_bad_arguments_before_any_work(no_work, name, value, aero):
    args = {**SECTION, name: value}
    section = {k: args.pop(k) for k in ("a", "x_alpha", "r_alpha2", "sigma", "mu")}
    _check(lambda: typical_section_flutter(**section, aero=aero, **args), name, value, FLUTTER_ARGS[name])


@CHECKS
@given(
    name=st.sampled_from(["speed_max", "n_speeds", "speeds"]),
    value=st.one_of(ANY, st.lists(ANY, max_size=4), st.lists(st.floats(1e-4, 1e7), min_size=2, max_size=4)),
)
def test_flutter_speed_refuses_bad_grids_before_any_work(no_work, name, value):
    if name == "speeds":

        def accepted(v):
            if v is None:
                return True  # the default grid
            good = isinstance(v, list) and 2 <= len(v) and all(real_in(1e-3, 1e6)(x) for x in v)
            return good and all(b > a for a, b in zip(v, v[1:], strict=False))

    else:
        accepted = FLUTTER_ARGS[name]
    _check(lambda: flutter_speed(LPW, **{name: value}), name, value, accepted)


LCO_ARGS = {
    "beta": real_in(-1e6, 1e6),
    "U_ratio": real_in(0.01, 10),
    "freeplay": real_in(0, 0.5),
    "alpha0": real_in(-math.pi / 2, math.pi / 2),
    "tol": real_in(1e-12, 0.5),
    "max_time": real_in(0, MAX_STEPS_PER_CALL, low_open=True),
    "max_pitch": real_in(1e-6, math.pi / 2),
    "flutter_speed_value": real_in(1e-3, 1e6, none_ok=True),
}


@CHECKS
@given(name=st.sampled_from(sorted(LCO_ARGS)), value=ANY)
def test_typical_section_lco_refuses_bad_arguments_before_any_work(no_work, name, value):
    args = {"beta": 3.0, "U_ratio": 1.1, "flutter_speed_value": UF, "initial_state": [0, 0.05, 0, 0, 0, 0]}
    args[name] = value
    beta, ratio = args.pop("beta"), args.pop("U_ratio")
    message_name = "beta_alpha" if name == "beta" else name
    _check(
        lambda: typical_section_lco(**SECTION, beta=beta, U_ratio=ratio, aero="jones", **args),
        name,
        value,
        LCO_ARGS[name],
        message_name,
    )


@CHECKS
@given(
    name=st.sampled_from(["U_ratio", "tol", "max_time", "max_pitch", "flutter_speed_value", "dt", "wake_slots"]),
    value=ANY,
)
def test_typical_section_lco_unsteady_refuses_bad_arguments_before_any_work(no_work, name, value):
    args = {"U_ratio": 1.1, "flutter_speed_value": UF, "initial_state": [0, 0.05, 0, 0], "max_time": 300.0}
    args[name] = value
    ratio = args.pop("U_ratio")
    accepted = {
        "dt": real_in(0, 0.1, low_open=True),
        "wake_slots": int_in(1, 200_000),
        "max_time": real_in(0, 1e9, low_open=True),
    }.get(name) or LCO_ARGS[name]
    _check(
        lambda: typical_section_lco(**SECTION, beta=3.0, U_ratio=ratio, aero="unsteady", **args), name, value, accepted
    )


@CHECKS
@given(name=st.sampled_from(["U_ratio", "n_harmonics", "max_pitch", "flutter_speed_value"]), value=ANY)
def test_harmonic_balance_lco_refuses_bad_arguments_before_any_work(no_work, name, value):
    args = {"U_ratio": 1.1, "flutter_speed_value": UF, name: value}
    accepted = int_in(1, 64) if name == "n_harmonics" else LCO_ARGS[name]
    _check(lambda: harmonic_balance_lco(CUBIC, **args), name, value, accepted)


GROWTH_ARGS = {
    "speed": real_in(1e-3, 1e6),
    "dt": real_in(0, 0.1, low_open=True),
    "periods": real_in(2.5, 1e9),
    "frequency_guess": real_in(1e-3, 1e3, none_ok=True),
    "alpha0": lambda v: real_in(-0.5, 0.5)(v) and abs(float(v)) >= 1e-8,
    "wake_length": real_in(0, 1e9, low_open=True, none_ok=True),
    "thickness": int_in(1, 30),
    "n_panels": lambda v: v is None or (int_in(6, 4096)(v) and v % 2 == 0),  # None: NACA's default 240
}


@CHECKS
@given(name=st.sampled_from(sorted(GROWTH_ARGS)), value=ANY)
def test_section_growth_rate_refuses_bad_arguments_before_any_work(no_work, name, value):
    args = {"speed": 6.0, name: value}
    speed = args.pop("speed")
    _check(lambda: section_growth_rate(LPW, speed, **args), name, value, GROWTH_ARGS[name])


PANEL_FLUTTER_ARGS = {
    "guess": real_in(1e-3, 1e6, none_ok=True),
    "bracket": real_in(1e-6, 0.9),
    "xtol": real_in(1e-8, 0.5),
    "max_runs": int_in(2, 50),
    "workers": lambda v: v is None or int_in(1, 1024)(v),
    **{k: GROWTH_ARGS[k] for k in ("dt", "periods", "frequency_guess", "alpha0", "thickness", "n_panels")},
}


@CHECKS
@given(name=st.sampled_from(sorted(PANEL_FLUTTER_ARGS)), value=ANY)
def test_panel_flutter_speed_refuses_bad_arguments_before_any_run(no_work, name, value):
    _check(lambda: panel_flutter_speed(LPW, **{name: value}), name, value, PANEL_FLUTTER_ARGS[name])


PANEL_LCO_ARGS = {
    "U_ratio": LCO_ARGS["U_ratio"],
    "flutter_speed_value": LCO_ARGS["flutter_speed_value"],
    "tol": LCO_ARGS["tol"],
    "max_time": real_in(0, 1e9, low_open=True),
    "max_pitch": LCO_ARGS["max_pitch"],
    "dt": real_in(0, 0.1, low_open=True),
    "wake_slots": int_in(1, 200_000),
    "thickness": int_in(1, 30),
    "n_panels": GROWTH_ARGS["n_panels"],
}


@CHECKS
@given(name=st.sampled_from(sorted(PANEL_LCO_ARGS)), value=ANY)
def test_panel_section_lco_refuses_bad_arguments_before_any_run(no_work, name, value):
    args = {"U_ratio": 1.1, "flutter_speed_value": UF, "initial_state": [0, 0.05, 0, 0], name: value}
    ratio = args.pop("U_ratio")
    _check(lambda: panel_section_lco(CUBIC, ratio, **args), name, value, PANEL_LCO_ARGS[name])


@CHECKS
@given(
    initial_state=st.one_of(ANY, st.lists(ANY, min_size=6, max_size=6), st.lists(st.floats(), min_size=6, max_size=6))
)
def test_an_initial_state_is_refused_unless_six_finite_moderate_numbers(no_work, initial_state):
    def accepted(v):
        return v is None or (isinstance(v, list) and all(real_in(-1e3, 1e3)(x) for x in v))  # None: the default

    _check(
        lambda: section_lco(CUBIC, 1.1, initial_state=initial_state, flutter_speed_value=UF),
        "initial_state",
        initial_state,
        accepted,
    )


@CHECKS
@given(name=st.sampled_from(["k", "ds", "cycles", "amplitude", "a", "wake_length"]), value=ANY)
def test_harmonic_run_refuses_bad_arguments(no_work, name, value):
    accepted = {
        "k": real_in(0, 50, low_open=True),
        "ds": real_in(0, 0.1, low_open=True),
        "cycles": int_in(2, 10**6),
        "amplitude": lambda v: v is None or real_in(0, 0.5, low_open=True)(v),
        "a": real_in(-1, 1),
        "wake_length": real_in(0, 1e9, low_open=True, none_ok=True),
    }[name]
    args = {"k": 0.5, name: value}
    k = args.pop("k")
    original = panel_loads.UnsteadyConfig
    panel_loads.UnsteadyConfig = _work
    try:
        _check(lambda: harmonic_run(AIRFOIL, k, "pitch", **args), name, value, accepted)
    finally:
        panel_loads.UnsteadyConfig = original


# -- the reproducers of the issue ----------------------------------------------------------

REPRODUCERS = [
    (lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 1e-300), r"^mu must lie in \[0.01, 1e\+10\], got 1e-300"),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 1e300, 100.0),
        r"^sigma must lie in \[0.001, 100\], got 1e\+300",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, speed_max=1e300),
        r"^speed_max must lie in \[0.001, 1e\+06\], got 1e\+300",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, speed_max=1e-300),
        r"^speed_max must lie in \[0.001, 1e\+06\], got 1e-300",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, n_speeds=10**7),
        r"^n_speeds must be an integer in \[2, 10000\], got 10000000$",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, aero="unsteady", max_runs=0),
        r"^max_runs must be an integer in \[2, 50\], got 0",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, aero="unsteady", bracket=0),
        r"^bracket must lie in \[1e-06, 0.9\], got 0",
    ),
    (
        lambda: typical_section_flutter(-0.5, 0.25, 0.25, 0.2, 100.0, aero="unsteady", xtol=0),
        r"^xtol must lie in \[1e-08, 0.5\], got 0",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, aero="unsteady", dt=1e-6, max_time=100),
        r"^max_time = 100 \(omega_alpha t\) at U_ratio \* Theodorsen's U_F \(standing in for flutter_speed_value\)"
        r" = 6.88\d is 6.88e\+08 steps of dt = 1e-06; a single call may take at most 1,000,000 steps",
    ),
    (
        lambda: harmonic_balance_lco(CUBIC, 1.1, n_harmonics=10**4),
        r"^n_harmonics must be an integer in \[1, 64\], got 10000",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, flutter_speed_value=1e300),
        r"^flutter_speed_value must lie in \[0.001, 1e\+06\], got 1e\+300",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, aero="unsteady", flutter_speed_value=1e300),
        r"^flutter_speed_value must lie in \[0.001, 1e\+06\], got 1e\+300",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 1e300, 1.1),
        r"^beta_alpha must lie in \[-1e\+06, 1e\+06\], got 1e\+300",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, freeplay=1e300),
        r"^freeplay must lie in \[0, 0.5\], got 1e\+300",
    ),
    (
        lambda: typical_section_lco(-0.5, 0.25, 0.25, 0.2, 100.0, 3.0, 1.1, alpha0=1e300),
        r"^alpha0 must lie in \[-1.5708, 1.5708\], got 1e\+300",
    ),
    (lambda: jones_wagner_function(math.nan), r"^s must be finite and >= 0, got nan"),
    (lambda: jones_wagner_function(-1), r"^s must be finite and >= 0, got -1"),
    (lambda: harmonic_run(AIRFOIL, 1e300, "pitch"), r"^k must lie in \(0, 50\], got 1e\+300"),
    (
        lambda: section_lco(CUBIC, 1.1, max_time=9e5, flutter_speed_value=UF),
        r"^max_time = 900000 is about 5.\d+e\+06 integration steps",
    ),
    (
        lambda: section_growth_rate(LPW, 6.0, dt=1e-5),
        r"^periods = 6 of the flutter mode's period .* is 3.33e\+07 steps of dt = 1e-05; a single call",
    ),
    (lambda: lco_sweep(CUBIC, [1.1] * 1001, flutter_speed_value=UF), r"^U_ratios must hold at most 1000 speeds"),
    (
        lambda: lco_sweep(CUBIC, [1.1, 9.0], flutter_speed_value=UF, max_time=3e5),
        r"^max_time = 300000 is about .* integration steps",
    ),
]


@pytest.mark.parametrize(("call", "message"), REPRODUCERS)
def test_the_reproducers_fail_fast_with_their_message(call, message):
    start = time.perf_counter()
    with pytest.raises(ValueError, match=message):
        call()
    assert time.perf_counter() - start <= 5.0


def test_the_reproducers_of_the_circulation_functions_are_finite():
    assert theodorsen_function(1e17) == 0.5 - 0.125e-17j
    assert theodorsen_function(1e-310) == 1.0
    with pytest.raises(ValueError, match="s must be finite and >= 0"):
        wagner_function(-1)


def test_the_section_presets_and_defaults_lie_in_the_ranges():
    for p in (LPW, CUBIC, SectionParameters.textbook(), dataclasses.replace(SectionParameters.textbook(), mu=1e10)):
        assert 4.0 * math.sqrt(p.mu * p.r_alpha2) <= 1e6  # the default top of the speed grid
    for extreme in (dict(alpha0=math.pi / 2), dict(freeplay=0.5), dict(beta_alpha=-1e6), dict(sigma=1e-3, mu=1e-2)):
        SectionParameters.lee_price_wong(**extreme)
