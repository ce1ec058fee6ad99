"""The flown commands as a motion model the exact synthesis renders (``nav.motion.Motion``).

``GuidedMotion`` is ``model.laav.LaavMotion`` for a command table of many short segments:
the same channels (surge, yaw rate, roll with its turning and recovery dynamics, pitch;
heading psi0 + int r; sway and heave by ``model.laav.sway_heave``), the same closed forms, but
each channel a ``channels.TickChannel`` built from the states the closed loop carried
across the ticks (no re-propagation) and evaluated without a loop over segments. A test
holds the two to agree to rounding on a table both can evaluate.
"""

from __future__ import annotations

import numpy as np

from uuvgen.model.laav import CommandTable, sway_heave
from uuvgen.nav.motion import MotionSample, Side


class GuidedMotion:
    """The channels of a flown command table (``flight.fly``), evaluable at sorted times."""

    continuous_rates = True

    def __init__(self, commands: CommandTable, channels: dict, heading0: float, k_v: float,
                 k_w: float, x_p: float = 0.0):
        self.commands = commands
        self.surge = channels["surge"]
        self.yaw = channels["yaw"]
        self.roll = channels["roll"]
        self.pitch = channels["pitch"]
        self.heading0 = heading0
        self.k_v, self.k_w, self.x_p = k_v, k_w, x_p

    @property
    def duration(self) -> float:
        return self.commands.end

    @property
    def breakpoints(self) -> np.ndarray:
        return self.commands.t[1:]

    @property
    def bandwidth_rad_s(self) -> float:
        return max(max(d.omega_n for d in ch.dynamics)
                   for ch in (self.surge, self.yaw, self.roll, self.pitch))

    def evaluate(self, t: np.ndarray, side: Side = "right") -> MotionSample:
        t = np.asarray(t, float)
        k = self.surge.segment_of(t)   # the four channels share the command table's starts
        u, du, _ = self.surge.evaluate(t, k)
        r, dr, psi = self.yaw.evaluate(t, k)
        phi, dphi, _ = self.roll.evaluate(t, k)
        theta, dtheta, _ = self.pitch.evaluate(t, k)
        v, dv, w, dw = sway_heave(u, du, r, dr, theta, dtheta, self.k_v, self.x_p, self.k_w)
        return MotionSample(u, du, phi, dphi, theta, dtheta, self.heading0 + psi, r, v, dv, w, dw)
