"""The LAAV channels stepped over one autopilot interval, and evaluated over many intervals.

Between two autopilot updates every channel target is constant, so each channel obeys
``model.channel``'s Eq. (1) with a constant target over the interval h. Its exact solution over
a step is linear in the state: with e = y - T and (C, S) the state-transition functions of
``model.channel.Dynamics``,

    e(h) = C e + S (sigma e + v),   v(h) = C v - S (wn^2 e + sigma v),
    int_0^h y = T h - (2 sigma (e(h) - e) + (v(h) - v)) / wn^2

``Step`` holds C, S at h and at h/2 (the mid-point the position quadrature uses) for one
``Dynamics``, so a step costs a handful of multiplications (the closed loop runs 36 000 of
them per hour at 10 Hz). ``TickChannel`` evaluates the same closed form at any times over a
table of many short segments, vectorised over the query times: ``model.channel.PiecewiseChannel``
does the same with a loop over segments, which a 4-hour survey's 144 000 ticks would make slow
(the two agree to rounding: tests/test_guidance.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvgen.model.channel import Dynamics


@dataclass(frozen=True)
class Step:
    """(C, S) of ``dyn`` at the step ``h`` and at ``h / 2``; ``advance`` applies them."""

    sigma: float
    wn2: float
    c: float
    s: float
    c_half: float
    s_half: float
    h: float

    @classmethod
    def of(cls, dyn: Dynamics, h: float) -> Step:
        (c, c_half), (s, s_half) = dyn.transition(np.array([h, 0.5 * h]))
        return cls(dyn.zeta * dyn.omega_n, dyn.omega_n**2, float(c), float(s),
                   float(c_half), float(s_half), h)

    def advance(self, y: float, v: float, target: float) -> tuple[float, float, float]:
        """State (y, y') after the step from (y, v) toward ``target``, and int y over it."""
        sig, wn2 = self.sigma, self.wn2
        e = y - target
        e1 = self.c * e + self.s * (sig * e + v)
        v1 = self.c * v - self.s * (wn2 * e + sig * v)
        return target + e1, v1, target * self.h - (2.0 * sig * (e1 - e) + (v1 - v)) / wn2

    def middle(self, y: float, v: float, target: float) -> tuple[float, float]:
        """State (y, y') half a step on."""
        e = y - target
        return (target + self.c_half * e + self.s_half * (self.sigma * e + v),
                self.c_half * v - self.s_half * (self.wn2 * e + self.sigma * v))

    def half_integral(self, y: float, v: float, target: float, y_mid: float, v_mid: float) -> float:
        """int y over the first half step, from the states at its ends."""
        e, e_mid = y - target, y_mid - target
        return target * 0.5 * self.h - (2.0 * self.sigma * (e_mid - e) + (v_mid - v)) / self.wn2


class TickChannel:
    """Eq. (1) over consecutive segments ``[starts[k], starts[k+1])`` (the last one open), with
    the state at each segment start given (``y0``, ``v0``) and the integral of y from
    ``starts[0]`` to it (``integral0``); ``dynamics`` the distinct dynamics and ``which[k]`` the
    one of segment k. ``evaluate`` has ``PiecewiseChannel.evaluate``'s contract."""

    def __init__(self, starts, targets, dynamics: list[Dynamics], which, y0, v0, integral0):
        self.starts = np.asarray(starts, float)
        self.targets = np.asarray(targets, float)
        self.dynamics = list(dynamics)
        self.which = np.asarray(which, np.int64)
        self.y0 = np.asarray(y0, float)
        self.v0 = np.asarray(v0, float)
        self.integral0 = np.asarray(integral0, float)
        # a channel held exactly (depth or speed never changed): no transcendental to evaluate
        self.settled = bool(np.all(self.y0 == self.targets) and not np.any(self.v0))

    def segment_of(self, t: np.ndarray) -> np.ndarray:
        """Index of the segment holding each time (channels sharing ``starts`` share it)."""
        return np.maximum(np.searchsorted(self.starts, t, side="right") - 1, 0)

    def evaluate(self, t: np.ndarray, k: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, rate and integral from ``starts[0]`` at sorted times ``t`` (s); ``k`` the
        segments of ``t`` (``segment_of``) when already known."""
        t = np.asarray(t, float)
        if k is None:
            k = self.segment_of(t)
        tau = t - self.starts[k]
        target = self.targets[k]
        e0 = self.y0[k] - target
        v0 = self.v0[k]
        e = np.zeros_like(t)
        de = np.zeros_like(t)
        integ = np.zeros_like(t)
        if self.settled:   # every segment starts at its target at rest: the channel is constant
            integ += self.integral0[k] + target * tau
            return target + e, de, integ
        for j, dyn in enumerate(self.dynamics):
            sel = slice(None) if len(self.dynamics) == 1 else (self.which[k] == j)
            c, s = dyn.transition(tau[sel])
            sig, wn2 = dyn.zeta * dyn.omega_n, dyn.omega_n**2
            a, b = e0[sel], v0[sel]
            e[sel] = c * a + s * (sig * a + b)
            de[sel] = c * b - s * (wn2 * a + sig * b)
            integ[sel] = -(2.0 * sig * (e[sel] - a) + (de[sel] - b)) / wn2
        integ += self.integral0[k] + target * tau
        return target + e, de, integ
