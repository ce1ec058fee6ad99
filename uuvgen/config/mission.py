"""The mission file: start state and a list of segments of piecewise-constant commands, or a
route (``waypoints`` and ``patterns``) flown by the guidance and autopilot (``uuvgen.guidance``)."""

from __future__ import annotations

import datetime
import math
from typing import Annotated, Literal

from pydantic import Field, PrivateAttr, field_validator, model_validator

from uuvgen.config.base import Model, Name, Text
from uuvgen.config.sensors import Acoustics, Seabed
from uuvgen.config.units import Acceleration, Angle, AngularRate, Duration, Frequency, Length, Speed


class Start(Model):
    """Initial state. Speed is also the initial speed setting; roll and pitch default to 0.
    ``time`` is the time stamp of the initial state (default 0 s): a plan re-creating a trial
    window from T0 starts at T0, so the run shares the trial's time axis. ``utc`` (optional,
    ISO 8601 with a zone, e.g. ``2026-12-15T08:30:00Z``) is the UTC time of the initial
    state: exports with absolute stamps (TUM, EuRoC, ROS bags) are stamped from it."""

    time: Duration = 0.0
    utc: str | None = Field(None, description="UTC time of the initial state, ISO 8601 "
                                              "with a zone, e.g. '2026-12-15T08:30:00Z'")
    lat: Angle
    lon: Angle
    depth: Length
    heading: Angle
    speed: Speed = 0.0
    roll: Angle = 0.0
    pitch: Angle = 0.0

    @field_validator("utc", mode="before")
    @classmethod
    def _utc(cls, v):
        if v is None:
            return None
        import datetime as dt

        if isinstance(v, dt.datetime):  # YAML reads an unquoted time stamp as one
            d = v
        else:
            try:
                d = dt.datetime.fromisoformat(str(v).strip())
            except ValueError:
                raise ValueError(f"expected an ISO 8601 UTC time such as "
                                 f"2026-12-15T08:30:00Z (got {v!r})") from None
        if d.tzinfo is None:
            raise ValueError(f"{str(v)!r} has no time zone; add Z for UTC")
        d = d.astimezone(dt.UTC)
        if not 1970 <= d.year <= 2200:
            raise ValueError(f"must be within 1970..2200 (got {d.year})")
        return d.strftime("%Y-%m-%dT%H:%M:%S") + (f".{d.microsecond:06d}".rstrip("0")
                                                  if d.microsecond else "") + "Z"

    @model_validator(mode="after")
    def _ranges(self):
        if abs(self.lat) > math.radians(89.0):
            raise ValueError("lat must be within +-89 deg (navigation frame singular at the poles)")
        if self.speed < 0:
            raise ValueError("speed must be >= 0 m/s")
        _within("time", self.time, MAX_TIME_S, "s", 1.0)
        _within("lon", self.lon, math.radians(360.0), "deg", math.radians(1.0))
        _within("heading", self.heading, math.radians(720.0), "deg", math.radians(1.0))
        _within("roll", self.roll, math.radians(180.0), "deg", math.radians(1.0))
        if not abs(self.pitch) < math.pi / 2:
            raise ValueError(f"pitch must be within (-90, 90) deg (got {math.degrees(self.pitch):g} deg)")
        if not -1000.0 <= self.depth <= 12000.0:
            raise ValueError(f"depth must be within [-1000, 12000] m (got {self.depth:g} m)")
        _within("speed", self.speed, MAX_SPEED_MPS, "m/s", 1.0)
        return self


# Ranges of the mission's values: far beyond any vehicle, well inside what the models and
# the time axis can represent (uuvgen.config.limits explains the others).
MAX_TIME_S = 1e10          # |start.time|: 317 years (a Unix time is 1.8e9 s)
MAX_DURATION_S = 1e10      # a segment
MAX_SPEED_MPS = 1000.0     # speed settings (a fast torpedo does 100 m/s)
MAX_RATE_RAD_S = 10.0      # a yaw-rate target (573 deg/s)


def _within(field: str, value: float, limit: float, unit: str, per_unit: float) -> None:
    if not abs(value) <= limit:
        raise ValueError(f"{field} must be within +-{limit / per_unit:g} {unit} "
                         f"(got {value / per_unit:g} {unit})")


