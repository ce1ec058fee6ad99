"""GNSS at the surface: fixes of the antenna's position while it is out of the water.

Truth: the antenna's point (``lever_arm`` from the IMU, ``uuvgen.sensors.common.point_position``):
lat_a, lon_a and height h_a = -depth_a. A fix is made only while depth_a <= ``max_depth``
(a small positive value allows for waves over a surfaced antenna); otherwise the measured
values are NaN and ``fix`` is 0.

Measured: north and east errors e_N, e_E ~ N(0, sigma_h^2), up e_U ~ N(0, sigma_v^2), added
with the radii of curvature: lat~ = lat_a + e_N / (R_M + h), lon~ = lon_a + e_E / ((R_N + h)
cos lat), h~ = h_a + e_U. Streams: 0 horizontal (N, E), 1 vertical.
"""

from __future__ import annotations

import numpy as np

from uuvgen.config.sensors import GnssSpec
from uuvgen.sensors.common import (
    Dataset,
    SensorRecord,
    TruthRows,
    flag,
    offset_position,
    point_position,
    rng,
    timing_attrs,
)


def simulate(name: str, spec: GnssSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    lat_a, lon_a, depth_a = point_position(truth.lat, truth.lon, truth.depth, truth.att,
                                           spec.lever_arm)
    fix = depth_a <= spec.max_depth
    e = np.zeros((k, 3))
    if spec.horizontal_noise > 0:
        e[:, :2] = spec.horizontal_noise * rng(ctx.seed, name, 0).standard_normal((k, 2))
    if spec.vertical_noise > 0:
        e[:, 2] = -spec.vertical_noise * rng(ctx.seed, name, 1).standard_normal(k)  # down = -up
    lat, lon, depth = offset_position(lat_a, lon_a, depth_a, e)
    for a in (lat, lon, depth):
        a[~fix] = np.nan
    d = {
        "t": Dataset(truth.t + spec.latency, "s"),
        "t_valid": Dataset(truth.t, "s"),
        "lat": Dataset(lat, "rad"),
        "lon": Dataset(lon, "rad"),
        "height": Dataset(-depth, "m"),
        "lat_true": Dataset(lat_a, "rad"),
        "lon_true": Dataset(lon_a, "rad"),
        "height_true": Dataset(-depth_a, "m"),
        "fix": Dataset(flag(fix), "1"),
    }
    attrs = timing_attrs("gnss", spec)
    attrs.update(max_depth_m=float(spec.max_depth), horizontal_noise_m=float(spec.horizontal_noise),
                 vertical_noise_m=float(spec.vertical_noise))
    return SensorRecord(name, d, attrs)
