# A low-cost aiding suite for a small AUV or a glider-class vehicle: a small DVL, a MEMS
# pressure sensor, a hobby-grade GNSS and a MEMS magnetometer. Sources:
#  - DVL: Water Linked DVL A50 documentation, "Range mode" (docs.waterlinked.com/dvl/
#    range-mode/): bottom lock from 0.05 m up to its maximum (50 m on its data sheet), update
#    2-15 Hz by altitude; its data sheet gives a long-term accuracy of +-1.01 % +-0.1 cm/s, read
#    as a 1 % scale factor and a 1 cm/s beam noise at 4 Hz; 4 beams, 22.5 deg.
#  - Pressure: a MEMS sensor of the TE MS5837-30BA class (0-30 bar, 0.2 mbar resolution,
#    +-50 mbar absolute accuracy): bias 0.05 bar = 0.5 dbar is its worst case; used here at
#    0.2 dbar, noise 0.003 dbar, resolution 0.002 dbar.
#  - GNSS: a u-blox M8-class receiver, 2.5 m CEP (about 2.1 m 1-sigma per axis), 5 m vertical.
#  - Magnetometer: a MEMS magnetometer (e.g. LIS3MDL class, ~300 nT rms noise) after a poor
#    field calibration: 2 uT of hard iron, 3 % soft iron.
#  - No USBL: a low-cost vehicle navigates without one.
schema_version: 1
name: low-cost
source: see the comments at the top of this file
dvl:
  rate: 4 Hz
  lever_arm: [0.20 m, 0.0 m, 0.10 m]
  misalignment: [0 deg, 0 deg, 45 deg]
  beam_angle: 22.5 deg
  beam_noise: 0.01 m/s
  scale_factor: 1 %
  beam_dropout_probability: 0.03
  min_altitude: 0.05 m
  max_altitude: 50 m
  altitude_noise: 0.1 m
pressure:
  rate: 5 Hz
  atmosphere: 10.1325 dbar
  bias: 0.2 dbar
  noise: 0.003 dbar
  resolution: 0.002 dbar
gnss:
  rate: 1 Hz
  lever_arm: [0.0 m, 0.0 m, -0.15 m]
  max_depth: 0.05 m
  horizontal_noise: 2.1 m
  vertical_noise: 5 m
magnetometer:
  rate: 10 Hz
  hard_iron: [2000 nT, -1500 nT, 800 nT]
  soft_iron: [[1.03, 0.01, 0.0], [0.01, 0.98, 0.005], [0.0, 0.005, 1.0]]
  noise: 300 nT
