"""The sensor-suite file: the aiding sensors generated from the same truth as the IMU.

A mission names a suite (``sensors: ../vehicles/sensors/remus100.yaml``) the way it names an
IMU; ``uuvgen generate --sensors none|FILE`` drops or overrides it. One key per sensor, each
optional; a sensor that is absent is not generated::

    schema_version: 1
    name: remus100
    source: data sheets (cited per sensor)
    dvl:
      rate: 5 Hz
      lever_arm: [0.6 m, 0 m, 0.15 m]      # from the IMU, body axes x fwd, y stbd, z down
      misalignment: [0 deg, 0 deg, 45 deg] # roll, pitch, yaw of the DVL frame in the body
      beam_angle: 30 deg
      beam_noise: 0.004 m/s
    pressure: {rate: 1 Hz, noise: 0.005 dbar, resolution: 0.001 dbar}
    gnss: {rate: 1 Hz, horizontal_noise: 1.5 m, vertical_noise: 3 m}
    usbl: {rate: 0.25 Hz, range_noise: 0.5 %, noise_floor: 0.3 m}
    magnetometer: {rate: 10 Hz, noise: 50 nT}

Every physical value is a string with units (``uuvgen.config.units``), SI inside. The fields
every sensor shares (``_Timing``): ``rate`` (at most the mission's rate), ``offset`` (time
of the first sample after the start), ``latency`` (time stamp minus the time the
measurement is valid at), ``lever_arm`` (the sensor's point from the IMU, body axes).
Probabilities are plain numbers in [0, 1] (the unit is in the name: ``*_probability``);
``soft_iron`` is a 3 x 3 matrix of plain numbers (dimensionless).

How each measurement is made from the truth is in the sensor's module of ``uuvgen.sensors``.
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import BeforeValidator, Field, PlainSerializer, WithJsonSchema, model_validator

from uuvgen.config.base import Model, Name, Text
from uuvgen.config.units import Angle, Duration, Frequency, Length, Speed, parse_quantity, quantity

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)


def _parse_vec3(value: Any, si_unit: str) -> Vec3:
    """A list of exactly three quantity strings (x, y, z) -> SI 3-tuple."""
    if isinstance(value, str | bytes) or not isinstance(value, Sequence):
        raise ValueError(f"expected a list of three values (x, y, z) with units of {si_unit}, "
                         f"like [\"0.5 {si_unit}\", \"0 {si_unit}\", \"0.1 {si_unit}\"]")
    if len(value) != 3:
        raise ValueError(f"expected a list of three values (x, y, z), got {len(value)}")
    out = []
    for axis, item in zip("xyz", value, strict=True):
        try:
            out.append(parse_quantity(item, si_unit))
        except ValueError as exc:
            raise ValueError(f"{axis}: {exc}") from None
    return (out[0], out[1], out[2])


def vec3(si_unit: str, description: str):
    return Annotated[
        Vec3,
        BeforeValidator(lambda v: _parse_vec3(v, si_unit)),
        PlainSerializer(lambda v: [f"{x!r} {si_unit}" for x in v]),
        WithJsonSchema({"description": f"{description}: three values (x, y, z) with units "
                                       f"convertible to {si_unit}",
                        "type": "array", "items": {"type": "string"}, "minItems": 3,
                        "maxItems": 3}),
    ]


if TYPE_CHECKING:
    Lever = Vec3
    Euler = Vec3
    MagneticField3 = Vec3
    Fraction = float
    Pressure = float
    MagneticField = float
else:
    Lever = vec3("m", "lever arm from the IMU in body axes")
    Euler = vec3("rad", "roll, pitch, yaw of the sensor frame in the body frame (ZYX)")
    MagneticField3 = vec3("T", "magnetic field, sensor axes")
    Fraction = quantity("dimensionless", "a fraction, e.g. '0.2 %' or '2000 ppm'")
    Pressure = quantity("Pa", "pressure, e.g. '0.01 dbar'")
    MagneticField = quantity("T", "magnetic flux density, e.g. '50 nT'")

Probability = Annotated[float, Field(ge=0.0, le=1.0)]

MAX_LEVER_M = 100.0
MAX_NOISE_FACTOR = 1e6  # any noise above this many SI units is a typo, not a sensor


def _nonneg(name: str, v: float, unit: str) -> None:
    if not v >= 0:
        raise ValueError(f"{name} must be >= 0 {unit} (got {v:g} {unit})")


class _Timing(Model):
    """Rate, start offset, time-stamp latency and mounting point: what every sensor has."""

    rate: Frequency = Field(description="sample rate, at most the mission's rate")
    offset: Duration = Field(0.0, description="time of the first sample after the mission start")
    latency: Duration = Field(0.0, description="time stamp minus the time of validity")
    lever_arm: Lever = Field(ZERO3, description="the sensor's point from the IMU, body axes")

    @model_validator(mode="after")
    def _timing(self):
        if not self.rate > 0:
            raise ValueError(f"rate must be > 0 Hz (got {self.rate:g} Hz)")
        _nonneg("offset", self.offset, "s")
        _nonneg("latency", self.latency, "s")
        if max(abs(x) for x in self.lever_arm) > MAX_LEVER_M:
            raise ValueError(f"lever_arm must be within +-{MAX_LEVER_M:g} m on each axis")
        for name, value in self:
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{name} must be finite")
        return self

    def _nonneg_fields(self, *names: str) -> None:
        for name in names:
            v = getattr(self, name)
            if not 0 <= v <= MAX_NOISE_FACTOR:
                raise ValueError(f"{name} must be >= 0 (got {v:g})")


class DvlSpec(_Timing):
    """A four-beam Janus Doppler velocity log (``uuvgen.sensors.dvl``)."""

    misalignment: Euler = Field(ZERO3, description="roll, pitch, yaw of the DVL frame in the body "
                                                    "frame (ZYX); a 45 deg yaw is the usual X mount")
    beam_angle: Angle = Field(math.radians(30.0), description="beam angle from the DVL z axis")
    beam_noise: Speed = Field(0.0, description="white noise std of each beam velocity per sample")
    beam_bias: Speed = Field(0.0, description="constant bias of each beam velocity")
    scale_factor: Fraction = Field(0.0, description="scale-factor error of every beam (sound speed)")
    beam_dropout_probability: Probability = Field(0.0, description="per beam and sample")
    min_altitude: Length = Field(0.5, description="bottom lock below this altitude is lost")
    max_altitude: Length = Field(100.0, description="bottom lock above this altitude is lost")
    altitude_noise: Length = Field(0.0, description="white noise std of the reported altitude")

    @model_validator(mode="after")
    def _dvl(self):
        if not 0 < self.beam_angle < math.radians(60.0):
            raise ValueError(f"beam_angle must be within (0, 60) deg (got "
                             f"{math.degrees(self.beam_angle):g} deg)")
        self._nonneg_fields("beam_noise", "altitude_noise", "min_altitude", "max_altitude")
        if not abs(self.scale_factor) < 0.5:
            raise ValueError("scale_factor must be within +-50 %")
        if not self.min_altitude < self.max_altitude:
            raise ValueError(f"min_altitude ({self.min_altitude:g} m) must be below max_altitude "
                             f"({self.max_altitude:g} m)")
        return self


class PressureSpec(_Timing):
    """A pressure (depth) sensor (``uuvgen.sensors.pressure``), absolute or gauge."""

    atmosphere: Pressure = Field(101325.0, description="atmospheric pressure the sensor sees at the "
                                                        "surface; '0 dbar' for a gauge sensor")
    bias: Pressure = Field(0.0, description="constant pressure bias")
    noise: Pressure = Field(0.0, description="white noise std per sample")
    resolution: Pressure = Field(0.0, description="quantisation step; 0 for none")

    @model_validator(mode="after")
    def _pressure(self):
        self._nonneg_fields("noise", "resolution")
        if not 0 <= self.atmosphere <= 2e5:
            raise ValueError("atmosphere must be within [0, 20] dbar")
        return self


class GnssSpec(_Timing):
    """A GNSS receiver that fixes only at the surface (``uuvgen.sensors.gnss``)."""

    max_depth: Length = Field(0.2, description="fixes only while the antenna depth is at most this")
    horizontal_noise: Length = Field(0.0, description="white noise std, north and east each")
    vertical_noise: Length = Field(0.0, description="white noise std, up")

    @model_validator(mode="after")
    def _gnss(self):
        self._nonneg_fields("horizontal_noise", "vertical_noise")
        return self


class UsblSpec(_Timing):
    """A USBL fix of the vehicle's transponder by a surface transceiver (``uuvgen.sensors.usbl``);
    the transceiver's position is the mission's ``acoustics.usbl``."""

    range_noise: Fraction = Field(0.0, description="position noise std per axis as a fraction of "
                                                   "slant range, e.g. '0.5 %'")
    noise_floor: Length = Field(0.0, description="added to the range-dependent std, per axis")
    sound_speed: Speed = Field(1500.0, description="mean sound speed of the acoustic path")
    max_range: Length = Field(4000.0, description="no fix beyond this slant range")
    dropout_probability: Probability = Field(0.0, description="probability a ping gives no fix")
    outlier_probability: Probability = Field(0.0, description="probability a fix is an outlier")
    outlier_noise: Length = Field(0.0, description="std per axis of an outlier's extra error")

    @model_validator(mode="after")
    def _usbl(self):
        self._nonneg_fields("range_noise", "noise_floor", "outlier_noise", "max_range")
        if not 100.0 <= self.sound_speed <= 3000.0:
            raise ValueError(f"sound_speed must be within [100, 3000] m/s (got {self.sound_speed:g})")
        return self


class LblSpec(_Timing):
    """Ranges to seabed transponders by two-way travel time (``uuvgen.sensors.lbl``); the
    transponders are the mission's ``acoustics.lbl``."""

    range_noise: Length = Field(0.0, description="white noise std of each range")
    sound_speed: Speed = Field(1500.0, description="mean sound speed of the acoustic paths")
    max_range: Length = Field(10000.0, description="no reply beyond this slant range")
    dropout_probability: Probability = Field(0.0, description="probability a reply is lost")

    @model_validator(mode="after")
    def _lbl(self):
        self._nonneg_fields("range_noise", "max_range")
        if not 100.0 <= self.sound_speed <= 3000.0:
            raise ValueError(f"sound_speed must be within [100, 3000] m/s (got {self.sound_speed:g})")
        return self


