"""Pressure depth: sea pressure from depth by TEOS-10 (``gsw``), then bias, noise, quantisation.

Truth. At the sensor's point (``lever_arm`` from the IMU; depth_s, lat_s) the sea pressure is
p_sea = ``gsw.p_from_z(-depth_s, lat_s)`` (dbar; TEOS-10's 1-D pressure-height relation with
its latitude-dependent gravity, zero dynamic height), clipped at 0 above the surface. The
sensor reads the absolute pressure p = p_sea + p_atm (``atmosphere``; 0 for a gauge sensor).

Measured: p~ = Q(p + beta + sigma n), n ~ N(0, 1), Q rounding to a multiple of ``resolution``.

The depth a user computes from it (as a vehicle's software does) is
depth~ = -``gsw.z_from_p(p~ - p_atm, lat_s)``, with the same nominal atmosphere and the true
latitude; ``depth_true`` is depth_s itself. Pressures are kept in dbar, the unit of gsw and of
every oceanographic data sheet (1 dbar = 10 kPa).

Streams: 0 noise.
"""

from __future__ import annotations

import numpy as np

from uuvgen.config.sensors import PressureSpec
from uuvgen.sensors.common import Dataset, SensorRecord, TruthRows, point_position, rng, timing_attrs

PA_PER_DBAR = 1e4


def sea_pressure(depth, lat) -> np.ndarray:
    """TEOS-10 sea pressure (dbar) at ``depth`` (m, positive down) and latitude ``lat`` (rad)."""
    import gsw

    wet = np.maximum(np.asarray(depth, float), 0.0)  # above the surface: the atmosphere alone
    return np.asarray(gsw.p_from_z(-wet, np.degrees(lat)))


def depth_from_pressure(p_sea, lat) -> np.ndarray:
    """Depth (m) of sea pressure ``p_sea`` (dbar) at latitude ``lat`` (rad): -gsw.z_from_p."""
    import gsw

    return -np.asarray(gsw.z_from_p(np.asarray(p_sea, float), np.degrees(lat)))


def simulate(name: str, spec: PressureSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    lat_s, _, depth_s = point_position(truth.lat, truth.lon, truth.depth, truth.att, spec.lever_arm)
    atm = spec.atmosphere / PA_PER_DBAR
    p_true = sea_pressure(depth_s, lat_s) + atm
    p = p_true + spec.bias / PA_PER_DBAR
    if spec.noise > 0:
        p = p + spec.noise / PA_PER_DBAR * rng(ctx.seed, name, 0).standard_normal(k)
    if spec.resolution > 0:
        q = spec.resolution / PA_PER_DBAR
        p = np.rint(p / q) * q
    depth = depth_from_pressure(p - atm, lat_s)
    d = {
        "t": Dataset(truth.t + spec.latency, "s"),
        "t_valid": Dataset(truth.t, "s"),
        "pressure": Dataset(p, "dbar"),
        "pressure_true": Dataset(p_true, "dbar"),
        "depth": Dataset(depth, "m"),
        "depth_true": Dataset(depth_s, "m"),
        "lat": Dataset(lat_s, "rad"),
    }
    attrs = timing_attrs("pressure", spec)
    attrs.update(atmosphere_dbar=atm, equation_of_state="TEOS-10 (gsw.p_from_z / gsw.z_from_p)")
    return SensorRecord(name, d, attrs)
