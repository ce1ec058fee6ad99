"""A steady ocean current estimated from a trial's track and attitude (manual: guide/segment.md).

The LAAV model moves the vehicle along its body x axis through the water: its velocity
over ground is V^n = x u + c, with x = C_b^n [1, 0, 0] (from heading and pitch), u the
speed through the water and c = [c_N, c_E, 0] the current. The projection
P = I - x x^T removes the unknown through-water part, P V^n = P c, so every sample gives
two independent equations in (c_N, c_E) that need neither u nor to know whether a logged
surge is through the water or over ground; a window with headings in more than one
direction determines both components (on a single straight leg only the cross-track one).
The estimate is the least-squares solution over the window,

    c = (sum A_k^T A_k)^-1 sum A_k^T P_k V_k,     A_k = P_k[:, :2],

with V_k the logged over-ground velocity ``vel_n``. Its standard errors come from the
residuals, their variance inflated by (1 + rho) / (1 - rho) for the lag-1 autocorrelation
rho of each component (an AR(1) effective sample size: the residuals of a 1 Hz trial are
strongly correlated). A current is ``significant`` when its speed exceeds both
``SIGNIFICANT_SIGMAS`` standard errors and ``MIN_CURRENT_MPS``. A trial's logged current
columns (``current_n_mps``, ``current_e_mps``) are never read: they are the check.

Optionally (``drift=True``) the current may change linearly in time over the window,
c(t) = c_ref + g (t - t_ref), t_ref the window's mean time (so c_ref and g are uncorrelated):
four unknowns, A_k = [P_k[:, :2], (t_k - t_ref) P_k[:, :2]], the same sandwich standard
errors. The drift is ``significant`` when |g| exceeds ``SIGNIFICANT_SIGMAS`` of its standard
error and the change it makes over the window, |g| T, exceeds ``MIN_CURRENT_MPS``; only then
does ``segment --plan`` write it into the plan (``current.trend``). The steady estimate is
the fit without drift either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.data import Nav
from uuvgen.errors import InputError

SIGNIFICANT_SIGMAS = 3.0
MIN_CURRENT_MPS = 0.01


@dataclass(frozen=True)
class DriftEstimate:
    """A current changing linearly in time: ``north``/``east`` (m/s) at ``t_ref_s`` and the
    rates ``rate_north``/``rate_east`` (m/s^2), with standard errors, over a window of
    ``span_s`` seconds."""

    north: float
    east: float
    rate_north: float
    rate_east: float
    sigma_north: float
    sigma_east: float
    sigma_rate_north: float
    sigma_rate_east: float
    t_ref_s: float
    span_s: float

    @property
    def rate(self) -> float:
        """|g|, m/s^2."""
        return math.hypot(self.rate_north, self.rate_east)

    @property
    def sigma_rate(self) -> float:
        """Standard error of |g| (delta method; the larger sigma when it is ~0)."""
        g = self.rate
        if g < 1e-18:
            return max(self.sigma_rate_north, self.sigma_rate_east)
        return math.hypot(self.rate_north * self.sigma_rate_north,
                          self.rate_east * self.sigma_rate_east) / g

    @property
    def significant(self) -> bool:
        return self.rate > SIGNIFICANT_SIGMAS * self.sigma_rate and \
            self.rate * self.span_s > MIN_CURRENT_MPS

    def at(self, t_s: float) -> tuple[float, float]:
        """The current (north, east), m/s, at time ``t_s`` (the trial's time axis)."""
        dt = t_s - self.t_ref_s
        return self.north + self.rate_north * dt, self.east + self.rate_east * dt

    def to_json(self) -> dict:
        h = 3600.0
        return {"north_mps": self.north, "east_mps": self.east, "t_ref_s": self.t_ref_s,
                "rate_north_mps_per_h": self.rate_north * h, "rate_east_mps_per_h": self.rate_east * h,
                "sigma_rate_north_mps_per_h": self.sigma_rate_north * h,
                "sigma_rate_east_mps_per_h": self.sigma_rate_east * h,
                "change_over_window_mps": self.rate * self.span_s,
                "significant": self.significant}


@dataclass(frozen=True)
class CurrentEstimate:
    """A steady current (m/s, north/east) with its standard errors, from ``samples``
    samples (``n_eff`` effective)."""

    north: float
    east: float
    sigma_north: float
    sigma_east: float
    samples: int
    n_eff: float
    drift: DriftEstimate | None = None   # the linear-in-time fit, when asked for

    @property
    def speed(self) -> float:
        return math.hypot(self.north, self.east)

    @property
    def towards_deg(self) -> float:
        """The direction it sets towards, deg clockwise from north, [0, 360)."""
        return math.degrees(math.atan2(self.east, self.north)) % 360.0

    @property
    def sigma_speed(self) -> float:
        """Standard error of the speed (delta method; the larger sigma when it is ~0)."""
        s = self.speed
        if s < 1e-12:
            return max(self.sigma_north, self.sigma_east)
        return math.hypot(self.north * self.sigma_north, self.east * self.sigma_east) / s

    @property
    def significant(self) -> bool:
        return self.speed > max(SIGNIFICANT_SIGMAS * self.sigma_speed, MIN_CURRENT_MPS)

    def to_json(self) -> dict:
        return {"north_mps": self.north, "east_mps": self.east,
                "sigma_north_mps": self.sigma_north, "sigma_east_mps": self.sigma_east,
                "speed_mps": self.speed, "towards_deg": self.towards_deg,
                "samples": self.samples, "n_eff": self.n_eff, "significant": self.significant,
                **({} if self.drift is None else {"drift": self.drift.to_json()})}


def ar1_inflation(r: np.ndarray, rho_max: float = 0.99) -> float:
    """(1 + rho) / (1 - rho) for the lag-1 autocorrelation rho of ``r``, clipped to
    [0, ``rho_max``] (>= 1): the variance inflation of an AR(1) effective sample size."""
    r = r - r.mean()
    den = float(r @ r)
    if len(r) < 3 or den == 0.0:
        return 1.0
    rho = min(max(float(r[1:] @ r[:-1]) / den, 0.0), rho_max)
    return (1.0 + rho) / (1.0 - rho)


def heading_axis(att: np.ndarray) -> np.ndarray:
    """x = C_b^n [1, 0, 0] (N, 3) from (roll, pitch, heading)."""
    th, psi = att[:, 1], att[:, 2]
    return np.column_stack([np.cos(th) * np.cos(psi), np.cos(th) * np.sin(psi), -np.sin(th)])


def estimate_current(nav: Nav, i0: int = 0, i1: int | None = None, *,
                     drift: bool = False) -> CurrentEstimate:
    """The steady current over samples ``[i0, i1)`` of ``nav`` (module doc); with ``drift``,
    also its linear change in time (``CurrentEstimate.drift``)."""
    sl = slice(i0, len(nav.t) if i1 is None else i1)
    v = np.asarray(nav.vel_n, float)[sl]
    x = heading_axis(np.asarray(nav.att, float)[sl])
    t = np.asarray(nav.t, float)[sl]
    ok = np.isfinite(v).all(axis=1) & np.isfinite(x).all(axis=1) & np.isfinite(t)
    v, x, t = v[ok], x[ok], t[ok]
    n = len(v)
    if n < 3:
        raise InputError(f"the trial has {n} usable velocity/attitude samples in the window; "
                         "estimating a current needs at least 3")
    # rows of P_k = I - x x^T: (n, 3, 3); A_k its first two columns
    p = np.eye(3)[None] - x[:, :, None] * x[:, None, :]
    a = p[:, :, :2]
    b = np.einsum("kij,kj->ki", p, v)
    c, cov, infl = _fit(a, b, "estimate a current")
    n_eff = n / max(infl[:2])
    trend = None
    if drift:
        t_ref = float(t.mean())
        a4 = np.concatenate([a, a * (t - t_ref)[:, None, None]], axis=2)
        try:
            c4, cov4, _ = _fit(a4, b, "estimate a current's drift")
        except InputError:   # the headings cannot separate a drift: report none
            return CurrentEstimate(float(c[0]), float(c[1]), float(math.sqrt(cov[0, 0])),
                                   float(math.sqrt(cov[1, 1])), n, float(n_eff))
        sd = np.sqrt(np.diag(cov4))
        trend = DriftEstimate(float(c4[0]), float(c4[1]), float(c4[2]), float(c4[3]),
                              float(sd[0]), float(sd[1]), float(sd[2]), float(sd[3]),
                              t_ref, float(t[-1] - t[0]))
    return CurrentEstimate(float(c[0]), float(c[1]), float(math.sqrt(cov[0, 0])),
                           float(math.sqrt(cov[1, 1])), n, float(n_eff), trend)


def _fit(a: np.ndarray, b: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray, list[float]]:
    """Least squares of sum |A_k c - b_k|^2 and its sandwich covariance, the residuals'
    variance inflated for their lag-1 autocorrelation per component (module doc)."""
    ata = np.einsum("kia,kib->ab", a, a)
    atb = np.einsum("kia,ki->a", a, b)
    # the condition of the normal matrix with its columns scaled to unit norm (the drift
    # columns carry seconds)
    scale = 1.0 / np.sqrt(np.maximum(np.diag(ata), 1e-300))
    if np.linalg.cond(ata * scale[:, None] * scale[None, :]) > 1e12:
        raise InputError(f"the trial's heading does not vary enough in the window to {what}")
    c = np.linalg.solve(ata, atb)
    res = b - np.einsum("kia,a->ki", a, c)
    # residual covariance per sample (3x3), inflated for autocorrelation, propagated
    infl = [ar1_inflation(res[:, i]) for i in range(3)]
    s = np.sqrt(np.asarray(infl))
    rs = res * s[None, :]
    meat = np.einsum("kia,ki,kj,kjb->ab", a, rs, rs, a)   # sandwich (heteroscedastic)
    inv = np.linalg.inv(ata)
    return c, inv @ meat @ inv, infl


def speed_through_water(nav, i0: int, i1: int, speed: np.ndarray, used: str
                        ) -> tuple[np.ndarray, str | None, bool]:
    """The speed through the water over samples ``[i0, i1)`` of ``nav``, from the logged
    ``speed`` (``used``: ``"u"`` the body surge, ``"vel_n"`` |vel_n|; ``Nav.speed``), and a
    note (None when the speed is used as it is), and whether the speed was changed.

    The LAAV surge, and the propeller changes segmentation looks for, are through the water.
    |vel_n| is over ground; a logged u may be either (a water track, or over ground as a
    bottom-tracking DVL or trial K logs it). With a significant current estimated from the
    track (never a logged one) the part it adds is removed: ``_vel_n_through_water`` and
    ``_u_through_water``."""
    note: str | None
    if used == "vel_n":
        out, note = _vel_n_through_water(nav, i0, i1, speed)
    elif nav.vel_n is None:
        return speed, None, False
    else:
        out, note = _u_through_water(nav, i0, i1, speed)
    return out, note, out is not speed


def _vel_n_through_water(nav, i0: int, i1: int, speed_over_ground: np.ndarray
                         ) -> tuple[np.ndarray, str]:
    """The surge through the water of a trial that logs no body speed u, and a note: the
    speed over ground |vel_n| less the trial's estimated current (``uuvgen.segment.current``,
    its drift too when significant), u = x . (vel_n - c) with x the body axis (exact for
    V^b = [u, v, w]: x is orthogonal to the sway and heave axes). Without a significant
    current (or one the track cannot tell), |vel_n| as it is. A logged current is never read."""
    base = "speed: the trial logs no body speed u; |vel_n| used"
    found = _current_series(nav, i0, i1)
    if isinstance(found, str):
        return speed_over_ground, f"{base} ({found})"
    c, what = found
    att = np.asarray(nav.att, float)[i0:i1]
    u = np.sum(heading_axis(att) * (np.asarray(nav.vel_n, float)[i0:i1] - c), axis=1)
    return u, (f"speed: the trial logs no body speed u; vel_n less the estimated current "
               f"{what} along the body axis used (north, east)")


def _u_through_water(nav, i0: int, i1: int, u_logged: np.ndarray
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
