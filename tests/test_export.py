"""Exports: round trips, the physics of each format's frames, and PSINS's own strapdown update.

Each format is checked three ways:

- round trip: export, read back with the format's reader, compare to the artefact (1e-9);
- at rest, heading 90 deg (east): the files, read here by hand with the format's documented
  conventions (not with uuvgen's readers or frame helpers), hold specific force +g along the
  format's up axis, the Earth rate in the format's body axes and the format's yaw of east;
- for ``psins``: PSINS's two-sample ``insupdate`` (implemented below from its documentation)
  integrates the exported ``imu`` from ``avp(1,:)`` along the exported ``avp``.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from helpers import TABLE2, VEHICLES, write_yaml

from uuvgen.data import ImuData, Nav, Trajectory
from uuvgen.io.export import FORMATS, export, read, window
from uuvgen.io.export import frames as F

W_IE = 7.292115e-5
G = 9.8
LAT0 = math.radians(30.0)

MOVING = [
    {"duration": "30 s", "speed": "2 m/s"},
    {"duration": "40 s", "rudder": "20 deg"},
    {"duration": "30 s", "stern": "10 deg"},
    {"duration": "40 s", "rudder": "-30 deg", "stern": "-10 deg"},
]


# A livelier vehicle than Table 2's, so the attitudes exercised are not small: about 10 deg
# of pitch per 10 deg of stern plane, a few degrees of roll in turns.
AGILE = {**TABLE2, "yaw": {**TABLE2["yaw"], "gain": "25 deg/s/rad"},
         "pitch": {**TABLE2["pitch"], "gain": "60 deg/rad"}}


def _generate(tmp, name, segments, heading="135 deg", imu=None, rate="10 Hz", vehicle=AGILE):
    from uuvgen.generate import generate, load_inputs

    veh = write_yaml(tmp / f"{name}.vehicle.yaml", vehicle)
    mission = {"schema_version": 1, "name": name, "vehicle": veh.name, "rate": rate, "seed": 3,
               "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m",
                         "heading": heading, "speed": "0 m/s"},
               "segments": segments}
    if imu is not None:
        mission["imu"] = str(imu)
    return generate(load_inputs(write_yaml(tmp / f"{name}.yaml", mission)))


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("export")


@pytest.fixture(scope="module")
def moving(work):
    """A turning, diving mission at 50 Hz with an ideal IMU (the PSINS strapdown check)."""
    return _generate(work, "moving", MOVING, rate="50 Hz")


@pytest.fixture(scope="module")
def noisy(work):
    """The same mission with a tactical-grade IMU: measured != true."""
    return _generate(work, "noisy", MOVING, imu=VEHICLES / "imu" / "tactical.yaml")


@pytest.fixture(scope="module")
def rest(work):
    """At rest, level, heading 90 deg (east), at 30 deg N."""
    return _generate(work, "rest", [{"duration": "3 s"}], heading="90 deg")


def synthetic(n=240, seed=7, at_origin=False) -> Trajectory:
    """Conversion stress test: every attitude (roll +-180, pitch +-89, heading 0..360), random
    velocities and rates, moving a few km. Not a physical trajectory, and need not be."""
    rng = np.random.default_rng(seed)
    t = 1000.0 + 0.1 * np.arange(n)
    if at_origin:
        lat = np.full(n, LAT0)
        lon = np.full(n, math.radians(120.0))
        depth = np.full(n, 10.0)
    else:
        lat = LAT0 + np.linspace(0, 4e-4, n) + rng.normal(0, 1e-6, n)
        lon = math.radians(120.0) + np.linspace(0, -6e-4, n)
        depth = 10 + 40 * rng.random(n)
    att = np.column_stack([rng.uniform(-math.pi, math.pi, n), rng.uniform(-1.55, 1.55, n),
                           rng.uniform(0, 2 * math.pi, n)])
    vel = rng.normal(0, 2, (n, 3))
    nav = Nav(t=t, lat=lat, lon=lon, depth=depth, att=att, vel_n=vel,
              vel_b=rng.normal(0, 2, (n, 3)), rate_b=rng.normal(0, 0.1, (n, 3)))
    m = n - 1
    g, a = rng.normal(0, 0.1, (m, 3)), rng.normal(0, 3, (m, 3))
    gt, at = g + rng.normal(0, 1e-4, (m, 3)), a + rng.normal(0, 1e-3, (m, 3))
    imu = ImuData(t=t[1:], gyro=g, accel=a, gyro_true=gt, accel_true=at, dtheta=g * 0.1,
                  dv=a * 0.1, dtheta_true=gt * 0.1, dv_true=at * 0.1)
    return Trajectory(nav=nav, imu=imu, attrs={"dt": 0.1, "gravity_model": "constant",
                                               "gravity_constant": G, "earth_rate": W_IE})


def _out(work, fmt, tag):
    return work / f"{tag}.{'mat' if fmt == 'psins' else 'txt' if fmt == 'tum' else 'd'}"


def _angle_err(a, b):
    return float(np.abs(np.mod(np.asarray(a) - np.asarray(b) + np.pi, 2 * np.pi) - np.pi).max())


CASES = [("csv", None), ("psins", None), ("euroc", None), ("tum", "enu"), ("tum", "ned"),
         ("rosbag", "enu"), ("rosbag", "ned")]


def _skip_without(fmt):
    if FORMATS[fmt].extra == "ros":
        pytest.importorskip("rosbags")


# --------------------------------------------------------------------------------------
# frames
# --------------------------------------------------------------------------------------
def a2mat(pitch, roll, yaw):
    """PSINS a2mat (Cnb, ENU/RFU, 3-1-2), written out as in the toolbox."""
    si, sj, sk = math.sin(pitch), math.sin(roll), math.sin(yaw)
    ci, cj, ck = math.cos(pitch), math.cos(roll), math.cos(yaw)
    return np.array([[cj * ck - si * sj * sk, -ci * sk, sj * ck + si * cj * sk],
                     [cj * sk + si * sj * ck, ci * ck, sj * sk - si * cj * ck],
                     [-ci * sj, si, ci * cj]])


def test_psins_euler_conversion_at_a_nontrivial_attitude():
    roll, pitch, heading = np.radians([20.0, -30.0, 135.0])
    # C_b^n (NED/FRD) = Rz(heading) Ry(pitch) Rx(roll), built from elementary rotations here
    def rx(a):
        return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])

    def ry(a):
        return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])

    def rz(a):
        return np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])

    c_ned_frd = rz(heading) @ ry(pitch) @ rx(roll)
    t_ned_enu = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]])     # (N,E,D) -> (E,N,U)
    t_rfu_frd = np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]])     # (R,F,U) -> (F,R,D)
    c_enu_rfu = t_ned_enu @ c_ned_frd @ t_rfu_frd
    att = F.to_psins_att(np.array([[roll, pitch, heading]]))[0]
    assert np.allclose(np.degrees(att), [-30.0, 20.0, -135.0], atol=1e-12)
    assert np.allclose(a2mat(*att), c_enu_rfu, atol=1e-15)
    # the body forward axis (RFU y) in ENU, by hand: [cos p sin h, cos p cos h, sin p]
    fwd = [math.cos(pitch) * math.sin(heading), math.cos(pitch) * math.cos(heading), math.sin(pitch)]
    assert np.allclose(c_enu_rfu[:, 1], fwd, atol=1e-15)
    # and back
    assert np.allclose(F.from_psins_att(att[None])[0], [roll, pitch, heading], atol=1e-14)


def test_psins_and_quaternion_conversions_over_all_attitudes():
    traj = synthetic(2000)
    att = traj.nav.att
    p = F.to_psins_att(att)
    assert np.all(p[:, 2] >= -math.pi) and np.all(p[:, 2] < math.pi)
    for k in range(0, 2000, 97):
        assert np.allclose(a2mat(*p[k]), F.T_NED_ENU @ F.dcm_nb(att[k:k + 1])[0] @ F.T_FRD_RFU,
                           atol=1e-14)
    assert _angle_err(F.from_psins_att(p), att) < 1e-12
    c = F.dcm_nb(att)
    q = F.quat_from_dcm(c)
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    assert np.abs(F.dcm_from_quat(q) - c).max() < 1e-14


def test_local_frame_round_trip_and_axes():
    lf = F.LocalFrame(LAT0, math.radians(120.0), 10.0, "enu")
    lat = LAT0 + np.array([0.0, 1e-3, -2e-3])
    lon = math.radians(120.0) + np.array([0.0, 2e-3, 1e-3])
    depth = np.array([10.0, 50.0, 0.0])
    p = lf.position(lat, lon, depth)
    assert np.all(p[0] == 0)
    la, lo, de = lf.geodetic(p)
    assert np.abs(la - lat).max() < 1e-15 and np.abs(lo - lon).max() < 1e-15
    assert np.abs(de - depth).max() < 1e-9
    # a point 1e-5 rad north is north (y), a deeper one is down (-z)
    p = lf.position(LAT0 + np.array([1e-5, 0]), math.radians(120.0) + np.zeros(2), [10.0, 11.0])
    assert p[0, 1] > 60 and abs(p[0, 0]) < 1e-6 and abs(p[1, 2] + 1.0) < 1e-9
    ned = F.LocalFrame(LAT0, math.radians(120.0), 10.0, "ned")
    pn = ned.position(LAT0 + np.array([1e-5]), [math.radians(120.0)], [10.0])
    assert np.allclose(pn[0], [p[0, 1], p[0, 0], -p[0, 2]], atol=1e-9)


# --------------------------------------------------------------------------------------
# round trips
# --------------------------------------------------------------------------------------
def _compare(orig: Trajectory, back: Trajectory, fmt: str, tol=1e-9):
    a, b = orig.nav, back.nav
    assert len(a.t) == len(b.t)
    assert np.abs(a.t - b.t).max() <= tol * max(1.0, abs(a.t).max())
    assert np.abs(a.lat - b.lat).max() < tol and np.abs(a.lon - b.lon).max() < tol
    assert np.abs(a.depth - b.depth).max() < tol
    # attitude through the rotation (gimbal-lock-proof): angle between the two attitudes
    dc = np.einsum("nji,njk->nik", F.dcm_nb(a.att), F.dcm_nb(b.att))
    assert np.abs(dc - np.eye(3)).max() < tol
    if fmt != "tum":
        assert np.abs(a.vel_n - b.vel_n).max() < tol
    if fmt in ("csv", "rosbag"):
        assert np.abs(a.rate_b - b.rate_b).max() < tol
    if fmt == "csv":
        assert np.abs(a.vel_b - b.vel_b).max() < tol
    if fmt != "tum":
        i, j = orig.imu, back.imu
        assert np.abs(i.t - j.t).max() <= tol * max(1.0, abs(i.t).max())
        for name in ("gyro", "accel", "dtheta", "dv"):
            assert np.abs(getattr(i, name) - getattr(j, name)).max() < tol, name
        if fmt in ("csv", "psins"):
            for name in ("gyro_true", "accel_true", "dtheta_true", "dv_true"):
                assert np.abs(getattr(i, name) - getattr(j, name)).max() < tol, name


@pytest.mark.parametrize(("fmt", "frame"), CASES)
def test_round_trip_generated_and_every_attitude(work, noisy, fmt, frame):
    _skip_without(fmt)
    for tag, traj in (("noisy", noisy), ("synthetic", synthetic())):
        out = _out(work, fmt, f"rt-{tag}-{fmt}-{frame}")
        res = export(traj, fmt, out, frame=frame)
        assert res.output == out and out.exists()
        _compare(traj, read(fmt, out), fmt)


def test_window_keeps_whole_imu_intervals(noisy, work):
    part = window(noisy, 20.0, 50.0)
    assert part.nav.t[0] == pytest.approx(20.0) and part.nav.t[-1] == pytest.approx(50.0)
    assert len(part.imu.t) == len(part.nav.t) - 1
    assert np.allclose(part.imu.t, part.nav.t[1:])
    assert part.commands.t[0] == pytest.approx(20.0)
    out = work / "win.mat"
    export(noisy, "psins", out, t_from=20.0, t_to=50.0)
    from scipy.io import loadmat

    m = loadmat(out)
    assert m["avp"][0, 9] == pytest.approx(20.0) and m["imu"][0, 6] == pytest.approx(20.1)


# --------------------------------------------------------------------------------------
# at rest, facing east: read each file by hand, in its own conventions
# --------------------------------------------------------------------------------------
WN, WU = W_IE * math.cos(LAT0), W_IE * math.sin(LAT0)   # Earth rate north, up components


def _yaw_zyx(qw, qx, qy, qz):
    return math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))


def test_rest_csv(rest, work):
    out = work / "rest-csv"
    export(rest, "csv", out)
    rows = list(csv.DictReader(open(out / "imu.csv")))
    r = rows[-1]
    # uuvgen body frame FRD: facing east, forward = east, right = south, down
    assert float(r["accel_z (m/s^2)"]) == pytest.approx(-G, abs=1e-12)     # +g up = -z
    assert abs(float(r["accel_x (m/s^2)"])) < 1e-12
    gyro = [math.radians(float(r[f"gyro_{a} (deg/s)"])) for a in "xyz"]
    assert np.allclose(gyro, [0.0, -WN, -WU], atol=1e-15)
    truth = list(csv.DictReader(open(out / "truth.csv")))
    assert float(truth[0]["heading (deg)"]) == pytest.approx(90.0, abs=1e-12)
    assert float(truth[0]["lat (deg)"]) == pytest.approx(30.0, abs=1e-12)


def test_rest_psins(rest, work):
    from scipy.io import loadmat

    out = work / "rest.mat"
    export(rest, "psins", out)
    m = loadmat(out)
    imu, avp, ts = m["imu"], m["avp"], float(m["ts"].ravel()[0])
    assert imu.shape[1] == 7 and avp.shape[1] == 10 and ts == pytest.approx(0.1)
    # RFU: facing east, right = south, forward = east, up
    assert np.allclose(imu[:, 3:6] / ts, [0.0, 0.0, G], atol=1e-12)
    assert np.allclose(imu[:, 0:3] / ts, [-WN, 0.0, WU], atol=1e-15)
    assert np.allclose(avp[:, 2], -math.pi / 2, atol=1e-15)              # yaw CCW from north
    assert np.allclose(avp[:, 0:2], 0.0, atol=1e-15)
    assert np.allclose(avp[:, 6:9], [LAT0, math.radians(120), -10.0], atol=1e-12)


def test_rest_euroc(rest, work):
    out = work / "rest-euroc"
    export(rest, "euroc", out)
    imu = np.loadtxt(out / "mav0/imu0/data.csv", delimiter=",", skiprows=1)
    head = open(out / "mav0/imu0/data.csv").readline()
    assert head.startswith("#timestamp [ns],w_RS_S_x [rad s^-1]")
    assert int(imu[1, 0]) == 200_000_000                                 # ns
    # FLU facing east: forward = east, left = north, up
    assert np.allclose(imu[:, 4:7], [0.0, 0.0, G], atol=1e-12)
    assert np.allclose(imu[:, 1:4], [0.0, WN, WU], atol=1e-15)
    gt = np.loadtxt(out / "mav0/state_groundtruth_estimate0/data.csv", delimiter=",", skiprows=1)
    assert np.allclose(gt[:, 1:4], 0.0, atol=1e-9)                       # origin = first sample
    assert abs(_yaw_zyx(*gt[0, 4:8])) < 1e-12                            # ENU yaw of east = 0
    marker = json.loads((out / "uuvgen-export.json").read_text())
    assert marker["origin"]["origin_lat_deg"] == pytest.approx(30.0)


@pytest.mark.parametrize("frame", ["enu", "ned"])
def test_rest_tum(rest, work, frame):
    out = work / f"rest-{frame}.tum"
    export(rest, "tum", out, frame=frame)
    d = np.loadtxt(out, comments="#")
    assert d.shape[1] == 8
    qx, qy, qz, qw = d[0, 4:8]
    yaw = _yaw_zyx(qw, qx, qy, qz)
    assert yaw == pytest.approx(0.0 if frame == "enu" else math.pi / 2, abs=1e-12)
    # TUM has no IMU; the body's up axis is the world's up axis at rest
    c = F.dcm_from_quat([[qw, qx, qy, qz]])[0]
    # (enu: body z up is world z up; ned: body z down is world z down)
    assert np.allclose(c[:, 2], [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("frame", ["enu", "ned"])
def test_rest_rosbag(rest, work, frame):
    pytest.importorskip("rosbags")
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    out = work / f"rest-bag-{frame}"
    export(rest, "rosbag", out, frame=frame)
    ts = get_typestore(Stores.ROS2_HUMBLE)
    imu, odom = [], []
    with Reader(out) as reader:
        for conn, _, raw in reader.messages():
            msg = ts.deserialize_cdr(raw, conn.msgtype)
            (imu if conn.topic == "/imu/data_raw" else odom if conn.topic.endswith("odom")
             else []).append(msg)
    assert len(imu) == 30 and len(odom) == 31
    m = imu[-1]
    f = [m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z]
    w = [m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z]
    assert m.orientation_covariance[0] == -1.0                           # REP-145: no orientation
    o = odom[0]
    yaw = _yaw_zyx(o.pose.pose.orientation.w, o.pose.pose.orientation.x,
                   o.pose.pose.orientation.y, o.pose.pose.orientation.z)
    if frame == "enu":   # REP-103: FLU body, specific force +g up along z
        assert m.header.frame_id == "base_link" and o.header.frame_id == "map"
        assert np.allclose(f, [0, 0, G], atol=1e-12) and np.allclose(w, [0, WN, WU], atol=1e-15)
        assert yaw == pytest.approx(0.0, abs=1e-12)
    else:                # _ned / _frd: z down, so +g up reads -g on z
        assert m.header.frame_id == "base_link_frd" and o.header.frame_id == "map_ned"
        assert np.allclose(f, [0, 0, -G], atol=1e-12) and np.allclose(w, [0, -WN, -WU], atol=1e-15)
        assert yaw == pytest.approx(math.pi / 2, abs=1e-12)
    # no UTC start in the run: stamped from 2000-01-01T00:00:00Z (946 684 800 s), never 0
    assert m.header.stamp.sec == 946_684_800 + 3 and m.header.stamp.nanosec == 0


def test_quaternions_rotate_body_axes_into_the_world(work):
    """At the origin the world axes are the local ones: the TUM/EuRoC quaternion must carry
    the body forward axis to [cos p sin h, cos p cos h, sin p] (ENU), computed by hand."""
    traj = synthetic(50, at_origin=True)
    out = work / "axes.tum"
    export(traj, "tum", out)
    d = np.loadtxt(out, comments="#")
    roll, pitch, heading = traj.nav.att.T
    for k in range(50):
        qx, qy, qz, qw = d[k, 4:8]
        v = np.array([1.0, 0.0, 0.0])                    # body forward (FLU x)
        u = np.array([qx, qy, qz])                       # q v q* by hand
        rot = v + 2 * qw * np.cross(u, v) + 2 * np.cross(u, np.cross(u, v))
        expect = [math.cos(pitch[k]) * math.sin(heading[k]),
                  math.cos(pitch[k]) * math.cos(heading[k]), math.sin(pitch[k])]
        assert np.allclose(rot, expect, atol=1e-12)


# --------------------------------------------------------------------------------------
# PSINS: its own strapdown update reproduces the exported avp
# --------------------------------------------------------------------------------------
def _qmul(p, q):
    return np.array([p[0] * q[0] - p[1] * q[1] - p[2] * q[2] - p[3] * q[3],
                     p[0] * q[1] + p[1] * q[0] + p[2] * q[3] - p[3] * q[2],
                     p[0] * q[2] + p[2] * q[0] + p[3] * q[1] - p[1] * q[3],
                     p[0] * q[3] + p[3] * q[0] + p[1] * q[2] - p[2] * q[1]])


def _rv2q(rv):
    a = np.linalg.norm(rv)
    if a < 1e-12:
        return np.r_[1 - a * a / 8, rv / 2]
    return np.r_[math.cos(a / 2), math.sin(a / 2) / a * rv]


def _qmulv(q, v):
    return _qmul(_qmul(q, np.r_[0.0, v]), q * np.array([1, -1, -1, -1]))[1:]


def _q2mat(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _m2att(c):
    """PSINS m2att: [pitch; roll; yaw] of Cnb."""
    return np.array([math.asin(c[2, 1]), math.atan2(-c[2, 0], c[2, 2]),
                     math.atan2(-c[0, 1], c[1, 1])])


def _m2qua(c):
    w = 0.5 * math.sqrt(1 + np.trace(c))
    return np.array([w, (c[2, 1] - c[1, 2]) / (4 * w), (c[0, 2] - c[2, 0]) / (4 * w),
                     (c[1, 0] - c[0, 1]) / (4 * w)])


def _eth(pos, vn, wie, g, a=6378137.0, f=1 / 298.257223563):
    """PSINS ethupdate (ENU): radii, wnie, wnen, gcc = gn - (2 wnie + wnen) x vn."""
    e2 = f * (2 - f)
    sl, cl = math.sin(pos[0]), math.cos(pos[0])
    sq = math.sqrt(1 - e2 * sl * sl)
    rmh = a * (1 - e2) / sq ** 3 + pos[2]
    rnh = a / sq + pos[2]
    wnie = np.array([0.0, wie * cl, wie * sl])
    wnen = np.array([-vn[1] / rmh, vn[0] / rnh, vn[0] / rnh * sl / cl])
    wnin = wnie + wnen
    gcc = np.array([0.0, 0.0, -g]) - np.cross(wnie + wnin, vn)
    return rmh, cl * rnh, wnin, gcc


def _rotv(rv, v):
    """Rotate v by the rotation vector rv (Rodrigues), PSINS rotv."""
    a = np.linalg.norm(rv)
    if a < 1e-15:
        return v + np.cross(rv, v)
    k = rv / a
    return v * math.cos(a) + np.cross(k, v) * math.sin(a) + k * np.dot(k, v) * (1 - math.cos(a))


def psins_insupdate(avp0, imu, ts, wie, g):
    """PSINS's INS with nn = 2 subsamples: cnscl (optimal two-sample coning and sculling),
    extrapolation to t1/2, ethupdate, velocity (rotv + gcc), trapezoidal position,
    qupdt2 attitude. Returns the avp after every update."""
    q = _m2qua(a2mat(*avp0[0:3]))
    vn, pos = avp0[3:6].copy(), avp0[6:9].copy()
    an = np.zeros(3)
    rmh, clrnh, _, _ = _eth(pos, vn, wie, g)
    mpv = np.array([[0, 1 / rmh, 0], [1 / clrnh, 0, 0], [0, 0, 1]])
    nts = 2 * ts
    out = []
    for k in range(0, len(imu) - 1, 2):
        wm, vm = imu[k:k + 2, 0:3], imu[k:k + 2, 3:6]
        wmm, vmm = wm.sum(0), vm.sum(0)
        csw, csv_ = 2 / 3 * wm[0], 2 / 3 * vm[0]
        phim = wmm + np.cross(csw, wm[1])
        dvbm = vmm + 0.5 * np.cross(wmm, vmm) + np.cross(csw, vm[1]) + np.cross(csv_, wm[1])
        vn01 = vn + an * nts / 2
        pos01 = pos + mpv @ vn01 * nts / 2
        rmh, clrnh, wnin, gcc = _eth(pos01, vn01, wie, g)
        fn = _qmulv(q, dvbm / nts)
        an = _rotv(-wnin * nts / 2, fn) + gcc
        vn1 = vn + an * nts
        mpv = np.array([[0, 1 / rmh, 0], [1 / clrnh, 0, 0], [0, 0, 1]])
        pos = pos + mpv @ (vn + vn1) / 2 * nts
        vn = vn1
        q = _qmul(_rv2q(-wnin * nts), _qmul(q, _rv2q(phim)))
        q /= np.linalg.norm(q)
        out.append(np.r_[_m2att(_q2mat(q)), vn, pos, imu[k + 1, 6]])
    return np.array(out)


def _psins_residuals(traj, out):
    from scipy.io import loadmat

    export(traj, "psins", out)
    m = loadmat(out, squeeze_me=True, struct_as_record=False)
    avp, imu, ts = m["avp"], m["imu"], float(m["ts"])
    meta = m["meta"]
    assert meta.gravity_model == "constant" and meta.navigation_frame == "ENU"
    ins = psins_insupdate(avp[0], imu, ts, float(meta.earth_rate), float(meta.gravity_constant))
    ref = avp[2::2]
    assert np.allclose(ins[:, 9], ref[:, 9])
    d_att = np.abs(np.mod(ins[:, 0:3] - ref[:, 0:3] + np.pi, 2 * np.pi) - np.pi).max()
    d_vel = np.abs(ins[:, 3:6] - ref[:, 3:6]).max()
    d_hor = (np.hypot(ins[:, 6] - ref[:, 6], (ins[:, 7] - ref[:, 7]) * math.cos(ref[0, 6]))
             * 6.36e6).max()
    d_hgt = np.abs(ins[:, 8] - ref[:, 8]).max()
    return np.array([d_att, d_vel, d_hor, d_hgt]), avp, imu, ts, meta


def test_psins_insupdate_reproduces_the_exported_avp(moving, work):
    """8 deg of pitch, 165 deg of turning: PSINS's two-sample update (0.04 s steps at 50 Hz)
    from avp(1,:) stays on the exported avp to its own truncation error, which falls as
    dt^2 (x25 from 10 to 50 Hz): there is no conversion error left underneath it."""
    fast, avp, imu, ts, meta = _psins_residuals(moving, work / "moving50.mat")
    assert np.degrees(np.abs(avp[:, 0]).max()) > 5 and np.ptp(avp[:, 2]) > 2
    d_att, d_vel, d_hor, d_hgt = fast
    assert d_att < 1e-9 and d_vel < 1e-4 and d_hor < 5e-3 and d_hgt < 1e-4, fast
    slow = _psins_residuals(_generate(work, "moving10", MOVING, rate="10 Hz"),
                            work / "moving10.mat")[0]
    assert np.all(slow[1:] / fast[1:] > 15), slow / fast
    # a sign slip anywhere (an axis, the yaw, a frame) would be gross: the test would see it
    bad = imu.copy()
    bad[:, 0] *= -1
    ins_bad = psins_insupdate(avp[0], bad, ts, float(meta.earth_rate), float(meta.gravity_constant))
    assert np.abs(ins_bad[:, 0:3] - avp[2::2, 0:3]).max() > 1e-3


def test_rosbag_without_the_extra_is_a_one_line_usage_error(monkeypatch, work, rest):
    from uuvgen.errors import UsageError

    monkeypatch.setitem(sys.modules, "rosbags", None)   # as if not installed
    with pytest.raises(UsageError, match=r"pip install 'uuvgen\[ros\]'"):
        export(rest, "rosbag", work / "nobag")
    assert not (work / "nobag").exists()


# --------------------------------------------------------------------------------------
# CLI
# --------------------------------------------------------------------------------------
def uuvgen(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


def test_cli_export_and_errors(noisy, work):
    from uuvgen.io.artefact import write_trajectory

    run = write_trajectory(work / "cli-run.h5", noisy)
    out = work / "cli.mat"
    r = uuvgen("export", run, "--format", "psins", "-o", out, "--from", "10", "--to", "1 min",
               "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["window_s"] == [10.0, 60.0] and info["files"] == ["cli.mat"]
    cases = {
        "unknown format": (["--format", "kml", "-o", work / "x.kml"], "unknown format 'kml'"),
        "missing directory": (["--format", "tum", "-o", work / "nope" / "x.txt"], "does not exist"),
        "exists": (["--format", "psins", "-o", out], "--force"),
        "bad frame": (["--format", "psins", "--frame", "ned", "-o", work / "y.mat"], "--frame"),
        "bad window": (["--format", "tum", "-o", work / "w.txt", "--from", "900"], "window"),
    }
    for name, (args, expected) in cases.items():
        r = uuvgen("export", run, *args)
        assert r.returncode == 2, (name, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (name, r.stderr)
    # a directory that is not a previous export is never replaced, even with --force
    (work / "keep").mkdir()
    (work / "keep" / "precious.txt").write_text("x")
    r = uuvgen("export", run, "--format", "csv", "-o", work / "keep", "--force")
    assert r.returncode == 2 and (work / "keep" / "precious.txt").exists()
    # the summary on stdout, its notes on stderr (TUM holds no IMU); -q prints neither
    r = uuvgen("export", run, "-f", "tum", "-o", work / "n.txt", "--from", "0.5 min")
    assert r.returncode == 0 and "window" in r.stdout and "30 .." in r.stdout
    assert r.stderr.startswith("note: TUM holds poses only")
    r = uuvgen("export", run, "-f", "tum", "-o", work / "n.txt", "--force", "-q")
    assert r.returncode == 0 and r.stdout == "" and r.stderr == ""
    # a previous export is
    assert uuvgen("export", run, "-f", "csv", "-o", work / "csvdir", "-q").returncode == 0
    assert uuvgen("export", run, "-f", "csv", "-o", work / "csvdir", "-q", "--force").returncode == 0
    # wrong artefact kind: exit 3 (unreadable as a trajectory)
    bogus = work / "bogus.h5"
    bogus.write_text("not hdf5")
    r = uuvgen("export", bogus, "-f", "tum", "-o", work / "b.txt")
    assert r.returncode == 3 and len(r.stderr.strip().splitlines()) == 1
