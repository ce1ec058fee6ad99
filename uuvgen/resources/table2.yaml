# The paper's identified vehicle: Lin et al., JMSE 2026, 14, 219, Table 2.
# Gains are per radian of command (the manual, model/paper.md "Gain units"): Table 2
# prints 1.2197 and 1.2839 with no unit; read in SI they give 12 deg/s of yaw rate for a
# 10 deg rudder and 5 deg of roll, far from the sub-degree roll of Table 4's thresholds.
schema_version: 1
name: paper-table2
description: >
  Table 2 of the paper (10 of the 13 LAAV parameters). The roll recovery (varsigma, xi_4,
  omega_n4) is not given there; it is set to the turning roll dynamics (xi_3, omega_n3),
  because Eq. 23 is one equation for both phases: neither the damping K_p nor the restoring
  moment (z_g B) phi depends on the rudder. So decay = xi_4 * omega_n4 = 0.6183 * 0.0299.
surge: {zeta: 1.1098, omega_n: 0.1017 rad/s}
yaw:   {gain: 1.2197 deg/s/rad, zeta: 0.4231, omega_n: 1.2350 rad/s}
roll:
  zeta: 0.6183
  omega_n: 0.0299 rad/s
  recovery: {decay: 0.018487 1/s, zeta: 0.6183, omega_n: 0.0299 rad/s}
  trim: 0 deg/(m/s)^2
pitch: {gain: 1.2839 deg/rad, zeta: 0.6926, omega_n: 0.0656 rad/s}
