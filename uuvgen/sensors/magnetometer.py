"""Magnetometer and compass heading from the World Magnetic Model.

Model: WMM2025 through ``pygeomag`` (pure Python, ships the NOAA/NGA coefficient files, no
other dependency). WMM rather than IGRF (``ppigrf``): the WMM is the model navigation
systems and compasses use (the US/UK defence standard, built into every GNSS receiver's
declination), and pygeomag needs nothing beyond the standard library (ppigrf needs pandas).

Earth field. B^n (north, east, down; T) at the vehicle's latitude, longitude and height
(-depth, held at >= -1 km, the model's floor) on the mission's ``date`` (default 2025-01-01).
pygeomag costs ~1 ms per point, so the model is evaluated at anchor samples at most
``ANCHOR_S`` (10 s) apart (and at the last sample) and linearly interpolated in time in
between: within 0.1 nT of the model (2e-6 of the field; tested), far below any sensor's noise.
``field_n`` keeps the B^n used, so the truth below is exact in it.

Truth: m = C_b^m C_n^b B^n in the sensor frame (``misalignment``: its roll, pitch, yaw in
the body). Measured: m~ = S m + h + sigma n (soft iron S, hard iron h, noise sigma).

Heading. The compass levels the measured field with the true roll and pitch:
m_l = C(roll, pitch, 0) C_m^b m~, and gives the magnetic heading atan2(-m_l,y, m_l,x) and the
true heading = magnetic + declination D (D = atan2(B_E, B_N) of the model); error free, it
equals the vehicle's heading exactly. ``heading`` in [0, 2 pi). Streams: 0 noise.
"""

from __future__ import annotations

import math

import numpy as np

from uuvgen.config.sensors import MagnetometerSpec
from uuvgen.nav.rotation import dcm_nb
from uuvgen.sensors.common import Dataset, SensorRecord, TruthRows, euler_dcm, rng, timing_attrs

ANCHOR_S = 10.0
COEFFICIENTS = "wmm/WMM_2025.COF"
MODEL_NAME = "WMM2025 (pygeomag)"
XYZ = ("x", "y", "z")
NED = ("north", "east", "down")


def wmm_field(lat, lon, depth, year: float) -> np.ndarray:
    """WMM2025 field (K, 3) NED in tesla at geodetic lat, lon (rad) and depth (m)."""
    from pygeomag import GeoMag

    gm = GeoMag(coefficients_file=COEFFICIENTS)
    out = np.empty((len(lat), 3))
    for i, (la, lo, de) in enumerate(zip(np.degrees(lat), np.degrees(lon), depth, strict=True)):
        lo = (lo + 180.0) % 360.0 - 180.0
        r = gm.calculate(glat=float(la), glon=float(lo), alt=max(-float(de) / 1000.0, -1.0),
                         time=year)
        out[i] = (r.x, r.y, r.z)
    return out * 1e-9


def check_date(year: float) -> str | None:
    """Why the WMM2025 cannot be used at decimal ``year``, or None."""
    if not 2025.0 <= year <= 2030.0:
        return f"the World Magnetic Model 2025 covers 2025-01-01 to 2029-12-31 (got {year:.2f})"
    return None


def earth_field(truth: TruthRows, year: float) -> np.ndarray:
    t = truth.t
    k = len(t)
    if k == 0:
        return np.zeros((0, 3))
    n_anchor = max(2, int(math.ceil((t[-1] - t[0]) / ANCHOR_S)) + 1)
    if n_anchor >= k:
        return wmm_field(truth.lat, truth.lon, truth.depth, year)
    idx = np.unique(np.rint(np.linspace(0, k - 1, n_anchor)).astype(int))
    b = wmm_field(truth.lat[idx], truth.lon[idx], truth.depth[idx], year)
    return np.stack([np.interp(t, t[idx], b[:, j]) for j in range(3)], -1)


def compass_heading(field_m: np.ndarray, att: np.ndarray, mount: np.ndarray,
                    declination: np.ndarray) -> np.ndarray:
    """True heading (K,) in [0, 2 pi) from sensor-frame fields, roll and pitch, declination."""
    m_b = field_m @ mount.T                        # C_m^b m
    level = att.copy()
    level[:, 2] = 0.0
    m_l = np.einsum("kij,kj->ki", dcm_nb(level), m_b)
    return np.mod(np.arctan2(-m_l[:, 1], m_l[:, 0]) + declination, 2.0 * np.pi)


def simulate(name: str, spec: MagnetometerSpec, truth: TruthRows, ctx) -> SensorRecord:
    k = len(truth.rows)
    b_n = earth_field(truth, ctx.year)
    mount = euler_dcm(spec.misalignment)           # C_m^b
    b_b = np.einsum("kji,kj->ki", dcm_nb(truth.att), b_n)
    m_true = b_b @ mount                            # rows: C_b^m b
    m = m_true @ np.asarray(spec.soft_iron, float).T + np.asarray(spec.hard_iron, float)
    if spec.noise > 0:
        m = m + spec.noise * rng(ctx.seed, name, 0).standard_normal((k, 3))
    decl = np.arctan2(b_n[:, 1], b_n[:, 0])
    d = {
        "t": Dataset(truth.t + spec.latency, "s"),
        "t_valid": Dataset(truth.t, "s"),
        "field": Dataset(m, "T", XYZ, "magnetometer"),
        "field_true": Dataset(m_true, "T", XYZ, "magnetometer"),
        "field_n": Dataset(b_n, "T", NED, "n (Earth field, WMM)"),
        "heading": Dataset(compass_heading(m, truth.att, mount, decl), "rad"),
        "heading_true": Dataset(np.mod(truth.att[:, 2], 2.0 * np.pi), "rad"),
        "declination": Dataset(decl, "rad"),
    }
    attrs = timing_attrs("magnetometer", spec)
    attrs.update(field_model=MODEL_NAME, decimal_year=float(ctx.year),
                 misalignment_rad=np.asarray(spec.misalignment, float))
    return SensorRecord(name, d, attrs)
