"""The ``/guidance`` group of a trajectory artefact (a route mission; optional).

One row per autopilot tick: ``t`` (s, the artefact's time axis), ``waypoint`` (index of the
target waypoint in the expanded plan, the root attribute ``guidance_plan``),
``cross_track`` and ``along_track`` (m, on the active leg; cross-track positive to
starboard of the path), ``heading_target`` (rad) and ``depth_target`` (m). Group
attributes: ``closest_approach_m`` and ``reached`` per waypoint.
"""

from __future__ import annotations

from typing import Any

import numpy as np

GROUP = "guidance"


def write_guidance(f: Any, flight, t0: float = 0.0) -> None:
    """Write the flight's record under /guidance of the open h5py file ``f``."""
    from uuvgen.guidance.record import DATASETS
    from uuvgen.io.artefact import write_dataset

    g = f.create_group(GROUP)
    rec = flight.record
    for name, (field, units) in DATASETS.items():
        data = np.asarray(getattr(rec, field))
        if name == "t":
            data = data + t0
        write_dataset(g, name, data, units)
    g.attrs["closest_approach_m"] = np.asarray(rec.closest, float)
    g.attrs["reached"] = np.asarray(rec.reached, np.uint8)


def read_guidance(path) -> dict[str, np.ndarray]:
    """{dataset: array} of /guidance (empty without one), plus the two attributes."""
    from uuvgen.io.artefact import open_artefact

    with open_artefact(path, "trajectory") as f:
        if GROUP not in f:
            return {}
        g = f[GROUP]
        out = {k: g[k][()] for k in g}
        out["closest_approach_m"] = np.asarray(g.attrs["closest_approach_m"])
        out["reached"] = np.asarray(g.attrs["reached"]).astype(bool)
        return out
