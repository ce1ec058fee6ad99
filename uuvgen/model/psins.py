"""The PSINS baseline (``--model psins``): a mission as the PSINS toolbox's trajectory
simulator renders it.

PSINS (Yan Gongmin's toolbox, ``base/base1/trjsegment.m`` and ``trjsimu.m``) builds a
trajectory from *primitives*: each ``trjsegment`` call appends rows to a matrix ``wat``,
one row per primitive, holding its duration and constant rates of the Euler angles
(pitch, roll, yaw; 3-1-2, ENU, yaw counter-clockwise) and a constant acceleration in the
trajectory frame; ``trjsimu`` integrates the rows one after the other. Between rows the
rates and accelerations switch instantly. This module turns a plan into those calls
(:func:`trjsegment_calls`), expands them exactly as ``trjsegment.m`` does (:func:`wat_rows`)
and evaluates the continuous-time trajectory the rows describe (:class:`PsinsMotion`): Euler
angles linear in time within each row, the speed changed only by ``accelerate`` rows,
the velocity along the body's forward axis. ``trjsimu`` integrates the same rows with its
own first-order steps (its residual is in docs/model/psins.md).

The inputs are the LAAV model's steady values of each plan segment (``CommandTable``):
the speed setting, the yaw rate K(u)*rudder and the pitch K(u)*stern. One plan segment of
duration D becomes, with ramp time T (``transition_s``, PSINS's ``rolllasting``):

- nothing to do: ``uniform`` for D.
- a new speed setting only: ``accelerate``/``deaccelerate`` for D, at (u_new - u_old) / D.
- a turn (yaw rate r != 0): ``coturnleft``/``coturnright`` -- ``rollleft``/``rollright``
  for T (no yaw) to the roll atan(r u / 9.8), ``turnleft``/``turnright`` for the held part,
  the opposite roll for T back to the roll it started from.
- a pitch (steady pitch theta != 0): ``climb``/``descent`` -- ``headup``/``headdown`` for T
  to theta, ``uniform`` for the held part, the opposite for T back.
- several at once, in this order within D: the speed change first (for T), then the climb's
  first ramp, the coturn (its turn is the held part), the climb's last ramp.

The held part is D minus the ramps. T is shortened for a segment whose ramps do not fit:
to D / (n + 1) for n ramps, rounded down to whole samples; a segment too short for one
sample per ramp is ``uniform``/``accelerate`` for D. There is no roll trim and no pitch
target between manoeuvres: a segment without a manoeuvre keeps the attitude it has, and
every coturn and climb returns to it (the start's roll and pitch). Two details PSINS's
own primitives do not cover:

- a turn at a pitch (a coturn inside a climb, or a start pitch) is a ``user`` row: yaw rate
  w with the centripetal acceleration w v cos(pitch), the one that keeps the velocity on
  the body axis (``turnleft`` assumes level flight: w v);
- ``trjsimu`` runs round(duration / ts) steps of each row; the motion does the same when
  given the step (``step_s``), so every primitive boundary falls on a sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.errors import ParameterError
from uuvgen.model.laav import CommandTable
from uuvgen.nav.motion import MotionSample, Side

DEFAULT_TRANSITION_S = 10.0
PSINS_G = 9.8
"""The gravity ``trjsegment``'s coturn uses for its roll, atan(w v / 9.8) (hard-coded there)."""
DPS = math.pi / 180 / 1
"""PSINS's ``dps`` (deg/s in rad/s), computed as ``trjsegment.m`` does."""

#: trjsegment primitives and compounds this module emits
KINDS = ("uniform", "accelerate", "deaccelerate", "headup", "headdown", "turnleft", "turnright",
         "rollleft", "rollright", "coturnleft", "coturnright", "climb", "descent", "user")


