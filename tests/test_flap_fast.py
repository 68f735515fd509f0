"""The compiled flap path (flutter_env.models.unsteady.flap_fast) against the dense flap model
in its transpiration form: the same numbers to rounding, with a gust, a hinge damper and
another flight speed; its stops; bad input."""

import numpy as np
import pytest

from flutter_env._status import STATUS_OK, STATUS_PITCH, STATUS_TRANSPIRATION
from flutter_env.aero.inflow import Gust
from flutter_env.geometry import thin_section
from flutter_env.models.unsteady.flap_fast import FlapRun, flap_geometry
from flutter_env.models.unsteady.flap_model import FlapSectionModel
from flutter_env.structure import FlapParameters, FlapSection, SectionParameters

SECTION = SectionParameters.lee_price_wong(beta_alpha=40.0)
FLAP = FlapParameters(c=0.5, x_beta=0.0, r_beta2=0.005, zeta_beta=0.02, omega_ratio=0.4)
WAKE = {"wake_slots": 200, "far_wake": "exponential"}
U_STAR = 3.0  # about 1.1 U_F of this design (docs/flap_design/flap_design.md)
STEPS = 150


def dense(hinge_damping=0.0, U_star=U_STAR, gust=None, fidelity="transpiration"):
    system = FlapSection(SECTION, FLAP, hinge_damping=hinge_damping)
    m = FlapSectionModel(system, U_star, thin_section(2, 60), dt=0.1, flow_options=WAKE, fidelity=fidelity, gust=gust)
    m.reset(q=(0.0, 0.06, 0.03))
    m.step()  # (a state with a history: BDF2 from here on)
    return m


def dense_history(m, steps=STEPS):
    rows = []
    for _ in range(steps):
        st = m.step()
        rows.append(np.r_[m.q, m.qd, st.lift, m.F[2]])
    return np.array(rows)


def compare(run, e, hist):
    """Each record against the dense one, to rounding relative to the record's own size."""
    for got, want in (
        (run.rec_q[e, :STEPS], hist[:, :3]),
        (run.rec_qd[e, :STEPS], hist[:, 3:6]),
        (run.rec_lift[e, :STEPS], hist[:, 6]),
        (run.rec_hinge[e, :STEPS], hist[:, 7]),
    ):
        scale = np.abs(want).max(axis=0)
        assert np.all(np.abs(got - want).max(axis=0) <= 1e-9 * scale), (np.abs(got - want).max(axis=0), scale)


@pytest.mark.parametrize(
    "gust",
    [None, Gust.one_minus_cosine(0.05, 5.0), Gust.sampled(0.02 * np.random.default_rng(1).standard_normal(300), 0.5)],
    ids=["still", "1-cos", "sampled"],
)
def test_compiled_flap_is_the_dense_transpiration_model(gust):
    m = dense(hinge_damping=0.1, gust=gust)
    run = FlapRun(m, 2)
    for e in range(2):
        run.load(e, m)
        run.set_gust(e, gust)
    hist = dense_history(m)
    run.run(STEPS, np.array([True, False]))
    assert run.status[0] == STATUS_OK and run.n_done[0] == STEPS
    assert run.n_done[1] == 0 and run.nstep[1] == 1  # (an inactive environment is left alone)
    compare(run, 0, hist)


def test_commanded_hinge_damping_is_the_structure_s():
    """A hinge damper commanded through hinge_c moves the run as the same damping built into
    the section does (a fraction of the flap's critical damping 2 I_β ω_β)."""
    m0 = dense(hinge_damping=0.0)
    target = dense(hinge_damping=0.3)
    run = FlapRun(m0, 1)
    run.load(0, target)  # (the same start)
    run.hinge_c[0] = target.body.C[2, 2] - m0.body.C[2, 2]
    critical = 2.0 * FLAP.r_beta2 * FLAP.omega_ratio * m0.body.M[0, 0] * m0.omega_alpha  # 2 I_β ω_β (b = 1)
    assert run.hinge_c[0] == pytest.approx(0.3 * critical, rel=1e-12)
    hist = dense_history(target)
    run.run(STEPS, np.array([True]))
    compare(run, 0, hist)


def test_set_speed_flies_the_other_speed():
    low = dense(U_star=2.6)
    high = dense(U_star=U_STAR)
    run = FlapRun(low, 1)
    run.load(0, high)  # (the same start, the flow's history included)
    run.set_speed(0, U_STAR)
    hist = dense_history(high)
    run.run(STEPS, np.array([True]))
    compare(run, 0, hist)
    with pytest.raises(ValueError, match="U_star"):
        run.set_speed(0, float("nan"))


def test_stops_beyond_the_first_order_range_and_the_pitch_range():
    m = dense()
    run = FlapRun(m, 2, pitch_max=0.1)
    for e in range(2):
        run.load(e, m)
    run.q[0, 2] = 0.6  # a flap beyond MAX_ROTATION (0.5 rad)
    run.q[1, 1] = m.body.params.alpha0 + 0.2  # a pitch beyond pitch_max
    run.run(10, np.ones(2, dtype=bool))
    assert run.status[0] == STATUS_TRANSPIRATION and run.n_done[0] == 0
    assert run.fail[0, 2] > 0.5  # (the predicted turn, the first step's)
    assert run.status[1] == STATUS_PITCH and run.n_done[1] == 0


def test_bad_input():
    with pytest.raises(ValueError, match="transpiration"):
        flap_geometry(dense(fidelity="exact"))
    with pytest.raises(TypeError, match="FlapSectionModel"):
        flap_geometry(object())
    with pytest.raises(ValueError, match="pitch_max"):
        FlapRun(dense(), 1, pitch_max=2.0)
