"""What an artefact holds: kind, version, inputs, groups, sample counts, time span, provenance.

``describe(path)`` reads only metadata and the time axes, so it is instant on any size.
Root attributes are sorted into

- ``identity``: format, format_version, kind, uuvgen_version, created;
- ``inputs``: the verbatim input texts (``*_yaml``, JSON blobs such as ``summary``,
  ``import_report``, ``params_json``) -- summarised by name, size and first line; the text
  itself is in ``--json`` output only when asked (``full=True``);
- ``provenance``: everything else (command line, seed, source file and hash, rates, models);
- ``problems``: every way the file breaks the artefact contract (:mod:`uuvgen.io.contract`;
  empty for a sound artefact). ``describe`` reports them instead of refusing the file.

Numbers that are not finite are given as None (strict JSON has no NaN).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.io.artefact import _decode, open_artefact

IDENTITY = ("format", "format_version", "kind", "uuvgen_version", "created")
TIME_AXES = ("nav/t", "imu/t", "commands/t", "reference/t")


def _is_text_input(key: str, value: Any) -> bool:
    return isinstance(value, str) and (key.endswith("_yaml") or key.endswith("_json")
                                       or key in ("summary", "import_report", "thresholds",
                                                  "sampling") or value.count("\n") >= 2
                                       or len(value) > 300)


def _finite(v: Any) -> Any:
    if isinstance(v, float):
        return v if np.isfinite(v) else None
    if isinstance(v, list):
        return [_finite(x) for x in v]
    return v


def _plain(v: Any) -> Any:
    try:
        v = _decode(v)
    except UnicodeDecodeError:
        return repr(v)
    if isinstance(v, np.ndarray):
        if v.dtype.kind in "SO":
            return [_plain(x) for x in v.tolist()]
        return _finite(v.tolist())
    if isinstance(v, bytes | np.void):
        return repr(v)
    return _finite(v)


def _time_span(ds: Any) -> list[float | None] | None:
    """[first, last] of a 1-D numeric time axis; None when it is no such thing."""
    import h5py

    if not isinstance(ds, h5py.Dataset) or ds.ndim != 1 or ds.shape[0] == 0 \
            or ds.dtype.kind not in "fiu" or ds.dtype.names is not None:
        return None
    return [_finite(float(ds[0])), _finite(float(ds[-1]))]


def _number(v: Any) -> float | None:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if np.isfinite(x) else None


def _first_line(text: str) -> str:
    for line in text.splitlines():
        s = line.strip()
        if s and not s.startswith("#"):
            return s[:100]
    return ""


def describe(path: str | os.PathLike, full: bool = False) -> dict[str, Any]:
    """A JSON-ready description of the artefact at ``path``."""
    import h5py

    from uuvgen.io.contract import problems

    p = Path(path)
    with open_artefact(p, validate=False) as f:
        found = problems(f, str(_decode(f.attrs["kind"])))
        attrs = {k: _plain(v) for k, v in f.attrs.items()}
        groups: dict[str, Any] = {}

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                g, _, ds = name.rpartition("/")
                entry = {"shape": list(obj.shape or ()), "dtype": str(obj.dtype),
                         "units": _plain(obj.attrs.get("units", ""))}
                for extra in ("columns", "frame"):
                    if extra in obj.attrs:
                        entry[extra] = _plain(obj.attrs[extra])
                groups.setdefault(g or "/", {})[ds] = entry

        f.visititems(visit)
        spans = {}
        for axis in TIME_AXES:
            span = _time_span(f[axis]) if axis in f else None
            if span is not None:
                spans[axis] = span
        from uuvgen.io.aiding import sensor_summary

        sensors = sensor_summary(f)
        size = p.stat().st_size
    samples = {g: max((d["shape"][0] for d in ds.values() if d["shape"]), default=0)
               for g, ds in groups.items()}
    identity = {k: attrs.pop(k) for k in IDENTITY if k in attrs}
    inputs = {}
    for k in sorted(list(attrs)):
        if _is_text_input(k, attrs[k]):
            text = attrs.pop(k)
            inputs[k] = {"lines": text.count("\n") + 1, "chars": len(text),
                         "first": _first_line(text)}
            if full:
                inputs[k]["text"] = text
    if "window_start_s" in attrs and "window_end_s" in attrs:
        spans["window"] = [_number(attrs["window_start_s"]), _number(attrs["window_end_s"])]
    elif "window_s" in attrs and isinstance(attrs["window_s"], list):
        spans["window"] = [_number(x) for x in attrs["window_s"]]
    return {"file": str(p), "bytes": size, **identity, "groups": groups, "samples": samples,
            "time_span_s": spans, "inputs": inputs, "provenance": attrs, "problems": found,
            **({"sensors": sensors} if sensors else {})}
