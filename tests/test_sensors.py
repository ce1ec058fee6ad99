"""Aiding sensors (issue 13): every error-free measurement equals its definition from the
truth of the artefact (computed here independently of uuvgen's own rotation code), bottom
lock follows the altitude, and the seed streams keep the IMU noise unchanged."""

from __future__ import annotations

import copy
import math
import subprocess
import sys

import h5py
import numpy as np
import pytest
from helpers import TABLE2, write_yaml

gsw = pytest.importorskip("gsw", reason="the sensors extra (gsw) is not installed: pip install 'uuvgen[sensors]'")
pygeomag = pytest.importorskip("pygeomag", reason="the sensors extra (pygeomag) is not installed")

WGS_A = 6378137.0
WGS_F = 1.0 / 298.257223563
WGS_E2 = WGS_F * (2 - WGS_F)
LEVER_DVL = [0.6, -0.1, 0.25]
LEVER_GNSS = [-0.2, 0.05, -0.4]
LEVER_P = [-0.5, 0.0, 0.1]
LEVER_USBL = [0.3, 0.1, -0.2]
MIS_DVL = [1.0, -2.0, 45.0]   # deg
MIS_MAG = [0.5, 0.3, -10.0]


def uuvgen(*args):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, timeout=300)


def vec(values, unit):
    return [f"{v} {unit}" for v in values]


IDEAL_SUITE = {
    "schema_version": 1, "name": "ideal",
    "dvl": {"rate": "5 Hz", "offset": "0.3 s", "latency": "0.05 s",
            "lever_arm": vec(LEVER_DVL, "m"), "misalignment": vec(MIS_DVL, "deg"),
            "beam_angle": "30 deg", "min_altitude": "3 m", "max_altitude": "15 m"},
    "pressure": {"rate": "2 Hz", "lever_arm": vec(LEVER_P, "m"), "atmosphere": "10.1325 dbar"},
    "gnss": {"rate": "1 Hz", "lever_arm": vec(LEVER_GNSS, "m"), "max_depth": "0.5 m"},
    "usbl": {"rate": "0.5 Hz", "latency": "0.1 s", "lever_arm": vec(LEVER_USBL, "m"),
             "sound_speed": "1480 m/s"},
    "magnetometer": {"rate": "10 Hz", "misalignment": vec(MIS_MAG, "deg")},
    "lbl": {"rate": "0.5 Hz", "lever_arm": vec(LEVER_USBL, "m"), "sound_speed": "1490 m/s",
            "max_range": "1500 m"},
}
LBL_SITES = [(30.634, 120.199, 35.0), (30.630, 120.205, 32.0), (30.64, 120.22, 30.0)]


def vehicle_with_sway_heave():
    v = copy.deepcopy(TABLE2)
    v["yaw"]["sway"] = "0.8 s"
    v["pitch"]["heave"] = 0.3
    return v


def sensor_mission(tmp_path, suite, name="s", seed=3, segments=None, start_depth="0.2 m",
                   seabed=None):
    veh = write_yaml(tmp_path / f"{name}.vehicle.yaml", vehicle_with_sway_heave())
    sfile = write_yaml(tmp_path / f"{name}.sensors.yaml", suite) if suite is not None else None
    mission = {
        "schema_version": 1, "name": name, "vehicle": veh.name,
        "imu": "../" * 0 + str(__import__("helpers").VEHICLES / "imu" / "paper-5.1.yaml"),
        "rate": "20 Hz", "seed": seed, "date": "2026-03-01",
        "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": start_depth,
                  "heading": "30 deg", "speed": "2 m/s"},
        "current": {"speed": "0.3 m/s", "towards": "120 deg"},
        "seabed": seabed or {"depth": "30 m", "slope_north": "1 %", "slope_east": "-0.5 %"},
        "acoustics": {"usbl": {"lat": "30.630 deg", "lon": "120.205 deg", "depth": "1 m"},
                      "lbl": [{"lat": f"{a} deg", "lon": f"{b} deg", "depth": f"{c} m"}
                              for a, b, c in LBL_SITES]},
        "segments": segments or [
            {"duration": "40 s"},
            {"duration": "60 s", "pitch": "-15 deg"},
            {"duration": "60 s", "rudder": "25 deg"},
            {"duration": "60 s", "pitch": "15 deg"},
            {"duration": "40 s"},
        ],
    }
    if sfile is not None:
        mission["sensors"] = sfile.name
    return write_yaml(tmp_path / f"{name}.yaml", mission)


