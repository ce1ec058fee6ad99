"""The thresholds file: the error band of each parameter (Table 4), quantities with units.

```yaml
schema_version: 1
heading: 5 deg          # Table 4 defaults; any key left out keeps its default
roll: 0.2 deg
pitch: 1 deg
velocity: 0.2 m/s
horizontal: 250 m
depth: 3 m
roll_rate: 0.05 deg/s   # --rates only
pitch_rate: 0.05 deg/s
yaw_rate: 0.1 deg/s
```
Values are SI inside (rad, m/s, m, rad/s).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import model_validator

from uuvgen.config.base import Model
from uuvgen.config.units import Angle, AngularRate, Length, Speed
from uuvgen.units import DEG

_D = DEG


class Thresholds(Model):
    """Error bands: a sample hits when |error| <= the band. Defaults are Table 4's."""

    schema_version: Literal[1] = 1
    heading: Angle = 5.0 * _D
    roll: Angle = 0.2 * _D
    pitch: Angle = 1.0 * _D
    velocity: Speed = 0.2
    horizontal: Length = 250.0
    depth: Length = 3.0
    roll_rate: AngularRate = 0.05 * _D
    pitch_rate: AngularRate = 0.05 * _D
    yaw_rate: AngularRate = 0.1 * _D

    @model_validator(mode="after")
    def _positive(self):
        for name in PARAMETER_KEYS:
            value = getattr(self, name)
            if not value > 0:
                raise ValueError(f"{name} must be > 0 (got {value:g} in SI units)")
        return self

    def band(self, parameter: str) -> float:
        """The threshold of ``parameter`` in SI."""
        return float(getattr(self, parameter))

    def as_si(self) -> dict[str, float]:
        """Every band as a plain float in SI (rad, m/s, m, rad/s)."""
        return {k: self.band(k) for k in PARAMETER_KEYS}


PARAMETER_KEYS = ("heading", "roll", "pitch", "velocity", "horizontal", "depth",
                  "roll_rate", "pitch_rate", "yaw_rate")
DEFAULT = Thresholds()


def load_thresholds(path: str | Path) -> tuple[Thresholds, str]:
    """Read a thresholds YAML (``schema_version: 1`` required); returns (model, text)."""
    from uuvgen.config.loader import read_yaml, validate
    from uuvgen.errors import ConfigError

    data, text = read_yaml(path)
    if "schema_version" not in data:
        raise ConfigError(f"{path}: schema_version: required key is missing (write schema_version: 1)")
    return validate(Thresholds, data, str(path)), text
