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
from uuvgen.segment.current import speed_through_water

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
    u_raw, note, _ = speed_through_water(nav, i0, i1, u_raw, used)
    if note:
        notes.append(note)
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
