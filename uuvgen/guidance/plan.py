"""A mission's route as a flat list of waypoints in SI (``expand``), and its checks.

The route is the mission's ``waypoints`` followed by each of its ``patterns`` expanded in
order. Every waypoint carries the values of the leg that ends at it (speed, depth or
altitude, glide), each inherited from the previous waypoint when absent (the first leg's
from the start: its depth, and its speed when > 0). Positions are metres north/east of the
start in the plan's map (``geo.LocalMap``) and the corresponding latitude/longitude.

Patterns (``config.mission``), with u the axis (``heading``) and w the unit vector to the
``turn`` side (starboard: u rotated +90 deg):

* lawnmower: line i (i = 0..lines-1) runs from o + i s w to o + i s w + L u when i is even,
  back when odd: 2 lines waypoints, the step-overs are the legs between them;
* racetrack: o, o + L u, o + L u + W w, o + W w, back to o, per lap;
* expanding square: legs of 1, 1, 2, 2, 3, ... times the spacing, turning 90 deg each time;
* dive profile: along the axis, waypoints at every turn-around of a glide between the
  shallow and deep depths at the glide angle (first a descent), the last one cut at the
  length, each leg a glide.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from uuvgen.errors import ConfigError
from uuvgen.guidance.geo import LocalMap


@dataclass(frozen=True)
class Waypoint:
    """One waypoint in SI: north/east (m) from the start, lat/lon (rad), the leg's speed (m/s)
    and depth (m) or altitude (m, above the seabed), glide, acceptance radius (m), loiter (s)."""

    north: float
    east: float
    lat: float
    lon: float
    speed: float
    depth: float | None
    altitude: float | None
    acceptance_radius: float
    loiter: float
    glide: bool
    source: str      # where it comes from, for messages: "waypoints[3]", "patterns[0] (lawnmower) point 5"


def _origin(p, lmap: LocalMap) -> tuple[float, float]:
    if p.lat is not None:
        return lmap.to_ne(p.lat, p.lon)
    if p.north is not None:
        return float(p.north), float(p.east)
    return 0.0, 0.0


def _pattern_points(p) -> list[tuple[float, float, float | None, bool]]:
    """(north, east, depth or None, glide) offsets of a pattern's waypoints from its origin."""
    ux, uy = math.cos(p.heading), math.sin(p.heading)
    side = -1.0 if getattr(p, "turn", "starboard") == "port" else 1.0
    wx, wy = -uy * side, ux * side
    pts: list[tuple[float, float, float | None, bool]] = []

    def at(a: float, b: float, depth=None, glide=False):
        pts.append((a * ux + b * wx, a * uy + b * wy, depth, glide))

    if p.type == "lawnmower":
        for i in range(p.lines):
            ends = (0.0, p.line_length) if i % 2 == 0 else (p.line_length, 0.0)
            at(ends[0], i * p.spacing)
            at(ends[1], i * p.spacing)
    elif p.type == "racetrack":
        at(0.0, 0.0)
        for _ in range(p.laps):
            at(p.length, 0.0)
            at(p.length, p.width)
            at(0.0, p.width)
            at(0.0, 0.0)
    elif p.type == "expanding_square":
        a = b = 0.0
        at(a, b)
        dirs = ((1, 0), (0, 1), (-1, 0), (0, -1))
        for k in range(p.legs):
            n = (k // 2 + 1) * p.spacing
            da, db = dirs[k % 4]
            a, b = a + da * n, b + db * n
            at(a, b)
    else:  # dive_profile
        run = (p.deep - p.shallow) / math.tan(p.glide_angle)
        at(0.0, 0.0, p.shallow, False)
        x, down = 0.0, True
        while x < p.length - 1e-9:
            step = min(run, p.length - x)
            x += step
            frac = step / run
            d = p.shallow + frac * (p.deep - p.shallow) if down else p.deep - frac * (p.deep - p.shallow)
            at(x, 0.0, d, True)
            down = not down
    return pts


def expand(mission, default_accept: float | None = None) -> list[Waypoint]:
    """The route of a waypoint/pattern mission, in flying order (module docstring)."""
    g = mission.guidance
    accept0 = default_accept if default_accept is not None else (
        g.acceptance_radius if g is not None else 10.0)
    lmap = LocalMap(mission.start.lat, mission.start.lon)
    speed = mission.start.speed if mission.start.speed > 0 else None
    depth: float | None = mission.start.depth
    altitude: float | None = None
    out: list[Waypoint] = []

    def add(north, east, spec, source, depth_override=None, glide=False):
        nonlocal speed, depth, altitude
        if spec.speed is not None:
            speed = spec.speed
        if depth_override is not None:
            depth, altitude = depth_override, None
        elif spec.depth is not None:
            depth, altitude = spec.depth, None
        elif spec.altitude is not None:
            depth, altitude = None, spec.altitude
        if speed is None:
            raise ConfigError(f"{source}.speed: required on the first leg (the start speed is 0)")
        lat, lon = lmap.to_latlon(north, east)
        out.append(Waypoint(float(north), float(east), lat, lon, float(speed), depth, altitude,
                            float(spec.acceptance_radius or accept0),
                            float(getattr(spec, "loiter", None) or 0.0),
                            bool(getattr(spec, "glide", False) or glide), source))

    for i, w in enumerate(mission.waypoints or []):
        n, e = (lmap.to_ne(w.lat, w.lon) if w.lat is not None else (w.north, w.east))
        add(n, e, w, f"waypoints[{i}]")
    for i, p in enumerate(mission.patterns or []):
        n0, e0 = _origin(p, lmap)
        for j, (dn, de, d, glide) in enumerate(_pattern_points(p)):
            add(n0 + dn, e0 + de, p, f"patterns[{i}] ({p.type}) point {j}", d, glide)
    return out


def planned_duration(mission) -> float:
    """The plan's flight time estimate, s: each leg's length at its speed, plus the loiters."""
    t, n, e = 0.0, 0.0, 0.0
    for w in expand(mission):
        t += math.hypot(w.north - n, w.east - e) / w.speed + w.loiter
        n, e = w.north, w.east
    return max(t, 1.0)


def to_document(raw: dict, route: list[Waypoint]) -> dict:
    """The mission document ``raw`` (its YAML as read) with its route written out as plain
    ``waypoints`` (for ``uuvgen plan``): what a user reads, and can fly, to see exactly what
    the patterns expand to. Every other key is kept as written."""
    doc = {k: v for k, v in raw.items() if k not in ("waypoints", "patterns")}
    doc["waypoints"] = [waypoint_item(w) for w in route]
    return doc


def waypoint_item(w: Waypoint) -> dict:
    """One waypoint as a YAML mapping with units (north/east to the millimetre)."""
    item: dict = {"north": f"{w.north:.3f} m", "east": f"{w.east:.3f} m",
                  "speed": f"{w.speed:g} m/s"}
    if w.altitude is not None:
        item["altitude"] = f"{w.altitude:g} m"
    else:
        item["depth"] = f"{w.depth:.3f} m"
    item["acceptance_radius"] = f"{w.acceptance_radius:g} m"
    if w.loiter:
        item["loiter"] = f"{w.loiter:g} s"
    if w.glide:
        item["glide"] = True
    item["note"] = (f"{w.source}; lat {math.degrees(w.lat):.7f} deg, "
                    f"lon {math.degrees(w.lon):.7f} deg")
    return item


__all__ = ["Waypoint", "expand", "planned_duration", "to_document", "waypoint_item"]
