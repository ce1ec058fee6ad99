"""ROS 2 bag export, written with the ``rosbags`` library (``pip install uuvgen[ros]``).

A rosbag2 directory (format version 8, sqlite3 storage, CDR) with three topics:

=========================== ======================= ========================================
topic                       type                    content
=========================== ======================= ========================================
``/imu/data_raw``           ``sensor_msgs/Imu``     measured IMU at every /imu/t: gyro
                                                    omega_ib (Earth rate included) and
                                                    specific force, rates over (t - dt, t];
                                                    no orientation (covariance[0] = -1,
                                                    REP-145); rate covariances from the IMU
                                                    spec's white noise (N^2 / dt)
``/ground_truth/odom``      ``nav_msgs/Odometry``   truth at every /nav/t: pose of the body
                                                    in the world frame, twist in the body
                                                    frame (linear: velocity over ground;
                                                    angular: omega_eb, the body's rate
                                                    relative to the Earth-fixed world)
``/ground_truth/origin``    ``sensor_msgs/NavSatFix`` one message at the first sample: the
                                                    world frame's origin (deg, deg, WGS84
                                                    ellipsoidal height in m)
=========================== ======================= ========================================

Frames (REP-103, REP-105, REP-145). Default ``enu``: world ``map`` = the WGS84 tangent plane
at the first exported sample, x east, y north, z up; body ``base_link`` x forward, y left,
z up; at rest and level the accelerometer reads +g along z, and a heading of 90 deg (east)
is yaw 0. With ``ned``: ``map_ned`` (x north, y east, z down) and ``base_link_frd``
(x forward, y right, z down), yaw = heading. Time stamps (``header.stamp`` and the bag's
receive time, ns) are UTC: the run's UTC start (``start.utc`` in the mission, ``--epoch``)
plus the time since the run's first sample, from the integer sample index; a run without
a UTC start is stamped from ``ROS_DEFAULT_EPOCH`` (2000-01-01T00:00:00Z), never from 0
(which ROS reads as "latest"). The bag's ``custom_data`` records the frame, the origin
(radians, exactly), the source, ``uuvgen_start_utc`` and ``uuvgen_stamp_offset_ns``
(stamp - t).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from uuvgen.data import ImuData, Nav, Trajectory
from uuvgen.errors import InputError, UsageError
from uuvgen.io.export import frames
from uuvgen.io.export.common import (
    ROS_DEFAULT_EPOCH,
    epoch_ns,
    imu_spec,
    parse_utc,
    stamp_info,
    stamps_ns,
)

IMU_TOPIC = "/imu/data_raw"
ODOM_TOPIC = "/ground_truth/odom"
ORIGIN_TOPIC = "/ground_truth/origin"
FRAME_IDS = {"enu": ("map", "base_link"), "ned": ("map_ned", "base_link_frd")}
IMU_T, ODOM_T, FIX_T = "sensor_msgs/msg/Imu", "nav_msgs/msg/Odometry", "sensor_msgs/msg/NavSatFix"


def require() -> None:
    """Fail with a one-line hint when the optional ``rosbags`` library is missing."""
    try:
        import rosbags  # noqa: F401
    except ImportError:
        raise UsageError("format rosbag needs the rosbags library: "
                         "pip install 'uuvgen[ros]' (or pip install 'rosbags>=0.10')") from None


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _open_writer(path: Path):
    from rosbags.rosbag2 import Writer

    try:
        return Writer(path, version=8)
    except TypeError:  # rosbags < 0.11 without the version keyword
        return Writer(path)  # type: ignore[call-arg]


def _stamp(ts, ns: int):
    return ts.types["builtin_interfaces/msg/Time"](sec=int(ns // 1_000_000_000),
                                                    nanosec=int(ns % 1_000_000_000))


@dataclass
class _Odometry:
    """The truth in the bag's frames, converted in bulk: one row per odometry message."""

    ns: np.ndarray      # time stamps, ns
    pos: np.ndarray     # (N, 3) position in the world frame, m
    quat: np.ndarray    # (N, 4) body-to-world attitude, w x y z
    lin: np.ndarray     # (N, 3) velocity over ground in the body frame, m/s
    ang: np.ndarray     # (N, 3) omega_eb in the body frame, rad/s


