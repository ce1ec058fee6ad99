"""gnss-ins-sim export: the logged-data directory that gnss-ins-sim's ``Sim`` reads as it is.

gnss-ins-sim (Aceinna, github.com/Aceinna/gnss-ins-sim; checked against commit 966ff27,
``setup.py`` version 2.1) runs its algorithms on logged data when ``motion_def`` is a
directory: it reads every ``NAME.csv`` / ``NAME-KEY.csv`` whose NAME it knows, takes the
units from the header's brackets and converts them. Layout (one file per quantity, one
header row, NED navigation frame, body x forward, y right, z down, as gnss-ins-sim's own)::

    time.csv           time (sec)
    ref_pos.csv        ref_pos_lat (deg),ref_pos_lon (deg),ref_pos_alt (m)
    ref_vel.csv        ref_vel_x (m/s),ref_vel_y (m/s),ref_vel_z (m/s)          NED, over ground
    ref_att_euler.csv  ref_Yaw (deg),ref_Pitch (deg),ref_Roll (deg)             ZYX, yaw in [-180, 180)
    gyro-0.csv         gyro_x (deg/s),gyro_y (deg/s),gyro_z (deg/s)             measured omega_ib^b
    accel-0.csv        accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2)          measured specific force
    ref_gyro.csv       ref_gyro_x (deg/s),...                                   the same without errors
    ref_accel.csv      ref_accel_x (m/s^2),...
    ini.txt            lat (deg), lon (deg), alt (m), body velocity (m/s), yaw, pitch, roll (deg)
                       [, gravity (m/s^2) for a constant-gravity run]: FreeIntegration's
                       initial state, one value a line, as gnss-ins-sim's demo files
    uuvgen-export.json provenance, frames, window

Rows. gnss-ins-sim's integrators step row i - 1 to row i with the IMU sample of row i - 1
(``FreeIntegration``: ``att[i] = update(att[i-1], gyro[i-1], dt)``). uuvgen's IMU row j is
the mean rate over (t_j, t_j+1], so it is written on the row of the truth at t_j, the start
of its interval: N IMU rows give N rows in every file (truth t_0 .. t_N-1; the last truth
sample, the end of the last interval, is not written). ``ref_pos_alt`` is the ellipsoidal
height -depth. The gravity line of ``ini.txt`` makes FreeIntegration use the run's constant
gravity (without it gnss-ins-sim uses its own normal gravity, which a ``gravity: wgs84`` run
matches); the Earth rate is WGS84's in both.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uuvgen.data import ImuData, Nav, Trajectory
from uuvgen.errors import InputError
from uuvgen.io.export import frames
from uuvgen.io.export.common import (
    MARKER,
    clean,
    clean15,
    epoch_ns,
    provenance,
    stamp_info,
    times_text,
    write_marker,
)

CHECKED = "gnss-ins-sim commit 966ff27 (setup.py version 2.1)"
FILES = {
    "time": ["time (sec)"],
    "ref_pos": ["ref_pos_lat (deg)", "ref_pos_lon (deg)", "ref_pos_alt (m)"],
    "ref_vel": ["ref_vel_x (m/s)", "ref_vel_y (m/s)", "ref_vel_z (m/s)"],
    "ref_att_euler": ["ref_Yaw (deg)", "ref_Pitch (deg)", "ref_Roll (deg)"],
    "gyro-0": ["gyro_x (deg/s)", "gyro_y (deg/s)", "gyro_z (deg/s)"],
    "accel-0": ["accel_x (m/s^2)", "accel_y (m/s^2)", "accel_z (m/s^2)"],
    "ref_gyro": ["ref_gyro_x (deg/s)", "ref_gyro_y (deg/s)", "ref_gyro_z (deg/s)"],
    "ref_accel": ["ref_accel_x (m/s^2)", "ref_accel_y (m/s^2)", "ref_accel_z (m/s^2)"],
}


def _write(path: Path, name: str, values: np.ndarray | list[str]) -> str:
    header = ",".join(FILES[name])
    if isinstance(values, list):
        body = "\n".join(values)
    else:
        body = "\n".join(",".join(map(repr, r)) for r in np.atleast_2d(values).tolist())
    (path / f"{name}.csv").write_text(header + "\n" + body + "\n", encoding="ascii")
    return f"{name}.csv"


def _deg(x: np.ndarray) -> np.ndarray:
    return clean15(np.degrees(x))


def write(traj: Trajectory, path: Path, *, frame: str = "ned", source: str | None = None,
          progress=None) -> dict:
    """Write the gnss-ins-sim directory at ``path`` (created here)."""
    path.mkdir()
    nav, imu = traj.nav, traj.imu
    notes: list[str] = []
    n = len(nav.t)
    if imu is not None:
        # truth rows at the start of each IMU interval: t_j = t_imu_j - dt
        rows = np.searchsorted(np.asarray(nav.t), np.asarray(imu.t) - 1.5 * traj.dt)
        if len(rows) == 0 or rows.max() >= n or \
                np.abs(np.asarray(nav.t)[rows] - (imu.t - traj.dt)).max() > 1e-6 * traj.dt:
            raise InputError("gnss-ins-sim: the IMU rows do not start on truth samples "
                             "(t_imu - dt must be a truth time)")
    else:
        rows = np.arange(n)
        notes.append("the artefact has no /imu group: reference files only (gnss-ins-sim's "
                     "algorithms need gyro-0.csv and accel-0.csv)")
    t = np.asarray(nav.t)[rows]
    att = np.asarray(nav.att)[rows]
    vel_n = np.asarray(nav.vel_n)[rows]
    yaw = np.mod(att[:, 2] + np.pi, 2 * np.pi) - np.pi
    files = [_write(path, "time", times_text(traj, t, None)),
             _write(path, "ref_pos", np.column_stack([
                 _deg(np.asarray(nav.lat)[rows]), _deg(np.asarray(nav.lon)[rows]),
                 clean(-np.asarray(nav.depth)[rows])])),
             _write(path, "ref_vel", clean(vel_n)),
             _write(path, "ref_att_euler", np.column_stack([_deg(yaw), _deg(att[:, 1]),
                                                            _deg(att[:, 0])]))]
    counts = {"truth": len(rows)}
    if imu is not None:
        files += [_write(path, "gyro-0", _deg(imu.gyro)), _write(path, "accel-0", clean(imu.accel)),
                  _write(path, "ref_gyro", _deg(imu.gyro_true)),
                  _write(path, "ref_accel", clean(imu.accel_true))]
        counts["imu"] = len(imu.t)
    if n > len(rows):
        notes.append(f"gnss-ins-sim rows are the starts of the IMU intervals: the last "
                     f"truth sample (t = {float(nav.t[-1]):g} s) is not written")
    vel_b0 = frames.apply_t(frames.dcm_nb(att[:1]), vel_n[:1])[0]
    ini = [float(np.degrees(nav.lat[rows[0]])), float(np.degrees(nav.lon[rows[0]])),
           float(-nav.depth[rows[0]]), *map(float, vel_b0),
           float(np.degrees(yaw[0])), float(np.degrees(att[0, 1])), float(np.degrees(att[0, 0]))]
    if traj.gravity_model == "constant" and traj.gravity_constant is not None:
        ini.append(float(traj.gravity_constant))
    (path / "ini.txt").write_text("".join(f"{v!r}\n" for v in ini), encoding="ascii")
    files.append("ini.txt")
    files.append(write_marker(path, {
        "format": "gnss-ins-sim", "checked_with": CHECKED,
        "frames": {"navigation": "NED", "body": "FRD (x forward, y right, z down)"},
        "rows": "truth at the start of each IMU interval (t_imu - dt)",
        "imu_dt_s": traj.dt if imu is not None else None,
        "window_s": [float(nav.t[0]), float(nav.t[-1])],
        "time": stamp_info(traj, epoch_ns(traj)),
        "provenance": provenance(traj, source)}))
    return {"files": files, "counts": counts, "notes": notes}


def _read(path: Path, name: str) -> np.ndarray:
    return np.loadtxt(path / f"{name}.csv", delimiter=",", skiprows=1, ndmin=2)


def read(path: Path) -> Trajectory:
    """Read a gnss-ins-sim export back (uuvgen frames, SI). The truth's last sample is not
    in the format; the IMU's times are the row times + dt."""
    import json

    meta = json.loads((path / MARKER).read_text())
    t = _read(path, "time")[:, 0]
    pos = _read(path, "ref_pos")
    e = np.radians(_read(path, "ref_att_euler"))
    att = np.column_stack([e[:, 2], e[:, 1], np.mod(e[:, 0], 2 * np.pi)])
    nav = Nav(t=t, lat=np.radians(pos[:, 0]), lon=np.radians(pos[:, 1]), depth=-pos[:, 2],
              att=att, vel_n=_read(path, "ref_vel"))
    imu = None
    if (path / "gyro-0.csv").is_file():
        dt = float(meta["imu_dt_s"])
        g, a = np.radians(_read(path, "gyro-0")), _read(path, "accel-0")
        gt, at = np.radians(_read(path, "ref_gyro")), _read(path, "ref_accel")
        imu = ImuData(t=t + dt, gyro=g, accel=a, gyro_true=gt, accel_true=at, dtheta=g * dt,
                      dv=a * dt, dtheta_true=gt * dt, dv_true=at * dt)
    return Trajectory(nav=nav, imu=imu, attrs={"export_format": "gnss-ins-sim"})