class Segment(Model):
    """One mission segment. ``speed`` is a setting held until changed; rudder/stern are 0
    unless given; ``yaw_rate``/``pitch`` are alternatives giving the steady-state target."""

    duration: Duration
    speed: Speed | None = None
    rudder: Angle | None = None
    stern: Angle | None = None
    yaw_rate: AngularRate | None = None
    pitch: Angle | None = None
    note: Text | None = None

    @field_validator("duration")
    @classmethod
    def _positive(cls, v: float) -> float:
        if not v > 0:
            raise ValueError(f"duration must be > 0 s (got {v:g} s)")
        if v > MAX_DURATION_S:
            raise ValueError(f"duration must be <= {MAX_DURATION_S:g} s")
        return v

    @model_validator(mode="after")
    def _check(self):
        if self.rudder is not None and self.yaw_rate is not None:
            raise ValueError("give rudder or yaw_rate, not both")
        if self.stern is not None and self.pitch is not None:
            raise ValueError("give stern or pitch, not both")
        if self.speed is not None and self.speed < 0:
            raise ValueError("speed must be >= 0 m/s")
        if self.speed is not None:
            _within("speed", self.speed, MAX_SPEED_MPS, "m/s", 1.0)
        for field in ("rudder", "stern"):
            value = getattr(self, field)
            if value is not None:
                _within(field, value, math.pi, "deg", math.radians(1.0))
        if self.yaw_rate is not None:
            _within("yaw_rate", self.yaw_rate, MAX_RATE_RAD_S, "deg/s", math.radians(1.0))
        if self.pitch is not None and not abs(self.pitch) < math.pi / 2:
            raise ValueError(f"pitch must be within (-90, 90) deg (got {math.degrees(self.pitch):g} deg)")
        return self


class _Vector(Model):
    """A horizontal current vector: the speed and the direction it sets towards (clockwise
    from north), or its north/east components."""

    speed: Speed | None = None
    towards: Angle | None = None
    north: Speed | None = None
    east: Speed | None = None

    def _vector_form(self, required: bool = True) -> bool:
        """Check the vector's form; True when one is given (``required``: one must be)."""
        polar = self.speed is not None or self.towards is not None
        cartesian = self.north is not None or self.east is not None
        if polar and cartesian:
            raise ValueError("give speed and towards, or north and east, not both")
        if polar and (self.speed is None or self.towards is None):
            raise ValueError("give both speed and towards")
        if required and not polar and not cartesian:
            raise ValueError("give speed and towards, or north and east")
        if self.speed is not None and self.speed < 0:
            raise ValueError(f"speed must be >= 0 m/s (got {self.speed:g} m/s)")
        for field in ("speed", "north", "east"):
            value = getattr(self, field)
            if value is not None:
                _within(field, value, MAX_CURRENT_MPS, "m/s", 1.0)
        if self.towards is not None:
            _within("towards", self.towards, math.radians(720.0), "deg", math.radians(1.0))
        return polar or cartesian

    @property
    def n_e(self) -> tuple[float, float]:
        """(north, east) components, m/s."""
        if self.speed is not None and self.towards is not None:
            return self.speed * math.cos(self.towards), self.speed * math.sin(self.towards)
        return float(self.north or 0.0), float(self.east or 0.0)


class CurrentLayer(_Vector):
    """One row of a depth profile: the current at ``depth`` (m, positive down)."""

    depth: Length

    @model_validator(mode="after")
    def _form(self):
        self._vector_form()
        if not -1000.0 <= self.depth <= 12000.0:
            raise ValueError(f"depth must be within [-1000, 12000] m (got {self.depth:g} m)")
        return self


class CurrentVariation(Model):
    """A first-order Gauss-Markov variation in time of each horizontal component
    (``uuvgen.nav.current``): standard deviation ``sigma``, ``correlation_time``, and the
    ``seed`` of its own random stream (default: the mission's seed; the IMU noise of a seed
    does not change with it)."""

    sigma: Speed
    correlation_time: Duration
    seed: int | None = Field(None, ge=0, lt=2**63, description="0 <= seed < 2**63")

    @model_validator(mode="after")
    def _ranges(self):
        if not self.sigma >= 0:
            raise ValueError(f"sigma must be >= 0 m/s (got {self.sigma:g} m/s)")
        _within("sigma", self.sigma, MAX_CURRENT_MPS, "m/s", 1.0)
        if not MIN_CORRELATION_S <= self.correlation_time <= MAX_DURATION_S:
            raise ValueError(f"correlation_time must be within [{MIN_CORRELATION_S:g}, "
                             f"{MAX_DURATION_S:g}] s, a slow variation (got "
                             f"{self.correlation_time:g} s)")
        return self


