"""Bounds on what the YAML inputs may hold, checked before any work is done on them.

Every limit here is far beyond a real input and close enough to keep each step cheap:

- a YAML file is at most ``MAX_YAML_BYTES`` (4 MiB). The largest real input is a segment
  plan; the review's extreme case, 20 000 segments, is 0.9 MB, which PyYAML (pure Python)
  composes in ~4 s holding ~125 MiB (~140 bytes of objects per byte of text). 4 MiB is
  4.6 times that: at worst ~20 s and ~0.6 GB, and ``/dev/zero``-sized inputs cost nothing;
- mappings and lists nest at most ``MAX_DEPTH`` (64) levels (a mission uses 4; PyYAML's
  composer recurses and hits Python's recursion limit at ~490);
- aliases may repeat a node, but the whole document expands to at most ``MAX_NODES``
  (one million) nodes: a "billion laughs" document is refused while it is composed;
- a quantity string is at most ``MAX_QUANTITY_CHARS`` (100) characters (the longest real one,
  ``"0.01 deg/h/sqrt(h)"``, has 18); pint's parser is quadratic in the length;
- a power in a quantity is ``x**n`` with a plain number ``|n| <= 10``, at most
  ``MAX_POWERS`` of them and none chained (``9**9**9`` is an integer with 3.7e8 digits,
  which pint would compute for ever);
- text fields hold no NUL or other control character (names: none at all; free text such
  as a note: tab and newline are allowed). HDF5 string attributes cannot hold a NUL.
"""

from __future__ import annotations

import math
import re
import unicodedata
from typing import Any

MAX_YAML_BYTES = 4 * 2**20
MAX_DEPTH = 64
MAX_NODES = 1_000_000
MAX_QUANTITY_CHARS = 100
MAX_POWERS = 4
MAX_EXPONENT = 10.0
SHOWN_CHARS = 60  # how much of a user's value an error message quotes

_POWER = re.compile(r"\*\*|\^")
_EXPONENT = re.compile(r"\s*\(?\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*\)?")


