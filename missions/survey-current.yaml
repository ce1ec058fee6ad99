# A lawnmower in a cross current: six 800-m lines north and south, 50 m apart, at 1.5 m/s
# and 15 m depth, with a 0.3 m/s current setting east (across the lines). The autopilot
# crabs into the current it measures and its integral line-of-sight law takes the rest, so
# the lines are flown straight over ground (docs/guide/plan.md).
schema_version: 1
name: survey-current
vehicle: ../vehicles/table2.yaml
imu: ../vehicles/imu/tactical.yaml
rate: 100 Hz
seed: 3
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 0 m, heading: 0 deg, speed: 1.5 m/s}
current: {speed: 0.3 m/s, towards: 90 deg}
waypoints:
  - {north: 300 m, east: 0 m, speed: 1.5 m/s, depth: 15 m, note: dive on the way in}
patterns:
  - {type: lawnmower, north: 350 m, east: 0 m, heading: 0 deg, line_length: 800 m,
     spacing: 50 m, lines: 6, turn: starboard, speed: 1.5 m/s, depth: 15 m}
