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
  command when there is one. The segments then start at the logged command switches
  (the first trial sample at or after each; a change of more than ``COMMAND_TOL``, its
  settling over ``SETTLE_S`` included) and
  at the speed segments' starts, not at the horizontal and vertical segments' starts:
  those estimate the switches the log states, a few seconds late at best, and a turn
  started 5 s late at 3 deg/s is 15 deg of heading the prediction never recovers.

Mission segments (without ``commands``) start at every boundary of the three lists. The channels' estimates of
one command switch differ by a few seconds, leaving sliver segments that hold the new
command of one channel and the old of another, as the segmentation says. ``merge_s``
drops a boundary closer than that to the previous one; it is 0 by default, because
moving a turn's start by a few seconds moves every later heading by yaw rate x shift.

``start`` is the trial's state at the first sample of the window, with ``time`` = T0 so
the re-created run shares the trial's time axis. There is no ``vehicle`` key: ``uuvgen
generate plan.yaml --vehicle vehicle.yaml`` supplies it.

The result is a :class:`Plan`: a validated :class:`uuvgen.config.mission.Mission` (SI,
holding exactly the values its YAML file states, so a stage that takes the object and one
that reads the file see the same numbers) and the :class:`PlanPrecision` its targets are
written with. ``plan_to_yaml`` writes it; ``uuvgen.identify.targets.retarget_plan``
takes and returns one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvgen.data import Nav, Trajectory
from uuvgen.errors import InputError, ParameterError
from uuvgen.segment.current import CurrentEstimate, estimate_current, heading_axis
from uuvgen.segment.records import SegmentSet
from uuvgen.units import RAD2DEG

if TYPE_CHECKING:  # pydantic is imported when a plan is validated, not with the package
    from uuvgen.config.mission import Mission

SCHEMA_VERSION = 1
#: How a plan's yaw-rate and pitch targets are measured (module doc).
TARGETS = ("mean", "steady")
_DEG = RAD2DEG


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


@dataclass(frozen=True)
class PlanPrecision:
    """Decimals a plan's segment targets are written with (speed in m/s, yaw rate in
    deg/s, pitch in deg); ``trim`` drops trailing zeros. Durations (1e-6 s), commands
    (1e-3 deg) and the start state have fixed precisions (``_START``)."""

    speed: int = 3
    yaw_rate: int = 4
    pitch: int = 3
    trim: bool = True


#: Decimals of a plan's current trend, m/s per hour (10 um/s per hour).
TREND_DECIMALS = 5
#: Decimals of a plan's current, m/s (0.1 mm/s).
CURRENT_DECIMALS = 4

#: The precision of a plan measured from a trial (``infer_plan``).
INFERRED = PlanPrecision()

# start field -> (decimals, display unit, SI -> display)
_START: dict[str, tuple[int, str, Any]] = {
    "time": (6, "s", float), "lat": (9, "deg", math.degrees), "lon": (9, "deg", math.degrees),
    "depth": (3, "m", float), "heading": (4, "deg", math.degrees),
    "speed": (3, "m/s", float), "roll": (4, "deg", math.degrees),
    "pitch": (4, "deg", math.degrees),
}


@dataclass(frozen=True)
class Plan:
    """A mission plan: the validated ``mission`` and the ``precision`` of its file; for an
    inferred plan, ``current`` is the trial's estimated current (written into the mission
    only when significant, ``uuvgen.segment.current``)."""

    mission: Mission
    precision: PlanPrecision = INFERRED
    current: CurrentEstimate | None = None

    def to_yaml(self, header: str | None = None) -> str:
        return plan_to_yaml(self, header)


def _segment_fields(precision: PlanPrecision) -> dict[str, tuple[int, str, float, bool]]:
    """segment field -> (decimals, display unit, SI -> display factor, trim)."""
    p = precision
    return {"duration": (6, "s", 1.0, True), "speed": (p.speed, "m/s", 1.0, p.trim),
            "rudder": (3, "deg", _DEG, True), "stern": (3, "deg", _DEG, True),
            "yaw_rate": (p.yaw_rate, "deg/s", _DEG, p.trim),
            "pitch": (p.pitch, "deg", _DEG, p.trim)}


def _quantity(x: float, decimals: int, unit: str, trim: bool = True) -> str:
    return _fmt(x, decimals, unit) if trim else f"{float(x):.{decimals}f} {unit}"


