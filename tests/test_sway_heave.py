"""Sway and heave through the water (yaw.sway: v = k_v u r, pitch.heave: w = k_w u theta):
the kinematics, the exact IMU, the zero path, and the recovery of known coefficients."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from helpers import TABLE2

from uuvgen.check import differences, strapdown
from uuvgen.generate import generate, load_inputs
from uuvgen.identify.kinematic import fit_sway_heave, fit_track, regress
from uuvgen.identify.signals import channel_signals
from uuvgen.model.params import LaavParams
from uuvgen.nav.rotation import dcm_nb

K_V, K_W = -0.5, 0.09   # s; rad/rad (REMUS flies at an angle of attack of ~9 % of its pitch)
X_P = 3.9               # m, the pivot point (REMUS: v ~ -3.9 r)
MANOEUVRES = [
    {"duration": "100 s", "speed": "2.5 m/s"},
    {"duration": "120 s", "rudder": "20 deg", "stern": "-10 deg"},
    {"duration": "120 s", "speed": "4 m/s", "rudder": "-30 deg", "stern": "10 deg"},
    {"duration": "100 s"},
]


def vehicle(k_v=None, k_w=None, x_p=None):
    v = copy.deepcopy(TABLE2)
    if k_v is not None:
        v["yaw"]["sway"] = f"{k_v} s"
    if x_p is not None:
        v["yaw"]["pivot"] = f"{x_p} m"
    if k_w is not None:
        v["pitch"]["heave"] = k_w
    return v


def run(make_mission, veh, rate="10 Hz", name="m"):
    return generate(load_inputs(make_mission(MANOEUVRES, rate=rate, vehicle=veh, name=name),
                                imu="none"))


def _heading_rate(nav):
    """The yaw channel's state r (heading rate) from the body rates (exact ZYX relation)."""
    p, q, r = nav.rate_b.T
    roll, pitch = nav.att[:, 0], nav.att[:, 1]
    return (q * np.sin(roll) + r * np.cos(roll)) / np.cos(pitch)


def test_body_velocity_is_u_k_v_u_r_k_w_u_theta_and_vel_n_its_rotation(make_mission):
    traj = run(make_mission, vehicle(K_V, K_W))
    nav = traj.nav
    u = nav.vel_b[:, 0]
    np.testing.assert_allclose(nav.vel_b[:, 1], K_V * u * _heading_rate(nav), rtol=0, atol=1e-12)
    np.testing.assert_allclose(nav.vel_b[:, 2], K_W * u * nav.att[:, 1], rtol=0, atol=1e-12)
    assert np.abs(nav.vel_b[:, 1]).max() > 0.01 and np.abs(nav.vel_b[:, 2]).max() > 0.001
    np.testing.assert_allclose(np.einsum("nij,nj->ni", dcm_nb(nav.att), nav.vel_b), nav.vel_n,
                               rtol=0, atol=1e-12)


def test_heave_changes_depth_by_the_integral_of_its_vertical_velocity(make_mission):
    """w = k_w u theta adds C_b^n[2,2] w = cos(roll) cos(pitch) w to the down velocity; its
    integral is the depth difference from the paper's model (same channels)."""
    base = run(make_mission, vehicle(), name="a").nav
    heave = run(make_mission, vehicle(k_w=K_W), name="b").nav
    np.testing.assert_array_equal(heave.att, base.att)
    vd = heave.vel_n[:, 2] - base.vel_n[:, 2]
    np.testing.assert_allclose(vd, np.cos(base.att[:, 0]) * np.cos(base.att[:, 1]) * K_W
                               * base.vel_b[:, 0] * base.att[:, 1], rtol=0, atol=1e-12)
    t = heave.t
    trapz = np.concatenate([[0.0], np.cumsum(0.5 * (vd[1:] + vd[:-1]) * np.diff(t))])
    dz = heave.depth - base.depth
    assert np.abs(dz).max() > 0.05                     # a visible effect ...
    np.testing.assert_allclose(dz, trapz, rtol=0, atol=2e-3)   # ... and the right one


