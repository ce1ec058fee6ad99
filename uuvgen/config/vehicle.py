"""The vehicle file: the 13 LAAV parameters (paper Table 2) and the optional terms beyond it
(roll trim, speed-scaled gains, fin saturation limits, sway and heave; `uuvgen.model.params` lists them all).

Gains are per radian of command, in the response's units (manual: model/paper.md,
"gain units"): ``yaw.gain = "1.2197 deg/s/rad"`` means 1.2197 deg/s of steady yaw rate per
radian of rudder (0.02129 1/s in SI); ``pitch.gain = "1.2839 deg/rad"`` is 1.2839 deg of
steady pitch per radian of stern plane (0.02241).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from uuvgen.config.base import Model
from uuvgen.config.units import (
    Angle,
    Decay,
    Duration,
    Length,
    NaturalFrequency,
    PitchGain,
    RollTrim,
    Speed,
    SwayCoefficient,
    YawGain,
)

Zeta = float  # damping ratio, dimensionless
#: the largest command exponent m a vehicle file may give (a fin's lift is at most
#: quadratic in its angle well before stall; m = 4 is far beyond any physical law)
COMMAND_EXPONENT_MAX = 4.0
#: the largest yaw zero T3 (s): Eq. 19's zero is a lead much faster than the vehicle's
#: slow yaw mode; 60 s is beyond any vehicle's
ZERO_MAX_S = 60.0
#: the largest |pivot point| x_p (m): a few vehicle lengths for any vehicle (REMUS: ~4 m)
PIVOT_MAX_M = 1000.0


class Surge(Model):
    """Surge speed, Eq. 7-8: overdamped second order (zeta > 1) toward the speed setting."""

    zeta: Zeta = Field(gt=1.0, description="xi_1, surge damping ratio (> 1, overdamped)")
    omega_n: NaturalFrequency = Field(description="omega_n1, surge natural frequency")

    @model_validator(mode="after")
    def _positive(self):
        if self.omega_n <= 0:
            raise ValueError("omega_n must be > 0 rad/s")
        return self


class _SpeedScaledGain(Model):
    if TYPE_CHECKING:  # the subclasses' fields, named here for the type checker
        gain: float
        omega_n: float

    gain_speed_exponent: float = Field(0.0, description="n in K(u) = K (u/u_ref)^n")
    gain_reference_speed: Speed | None = Field(None, description="u_ref in K(u) = K (u/u_ref)^n")
    gain_command_exponent: float = Field(
        1.0, description="m in the steady response K(u) d_ref sign(d) |d/d_ref|^m to the "
        "command d; 1 = linear (paper)")
    gain_reference_command: Angle | None = Field(
        None, description="d_ref in K(u) d_ref sign(d) |d/d_ref|^m: the command at which K is "
        "the secant gain (response / command)")

    @model_validator(mode="after")
    def _check(self):
        if self.omega_n <= 0:
            raise ValueError("omega_n must be > 0 rad/s")
        if self.gain_speed_exponent != 0.0 and (
            self.gain_reference_speed is None or self.gain_reference_speed <= 0
        ):
            raise ValueError("gain_speed_exponent needs gain_reference_speed > 0 m/s")
        if not 0.0 < self.gain_command_exponent <= COMMAND_EXPONENT_MAX:
            raise ValueError(f"gain_command_exponent must be in (0, {COMMAND_EXPONENT_MAX:g}] "
                             f"(got {self.gain_command_exponent:g})")
        if self.gain_command_exponent != 1.0 and (
            self.gain_reference_command is None or self.gain_reference_command <= 0
        ):
            raise ValueError("gain_command_exponent needs gain_reference_command > 0 deg")
        return self

    @property
    def linear_in_command(self) -> bool:
        """The paper's law: the steady response is K(u) times the command."""
        return self.gain_command_exponent == 1.0 or self.gain_reference_command is None

    def response(self, command: float, speed_mps: float) -> float:
        """The steady response to ``command`` (rad) at the speed setting u (m/s):
        K(u) d_ref sign(d) |d/d_ref|^m, which is K(u) d for m = 1 (evaluated so, bit for bit)."""
        gain = self.gain_at(speed_mps)
        if self.linear_in_command:
            return gain * command
        d_ref = float(self.gain_reference_command)  # type: ignore[arg-type]
        return gain * d_ref * math.copysign(abs(command / d_ref) ** self.gain_command_exponent,
                                            command)

    def command_for(self, target: float, speed_mps: float) -> float:
        """The command (rad) whose steady response is ``target`` at u (m/s): the inverse of
        ``response`` (``target / K(u)`` for m = 1); the gain must not be 0."""
        gain = self.gain_at(speed_mps)
        if self.linear_in_command:
            return target / gain
        d_ref = float(self.gain_reference_command)  # type: ignore[arg-type]
        return math.copysign(d_ref * (abs(target) / (abs(gain) * d_ref))
                             ** (1.0 / self.gain_command_exponent), target / gain)

    def gain_at(self, speed_mps: float) -> float:
        """K(u) = K (u/u_ref)^n, evaluated at the speed setting u (m/s)."""
        if self.gain_speed_exponent == 0.0 or self.gain_reference_speed is None:
            return self.gain
        return self.gain * (max(speed_mps, 0.0) / self.gain_reference_speed) ** self.gain_speed_exponent


def _check_limit(limit: float | None, fin: str) -> None:
    if limit is not None and not 0.0 < limit <= math.pi / 2:
        raise ValueError(f"{fin}_limit must be in (0, 90] deg (got {math.degrees(limit):g} deg)")


