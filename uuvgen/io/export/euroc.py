"""EuRoC / ASL export: the directory layout of the EuRoC MAV data sets, IMU and ground truth.

Layout::

    mav0/body.yaml                                  the body frame B (= the IMU frame S)
    mav0/imu0/sensor.yaml                           T_BS (identity), rate, noise densities
    mav0/imu0/data.csv
        #timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],
        a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]
    mav0/state_groundtruth_estimate0/sensor.yaml    the world frame R and its origin
    mav0/state_groundtruth_estimate0/data.csv
        #timestamp,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],
        q_RS_z [],v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1],
        b_w_RS_S_x [rad s^-1],b_w_RS_S_y [rad s^-1],b_w_RS_S_z [rad s^-1],
        b_a_RS_S_x [m s^-2],b_a_RS_S_y [m s^-2],b_a_RS_S_z [m s^-2]
    uuvgen-export.json                              provenance, frames, origin

Frames. R is the local tangent plane at the first exported sample (``frames.LocalFrame``,
WGS84, through ECEF): x east, y north, z up, origin at that point (its latitude, longitude
and height are in ``state_groundtruth_estimate0/sensor.yaml`` and the marker). S = B is the
vehicle's forward-left-up frame. Timestamps are integer nanoseconds of the artefact's time
axis, from the integer sample index (no float noise), or UTC ns since 1970 when
the run has a UTC start (``start.utc`` in the mission, ``--epoch``); the marker's ``time``
gives ``stamp_offset_ns`` (stamp - t). The IMU rows are the measured rates over (t - dt, t]: gyro
omega_ib (Earth rate included), accelerometer specific force (+g along z at rest, level).
Ground truth: position, orientation q_RS (Hamilton, w first, body to world), velocity in R,
and as biases b_w, b_a the true bias of the IMU interval ending at the row (constant,
turn-on, Gauss-Markov and random-walk terms, drawn again from the run's seed by
``common.true_biases``; zero without an IMU spec). ``imu0/sensor.yaml`` holds the Kalibr
noise parameters (``sensor_yaml``): the bias instability appears as its equivalent random
walk density.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uuvgen.data import ImuData, Nav, Trajectory
from uuvgen.io.export import frames
from uuvgen.io.export.common import (
    MARKER,
    clean,
    epoch_ns,
    imu_spec,
    provenance,
    random_walk_density,
    stamp_info,
    stamps_ns,
    true_biases,
    write_marker,
)

IMU_HEADER = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
              "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")
GT_HEADER = ("#timestamp,p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],"
             "q_RS_z [],v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1],"
             "b_w_RS_S_x [rad s^-1],b_w_RS_S_y [rad s^-1],b_w_RS_S_z [rad s^-1],"
             "b_a_RS_S_x [m s^-2],b_a_RS_S_y [m s^-2],b_a_RS_S_z [m s^-2]")
IMU_CSV = Path("mav0/imu0/data.csv")
GT_CSV = Path("mav0/state_groundtruth_estimate0/data.csv")
GT_YAML = Path("mav0/state_groundtruth_estimate0/sensor.yaml")


def to_ns(t: np.ndarray) -> np.ndarray:
    """Integer nanoseconds of times in s (seconds and fraction split, so large epochs keep
    their nanoseconds)."""
    t = np.asarray(t, float)
    sec = np.floor(t)
    return sec.astype(np.int64) * 1_000_000_000 + np.round((t - sec) * 1e9).astype(np.int64)


def from_ns(ns: np.ndarray) -> np.ndarray:
    ns = np.asarray(ns, np.int64)
    return (ns // 1_000_000_000).astype(float) + (ns % 1_000_000_000).astype(float) * 1e-9


def _rows(ns: np.ndarray, data: np.ndarray) -> str:
    data = clean(data)
    return "\n".join(f"{n}," + ",".join(map(repr, r)) for n, r in zip(ns.tolist(), data.tolist(),
                                                                   strict=True)) + "\n"


def _matrix_yaml(m: np.ndarray) -> str:
    vals = ", ".join(f"{v:g}" for v in m.ravel())
    return f"  cols: 4\n  rows: 4\n  data: [{vals}]\n"


def sensor_yaml(spec, rate_hz: float) -> str:
    """``mav0/imu0/sensor.yaml``: T_BS, the rate and the Kalibr noise parameters of ``spec``
    (largest axis; zero for an ideal IMU or none): white-noise densities N
    (``*_noise_density``, rad/s/sqrt(Hz), m/s^2/sqrt(Hz)) and the bias random-walk
    densities (``*_random_walk``, rad/s^2/sqrt(Hz), m/s^3/sqrt(Hz)) equivalent to the
    spec's wandering bias terms (``common.random_walk_density``: sqrt(K^2 + 2 sigma^2/Tc)
    for a random walk K and a Gauss-Markov bias of std sigma = B / 0.61736, correlation
    time Tc)."""
    lines = ["# uuvgen IMU: measured rates (errors included) over (t - dt, t], body frame",
             "# x forward, y left, z up. Kalibr noise parameters from the artefact's IMU spec",
             "# (largest axis): noise densities rad/s/sqrt(Hz), m/s^2/sqrt(Hz); bias random",
             "# walks rad/s^2/sqrt(Hz), m/s^3/sqrt(Hz). A Gauss-Markov bias (std sigma =",
             "# B / 0.61736 from the bias instability B, correlation time Tc) is written as the",
             "# random walk of its driving noise, sigma sqrt(2 / Tc), added in quadrature to",
             "# any true random walk K; constant and turn-on biases are in the ground truth's",
             "# b_w/b_a columns, with the Gauss-Markov and random-walk biases of every row."]
    noise = {"gyroscope_noise_density": 0.0, "gyroscope_random_walk": 0.0,
             "accelerometer_noise_density": 0.0, "accelerometer_random_walk": 0.0}
    if spec is not None:
        rw_g, how_g = random_walk_density(spec.gyro)
        rw_a, how_a = random_walk_density(spec.accel)
        noise = {"gyroscope_noise_density": max(spec.gyro.arw), "gyroscope_random_walk": rw_g,
                 "accelerometer_noise_density": max(spec.accel.vrw),
                 "accelerometer_random_walk": rw_a}
        lines += [f"# gyroscope_random_walk: {how_g}", f"# accelerometer_random_walk: {how_a}"]
    return ("\n".join(lines) + "\nsensor_type: imu\ncomment: uuvgen simulated IMU\n"
            "T_BS:\n" + _matrix_yaml(np.eye(4)) + f"rate_hz: {rate_hz!r}\n"
            + "".join(f"{k}: {v!r}\n" for k, v in noise.items()))


def write(traj: Trajectory, path: Path, *, frame: str = "enu", source: str | None = None,
          progress=None) -> dict:
    """Write the EuRoC directory at ``path`` (created here)."""

    nav = traj.nav
    lf = frames.local_frame_for(nav, "enu")
    (path / "mav0/imu0").mkdir(parents=True)
    (path / "mav0/state_groundtruth_estimate0").mkdir(parents=True)
    files, counts, notes = [], {}, []
    spec = imu_spec(traj)
    n = len(nav.t)
    bias_w = bias_a = np.zeros((n, 3))
    biases = true_biases(traj)
    if biases is not None:
        # the IMU row ending at truth time t[k] (k >= 1) holds the bias over (t[k-1], t[k]];
        # the first truth row takes the bias of the first IMU interval
        rows = np.searchsorted(np.asarray(traj.imu.t), nav.t)  # type: ignore[union-attr]
        rows = np.clip(rows, 0, len(biases[0]) - 1)
        bias_w = frames.apply(frames.T_FRD_FLU, biases[0][rows])
        bias_a = frames.apply(frames.T_FRD_FLU, biases[1][rows])
    elif traj.imu is not None:
        notes.append("no IMU spec in the artefact: ground-truth biases written as zero")

    p = lf.position(nav.lat, nav.lon, nav.depth)
    q = frames.quat_from_dcm(lf.pose(nav.lat, nav.lon, nav.att))
    v = frames.apply(lf.dcm_wn(nav.lat, nav.lon), nav.vel_n)
    gt = np.column_stack([p, q, v, bias_w, bias_a])
    epoch = epoch_ns(traj)
    (path / GT_CSV).write_text(GT_HEADER + "\n" + _rows(stamps_ns(traj, nav.t, epoch), gt))
    files.append(str(GT_CSV))
    counts["groundtruth"] = n
    origin = lf.describe()
    (path / GT_YAML).write_text(
        "# uuvgen ground truth: world frame R = local tangent plane (WGS84, through ECEF)\n"
        "# at the first exported sample: x east, y north, z up.\n"
        "sensor_type: visual-inertial ground truth\n"
        f"comment: R = ENU tangent plane at lat {origin['origin_lat_deg']!r} deg, "
        f"lon {origin['origin_lon_deg']!r} deg, height {origin['origin_height_m']!r} m\n"
        f"origin_lat_deg: {origin['origin_lat_deg']!r}\n"
        f"origin_lon_deg: {origin['origin_lon_deg']!r}\n"
        f"origin_height_m: {origin['origin_height_m']!r}\n"
        "T_BS:\n" + _matrix_yaml(np.eye(4)))
    files.append(str(GT_YAML))

    (path / "mav0/body.yaml").write_text(
        "# uuvgen body frame B: x forward, y left, z up (REP-103); the IMU frame S is B.\n"
        "comment: vehicle body frame, forward-left-up\n")
    files.append("mav0/body.yaml")
    if traj.imu is not None:
        imu = traj.imu
        w = frames.apply(frames.T_FRD_FLU, imu.gyro)
        a = frames.apply(frames.T_FRD_FLU, imu.accel)
        (path / IMU_CSV).write_text(IMU_HEADER + "\n" + _rows(stamps_ns(traj, imu.t, epoch),
                                                             np.column_stack([w, a])))
        files.append(str(IMU_CSV))
        counts["imu"] = len(imu.t)
        dt = traj.dt
        (path / "mav0/imu0/sensor.yaml").write_text(sensor_yaml(spec, 1.0 / dt))
        files.append("mav0/imu0/sensor.yaml")
    else:
        notes.append("the artefact has no /imu group: ground truth only")
    files.append(write_marker(path, {
        "format": "euroc", "frames": {"R": "ENU tangent plane at the origin", "S": "FLU body"},
        "origin": origin, "window_s": [float(nav.t[0]), float(nav.t[-1])],
        "imu_dt_s": traj.dt if traj.imu is not None else None,
        "time": stamp_info(traj, epoch),
        "provenance": provenance(traj, source)}))
    return {"files": files, "counts": counts, "notes": notes, "origin": origin}


def _origin(path: Path) -> frames.LocalFrame:
    import json

    return frames.local_frame_from(json.loads((path / MARKER).read_text())["origin"], "enu")


def read(path: Path) -> Trajectory:
    """Read a EuRoC export back into uuvgen's frames. Only what EuRoC holds: the truth's
    position, attitude and velocity; the IMU's measured rates (increments = rate x dt)."""
    import json

    lf = _origin(path)
    offset = int(json.loads((path / MARKER).read_text()).get("time", {}).get("stamp_offset_ns", 0))
    t = from_ns(np.loadtxt(path / GT_CSV, delimiter=",", skiprows=1, usecols=0, dtype=np.int64,
                           ndmin=1) - offset)
    vals = np.loadtxt(path / GT_CSV, delimiter=",", skiprows=1, ndmin=2)[:, 1:]
    lat, lon, depth = lf.geodetic(vals[:, 0:3])
    att = lf.attitude(lat, lon, frames.dcm_from_quat(vals[:, 3:7]))
    vel_n = frames.apply_t(lf.dcm_wn(lat, lon), vals[:, 7:10])
    nav = Nav(t=t, lat=lat, lon=lon, depth=depth, att=att, vel_n=vel_n)
    imu = None
    if (path / IMU_CSV).is_file():
        ti = from_ns(np.loadtxt(path / IMU_CSV, delimiter=",", skiprows=1, usecols=0,
                                dtype=np.int64, ndmin=1) - offset)
        d = np.loadtxt(path / IMU_CSV, delimiter=",", skiprows=1, ndmin=2)[:, 1:]
        dt = float(json.loads((path / MARKER).read_text()).get("imu_dt_s") or
                   np.median(np.diff(ti)))
        w = frames.apply(frames.T_FRD_FLU, d[:, 0:3])
        a = frames.apply(frames.T_FRD_FLU, d[:, 3:6])
        imu = ImuData(t=ti, gyro=w, accel=a, gyro_true=w, accel_true=a, dtheta=w * dt,
                      dv=a * dt, dtheta_true=w * dt, dv_true=a * dt)
    return Trajectory(nav=nav, imu=imu, attrs={"export_format": "euroc"})
