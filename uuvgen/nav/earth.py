"""WGS84 Earth: radii of curvature, Earth rate, transport rate and gravity (vectorised)."""

from __future__ import annotations

import numpy as np

A_M = 6378137.0                      # WGS84 semi-major axis, m (NIMA TR8350.2)
F = 1.0 / 298.257223563              # WGS84 flattening (NIMA TR8350.2)
E2 = F * (2.0 - F)                   # first eccentricity squared
OMEGA_IE = 7.292115e-5               # Earth rotation rate, rad/s (WGS84)
G_PAPER = 9.8                        # constant gravity of the paper, m/s^2 (Sec. 5.1)
# Somigliana normal gravity (WGS84): gamma_e, k, and the free-air height terms.
GAMMA_E = 9.7803253359               # m/s^2 at the equator
K_SOMIGLIANA = 0.00193185265241
GM = 3.986004418e14                  # m^3/s^2
M_RATIO = OMEGA_IE**2 * A_M**2 * (A_M * (1 - F)) / GM


def radii(lat: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
    """Meridian R_M and prime-vertical R_N radii of curvature (m) at geodetic ``lat`` (rad)."""
    s2 = np.sin(lat) ** 2
    w = 1.0 - E2 * s2
    r_n = A_M / np.sqrt(w)
    r_m = r_n * (1.0 - E2) / w
    return r_m, r_n


def gravity_down(lat: np.ndarray, height_m: np.ndarray, model: str, constant: float) -> np.ndarray:
    """Gravity along NED down (m/s^2): ``constant`` or WGS84 normal gravity with height.

    The WGS84 value is Somigliana's formula with the second-order free-air correction
    (NIMA TR8350.2 Eq. 4-1 and 4-3); it includes the centrifugal term, as the plumb-bob
    gravity of the navigation equations must.
    """
    if model == "constant":
        return np.full(np.shape(lat), constant, dtype=float)
    s2 = np.sin(lat) ** 2
    g0 = GAMMA_E * (1 + K_SOMIGLIANA * s2) / np.sqrt(1 - E2 * s2)
    h = height_m
    return g0 * (1 - 2 / A_M * (1 + F + M_RATIO - 2 * F * s2) * h + 3 / A_M**2 * h * h)


def earth_rate_n(lat: np.ndarray) -> np.ndarray:
    """omega_ie^n = [W cos L, 0, -W sin L] (rad/s), shape (..., 3)."""
    lat = np.asarray(lat)
    return np.stack([OMEGA_IE * np.cos(lat), np.zeros_like(lat), -OMEGA_IE * np.sin(lat)], -1)


def transport_rate_n(lat, height_m, vel_n) -> np.ndarray:
    """omega_en^n = [vE/(R_N+h), -vN/(R_M+h), -vE tan L/(R_N+h)] (rad/s), Eq. 43."""
    r_m, r_n = radii(lat)
    vn, ve = vel_n[..., 0], vel_n[..., 1]
    rn_h = r_n + height_m
    return np.stack([ve / rn_h, -vn / (r_m + height_m), -ve * np.tan(lat) / rn_h], -1)
