"""TUM RGB-D trajectory export (what evo's ``evo_traj tum`` / ``evo_ape tum`` read).

One line per truth sample, space separated::

    timestamp tx ty tz qx qy qz qw

``timestamp`` in s: the artefact's time axis, or UTC seconds since 1970 when the run has a
UTC start (``start.utc`` in the mission, ``--epoch``); printed from the integer sample index
with the decimals the rate needs (``0.35`` at 100 Hz). The header's ``stamp_offset_ns``
is stamp - t. ``t`` the position (m) in a local metric
frame, ``q`` the orientation of the body in that frame (Hamilton, body to world, scalar
last as TUM writes it). The frame (``--frame``):

- ``enu`` (default): x east, y north, z up; body forward-left-up (REP-103). A uuvgen heading
  of 90 deg (east) is yaw 0 (yaw counter-clockwise from east).
- ``ned``: x north, y east, z down; body forward-right-down (uuvgen's own). A heading of
  90 deg is yaw 90 deg.

The world frame is the WGS84 tangent plane at the first exported sample
(``frames.LocalFrame``, through ECEF), which is also the origin; the header's comment lines
(``#``, which evo skips) give its latitude, longitude and depth. On a fixed tangent plane a
level run drops below the plane by d^2 / 2R (1.4 m after 4.2 km): that is Earth's curvature,
not the vehicle.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.data import Nav, Trajectory
from uuvgen.errors import InputError
from uuvgen.io.export import frames
from uuvgen.io.export.common import NS, clean, epoch_ns, stamp_info, times_text

COLUMNS = ("timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw")


def write(traj: Trajectory, path: Path, *, frame: str = "enu", source: str | None = None,
          progress=None) -> dict:
    """Write the TUM file at ``path``."""
    nav = traj.nav
    lf = frames.local_frame_for(nav, frame)
    p = lf.position(nav.lat, nav.lon, nav.depth)
    q = frames.quat_from_dcm(lf.pose(nav.lat, nav.lon, nav.att))
    origin = lf.describe()
    head = [f"# uuvgen TUM trajectory: {' '.join(COLUMNS)}",
            f"# frame: {frame} (world {origin['world']}; body {origin['body_axes']})",
            f"# {origin['datum']}, origin at the first sample",
            f"# source: {source or ''}"]
    head += [f"# {k}: {origin[k]!r}" for k in ("origin_lat_rad", "origin_lon_rad",
                                                "origin_depth_m", "origin_lat_deg",
                                                "origin_lon_deg", "origin_height_m")]
    epoch = epoch_ns(traj)
    stamps = stamp_info(traj, epoch)
    head.append(f"# time: {stamps['time']}")
    if epoch is not None:
        head.append(f"# start_utc: {stamps['start_utc']}")
    head.append(f"# stamp_offset_ns: {stamps['stamp_offset_ns']}")
    times = times_text(traj, nav.t, epoch)
    data = clean(np.column_stack([p, q[:, 1:4], q[:, 0]]))
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(head) + "\n")
        f.write("\n".join(f"{ts} " + " ".join(map(repr, r))
                          for ts, r in zip(times, data.tolist(), strict=True)) + "\n")
    notes = ["TUM holds poses only: no velocity, no IMU"]
    return {"files": [Path(path).name], "counts": {"poses": len(data)}, "origin": origin,
            "notes": notes}


def read_header(path: Path) -> dict[str, Any]:
    out: dict[str, Any] = {}
    with open(path, encoding="ascii") as f:
        for line in f:
            if not line.startswith("#"):
                break
            body = line[1:].strip()
            if body.startswith("frame:"):
                out["axes"] = body.split()[1]
            elif ":" in body and body.split(":", 1)[0].startswith("origin_"):
                k, v = body.split(":", 1)
                out[k.strip()] = float(v)
            elif body.startswith("stamp_offset_ns:"):
                out["stamp_offset_ns"] = int(body.split(":", 1)[1])
    return out


def _stamps_back(path: Path, offset_ns: int) -> np.ndarray:
    from decimal import Decimal

    with open(path, encoding="ascii") as f:
        stamps = [Decimal(line.split(None, 1)[0]) for line in f if line.strip()
                  and not line.startswith("#")]
    return np.array([float(s - Decimal(offset_ns) / NS) for s in stamps])


def read(path: Path) -> Trajectory:
    """Read a TUM export back: time, position and attitude in uuvgen's frames (velocity is
    not in the format; it is returned as zeros)."""
    h = read_header(path)
    if "origin_lat_rad" not in h or "axes" not in h:
        raise InputError(f"{path}: not a uuvgen TUM export (no origin in the header)")
    lf = frames.local_frame_from(h)
    d = np.loadtxt(path, comments="#", ndmin=2)
    lat, lon, depth = lf.geodetic(d[:, 1:4])
    q = np.column_stack([d[:, 7], d[:, 4:7]])
    att = lf.attitude(lat, lon, frames.dcm_from_quat(q))
    t = d[:, 0]
    offset = h.get("stamp_offset_ns", 0)
    if offset:  # UTC stamps: back to the artefact's axis (the stamp's text, exactly)
        t = _stamps_back(path, offset)
    nav = Nav(t=t, lat=lat, lon=lon, depth=depth, att=att, vel_n=np.zeros((len(d), 3)))
    return Trajectory(nav=nav, attrs={"export_format": "tum"})
