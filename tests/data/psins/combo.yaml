# Every branch of the plan -> trjsegment mapping (docs/model/psins.md), for the PSINS golden
# test: a start with roll and pitch (turns at a pitch become 'user' rows), speed changes with
# turns and climbs, a segment shorter than its ramps, one too short for any, heading across north.
schema_version: 1
name: psins-combo
vehicle: ../../../vehicles/table2.yaml
rate: 10 Hz
seed: 0
start: {time: 1000 s, lat: 45 deg, lon: -3 deg, depth: 20 m, heading: 350 deg, speed: 1.5 m/s,
        roll: 2 deg, pitch: 1 deg}
segments:
  - {duration: 60 s, speed: 2.0 m/s, note: accelerate only}
  - {duration: 80 s, speed: 2.5 m/s, yaw_rate: -1.5 deg/s, note: faster while turning to port at the start pitch}
  - {duration: 70 s, pitch: -5 deg, yaw_rate: 2 deg/s, note: diving turn to starboard}
  - {duration: 50 s, speed: 1.8 m/s, pitch: 4 deg, note: slower while climbing}
  - {duration: 3 s, speed: 2.2 m/s, yaw_rate: 1 deg/s, pitch: 2 deg, note: shorter than its ramps}
  - {duration: 0.2 s, yaw_rate: 1 deg/s, note: too short for a ramp}
  - {duration: 100 s, pitch: 1 deg, note: the pitch it has}
  - {duration: 80 s, rudder: 15 deg, note: turn at the start pitch}
  - {duration: 156.8 s, note: straight}