def _parse_matrix(value: Any) -> tuple[Vec3, Vec3, Vec3]:
    if isinstance(value, str | bytes) or not isinstance(value, Sequence) or len(value) != 3:
        raise ValueError("expected a 3 x 3 matrix: a list of three rows of three numbers")
    rows = []
    for i, row in enumerate(value):
        if isinstance(row, str | bytes) or not isinstance(row, Sequence) or len(row) != 3:
            raise ValueError(f"row {i}: expected three numbers")
        vals = []
        for x in row:
            if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
                raise ValueError(f"row {i}: expected finite numbers (dimensionless), got {x!r}")
            vals.append(float(x))
        rows.append((vals[0], vals[1], vals[2]))
    return (rows[0], rows[1], rows[2])


IDENTITY3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
Matrix3 = Annotated[tuple[Vec3, Vec3, Vec3], BeforeValidator(_parse_matrix),
                    WithJsonSchema({"type": "array", "description": "3 x 3 matrix of numbers"})]


class MagnetometerSpec(_Timing):
    """A three-axis magnetometer and the compass heading it gives (``uuvgen.sensors.magnetometer``)."""

    misalignment: Euler = Field(ZERO3, description="roll, pitch, yaw of the sensor frame in the body")
    hard_iron: MagneticField3 = Field(ZERO3, description="constant field offset, sensor axes")
    soft_iron: Matrix3 = Field(IDENTITY3, description="matrix S of m = S B + hard_iron (identity: none)")
    noise: MagneticField = Field(0.0, description="white noise std per axis and sample")

    @model_validator(mode="after")
    def _mag(self):
        self._nonneg_fields("noise")
        import numpy as np

        s = np.asarray(self.soft_iron)
        if not abs(float(np.linalg.det(s))) > 1e-3:
            raise ValueError("soft_iron must be an invertible matrix near the identity")
        if max(abs(x) for x in self.hard_iron) > 1e-3:
            raise ValueError("hard_iron must be within +-1 mT per axis")
        return self


