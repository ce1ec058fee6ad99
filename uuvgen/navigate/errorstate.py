"""The error state of the reference filter and its linear dynamics (psi-angle form, NED).

Errors are *computed minus true* throughout:

    C~_b^n = (I - [phi x]) C_b^n        phi   attitude error, n frame (rad)
    dv     = v~^n - v^n                 (m/s), NED
    dr     = r~ - r                     (m), north, east, down at the vehicle
    db_g   = b^_g - b_g                 gyro bias estimate minus true (rad/s)
    db_a   = b^_a - b_a                 accelerometer bias estimate minus true (m/s^2)

and, when the IMU spec has a Gauss-Markov bias (bias instability with a correlation time),
a second bias block per sensor for it (the constant and turn-on parts stay random constants):
15 states, or 21. The INS integrates the increments minus the bias estimates, so its rate
error is -(db_g + db_g,GM) and its specific-force error -(db_a + db_a,GM).

Continuous dynamics (Titterton & Weston 2004, Sec. 12.3; Groves 2013, Sec. 14.2.4; the same
model as PSINS's ``kfft15``, written for NED and metres):

    phi'  = -w_in x phi + dw_in(dv, dr) + C_b^n db_g
    dv'   = f^n x phi - (2 w_ie + w_en) x dv - (2 dw_ie(dr) + dw_en(dv, dr)) x v
            - C_b^n db_a + dg(dr)
    dr'   = dv
    db'   = 0 (+ rate random walk),    db_GM' = -db_GM / Tc (+ its driving noise)

with dw_ie = [-W sin L, 0, -W cos L] dL, dw_en from w_en = [v_E/(R_N+h), -v_N/(R_M+h),
-v_E tan L/(R_N+h)], dL = dr_N / (R_M + h), and dg_D = 2 g dr_D / R for the normal-gravity
models (0 for the constant gravity the paper uses). Terms of relative size v/R in the
position-to-position block are dropped (1e-7 for a UUV).

Discretisation over an interval T with F held at the interval's state:
Phi = I + F T + (F T)^2 / 2 and Q_d = (Phi G Q G^T Phi^T + G Q G^T) T / 2 (trapezoid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.nav import earth

ATT = slice(0, 3)
VEL = slice(3, 6)
POS = slice(6, 9)
GYRO = slice(9, 12)
ACCEL = slice(12, 15)
GYRO_GM = slice(15, 18)
ACCEL_GM = slice(18, 21)
NAV = slice(0, 9)   # the navigation states scored by NEES

STATE_NAMES = ("phi_n", "phi_e", "phi_d", "dv_n", "dv_e", "dv_d", "dr_n", "dr_e", "dr_d",
               "dbg_x", "dbg_y", "dbg_z", "dba_x", "dba_y", "dba_z",
               "dbg_gm_x", "dbg_gm_y", "dbg_gm_z", "dba_gm_x", "dba_gm_y", "dba_gm_z")
STATE_UNITS = ("rad",) * 3 + ("m/s",) * 3 + ("m",) * 3 + ("rad/s",) * 3 + ("m/s^2",) * 3 \
    + ("rad/s",) * 3 + ("m/s^2",) * 3


def skew(v) -> np.ndarray:
    """[v x], the cross-product matrix."""
    x, y, z = v
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


@dataclass(frozen=True)
class ProcessNoise:
    """Power spectral densities of the IMU's random errors, per body axis (SI).

    ``arw`` (rad/s^0.5) and ``vrw`` (m/s^1.5) drive phi and dv; ``rrw`` (rad/s^1.5) and
    ``arrw`` (m/s^2.5) drive the constant bias blocks; the Gauss-Markov blocks have std
    ``gm_gyro``/``gm_accel`` and correlation times ``tc_gyro``/``tc_accel`` (s), driven by
    2 sigma^2 / Tc. A zero ``tc_*`` means no Gauss-Markov block (15 states)."""

    arw: np.ndarray
    vrw: np.ndarray
    rrw: np.ndarray
    arrw: np.ndarray
    gm_gyro: np.ndarray
    gm_accel: np.ndarray
    tc_gyro: np.ndarray
    tc_accel: np.ndarray

    def __post_init__(self):
        gm = bool(np.any(np.asarray(self.tc_gyro) > 0) or np.any(np.asarray(self.tc_accel) > 0))
        object.__setattr__(self, "gauss_markov", gm)
        object.__setattr__(self, "dim", 21 if gm else 15)

    gauss_markov: bool = False   # set from tc_* (not an argument)
    dim: int = 15


def earth_rates(lat: float, height_m: float, vel_n) -> tuple[np.ndarray, np.ndarray, float, float]:
    """w_ie^n, w_en^n (rad/s) and R_M + h, R_N + h (m) at a state (Python floats inside: this
    runs once per aiding epoch)."""
    sl, cl = math.sin(lat), math.cos(lat)
    wr = 1.0 - earth.E2 * sl * sl
    r_n = earth.A_M / math.sqrt(wr)
    r_m = r_n * (1.0 - earth.E2) / wr
    rmh, rnh = r_m + height_m, r_n + height_m
    w_ie = np.array([earth.OMEGA_IE * cl, 0.0, -earth.OMEGA_IE * sl])
    vn, ve = float(vel_n[0]), float(vel_n[1])
    w_en = np.array([ve / rnh, -vn / rmh, -ve * sl / cl / rnh])
    return w_ie, w_en, rmh, rnh


class ErrorModel:
    """F and G Q G^T of the error dynamics (module doc) for one IMU's noise; the constant
    blocks are built once, the state-dependent ones at each call."""

    def __init__(self, noise: ProcessNoise, gravity_gradient: float,
                 extra_q: tuple[float, ...] = ()):
        """``extra_q``: one entry per sensor-error state appended after the IMU's: the density
        of its random walk (its unit^2/s; 0 for a random constant)."""
        self.noise = noise
        self.dim = dim = noise.dim + len(extra_q)
        self.gravity_gradient = gravity_gradient
        f = np.zeros((dim, dim))
        f[POS, VEL] = np.eye(3)
        if noise.dim == 21:
            f[GYRO_GM, GYRO_GM] = np.diag(inverse_or_zero(noise.tc_gyro) * -1.0)
            f[ACCEL_GM, ACCEL_GM] = np.diag(inverse_or_zero(noise.tc_accel) * -1.0)
        self._f0 = f
        q = np.zeros((dim, dim))
        q[GYRO, GYRO] = np.diag(noise.rrw ** 2)
        q[ACCEL, ACCEL] = np.diag(noise.arrw ** 2)
        if noise.dim == 21:
            q[GYRO_GM, GYRO_GM] = np.diag(2.0 * noise.gm_gyro ** 2 * inverse_or_zero(noise.tc_gyro))
            q[ACCEL_GM, ACCEL_GM] = np.diag(2.0 * noise.gm_accel ** 2
                                            * inverse_or_zero(noise.tc_accel))
        # white noise equal on the three axes is invariant under C_b^n: C a^2 I C^T = a^2 I
        self._isotropic = bool(np.all(noise.arw == noise.arw[0]) and np.all(noise.vrw == noise.vrw[0]))
        if self._isotropic:
            q[ATT, ATT] = np.eye(3) * noise.arw[0] ** 2
            q[VEL, VEL] = np.eye(3) * noise.vrw[0] ** 2
        for j, qj in enumerate(extra_q):
            q[noise.dim + j, noise.dim + j] = qj
        self._q0 = q

    def system(self, lat: float, height_m: float, vel_n, c_bn: np.ndarray, f_n) -> np.ndarray:
        """F at a state: ``c_bn`` the computed C_b^n, ``f_n`` the specific force (m/s^2).
        Filled element by element (it runs once per epoch; small numpy products cost more
        than the arithmetic)."""
        sl, cl = math.sin(lat), math.cos(lat)
        wr = 1.0 - earth.E2 * sl * sl
        r_n = earth.A_M / math.sqrt(wr)
        rmh = r_n * (1.0 - earth.E2) / wr + height_m
        rnh = r_n + height_m
        vn, ve, vd = float(vel_n[0]), float(vel_n[1]), float(vel_n[2])
        w = earth.OMEGA_IE
        tl = sl / cl
        # w_in = w_ie + w_en and 2 w_ie + w_en
        wx, wy, wz = w * cl + ve / rnh, -vn / rmh, -w * sl - ve * tl / rnh
        ax, ay, az = 2 * w * cl + ve / rnh, -vn / rmh, -2 * w * sl - ve * tl / rnh
        # d w_in / d dr_N (through dL = dr_N / (R_M + h)): ie part (p), ie + en part (q)
        pie_x, pie_z = -w * sl / rmh, -w * cl / rmh
        pen_z = -ve / (rnh * cl * cl) / rmh
        f = self._f0.copy()
        f[0, 1], f[0, 2], f[1, 0], f[1, 2], f[2, 0], f[2, 1] = wz, -wy, -wz, wx, wy, -wx
        # phi' <- dv: m_v = [[0, 1/rnh, 0], [-1/rmh, 0, 0], [0, -tl/rnh, 0]]
        f[0, 4], f[1, 3], f[2, 4] = 1.0 / rnh, -1.0 / rmh, -tl / rnh
        f[0, 6], f[2, 6] = pie_x, pie_z + pen_z
        f[0:3, 9:12] = c_bn
        fx, fy, fz = float(f_n[0]), float(f_n[1]), float(f_n[2])
        f[3, 1], f[3, 2], f[4, 0], f[4, 2], f[5, 0], f[5, 1] = -fz, fy, fz, -fx, -fy, fx
        # dv' <- dv: [v x] m_v - [(2 w_ie + w_en) x]
        # [v x] = [[0, -vd, ve], [vd, 0, -vn], [-ve, vn, 0]]
        f[3, 3] = vd / rmh
        f[3, 4] = -ve * tl / rnh + az
        f[3, 5] = -ay
        f[4, 3] = -az
        f[4, 4] = vd / rnh + vn * tl / rnh
        f[4, 5] = ax
        f[5, 3] = ay - vn / rmh
        f[5, 4] = -ve / rnh - ax
        # dv' <- dr_N: [v x] (2 p_ie + p_en) e_N, with p = [x, 0, z] components
        qx, qz = 2.0 * pie_x, 2.0 * pie_z + pen_z
        f[3, 6] = ve * qz
        f[4, 6] = vd * qx - vn * qz
        f[5, 6] = -ve * qx
        f[5, 8] += self.gravity_gradient
        f[3:6, 12:15] = -c_bn
        if self.noise.dim == 21:
            f[0:3, 15:18] = c_bn
            f[3:6, 18:21] = -c_bn
        return f

    def noise_density(self, c_bn: np.ndarray) -> np.ndarray:
        """G Q G^T: the continuous process noise in the error state (per second)."""
        if self._isotropic:
            return self._q0
        q = self._q0.copy()
        q[ATT, ATT] = c_bn @ np.diag(self.noise.arw ** 2) @ c_bn.T
        q[VEL, VEL] = c_bn @ np.diag(self.noise.vrw ** 2) @ c_bn.T
        return q


def inverse_or_zero(x: np.ndarray) -> np.ndarray:
    """1 / x where x > 0, else 0 (a correlation time of 0: no Gauss-Markov term)."""
    x = np.asarray(x, float)
    out = np.zeros_like(x)
    np.divide(1.0, x, out=out, where=x > 0)
    return out


def discretise(f: np.ndarray, q: np.ndarray, interval_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Phi and Q_d over ``interval_s`` (module doc)."""
    ft = f * interval_s
    phi = np.eye(len(f)) + ft + 0.5 * ft @ ft
    qd = 0.5 * (phi @ q @ phi.T + q) * interval_s
    return phi, qd


def attitude_error(c_bn_est: np.ndarray, c_bn_true: np.ndarray) -> np.ndarray:
    """phi with C~ = (I - [phi x]) C: the attitude error of an estimate (rad, n frame), for
    one pair of matrices (3, 3) or stacks of them (..., 3, 3)."""
    e = c_bn_est @ np.swapaxes(c_bn_true, -1, -2)   # = I - [phi x] to first order
    return -0.5 * np.stack([e[..., 2, 1] - e[..., 1, 2], e[..., 0, 2] - e[..., 2, 0],
                            e[..., 1, 0] - e[..., 0, 1]], -1)
