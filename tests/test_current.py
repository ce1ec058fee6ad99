"""A uniform steady ocean current: drift over ground, the IMU it implies, the artefact, the schema."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from uuvgen.check import differences, strapdown
from uuvgen.generate import generate, load_inputs
from uuvgen.io.artefact import read_trajectory, write_trajectory
from uuvgen.nav import earth

START = {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "89.25 deg"}
TOWARDS_120 = {"speed": "0.25 m/s", "towards": "120 deg"}
C_N, C_E = 0.25 * math.cos(math.radians(120)), 0.25 * math.sin(math.radians(120))
MANOEUVRES = [
    {"duration": "60 s", "speed": "2.5 m/s"},
    {"duration": "60 s", "rudder": "-30 deg", "stern": "10 deg"},
    {"duration": "60 s", "speed": "4 m/s", "rudder": "20 deg"},
]


def run(path, model="laav"):
    return generate(load_inputs(path, imu="none"), model=model)


def _metres(nav):
    """North and east distance from the start (m): meridian arc and parallel, mid-point radii
    (exact to far below a micrometre over these few hundred metres)."""
    h = -nav.depth
    r_m, r_n = earth.radii(0.5 * (nav.lat + nav.lat[0]))
    north = (nav.lat - nav.lat[0]) * (r_m + 0.5 * (h + h[0]))
    east = (nav.lon - nav.lon[0]) * (r_n + 0.5 * (h + h[0])) * np.cos(0.5 * (nav.lat + nav.lat[0]))
    return north, east


def test_at_rest_in_the_water_drifts_c_t_and_feels_only_coriolis(make_mission):
    p = make_mission([{"duration": "600 s"}], start={**START, "speed": "0 m/s"}, rate="10 Hz",
                     current=TOWARDS_120)
    traj = run(p)
    t = traj.nav.t - traj.nav.t[0]
    north, east = _metres(traj.nav)
    np.testing.assert_allclose(north, C_N * t, rtol=0, atol=1e-6)
    np.testing.assert_allclose(east, C_E * t, rtol=0, atol=1e-6)
    assert np.all(traj.nav.depth == 10.0)
    np.testing.assert_allclose(traj.nav.vel_n, np.broadcast_to([C_N, C_E, 0], traj.nav.vel_n.shape),
                               rtol=0, atol=1e-15)
    np.testing.assert_array_equal(traj.nav.current_n, np.broadcast_to([C_N, C_E, 0.0], (len(t), 3)))
    # f^n = (2 w_ie + w_en) x c - g^n: no dc/dt term, Coriolis and transport rate only,
    # at each interval's latitude (the drift moves it by 1e-5 rad)
    lat = 0.5 * (traj.nav.lat[1:] + traj.nav.lat[:-1])
    h = -10.0
    r_m, r_n = earth.radii(lat)
    w = earth.OMEGA_IE
    zero = np.zeros_like(lat)
    w_en = np.column_stack([C_E / (r_n + h) + zero, -C_N / (r_m + h), -C_E * np.tan(lat) / (r_n + h)])
    w_ie = np.column_stack([w * np.cos(lat), zero, -w * np.sin(lat)])
    f_n = np.cross(2 * w_ie + w_en, [C_N, C_E, 0.0]) - [0.0, 0.0, earth.G_PAPER]
    psi = math.radians(89.25)
    c_bn = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]])
    np.testing.assert_allclose(traj.imu.accel_true, f_n @ c_bn, rtol=0, atol=1e-13)
    np.testing.assert_allclose(traj.imu.gyro_true, (w_ie + w_en) @ c_bn, rtol=0, atol=1e-17)
    still = np.cross(2 * w_ie, [0.0, 0.0, 0.0]) - [0.0, 0.0, earth.G_PAPER]
    assert np.abs((f_n - still) @ c_bn).max() > 1e-5  # the Coriolis term is there (2 w c ~ 3e-5)


@pytest.mark.parametrize("model", ["laav", "psins"])
def test_current_adds_to_velocity_and_only_coriolis_to_the_imu(make_mission, model):
    still = run(make_mission(MANOEUVRES, start=START, name="still"), model)
    moving = run(make_mission(MANOEUVRES, start=START, name="moving",
                              current={"north": f"{C_N} m/s", "east": f"{C_E} m/s"}), model)
    assert still.nav.current_n is None
    for name in ("att", "rate_b", "vel_b", "depth"):
        np.testing.assert_array_equal(getattr(moving.nav, name), getattr(still.nav, name))
    np.testing.assert_allclose(moving.nav.vel_n - still.nav.vel_n,
                               np.broadcast_to([C_N, C_E, 0.0], still.nav.vel_n.shape), rtol=0, atol=1e-14)
    # the specific force differs by (2 w_ie + w_en) x c and the w_en change: ~1e-5 m/s^2, not more
    df = np.abs(moving.imu.accel_true - still.imu.accel_true).max()
    assert 1e-7 < df < 5e-5
    dw = np.abs(moving.imu.gyro_true - still.imu.gyro_true).max()
    assert 1e-10 < dw < 1e-7   # transport rate c / R


def test_strapdown_reproduces_truth_with_a_current(make_mission):
    p = make_mission(MANOEUVRES, start=START, rate="100 Hz", current=TOWARDS_120)
    traj = run(p)
    d = differences(traj, strapdown(traj))
    assert d["horizontal_m"].max() < 1e-4
    assert d["depth_m"].max() < 1e-5
    assert d["attitude_rad"].max() < 1e-9


def test_current_round_trips_through_the_artefact(make_mission, tmp_path):
    traj = run(make_mission(MANOEUVRES[:1], start=START, current=TOWARDS_120))
    back = read_trajectory(write_trajectory(tmp_path / "c.h5", traj))
    np.testing.assert_array_equal(back.nav.current_n, traj.nav.current_n)


@pytest.mark.parametrize("current, words", [
    ({"speed": "0.25 m/s", "towards": "120 deg", "north": "0.1 m/s"}, "not both"),
    ({"speed": "0.25 m/s"}, "both speed and towards"),
    ({"speed": "0.25 deg", "towards": "120 deg"}, "speed"),
    ({"north": "0.1 m/s", "up": "1 m/s"}, "up"),
])
def test_bad_current_is_one_line(make_mission, current, words):
    p = make_mission(MANOEUVRES[:1], start=START, current=current)
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(p), "-o",
                        str(p.with_suffix(".h5"))], capture_output=True, text=True)
    assert r.returncode != 0 and r.returncode < 10
    line = r.stderr.strip()
    assert "\n" not in line and "current" in line and words in line, line


# --- estimating the current from a trial (uuvgen.segment.current, infer_plan) ---------------

@pytest.fixture(scope="module")
def table3_current_trial():
    """Table 3 at 1 Hz in the 0.25 m/s current towards 120 deg, with noise on the logged
    velocity (2 cm/s) and attitude (0.02 deg)."""
    import copy

    import yaml
    from helpers import MISSIONS

    doc = yaml.safe_load((MISSIONS / "table3.yaml").read_text())
    doc["current"] = TOWARDS_120
    doc["vehicle"] = str((MISSIONS / doc["vehicle"]).resolve())
    doc.pop("imu")
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "t3c.yaml"
        p.write_text(yaml.safe_dump(doc))
        clean = generate(load_inputs(p, imu="none", rate_hz=1.0))
    rng = np.random.default_rng(7)
    noisy = copy.deepcopy(clean)
    noisy.nav.vel_n = noisy.nav.vel_n + rng.normal(0, 0.02, noisy.nav.vel_n.shape)
    noisy.nav.att = noisy.nav.att + rng.normal(0, math.radians(0.02), noisy.nav.att.shape)
    noisy.nav.att[:, 2] %= 2 * math.pi
    noisy.nav.current_n = None   # a trial's logged current is the check, never the input
    return clean, noisy


def test_current_of_a_generated_trial_is_recovered_exactly(table3_current_trial):
    from uuvgen.segment.current import estimate_current

    clean, _ = table3_current_trial
    est = estimate_current(clean.nav)
    assert abs(est.north - C_N) < 1e-9 and abs(est.east - C_E) < 1e-9
    assert est.significant and abs(est.towards_deg - 120.0) < 1e-6


@pytest.mark.parametrize("speed_source", ["u", "vel_n"])
def test_current_of_a_noisy_trial_is_recovered_within_1_cm_s(table3_current_trial, speed_source):
    """The estimate does not depend on the speed the segmenter analyses; with u (through
    the water) the settings are Table 3's."""
    from uuvgen.segment import TrialSegmenter, infer_plan

    _, trial = table3_current_trial
    seg = TrialSegmenter(speed_source=speed_source).fit(trial)
    plan = infer_plan(seg.segments_, trial)
    est = plan.current
    assert est is not None and est.significant
    assert math.hypot(est.north - C_N, est.east - C_E) < 0.01, est
    # the standard errors cover the error and are not vacuous
    assert abs(est.north - C_N) < 3 * est.sigma_north and abs(est.east - C_E) < 3 * est.sigma_east
    assert max(est.sigma_north, est.sigma_east) < 0.01
    north, east = plan.mission.current.n_e
    assert abs(north - est.north) < 1e-4 and abs(east - est.east) < 1e-4
    # the speed settings are through the water: Table 3's 2.5 and 4 m/s, not over ground
    if speed_source == "vel_n":
        return   # |vel_n| varies with the heading in a current: the segmenter sees more changes
    speeds = np.array([s.speed for s in plan.mission.segments if s.speed is not None])
    assert np.all(np.min(np.abs(speeds[:, None] - [2.5, 4.0]), axis=1) < 0.1), speeds
    assert abs(plan.mission.start.speed - 0.0) < 0.1


