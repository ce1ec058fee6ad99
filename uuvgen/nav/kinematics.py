"""Kinematics: the four channels -> attitude, body rates and NED velocity (manual: model/index.md).

In calm water with negligible angle of attack and sideslip (the paper's assumptions) the
vehicle moves along its body x axis, V^b = [u, 0, 0], so

    V^n = C_b^n [u, 0, 0]^T = u [cos(theta) cos(psi), cos(theta) sin(psi), -sin(theta)]

(through the water; the current adds to it, ``over_ground``, and a varying one adds its
rate to dV^n/dt). A vehicle with sway and
heave terms (``yaw.sway``: v = k_v u r, ``pitch.heave``: w = k_w u theta) moves with
V^b = [u, v, w]; then V^n = C_b^n V^b and dV^n/dt = C_b^n (dV^b/dt + omega x V^b). And the body rates
follow from the Euler rates by the exact ZYX relation (Eq. 13, not its small-angle form
Eq. 14):

    p = phi' - psi' sin(theta)
    q = theta' cos(phi) + psi' sin(phi) cos(theta)
    r = -theta' sin(phi) + psi' cos(phi) cos(theta)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvgen.nav.current import CurrentSample
from uuvgen.nav.motion import MotionSample
from uuvgen.nav.rotation import Parts, dcm_nb_parts


@dataclass
class BodyKinematics:
    """C_b^n as components ``c[i][j]`` (``rotation.dcm_nb_parts``), omega_nb^b, V^n and
    dV^n/dt (SI), each component an array over the query times."""

    c: Parts            # c[i][j] = (C_b^n)_ij
    rate_nb_b: tuple    # (p, q, r), rad/s
    vel_n: tuple        # (vN, vE, vD), m/s
    dvel_n: tuple       # d/dt of vel_n, m/s^2


def _trig(roll, pitch, heading):
    return (np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch),
            np.cos(heading), np.sin(heading))


def _rates(cr, sr, cp, sp, droll, dpitch, dheading):
    return (droll - dheading * sp,
            dpitch * cr + dheading * sr * cp,
            -dpitch * sr + dheading * cr * cp)


def body_rates(roll, pitch, droll, dpitch, dheading):
    """omega_nb^b (p, q, r) from Euler angles and their rates, exact ZYX relation."""
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    return _rates(cr, sr, cp, sp, droll, dpitch, dheading)


def euler_rates(roll, pitch, p, q, r):
    """(roll', pitch', heading') from body rates omega_nb^b = (p, q, r): the inverse of
    ``body_rates`` (Eq. 13 solved for the Euler rates; singular at |pitch| = pi/2)."""
    sr, cr = np.sin(roll), np.cos(roll)
    s = q * sr + r * cr
    return p + np.tan(pitch) * s, q * cr - r * sr, s / np.cos(pitch)


def body_kinematics(m: MotionSample) -> BodyKinematics:
    """All kinematic quantities of a ``MotionSample`` ``m`` (channels and their rates)."""
    cr, sr, cp, sp, ch, sh = _trig(m.roll, m.pitch, m.heading)
    c = dcm_nb_parts(cr, sr, cp, sp, ch, sh)
    rate = _rates(cr, sr, cp, sp, m.droll, m.dpitch, m.dheading)
    u, du = m.u, m.du
    if m.v is not None or m.w is not None:
        return _full(m, c, rate, u, du)
    vel = (u * c[0][0], u * c[1][0], -u * sp)
    dvel = (
        du * c[0][0] + u * (-sp * ch * m.dpitch - c[1][0] * m.dheading),
        du * c[1][0] + u * (-sp * sh * m.dpitch + c[0][0] * m.dheading),
        -du * sp - u * cp * m.dpitch,
    )
    return BodyKinematics(c, rate, vel, dvel)


def _full(m: MotionSample, c: Parts, rate, u, du) -> BodyKinematics:
    """V^n = C_b^n [u, v, w] and dV^n/dt = C_b^n (dV^b/dt + omega_nb^b x V^b) (the derivative
    of C_b^n is C_b^n [omega_nb^b x]): exact from the channels' closed forms."""
    zero = np.zeros_like(u)
    vb = (u, zero if m.v is None else m.v, zero if m.w is None else m.w)
    dvb = (du, zero if m.dv is None else m.dv, zero if m.dw is None else m.dw)
    p, q, r = rate
    a = (dvb[0] + q * vb[2] - r * vb[1],
         dvb[1] + r * vb[0] - p * vb[2],
         dvb[2] + p * vb[1] - q * vb[0])
    vel = tuple(c[i][0] * vb[0] + c[i][1] * vb[1] + c[i][2] * vb[2] for i in range(3))
    dvel = tuple(c[i][0] * a[0] + c[i][1] * a[1] + c[i][2] * a[2] for i in range(3))
    return BodyKinematics(c, rate, vel, dvel)


def over_ground(kin: BodyKinematics,
                current_n: tuple[float, float, float] | CurrentSample | None) -> BodyKinematics:
    """``kin`` with the current added to V^n: the velocity over ground is C_b^n V^b + c.

    ``current_n``: None (no current: ``kin`` itself); a uniform steady NED vector (m/s),
    which has no time derivative, so dV^n/dt is unchanged (it adds no specific force, only
    Coriolis and transport-rate terms through V^n); or a ``nav.current.CurrentSample`` of a
    varying current at the same instants, whose rate along the path dc/dt (m/s^2) joins
    dV^n/dt, so the specific force feels it. The current is horizontal: v_D is unchanged.
    """
    if current_n is None:
        return kin
    if not isinstance(current_n, CurrentSample):
        vel = tuple(v + c for v, c in zip(kin.vel_n, current_n, strict=True))
        return BodyKinematics(kin.c, kin.rate_nb_b, vel, kin.dvel_n)
    vn, ve, vd = kin.vel_n
    an, ae, ad = kin.dvel_n
    return BodyKinematics(kin.c, kin.rate_nb_b, (vn + current_n.north, ve + current_n.east, vd),
                          (an + current_n.dnorth, ae + current_n.deast, ad))
