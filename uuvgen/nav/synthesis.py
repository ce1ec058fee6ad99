"""Truth AVP and exact IMU increments from a motion model (``nav.motion.Motion``).

Time base: t_k = k dt, k = 0..M. Truth is evaluated at every t_k; IMU sample k integrates
(t_{k-1}, t_k]. Inside each interval the angular rate and specific force are integrated by
n-point Gauss-Lobatto quadrature of the smooth functions of time (n from
``quadrature_nodes``: 3, i.e. Simpson's rule, at 100 Hz for the paper's vehicle; more at
low rates). Lobatto rules include the interval ends, so the truth samples are quadrature
nodes shared by neighbouring intervals. Position comes from the same quadrature of V^n
(Eq. 48-49), V^n being the velocity over ground (through the water plus the mission's
current, ``nav.current``; a constant one adds exactly c t to the integral):

    depth_k = depth_{k-1} + int v_D dt
    lat_k   = lat_{k-1} + int v_N dt / (R_M + h)
    lon_k   = lon_{k-1} + int v_E dt / ((R_N + h) cos lat)

with R_M, R_N and h taken at the interval's mid-point (they change by parts in 1e-9 over an
interval; the lat dependence is resolved by fixed-point iteration). The slowly varying Earth
terms of the IMU (Earth rate, radii, gravity at the nodes) are computed at the samples and
interpolated linearly to the interior nodes. Work is done in blocks of intervals so memory
stays bounded at high rates.

Where it is accurate enough (``GRID_RULE_C (dt w)^4 < TOLERANCE``: 100 Hz and above for the
paper's vehicle) a cheaper rule replaces Lobatto: the fourth-order four-point rule on the truth
samples themselves, h/24 (-f[k-1] + 13 f[k] + 13 f[k+1] - f[k+2]) over (t_k, t_k+1], with the
one-sided forms h/24 (9, 19, -5, 1) and h/24 (1, -5, 19, 9) next to the motion's breakpoints
(segment and primitive boundaries, where derivatives jump), so that no stencil straddles one.
It needs one evaluation per interval instead of two or more.

A current that varies with depth or in time (``nav.current.CurrentField``) is evaluated at
the vehicle's depth, and its rate along the path dc/dt = dP/dd d' + dc/dt|_d joins dV^n/dt
(``kinematics.over_ground``). The depth does not depend on the (horizontal) current, so each
block integrates v_D first: the samples' depths are then known exactly, and between samples
(the Lobatto interior nodes) the depth is the cubic Hermite interpolant of the samples'
depths and depth rates, d_H, with its own derivative d_H' as the depth rate; so the current
along the path is the C1 function c(d_H(t), t) whose increments the specific force
integrates, ending at the samples' values. The current's bandwidth joins the motion's in
the choice of the rule and of the node count.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple, cast

import numpy as np

from uuvgen.nav import earth
from uuvgen.nav.current import CurrentField, CurrentSample
from uuvgen.nav.imu import earth_terms, ideal_imu
from uuvgen.nav.kinematics import BodyKinematics, body_kinematics, over_ground
from uuvgen.nav.motion import Motion, MotionSample

BLOCK = 1 << 15  # intervals per block (a few MB of temporaries per array)
MAX_NODES = 10
TOLERANCE = 1e-9       # quadrature error bound, relative to the signal's fastest mode
GRID_RULE_C = 19.0 / 720.0   # error constant of the one-sided four-point rule (the larger one)
W_CENTRAL = np.array([-1.0, 13.0, 13.0, -1.0]) / 24.0   # over (x1, x2] of x0..x3
W_RIGHT = np.array([9.0, 19.0, -5.0, 1.0]) / 24.0       # over (x0, x1]
W_LEFT = np.array([1.0, -5.0, 19.0, 9.0]) / 24.0        # over (x2, x3]
ON_GRID = 1e-6   # a breakpoint within this many intervals of a sample is on that sample

Progress = Callable[[int, int], None]
"""``progress(done, total)``: intervals synthesized so far, of all."""
Sink = Callable[[int, np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]
"""``sink(first_row, att, vel_n, rate_b, vel_b)``: receives the truth rows block by block
(``vel_b`` = [u, v, w] through the water, from the motion sample)."""
Current = tuple[float, float, float] | CurrentField | None
"""A uniform steady current (NED, m/s), a varying one, or none."""


class Rule(NamedTuple):
    """The four-point stencils of one block (``_rule``): intervals ``c0..c1-1`` take the
    central rule (global indices), the listed intervals ``k`` take their own stencil starting
    at local sample ``first`` (samples ``lo..hi`` are evaluated) with ``weights`` (len(k), 4)."""

    k0: int               # first interval of the block
    c0: int               # central range [c0, c1)
    c1: int
    lo: int               # global index of local sample 0
    k: np.ndarray         # intervals with a special stencil (block ends, around breakpoints)
    first: np.ndarray     # local index of each special stencil's first sample
    weights: np.ndarray   # (len(k), 4) weights of each special stencil (per unit dt)


def quadrature_nodes(dt: float, bandwidth_rad_s: float, tolerance: float = TOLERANCE) -> int:
    """Fewest Gauss-Lobatto nodes whose error bound on a sinusoid of ``bandwidth_rad_s`` is
    below ``tolerance`` relative: c_n (h w)^(2n-2) with
    c_n = n (n-1)^3 ((n-2)!)^4 / ((2n-1) ((2n-2)!)^3)   (Abramowitz & Stegun 25.4.32)."""
    hw = dt * bandwidth_rad_s
    for n in range(3, MAX_NODES + 1):
        c = n * (n - 1) ** 3 * math.factorial(n - 2) ** 4 / (
            (2 * n - 1) * math.factorial(2 * n - 2) ** 3)
        if c * hw ** (2 * n - 2) < tolerance:
            return n
    return MAX_NODES


@lru_cache(maxsize=16)
def lobatto(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Lobatto nodes on [-1, 1] (ends included) and weights, A&S 25.4.32."""
    p = np.polynomial.legendre.Legendre.basis(n - 1)
    x = np.concatenate([[-1.0], np.sort(p.deriv().roots().real), [1.0]])
    w = 2.0 / (n * (n - 1) * p(x) ** 2)
    return x, w


