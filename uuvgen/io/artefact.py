"""uuvgen HDF5 artefacts: one file per artefact, SI datasets each with a ``units`` attribute.

Root attributes: ``format = "uuvgen"``, ``format_version``, ``kind``, ``uuvgen_version``,
``created`` (ISO 8601 UTC), plus the inputs that made it (YAML texts, seed, command line).
Writes are atomic: a temporary file in the target directory, published under its name
when complete (:mod:`uuvgen.io.publish`: no clobbering without ``force``, all-or-none
transactions). Reads check the artefact contract (:mod:`uuvgen.io.contract`).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen import __version__
from uuvgen.data import (
    COMMAND_DATASETS,
    IMU_DATASETS,
    NAV_DATASETS,
    Commands,
    ImuData,
    Nav,
    Trajectory,
)
from uuvgen.errors import ArtefactError

FORMAT = "uuvgen"
FORMAT_VERSION = 1
KINDS = ("trajectory", "segments", "identification", "evaluation")
CHUNK_ROWS = 16384


def check_output_path(path: str | os.PathLike, force: bool) -> Path:
    """Refuse a missing directory, an existing output unless ``force``, and (even with
    ``force``) anything but a regular file: a symlink, directory, device, FIFO, socket."""
    from uuvgen.io.publish import check_target

    return check_target(path, force)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, force: bool | None = None) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; publish it onto ``path`` only on success.

    ``force`` lets an existing regular file be replaced; without it the output must not
    exist when published (no clobbering, even by a concurrent run). ``None``: the ``force``
    that :func:`check_output_path` checked ``path`` with. Inside
    :func:`uuvgen.io.publish.publishing` the file joins that all-or-none transaction. OS
    errors name ``path``, not the temporary (:class:`~uuvgen.errors.ResourceError`).
    """
    from uuvgen.io.publish import published_file

    with published_file(path, force=force) as tmp:
        yield tmp


def _attr_value(v: Any) -> Any:
    if v is None:
        return "none"
    if isinstance(v, bool | int | float | str | np.generic | np.ndarray):
        return v
    if isinstance(v, list | tuple) and all(isinstance(x, int | float) for x in v):
        return np.asarray(v)
    return str(v)


def write_dataset(group, name: str, data: np.ndarray, units: str,
                  columns: tuple[str, ...] | None = None, frame: str | None = None) -> None:
    data = np.asarray(data)
    ds = _new_dataset(group, name, data.shape, units, columns, frame, data=data)
    _flush(ds)


def _new_dataset(group, name: str, shape: tuple, units: str,
                 columns: tuple[str, ...] | None = None, frame: str | None = None, **create):
    """A dataset chunked along time (when long) and labelled with units, columns, frame."""
    chunks = (CHUNK_ROWS,) + tuple(shape[1:]) if len(shape) >= 1 and shape[0] > CHUNK_ROWS else None
    ds = group.create_dataset(name, shape=shape, chunks=chunks, **create)
    ds.attrs["units"] = units
    if columns is not None:
        ds.attrs["columns"] = ",".join(columns)
    if frame is not None:
        ds.attrs["frame"] = frame
    return ds


def _root_attrs(f, kind: str, attrs: dict[str, Any]) -> None:
    f.attrs["format"] = FORMAT
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["kind"] = kind
    f.attrs["uuvgen_version"] = __version__
    f.attrs["created"] = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    f.attrs.setdefault("command_line", " ".join(sys.argv))
    for k, v in attrs.items():
        f.attrs[k] = _attr_value(v)


def _flush(ds: Any) -> None:
    """Write a finished dataset's cached chunks now. Dropping the handle would otherwise
    write them in ``__dealloc__``, where h5py swallows a failure (a full disk): the error
    would be lost and HDF5 left in a broken state. ``flush`` raises it here instead."""
    ds.flush()


# Handles of files abandoned after a failed write, never released (see ``abandon``).
_GRAVEYARD: list[Any] = []


def poisoned() -> bool:
    """Whether a file was abandoned after a failed write in this process: its HDF5 handles
    must never be released, so the CLI ends with ``os._exit`` (no interpreter teardown)."""
    return bool(_GRAVEYARD)


