# The first 15 segments (1230 s) of the plan `uuvgen segment` inferred from REMUS trial G,
# window from 2000 s (/work/ref/base/test-plan.yaml of the walkthrough): every segment changes
# speed, turns and pitches a little, as inferred plans do. Yaw rates and pitches are targets, so
# the vehicle's gains do not enter the PSINS rendering.
schema_version: 1
name: trialg-excerpt
vehicle: ../../../vehicles/table2.yaml
rate: 10 Hz
seed: 0
start: {time: 2000.0 s, lat: 30.64366519 deg, lon: 120.19372299 deg, depth: 7.377 m, heading: 75.14 deg, speed: 2.55 m/s, roll: 1.322 deg, pitch: -0.06 deg}
segments:
  - {duration: 136.0 s, speed: 2.55300 m/s, yaw_rate: 1.171673 deg/s, pitch: -0.02007 deg}
  - {duration: 81.0 s, speed: 2.55420 m/s, yaw_rate: 0.017172 deg/s, pitch: 0.03624 deg}
  - {duration: 71.0 s, speed: 2.55418 m/s, yaw_rate: -0.001931 deg/s, pitch: -1.99368 deg}
  - {duration: 103.0 s, speed: 2.54918 m/s, yaw_rate: -2.608766 deg/s, pitch: -2.01061 deg}
  - {duration: 4.0 s, speed: 2.54963 m/s, yaw_rate: -2.598544 deg/s, pitch: 2.02330 deg}
  - {duration: 106.0 s, speed: 2.54882 m/s, yaw_rate: 2.718702 deg/s, pitch: 2.25809 deg}
  - {duration: 26.0 s, speed: 2.55366 m/s, yaw_rate: 0.057052 deg/s, pitch: 2.51785 deg}
  - {duration: 25.0 s, speed: 2.56476 m/s, yaw_rate: -0.000252 deg/s, pitch: -4.37223 deg}
  - {duration: 3.0 s, speed: 2.17209 m/s, yaw_rate: 0.005331 deg/s, pitch: -4.30906 deg}
  - {duration: 9.0 s, speed: 1.85630 m/s, yaw_rate: 0.006316 deg/s, pitch: -2.27372 deg}
  - {duration: 120.0 s, speed: 1.84213 m/s, yaw_rate: 0.001097 deg/s, pitch: -2.30223 deg}
  - {duration: 117.0 s, speed: 1.84225 m/s, yaw_rate: 0.001264 deg/s, pitch: 2.08832 deg}
  - {duration: 79.0 s, speed: 1.84018 m/s, yaw_rate: 1.327395 deg/s, pitch: 2.02683 deg}
  - {duration: 56.0 s, speed: 1.84024 m/s, yaw_rate: 1.324965 deg/s, pitch: -0.06057 deg}
  - {duration: 294.0 s, speed: 1.84239 m/s, yaw_rate: 0.002382 deg/s, pitch: -0.00471 deg}
