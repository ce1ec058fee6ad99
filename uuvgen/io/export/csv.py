"""CSV export: one file per stream, units in the headers, degrees for angles, seconds.

Layout of the output directory (uuvgen's own frames: NED navigation, FRD body)::

    truth.csv     time (s),lat (deg),lon (deg),depth (m),roll (deg),pitch (deg),heading (deg),
                  vel_north (m/s),vel_east (m/s),vel_down (m/s)
                  [,u (m/s),v (m/s),w (m/s)] [,p (deg/s),q (deg/s),r (deg/s)]
    imu.csv       time (s),gyro_x (deg/s),gyro_y (deg/s),gyro_z (deg/s),
                  accel_x (m/s^2),accel_y (m/s^2),accel_z (m/s^2),
                  gyro_true_x (deg/s),...,accel_true_z (m/s^2)
    commands.csv  time (s),speed (m/s),rudder (deg),stern (deg),yaw_rate (deg/s),pitch (deg)
    uuvgen-export.json   provenance, frames, window

One header row, ``name (unit)`` per column (pandas-friendly; gnss-ins-sim reads its own
one-file-per-quantity layout, ``--format gnss-ins-sim``), comma separated, no comment lines.
Times are the artefact's seconds, printed from the integer sample index with the decimals
the rate needs (``0.35`` at 100 Hz; the marker's ``time`` records a UTC start when the run
has one); SI values are the shortest decimal that reads back to the same float64 (Python's
``repr``), degrees are rounded to 15 significant digits (the radian-to-degree conversion's
noise: ``-30.0``, not ``-29.999999999999996``); never ``-0.0``.
The IMU rows are the rates over each interval (t - dt, t] (measured = with the IMU
errors, true = without); the increments are rate x dt exactly.
Body axes x forward, y starboard, z down: at rest the accelerometer reads -g on z (specific
force +g up). Heading is clockwise from north in [0, 360) deg. Bracketed columns appear
when the artefact has them (an imported trial may lack body velocity or rates).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.data import Commands, ImuData, Nav, Trajectory
from uuvgen.errors import InputError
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
from uuvgen.units import DEG

TRUTH_FILE, IMU_FILE, COMMANDS_FILE = "truth.csv", "imu.csv", "commands.csv"

# (column name, unit) per field; unit "deg"/"deg/s" columns are radians inside.
TRUTH_COLUMNS = {
    "t": [("time", "s")],
    "lat": [("lat", "deg")],
    "lon": [("lon", "deg")],
    "depth": [("depth", "m")],
    "att": [("roll", "deg"), ("pitch", "deg"), ("heading", "deg")],
    "vel_n": [("vel_north", "m/s"), ("vel_east", "m/s"), ("vel_down", "m/s")],
    "vel_b": [("u", "m/s"), ("v", "m/s"), ("w", "m/s")],
    "rate_b": [("p", "deg/s"), ("q", "deg/s"), ("r", "deg/s")],
}
IMU_COLUMNS = {
    "t": [("time", "s")],
    "gyro": [("gyro_x", "deg/s"), ("gyro_y", "deg/s"), ("gyro_z", "deg/s")],
    "accel": [("accel_x", "m/s^2"), ("accel_y", "m/s^2"), ("accel_z", "m/s^2")],
    "gyro_true": [("gyro_true_x", "deg/s"), ("gyro_true_y", "deg/s"), ("gyro_true_z", "deg/s")],
    "accel_true": [("accel_true_x", "m/s^2"), ("accel_true_y", "m/s^2"),
                   ("accel_true_z", "m/s^2")],
}
COMMAND_COLUMNS = {
    "t": [("time", "s")],
    "speed": [("speed", "m/s")],
    "rudder": [("rudder", "deg")],
    "stern": [("stern", "deg")],
    "yaw_rate": [("yaw_rate", "deg/s")],
    "pitch": [("pitch", "deg")],
}
_TO_SI = {"s": 1.0, "m": 1.0, "m/s": 1.0, "m/s^2": 1.0, "deg": DEG,
          "deg/s": DEG, "rad": 1.0, "rad/s": 1.0}
_HEADER = re.compile(r"^\s*([^()]+?)\s*\(([^()]*)\)\s*$")


def _out_units(unit: str, x: np.ndarray) -> np.ndarray:
    return clean15(np.degrees(x)) if unit.startswith("deg") else clean(x)


def _table(obj, spec) -> tuple[list[str], np.ndarray]:
    headers, cols = [], []
    for name, columns in spec.items():
        value = getattr(obj, name)
        if value is None:
            continue
        value = np.asarray(value, float).reshape(len(value), -1)
        for j, (col, unit) in enumerate(columns):
            headers.append(f"{col} ({unit})")
            cols.append(_out_units(unit, value[:, j]))
    return headers, np.column_stack(cols)


def _write_table(path: Path, headers: list[str], data: np.ndarray, times: list[str],
                 block: int = 20000) -> None:
    """The header row, then per row the time's text and the other columns' shortest
    round-trip decimals (column 0 of ``data`` is the time, replaced by ``times``)."""
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write(",".join(headers) + "\n")
        for i in range(0, len(data), block):
            rows = data[i:i + block, 1:].tolist()
            f.write("\n".join(ts + "," + ",".join(map(repr, r))
                              for ts, r in zip(times[i:i + block], rows, strict=True)))
            f.write("\n")


def write(traj: Trajectory, path: Path, *, frame: str = "ned", source: str | None = None,
          progress=None) -> dict:
    """Write the CSV directory at ``path`` (created here)."""

    path.mkdir()
    files, counts = [], {}
    h, d = _table(traj.nav, TRUTH_COLUMNS)
    _write_table(path / TRUTH_FILE, h, d, times_text(traj, traj.nav.t))
    files.append(TRUTH_FILE)
    counts["truth"] = len(d)
    if traj.imu is not None:
        h, d = _table(traj.imu, IMU_COLUMNS)
        _write_table(path / IMU_FILE, h, d, times_text(traj, traj.imu.t))
        files.append(IMU_FILE)
        counts["imu"] = len(d)
    if traj.commands is not None:
        h, d = _table(traj.commands, COMMAND_COLUMNS)
        # (segment start times need not lie on the sample grid)
        _write_table(path / COMMANDS_FILE, h, d, list(map(repr, clean15(traj.commands.t).tolist())))
        files.append(COMMANDS_FILE)
        counts["commands"] = len(d)
    notes = [] if traj.imu is not None else ["the artefact has no /imu group: no imu.csv"]
    from uuvgen.io.export.aiding import write_csv as write_aiding  # aiding_<sensor>.csv

    more, n_aiding = write_aiding(source, path, (float(traj.nav.t[0]), float(traj.nav.t[-1])))
    files, counts = files + more, {**counts, **n_aiding}
    files.append(write_marker(path, {
        "format": "csv", "frames": {"navigation": "NED", "body": "FRD (x forward, y starboard, "
                                                                  "z down)"},
        "angles": "degrees; heading clockwise from north in [0, 360)",
        "imu_dt_s": traj.dt if traj.imu is not None else None,
        "window_s": [float(traj.nav.t[0]), float(traj.nav.t[-1])],
        "time": stamp_info(traj, epoch_ns(traj)),
        "provenance": provenance(traj, source)}))
    return {"files": files, "counts": counts, "notes": notes}


def read_table(path: Path) -> dict[str, np.ndarray]:
    """A CSV with ``name (unit)`` headers -> {name: SI column} (deg -> rad)."""
    with open(path, encoding="ascii") as f:
        header = f.readline().rstrip("\n").split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    out = {}
    for j, h in enumerate(header):
        m = _HEADER.match(h)
        if not m or m.group(2) not in _TO_SI:
            raise InputError(f"{path}: column {j + 1}: expected 'name (unit)', got {h!r}")
        name, unit = m.group(1), m.group(2)
        col = data[:, j]
        out[name] = np.radians(col) if unit.startswith("deg") else col * _TO_SI[unit]
    return out


def _fields(table: dict[str, np.ndarray], spec) -> dict[str, Any]:
    """Field -> array (N or N x 3) of the columns in ``spec``, None when any is missing."""
    out: dict[str, Any] = {}
    for name, columns in spec.items():
        names = [c for c, _ in columns]
        if all(n in table for n in names):
            cols = [table[n] for n in names]
            out[name] = cols[0] if len(cols) == 1 else np.column_stack(cols)
        else:
            out[name] = None
    return out


def read(path: Path) -> Trajectory:
    """Read a CSV export back (uuvgen frames, SI); increments are rate x dt."""
    import json

    meta = json.loads((path / MARKER).read_text()) if (path / MARKER).is_file() else {}
    nav = Nav(**_fields(read_table(path / TRUTH_FILE), TRUTH_COLUMNS))
    nav.att[:, 2] = np.mod(nav.att[:, 2], 2 * np.pi)
    imu = None
    if (path / IMU_FILE).is_file():
        f = _fields(read_table(path / IMU_FILE), IMU_COLUMNS)
        dt = float(meta.get("imu_dt_s") or np.median(np.diff(f["t"])))
        imu = ImuData(t=f["t"], gyro=f["gyro"], accel=f["accel"], gyro_true=f["gyro_true"],
                      accel_true=f["accel_true"], dtheta=f["gyro"] * dt, dv=f["accel"] * dt,
                      dtheta_true=f["gyro_true"] * dt, dv_true=f["accel_true"] * dt)
    cmd = None
    if (path / COMMANDS_FILE).is_file():
        cmd = Commands(**_fields(read_table(path / COMMANDS_FILE), COMMAND_COLUMNS))
    return Trajectory(nav=nav, imu=imu, commands=cmd, attrs={"export_format": "csv", **meta})