def test_strapdown_reproduces_truth_with_sway_and_heave(make_mission):
    traj = run(make_mission, vehicle(K_V, K_W), rate="100 Hz")
    d = differences(traj, strapdown(traj))
    assert d["horizontal_m"].max() < 1e-4
    assert d["depth_m"].max() < 1e-5
    assert d["attitude_rad"].max() < 1e-9


def test_zero_coefficients_are_bit_identical_to_the_paper_model(make_mission):
    base = run(make_mission, vehicle(), name="a")
    zero = run(make_mission, vehicle(0.0, 0.0), name="b")
    for name in ("t", "lat", "lon", "depth", "att", "vel_n", "vel_b", "rate_b"):
        np.testing.assert_array_equal(getattr(zero.nav, name), getattr(base.nav, name))
    np.testing.assert_array_equal(zero.imu.dv_true, base.imu.dv_true)
    np.testing.assert_array_equal(zero.imu.dtheta_true, base.imu.dtheta_true)
    assert not base.nav.vel_b[:, 1:].any()


@pytest.mark.parametrize("x_p, k_w", [(X_P, K_W), (-1.5, -0.05)])
def test_regression_recovers_known_coefficients_within_3_percent(make_mission, x_p, k_w):
    traj = run(make_mission, vehicle(k_w=k_w, x_p=x_p))
    n = len(traj.nav.t)
    signals, _ = channel_signals(traj, 0, n)
    values, stderr, notes = fit_sway_heave(traj, 0, n, signals)
    assert not notes
    assert values["x_p"] == pytest.approx(x_p, rel=0.03)
    assert values["k_w"] == pytest.approx(k_w, rel=0.03)
    assert 0 <= stderr["x_p"] < 0.01 * abs(x_p) and 0 <= stderr["k_w"] < 0.01 * abs(k_w)


def test_the_pivot_point_sways_by_minus_x_p_r_and_adds_to_k_v(make_mission):
    nav = run(make_mission, vehicle(k_v=K_V, x_p=X_P)).nav
    u, r = nav.vel_b[:, 0], _heading_rate(nav)
    np.testing.assert_allclose(nav.vel_b[:, 1], (K_V * u - X_P) * r, rtol=0, atol=1e-12)


def test_strapdown_reproduces_truth_with_the_pivot_point(make_mission):
    traj = run(make_mission, vehicle(k_w=K_W, x_p=X_P), rate="100 Hz")
    d = differences(traj, strapdown(traj))
    assert d["horizontal_m"].max() < 1e-4 and d["depth_m"].max() < 1e-5
    assert d["attitude_rad"].max() < 1e-9


def _without_v_w(traj):
    out = copy.deepcopy(traj)
    out.nav.vel_b = out.nav.vel_b.copy()
    out.nav.vel_b[:, 1:] = 0.0
    return out


def _fit(traj):
    n = len(traj.nav.t)
    signals, _ = channel_signals(traj, 0, n)
    return fit_sway_heave(traj, 0, n, signals)


@pytest.mark.parametrize("x_p, k_w", [(X_P, K_W), (-1.5, -0.05)])
def test_without_logged_v_w_the_track_and_depth_give_them_within_3_percent(make_mission,
                                                                           x_p, k_w):
    values, stderr, notes = _fit(_without_v_w(run(make_mission, vehicle(k_w=k_w, x_p=x_p))))
    assert values["x_p"] == pytest.approx(x_p, rel=0.03)
    assert values["k_w"] == pytest.approx(k_w, rel=0.03)
    assert 0 < stderr["x_p"] < 0.03 * abs(x_p) and 0 < stderr["k_w"] < 0.03 * abs(k_w)
    assert len(notes) == 2 and all("estimated from the track and depth" in n for n in notes)


