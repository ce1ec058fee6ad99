"""Per-sample errors, hit rate and RMSE (Table 4), and the improvement table (Table 5).

Errors, candidate minus reference, SI inside:

- ``heading``, ``roll``, ``pitch``: angle difference wrapped to [-pi, pi) (so 359 deg vs
  1 deg is a 2 deg error);
- ``velocity``: difference of the speeds, ``|vel_n|`` (the norm of the NED velocity);
- ``horizontal``: the distance (>= 0) between the two lat/lon points on the WGS84
  ellipsoid, by Gauss's mid-latitude formula to third order, with the radii of curvature
  R_M, R_N at each pair's mean latitude phi_m::

      north = R_M dphi cos(dlambda/2) (1 + (dlambda cos phi_m)^2 / 12)
      east  = R_N cos(phi_m) dlambda (1 - (dlambda sin phi_m)^2 / 24)
      d     = hypot(north, east)

  Against Vincenty's geodesic (test_evaluate checks it) it is within 0.03 mm up to 10 km
  apart, 0.2 mm at 20 km, 3 mm at 50 km, at any latitude up to 75 deg: exact for any
  error band that matters, and vectorised (no iteration);
- ``depth``: difference in metres;
- ``roll_rate``, ``pitch_rate``, ``yaw_rate``: differences of the body rates p, q, r.

Hit rate = share of samples with |error| <= threshold; RMSE = sqrt(mean(error^2)).
Improvement of a first candidate over another (Table 5): reliability = difference of hit
rates in percentage points; accuracy = (RMSE_other - RMSE_first) / RMSE_other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvgen.nav.rotation import wrap_pi  # re-exported: evaluate's angle differences
from uuvgen.units import RAD2DEG


@dataclass(frozen=True)
class Parameter:
    """A scored parameter: its label and category in Tables 4-5 and its display unit."""

    key: str
    label: str
    category: str
    unit: str          # display unit
    scale: float       # SI value * scale = display value


_DEG = RAD2DEG
PARAMETERS: dict[str, Parameter] = {
    p.key: p
    for p in (
        Parameter("heading", "heading", "attitude", "deg", _DEG),
        Parameter("roll", "roll", "attitude", "deg", _DEG),
        Parameter("pitch", "pitch", "attitude", "deg", _DEG),
        Parameter("velocity", "velocity", "velocity", "m/s", 1.0),
        Parameter("horizontal", "lat/lon", "position", "m", 1.0),
        Parameter("depth", "depth", "position", "m", 1.0),
        Parameter("roll_rate", "roll rate", "angular rate", "deg/s", _DEG),
        Parameter("pitch_rate", "pitch rate", "angular rate", "deg/s", _DEG),
        Parameter("yaw_rate", "yaw rate", "angular rate", "deg/s", _DEG),
    )
}
TABLE4 = ("heading", "roll", "pitch", "velocity", "horizontal", "depth")
RATES = ("roll_rate", "pitch_rate", "yaw_rate")
SI_UNITS = {"heading": "rad", "roll": "rad", "pitch": "rad", "velocity": "m/s",
            "horizontal": "m", "depth": "m", "roll_rate": "rad/s", "pitch_rate": "rad/s",
            "yaw_rate": "rad/s"}


@dataclass(frozen=True)
class Score:
    """Hit rate (share, 0..1) and RMSE (SI) of one parameter."""

    hit_rate: float
    rmse: float


@dataclass(frozen=True)
class Improvement:
    """Table 5 row: reliability in percentage points; accuracy as a share (None if the
    other's RMSE is 0)."""

    reliability_pp: float
    accuracy: float | None


def horizontal_distance(lat1, lon1, lat2, lon2) -> np.ndarray:
    """Distance (m) between geodetic points on WGS84: Gauss's mid-latitude formula (module doc)."""
    from uuvgen.nav.earth import radii

    lat1, lat2 = np.asarray(lat1), np.asarray(lat2)
    lat_m = 0.5 * (lat1 + lat2)
    r_m, r_n = radii(lat_m)
    d_lon = wrap_pi(np.asarray(lon2) - lon1)
    cos_m, sin_m = np.cos(lat_m), np.sin(lat_m)
    d_north = r_m * (lat2 - lat1) * np.cos(0.5 * d_lon) * (1.0 + (d_lon * cos_m) ** 2 / 12.0)
    d_east = r_n * cos_m * d_lon * (1.0 - (d_lon * sin_m) ** 2 / 24.0)
    return np.hypot(d_north, d_east)


def errors(ref, cand, parameters) -> dict[str, np.ndarray]:
    """Per-sample errors (SI) of aligned ``cand`` against ``ref`` (``uuvgen.data.Nav`` s on the same times)."""
    out: dict[str, np.ndarray] = {}
    for key in parameters:
        if key in ("heading", "roll", "pitch"):
            j = ("roll", "pitch", "heading").index(key)
            out[key] = wrap_pi(cand.att[:, j] - ref.att[:, j])
        elif key == "velocity":
            out[key] = np.linalg.norm(cand.vel_n, axis=1) - np.linalg.norm(ref.vel_n, axis=1)
        elif key == "horizontal":
            out[key] = horizontal_distance(ref.lat, ref.lon, cand.lat, cand.lon)
        elif key == "depth":
            out[key] = cand.depth - ref.depth
        elif key in RATES:
            j = RATES.index(key)
            out[key] = cand.rate_b[:, j] - ref.rate_b[:, j]
        else:
            raise KeyError(f"unknown parameter {key!r}")
    return out


def hit_rate(error: np.ndarray, threshold: float) -> float:
    """Share of samples with |error| <= threshold."""
    return float(np.mean(np.abs(error) <= threshold))


def rmse(error: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(error))))


def score(errs: dict[str, np.ndarray], thresholds) -> dict[str, Score]:
    """Hit rate and RMSE of each parameter; ``thresholds`` has ``band(key)`` (SI)."""
    return {k: Score(hit_rate(e, thresholds.band(k)), rmse(e)) for k, e in errs.items()}


def improvement(first: dict[str, Score], other: dict[str, Score]) -> dict[str, Improvement]:
    """Table 5: the improvement of ``first`` over ``other``, parameter by parameter."""
    out = {}
    for key, a in first.items():
        b = other[key]
        acc = (b.rmse - a.rmse) / b.rmse if b.rmse > 0 else None
        out[key] = Improvement(100.0 * (a.hit_rate - b.hit_rate), acc)
    return out
