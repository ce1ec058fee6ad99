"""The mission file: start state and a list of segments of piecewise-constant commands."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field, field_validator, model_validator

from uuvgen.config.base import Model, Name, Text
from uuvgen.config.units import Angle, AngularRate, Duration, Frequency, Length, Speed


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


class Current(Model):
    """A uniform, steady ocean current: the speed and the direction it sets towards
    (clockwise from north), or its north/east components. The LAAV channels describe the
    motion through the water; the velocity over ground adds this current."""

    speed: Speed | None = None
    towards: Angle | None = None
    north: Speed | None = None
    east: Speed | None = None

    @model_validator(mode="after")
    def _form(self):
        polar = self.speed is not None or self.towards is not None
        cartesian = self.north is not None or self.east is not None
        if polar and cartesian:
            raise ValueError("give speed and towards, or north and east, not both")
        if polar and (self.speed is None or self.towards is None):
            raise ValueError("give both speed and towards")
        if not polar and not cartesian:
            raise ValueError("give speed and towards, or north and east")
        if self.speed is not None and self.speed < 0:
            raise ValueError(f"speed must be >= 0 m/s (got {self.speed:g} m/s)")
        for field in ("speed", "north", "east"):
            value = getattr(self, field)
            if value is not None:
                _within(field, value, MAX_CURRENT_MPS, "m/s", 1.0)
        if self.towards is not None:
            _within("towards", self.towards, math.radians(720.0), "deg", math.radians(1.0))
        return self

    @property
    def n_e(self) -> tuple[float, float]:
        """(north, east) components, m/s."""
        if self.speed is not None and self.towards is not None:
            return self.speed * math.cos(self.towards), self.speed * math.sin(self.towards)
        return float(self.north or 0.0), float(self.east or 0.0)


MAX_CURRENT_MPS = 20.0     # an ocean current (the fastest tidal races run at ~8 m/s)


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
    segments: list[Segment] = Field(min_length=1)

    @model_validator(mode="after")
    def _rate(self):
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz (got {self.rate:g} Hz)")
        return self

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.segments))
