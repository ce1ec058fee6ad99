"""Segment records: what `segment` finds, as plain data (SI inside, degrees only in JSON).

A :class:`SegmentSet` holds three lists of :class:`Segment` (speed, horizontal,
vertical). Each list tiles the analysed window: the first starts at the window start,
each ends where the next starts (times and sample indices), the last ends at the window
end. Indices are into the source trial's ``/nav`` arrays, half-open
``[start_index, end_index)``; the last segment's ``end_index`` is one past the last
sample of the window and its ``end_s`` is that sample's time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.segment.gpr import SPEED_LABELS
from uuvgen.segment.optics import HORIZONTAL_LABELS, VERTICAL_LABELS
from uuvgen.units import RAD2DEG

CHANNELS = ("speed", "horizontal", "vertical")
LABELS = {"speed": SPEED_LABELS, "horizontal": HORIZONTAL_LABELS, "vertical": VERTICAL_LABELS}

# statistic -> (SI unit, JSON key, factor SI -> JSON unit)
_DEG = RAD2DEG
STATS: dict[str, dict[str, tuple[str, str, float]]] = {
    "speed": {
        "mean_speed": ("m/s", "mean_speed_mps", 1.0),
        "mean_accel": ("m/s^2", "mean_accel_mps2", 1.0),
        "setting": ("m/s", "setting_mps", 1.0),
    },
    "horizontal": {
        "mean_yaw_rate": ("rad/s", "mean_yaw_rate_dps", _DEG),
        "steady_yaw_rate": ("rad/s", "steady_yaw_rate_dps", _DEG),
    },
    "vertical": {
        "mean_pitch": ("rad", "mean_pitch_deg", _DEG),
        "steady_pitch": ("rad", "steady_pitch_deg", _DEG),
    },
}


@dataclass(frozen=True)
class Segment:
    """One segment: times (s), trial sample indices ``[start_index, end_index)``, label,
    and statistics in SI (keys of ``STATS[channel]``)."""

    start_s: float
    end_s: float
    start_index: int
    end_index: int
    label: str
    stats: dict[str, float] = field(default_factory=dict)

    @property
    def duration_s(self) -> float:
        return self.end_s - self.start_s


@dataclass
class SegmentSet:
    """The three segmentations of one trial window, with the parameters that made them.

    ``trial`` names the source (the path given on the command line); ``source`` is its
    identity (path, sha256, created, uuvgen_version, ...); ``change_points_s`` are the GPR
    speed change points (a subset of the speed segment starts: the others are where a
    transient settled).
    """

    trial: str
    window_s: tuple[float, float]
    speed: list[Segment]
    horizontal: list[Segment]
    vertical: list[Segment]
    change_points_s: np.ndarray
    params: dict[str, Any] = field(default_factory=dict)
    source: dict[str, Any] = field(default_factory=dict)
    rate_hz: float = 1.0

    def channel(self, name: str) -> list[Segment]:
        return getattr(self, name)

    @property
    def speed_source_used(self) -> str:
        """The speed the segmenter analysed: ``"u"`` or ``"vel_n"`` (``"auto"`` for a
        segments artefact that does not record it)."""
        return str((self.params or {}).get("speed_source_used", "auto"))

    @property
    def speed_through_water(self) -> bool:
        """Whether the speed segmented was brought through the water (a significant current
        removed: ``uuvgen.segment.current.speed_through_water``); False for a segments
        artefact that does not record it (its speeds are as logged)."""
        return bool((self.params or {}).get("speed_through_water", False))

    def check_tiling(self) -> None:
        """Raise ``ValueError`` unless every list tiles the window without gaps/overlaps."""
        t0, t1 = self.window_s
        for name in CHANNELS:
            segs = self.channel(name)
            if not segs:
                raise ValueError(f"{name}: no segments")
            if segs[0].start_s != t0 or segs[-1].end_s != t1:
                raise ValueError(f"{name}: segments do not span the window {t0}..{t1}")
            for a, b in zip(segs[:-1], segs[1:], strict=True):
                if a.end_s != b.start_s or a.end_index != b.start_index:
                    raise ValueError(f"{name}: gap or overlap at {a.end_s} s")
            for s in segs:
                if not (s.end_s > s.start_s and s.end_index > s.start_index):
                    raise ValueError(f"{name}: empty segment at {s.start_s} s")
                if s.label not in LABELS[name]:
                    raise ValueError(f"{name}: unknown label {s.label!r}")

    def to_json(self) -> dict[str, Any]:
        """The JSON summary (`segment --json`): times in s, rates in deg/s, angles in deg."""
        out: dict[str, Any] = {"trial": self.trial,
                               "window_s": [float(self.window_s[0]), float(self.window_s[1])]}
        for name in CHANNELS:
            rows = []
            for s in self.channel(name):
                row: dict[str, Any] = {
                    "start_s": _num(s.start_s), "end_s": _num(s.end_s), "label": s.label,
                    "start_index": int(s.start_index), "end_index": int(s.end_index),
                }
                for key, (_, json_key, factor) in STATS[name].items():
                    if key in s.stats:
                        row[json_key] = _num(s.stats[key] * factor)
                rows.append(row)
            out[name] = rows
        out["change_points_s"] = [_num(x) for x in np.asarray(self.change_points_s, float)]
        return out


def _num(x: float) -> float:
    x = float(x)
    return round(x, 9) if math.isfinite(x) else x
