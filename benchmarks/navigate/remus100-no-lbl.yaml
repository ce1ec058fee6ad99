# The REMUS-100-like suite for the Table 3 accuracy runs of benchmarks/bench_navigate.py.
# Values and sources: vehicles/sensors/remus100.yaml.
schema_version: 1
name: remus100-no-lbl
source: vehicles/sensors/remus100.yaml without its LBL and GNSS (Table 3 never surfaces);
  USBL range 4 km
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
  rate: 0.25 Hz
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
magnetometer:
  rate: 10 Hz
  lever_arm:
  - 0.5 m
  - 0.0 m
  - 0.0 m
  hard_iron:
  - 200 nT
  - -150 nT
  - 100 nT
  soft_iron:
  - - 1.01
    - 0.005
    - 0.0
  - - 0.005
    - 0.99
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  noise: 50 nT