@dataclass(frozen=True)
class Call:
    """One ``trjsegment(seg, kind, lasting, w, a, var1)`` call, for plan segment ``segment``.

    ``w`` in deg/s as PSINS takes it (a 3-vector [pitch, roll, yaw] for ``user``), ``a`` in
    m/s^2 (a 3-vector [right, forward, up] for ``user``), ``var1`` the coturn's
    ``rolllasting`` or the climb's ``uniformlasting`` (s)."""

    segment: int
    kind: str
    lasting: float
    w: float | tuple[float, float, float] | None = None
    a: float | tuple[float, float, float] | None = None
    var1: float | None = None


@dataclass(frozen=True)
class Row:
    """One row of PSINS's ``wat``: duration, nominal speed, Euler-angle rates [pitch, roll,
    yaw] (rad/s) and trajectory-frame acceleration [right, forward, up] (m/s^2)."""

    lasting: float
    vel: float
    w: tuple[float, float, float]
    a: tuple[float, float, float]
    segment: int


def matlab_round(x: float) -> int:
    """MATLAB's ``round`` (halves away from zero), as ``trjsimu`` counts a row's steps."""
    return int(math.floor(abs(x) + 0.5)) * (1 if x >= 0 else -1)


def _ramp_time(duration: float, transition_s: float, ramps: int, step_s: float | None) -> float:
    t = min(transition_s, duration / (ramps + 1))
    if step_s is not None:
        t = math.floor(t / step_s + 1e-9) * step_s
    return t


def trjsegment_calls(commands: CommandTable, start, transition_s: float = DEFAULT_TRANSITION_S,
                     step_s: float | None = None) -> list[Call]:
    """The ``trjsegment`` calls that render the plan (module docstring), in order."""
    if not (math.isfinite(transition_s) and transition_s > 0):
        raise ParameterError("transition_s", f"must be a finite time > 0 s (got {transition_s:g})")
    if step_s is not None and not (math.isfinite(step_s) and step_s > 0):
        raise ParameterError("step_s", f"must be a finite time > 0 s (got {step_s:g})")
    c = commands
    pitch0 = float(start.pitch)
    calls: list[Call] = []
    setting = float(start.speed)   # the plan's speed setting
    speed = setting                # PSINS's nominal speed, seg.vel, with its arithmetic
    for k in range(len(c.t)):
        d = float(c.duration[k])
        u = float(c.speed[k])
        dv, setting = u - setting, u
        w_turn = abs(float(c.yaw_rate[k])) / DPS
        right = c.yaw_rate[k] > 0.0
        d_pitch = float(c.pitch[k]) - pitch0 if c.pitch[k] != 0.0 else 0.0
        climb, turn = d_pitch != 0.0, w_turn != 0.0
        ramps = 2 * climb + 2 * turn
        ramps += 1 if dv != 0.0 and ramps else 0
        ramp = _ramp_time(d, transition_s, ramps, step_s) if ramps else 0.0
        if ramps and not ramp > 0.0:  # too short for its ramps: no manoeuvre
            climb = turn = False
            ramps = 0
        if dv != 0.0:
            lasting = ramp if ramps else d
            kind = "accelerate" if dv > 0 else "deaccelerate"
            a = abs(dv) / lasting
            calls.append(Call(k, kind, lasting, None, a))
            speed = speed + lasting * a if dv > 0 else speed - lasting * a
        if not ramps:
            if dv == 0.0:
                calls.append(Call(k, "uniform", d))
            continue
        held = d - ramps * ramp
        if step_s is not None:
            held = max(0.0, matlab_round(held / step_s) * step_s)
        w_pitch = abs(d_pitch) / DPS / ramp if climb else 0.0
        up = d_pitch > 0
        if climb and not turn:
            calls.append(Call(k, "climb" if up else "descent", ramp, w_pitch, None, held))
            continue
        if not climb and pitch0 == 0.0:
            calls.append(Call(k, "coturnright" if right else "coturnleft", held, w_turn, None, ramp))
            continue
        if climb:
            calls.append(Call(k, "headup" if up else "headdown", ramp, w_pitch))
        pitch = float(c.pitch[k]) if climb else pitch0
        cf = (w_turn * DPS) * speed
        roll_w = math.atan(cf / PSINS_G) / DPS / ramp
        roll_in, roll_out = ("rollright", "rollleft") if right else ("rollleft", "rollright")
        sign = -1.0 if right else 1.0
        calls.append(Call(k, roll_in, ramp, roll_w))
        calls.append(Call(k, "user", held, (0.0, 0.0, sign * w_turn),
                          (-sign * cf * math.cos(pitch), 0.0, 0.0)))
        calls.append(Call(k, roll_out, ramp, roll_w))
        if climb:
            calls.append(Call(k, "headdown" if up else "headup", ramp, w_pitch))
    return calls


