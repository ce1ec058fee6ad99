"""Refuse a route the vehicle cannot fly, before flying it: one line naming the waypoint.

* a leg speed above the vehicle's top speed (``guidance.top_speed``);
* a depth below the seabed (or an altitude leg with no seabed, or one whose seabed is
  shallower than the altitude), a negative depth (above the surface);
* a waypoint inside the turning circle: arriving at the previous waypoint on its leg's
  course (the start: on the start heading), the vehicle's two circles of radius
  R = U / r_max (U the leg's speed, r_max its yaw-rate limit) touch its track there; a
  waypoint strictly inside either can only be reached by a spiral, never by turning
  towards it.
"""

from __future__ import annotations

import math

from uuvgen.errors import ConfigError
from uuvgen.guidance.plan import Waypoint


def check_route(route: list[Waypoint], start, vehicle, settings, seabed, source: str) -> None:
    from uuvgen.guidance.flight import yaw_rate_limit

    if not route:
        raise ConfigError(f"{source}: waypoints: the route is empty; expected at least one waypoint")
    n, e, course = 0.0, 0.0, start.heading
    for w in route:
        where = f"{source}: {w.source}"
        if w.speed > settings.top_speed * (1 + 1e-12):
            raise ConfigError(f"{where}.speed: {w.speed:g} m/s is above the vehicle's top speed "
                              f"{settings.top_speed:g} m/s (guidance.top_speed)")
        if w.depth is not None and w.depth < 0:
            raise ConfigError(f"{where}.depth: {w.depth:g} m is above the surface; expected >= 0 m")
        if w.altitude is not None and seabed is None:
            raise ConfigError(f"{where}.altitude: an altitude needs the mission's seabed "
                              "(key seabed)")
        if seabed is not None:
            floor = float(seabed.depth_at(w.lat, w.lon))
            if w.depth is not None and math.isfinite(floor) and w.depth > floor:
                raise ConfigError(f"{where}.depth: {w.depth:g} m is below the seabed there "
                                  f"({floor:.1f} m); expected a depth above it")
            if w.altitude is not None and not (math.isfinite(floor) and floor - w.altitude >= 0):
                raise ConfigError(f"{where}.altitude: {w.altitude:g} m above a seabed at "
                                  f"{floor:.1f} m is above the surface")
        dn, de = w.north - n, w.east - e
        dist = math.hypot(dn, de)
        if dist > w.acceptance_radius:
            radius = w.speed / yaw_rate_limit(vehicle, settings, w.speed)
            for side in (1.0, -1.0):
                cn = n - side * radius * math.sin(course)
                ce = e + side * radius * math.cos(course)
                if math.hypot(w.north - cn, w.east - ce) < radius * (1 - 1e-9):
                    raise ConfigError(
                        f"{where}: inside the turning circle (radius {radius:.1f} m at "
                        f"{w.speed:g} m/s) of the vehicle at the previous waypoint; expected a "
                        "waypoint farther off (or a lower speed, or a larger guidance.max_yaw_rate)")
        if dist > 1e-9:
            course = math.atan2(de, dn)
        n, e = w.north, w.east
