"""The mission file: start state and a list of segments of piecewise-constant commands."""

from __future__ import annotations

import datetime
import math
from typing import Literal

from pydantic import Field, field_validator, model_validator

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
    segments: list[Segment] = Field(min_length=1)

    @model_validator(mode="after")
    def _rate(self):
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz (got {self.rate:g} Hz)")
        return self

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.segments))
