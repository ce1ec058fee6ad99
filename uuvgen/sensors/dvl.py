"""Doppler velocity log: four-beam Janus geometry, bottom and water track, bottom lock.

Frames. The DVL frame d is the body frame turned by the spec's ``misalignment`` (roll,
pitch, yaw, ZYX): C_d^b = C(misalignment), C_b^d its transpose; a yaw of 45 deg is the usual
"X" mount. The DVL's point is at ``lever_arm`` l from the IMU (body axes).

Truth (exact functions of one truth row):

    bottom track  v_bt^d = C_b^d (C_n^b v^n + omega_nb^b x l)          velocity over ground
    water track   v_wt^d = C_b^d (C_n^b (v^n - v_c^n) + omega_nb^b x l)  through the water

with v^n the velocity over ground (``/nav/vel_n``; it holds the vehicle's sway and heave
and the current) and v_c^n the current at the vehicle (``/nav/current_n``; zero without
one). The water track is that of the water at the vehicle (a water layer moving with the
local current).

Beams. Beam i (i = 1..4, azimuths 45, 135, 225, 315 deg from the DVL x axis, beam angle a
from its z axis, pointing down and out) has unit vector
b_i = [sin a cos az_i, sin a sin az_i, cos a] in d; the beam measures u_i = b_i . v^d.
Measured beams: u~_i = (1 + s) u_i + beta + sigma n_i, n_i ~ N(0, 1), each beam lost
(dropout) with probability p on each sample. The velocity is the least-squares solution of
the valid beams (exact with 3); fewer than 3 valid beams give no velocity (NaN).

Bottom lock: the DVL's altitude above the seabed, h = z_seabed(lat_d, lon_d) - depth_d
(vertical, at the DVL's point), must be within [min_altitude, max_altitude]; without lock
the bottom-track velocity and altitude are NaN (the water track goes on). Reported altitude
h~ = h + sigma_h n.

Streams (``uuvgen.sensors.common.rng``): 0 bottom-track beam noise, 1 dropouts,
2 altitude noise, 3 water-track beam noise.
"""

from __future__ import annotations

import math

import numpy as np

from uuvgen.config.sensors import DvlSpec
from uuvgen.nav.rotation import dcm_nb
from uuvgen.sensors.common import (
    Dataset,
    SensorRecord,
    TruthRows,
    euler_dcm,
    flag,
    point_position,
    rng,
    timing_attrs,
)

AZIMUTHS = np.radians([45.0, 135.0, 225.0, 315.0])
BEAMS = ("b1", "b2", "b3", "b4")
XYZ = ("x", "y", "z")


def beam_matrix(beam_angle: float) -> np.ndarray:
    """(4, 3) unit vectors of the four beams in the DVL frame."""
    s, c = math.sin(beam_angle), math.cos(beam_angle)
    return np.stack([s * np.cos(AZIMUTHS), s * np.sin(AZIMUTHS), np.full(4, c)], -1)


def dvl_velocity(truth: TruthRows, spec: DvlSpec, *, water: bool = False) -> np.ndarray:
    """The error-free bottom-track (or, with ``water``, water-track) velocity (K, 3) in the DVL
    frame (module docstring)."""
    vel = truth.vel_n - truth.current_n if water else truth.vel_n
    v_b = np.einsum("kji,kj->ki", dcm_nb(truth.att), vel)  # C_n^b v
    v_b = v_b + np.cross(truth.rate_b, np.asarray(spec.lever_arm, float))
    return v_b @ euler_dcm(spec.misalignment)  # rows: C_b^d v = (C_d^b)^T v


def solve_beams(beams: np.ndarray, valid: np.ndarray, mat: np.ndarray) -> np.ndarray:
    """Least-squares velocity (K, 3) from beam velocities (K, 4) where ``valid`` (K, 4) holds
    >= 3 beams; NaN elsewhere."""
    out = np.full((len(beams), 3), np.nan)
    code = valid.astype(np.int64) @ np.array([1, 2, 4, 8])
    for pattern in np.unique(code):
        use = np.array([(pattern >> i) & 1 for i in range(4)], bool)
        if use.sum() < 3:
            continue
        rows = code == pattern
        pinv = np.linalg.pinv(mat[use])
        out[rows] = beams[rows][:, use] @ pinv.T
    return out


def simulate(name: str, spec: DvlSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    mat = beam_matrix(spec.beam_angle)
    v_bt = dvl_velocity(truth, spec)
    v_wt = dvl_velocity(truth, spec, water=True)
    lat_d, lon_d, depth_d = point_position(truth.lat, truth.lon, truth.depth, truth.att,
                                           spec.lever_arm)
    alt_true = ctx.seabed.depth_at(lat_d, lon_d) - depth_d
    with np.errstate(invalid="ignore"):
        lock = (alt_true >= spec.min_altitude) & (alt_true <= spec.max_altitude)

    def measure(v, term):
        u = v @ mat.T
        m = (1.0 + spec.scale_factor) * u + spec.beam_bias
        if spec.beam_noise > 0:
            m = m + spec.beam_noise * rng(ctx.seed, name, term).standard_normal((k, 4))
        return u, m

    beams_true, beams = measure(v_bt, 0)
    water_true, water = measure(v_wt, 3)
    if spec.beam_dropout_probability > 0:
        valid = rng(ctx.seed, name, 1).random((k, 4)) >= spec.beam_dropout_probability
    else:
        valid = np.ones((k, 4), bool)
    n_valid = valid.sum(axis=1)
    vel = solve_beams(beams, valid, mat)
    vel[~lock] = np.nan
    water_vel = solve_beams(water, valid, mat)
    beams = np.where(valid & lock[:, None], beams, np.nan)
    water = np.where(valid, water, np.nan)
    alt = alt_true.copy()
    if spec.altitude_noise > 0:
        alt = alt + spec.altitude_noise * rng(ctx.seed, name, 2).standard_normal(k)
    alt[~lock] = np.nan
    t_valid = truth.t
    d = {
        "t": Dataset(t_valid + spec.latency, "s"),
        "t_valid": Dataset(t_valid, "s"),
        "vel": Dataset(vel, "m/s", XYZ, "dvl (bottom track, over ground)"),
        "vel_true": Dataset(v_bt, "m/s", XYZ, "dvl (bottom track, over ground)"),
        "water_vel": Dataset(water_vel, "m/s", XYZ, "dvl (water track, through the water)"),
        "water_vel_true": Dataset(v_wt, "m/s", XYZ, "dvl (water track, through the water)"),
        "beams": Dataset(beams, "m/s", BEAMS, "beam (bottom track)"),
        "beams_true": Dataset(beams_true, "m/s", BEAMS, "beam (bottom track)"),
        "water_beams": Dataset(water, "m/s", BEAMS, "beam (water track)"),
        "water_beams_true": Dataset(water_true, "m/s", BEAMS, "beam (water track)"),
        "altitude": Dataset(alt, "m"),
        "altitude_true": Dataset(alt_true, "m"),
        "bottom_lock": Dataset(flag(lock & (n_valid >= 3)), "1"),
        "beam_valid": Dataset(flag(valid), "1", BEAMS),
        "valid_beams": Dataset(n_valid.astype(np.uint8), "1"),
    }
    attrs = timing_attrs("dvl", spec)
    attrs.update(beam_angle_rad=float(spec.beam_angle),
                 beam_azimuths_rad=AZIMUTHS.copy(),
                 misalignment_rad=np.asarray(spec.misalignment, float),
                 seabed=ctx.seabed.kind)
    return SensorRecord(name, d, attrs)
