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

import re
import unicodedata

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
        raise ValueError(f"control character {bad[0]!r} in a name (got {shown(text)})")
    return text


def check_text(text: str) -> str:
    """Free text (a note, a description, a source): tab and newlines allowed, no other
    control character (a NUL cannot be stored in an HDF5 string attribute)."""
    bad = _controls(text, "\t\n\r")
    if bad:
        raise ValueError(f"control character {bad[0]!r} in the text (got {shown(text)})")
    return text


def check_quantity_text(text: str) -> None:
    """Refuse a quantity string pint must not see: too long, control characters, or a power
    that is not a small plain number (a power tower would run for ever)."""
    if len(text) > MAX_QUANTITY_CHARS:
        raise ValueError(f"quantity text too long ({len(text)} characters; at most "
                         f"{MAX_QUANTITY_CHARS}) (got {shown(text)})")
    if _controls(text, ""):
        raise ValueError(f"control character in the quantity (got {shown(text)})")
    powers = list(_POWER.finditer(text))
    if len(powers) > MAX_POWERS:
        raise ValueError(f"at most {MAX_POWERS} powers in a quantity (got {shown(text)})")
    for p in powers:
        m = _EXPONENT.match(text, p.end())
        ok = m is not None and abs(float(m.group(1))) <= MAX_EXPONENT
        if m is not None and _POWER.match(text[m.end():].lstrip()):
            ok = False  # chained: a**b**c
        if not ok:
            raise ValueError(f"a power in a quantity must be a plain number of at most "
                             f"{MAX_EXPONENT:g} (got {shown(text)})")
