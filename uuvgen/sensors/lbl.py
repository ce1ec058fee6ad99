"""LBL: ranges from the vehicle's transducer to seabed transponders by two-way travel time.

The transponders are the mission's ``acoustics.lbl`` (lat, lon, depth each); the vehicle's
transducer is at ``lever_arm`` from the IMU. At each interrogation (validity time t_v) the
true range to transponder i is the straight line R_i between the two (WGS84 Earth-centred,
as the USBL's) and the true two-way travel time 2 R_i / c. Measured: R~_i = R_i + sigma n and
TWTT~_i = 2 R~_i / c; a reply is lost with ``dropout_probability`` and beyond ``max_range``
(NaN, ``valid`` 0). The vehicle's motion during the travel time (u R / c, ~1 m at 2 m/s and
750 m) is not modelled: both legs use the position at t_v. The sample is stamped
t_v + max_i TWTT_i + latency (when the last reply is in). Streams: 0 range noise, 1 dropouts.
"""

from __future__ import annotations

import numpy as np

from uuvgen.config.sensors import LblSpec
from uuvgen.sensors.common import Dataset, SensorRecord, TruthRows, flag, point_position, rng, timing_attrs
from uuvgen.sensors.usbl import slant_range


def simulate(name: str, spec: LblSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    sites = ctx.lbl_sites
    m = len(sites)
    lat_p, lon_p, depth_p = point_position(truth.lat, truth.lon, truth.depth, truth.att,
                                           spec.lever_arm)
    r = np.stack([slant_range(lat_p, lon_p, depth_p, np.full(k, s.lat), np.full(k, s.lon),
                              np.full(k, s.depth)) for s in sites], -1) if m else np.zeros((k, 0))
    meas = r.copy()
    if spec.range_noise > 0:
        meas = meas + spec.range_noise * rng(ctx.seed, name, 0).standard_normal((k, m))
    lost = rng(ctx.seed, name, 1).random((k, m)) < spec.dropout_probability \
        if spec.dropout_probability > 0 else np.zeros((k, m), bool)
    valid = ~lost & (r <= spec.max_range)
    meas[~valid] = np.nan
    twtt_true = 2.0 * r / spec.sound_speed
    cols = tuple(f"t{i + 1}" for i in range(m))
    d = {
        "t": Dataset(truth.t + (twtt_true.max(axis=1) if m else 0.0) + spec.latency, "s"),
        "t_valid": Dataset(truth.t, "s"),
        "range": Dataset(meas, "m", cols),
        "range_true": Dataset(r, "m", cols),
        "travel_time": Dataset(2.0 * meas / spec.sound_speed, "s", cols, "two-way"),
        "travel_time_true": Dataset(twtt_true, "s", cols, "two-way"),
        "valid": Dataset(flag(valid), "1", cols),
    }
    attrs = timing_attrs("lbl", spec)
    attrs.update(sound_speed_mps=float(spec.sound_speed),
                 transponders_lat_rad=np.array([s.lat for s in sites]),
                 transponders_lon_rad=np.array([s.lon for s in sites]),
                 transponders_depth_m=np.array([s.depth for s in sites]))
    return SensorRecord(name, d, attrs)