class CurrentTrend(Model):
    """A linear change of the current in time from the mission start, per component
    (m/s^2; e.g. "0.05 m/s/h")."""

    north: Acceleration = 0.0
    east: Acceleration = 0.0

    @model_validator(mode="after")
    def _ranges(self):
        for field in ("north", "east"):
            _within(field, getattr(self, field), MAX_CURRENT_TREND_MPS2, "m/s^2", 1.0)
        return self


class Current(_Vector):
    """The ocean current over ground (``uuvgen.nav.current``): a uniform vector (speed and
    the direction it sets towards, clockwise from north, or north/east components), or a
    depth ``profile`` (rows of depth and vector, depths strictly increasing); optionally a
    linear ``trend`` in time and a Gauss-Markov ``variation``. The LAAV channels describe
    the motion through the water; the velocity over ground adds this current."""

    profile: list[CurrentLayer] | None = None
    trend: CurrentTrend | None = None
    variation: CurrentVariation | None = None

    @model_validator(mode="after")
    def _form(self):
        if self.profile is None:
            self._vector_form()
            return self
        if self._vector_form(required=False):
            raise ValueError("give a uniform current (speed and towards, or north and east) "
                             "or a depth profile, not both")
        if len(self.profile) < 2:
            raise ValueError(f"profile needs at least two rows (got {len(self.profile)})")
        for i in range(1, len(self.profile)):
            a, b = self.profile[i - 1].depth, self.profile[i].depth
            if not b > a:
                raise ValueError(f"profile depths must increase strictly (row {i}: {b:g} m "
                                 f"after {a:g} m)")
        return self

    @property
    def n_e(self) -> tuple[float, float]:
        """(north, east) components of a uniform current, m/s (at the mission start, when
        it has a trend or a variation). A depth profile has no single value."""
        if self.profile is not None:
            raise ValueError("a current with a depth profile has no single (north, east) value")
        return super().n_e

    @property
    def steady(self) -> bool:
        """True for a uniform current constant in time (no profile, trend or variation)."""
        return self.profile is None and self.trend is None and self.variation is None


MAX_CURRENT_MPS = 20.0     # an ocean current (the fastest tidal races run at ~8 m/s)
MAX_CURRENT_TREND_MPS2 = 0.01   # a trend in time (a tide turns 2 m/s in ~6 h: 1e-4 m/s^2)
MIN_CORRELATION_S = 60.0   # a slowly varying current; faster fluctuations are turbulence


# --- a route: waypoints and survey patterns (uuvgen.guidance; manual: guide/plan.md) ---

MAX_ROUTE_M = 1e7          # a waypoint's north/east offset, a pattern's lengths (10 000 km)


def _one_position(m, prefix: str = "") -> None:
    geo = m.lat is not None or m.lon is not None
    local = m.north is not None or m.east is not None
    if geo and local:
        raise ValueError(f"give {prefix}lat and lon, or {prefix}north and east, not both")
    if geo and (m.lat is None or m.lon is None):
        raise ValueError(f"give both {prefix}lat and {prefix}lon")
    if local and (m.north is None or m.east is None):
        raise ValueError(f"give both {prefix}north and {prefix}east")
    if geo and m.lat is not None and abs(m.lat) > math.radians(89.0):
        raise ValueError(f"{prefix}lat must be within +-89 deg")
    for f in ("north", "east"):
        v = getattr(m, f)
        if v is not None:
            _within(prefix + f, v, MAX_ROUTE_M, "m", 1.0)


def _leg_values(m) -> None:
    if m.depth is not None and m.altitude is not None:
        raise ValueError("give depth or altitude, not both")
    if m.speed is not None and not 0 < m.speed <= MAX_SPEED_MPS:
        raise ValueError(f"speed must be > 0 m/s and <= {MAX_SPEED_MPS:g} m/s (got {m.speed:g} m/s)")
    if m.depth is not None and not -1000.0 <= m.depth <= 12000.0:
        raise ValueError(f"depth must be within [-1000, 12000] m (got {m.depth:g} m)")
    if m.altitude is not None and not 0 < m.altitude <= 12000.0:
        raise ValueError(f"altitude must be within (0, 12000] m (got {m.altitude:g} m)")
    r = m.acceptance_radius
    if r is not None and not 0 < r <= MAX_ROUTE_M:
        raise ValueError(f"acceptance_radius must be > 0 m (got {r:g} m)")


