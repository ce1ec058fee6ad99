"""The ``/aiding/<sensor>/`` groups of a trajectory artefact: write, read, contract.

Each group holds ``t`` (the time stamps, s) and datasets of one row per sample: the measured
values, their ``*_true`` twins and the flags (uint8), each with a ``units`` attribute
(``columns`` and ``frame`` where it has them). Group attributes: ``kind`` (dvl, pressure,
gnss, usbl, magnetometer), ``rate_hz``, ``offset_s``, ``latency_s``, ``lever_arm_m`` and the
sensor's own. The suite's YAML text is the root attribute ``sensors_yaml``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

GROUP = "aiding"


def write_aiding(f: Any, records: dict) -> None:
    """Write ``records`` ({name: SensorRecord}) under /aiding of the open h5py file ``f``."""
    from uuvgen.io.artefact import _attr_value, write_dataset

    if not records:
        return
    root = f.create_group(GROUP)
    for name, rec in records.items():
        g = root.create_group(name)
        for k, v in rec.attrs.items():
            g.attrs[k] = _attr_value(v)
        for ds_name, ds in rec.datasets.items():
            write_dataset(g, ds_name, ds.data, ds.units, ds.columns, ds.frame)


def read_aiding(path: str | Path) -> dict[str, dict[str, Any]]:
    """{sensor: {"attrs": {...}, "units": {ds: units}, "columns": {ds: [names]}, ds: array, ...}}
    of a trajectory artefact (empty when it has no /aiding)."""
    from uuvgen.io.artefact import _decode, open_artefact

    out: dict[str, dict[str, Any]] = {}
    with open_artefact(path, "trajectory") as f:
        if GROUP not in f:
            return out
        for name, g in f[GROUP].items():
            entry: dict[str, Any] = {"attrs": {k: _decode(v) for k, v in g.attrs.items()},
                                     "units": {}, "columns": {}}
            for ds_name, ds in g.items():
                entry[ds_name] = ds[()]
                entry["units"][ds_name] = _decode(ds.attrs.get("units", ""))
                if "columns" in ds.attrs:
                    entry["columns"][ds_name] = str(_decode(ds.attrs["columns"])).split(",")
            out[name] = entry
    return out


def aiding_problems(f: Any) -> list[str]:
    """Contract of /aiding (optional): groups of datasets sharing the length of their ``t``,
    each with a units attribute."""
    import h5py

    from uuvgen.io.contract import _dataset_problems

    if GROUP not in f:
        return []
    root = f[GROUP]
    if not isinstance(root, h5py.Group):
        return [f"/{GROUP} is a dataset, expected a group"]
    out: list[str] = []
    for name, g in root.items():
        where = f"/{GROUP}/{name}"
        if not isinstance(g, h5py.Group):
            out.append(f"{where} is a dataset, expected a group")
            continue
        if "t" not in g:
            out.append(f"{where}/t is missing")
            continue
        probs, n = _dataset_problems(g["t"], f"{where}/t", length=None, columns=None)
        out += probs
        for ds_name, ds in g.items():
            if ds_name == "t":
                continue
            cols = None if isinstance(ds, h5py.Dataset) and ds.ndim == 1 else 0
            out += _dataset_problems(ds, f"{where}/{ds_name}", length=None if probs else n,
                                     columns=cols, axis=f"{where}/t")[0]
            if isinstance(ds, h5py.Dataset) and "units" not in ds.attrs:
                out.append(f"{where}/{ds_name} has no units attribute")
    return out


def sensor_summary(f: Any) -> dict[str, dict[str, Any]]:
    """{sensor: {kind, rate_hz, samples, valid}} of an open artefact (metadata and flags only)."""
    import h5py

    from uuvgen.io.artefact import _decode

    out: dict[str, dict[str, Any]] = {}
    if GROUP not in f or not isinstance(f[GROUP], h5py.Group):
        return out
    for name, g in f[GROUP].items():
        if not isinstance(g, h5py.Group) or "t" not in g:
            continue
        entry = {"kind": _decode(g.attrs.get("kind", name)),
                 "rate_hz": _plain_float(g.attrs.get("rate_hz")),
                 "samples": int(g["t"].shape[0]) if g["t"].shape else 0}
        spec = _decode(g.attrs.get("spec_json", ""))
        if isinstance(spec, str) and spec:
            entry["spec"] = spec
        for flag in ("bottom_lock", "fix", "valid"):
            if flag in g and isinstance(g[flag], h5py.Dataset) and g[flag].ndim == 1:
                entry[flag] = int(np.count_nonzero(g[flag][()]))
        out[name] = entry
    return out


def _plain_float(v: Any) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None