SENSOR_KINDS = ("dvl", "pressure", "gnss", "usbl", "lbl", "magnetometer")


class SensorSuite(Model):
    """An aiding-sensor suite (one YAML file); each sensor optional."""

    schema_version: Literal[1]
    name: Name | None = Field(None, description="short name of this suite")
    source: Text | None = Field(None, description="where the figures come from")
    dvl: DvlSpec | None = None
    pressure: PressureSpec | None = None
    gnss: GnssSpec | None = None
    usbl: UsblSpec | None = None
    lbl: LblSpec | None = None
    magnetometer: MagnetometerSpec | None = None

    def sensors(self) -> list[tuple[str, _Timing]]:
        """(name, spec) of every sensor present, in a fixed order."""
        return [(k, getattr(self, k)) for k in SENSOR_KINDS if getattr(self, k) is not None]


# -- what the mission adds: the world the sensors see ------------------------------------

class Seabed(Model):
    """The seabed: a constant depth, a plane (depth at the start and its gradient north/east),
    or a gridded bathymetry file (netCDF: ``lat``, ``lon`` in degrees and ``depth`` in m
    positive down, or ``elevation`` positive up; needs the ``sensors`` extra, xarray)."""

    depth: Length | None = Field(None, description="seabed depth at the mission start")
    slope_north: Fraction = Field(0.0, description="depth gradient northwards, e.g. '2 %' or '5 m/km'")
    slope_east: Fraction = Field(0.0, description="depth gradient eastwards")
    grid: str | None = Field(None, description="netCDF bathymetry file, relative to the mission")

    @model_validator(mode="after")
    def _form(self):
        if (self.depth is None) == (self.grid is None):
            raise ValueError("give depth (a constant or plane seabed) or grid (a bathymetry file)")
        if self.grid is not None and (self.slope_north or self.slope_east):
            raise ValueError("slope_north/slope_east apply to a plane, not a grid")
        if self.depth is not None and not 0 < self.depth <= 12000:
            raise ValueError(f"depth must be within (0, 12000] m (got {self.depth:g} m)")
        for name in ("slope_north", "slope_east"):
            if not abs(getattr(self, name)) <= 10:
                raise ValueError(f"{name} must be within +-10 (m of depth per m)")
        return self


