"""The LAAV channels against the paper's closed forms (Eq. 7, 21, 24, 27, 32) and exact math."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import TABLE2
from scipy.integrate import quad
from scipy.linalg import expm

from uuvgen.config.mission import Mission
from uuvgen.config.vehicle import Vehicle
from uuvgen.model.channel import SETTLE_E_FOLDS, Dynamics, PiecewiseChannel, State, free_response
from uuvgen.model.laav import LaavMotion, command_table
from uuvgen.nav.earth import G_PAPER

V = Vehicle.model_validate(TABLE2)
T = np.linspace(0.0, 400.0, 4001)


def rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def underdamped_step(t, k, zeta, wn):
    """1 - exp(-zeta wn t) (zeta/sqrt(1-zeta^2) sin(wd t) + cos(wd t)): Eq. 21, 24, 32."""
    wd = wn * math.sqrt(1 - zeta**2)
    return k * (1 - np.exp(-zeta * wn * t) * (zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t)
                                             + np.cos(wd * t)))


def mission(segments, speed="0 m/s", pitch="0 deg"):
    return Mission.model_validate({
        "schema_version": 1, "name": "t", "rate": "10 Hz",
        "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "10 deg",
                  "speed": speed, "pitch": pitch},
        "segments": segments})


def motion(m, vehicle=V):
    return LaavMotion(command_table(m, vehicle, G_PAPER), vehicle, m.start)


def test_surge_step_from_rest_is_eq7():
    u0, du = 0.0, 2.5
    m = motion(mission([{"duration": "400 s", "speed": "2.5 m/s"}]))
    z, wn = V.surge.zeta, V.surge.omega_n
    s1 = 1 / (wn * (z - math.sqrt(z * z - 1)))   # Eq. 8
    s2 = 1 / (wn * (z + math.sqrt(z * z - 1)))
    eq7 = u0 + du * (1 + np.exp(-T / s1) / (s2 / s1 - 1) + np.exp(-T / s2) / (s1 / s2 - 1))
    assert rel(m.evaluate(T).u - u0, eq7 - u0) < 1e-9


def test_yaw_rate_roll_pitch_steps_are_eq21_eq24_eq32():
    u = 2.0
    m = motion(mission([{"duration": "400 s", "speed": "2 m/s", "rudder": "10 deg",
                         "stern": "-5 deg"}], speed="2 m/s", pitch="0.5 deg"))
    s = m.evaluate(T)
    k_r = V.yaw.gain * math.radians(10)
    r = underdamped_step(T, k_r, V.yaw.zeta, V.yaw.omega_n)               # Eq. 21
    assert rel(s.dheading, r) < 1e-9
    phi_max = math.atan(k_r * u / G_PAPER)                                    # Eq. 26
    phi = underdamped_step(T, phi_max, V.roll.zeta, V.roll.omega_n)       # Eq. 24
    assert rel(s.roll, phi) < 1e-9
    theta0 = math.radians(0.5)
    k_s = V.pitch.gain * math.radians(-5)
    # Eq. 32 as printed, theta0 + K ds [1 - ...], is the response to a step of the target
    # from theta0 to theta0 + K ds; the channel steps from theta0 to K ds. Same shape:
    theta = theta0 + underdamped_step(T, k_s - theta0, V.pitch.zeta, V.pitch.omega_n)
    assert rel(s.pitch - theta0, theta - theta0) < 1e-9
    # Rates are the exact derivatives.
    h = 1e-4
    up, dn = m.evaluate(T + h), m.evaluate(np.abs(T - h))
    fd = (up.roll - dn.roll) / (2 * h)
    assert np.max(np.abs(fd[1:] - s.droll[1:])) < 1e-8 * np.max(np.abs(s.droll))


def test_roll_recovery_is_continuous_form_of_eq27():
    """After a settled turn the roll decays as phi0 e^{-decay t} sin(wd t + beta)/sin(beta)."""
    veh = Vehicle.model_validate({**TABLE2, "roll": {
        "zeta": 0.6183, "omega_n": "0.0299 rad/s",
        "recovery": {"decay": "0.02 1/s", "omega_n": "0.05 rad/s"}}})
    m = motion(mission([{"duration": "3000 s", "speed": "2 m/s", "rudder": "20 deg"},
                        {"duration": "600 s"}], speed="2 m/s"), veh)
    t_end = 3000.0
    phi0 = m.evaluate(np.array([t_end])).roll[0]
    assert abs(m.evaluate(np.array([t_end])).droll[0]) < 1e-12  # the turn has settled
    xi4 = 0.02 / 0.05
    wd4 = 0.05 * math.sqrt(1 - xi4**2)
    beta = math.acos(xi4)
    tau = np.linspace(0, 600, 601)
    documented = phi0 * np.exp(-0.02 * tau) * np.sin(wd4 * tau + beta) / math.sin(beta)
    got = m.evaluate(t_end + tau).roll
    assert rel(got, documented) < 1e-9
    # Eq. 27's envelope and phase: value phi0 and zero rate at the switch (C1), and the
    # recovery uses its own dynamics, not the turning ones.
    assert got[0] == pytest.approx(phi0, rel=1e-12)


@pytest.mark.parametrize("zeta", [0.3, 0.9999999999999, 1.0, 1.0000000000001, 1.8])
def test_transition_matrix_is_expm(zeta):
    dyn = Dynamics(zeta, 0.7)
    a = np.array([[0, 1], [-0.49, -2 * zeta * 0.7]])
    for tau in (0.0, 0.3, 4.0, 25.0):
        phi = expm(a * tau)
        y, dy, _ = free_response(dyn, 0.0, State(1.0, 0.0), np.array([tau]))
        y2, dy2, _ = free_response(dyn, 0.0, State(0.0, 1.0), np.array([tau]))
        np.testing.assert_allclose([[y[0], y2[0]], [dy[0], dy2[0]]], phi, rtol=1e-9, atol=1e-13)


@pytest.mark.parametrize("zeta", [0.05, 0.7, 1.0, 1.5, 6.0])
def test_transient_dropped_after_settle_time_is_below_rounding(zeta):
    """``free_response`` skips the transient after ``settle_time``: there the full state
    transition (all four entries of Phi) is below 1e-17, in every damping regime."""
    wn = 0.7
    dyn = Dynamics(zeta, wn)
    sigma = zeta * wn
    for tau in dyn.settle_time * np.array([1.0, 1.5, 3.0]):
        c, s = dyn.transition(np.array([tau]))
        phi = [c + sigma * s, s, -wn**2 * s, c - sigma * s]   # C I + S (A + sigma I)
        assert max(abs(float(x[0])) for x in phi) < 1e-17 * max(1.0, wn**2)
    c, s = dyn.transition(np.array([dyn.settle_time / SETTLE_E_FOLDS * 30.0]))  # 30 e-folds: not yet
    assert max(abs(float(c[0])), abs(float(s[0]))) > 1e-17


def test_piecewise_channel_is_c1_and_integral_exact():
    starts = [0.0, 30.0, 45.5, 200.0]
    ch = PiecewiseChannel(starts, [1.0, -2.0, 0.5, 0.0],
                          [Dynamics(0.4, 0.5), Dynamics(1.3, 0.2), Dynamics(0.7, 1.1),
                           Dynamics(1.0, 0.3)], State(0.2, -0.1))
    eps = 1e-9
    for tb in starts[1:]:
        left = ch.evaluate(np.array([tb - eps]))
        right = ch.evaluate(np.array([tb + eps]))
        assert abs(left[0][0] - right[0][0]) < 1e-8
        assert abs(left[1][0] - right[1][0]) < 1e-7
    t = np.array([10.0, 44.0, 120.0, 400.0])
    _, _, integ = ch.evaluate(t)
    for ti, ii in zip(t, integ, strict=True):
        exact, _ = quad(lambda x: ch.evaluate(np.array([x]))[0][0], 0, ti, limit=400,
                        points=[s for s in starts if s < ti], epsabs=1e-12, epsrel=1e-12)
        assert ii == pytest.approx(exact, rel=1e-9, abs=1e-9)


def test_speed_scaled_gain_and_roll_trim():
    veh = Vehicle.model_validate({**TABLE2,
        "yaw": {**TABLE2["yaw"], "gain_speed_exponent": 1, "gain_reference_speed": "2 m/s"},
        "pitch": {**TABLE2["pitch"], "gain_speed_exponent": 2, "gain_reference_speed": "2 m/s"},
        "roll": {**TABLE2["roll"], "trim": "0.16 deg/(m/s)^2"}})
    m = mission([{"duration": "2000 s", "speed": "3 m/s", "rudder": "10 deg", "stern": "4 deg"},
                 {"duration": "4000 s", "rudder": "0 deg"}], speed="3 m/s")
    ct = command_table(m, veh, G_PAPER)
    assert ct.yaw_rate[0] == pytest.approx(veh.yaw.gain * 1.5 * math.radians(10), rel=1e-12)
    assert ct.pitch[0] == pytest.approx(veh.pitch.gain * 2.25 * math.radians(4), rel=1e-12)
    s = motion(m, veh).evaluate(np.array([1999.0, 5999.0]))
    assert s.dheading[0] == pytest.approx(ct.yaw_rate[0], rel=1e-9)
    # Straight at 3 m/s the roll settles at the trim 0.16 deg * 9.
    assert math.degrees(s.roll[1]) == pytest.approx(0.16 * 9, rel=1e-6)


def test_command_exponent_law_and_its_inverse():
    """K(u) d_ref sign(d) |d/d_ref|^m: sublinear in the rudder, odd, K the secant gain at
    d_ref; a target-given segment gets the command that law inverts to."""
    law = {"gain_speed_exponent": 1.4, "gain_reference_speed": "2 m/s",
           "gain_command_exponent": 0.8, "gain_reference_command": "4 deg"}
    veh = Vehicle.model_validate({**TABLE2, "yaw": {**TABLE2["yaw"], **law},
                                  "pitch": {**TABLE2["pitch"], **law,
                                            "gain_command_exponent": 1.3}})
    m = mission([{"duration": "500 s", "speed": "3 m/s", "rudder": "4 deg", "stern": "4 deg"},
                 {"duration": "500 s", "rudder": "-16 deg", "stern": "-1 deg"},
                 {"duration": "500 s", "yaw_rate": "0.05 deg/s", "pitch": "-2 deg"}],
                speed="3 m/s")
    ct = command_table(m, veh, G_PAPER)
    k_yaw = veh.yaw.gain * 1.5**1.4
    k_pitch = veh.pitch.gain * 1.5**1.4
    d4 = math.radians(4)
    assert ct.yaw_rate[0] == pytest.approx(k_yaw * d4, rel=1e-12)       # secant gain at d_ref
    assert ct.yaw_rate[1] == pytest.approx(-k_yaw * d4 * 4**0.8, rel=1e-12)
    assert ct.pitch[1] == pytest.approx(-k_pitch * d4 * 0.25**1.3, rel=1e-12)
    # inverse: the command that gives the target, and back
    assert ct.yaw_rate[2] == pytest.approx(math.radians(0.05), rel=1e-15)
    assert veh.yaw.response(ct.rudder[2], 3.0) == pytest.approx(ct.yaw_rate[2], rel=1e-12)
    assert veh.pitch.response(ct.stern[2], 3.0) == pytest.approx(math.radians(-2), rel=1e-12)
    assert ct.stern[2] < 0 and ct.rudder[2] > 0


def test_a_linear_command_law_is_the_papers_bit_for_bit():
    """m = 1 (with or without a reference command) takes the paper's K(u) d path exactly."""
    m = mission([{"duration": "300 s", "speed": "2 m/s", "rudder": "7 deg", "stern": "3 deg"},
                 {"duration": "300 s", "yaw_rate": "-0.3 deg/s", "pitch": "1 deg"}],
                speed="2 m/s")
    ref = command_table(m, V, G_PAPER)
    veh = Vehicle.model_validate({**TABLE2, "yaw": {**TABLE2["yaw"], "gain_command_exponent": 1,
                                                    "gain_reference_command": "3 deg"}})
    ct = command_table(m, veh, G_PAPER)
    for name in ("yaw_rate", "pitch", "rudder", "stern"):
        assert np.array_equal(getattr(ct, name), getattr(ref, name)), name


@pytest.mark.parametrize("bad, msg", [
    ({"gain_command_exponent": 0.8}, "needs gain_reference_command"),
    ({"gain_command_exponent": 0.0, "gain_reference_command": "2 deg"}, "must be in"),
])
def test_a_command_exponent_needs_its_reference(bad, msg):
    with pytest.raises(ValueError, match=msg):
        Vehicle.model_validate({**TABLE2, "yaw": {**TABLE2["yaw"], **bad}})
