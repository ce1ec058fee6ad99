"""The study file: which missions, how many runs, and what varies from run to run.

::

    schema_version: 1
    name: lawnmower-mc
    missions: [../missions/lawnmower.yaml]   # paths relative to this file
    runs: 200                                # per mission
    seed: 7                                  # base seed of every draw
    vary:
      imu.gyro.arw: {dist: loguniform, low: 0.05 deg/sqrt(h), high: 0.2 deg/sqrt(h)}
      imu.accel.bias: {dist: normal, mean: 0 ug, std: 100 ug, per_axis: true}
      mission.current.north: {dist: uniform, low: -0.2 m/s, high: 0.2 m/s}
      initial.att: {dist: normal, mean: 0 deg, std: 0.1 deg, per_axis: true}
      sensors.dvl.beam_noise: {dist: uniform, low: 2 mm/s, high: 6 mm/s}
    vehicle_spread: {identification: identify.h5}   # vehicle terms within their standard errors
    sensors: ../vehicles/sensors/remus100.yaml      # the aiding sensors (overrides the missions')
    navigate: {aiding: [dvl, depth], initial_error: drawn}   # the reference filter on every run

A varied key is a dotted path into one of the run's inputs:

``imu.<gyro|accel>.<field>``
    an IMU error term (``uuvgen.config.imu``); ``imu`` alone (``dist: choice``) draws the
    IMU file itself, a grade, per run.
``vehicle.<channel>.<field>``
    a vehicle term (``uuvgen.config.vehicle``); changes the truth.
``mission.<start|current>.<field>``
    the start state or the current (``uuvgen.config.mission``); changes the truth.
``initial.<att|vel_n|pos_ned>``
    the error of a navigation filter's initial state (rad, m/s, m; NED): recorded with
    the run (its file and the manifest), the truth is unchanged.
``sensors.<sensor>.<field>``
    a term of an aiding sensor of the run's suite (``uuvgen.config.sensors``): the sensor
    must be in the suite; the truth is unchanged (a sensor samples it, mounting included).

Distributions (every parameter a quantity with units, or a bare number for a
dimensionless term): ``constant {value}``, ``normal {mean, std}`` (``mean`` defaults to
the input's own value), ``uniform {low, high}``, ``loguniform {low, high}`` (both > 0),
``choice {values}``. ``per_axis: true`` draws the three axes of a vector term apart.
"""

from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import BaseModel, Field, field_validator, model_validator

from uuvgen.config.base import Model, Name
from uuvgen.config.imu import AccelErrors, GyroErrors
from uuvgen.config.mission import Current, Start
from uuvgen.config.sensors import (
    DvlSpec,
    GnssSpec,
    LblSpec,
    MagnetometerSpec,
    PressureSpec,
    UsblSpec,
)
from uuvgen.config.units import Frequency
from uuvgen.config.vehicle import Pitch, Roll, RollRecovery, Surge, Yaw

DISTRIBUTIONS = ("constant", "normal", "uniform", "loguniform", "choice")

#: initial-state errors a study may draw: key -> (SI unit, what)
INITIAL = {"att": ("rad", "attitude error (roll, pitch, heading)"),
           "vel_n": ("m/s", "velocity error (north, east, down)"),
           "pos_ned": ("m", "position error (north, east, down)")}

#: the sensors a study may vary (``sensors.<sensor>.<field>``) -> their spec model
SENSOR_SPECS: dict[str, type[BaseModel]] = {
    "dvl": DvlSpec, "pressure": PressureSpec, "gnss": GnssSpec, "usbl": UsblSpec,
    "lbl": LblSpec, "magnetometer": MagnetometerSpec}

#: the models under each varied-key prefix (second level -> model class)
_TREES: dict[str, dict[str, type[BaseModel]]] = {
    "imu": {"gyro": GyroErrors, "accel": AccelErrors},
    "vehicle": {"surge": Surge, "yaw": Yaw, "roll": Roll, "pitch": Pitch},
    "mission": {"start": Start, "current": Current},
    "sensors": SENSOR_SPECS,
}
_NOT_DRAWN = {"sensors.magnetometer.soft_iron": "a 3 x 3 matrix, not a term a study draws"}
_NESTED: dict[str, type[BaseModel]] = {"roll.recovery": RollRecovery}

