"""PSINS export: a MATLAB ``.mat`` file in the conventions of Yan Gongmin's PSINS toolbox.

Variables (``scipy.io.savemat``, MATLAB 5 format, doubles)::

    avp       N x 10   [pitch roll yaw (rad), vE vN vU (m/s), lat lon (rad) hgt (m), t (s)]
    imu       M x 7    [dthx dthy dthz (rad), dvx dvy dvz (m/s), t (s)]    measured
    imu_true  M x 7    the same without the IMU errors
    avp0      9 x 1    avp(1, 1:9)', the initial state for insinit
    ts        1 x 1    the IMU interval (s)
    t0        1 x 1    avp(1, 10), the time of the initial state
    meta      struct   frames, gravity model and constant, Earth rate, ellipsoid, source,
                       start_utc (the run's UTC start, or "")

and, for a run with aiding sensors (``uuvgen.io.export.psins_aiding``, which states the layout
and the PSINS files it follows)::

    dvl       K x 4    [vR vF vU (m/s), t (s)]        bottom track with lock, RFU
    gps       K x 4    [lat lon (rad), hgt (m), t (s)] GNSS fixes
    usbl      K x 4    [lat lon (rad), hgt (m), t (s)] valid USBL fixes
    baro      K x 2    [hgt (m), t (s)]               pressure depth, hgt = -depth
    *_true             the same rows without the sensor errors
    meta.aiding        per variable: group, kind, columns, latency, lever_arm (RFU), C_b_s (DVL)

Conventions (PSINS's own, converted from uuvgen's NED/FRD/ZYX through the rotation matrices,
``uuvgen.io.export.frames``):

- navigation frame ENU; body frame right-forward-up (x right = uuvgen y, y forward =
  uuvgen x, z up = -uuvgen z), so at rest ``imu(:,6)/ts`` is +g;
- attitude ``[pitch; roll; yaw]`` of ``C_b^n = Rz(yaw) Rx(pitch) Ry(roll)`` (3-1-2); yaw is
  counter-clockwise from north in [-pi, pi): a uuvgen heading of 90 deg (east) is
  yaw = -pi/2;
- ``imu`` row k holds the increments over (t(k) - ts, t(k)] and its end time t(k), as
  ``trjsimu`` and ``insupdate`` expect; the row times are those of the ``avp`` rows after
  the first, so ``insupdate`` from ``avp0`` steps along ``avp``;
- position [lat; lon; hgt] with hgt = -depth (WGS84 ellipsoidal height).

To reproduce the truth in PSINS, run ``glvs`` first, then set its Earth and gravity to the
ones the IMU was made with: ``glv = glvf(6378137, 1/298.257223563, meta.earth_rate)`` and, for
``meta.gravity_model`` ``constant``, ``glv.gfix = meta.gravity_constant`` before ``insinit``
(PSINS recomputes ``eth.g`` at every update; ``glv.gfix`` is its constant gravity). The full
recipe is in docs/guide/export.md.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from uuvgen.data import ImuData, Nav, Trajectory
from uuvgen.errors import InputError
from uuvgen.io.export import frames
from uuvgen.io.export.common import epoch_ns, provenance, stamp_info


def avp_matrix(nav: Nav) -> np.ndarray:
    """The PSINS ``avp`` (N x 10) of a uuvgen navigation history."""
    att = frames.to_psins_att(nav.att)
    vn = frames.apply(frames.T_NED_ENU, nav.vel_n)
    return np.column_stack([att, vn, nav.lat, nav.lon, -np.asarray(nav.depth, float), nav.t])


def imu_matrix(t: np.ndarray, dtheta: np.ndarray, dv: np.ndarray) -> np.ndarray:
    """The PSINS ``imu`` (M x 7) of FRD increments."""
    return np.column_stack([frames.apply(frames.T_FRD_RFU, dtheta),
                            frames.apply(frames.T_FRD_RFU, dv), t])


def write(traj: Trajectory, path: Path, *, frame: str = "enu", source: str | None = None,
          progress=None) -> dict:
    """Write the ``.mat`` file at ``path``."""
    from scipy.io import savemat


    avp = avp_matrix(traj.nav)
    out = {"avp": avp, "avp0": avp[0, :9].reshape(9, 1), "t0": float(avp[0, 9])}
    counts = {"avp": len(avp)}
    notes = []
    if traj.imu is not None:
        imu = traj.imu
        out["imu"] = imu_matrix(imu.t, imu.dtheta, imu.dv)
        out["imu_true"] = imu_matrix(imu.t, imu.dtheta_true, imu.dv_true)
        out["ts"] = traj.dt
        counts["imu"] = len(imu.t)
    else:
        notes.append("the artefact has no /imu group: avp only")
    from uuvgen.io.export.psins_aiding import arrays  # dvl, gps, usbl, baro (+ _true)

    aid, aid_meta, aid_counts = arrays(source, (float(traj.nav.t[0]), float(traj.nav.t[-1])))
    out.update(aid)
    counts.update(aid_counts)
    prov = provenance(traj, source)
    stamps = stamp_info(traj, epoch_ns(traj))
    meta: dict = {
        "format": "uuvgen PSINS export",
        "navigation_frame": "ENU", "body_frame": "RFU (x right, y forward, z up)",
        "attitude": "[pitch roll yaw], C_b^n = Rz(yaw) Rx(pitch) Ry(roll), yaw CCW from north",
        "gravity_model": traj.gravity_model or "unknown",
        "gravity_constant": _or_nan(traj.gravity_constant),
        "earth_rate": _or_nan(traj.earth_rate),
        "ellipsoid": "WGS84 a = 6378137 m, f = 1/298.257223563",
        "source": str(source or ""),
        "time": "s on the artefact's time axis",
        "start_utc": stamps.get("start_utc", ""),   # UTC of the run's first sample, or ""
        "provenance": {k: ("" if v is None else v) for k, v in prov.items()},
    }
    if aid_meta:
        meta["aiding"] = aid_meta
    out["meta"] = meta
    with open(path, "wb") as f:
        savemat(f, out, do_compression=False, oned_as="column")
    return {"files": [Path(path).name], "counts": counts, "notes": notes}


def read(path: Path) -> Trajectory:
    """Read a PSINS export back into uuvgen's frames (heading in [0, 2 pi), NED, FRD)."""
    from scipy.io import loadmat

    try:
        m = loadmat(path)
    except (OSError, ValueError) as exc:
        raise InputError(f"{path}: not a readable .mat file ({exc})") from None
    avp = np.asarray(m["avp"], float)
    att = frames.from_psins_att(avp[:, 0:3])
    nav = Nav(t=avp[:, 9], lat=avp[:, 6], lon=avp[:, 7], depth=-avp[:, 8], att=att,
              vel_n=frames.apply(frames.T_NED_ENU, avp[:, 3:6]))
    imu = None
    if "imu" in m:
        ts = float(np.asarray(m["ts"]).ravel()[0])
        meas, true = np.asarray(m["imu"], float), np.asarray(m["imu_true"], float)

        def frd(a):
            return frames.apply(frames.T_FRD_RFU, a)

        imu = ImuData(t=meas[:, 6], gyro=frd(meas[:, 0:3]) / ts, accel=frd(meas[:, 3:6]) / ts,
                      gyro_true=frd(true[:, 0:3]) / ts, accel_true=frd(true[:, 3:6]) / ts,
                      dtheta=frd(meas[:, 0:3]), dv=frd(meas[:, 3:6]),
                      dtheta_true=frd(true[:, 0:3]), dv_true=frd(true[:, 3:6]))
    return Trajectory(nav=nav, imu=imu, attrs={"export_format": "psins"})


def _or_nan(x: float | None) -> float:
    return float("nan") if x is None else float(x)
