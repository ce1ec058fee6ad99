"""Plan targets that a given vehicle's own response turns into the trial (lag compensation).

A plan inferred from a trial (``uuvgen.segment.infer_plan``) holds per segment a yaw-rate
and a pitch target measured from the trial: the segment's mean (its exact heading change,
its mean pitch) or its settled value. Driven through a vehicle's second-order channels,
either is re-created only up to the channel's lag, and the depth only as well as the
LAAV kinematics (depth rate -u sin theta, or with the vehicle's heave term
-u (sin theta - k_w theta cos theta)) match the vehicle's.
``retarget_plan`` instead chooses the targets so that the vehicle's response reproduces
the trial, in least squares:

* speed: the speed |V^n| (through the water, x . (V^n - c), when the plan has a
  current c) and the distance run (its integral), weighted by
  ``weights["speed"]`` and ``weights["distance"]`` (Table 4's 0.2 m/s and 250 m): without
  the distance term a small bias of the settings (0.009 m/s on trial G) becomes tens of
  metres of along-track error over hours;
* yaw: the heading and the heading rate, weighted by ``weights["heading"]`` and
  ``weights["yaw_rate"]`` (defaults: Table 4's 5 deg and the rates' 0.1 deg/s);
* pitch: the pitch and the depth, weighted by ``weights["pitch"]`` (1 deg) and
  ``weights["depth"]`` (3 m).

Every channel is linear in its targets (``uuvgen.model.channel``): the response to a
unit target held on segment k is the difference of two step responses, its integral the
difference of their integrals (closed form). Heading is psi0 plus the integral of the
yaw rate; depth is d0 minus the integral of u sin(theta), with u the surge channel's
response to the plan's speed settings; sin is linearised about the previous solution
(two Gauss-Newton passes). A small ridge keeps a segment with no information at its
measured target. The result is a :class:`uuvgen.segment.plan.Plan` (a validated
``Mission``) with the same segments and new ``speed`` (on every row), ``yaw_rate`` and
``pitch`` values, written at the ``RETARGETED`` precision; rows that give
``rudder``/``stern`` commands keep them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvgen.data import Trajectory, euler_rates
from uuvgen.errors import InputError
from uuvgen.model.channel import Dynamics, PiecewiseChannel, State, free_response
from uuvgen.segment.current import heading_axis
from uuvgen.segment.plan import Plan, PlanPrecision, plan_document, validated_plan
from uuvgen.units import RAD2DEG

if TYPE_CHECKING:
    from uuvgen.config.vehicle import Vehicle

DEFAULT_WEIGHTS = {"heading": math.radians(5.0), "yaw_rate": math.radians(0.1),
                   "pitch": math.radians(1.0), "depth": 3.0, "speed": 0.2, "distance": 250.0}
_DEG = RAD2DEG
#: The precision a retargeted plan is written with (finer than a measured one: the
#: targets are fitted, and a yaw-rate rounding of 1e-4 deg/s is 0.4 deg an hour).
RETARGETED = PlanPrecision(speed=5, yaw_rate=6, pitch=5, trim=False)


def _step(dyn: Dynamics, tau: np.ndarray, zero: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Unit step response from rest and its integral at ``tau`` (0 for tau < 0). With
    Eq. 19's zero (``zero`` = T3) the response is x + T3 x' and its integral int x + T3 x."""
    out_y = np.zeros_like(tau)
    out_i = np.zeros_like(tau)
    m = tau > 0
    if m.any():
        order = np.argsort(tau[m])
        tt = tau[m][order]
        y, dy, integ = free_response(dyn, 1.0, State(0.0, 0.0), tt)
        if zero != 0.0:
            y, integ = y + zero * dy, integ + zero * y
        yy = np.empty_like(y)
        ii = np.empty_like(integ)
        yy[order] = y
        ii[order] = integ
        out_y[m] = yy
        out_i[m] = ii
    return out_y, out_i


def _basis(dyn: Dynamics, t: np.ndarray, starts: np.ndarray, end: float, zero: float = 0.0):
    """(N, K) responses to a unit target on each segment, and their integrals from
    starts[0] (``zero``: T3 of Eq. 19, the yaw channel's)."""
    k = len(starts)
    ends = np.r_[starts[1:], end]
    val = np.empty((len(t), k))
    integ = np.empty((len(t), k))
    for j in range(k):
        y0, i0 = _step(dyn, t - starts[j], zero)
        y1, i1 = _step(dyn, t - ends[j], zero) if j + 1 < k else (np.zeros_like(t),
                                                                  np.zeros_like(t))
        val[:, j] = y0 - y1
        integ[:, j] = i0 - i1
    return val, integ


