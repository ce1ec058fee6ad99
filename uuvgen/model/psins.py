"""The PSINS-style baseline (``--model psins``): the paper's comparison generator.

The PSINS toolbox builds a trajectory from ``trjsegment`` primitives, each a row of its
``wat`` matrix holding constant Euler-angle rates and body acceleration, switched
instantly. This module renders the same mission that way, from the LAAV model's steady
values (``CommandTable``), with nothing filtered:

- speed: where a segment changes the speed setting, ``accelerate``/``deaccelerate`` at the
  constant rate (u_new - u_old) / duration over the whole segment (Table 3's wording,
  "accelerating from 0 to 2.5 m/s, 100 s"); otherwise ``uniform``.
- heading: ``turnleft``/``turnright`` at the constant steady yaw rate K(u)*rudder over the
  whole segment (centripetal acceleration w*v follows from the kinematics).
- roll: a turn is a ``coturnleft``/``coturnright``: roll in at constant rate to the
  segment's steady roll atan(w v / g) (+ trim) over ``transition_s``, hold, roll out to the
  next segment's value over the segment's last ``transition_s`` (trim included).
- pitch: a stern-plane segment is a ``climb``/``descent``: pitch at constant rate to the
  steady pitch K(u)*stern over ``transition_s``, hold, pitch back over the last
  ``transition_s``. Transitions are shortened to half the segment if it is shorter.

Rates and accelerations jump at every primitive boundary, exactly as in PSINS.
"""

from __future__ import annotations

import numpy as np

from uuvgen.model.laav import CommandTable
from uuvgen.nav.motion import MotionSample, Side

DEFAULT_TRANSITION_S = 10.0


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


def _hold_with_ramps(c: CommandTable, target: np.ndarray, active: np.ndarray, base: np.ndarray,
                     transition_s: float, initial: float) -> PiecewiseLinear:
    """Per segment: ramp from ``base`` to ``target`` in, hold, ramp back to the next base."""
    knots, values = [0.0], [initial]
    for k in range(len(c.t)):
        t0, d = c.t[k], c.duration[k]
        ramp = min(transition_s, 0.5 * d)
        if active[k]:
            knots += [t0 + ramp, t0 + d - ramp]
            values += [target[k], target[k]]
        nxt = base[k + 1] if k + 1 < len(c.t) else base[k]
        knots.append(t0 + d)
        values.append(nxt if active[k] else base[k])
    return PiecewiseLinear(knots, values)


class PsinsMotion:
    """A mission rendered with PSINS trjsegment primitives (see module docstring)."""

    def __init__(self, commands: CommandTable, start, transition_s: float = DEFAULT_TRANSITION_S):
        c = commands
        self.commands = c
        self.transition_s = transition_s
        self.heading0 = start.heading
        # Speed: constant acceleration over a segment that changes the setting.
        knots, values = [0.0], [start.speed]
        for k in range(len(c.t)):
            knots.append(c.t[k] + c.duration[k])
            values.append(c.speed[k])
        self.speed = PiecewiseLinear(knots, values)
        # Yaw rate: piecewise constant; heading its integral.
        self._yaw_knots = np.append(c.t, c.end)
        self._yaw_rates = c.yaw_rate
        self._heading_at_knots = np.concatenate([[0.0], np.cumsum(c.yaw_rate * c.duration)])
        # Straight segments hold the trim roll c u^2; turns ramp to their steady roll and back.
        self.roll = _hold_with_ramps(c, c.roll, c.turning, c.roll_trim, transition_s, start.roll)
        self.pitch = _hold_with_ramps(c, c.pitch, c.pitch != 0.0, np.zeros_like(c.pitch),
                                      transition_s, start.pitch)

    @property
    def duration(self) -> float:
        return self.commands.end

    @property
    def breakpoints(self) -> np.ndarray:
        """Every primitive boundary: rates and accelerations jump there."""
        knots = np.concatenate([self.speed.knots, self.roll.knots, self.pitch.knots, self._yaw_knots])
        return np.unique(knots[(knots > 0) & (knots < self.duration)])

    # Piecewise linear in time between primitive boundaries: low-order quadrature is exact
    # wherever the boundaries fall on samples.
    bandwidth_rad_s = 0.0

    # Rates and accelerations jump at the breakpoints: an interval ending at one must see the
    # left limit there (``evaluate(t, side="left")``).
    continuous_rates = False

    def evaluate(self, t, side: Side = "right") -> MotionSample:
        t = np.asarray(t, dtype=float)
        u, du, _ = self.speed.evaluate(t, side)
        i = np.clip(np.searchsorted(self._yaw_knots, t, side=side) - 1, 0, len(self._yaw_rates) - 1)
        r = self._yaw_rates[i]
        psi = self.heading0 + self._heading_at_knots[i] + r * (t - self._yaw_knots[i])
        phi, dphi, _ = self.roll.evaluate(t, side)
        theta, dtheta, _ = self.pitch.evaluate(t, side)
        return MotionSample(u, du, phi, dphi, theta, dtheta, psi, r)
