"""The ocean current over ground, c(d, t) (NED, m/s; manual: model/index.md, guide/inputs.md).

The LAAV channels describe the motion through the water; the velocity over ground is
V^n = C_b^n V^b + c(d(t), t), with d(t) the vehicle's depth. The current is horizontal
(c_D = 0) and the sum of up to four parts:

    c(d, t) = c0 + P(d) + g t + x(t)

* ``c0``: a uniform steady vector (the mission's ``speed``/``towards`` or ``north``/``east``);
* ``P(d)``: a depth profile, a table of rows (d_i, c_i) with d_i strictly increasing. Between
  two rows each component is blended, P = (1 - s) c_i + s c_{i+1}, by the smooth transition
  s(x) = 1 / (1 + exp(1/x - 1/(1 - x))), x = (d - d_i) / (d_{i+1} - d_i), whose derivatives
  of every order vanish at both rows; above the first row and below the last the current is
  that row's. So P is infinitely differentiable everywhere (no kink of any order for the
  quadrature to straddle: a C2 smootherstep x^3 (10 - 15 x + 6 x^2) left 1e-9 relative
  errors in the increments of the intervals that cross a row, this blend none above
  rounding), never overshoots the table, and its shear dP/dd peaks at
  2 (c_{i+1} - c_i) / (d_{i+1} - d_i) mid-layer;
* ``g t``: a linear trend in time (m/s^2, from the mission start, t = 0), what
  ``segment --plan`` writes for a significant drift;
* ``x(t)``: a first-order Gauss-Markov process per horizontal component,
  dx = -x / tau dt + sigma sqrt(2 / tau) dW (stationary: x(0) ~ N(0, sigma^2)). It is realised
  exactly on knots t_j = j h, h = tau / ``KNOTS_PER_TAU``,
  x_{j+1} = a x_j + sigma sqrt(1 - a^2) n_j, a = exp(-h / tau), and a quintic interpolating
  spline (C4) passes through the knots (the process's content above ~pi / h rad/s is cut; at
  h = tau / 8 that keeps the part of its variance below the knot rate). Quintic, not cubic:
  a cubic's third derivative jumps at every knot, and the four-point rule straddling one
  erred by 6e-10 relative in the increments; a quintic's fifth does, far below rounding.
  The normals come from
  the stream ``SeedSequence(seed, spawn_key=(CURRENT_STREAM,))``, disjoint from the IMU's
  streams (``nav.errors``), so a current does not change the IMU noise of the same seed.

Along the vehicle's path the current changes at

    dc/dt = dP/dd * d'(t) + g + x'(t)

(d' = v_D, the depth rate), which joins dV^n/dt and so the specific force (``kinematics.
over_ground``): a uniform steady current adds none. ``CurrentField.bandwidth_rad_s`` bounds how
fast c(d(t), t) varies, for the quadrature's node choice (``nav.synthesis``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

#: knots of the Gauss-Markov realisation per correlation time
KNOTS_PER_TAU = 8
#: spawn key of the current's random stream (ASCII "curr"; the IMU's are (sensor, term))
CURRENT_STREAM = 0x63757272
#: the most knots a Gauss-Markov realisation may hold (a mission of 1.25e8 correlation times)
MAX_KNOTS = 10_000_000


class CurrentSample(NamedTuple):
    """The current (north, east; m/s) and its rate of change along the path (m/s^2) at
    query times, each an array."""

    north: np.ndarray
    east: np.ndarray
    dnorth: np.ndarray
    deast: np.ndarray

    def take(self, idx) -> CurrentSample:
        """The rows ``idx`` of every component."""
        return CurrentSample(*(np.asarray(a)[idx] for a in self))


#: within this of a row the transition is exactly 0 or 1 (s < exp(-998) there: below the
#: smallest double)
_EDGE = 1e-3


def blend(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """s(x) = 1 / (1 + exp(1/x - 1/(1 - x))) and s'(x) = s (1 - s) (1/x^2 + 1/(1 - x)^2) on x
    clipped to [0, 1]: 0 and 1 at and beyond the ends, with every derivative 0 there
    (C-infinity); s(1/2) = 1/2, s'(1/2) = 2."""
    from scipy.special import expit

    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    inside = (x > _EDGE) & (x < 1.0 - _EDGE)
    xi = np.where(inside, x, 0.5)
    s = expit(-(1.0 / xi - 1.0 / (1.0 - xi)))
    ds = s * (1.0 - s) * (1.0 / xi**2 + 1.0 / (1.0 - xi) ** 2)
    return np.where(inside, s, (x >= 0.5).astype(float)), np.where(inside, ds, 0.0)


