# The paper's Table 3 hour with the aiding of issue 14's speed target: DVL at 5 Hz,
# depth at 1 Hz, USBL every 10 s (benchmarks/bench_navigate.py). Seabed 30 m (the run
# stays between 10 and 14 m deep), USBL transceiver at the start point.
schema_version: 1
name: table3-aided
vehicle: ../../vehicles/table2.yaml
imu: ../../vehicles/imu/paper-5.1.yaml
rate: 100 Hz
seed: 0
sensors: dvl-depth-usbl.yaml
date: 2026-06-15
seabed: {depth: 30 m}
acoustics:
  usbl: {lat: 30.6333 deg, lon: 120.2 deg}
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 10 m, heading: 89.25 deg, speed: 0 m/s}
segments:
  - {duration: 100 s, speed: 2.5 m/s, note: accelerating from 0 to 2.5 m/s}
  - {duration: 200 s, speed: 4.0 m/s, note: accelerating from 2.5 to 4.0 m/s}
  - {duration: 400 s, rudder: 10 deg, note: turn to starboard at 4.0 m/s}
  - {duration: 200 s, note: straight at 4.0 m/s}
  - {duration: 400 s, rudder: -30 deg, note: turn to port at 4.0 m/s}
  - {duration: 200 s, speed: 2.5 m/s, note: decelerating from 4.0 to 2.5 m/s}
  - {duration: 400 s, stern: -10 deg, note: dive at 2.5 m/s}
  - {duration: 200 s, stern: 10 deg, note: climb at 2.5 m/s}
  - {duration: 400 s, note: level at 2.5 m/s}
  - {duration: 200 s, speed: 4.0 m/s, note: accelerating from 2.5 to 4.0 m/s}
  - {duration: 500 s, rudder: 20 deg, note: turn to starboard at 4.0 m/s}
  - {duration: 200 s, stern: -3 deg, note: dive at 4.0 m/s}
  - {duration: 200 s, speed: 2.5 m/s, note: decelerating from 4.0 to 2.5 m/s}