def _solve(blocks: list[tuple[np.ndarray, np.ndarray, float]], prior: np.ndarray,
           ridge: float, scale: float, lower: np.ndarray | None = None) -> np.ndarray:
    """Least squares of stacked (A, b, weight) blocks plus a ridge toward ``prior``: a
    target ``scale`` away from its prior costs as much as ``ridge`` times the samples at
    one weight each. With ``lower``, the targets are bounded below (bounded least squares,
    ``scipy.optimize.lsq_linear``, when the free solution crosses a bound)."""
    rows_a = [a / w for a, b, w in blocks]
    rows_b = [b / w for a, b, w in blocks]
    n = sum(len(b) for b in rows_b)
    lam = math.sqrt(ridge * n) / scale
    rows_a.append(np.eye(len(prior)) * lam)
    rows_b.append(prior * lam)
    a_all, b_all = np.vstack(rows_a), np.concatenate(rows_b)
    sol, *_ = np.linalg.lstsq(a_all, b_all, rcond=None)
    if lower is not None and np.any(sol < lower):
        from scipy.optimize import lsq_linear

        sol = lsq_linear(a_all, b_all, bounds=(lower, np.inf), method="bvls").x
        sol = np.maximum(sol, lower)
    return sol


@dataclass
class _Samples:
    """The trial over the plan's span, decimated: times, unwrapped heading, heading rate,
    pitch, depth and speed |V^n|."""

    t: np.ndarray
    psi: np.ndarray
    rate: np.ndarray
    theta: np.ndarray
    depth: np.ndarray
    speed: np.ndarray


@dataclass
class _Span:
    """The plan's segment starts, its end, and its initial state."""

    starts: np.ndarray
    end: float
    start: Any          # the Mission's Start


def retarget_plan(plan: Plan, trajectory: Trajectory, vehicle: Vehicle, *,
                  weights: dict[str, float] | None = None, ridge: float = 1e-4,
                  max_rate_hz: float = 1.0) -> Plan:
    """``plan`` (as ``infer_plan`` makes it) with its speed settings, yaw-rate and pitch
    targets re-estimated so that ``vehicle`` (a ``Vehicle``) reproduces ``trajectory``
    (the trial the plan came from) over the plan's span.

    ``weights`` override ``DEFAULT_WEIGHTS`` (SI: rad, rad/s, m); ``ridge`` is the weight
    of the measured targets, relative to one sample; the trial is decimated to at most
    ``max_rate_hz`` for the fit.
    """
    w = dict(DEFAULT_WEIGHTS)
    w.update(weights or {})
    segs = plan.mission.segments
    start = plan.mission.start
    dur = np.array([seg.duration for seg in segs])
    span = _Span(start.time + np.r_[0.0, np.cumsum(dur)[:-1]], float(start.time + dur.sum()),
                 start)
    speeds_l, cur = [], start.speed
    for seg in segs:
        if seg.speed is not None:
            cur = seg.speed
        speeds_l.append(cur)
    speeds = np.asarray(speeds_l)
    obs = _samples(trajectory, span, max_rate_hz, plan.mission.current,
                   along_body=vehicle.has_sway_heave)
    doc = plan_document(plan)
    rows = doc["segments"]
    p = RETARGETED
    surge = Dynamics(vehicle.surge.zeta, vehicle.surge.omega_n)
    if np.all(np.isfinite(obs.speed)):
        speeds = _fit_speeds(surge, obs, span, speeds, w, ridge)
        for r, v in zip(rows, speeds, strict=True):
            r["speed"] = f"{v:.{p.speed}f} m/s"
    if all(seg.yaw_rate is not None for seg in segs):
        yaw = Dynamics(vehicle.yaw.zeta, vehicle.yaw.omega_n)
        prior = np.array([seg.yaw_rate for seg in segs])
        fitted = _fit_yaw_rates(yaw, obs, span, prior, w, ridge, vehicle.yaw.zero)
        for r, v in zip(rows, fitted, strict=True):
            r["yaw_rate"] = f"{v * _DEG:.{p.yaw_rate}f} deg/s"
    if all(seg.pitch is not None for seg in segs):
        pitch = Dynamics(vehicle.pitch.zeta, vehicle.pitch.omega_n)
        u_model = PiecewiseChannel(span.starts, speeds, [surge] * len(span.starts),
                                   State(start.speed, 0.0)).evaluate(obs.t)[0]
        prior = np.array([seg.pitch for seg in segs])
        sway = _sway_depth_rate(doc, vehicle, obs.t - span.starts[0]) \
            if vehicle.yaw.sway != 0.0 or vehicle.yaw.pivot != 0.0 else None
        sol = _fit_pitches(pitch, obs, span, u_model, prior, w, ridge, vehicle.pitch.heave,
                           sway)
        for r, v in zip(rows, sol, strict=True):
            r["pitch"] = f"{v * _DEG:.{p.pitch}f} deg"
    return replace(validated_plan(doc, RETARGETED, "retargeted plan"), current=plan.current)