def bury(*objs: Any) -> None:
    """Keep ``objs`` (h5py handles, or an exception whose traceback holds some) alive for
    the rest of the process, when a file was abandoned."""
    if _GRAVEYARD:
        _GRAVEYARD.extend(objs)


def abandon(f: Any, failed: bool = True) -> None:
    """Give up an h5py File whose contents are being thrown away, so that nothing of it
    touches the disk again and nothing crashes.

    Its descriptor is first pointed at /dev/null. After an interruption (``failed``
    False) the file is then closed normally. After a failed write (a full disk, an I/O
    error; ``failed``) HDF5 2.x is left with handles whose release crashes the process
    (a segfault or bus error, even after ``File.close()``): the file is kept alive
    instead, never released, as are the handles the caller :func:`bury`-s, and
    :func:`poisoned` tells the CLI to end without interpreter teardown."""
    with contextlib.suppress(Exception):
        if not f.id.valid:
            return
        fd = f.id.get_vfd_handle()
        if isinstance(fd, int) and fd > 2:
            nul = os.open(os.devnull, os.O_RDWR)
            try:
                os.dup2(nul, fd)
            finally:
                os.close(nul)
    if not failed:
        try:
            f.close()
            return
        except Exception:  # noqa: BLE001 - the close failed too: bury it
            pass
    _GRAVEYARD.append(f)


@contextlib.contextmanager
def create_artefact(path: str | os.PathLike, kind: str, attrs: dict[str, Any] | None = None,
                    force: bool = False):
    """Open a new artefact of ``kind`` for writing (atomic); yields the h5py File."""
    import h5py

    if kind not in KINDS:
        raise ValueError(f"unknown artefact kind {kind!r}")
    p = check_output_path(path, force)
    with atomic_path(p, force=force) as tmp:
        f = h5py.File(tmp, "w")
        try:
            _root_attrs(f, kind, attrs or {})
            yield f
            f.close()  # flushes: may fail on a full disk
        except BaseException as exc:
            # before any handle is dropped; an Exception may be a failed write (disk full)
            abandon(f, failed=isinstance(exc, Exception))
            raise


def _open_input(p: Path):
    """Open ``p`` with h5py for reading; refuse what is not a regular file (a FIFO would
    block for good, a device read without end)."""
    import stat as _stat

    import h5py

    try:
        st = os.stat(p)
    except FileNotFoundError:
        raise ArtefactError(f"{p}: no such file") from None
    except OSError as exc:
        from uuvgen.io.publish import os_reason

        raise ArtefactError(f"{p}: cannot read: {os_reason(exc)}") from None
    if _stat.S_ISDIR(st.st_mode):
        raise ArtefactError(f"{p}: is a directory, not an HDF5 file")
    if not _stat.S_ISREG(st.st_mode):
        from uuvgen.io.publish import _kind

        raise ArtefactError(f"{p}: is {_kind(st.st_mode)}, not an HDF5 file")
    try:
        return h5py.File(p, "r")
    except PermissionError:
        raise ArtefactError(f"{p}: cannot read: permission denied") from None
    except OSError:
        raise ArtefactError(f"{p}: not an HDF5 file") from None


def identity_problems(f: Any, p: Path) -> str | None:
    """Why ``f`` is not a uuvgen artefact this version reads (format, version, kind)."""
    from uuvgen.io.contract import _describe_value, is_integer

    fmt = f.attrs.get("format")
    if isinstance(fmt, bytes):
        fmt = fmt.decode(errors="replace")
    if fmt != FORMAT:
        return f"{p}: not a uuvgen artefact (root attribute format != 'uuvgen')"
    if "format_version" not in f.attrs:
        return f"{p}: not a uuvgen artefact (no root attribute format_version)"
    version = f.attrs["format_version"]
    if not is_integer(version):
        return (f"{p}: root attribute format_version is {_describe_value(version)}, expected "
                f"an integer (this uuvgen reads {FORMAT_VERSION})")
    if int(version) != FORMAT_VERSION:
        return (f"{p}: format_version {int(version)} is not supported (this uuvgen reads "
                f"{FORMAT_VERSION})")
    got = f.attrs.get("kind")
    if isinstance(got, bytes):
        got = got.decode(errors="replace")
    if not isinstance(got, str) or got not in KINDS:
        return f"{p}: unknown artefact kind {_decode_repr(got)}"
    return None


