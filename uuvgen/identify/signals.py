"""The trial's signals over an identification window: time checks, the window, the four
channels' measured signals and the logged command switches.

Windowing, time checks, Euler rates (the inverse of Eq. 13), the speed source and NaN
bridging are the data model's (:mod:`uuvgen.data`); this module adds what is identify's
own: the grid guard, the channels' signals and the command switches.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.data import bridge_gaps, euler_rates, time_window, usable
from uuvgen.errors import InputError, ParameterError
from uuvgen.identify.objectives import Signal

#: a window needs at least this many samples
MIN_SAMPLES = 10
#: the identification refuses a window whose regular grid at its median sample interval
#: (what the segmenter resamples onto, and the step of the onset search) would hold more
#: than this many samples, or more than ``MAX_GAP_FACTOR`` times the samples it has (the
#: window is then mostly a time gap, or a time stamp is glitched)
MAX_GRID_SAMPLES = 20_000_000
MAX_GAP_FACTOR = 10.0
#: the largest magnitude of a channel signal (SI: m/s, rad, rad/s) identification accepts:
#: far beyond any vehicle, far below where the objectives' squares overflow; a log holding
#: more has glitched values the import kept (counted) and a window or a range must remove
MAX_SIGNAL_SI = 1e6


def window_indices(t: np.ndarray, t_from: float | None, t_to: float | None,
                   segments_window: tuple[float, float] | None = None) -> tuple[int, int]:
    """Samples ``[i0, i1)`` of the window [t_from, t_to] (s; None: the trial's ends),
    narrowed to ``segments_window`` when given (:func:`uuvgen.data.time_window`)."""
    a, b = t_from, t_to
    if segments_window is not None:
        a = segments_window[0] if a is None else max(float(a), segments_window[0])
        b = segments_window[1] if b is None else min(float(b), segments_window[1])
    try:
        return time_window(t, a, b, what="trial", min_samples=MIN_SAMPLES,
                           names=("t_from", "t_to"))
    except ParameterError as exc:
        if segments_window is None:
            raise
        raise ParameterError(exc.parameters, f"{exc.detail} (narrowed to the segments' "
                             f"window {segments_window[0]:g}..{segments_window[1]:g} s)"
                             ) from None


def check_grid(t: np.ndarray, name: str = "trial") -> float:
    """The median sample interval of ``t`` (s), after checking that the window's span is a
    grid identification can hold (``MAX_GRID_SAMPLES``)."""
    dt = float(np.median(np.diff(t)))
    span = float(t[-1] - t[0])
    n = span / dt + 1.0 if dt > 0 else math.inf
    if not (n <= MAX_GRID_SAMPLES and n <= MAX_GAP_FACTOR * len(t)):
        gaps = np.diff(t)
        k = int(np.argmax(gaps))
        raise InputError(
            f"{name}: the window {t[0]:g}..{t[-1]:g} s at its median sample interval "
            f"{dt:g} s is a grid of {n:.3g} samples for {len(t)} logged (at most "
            f"{MAX_GAP_FACTOR:g} times the samples and {MAX_GRID_SAMPLES:g}); its largest "
            f"time step is {gaps[k]:g} s after t = {t[k]:g} s: a gap or a glitched "
            "time stamp; choose a window without it")
    return dt


def channel_signals(trajectory, i0: int, i1: int) -> tuple[dict[str, Signal], list[str]]:
    """The four channels' measured signals over samples ``[i0, i1)``, and notes."""
    nav = trajectory.nav
    t = np.asarray(nav.t, float)[i0:i1]
    notes: list[str] = []
    att = np.asarray(nav.att, float)[i0:i1]
    phi, theta = bridge_gaps(t, att[:, 0]), bridge_gaps(t, att[:, 1])
    psi = np.unwrap(bridge_gaps(t, att[:, 2]))
    u_raw, used = nav.slice(i0, i1).speed()
    if used == "vel_n":
        u_raw, note = speed_through_water(nav, i0, i1, u_raw)
        notes.append(note)
    elif nav.vel_n is not None:
        u_raw, frame = surge_through_water(nav, i0, i1, u_raw)
        if frame:
            notes.append(frame)
    u = bridge_gaps(t, u_raw)
    rates = None if nav.rate_b is None else np.asarray(nav.rate_b, float)[i0:i1]
    phi_dot: np.ndarray | None
    theta_dot: np.ndarray | None
    if rates is not None and all(usable(rates[:, k]) for k in range(3)):
        rate_b = np.column_stack([bridge_gaps(t, rates[:, k]) for k in range(3)])
        phi_dot, theta_dot, psi_dot = euler_rates(np.column_stack([phi, theta, psi]), rate_b)
    else:
        psi_dot = np.gradient(psi, t)
        phi_dot = theta_dot = None
        notes.append("the trial logs no body rates: the heading rate is the derivative of "
                     "the heading, roll and pitch rates are estimated from the angles")
    _check_magnitudes(t, {"speed": u, "heading rate": psi_dot, "roll": phi,
                          "roll rate": phi_dot, "pitch": theta, "pitch rate": theta_dot})
    sig = {
        "speed": Signal(t, u, None),
        "yaw": Signal(t, psi_dot, None),
        "roll": Signal(t, phi, phi_dot),
        "pitch": Signal(t, theta, theta_dot),
    }
    return sig, notes


def speed_through_water(nav, i0: int, i1: int, speed_over_ground: np.ndarray
                        ) -> tuple[np.ndarray, str]:
    """The surge through the water of a trial that logs no body speed u, and a note: the
    speed over ground |vel_n| less the trial's estimated current (``uuvgen.segment.current``,
    its drift too when significant), u = x . (vel_n - c) with x the body axis (exact for
    V^b = [u, v, w]: x is orthogonal to the sway and heave axes). Without a significant
    current (or one the track cannot tell), |vel_n| as it is. A logged current is never read."""
    from uuvgen.segment.current import heading_axis

    base = "speed: the trial logs no body speed u; |vel_n| used"
    found = _current_series(nav, i0, i1)
    if isinstance(found, str):
        return speed_over_ground, f"{base} ({found})"
    c, what = found
    att = np.asarray(nav.att, float)[i0:i1]
    u = np.sum(heading_axis(att) * (np.asarray(nav.vel_n, float)[i0:i1] - c), axis=1)
    return u, (f"speed: the trial logs no body speed u; vel_n less the estimated current "
               f"{what} along the body axis used (north, east)")


def surge_through_water(nav, i0: int, i1: int, u_logged: np.ndarray
                        ) -> tuple[np.ndarray, str | None]:
    """The surge through the water of a trial that logs u (and vel_n), and a note (None
    when nothing was changed).

    A log's body velocity may be over ground (a DVL's bottom track, a simulator's
    ``C_n^b vel_n``: trial K) or through the water (a water track, a speed log). The two
    logs tell which: over ground, vel_n - C_b^n vel_b is ~0; through the water it is the
    current c. With a significant estimated current (``uuvgen.segment.current``, from the
    track alone) whose median residual vel_n - C_b^n vel_b is nearer 0 than c, the logged
    u is over ground and the current's part along the body axis is removed,
    u - x . c. Without a significant current, or with a log whose u is through the water,
    the logged u as it is."""
    from uuvgen.nav.rotation import apply, dcm_nb
    from uuvgen.segment.current import heading_axis

    if nav.vel_b is None:
        return u_logged, None
    found = _current_series(nav, i0, i1)
    if isinstance(found, str):
        return u_logged, None
    c, what = found
    att = np.asarray(nav.att, float)[i0:i1]
    resid = np.asarray(nav.vel_n, float)[i0:i1] - apply(dcm_nb(att), np.asarray(nav.vel_b,
                                                                             float)[i0:i1])
    ok = np.isfinite(resid).all(axis=1)
    if not ok.any():
        return u_logged, None
    d = np.median(resid[ok, :2], axis=0)
    c_mean = np.mean(c[:, :2], axis=0)
    if np.linalg.norm(d - c_mean) <= np.linalg.norm(d):
        return u_logged, ("speed: the logged u is through the water (vel_n - C_b^n vel_b "
                          f"is the estimated current {what})")
    u = u_logged - np.sum(heading_axis(att) * c, axis=1)
    return u, (f"speed: the logged u is over ground (vel_n = C_b^n vel_b); the estimated "
               f"current {what} along the body axis removed")


def _current_series(nav, i0: int, i1: int) -> tuple[np.ndarray, str] | str:
    """The estimated current (steady, or drifting when the drift is significant) at every
    sample of ``[i0, i1)`` (N, 3; m/s) and its description; or why there is none."""
    from uuvgen.segment.current import estimate_current

    try:
        est = estimate_current(nav, i0, i1, drift=True)
    except InputError:
        return "the track cannot tell a current"
    if not est.significant:
        return f"no significant current: {est.speed:.3f} m/s"
    t = np.asarray(nav.t, float)[i0:i1]
    drift = est.drift if est.drift is not None and est.drift.significant else None
    if drift is None:
        c = np.broadcast_to([est.north, est.east, 0.0], (len(t), 3))
        what = f"({est.north:+.4f} +- {est.sigma_north:.4f}, {est.east:+.4f} +- {est.sigma_east:.4f}) m/s"
    else:
        dt = t - drift.t_ref_s
        c = np.column_stack([drift.north + drift.rate_north * dt, drift.east + drift.rate_east * dt,
                             np.zeros_like(t)])
        what = (f"({drift.north:+.4f}, {drift.east:+.4f}) m/s at t = {drift.t_ref_s:g} s, drifting "
                f"({drift.rate_north * 3600:+.4f}, {drift.rate_east * 3600:+.4f}) m/s per hour")
    return c, what


def _check_magnitudes(t: np.ndarray, signals: dict[str, np.ndarray | None]) -> None:
    """Refuse a signal beyond ``MAX_SIGNAL_SI`` (or not finite once bridged)."""
    for name, x in signals.items():
        if x is None:
            continue
        with np.errstate(invalid="ignore", over="ignore"):
            bad = ~(np.abs(x) <= MAX_SIGNAL_SI)
        if bad.any():
            k = int(np.argmax(bad))
            raise InputError(f"the trial's {name} is {float(x[k]):.3g} (SI) at t = "
                             f"{float(t[k]):g} s, beyond the {MAX_SIGNAL_SI:g} accepted: a "
                             "glitched value; identify on a window without it, or import "
                             "with a range that drops it")


@dataclass
class Switch:
    """One command switch: estimated time, the range it lies in, the value held after."""

    t: float
    lo: float
    hi: float
    value: float


def command_switches(commands, name: str, nav_t: np.ndarray, t0: float, t1: float,
                     *, tol: float, merge_s: float = 2.0) -> list[Switch] | None:
    """Switches of ``commands.<name>`` inside (t0, t1], and the value held at t0 (as a
    switch at t0). None when the trial does not log it.

    A command table (one row per mission segment, as ``generate`` writes) gives exact
    times. A per-sample history (an imported log) gives each switch between two samples:
    the change at sample i is in (t[i-1], t[i]]; changes closer than ``merge_s`` (an
    actuator settling) are one switch, holding the last value.
    """
    if commands is None:
        return None
    values = getattr(commands, name, None)
    if values is None or not usable(values):
        return None
    tc = np.asarray(commands.t, float)
    vals = bridge_gaps(tc, np.asarray(values, float))
    per_sample = len(tc) == len(nav_t) and np.allclose(tc, nav_t)
    k0 = max(int(np.searchsorted(tc, t0 + 1e-9, side="right") - 1), 0)
    out = [Switch(t0, t0, t0, float(vals[k0]))]
    if not per_sample:
        for k in range(k0 + 1, len(tc)):
            if tc[k] > t1 - 1e-9:
                break
            if abs(vals[k] - out[-1].value) > tol:
                out.append(Switch(float(tc[k]), float(tc[k]), float(tc[k]), float(vals[k])))
        return out
    return _settled_switches(tc, vals, out, t0, t1, tol, merge_s)


def _settled_switches(tc: np.ndarray, vals: np.ndarray, out: list[Switch], t0: float,
                      t1: float, tol: float, merge_s: float) -> list[Switch]:
    """The switches of a per-sample command history (see ``command_switches``)."""
    change = np.flatnonzero(np.abs(np.diff(vals)) > tol) + 1
    last_t = -np.inf
    for i in change:
        if tc[i] <= t0 + 1e-9 or tc[i] > t1 + 1e-9:
            continue
        if tc[i] - last_t <= merge_s:
            out[-1].value = float(vals[i])
            continue
        lo = float(tc[i - 1])
        out.append(Switch(0.5 * (lo + float(tc[i])), lo, float(tc[i]), float(vals[i])))
        last_t = tc[i]
    # the value held after each switch: the median once the actuator has settled (from
    # merge_s after the switch to the next one), zero below the tolerance
    for j, s in enumerate(out):
        if j == 0 and s.hi == s.lo:
            a = s.t
        else:
            a = s.hi + merge_s
        b = out[j + 1].lo if j + 1 < len(out) else t1
        sel = (tc >= a - 1e-9) & (tc <= b + 1e-9)
        if sel.any():
            s.value = float(np.median(vals[sel]))
        if abs(s.value) <= tol:
            s.value = 0.0
    # drop switches that merged back to the previous value
    kept = [out[0]]
    for s in out[1:]:
        if abs(s.value - kept[-1].value) > tol:
            kept.append(s)
    return kept