def wat_rows(calls: list[Call], v0: float) -> list[Row]:
    """``trjsegment.m``'s expansion of ``calls`` into ``wat`` rows, starting at speed ``v0``
    (``trjsegment([], 'init', v0)``), with its arithmetic."""
    rows: list[Row] = []
    vel = float(v0)

    def add(seg: int, lasting: float, w=(0.0, 0.0, 0.0), a=(0.0, 0.0, 0.0)) -> None:
        w3 = (float(w[0]), float(w[1]), float(w[2]))
        a3 = (float(a[0]), float(a[1]), float(a[2]))
        rows.append(Row(float(lasting), vel, w3, a3, seg))

    for c in calls:
        k, kind, lasting = c.segment, c.kind, c.lasting
        if kind == "user":
            w3 = c.w if isinstance(c.w, tuple) else (0.0, 0.0, 0.0)
            a3 = c.a if isinstance(c.a, tuple) else (0.0, 0.0, 0.0)
            add(k, lasting, tuple(x * DPS for x in w3), a3)
            continue
        w = float(c.w) if isinstance(c.w, float | int) else 0.0
        cf = (w * DPS) * vel
        if kind == "uniform":
            add(k, lasting)
        elif kind == "accelerate":
            a = float(c.a)  # type: ignore[arg-type]
            add(k, lasting, a=(0.0, a, 0.0))
            vel = vel + lasting * a
        elif kind == "deaccelerate":
            a = float(c.a)  # type: ignore[arg-type]
            add(k, lasting, a=(0.0, -a, 0.0))
            vel = vel - lasting * a
        elif kind == "headup":
            add(k, lasting, (w * DPS, 0.0, 0.0), (0.0, 0.0, cf))
        elif kind == "headdown":
            add(k, lasting, (-w * DPS, 0.0, 0.0), (0.0, 0.0, -cf))
        elif kind == "turnleft":
            add(k, lasting, (0.0, 0.0, w * DPS), (-cf, 0.0, 0.0))
        elif kind == "turnright":
            add(k, lasting, (0.0, 0.0, -w * DPS), (cf, 0.0, 0.0))
        elif kind == "rollleft":
            add(k, lasting, (0.0, -w * DPS, 0.0))
        elif kind == "rollright":
            add(k, lasting, (0.0, w * DPS, 0.0))
        elif kind in ("coturnleft", "coturnright"):
            rolllasting = float(c.var1)  # type: ignore[arg-type]
            rollw = math.atan(cf / PSINS_G) / DPS / rolllasting
            left = kind == "coturnleft"
            rows += wat_rows([Call(k, "rollleft" if left else "rollright", rolllasting, rollw),
                              Call(k, "turnleft" if left else "turnright", lasting, w),
                              Call(k, "rollright" if left else "rollleft", rolllasting, rollw)],
                             vel)
        elif kind in ("climb", "descent"):
            first, last = ("headup", "headdown") if kind == "climb" else ("headdown", "headup")
            rows += wat_rows([Call(k, first, lasting, w), Call(k, "uniform", float(c.var1)),  # type: ignore[arg-type]
                              Call(k, last, lasting, w)], vel)
        else:
            raise ParameterError("calls", f"unknown trjsegment type {kind!r}; expected one of "
                                          f"{', '.join(KINDS)}")
    return rows


