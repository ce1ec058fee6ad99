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


class Strapdown:
    """The INS as a resumable stepper: ``advance`` integrates a block of increments from the
    current state and keeps the carry (previous increments for coning/sculling, previous
    velocity for the mid-interval extrapolation), so a run cut into blocks gives the same bits
    as one call. ``reset``-style feedback (a filter correcting the state) sets ``q``, ``vel``,
    ``lat``, ``lon``, ``depth`` between blocks. Attitude is the quaternion of C_b^n.
    """

    def __init__(self, dt: float, lat0: float, lon0: float, depth0: float, att0, vel0,
                 gravity_model: str = "constant", gravity_constant: float = earth.G_PAPER):
        self.dt = float(dt)
        self.gravity_model = gravity_model
        self.gravity_constant = float(gravity_constant)
        self.q = tuple(float(x) for x in quat_from_euler(att0))
        self.vel = tuple(float(x) for x in vel0)
        self.lat, self.lon, self.depth = float(lat0), float(lon0), float(depth0)
        self.prev_vel = self.vel
        self.prev_dtheta = (0.0, 0.0, 0.0)
        self.prev_dv = (0.0, 0.0, 0.0)
        self.steps = 0

    def advance(self, dtheta: np.ndarray, dv: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Integrate increments (m, 3); returns lat, lon, depth (m,), quaternions (m, 4) and
        velocities (m, 3) after each step.

        One long function on purpose: the step is a scalar hot loop on Python floats held in
        local variables, and splitting it into helpers would add calls and tuple packing to
        every step."""
        m = len(dtheta)
        lat = np.empty(m)
        lon = np.empty(m)
        dep = np.empty(m)
        att_q = np.empty((m, 4))
        vel = np.empty((m, 3))
        dth = dtheta.tolist()
        dvl = dv.tolist()
        a_m, e2, w_ie = earth.A_M, earth.E2, earth.OMEGA_IE
        const_g = self.gravity_model == "constant"
        gravity_model, gravity_constant = self.gravity_model, self.gravity_constant
        dt = self.dt

        def grav(L, h):
            if const_g:
                return gravity_constant
            return float(earth.gravity_down(np.array(L), np.array(h), gravity_model,
                                            gravity_constant))

        q = self.q
        vn, ve, vd = self.vel
        L, lam, d = self.lat, self.lon, self.depth
        pvn, pve, pvd = self.prev_vel   # previous velocity, for mid-interval extrapolation
        px, py, pz = self.prev_dtheta
        qx, qy, qz = self.prev_dv
        k0 = self.steps
        for k in range(m):
            tx, ty, tz = dth[k]
            ux, uy, uz = dvl[k]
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
            if (k0 + k) % RENORMALISE_EVERY == RENORMALISE_EVERY - 1:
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
            px, py, pz = tx, ty, tz
            qx, qy, qz = ux, uy, uz
            lat[k], lon[k], dep[k] = L, lam, d
            att_q[k] = q
            vel[k] = (vn, ve, vd)
        self.q = q
        self.vel = (vn, ve, vd)
        self.lat, self.lon, self.depth = L, lam, d
        self.prev_vel = (pvn, pve, pvd)
        self.prev_dtheta = (px, py, pz)
        self.prev_dv = (qx, qy, qz)
        self.steps = k0 + m
        return lat, lon, dep, att_q, vel


def run_ins(dtheta: np.ndarray, dv: np.ndarray, dt: float, lat0: float, lon0: float,
            depth0: float, att0, vel0, gravity_model: str = "constant",
            gravity_constant: float = earth.G_PAPER) -> InsResult:
    """Integrate increments (M,3) from the initial state; returns the M+1 navigation states."""
    ins = Strapdown(dt, lat0, lon0, depth0, att0, vel0, gravity_model, gravity_constant)
    q0, v0 = ins.q, ins.vel
    lat, lon, dep, att_q, vel = ins.advance(dtheta, dv)
    lat = np.concatenate([[float(lat0)], lat])
    lon = np.concatenate([[float(lon0)], lon])
    dep = np.concatenate([[float(depth0)], dep])
    att_q = np.concatenate([np.array([q0]), att_q])
    vel = np.concatenate([np.array([v0]), vel])
    att = euler_from_quat(att_q)
    t = np.arange(len(dtheta) + 1) * dt
    return Nav(t=t, lat=lat, lon=lon, depth=dep, att=att, vel_n=vel)
