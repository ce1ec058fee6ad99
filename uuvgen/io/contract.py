"""The artefact contract, checked on read: root attributes, groups, and every dataset's
dtype, shape and length (manual: artefacts.md; the dataset tables of ``uuvgen.data``;
the layouts in ``uuvgen.io.segments``, ``identification`` and ``evaluation``).

:func:`problems` lists every way an open HDF5 file breaks the contract of its ``kind``,
one short sentence each, reading metadata only (plus the small JSON attributes), so it
costs milliseconds on any size. ``open_artefact`` refuses a file with problems (exit 3,
naming the first); ``uuvgen info`` prints them all.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from uuvgen.data import COMMAND_DATASETS, IMU_DATASETS, NAV_DATASETS

# group -> (required datasets, optional datasets, columns); the first required one is the
# axis whose length every dataset of the group shares. Columns: None for a 1-D dataset
# (N,), an integer C for (N, C), 0 for (N, any).
_Cols = dict[str, int | None]
_TRAJECTORY_GROUPS: dict[str, tuple[tuple[str, ...], tuple[str, ...], _Cols]] = {
    "nav": (("t", "lat", "lon", "depth", "att", "vel_n"), ("vel_b", "rate_b", "current_n"),
            {k: (len(cols) if cols else None) for k, (_, cols, _) in NAV_DATASETS.items()}),
    "imu": (tuple(IMU_DATASETS), (),
            {k: (len(cols) if cols else None) for k, (_, cols, _) in IMU_DATASETS.items()}),
    "commands": (("t",), tuple(k for k in COMMAND_DATASETS if k != "t"),
                 {k: None for k in COMMAND_DATASETS}),
    # a route mission's guidance record (uuvgen.io.guidance), optional
    "guidance": (("t",), ("waypoint", "cross_track", "along_track", "heading_target",
                          "depth_target"), {k: None for k in ("t", "waypoint", "cross_track",
                                                              "along_track", "heading_target",
                                                              "depth_target")}),
    # a batch run's NEES series from the reference filter (uuvgen.batch.navigation), optional
    "consistency": (("t",), ("nees", "nees_attitude", "nees_velocity", "nees_position"),
                    {k: None for k in ("t", "nees", "nees_attitude", "nees_velocity",
                                       "nees_position")}),
}
# root attributes that readers take as numbers, per kind: name -> "int" | "real" | "positive"
_NUMERIC_ATTRS: dict[str, dict[str, str]] = {
    "trajectory": {"dt": "positive", "rate_hz": "positive", "gravity_constant": "real",
                   "earth_rate": "real", "seed": "int", "psins_transition_s": "real"},
    "segments": {"window_start_s": "real", "window_end_s": "real", "rate_hz": "positive"},
    "identification": {"window_start_s": "real", "window_end_s": "real", "seed": "int"},
    "evaluation": {},
}
_REQUIRED_ATTRS = {"segments": ("window_start_s", "window_end_s"),
                   "evaluation": ("candidates", "summary", "thresholds")}
_SEGMENT_CHANNELS = ("speed", "horizontal", "vertical")
_SEGMENT_REQUIRED = ("start_s", "end_s", "start_index", "end_index", "label")
_ID_CHANNELS = ("speed", "yaw", "roll", "pitch")
_ID_REQUIRED = ("t", "measured", "model", "residual", "unit")


def _describe_value(v: Any) -> str:
    text = repr(v.item() if isinstance(v, np.generic) else v)
    if len(text) > 40:
        text = text[:37] + "..."
    if isinstance(v, np.ndarray):
        return f"an array of shape {v.shape}"
    return f"{text} (a {type(v).__name__})"


def is_integer(v: Any) -> bool:
    """A scalar integer attribute (not a bool, not a float, not an array)."""
    return isinstance(v, int | np.integer) and not isinstance(v, bool | np.bool_)


def _is_real(v: Any) -> bool:
    return isinstance(v, int | float | np.integer | np.floating) \
        and not isinstance(v, bool | np.bool_)


def _text(v: Any) -> str | None:
    if isinstance(v, bytes):
        try:
            return v.decode()
        except UnicodeDecodeError:
            return None
    if isinstance(v, str):
        return v
    return None


def root_problems(attrs: Any, kind: str) -> list[str]:
    """Problems of the root attributes of an artefact of ``kind``."""
    out: list[str] = []
    for name, rule in _NUMERIC_ATTRS.get(kind, {}).items():
        if name not in attrs:
            continue
        v = attrs[name]
        if rule == "int":
            if not is_integer(v):
                out.append(f"root attribute {name} is {_describe_value(v)}, expected an integer")
            continue
        if not _is_real(v):
            out.append(f"root attribute {name} is {_describe_value(v)}, expected a number")
        elif rule == "positive" and not (math.isfinite(float(v)) and float(v) > 0):
            out.append(f"root attribute {name} is {float(v)!r}, expected a positive number")
    for name in _REQUIRED_ATTRS.get(kind, ()):
        if name not in attrs:
            out.append(f"root attribute {name} is missing")
    for name in attrs:
        if not str(name).endswith("_json") and not (kind == "evaluation" and
                                                   name in ("summary", "thresholds")):
            continue
        text = _text(attrs[name])
        try:
            if text is None:
                raise ValueError
            value = json.loads(text)
        except ValueError:
            out.append(f"root attribute {name} is not JSON text")
            continue
        if kind == "evaluation" and name in ("summary", "thresholds") \
                and not isinstance(value, dict):
            out.append(f"root attribute {name} is JSON {type(value).__name__}, expected an "
                       "object")
    if kind == "evaluation" and "candidates" in attrs and _text(attrs["candidates"]) is None:
        out.append(f"root attribute candidates is {_describe_value(attrs['candidates'])}, "
                   "expected text")
    return out


def _dataset_problems(obj: Any, where: str, *, length: int | None, columns: int | None,
                      kind: str = "number", axis: str = "") -> tuple[list[str], int | None]:
    """Problems of one dataset; returns them and its length (None when not a dataset)."""
    import h5py

    if not isinstance(obj, h5py.Dataset):
        return [f"{where} is a group, expected a dataset"], None
    out: list[str] = []
    dt = obj.dtype
    if kind == "text":
        if h5py.check_string_dtype(dt) is None:
            out.append(f"{where} has dtype {dt}, expected text")
    elif kind == "integer":
        if dt.kind not in "iu":
            out.append(f"{where} has dtype {dt}, expected integers")
    elif dt.kind not in "fiu" or dt.names is not None or dt.subdtype is not None:
        out.append(f"{where} has dtype {dt}, expected real numbers")
    shape = obj.shape
    if shape is None or len(shape) == 0:
        return out + [f"{where} is a scalar, expected one value per sample"], None
    want = "(N,)" if columns is None else "(N, C)" if columns == 0 else f"(N, {columns})"
    if columns is None and len(shape) != 1 or columns is not None and \
            (len(shape) != 2 or columns and shape[1] != columns):
        out.append(f"{where} has shape {tuple(shape)}, expected {want}")
        return out, int(shape[0])
    if length is not None and shape[0] != length:
        out.append(f"{where} has {shape[0]} rows, expected {length}"
                   + (f" (as {axis})" if axis else ""))
    return out, int(shape[0])


def _group(f: Any, name: str) -> tuple[Any, list[str]]:
    import h5py

    if name not in f:
        return None, []
    g = f[name]
    if not isinstance(g, h5py.Group):
        return None, [f"/{name} is a dataset, expected a group"]
    return g, []


def _trajectory(f: Any) -> list[str]:
    out: list[str] = []
    for gname, (required, optional, cols) in _TRAJECTORY_GROUPS.items():
        g, bad = _group(f, gname)
        out += bad
        if g is None:
            if gname == "nav" and not bad:
                out.append("/nav is missing")
            continue
        axis = required[0]
        if axis not in g:
            out.append(f"/{gname}/{axis} is missing")
            continue
        probs, n = _dataset_problems(g[axis], f"/{gname}/{axis}", length=None, columns=None)
        out += probs
        if probs:
            n = None
        if n == 0 and gname == "nav":
            out.append("/nav/t is empty")
        for ds in required[1:] + optional:
            if ds not in g:
                if ds in required:
                    out.append(f"/{gname}/{ds} is missing")
                continue
            out += _dataset_problems(g[ds], f"/{gname}/{ds}", length=n, columns=cols[ds],
                                     axis=f"/{gname}/{axis}")[0]
    from uuvgen.io.aiding import aiding_problems  # the optional /aiding/<sensor> groups

    return out + aiding_problems(f)


def _table(g: Any, where: str, required: tuple[str, ...], kinds: dict[str, str]) -> list[str]:
    """Problems of a group whose datasets are all (K,) columns of one table."""
    out: list[str] = []
    n: int | None = None
    for ds in required:
        if ds not in g:
            out.append(f"{where}/{ds} is missing")
    names = [d for d in required if d in g] + sorted(d for d in g if d not in required)
    for ds in names:
        probs, m = _dataset_problems(g[ds], f"{where}/{ds}", length=n, columns=None,
                                     kind=kinds.get(ds, "number"))
        out += probs
        if n is None and not probs:
            n = m
    return out


def _segments(f: Any) -> list[str]:
    out: list[str] = []
    kinds = {"label": "text", "start_index": "integer", "end_index": "integer"}
    for ch in _SEGMENT_CHANNELS:
        g, bad = _group(f, ch)
        out += bad
        if g is None:
            if not bad:
                out.append(f"/{ch} is missing")
            continue
        table = [d for d in g if d != "change_points_s"]
        sub = {d: g[d] for d in table}
        out += _table(sub, f"/{ch}", _SEGMENT_REQUIRED, kinds)
        if "change_points_s" in g:
            out += _dataset_problems(g["change_points_s"], f"/{ch}/change_points_s",
                                     length=None, columns=None)[0]
    return out


def _identification(f: Any) -> list[str]:
    out: list[str] = []
    for ch in _ID_CHANNELS:
        g, bad = _group(f, ch)
        out += bad
        if g is None:
            continue
        sub = {d: g[d] for d in g if d not in ("units", "history")}
        out += _table(sub, f"/{ch}", _ID_REQUIRED, {"unit": "integer"})
        for name in ("units", "history"):
            if name not in g:
                if name == "units":
                    out.append(f"/{ch}/units is missing")
                continue
            sg, bad = _group(g, name)
            out += [b.replace(f"/{name}", f"/{ch}/{name}") for b in bad]
            if sg is not None:
                out += _table(sg, f"/{ch}/{name}", (), {})
    return out


def _evaluation(f: Any) -> list[str]:
    out: list[str] = []
    g, bad = _group(f, "reference")
    out += bad
    n = None
    if g is None:
        if not bad:
            out.append("/reference is missing")
    elif "t" not in g:
        out.append("/reference/t is missing")
    else:
        probs, n = _dataset_problems(g["t"], "/reference/t", length=None, columns=None)
        out += probs
        n = None if probs else n
    names = _text(f.attrs.get("candidates"))
    ncand = len(names.split(",")) if names is not None else None
    e, bad = _group(f, "errors")
    out += bad
    if e is None:
        if not bad:
            out.append("/errors is missing")
        return out
    for ds in e:
        out += _dataset_problems(e[ds], f"/errors/{ds}", length=n,
                                 columns=ncand if ncand is not None else 0,
                                 axis="/reference/t")[0]
        if hasattr(e[ds], "attrs") and _text(e[ds].attrs.get("units")) is None:
            out.append(f"/errors/{ds} has no units attribute")
    try:
        summary = json.loads(_text(f.attrs.get("summary")) or "")
        thresholds = json.loads(_text(f.attrs.get("thresholds")) or "")
    except ValueError:
        return out  # reported with the root attributes
    if isinstance(summary, dict):
        cands = summary.get("candidates")
        if not isinstance(cands, list) or not all(isinstance(c, dict) for c in cands):
            out.append("root attribute summary has no list of candidates")
        elif ncand is not None and len(cands) != ncand:
            out.append(f"root attribute summary lists {len(cands)} candidates, the candidates "
                       f"attribute {ncand}")
        w = summary.get("window_s")
        if w is not None and not (isinstance(w, list) and len(w) == 2
                                  and all(_is_real(x) for x in w)):
            out.append("root attribute summary has a window_s that is not two numbers")
    if isinstance(thresholds, dict):
        for ds in e:
            if not _is_real(thresholds.get(ds)):
                out.append(f"root attribute thresholds has no number for {ds}")
    return out


_BY_KIND = {"trajectory": _trajectory, "segments": _segments,
            "identification": _identification, "evaluation": _evaluation}


def problems(f: Any, kind: str) -> list[str]:
    """Every way the open HDF5 file ``f`` breaks the contract of an artefact of ``kind``."""
    out = root_problems(f.attrs, kind)
    check = _BY_KIND.get(kind)
    if check is not None:
        out += check(f)
    return out