def _decode_repr(v: Any) -> str:
    text = repr(v.item() if isinstance(v, np.generic) else v)
    return text if len(text) <= 60 else text[:57] + "..."


@contextlib.contextmanager
def open_artefact(path: str | os.PathLike, kind: str | None = None, validate: bool = True):
    """Open an artefact for reading, checking format, version and (optionally) kind, and
    (``validate``) the contract of its kind: every dataset's dtype, shape and length
    (:mod:`uuvgen.io.contract`). Any breach is an :class:`ArtefactError` (exit 3)."""
    p = Path(path)
    f = _open_input(p)
    try:
        bad = identity_problems(f, p)
        if bad is not None:
            raise ArtefactError(bad)
        got = str(_decode(f.attrs["kind"]))
        if kind is not None and got != kind:
            raise ArtefactError(f"{p}: kind is {got!r}, expected a {kind!r} artefact")
        if validate:
            from uuvgen.io.contract import problems

            found = problems(f, got)
            if found:
                more = f" (and {len(found) - 1} more; `uuvgen info {p}` lists them)" \
                    if len(found) > 1 else ""
                raise ArtefactError(f"{p}: not a valid {got} artefact: {found[0]}{more}")
        yield f
    finally:
        f.close()


def _write_group(f, name: str, obj, spec) -> None:
    g = f.create_group(name)
    for ds_name, (units, columns, frame) in spec.items():
        value = getattr(obj, ds_name)
        if value is not None:
            write_dataset(g, ds_name, value, units, columns, frame)


def write_trajectory(path: str | os.PathLike, traj: Trajectory, force: bool = False,
                     extra: Callable[[Any], None] | None = None) -> Path:
    """Write ``traj`` as a ``trajectory`` artefact (the layout of the manual's artefacts.md), atomically.
    ``extra(f)``, when given, writes further groups into the open h5py file before it is
    published (``uuvgen batch``: a run's /aiding and /consistency)."""
    with create_artefact(path, "trajectory", traj.attrs, force=force) as f:
        _write_group(f, "nav", traj.nav, NAV_DATASETS)
        if traj.imu is not None:
            _write_group(f, "imu", traj.imu, IMU_DATASETS)
        if traj.commands is not None:
            _write_group(f, "commands", traj.commands, COMMAND_DATASETS)
        if extra is not None:
            extra(f)
    return Path(path)


def _read_group(f, name: str, cls, spec, path: Path):
    g = f[name]
    kwargs = {}
    for ds_name in spec:
        kwargs[ds_name] = g[ds_name][()] if ds_name in g else None
    try:
        return cls(**kwargs)
    except TypeError:
        raise ArtefactError(f"{path}: group /{name} lacks a required dataset") from None


