"""The aiding measurements the reference filter uses, as residual models.

Each model gives, at the filter's computed state, the residual r = h(x~) - z and its
Jacobian H with respect to the error state (``errorstate``; computed minus true), so that
r = H dx + noise. Notation: C = C~_b^n (computed), l the sensor's lever arm from the IMU
(body axes), C_b^s the sensor's mounting (the DVL's axes in the body). From
C~ = (I - [phi x]) C_b^n:

    C~_n^b v~   = C_n^b v - C_n^b [v x] phi + C_n^b dv          (to first order)
    C~ l        = C l + [(C l) x] phi

DVL bottom track (the DVL point's velocity over ground in DVL axes):
    z = C_b^s (C_n^b v^n + w_nb^b x l)
    H_phi = -C_b^s C_n^b [v x],  H_dv = C_b^s C_n^b,  H_dbg = C_b^s [l x]
    (the INS rate is w - db_g, so its lever-arm velocity error is -db_g x l = [l x] db_g).
Depth of a point (pressure sensor): z = D + (C l)_D;   H_dr = e_D,  H_phi = e_D^T [(C l) x].
Position fix of a point (USBL transponder, GNSS antenna): z = r + C l, residual in metres
north, east, down;  H_dr = I,  H_phi = [(C l) x].  A fix valid at t - tau but used at t
(acoustic travel time, latency) is compared with the INS position carried back to its time of
validity by the INS's own displacement over tau; the error over tau is dr(t) - tau dv(t), so
H_dv = -tau I (back-propagation of the error state over the latency, with the attitude and
bias coupling over tau neglected: their effect is tau^2 f phi / 2, below a millimetre for
tau < 10 s and phi < 1 mrad).
Heading (magnetometer compass, true heading after declination): z = psi = atan2(C_21, C_11);
    H_phi = d psi / d phi = (C_11 dC_21 - C_21 dC_11) / (C_11^2 + C_21^2), with
    dC = -[e_i x] C for each axis i: [C_11 C_31, C_21 C_31, -(C_11^2 + C_21^2)] / (C_11^2 + C_21^2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.navigate.errorstate import ATT, GYRO, POS, VEL, skew

E_D = np.array([0.0, 0.0, 1.0])


@dataclass
class Residual:
    r: np.ndarray      # (m,) residual h(x~) - z
    h: np.ndarray      # (m, dim) Jacobian
    cov: np.ndarray    # (m, m) measurement noise covariance


def dvl_bottom_track(dim: int, c_bn: np.ndarray, vel_n: np.ndarray, w_nb_b: np.ndarray,
                     lever_b: np.ndarray, c_bs: np.ndarray, z: np.ndarray,
                     cov: np.ndarray) -> Residual:
    """DVL velocity over ground of its own point, sensor axes (m/s)."""
    c_nb = c_bn.T
    pred = c_bs @ (c_nb @ vel_n + np.cross(w_nb_b, lever_b))
    h = np.zeros((3, dim))
    h[:, ATT] = -c_bs @ c_nb @ skew(vel_n)
    h[:, VEL] = c_bs @ c_nb
    h[:, GYRO] = c_bs @ skew(lever_b)
    return Residual(pred - z, h, cov)


def depth_of_point(dim: int, c_bn: np.ndarray, depth_m: float, lever_b: np.ndarray, z: float,
                   var: float) -> Residual:
    """Depth of a point on the vehicle (m, positive down)."""
    cl = c_bn @ lever_b
    h = np.zeros((1, dim))
    h[0, POS.start + 2] = 1.0
    h[0, ATT] = E_D @ skew(cl)
    return Residual(np.array([depth_m + cl[2] - z]), h, np.array([[var]]))


def position_fix(dim: int, c_bn: np.ndarray, offset_ned_m: np.ndarray, lever_b: np.ndarray,
                 latency_s: float, cov: np.ndarray) -> Residual:
    """A fix of a point on the vehicle; ``offset_ned_m`` = INS position (at the fix's time of
    validity) minus the fix, metres north, east, down."""
    cl = c_bn @ lever_b
    h = np.zeros((3, dim))
    h[:, POS] = np.eye(3)
    h[:, ATT] = skew(cl)
    if latency_s:
        h[:, VEL] = -latency_s * np.eye(3)
    return Residual(offset_ned_m + cl, h, cov)


def horizontal_fix(dim: int, c_bn: np.ndarray, offset_ned_m: np.ndarray, lever_b: np.ndarray,
                   latency_s: float, cov: np.ndarray) -> Residual:
    """The north and east rows of ``position_fix`` (a fix whose depth is not used)."""
    full = position_fix(dim, c_bn, offset_ned_m, lever_b, latency_s, np.eye(3))
    return Residual(full.r[:2], full.h[:2], cov[:2, :2])


def heading(dim: int, c_bn: np.ndarray, z_rad: float, var: float) -> Residual:
    """True heading psi = atan2(C_21, C_11) (rad), residual wrapped to (-pi, pi]."""
    c11, c21 = c_bn[0, 0], c_bn[1, 0]
    psi = math.atan2(c21, c11)
    den = c11 * c11 + c21 * c21
    h = np.zeros((1, dim))
    # dC = -[e_i x] C: dC_21, dC_11 = (C_31, 0), (0, -C_31), (-C_11, C_21) for i = x, y, z
    c31 = c_bn[2, 0]
    h[0, ATT.start] = c11 * c31 / den
    h[0, ATT.start + 1] = c21 * c31 / den
    h[0, ATT.start + 2] = -1.0
    r = (psi - z_rad + math.pi) % (2.0 * math.pi) - math.pi
    return Residual(np.array([r]), h, np.array([[var]]))
