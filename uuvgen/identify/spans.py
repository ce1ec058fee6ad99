"""The spans of each channel's fit: the stretches of the trial window over which the
channel's target is constant.

A channel's spans are cut at its own command switches (a logged rudder or stern plane; a
logged speed setting) or, without commands, at the boundaries of its segments, and at every
speed-setting switch (the gains K(u) and the roll target depend on the speed setting). The
roll takes the yaw's spans (its target atan(r u / g) + c u^2 follows the yaw rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

#: a fin command below this (rad, 0.01 deg) is zero: straight, level
COMMAND_TOL = math.radians(0.01)
#: a speed setting differs from the previous one by more than this (m/s)
SPEED_TOL = 1e-3
#: two span boundaries closer than this (s) are one
SAME_ONSET_S = 1e-6


@dataclass
class Spans:
    """The fit spans of one channel (arrays of K, SI).

    ``start`` onset times; ``lo``/``hi`` the range each onset may be refined in (equal when
    the switch time is known); ``refine`` whether the onset is this channel's to refine.
    ``command``: rudder / stern plane (rad), or the logged speed setting (m/s) for the
    speed channel, NaN when not logged. ``speed``: the speed setting on the span (m/s;
    gains and roll). ``yaw_rate``: the steady yaw rate on the span (rad/s; roll).
    ``turning``: the roll uses its turning dynamics (else its recovery).
    ``source``: what made each boundary (for the report).
    """

    start: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    refine: np.ndarray
    command: np.ndarray
    speed: np.ndarray
    yaw_rate: np.ndarray
    turning: np.ndarray
    source: list[str] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.start)

    def copy_with_starts(self, start: np.ndarray) -> Spans:
        return Spans(np.asarray(start, float), self.lo, self.hi, self.refine, self.command,
                     self.speed, self.yaw_rate, self.turning, list(self.source))

    def duration(self, j: int, t_end: float) -> float:
        end = self.start[j + 1] if j + 1 < len(self) else t_end
        return float(end - self.start[j])


class Boundary(NamedTuple):
    """One candidate span boundary: onset ``t`` in [``lo``, ``hi``], ``refine`` it there,
    the command ``value`` held after it (NaN: none) and its ``source``: ``"command"``,
    ``"segment"`` or ``"speed"`` (a speed-setting switch)."""

    t: float
    lo: float
    hi: float
    refine: bool
    value: float
    source: str


@dataclass(frozen=True)
class SpeedSettings:
    """The speed setting held from each ``starts[k]`` on (the speed fit's targets)."""

    starts: np.ndarray
    targets: np.ndarray

    def at(self, times: np.ndarray) -> np.ndarray:
        k = np.clip(np.searchsorted(self.starts, np.asarray(times) + 1e-9, side="right") - 1,
                    0, len(self.starts) - 1)
        return self.targets[k]


def segment_starts(segs, t0: float, t1: float) -> tuple[np.ndarray, list[str]]:
    """Starts (clipped to t0) and labels of the segments overlapping (t0, t1)."""
    starts, labels = [], []
    for s in segs:
        if s.end_s <= t0 + 1e-9 or s.start_s >= t1 - 1e-9:
            continue
        starts.append(max(s.start_s, t0))
        labels.append(s.label)
    return np.array(starts), labels


def speed_spans(switches, speed_segments, t0: float, t1: float,
                onset_range_s: float) -> tuple[Spans, str]:
    """The speed channel's spans and mode: at the logged speed switches (``"fixed"``
    targets), else at the speed segments' setting changes (``"free"`` targets, onsets
    refinable by ``onset_range_s``)."""
    if switches is not None:
        starts = np.array([s.t for s in switches])
        lo = np.array([s.lo for s in switches])
        hi = np.array([s.hi for s in switches])
        refine = hi > lo
        command = np.array([s.value for s in switches])
        mode = "fixed"
        source = ["speed command"] * len(switches)
    else:
        groups: list[tuple[float, float]] = []
        for s in speed_segments:
            if s.end_s <= t0 + 1e-9 or s.start_s >= t1 - 1e-9:
                continue
            setting = s.stats.get("setting", s.stats.get("mean_speed", np.nan))
            if groups and abs(groups[-1][1] - setting) < 1e-9:
                continue
            groups.append((max(s.start_s, t0), setting))
        starts = np.array([g[0] for g in groups])
        starts[0] = t0
        lo = np.maximum(starts - onset_range_s, t0)
        hi = np.minimum(starts + onset_range_s, t1)
        lo[0] = hi[0] = t0
        refine = np.r_[False, np.ones(len(starts) - 1, bool)]
        command = np.full(len(starts), np.nan)
        mode = "free"
        source = ["speed segment"] * len(starts)
    spans = Spans(start=starts, lo=lo, hi=hi, refine=refine, command=command,
                  speed=np.full(len(starts), np.nan), yaw_rate=np.zeros(len(starts)),
                  turning=np.zeros(len(starts), bool), source=source)
    return spans, mode


def plane_spans(switches, seg_starts: np.ndarray, speed: SpeedSettings, t0: float, t1: float,
                onset_range_s: float) -> tuple[Spans, str]:
    """A plane channel's (yaw: rudder, pitch: stern plane) spans and mode: at its command
    switches (``"gain"``) or its segments' starts (``"free"``, refinable by
    ``onset_range_s``), and at every speed-setting switch."""
    events: list[Boundary] = []
    if switches is not None:
        for s in switches:
            events.append(Boundary(s.t, s.lo, s.hi, s.hi > s.lo, s.value, "command"))
        mode = "gain"
    else:
        for k, st in enumerate(seg_starts):
            events.append(Boundary(st, max(st - onset_range_s, t0), min(st + onset_range_s, t1),
                                   k > 0, np.nan, "segment"))
        mode = "free"
    for st in speed.starts[1:]:
        events.append(Boundary(float(st), float(st), float(st), False, np.nan, "speed"))
    events.sort(key=lambda e: e.t)
    merged: list[Boundary] = []
    for e in events:
        if merged and abs(e.t - merged[-1].t) < SAME_ONSET_S:
            # a command or segment boundary wins over a speed switch at the same time
            if merged[-1].source == "speed" and e.source != "speed":
                merged[-1] = e
            continue
        merged.append(e)
    merged[0] = merged[0]._replace(t=t0, lo=t0, hi=t0, refine=False)
    # command held on each span: the last command switch at or before it
    cmd = []
    last = np.nan
    for e in merged:
        if e.source == "command":
            last = e.value
        cmd.append(last)
    starts = np.array([e.t for e in merged])
    spans = Spans(start=starts, lo=np.array([e.lo for e in merged]),
                  hi=np.array([e.hi for e in merged]),
                  refine=np.array([e.refine for e in merged], bool),
                  command=np.array(cmd, float), speed=speed.at(starts),
                  yaw_rate=np.zeros(len(starts)), turning=np.zeros(len(starts), bool),
                  source=[e.source for e in merged])
    return spans, mode


def commanded(spans: Spans) -> np.ndarray:
    """Spans whose fin command is non-zero (turning, diving or climbing)."""
    return np.abs(np.nan_to_num(spans.command)) > COMMAND_TOL


def moving_spans(spans: Spans, mode: str, seg_starts: np.ndarray, seg_labels: list[str],
                 moving: tuple[str, ...], t_end: float) -> np.ndarray:
    """Spans of a plane channel in motion (a turn; a dive or climb): by the command in
    ``"gain"`` mode, else by the label of the segment holding each span's midpoint."""
    if mode == "gain":
        return commanded(spans)
    mids = 0.5 * (spans.start + np.r_[spans.start[1:], t_end])
    k = np.clip(np.searchsorted(seg_starts, mids, side="right") - 1, 0,
                max(len(seg_starts) - 1, 0))
    if not len(seg_labels):
        return np.zeros(len(mids), bool)
    return np.array([seg_labels[i] in moving for i in k])


def roll_spans(yaw: Spans, yaw_targets: np.ndarray, turning: np.ndarray,
               speed: SpeedSettings) -> Spans:
    """The roll's spans: the yaw's, with its steady yaw rates and turning flags."""
    return Spans(start=yaw.start.copy(), lo=yaw.start.copy(), hi=yaw.start.copy(),
                 refine=np.zeros(len(yaw), bool), command=yaw.command.copy(),
                 speed=speed.at(yaw.start), yaw_rate=yaw_targets.copy(),
                 turning=np.asarray(turning, bool).copy(), source=list(yaw.source))