@dataclass(frozen=True)
class DepthProfile:
    """A current that varies with depth: rows ``depth_m`` (strictly increasing, m, positive
    down) with components ``north_mps``, ``east_mps``; blended by ``blend`` in between, the
    end rows' values beyond (module doc)."""

    depth_m: np.ndarray
    north_mps: np.ndarray
    east_mps: np.ndarray

    def __post_init__(self):
        d = np.asarray(self.depth_m, float)
        if d.ndim != 1 or len(d) < 2:
            raise ValueError("a depth profile needs at least two rows")
        if not np.all(np.isfinite(d)) or not np.all(np.diff(d) > 0):
            raise ValueError("the depth profile's depths must be finite and strictly increasing")
        for name in ("north_mps", "east_mps"):
            a = np.asarray(getattr(self, name), float)
            if a.shape != d.shape or not np.all(np.isfinite(a)):
                raise ValueError(f"the depth profile's {name} must be {len(d)} finite values")

    def evaluate(self, depth_m: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(north, east) in m/s and their depth gradients (1/s) at depths ``depth_m``."""
        d = np.asarray(self.depth_m, float)
        q = np.asarray(depth_m, float)
        i = np.clip(np.searchsorted(d, q, side="right") - 1, 0, len(d) - 2)
        h = d[i + 1] - d[i]
        s, ds = blend((q - d[i]) / h)
        out = []
        for comp in (np.asarray(self.north_mps, float), np.asarray(self.east_mps, float)):
            # (1 - s) c_i + s c_i+1: exactly the rows' values at the rows and beyond
            out.append(((1.0 - s) * comp[i] + s * comp[i + 1], (comp[i + 1] - comp[i]) * ds / h))
        return out[0][0], out[1][0], out[0][1], out[1][1]

    @property
    def max_shear_per_s(self) -> float:
        """The largest |dP/dd| of either component, 1/s (twice a layer's mean shear)."""
        d = np.asarray(self.depth_m, float)
        jumps = np.maximum(np.abs(np.diff(self.north_mps)), np.abs(np.diff(self.east_mps)))
        return float(2.0 * np.max(jumps / np.diff(d)))

    @property
    def min_layer_m(self) -> float:
        return float(np.min(np.diff(np.asarray(self.depth_m, float))))


class GaussMarkov:
    """A first-order Gauss-Markov current (north and east independent, each of standard
    deviation ``sigma_mps`` and correlation time ``correlation_time_s``) realised exactly
    on knots covering [0, ``duration_s``] and interpolated by a quintic spline ``spline``
    (module doc). Same arguments, same realisation."""

    def __init__(self, sigma_mps: float, correlation_time_s: float, seed: int, duration_s: float):
        from scipy.interpolate import make_interp_spline

        if not (math.isfinite(sigma_mps) and sigma_mps >= 0):
            raise ValueError(f"sigma must be a finite speed >= 0 m/s (got {sigma_mps:g})")
        if not (math.isfinite(correlation_time_s) and correlation_time_s > 0):
            raise ValueError(f"correlation_time must be a finite duration > 0 s "
                             f"(got {correlation_time_s:g})")
        if not (math.isfinite(duration_s) and duration_s >= 0):
            raise ValueError(f"duration must be finite and >= 0 s (got {duration_s:g})")
        self.sigma_mps = float(sigma_mps)
        self.correlation_time_s = float(correlation_time_s)
        self.seed = int(seed)
        self.spacing_s = self.correlation_time_s / KNOTS_PER_TAU
        # three knots beyond each end, so the spline's end conditions act outside the run
        n = int(math.ceil(duration_s / self.spacing_s)) + 7
        if n > MAX_KNOTS:
            raise ValueError(f"a {duration_s:g} s run with a {correlation_time_s:g} s correlation "
                             f"time needs {n:g} knots (at most {MAX_KNOTS:g}); lengthen the "
                             "correlation time")
        self.knots_t_s = (np.arange(n) - 3) * self.spacing_s
        rng = np.random.Generator(np.random.PCG64(
            np.random.SeedSequence(self.seed, spawn_key=(CURRENT_STREAM,))))
        z = rng.standard_normal((n, 2))
        a = math.exp(-self.spacing_s / self.correlation_time_s)
        b = self.sigma_mps * math.sqrt(1.0 - a * a)
        x = np.empty((n, 2))
        x[0] = self.sigma_mps * z[0]
        for j in range(1, n):   # the exact discretisation, knot to knot
            x[j] = a * x[j - 1] + b * z[j]
        self.knots_mps = x
        self.spline = make_interp_spline(self.knots_t_s, x, k=5)
        self._rate = self.spline.derivative()

    @property
    def bandwidth_rad_s(self) -> float:
        """pi / knot spacing: the fastest variation the interpolant holds."""
        return math.pi / self.spacing_s

    def evaluate(self, t_s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(north, east) in m/s and their time derivatives (m/s^2) at times ``t_s``."""
        t = np.asarray(t_s, float)
        x, dx = self.spline(t), self._rate(t)
        return x[..., 0], x[..., 1], dx[..., 0], dx[..., 1]


@dataclass(frozen=True)
class CurrentField:
    """c(d, t) = uniform + profile(d) + trend t + variation(t) (module doc). ``uniform_mps`` and
    ``trend_mps2`` are (north, east); ``profile`` and ``variation`` may be None."""

    uniform_mps: tuple[float, float] = (0.0, 0.0)
    profile: DepthProfile | None = None
    trend_mps2: tuple[float, float] = (0.0, 0.0)
    variation: GaussMarkov | None = None

    @property
    def steady(self) -> tuple[float, float, float] | None:
        """The NED vector (m/s) when the current is uniform and steady, else None."""
        if self.profile is not None or self.variation is not None or any(self.trend_mps2):
            return None
        return (float(self.uniform_mps[0]), float(self.uniform_mps[1]), 0.0)

    def bandwidth_rad_s(self, max_depth_rate_mps: float) -> float:
        """How fast c(d(t), t) can vary, rad/s, for a vehicle whose depth changes at most at
        ``max_depth_rate_mps``: pi |d'| / (thinnest layer) for the profile, pi / h for the
        Gauss-Markov spline (the trend is linear: 0)."""
        w = 0.0
        if self.profile is not None:
            w = max(w, math.pi * abs(max_depth_rate_mps) / self.profile.min_layer_m)
        if self.variation is not None:
            w = max(w, self.variation.bandwidth_rad_s)
        return w

    def values(self, t_s: np.ndarray, depth_m: np.ndarray) -> np.ndarray:
        """The current (n, 3) NED m/s at times ``t_s`` (s from the mission start) and depths
        ``depth_m``; the same numbers ``evaluate`` gives."""
        s = self.evaluate(t_s, depth_m, np.zeros_like(np.asarray(depth_m, float)))
        return np.column_stack([s.north, s.east, np.zeros_like(s.north)])

    def evaluate(self, t_s: np.ndarray, depth_m: np.ndarray, depth_rate_mps: np.ndarray) -> CurrentSample:
        """The current and its rate along the path, dc/dt = dP/dd d' + g + x'(t), at times
        ``t_s`` (s from the mission start), depths ``depth_m`` (m) and depth rates
        ``depth_rate_mps`` (m/s)."""
        t = np.asarray(t_s, float)
        shape = np.broadcast(t, np.asarray(depth_m)).shape
        n = np.full(shape, float(self.uniform_mps[0]))
        e = np.full(shape, float(self.uniform_mps[1]))
        dn = np.zeros(shape)
        de = np.zeros(shape)
        if self.profile is not None:
            pn, pe, gn, ge = self.profile.evaluate(depth_m)
            rate = np.asarray(depth_rate_mps, float)
            n, e, dn, de = n + pn, e + pe, dn + gn * rate, de + ge * rate
        if any(self.trend_mps2):
            gn_, ge_ = self.trend_mps2
            n, e, dn, de = n + gn_ * t, e + ge_ * t, dn + gn_, de + ge_
        if self.variation is not None:
            xn, xe, dxn, dxe = self.variation.evaluate(t)
            n, e, dn, de = n + xn, e + xe, dn + dxn, de + dxe
        return CurrentSample(n, e, dn, de)


def from_mission(mission) -> CurrentField | None:
    """The mission's ``current`` as a :class:`CurrentField` (None when it gives none). The
    Gauss-Markov part is realised over the mission's duration with the ``variation.seed``
    (default: the mission's seed)."""
    cur = mission.current
    if cur is None:
        return None
    profile = None
    if cur.profile is not None:
        rows = [layer.n_e for layer in cur.profile]
        profile = DepthProfile(np.array([layer.depth for layer in cur.profile]),
                               np.array([r[0] for r in rows]), np.array([r[1] for r in rows]))
    variation = None
    if cur.variation is not None:
        v = cur.variation
        variation = GaussMarkov(v.sigma, v.correlation_time,
                                mission.seed if v.seed is None else v.seed, mission.duration)
    trend = (0.0, 0.0) if cur.trend is None else (cur.trend.north, cur.trend.east)
    uniform = (0.0, 0.0) if cur.profile is not None else cur.n_e
    return CurrentField(uniform, profile, trend, variation)