@dataclass
class _ImuStream:
    """The measured IMU in the bag's body frame, with the message covariances."""

    ns: np.ndarray              # time stamps, ns (none without an /imu group)
    gyro: np.ndarray            # (M, 3) omega_ib in the body frame, rad/s
    acc: np.ndarray             # (M, 3) specific force in the body frame, m/s^2
    cov_w: np.ndarray           # (9,) angular velocity covariance, row-major
    cov_a: np.ndarray           # (9,) linear acceleration covariance, row-major
    no_orientation: np.ndarray  # (9,) orientation covariance: [0] = -1, "not given"


def write(traj: Trajectory, path: Path, *, frame: str = "enu", source: str | None = None,
          progress=None) -> dict:
    """Write the bag directory at ``path`` (created by the writer): the origin fix, then the
    odometry and IMU messages in time order. Returns the files, message counts, origin, notes."""
    require()
    ts = _typestore()
    nav = traj.nav
    notes: list[str] = []
    epoch = epoch_ns(traj)
    if epoch is None:
        epoch = parse_utc(ROS_DEFAULT_EPOCH)
        notes.append(f"the run has no UTC start (start.utc, --epoch): stamped from "
                     f"{ROS_DEFAULT_EPOCH}")
    stamps = stamp_info(traj, epoch)
    odo_ns = stamps_ns(traj, nav.t, epoch)
    imu_ns = stamps_ns(traj, traj.imu.t, epoch) if traj.imu is not None else None
    if odo_ns.min() <= 0 or (imu_ns is not None and len(imu_ns) and imu_ns.min() <= 0):
        raise InputError(f"rosbag: time stamps must be after 1970-01-01T00:00:00Z (the run "
                         f"starts at {stamps.get('start_utc')}); give a later epoch")
    lf = frames.local_frame_for(nav, frame)
    world_id, body_id = FRAME_IDS[frame]
    origin = lf.describe()
    odo = _odometry(nav, lf, notes, odo_ns)
    imu = _imu_stream(traj, lf, imu_ns)
    if traj.imu is None:
        notes.append("the artefact has no /imu group: odometry only")
    imu_rows = len(imu.ns)

    writer = _open_writer(path)
    for key, value in (("uuvgen_frame", frame), ("uuvgen_source", str(source or "")),
                       ("uuvgen_origin_lat_rad", repr(origin["origin_lat_rad"])),
                       ("uuvgen_origin_lon_rad", repr(origin["origin_lon_rad"])),
                       ("uuvgen_origin_depth_m", repr(origin["origin_depth_m"])),
                       ("uuvgen_start_utc", stamps["start_utc"]),
                       ("uuvgen_stamp_offset_ns", str(stamps["stamp_offset_ns"]))):
        if hasattr(writer, "set_custom_data"):
            writer.set_custom_data(key, value)
    with writer:
        c_odom = writer.add_connection(ODOM_TOPIC, ODOM_T, typestore=ts)
        c_fix = writer.add_connection(ORIGIN_TOPIC, FIX_T, typestore=ts)
        c_imu = writer.add_connection(IMU_TOPIC, IMU_T, typestore=ts) if imu_rows else None
        ns0 = int(odo.ns[0])
        writer.write(c_fix, ns0, ts.serialize_cdr(_origin_fix(ts, origin, ns0, world_id), FIX_T))
        _write_merged(writer, ts, (c_odom, c_imu), odo, imu, (world_id, body_id), progress)
        from uuvgen.io.export.aiding import write_ros  # the aiding sensors' topics

        aiding = write_ros(writer, ts, source, (float(nav.t[0]), float(nav.t[-1])), frame)
    total = len(nav.t) + imu_rows
    if progress is not None:
        progress(total, total)
    counts = {"odometry": len(nav.t), "imu": imu_rows, "origin": 1, **aiding}
    files = sorted(str(p.relative_to(path)) for p in path.rglob("*") if p.is_file())
    return {"files": files, "counts": counts, "origin": {**origin, "frame_ids": [world_id, body_id]},
            "notes": notes}


def _odometry(nav: Nav, lf: frames.LocalFrame, notes: list[str], ns: np.ndarray) -> _Odometry:
    """The odometry of ``nav`` in the local frame ``lf``, stamped ``ns``; without body rates
    the angular twist is zero (and ``notes`` says so)."""
    from uuvgen.nav import earth

    pos = lf.position(nav.lat, nav.lon, nav.depth)
    c_bw = lf.pose(nav.lat, nav.lon, nav.att)
    quat = frames.quat_from_dcm(c_bw)
    c_nb = frames.dcm_nb(nav.att)
    vel_b = frames.apply_t(c_nb, nav.vel_n)                     # FRD, over ground
    if nav.rate_b is not None:
        w_en = earth.transport_rate_n(nav.lat, -np.asarray(nav.depth), np.asarray(nav.vel_n))
        w_eb = np.asarray(nav.rate_b) + frames.apply_t(c_nb, w_en)
    else:
        w_eb = np.zeros((len(nav.t), 3))
        notes.append("no body rates in the artefact: odometry angular twist is zero")
    return _Odometry(ns=ns, pos=pos, quat=quat, lin=lf.body_vec(vel_b),
                     ang=lf.body_vec(w_eb))


