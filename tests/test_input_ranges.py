"""Finite but extreme arguments, unbounded work, degenerate contours and wrong
types: each is refused with an error that names the argument, its value and
the allowed range (the reproducers of the input-fuzzing report, one test each)."""

from __future__ import annotations

import io
import time
import warnings

import gymnasium as gym
import numpy as np
import pytest

import flutter_env  # noqa: F401  (registers the ids)
from flutter_env import Airfoil, GeometryError
from flutter_env._checks import MAX_STEPS_PER_CALL, integer, real_number, step_count
from flutter_env.aero import solve
from flutter_env.envs import AirfoilFlutterEnv
from flutter_env.geometry import MAX_PANELS, PAPER_DEFAULT_KNOTS, validate_nodes
from flutter_env.models import ConfigError, FlutterConfig

DAMPING, FORCING = "AirfoilFlutter-v0", "AirfoilFlutterForcing-v0"


# -- the shared checks ------------------------------------------------------------


def test_real_number_ranges_name_the_argument_value_and_range():
    assert real_number("x", 2, low=1, high=3) == 2.0
    assert real_number("x", 1, low=1, high=3) == 1.0  # inclusive by default
    with pytest.raises(ValueError, match=r"^x must lie in \[1, 3\], got 5$"):
        real_number("x", 5, low=1, high=3)
    with pytest.raises(ValueError, match=r"^x must lie in \(1, 3\], got 1 \(a reason\)$"):
        real_number("x", 1, low=1, high=3, low_open=True, why="a reason")
    with pytest.raises(ValueError, match=r"^dt must be >= 1e-06, got 1e-09$"):
        real_number("dt", 1e-9, low=1e-6)
    for bad in (True, "1", 1 + 0j, np.complex128(1.0), np.array([1.0])):
        with pytest.raises(ValueError, match="x must be a real number"):
            real_number("x", bad)


def test_integer_refuses_floats_strings_and_booleans():
    assert integer("n", np.int64(3), low=1) == 3
    for bad in (30.7, 3.0, "5", True):
        with pytest.raises(ValueError, match=r"^n must be an integer, got"):
            integer("n", bad)
    with pytest.raises(ValueError, match=r"^n must be an integer in \[1, 3\], got 4$"):
        integer("n", 4, low=1, high=3)


def test_step_count_bounds_the_work_of_a_call():
    assert step_count("T", 1.0, 0.01) == 100
    step_count("T", MAX_STEPS_PER_CALL * 0.01, 0.01)  # exactly the cap is allowed
    with pytest.raises(ValueError, match=r"T = 1e\+300 is 1e\+302 steps of dt = 0.01; a single call may take at most"):
        step_count("T", 1e300, 0.01)


# -- extreme parameters of the environments ------------------------------------------


@pytest.mark.parametrize(
    ("env_id", "kwargs", "message"),
    [
        (DAMPING, dict(c_max=1e300), r"c_max must lie in \(0, 200\], got 1e\+300 \(at most 2·mass/dt"),
        (DAMPING, dict(rho=1e-160), r"rho must lie in \[0.001, 1000\], got 1e-160"),
        (DAMPING, dict(U_inf=1e-200), r"U_inf must lie in \[0.001, 1000\], got 1e-200"),
        (DAMPING, dict(U_inf=1e200), r"U_inf must lie in \[0.001, 1000\], got 1e\+200"),
        (FORCING, dict(F_max=1e-300), r"F_max must lie in \[1.289\d*e-05, 12.89\d*\], got 1e-300"),
        (DAMPING, dict(U_inf_range=(1, 1e300)), r"U_inf_range\[1\] must lie in \[0.001, 1000\], got 1e\+300"),
        (DAMPING, dict(max_displacement=1e300), r"max_displacement must lie in \[2.0\d*e-06, 2.0\d*\], got 1e\+300"),
        (DAMPING, dict(E=1e4), r"E must lie in \[0.001, 1000\], got 10000"),
        (DAMPING, dict(mass=0.0), r"mass must lie in \[0.001, 1000\], got 0"),
        (DAMPING, dict(dt=1e-300), r"dt must be >= 1e-06, got 1e-300"),
        (DAMPING, dict(control_cost_weight=1e300), r"control_cost_weight must lie in \[0, 1000\]"),
        (DAMPING, dict(observation_limit=1e300), r"observation_limit must lie in \(1, 1e\+06\]"),
        (DAMPING, dict(observation_noise=11.0), r"observation_noise must lie in \[0, 10\]"),
        (DAMPING, dict(termination_penalty=1e300), r"termination_penalty must lie in \[0, 1e\+06\]"),
        (DAMPING, dict(render_width=10**9), r"render_width must be an integer in \[64, 4096\], got 1000000000"),
        (DAMPING, dict(substeps=10**9), r"substeps must be an integer in \[1, 1000000\], got 1000000000"),
        (
            DAMPING,
            dict(U_inf_range=(1.0, 2.0), randomization_levels=10**12),
            r"randomization_levels must be an integer in \[2, 1000\]",
        ),
        (DAMPING, dict(model_options={"p_inf": 1e300}), r"p_inf must lie in \[-1000, 1000\], got 1e\+300"),
    ],
)
def test_extreme_parameters_are_refused_with_their_range(env_id, kwargs, message):
    with pytest.raises(ValueError, match=message):
        gym.make(env_id, **kwargs)


