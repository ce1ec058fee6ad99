# issue 14's speed target: the REMUS-100-like DVL (5 Hz) and pressure sensor (1 Hz),
# and a USBL fix every 10 s. Values and sources: vehicles/sensors/remus100.yaml.
schema_version: 1
name: dvl-depth-usbl
source: vehicles/sensors/remus100.yaml (its DVL, pressure and USBL; USBL every 10
  s, range 4 km)
dvl:
  rate: 5 Hz
  offset: 0.1 s
  latency: 0.05 s
  lever_arm:
  - 0.40 m
  - 0.0 m
  - 0.15 m
  misalignment:
  - 0 deg
  - 0 deg
  - 45 deg
  beam_angle: 30 deg
  beam_noise: 0.004 m/s
  beam_bias: 0.0005 m/s
  scale_factor: 0.2 %
  beam_dropout_probability: 0.01
  min_altitude: 0.5 m
  max_altitude: 30 m
  altitude_noise: 0.05 m
pressure:
  rate: 1 Hz
  lever_arm:
  - -0.30 m
  - 0.0 m
  - 0.0 m
  atmosphere: 10.1325 dbar
  bias: 0.05 dbar
  noise: 0.01 dbar
  resolution: 0.002 dbar
usbl:
  rate: 0.1 Hz
  latency: 0.2 s
  lever_arm:
  - 0.2 m
  - 0.0 m
  - -0.10 m
  range_noise: 0.5 %
  noise_floor: 0.3 m
  sound_speed: 1500 m/s
  max_range: 4000 m
  dropout_probability: 0.05
  outlier_probability: 0.01
  outlier_noise: 20 m
