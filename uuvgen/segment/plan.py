"""The mission plan a segmentation implies: segments -> a `generate` mission (no vehicle).

Mission segments are cut at the union of the speed, horizontal and vertical boundaries;
each holds, over its duration:

* ``speed``: the speed setting of the speed segment it lies in. A change-point segment
  that is constant throughout sets its mean speed; one that begins with a transient
  (accelerating or decelerating, perhaps followed by its constant tail) sets the speed
  at its end. In the LAAV model a setting is the step the surge channel (Eq. 7)
  responds to, so the transient itself is re-created by the vehicle's dynamics.
* ``yaw_rate`` and ``pitch``: steady-state targets of the horizontal and vertical
  segments it lies in. ``"mean"`` (default of ``yaw_targets`` and ``pitch_targets``)
  takes the segment's mean: for the
  yaw rate its heading change over its duration, exactly. A linear channel of unit
  steady-state gain delays its response to each change of target by the same lag
  whatever its dynamics (2 xi / omega_n for Eq. 21), and the lags of a segment's start
  and end cancel, so driving any vehicle with these targets re-creates every
  segment's heading change up to that shift, and the trial's total heading change
  exactly; likewise the pitch integral that makes the depth change.
  ``"steady"`` takes the mean over the last part of the segment
  (``TrialSegmenter.steady_fraction``), after the transient: the true steady target,
  which re-creates the segment transient included when the vehicle's dynamics are the
  trial's own (an identified vehicle), and loses a transient's overshoot otherwise.
* with ``commands=True`` (a trial that logs its commands): ``rudder`` and ``stern``
  instead of the two targets, the median of the logged command over the segment
  (zero-order hold between command samples), and ``speed`` from a logged speed
  command when there is one.

Mission segments start at every boundary of the three lists. The channels' estimates of
one command switch differ by a few seconds, leaving sliver segments that hold the new
command of one channel and the old of another, as the segmentation says. ``merge_s``
drops a boundary closer than that to the previous one; it is 0 by default, because
moving a turn's start by a few seconds moves every later heading by yaw rate x shift.

``start`` is the trial's state at the first sample of the window, with ``time`` = T0 so
the re-created run shares the trial's time axis. Quantities are strings
with units, as the mission schema wants. There is no ``vehicle`` key: ``uuvgen generate
plan.yaml --vehicle vehicle.yaml`` supplies it.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from uuvgen.errors import InputError
from uuvgen.segment.records import SegmentSet

SCHEMA_VERSION = 1
_DEG = 180.0 / math.pi


def _fmt(x: float, decimals: int, unit: str) -> str:
    """A number with units; trailing zeros trimmed to one decimal ("123.0 s")."""
    s = f"{float(x):.{decimals}f}"
    if "." in s:
        s = s.rstrip("0")
        if s.endswith("."):
            s += "0"
    if s in ("-0.0", "-0"):
        s = "0.0"
    return f"{s} {unit}"


def format_rate(rate_hz: float) -> str:
    r = float(rate_hz)
    if abs(r - round(r)) < 1e-6 * max(r, 1.0):
        return f"{int(round(r))} Hz"
    return f"{r:.6g} Hz"


def _segment_at(segs, index: int):
    for s in segs:
        if s.start_index <= index < s.end_index:
            return s
    return segs[-1]


def _held(t_cmd: np.ndarray, values: np.ndarray, times: np.ndarray) -> np.ndarray:
    k = np.searchsorted(t_cmd, times, side="right") - 1
    k = np.clip(k, 0, len(t_cmd) - 1)
    return np.asarray(values, float)[k]


def infer_plan(segments: SegmentSet, trajectory, *, name: str | None = None,
               commands: bool = False, yaw_targets: str = "mean",
               pitch_targets: str = "mean", merge_s: float = 0.0) -> dict[str, Any]:
    """Build the mission dict (YAML-ready, quantities as strings) for ``segments``.

    ``merge_s``: boundaries closer than this to the previous one are dropped (see the
    module doc); 0 (default) keeps every boundary."""
    for what, value in (("yaw_targets", yaw_targets), ("pitch_targets", pitch_targets)):
        if value not in ("steady", "mean"):
            raise ValueError(f"{what} must be 'steady' or 'mean' (got {value!r})")
    nav = trajectory.nav
    t = np.asarray(nav.t, float)
    speed_segs, hz, vt = segments.speed, segments.horizontal, segments.vertical
    i0 = speed_segs[0].start_index
    i_end = speed_segs[-1].end_index
    cuts = sorted({s.start_index for lst in (speed_segs, hz, vt) for s in lst} | {i_end})
    if merge_s > 0:
        # boundaries of different channels a few seconds apart mark one switch: keep the
        # earliest, so the plan has no sliver segments
        kept = [cuts[0]]
        for c in cuts[1:-1]:
            if t[c] - t[kept[-1]] >= merge_s and t[i_end - 1] - t[c] >= merge_s:
                kept.append(c)
        cuts = kept + [i_end]
    cmd = trajectory.commands if commands else None
    if commands:
        if cmd is None or cmd.rudder is None or cmd.stern is None:
            raise InputError("the trial logs no rudder/stern commands (/commands); "
                             "plan yaw-rate and pitch targets instead (commands=False)")
        t_cmd = np.asarray(cmd.t, float)

    yaw_key = "steady_yaw_rate" if yaw_targets == "steady" else "mean_yaw_rate"
    pitch_key = "steady_pitch" if pitch_targets == "steady" else "mean_pitch"
    window_end = segments.window_s[1]
    rows = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        t_a = float(t[a])
        t_b = float(t[b]) if b < i_end else float(window_end)
        row: dict[str, Any] = {"duration": _fmt(t_b - t_a, 6, "s")}
        sp = _segment_at(speed_segs, a)
        setting = sp.stats["setting"]
        if cmd is not None:
            times = t[a:b]
            if cmd.speed is not None and np.isfinite(cmd.speed).any():
                held = _held(t_cmd, cmd.speed, times)
                if np.isfinite(held).any():
                    setting = float(np.nanmedian(held))
            row["speed"] = _fmt(max(setting, 0.0), 3, "m/s")
            row["rudder"] = _fmt(float(np.nanmedian(_held(t_cmd, cmd.rudder, times))) * _DEG,
                                 3, "deg")
            row["stern"] = _fmt(float(np.nanmedian(_held(t_cmd, cmd.stern, times))) * _DEG,
                                3, "deg")
        else:
            row["speed"] = _fmt(max(setting, 0.0), 3, "m/s")
            row["yaw_rate"] = _fmt(_segment_at(hz, a).stats[yaw_key] * _DEG, 4, "deg/s")
            row["pitch"] = _fmt(_segment_at(vt, a).stats[pitch_key] * _DEG, 3, "deg")
        rows.append(row)

    att = np.asarray(nav.att, float)[i0]
    speed0 = _start_speed(nav, i0)
    heading = math.degrees(float(att[2])) % 360.0
    start = {
        "time": _fmt(float(t[i0]), 6, "s"),
        "lat": _fmt(math.degrees(float(nav.lat[i0])), 9, "deg"),
        "lon": _fmt(math.degrees(float(nav.lon[i0])), 9, "deg"),
        "depth": _fmt(float(nav.depth[i0]), 3, "m"),
        "heading": _fmt(heading, 4, "deg"),
        "speed": _fmt(max(speed0, 0.0), 3, "m/s"),
        "roll": _fmt(math.degrees(float(att[0])), 4, "deg"),
        "pitch": _fmt(math.degrees(float(att[1])), 4, "deg"),
    }
    w0, w1 = segments.window_s
    return {
        "schema_version": SCHEMA_VERSION,
        "name": name or f"{segments.trial} {w0:g}-{w1:g} s (inferred by uuvgen segment)",
        "rate": format_rate(segments.rate_hz),
        "seed": 0,
        "start": start,
        "segments": rows,
    }


def _start_speed(nav, i: int) -> float:
    if nav.vel_b is not None and np.isfinite(nav.vel_b[i, 0]):
        return float(nav.vel_b[i, 0])
    if nav.vel_n is not None and np.all(np.isfinite(nav.vel_n[i])):
        return float(np.linalg.norm(nav.vel_n[i]))
    return 0.0


def plan_to_yaml(plan: dict[str, Any], header: str | None = None) -> str:
    """The plan as YAML text (keys in schema order), with an optional comment header."""
    import yaml

    text = yaml.safe_dump(plan, sort_keys=False, default_flow_style=False, width=100)
    if header:
        lines = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
        text = lines + text
    return text


def plan_durations(plan: dict[str, Any]) -> np.ndarray:
    """The segment durations of a plan dict, s (the ``"123.0 s"`` strings, read by pint)."""
    from uuvgen.config.units import parse_quantity

    return np.asarray([parse_quantity(row["duration"], "s") for row in plan["segments"]])
