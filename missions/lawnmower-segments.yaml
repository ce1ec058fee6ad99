# The lawnmower in the paper's segment form (timed commands): five 600-s legs 180 deg apart,
# joined by 90-deg turns at a steady yaw rate of 1 deg/s (90 s each), at 2 m/s and 20 m depth;
# tactical-grade IMU. The segmentation tests recover its switches; lawnmower.yaml is the
# same survey as an operator plans it (waypoints).
schema_version: 1
name: lawnmower-segments
vehicle: ../vehicles/table2.yaml
imu: ../vehicles/imu/tactical.yaml
rate: 100 Hz
seed: 1
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 20 m, heading: 0 deg, speed: 0 m/s}
segments:
  - {duration: 120 s, speed: 2.0 m/s, note: accelerate}
  - {duration: 600 s, note: leg 1 north}
  - {duration: 90 s, yaw_rate: 1 deg/s}
  - {duration: 90 s, yaw_rate: 1 deg/s}
  - {duration: 600 s, note: leg 2 south}
  - {duration: 90 s, yaw_rate: -1 deg/s}
  - {duration: 90 s, yaw_rate: -1 deg/s}
  - {duration: 600 s, note: leg 3 north}
  - {duration: 90 s, yaw_rate: 1 deg/s}
  - {duration: 90 s, yaw_rate: 1 deg/s}
  - {duration: 600 s, note: leg 4 south}
  - {duration: 120 s, speed: 0 m/s, note: stop}
