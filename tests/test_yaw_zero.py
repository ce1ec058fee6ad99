"""Eq. 19's zero (yaw.zero = T3): the yaw rate is r = x + T3 x' of the second-order channel
state x. The step response in closed form, heading its exact integral, the IMU still exact
(with and without sway), T3 = 0 bit-identical to the paper's model, and a known T3
recovered by the identification."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from helpers import TABLE2
from scipy.integrate import quad

from uuvgen.check import differences, strapdown
from uuvgen.config.mission import Mission
from uuvgen.config.vehicle import Vehicle
from uuvgen.generate import generate, load_inputs
from uuvgen.model.laav import LaavMotion, command_table
from uuvgen.nav.earth import G_PAPER

T3 = 2.5   # s
MANOEUVRES = [
    {"duration": "60 s", "speed": "2 m/s"},
    {"duration": "90 s", "rudder": "20 deg", "stern": "-8 deg"},
    {"duration": "90 s", "speed": "3 m/s", "rudder": "-30 deg", "stern": "8 deg"},
    {"duration": "80 s", "rudder": "10 deg"},
    {"duration": "60 s", "rudder": "0 deg", "stern": "0 deg"},
]


def vehicle(t3=None, sway=None):
    v = copy.deepcopy(TABLE2)
    v["yaw"]["omega_n"] = "0.5 rad/s"       # a slower yaw mode than Table 2's, to see T3
    if t3 is not None:
        v["yaw"]["zero"] = f"{t3} s"
    if sway is not None:
        v["yaw"]["sway"] = f"{sway} s"
    return v


def _motion(veh: dict, segments) -> LaavMotion:
    m = Mission.model_validate({
        "schema_version": 1, "name": "z", "rate": "10 Hz",
        "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "0 deg",
                  "speed": "2 m/s"}, "segments": segments})
    v = Vehicle.model_validate(veh)
    return LaavMotion(command_table(m, v, G_PAPER), v, m.start)


def test_step_response_is_eq19_with_its_zero():
    """From rest, r(t) = K d [s(t) + T3 s'(t)], s the unit step response of Eq. 21."""
    veh = vehicle(T3)
    mo = _motion(veh, [{"duration": "100 s", "rudder": "10 deg"}])
    v = Vehicle.model_validate(veh)
    k, z, wn = v.yaw.gain * math.radians(10), v.yaw.zeta, v.yaw.omega_n
    t = np.linspace(0.0, 30.0, 301)
    wd = wn * math.sqrt(1 - z * z)
    env = np.exp(-z * wn * t)
    s = 1 - env * (z / math.sqrt(1 - z * z) * np.sin(wd * t) + np.cos(wd * t))   # Eq. 21
    ds = env * wn / math.sqrt(1 - z * z) * np.sin(wd * t)                        # its rate
    got = mo.evaluate(t)
    np.testing.assert_allclose(got.dheading, k * (s + T3 * ds), rtol=0, atol=1e-15)
    # the zero makes an overshoot the paper's response does not have at this damping
    paper = _motion(vehicle(), [{"duration": "100 s", "rudder": "10 deg"}]).evaluate(t)
    assert got.dheading.max() > paper.dheading.max()
    late = np.array([99.0])
    assert mo.evaluate(late).dheading[0] == pytest.approx(k, rel=1e-8)   # same steady rate


def test_heading_is_the_exact_integral_and_rates_continuous():
    mo = _motion(vehicle(T3, sway=-1.0), MANOEUVRES)
    starts = mo.commands.t
    for tb in starts[1:]:
        left = mo.evaluate(np.array([tb - 1e-9]))
        right = mo.evaluate(np.array([tb + 1e-9]))
        assert abs(left.dheading[0] - right.dheading[0]) < 1e-9      # r is C0 ...
        assert abs(left.v[0] - right.v[0]) < 1e-9                    # ... and so is v
    t = np.array([15.0, 100.0, 200.0, 330.0, 379.0])
    s = mo.evaluate(t)
    for ti, psi in zip(t, s.heading, strict=True):
        exact, _ = quad(lambda x: mo.evaluate(np.array([x])).dheading[0], 0.0, ti, limit=400,
                        points=[b for b in starts if b < ti], epsabs=1e-13, epsrel=1e-13)
        assert psi == pytest.approx(exact, abs=1e-10)
    # r' and v' are the derivatives of r and v (central differences, inside segments)
    t = np.array([20.0, 110.0, 250.0, 300.0])
    h = 1e-5
    sp, sm = mo.evaluate(t + h), mo.evaluate(t - h)
    dv = mo.evaluate(t).dv
    np.testing.assert_allclose(dv, (sp.v - sm.v) / (2 * h), rtol=1e-6, atol=1e-10)
    assert np.abs(dv).max() > 1e-4
    assert not mo.continuous_rates and _motion(vehicle(T3), MANOEUVRES).continuous_rates


@pytest.mark.parametrize("sway", [None, -1.0])
def test_strapdown_reproduces_truth_with_the_zero(make_mission, sway):
    path = make_mission(MANOEUVRES, rate="100 Hz", vehicle=vehicle(T3, sway))
    traj = generate(load_inputs(path, imu="none"))
    d = differences(traj, strapdown(traj))
    assert d["horizontal_m"].max() < 1e-4
    assert d["depth_m"].max() < 1e-5
    assert d["attitude_rad"].max() < 1e-9


def test_zero_t3_is_bit_identical_to_the_paper_model(make_mission):
    base = generate(load_inputs(make_mission(MANOEUVRES, vehicle=vehicle(), name="a"),
                                imu="none"))
    zero = generate(load_inputs(make_mission(MANOEUVRES, vehicle=vehicle(0.0), name="b"),
                                imu="none"))
    for name in ("lat", "lon", "depth", "att", "vel_n", "vel_b", "rate_b"):
        np.testing.assert_array_equal(getattr(zero.nav, name), getattr(base.nav, name))
    np.testing.assert_array_equal(zero.imu.dtheta_true, base.imu.dtheta_true)


def test_a_known_zero_is_recovered_within_3_percent(tmp_path):
    from helpers.identify_synth import MISSION, noisy
    from helpers.vehicle_trials import generate_with

    from uuvgen.identify import LaavIdentifier

    known = vehicle(T3)
    trial = noisy(generate_with(tmp_path, known, MISSION))
    ident = LaavIdentifier(generations=50, zero=True, channels=("speed", "yaw")).fit(trial)
    p = ident.params_
    assert ident.identified_["T_3"] is True
    assert p["T_3"] == pytest.approx(T3, rel=0.03)
    assert p["omega_n2"] == pytest.approx(0.5, rel=0.03)
    assert p["xi_2"] == pytest.approx(Vehicle.model_validate(known).yaw.zeta, rel=0.03)
    assert 0 < ident.stderr_["T_3"] < 0.03 * T3
    plain = LaavIdentifier(generations=50, channels=("speed", "yaw")).fit(trial)
    assert plain.identified_["T_3"] == "not requested" and plain.params_["T_3"] == 0.0
    assert ident.rmse_["yaw"] < 0.5 * plain.rmse_["yaw"]
