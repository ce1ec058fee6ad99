# A REMUS-100-like aiding suite: a 1.2 MHz four-beam Janus DVL, a strain-gauge pressure
# sensor, a USBL transponder and a GNSS antenna on the mast. Values and where they come from
# (data-sheet figures are quoted; where a figure is an engineer's reading of one, it says so):
#  - DVL: Teledyne RDI "DVL Frequently Asked Questions" (rdinstruments.com/nav_faq.html):
#    four beams at 90 deg azimuth, 30 deg from the vertical; the common "beam 3 at 45 deg
#    from forward" mount (so every beam measures along and across track) is the 45 deg yaw
#    below. Workhorse Navigator 1200 kHz data sheet: bottom track from 0.5 m to ~30 m
#    altitude, long-term accuracy +-0.2 % +-0.1 cm/s, single-ping std ~0.3 cm/s at 1 m/s
#    (read as a beam noise of 4 mm/s, a 0.2 % scale factor from the sound speed).
#  - Pressure: Sea-Bird Application Note 27Druck: GE Druck strain-gauge sensors, initial
#    accuracy 0.1 % of full scale; a 0-100 m (~100 dbar) range gives 0.1 dbar, read here as a
#    0.05 dbar bias and a 0.01 dbar noise at 1 Hz with 0.002 dbar resolution.
#  - USBL: a typical survey USBL (Sonardyne Ranger 2 / Kongsberg HiPAP class) states 0.1-0.5 %
#    of slant range (1 sigma); 0.5 % + 0.3 m, one fix every 4 s, 5 % dropouts, 1 % outliers
#    are this file's choice for a small-boat system.
#  - GNSS: a single-frequency receiver, 1.5 m horizontal and 3 m vertical 1-sigma, 1 Hz,
#    fixes while the mast antenna (0.3 m above the hull) is out of the water.
#  - LBL: the REMUS 100 navigates with 20-30 kHz LBL transponders (its original aiding, with
#    the DVL); 0.15 m range noise, 5 % lost replies, 1500 m range are this file's choice for
#    that class of system.
#  - Magnetometer: a tilt-compensated fluxgate compass (e.g. PNI TCM class: 0.3 deg heading
#    accuracy), 50 nT noise, a small uncompensated hard iron.
schema_version: 1
name: remus100
source: see the comments at the top of this file
dvl:
  rate: 5 Hz
  offset: 0.1 s
  latency: 0.05 s
  lever_arm: [0.40 m, 0.0 m, 0.15 m]
  misalignment: [0 deg, 0 deg, 45 deg]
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
  lever_arm: [-0.30 m, 0.0 m, 0.0 m]
  atmosphere: 10.1325 dbar
  bias: 0.05 dbar
  noise: 0.01 dbar
  resolution: 0.002 dbar
gnss:
  rate: 1 Hz
  lever_arm: [0.0 m, 0.0 m, -0.30 m]
  max_depth: 0.1 m
  horizontal_noise: 1.5 m
  vertical_noise: 3.0 m
usbl:
  rate: 0.25 Hz
  latency: 0.2 s
  lever_arm: [0.2 m, 0.0 m, -0.10 m]
  range_noise: 0.5 %
  noise_floor: 0.3 m
  sound_speed: 1500 m/s
  max_range: 2000 m
  dropout_probability: 0.05
  outlier_probability: 0.01
  outlier_noise: 20 m
lbl:
  rate: 0.1 Hz
  lever_arm: [0.2 m, 0.0 m, -0.10 m]
  range_noise: 0.15 m
  sound_speed: 1500 m/s
  max_range: 1500 m
  dropout_probability: 0.05
magnetometer:
  rate: 10 Hz
  lever_arm: [0.5 m, 0.0 m, 0.0 m]
  hard_iron: [200 nT, -150 nT, 100 nT]
  soft_iron: [[1.01, 0.005, 0.0], [0.005, 0.99, 0.0], [0.0, 0.0, 1.0]]
  noise: 50 nT