def test_no_current_is_not_significant_and_stays_out_of_the_plan(tmp_path):
    from helpers import MISSIONS

    from uuvgen.segment import TrialSegmenter, infer_plan, plan_document

    clean = generate(load_inputs(MISSIONS / "table3.yaml", imu="none", rate_hz=1.0))
    seg = TrialSegmenter().fit(clean)
    plan = infer_plan(seg.segments_, clean)
    assert plan.current is not None and not plan.current.significant
    assert plan.current.speed < 1e-9
    assert plan.mission.current is None and "current" not in plan_document(plan)


def test_a_single_heading_cannot_tell_the_current(make_mission):
    from uuvgen.errors import InputError
    from uuvgen.segment.current import estimate_current

    traj = run(make_mission(MANOEUVRES[:1], start=START, current=TOWARDS_120))
    with pytest.raises(InputError, match="heading does not vary"):
        estimate_current(traj.nav)


def test_importer_ignores_a_logged_current(tmp_path):
    from helpers import DATA

    from uuvgen.io.trial_csv import read_trial_csv

    src = DATA / "remus100_trialK_1hz.csv"
    if not src.exists():
        pytest.fail(f"{src} missing")
    traj, _ = read_trial_csv(src, stern_sign=-1)
    assert traj.nav.current_n is None


def test_segment_cli_reports_the_current_and_writes_it_into_the_plan(table3_current_trial, tmp_path):
    import json

    import yaml

    _, trial = table3_current_trial
    src = write_trajectory(tmp_path / "trial.h5", trial)
    plan = tmp_path / "plan.yaml"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "segment", str(src), "--plan", str(plan),
                        "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    est = json.loads(r.stdout)["current"]
    assert est["significant"] and math.hypot(est["north_mps"] - C_N, est["east_mps"] - C_E) < 0.01
    doc = yaml.safe_load(plan.read_text())
    assert set(doc["current"]) == {"north", "east"}
    for key in ("north", "east"):
        value, unit = doc["current"][key].split()
        assert unit == "m/s" and abs(float(value) - est[f"{key}_mps"]) <= 5e-5