@dataclass
class Synthesis:
    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    depth: np.ndarray
    att: np.ndarray | None      # None when streamed to a sink
    vel_n: np.ndarray | None
    rate_b: np.ndarray | None
    vel_b: np.ndarray | None    # [u, v, w] through the water, m/s
    dtheta: np.ndarray
    dv: np.ndarray
    nodes: int   # Lobatto nodes per interval, or 0 for the four-point rule on the samples


def _allocate(t: np.ndarray, m_intervals: int, nodes: int, sink: Sink | None) -> Synthesis:
    """Output arrays; with a ``sink`` the truth rows are streamed, not kept (positions and the
    increments are kept: the next block and the IMU errors need them)."""
    n = m_intervals + 1
    big = (lambda *shape: None) if sink is not None else (lambda *shape: np.empty(shape))
    return Synthesis(t, np.empty(n), np.empty(n), np.empty(n), big(n, 3), big(n, 3), big(n, 3),
                     big(n, 3), np.empty((m_intervals, 3)), np.empty((m_intervals, 3)), nodes)


def grid_breakpoints(motion: Motion, dt: float, m_intervals: int) -> np.ndarray | None:
    """Grid indices of the motion's breakpoints, or None if the four-point rule cannot be used
    (a breakpoint between samples, or a smooth piece shorter than three intervals)."""
    bp = np.asarray(motion.breakpoints, dtype=float)
    j = np.rint(bp / dt)
    if np.any(np.abs(bp / dt - j) > ON_GRID):
        return None
    j = np.unique(j.astype(np.int64))
    j = j[(j > 0) & (j < m_intervals)]
    edges = np.concatenate([[0], j, [m_intervals]])
    if np.any(np.diff(edges) < 3):
        return None
    return j