Param = str | float | int


class Distribution(Model):
    """One varied key's distribution; parameters are quantities with units (or numbers)."""

    dist: Literal["constant", "normal", "uniform", "loguniform", "choice"]
    value: Param | None = None
    mean: Param | None = None
    std: Param | None = None
    low: Param | None = None
    high: Param | None = None
    values: list[Param] | None = Field(None, min_length=1)
    per_axis: bool = Field(False, description="draw x, y, z of a vector term apart")

    @model_validator(mode="after")
    def _parameters(self):
        need = {"constant": ("value",), "normal": ("std",), "uniform": ("low", "high"),
                "loguniform": ("low", "high"), "choice": ("values",)}[self.dist]
        allowed = set(need) | ({"mean"} if self.dist == "normal" else set())
        for name in need:
            if getattr(self, name) is None:
                raise ValueError(f"{self.dist} needs {' and '.join(need)}")
        for name in ("value", "mean", "std", "low", "high", "values"):
            if name not in allowed and getattr(self, name) is not None:
                raise ValueError(f"{self.dist} takes {', '.join(sorted(allowed))}, not {name}")
        return self


class VehicleSpread(Model):
    """Vehicle terms drawn around the vehicle file's values, N(value, (scale * se)^2), with
    se the standard errors an ``identify`` run reported (its identification artefact)."""

    identification: str = Field(description="identification artefact (.h5), relative to the study")
    scale: float = Field(1.0, gt=0, le=10, description="multiplies every standard error")
    parameters: list[str] | None = Field(
        None, description="Table 2 keys (K_dwz, xi_2, ...); default: every one with a standard error")


#: what ``navigate.initial_sigma`` takes: name -> SI unit (``uuvgen.navigate.setup.PRIOR_UNITS``)
PRIOR_NAMES = ("roll_pitch", "heading", "velocity", "horizontal", "depth")


class Navigate(Model):
    """The reference filter (``uuvgen navigate``) run on every run, in the worker that made it;
    its consistency figures go to the manifest and ``--summary`` aggregates them."""

    aiding: list[str] | None = Field(None, min_length=1, description=(
        "sensors the filter uses (names or kinds: dvl, depth, gnss, usbl, compass); "
        "default: every one of the run"))
    initial_error: Literal["drawn", "none", "study"] = Field(
        "drawn", description="drawn: the filter starts from an error drawn from its prior "
                             "(seeded by the run's noise seed); study: from the run's "
                             "initial.* draws; none: from the truth")
    initial_sigma: dict[str, str] | None = Field(
        None, description="the filter's prior (1 sigma), quantities with units by name: "
                          "roll_pitch, heading, velocity, horizontal, depth")
    usbl_gate: bool = Field(True, description="chi-square gate on USBL fixes")
    gate_probability: float = Field(0.9999, gt=0.5, lt=1.0,
                                    description="chi-square gate of every update")
    imu: str | None = Field(None, description="the IMU spec the filter is tuned with (default: "
                                              "the run's own), relative to the study")
    sensors: str | None = Field(None, description="the sensor suite the filter is tuned with "
                                                  "(default: the run's own), relative to the study")

    @field_validator("initial_sigma")
    @classmethod
    def _prior(cls, value: dict[str, str] | None) -> dict[str, str] | None:
        if value is None:
            return value
        from uuvgen.navigate.setup import parse_prior

        for name, text in value.items():
            if name not in PRIOR_NAMES:
                raise ValueError(f"{name}: not a prior; expected one of {', '.join(PRIOR_NAMES)}")
            try:
                parse_prior(f"{name}={text}")
            except ValueError as exc:
                raise ValueError(f"{name}: {exc}") from None
        return value

    def prior(self) -> dict[str, float]:
        """``initial_sigma`` in SI, keyed as ``uuvgen.navigate.setup.DEFAULT_P0``."""
        from uuvgen.navigate.setup import parse_prior

        return parse_prior(", ".join(f"{k}={v}" for k, v in (self.initial_sigma or {}).items()))


