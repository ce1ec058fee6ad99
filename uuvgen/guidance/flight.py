"""The closed loop: the route flown by the guidance and autopilot over the LAAV channels.

Every autopilot tick (period h = n / rate, n = round(rate / autopilot_rate) >= 1 IMU
intervals, so every command change falls on a truth sample) the autopilot reads the
vehicle's state, decides the speed setting, yaw-rate target and pitch target
(``law``), and holds them until the next tick. Over the tick every channel is the exact
closed form of ``model.channel`` (``channels.Step``), its state carried across; heading is
its exact integral; position integrates V^n = C_b^n [u, v, w] + current by Simpson's rule on
the closed-form states at the tick's ends and middle (error < 1e-12 m per tick for the
paper's vehicle), with the synthesis's radii. Nothing integrates an ODE numerically: the
commands become a ``CommandTable`` of piecewise-constant targets that the exact synthesis
renders (``motion.GuidedMotion``), and the truth it computes is the trajectory whose
positions the loop saw, to the Simpson error.

Waypoint switching: a waypoint is reached inside its circle of acceptance; where the next
leg turns by Delta chi and the turn of radius R = U / r_max passes the corner at
R (sec(Delta chi / 2) - 1) within the acceptance radius, the vehicle turns ahead at the
wheel-over point, R tan(Delta chi / 2) + U t_lag before the waypoint (t_lag: the yaw
channel's lag); a waypoint passed abeam without entering the circle is recorded as missed
(its closest approach is in the record). After the last waypoint (and its loiter) the run
ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.config.vehicle import Vehicle
from uuvgen.errors import ConfigError
from uuvgen.guidance import law
from uuvgen.guidance.channels import Step, TickChannel
from uuvgen.guidance.geo import LocalMap
from uuvgen.guidance.motion import GuidedMotion
from uuvgen.guidance.plan import Waypoint
from uuvgen.model.channel import Dynamics
from uuvgen.model.laav import CommandTable
from uuvgen.nav import earth

# s, the yaw-rate channel's lag in reaching a commanded rate (Table 2: 2 zeta / omega_n = 0.7 s, doubled)
YAW_LAG_S = 1.5


COLUMNS = ("t", "speed", "yaw_rate", "pitch", "roll", "trim", "turning", "u", "du", "r", "dr",
           "phi", "dphi", "th", "dth", "psi")
TICK_COLUMNS = ("t", "wp", "xte", "ate", "psi_d", "z_d")


@dataclass(frozen=True)
class Settings:
    """The guidance settings in SI (``config.mission.GuidanceSettings``)."""

    autopilot_rate: float = 10.0
    lookahead: float = 20.0
    integral_gain: float = 0.5
    max_yaw_rate: float = math.radians(6.0)
    max_pitch: float = math.radians(15.0)
    top_speed: float = 3.0
    current_feedforward: bool = True
    max_duration: float | None = None

    @classmethod
    def of(cls, spec) -> Settings:
        if spec is None:
            return cls()
        return cls(spec.autopilot_rate, spec.lookahead, spec.integral_gain, spec.max_yaw_rate,
                   spec.max_pitch, spec.top_speed, spec.current_feedforward, spec.max_duration)


@dataclass(frozen=True)
class Record:
    """The guidance's view at every tick: time (s from the start), target waypoint index,
    cross-track and along-track error (m) on the active leg, heading and depth targets."""

    t: np.ndarray
    waypoint: np.ndarray
    cross_track: np.ndarray
    along_track: np.ndarray
    heading_target: np.ndarray
    depth_target: np.ndarray
    closest: np.ndarray       # closest approach to each waypoint (m), seen at the ticks
    reached: np.ndarray       # bool per waypoint: inside its circle of acceptance


@dataclass(frozen=True)
class Flight:
    table: CommandTable
    motion: GuidedMotion
    record: Record
    route: list[Waypoint]
    period: float

    @property
    def duration(self) -> float:
        return self.table.end


def yaw_rate_limit(vehicle: Vehicle, settings: Settings, speed: float) -> float:
    """The largest yaw-rate command at speed setting ``speed``: the guidance's, lowered by the
    rudder limit (K_dwz(u) times it)."""
    lim = settings.max_yaw_rate
    if vehicle.yaw.rudder_limit is not None:
        lim = min(lim, abs(vehicle.yaw.gain_at(speed)) * vehicle.yaw.rudder_limit)
    return lim


def pitch_limit(vehicle: Vehicle, settings: Settings, speed: float) -> float:
    lim = settings.max_pitch
    if vehicle.pitch.stern_limit is not None:
        lim = min(lim, abs(vehicle.pitch.gain_at(speed)) * vehicle.pitch.stern_limit)
    return lim


def fly(route: list[Waypoint], start, vehicle: Vehicle, settings: Settings, rate_hz: float,
        gravity_mps2: float, current=None, seabed=None, source: str = "mission") -> Flight:
    """Fly ``route`` from ``start`` (``config.mission.Start``): the commands, the motion and
    the guidance record. ``current(t, depth) -> (north, east)`` m/s or None; ``seabed`` a
    ``sensors.seabed.SeabedModel`` (altitude legs) or None."""
    n_per = max(1, int(round(rate_hz / settings.autopilot_rate)))
    h = n_per / rate_hz
    lmap = LocalMap(start.lat, start.lon)
    sn, se = lmap.scales
    surge_d = Dynamics(vehicle.surge.zeta, vehicle.surge.omega_n)
    yaw_d = Dynamics(vehicle.yaw.zeta, vehicle.yaw.omega_n)
    pitch_d = Dynamics(vehicle.pitch.zeta, vehicle.pitch.omega_n)
    turn_d = Dynamics(vehicle.roll.zeta, vehicle.roll.omega_n)
    rec_d = Dynamics(vehicle.roll.recovery_xi, vehicle.roll.recovery_wn)
    s_u, s_r, s_th = Step.of(surge_d, h), Step.of(yaw_d, h), Step.of(pitch_d, h)
    s_turn, s_rec = Step.of(turn_d, h), Step.of(rec_d, h)
    y_sig, y_wn2, y_c, y_s, y_ch, y_sh = s_r.sigma, s_r.wn2, s_r.c, s_r.s, s_r.c_half, s_r.s_half
    half = 0.5 * h
    h6 = h / 6.0
    # the hot loop's constants, hoisted (the same values the law and Step compute per call)
    u_sig, u_wn2, u_c, u_s, u_ch, u_sh = s_u.sigma, s_u.wn2, s_u.c, s_u.s, s_u.c_half, s_u.s_half
    p_sig, p_wn2, p_c, p_s, p_ch, p_sh = (s_th.sigma, s_th.wn2, s_th.c, s_th.s, s_th.c_half,
                                          s_th.s_half)
    lookahead, kappa = settings.lookahead, settings.integral_gain
    lookahead2 = lookahead * lookahead
    band = law.INTEGRAL_BAND * lookahead
    k_psi = law.HEADING_GAIN
    two_pi, pi = 2.0 * math.pi, math.pi
    dp = law.DEPTH_POLE
    dp3, dp2, dp1 = dp ** 3, 3.0 * dp * dp, 3.0 * dp
    wr = law.REFERENCE_GAIN
    wr2, wr1 = wr * wr, 2.0 * wr
    margin, min_speed = law.DIVE_RATE_MARGIN, law.MIN_CONTROL_SPEED
    sin, cos, atan, ifloor = math.sin, math.cos, math.atan, math.floor
    e2, a_m = earth.E2, earth.A_M
    hypot = math.hypot
    lat0, lon0 = lmap.lat0, lmap.lon0
    hh2 = 0.5 * h * h
    k_v, k_w, trim = vehicle.yaw.sway, vehicle.pitch.heave, vehicle.roll.trim
    x_p = vehicle.yaw.pivot
    zeta5, wn5 = vehicle.pitch.zeta, vehicle.pitch.omega_n
    p_2sw, p_wn2_ = 2.0 * zeta5 * wn5, wn5 * wn5
    g = gravity_mps2
    steady_current = None
    if current is None:
        steady_current = (0.0, 0.0)
    elif isinstance(current, tuple):
        steady_current = current
    # crab through no current is the identity: skip it
    crab = settings.current_feedforward and steady_current != (0.0, 0.0)
    t_max = settings.max_duration
    if t_max is None:
        t_est, pn, pe = 0.0, 0.0, 0.0
        for w in route:
            t_est += math.hypot(w.north - pn, w.east - pe) / w.speed + w.loiter
            pn, pe = w.north, w.east
        t_max = 3.0 * t_est + 600.0 + abs(start.depth - (route[-1].depth or 0.0)) * 20.0

    # state
    u, du = start.speed, 0.0
    r, dr = 0.0, 0.0
    phi, dphi = start.roll, 0.0
    th, dth = start.pitch, 0.0
    psi_int = 0.0
    psi0 = start.heading
    lat, lon, depth = start.lat, start.lon, start.depth
    # outputs per tick (segment starts)
    # flat, one value after the other (no tuple kept per row: cheaper to fill and to convert)
    rows: list[float] = []     # per command segment: COLUMNS
    ticks: list[float] = []    # per tick: TICK_COLUMNS
    limits: dict[float, tuple[float, float]] = {}   # speed -> (yaw-rate limit, pitch limit)

    def limits_at(speed: float) -> tuple[float, float]:
        if speed not in limits:
            limits[speed] = (yaw_rate_limit(vehicle, settings, speed),
                             pitch_limit(vehicle, settings, speed))
        return limits[speed]
    closest = [math.inf] * len(route)   # lists: numpy scalars are slow in the loop
    reached = [False] * len(route)
    i_wp = 0
    p_n, p_e, p_z = 0.0, 0.0, start.depth     # the leg's start point and depth
    y_int = 0.0
    z_r, dz_r = start.depth, 0.0
    loiter_left = -1.0
    leg_i = -1
    leg = alpha = ca = sa = ahead = 0.0
    k = 0
    t = 0.0
    done = False
    r_lim = th_lim = sin_th_lim = 0.0
    # the active waypoint's and the previous one's fields, read once per leg
    w_n = w_e = w_acc = pv_n = pv_e = pv_acc = 0.0
    last_s = last_r = last_th = math.nan   # the last command (none yet)
    cth, sth = cos(th), sin(th)   # carried across ticks from the step's end (same values)
    while not done:
        t = k * h
        if t > t_max:
            w = route[i_wp]
            raise ConfigError(f"{source}: {w.source}: not reached after {t_max:g} s of flight "
                              f"(closest {closest[i_wp]:.1f} m; acceptance radius "
                              f"{w.acceptance_radius:g} m); expected a waypoint the vehicle can reach")
        # --- what the autopilot sees
        n = (lat - lat0) * sn
        e = (lon - lon0) * se
        psi = psi0 + psi_int
        cps, sps = cos(psi), sin(psi)
        if steady_current is not None:
            cn, ce = steady_current
        else:
            cn, ce = current(t, depth)
        vd = -u * sth + (k_w * u * th * cth * math.cos(phi) if k_w else 0.0)
        # --- leg geometry and waypoint switching
        wp = route[i_wp]
        if leg_i != i_wp:   # a new leg: its geometry and wheel-over distance, once
            leg_i = i_wp
            leg = math.hypot(wp.north - p_n, wp.east - p_e)
            ahead = -1.0
            if leg > 1e-9:
                alpha = math.atan2(wp.east - p_e, wp.north - p_n)
                ca, sa = math.cos(alpha), math.sin(alpha)
                ahead = _wheel_over(route, i_wp, alpha, limits_at)
            r_lim, th_lim = limits_at(wp.speed)
            sin_th_lim = sin(th_lim)
            w_n, w_e, w_acc = wp.north, wp.east, wp.acceptance_radius
            if i_wp > 0:
                prev = route[i_wp - 1]
                pv_n, pv_e, pv_acc = prev.north, prev.east, prev.acceptance_radius
        if leg <= 1e-9:
            alpha = psi
            ca, sa = math.cos(alpha), math.sin(alpha)
        s_along = (n - p_n) * ca + (e - p_e) * sa
        y_e = -(n - p_n) * sa + (e - p_e) * ca
        dist = hypot(w_n - n, w_e - e)
        if dist < closest[i_wp]:
            closest[i_wp] = dist
        if i_wp > 0:   # the turn past a waypoint comes closest after the switch
            d_prev = hypot(pv_n - n, pv_e - e)
            if d_prev < closest[i_wp - 1]:
                closest[i_wp - 1] = d_prev
                if d_prev <= pv_acc:
                    reached[i_wp - 1] = True
        switch = False
        if loiter_left > 0.0:
            loiter_left -= h
            if loiter_left <= 0.0:
                switch = True
        elif dist <= w_acc:
            reached[i_wp] = True
            if wp.loiter > 0.0:
                loiter_left = wp.loiter
            else:
                switch = True
        elif s_along >= leg:
            switch = True
        elif ahead >= 0.0 and leg - s_along <= ahead:
            switch = True
        if switch:
            p_n, p_e = wp.north, wp.east
            p_z = wp.depth if wp.depth is not None else depth
            y_int = 0.0
            loiter_left = -1.0
            i_wp += 1
            if i_wp >= len(route):
                done = True
                i_wp = len(route) - 1
                break
            continue   # decide again on the new leg, same tick
        # --- commands
        speed_c = wp.speed
        uw = u * cth
        if loiter_left > 0.0:
            psi_d = psi   # circling to starboard at the yaw-rate limit
            r_c = r_lim
        else:
            # law.los_course, law.crab, law.yaw_rate_command and law.ilos_rate, inlined (hot loop)
            q = y_e + kappa * y_int
            chi_d = alpha - atan(q / lookahead)
            psi_d = law.crab(chi_d, cn, ce, uw) if crab else chi_d
            a = psi_d - psi
            r_c = k_psi * (a - two_pi * ifloor((a + pi) / two_pi))
            r_c = r_lim if r_c > r_lim else -r_lim if r_c < -r_lim else r_c
            if abs(y_e) < band:   # no wind-up in turns
                y_int += h * (lookahead * y_e / (lookahead2 + q * q))
        # depth target and its rate
        if wp.altitude is not None:
            vn_g, ve_g = uw * cps + cn, uw * sps + ce
            lat_a, lon_a = lmap.to_latlon(n + vn_g, e + ve_g)
            floor = float(seabed.depth_at(lat, lon))
            floor_ahead = float(seabed.depth_at(lat_a, lon_a))
            z_t, dz_t = floor - wp.altitude, floor_ahead - floor
            if not math.isfinite(z_t):
                raise ConfigError(f"{source}: {wp.source}: no seabed under the vehicle at "
                                  f"{n:.0f} m north, {e:.0f} m east (altitude leg)")
        elif wp.depth is None:   # unreachable: expand gives a depth or an altitude
            raise AssertionError(wp.source)
        elif wp.glide and leg > 1e-9:
            frac = min(max(s_along / leg, 0.0), 1.0)
            z_t = p_z + frac * (wp.depth - p_z)
            dz_t = (wp.depth - p_z) / leg * uw * math.cos(law.wrap(psi - alpha)) if 0 < frac < 1 else 0.0
        else:
            z_t, dz_t = wp.depth, 0.0
        w_max = margin * (0.0 if 0.0 > u else u) * sin_th_lim   # max(u, 0.0)
        # second-order reference (critically damped at REFERENCE_GAIN), its rate within w_max
        ddz_r = wr2 * (z_t - z_r) + wr1 * (dz_t - dz_r)
        ez, dez = depth - z_r, vd - dz_r
        ddz = -du * sth - u * cth * dth - ddz_r
        if u < min_speed:   # law.pitch_command, inlined (hot loop)
            th_c = 0.0
        else:
            th_c = th + ((dp3 * ez + dp2 * dez + dp1 * ddz) / (u * cth) + p_2sw * dth) / p_wn2_
            th_c = th_lim if th_c > th_lim else -th_lim if th_c < -th_lim else th_c
        z_r += h * dz_r + hh2 * ddz_r
        dz_r = dz_r + h * ddz_r
        dz_r = w_max if dz_r > w_max else -w_max if dz_r < -w_max else dz_r
        ticks += (t, i_wp, y_e, s_along, psi_d, z_t)
        # --- the tick's command (a new segment only when it changes)
        turning = r_c != 0.0
        roll_trim = trim * speed_c * speed_c
        roll_c = atan(r_c * speed_c / g) + roll_trim
        if th_c != last_th or r_c != last_r or speed_c != last_s:
            last_s, last_r, last_th = speed_c, r_c, th_c
            rows += (t, speed_c, r_c, th_c, roll_c, roll_trim, turning, u, du, r, dr, phi,
                     dphi, th, dth, psi_int)
        # --- advance the channels over the tick (exact), position by Simpson
        s_phi = s_turn if turning else s_rec
        # Step.middle and Step.advance of s_u and s_th, inlined (hot loop)
        if du == 0.0 and u == speed_c:   # settled exactly: the closed form is the constant
            u_m = u1 = u
            du1 = 0.0
        else:
            ea = u - speed_c
            sa_ = u_sig * ea + du
            u_m = speed_c + u_ch * ea + u_sh * sa_
            u1 = speed_c + (u_c * ea + u_s * sa_)
            du1 = u_c * du - u_s * (u_wn2 * ea + u_sig * du)
        if dth == 0.0 and th == th_c:
            th_m = th1 = th
            dth1 = 0.0
            c1, s1 = cth, sth
        else:
            ea = th - th_c
            sa_ = p_sig * ea + dth
            th_m = th_c + p_ch * ea + p_sh * sa_
            th1 = th_c + (p_c * ea + p_s * sa_)
            dth1 = p_c * dth - p_s * (p_wn2 * ea + p_sig * dth)
            c1, s1 = cos(th1), sin(th1)
        # yaw rate and heading: Step.middle/half_integral/advance of s_r, inlined (hot loop)
        er = r - r_c
        ar = y_sig * er + dr
        br = y_wn2 * er + y_sig * dr
        er_m, dr_m = y_ch * er + y_sh * ar, y_ch * dr - y_sh * br
        r_m = r_c + er_m
        psi_m = psi + r_c * half - (2.0 * y_sig * (er_m - er) + (dr_m - dr)) / y_wn2
        er1, dr1 = y_c * er + y_s * ar, y_c * dr - y_s * br
        r1 = r_c + er1
        dpsi = r_c * h - (2.0 * y_sig * (er1 - er) + (dr1 - dr)) / y_wn2
        if k_v or k_w or x_p:
            phi_m, _ = s_phi.middle(phi, dphi, roll_c)
            phi1, dphi1, _ = s_phi.advance(phi, dphi, roll_c)
            v0 = _vel(u, r, phi, th, psi, k_v, k_w, x_p)
            vm = _vel(u_m, r_m, phi_m, th_m, psi_m, k_v, k_w, x_p)
            v1 = _vel(u1, r1, phi1, th1, psi + dpsi, k_v, k_w, x_p)
        else:
            ea = phi - roll_c
            sig_, wn2_ = s_phi.sigma, s_phi.wn2
            phi1 = roll_c + (s_phi.c * ea + s_phi.s * (sig_ * ea + dphi))
            dphi1 = s_phi.c * dphi - s_phi.s * (wn2_ * ea + sig_ * dphi)
            cm = cos(th_m)
            p1 = psi + dpsi
            in_n = h6 * (u * cth * cps + 4.0 * (u_m * cm * cos(psi_m)) + u1 * c1 * cos(p1))
            in_e = h6 * (u * cth * sps + 4.0 * (u_m * cm * sin(psi_m)) + u1 * c1 * sin(p1))
            in_d = h6 * (-u * sth + 4.0 * (-u_m * sin(th_m)) + -u1 * s1)
        if k_v or k_w or x_p:
            in_n = h6 * (v0[0] + 4.0 * vm[0] + v1[0])
            in_e = h6 * (v0[1] + 4.0 * vm[1] + v1[1])
            in_d = h6 * (v0[2] + 4.0 * vm[2] + v1[2])
        if steady_current is not None:
            in_n += cn * h
            in_e += ce * h
        else:
            cnm, cem = current(t + 0.5 * h, depth + 0.5 * in_d)
            cn1, ce1 = current(t + h, depth + in_d)
            in_n += h / 6.0 * (cn + 4.0 * cnm + cn1)
            in_e += h / 6.0 * (ce + 4.0 * cem + ce1)
        h_mid = -(depth + 0.5 * in_d)
        # radii at the mid-point (from the origin's R_M: off by 1e-5 of 1e-8 rad, below rounding)
        lat_mid = lat + 0.5 * in_n / (sn + h_mid)
        s_lat = sin(lat_mid)   # _radii, inlined (hot loop)
        w_r = 1.0 - e2 * s_lat * s_lat
        r_n_ = a_m / math.sqrt(w_r)
        r_m_ = r_n_ * (1.0 - e2) / w_r
        lat_new = lat + in_n / (r_m_ + h_mid)
        lon += in_e / ((r_n_ + h_mid) * cos(lat_mid))
        lat = lat_new
        depth += in_d
        u, du, r, dr, phi, dphi, th, dth = u1, du1, r1, dr1, phi1, dphi1, th1, dth1
        cth, sth = c1, s1
        psi_int += dpsi
        k += 1
    end = t
    if not rows or end <= 0.0:
        raise ConfigError(f"{source}: the route ends where it starts (every waypoint is within "
                          "its acceptance radius of the start); expected a route to fly")
    # one conversion of the rows to columns (the values as they are: floats, bools and
    # waypoint indices are exact in float64)
    cols = dict(zip(COLUMNS, _columns(rows, len(COLUMNS)), strict=True))
    rec = dict(zip(TICK_COLUMNS, _columns(ticks, len(TICK_COLUMNS)), strict=True))
    return _assemble(cols, rec, np.array(closest), np.array(reached, bool), route, end, h, vehicle, start,
                     (surge_d, yaw_d, pitch_d, turn_d, rec_d))


def _columns(flat: list[float], width: int) -> np.ndarray:
    """The rows of ``width`` values laid end to end in ``flat``, as contiguous columns."""
    return np.fromiter(flat, float, len(flat)).reshape(-1, width).T.copy()


def _wheel_over(route: list[Waypoint], i: int, alpha: float, limits_at) -> float:
    """Distance before waypoint ``i`` where the turn onto the next leg starts (module
    docstring), or -1 where the vehicle turns at the waypoint itself."""
    if i + 1 >= len(route):
        return -1.0
    wp, nxt = route[i], route[i + 1]
    dn, de = nxt.north - wp.north, nxt.east - wp.east
    if math.hypot(dn, de) <= 1e-9:
        return -1.0
    turn = abs(law.wrap(math.atan2(de, dn) - alpha))
    if turn >= math.radians(150.0):
        return -1.0
    radius = wp.speed / limits_at(nxt.speed)[0]
    miss = radius * (1.0 / math.cos(0.5 * turn) - 1.0)
    if miss > 0.8 * wp.acceptance_radius:
        return -1.0
    return radius * math.tan(0.5 * turn) + wp.speed * YAW_LAG_S


def _radii(lat: float) -> tuple[float, float]:
    """``earth.radii`` for one float (R_M, R_N), without numpy's per-call cost."""
    s = math.sin(lat)
    w = 1.0 - earth.E2 * s * s
    r_n = earth.A_M / math.sqrt(w)
    return r_n * (1.0 - earth.E2) / w, r_n