def synthesize(motion: Motion, lat0: float, lon0: float, depth0: float, rate_hz: float, duration_s: float,
               gravity_model: str = "constant", gravity_constant: float = earth.G_PAPER,
               nodes: int | None = None, progress: Progress | None = None,
               sink: Sink | None = None, current_n: Current = None,
               max_depth_rate_mps: float = 0.0) -> Synthesis:
    """Evaluate ``motion`` on the grid and integrate exact IMU increments over each interval.
    ``current_n``: the current added to the velocity over ground (``kinematics.over_ground``):
    a uniform steady NED vector (m/s), a ``nav.current.CurrentField``, or None for none.
    ``max_depth_rate_mps`` bounds the vehicle's depth rate (for a depth profile's bandwidth)."""
    dt = 1.0 / rate_hz
    m_intervals = int(np.floor(duration_s * rate_hz + 1e-9))
    if m_intervals < 1:
        raise ValueError("mission shorter than one sample interval")
    if isinstance(current_n, CurrentField) and current_n.steady is not None:
        current_n = current_n.steady
    bandwidth = motion.bandwidth_rad_s
    if isinstance(current_n, CurrentField):
        bandwidth = max(bandwidth, current_n.bandwidth_rad_s(max_depth_rate_mps))
    if nodes is None:
        breaks = grid_breakpoints(motion, dt, m_intervals)
        if breaks is not None and GRID_RULE_C * (dt * bandwidth) ** 4 < TOLERANCE:
            return _synthesize_on_grid(motion, lat0, lon0, depth0, dt, m_intervals, breaks,
                                       gravity_model, gravity_constant, progress, sink, current_n)
        nodes = quadrature_nodes(dt, bandwidth)
    t = np.arange(m_intervals + 1) * dt
    bp = np.asarray(motion.breakpoints, dtype=float) / dt
    on_grid = np.abs(bp - np.rint(bp)) < ON_GRID
    # breakpoints that are samples, and the end (motion beyond it is held, not continued)
    breaks_all = np.append(np.rint(bp[on_grid]).astype(np.int64), m_intervals)
    x, w = lobatto(nodes)
    inner = 0.5 * (1.0 + x[1:-1])   # interior node positions within an interval, in (0, 1)
    weights = 0.5 * w * dt          # quadrature weights, s
    step = nodes - 1                # evaluation points per interval (one end shared)
    out = _allocate(t, m_intervals, nodes, sink)
    out.lat[0], out.lon[0], out.depth[0] = lat0, lon0, depth0
    for k0 in range(0, m_intervals, BLOCK):
        k1 = min(k0 + BLOCK, m_intervals)            # intervals k0..k1-1 end at t[k0+1..k1]
        nb = k1 - k0
        # Evaluation times: t[k0], interior nodes of interval k0, t[k0+1], ..., t[k1].
        grid_t = t[k0:k1 + 1]
        times = np.empty(nb * step + 1)
        times[::step] = grid_t
        for j, fj in enumerate(inner, start=1):
            times[j::step] = grid_t[:-1] + fj * dt
        m = motion.evaluate(times)
        kin = body_kinematics(m)
        here: CurrentSample | tuple[float, float, float] | None
        if isinstance(current_n, CurrentField):
            here = _current_on_nodes(current_n, kin, times, out.depth[k0], weights, step, nb,
                                     inner, dt)
        else:
            here = current_n
        kin = over_ground(kin, here)
        g = slice(k0, k1 + 1)
        _emit(out, g, m, kin, slice(None, None, step), sink)
        v_int = [_quadrature(v, weights, step, nb) for v in kin.vel_n]   # int V^n dt
        _integrate_position(out, k0, k1, v_int)
        # Earth terms at the samples, linear in between.
        terms_grid = earth_terms(out.lat[g], -out.depth[g], gravity_model, gravity_constant)
        terms = []
        for q in terms_grid:
            full = np.empty(nb * step + 1)
            full[::step] = q
            for j, fj in enumerate(inner, start=1):
                full[j::step] = q[:-1] + fj * (q[1:] - q[:-1])
            terms.append(full)
        rate_ib, f_b = ideal_imu(kin, tuple(terms))
        out.dtheta[k0:k1] = _quadrature(rate_ib, weights, step, nb)
        out.dv[k0:k1] = _quadrature(f_b, weights, step, nb)
        if not motion.continuous_rates:  # the last node of an interval ending at a breakpoint
            ends = breaks_all[(breaks_all > k0) & (breaks_all <= k1)]
            if len(ends):
                local = (ends - k0) * step
                dw, df = _left_limit_jumps(motion, t, ends, local, terms, rate_ib, f_b,
                                           _at(here, local))
                out.dtheta[ends - 1] += weights[-1] * dw
                out.dv[ends - 1] += weights[-1] * df
        if progress is not None:
            progress(k1, m_intervals)
    return out


