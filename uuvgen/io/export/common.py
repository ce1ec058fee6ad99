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
