# A lawnmower survey as an operator plans it: five 1200-m lines heading north and south,
# 50 m apart, stepping over to starboard, at 2 m/s and 20 m depth, from rest; flown by the
# guidance and autopilot (docs/guide/plan.md) with a tactical-grade IMU. `uuvgen plan`
# shows the waypoints it expands to.
schema_version: 1
name: lawnmower
vehicle: ../vehicles/table2.yaml
imu: ../vehicles/imu/tactical.yaml
rate: 100 Hz
seed: 1
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 20 m, heading: 0 deg, speed: 0 m/s}
patterns:
  - type: lawnmower
    heading: 0 deg
    line_length: 1200 m
    spacing: 50 m
    lines: 5
    turn: starboard
    speed: 2 m/s
    depth: 20 m