def _synthesize_on_grid(motion: Motion, lat0: float, lon0: float, depth0: float, dt: float,
                        m_intervals: int, breaks: np.ndarray, gravity_model: str,
                        gravity_constant: float, progress: Progress | None,
                        sink: Sink | None = None, current_n: Current = None) -> Synthesis:
    """The four-point rule on the samples (module docstring); same outputs as ``synthesize``."""
    n = m_intervals + 1
    t = np.arange(n) * dt
    out = _allocate(t, m_intervals, 0, sink)
    out.lat[0], out.lon[0], out.depth[0] = lat0, lon0, depth0
    edges = np.concatenate([[0], breaks, [m_intervals]])
    for k0 in range(0, m_intervals, BLOCK):
        k1 = min(k0 + BLOCK, m_intervals)
        lo, hi = max(k0 - 3, 0), min(k1 + 3, m_intervals)    # evaluated samples lo..hi
        m = motion.evaluate(t[lo:hi + 1])
        kin = body_kinematics(m)
        # Position at samples k0+1..hi from the carry at k0 (the extra ones feed Earth terms).
        rule = _rule(k0, hi, lo, hi, edges)
        here: CurrentSample | tuple[float, float, float] | None = None
        if isinstance(current_n, CurrentField):  # the depths first: they set the current
            depth_s = np.concatenate([out.depth[lo:k0 + 1],
                                      out.depth[k0] + np.cumsum(_apply_stencils(kin.vel_n[2], rule, dt))])
            here = current_n.evaluate(t[lo:hi + 1], depth_s, kin.vel_n[2])
        else:
            here = current_n
        kin = over_ground(kin, here)
        a, b = k0 - lo, k1 - lo + 1                           # local slice of samples k0..k1
        g = slice(k0, k1 + 1)
        _emit(out, g, m, kin, slice(a, b), sink)
        v_int = [_apply_stencils(v, rule, dt) for v in kin.vel_n]
        lat, lon, depth = _positions(out.lat[k0], out.lon[k0], out.depth[k0], *v_int)
        out.lat[k0 + 1:k1 + 1] = lat[:k1 - k0]
        out.lon[k0 + 1:k1 + 1] = lon[:k1 - k0]
        out.depth[k0 + 1:k1 + 1] = depth[:k1 - k0]
        lat_s = np.concatenate([out.lat[lo:k0 + 1], lat])
        depth_s = np.concatenate([out.depth[lo:k0 + 1], depth])
        terms = earth_terms(lat_s, -depth_s, gravity_model, gravity_constant)
        rate_ib, f_b = ideal_imu(kin, terms)
        rule = _rule(k0, k1, lo, hi, edges)
        out.dtheta[k0:k1] = _apply_stencils(rate_ib, rule, dt)
        out.dv[k0:k1] = _apply_stencils(f_b, rule, dt)
        if not motion.continuous_rates:  # intervals ending at a breakpoint see its left limit
            ends = edges[1:][(edges[1:] >= lo) & (edges[1:] <= hi)]  # breakpoints and the end
            if len(ends):
                local = ends - lo
                dw, df = _left_limit_jumps(motion, t, ends, local, terms, rate_ib, f_b,
                                           _at(here, local))
                _correct_stencils(out.dtheta[k0:k1], rule, dict(zip(local.tolist(), dw, strict=True)), dt)
                _correct_stencils(out.dv[k0:k1], rule, dict(zip(local.tolist(), df, strict=True)), dt)
        if progress is not None:
            progress(k1, m_intervals)
    return out


