"""The guidance law and the autopilots, one decision per autopilot tick (pure functions).

* Path following, integral line-of-sight (ILOS; Fossen 2021, Handbook of Marine Craft
  Hydrodynamics and Motion Control, 2nd ed., Sec. 12.4; Borhaug, Pavlov & Pettersen 2008):
  on the leg from P to Q with path angle alpha, cross-track error y_e (positive to starboard
  of the path), lookahead Delta and integral gain kappa,

      chi_d = alpha - atan((y_e + kappa y_int) / Delta),
      y_int' = Delta y_e / (Delta^2 + (y_e + kappa y_int)^2)

  chi_d is the desired course over ground. With ``current_feedforward`` the heading that
  makes good that course in the current c the vehicle measures (ground minus water
  velocity, what a DVL with bottom lock gives) is psi_d = chi_d - asin(c_perp / U), c_perp
  the current's component to starboard of chi_d and U the speed through the water; the
  integral removes what is left (a current it cannot see, sway), so y_e -> 0 in a steady
  current either way. It integrates only near the path (|y_e| < ``INTEGRAL_BAND`` Delta),
  so a turn onto a leg winds nothing up, and restarts at 0 on every leg.
* Heading autopilot: a yaw-rate command r_c = sat(K_psi wrap(psi_d - psi)) within the
  vehicle's limit (the smaller of ``max_yaw_rate`` and K_dwz(u) times the rudder limit); the
  yaw-rate channel (xi_2 = 0.42, omega_n2 = 1.2 rad/s for Table 2) is the inner loop.
* Depth autopilot: the depth z follows a reference z_r, critically damped second order
  toward the target (natural frequency ``REFERENCE_GAIN``; its rate held within the dive
  rate the pitch limit allows); with e = z - z_r the pitch target is the input that places
  the three poles of (z, theta, theta') at -p:

      theta''_d = (p^3 e + 3 p^2 e' + 3 p e'') / (u cos theta),
      theta_c = theta + (theta''_d + 2 xi_5 omega_n5 theta') / omega_n5^2

  (z''' = -u cos(theta) theta'' for level flight, and the pitch channel's own Eq. 32
  theta'' = omega_n5^2 (theta_c - theta) - 2 xi_5 omega_n5 theta'), saturated at the pitch
  limit. Altitude mode sets the target from the seabed under the vehicle.
* Speed: the surge channel's setting is the leg's speed (the channel is its own speed loop).

``flight.fly`` inlines these laws in its per-tick loop with the same arithmetic, operation for
operation (a call costs as much as the law); tests/test_guidance.py holds the flown commands
equal to these functions'.
"""

from __future__ import annotations

import math

HEADING_GAIN = 0.5      # K_psi, 1/s: a quarter of the Table 2 yaw channel's bandwidth
DEPTH_POLE = 0.1        # p, rad/s: a dive from 2 to 20 m at 1.5 m/s: no overshoot, within 0.04 m in 150 s
REFERENCE_GAIN = 0.08   # rad/s, the depth reference: critically damped second order toward the target
DIVE_RATE_MARGIN = 0.7  # the reference dives at this fraction of u sin(pitch limit)
INTEGRAL_BAND = 0.25     # ILOS integrates only while |y_e| < this times the lookahead
MIN_CONTROL_SPEED = 0.3  # m/s: below it the depth law holds the pitch target at 0


def wrap(a: float) -> float:
    """Angle to (-pi, pi]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


def clip(x: float, lim: float) -> float:
    return lim if x > lim else -lim if x < -lim else x


def los_course(alpha: float, y_e: float, y_int: float, lookahead: float, kappa: float) -> float:
    """ILOS desired course (module docstring)."""
    return alpha - math.atan((y_e + kappa * y_int) / lookahead)


def ilos_rate(y_e: float, y_int: float, lookahead: float, kappa: float) -> float:
    """d y_int / dt of ILOS."""
    q = y_e + kappa * y_int
    return lookahead * y_e / (lookahead * lookahead + q * q)


def crab(chi_d: float, current_n: float, current_e: float, speed_water: float) -> float:
    """Heading that makes good course ``chi_d`` through a current (module docstring)."""
    if speed_water <= 0.1:
        return chi_d
    perp = -current_n * math.sin(chi_d) + current_e * math.cos(chi_d)
    return chi_d - math.asin(clip(perp / speed_water, 0.95))


def yaw_rate_command(psi_d: float, psi: float, limit: float) -> float:
    return clip(HEADING_GAIN * wrap(psi_d - psi), limit)


def pitch_command(e: float, de: float, dde: float, u: float, theta: float, dtheta: float,
                  zeta: float, omega_n: float, limit: float) -> float:
    """Pitch target placing the depth loop's poles at -DEPTH_POLE (module docstring)."""
    if u < MIN_CONTROL_SPEED:
        return clip(0.0, limit)
    p = DEPTH_POLE
    dd_theta = (p ** 3 * e + 3.0 * p * p * de + 3.0 * p * dde) / (u * math.cos(theta))
    return clip(theta + (dd_theta + 2.0 * zeta * omega_n * dtheta) / (omega_n * omega_n), limit)