class Study(Model):
    """A Monte Carlo study: ``runs`` runs of each mission, every draw from ``seed``."""

    schema_version: Literal[1]
    name: Name
    missions: list[str] = Field(min_length=1, max_length=1000,
                                description="mission files, relative to the study")
    runs: int = Field(ge=1, le=1_000_000, description="runs of each mission")
    seed: int = Field(0, ge=0, lt=2**63, description="base seed of the noise and every draw")
    seeds: Literal["derived", "sequential"] = Field(
        "derived", description="noise seed of run j: derived (SeedSequence(seed, spawn_key=(j,))) "
                               "or sequential (seed + j, as `uuvgen generate --seed`)")
    model: Literal["laav", "psins"] = "laav"
    rate: Frequency | None = Field(None, description="sample rate (overrides the missions')")
    vehicle: str | None = Field(None, description="vehicle file (overrides the missions')")
    imu: str | None = Field(None, description="IMU file, a grade for every run (overrides the "
                                              "missions'); 'none' for an error-free IMU")
    vary: dict[str, Distribution] = Field(default_factory=dict)
    vehicle_spread: VehicleSpread | None = None
    sensors: str | None = Field(None, description="sensor-suite file of every run (overrides the "
                                                  "missions'); 'none' for no aiding sensors")
    navigate: Navigate | None = Field(None, description="run the reference filter on every run")

    @field_validator("vary")
    @classmethod
    def _keys(cls, vary: dict[str, Distribution]) -> dict[str, Distribution]:
        for key, dist in vary.items():
            problem = key_problem(key, dist)
            if problem:
                raise ValueError(f"{key}: {problem}")
        return vary

    @model_validator(mode="after")
    def _seeds(self):
        if self.seeds == "sequential" and self.seed + self.runs > 2**63:
            raise ValueError("seed + runs must stay below 2**63 with sequential seeds")
        return self


def _fields(model: type[BaseModel]) -> list[str]:
    return list(model.model_fields)


def key_problem(key: str, dist: Distribution) -> str | None:
    """Why ``key`` cannot be varied (None when it can)."""
    parts = key.split(".")
    head = parts[0]
    if key == "imu":
        if dist.dist != "choice" or not all(isinstance(v, str) for v in dist.values or []):
            return "the IMU file is drawn with dist: choice, values: [FILE, ...]"
        return None
    if head == "initial":
        if len(parts) != 2 or parts[1] not in INITIAL:
            return f"no such key; initial errors are {', '.join('initial.' + k for k in INITIAL)}"
        return None
    if head not in _TREES:
        return ("no such key; a varied key starts with imu., vehicle., mission., sensors. or "
                "initial. (e.g. imu.gyro.arw)")
    tree = _TREES[head]
    if len(parts) < 3 or parts[1] not in tree:
        return f"no such key; {head}.<{'|'.join(tree)}>.<field>"
    model: type[BaseModel] = tree[parts[1]]
    for i, name in enumerate(parts[2:], start=2):
        fields = model.model_fields
        if name not in fields:
            where = ".".join(parts[:i])
            return f"no such key; {where} has {', '.join(_fields(model))}"
        sub = _NESTED.get(".".join(parts[1:i + 1]))
        if i < len(parts) - 1:
            if sub is None:
                return f"no such key; {'.'.join(parts[:i + 1])} is a value, not a group"
            model = sub
        elif sub is not None:
            return f"{key} is a group; vary one of its fields ({', '.join(_fields(sub))})"
    if head == "mission" and parts[1] == "start" and parts[2] == "time":
        return "start.time is the time axis, not a state to vary"
    if key in _NOT_DRAWN:
        return _NOT_DRAWN[key]
    return None


def truth_key(key: str) -> bool:
    """Whether varying ``key`` changes the truth (mission and vehicle terms do; IMU, sensor
    and initial-error terms do not)."""
    return key.split(".")[0] in ("mission", "vehicle")


def is_finite_number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
