"""Physical quantities in YAML, parsed by pint.

A quantity is a string with explicit units: ``"2.5 m/s"``, ``"0.001 deg/h"``,
``"10 ug/sqrt(Hz)"``. Field types below are ``Annotated[float, ...]`` that parse such a
string and return the SI value (angles in radians). A bare number is rejected: a value
whose unit is not written can be misread by a factor of 57 or 3600.

Two readings differ from pint's defaults, both stated in the manual (guide/inputs.md):
``ug``/``µg`` and ``mg`` mean micro/milli *standard gravity* (9.80665 m/s^2), as in every
IMU data sheet, not micro/milligrams; ``sqrt(x)`` is accepted for ``x**0.5``.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import Annotated, Any

from pydantic import BeforeValidator, PlainSerializer, WithJsonSchema

from uuvgen.config.limits import check_quantity_text, shown

_SQRT = re.compile(r"sqrt\(([^()]*)\)")
_GRAVITY_PREFIXED = re.compile(r"(?<![A-Za-z_])(u|µ|μ|m)g(?![A-Za-z_0-9])")


@lru_cache(maxsize=1)
def registry():
    """The shared pint registry (cached on disk by pint after the first run: start-up cost)."""
    import pint

    ureg: Any
    try:
        ureg = pint.UnitRegistry(cache_folder=":auto:")
    except Exception:  # an unwritable cache folder must not stop the tool
        ureg = pint.UnitRegistry()
    ureg.define("standard_gravity_unit = 9.80665 * m / s ** 2 = gee0")
    return ureg


def _normalise(text: str) -> str:
    text = text.strip()
    for _ in range(3):
        text = _SQRT.sub(r"(\1)**0.5", text)
    text = _GRAVITY_PREFIXED.sub(
        lambda m: "(1e-6*gee0)" if m.group(1) in "uµμ" else "(1e-3*gee0)", text
    )
    return text.replace("^", "**")


_NUMBER_UNIT = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S.*?)?\s*$")


@lru_cache(maxsize=512)
def _unit_factor(unit_text: str, si_unit: str) -> float:
    """Factor converting one ``unit_text`` into ``si_unit``.

    pint does the parsing; its answers are kept in a small on-disk cache (like pint's own
    definition cache), keyed by pint's version, so a run whose units have all been seen
    before does not import pint at all (0.1 s of start-up).
    """
    cache = _disk_cache()
    key = f"{unit_text}\x1f{si_unit}"
    if key in cache:
        return cache[key]
    factor = _to_si(_pint_quantity(unit_text, f"unit {shown(unit_text)}"), si_unit)
    cache[key] = factor
    _save_disk_cache(cache)
    return factor


@lru_cache(maxsize=1)
def _cache_path():
    import os
    from importlib.metadata import PackageNotFoundError, version
    from pathlib import Path

    try:
        pint_version = version("pint")
    except PackageNotFoundError:
        return None
    root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "uuvgen"
    return root / f"unit-factors-pint-{pint_version}-v1.json"


@lru_cache(maxsize=1)
def _disk_cache() -> dict[str, float]:
    import json

    path = _cache_path()
    try:
        data = json.loads(path.read_text()) if path is not None else {}
        return {str(k): float(v) for k, v in data.items()}
    except (OSError, ValueError, TypeError, AttributeError):
        return {}


def _save_disk_cache(cache: dict[str, float]) -> None:
    import json
    import os
    import tempfile

    path = _cache_path()
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".part")
        with os.fdopen(fd, "w") as f:
            json.dump(cache, f)
        os.replace(tmp, path)
    except OSError:  # a read-only home must not stop the tool
        pass


def _pint_quantity(text: str, what: str):
    try:
        return registry().Quantity(_normalise(text))
    except Exception as exc:  # pint raises many types for bad text
        raise ValueError(f"cannot read {what} ({type(exc).__name__})") from None


def _to_si(q, si_unit: str) -> float:
    if not hasattr(q, "units") or not dict(q.unit_items()):
        raise ValueError(f"missing unit: expected a quantity in units of {si_unit}")
    try:
        value = float(q.to(si_unit).magnitude)
    except OverflowError:
        raise ValueError(f"expected a finite quantity in units of {si_unit}") from None
    except Exception:
        raise ValueError(f"wrong kind of unit: expected units of {si_unit}, got {q.units:~}") from None
    return _finite(value, si_unit)


def _finite(value: float, si_unit: str) -> float:
    if not math.isfinite(value):
        raise ValueError(f"expected a finite quantity in units of {si_unit}")
    return value


def parse_quantity(value: Any, si_unit: str) -> float:
    """Parse ``value`` (a string with units) and return its magnitude in ``si_unit``.

    ``"<number> <unit expression>"`` is read as the number times pint's conversion factor of
    the unit expression (cached per distinct unit text); anything else goes to pint whole.
    Raises ``ValueError`` with a message that names what was expected; pydantic turns it
    into a field error carrying the YAML path.
    """
    if isinstance(value, bool) or not isinstance(value, str):
        raise ValueError(f"expected a quantity with units of {si_unit}, like \"1 {si_unit}\"")
    check_quantity_text(value)
    m = _NUMBER_UNIT.match(value)
    if m is not None:
        if not m.group(2):
            raise ValueError(f"missing unit: expected a quantity in units of {si_unit}")
        try:
            return _finite(float(m.group(1)) * _unit_factor(m.group(2), si_unit), si_unit)
        except ValueError as exc:
            if not str(exc).startswith("cannot read unit"):
                raise
    return _to_si(_pint_quantity(value, f"{shown(value)} as a quantity"), si_unit)


def quantity(si_unit: str, description: str):
    """An ``Annotated[float]`` field type: a YAML string with units -> float in ``si_unit``."""
    return Annotated[
        float,
        BeforeValidator(lambda v: parse_quantity(v, si_unit)),
        PlainSerializer(lambda v: f"{v!r} {si_unit}", return_type=str),
        WithJsonSchema(
            {
                "type": "string",
                "description": f"{description}: a number with units convertible to {si_unit}",
                "examples": [f"1 {si_unit}"],
            }
        ),
    ]


# Reusable field types, SI inside.
Duration = quantity("s", "duration")
Frequency = quantity("Hz", "sample rate")
Length = quantity("m", "length")
Speed = quantity("m/s", "speed")
Angle = quantity("rad", "angle")
AngularRate = quantity("rad/s", "angular rate")
Acceleration = quantity("m/s**2", "acceleration")
NaturalFrequency = quantity("rad/s", "natural frequency")
Decay = quantity("1/s", "exponential decay rate")
YawGain = quantity("1/s", "yaw-rate gain per radian of rudder")
PitchGain = quantity("dimensionless", "pitch gain per radian of stern plane")
SwayCoefficient = quantity("s", "sway coefficient k_v in v = k_v*u*r")
RollTrim = quantity("s**2/m**2", "roll trim coefficient c in phi_trim = c*u^2")
AngleRandomWalk = quantity("rad/s**0.5", "angle random walk")
VelocityRandomWalk = quantity("m/s**1.5", "velocity random walk")
RateRandomWalk = quantity("rad/s**1.5", "rate random walk")
AccelRandomWalk = quantity("m/s**2.5", "acceleration random walk")