class PiecewiseLinear:
    """A continuous piecewise-linear function through (``knots``, ``values``), flat outside."""

    def __init__(self, knots, values):
        self.knots = np.asarray(knots, dtype=float)
        self.values = np.asarray(values, dtype=float)
        dk = np.diff(self.knots)
        with np.errstate(divide="ignore", invalid="ignore"):
            self.slopes = np.where(dk > 0, np.diff(self.values) / dk, 0.0)
        self.integrals = np.concatenate([[0.0], np.cumsum(0.5 * dk * (self.values[1:] + self.values[:-1]))])

    def evaluate(self, t, side: Side = "right"):
        """Value, slope and integral at ``t``; at a knot the slope is the ``side`` limit."""
        t = np.asarray(t, dtype=float)
        i = np.clip(np.searchsorted(self.knots, t, side=side) - 1, 0, len(self.slopes) - 1)
        tau = t - self.knots[i]
        value = self.values[i] + self.slopes[i] * tau
        if side == "right":
            inside = (t >= self.knots[0]) & (t < self.knots[-1])
        else:
            inside = (t > self.knots[0]) & (t <= self.knots[-1])
        slope = np.where(inside, self.slopes[i], 0.0)
        integral = self.integrals[i] + tau * (self.values[i] + 0.5 * self.slopes[i] * tau)
        return value, slope, integral


class PsinsMotion:
    """A mission rendered with PSINS trjsegment primitives (module docstring).

    ``step_s``: the sample interval; given, each primitive lasts round(duration / step)
    steps, as in ``trjsimu``."""

    def __init__(self, commands: CommandTable, start, transition_s: float = DEFAULT_TRANSITION_S,
                 step_s: float | None = None):
        self.commands = commands
        self.transition_s = float(transition_s)
        self.step_s = step_s
        self.start = start
        self.calls = trjsegment_calls(commands, start, self.transition_s, step_s)
        self.rows = wat_rows(self.calls, start.speed)
        if step_s is not None:
            steps = np.array([matlab_round(r.lasting / step_s) for r in self.rows], dtype=np.int64)
            knots = np.concatenate([[0], np.cumsum(steps)]) * step_s
        else:
            knots = np.concatenate([[0.0], np.cumsum([r.lasting for r in self.rows])])
        self.knots = knots
        w = np.array([r.w for r in self.rows]).reshape(-1, 3)
        acc = np.array([r.a[1] for r in self.rows])
        dk = np.diff(knots)

        def integrate(v0: float, rate: np.ndarray) -> PiecewiseLinear:
            return PiecewiseLinear(knots, np.concatenate([[v0], v0 + np.cumsum(rate * dk)]))

        self.pitch = integrate(float(start.pitch), w[:, 0])
        self.roll = integrate(float(start.roll), w[:, 1])
        # PSINS's yaw is counter-clockwise: the heading turns the other way.
        self.heading = integrate(float(start.heading), -w[:, 2])
        self.speed = integrate(float(start.speed), acc)

    @property
    def duration(self) -> float:
        return self.commands.end

    @property
    def breakpoints(self) -> np.ndarray:
        """Every primitive boundary: rates and accelerations jump there."""
        k = self.knots
        return np.unique(k[(k > 0) & (k < self.duration)])

    # Piecewise linear in time between primitive boundaries: low-order quadrature is exact
    # wherever the boundaries fall on samples.
    bandwidth_rad_s = 0.0

    # Rates and accelerations jump at the breakpoints: an interval ending at one must see the
    # left limit there (``evaluate(t, side="left")``).
    continuous_rates = False

    def evaluate(self, t, side: Side = "right") -> MotionSample:
        t = np.asarray(t, dtype=float)
        u, du, _ = self.speed.evaluate(t, side)
        phi, dphi, _ = self.roll.evaluate(t, side)
        theta, dtheta, _ = self.pitch.evaluate(t, side)
        psi, dpsi, _ = self.heading.evaluate(t, side)
        return MotionSample(u, du, phi, dphi, theta, dtheta, psi, dpsi)
