# A short survey with every aiding sensor: a surface run with GNSS, a dive to a plane
# seabed, two survey legs with a turn (DVL bottom lock, USBL fixes from a ship, LBL ranges,
# depth, magnetometer), a climb back to the surface and GNSS again. A 0.2 m/s current sets to the
# east. The paper's vehicle (Table 2) with the REMUS-100-like suite.
schema_version: 1
name: survey
vehicle: ../vehicles/table2.yaml
imu: ../vehicles/imu/paper-5.1.yaml
sensors: ../vehicles/sensors/remus100.yaml
rate: 100 Hz
seed: 0
date: 2026-06-15
start: {lat: 30.6333 deg, lon: 120.2 deg, depth: 0 m, heading: 90 deg, speed: 2.5 m/s}
current: {speed: 0.2 m/s, towards: 90 deg}
seabed: {depth: 40 m, slope_north: 0.5 %, slope_east: -0.2 %}
acoustics:
  usbl:
    track:
      - {time: 0 s, lat: 30.6330 deg, lon: 120.2000 deg}
      - {time: 1200 s, lat: 30.6330 deg, lon: 120.2300 deg}
  lbl:
    - {lat: 30.6340 deg, lon: 120.2050 deg, depth: 39 m}
    - {lat: 30.6300 deg, lon: 120.2150 deg, depth: 40 m}
    - {lat: 30.6360 deg, lon: 120.2200 deg, depth: 40 m}
segments:
  - {duration: 120 s, note: on the surface (GNSS)}
  - {duration: 100 s, pitch: -6 deg, note: dive}
  - {duration: 300 s, note: survey leg}
  - {duration: 150 s, rudder: 20 deg, note: turn to starboard}
  - {duration: 300 s, note: survey leg}
  - {duration: 100 s, pitch: 6 deg, note: climb}
  - {duration: 130 s, note: on the surface (GNSS)}
