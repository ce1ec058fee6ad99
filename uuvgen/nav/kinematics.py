"""Kinematics: the four channels -> attitude, body rates and NED velocity (manual: model/index.md).

In calm water with negligible angle of attack and sideslip (the paper's assumptions) the
vehicle moves along its body x axis, V^b = [u, 0, 0], so

    V^n = C_b^n [u, 0, 0]^T = u [cos(theta) cos(psi), cos(theta) sin(psi), -sin(theta)]

(through the water; a steady current adds to it, ``over_ground``), and the body rates
follow from the Euler rates by the exact ZYX relation (Eq. 13, not its small-angle form
Eq. 14):

    p = phi' - psi' sin(theta)
    q = theta' cos(phi) + psi' sin(phi) cos(theta)
    r = -theta' sin(phi) + psi' cos(phi) cos(theta)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    vel = (u * c[0][0], u * c[1][0], -u * sp)
    dvel = (
        du * c[0][0] + u * (-sp * ch * m.dpitch - c[1][0] * m.dheading),
        du * c[1][0] + u * (-sp * sh * m.dpitch + c[0][0] * m.dheading),
        -du * sp - u * cp * m.dpitch,
    )
    return BodyKinematics(c, rate, vel, dvel)


def over_ground(kin: BodyKinematics, current_n: tuple[float, float, float] | None) -> BodyKinematics:
    """``kin`` with a uniform, steady current ``current_n`` (NED, m/s) added to V^n: the
    velocity over ground is C_b^n V^b + current. A steady current has no time derivative, so
    dV^n/dt is unchanged (it adds no specific force, only Coriolis and transport-rate terms
    through V^n). ``None``: no current, ``kin`` itself."""
    if current_n is None:
        return kin
    vel = tuple(v + c for v, c in zip(kin.vel_n, current_n, strict=True))
    return BodyKinematics(kin.c, kin.rate_nb_b, vel, kin.dvel_n)