def plan_document(plan: Plan | Mission) -> dict[str, Any]:
    """The plan as its YAML mapping (keys in schema order, quantities as strings with
    units at the plan's precision); only the fields the plan sets."""
    if not isinstance(plan, Plan):
        plan = Plan(plan)
    m, fields = plan.mission, _segment_fields(plan.precision)
    doc: dict[str, Any] = {}
    for key in type(m).model_fields:
        if key not in m.model_fields_set:
            continue
        value = getattr(m, key)
        if key == "rate":
            doc[key] = format_rate(value)
        elif key == "start":
            doc[key] = {k: _fmt(conv(getattr(value, k)), d, unit)
                        for k, (d, unit, conv) in _START.items() if k in value.model_fields_set}
        elif key == "segments":
            doc[key] = [_segment_row(seg, fields) for seg in value]
        elif key == "current":
            doc[key] = _current_fields(value)
        else:
            doc[key] = value
    return doc


def _current_fields(cur: Any) -> dict[str, Any]:
    """A mission's ``current`` as plan YAML: north/east (or a depth profile of them), and
    its trend (m/s per hour) and variation when it has them."""
    def vector(v: Any) -> dict[str, str]:
        north, east = v.n_e
        return {"north": _fmt(north, CURRENT_DECIMALS, "m/s"), "east": _fmt(east, CURRENT_DECIMALS, "m/s")}

    if cur.profile is not None:
        out: dict[str, Any] = {"profile": [{"depth": _fmt(r.depth, 3, "m"), **vector(r)}
                                           for r in cur.profile]}
    else:
        out = vector(cur)
    if cur.trend is not None:
        out["trend"] = {k: _fmt(getattr(cur.trend, k) * 3600.0, TREND_DECIMALS, "m/s/h")
                        for k in ("north", "east")}
    if cur.variation is not None:
        v = cur.variation
        out["variation"] = {"sigma": _fmt(v.sigma, CURRENT_DECIMALS, "m/s"),
                            "correlation_time": _fmt(v.correlation_time, 3, "s"),
                            **({} if v.seed is None else {"seed": v.seed})}
    return out


def _segment_row(seg: Any, fields: dict[str, tuple[int, str, float, bool]]) -> dict[str, Any]:
    row: dict[str, Any] = {}
    for k in type(seg).model_fields:
        v = getattr(seg, k)
        if v is None:
            continue
        if k in fields:
            d, unit, scale, trim = fields[k]
            row[k] = _quantity(v if scale == 1.0 else v * scale, d, unit, trim)
        else:
            row[k] = v
    return row


def validated_plan(doc: dict[str, Any], precision: PlanPrecision = INFERRED,
                   source: str = "inferred plan") -> Plan:
    """``doc`` (a mission mapping, quantities as strings) validated as a :class:`Plan`."""
    from uuvgen.config.loader import validate
    from uuvgen.config.mission import Mission

    return Plan(validate(Mission, doc, source), precision)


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


def infer_plan(segments: SegmentSet, trajectory: Trajectory, *, name: str | None = None,
               commands: bool = False, yaw_targets: str = "mean",
               pitch_targets: str = "mean", merge_s: float = 0.0, current: bool = True) -> Plan:
    """The mission plan of ``segments`` (a validated :class:`Plan`, see the module doc).

    ``merge_s``: boundaries closer than this to the previous one are dropped (see the
    module doc); 0 (default) keeps every boundary. ``current``: estimate the trial's
    steady current over the plan's span (``uuvgen.segment.current``); a significant one
    goes into the plan, and the speed settings become speeds through the water."""
    check_targets("yaw_targets", yaw_targets)
    check_targets("pitch_targets", pitch_targets)
    nav = trajectory.nav
    t = np.asarray(nav.t, float)
    cmd = trajectory.commands if commands else None
    if commands and (cmd is None or cmd.rudder is None or cmd.stern is None):
        raise InputError("the trial logs no rudder/stern commands (/commands); "
                         "plan yaw-rate and pitch targets instead (commands=False)")
    cuts = _cuts(segments, t, merge_s, _command_switches(cmd, t) if cmd is not None else None)
    i_end = cuts[-1]
    keys = ("steady_yaw_rate" if yaw_targets == "steady" else "mean_yaw_rate",
            "steady_pitch" if pitch_targets == "steady" else "mean_pitch")
    est = _estimate(nav, cuts[0], i_end + 1) if current else None
    if est is not None and est.significant:
        doc_current = _current_doc(est, float(t[segments.speed[0].start_index]))
    along = None
    if (est is not None and est.significant and segments.speed_source_used == "vel_n"
            and not segments.speed_through_water):
        # speeds segmented over ground (|vel_n|, by a segmenter that did not bring them
        # through the water) less the current's part along the vehicle's axis
        along = heading_axis(np.asarray(nav.att, float))[:, :2] @ np.array([est.north, est.east])
    rows = []
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        t_b = float(t[b]) if b < i_end else float(segments.window_s[1])
        row: dict[str, Any] = {"duration": _fmt(t_b - float(t[a]), 6, "s")}
        if cmd is not None:
            row.update(_command_row(segments, cmd, t[a:b], a, along))
        else:
            row.update(_target_row(segments, a, keys, along, b))
        rows.append(row)
    w0, w1 = segments.window_s
    doc = {
        "schema_version": SCHEMA_VERSION,
        "name": name or f"{segments.trial} {w0:g}-{w1:g} s (inferred by uuvgen segment)",
        "rate": format_rate(segments.rate_hz),
        "seed": 0,
        "start": _start(nav, segments.speed[0].start_index,
                        est if est is not None and est.significant else None),
    }
    if est is not None and est.significant:
        doc["current"] = doc_current
    doc["segments"] = rows
    return replace(validated_plan(doc), current=est)


