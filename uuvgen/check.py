"""The ``check`` stage: re-integrate a trajectory's IMU increments and compare to its truth.

This is the consistency property (manual: validation/index.md) made executable: fed the error-free
increments from the true initial state, a standard strapdown INS must reproduce the truth
to within its own truncation error; fed the measured increments, it drifts as the IMU
error specification predicts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uuvgen.data import Trajectory
from uuvgen.errors import InputError
from uuvgen.nav import earth
from uuvgen.nav.rotation import wrap_pi
from uuvgen.nav.strapdown import InsResult, run_ins


def strapdown(traj: Trajectory, measured: bool = False) -> InsResult:
    """Run the INS on the trajectory's increments from its true initial state."""
    if traj.imu is None:
        raise InputError("trajectory has no /imu group to re-integrate (an imported trial?)")
    imu, nav = traj.imu, traj.nav
    dt = float(traj.attrs.get("dt", imu.t[0] - nav.t[0]))
    steps = np.diff(np.concatenate([[nav.t[0]], imu.t]))
    if not np.allclose(steps, dt, rtol=1e-9, atol=1e-12):
        raise InputError("IMU intervals are not uniform; check needs a fixed-rate IMU")
    dtheta = imu.dtheta if measured else imu.dtheta_true
    dv = imu.dv if measured else imu.dv_true
    res = run_ins(dtheta, dv, dt, nav.lat[0], nav.lon[0], nav.depth[0], nav.att[0], nav.vel_n[0],
                  gravity_model=traj.gravity_model or "constant",
                  gravity_constant=(earth.G_PAPER if traj.gravity_constant is None
                                    else traj.gravity_constant))
    res.t = res.t + nav.t[0]
    return res


def differences(traj: Trajectory, ins: InsResult) -> dict[str, np.ndarray]:
    """Per-sample INS minus truth at the truth times: horizontal (m), depth (m),
    velocity (m/s, norm of the vector difference), attitude (rad, per axis, heading wrapped)."""
    nav = traj.nav
    idx = np.searchsorted(ins.t, nav.t - 1e-9)
    if np.any(idx >= len(ins.t)) or not np.allclose(ins.t[idx], nav.t, atol=1e-6):
        raise InputError("truth times are not IMU times; cannot compare sample by sample")
    r_m, r_n = earth.radii(nav.lat)
    h = -nav.depth
    north = (ins.lat[idx] - nav.lat) * (r_m + h)
    east = (ins.lon[idx] - nav.lon) * (r_n + h) * np.cos(nav.lat)
    datt = ins.att[idx] - nav.att
    datt[:, 2] = wrap_pi(datt[:, 2])
    return {
        "t": nav.t,
        "horizontal_m": np.hypot(north, east),
        "depth_m": np.abs(ins.depth[idx] - nav.depth),
        "velocity_mps": np.linalg.norm(ins.vel_n[idx] - nav.vel_n, axis=1),
        "attitude_rad": np.abs(datt),
    }


def check(traj: Trajectory, measured: bool = False) -> dict:
    """Worst and final INS-minus-truth differences (the ``uuvgen check`` report)."""
    d = differences(traj, strapdown(traj, measured))
    att = d["attitude_rad"]
    report: dict[str, Any] = {
        "increments": "measured" if measured else "true",
        "duration_s": float(d["t"][-1] - d["t"][0]),
        "samples": int(len(d["t"])),
    }
    for key in ("horizontal_m", "depth_m", "velocity_mps"):
        report[key] = {"max": float(d[key].max()), "final": float(d[key][-1]),
                       "t_max_s": float(d["t"][int(np.argmax(d[key]))])}
    for i, name in enumerate(("roll_rad", "pitch_rad", "heading_rad")):
        report[name] = {"max": float(att[:, i].max()), "final": float(att[-1, i]),
                        "t_max_s": float(d["t"][int(np.argmax(att[:, i]))])}
    return report