def _samples(trajectory: Trajectory, span: _Span, max_rate_hz: float,
             current: Any = None, along_body: bool = False) -> _Samples:
    """The trial's samples inside the plan's span, decimated to ``max_rate_hz``. With the
    plan's ``current`` the speed is through the water, x . (V^n - c) (x the body axis);
    for a vehicle with sway or heave (``along_body``) it is x . V^n without a current: the
    surge u, not |V^n| = sqrt(u^2 + v^2 + w^2), which would make the vehicle's own
    sideslip count twice."""
    nav = trajectory.nav
    t_all = np.asarray(nav.t, float)
    sel = (t_all >= span.starts[0] - 1e-9) & (t_all <= span.end + 1e-9)
    idx = np.flatnonzero(sel)
    if len(idx) < 3:
        raise InputError(f"the trial has {len(idx)} samples inside the plan's span "
                         f"{span.starts[0]:g}..{span.end:g} s; retargeting needs at least 3")
    dt = float(np.median(np.diff(t_all[idx])))
    stride = max(1, int(round((1.0 / max_rate_hz) / dt))) if max_rate_hz else 1
    idx = idx[::stride]
    t = t_all[idx]
    att = np.asarray(nav.att, float)[idx]
    psi = np.unwrap(att[:, 2])
    if nav.rate_b is not None and np.all(np.isfinite(nav.rate_b[idx])):
        rate = euler_rates(att, np.asarray(nav.rate_b, float)[idx])[2]
    else:
        rate = np.gradient(psi, t)
    vel = np.asarray(nav.vel_n, float)[idx]
    if current is None and not along_body:
        speed = np.linalg.norm(vel, axis=1)
    else:
        if current is None:
            c = np.zeros((len(t), 3))
        else:
            north, east = current.n_e   # at the plan's start; a trend adds g (t - start)
            gn, ge = (0.0, 0.0) if current.trend is None else (current.trend.north,
                                                             current.trend.east)
            c = np.column_stack([north + gn * (t - span.starts[0]),
                                 east + ge * (t - span.starts[0]), np.zeros_like(t)])
        speed = np.sum(heading_axis(att) * (vel - c), axis=1)
    return _Samples(t=t, psi=psi, rate=rate, theta=att[:, 1],
                    depth=np.asarray(nav.depth, float)[idx], speed=speed)


#: a retargeted speed setting is at least this share of the slowest speed flown in its
#: segment (and never below ``MIN_SETTING_MPS``)
SETTING_FLOOR_SHARE = 0.5
MIN_SETTING_MPS = 0.01


def _setting_floor(obs: _Samples, span: _Span) -> np.ndarray:
    """Per plan segment, the least speed setting the fit may give: ``SETTING_FLOOR_SHARE``
    of the slowest speed through the water flown over the segment (m/s).

    Without it the least squares can drive the setting of a short segment inside a hard
    deceleration to zero or below (the lag cannot follow the trial otherwise), and a
    setting of 0 with a yaw-rate target is a plan no vehicle can fly (its yaw gain is 0):
    seen on trial A in a 0.5 m/s current. A setting this far under the speed flown is
    already the fit's way of saying "slow down now"; the bound keeps it physical."""
    ends = np.r_[span.starts[1:], span.end]
    floor = np.empty(len(span.starts))
    last = len(ends) - 1
    for k, (a, b) in enumerate(zip(span.starts, ends, strict=True)):
        sel = (obs.t >= a - 1e-9) & ((obs.t < b - 1e-9) | (k == last))
        flown = obs.speed[sel] if sel.any() else np.interp([0.5 * (a + b)], obs.t, obs.speed)
        floor[k] = max(SETTING_FLOOR_SHARE * float(np.min(flown)), MIN_SETTING_MPS)
    return floor


def _fit_speeds(surge: Dynamics, obs: _Samples, span: _Span, prior: np.ndarray,
                w: dict[str, float], ridge: float) -> np.ndarray:
    """Speed settings (m/s, > 0, at least ``_setting_floor``): the surge channel is linear
    in them too (from its initial state); fitted to the speed and the distance run."""
    t, starts = obs.t, span.starts
    free_u, _, free_ui = PiecewiseChannel(starts, np.zeros(len(starts)), [surge] * len(starts),
                                          State(span.start.speed, 0.0)).evaluate(t)
    val, integ = _basis(surge, t, starts, span.end)
    dist_obs = np.r_[0.0, np.cumsum(0.5 * (obs.speed[1:] + obs.speed[:-1]) * np.diff(t))]
    # the basis integrals run from starts[0]; distance is counted from the first sample
    integ = integ - integ[0]
    free_ui = free_ui - free_ui[0]
    speeds = _solve([(val, obs.speed - free_u, w["speed"]),
                     (integ, dist_obs - free_ui, w["distance"])], prior, ridge, w["speed"],
                    lower=_setting_floor(obs, span))
    return speeds


