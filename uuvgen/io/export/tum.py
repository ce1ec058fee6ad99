"""TUM RGB-D trajectory export (what evo's ``evo_traj tum`` / ``evo_ape tum`` read).

One line per truth sample, space separated::

    timestamp tx ty tz qx qy qz qw

``timestamp`` in s (the artefact's time axis), ``t`` the position (m) in a local metric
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
    data = np.column_stack([nav.t, p, q[:, 1:4], q[:, 0]])
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(head) + "\n")
        f.write("\n".join(" ".join(map(repr, r)) for r in data.tolist()) + "\n")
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
    return out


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
    nav = Nav(t=d[:, 0], lat=lat, lon=lon, depth=depth, att=att, vel_n=np.zeros((len(d), 3)))
    return Trajectory(nav=nav, attrs={"export_format": "tum"})
