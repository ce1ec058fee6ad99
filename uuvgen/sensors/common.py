"""What every aiding sensor shares: the truth rows it samples, its schedule, its random
streams, the position of its mounting point, and the record it returns.

Time. The truth of a run is known at its sample times t0 + j dt (``/nav/t``). A sensor of
rate f, start offset o and latency L is valid at the truth samples nearest to
t0 + o + k / f (k = 0, 1, ... while within the run), so every error-free measurement is an
exact function of one truth row; its time stamp is that time plus L (plus, for acoustic
fixes, the travel time). With dt = 10 ms the validity times are within 5 ms of the nominal
ones; a rate above the truth rate is refused.

Random streams. Sensor ``name`` draws term j from ``numpy.random.Generator(PCG64)`` seeded
by ``SeedSequence(seed, spawn_key=(2, crc32(name), j))``. The IMU's streams are spawn keys
(0, j) and (1, j) (``uuvgen.nav.errors``), so adding, removing or changing a sensor leaves
the IMU noise of the same seed unchanged, and every other sensor's too.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.nav import earth
from uuvgen.nav.rotation import dcm_nb

AIDING_STREAM = 2
"""First spawn-key element of every aiding sensor's random streams (IMU: 0 and 1)."""


@dataclass(frozen=True)
class TruthRows:
    """The truth at the rows a suite samples (SI; ``rows`` index /nav)."""

    rows: np.ndarray        # (K,) int, increasing
    t: np.ndarray           # (K,) s
    lat: np.ndarray         # (K,) rad
    lon: np.ndarray         # (K,) rad
    depth: np.ndarray       # (K,) m
    att: np.ndarray         # (K, 3) rad
    vel_n: np.ndarray       # (K, 3) m/s over ground
    vel_b: np.ndarray       # (K, 3) m/s through the water
    rate_b: np.ndarray      # (K, 3) rad/s, omega_nb^b
    current_n: np.ndarray   # (K, 3) m/s (zeros without a current)

    def take(self, rows: np.ndarray) -> TruthRows:
        """The subset at ``rows`` (each one of ``self.rows``)."""
        pos = np.searchsorted(self.rows, rows)
        return TruthRows(*(getattr(self, f)[pos] for f in self.__dataclass_fields__))


@dataclass(frozen=True)
class Dataset:
    data: np.ndarray
    units: str
    columns: tuple[str, ...] | None = None
    frame: str | None = None


@dataclass
class SensorRecord:
    """One sensor's output: its datasets (``t`` first) and group attributes."""

    name: str
    datasets: dict[str, Dataset]
    attrs: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.datasets[key].data

    @property
    def samples(self) -> int:
        return int(len(self.datasets["t"].data))


def schedule(rate: float, offset: float, t_rel_end: float, dt: float, n_rows: int) -> np.ndarray:
    """Truth rows nearest to offset + k / rate (s after the start), k = 0, 1, ... within the run."""
    if offset > t_rel_end:
        return np.zeros(0, dtype=np.int64)
    k = np.arange(int(np.floor((t_rel_end - offset) * rate + 1e-9)) + 1)
    rows = np.rint((offset + k / rate) / dt).astype(np.int64)
    rows = rows[(rows >= 0) & (rows < n_rows)]
    return np.unique(rows)


def rng(seed: int, name: str, term: int) -> np.random.Generator:
    """The random stream of term ``term`` of sensor ``name`` (module docstring)."""
    key = (AIDING_STREAM, zlib.crc32(name.encode()), term)
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=key)))


def euler_dcm(angles) -> np.ndarray:
    """C_s^b (3, 3) of a sensor frame s whose roll, pitch, yaw in the body are ``angles``."""
    return dcm_nb(np.asarray(angles, float))


def lever_ned(att: np.ndarray, lever) -> np.ndarray:
    """C_b^n l (K, 3): the lever arm ``l`` (body, m) in NED."""
    return np.einsum("kij,j->ki", dcm_nb(att), np.asarray(lever, float))


def point_position(lat, lon, depth, att, lever) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geodetic position (lat, lon rad; depth m) of the point at ``lever`` (body, m) from the IMU:
    the NED offset d = C_b^n l added with the radii of curvature at the IMU,
    lat + d_N / (R_M + h), lon + d_E / ((R_N + h) cos lat), depth + d_D (h = -depth; the
    neglected curvature terms are below 1e-11 m for a lever arm of metres)."""
    d = lever_ned(att, lever)
    return offset_position(lat, lon, depth, d)


def offset_position(lat, lon, depth, d_ned) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The position ``d_ned`` (K, 3) m from (lat, lon, depth), first order in |d| / R."""
    r_m, r_n = earth.radii(lat)
    h = -np.asarray(depth, float)
    return (lat + d_ned[:, 0] / (r_m + h), lon + d_ned[:, 1] / ((r_n + h) * np.cos(lat)),
            depth + d_ned[:, 2])


def ecef(lat, lon, depth) -> np.ndarray:
    """WGS84 Earth-centred Earth-fixed coordinates (K, 3) m of geodetic lat, lon (rad), depth (m)."""
    lat = np.asarray(lat, float)
    lon = np.asarray(lon, float)
    h = -np.asarray(depth, float)
    _, r_n = earth.radii(lat)
    c = np.cos(lat)
    return np.stack([(r_n + h) * c * np.cos(lon), (r_n + h) * c * np.sin(lon),
                     (r_n * (1.0 - earth.E2) + h) * np.sin(lat)], -1)


def stamps(t_valid: np.ndarray, latency: float) -> np.ndarray:
    return t_valid + latency


def flag(mask: np.ndarray) -> np.ndarray:
    return np.asarray(mask, dtype=np.uint8)


def timing_attrs(kind: str, spec) -> dict[str, Any]:
    """Group attributes every sensor has; ``spec_json`` is its spec with units (as parsed)."""
    import json

    return {"kind": kind, "rate_hz": float(spec.rate), "offset_s": float(spec.offset),
            "latency_s": float(spec.latency), "lever_arm_m": np.asarray(spec.lever_arm, float),
            "spec_json": json.dumps(spec.model_dump(mode="json"))}