def _decode(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def _check_time(t: np.ndarray, where: str, p: Path, strict: bool = True) -> None:
    """A time axis must be finite and increasing (strictly, for ``strict``)."""
    if t.dtype.kind != "f":
        return  # integers are finite; order is checked below
    if not np.isfinite(t).all():
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise ArtefactError(f"{p}: not a valid trajectory artefact: {where}[{k}] is {t[k]}")
    if len(t) > 1:
        step = np.diff(t)
        bad = step <= 0 if strict else step < 0
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            raise ArtefactError(f"{p}: not a valid trajectory artefact: {where} does not "
                                f"increase ({where}[{k + 1}] = {t[k + 1]!r} after {t[k]!r})")


def read_trajectory(path: str | os.PathLike) -> Trajectory:
    """Read a ``trajectory`` artefact into memory (checked against the contract; its time
    axes finite and increasing)."""
    p = Path(path)
    with open_artefact(p, "trajectory") as f:
        nav = _read_group(f, "nav", Nav, NAV_DATASETS, p)
        imu = _read_group(f, "imu", ImuData, IMU_DATASETS, p) if "imu" in f else None
        cmd = _read_group(f, "commands", Commands, COMMAND_DATASETS, p) if "commands" in f else None
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
    _check_time(np.asarray(nav.t), "/nav/t", p)
    if imu is not None:
        _check_time(np.asarray(imu.t), "/imu/t", p)
    if cmd is not None:
        _check_time(np.asarray(cmd.t), "/commands/t", p, strict=False)
    return Trajectory(nav=nav, imu=imu, commands=cmd, attrs=attrs)


class TrajectoryStream:
    """Write a ``trajectory`` artefact piece by piece (atomic, like ``write_trajectory``).

    ``generate_to_file`` streams the truth rows as synthesis makes them, then the positions,
    the IMU (rates written chunk-wise from the increments) and the commands. Datasets, units
    and chunking are those of ``write_trajectory``, so the files hold the same arrays.
    """

    def __init__(self, path: str | os.PathLike, n_nav: int, force: bool = False):
        self.path = Path(path)
        self.n = n_nav
        self.attrs: dict[str, Any] = {}
        self._cm = create_artefact(self.path, "trajectory", {}, force=force)

    def __enter__(self):
        self.f = self._cm.__enter__()
        self.nav = self.f.create_group("nav")
        self._ds = {}
        for name in ("att", "vel_n", "rate_b", "vel_b"):
            units, columns, frame = NAV_DATASETS[name]
            self._ds[name] = _new_dataset(self.nav, name, (self.n, 3), units, columns, frame, dtype="f8")
        return self

    def __exit__(self, *exc):
        try:
            return self._cm.__exit__(*exc)  # closes (or abandons) the file first
        finally:  # then the handles go (or are buried with an abandoned file)
            bury(self._ds, self.nav, self.f)
            self._ds = {}
            self.nav = None
            self.f = None

    def write_truth_rows(self, first: int, att, vel_n, rate_b, vel_b) -> None:
        """Truth rows from ``first``; ``vel_b`` the body velocity (n, 3) through the water."""
        rows = slice(first, first + len(vel_b))
        self._ds["att"][rows] = att
        self._ds["vel_n"][rows] = vel_n
        self._ds["rate_b"][rows] = rate_b
        self._ds["vel_b"][rows] = vel_b

    def write_positions(self, t, lat, lon, depth) -> None:
        for name, value in (("t", t), ("lat", lat), ("lon", lon), ("depth", depth)):
            units, columns, frame = NAV_DATASETS[name]
            write_dataset(self.nav, name, value, units, columns, frame)

    def write_imu(self, t, dt: float, dtheta, dv, dtheta_true, dv_true) -> None:
        g = self.f.create_group("imu")
        units = IMU_DATASETS
        write_dataset(g, "t", t, *units["t"])
        for name, inc in (("dtheta", dtheta), ("dv", dv), ("dtheta_true", dtheta_true),
                          ("dv_true", dv_true)):
            write_dataset(g, name, inc, *units[name])
        m = len(t)
        for name, inc in (("gyro", dtheta), ("accel", dv), ("gyro_true", dtheta_true),
                          ("accel_true", dv_true)):
            ds = _new_dataset(g, name, (m, 3), *units[name], dtype="f8")
            for i in range(0, m, CHUNK_ROWS * 8):
                ds[i:i + CHUNK_ROWS * 8] = inc[i:i + CHUNK_ROWS * 8] / dt
            _flush(ds)

    def write_current(self, current_n) -> None:
        """The ocean current at every truth sample (only written when the mission gives one)."""
        write_dataset(self.nav, "current_n", current_n, *NAV_DATASETS["current_n"])

    def write_commands(self, commands: Commands) -> None:
        _write_group(self.f, "commands", commands, COMMAND_DATASETS)

    def set_attrs(self, attrs: dict[str, Any]) -> None:
        self.attrs = dict(attrs)
        for k, v in attrs.items():
            self.f.attrs[k] = _attr_value(v)