def shown(value: object, limit: int = SHOWN_CHARS) -> str:
    """``repr`` of a user's value, cut to about ``limit`` characters (one line, always)."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(str(value))} characters)"


def shown_path(path: object, limit: int = 120) -> str:
    """A file name for an error message: as given, or its start and end when very long."""
    text = str(path)
    if len(text) <= limit and text.isprintable():
        return text
    if len(text) > limit:
        text = f"{text[:limit // 2]}...{text[-limit // 4:]} ({len(text)} characters)"
    return text if text.isprintable() else repr(text)


def _controls(text: str, allowed: str) -> list[str]:
    return [c for c in text if unicodedata.category(c) == "Cc" and c not in allowed]


def check_name(text: str) -> str:
    """A name (mission, vehicle, IMU): no control characters at all (tab, newline, NUL...)."""
    bad = _controls(text, "")
    if bad:
        raise ValueError(f"control character {bad[0]!r} in a name")
    return text


def check_text(text: str) -> str:
    """Free text (a note, a description, a source): tab and newlines allowed, no other
    control character (a NUL cannot be stored in an HDF5 string attribute)."""
    bad = _controls(text, "\t\n\r")
    if bad:
        raise ValueError(f"control character {bad[0]!r} in the text")
    return text


def check_quantity_text(text: str) -> None:
    """Refuse a quantity string pint must not see: too long, control characters, or a power
    that is not a small plain number (a power tower would run for ever)."""
    if len(text) > MAX_QUANTITY_CHARS:
        raise ValueError(f"quantity text too long ({len(text)} characters; at most "
                         f"{MAX_QUANTITY_CHARS})")
    if _controls(text, ""):
        raise ValueError("control character in the quantity")
    powers = list(_POWER.finditer(text))
    if len(powers) > MAX_POWERS:
        raise ValueError(f"at most {MAX_POWERS} powers in a quantity")
    for p in powers:
        m = _EXPONENT.match(text, p.end())
        ok = m is not None and abs(float(m.group(1))) <= MAX_EXPONENT
        if m is not None and _POWER.match(text[m.end():].lstrip()):
            ok = False  # chained: a**b**c
        if not ok:
            raise ValueError(f"a power in a quantity must be a plain number of at most "
                             f"{MAX_EXPONENT:g} (x**n, n a number)")


# ---------------------------------------------------------------------------- vehicle values
# A validated vehicle may still hold values no vehicle has and the LAAV model cannot compute
# with (a damping ratio of 6.9e299 squares to inf; K (u/u_ref)^n overflows a float). These
# ranges are far outside any real vehicle (Table 2: zeta 0.42-1.11, omega_n 0.03-1.24 rad/s)
# and well inside what the model's closed forms keep finite.
ZETA_MAX = 1e3                      # damping ratios: (0, 1000]
OMEGA_N_RANGE = (1e-6, 1e3)         # natural frequencies, rad/s (periods of 72 days to 6 ms)
DECAY_RANGE = (1e-9, 1e3)           # roll-recovery envelope decay, 1/s
GAIN_MAX = 1e3                      # |K| in SI (1/s per rad; rad per rad)
EXPONENT_MAX = 10.0                 # |n| in K (u/u_ref)^n
REFERENCE_SPEED_RANGE = (1e-3, 1e3)  # u_ref, m/s
TRIM_MAX = 10.0                     # |c| in phi_trim = c u^2, rad/(m/s)^2 (Table 2: 0.0017)
SWAY_MAX = 100.0                    # |k_v| in v = k_v u r, s (REMUS: ~0.5 s)
HEAVE_MAX = 10.0                    # |k_w| in w = k_w u theta (REMUS: ~0.1)


def vehicle_problems(vehicle: Any, speeds: list[float]) -> list[tuple[str, str]]:
    """(YAML field, what is wrong) for each implausible value of a validated ``Vehicle``.

    ``speeds`` are the mission's speed settings, at which the speed-scaled gains are
    evaluated. An empty list means the vehicle can be used.
    """
    out: list[tuple[str, str]] = []

    def within(field: str, value: float | None, lo: float, hi: float, unit: str) -> None:
        if value is not None and not lo <= value <= hi:
            out.append((field, f"{value:g}{unit} is outside the plausible range "
                               f"[{lo:g}, {hi:g}]{unit}"))

    for ch in ("surge", "yaw", "roll", "pitch"):
        dyn = getattr(vehicle, ch)
        within(f"{ch}.zeta", dyn.zeta, 0.0, ZETA_MAX, "")
        within(f"{ch}.omega_n", dyn.omega_n, *OMEGA_N_RANGE, " rad/s")
    rec = vehicle.roll.recovery
    if rec is not None:
        within("roll.recovery.zeta", rec.zeta, 0.0, ZETA_MAX, "")
        within("roll.recovery.omega_n", rec.omega_n, *OMEGA_N_RANGE, " rad/s")
        within("roll.recovery.decay", rec.decay, *DECAY_RANGE, " 1/s")
        if not out:  # the derived pair, when only two were given
            within("roll.recovery (zeta = decay/omega_n)", rec.xi, 0.0, ZETA_MAX, "")
            within("roll.recovery (omega_n = decay/zeta)", rec.wn, *OMEGA_N_RANGE, " rad/s")
    within("roll.trim", abs(vehicle.roll.trim), 0.0, TRIM_MAX, " s^2/m^2 (rad per (m/s)^2)")
    within("yaw.sway", abs(vehicle.yaw.sway), 0.0, SWAY_MAX, " s (magnitude)")
    within("pitch.heave", abs(vehicle.pitch.heave), 0.0, HEAVE_MAX, " (magnitude)")
    for ch in ("yaw", "pitch"):
        dyn = getattr(vehicle, ch)
        unit = " 1/s" if ch == "yaw" else ""
        within(f"{ch}.gain", abs(dyn.gain), 0.0, GAIN_MAX, unit + " (magnitude, SI)")
        if dyn.gain_speed_exponent != 0.0:
            within(f"{ch}.gain_speed_exponent", abs(dyn.gain_speed_exponent), 0.0, EXPONENT_MAX,
                   " (magnitude)")
            within(f"{ch}.gain_reference_speed", dyn.gain_reference_speed,
                   *REFERENCE_SPEED_RANGE, " m/s")
        if out:
            continue
        for u in speeds:
            try:
                k = dyn.gain_at(u)
            except (OverflowError, ZeroDivisionError):
                k = math.inf
            if not math.isfinite(k):
                out.append((f"{ch}.gain_speed_exponent",
                            f"the gain K (u/u_ref)^n is not finite at the speed setting {u:g} m/s"))
                break
    return out