def test_in_a_current_an_over_ground_body_velocity_is_not_taken_for_sway(make_mission):
    """Trial K logs u, v, w over ground: v then holds the current's projection. The track's
    joint estimate separates the current (within 1 cm/s) and the coefficients (3 %)."""
    current = {"north": "-0.125 m/s", "east": "0.2165 m/s"}
    path = make_mission(MANOEUVRES + [{"duration": "150 s", "rudder": "-25 deg"},
                                      {"duration": "100 s", "rudder": "0 deg"}],
                        vehicle=vehicle(k_w=K_W, x_p=X_P), current=current)
    traj = generate(load_inputs(path, imu="none"))
    nav = traj.nav
    nav.vel_b = np.einsum("nji,nj->ni", dcm_nb(nav.att), nav.vel_n)   # over ground, like K
    n = len(nav.t)
    signals, _ = channel_signals(traj, 0, n)
    track = fit_track(traj, 0, n, signals)
    assert track is not None and track.current_significant
    assert abs(track.values["c_N"] + 0.125) < 0.01 and abs(track.values["c_E"] - 0.2165) < 0.01
    values, _, notes = fit_sway_heave(traj, 0, n, signals)
    assert values["x_p"] == pytest.approx(X_P, rel=0.03)
    assert values["k_w"] == pytest.approx(K_W, rel=0.03)
    assert any("shows a current" in note for note in notes)
    # the logged regression would have been fooled by the current's projection
    x_logged, _ = regress(-signals["yaw"].y, nav.vel_b[:, 1])
    assert abs(x_logged / X_P - 1) > 0.03


def test_a_straight_level_run_determines_neither_and_a_note_says_so(make_mission):
    path = make_mission([{"duration": "300 s", "speed": "2 m/s"}], vehicle=vehicle())
    values, stderr, notes = _fit(generate(load_inputs(path, imu="none")))
    assert values == {} and stderr == {}
    assert len(notes) == 2 and "x_p" in notes[0] and "k_w" in notes[1]
    assert all("kept from the prior" in n for n in notes)


def test_regress_through_the_origin_and_its_standard_error():
    rng = np.random.default_rng(1)
    x = rng.normal(size=4000)
    y = 0.7 * x + 0.1 * rng.normal(size=4000)
    k, se = regress(x, y)
    assert abs(k - 0.7) < 4 * se and se == pytest.approx(0.1 / np.sqrt(4000), rel=0.1)
    assert all(np.isnan(regress(np.zeros(10), np.ones(10))))


def test_vehicle_doc_round_trip_and_zero_terms_not_written():
    from dataclasses import replace

    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle
    from uuvgen.model.params import table2

    paper = table2()
    doc = paper.to_vehicle_doc()
    assert "sway" not in doc["yaw"] and "heave" not in doc["pitch"]
    assert "k_v" not in paper.as_keys() and "k_w" not in paper.as_keys()
    p = replace(paper, sway=K_V, heave=K_W)
    doc = p.to_vehicle_doc()
    assert doc["yaw"]["sway"] == "-0.5 s" and doc["pitch"]["heave"] == K_W
    back = LaavParams.from_vehicle(validate(Vehicle, doc, "doc"))
    assert back == p.rounded()
    assert LaavParams.from_keys(p.as_keys()) == p


@pytest.mark.parametrize("k_v, k_w, field", [(1000.0, None, "yaw.sway"), (None, -20.0, "pitch.heave")])
def test_implausible_coefficients_are_refused_naming_the_field(make_mission, k_v, k_w, field):
    from uuvgen.config.limits import vehicle_problems
    from uuvgen.generate import check_inputs

    inputs = load_inputs(make_mission(MANOEUVRES, vehicle=vehicle(k_v, k_w)), imu="none")
    assert [f for f, _ in vehicle_problems(inputs.vehicle, [2.5])] == [field]
    with pytest.raises(Exception, match=field.replace(".", r"\.")):
        check_inputs(inputs)
