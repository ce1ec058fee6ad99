# The side-by-side with pyins's feedback filter (benchmarks/bench_navigate_pyins.py): a DVL
# mounted on the IMU's axes at the IMU's point (pyins's BodyVelocity has neither a lever arm
# nor a mounting) with white beam noise only, and USBL fixes every 10 s without latency (pyins
# takes a fix as valid at its stamp); values from vehicles/sensors/remus100.yaml.
schema_version: 1
name: pyins-compare
source: vehicles/sensors/remus100.yaml, reduced to what pyins's measurement models express
dvl:
  rate: 5 Hz
  beam_angle: 30 deg
  beam_noise: 0.004 m/s
  min_altitude: 0.5 m
  max_altitude: 30 m
usbl:
  rate: 0.1 Hz
  range_noise: 0.5 %
  noise_floor: 0.3 m
  sound_speed: 1500 m/s
  max_range: 4000 m
