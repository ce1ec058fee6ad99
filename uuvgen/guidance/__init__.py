"""Guidance and autopilot: missions as operators write them (manual: guide/plan.md).

A mission gives a route (``waypoints`` and survey ``patterns``: lawnmower, racetrack,
expanding square, dive profile), each leg with a speed and a depth or an altitude above the
seabed. ``plan`` expands it to waypoints, ``checks`` refuses what the vehicle cannot fly,
``flight`` flies it in closed loop: integral line-of-sight path following and heading,
depth/altitude and speed autopilots (``law``) deciding, at the autopilot rate, the
piecewise-constant targets of the LAAV channels, stepped in closed form (``channels``). The
commands flown are a ``model.laav.CommandTable`` rendered by the exact synthesis
(``motion.GuidedMotion``), so every IMU sample is as consistent with the truth as for a
segment mission.

Library use::

    from uuvgen.generate import load_inputs, generate
    inputs = load_inputs("missions/lawnmower.yaml")   # flies the route
    inputs.flight.record.cross_track, inputs.flight.table.yaw_rate
"""

from __future__ import annotations

from pathlib import Path

from uuvgen.guidance.flight import Flight, Record, Settings, fly
from uuvgen.guidance.plan import Waypoint, expand, planned_duration

__all__ = ["Flight", "Record", "Settings", "Waypoint", "expand", "fly", "fly_mission",
           "planned_duration", "current_function", "seabed_model"]


def current_function(mission):
    """The mission's current as (north, east) m/s: a tuple when uniform and steady, else a
    function of (t, depth), or None without a current."""
    if mission.current is None:
        return None
    from uuvgen.nav.current import from_mission

    field = from_mission(mission)
    if field is None:
        return None
    steady = field.steady
    if steady is not None:
        return (float(steady[0]), float(steady[1]))
    import numpy as np

    def current(t: float, depth: float) -> tuple[float, float]:
        v = field.values(np.array([t]), np.array([depth]))
        return float(v[0, 0]), float(v[0, 1])

    return current


def seabed_model(mission, mission_path: str | None):
    if mission.seabed is None:
        return None
    from uuvgen.sensors.seabed import SeabedModel

    return SeabedModel(mission.seabed, mission.start.lat, mission.start.lon,
                       Path(mission_path) if mission_path else None, mission_path or "mission")


def fly_mission(mission, vehicle, gravity_mps2: float, source: str = "mission",
                mission_path: str | None = None):
    """(the mission with its flown duration, the ``Flight``) of a route mission."""
    from uuvgen.guidance.checks import check_route

    if vehicle.yaw.zero != 0.0:
        from uuvgen.errors import ConfigError

        raise ConfigError(f"{source}: waypoints: the vehicle's yaw.zero (Eq. 19's zero, T3 = "
                          f"{vehicle.yaw.zero:g} s) is not in the guidance's closed loop; fly "
                          "a route with a vehicle whose yaw.zero is 0")
    settings = Settings.of(mission.guidance)
    seabed = seabed_model(mission, mission_path)
    route = expand(mission)
    check_route(route, mission.start, vehicle, settings, seabed, source)
    flight = fly(route, mission.start, vehicle, settings, mission.rate, gravity_mps2,
                 current_function(mission), seabed, source)
    return mission.flown(flight.duration), flight