def _estimate(nav: Nav, i0: int, i1: int) -> CurrentEstimate | None:
    """The current over samples [i0, i1) (and its drift), or None when the track cannot
    tell it."""
    try:
        return estimate_current(nav, i0, i1, drift=True)
    except InputError:
        return None


def _current_doc(est: CurrentEstimate, t0: float) -> dict[str, Any]:
    """The plan's ``current``: the steady estimate; with a significant drift, the drift
    fit's current at the plan's start ``t0`` and its ``trend`` (m/s per hour)."""
    d = est.drift
    if d is None or not d.significant:
        return {"north": _fmt(est.north, CURRENT_DECIMALS, "m/s"),
                "east": _fmt(est.east, CURRENT_DECIMALS, "m/s")}
    north, east = d.at(t0)
    return {"north": _fmt(north, CURRENT_DECIMALS, "m/s"), "east": _fmt(east, CURRENT_DECIMALS, "m/s"),
            "trend": {"north": _fmt(d.rate_north * 3600.0, TREND_DECIMALS, "m/s/h"),
                      "east": _fmt(d.rate_east * 3600.0, TREND_DECIMALS, "m/s/h")}}


def check_targets(name: str, value: str) -> None:
    """``value`` of the target kind ``name`` must be one of ``TARGETS``."""
    if value not in TARGETS:
        raise ParameterError(name, f"must be {' or '.join(TARGETS)} (got {value!r})")


def _cuts(segments: SegmentSet, t: np.ndarray, merge_s: float,
          switches: np.ndarray | None = None) -> list[int]:
    """Sample indices of the plan's segment starts, and its end: the starts of the speed,
    horizontal and vertical segments; with logged command ``switches`` (trial sample
    indices), those instead of the horizontal and vertical starts."""
    speed_segs, hz, vt = segments.speed, segments.horizontal, segments.vertical
    i0, i_end = speed_segs[0].start_index, speed_segs[-1].end_index
    starts = {s.start_index for s in speed_segs}
    if switches is None:
        starts |= {s.start_index for lst in (hz, vt) for s in lst}
    else:
        starts |= {int(i) for i in switches if i0 < i < i_end}
    cuts = sorted(starts | {i_end})
    if merge_s > 0:
        # boundaries of different channels a few seconds apart mark one switch: keep the
        # earliest, so the plan has no sliver segments
        kept = [cuts[0]]
        for c in cuts[1:-1]:
            if t[c] - t[kept[-1]] >= merge_s and t[i_end - 1] - t[c] >= merge_s:
                kept.append(c)
        cuts = kept + [i_end]
    return cuts


#: A logged command changing by more than this starts a plan segment (rad; as identify).
COMMAND_TOL = math.radians(0.01)
#: ... and a logged speed command by more than this (m/s).
SPEED_COMMAND_TOL = 1e-3
#: Changes of one command within this time of its switch are that switch settling (a fin
#: deflection logged through its actuator's lag), s.
SETTLE_S = 1.0


def _command_switches(cmd: Any, t: np.ndarray) -> np.ndarray:
    """Trial sample indices where a logged command (rudder, stern, speed) takes a new
    value: the first sample at or after its switch. A change is a departure of more than
    the tolerance from the value held since the last switch (a per-sample log that
    wanders by rounding does not cut a segment at every sample); changes within
    ``SETTLE_S`` of a switch belong to it."""
    t_cmd = np.asarray(cmd.t, float)
    out: set[int] = set()
    for name, tol in (("rudder", COMMAND_TOL), ("stern", COMMAND_TOL),
                      ("speed", SPEED_COMMAND_TOL)):
        values = getattr(cmd, name, None)
        if values is None:
            continue
        v = np.asarray(values, float)
        held, last = np.nan, -np.inf
        for k in np.flatnonzero(np.isfinite(v)):
            if np.isnan(held):
                held = v[k]
            elif abs(v[k] - held) > tol:
                held = v[k]
                if t_cmd[k] - last > SETTLE_S:
                    last = t_cmd[k]
                    out.add(int(np.searchsorted(t, t_cmd[k] - 1e-9, side="left")))
    return np.asarray(sorted(out), dtype=np.int64)


