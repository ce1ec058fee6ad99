"""SI <-> display factors, one name each (inside the library everything is SI and radians).

Multiply by these at the human edge (tables, CSV exports, plots, YAML text):
``angle_rad = angle_deg * DEG`` and ``angle_deg = angle_rad * RAD2DEG`` (the factor
``np.degrees`` multiplies by, so the two give the same bits). Parsing quantities with units
from YAML and the command line is ``uuvgen.config.units`` (pint).
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0
"""One degree in radians."""

RAD2DEG = 180.0 / math.pi
"""Degrees per radian."""