def _rule(k0: int, k1: int, lo: int, hi: int, edges: np.ndarray) -> Rule:
    """Stencils for intervals k0..k1-1 with samples lo..hi evaluated: the range where the
    central rule applies, and for the other intervals (block ends, both sides of each
    breakpoint) the local index of the stencil's first sample and its weights."""
    c0, c1 = max(k0, lo + 1), min(k1, hi - 2)       # central fits within lo..hi
    inner = edges[(edges > k0 - 2) & (edges < k1 + 2)]
    special = np.unique(np.concatenate([np.arange(k0, c0), np.arange(max(c1, k0), k1),
                                        inner - 2, inner - 1, inner]))
    k = special[(special >= k0) & (special < k1)]
    piece = np.searchsorted(edges, k, side="right") - 1
    p_lo = np.maximum(edges[piece], lo)
    p_hi = np.minimum(edges[piece + 1], hi)
    central = (k - 1 >= p_lo) & (k + 2 <= p_hi)
    right = ~central & (k + 3 <= p_hi)
    # the rest take the left-sided rule: pieces are >= 3 intervals and lo <= k0 - 3, so its
    # samples k-2..k+1 lie in the piece
    first = np.where(central, k - 1, np.where(right, k, k - 2)) - lo
    weights = np.where(central[:, None], W_CENTRAL, np.where(right[:, None], W_RIGHT, W_LEFT))
    return Rule(k0, c0, c1, lo, k, first, weights)


def _apply_stencils(values: np.ndarray, rule: Rule, dt: float) -> np.ndarray:
    """Per-interval integrals of ``values`` (at samples lo..hi) with the stencils of ``_rule``."""
    k0, c0, c1, lo, k, first, w = rule.k0, rule.c0, rule.c1, rule.lo, rule.k, rule.first, rule.weights
    n = max(c1, k[-1] + 1 if len(k) else c1) - k0
    total = np.empty((n,) + values.shape[1:])
    a, b = c0 - lo, c1 - lo
    if b > a:
        f = values
        total[c0 - k0:c1 - k0] = ((13.0 * (f[a:b] + f[a + 1:b + 1]) - f[a - 1:b - 1] - f[a + 2:b + 2])
                                  * (dt / 24.0))
    if len(k):
        wk = w if values.ndim == 1 else w[:, :, None]
        total[k - k0] = sum(wk[:, j] * values[first + j] for j in range(4)) * dt
    return total


def _left_limit_jumps(motion: Motion, t: np.ndarray, b: np.ndarray, local: np.ndarray,
                      terms, rate_ib: np.ndarray, f_b: np.ndarray,
                      current_n: CurrentSample | tuple[float, float, float] | None = None
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Left minus right limit of omega_ib^b and f^b at breakpoint samples ``b`` (global), held at
    ``local`` in the block's evaluated arrays (only for motions whose rates jump, like the
    PSINS baseline). ``current_n`` there: its rate dP/dd v_D + dc/dt|_d is continuous (v_D
    is), so both limits share it."""
    kin = over_ground(body_kinematics(motion.evaluate(t[b], side="left")), current_n)
    w_left, f_left = ideal_imu(kin, tuple(q[local] for q in terms))
    return w_left - rate_ib[local], f_left - f_b[local]


def _correct_stencils(total: np.ndarray, rule: Rule, jumps: dict, dt: float) -> None:
    """Add w * (left - right limit) for stencil samples at a breakpoint that close an interval
    from the left (the stencils of ``_rule``; the bulk central range never holds one)."""
    if not jumps:
        return
    k0, lo, k, first, w = rule.k0, rule.lo, rule.k, rule.first, rule.weights
    for i in range(len(k)):
        for j in range(4):
            s = int(first[i]) + j
            if s in jumps and s + lo >= k[i] + 1:
                total[k[i] - k0] += w[i, j] * dt * jumps[s]


def _positions(lat0: float, lon0: float, depth0: float, dn, de, dd):
    """Latitude, longitude, depth after each interval from the integrals of v_N, v_E, v_D."""
    depth = depth0 + np.cumsum(dd)
    d_prev = np.concatenate([[depth0], depth[:-1]])
    h_mid = -0.5 * (depth + d_prev)
    # Fixed point on R_M(lat). Over a block (32768 samples: at 100 Hz and 10 m/s, 3.3 km)
    # latitude moves < 6e-4 rad and R_M by < 6e-6 relative: the pass from R_M(lat0) is off by
    # < 4e-9 rad, the next by < 3e-14, the last by < 1e-19 rad, below rounding (tested).
    r_m0, _ = earth.radii(lat0)
    lat = lat0 + np.cumsum(dn / (r_m0 + h_mid))
    for _ in range(2):
        lat_prev = np.concatenate([[lat0], lat[:-1]])
        r_m, _ = earth.radii(0.5 * (lat + lat_prev))
        lat = lat0 + np.cumsum(dn / (r_m + h_mid))
    lat_prev = np.concatenate([[lat0], lat[:-1]])
    lat_mid = 0.5 * (lat + lat_prev)
    _, r_n = earth.radii(lat_mid)
    lon = lon0 + np.cumsum(de / ((r_n + h_mid) * np.cos(lat_mid)))
    return lat, lon, depth


def _at(current: CurrentSample | tuple[float, float, float] | None, idx):
    """A varying current's values at local indices ``idx``; a steady one (or none) as is."""
    return current.take(idx) if isinstance(current, CurrentSample) else current