def test_the_ends_of_the_ranges_are_accepted_and_stay_finite():
    """The largest damper the range allows, the smallest F_max: finite rewards
    (c_max = 1e300 gave NaN by step 3, F_max = 1e-300 a ZeroDivisionError)."""
    for env_id, kwargs in ((DAMPING, dict(c_max=200.0)), (FORCING, dict(F_max=1e-3 * 0.012891828))):
        env = gym.make(env_id, substeps=2, **kwargs)
        env.reset(seed=0)
        for a in (1.0, -1.0, 1.0):
            obs, r, term, _, info = env.step(np.array([a], dtype=np.float32))
            assert np.isfinite(r) and np.all(np.isfinite(obs)) and np.isfinite(info["lift"])
            if term:
                break


def test_env_docstring_states_every_range():
    doc = AirfoilFlutterEnv.__doc__
    for text in ("in [1e-3, 1e3]", "in [1e-6, the rods' stability limit)", "in (0, 2m/Δt]", "1e-3 to 1e3", "10^6"):
        assert text in doc, text


# -- unbounded work -------------------------------------------------------------------


def test_attractor_window_is_bounded():
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match=r"attractor_transient \+ attractor_window = 1e\+300 is 1e\+302 steps"):
        gym.make(DAMPING, start="attractor", attractor_window=1e300)
    assert time.perf_counter() - t0 < 10


def test_tiny_dt_is_refused_by_the_config():
    with pytest.raises(ConfigError, match=r"dt must be >= 1e-06, got 1e-300"):
        FlutterConfig(dt=1e-300)


