"""A linear second-order channel driven by a piecewise-constant target, in closed form.

Every LAAV channel (surge speed, yaw rate, roll, pitch) is

    y'' + 2 xi wn y' + wn^2 y = wn^2 y_target(t)                                  (1)

with y_target constant on each segment and (xi, wn) possibly different per segment (roll
turns and recoveries). The state (y, y') carries across segment boundaries, so y is C1
everywhere. On a segment starting at t_k with state (y_k, v_k) and target T_k, write
e = y - T_k, sigma = xi wn. The state-transition matrix of (1) is

    Phi(tau) = C(tau) I + S(tau) (A + sigma I),   A = [[0, 1], [-wn^2, -2 sigma]]

with C = exp(-sigma tau) cos(wd tau), S = exp(-sigma tau) sin(wd tau) / wd,
wd = wn sqrt(1 - xi^2) when underdamped, and the hyperbolic forms (written with
exponentials, stable for long tau) when overdamped; the critically damped case is the
common limit S -> tau exp(-wn tau). Hence

    e(tau)  = C e_k + S (sigma e_k + v_k)
    e'(tau) = C v_k - S (wn^2 e_k + sigma v_k)
    int_0^tau e = -(2 sigma (e - e_k) + (e' - v_k)) / wn^2       (from A^-1 (Phi - I))

For a single step from rest (e_k = -T, v_k = 0) this is exactly the paper's Eq. 21, 24 and
32 (underdamped) and Eq. 7 (overdamped, time constants S1, S2 of Eq. 8).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

SETTLE_E_FOLDS = 45.0
"""Time constants of the slowest mode after which a transient is dropped (``settle_time``):
40 e-folds put the envelope below 1e-17 (e^-40 = 4.2e-18), the 5 more cover the factor
(wn tau) of the critically damped S = tau exp(-wn tau) (45 e^-45 = 1.3e-18), so the dropped
part is below rounding relative to the initial error in every damping regime."""


@dataclass(frozen=True)
class Dynamics:
    """Damping ratio ``zeta`` (-) and natural frequency ``omega_n`` (rad/s) of Eq. (1)."""

    zeta: float
    omega_n: float

    @property
    def settle_time(self) -> float:
        """Elapsed time (s) after ``SETTLE_E_FOLDS`` time constants of the slowest mode, when
        its envelope is below 1e-17 (module constant)."""
        sigma = self.zeta * self.omega_n
        disc = 1.0 - self.zeta * self.zeta
        slow = sigma if disc >= 0 else sigma - self.omega_n * np.sqrt(-disc)
        return SETTLE_E_FOLDS / slow

    def transition(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(C, S) of the state-transition matrix at elapsed times ``tau`` (s, >= 0)."""
        tau = np.asarray(tau, dtype=float)
        sigma = self.zeta * self.omega_n
        disc = 1.0 - self.zeta * self.zeta
        if disc > 1e-12:  # underdamped
            wd = self.omega_n * np.sqrt(disc)
            env = np.exp(-sigma * tau)
            c = env * np.cos(wd * tau)
            s = env * np.sin(wd * tau) * (1.0 / wd)
        elif disc < -1e-12:  # overdamped: roots -sigma +- wh
            wh = self.omega_n * np.sqrt(-disc)
            slow = np.exp((wh - sigma) * tau)
            fast = np.exp(-(wh + sigma) * tau)
            c = 0.5 * (slow + fast)
            s = slow * (-np.expm1(-2.0 * wh * tau)) / (2.0 * wh)
        else:  # critically damped
            env = np.exp(-sigma * tau)
            c = env
            s = env * tau
        return c, s


@dataclass(frozen=True)
class State:
    """Channel value ``y`` and rate ``dy`` (units of the channel, and per second)."""

    y: float
    dy: float


