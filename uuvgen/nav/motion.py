"""The seam between ``model/`` and ``nav/``: what a motion model gives the synthesis.

A motion model (``model.laav.LaavMotion``, ``model.psins.PsinsMotion``) is anything that
satisfies ``Motion``: it evaluates the four channels and their time derivatives at sorted
times, says where its derivatives jump (``breakpoints``), how fast it can move
(``bandwidth_rad_s``, which sets the quadrature order) and whether its rates are continuous
(if not, intervals ending at a breakpoint need the left limits, ``evaluate(t, side="left")``).
``nav.kinematics`` turns a ``MotionSample`` into attitude, body rates and NED velocity.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

Side = Literal["left", "right"]


@dataclass(frozen=True)
class MotionSample:
    """Channel values and their time derivatives at query times (SI, rad)."""

    u: np.ndarray
    du: np.ndarray
    roll: np.ndarray
    droll: np.ndarray
    pitch: np.ndarray
    dpitch: np.ndarray
    heading: np.ndarray   # unwrapped (continuous) heading, rad
    dheading: np.ndarray
    # sway v and heave w through the water and their rates (m/s, m/s^2); None: the paper's
    # V^b = [u, 0, 0] (a model without sway/heave terms, or with zero coefficients)
    v: np.ndarray | None = None
    dv: np.ndarray | None = None
    w: np.ndarray | None = None
    dw: np.ndarray | None = None


class Motion(Protocol):
    """A motion model as the synthesis sees it (module docstring)."""

    @property
    def duration(self) -> float:
        """End of the last segment, s."""
        ...

    @property
    def breakpoints(self) -> np.ndarray:
        """Times (s) where derivatives of the channels jump, strictly inside (0, duration)."""
        ...

    @property
    def bandwidth_rad_s(self) -> float:
        """The fastest mode of the channels, rad/s (0 for piecewise-linear motion)."""
        ...

    @property
    def continuous_rates(self) -> bool:
        """True if the body rates and accelerations are continuous at the breakpoints."""
        ...

    def evaluate(self, t: np.ndarray, side: Side = "right") -> MotionSample:
        """The channels at sorted times ``t`` (s); at a breakpoint, the ``side`` limit."""
        ...
