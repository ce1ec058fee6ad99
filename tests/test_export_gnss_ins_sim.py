"""``--format gnss-ins-sim``: gnss-ins-sim's logged-data layout (one CSV per quantity, its
headers and units), rows at the start of each IMU interval, and the round trip. That
gnss-ins-sim itself loads and integrates it is checked in tests/test_consumers.py."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import TABLE2, write_yaml

from uuvgen.errors import ParameterError
from uuvgen.io.export import export, read

G = 9.8
# gnss-ins-sim's names and units (gnss_ins_sim/sim/ins_data_manager.py: legend + output units)
HEADERS = {
    "time.csv": "time (sec)",
    "ref_pos.csv": "ref_pos_lat (deg),ref_pos_lon (deg),ref_pos_alt (m)",
    "ref_vel.csv": "ref_vel_x (m/s),ref_vel_y (m/s),ref_vel_z (m/s)",
    "ref_att_euler.csv": "ref_Yaw (deg),ref_Pitch (deg),ref_Roll (deg)",
    "gyro-0.csv": "gyro_x (deg/s),gyro_y (deg/s),gyro_z (deg/s)",
    "accel-0.csv": "accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2)",
    "ref_gyro.csv": "ref_gyro_x (deg/s),ref_gyro_y (deg/s),ref_gyro_z (deg/s)",
    "ref_accel.csv": "ref_accel_x (m/s^2),ref_accel_y (m/s^2),ref_accel_z (m/s^2)",
}


def _run(tmp_path, segments, heading="90 deg", imu=None, rate="20 Hz"):
    from uuvgen.generate import generate, load_inputs

    veh = write_yaml(tmp_path / "v.yaml", TABLE2)
    m = {"schema_version": 1, "name": "g", "vehicle": veh.name, "rate": rate, "seed": 2,
         "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": heading,
                   "speed": "0 m/s"}, "segments": segments}
    if imu:
        m["imu"] = imu
    return generate(load_inputs(write_yaml(tmp_path / "m.yaml", m)))


def _csv(path):
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_layout_headers_and_rows(tmp_path):
    from helpers import VEHICLES

    traj = _run(tmp_path, [{"duration": "5 s", "speed": "2 m/s"},
                           {"duration": "5 s", "rudder": "20 deg"}],
                imu=str(VEHICLES / "imu" / "tactical.yaml"))
    out = tmp_path / "gis"
    export(traj, "gnss-ins-sim", out)
    for name, header in HEADERS.items():
        assert (out / name).read_text().splitlines()[0] == header, name
    n = len(traj.imu.t)
    sizes = {name: len(_csv(out / name)) for name in HEADERS}
    assert set(sizes.values()) == {n}                    # one row per IMU sample in every file
    t = _csv(out / "time.csv")[:, 0]
    np.testing.assert_allclose(t, traj.imu.t - traj.dt, atol=1e-12)   # interval starts
    np.testing.assert_allclose(_csv(out / "gyro-0.csv"), np.degrees(traj.imu.gyro), rtol=1e-14)
    np.testing.assert_allclose(_csv(out / "ref_accel.csv"), traj.imu.accel_true, rtol=0, atol=0)
    pos = _csv(out / "ref_pos.csv")
    np.testing.assert_allclose(pos[:, 2], -traj.nav.depth[:-1], atol=0)   # height = -depth
    ini = np.loadtxt(out / "ini.txt")
    assert len(ini) == 10 and ini[9] == G              # the run's constant gravity
    assert ini[6] == pytest.approx(90.0) and ini[0] == pytest.approx(30.0)
    # the round trip: the artefact again, without the last truth sample
    back = read("gnss-ins-sim", out)
    np.testing.assert_allclose(back.nav.lat, traj.nav.lat[:-1], rtol=1e-14)
    np.testing.assert_allclose(back.nav.att, traj.nav.att[:-1], rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(back.imu.t, traj.imu.t, atol=1e-12)
    np.testing.assert_allclose(back.imu.accel, traj.imu.accel, rtol=0, atol=0)


def test_at_rest_facing_east(tmp_path):
    """gnss-ins-sim's frames are NED / FRD: at rest, level, facing east, the accelerometer
    reads (0, 0, -g), the gyro (0, -W cos L, -W sin L) and the yaw is 90 deg."""
    traj = _run(tmp_path, [{"duration": "2 s"}])
    out = tmp_path / "rest"
    export(traj, "gnss-ins-sim", out)
    w, lat = 7.292115e-5, math.radians(30.0)
    acc, gyro = _csv(out / "accel-0.csv"), np.radians(_csv(out / "gyro-0.csv"))
    att = _csv(out / "ref_att_euler.csv")
    np.testing.assert_allclose(acc, np.tile([0.0, 0.0, -G], (len(acc), 1)), atol=1e-12)
    np.testing.assert_allclose(gyro, np.tile([0.0, -w * math.cos(lat), -w * math.sin(lat)],
                                             (len(gyro), 1)), atol=1e-15)
    np.testing.assert_allclose(att, np.tile([90.0, 0.0, 0.0], (len(att), 1)), atol=1e-12)


def test_yaw_in_minus_180_180(tmp_path):
    traj = _run(tmp_path, [{"duration": "2 s"}], heading="270 deg")
    export(traj, "gnss-ins-sim", tmp_path / "w")
    assert _csv(tmp_path / "w/ref_att_euler.csv")[0, 0] == pytest.approx(-90.0)


def test_only_ned(tmp_path):
    traj = _run(tmp_path, [{"duration": "2 s"}])
    with pytest.raises(ParameterError, match="frame"):
        export(traj, "gnss-ins-sim", tmp_path / "x", frame="enu")