def free_response(dyn: Dynamics, target: float, start: State, tau: np.ndarray):
    """Value, rate and integral (from tau = 0) of Eq. (1) on one segment; see module doc.

    Once the transient has decayed below rounding (envelope < 1e-17 of the initial error,
    tau > ``dyn.settle_time``) the response *is* the target in float64; those samples skip
    the transcendental functions.
    """
    tau = np.atleast_1d(np.asarray(tau, dtype=float))  # sorted, >= 0
    sigma = dyn.zeta * dyn.omega_n
    wn2 = dyn.omega_n**2
    e0 = start.y - target
    v0 = start.dy
    if e0 == 0.0 and v0 == 0.0:
        return np.full_like(tau, target), np.zeros_like(tau), target * tau
    n_live = int(np.searchsorted(tau, dyn.settle_time, side="right"))
    e = np.zeros_like(tau)
    de = np.zeros_like(tau)
    if n_live:
        c, s = dyn.transition(tau[:n_live])
        e[:n_live] = c * e0 + s * (sigma * e0 + v0)
        de[:n_live] = c * v0 - s * (wn2 * e0 + sigma * v0)
    integral = target * tau - (2.0 * sigma * (e - e0) + (de - v0)) / wn2
    return target + e, de, integral


class PiecewiseChannel:
    """Eq. (1) over consecutive segments ``[t_k, t_{k+1})`` with state carried across.

    ``starts`` (s) are segment start times (the last segment extends to +inf), ``targets``
    the per-segment steady values, ``dynamics`` per-segment (zeta, omega_n). Evaluation is
    vectorised over query times; the only loop is over segments.
    """

    def __init__(self, starts, targets, dynamics: list[Dynamics], initial: State):
        self.starts = np.asarray(starts, dtype=float)
        self.targets = np.asarray(targets, dtype=float)
        self.dynamics = list(dynamics)
        if not (len(self.starts) == len(self.targets) == len(self.dynamics)):
            raise ValueError("starts, targets and dynamics must have one entry per segment")
        self.initial = initial
        # State and integral at each segment start, by propagating segment to segment.
        states, integrals = [initial], [0.0]
        for k in range(len(self.starts) - 1):
            dt = self.starts[k + 1] - self.starts[k]
            y, dy, integ = free_response(self.dynamics[k], self.targets[k], states[-1], dt)
            states.append(State(float(y[0]), float(dy[0])))
            integrals.append(integrals[-1] + float(integ[0]))
        self.segment_states = states
        self.segment_integrals = np.array(integrals)

    def second_derivative(self, t: np.ndarray, y: np.ndarray, dy: np.ndarray,
                          side: str = "right") -> np.ndarray:
        """y'' = wn^2 (T_k - y) - 2 xi wn y' (Eq. 1) at sorted times ``t`` from the value
        ``y`` and rate ``dy`` there (``evaluate``); it jumps at a segment start, where
        ``side`` picks the limit from the right (the new segment) or the left."""
        t = np.asarray(t, dtype=float)
        k = np.searchsorted(self.starts, t, side="right" if side == "right" else "left") - 1
        k = np.clip(k, 0, len(self.starts) - 1)
        zeta = np.array([d.zeta for d in self.dynamics])[k]
        wn = np.array([d.omega_n for d in self.dynamics])[k]
        return wn * wn * (self.targets[k] - y) - 2.0 * zeta * wn * dy

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, rate and integral from ``starts[0]`` at sorted times ``t`` (s)."""
        t = np.asarray(t, dtype=float)
        y = np.empty_like(t)
        dy = np.empty_like(t)
        integ = np.empty_like(t)
        bounds = np.searchsorted(t, self.starts[1:], side="left")
        lo = 0
        for k in range(len(self.starts)):
            hi = bounds[k] if k < len(bounds) else len(t)
            if hi > lo:
                tau = t[lo:hi] - self.starts[k]
                yk, dyk, ik = free_response(
                    self.dynamics[k], self.targets[k], self.segment_states[k], tau
                )
                y[lo:hi], dy[lo:hi] = yk, dyk
                integ[lo:hi] = self.segment_integrals[k] + ik
            lo = max(lo, hi)
        return y, dy, integ
