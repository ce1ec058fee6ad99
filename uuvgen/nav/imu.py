"""Inverse mechanization: a trajectory -> the error-free IMU output (paper Sec. 4.1).

    f^n      = dV^n/dt + (2 omega_ie^n + omega_en^n) x V^n - g^n       (Eq. 37-38)
    f^b      = C_n^b f^n                                              (Eq. 39-41)
    omega_ib^b = omega_nb^b + C_n^b (omega_ie^n + omega_en^n)         (Eq. 42-43)

with g^n = [0, 0, g]. Evaluated at any instants; the increments over an interval are the
quadrature of these smooth functions in ``nav.synthesis`` (Gauss-Lobatto on interior nodes,
or the four-point rule on the samples), which is the exact inverse of a strapdown INS's
integration (manual: validation/index.md). C_n^b = (C_b^n)^T is applied component by
component (``kin.c``, ``rotation.dcm_nb_parts``).
"""

from __future__ import annotations

import numpy as np

from uuvgen.nav import earth
from uuvgen.nav.kinematics import BodyKinematics


def earth_terms(lat: np.ndarray, height_m: np.ndarray, gravity_model: str,
                gravity_constant: float) -> tuple[np.ndarray, ...]:
    """(cos L, sin L, tan L, R_M + h, R_N + h, g) at positions; slowly varying, so they may
    be interpolated between samples (manual: model/index.md)."""
    r_m, r_n = earth.radii(lat)
    return (np.cos(lat), np.sin(lat), np.tan(lat), r_m + height_m, r_n + height_m,
            earth.gravity_down(lat, height_m, gravity_model, gravity_constant))


def ideal_imu(kin: BodyKinematics, terms: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(rate_ib_b (n,3) rad/s, specific force f_b (n,3) m/s^2) at instants with ``kin`` and
    the Earth ``terms`` of ``earth_terms`` there."""
    c = kin.c
    vn, ve, vd = kin.vel_n
    cl, sl, tl, rm_h, rn_h, g = terms
    w_ie = (earth.OMEGA_IE * cl, 0.0, -earth.OMEGA_IE * sl)
    w_en = (ve / rn_h, -vn / rm_h, -ve * tl / rn_h)
    w_in = (w_ie[0] + w_en[0], w_en[1], w_ie[2] + w_en[2])
    a = (2 * w_ie[0] + w_en[0], w_en[1], 2 * w_ie[2] + w_en[2])  # 2 w_ie + w_en
    fn = (
        kin.dvel_n[0] + a[1] * vd - a[2] * ve,
        kin.dvel_n[1] + a[2] * vn - a[0] * vd,
        kin.dvel_n[2] + a[0] * ve - a[1] * vn - g,
    )
    n = np.shape(vn)[0]
    rate_ib = np.empty((n, 3))
    f_b = np.empty((n, 3))
    for i in range(3):  # C_n^b = (C_b^n)^T: component i sums column i of C_b^n
        rate_ib[:, i] = kin.rate_nb_b[i] + c[0][i] * w_in[0] + c[1][i] * w_in[1] + c[2][i] * w_in[2]
        f_b[:, i] = c[0][i] * fn[0] + c[1][i] * fn[1] + c[2][i] * fn[2]
    return rate_ib, f_b
