"""A standard strapdown INS: the forward mechanization that ``uuvgen check`` runs.

Per IMU interval k (increments dtheta_k, dv_k over (t_{k-1}, t_k]), following the usual
two-sample ("one plus previous") algorithm (Savage 1998; Yan Gongmin's PSINS ``insupdate``):

    phi_k   = dtheta_k + dtheta_{k-1} x dtheta_k / 12                  coning
    dv_rot  = dtheta_k x dv_k / 2                                      rotation
    dv_scul = (dtheta_{k-1} x dv_k + dv_{k-1} x dtheta_k) / 12         sculling
    zeta    = omega_in^n dt  (at the extrapolated mid-interval state)
    v_k     = v_{k-1} + (I - [zeta x]/2) C_{k-1} (dv_k + dv_rot + dv_scul)
                      + (g^n - (2 omega_ie^n + omega_en^n) x v_mid) dt
    C_k     = C(-zeta) C_{k-1} C(phi_k)                 (quaternions, rotation vectors)
    pos_k   = pos_{k-1} + trapezoid of v over the interval (Eq. 48-49)

It runs sample by sample (the INS is sequential by nature) on Python floats, about
5-10 us a step, with the scalar quaternion kernels of ``nav.rotation``. The gravity model
must be the one the IMU was made with (the artefact says).
"""

from __future__ import annotations

import math

import numpy as np

from uuvgen.data import Nav
from uuvgen.nav import earth
from uuvgen.nav.rotation import dcm_parts_from_quat, euler_from_quat, quat_from_euler, quat_from_rotvec, quat_mul

InsResult = Nav  # the INS solution is a navigation history like the truth
RENORMALISE_EVERY = 1000  # steps between renormalisations of the attitude quaternion


