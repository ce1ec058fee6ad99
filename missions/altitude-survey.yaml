# Altitude following over a sloping seabed: a racetrack of two 1500-m legs 200 m apart,
# flown 8 m above a seabed that deepens 1 % to the north and shoals 0.5 % to the east
# (40 m deep at the start), at 1.8 m/s; the depth autopilot holds the altitude the DVL
# would see (docs/guide/plan.md).
schema_version: 1
name: altitude-survey
vehicle: ../vehicles/table2.yaml
imu: ../vehicles/imu/tactical.yaml
rate: 100 Hz
seed: 4
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 30 m, heading: 0 deg, speed: 1.8 m/s}
seabed: {depth: 40 m, slope_north: 1 %, slope_east: -0.5 %}
patterns:
  - {type: racetrack, heading: 0 deg, length: 1500 m, width: 200 m, laps: 1,
     turn: starboard, speed: 1.8 m/s, altitude: 8 m}