class Site(Model):
    """A fixed point: geodetic latitude, longitude and depth (negative above the sea)."""

    lat: Angle
    lon: Angle
    depth: Length = 0.0


class TrackPoint(Site):
    time: Duration = Field(description="time after the mission start")


class UsblSite(Model):
    """The USBL transceiver: fixed (``lat``, ``lon``, ``depth``) or on a ship ``track``
    (points in time order, linear in lat, lon, depth between them, held beyond the ends)."""

    lat: Angle | None = None
    lon: Angle | None = None
    depth: Length = 0.0
    track: list[TrackPoint] | None = Field(None, min_length=2)

    @model_validator(mode="after")
    def _form(self):
        fixed = self.lat is not None or self.lon is not None
        if fixed == (self.track is not None):
            raise ValueError("give lat and lon (a fixed transceiver) or track (a ship track)")
        if fixed and (self.lat is None or self.lon is None):
            raise ValueError("give both lat and lon")
        if self.track is not None:
            times = [p.time for p in self.track]
            if any(b <= a for a, b in zip(times, times[1:], strict=False)):
                raise ValueError("track: times must increase")
        return self


class Acoustics(Model):
    """Where the acoustic positioning hardware is."""

    usbl: UsblSite | None = None
    lbl: list[Site] | None = Field(None, min_length=1, description="LBL seabed transponders")


def mission_date(value: _dt.date | None) -> float:
    """Decimal year of a date (the World Magnetic Model's time); None -> 2025.0."""
    if value is None:
        return 2025.0
    start = _dt.date(value.year, 1, 1)
    days = (_dt.date(value.year + 1, 1, 1) - start).days
    return value.year + (value - start).days / days
