"""`TrialSegmenter`: speed change points (GPR) and plane segments (OPTICS) of one trial.

Input signals, from a :class:`uuvgen.data.Trajectory`:

* speed: the body surge ``u`` (``/nav/vel_b[:, 0]``) when logged, else the norm of
  ``/nav/vel_n`` (``speed_source`` chooses);
* horizontal feature: the heading rate, from the body rates (``/nav/rate_b``) by the
  exact Euler-rate relation when logged, else the derivative of the unwrapped heading
  (``yaw_source``);
* vertical feature: the pitch angle.

A log sampled irregularly is first resampled onto a uniform grid at its median interval
(linear interpolation; the GPR's shared kernel needs one time base). Boundaries found on
the grid are mapped back to the first trial sample at or after them, so every segment
starts and ends on a trial sample. NaN gaps are bridged by linear interpolation
(``uuvgen.data.bridge_gaps``). A resampled grid may hold at most ``MAX_GRID_GROWTH``
times the samples: a long gap or a glitched time stamp is refused (:func:`uniform_grid`),
not filled with invented samples.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import Any

import numpy as np

from uuvgen._estimator import ParamsMixin
from uuvgen.data import SPEED_SOURCES, Nav, Trajectory, bridge_gaps, time_window, usable
from uuvgen.errors import InputError, UsageError
from uuvgen.segment.current import speed_through_water
from uuvgen.segment.gpr import SpeedChangePoints
from uuvgen.segment.optics import (
    HORIZONTAL_LABELS,
    VERTICAL_LABELS,
    PlaneSegmenter,
    heading_rate,
    pitch_feature,
)
from uuvgen.segment.records import Segment, SegmentSet

DEFAULT_YAW_THRESHOLD = math.radians(0.02)   # rad/s, floor of the straight/turn threshold
DEFAULT_PITCH_THRESHOLD = math.radians(0.03)  # rad, floor of the level/dive-climb threshold
#: A log resampled onto a uniform grid may grow to at most this many times its samples.
MAX_GRID_GROWTH = 4.0

Progress = Callable[[int, int, str], None]


def default_horizontal(**kw: Any) -> PlaneSegmenter:
    kw.setdefault("threshold", DEFAULT_YAW_THRESHOLD)
    return PlaneSegmenter(labels=HORIZONTAL_LABELS, **kw)


def default_vertical(**kw: Any) -> PlaneSegmenter:
    kw.setdefault("threshold", DEFAULT_PITCH_THRESHOLD)
    return PlaneSegmenter(labels=VERTICAL_LABELS, **kw)


class TrialSegmenter(ParamsMixin):
    """Cut a trial window into speed, horizontal and vertical motion segments.

    Parameters (keyword-only)
    ----------
    t_from, t_to : the window, s on the trial's time axis; default the whole trial.
    speed_source : ``"auto"`` (u if logged, else |vel_n|), ``"u"`` or ``"vel_n"``.
    yaw_source : ``"auto"`` (body rates if logged, else heading), ``"rate"`` or
        ``"heading"``.
    smooth_s : Savitzky-Golay span of the plane features, s; 5 s.
    steady_fraction : the steady value of a plane segment (its plan target) is the mean
        feature over the last ``steady_fraction`` of it, after the transient; 0.5.
    speed : a :class:`SpeedChangePoints` with its parameters (a copy is fitted).
    horizontal, vertical : :class:`PlaneSegmenter` s (copies are fitted).
    trial_name : how the source is named in the results.

    Learned attributes
    ------------------
    window_ : (t_start, t_end) of the analysed window, s (trial sample times).
    index_window_ : (i0, i1), the window's first and one-past-last trial sample index.
    grid_t_ : the uniform time grid analysed; ``resampled_`` says whether it differs
        from the trial's samples.
    signals_ : dict of grid signals: speed (m/s), heading_rate (rad/s), pitch (rad),
        heading (rad, unwrapped), depth (m), north, east (m from the window start).
    speed_model_, horizontal_model_, vertical_model_ : the fitted estimators.
    change_points_ : speed change-point times, s.
    speed_, horizontal_, vertical_ : lists of :class:`Segment`. Statistics: speed
        ``mean_speed``, ``mean_accel``, ``setting``; horizontal ``mean_yaw_rate`` (the
        segment's heading change over its duration, exactly) and ``steady_yaw_rate``
        (mean heading rate over the last ``steady_fraction``); vertical ``mean_pitch``
        and ``steady_pitch`` likewise.
    segments_ : the :class:`SegmentSet`.
    """

    def __init__(self, *, t_from: float | None = None, t_to: float | None = None,
                 speed_source: str = "auto", yaw_source: str = "auto", smooth_s: float = 5.0,
                 steady_fraction: float = 0.5, speed: SpeedChangePoints | None = None,
                 horizontal: PlaneSegmenter | None = None,
                 vertical: PlaneSegmenter | None = None, trial_name: str = "trial"):
        self.t_from = t_from
        self.t_to = t_to
        self.speed_source = speed_source
        self.yaw_source = yaw_source
        self.smooth_s = smooth_s
        self.steady_fraction = steady_fraction
        self.speed = speed
        self.horizontal = horizontal
        self.vertical = vertical
        self.trial_name = trial_name

    def resolved_params(self) -> dict[str, Any]:
        """The parameters as the fit uses them, the sub-estimators' defaults filled in, as
        plain values (the ``SegmentSet``'s record; ``get_params`` gives them as set)."""
        sp = self.speed or SpeedChangePoints()
        hz = self.horizontal or default_horizontal()
        vt = self.vertical or default_vertical()
        return {
            "t_from": self.t_from, "t_to": self.t_to, "speed_source": self.speed_source,
            "yaw_source": self.yaw_source, "smooth_s": self.smooth_s,
            "steady_fraction": self.steady_fraction,
            "speed": sp.get_params(),
            "horizontal": {k: (list(v) if isinstance(v, tuple) else v)
                           for k, v in hz.get_params().items()},
            "vertical": {k: (list(v) if isinstance(v, tuple) else v)
                         for k, v in vt.get_params().items()},
        }

    # ---------------------------------------------------------------------------------
    def fit(self, trajectory: Trajectory, progress: Progress | None = None) -> TrialSegmenter:
        """Segment ``trajectory`` (a :class:`uuvgen.data.Trajectory`).

        ``progress(done, total, stage)``, if given, is called after each of the three stages.
        """
        sp, hz, vt = self._estimators()
        nav = trajectory.nav
        t_all = nav.check_times("trial")
        i0, i1 = time_window(t_all, self.t_from, self.t_to, what="trial",
                             names=("t_from", "t_to"))
        win = nav.slice(i0, i1)
        t = win.t
        self.window_ = (float(t[0]), float(t[-1]))
        self.index_window_ = (i0, i1)
        speed_raw, speed_used = win.speed(self.speed_source)
        # speed changes are the propeller's: through the water (a current seen in the
        # over-ground speed would change it at every turn)
        speed_raw, water_note, in_water = speed_through_water(nav, i0, i1, speed_raw, speed_used)
        att, rate_b = self._attitude(win), self._rates(win)
        _check_duration(t, sp)

        grid, dt, uniform = uniform_grid(t, what="trial")
        self.resampled_ = not uniform
        self.grid_t_ = grid

        def on_grid(x: np.ndarray) -> np.ndarray:
            x = bridge_gaps(t, x)
            return x if uniform else np.interp(grid, t, x)

        speed = on_grid(speed_raw)
        att_g = np.column_stack([on_grid(att[:, 0]), on_grid(att[:, 1]),
                                 on_grid(np.unwrap(att[:, 2]))])
        rate_g = None if rate_b is None else np.column_stack([on_grid(rate_b[:, k])
                                                              for k in range(3)])
        psi_dot = heading_rate(dt, att_g, rate_g, smooth_s=self.smooth_s)
        theta = pitch_feature(dt, att_g, smooth_s=self.smooth_s)
        _fit_stages(((SPEED_STAGE, sp, speed), (HORIZONTAL_STAGE, hz, psi_dot),
                     (VERTICAL_STAGE, vt, theta)), grid, progress)
        self.speed_model_, self.horizontal_model_, self.vertical_model_ = sp, hz, vt

        north, east = _local_ne(on_grid(win.lat), on_grid(win.lon))
        self.signals_ = {"t": grid, "speed": speed, "heading_rate": psi_dot, "pitch": theta,
                         "heading": att_g[:, 2], "depth": on_grid(win.depth), "north": north,
                         "east": east, "accel": sp.accel_}

        to_trial = _grid_to_trial(t, grid, dt, uniform, i0, i1)
        self._segment_records(_Boundaries(t_all, to_trial, i0, i1), sp, hz, vt)
        params = self.resolved_params()
        params.update(speed_source_used=speed_used, speed_through_water=in_water,
                      speed_note=water_note or "",
                      yaw_source_used="rate" if rate_g is not None else "heading",
                      resampled=self.resampled_, horizontal_threshold_used=hz.threshold_,
                      vertical_threshold_used=vt.threshold_, sigma_a=sp.sigma_a_,
                      sigma_th=sp.threshold_, speed_noise_used=sp.noise_mps_,
                      speed_noise_std_used=sp.noise_std_)
        self.segments_ = SegmentSet(
            trial=self.trial_name, window_s=self.window_, speed=self.speed_,
            horizontal=self.horizontal_, vertical=self.vertical_,
            change_points_s=self.change_points_, params=params, rate_hz=1.0 / dt)
        self.segments_.check_tiling()
        return self

    def to_json(self) -> dict[str, Any]:
        return self.segments_.to_json()

    def _segment_records(self, records: _Boundaries, sp: SpeedChangePoints,
                         hz: PlaneSegmenter, vt: PlaneSegmenter) -> None:
        """``speed_``, ``horizontal_``, ``vertical_`` and ``change_points_`` from the fitted
        estimators and the grid signals."""
        sig = self.signals_
        grid, speed, psi = sig["t"], sig["speed"], sig["heading"]
        psi_dot, theta = sig["heading_rate"], sig["pitch"]
        self.speed_ = records.segments(
            sp.breakpoints_, sp.labels_,
            lambda a, b, k: {"mean_speed": float(np.mean(speed[a:b])),
                             "mean_accel": float(np.mean(sp.accel_[a:b])),
                             "setting": float(sp.settings_[k])})
        self.horizontal_ = records.segments(
            hz.breakpoints_, hz.labels_,
            lambda a, b, k: {"mean_yaw_rate": _mean_rate(grid, psi, a, b),
                             "steady_yaw_rate": self._steady(psi_dot, a, b)})
        self.vertical_ = records.segments(
            vt.breakpoints_, vt.labels_,
            lambda a, b, k: {"mean_pitch": float(np.mean(theta[a:b])),
                             "steady_pitch": self._steady(theta, a, b)})
        self.change_points_ = np.asarray(
            [records.t_all[records.to_trial[c]] for c in sp.change_points_
             if records.to_trial[c] < records.i1], dtype=float)

    # ---------------------------------------------------------------------------------
    def _estimators(self) -> tuple[SpeedChangePoints, PlaneSegmenter, PlaneSegmenter]:
        """Validated copies of the three estimators; the other parameters checked."""
        sp = copy.deepcopy(self.speed or SpeedChangePoints())
        hz = copy.deepcopy(self.horizontal or default_horizontal())
        vt = copy.deepcopy(self.vertical or default_vertical())
        for est in (sp, hz, vt):
            try:
                est.validate()
            except ValueError as exc:
                raise UsageError(str(exc)) from None
        if self.speed_source not in SPEED_SOURCES:
            raise UsageError(f"speed source must be auto, u or vel_n (got {self.speed_source!r})")
        if self.yaw_source not in ("auto", "rate", "heading"):
            raise UsageError(f"yaw source must be auto, rate or heading (got {self.yaw_source!r})")
        if not self.smooth_s > 0:
            raise UsageError(f"smooth must be > 0 s (got {self.smooth_s})")
        if not 0 < self.steady_fraction <= 1:
            raise UsageError(f"steady fraction must be in (0, 1] (got {self.steady_fraction})")
        return sp, hz, vt

    def _attitude(self, nav: Nav) -> np.ndarray:
        att = None if nav.att is None else np.asarray(nav.att, float)
        if att is None or att.ndim != 2 or att.shape[1] < 3:
            raise InputError("trial has no attitude (/nav/att)")
        if not (usable(att[:, 1]) and usable(att[:, 2])):
            raise InputError("trial has no attitude: pitch or heading (/nav/att) is mostly "
                             "not finite")
        if not usable(att[:, 0]):
            att = att.copy()
            att[:, 0] = 0.0
        return att

    def _rates(self, nav: Nav) -> np.ndarray | None:
        if self.yaw_source == "heading" or nav.rate_b is None:
            if self.yaw_source == "rate":
                raise InputError("trial logs no body rates (/nav/rate_b); "
                                 "use the yaw source 'heading'")
            return None
        r = np.asarray(nav.rate_b, float)
        if not (usable(r[:, 1]) and usable(r[:, 2])):
            if self.yaw_source == "rate":
                raise InputError("trial's body rates (/nav/rate_b) are mostly not finite")
            return None
        return r

    def _steady(self, f: np.ndarray, a: int, b: int) -> float:
        n = b - a
        k = max(int(round(n * self.steady_fraction)), 1)
        return float(np.mean(f[b - k:b]))


SPEED_STAGE = "speed change points (GPR)"
HORIZONTAL_STAGE = "horizontal plane (OPTICS)"
VERTICAL_STAGE = "vertical plane (OPTICS)"


def _check_duration(t: np.ndarray, sp: SpeedChangePoints) -> None:
    needed = sp.window_s + sp.predict_s
    duration = t[-1] - t[0]
    if duration < needed or len(t) < 4:
        raise InputError(
            f"window is {duration:.1f} s long; segmentation needs at least {needed:g} s "
            f"(GPR sliding window {sp.window_s:g} s + prediction window {sp.predict_s:g} s)")


def uniform_grid(t: np.ndarray, *, what: str = "trial",
                 max_growth: float = MAX_GRID_GROWTH) -> tuple[np.ndarray, float, bool]:
    """The uniform time grid at the median interval of the increasing times ``t``: the
    samples themselves when they are uniform (to 1e-6 of the interval), else
    ``t[0] + k dt`` over their span. Returns (grid, dt, uniform).

    A resampled grid longer than ``max_growth`` times the samples (a long gap, a glitched
    time stamp) is refused with an :class:`InputError` naming the gap, before anything
    is allocated: a 1e6 s gap in a 1 Hz log would need a million invented samples, a Unix
    time stamp among seconds-from-start billions.
    """
    dts = np.diff(t)
    dt = float(np.median(dts))
    if bool(np.all(np.abs(dts - dt) <= 1e-6 * dt + 1e-9)):
        return t.copy(), dt, True
    n = math.floor((float(t[-1]) - float(t[0])) / dt + 1e-9) + 1
    if n > max_growth * len(t):
        k = int(np.argmax(dts))
        raise InputError(
            f"{what}: a {dts[k]:g} s gap in the sample times after t = {t[k]:g} s (median "
            f"interval {dt:g} s): a uniform grid over {t[0]:g}..{t[-1]:g} s would need "
            f"{n:.4g} samples for the {len(t)} logged (at most {max_growth:g} times as "
            "many); choose a window (t_from, t_to) on one side of the gap")
    return float(t[0]) + dt * np.arange(n), dt, False


def _grid_to_trial(t: np.ndarray, grid: np.ndarray, dt: float, uniform: bool, i0: int,
                   i1: int) -> np.ndarray:
    """Grid index -> the index of the first trial sample at or after it (one past the
    grid's end -> ``i1``), for boundaries."""
    if uniform:
        return i0 + np.arange(len(grid) + 1)
    return np.r_[i0 + np.searchsorted(t, grid - 1e-9 * dt, side="left"), i1]


def _fit_stages(stages: tuple[tuple[str, Any, np.ndarray], ...], grid: np.ndarray,
                progress: Progress | None) -> None:
    """Fit each (stage name, estimator, feature) on ``grid``; a ValueError of an
    estimator (the data cannot be segmented) becomes an InputError."""
    try:
        for done, (stage, est, feature) in enumerate(stages, start=1):
            est.fit(grid, feature)
            if progress is not None:
                progress(done, len(stages), stage)
    except ValueError as exc:
        raise InputError(str(exc)) from None


class _Boundaries:
    """Grid segments -> :class:`Segment` s that start and end on trial samples."""

    def __init__(self, t_all: np.ndarray, to_trial: np.ndarray, i0: int, i1: int):
        self.t_all, self.to_trial, self.i0, self.i1 = t_all, to_trial, i0, i1

    def segments(self, breakpoints: Any, labels: Any,
                 stats: Callable[[int, int, int], dict[str, float]]) -> list[Segment]:
        t_all, to_trial, i1 = self.t_all, self.to_trial, self.i1
        bps = np.asarray(breakpoints)
        starts = np.r_[0, bps[:-1]]
        out: list[Segment] = []
        # trial indices of the grid boundaries, strictly increasing
        bounds = [self.i0]
        for b in bps[:-1]:
            bounds.append(max(int(to_trial[b]), bounds[-1] + 1))
        bounds.append(i1)
        keep = [k for k in range(len(labels)) if bounds[k + 1] > bounds[k] and bounds[k] < i1]
        for j, k in enumerate(keep):
            a_tr = bounds[k]
            b_tr = bounds[keep[j + 1]] if j + 1 < len(keep) else i1
            end_s = t_all[b_tr] if b_tr < i1 else t_all[i1 - 1]
            ga, gb = int(starts[k]), int(bps[k])
            out.append(Segment(start_s=float(t_all[a_tr]), end_s=float(end_s),
                               start_index=int(a_tr), end_index=int(b_tr),
                               label=labels[k], stats=stats(ga, gb, k)))
        return out


def _mean_rate(t: np.ndarray, angle: np.ndarray, a: int, b: int) -> float:
    """Mean rate of an (unwrapped) angle over grid segment [a, b): its change to the next
    segment's first sample (the last sample for the last segment) over that time, so the
    segment's mean yaw rate times its duration is exactly its heading change."""
    e = b if b < len(t) else len(t) - 1
    if e <= a:
        return 0.0
    return float((angle[e] - angle[a]) / (t[e] - t[a]))


def _local_ne(lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """North/east (m) of each point from the first, on the WGS84 tangent plane there."""
    from uuvgen.nav.earth import radii

    rm, rn = radii(np.asarray(lat[0], dtype=float))
    return (lat - lat[0]) * rm, (lon - lon[0]) * rn * math.cos(float(lat[0]))