class Waypoint(Model):
    """A waypoint: where (``lat``/``lon``, or ``north``/``east`` metres from the start) and how
    the leg to it is flown (``speed``, ``depth`` or ``altitude`` above the seabed; each held from
    the previous waypoint when absent), when it counts as reached (``acceptance_radius``), and
    an optional ``loiter`` (circling at the waypoint for that long)."""

    lat: Angle | None = None
    lon: Angle | None = None
    north: Length | None = None
    east: Length | None = None
    speed: Speed | None = None
    depth: Length | None = None
    altitude: Length | None = None
    acceptance_radius: Length | None = None
    loiter: Duration | None = None
    glide: bool = Field(False, description="depth changes linearly along the leg (a glide), "
                                           "not at the leg's start")
    note: Text | None = None

    @model_validator(mode="after")
    def _check(self):
        _one_position(self)
        if self.lat is None and self.north is None:
            raise ValueError("give lat and lon, or north and east")
        _leg_values(self)
        if self.loiter is not None and not 0 <= self.loiter <= MAX_DURATION_S:
            raise ValueError(f"loiter must be >= 0 s (got {self.loiter:g} s)")
        return self


class _Pattern(Model):
    """Common keys of a pattern: where it starts (``lat``/``lon`` or ``north``/``east``, default
    the vehicle's start), its axis ``heading``, and how its legs are flown."""

    lat: Angle | None = None
    lon: Angle | None = None
    north: Length | None = None
    east: Length | None = None
    heading: Angle = 0.0
    speed: Speed | None = None
    depth: Length | None = None
    altitude: Length | None = None
    acceptance_radius: Length | None = None

    @model_validator(mode="after")
    def _common(self):
        _one_position(self)
        _leg_values(self)
        _within("heading", self.heading, math.radians(720.0), "deg", math.radians(1.0))
        for f, v in self:
            if f in ("line_length", "spacing", "length", "width") and v is not None:
                if not 0 < v <= MAX_ROUTE_M:
                    raise ValueError(f"{f} must be > 0 m and <= {MAX_ROUTE_M:g} m (got {v:g} m)")
        return self


Turn = Literal["starboard", "port"]


class Lawnmower(_Pattern):
    """``lines`` parallel lines of ``line_length`` along ``heading``, ``spacing`` apart, the
    first from the pattern's origin, stepping over to ``turn`` side (starboard = right of the
    first line's direction)."""

    type: Literal["lawnmower"]
    line_length: Length
    spacing: Length
    lines: int = Field(ge=1, le=10000)
    turn: Turn = "starboard"


class Racetrack(_Pattern):
    """Two parallel legs of ``length`` along ``heading``, ``width`` apart, joined at the ends,
    flown ``laps`` times (turning to ``turn`` side)."""

    type: Literal["racetrack"]
    length: Length
    width: Length
    laps: int = Field(1, ge=1, le=10000)
    turn: Turn = "starboard"


class ExpandingSquare(_Pattern):
    """A search from its origin: legs along ``heading`` and then turning 90 deg to ``turn`` side
    each time, their lengths 1, 1, 2, 2, 3, 3, ... times ``spacing``, ``legs`` of them."""

    type: Literal["expanding_square"]
    spacing: Length
    legs: int = Field(ge=1, le=10000)
    turn: Turn = "starboard"


class DiveProfile(_Pattern):
    """A yo-yo along ``heading`` for ``length``: gliding between ``shallow`` and ``deep`` depth at
    the flight-path angle ``glide_angle``, starting with a descent."""

    type: Literal["dive_profile"]
    length: Length
    shallow: Length
    deep: Length
    glide_angle: Angle

    @model_validator(mode="after")
    def _depths(self):
        if not 0 <= self.shallow < self.deep <= 12000.0:
            raise ValueError("shallow and deep must satisfy 0 m <= shallow < deep <= 12000 m")
        if not 0 < self.glide_angle < math.radians(60.0):
            raise ValueError("glide_angle must be within (0, 60) deg")
        if self.depth is not None or self.altitude is not None:
            raise ValueError("a dive profile takes shallow and deep, not depth or altitude")
        return self


Pattern = Annotated[Lawnmower | Racetrack | ExpandingSquare | DiveProfile,
                    Field(discriminator="type")]