def run_ins(dtheta: np.ndarray, dv: np.ndarray, dt: float, lat0: float, lon0: float,
            depth0: float, att0, vel0, gravity_model: str = "constant",
            gravity_constant: float = earth.G_PAPER) -> InsResult:
    """Integrate increments (M,3) from the initial state; returns the M+1 navigation states.

    One long function on purpose: the step is a scalar hot loop on Python floats held in
    local variables, and splitting it into helpers would add calls and tuple packing to
    every step."""
    m = len(dtheta)
    lat = np.empty(m + 1)
    lon = np.empty(m + 1)
    dep = np.empty(m + 1)
    att_q = np.empty((m + 1, 4))
    vel = np.empty((m + 1, 3))
    dth = dtheta.tolist()
    dvl = dv.tolist()
    a_m, e2, w_ie = earth.A_M, earth.E2, earth.OMEGA_IE
    const_g = gravity_model == "constant"

    def grav(L, h):
        if const_g:
            return gravity_constant
        return float(earth.gravity_down(np.array(L), np.array(h), gravity_model, gravity_constant))

    q = tuple(float(x) for x in quat_from_euler(att0))
    vn, ve, vd = (float(x) for x in vel0)
    L, lam, d = float(lat0), float(lon0), float(depth0)
    lat[0], lon[0], dep[0] = L, lam, d
    att_q[0] = q
    vel[0] = (vn, ve, vd)
    pvn, pve, pvd = vn, ve, vd      # previous velocity, for mid-interval extrapolation
    pth = (0.0, 0.0, 0.0)
    pdv = (0.0, 0.0, 0.0)
    first = True
    for k in range(m):
        tx, ty, tz = dth[k]
        ux, uy, uz = dvl[k]
        if first:
            px, py, pz = 0.0, 0.0, 0.0
            qx, qy, qz = 0.0, 0.0, 0.0
            first = False
        else:
            px, py, pz = pth
            qx, qy, qz = pdv
        # Mid-interval extrapolation of velocity and position for the Earth terms.
        mvn = 1.5 * vn - 0.5 * pvn
        mve = 1.5 * ve - 0.5 * pve
        mvd = 1.5 * vd - 0.5 * pvd
        s2 = math.sin(L) ** 2
        wr = 1.0 - e2 * s2
        rn = a_m / math.sqrt(wr)
        rm = rn * (1.0 - e2) / wr
        h = -(d + 0.5 * mvd * dt)
        Lm = L + 0.5 * mvn * dt / (rm + h)
        sl, cl = math.sin(Lm), math.cos(Lm)
        rnh, rmh = rn + h, rm + h
        wie_n, wie_d = w_ie * cl, -w_ie * sl
        wen_n, wen_e, wen_d = mve / rnh, -mvn / rmh, -mve * sl / cl / rnh
        win = (wie_n + wen_n, wen_e, wie_d + wen_d)
        zx, zy, zz = win[0] * dt, win[1] * dt, win[2] * dt
        # Body-frame velocity increment with rotation and sculling compensation.
        bx = ux + 0.5 * (ty * uz - tz * uy) + ((py * uz - pz * uy) + (qy * tz - qz * ty)) / 12.0
        by = uy + 0.5 * (tz * ux - tx * uz) + ((pz * ux - px * uz) + (qz * tx - qx * tz)) / 12.0
        bz = uz + 0.5 * (tx * uy - ty * ux) + ((px * uy - py * ux) + (qx * ty - qy * tx)) / 12.0
        c = dcm_parts_from_quat(*q)
        nx = c[0][0] * bx + c[0][1] * by + c[0][2] * bz
        ny = c[1][0] * bx + c[1][1] * by + c[1][2] * bz
        nz = c[2][0] * bx + c[2][1] * by + c[2][2] * bz
        # (I - [zeta x]/2) applied to the n-frame increment.
        fx = nx - 0.5 * (zy * nz - zz * ny)
        fy = ny - 0.5 * (zz * nx - zx * nz)
        fz = nz - 0.5 * (zx * ny - zy * nx)
        ax, ay, az = 2 * wie_n + wen_n, wen_e, 2 * wie_d + wen_d
        g = grav(Lm, h)
        cor_n = ay * mvd - az * mve
        cor_e = az * mvn - ax * mvd
        cor_d = ax * mve - ay * mvn
        pvn, pve, pvd = vn, ve, vd
        vn = vn + fx - cor_n * dt
        ve = ve + fy - cor_e * dt
        vd = vd + fz + (g - cor_d) * dt
        # Attitude: C_k = C(-zeta) C_{k-1} C(phi_k).
        phx = tx + (py * tz - pz * ty) / 12.0
        phy = ty + (pz * tx - px * tz) / 12.0
        phz = tz + (px * ty - py * tx) / 12.0
        q = quat_mul(quat_from_rotvec(-zx, -zy, -zz), quat_mul(q, quat_from_rotvec(phx, phy, phz)))
        if k % RENORMALISE_EVERY == RENORMALISE_EVERY - 1:
            nq = math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2 + q[3] ** 2)
            q = (q[0] / nq, q[1] / nq, q[2] / nq, q[3] / nq)
        # Position: trapezoid of velocity, radii at the mid-interval.
        dd = 0.5 * (pvd + vd) * dt
        hmid = -(d + 0.5 * dd)
        Lmid = L + 0.5 * 0.5 * (pvn + vn) * dt / (rm + hmid)
        s2 = math.sin(Lmid) ** 2
        wr = 1.0 - e2 * s2
        rn = a_m / math.sqrt(wr)
        rm = rn * (1.0 - e2) / wr
        L_new = L + 0.5 * (pvn + vn) * dt / (rm + hmid)
        Lmid = 0.5 * (L + L_new)
        lam = lam + 0.5 * (pve + ve) * dt / ((rn + hmid) * math.cos(Lmid))
        L = L_new
        d = d + dd
        pth = (tx, ty, tz)
        pdv = (ux, uy, uz)
        lat[k + 1], lon[k + 1], dep[k + 1] = L, lam, d
        att_q[k + 1] = q
        vel[k + 1] = (vn, ve, vd)
    att = euler_from_quat(att_q)
    t = np.arange(m + 1) * dt
    return Nav(t=t, lat=lat, lon=lon, depth=dep, att=att, vel_n=vel)