def _fit_yaw_rates(yaw: Dynamics, obs: _Samples, span: _Span, prior: np.ndarray,
                   w: dict[str, float], ridge: float, zero: float = 0.0) -> np.ndarray:
    """Yaw-rate targets (rad/s) fitted to the heading and the heading rate (``zero``: the
    vehicle's Eq. 19 zero T3, s)."""
    val, integ = _basis(yaw, obs.t, span.starts, span.end, zero)
    psi = obs.psi
    # the plan's heading is the trial's at t0; match the unwrapped branch
    psi0 = psi[0] + ((span.start.heading - psi[0] + math.pi) % (2 * math.pi) - math.pi)
    return _solve([(integ, psi - psi0, w["heading"]), (val, obs.rate, w["yaw_rate"])],
                  prior, ridge, w["yaw_rate"])


def _sway_depth_rate(doc: dict[str, Any], vehicle: Vehicle, tau: np.ndarray) -> np.ndarray:
    """The sway's part of the depth rate, v sin(phi) cos(theta) (without the cos), of
    ``vehicle`` flying the plan ``doc`` (its speed settings and yaw-rate targets already
    retargeted) at ``tau`` (s from the plan's start): a turning vehicle that sideslips
    (v = k_v u r - x_p r) and rolls (phi) climbs or sinks by it, millimetres per second that add
    up to metres over hours if the pitch targets do not compensate."""
    from uuvgen.model.laav import LaavMotion, command_table
    from uuvgen.nav.earth import G_PAPER

    mission = validated_plan(doc, RETARGETED, "retargeted plan").mission
    table = command_table(mission, vehicle, G_PAPER, source="retargeted plan")
    s = LaavMotion(table, vehicle, mission.start).evaluate(np.clip(tau, 0.0, None))
    return np.zeros_like(tau) if s.v is None else s.v * np.sin(s.roll)


def _fit_pitches(pitch: Dynamics, obs: _Samples, span: _Span, u_model: np.ndarray,
                 prior: np.ndarray, w: dict[str, float], ridge: float,
                 heave: float = 0.0, sway: np.ndarray | None = None) -> np.ndarray:
    """Pitch targets (rad) fitted to the pitch and the depth, the depth rate
    -u sin(theta) linearised about the previous solution (two Gauss-Newton passes). A
    vehicle with heave w = k_w u theta (``heave`` = k_w) has the depth rate
    -u (sin(theta) - k_w theta cos(theta)) (roll neglected: cos(roll) ~ 1); one with sway
    adds v sin(phi) cos(theta), given per sample as ``sway`` (``_sway_depth_rate``)."""
    t, starts = obs.t, span.starts
    free = PiecewiseChannel(starts, np.zeros(len(starts)), [pitch] * len(starts),
                            State(span.start.pitch, 0.0)).evaluate(t)
    val, integ = _basis(pitch, t, starts, span.end)
    d0 = span.start.depth
    th_c = np.zeros(len(t))
    sol = prior
    for _ in range(2):
        # depth rate -u g(theta) ~ -u (g(th_c) + g'(th_c) (theta - th_c)), g = sin
        # (no heave) or sin(theta) - k_w theta cos(theta)
        if heave == 0.0:
            g, dg = np.sin(th_c), np.cos(th_c)
        else:
            g = np.sin(th_c) - heave * th_c * np.cos(th_c)
            dg = np.cos(th_c) - heave * (np.cos(th_c) - th_c * np.sin(th_c))
        cw = u_model * dg
        const_rate = -u_model * (g - dg * th_c) - cw * free[0]
        if sway is not None:
            const_rate = const_rate + sway * np.cos(th_c)
        # integrals over sample intervals: the exact integral of the basis times the
        # interval's mean weight
        d_int = np.diff(integ, axis=0)
        wmid = 0.5 * (cw[1:] + cw[:-1])
        cols = np.vstack([np.zeros((1, integ.shape[1])),
                          np.cumsum(-wmid[:, None] * d_int, axis=0)])
        free_int = np.r_[0.0, np.cumsum(0.5 * (const_rate[1:] + const_rate[:-1]) * np.diff(t))]
        sol = _solve([(val, obs.theta - free[0], w["pitch"]),
                      (cols, obs.depth - d0 - free_int, w["depth"])], prior, ridge, w["pitch"])
        th_c = free[0] + val @ sol
    return sol
