"""The IMU error file: what separates the measured IMU output from the error-free one.

The paper's noise model (Eq. 44, printed as "Equation (38)" in the text of Sec. 4.1.3) is

    f~^b = f^b + eps_a + sigma_a        omega~_ib^b = omega_ib^b + eps_g + sigma_g

with eps the deterministic errors and sigma the random ones. This file spells each term out,
per sensor (``gyro``, ``accel``) and per axis (x, y, z of the body frame)::

    schema_version: 1
    name: paper-5.1
    gyro:  {bias: 0.001 deg/h, arw: 0.001 deg/sqrt(h)}
    accel: {bias: 100 ug, vrw: 10 ug/sqrt(Hz)}

Every value is a string with units (``uuvgen.config.units``), either one string (the same on
all three axes) or a list of three (x, y, z). Inside, each field is a 3-tuple of SI floats:

================== ==================== ==================== =====================================
field              gyro (SI)            accel (SI)           meaning
================== ==================== ==================== =====================================
bias               rad/s                m/s^2                constant bias (eps)
arw / vrw          rad/s^0.5            m/s^1.5              white noise: angle / velocity random
                                                             walk N; Allan deviation N/sqrt(tau)
bias_instability   rad/s                m/s^2                Allan-deviation floor B, as data
                                                             sheets state it (Gauss-Markov bias)
correlation_time   s                    s                    Tc of that Gauss-Markov bias;
                                                             required where bias_instability > 0
rrw / arrw         rad/s^1.5            m/s^2.5              bias random walk K; Allan deviation
                                                             K sqrt(tau/3)
scale_factor       1 (give it in ppm)   1 (ppm)              scale-factor error s
misalignment       rad (e.g. arcsec)    rad                  axis non-orthogonality gamma
bias_repeatability rad/s                m/s^2                std of a turn-on bias drawn per seed
================== ==================== ==================== =====================================

``misalignment`` is small-angle non-orthogonality, one angle per axis: gamma_x is how far the
angle between the sensitive y and z axes falls short of 90 deg (gamma_y: z and x; gamma_z: x
and y). Each of the two axes leans gamma/2 toward the other, which is the symmetric matrix
``uuvgen.nav.errors.misalignment_matrix`` builds. A data sheet's misalignment figure is a
bound or a 1-sigma; the file's value is used as one fixed realisation.

How the terms make the measured output, and how sigma of the Gauss-Markov bias follows from B,
is in ``uuvgen.nav.errors``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated, Any, ClassVar, Literal

from pydantic import (
    BeforeValidator,
    Field,
    PlainSerializer,
    WithJsonSchema,
    field_validator,
    model_validator,
)

from uuvgen.config.base import Model, Name, Text
from uuvgen.config.units import parse_quantity

Vec3 = tuple[float, float, float]
ZERO3: Vec3 = (0.0, 0.0, 0.0)
AXES = ("x", "y", "z")


def _parse_axes(value: Any, si_unit: str, sign: str) -> Vec3:
    """One quantity string (all axes) or a list of three (x, y, z) -> 3-tuple of SI floats."""
    if isinstance(value, str):
        x = parse_quantity(value, si_unit)
        values = (x, x, x)
    elif isinstance(value, Sequence) and not isinstance(value, bytes):
        if len(value) != 3:
            raise ValueError(
                f"expected one value for all axes or a list of three (x, y, z), got {len(value)}"
            )
        out = []
        for axis, item in zip(AXES, value, strict=True):
            try:
                out.append(parse_quantity(item, si_unit))
            except ValueError as exc:
                raise ValueError(f"axis {axis}: {exc}") from None
        values = (out[0], out[1], out[2])
    else:
        # a bare number or anything else: parse_quantity words the error
        x = parse_quantity(value, si_unit)
        values = (x, x, x)
    for axis, x in zip(AXES, values, strict=True):
        if not math.isfinite(x):
            raise ValueError(f"axis {axis}: must be finite (got {x})")
        if sign == ">=0" and x < 0:
            raise ValueError(f"axis {axis}: must be >= 0 {si_unit} (got {x})")
        if sign == ">0" and x <= 0:
            raise ValueError(f"axis {axis}: must be > 0 {si_unit} (got {x})")
    return values


def _format_axes(values: Vec3, unit: str, per_unit: float) -> str | list[str]:
    texts = [f"{v / per_unit!r} {unit}" for v in values]
    return texts[0] if values[0] == values[1] == values[2] else texts


def axes_quantity(
    si_unit: str,
    description: str,
    *,
    sign: Literal["any", ">=0", ">0"] = ">=0",
    display_unit: str | None = None,
    per_display_unit: float = 1.0,
):
    """An ``Annotated[Vec3]`` field type: one quantity string or three (x, y, z) -> SI 3-tuple.

    ``display_unit``/``per_display_unit`` choose how the value is written back (``ppm`` for a
    dimensionless scale factor, since pint will not read "1e-05 dimensionless").
    """
    unit = display_unit or si_unit
    return Annotated[
        Vec3,
        BeforeValidator(lambda v: _parse_axes(v, si_unit, sign)),
        PlainSerializer(lambda v: _format_axes(v, unit, per_display_unit)),
        WithJsonSchema(
            {
                "description": f"{description}: a number with units convertible to {si_unit}, "
                "one for all axes or a list of three (x, y, z)",
                "oneOf": [
                    {"type": "string", "examples": [f"1 {unit}"]},
                    {"type": "array", "items": {"type": "string"}, "minItems": 3, "maxItems": 3},
                ],
            }
        ),
    ]


# Per-axis field types, SI inside (plain 3-tuples to a type checker).
if TYPE_CHECKING:
    SignedRate3 = Vec3
    Rate3 = Vec3
    SignedAccel3 = Vec3
    Accel3 = Vec3
    AngleRandomWalk3 = Vec3
    VelocityRandomWalk3 = Vec3
    RateRandomWalk3 = Vec3
    AccelRandomWalk3 = Vec3
    CorrelationTime3 = Vec3
    ScaleFactor3 = Vec3
    Misalignment3 = Vec3
else:
    SignedRate3 = axes_quantity("rad/s", "angular rate", sign="any")
    Rate3 = axes_quantity("rad/s", "angular rate")
    SignedAccel3 = axes_quantity("m/s**2", "acceleration", sign="any")
    Accel3 = axes_quantity("m/s**2", "acceleration")
    AngleRandomWalk3 = axes_quantity("rad/s**0.5", "angle random walk")
    VelocityRandomWalk3 = axes_quantity("m/s**1.5", "velocity random walk")
    RateRandomWalk3 = axes_quantity("rad/s**1.5", "rate random walk")
    AccelRandomWalk3 = axes_quantity("m/s**2.5", "acceleration random walk")
    CorrelationTime3 = axes_quantity("s", "correlation time", sign=">0")
    ScaleFactor3 = axes_quantity(
        "dimensionless", "scale-factor error", sign="any", display_unit="ppm", per_display_unit=1e-6
    )
    Misalignment3 = axes_quantity("rad", "axis non-orthogonality", sign="any")


class _SensorErrors(Model):
    """What both sensors share: the checks and the uniform names the generator reads.

    The fields are declared in each subclass (units differ; the YAML and dump order reads
    bias first).
    """

    @model_validator(mode="after")
    def _needs_correlation_time(self):
        for i, b in enumerate(self.bias_instability):  # type: ignore[attr-defined]
            if b > 0 and self.correlation_time is None:  # type: ignore[attr-defined]
                raise ValueError(
                    f"bias_instability on axis {AXES[i]} needs correlation_time "
                    "(first-order Gauss-Markov Tc, e.g. '300 s')"
                )
        return self

    # Uniform names for the generator: the white-noise and bias-random-walk coefficients.
    @property
    def white_noise(self) -> Vec3:
        raise NotImplementedError

    @property
    def bias_random_walk(self) -> Vec3:
        raise NotImplementedError

    @property
    def is_ideal(self) -> bool:
        """True when every term is zero on every axis (correlation_time alone does nothing)."""
        terms = (
            self.bias,  # type: ignore[attr-defined]
            self.white_noise,
            self.bias_instability,  # type: ignore[attr-defined]
            self.bias_random_walk,
            self.scale_factor,  # type: ignore[attr-defined]
            self.misalignment,  # type: ignore[attr-defined]
            self.bias_repeatability,  # type: ignore[attr-defined]
        )
        return all(v == 0.0 for term in terms for v in term)

    @property
    def has_deterministic_matrix(self) -> bool:
        """True when scale factor or misalignment is non-zero (measured = (I + E) true + ...)."""
        sf, mis = self.scale_factor, self.misalignment  # type: ignore[attr-defined]
        return any(v != 0.0 for v in (*sf, *mis))


class GyroErrors(_SensorErrors):
    """Gyroscope errors (eps_g, sigma_g of Eq. 44) per body axis; SI inside (rad/s, rad/s^0.5)."""

    bias: SignedRate3 = Field(ZERO3, description="constant bias, e.g. '0.001 deg/h'")
    arw: AngleRandomWalk3 = Field(
        ZERO3, description="angle random walk N, e.g. '0.001 deg/sqrt(h)'"
    )
    bias_instability: Rate3 = Field(
        ZERO3, description="bias instability B (Allan-deviation floor), e.g. '1 deg/h'"
    )
    rrw: RateRandomWalk3 = Field(ZERO3, description="rate random walk K, e.g. '0.01 deg/h/sqrt(h)'")
    bias_repeatability: Rate3 = Field(
        ZERO3, description="std of the turn-on bias drawn once per seed, e.g. '1 deg/h'"
    )
    correlation_time: CorrelationTime3 | None = Field(
        None, description="Tc of the first-order Gauss-Markov bias (the data sheet rarely gives it)"
    )
    scale_factor: ScaleFactor3 = Field(ZERO3, description="scale-factor error s, e.g. '150 ppm'")
    misalignment: Misalignment3 = Field(
        ZERO3, description="non-orthogonality gamma_x (y-z), gamma_y (z-x), gamma_z (x-y)"
    )

    @property
    def white_noise(self) -> Vec3:
        """ARW N in rad/s^0.5."""
        return self.arw

    @property
    def bias_random_walk(self) -> Vec3:
        """RRW K in rad/s^1.5."""
        return self.rrw


class AccelErrors(_SensorErrors):
    """Accelerometer errors (eps_a, sigma_a of Eq. 44) per body axis; SI inside (m/s^2, m/s^1.5)."""

    bias: SignedAccel3 = Field(ZERO3, description="constant bias, e.g. '100 ug'")
    vrw: VelocityRandomWalk3 = Field(
        ZERO3, description="velocity random walk N, e.g. '10 ug/sqrt(Hz)' or '0.02 m/s/sqrt(h)'"
    )
    bias_instability: Accel3 = Field(
        ZERO3, description="bias instability B (Allan-deviation floor), e.g. '50 ug'"
    )
    arrw: AccelRandomWalk3 = Field(
        ZERO3, description="acceleration random walk K, e.g. '1 ug/sqrt(s)'"
    )
    bias_repeatability: Accel3 = Field(
        ZERO3, description="std of the turn-on bias drawn once per seed, e.g. '1 mg'"
    )
    correlation_time: CorrelationTime3 | None = Field(
        None, description="Tc of the first-order Gauss-Markov bias (the data sheet rarely gives it)"
    )
    scale_factor: ScaleFactor3 = Field(ZERO3, description="scale-factor error s, e.g. '300 ppm'")
    misalignment: Misalignment3 = Field(
        ZERO3, description="non-orthogonality gamma_x (y-z), gamma_y (z-x), gamma_z (x-y)"
    )

    @property
    def white_noise(self) -> Vec3:
        """VRW N in m/s^1.5."""
        return self.vrw

    @property
    def bias_random_walk(self) -> Vec3:
        """Acceleration random walk K in m/s^2.5."""
        return self.arrw


class ImuSpec(Model):
    """An IMU error specification (one YAML file); a missing sensor is error free."""

    schema_version: Literal[1]
    name: Name | None = Field(None, description="short name of this IMU")
    source: Text | None = Field(None, description="where the figures come from (data sheet, paper)")
    gyro: GyroErrors = Field(default_factory=lambda: GyroErrors.model_validate({}))
    accel: AccelErrors = Field(default_factory=lambda: AccelErrors.model_validate({}))

    @field_validator("gyro", "accel", mode="before")
    @classmethod
    def _empty_is_ideal(cls, v):
        return {} if v is None else v  # "gyro:" with nothing under it

    #: what a run made with an error-free IMU records as its ``imu_yaml`` (not YAML: read it
    #: back with :meth:`from_recorded`)
    IDEAL_TEXT: ClassVar[str] = "none (error-free IMU)"

    @classmethod
    def from_recorded(cls, text: str | None) -> ImuSpec:
        """The spec a run's ``imu_yaml`` attribute records (``IDEAL_TEXT`` or none: ideal)."""
        if not text or text.strip() == cls.IDEAL_TEXT:
            return cls.ideal()
        import yaml

        return cls.model_validate(yaml.safe_load(text))

    @classmethod
    def ideal(cls) -> ImuSpec:
        """The error-free IMU: measured output equals the true output."""
        return cls(schema_version=1, name="ideal", source="no errors")

    @property
    def is_ideal(self) -> bool:
        return self.gyro.is_ideal and self.accel.is_ideal