def _current_on_nodes(field: CurrentField, kin: BodyKinematics, times: np.ndarray, depth0: float,
                      weights: np.ndarray, step: int, nb: int, inner: np.ndarray,
                      dt: float) -> CurrentSample:
    """The varying current at a Lobatto block's evaluation points: the samples' depths from
    the quadrature of v_D (as ``_integrate_position`` makes them), the interior nodes' depth
    and depth rate from the cubic Hermite interpolant of (depth, v_D) at the interval ends
    (module doc)."""
    vd = kin.vel_n[2]
    d_s = depth0 + np.concatenate([[0.0], np.cumsum(_quadrature(vd, weights, step, nb))])
    depth = np.empty(nb * step + 1)
    rate = np.array(vd, dtype=float, copy=True)
    depth[::step] = d_s
    d0, d1 = d_s[:-1], d_s[1:]
    v0, v1 = vd[0:nb * step:step], vd[step::step]
    for j, s in enumerate(inner, start=1):
        h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
        g00, g10, g01, g11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
        depth[j::step] = h00 * d0 + h10 * dt * v0 + h01 * d1 + h11 * dt * v1
        rate[j::step] = (g00 * d0 + g01 * d1) / dt + g10 * v0 + g11 * v1
    return field.evaluate(times, depth, rate)


def _emit(out: Synthesis, g: slice, m: MotionSample, kin: BodyKinematics, sel: slice,
          sink: Sink | None) -> None:
    """Truth samples g (global rows) from the evaluated motion ``m``/``kin`` at ``sel``: into
    the output arrays, or handed to ``sink(first_row, att, vel_n, rate_b, vel_b)``. ``vel_b``
    is [u, v, w] through the water from the motion sample ([u, 0, 0] without sway/heave)."""
    if sink is None:  # in memory: the truth arrays were allocated (``_allocate``)
        att, vel, rate, vel_b = (cast(np.ndarray, a)[g] for a in (out.att, out.vel_n, out.rate_b, out.vel_b))
    else:
        n = g.stop - g.start
        att, vel, rate, vel_b = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    att[:, 0] = m.roll[sel]
    att[:, 1] = m.pitch[sel]
    att[:, 2] = np.mod(m.heading[sel], 2 * np.pi)
    vel_b[:, 0] = m.u[sel]
    vel_b[:, 1] = 0.0 if m.v is None else m.v[sel]
    vel_b[:, 2] = 0.0 if m.w is None else m.w[sel]
    for i in range(3):
        vel[:, i] = kin.vel_n[i][sel]
        rate[:, i] = kin.rate_nb_b[i][sel]
    if sink is not None:
        sink(g.start, att, vel, rate, vel_b)


def _quadrature(values: np.ndarray, weights: np.ndarray, step: int, nb: int) -> np.ndarray:
    """Per-interval sums of ``weights`` times ``values`` at the nodes (interval i uses the
    evaluation points i*step .. i*step + step, the ends shared with its neighbours)."""
    total = weights[0] * values[0:nb * step:step]
    for j in range(1, len(weights)):
        total += weights[j] * values[j:j + nb * step:step]
    return total


def _integrate_position(out: Synthesis, k0: int, k1: int, v_int) -> None:
    """Depth, latitude, longitude at samples k0+1..k1 from the interval integrals of V^n."""
    lat, lon, depth = _positions(out.lat[k0], out.lon[k0], out.depth[k0], *v_int)
    out.depth[k0 + 1:k1 + 1] = depth
    out.lat[k0 + 1:k1 + 1] = lat
    out.lon[k0 + 1:k1 + 1] = lon
