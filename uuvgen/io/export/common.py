"""What every exporter shares: the export marker, the run's provenance, its IMU spec.

The format modules (``csv``, ``euroc``, ``psins``, ``rosbag``, ``tum``) import these at
top level; the package ``__init__`` (the dispatcher, which loads the format modules)
imports this module too, so no module imports its parent package lazily.
"""

from __future__ import annotations

import json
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
