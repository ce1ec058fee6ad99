"""The plan's map: metres north/east of the mission start <-> geodetic latitude/longitude.

x_N = (lat - lat0) R_M(lat0), x_E = (lon - lon0) R_N(lat0) cos(lat0): the same local frame as
the seabed plane (``uuvgen.sensors.seabed``). Lines of the plan are straight in it (a line
east-west is a parallel of latitude); over a 10 km survey it departs from the geodesic
distances by < 0.1 %, which moves nothing the guidance does (it flies to the waypoints'
latitudes and longitudes, through the same map).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from uuvgen.nav import earth


@dataclass(frozen=True)
class LocalMap:
    lat0: float
    lon0: float

    @property
    def scales(self) -> tuple[float, float]:
        """(m per rad of latitude, m per rad of longitude) at the origin."""
        r_m, r_n = earth.radii(self.lat0)
        return float(r_m), float(r_n) * math.cos(self.lat0)

    def to_ne(self, lat: float, lon: float) -> tuple[float, float]:
        sn, se = self.scales
        return (lat - self.lat0) * sn, (lon - self.lon0) * se

    def to_latlon(self, north: float, east: float) -> tuple[float, float]:
        sn, se = self.scales
        return self.lat0 + north / sn, self.lon0 + east / se
