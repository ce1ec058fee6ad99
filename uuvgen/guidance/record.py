"""What a flight leaves in the artefact: the expanded plan (root attributes) and the
guidance's view at every tick (``/guidance``, written by ``uuvgen.io.guidance``)."""

from __future__ import annotations

import yaml

from uuvgen.guidance.plan import waypoint_item

#: /guidance datasets: name -> (Record field, units)
DATASETS = {
    "t": ("t", "s"),
    "waypoint": ("waypoint", "1"),
    "cross_track": ("cross_track", "m"),
    "along_track": ("along_track", "m"),
    "heading_target": ("heading_target", "rad"),
    "depth_target": ("depth_target", "m"),
}


def plan_yaml(flight) -> str:
    """The flown route as YAML waypoints (what ``uuvgen plan`` writes under ``waypoints``)."""
    return yaml.safe_dump({"waypoints": [waypoint_item(w) for w in flight.route]},
                          sort_keys=False, width=100)


def plan_attrs(flight) -> dict:
    """Root attributes of a flown route: the expanded plan, the autopilot period, the count."""
    return {"guidance_plan": plan_yaml(flight), "guidance_period_s": float(flight.period),
            "guidance_waypoints": len(flight.route)}
