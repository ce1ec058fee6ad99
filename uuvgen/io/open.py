"""One call opens any artefact for analysis: ``uuvgen.open("run.h5").to_pandas()``.

::

    import uuvgen

    run = uuvgen.open("run.h5")              # any kind: trajectory, segments, identification, ...
    run.kind, run.attrs["rate_hz"], run.tables   # ('trajectory', 100.0, ['commands', 'imu', 'nav'])
    nav = run.to_pandas()                    # the truth, indexed by "t (s)"
    nav["heading (rad)"], nav["vel_n_north (m/s)"]
    imu = run.to_pandas("imu")               # gyro_x (rad/s), ..., dv_true_z (m/s)
    ds = run.to_xarray()                     # xarray.Dataset: dims t and per-vector components

A *table* is an HDF5 group holding datasets of one length (``/nav``, ``/imu``,
``/commands``, ``/speed`` of a segments artefact, ``/pitch/units`` of an identification
report, ...). Its rows are indexed by its ``t`` dataset when it has one (the name ``t (s)``),
else by the row number. Columns carry their units in their names, as the HDF5 attribute
``units`` gives them (SI, angles in radians: what the library computes with); a vector
dataset gives a column per component, named ``<dataset>_<component>`` from its ``columns``
attribute (``vel_n_north``), except ``att``, whose components are ``roll``, ``pitch``,
``heading``. ``to_xarray`` keeps the HDF5's shape instead: one variable per dataset, the
time dimension ``t`` (or ``row``) and a component dimension ``<dataset>_component`` with the
``columns`` as its coordinate, and ``units`` (and ``frame``) as attributes; the artefact's
scalar attributes are the Dataset's. pandas and xarray are optional: ``pip install
'uuvgen[xarray]'`` (pandas alone: ``'uuvgen[pandas]'``).

The file is read once, checked against its kind's contract
(:func:`uuvgen.io.artefact.open_artefact`), and closed; the object holds the arrays.
"""

from __future__ import annotations

import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.errors import ParameterError, UsageError


@dataclass
class _Column:
    name: str
    data: np.ndarray
    units: str
    columns: tuple[str, ...] | None
    frame: str | None


@dataclass
class Artefact:
    """An artefact's tables and attributes, in memory (see the module docstring)."""

    path: Path
    kind: str
    attrs: dict[str, Any]
    _tables: dict[str, list[_Column]] = field(default_factory=dict, repr=False)

    @property
    def tables(self) -> list[str]:
        """The group paths that :meth:`to_pandas` and :meth:`to_xarray` accept."""
        return sorted(self._tables)

    def _default(self) -> str:
        if "nav" in self._tables:
            return "nav"
        if not self._tables:
            raise ParameterError("group", f"{self.path}: the artefact holds no table")
        return self.tables[0]

    def _table(self, group: str | None) -> tuple[str, list[_Column]]:
        g = self._default() if group is None else str(group).strip("/")
        if g not in self._tables:
            raise ParameterError("group", f"{self.path} has no table {g!r}; expected one of "
                                 f"{', '.join(self.tables)}")
        return g, self._tables[g]

    def to_pandas(self, group: str | None = None):
        """The table ``group`` (default: ``nav``, else the first) as a ``pandas.DataFrame``
        indexed by ``t (s)`` (or the row), a column per component, units in the names."""
        pd = _need("pandas", "to_pandas", "pandas")
        _, cols = self._table(group)
        index_col = next((c for c in cols if c.name == "t" and c.data.ndim == 1), None)
        data: dict[str, np.ndarray] = {}
        for c in cols:
            if c is index_col:
                continue
            if c.data.ndim == 1:
                data[f"{c.name} ({c.units})"] = c.data
            else:
                flat = c.data.reshape(len(c.data), -1)
                names = _components(c, flat.shape[1])
                for j, comp in enumerate(names):
                    label = comp if c.name == "att" else f"{c.name}_{comp}"
                    data[f"{label} ({c.units})"] = flat[:, j]
        if index_col is not None:
            index = pd.Index(index_col.data, name=f"t ({index_col.units})")
        else:
            n = len(cols[0].data) if cols else 0
            index = pd.RangeIndex(n, name="row")
        return pd.DataFrame(data, index=index)

    def to_xarray(self, group: str | None = None):
        """The table ``group`` as an ``xarray.Dataset``: a variable per dataset on the
        dimension ``t`` (or ``row``), vectors with a ``<name>_component`` dimension, the
        HDF5's ``units``/``frame`` as attributes, the artefact's scalar attributes on the
        Dataset."""
        xr = _need("xarray", "to_xarray", "xarray")
        g, cols = self._table(group)
        tcol = next((c for c in cols if c.name == "t" and c.data.ndim == 1), None)
        dim = "t" if tcol is not None else "row"
        coords: dict[str, Any] = {}
        if tcol is not None:
            coords["t"] = ("t", tcol.data, {"units": tcol.units})
        variables: dict[str, Any] = {}
        for c in cols:
            if c is tcol:
                continue
            var_attrs = {"units": c.units, **({"frame": c.frame} if c.frame else {})}
            if c.data.ndim == 1:
                variables[c.name] = ((dim,), c.data, var_attrs)
            else:
                comp = f"{c.name}_component"
                flat = c.data.reshape(len(c.data), -1)
                coords[comp] = (comp, list(_components(c, flat.shape[1])))
                variables[c.name] = ((dim, comp), flat, var_attrs)
        attrs: dict[str, Any] = {k: v for k, v in self.attrs.items()
                                 if isinstance(v, str | int | float | bool)}
        attrs["group"] = g
        return xr.Dataset(variables, coords=coords, attrs=attrs)


