"""USBL: fixes of the vehicle's transponder by a surface transceiver.

Geometry. The transceiver is at the mission's ``acoustics.usbl``: fixed, or on a ship track
(linear in lat, lon, depth between the track's points, held beyond its ends). The
transponder is at ``lever_arm`` from the IMU. The slant range R is the straight-line distance
between the two in WGS84 Earth-centred coordinates (``uuvgen.sensors.common.ecef``).

Timing. A fix is the vehicle's position at its validity time t_v (the transponder's reply);
the interrogation left the transceiver at t_v - R/c and the reply arrives at t_v + R/c, so
the fix is stamped t = t_v + R/c + latency (c = ``sound_speed``); ``travel_time`` is the
two-way 2R/c.

Errors. Per NED axis, e ~ N(0, sigma^2) with sigma = ``range_noise`` * R + ``noise_floor``;
with probability ``outlier_probability`` a fix is an outlier, with an extra N(0,
``outlier_noise``^2) per axis; with probability ``dropout_probability`` (and always beyond
``max_range``) a ping gives no fix (NaN, ``valid`` 0). The measured position is the true one
moved by e (``offset_position``). Streams: 0 noise, 1 dropouts, 2 outlier draws,
3 outlier noise.
"""

from __future__ import annotations

import numpy as np

from uuvgen.config.sensors import UsblSite, UsblSpec
from uuvgen.sensors.common import (
    Dataset,
    SensorRecord,
    TruthRows,
    ecef,
    flag,
    offset_position,
    point_position,
    rng,
    timing_attrs,
)


def transceiver_position(site: UsblSite, t_rel: np.ndarray) -> tuple[np.ndarray, ...]:
    """(lat, lon, depth) of the transceiver at times ``t_rel`` (s after the mission start)."""
    t_rel = np.asarray(t_rel, float)
    if site.track is None:
        ones = np.ones_like(t_rel)
        return float(site.lat) * ones, float(site.lon) * ones, float(site.depth) * ones  # type: ignore[arg-type]
    times = np.array([p.time for p in site.track])
    return tuple(np.interp(t_rel, times, np.array([getattr(p, f) for p in site.track]))
                 for f in ("lat", "lon", "depth"))


def slant_range(lat1, lon1, depth1, lat2, lon2, depth2) -> np.ndarray:
    """Straight-line distance (m) between two geodetic points (WGS84 ECEF)."""
    return np.linalg.norm(ecef(lat1, lon1, depth1) - ecef(lat2, lon2, depth2), axis=-1)


def simulate(name: str, spec: UsblSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    lat_p, lon_p, depth_p = point_position(truth.lat, truth.lon, truth.depth, truth.att,
                                           spec.lever_arm)
    lat_s, lon_s, depth_s = transceiver_position(ctx.usbl_site, truth.t - ctx.t0)
    r = slant_range(lat_p, lon_p, depth_p, lat_s, lon_s, depth_s)
    sigma = spec.range_noise * r + spec.noise_floor
    e = sigma[:, None] * rng(ctx.seed, name, 0).standard_normal((k, 3))
    outlier = rng(ctx.seed, name, 2).random(k) < spec.outlier_probability \
        if spec.outlier_probability > 0 else np.zeros(k, bool)
    if spec.outlier_noise > 0:
        e = e + outlier[:, None] * spec.outlier_noise * rng(ctx.seed, name, 3).standard_normal((k, 3))
    dropped = rng(ctx.seed, name, 1).random(k) < spec.dropout_probability \
        if spec.dropout_probability > 0 else np.zeros(k, bool)
    valid = ~dropped & (r <= spec.max_range)
    lat, lon, depth = offset_position(lat_p, lon_p, depth_p, e)
    for a in (lat, lon, depth):
        a[~valid] = np.nan
    one_way = r / spec.sound_speed
    d = {
        "t": Dataset(truth.t + one_way + spec.latency, "s"),
        "t_valid": Dataset(truth.t, "s"),
        "lat": Dataset(lat, "rad"),
        "lon": Dataset(lon, "rad"),
        "depth": Dataset(depth, "m"),
        "lat_true": Dataset(lat_p, "rad"),
        "lon_true": Dataset(lon_p, "rad"),
        "depth_true": Dataset(depth_p, "m"),
        "range_true": Dataset(r, "m"),
        "sigma": Dataset(sigma, "m"),
        "travel_time": Dataset(2.0 * one_way, "s"),
        "transceiver_lat": Dataset(np.asarray(lat_s, float), "rad"),
        "transceiver_lon": Dataset(np.asarray(lon_s, float), "rad"),
        "transceiver_depth": Dataset(np.asarray(depth_s, float), "m"),
        "valid": Dataset(flag(valid), "1"),
        "outlier": Dataset(flag(outlier & valid), "1"),
    }
    attrs = timing_attrs("usbl", spec)
    attrs.update(sound_speed_mps=float(spec.sound_speed),
                 transceiver="track" if ctx.usbl_site.track is not None else "fixed")
    return SensorRecord(name, d, attrs)
