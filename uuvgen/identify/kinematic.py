"""Sway and heave through the water: v = -x_p r, w = k_w u theta (``yaw.pivot``,
``pitch.heave``; beyond the paper, which takes V^b = [u, 0, 0]).

The sway identified is the pivot-point form v = -x_p r (x_p in m: the body point x_p ahead
of the origin does not sideslip in a turn), not the vehicle file's other term
v = k_v u r (``yaw.sway``, kept for files that give it): on REMUS the sideslip angle
v/u goes as r/u, the turn's non-dimensional rate, so v follows r whatever the speed.
Fitted on trial G's first 2000 s and judged on the remaining 8000 s, -x_p r leaves 0.016 m/s
of v unexplained (of 0.075 m/s RMS), k_v u r 0.032 m/s: k_v fitted at the window's speeds
over-predicts the sway at the others.

Two estimators, both linear in the coefficients:

**From the logged v, w** (``/nav/vel_b``, through the water): the least-squares regression
through the origin of v on -r (r the heading rate, the yaw channel's state) and of w on
u theta, over the window:

    k = sum(x y) / sum(x x),   se(k) = sqrt(sum(res^2) / (n - 1) / sum(x x))

(the white-residual standard error; residuals of a logged trial are correlated, so it is a
lower bound).

**From the track and depth** (``vel_n`` over ground and the attitude; no v, w needed): the
velocity over ground is V^n = x u + y v + z w + c, with x, y, z the body axes in the n
frame (from roll, pitch, heading) and c = [c_N, c_E, 0] a steady current. The projection
P = I - x x^T removes the unknown surge u, and P y = y, P z = z, so every sample gives

    P V^n = P[:, :2] c + x_p (-r) y + k_w (u theta) z

three equations (rank 2) in (c_N, c_E, x_p, k_w), solved jointly by least squares, u being
x . (V^n - c) (two passes, from c = 0). The vertical row is the depth rate: it is what
identifies k_w, the cross-track rows x_p. Standard errors by the sandwich, each component's
residual variance inflated by (1 + rho) / (1 - rho) for its lag-1 autocorrelation rho.

**Which one** (``fit_sway_heave``): a term whose v (w) the trial logs takes the logged
regression, unless the track shows a current (its speed above 3 sigma and 1 cm/s): then a
logged body velocity may be over ground (trial K's is) and the track's estimate, which
separates the current, is used; a term the trial does not log takes the track's estimate.
A track estimate is used only when significant (|k| > 3 se), else the prior's is kept.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.identify.signals import Signal
from uuvgen.nav.rotation import dcm_nb
from uuvgen.segment.current import ar1_inflation

#: (key, body axis, regressor channel, times u): v = x_p (-r), w = k_w (u theta)
TERMS = (("x_p", 1, "yaw", False), ("k_w", 2, "pitch", True))
#: a current is significant above this many standard errors and ``MIN_CURRENT_MPS``
CURRENT_SIGMAS = 3.0
MIN_CURRENT_MPS = 0.01
#: a track estimate is used only when it exceeds this many standard errors
SIGNIFICANT_SIGMAS = 3.0
#: a coefficient below this is negligible and keeps the prior's: an angle of attack of 0.1 %
#: of the pitch (k_w), a pivot point 1 mm from the origin (x_p, m)
NEGLIGIBLE = {"x_p": 1e-3, "k_w": 1e-3}
#: the track's normal matrix must be better conditioned than this
MAX_CONDITION = 1e12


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


@dataclass(frozen=True)
class TrackFit:
    """The track's joint estimate: current (m/s, north/east), x_p (m), k_w, and their
    standard errors (same keys, ``se``)."""

    values: dict[str, float]
    se: dict[str, float]
    samples: int

    @property
    def current_speed(self) -> float:
        return math.hypot(self.values["c_N"], self.values["c_E"])

    @property
    def current_significant(self) -> bool:
        s = self.current_speed
        sig = max(self.se["c_N"], self.se["c_E"]) if s < 1e-12 else math.hypot(
            self.values["c_N"] * self.se["c_N"], self.values["c_E"] * self.se["c_E"]) / s
        return s > max(CURRENT_SIGMAS * sig, MIN_CURRENT_MPS)


def fit_track(trajectory, i0: int, i1: int, signals: dict[str, Signal]) -> TrackFit | None:
    """The joint least squares of the module doc over samples ``[i0, i1)``; None when the
    window cannot determine it (too few samples, no turn, one heading)."""
    nav = trajectory.nav
    vel = np.asarray(nav.vel_n, float)[i0:i1]
    att = np.asarray(nav.att, float)[i0:i1]
    r = signals["yaw"].y
    theta = signals["pitch"].y
    ok = np.isfinite(vel).all(axis=1) & np.isfinite(att).all(axis=1) & np.isfinite(r) \
        & np.isfinite(theta)
    if ok.sum() < 10:
        return None
    vel, att, r, theta = vel[ok], att[ok], r[ok], theta[ok]
    c_nb = dcm_nb(att)                       # body -> n: columns x, y, z
    x, y, z = c_nb[:, :, 0], c_nb[:, :, 1], c_nb[:, :, 2]
    p = np.eye(3)[None] - x[:, :, None] * x[:, None, :]
    b = np.einsum("kij,kj->ki", p, vel)
    c = np.zeros(3)
    beta = np.zeros(4)
    for _ in range(2):
        u = np.einsum("ki,ki->k", x, vel - c)
        a = np.concatenate([p[:, :, :2], (-r)[:, None, None] * y[:, :, None],
                            (u * theta)[:, None, None] * z[:, :, None]], axis=2)   # (n, 3, 4)
        ata = np.einsum("kia,kib->ab", a, a)
        if not np.all(np.isfinite(ata)) or np.linalg.cond(ata) > MAX_CONDITION:
            return None
        beta = np.linalg.solve(ata, np.einsum("kia,ki->a", a, b))
        c = np.array([beta[0], beta[1], 0.0])
    res = b - np.einsum("kia,a->ki", a, beta)
    s = np.sqrt([ar1_inflation(res[:, i], rho_max=0.999) for i in range(3)])
    rs = res * s[None, :]
    meat = np.einsum("kia,ki,kj,kjb->ab", a, rs, rs, a)
    inv = np.linalg.inv(ata)
    cov = inv @ meat @ inv
    keys = ("c_N", "c_E", "x_p", "k_w")
    return TrackFit({k: float(v) for k, v in zip(keys, beta, strict=True)},
                    {k: float(math.sqrt(max(cov[i, i], 0.0))) for i, k in enumerate(keys)},
                    int(len(vel)))


def fit_sway_heave(trajectory, i0: int, i1: int, signals: dict[str, Signal],
                   terms: tuple[str, ...] = ("x_p", "k_w"), quiet: tuple[str, ...] = ()
                   ) -> tuple[dict[str, float], dict[str, float], list[str]]:
    """(values, standard errors, notes) of x_p (m) and k_w (1), those of them in ``terms``,
    over samples ``[i0, i1)``: from the logged v, w, or from the track (module doc: which
    one). A coefficient below ``NEGLIGIBLE`` keeps the prior's; the terms in ``quiet`` (on
    by default rather than asked for) get no note when they keep it."""
    nav = trajectory.nav
    vel_b = None if nav.vel_b is None else np.asarray(nav.vel_b, float)[i0:i1]
    u = signals["speed"].y
    values: dict[str, float] = {}
    stderr: dict[str, float] = {}
    notes: list[str] = []
    track = fit_track(trajectory, i0, i1, signals)
    current = track is not None and track.current_significant
    if current:
        assert track is not None
        notes.append(
            f"sway/heave: the track shows a current of ({track.values['c_N']:+.3f}, "
            f"{track.values['c_E']:+.3f}) m/s north/east (se {track.se['c_N']:.3f}, "
            f"{track.se['c_E']:.3f}): x_p, k_w are estimated from the track with it, not "
            "from a logged body velocity (which may be over ground)")
    for key, axis, channel, times_u in TERMS:
        if key not in terms:
            continue
        say = notes.append if key not in quiet else (lambda _note: None)
        name = "sway v" if axis == 1 else "heave w"
        y = None if vel_b is None else vel_b[:, axis]
        logged = y is not None and np.isfinite(y).any() and np.any(y != 0.0)
        if logged and not current:
            assert y is not None
            x = u * signals[channel].y if times_u else -signals[channel].y
            k, se = regress(x, y)
            if math.isfinite(k) and abs(k) >= NEGLIGIBLE[key]:
                values[key], stderr[key] = k, se
                continue
            if math.isfinite(k):
                say(f"the logged {name} gives {key} = {k:.3g}, negligible (< "
                    f"{NEGLIGIBLE[key]:g}): kept from the prior")
                continue
        if track is not None and math.isfinite(track.values[key]):
            k, se = track.values[key], track.se[key]
            why = ("" if logged else f"the trial logs no {name} (/nav/vel_b): ")
            if abs(k) > SIGNIFICANT_SIGMAS * se and abs(k) >= NEGLIGIBLE[key]:
                values[key], stderr[key] = k, se
                notes.append(f"{why}{key} is estimated from the track and depth (vel_n, "
                             "attitude)")
            elif abs(k) < NEGLIGIBLE[key]:
                say(f"{why}the track's {key} = {k:.3g} is negligible (< {NEGLIGIBLE[key]:g}): "
                    "kept from the prior")
            else:
                say(f"{why}the track's {key} = {k:.4g} +- {se:.2g} is not significant "
                    f"(< {SIGNIFICANT_SIGMAS:g} se): kept from the prior")
            continue
        what = "turn" if axis == 1 else "pitch"
        say(f"the window determines no {name} (no logged {name}; the track has no "
            f"{what} or heading change to identify it): {key} is kept from the prior")
    return values, stderr, notes
