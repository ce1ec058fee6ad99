"""The LAAV model (paper Sec. 2): a mission's commands -> the four channels as functions of time.

| channel          | paper      | target on a segment                      | dynamics            |
|------------------|------------|------------------------------------------|---------------------|
| surge speed u    | Eq. 7-8    | the speed setting                        | xi_1, wn_1 (over)   |
| yaw rate r       | Eq. 19-22  | K_dwz(u, rudder) (gain law)              | xi_2, wn_2 (+ T3)   |
| roll phi         | Eq. 24-27  | atan(r u / g) + c u^2 (Eq. 26 + trim)    | turning xi_3, wn_3; |
|                  |            |                                          | recovery xi_4, wn_4 |
| pitch theta      | Eq. 32-33  | K_ds(u, stern plane) (gain law)          | xi_5, wn_5          |

Targets use the segment's steady values (speed setting u, steady yaw rate r), so each
channel is a closed-form piecewise second-order response (``channel.PiecewiseChannel``) and
the whole motion is known exactly at any time. Heading is psi0 + int r dt (r taken as
heading rate; manual: model/index.md), also in closed form. A yaw zero T3 (Eq. 19, which the
paper drops as Eq. 20; beyond the paper, 0 by default) makes the yaw rate r = x + T3 x' of
the channel state x, still in closed form (x'' from Eq. 1). The gain law is K(u) delta for
the paper's vehicle, K (u/u_ref)^n d_ref sign(delta) |delta/d_ref|^m in general. Sway and
heave through the water (beyond the paper, 0 by default) follow the channels:
v = k_v u r - x_p r (x_p the pivot point), w = k_w u theta.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.config.mission import Mission
from uuvgen.config.vehicle import Vehicle
from uuvgen.errors import ConfigError
from uuvgen.model.channel import Dynamics, PiecewiseChannel, State
from uuvgen.nav.motion import MotionSample, Side

__all__ = ["CommandTable", "LaavMotion", "MotionSample", "command_table"]


@dataclass(frozen=True)
class CommandTable:
    """Per-segment commands and the steady targets they mean for the vehicle (SI)."""

    t: np.ndarray          # s, start of each segment
    duration: np.ndarray   # s
    speed: np.ndarray      # m/s, speed setting held on the segment
    rudder: np.ndarray     # rad
    stern: np.ndarray      # rad
    yaw_rate: np.ndarray   # rad/s, steady yaw rate target
    pitch: np.ndarray      # rad, steady pitch target
    roll: np.ndarray       # rad, steady roll target (Eq. 26 + trim)
    roll_trim: np.ndarray  # rad, the trim part c u^2 of it
    turning: np.ndarray    # bool, segment uses the turning roll dynamics

    @property
    def end(self) -> float:
        return float(self.t[-1] + self.duration[-1])


def _steady(target, command, law, speed: float, where: str, channel: str,
            limit: float | None = None):
    """(steady target, command) of one channel on a segment that gives either: the target
    means the command whose steady response is the target (``law.command_for``: target / K(u)
    for the paper's linear law); the command (0 if absent) means target = ``law.response``
    (K(u) command, or K(u) d_ref sign(d) |d/d_ref|^m with a command exponent m).
    A fin with a saturation ``limit`` (rad) holds at most +-limit: a larger command
    saturates; a target that needs more is an error."""
    gain = law.gain_at(speed)
    if target is not None:
        if target != 0.0 and gain == 0.0:
            raise ConfigError(f"{where}: the vehicle's {channel} gain is 0 at the speed setting "
                              f"{speed:g} m/s; expected a speed > 0")
        command = law.command_for(target, speed) if gain else 0.0
        if limit is not None and abs(command) > limit:
            raise ConfigError(f"{where}: needs a fin angle of {math.degrees(command):.3g} deg "
                              f"at {speed:g} m/s; expected at most the vehicle's "
                              f"{math.degrees(limit):g} deg limit")
        return target, command
    command = command or 0.0
    if limit is not None:
        command = min(max(command, -limit), limit)
    return law.response(command, speed), command


def command_table(mission: Mission, vehicle: Vehicle, gravity_mps2: float,
                  source: str = "mission") -> CommandTable:
    """Resolve the mission's segments against the vehicle's gains (rudder <-> yaw-rate target)."""
    n = len(mission.segments)
    cols = {k: np.zeros(n) for k in ("t", "duration", "speed", "rudder", "stern",
                                     "yaw_rate", "pitch", "roll", "roll_trim")}
    speed = mission.start.speed
    t = 0.0
    for i, seg in enumerate(mission.segments):
        if seg.speed is not None:
            speed = seg.speed
        r, rudder = _steady(seg.yaw_rate, seg.rudder, vehicle.yaw, speed,
                            f"{source}: segments[{i}].yaw_rate", "yaw", vehicle.yaw.rudder_limit)
        theta, stern = _steady(seg.pitch, seg.stern, vehicle.pitch, speed,
                               f"{source}: segments[{i}].pitch", "pitch",
                               vehicle.pitch.stern_limit)
        if abs(theta) >= math.radians(80):
            raise ConfigError(f"{source}: segments[{i}]: steady pitch {math.degrees(theta):.1f} deg; "
                              "expected |pitch| < 80 deg")
        cols["t"][i] = t
        cols["duration"][i] = seg.duration
        cols["speed"][i] = speed
        cols["rudder"][i] = rudder
        cols["stern"][i] = stern
        cols["yaw_rate"][i] = r
        cols["pitch"][i] = theta
        # Eq. 26, the steady roll of a level turn, plus the propeller-torque trim c u^2.
        cols["roll_trim"][i] = vehicle.roll.trim * speed**2
        cols["roll"][i] = math.atan(r * speed / gravity_mps2) + cols["roll_trim"][i]
        t += seg.duration
    return CommandTable(turning=cols["yaw_rate"] != 0.0, **cols)


def sway_heave(u, du, r, dr, theta, dtheta, k_v: float, x_p: float, k_w: float):
    """(v, dv/dt, w, dw/dt) through the water from the channels' values: sway
    v = k_v u r - x_p r (the speed-proportional term and the pivot point x_p, m), heave
    w = k_w u theta; None for a velocity whose terms are all zero (the paper's V^b = [u, 0, 0])."""
    v = dv = w = dw = None
    if k_v != 0.0:  # sway: v = k_v u r, dv/dt = k_v (u' r + u r')
        v, dv = k_v * u * r, k_v * (du * r + u * dr)
    if x_p != 0.0:  # pivot point: v = -x_p r, dv/dt = -x_p r'
        vp, dvp = -x_p * r, -x_p * dr
        v, dv = (vp, dvp) if v is None or dv is None else (v + vp, dv + dvp)
    if k_w != 0.0:  # heave: w = k_w u theta, dw/dt = k_w (u' theta + u theta')
        w, dw = k_w * u * theta, k_w * (du * theta + u * dtheta)
    return v, dv, w, dw


class LaavMotion:
    """The LAAV channels of a mission, evaluable at any sorted array of times."""

    def __init__(self, commands: CommandTable, vehicle: Vehicle, start):
        c = commands
        n = len(c.t)
        surge = Dynamics(vehicle.surge.zeta, vehicle.surge.omega_n)
        yaw = Dynamics(vehicle.yaw.zeta, vehicle.yaw.omega_n)
        pitch = Dynamics(vehicle.pitch.zeta, vehicle.pitch.omega_n)
        turn = Dynamics(vehicle.roll.zeta, vehicle.roll.omega_n)
        recover = Dynamics(vehicle.roll.recovery_xi, vehicle.roll.recovery_wn)
        self.commands = commands
        self.heading0 = start.heading
        self.k_v = vehicle.yaw.sway      # v = k_v u r (s) ...
        self.x_p = vehicle.yaw.pivot     # ... - x_p r (m)
        self.k_w = vehicle.pitch.heave   # w = k_w u theta
        self.t3 = vehicle.yaw.zero       # r = x + T3 x' (Eq. 19's zero), s
        self.surge = PiecewiseChannel(c.t, c.speed, [surge] * n, State(start.speed, 0.0))
        self.yaw = PiecewiseChannel(c.t, c.yaw_rate, [yaw] * n, State(0.0, 0.0))
        self.pitch = PiecewiseChannel(c.t, c.pitch, [pitch] * n, State(start.pitch, 0.0))
        self.roll = PiecewiseChannel(
            c.t, c.roll, [turn if k else recover for k in c.turning], State(start.roll, 0.0)
        )

    @property
    def duration(self) -> float:
        return self.commands.end

    @property
    def breakpoints(self) -> np.ndarray:
        """Times (s) where the channels' second derivatives jump: the segment boundaries."""
        return self.commands.t[1:]

    @property
    def bandwidth_rad_s(self) -> float:
        """The fastest natural frequency of the channels (sets the IMU quadrature order)."""
        return max(max(d.omega_n for d in ch.dynamics)
                   for ch in (self.surge, self.yaw, self.roll, self.pitch))

    @property
    def continuous_rates(self) -> bool:
        """Every channel is C1 and the IMU depends on first derivatives only, so no one-sided
        limits are needed, except with both Eq. 19's zero and sway: r = x + T3 x' is only
        C0 (its rate jumps with x''), and so is dv/dt = k_v (u' r + u r')."""
        return not (self.t3 != 0.0 and (self.k_v != 0.0 or self.x_p != 0.0))

    def evaluate(self, t: np.ndarray, side: Side = "right") -> MotionSample:
        u, du, _ = self.surge.evaluate(t)
        r, dr, psi = self.yaw.evaluate(t)
        if self.t3 != 0.0:
            # Eq. 19's zero: the yaw rate is r = x + T3 x' of the channel state x, so
            # r' = x' + T3 x'' and the heading int r = int x + T3 (x - x(0)), x(0) = 0
            ddx = self.yaw.second_derivative(t, r, dr, side)
            r, dr, psi = r + self.t3 * dr, dr + self.t3 * ddx, psi + self.t3 * r
        phi, dphi, _ = self.roll.evaluate(t)
        theta, dtheta, _ = self.pitch.evaluate(t)
        v, dv, w, dw = sway_heave(u, du, r, dr, theta, dtheta, self.k_v, self.x_p, self.k_w)
        return MotionSample(u, du, phi, dphi, theta, dtheta, self.heading0 + psi, r, v, dv, w, dw)