def _imu_stream(traj: Trajectory, lf: frames.LocalFrame, ns: np.ndarray | None) -> _ImuStream:
    """The artefact's measured IMU in the body frame of ``lf``, stamped ``ns`` (an empty
    stream without an /imu group); rate covariances from the IMU spec's white noise
    (N^2 / dt), zero without a spec; orientation marked unknown (covariance[0] = -1)."""
    imu = traj.imu
    if imu is None or ns is None:
        return _ImuStream(ns=np.zeros(0, dtype=np.int64), gyro=np.zeros((0, 3)),
                          acc=np.zeros((0, 3)), cov_w=np.zeros(9), cov_a=np.zeros(9),
                          no_orientation=np.zeros(9))
    spec = imu_spec(traj)
    dt = traj.dt
    cov_w = np.zeros(9)
    cov_a = np.zeros(9)
    if spec is not None:
        cov_w[[0, 4, 8]] = np.asarray(spec.gyro.arw) ** 2 / dt
        cov_a[[0, 4, 8]] = np.asarray(spec.accel.vrw) ** 2 / dt
    no_orientation = np.zeros(9)
    no_orientation[0] = -1.0
    return _ImuStream(ns=ns, gyro=lf.body_vec(imu.gyro), acc=lf.body_vec(imu.accel),
                      cov_w=cov_w, cov_a=cov_a, no_orientation=no_orientation)


def _origin_fix(ts, origin: dict, ns: int, world_id: str):
    """The NavSatFix of the world frame's origin, stamped ``ns``."""
    T = ts.types
    return T[FIX_T](
        header=T["std_msgs/msg/Header"](stamp=_stamp(ts, ns), frame_id=world_id),
        status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=0),
        latitude=origin["origin_lat_deg"], longitude=origin["origin_lon_deg"],
        altitude=origin["origin_height_m"], position_covariance=np.zeros(9),
        position_covariance_type=0)


def _write_merged(writer, ts, conns: tuple, odo: _Odometry, imu: _ImuStream,
                  frame_ids: tuple[str, str], progress) -> None:
    """Write the odometry and the IMU messages merged in time order (odometry first at a
    tie), calling ``progress(done, total)`` every 5000 messages."""
    c_odom, c_imu = conns
    world_id, body_id = frame_ids
    n_nav = len(odo.ns)
    imu_rows = len(imu.ns)
    total = n_nav + imu_rows
    i = j = done = 0
    while i < n_nav or j < imu_rows:
        if j >= imu_rows or (i < n_nav and odo.ns[i] <= imu.ns[j]):
            ns = int(odo.ns[i])
            msg = _odometry_msg(ts, odo, i, ns, world_id, body_id)
            writer.write(c_odom, ns, ts.serialize_cdr(msg, ODOM_T))
            i += 1
        else:
            ns = int(imu.ns[j])
            writer.write(c_imu, ns, ts.serialize_cdr(_imu_msg(ts, imu, j, ns, body_id), IMU_T))
            j += 1
        done += 1
        if progress is not None and done % 5000 == 0:
            progress(done, total)


def _odometry_msg(ts, odo: _Odometry, i: int, ns: int, world_id: str, body_id: str):
    """The Odometry message of row ``i`` (covariances zero)."""
    T = ts.types
    V3, Q, P = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"], \
        T["geometry_msgs/msg/Point"]
    pos, quat, lin, ang = odo.pos, odo.quat, odo.lin, odo.ang
    zeros36 = np.zeros(36)
    return T[ODOM_T](
        header=T["std_msgs/msg/Header"](stamp=_stamp(ts, ns), frame_id=world_id),
        child_frame_id=body_id,
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=T["geometry_msgs/msg/Pose"](
                position=P(x=float(pos[i, 0]), y=float(pos[i, 1]), z=float(pos[i, 2])),
                orientation=Q(x=float(quat[i, 1]), y=float(quat[i, 2]),
                              z=float(quat[i, 3]), w=float(quat[i, 0]))),
            covariance=zeros36),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](
            twist=T["geometry_msgs/msg/Twist"](
                linear=V3(x=float(lin[i, 0]), y=float(lin[i, 1]), z=float(lin[i, 2])),
                angular=V3(x=float(ang[i, 0]), y=float(ang[i, 1]), z=float(ang[i, 2]))),
            covariance=zeros36))