def test_from_knots_caps_the_panel_count_before_allocating():
    t0 = time.perf_counter()
    with pytest.raises(GeometryError, match=r"8 knot intervals × points_per_interval 100000 = 800000 panels, more"):
        Airfoil.from_knots(PAPER_DEFAULT_KNOTS, 100000)
    assert time.perf_counter() - t0 < 1
    assert Airfoil.from_knots(PAPER_DEFAULT_KNOTS, MAX_PANELS // 8).n_panels == MAX_PANELS
    with pytest.raises(GeometryError, match=f"n_panels must be at most MAX_PANELS = {MAX_PANELS}"):
        Airfoil.naca4("0012", n_panels=MAX_PANELS + 2)
    with pytest.raises(GeometryError, match=f"more than MAX_PANELS = {MAX_PANELS}"):
        validate_nodes(Airfoil.naca4("0012", n_panels=MAX_PANELS).nodes.repeat(2)[1:])


# -- degenerate contours -------------------------------------------------------------


def test_contour_that_touches_itself_is_refused():
    """A node moved onto another node: the contour touches without crossing
    (it was solved, with Kutta-Joukowski lift 1.436 and pressure lift -0.860)."""
    z = Airfoil.paper_default().nodes.copy()
    z[150] = z[50]
    with pytest.raises(GeometryError, match=r"touch themselves without crossing: panel 49 .* and panel 149 .* 0 apart"):
        solve(z)


def test_node_on_another_panel_is_refused():
    # clockwise from the TE; node 4 (1-1j) lies on panel 1, (2-1j) -> (0-1j): the contour pinches there
    z = np.array([2, 2 - 1j, -1j, 1j, 1 - 1j, 2 + 1j, 2], dtype=complex)
    with pytest.raises(GeometryError, match=r"touch themselves without crossing: panel 1 .* and panel 3 .* 0 apart"):
        validate_nodes(z)
    z[4] = 1 - 0.999j  # lifted off the panel by 1e-3: a valid (if odd) contour
    validate_nodes(z)


def test_collinear_contours_are_refused():
    # a contour that runs out along a line and back (it ended in scipy's LinAlgError)
    t = np.array([0.0, 0.4, 1.1, 2.0, 3.0])
    line = (1.0 + 0.3j) * np.concatenate([t, t[::-1][1:]]) + 0.2
    with pytest.raises(GeometryError, match="enclose no area.*collinear"):
        solve(line)
    with pytest.raises(GeometryError, match="enclose no area"):
        solve(np.array([0, 1, 2, 3, 0], dtype=complex))


def test_contour_folding_back_at_a_node_is_refused():
    # a spike: the contour goes out to a point and straight back along the same line
    z = np.array([2.0, 1.0 - 0.1j, 0.0, 0.5 + 0.3j, 0.5 + 0.6j, 0.5 + 0.45j, 1.2 + 0.2j, 2.0])
    with pytest.raises(GeometryError, match="touch themselves without crossing: panel 3 .* and panel 5"):
        validate_nodes(z)
    # the same turn at the trailing edge: the last panel runs back along the first
    z = np.array([2.0, 1.0, 0.0, 1.0 + 0.5j, 1.5, 2.0])
    with pytest.raises(GeometryError, match=r"touch themselves without crossing: panel 0 .* and panel 3"):
        validate_nodes(z)


def test_good_contours_still_pass():
    for af in (Airfoil.paper_default(), Airfoil.naca4("0012", n_panels=240), Airfoil.naca4("2412", n_panels=40)):
        validate_nodes(af.nodes)


def test_far_or_tiny_contours_are_refused():
    z = Airfoil.paper_default().nodes
    with pytest.raises(GeometryError, match=r"nodes\[0\] = .* lies farther than 1e\+06 from the origin"):
        validate_nodes(z * 1e7)
    with pytest.raises(GeometryError, match=r"span only 2(\.0\d*)?e-08"):
        validate_nodes(z * 1e-8)
    with pytest.raises(GeometryError, match="chord must lie in"):
        Airfoil.naca4("0012", chord=1e300)


# -- types ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("action", "message"),
    [
        (np.array([0.5 + 0.1j]), "action must be real, got complex"),
        (np.array([0.5 + 0j]), "action must be real, got complex"),
        (True, "not booleans"),
        ([True], "not booleans"),
        (np.array(["0.5"]), "real numbers"),
        ("0.5", "real numbers"),
    ],
)
def test_actions_of_the_wrong_type_are_refused(action, message):
    env = AirfoilFlutterEnv(substeps=1)
    env.reset(seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no ComplexWarning: refused before any conversion
        with pytest.raises(ValueError, match=message):
            env.step(action)
    env.step([0])  # an integer list is a valid action


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(moving_nodes=(30.7,)), r"moving_nodes\[0\] must be an integer, got 30.7"),
        (dict(moving_nodes=("5",)), r"moving_nodes\[0\] must be an integer, got '5'"),
        (dict(moving_nodes=5), "moving_nodes must be a tuple of integer indices, got 5"),
        (dict(dphi_sign=True), "dphi_sign must be an integer, got True"),
        (dict(dphi_sign=1.0), "dphi_sign must be an integer, got 1.0"),
        (dict(dphi_sign=2), "dphi_sign must be the integer"),
        (dict(moving_knots=2), "moving_knots must be a tuple of integer indices, got 2"),
        (dict(moving_knots="2"), "moving_knots must be a tuple of integer indices, got '2'"),
        (dict(half_width=1.5), "half_width must be an integer, got 1.5"),
    ],
)
def test_config_fields_of_the_wrong_type_are_named(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        FlutterConfig(**kwargs)


def test_config_keeps_integer_fields_as_given():
    cfg = FlutterConfig(moving_nodes=(np.int64(30),), dphi_sign=-1)
    assert cfg.moving_nodes == (30,) and type(cfg.moving_nodes[0]) is int and cfg.dphi_sign == -1


def test_from_coordinates_reads_paths_and_file_objects(tmp_path):
    naca = Airfoil.naca4("0012", n_panels=60)
    text = "NACA 0012\n" + "\n".join(f"{z.real:.10f} {z.imag:.10f}" for z in naca.nodes[::-1])
    path = tmp_path / "naca0012.dat"
    path.write_text(text)
    from_text = Airfoil.from_coordinates(text)
    for source in (path, io.StringIO(text), io.BytesIO(text.encode())):
        af = Airfoil.from_coordinates(source)
        np.testing.assert_array_equal(af.nodes, from_text.nodes)
        assert af.name == "NACA 0012"
    with pytest.raises(GeometryError, match=r"cannot read the coordinate file '.*missing.dat'"):
        Airfoil.from_coordinates(tmp_path / "missing.dat")
    with pytest.raises(GeometryError, match="coordinates must be an .* got object"):
        Airfoil.from_coordinates(object())