class GuidanceSettings(Model):
    """The guidance law and autopilot (manual: guide/plan.md); every key has a default."""

    autopilot_rate: Frequency = Field(10.0, description="command update rate")
    lookahead: Length = Field(20.0, description="LOS lookahead distance Delta")
    integral_gain: float = Field(0.5, ge=0.0, le=10.0,
                                 description="ILOS integral gain kappa (dimensionless)")
    acceptance_radius: Length = Field(10.0, description="default circle of acceptance")
    max_yaw_rate: AngularRate = Field(math.radians(6.0), description="yaw-rate command limit "
                                      "(lowered by the vehicle's rudder limit)")
    max_pitch: Angle = Field(math.radians(15.0), description="pitch command limit "
                             "(lowered by the vehicle's stern-plane limit)")
    top_speed: Speed = Field(3.0, description="the vehicle's top speed through the water")
    current_feedforward: bool = Field(True, description="crab into the current the vehicle "
                                      "measures (ground minus water velocity)")
    max_duration: Duration | None = Field(None, description="give up past this flight time "
                                          "(default: 3 x the plan's estimate + 10 min)")

    @model_validator(mode="after")
    def _check(self):
        if not 0 < self.autopilot_rate <= 1000.0:
            raise ValueError("autopilot_rate must be within (0, 1000] Hz")
        if not 0 < self.lookahead <= 1e5:
            raise ValueError("lookahead must be within (0, 1e5] m")
        if not 0 < self.acceptance_radius <= 1e5:
            raise ValueError("acceptance_radius must be within (0, 1e5] m")
        if not 0 < self.max_yaw_rate <= MAX_RATE_RAD_S:
            raise ValueError("max_yaw_rate must be > 0 deg/s")
        if not 0 < self.max_pitch < math.radians(80.0):
            raise ValueError("max_pitch must be within (0, 80) deg")
        if not 0 < self.top_speed <= MAX_SPEED_MPS:
            raise ValueError("top_speed must be > 0 m/s")
        if self.max_duration is not None and not 0 < self.max_duration <= MAX_DURATION_S:
            raise ValueError("max_duration must be > 0 s")
        return self


class Mission(Model):
    schema_version: Literal[1]
    name: Name
    vehicle: str | None = Field(None, description="vehicle file, relative to this file")
    imu: str | None = Field(None, description="IMU spec file, relative to this file; absent = ideal")
    rate: Frequency
    seed: int = Field(0, ge=0, lt=2**63, description="noise seed, 0 <= seed < 2**63")
    gravity: Literal["constant", "wgs84"] = "constant"
    start: Start
    current: Current | None = None
    sensors: str | None = Field(None, description="aiding-sensor suite file, relative to this file")
    seabed: Seabed | None = Field(None, description="the seabed the DVL locks on")
    acoustics: Acoustics | None = Field(None, description="USBL transceiver position or ship track")
    date: datetime.date | None = Field(None, description="date of the run (magnetic model)")
    segments: list[Segment] = Field(default_factory=list,
                                    description="timed command segments (the paper's Table 3 form)")
    waypoints: list[Waypoint] | None = Field(
        None, description="a route flown by the guidance and autopilot (before any patterns)")
    patterns: list[Pattern] | None = Field(None, description="survey patterns expanding to waypoints")
    guidance: GuidanceSettings | None = Field(None, description="guidance and autopilot settings")
    _flown_s: float | None = PrivateAttr(None)

    @model_validator(mode="after")
    def _rate(self):
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz (got {self.rate:g} Hz)")
        return self

    @model_validator(mode="after")
    def _plan_form(self):
        routed = bool(self.waypoints) or bool(self.patterns)
        if self.segments and routed:
            raise ValueError("give segments, or waypoints/patterns, not both")
        if not self.segments and not routed:
            raise ValueError("segments: give at least one segment (or waypoints/patterns)")
        if self.guidance is not None and not routed:
            raise ValueError("guidance: applies to waypoints/patterns, not segments")
        return self

    @property
    def guided(self) -> bool:
        """True for a route of waypoints/patterns (flown by ``uuvgen.guidance``)."""
        return not self.segments

    @property
    def duration(self) -> float:
        """The run's length, s: the sum of the segments, or for a route the time the flight
        took (``uuvgen.guidance.fly_mission`` sets it; before, an estimate from the plan)."""
        if self.segments:
            return float(sum(s.duration for s in self.segments))
        if self._flown_s is not None:
            return self._flown_s
        from uuvgen.guidance.plan import planned_duration

        return planned_duration(self)

    def flown(self, duration_s: float) -> Mission:
        """A copy of this route mission whose ``duration`` is the flight's."""
        out = self.model_copy()
        out._flown_s = float(duration_s)
        return out