def _imu_msg(ts, imu: _ImuStream, j: int, ns: int, body_id: str):
    """The Imu message of sample ``j`` (no orientation, REP-145)."""
    T = ts.types
    V3 = T["geometry_msgs/msg/Vector3"]
    gyro, acc = imu.gyro, imu.acc
    return T[IMU_T](
        header=T["std_msgs/msg/Header"](stamp=_stamp(ts, ns), frame_id=body_id),
        orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        orientation_covariance=imu.no_orientation,
        angular_velocity=V3(x=float(gyro[j, 0]), y=float(gyro[j, 1]), z=float(gyro[j, 2])),
        angular_velocity_covariance=imu.cov_w,
        linear_acceleration=V3(x=float(acc[j, 0]), y=float(acc[j, 1]), z=float(acc[j, 2])),
        linear_acceleration_covariance=imu.cov_a)


def read(path: Path) -> Trajectory:
    """Read a uuvgen bag back into uuvgen's frames: truth (position, attitude, velocity, body
    rates) from the odometry, measured IMU rates from /imu/data_raw (increments = rate x dt;
    the bag holds no error-free IMU, so the ``_true`` fields repeat the measured ones)."""
    import yaml
    from rosbags.rosbag2 import Reader

    from uuvgen.io.export.euroc import from_ns
    from uuvgen.nav import earth

    meta = yaml.safe_load((path / "metadata.yaml").read_text())
    custom = meta["rosbag2_bagfile_information"].get("custom_data") or {}
    if "uuvgen_frame" not in custom:
        raise InputError(f"{path}: not a uuvgen bag (no uuvgen_* custom_data)")
    frame = custom["uuvgen_frame"]
    lf = frames.LocalFrame(float(custom["uuvgen_origin_lat_rad"]),
                           float(custom["uuvgen_origin_lon_rad"]),
                           float(custom["uuvgen_origin_depth_m"]), frame)
    offset = int(custom.get("uuvgen_stamp_offset_ns", 0) or 0)
    ts = _typestore()
    odom, imu_rows = [], []
    with Reader(path) as reader:
        for conn, _stamp_ns, raw in reader.messages():
            if conn.topic == ODOM_TOPIC:
                m = ts.deserialize_cdr(raw, conn.msgtype)
                p, o = m.pose.pose.position, m.pose.pose.orientation
                tw = m.twist.twist
                odom.append([m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                             p.x, p.y, p.z, o.w, o.x, o.y, o.z, tw.linear.x, tw.linear.y,
                             tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z])
            elif conn.topic == IMU_TOPIC:
                m = ts.deserialize_cdr(raw, conn.msgtype)
                w, a = m.angular_velocity, m.linear_acceleration
                imu_rows.append([m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec,
                                 w.x, w.y, w.z, a.x, a.y, a.z])
    od = np.array([r[1:] for r in odom], float)
    t = from_ns(np.array([r[0] for r in odom], np.int64) - offset)
    lat, lon, depth = lf.geodetic(od[:, 0:3])
    att = lf.attitude(lat, lon, frames.dcm_from_quat(od[:, 3:7]))
    c_nb = frames.dcm_nb(att)
    vel_n = frames.apply(c_nb, lf.body_vec(od[:, 7:10]))
    w_en = earth.transport_rate_n(lat, -depth, vel_n)
    rate_b = lf.body_vec(od[:, 10:13]) - frames.apply_t(c_nb, w_en)
    nav = Nav(t=t, lat=lat, lon=lon, depth=depth, att=att, vel_n=vel_n,
              vel_b=frames.apply_t(c_nb, vel_n), rate_b=rate_b)
    imu = None
    if imu_rows:
        d = np.array([r[1:] for r in imu_rows], float)
        ti = from_ns(np.array([r[0] for r in imu_rows], np.int64) - offset)
        dt = float(np.median(np.diff(ti))) if len(ti) > 1 else 0.0
        w, a = lf.body_vec(d[:, 0:3]), lf.body_vec(d[:, 3:6])
        imu = ImuData(t=ti, gyro=w, accel=a, gyro_true=w, accel_true=a, dtheta=w * dt,
                      dv=a * dt, dtheta_true=w * dt, dv_true=a * dt)
    return Trajectory(nav=nav, imu=imu, attrs={"export_format": "rosbag", "frame": frame})