class Yaw(_SpeedScaledGain):
    """Yaw rate, Eq. 21-22: underdamped second order toward K_dwz(u) * rudder."""

    gain: YawGain = Field(description="K_dwz: steady yaw rate per radian of rudder")
    zeta: Zeta = Field(gt=0.0, description="xi_2, yaw damping ratio")
    omega_n: NaturalFrequency = Field(description="omega_n2, yaw natural frequency")
    rudder_limit: Angle | None = Field(
        None, description="rudder saturation: |rudder| <= this; absent = unlimited")
    sway: SwayCoefficient = Field(
        0.0, description="k_v in the sway v = k_v u r through the water, s; 0 = none (paper)")
    pivot: Length = Field(
        0.0, description="x_p, the pivot point: the body point x_p ahead of the origin does not "
        "sideslip in a turn, so the sway through the water is v = -x_p r (m); 0 = none (paper)")
    zero: Duration = Field(
        0.0, description="T3, Eq. 19's zero: the yaw rate is r = x + T3 x' of the channel "
        "state x (s); 0 = none (the paper's Eq. 20-21)")

    @model_validator(mode="after")
    def _limit(self):
        _check_limit(self.rudder_limit, "rudder")
        if not abs(self.pivot) <= PIVOT_MAX_M:
            raise ValueError(f"pivot must be within +-{PIVOT_MAX_M:g} m (got {self.pivot:g} m)")
        if not 0.0 <= self.zero <= ZERO_MAX_S:
            raise ValueError(f"zero (T3) must be in [0, {ZERO_MAX_S:g}] s (got {self.zero:g} s)")
        return self


class Pitch(_SpeedScaledGain):
    """Pitch angle, Eq. 32-33: underdamped second order toward K_ds(u) * stern plane."""

    gain: PitchGain = Field(description="K_ds: steady pitch per radian of stern plane")
    zeta: Zeta = Field(gt=0.0, description="xi_5, pitch damping ratio")
    omega_n: NaturalFrequency = Field(description="omega_n5, pitch natural frequency")
    stern_limit: Angle | None = Field(
        None, description="stern-plane saturation: |stern| <= this; absent = unlimited")
    heave: float = Field(
        0.0, description="k_w in the heave w = k_w u theta through the water; 0 = none (paper)")

    @model_validator(mode="after")
    def _limit(self):
        _check_limit(self.stern_limit, "stern")
        return self


class RollRecovery(Model):
    """Roll after a turn (Eq. 27), read as a second-order free response (docs/model/paper.md, "Roll recovery").

    The recovery obeys phi'' + 2 xi4 wn4 phi' + wn4^2 (phi - phi_trim) = 0 from the roll state
    at the end of the turn. Its envelope decays as exp(-decay t) with decay = xi4 * wn4 (the
    paper's varsigma). Give any two of ``decay``, ``zeta``, ``omega_n``; all three must agree.
    """

    decay: Decay | None = Field(None, description="varsigma = xi_4 * omega_n4, envelope decay rate")
    zeta: Zeta | None = Field(None, gt=0.0, description="xi_4, recovery damping ratio")
    omega_n: NaturalFrequency | None = Field(None, description="omega_n4, recovery natural frequency")

    @model_validator(mode="after")
    def _two_of_three(self):
        given = [v is not None for v in (self.decay, self.zeta, self.omega_n)]
        if sum(given) < 2:
            raise ValueError("give two of decay, zeta, omega_n")
        if self.omega_n is not None and self.omega_n <= 0:
            raise ValueError("omega_n must be > 0 rad/s")
        if self.decay is not None and self.decay <= 0:
            raise ValueError("decay must be > 0 1/s")
        if (self.decay is not None and self.zeta is not None and self.omega_n is not None
                and not math.isclose(self.decay, self.zeta * self.omega_n, rel_tol=1e-3)):
            raise ValueError(
                f"decay ({self.decay:g} 1/s) must equal zeta*omega_n "
                f"({self.zeta * self.omega_n:g} 1/s) to 0.1 %"
            )
        return self

    @property
    def xi(self) -> float:
        if self.zeta is not None:
            return self.zeta
        assert self.decay is not None and self.omega_n is not None  # two of three, validated
        return self.decay / self.omega_n

    @property
    def wn(self) -> float:
        if self.omega_n is not None:
            return self.omega_n
        assert self.decay is not None and self.zeta is not None  # two of three, validated
        return self.decay / self.zeta


class Roll(Model):
    """Roll, Eq. 24-27: toward phi_max = atan(r u / g) (+ trim c u^2) while turning."""

    zeta: Zeta = Field(gt=0.0, description="xi_3, roll damping ratio (turning)")
    omega_n: NaturalFrequency = Field(description="omega_n3, roll natural frequency (turning)")
    recovery: RollRecovery | None = Field(
        None, description="roll recovery after a turn; absent = the turning dynamics (xi_3, omega_n3)"
    )
    trim: RollTrim = Field(0.0, description="c in phi_trim = c u^2 (propeller torque), rad/(m/s)^2")

    @model_validator(mode="after")
    def _positive(self):
        if self.omega_n <= 0:
            raise ValueError("omega_n must be > 0 rad/s")
        return self

    @property
    def recovery_xi(self) -> float:
        return self.recovery.xi if self.recovery is not None else self.zeta

    @property
    def recovery_wn(self) -> float:
        return self.recovery.wn if self.recovery is not None else self.omega_n


class Vehicle(Model):
    schema_version: Literal[1]
    name: str = "vehicle"
    description: str | None = None
    surge: Surge
    yaw: Yaw
    roll: Roll
    pitch: Pitch
    provenance: dict | None = None

    @property
    def has_sway_heave(self) -> bool:
        """The vehicle sways or heaves through the water (V^b != [u, 0, 0])."""
        return self.yaw.sway != 0.0 or self.yaw.pivot != 0.0 or self.pitch.heave != 0.0
