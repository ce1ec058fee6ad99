"""Geodesy: ECEF <-> geodetic on WGS84, the local NED axes in ECEF, and a local tangent frame.

Positions on the ellipsoid are geodetic (lat, lon in rad, height h = -depth in m); ECEF is
Earth-centred Earth-fixed Cartesian, computed in extended precision (``np.longdouble``) so
that differences of ECEF points (local coordinates of a few km) keep sub-micrometre digits.

``LocalFrame`` is the tangent plane at an origin (lat0, lon0, depth0), one fixed Cartesian
frame with axes ENU (paired with an FLU body: REP-103, EuRoC, TUM) or NED (with an FRD body,
uuvgen's own). Points go through ECEF, so positions are exact Cartesian coordinates, and
orientations and velocities are expressed in that one fixed frame:
``C_b^w = C_e^w C_n^e(lat, lon) C_b^n``. Away from the origin the local level at the vehicle
and the tangent plane at the origin differ by the angle between their verticals (about
1 mrad per 6.4 km run) and by the meridian convergence; the conversion keeps both, as a pose
in one Cartesian frame must.

The axis changes between uuvgen's frames and the ENU/FLU world are proper rotations
(det = +1), so a rotation matrix C_b^n between uuvgen frames becomes
``C_b'^n' = T_n C_b^n T_b`` between the other frames.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvgen.nav import earth
from uuvgen.nav.rotation import apply, dcm_nb, euler_from_dcm

T_NED_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
"""ENU components of an NED vector (``v_enu = T_NED_ENU @ v_ned``); its own inverse."""

T_FRD_FLU = np.diag([1.0, -1.0, -1.0])
"""Forward-left-up components of an FRD vector (REP-103 body); its own inverse."""

WORLD_AXES = {"enu": "x east, y north, z up", "ned": "x north, y east, z down"}
BODY_OF_WORLD = {"enu": "flu", "ned": "frd"}
BODY_AXES = {"flu": "x forward, y left, z up", "frd": "x forward, y right, z down",
             "rfu": "x right, y forward, z up"}


_LD = np.longdouble  # extended precision where the hardware has it (x86: 64-bit mantissa)


def geodetic_to_ecef(lat, lon, h) -> np.ndarray:
    """ECEF (N, 3) in extended precision from geodetic lat, lon (rad) and height h (m)."""
    lat, lon, h = (np.asarray(x, dtype=_LD) for x in (lat, lon, h))
    s = np.sin(lat)
    n = _LD(earth.A_M) / np.sqrt(1 - _LD(earth.E2) * s * s)
    return np.stack([(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon),
                     (n * (1 - _LD(earth.E2)) + h) * s], -1)


def ecef_to_geodetic(xyz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Geodetic lat, lon (rad) and height (m) from ECEF (N, 3), iterated to convergence
    (fixed point on latitude; near the surface it converges by 1e-17 rad in four steps)."""
    xyz = np.asarray(xyz, dtype=_LD)
    x, y, z = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    a, e2 = _LD(earth.A_M), _LD(earth.E2)
    p = np.hypot(x, y)
    lon = np.arctan2(y, x)
    lat = np.arctan2(z, p * (1 - e2))
    for _ in range(8):
        s = np.sin(lat)
        n = a / np.sqrt(1 - e2 * s * s)
        h = p * np.cos(lat) + z * s - a * np.sqrt(1 - e2 * s * s)
        lat = np.arctan2(z, p * (1 - e2 * n / (n + h)))
    s = np.sin(lat)
    h = p * np.cos(lat) + z * s - a * np.sqrt(1 - e2 * s * s)
    return lat.astype(float), lon.astype(float), h.astype(float)