def _through_water(setting: float, along: np.ndarray | None, a: int, b: int) -> float:
    """A speed setting measured over ground, less the current's mean part along the
    vehicle's axis over samples [a, b) (``along``; None: no current)."""
    if along is None:
        return setting
    return setting - float(np.mean(along[a:max(b, a + 1)]))


def _target_row(segments: SegmentSet, a: int, keys: tuple[str, str],
                along: np.ndarray | None = None, b: int = 0) -> dict[str, str]:
    """Speed setting, yaw-rate and pitch targets of the plan segment starting at ``a``."""
    p = INFERRED
    setting = _through_water(_segment_at(segments.speed, a).stats["setting"], along, a, b)
    return {"speed": _fmt(max(setting, 0.0), p.speed, "m/s"),
            "yaw_rate": _fmt(_segment_at(segments.horizontal, a).stats[keys[0]] * _DEG,
                             p.yaw_rate, "deg/s"),
            "pitch": _fmt(_segment_at(segments.vertical, a).stats[keys[1]] * _DEG, p.pitch,
                          "deg")}


def _command_row(segments: SegmentSet, cmd: Any, times: np.ndarray, a: int,
                 along: np.ndarray | None = None) -> dict[str, str]:
    """Speed setting and the median logged rudder and stern over ``times``."""
    t_cmd = np.asarray(cmd.t, float)
    setting = _through_water(_segment_at(segments.speed, a).stats["setting"], along, a,
                             a + len(times))
    if cmd.speed is not None and np.isfinite(cmd.speed).any():
        held = _held(t_cmd, cmd.speed, times)
        if np.isfinite(held).any():
            setting = float(np.nanmedian(held))   # a logged command is through the water
    return {"speed": _fmt(max(setting, 0.0), INFERRED.speed, "m/s"),
            "rudder": _fmt(float(np.nanmedian(_held(t_cmd, cmd.rudder, times))) * _DEG, 3, "deg"),
            "stern": _fmt(float(np.nanmedian(_held(t_cmd, cmd.stern, times))) * _DEG, 3, "deg")}


def _start(nav: Nav, i0: int, current: CurrentEstimate | None = None) -> dict[str, str]:
    """The trial's state at sample ``i0`` as the plan's start; with a ``current``, its speed
    through the water x . (vel_n - c), x the body axis."""
    att = np.asarray(nav.att, float)[i0]
    if current is None:
        speed = _start_speed(nav, i0)
    else:
        water = np.asarray(nav.vel_n, float)[i0] - [current.north, current.east, 0.0]
        speed = float(heading_axis(att[None])[0] @ water)
    values = {"time": float(nav.t[i0]), "lat": float(nav.lat[i0]), "lon": float(nav.lon[i0]),
              "depth": float(nav.depth[i0]), "heading": float(att[2]),
              "speed": max(speed, 0.0), "roll": float(att[0]),
              "pitch": float(att[1])}
    out = {}
    for k, (d, unit, conv) in _START.items():
        x = conv(values[k])
        out[k] = _fmt(x % 360.0 if k == "heading" else x, d, unit)
    return out


def _start_speed(nav: Nav, i: int) -> float:
    """The speed at sample ``i`` (``Nav.speed``: u, else |vel_n|); 0 when neither is logged."""
    try:
        return float(nav.slice(i, i + 1).speed()[0][0])
    except InputError:
        return 0.0


def plan_to_yaml(plan: Plan | Mission, header: str | None = None) -> str:
    """The plan as YAML text (keys in schema order, :func:`plan_document`), with an optional
    comment header. A bare ``Mission`` is written at the ``INFERRED`` precision."""
    import yaml

    text = yaml.safe_dump(plan_document(plan), sort_keys=False, default_flow_style=False,
                          width=100)
    if header:
        lines = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
        text = lines + text
    return text


def plan_durations(plan: Plan | Mission) -> np.ndarray:
    """The segment durations of a plan, s."""
    mission = plan.mission if isinstance(plan, Plan) else plan
    return np.asarray([seg.duration for seg in mission.segments], float)
