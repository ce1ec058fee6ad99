"""Exports of a ``trajectory`` artefact into the formats navigation researchers already use.

One module per format, each a ``write(traj, path, *, frame, source, progress) -> dict`` /
``read(path) -> Trajectory`` pair that owns its format's quirks (frames, column order, time
unit) and states its layout literally in its docstring:

================ ========= ============================================================= =======
format           layout    what                                                          frames
================ ========= ============================================================= =======
``csv``          directory ``truth.csv``, ``imu.csv``, ``commands.csv``; units in the     ned
                           headers (``roll (deg)``), degrees, seconds; uuvgen's NED/FRD
``psins``        file      ``.mat`` with ``avp`` (N x 10) and ``imu`` (M x 7) in PSINS's   enu
                           ENU / right-forward-up / 3-1-2 conventions
``euroc``        directory ``mav0/imu0/data.csv`` (ns), ``mav0/state_groundtruth_          enu
                           estimate0/data.csv``: local tangent-plane ENU, FLU body
``tum``          file      ``timestamp tx ty tz qx qy qz qw``, local ENU (FLU body) or   enu, ned
                           NED (FRD body), for evo
``rosbag``       directory a ROS 2 bag: ``sensor_msgs/Imu`` and ``nav_msgs/Odometry``,     enu, ned
                           REP-103/105/145 (``map``/``base_link``, or ``_ned``/``_frd``)
``gnss-ins-sim`` directory gnss-ins-sim's logged data: ``time.csv``, ``ref_pos.csv``, ...,   ned
                           ``gyro-0.csv``, ``accel-0.csv``, ``ini.txt`` (NED, FRD, deg)
================ ========= ============================================================= =======

:func:`export` windows the trajectory (``t_from``/``t_to``, :meth:`uuvgen.data.Trajectory.window`),
checks the output, and writes
atomically: a temporary file or directory beside the target, renamed when complete. A
directory is only replaced (``force``) when it is a previous export (it holds the
``uuvgen-export.json`` marker, or is a ROS 2 bag). What the format modules share (the
marker, provenance, the IMU spec) is in ``common``, which they import at top level.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.data import Trajectory
from uuvgen.errors import InputError, ParameterError, UsageError
from uuvgen.io.export.common import MARKER, imu_spec, provenance, write_marker

__all__ = ["FORMATS", "MARKER", "ExportFormat", "ExportResult", "check_export_path", "export",
           "get_format", "imu_spec", "provenance", "read", "resolve_frame", "window",
           "write_marker"]



@dataclass(frozen=True)
class ExportFormat:
    """A registered export format."""

    name: str
    module: str
    layout: str                 # "file" or "directory"
    frames: tuple[str, ...]     # accepted --frame values, the default first
    suffix: str | None          # conventional file suffix (informational)
    extra: str | None           # the pip extra it needs, if any
    summary: str

    def load(self):
        return importlib.import_module(self.module)


FORMATS: dict[str, ExportFormat] = {
    f.name: f for f in (
        ExportFormat("csv", "uuvgen.io.export.csv", "directory", ("ned",), None, None,
                     "CSV per stream (truth, imu, commands), units in headers, degrees"),
        ExportFormat("psins", "uuvgen.io.export.psins", "file", ("enu",), ".mat", None,
                     "PSINS .mat: avp (N x 10) and imu (M x 7), ENU / RFU / 3-1-2"),
        ExportFormat("euroc", "uuvgen.io.export.euroc", "directory", ("enu",), None, None,
                     "EuRoC/ASL: mav0/imu0 and state_groundtruth_estimate0, local ENU"),
        ExportFormat("tum", "uuvgen.io.export.tum", "file", ("enu", "ned"), ".txt", None,
                     "TUM trajectory (timestamp tx ty tz qx qy qz qw), local ENU or NED"),
        ExportFormat("rosbag", "uuvgen.io.export.rosbag", "directory", ("enu", "ned"), None,
                     "ros", "ROS 2 bag: sensor_msgs/Imu + nav_msgs/Odometry (rosbags)"),
        ExportFormat("gnss-ins-sim", "uuvgen.io.export.gnss_ins_sim", "directory", ("ned",),
                     None, None, "gnss-ins-sim logged data: one CSV per quantity, NED/FRD"),
    )
}


@dataclass
class ExportResult:
    """What an export wrote: the output, its files, the frame, counts and notes."""

    format: str
    output: Path
    files: list[str]
    frame: str
    window_s: tuple[float, float]
    counts: dict[str, int] = field(default_factory=dict)
    origin: dict[str, Any] | None = None
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"format": self.format, "output": str(self.output), "files": self.files,
                "frame": self.frame, "window_s": list(self.window_s), "counts": self.counts,
                "origin": self.origin, "notes": self.notes}


def get_format(name: str) -> ExportFormat:
    try:
        return FORMATS[name]
    except KeyError:
        raise ParameterError("format", f"unknown format {name!r}; expected one of "
                             f"{', '.join(FORMATS)}") from None


# --------------------------------------------------------------------------------------
# Windowing
# --------------------------------------------------------------------------------------
def window(traj: Trajectory, t_from: float | None = None, t_to: float | None = None) -> Trajectory:
    """The part of ``traj`` inside [t_from, t_to] (s, on the artefact's time axis):
    :meth:`uuvgen.data.Trajectory.window`, with the window recorded in
    ``attrs["export_window_s"]``; ``traj`` itself when both are None."""
    part = traj.window(t_from, t_to)
    _check_pose_finite(part)
    if part is not traj:
        part.attrs = {**part.attrs, "export_t_origin_s": float(traj.nav.t[0]),
                      "export_window_s": [float(part.nav.t[0]), float(part.nav.t[-1])]}
    return part


def _check_pose_finite(traj: Trajectory) -> None:
    """Every format writes a pose per sample: position and attitude must be finite in the
    window (an imported log may carry NaN where it logged nothing)."""
    nav = traj.nav
    for name, arr in (("lat", nav.lat), ("lon", nav.lon), ("depth", nav.depth),
                      ("att", nav.att)):
        bad = ~np.isfinite(np.asarray(arr, float))
        if bad.ndim > 1:
            bad = bad.any(axis=1)
        if bad.any():
            k = int(np.argmax(bad))
            raise InputError(f"/nav/{name} is not finite at t = {float(nav.t[k]):g} s "
                             f"({int(bad.sum())} of {len(bad)} samples in the window); "
                             "export a window without them")


def resolve_frame(spec: ExportFormat, frame: str | None) -> str:
    """The world frame to write ``spec`` in: ``frame`` (case-insensitive) when the format
    accepts it, the format's default when None."""
    if frame is None:
        return spec.frames[0]
    f = frame.lower()
    if f not in spec.frames:
        raise ParameterError("frame", f"format {spec.name} is written in "
                             f"{' or '.join(spec.frames)} frames (got frame {frame!r})")
    return f


# --------------------------------------------------------------------------------------
# Atomic outputs
# --------------------------------------------------------------------------------------
def _is_previous_export(p: Path) -> bool:
    if (p / MARKER).is_file():
        return True
    meta = p / "metadata.yaml"
    if meta.is_file():
        with contextlib.suppress(OSError, UnicodeDecodeError):
            return "rosbag2_bagfile_information" in meta.read_text(encoding="utf-8")
    return False


def check_export_path(path: str | os.PathLike, layout: str, force: bool) -> Path:
    """Refuse a missing parent directory, an existing output without ``force``, and (even
    with ``force``) a symlink, device, FIFO, a directory that is not a previous export, or
    a file of the wrong kind (:func:`uuvgen.io.publish.check_target`)."""
    from uuvgen.io.publish import check_target

    p = Path(path)
    if layout == "file" and p.is_dir() and not p.is_symlink() and force:
        raise UsageError(f"{p}: is a directory; this format writes a file")
    try:
        return check_target(p, force, directory=layout == "directory",
                            replaceable=_is_previous_export)
    except UsageError as exc:
        if "did not write" in str(exc):
            raise UsageError(f"{p}: refusing to replace a directory that is not a previous "
                             f"uuvgen export (no {MARKER} and not a ROS 2 bag)") from None
        raise


def default_mode(directory: bool = False) -> int:
    """The permission bits a plain ``open``/``mkdir`` would give under the current umask
    (temporary files and directories are created private, 0600/0700)."""
    from uuvgen.io.publish import default_mode as mode

    return mode(directory)


def publish(path: Path) -> None:
    """Give an output the permissions of a normally created file or directory tree."""
    if path.is_dir():
        path.chmod(default_mode(True))
        for sub in path.rglob("*"):
            sub.chmod(default_mode(sub.is_dir()))
    elif path.exists():
        path.chmod(default_mode(False))


@contextlib.contextmanager
def atomic_dir(path: str | os.PathLike, force: bool | None = None) -> Iterator[Path]:
    """Yield a not-yet-existing path beside ``path`` to create a directory at; on success it
    is published as ``path`` (:func:`uuvgen.io.publish.published_directory`: never over an
    existing directory without ``force``; an old one is removed only after the new one is
    in place)."""
    from uuvgen.io.publish import published_directory

    with published_directory(path, force=force, replaceable=_is_previous_export) as new:
        yield new


# --------------------------------------------------------------------------------------
# The entry point
# --------------------------------------------------------------------------------------
def export(traj: Trajectory, fmt: str, path: str | os.PathLike, *, t_from: float | None = None,
           t_to: float | None = None, frame: str | None = None, force: bool = False,
           source: str | None = None, epoch: str | None = None,
           progress: Callable[[int, int], None] | None = None) -> ExportResult:
    """Export ``traj`` as ``fmt`` to ``path``; returns what was written.

    ``frame`` chooses the world frame where the format allows two (``enu`` or ``ned``);
    ``source`` names the artefact file in the export's metadata; ``progress(done, total)``
    is called by the slow writers (rosbag). ``epoch`` (ISO 8601 UTC, e.g.
    ``2026-12-15T08:30:00Z``) is the UTC time of the run's first sample, overriding the
    artefact's ``start_utc``: formats with absolute stamps (tum, euroc, rosbag) are stamped
    from it, the others record it (``common.stamp_info``).
    """
    from uuvgen.io.export.common import parse_utc

    spec = get_format(fmt)
    epoch_override = parse_utc(epoch, "epoch") if epoch is not None else None
    frame = resolve_frame(spec, frame)
    if len(traj.nav.t) < 2:
        raise InputError("the trajectory has fewer than two samples")
    module = spec.load()
    if hasattr(module, "require"):
        module.require()  # an optional dependency fails here, before anything is written
    p = check_export_path(path, spec.layout, force)
    part = window(traj, t_from, t_to)
    if epoch_override is not None:
        if part is traj:
            part = dataclasses.replace(traj, attrs=dict(traj.attrs))
        part.attrs["export_epoch_ns"] = epoch_override
    kw = {"frame": frame, "source": source, "progress": progress}
    if spec.layout == "file":
        from uuvgen.io.artefact import atomic_path

        with atomic_path(p, force=force) as tmp:
            info = module.write(part, tmp, **kw)
    else:
        with atomic_dir(p, force=force) as tmp:
            info = module.write(part, tmp, **kw)
    w = (float(part.nav.t[0]), float(part.nav.t[-1]))
    files = [p.name] if spec.layout == "file" else list(info.get("files", []))
    return ExportResult(format=fmt, output=p, files=files, frame=frame,
                        window_s=w, counts=dict(info.get("counts", {})),
                        origin=info.get("origin"), notes=list(info.get("notes", [])))


def read(fmt: str, path: str | os.PathLike) -> Trajectory:
    """Read an export back into uuvgen's frames and SI units (the round trip of the tests)."""
    return get_format(fmt).load().read(Path(path))