def _vel(u, r, phi, th, psi, k_v, k_w, x_p=0.0):
    """V^n = C_b^n [u, k_v u r - x_p r, k_w u theta] through the water (the terms of
    ``model.laav.sway_heave``)."""
    v, w = k_v * u * r - x_p * r, k_w * u * th
    cr, sr, cp, sp, ch, sh = (math.cos(phi), math.sin(phi), math.cos(th), math.sin(th),
                              math.cos(psi), math.sin(psi))
    return (cp * ch * u + (sr * sp * ch - cr * sh) * v + (cr * sp * ch + sr * sh) * w,
            cp * sh * u + (sr * sp * sh + cr * ch) * v + (cr * sp * sh - sr * ch) * w,
            -sp * u + sr * cp * v + cr * cp * w)


def _assemble(cols, rec, closest, reached, route, end, h, vehicle, start, dyn) -> Flight:
    surge_d, yaw_d, pitch_d, turn_d, rec_d = dyn
    t = np.asarray(cols["t"])
    speed = np.asarray(cols["speed"])
    yaw_rate = np.asarray(cols["yaw_rate"])
    pitch = np.asarray(cols["pitch"])
    turning = np.asarray(cols["turning"], bool)
    duration = np.diff(np.append(t, end))
    k_y = np.array([vehicle.yaw.gain_at(s) for s in speed]) if vehicle.yaw.gain_speed_exponent \
        else np.full(len(t), vehicle.yaw.gain)
    k_p = np.array([vehicle.pitch.gain_at(s) for s in speed]) if vehicle.pitch.gain_speed_exponent \
        else np.full(len(t), vehicle.pitch.gain)
    with np.errstate(divide="ignore", invalid="ignore"):
        rudder = np.where(k_y != 0, yaw_rate / np.where(k_y != 0, k_y, 1.0), 0.0)
        stern = np.where(k_p != 0, pitch / np.where(k_p != 0, k_p, 1.0), 0.0)
    table = CommandTable(t=t, duration=duration, speed=speed, rudder=rudder, stern=stern,
                         yaw_rate=yaw_rate, pitch=pitch, roll=np.asarray(cols["roll"]),
                         roll_trim=np.asarray(cols["trim"]), turning=turning)
    zeros = np.zeros(len(t))

    channels = {
        "surge": TickChannel(t, speed, [surge_d], zeros, cols["u"], cols["du"], zeros),
        "yaw": TickChannel(t, yaw_rate, [yaw_d], zeros, cols["r"], cols["dr"], cols["psi"]),
        "roll": TickChannel(t, table.roll, [turn_d, rec_d], (~turning).astype(int), cols["phi"],
                            cols["dphi"], zeros),
        "pitch": TickChannel(t, pitch, [pitch_d], zeros, cols["th"], cols["dth"], zeros),
    }
    motion = GuidedMotion(table, channels, start.heading, vehicle.yaw.sway, vehicle.pitch.heave,
                          vehicle.yaw.pivot)
    record = Record(np.asarray(rec["t"]), np.asarray(rec["wp"], np.int64), np.asarray(rec["xte"]),
                    np.asarray(rec["ate"]), np.asarray(rec["psi_d"]), np.asarray(rec["z_d"]),
                    closest, reached)
    return Flight(table, motion, record, route, h)