@pytest.fixture(scope="module")
def ideal_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ideal")
    mission = sensor_mission(tmp, IDEAL_SUITE)
    out = tmp / "run.h5"
    r = uuvgen("generate", mission, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        nav = {k: f["nav"][k][()] for k in f["nav"]}
        aiding = {s: {k: f["aiding"][s][k][()] for k in f["aiding"][s]} for s in f["aiding"]}
        attrs = dict(f.attrs)
    return nav, aiding, attrs, out, mission


# -- independent definitions ------------------------------------------------------------

def c_bn(roll, pitch, yaw):
    """C_b^n of ZYX Euler angles, written out (not uuvgen's code)."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    return np.array([
        [cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
        [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
        [-sp, sr * cp, cr * cp],
    ])


def rows_of(nav, t_valid):
    idx = np.searchsorted(nav["t"], t_valid)
    np.testing.assert_allclose(nav["t"][idx], t_valid, rtol=0, atol=1e-9)
    return idx


def point(nav, j, lever):
    """(lat, lon, depth) of a lever-arm point: NED offset over the radii of curvature."""
    lat, lon, depth = nav["lat"][j], nav["lon"][j], nav["depth"][j]
    d = c_bn(*nav["att"][j]) @ np.asarray(lever)
    w = 1 - WGS_E2 * math.sin(lat) ** 2
    r_n = WGS_A / math.sqrt(w)
    r_m = r_n * (1 - WGS_E2) / w
    h = -depth
    return lat + d[0] / (r_m + h), lon + d[1] / ((r_n + h) * math.cos(lat)), depth + d[2]


def ecef(lat, lon, depth):
    h = -depth
    r_n = WGS_A / math.sqrt(1 - WGS_E2 * math.sin(lat) ** 2)
    return np.array([(r_n + h) * math.cos(lat) * math.cos(lon),
                     (r_n + h) * math.cos(lat) * math.sin(lon),
                     (r_n * (1 - WGS_E2) + h) * math.sin(lat)])


def rel_close(got, want, rtol=1e-9):
    scale = max(1.0, float(np.max(np.abs(want))))
    assert np.max(np.abs(np.asarray(got) - np.asarray(want))) <= rtol * scale


# -- exactness -------------------------------------------------------------------------

def test_dvl_bottom_and_water_track_equal_their_definitions(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    dvl = aiding["dvl"]
    # the run has sway, heave and a current: through-water and over-ground differ
    assert np.abs(nav["vel_b"][:, 1]).max() > 0.01 and np.abs(nav["vel_b"][:, 2]).max() > 0.01
    idx = rows_of(nav, dvl["t_valid"])
    c_db = c_bn(*np.radians(MIS_DVL))          # C_dvl^b
    for k, j in enumerate(idx):
        cbn = c_bn(*nav["att"][j])
        omega = nav["rate_b"][j]
        bt = c_db.T @ (cbn.T @ nav["vel_n"][j] + np.cross(omega, LEVER_DVL))
        wt = c_db.T @ (cbn.T @ (nav["vel_n"][j] - nav["current_n"][j]) + np.cross(omega, LEVER_DVL))
        rel_close(dvl["vel_true"][k], bt)
        rel_close(dvl["water_vel_true"][k], wt)
        # water track = C_b^dvl (vel_b + omega x l): the body velocity through the water
        rel_close(dvl["water_vel_true"][k], c_db.T @ (nav["vel_b"][j] + np.cross(omega, LEVER_DVL)))
    lock = dvl["bottom_lock"].astype(bool)
    assert lock.any() and (~lock).any()
    rel_close(dvl["vel"][lock], dvl["vel_true"][lock])           # error free: measured = truth
    assert np.isnan(dvl["vel"][~lock]).all()
    rel_close(dvl["water_vel"], dvl["water_vel_true"])
    np.testing.assert_allclose(dvl["t"] - dvl["t_valid"], 0.05, atol=1e-9)
    # the Janus beams: unit vectors at 30 deg, azimuths 45 + 90 k
    a = math.radians(30.0)
    az = np.radians([45, 135, 225, 315])
    beams = np.stack([np.sin(a) * np.cos(az), np.sin(a) * np.sin(az), np.full(4, np.cos(a))], -1)
    rel_close(dvl["beams_true"], dvl["vel_true"] @ beams.T)


def test_dvl_bottom_lock_is_lost_and_regained_at_the_spec_altitudes(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    dvl = aiding["dvl"]
    idx = rows_of(nav, dvl["t_valid"])
    alt = np.empty(len(idx))
    for k, j in enumerate(idx):
        lat, lon, depth = point(nav, j, LEVER_DVL)
        # plane seabed: 30 m at the start, +1 % north, -0.5 % east
        w = 1 - WGS_E2 * math.sin(nav["lat"][0]) ** 2
        r_n = WGS_A / math.sqrt(w)
        r_m = r_n * (1 - WGS_E2) / w
        north = (lat - nav["lat"][0]) * r_m
        east = (lon - nav["lon"][0]) * r_n * math.cos(nav["lat"][0])
        alt[k] = 30.0 + 0.01 * north - 0.005 * east - depth
    rel_close(dvl["altitude_true"], alt)
    lock = dvl["bottom_lock"].astype(bool)
    np.testing.assert_array_equal(lock, (alt >= 3.0) & (alt <= 15.0))
    flips = np.flatnonzero(np.diff(lock.astype(int)))
    assert len(flips) >= 2  # gained on the way down (below 15 m altitude) and lost again
    step = np.abs(np.diff(alt)).max()
    for k in flips:
        near = min(abs(alt[k] - 15.0), abs(alt[k] - 3.0), abs(alt[k + 1] - 15.0), abs(alt[k + 1] - 3.0))
        assert near <= step
    assert np.isnan(dvl["altitude"][~lock]).all()
    rel_close(dvl["altitude"][lock], alt[lock])


def test_pressure_is_teos10_of_the_sensor_depth_and_back_to_a_millimetre(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    p = aiding["pressure"]
    idx = rows_of(nav, p["t_valid"])
    pts = np.array([point(nav, j, LEVER_P) for j in idx])
    rel_close(p["depth_true"], pts[:, 2])
    wet = pts[:, 2] > 0
    assert wet.sum() > 100
    want = gsw.p_from_z(-pts[wet, 2], np.degrees(pts[wet, 0])) + 10.1325
    rel_close(p["pressure_true"][wet], want)
    # the depth a user computes from the pressure: within 1 mm of the truth
    back = -gsw.z_from_p(p["pressure_true"][wet] - 10.1325, np.degrees(pts[wet, 0]))
    assert np.abs(back - pts[wet, 2]).max() < 1e-3
    assert np.abs(p["depth"][wet] - pts[wet, 2]).max() < 1e-3
    assert p["pressure_true"].max() > 10.1325 + 10  # it dived more than ~10 m


def test_gnss_is_the_antenna_position_and_only_at_the_surface(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    g = aiding["gnss"]
    idx = rows_of(nav, g["t_valid"])
    pts = np.array([point(nav, j, LEVER_GNSS) for j in idx])
    rel_close(g["lat_true"], pts[:, 0])
    rel_close(g["lon_true"], pts[:, 1])
    rel_close(g["height_true"], -pts[:, 2])
    fix = g["fix"].astype(bool)
    np.testing.assert_array_equal(fix, pts[:, 2] <= 0.5)
    assert fix.any() and (~fix).any()
    rel_close(g["lat"][fix], pts[fix, 0])
    rel_close(g["height"][fix], -pts[fix, 2])
    assert np.isnan(g["lat"][~fix]).all()


def test_usbl_range_is_the_slant_range_and_its_stamp_adds_the_travel_time(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    u = aiding["usbl"]
    idx = rows_of(nav, u["t_valid"])
    site = ecef(math.radians(30.630), math.radians(120.205), 1.0)
    for k, j in enumerate(idx):
        pt = point(nav, j, LEVER_USBL)
        r = np.linalg.norm(ecef(*pt) - site)
        assert abs(u["range_true"][k] - r) <= 1e-9 * r
        assert abs(u["t"][k] - (u["t_valid"][k] + r / 1480.0 + 0.1)) < 1e-9
        assert abs(u["travel_time"][k] - 2 * r / 1480.0) < 1e-12 * r
        rel_close([u["lat"][k], u["lon"][k], u["depth"][k]], pt)
    assert u["valid"].all()


def test_lbl_ranges_are_slant_ranges_with_their_two_way_travel_times(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    lbl = aiding["lbl"]
    idx = rows_of(nav, lbl["t_valid"])
    sites = [ecef(math.radians(a), math.radians(b), c) for a, b, c in LBL_SITES]
    for k, j in enumerate(idx):
        pt = ecef(*point(nav, j, LEVER_USBL))
        r = np.array([np.linalg.norm(pt - s) for s in sites])
        rel_close(lbl["range_true"][k], r)
        rel_close(lbl["travel_time_true"][k], 2 * r / 1490.0)
        np.testing.assert_array_equal(lbl["valid"][k].astype(bool), r <= 1500.0)
        assert abs(lbl["t"][k] - lbl["t_valid"][k] - 2 * r.max() / 1490.0) < 1e-9
    ok = lbl["valid"].astype(bool)
    assert ok.any() and (~ok).any()  # the far transponder is out of range
    rel_close(lbl["range"][ok], lbl["range_true"][ok])
    assert np.isnan(lbl["range"][~ok]).all()


def test_magnetometer_is_the_rotated_wmm_field_and_the_compass_gives_the_heading(ideal_run):
    nav, aiding, _, _, _ = ideal_run
    m = aiding["magnetometer"]
    idx = rows_of(nav, m["t_valid"])
    c_mb = c_bn(*np.radians(MIS_MAG))
    for k, j in enumerate(idx):
        want = c_mb.T @ c_bn(*nav["att"][j]).T @ m["field_n"][k]
        rel_close(m["field_true"][k] * 1e9, want * 1e9)  # in nT
    rel_close(m["field"] * 1e9, m["field_true"] * 1e9)
    err = np.angle(np.exp(1j * (m["heading"] - nav["att"][idx, 2])))
    assert np.abs(err).max() < 1e-9
    # field_n is the World Magnetic Model at the vehicle (anchors + interpolation: < 0.1 nT)
    gm = pygeomag.GeoMag(coefficients_file="wmm/WMM_2025.COF")
    year = 2026 + (31 + 28) / 365
    for k in np.linspace(0, len(idx) - 1, 7).astype(int):
        j = idx[k]
        r = gm.calculate(glat=math.degrees(nav["lat"][j]), glon=math.degrees(nav["lon"][j]),
                         alt=-nav["depth"][j] / 1000, time=year)
        assert np.abs(np.array([r.x, r.y, r.z]) - m["field_n"][k] * 1e9).max() < 0.1


def test_root_attributes_keep_the_suite_and_info_lists_each_sensor(ideal_run):
    _, aiding, attrs, out, mission = ideal_run
    text = attrs["sensors_yaml"]
    text = text.decode() if isinstance(text, bytes) else text
    assert text == (mission.parent / "s.sensors.yaml").read_text()
    r = uuvgen("info", out, "--json")
    assert r.returncode == 0, r.stderr
    import json

    d = json.loads(r.stdout)
    assert set(d["sensors"]) == set(aiding) == {"dvl", "pressure", "gnss", "usbl", "lbl", "magnetometer"}
    assert d["sensors"]["dvl"]["rate_hz"] == 5.0
    assert d["sensors"]["dvl"]["samples"] == len(aiding["dvl"]["t"])
    assert d["sensors"]["gnss"]["fix"] == int(aiding["gnss"]["fix"].sum())
    assert d["problems"] == []
    with h5py.File(out, "r") as f:
        for s in f["aiding"]:
            for ds in f["aiding"][s].values():
                assert "units" in ds.attrs


def test_the_library_path_gives_the_streamed_arrays(ideal_run):
    from uuvgen.generate import generate, load_inputs
    from uuvgen.sensors import simulate_trajectory

    _, aiding, _, _, mission = ideal_run
    inputs = load_inputs(mission)
    records = simulate_trajectory(inputs, generate(inputs))
    for name, rec in records.items():
        for ds, d in rec.datasets.items():
            np.testing.assert_array_equal(d.data, aiding[name][ds], err_msg=f"{name}/{ds}")


def test_schedule_has_the_rate_offset_and_latency():
    from uuvgen.sensors.common import schedule

    rows = schedule(5.0, 0.3, 100.0, 0.05, 2001)
    t = rows * 0.05
    np.testing.assert_allclose(t[0], 0.3)
    np.testing.assert_allclose(np.diff(t), 0.2, atol=1e-12)
    assert t[-1] <= 100.0 and len(rows) == 499


# -- determinism and seed streams ------------------------------------------------------

NOISY = {
    "schema_version": 1,
    "dvl": {"rate": "5 Hz", "beam_noise": "0.005 m/s", "beam_dropout_probability": 0.05,
            "min_altitude": "1 m", "max_altitude": "60 m", "altitude_noise": "0.1 m"},
}


def _arrays(path, group):
    with h5py.File(path, "r") as f:
        return {k: v[()] for k, v in f[group].items()}


def test_same_seed_identical_and_adding_a_sensor_changes_no_other_noise(tmp_path):
    suite_b = copy.deepcopy(NOISY)
    suite_b["gnss"] = {"rate": "1 Hz", "horizontal_noise": "2 m", "vertical_noise": "3 m"}
    segs = [{"duration": "60 s"}, {"duration": "40 s", "rudder": "10 deg"}]
    runs = {}
    for name, suite in (("a", NOISY), ("a2", NOISY), ("b", suite_b), ("none", None)):
        mission = sensor_mission(tmp_path, suite, name=name, segments=segs, start_depth="5 m")
        out = tmp_path / f"{name}.h5"
        r = uuvgen("generate", mission, "-o", out, "-q")
        assert r.returncode == 0, r.stderr
        runs[name] = out
    imu = {k: _arrays(p, "imu") for k, p in runs.items()}
    for k in ("a", "b"):
        for ds in ("dtheta", "dv"):
            np.testing.assert_array_equal(imu[k][ds], imu["none"][ds])
    assert not np.array_equal(imu["none"]["dv"], imu["none"]["dv_true"])  # the IMU is noisy
    a, a2, b = (_arrays(runs[k], "aiding/dvl") for k in ("a", "a2", "b"))
    for ds in a:
        np.testing.assert_array_equal(a[ds], a2[ds])
        np.testing.assert_array_equal(a[ds], b[ds])
    assert not np.allclose(a["beams"], a["beams_true"], equal_nan=True)
    # --sensors none drops them; --sensors FILE overrides the mission's
    mission = sensor_mission(tmp_path, NOISY, name="c", segments=segs, start_depth="5 m")
    out = tmp_path / "c.h5"
    assert uuvgen("generate", mission, "-o", out, "-q", "--sensors", "none").returncode == 0
    with h5py.File(out, "r") as f:
        assert "aiding" not in f and "sensors_yaml" not in f.attrs
    other = write_yaml(tmp_path / "other.yaml", suite_b)
    assert uuvgen("generate", mission, "-o", out, "-q", "--force", "--sensors", other).returncode == 0
    with h5py.File(out, "r") as f:
        assert set(f["aiding"]) == {"dvl", "gnss"}


# -- bad input: exit 2, one line, no file ----------------------------------------------

@pytest.mark.parametrize("edit, expect", [
    (lambda s: s["dvl"].update(beam_noise="4 mm"), "dvl.beam_noise"),
    (lambda s: s["dvl"].update(beam_noise=0.004), "dvl.beam_noise"),
    (lambda s: s["dvl"].update(lever_arm=["1 m", "0 m"]), "dvl.lever_arm"),
    (lambda s: s["dvl"].update(rate="50 Hz"), "dvl.rate"),
    (lambda s: s["dvl"].update(beam_dropout_probability=1.5), "dvl.beam_dropout_probability"),
    (lambda s: s["dvl"].update(min_altitude="70 m"), "dvl"),
    (lambda s: s.update(sonar={"rate": "1 Hz"}), "sonar: unknown key"),
    (lambda s: s.update(magnetometer={"rate": "1 Hz", "soft_iron": [[1, 0], [0, 1]]}), "soft_iron"),
])
def test_bad_suites_are_one_line_errors(tmp_path, edit, expect):
    suite = copy.deepcopy(NOISY)
    edit(suite)
    mission = sensor_mission(tmp_path, suite, segments=[{"duration": "20 s"}], start_depth="5 m")
    out = tmp_path / "bad.h5"
    r = uuvgen("generate", mission, "-o", out)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and expect in lines[0] and "s.sensors.yaml" in lines[0]
    assert not out.exists()


def test_missing_suite_and_seabed_above_the_start_are_one_line_errors(tmp_path):
    mission = sensor_mission(tmp_path, NOISY, segments=[{"duration": "20 s"}], start_depth="5 m",
                             seabed={"depth": "4 m"})
    out = tmp_path / "bad.h5"
    r = uuvgen("generate", mission, "-o", out)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "seabed" in r.stderr and not out.exists()
    r = uuvgen("generate", mission, "-o", out, "--sensors", tmp_path / "absent.yaml")
    assert r.returncode == 2 and "absent.yaml: no such file" in r.stderr and not out.exists()
    (tmp_path / "s.sensors.yaml").unlink()
    r = uuvgen("generate", mission, "-o", out)
    assert r.returncode == 2 and "sensors" in r.stderr and not out.exists()


# -- exports ---------------------------------------------------------------------------

def test_csv_and_rosbag_exports_carry_every_sensor(ideal_run, tmp_path):
    import csv as _csv

    _, aiding, _, out, _ = ideal_run
    r = uuvgen("export", out, "--format", "csv", "-o", tmp_path / "csv", "--json")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "csv" / "aiding_dvl.csv") as f:
        rows = list(_csv.reader(f))
    head = rows[0]
    assert head[:2] == ["t (s)", "t_valid (s)"]
    body = np.array(rows[1:], float)
    assert len(body) == len(aiding["dvl"]["t"])
    np.testing.assert_array_equal(body[:, 0], aiding["dvl"]["t"])
    np.testing.assert_array_equal(body[:, head.index("vel_true_x (m/s)")], aiding["dvl"]["vel_true"][:, 0])
    with open(tmp_path / "csv" / "aiding_magnetometer.csv") as f:
        head = next(_csv.reader(f))
    assert "heading (deg)" in head and "field_n_north (T)" in head
    # the window keeps the samples valid inside it
    r = uuvgen("export", out, "--format", "csv", "-o", tmp_path / "win", "--from", "100 s", "--to", "200 s")
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "win" / "aiding_gnss.csv") as f:
        t_valid = np.array([row[1] for row in list(_csv.reader(f))[1:]], float)
    assert t_valid.min() >= 100 and t_valid.max() <= 200 and len(t_valid) == 101

    pytest.importorskip("rosbags", reason="the ros extra (rosbags) is not installed")
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    r = uuvgen("export", out, "--format", "rosbag", "-o", tmp_path / "bag")
    assert r.returncode == 0, r.stderr
    ts = get_typestore(Stores.ROS2_HUMBLE)
    got: dict[str, list] = {}
    with Reader(tmp_path / "bag") as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for conn, stamp, raw in reader.messages():
            got.setdefault(conn.topic, []).append((stamp, ts.deserialize_cdr(raw, conn.msgtype)))
    assert types["/dvl/twist"] == "geometry_msgs/msg/TwistWithCovarianceStamped"
    assert types["/pressure"] == "sensor_msgs/msg/FluidPressure"
    assert types["/gnss/fix"] == types["/usbl/fix"] == "sensor_msgs/msg/NavSatFix"
    assert types["/mag"] == "sensor_msgs/msg/MagneticField"
    dvl = aiding["dvl"]
    lock = dvl["bottom_lock"].astype(bool)
    assert len(got["/dvl/twist"]) == lock.sum()
    stamp, msg = got["/dvl/twist"][0]
    k = np.flatnonzero(lock)[0]
    assert stamp == round(dvl["t"][k] * 1e9)
    # enu: the dvl frame is FRD turned about x
    np.testing.assert_allclose([msg.twist.twist.linear.x, msg.twist.twist.linear.y, msg.twist.twist.linear.z],
                               dvl["vel"][k] * [1, -1, -1], rtol=1e-12)
    p = aiding["pressure"]
    assert got["/pressure"][5][1].fluid_pressure == pytest.approx(p["pressure"][5] * 1e4, rel=1e-12)
    fix = got["/gnss/fix"][0][1]
    g = aiding["gnss"]
    k = np.flatnonzero(g["fix"])[0]
    assert fix.latitude == pytest.approx(math.degrees(g["lat"][k]), abs=1e-12)


def test_a_gridded_seabed_is_read_with_xarray_and_interpolated(tmp_path):
    xr = pytest.importorskip("xarray", reason="the sensors extra (xarray) is not installed")
    pytest.importorskip("h5netcdf", reason="the sensors extra (h5netcdf) is not installed")
    lat = np.linspace(30.5, 30.8, 31)
    lon = np.linspace(120.1, 120.4, 41)
    # a plane in degrees: bilinear interpolation reproduces it exactly
    z = 30.0 + 200.0 * (lat[:, None] - 30.6333) - 80.0 * (lon[None, :] - 120.2)
    xr.Dataset({"elevation": (("lat", "lon"), -z)}, coords={"lat": lat, "lon": lon}).to_netcdf(
        tmp_path / "bathy.nc", engine="h5netcdf")
    suite = {"schema_version": 1, "dvl": {"rate": "2 Hz", "lever_arm": vec(LEVER_DVL, "m"),
                                          "min_altitude": "1 m", "max_altitude": "80 m"}}
    mission = sensor_mission(tmp_path, suite, start_depth="5 m", seabed={"grid": "bathy.nc"},
                             segments=[{"duration": "60 s"}, {"duration": "60 s", "rudder": "20 deg"}])
    out = tmp_path / "grid.h5"
    r = uuvgen("generate", mission, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    with h5py.File(out, "r") as f:
        nav = {k: f["nav"][k][()] for k in f["nav"]}
        dvl = {k: v[()] for k, v in f["aiding/dvl"].items()}
        assert f["aiding/dvl"].attrs["seabed"] == "grid"
    idx = rows_of(nav, dvl["t_valid"])
    for k, j in enumerate(idx):
        la, lo, de = point(nav, j, LEVER_DVL)
        want = 30.0 + 200.0 * (math.degrees(la) - 30.6333) - 80.0 * (math.degrees(lo) - 120.2) - de
        assert abs(dvl["altitude_true"][k] - want) < 1e-9 * 40
    assert dvl["bottom_lock"].all()
    # a grid that is not there, or not a bathymetry grid: one line, exit 2
    (tmp_path / "bathy.nc").write_text("not netcdf")
    r = uuvgen("generate", mission, "-o", tmp_path / "x.h5")
    assert r.returncode == 2 and "seabed.grid" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_usbl_without_a_transceiver_and_a_date_beyond_the_wmm_are_errors(tmp_path):
    import yaml

    suite = {"schema_version": 1, "usbl": {"rate": "1 Hz"}, "magnetometer": {"rate": "1 Hz"}}
    mission = sensor_mission(tmp_path, suite, start_depth="5 m", segments=[{"duration": "20 s"}])
    m = yaml.safe_load(mission.read_text())
    del m["acoustics"]
    mission.write_text(yaml.safe_dump(m))
    r = uuvgen("generate", mission, "-o", tmp_path / "x.h5")
    assert r.returncode == 2 and "acoustics.usbl: required key is missing" in r.stderr
    m["acoustics"] = {"usbl": {"lat": "30 deg", "lon": "120 deg"}}
    m["date"] = "2031-01-01"
    mission.write_text(yaml.safe_dump(m))
    r = uuvgen("generate", mission, "-o", tmp_path / "x.h5")
    assert r.returncode == 2 and "date:" in r.stderr and "2025" in r.stderr
    assert not (tmp_path / "x.h5").exists()


def test_the_psins_baseline_gets_the_same_sensors_and_info_prints_them(tmp_path):
    suite = {"schema_version": 1, "dvl": {"rate": "3 Hz", "min_altitude": "1 m", "max_altitude": "60 m"},
             "gnss": {"rate": "1 Hz"}}
    mission = sensor_mission(tmp_path, suite, start_depth="5 m",
                             segments=[{"duration": "30 s"}, {"duration": "30 s", "rudder": "10 deg"}])
    out = tmp_path / "psins.h5"
    r = uuvgen("generate", mission, "-o", out, "--model", "psins")
    assert r.returncode == 0, r.stderr
    assert "aiding sensors" in r.stdout and "dvl 181" in r.stdout  # 3 Hz over 60 s: 181 samples
    with h5py.File(out, "r") as f:
        nav = {k: f["nav"][k][()] for k in ("t", "att", "vel_n", "rate_b")}
        dvl = {k: f["aiding/dvl"][k][()] for k in ("t_valid", "vel_true")}
    # 3 Hz at 20 Hz: the nearest truth rows, k / 3 s rounded to the 0.05 s grid
    np.testing.assert_allclose(dvl["t_valid"], np.rint(np.arange(181) / 3 / 0.05) * 0.05, atol=1e-9)
    idx = rows_of(nav, dvl["t_valid"])
    for k, j in enumerate(idx[::20]):
        want = c_bn(*nav["att"][j]).T @ nav["vel_n"][j]  # no lever arm, no misalignment
        rel_close(dvl["vel_true"][k * 20], want)
    r = uuvgen("info", out)
    assert r.returncode == 0 and "aiding sensors" in r.stdout and "bottom_lock" in r.stdout
