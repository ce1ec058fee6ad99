"""What every exporter shares: the export marker, the run's provenance, its IMU spec.

The format modules (``csv``, ``euroc``, ``psins``, ``rosbag``, ``tum``) import these at
top level; the package ``__init__`` (the dispatcher, which loads the format modules)
imports this module too, so no module imports its parent package lazily.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvgen.data import Trajectory

if TYPE_CHECKING:
    from uuvgen.config.imu import ImuSpec

#: The file that marks a directory as a uuvgen export (a directory export may only replace
#: a previous export).
MARKER = "uuvgen-export.json"

_PROVENANCE_KEYS = ("kind", "uuvgen_version", "created", "mission_name", "model", "seed",
                    "rate_hz", "gravity_model", "gravity_constant", "earth_rate", "source_file")


def imu_spec(traj: Trajectory) -> ImuSpec | None:
    """The IMU error spec a generated trajectory was made with (its ``imu_yaml``), or None
    (an ideal IMU, an imported trial, unreadable text)."""
    text = traj.imu_yaml
    if text is None or text.startswith("none"):
        return None
    import yaml

    from uuvgen.config.imu import ImuSpec
    from uuvgen.config.loader import validate

    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    if not isinstance(data, dict):
        return None
    return validate(ImuSpec, data, "imu_yaml attribute")


def write_marker(directory: Path, info: dict[str, Any]) -> str:
    """Write the ``uuvgen-export.json`` marker (format, source, frames, origin, window)."""
    from uuvgen import __version__

    body = {"uuvgen_version": __version__, **info}
    (directory / MARKER).write_text(json.dumps(body, indent=2, default=_json_default) + "\n")
    return MARKER


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def provenance(traj: Trajectory, source: str | None) -> dict[str, Any]:
    """The artefact identity an export records (file, kind, versions, seed, mission)."""
    out: dict[str, Any] = {"source": source}
    for k in _PROVENANCE_KEYS:
        if k in traj.attrs:
            v = traj.attrs[k]
            out[k] = v.item() if isinstance(v, np.generic) else v
    return out


def imu_sample_index(traj: Trajectory) -> np.ndarray | None:
    """The index j of each IMU row in the whole generated run (row j integrates
    (t0 + j dt, t0 + (j + 1) dt]), from its time and the run's start ``t0`` (recorded by
    :func:`uuvgen.io.export.window` in ``export_t_origin_s``, else the first truth time);
    None without an IMU or a rate."""
    if traj.imu is None or len(traj.imu.t) == 0 or "dt" not in traj.attrs:
        return None
    t0 = float(traj.attrs.get("export_t_origin_s", traj.nav.t[0]))
    dt = traj.dt
    return np.rint((np.asarray(traj.imu.t, float) - t0) / dt).astype(np.int64) - 1


def true_biases(traj: Trajectory) -> tuple[np.ndarray, np.ndarray] | None:
    """The bias each IMU row was generated with, per sensor, in uuvgen's FRD body axes:
    (gyro rad/s, accel m/s^2), each (M, 3) for the (windowed) IMU rows of ``traj``.

    The bias is b + b_on + b_GM[j] + b_RW[j] of :mod:`uuvgen.nav.errors` (constant, turn-on,
    Gauss-Markov and random-walk terms; the white noise and the scale-factor and
    misalignment errors are not biases). The artefact stores the spec and the seed, not the
    bias path, so it is drawn again here from the same random streams (the seed's
    per-sensor, per-term generators, in the generator's order); the export tests check that
    it is exactly what separates the measured from the true increments. None when the
    artefact has no IMU spec (an imported trial) or no seed."""
    spec = imu_spec(traj)
    index = imu_sample_index(traj)
    if spec is None or index is None or "seed" not in traj.attrs:
        return None
    seed = int(traj.attrs["seed"])
    dt = traj.dt
    n = int(index.max()) + 1 if len(index) else 0
    out = []
    for k, sensor in enumerate((spec.gyro, spec.accel)):
        out.append(_bias_path(sensor, seed, k, dt, max(n, 0))[np.clip(index, 0, None)])
    return out[0], out[1]


def _bias_path(sensor, seed: int, sensor_index: int, dt: float, n: int) -> np.ndarray:
    """(n, 3) bias of one sensor over IMU rows 0..n-1: the random terms of
    ``uuvgen.nav.errors._corrupt`` replayed from their generators."""
    from uuvgen.nav import errors

    bias = np.tile(np.asarray(sensor.bias, float), (n, 1))
    if sensor.is_ideal or n == 0:  # (an ideal sensor's bias is zero)
        return bias
    rngs = errors._generators(seed, sensor_index)
    repeat = np.asarray(sensor.bias_repeatability, float)
    if np.any(repeat > 0):
        bias += repeat * rngs["turn_on"].standard_normal(3)
    b_instab = np.asarray(sensor.bias_instability, float)
    if np.any(b_instab > 0):
        from scipy.signal import lfilter

        sigma = np.asarray(errors.gauss_markov_sigma(b_instab), float)
        tc = np.asarray(sensor.correlation_time, float)
        a = np.exp(-dt / tc)
        drive = sigma * np.sqrt(-np.expm1(-2.0 * dt / tc))
        zi = a * sigma * rngs["gauss_markov"].standard_normal(3)
        w = rngs["gauss_markov"].standard_normal((n, 3))
        for j in range(3):
            if b_instab[j] > 0:
                bias[:, j] += lfilter([drive[j]], [1.0, -a[j]], w[:, j], zi=zi[j:j + 1])[0]
    k_rw = np.asarray(sensor.bias_random_walk, float) * np.sqrt(dt)
    if np.any(k_rw > 0):
        bias += np.cumsum(rngs["random_walk"].standard_normal((n, 3)) * k_rw, axis=0)
    return bias


def random_walk_density(sensor) -> tuple[float, str]:
    """The bias random-walk density (Kalibr's ``*_random_walk``; rad/s^2/sqrt(Hz) or
    m/s^3/sqrt(Hz)) equivalent to a sensor's bias terms, largest axis, and how it was made.

    A first-order Gauss-Markov bias of std sigma and correlation time Tc is driven by white
    noise of density q = sigma sqrt(2 / Tc) (db/dt = -b / Tc + q w): over times short
    against Tc it wanders as a random walk of that density, which is what a filter with a
    random-walk bias state needs. sigma = B / 0.61736 from the bias instability B
    (``uuvgen.nav.errors.gauss_markov_sigma``). A true random walk K adds in quadrature:
    sqrt(K^2 + 2 sigma^2 / Tc). Constant and turn-on biases do not wander (zero)."""
    from uuvgen.nav.errors import gauss_markov_sigma

    k = np.asarray(sensor.bias_random_walk, float)
    b = np.asarray(sensor.bias_instability, float)
    q2 = np.zeros(3)
    if np.any(b > 0):
        sigma = np.asarray(gauss_markov_sigma(b), float)
        q2 = 2.0 * sigma ** 2 / np.asarray(sensor.correlation_time, float)
    total = np.sqrt(k ** 2 + q2)
    parts = []
    if np.any(k > 0):
        parts.append("random walk K")
    if np.any(b > 0):
        parts.append("Gauss-Markov sigma sqrt(2/Tc), sigma = B / 0.61736")
    how = " + ".join(parts) if parts else "no wandering bias"
    return float(total.max()), how


# --------------------------------------------------------------------------------------
# Time stamps
# --------------------------------------------------------------------------------------
NS = 1_000_000_000

#: The epoch of ROS bags whose run has no UTC start (``start.utc``, ``--epoch``): ROS reads a
#: stamp of exactly 0 as "time zero / latest", so a bag never starts at 1970-01-01.
ROS_DEFAULT_EPOCH = "2000-01-01T00:00:00Z"


def parse_utc(text: str, what: str = "epoch") -> int:
    """An ISO 8601 UTC time (``2026-12-15T08:30:00Z``, or with an offset, ``+01:00``) ->
    integer nanoseconds since 1970-01-01T00:00:00Z. A time without a zone is refused (it
    could be any local time)."""
    import datetime as _dt

    from uuvgen.errors import ParameterError

    s = str(text).strip()
    try:
        d = _dt.datetime.fromisoformat(s)
    except ValueError:
        raise ParameterError(what, f"expected an ISO 8601 UTC time such as "
                             f"2026-12-15T08:30:00Z (got {s!r})") from None
    if d.tzinfo is None:
        raise ParameterError(what, f"{s!r} has no time zone; add Z for UTC "
                             f"(e.g. {s}Z)")
    delta = d - _dt.datetime(1970, 1, 1, tzinfo=_dt.UTC)
    return (delta.days * 86_400 + delta.seconds) * NS + delta.microseconds * 1000


def format_utc(ns: int) -> str:
    """Integer nanoseconds since 1970 -> ISO 8601 UTC (``...Z``, fraction as needed)."""
    import datetime as _dt

    sec, frac = divmod(int(ns), NS)
    d = _dt.datetime(1970, 1, 1, tzinfo=_dt.UTC) + _dt.timedelta(seconds=sec)
    text = d.strftime("%Y-%m-%dT%H:%M:%S")
    if frac:
        text += "." + f"{frac:09d}".rstrip("0")
    return text + "Z"


def time_origin(traj: Trajectory) -> float:
    """The run's first truth time, s (its ``start.time``), also for a windowed export."""
    return float(traj.attrs.get("export_t_origin_s", traj.nav.t[0]))


def epoch_ns(traj: Trajectory) -> int | None:
    """The UTC time of the run's first sample in ns since 1970: the export's ``epoch``
    (``export_epoch_ns``, set by :func:`uuvgen.io.export.export`) when given, else the
    artefact's ``start_utc`` (the mission's ``start.utc``), else None."""
    if traj.attrs.get("export_epoch_ns") is not None:
        return int(traj.attrs["export_epoch_ns"])
    text = traj.attrs.get("start_utc")
    if text is None or str(text) == "":
        return None
    return parse_utc(str(text), "start_utc attribute")


def _rate(traj: Trajectory) -> float | None:
    if "rate_hz" in traj.attrs:
        return float(traj.attrs["rate_hz"])
    if "dt" in traj.attrs:
        return 1.0 / float(traj.attrs["dt"])
    return None


def _grid(traj: Trajectory, t: np.ndarray) -> tuple[np.ndarray, float] | None:
    """(sample index k from the run's first sample, rate) when every time in ``t`` is
    t0 + k / rate to rounding; None when the times are not on the run's rate grid (an
    imported log)."""
    rate = _rate(traj)
    if rate is None or not (np.isfinite(rate) and rate > 0) or len(t) == 0:
        return None
    t0 = time_origin(traj)
    k = np.rint((t - t0) * rate)
    scale = max(1.0, float(np.abs(t).max()))
    if np.abs(t - (t0 + k / rate)).max() > 1e-9 * scale:
        return None
    return k.astype(np.int64), rate


def stamps_ns(traj: Trajectory, t: np.ndarray, epoch: int | None = None) -> np.ndarray:
    """Integer nanosecond stamps of the times ``t`` (s, on the artefact's axis): from the
    integer sample index where the times are on the run's grid (t0 + k / rate, so no float
    noise), else from the times. With ``epoch`` (ns since 1970, the UTC of the run's first
    sample, see :func:`epoch_ns`) the stamps are UTC: epoch + (t - t0); without it they are
    the artefact's seconds in ns."""
    t = np.asarray(t, float)
    t0 = time_origin(traj)
    base = int(epoch) if epoch is not None else _seconds_ns(t0)
    grid = _grid(traj, t)
    if grid is not None:
        k, rate = grid
        step = NS / rate
        if abs(step - round(step)) < 1e-6:
            off = k * int(round(step))
        else:
            off = np.rint(k * step).astype(np.int64)
        return base + off
    return base + np.rint((t - t0) * NS).astype(np.int64)


def _seconds_ns(t: float) -> int:
    sec = math.floor(t)
    return int(sec) * NS + int(round((t - sec) * NS))


def stamp_info(traj: Trajectory, epoch: int | None) -> dict[str, Any]:
    """What an export records about its time stamps: stamp = t + offset (ns), and the UTC
    of the run's first sample when there is one."""
    t0 = time_origin(traj)
    if epoch is None:
        return {"time": "s on the artefact's time axis", "stamp_offset_ns": 0}
    return {"time": "UTC, ns since 1970-01-01T00:00:00Z", "start_utc": format_utc(epoch),
            "stamp_offset_ns": int(epoch) - _seconds_ns(t0)}


def time_digits(traj: Trajectory) -> int:
    """Decimals a time in s needs at the run's rate (2 at 100 Hz, 3 at 200 Hz, 9 when the
    period is no whole number of nanoseconds' decimal fraction)."""
    rate = _rate(traj)
    if rate is None:
        return 9
    for d in range(10):
        period = 10 ** d / rate
        if abs(period - round(period)) < 1e-9 * max(1.0, period):
            return d
    return 9


def seconds_text(ns: np.ndarray, digits: int) -> list[str]:
    """Integer nanoseconds -> decimal seconds with ``digits`` decimals, exactly (no float
    rounding, no ``-0``)."""
    out = []
    for n in np.asarray(ns, np.int64).tolist():
        sign = "-" if n < 0 else ""
        sec, frac = divmod(abs(n), NS)
        text = f"{sign}{sec}"
        if digits > 0:
            text += "." + f"{frac:09d}"[:digits]
        out.append(text)
    return out


def times_text(traj: Trajectory, t: np.ndarray, epoch: int | None = None) -> list[str]:
    """The times ``t`` as text for a text export: on the rate grid, from the sample index
    with the digits the rate needs (``0.35``, never ``0.35000000000000003``); else the
    shortest text that reads back to the float (``-0.0`` as ``0.0``). With ``epoch``, UTC
    seconds since 1970 (see :func:`stamps_ns`)."""
    t = np.asarray(t, float)
    if _grid(traj, t) is not None or epoch is not None:
        digits = time_digits(traj) if _grid(traj, t) is not None else 9
        return seconds_text(stamps_ns(traj, t, epoch), digits)
    return [repr(v + 0.0) for v in t.tolist()]


def clean(values: np.ndarray) -> np.ndarray:
    """``values`` without negative zeros (``-0.0 + 0.0`` is ``0.0``)."""
    return np.asarray(values, float) + 0.0


def clean15(values: np.ndarray) -> np.ndarray:
    """Values computed from stored ones (degrees converted from radians, segment start times
    summed from durations), rounded to 15 significant digits: the float noise of the
    computation goes (``-29.999999999999996`` -> ``-30.0``), a double's precision of
    the angle stays (1e-15 relative); no negative zeros."""
    x = np.asarray(values, float)
    return np.array([float(f"{v:.15g}") for v in x.ravel().tolist()]).reshape(x.shape) + 0.0
