"""The seabed a DVL locks on: a constant depth, a plane, or a gridded bathymetry file.

A plane is ``depth + slope_north * x_N + slope_east * x_E`` with x_N, x_E the metres north
and east of the mission start (x_N = (lat - lat0) R_M(lat0), x_E = (lon - lon0) R_N(lat0)
cos lat0). A grid is a netCDF file with coordinates ``lat``, ``lon`` (degrees) and a variable
``depth`` (m, positive down) or ``elevation`` (m, positive up, as GEBCO ships it), read with
xarray (the ``sensors`` extra) and interpolated bilinearly; outside the grid there is no seabed
(NaN: no bottom lock).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from uuvgen.config.sensors import Seabed
from uuvgen.errors import ConfigError
from uuvgen.nav import earth


class SeabedModel:
    """``depth_at(lat, lon)`` (rad) -> seabed depth (m, positive down; NaN off a grid)."""

    def __init__(self, spec: Seabed, lat0: float, lon0: float, base: Path | None = None,
                 source: str = "mission"):
        self.spec = spec
        self.lat0, self.lon0 = float(lat0), float(lon0)
        r_m, r_n = earth.radii(self.lat0)
        self._r_m, self._r_e = float(r_m), float(r_n) * math.cos(self.lat0)
        self._grid = None
        if spec.grid is not None:
            path = Path(spec.grid).expanduser()
            if not path.is_absolute() and base is not None:
                path = base.parent / path
            self._grid = _read_grid(path, source)

    @property
    def kind(self) -> str:
        if self._grid is not None:
            return "grid"
        return "plane" if (self.spec.slope_north or self.spec.slope_east) else "constant"

    def depth_at(self, lat, lon) -> np.ndarray:
        lat = np.asarray(lat, float)
        lon = np.asarray(lon, float)
        if self._grid is not None:
            return self._grid(np.stack([np.degrees(lat), np.degrees(lon)], -1))
        d0 = float(self.spec.depth)  # type: ignore[arg-type]
        out = d0 + self.spec.slope_north * (lat - self.lat0) * self._r_m \
            + self.spec.slope_east * (lon - self.lon0) * self._r_e
        return np.asarray(out, float)


def _read_grid(path: Path, source: str):
    try:
        import xarray as xr
    except ImportError:
        raise ConfigError(f"{source}: seabed.grid: reading a bathymetry grid needs xarray "
                          "(pip install 'uuvgen[sensors]')") from None
    from scipy.interpolate import RegularGridInterpolator

    if not path.is_file():
        raise ConfigError(f"{source}: seabed.grid: {path}: no such file")
    try:
        with xr.open_dataset(path) as ds:
            if "depth" in ds:
                z = np.asarray(ds["depth"].transpose("lat", "lon").values, float)
            elif "elevation" in ds:
                z = -np.asarray(ds["elevation"].transpose("lat", "lon").values, float)
            else:
                raise ConfigError(f"{source}: seabed.grid: {path}: no variable 'depth' or "
                                  "'elevation'")
            lat = np.asarray(ds["lat"].values, float)
            lon = np.asarray(ds["lon"].values, float)
    except ConfigError:
        raise
    except Exception as exc:  # noqa: BLE001 - any reader failure is a bad input file
        raise ConfigError(f"{source}: seabed.grid: {path}: cannot read as a netCDF bathymetry "
                          f"grid with lat, lon ({type(exc).__name__})") from None
    if lat.ndim != 1 or lon.ndim != 1 or len(lat) < 2 or len(lon) < 2:
        raise ConfigError(f"{source}: seabed.grid: {path}: lat and lon must be 1-D with >= 2 values")
    if lat[0] > lat[-1]:
        lat, z = lat[::-1], z[::-1]
    if lon[0] > lon[-1]:
        lon, z = lon[::-1], z[:, ::-1]
    return RegularGridInterpolator((lat, lon), z, bounds_error=False, fill_value=np.nan)