def dcm_en(lat, lon) -> np.ndarray:
    """C_n^e (N, 3, 3): the local NED axes at (lat, lon) as columns in ECEF."""
    lat = np.atleast_1d(np.asarray(lat, float))
    lon = np.atleast_1d(np.asarray(lon, float))
    sl, cl, so, co = np.sin(lat), np.cos(lat), np.sin(lon), np.cos(lon)
    c = np.empty((len(lat), 3, 3))
    c[:, :, 0] = np.column_stack([-sl * co, -sl * so, cl])     # north
    c[:, :, 1] = np.column_stack([-so, co, np.zeros_like(lat)])  # east
    c[:, :, 2] = np.column_stack([-cl * co, -cl * so, -sl])    # down
    return c


@dataclass(frozen=True)
class LocalFrame:
    """The tangent plane at an origin: a fixed Cartesian frame, axes ``enu`` or ``ned``.

    ``origin`` is (lat0, lon0 in rad, depth0 in m); the frame's origin is that point and its
    axes are the local east/north/up (or north/east/down) directions there.
    """

    lat0: float
    lon0: float
    depth0: float
    axes: str = "enu"

    @property
    def body(self) -> str:
        """The body frame paired with these world axes: FLU for ENU, FRD for NED."""
        return BODY_OF_WORLD[self.axes]

    def _t_world(self) -> np.ndarray:
        return T_NED_ENU if self.axes == "enu" else np.eye(3)

    def _t_body(self) -> np.ndarray:
        return T_FRD_FLU if self.body == "flu" else np.eye(3)

    def dcm_we(self) -> np.ndarray:
        """C_e^w (3, 3): ECEF components to world components."""
        return self._t_world() @ dcm_en(self.lat0, self.lon0)[0].T

    def dcm_wn(self, lat, lon) -> np.ndarray:
        """C_n^w (N, 3, 3): local NED at each point to world axes."""
        return np.einsum("ij,njk->nik", self.dcm_we(), dcm_en(lat, lon))

    def position(self, lat, lon, depth) -> np.ndarray:
        """World coordinates (N, 3) in m of geodetic points (depth positive down)."""
        e = geodetic_to_ecef(lat, lon, -np.asarray(depth, float))
        e0 = geodetic_to_ecef(self.lat0, self.lon0, -self.depth0)
        d = e - e0
        return (d @ self.dcm_we().astype(_LD).T).astype(float)

    def geodetic(self, p) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Geodetic (lat, lon, depth) of world coordinates (N, 3): the inverse of position."""
        e0 = geodetic_to_ecef(self.lat0, self.lon0, -self.depth0)
        e = np.asarray(p, dtype=_LD) @ self.dcm_we().astype(_LD) + e0
        lat, lon, h = ecef_to_geodetic(e)
        return lat, lon, -h

    def pose(self, lat, lon, att) -> np.ndarray:
        """C_b'^w (N, 3, 3): the target body frame (FLU or FRD) in world axes."""
        return self.dcm_wn(lat, lon) @ dcm_nb(att) @ self._t_body()

    def attitude(self, lat, lon, c_bw) -> np.ndarray:
        """uuvgen (roll, pitch, heading) from C_b'^w: the inverse of ``pose``."""
        c_nw = self.dcm_wn(lat, lon)
        c_bn = np.transpose(c_nw, (0, 2, 1)) @ np.asarray(c_bw) @ self._t_body()
        return euler_from_dcm(c_bn)

    def body_vec(self, v_frd: np.ndarray) -> np.ndarray:
        """FRD body components -> the target body frame's (its own inverse)."""
        return apply(self._t_body(), v_frd)

    def describe(self) -> dict:
        return {"axes": self.axes, "world": WORLD_AXES[self.axes], "body": self.body,
                "body_axes": BODY_AXES[self.body],
                "origin_lat_rad": float(self.lat0), "origin_lon_rad": float(self.lon0),
                "origin_lat_deg": float(np.degrees(self.lat0)),
                "origin_lon_deg": float(np.degrees(self.lon0)),
                "origin_depth_m": float(self.depth0),
                "origin_height_m": float(-self.depth0),
                "datum": "WGS84 tangent plane at the origin (positions through ECEF)"}
