"""Sway and heave through the water: v = k_v u r, w = k_w u theta (``yaw.sway``,
``pitch.heave``; beyond the paper, which takes V^b = [u, 0, 0]).

Both are linear in their coefficient, so with v, w logged (``/nav/vel_b`` through the water)
the estimator is the least-squares regression through the origin of v on u r (r the heading
rate, the yaw channel's state) and of w on u theta, over the window:

    k = sum(x y) / sum(x x),   se(k) = sqrt(sum(res^2) / (n - 1) / sum(x x))

(the white-residual standard error; residuals of a logged trial are correlated, so it is a
lower bound). Without logged v, w the coefficients stay at the prior's and a note says so
(a track- and depth-based estimate is not attempted).
"""

from __future__ import annotations

import math

import numpy as np

from uuvgen.identify.signals import Signal

#: (key, body axis, regressor channel)
TERMS = (("k_v", 1, "yaw"), ("k_w", 2, "pitch"))


def regress(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(k, se) of y = k x by least squares through the origin (NaN, NaN without signal)."""
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    sxx = float(np.dot(x, x))
    if len(x) < 3 or not sxx > 0.0:
        return math.nan, math.nan
    k = float(np.dot(x, y)) / sxx
    res = y - k * x
    return k, math.sqrt(float(np.dot(res, res)) / (len(x) - 1) / sxx)


def fit_sway_heave(trajectory, i0: int, i1: int, signals: dict[str, Signal]
                   ) -> tuple[dict[str, float], dict[str, float], list[str]]:
    """(values, standard errors, notes) of k_v (s) and k_w (1) over samples ``[i0, i1)``,
    from the logged v, w and the channel signals (speed u, heading rate r, pitch theta)."""
    nav = trajectory.nav
    vel_b = None if nav.vel_b is None else np.asarray(nav.vel_b, float)[i0:i1]
    u = signals["speed"].y
    values: dict[str, float] = {}
    stderr: dict[str, float] = {}
    notes: list[str] = []
    for key, axis, channel in TERMS:
        name = "sway v" if axis == 1 else "heave w"
        y = None if vel_b is None else vel_b[:, axis]
        if y is None or not np.isfinite(y).any() or not np.any(y != 0.0):
            notes.append(f"the trial logs no {name} (/nav/vel_b): {key} is kept from the prior")
            continue
        k, se = regress(u * signals[channel].y, y)
        if not math.isfinite(k):
            notes.append(f"the window has no {'turn' if axis == 1 else 'pitch'}: {key} is kept "
                         "from the prior")
            continue
        values[key], stderr[key] = k, se
    return values, stderr, notes