def _known_order() -> dict[str, tuple[str, ...]]:
    from uuvgen.data import COMMAND_DATASETS, IMU_DATASETS, NAV_DATASETS

    return {"nav": tuple(NAV_DATASETS), "imu": tuple(IMU_DATASETS),
            "commands": tuple(COMMAND_DATASETS)}


_KNOWN_ORDER = _known_order()


def _components(c: _Column, n: int) -> tuple[str, ...]:
    if c.columns is not None and len(c.columns) == n:
        return c.columns
    return tuple(str(j) for j in range(n))


def _need(module: str, what: str, extra: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise UsageError(f"{what} needs {module}: pip install 'uuvgen[{extra}]' "
                         f"(or pip install {module})") from None


def _decode(v: Any) -> Any:
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.generic):
        return v.item()
    return v


def open(path: str | os.PathLike) -> Artefact:  # noqa: A001 - uuvgen.open, as h5py.File / xr.open_dataset
    """Read the artefact at ``path`` (any kind, validated against its contract) for
    analysis: :meth:`Artefact.to_pandas`, :meth:`Artefact.to_xarray`."""
    import h5py

    from uuvgen.io.artefact import open_artefact

    p = Path(path)
    tables: dict[str, list[_Column]] = {}
    with open_artefact(p) as f:
        kind = str(_decode(f.attrs["kind"]))
        attrs = {k: _decode(v) for k, v in f.attrs.items()}

        def visit(name: str, obj: Any) -> None:
            if not isinstance(obj, h5py.Group):
                return
            sets = [(k, d) for k, d in obj.items() if isinstance(d, h5py.Dataset)
                    and d.shape and d.dtype.kind in "fiub"]
            if not sets:
                return
            if "t" in obj and isinstance(obj["t"], h5py.Dataset) and obj["t"].shape:
                n = obj["t"].shape[0]
            else:
                n = Counter(d.shape[0] for _, d in sets).most_common(1)[0][0]
            cols = []
            for k, d in sets:
                if d.shape[0] != n:
                    continue
                columns = _decode(d.attrs.get("columns"))
                frame = _decode(d.attrs.get("frame"))
                cols.append(_Column(k, np.asarray(d[...]), str(_decode(d.attrs.get("units", ""))),
                                    tuple(str(columns).split(",")) if columns else None,
                                    str(frame) if frame else None))
            if cols:
                order = _KNOWN_ORDER.get(name, ())
                cols.sort(key=lambda c: (order.index(c.name) if c.name in order else len(order)))
                tables[name] = cols

        f.visititems(visit)
    return Artefact(path=p, kind=kind, attrs=attrs, _tables=tables)
