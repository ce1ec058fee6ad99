"""Drawing a varied key's value: distributions over quantities with units.

Every parameter of a distribution is read by pint and expressed in SI base units (``deg``
becomes rad, ``ug`` m/s^2, ``ppm`` a plain number); the value is drawn there and handed
back to the input as a quantity string in those units (``"1.45e-05 radian / second **
0.5"``), so the input's own model validates it exactly as if it had been typed into the
file. Bare numbers stay bare numbers (a dimensionless term such as a damping ratio).

Random streams: the value of key ``k`` in run ``j`` comes from its own generator,
``PCG64(SeedSequence(seed, spawn_key=(j, 1, crc32(k))))``. Adding or removing a varied key
leaves every other key's draws unchanged, and run ``j`` of every mission draws the same
values (common random numbers: missions are compared on the same IMUs and errors).
"""

from __future__ import annotations

import math
import zlib
from typing import Any

import numpy as np

from uuvgen.batch.study import Distribution, is_finite_number

Unit = str | None  # SI base-unit text, or None for a bare number


def key_stream(seed: int, run_index: int, key: str) -> np.random.Generator:
    """The generator of ``key``'s draw in run ``run_index``."""
    ss = np.random.SeedSequence(seed, spawn_key=(run_index, 1, zlib.crc32(key.encode())))
    return np.random.Generator(np.random.PCG64(ss))


def noise_seed(seed: int, run_index: int, mode: str) -> int:
    """The IMU noise seed of run ``run_index``: ``seed + j`` (sequential) or 63 bits of
    ``SeedSequence(seed, spawn_key=(j, 0))`` (derived)."""
    if mode == "sequential":
        return seed + run_index
    words = np.random.SeedSequence(seed, spawn_key=(run_index, 0)).generate_state(2, np.uint32)
    return int((int(words[0]) << 31) ^ int(words[1])) & (2**63 - 1)


def si(value: Any) -> tuple[float, Unit]:
    """A parameter as (magnitude in SI base units, their text), or (number, None)."""
    if is_finite_number(value):
        return float(value), None
    if not isinstance(value, str):
        raise ValueError(f"expected a quantity with units or a number (got {value!r})")
    from uuvgen.config.limits import check_quantity_text
    from uuvgen.config.units import _normalise, registry

    check_quantity_text(value)
    try:
        q = registry().Quantity(_normalise(value)).to_base_units()
    except Exception as exc:  # pint raises many types for bad text
        raise ValueError(f"cannot read {value!r} as a quantity ({type(exc).__name__})") from None
    magnitude = float(q.magnitude)
    if not math.isfinite(magnitude):
        raise ValueError(f"{value!r} is not finite")
    unit = str(q.units) or "dimensionless"
    return magnitude, unit


def _same_unit(items: list[tuple[str, Any]]) -> tuple[list[float], Unit]:
    values: list[float] = []
    unit: Unit = None
    first = ""
    for i, (name, raw) in enumerate(items):
        x, u = si(raw)
        if i == 0:
            unit, first = u, name
        elif u != unit:
            raise ValueError(f"{name} ({raw!r}) is not in the units of {first} "
                             f"({items[0][1]!r})")
        values.append(x)
    return values, unit


def render(x: float, unit: Unit) -> str | float:
    """A drawn value as the input file would hold it."""
    if unit is None:
        return float(x)
    if unit == "dimensionless":
        return f"{x * 1e6!r} ppm"
    return f"{x!r} {unit}"


class Sampler:
    """Draws one key's values. ``nominal`` is the input's own value (its YAML text: a
    quantity, a number, a list of three, or None); ``axes`` 3 for a vector term."""

    def __init__(self, key: str, dist: Distribution, nominal: Any, axes: int):
        self.key, self.dist, self.axes = key, dist, axes
        if dist.per_axis and axes == 1:
            raise ValueError("per_axis: the term is a single value, not one per axis")
        d = dist
        if d.dist == "constant":
            self.params, self.unit = _same_unit([("value", d.value)])
        elif d.dist == "normal":
            if d.mean is not None:
                means: list[Any] = [d.mean]
            elif isinstance(nominal, list | tuple):
                if len(set(map(str, nominal))) != 1 and not d.per_axis:
                    raise ValueError("mean: the input differs by axis; give mean or per_axis: true")
                means = list(nominal) if d.per_axis else [nominal[0]]
            elif nominal is None:
                raise ValueError("mean: the input does not set this term; give mean")
            else:
                means = [nominal]
            values, self.unit = _same_unit([("std", d.std)] + [("mean", m) for m in means])
            if values[0] < 0:
                raise ValueError(f"std must be >= 0 (got {d.std!r})")
            self.params = values
        elif d.dist in ("uniform", "loguniform"):
            self.params, self.unit = _same_unit([("low", d.low), ("high", d.high)])
            low, high = self.params
            if not low <= high:
                raise ValueError(f"low ({d.low!r}) must be <= high ({d.high!r})")
            if d.dist == "loguniform" and not low > 0:
                raise ValueError(f"loguniform needs low > 0 (got {d.low!r})")
        else:
            self.params, self.unit = _same_unit(
                [(f"values[{i}]", v) for i, v in enumerate(d.values or [])])

    def draw(self, rng: np.random.Generator) -> tuple[float, ...]:
        """Values in SI base units: one (all axes) or three (per axis)."""
        k = 3 if self.dist.per_axis else 1
        d, p = self.dist.dist, self.params
        if d == "constant":
            out = np.full(k, p[0])
        elif d == "normal":
            std, means = p[0], np.asarray(p[1:])
            out = (means if len(means) == k else np.full(k, means[0])) + std * rng.standard_normal(k)
        elif d == "uniform":
            out = rng.uniform(p[0], p[1], k)
        elif d == "loguniform":
            out = np.exp(rng.uniform(math.log(p[0]), math.log(p[1]), k))
        else:
            out = np.asarray(p)[rng.integers(len(p), size=k)]
        return tuple(float(x) for x in out)

    def as_input(self, values: tuple[float, ...]) -> Any:
        """The drawn values as the input file holds the term."""
        if self.axes == 1:
            return render(values[0], self.unit)
        if len(values) == 1:
            return render(values[0], self.unit)
        return [render(x, self.unit) for x in values]
