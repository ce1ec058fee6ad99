"""Trial logs (CSV, one header row) -> a ``trajectory`` without /imu.

Column layout
-------------
Columns are matched by name (case-insensitive, surrounding blanks ignored), in any order.
A name is a base and a unit suffix: ``heading_deg`` is the base ``heading`` in degrees.
Unit suffixes and their SI conversion::

    _s    seconds            _m    metres            _mps  metres per second
    _deg  degrees -> rad     _rad  radians           _dps  deg/s -> rad/s    _rps  rad/s

Quantities (``QUANTITIES`` below is the table the reader uses)::

    quantity   base names                 units     required  range (see below)
    t          t, time                    s         yes       |t| <= 1e10 s, strictly increasing,
                                                            no gap > max_gap (see below)
    lat        lat, latitude              deg|rad   yes       [-90, 90] deg
    lon        lon, longitude, lng        deg|rad   yes       [-180, 180] deg
    depth      depth                      m         yes*      [-20, 11000] m
    roll       roll, phi                  deg|rad   yes       [-180, 180] deg
    pitch      pitch, theta               deg|rad   yes       [-90, 90] deg
    heading    heading, yaw, psi          deg|rad   yes       [-360, 720] deg, stored mod 360
    u, v, w    u, v, w  (body)            mps       no        |x| <= 10 m/s
    vn, ve, vd vn, ve, vd  (NED)          mps       no        |x| <= 10 m/s
    p, q, r    p, q, r (or roll_rate ...) dps|rps   no        |x| <= 100 deg/s
    rudder     rudder (deflection)        deg|rad   no        |x| <= 60 deg
    rudder_cmd rudder_cmd (command)       deg|rad   no        |x| <= 60 deg
    stern      stern (deflection)         deg|rad   no        |x| <= 60 deg
    stern_cmd  stern_cmd (command)        deg|rad   no        |x| <= 60 deg
    speed_cmd  speed_cmd (speed setting)  mps       no        |x| <= 10 m/s

    * a log without a depth channel imports with an assumed constant depth (``depth=``).

Other columns are ignored (and listed in the report). ``column_map`` reads a quantity from
a differently named column (``{"vn_mps": "vn_lmc_mps"}``); the unit is that column's own
suffix when it has one of the right kind, otherwise the suffix of the name on the left.

Validation
----------
A required value that is empty, not a number, NaN/inf or outside its range, and a time that
does not increase, make the row invalid: an ``InputError`` names the first such row and
column (rows count the file's lines, the header being row 1), or with ``drop_invalid`` the
row is dropped and counted by reason. In an optional column an empty value is filled by
linear interpolation in time (counted), a value outside its range is a *glitch*: kept and
counted, not altered. A gap between two time stamps larger than ``max_gap`` (default:
1000 median intervals, at least 600 s) is an ``InputError`` naming the row: later stages
resample on the median interval, and one glitched stamp would ask them for billions of
samples. Text in an optional column is an error (dropped with
``drop_invalid``, and the value filled). ``ranges`` overrides any range above.

Velocity
--------
Body (u, with v and w taken as 0 when not logged) and NED (vn, ve; vd from the depth
series when not logged) are both kept when both are present. When only one is present
the other follows from the attitude (``vel_n = C_b^n vel_b``). When neither is, the NED
velocity is derived from lat/lon/depth by central differences (``numpy.gradient``, second
order on uneven sampling) with the WGS84 radii at each sample, and the body velocity from
the attitude. Every such choice is in the report and in ``Trajectory.attrs``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.data import Commands, Nav, Trajectory
from uuvgen.errors import InputError, UsageError
from uuvgen.units import DEG  # noqa: E402

# unit kind -> suffix -> factor to SI
SUFFIXES: dict[str, dict[str, float]] = {
    "time": {"s": 1.0},
    "length": {"m": 1.0},
    "speed": {"mps": 1.0},
    "angle": {"deg": DEG, "rad": 1.0},
    "rate": {"dps": DEG, "rps": 1.0},
}
# the suffix a quantity of each kind is shown in (ranges are written in it)
DISPLAY_SUFFIX = {"time": "s", "length": "m", "speed": "mps", "angle": "deg", "rate": "dps"}
_SUFFIX_KIND = {sfx: kind for kind, table in SUFFIXES.items() for sfx in table}
_SUFFIXES_LONGEST_FIRST = sorted(_SUFFIX_KIND, key=len, reverse=True)


@dataclass(frozen=True)
class Quantity:
    """One loggable quantity: accepted base names, unit kind, and its valid range (SI)."""

    key: str
    bases: tuple[str, ...]
    kind: str
    required: bool
    lo: float
    hi: float

    @property
    def canonical(self) -> str:
        return f"{self.bases[0]}_{DISPLAY_SUFFIX[self.kind]}"

    def accepted(self) -> list[str]:
        return [f"{b}_{s}" for b in self.bases for s in SUFFIXES[self.kind]]


def _q(key, bases, kind, required, lo, hi) -> Quantity:
    factor = SUFFIXES[kind][DISPLAY_SUFFIX[kind]]
    return Quantity(key, tuple(bases), kind, required, lo * factor, hi * factor)


MAX_TIME_S = 1e10  # |t|: 317 years (a Unix time is 1.8e9 s); beyond, a time is not seconds

# Gaps in the time axis. Later stages (segment, identify) resample a log on its median
# interval, so a gap of G s costs G / median samples: one glitched Unix-time stamp in a 1 Hz
# log asks for 1.7e9 of them. A gap above the limit is refused (``max_gap`` raises it). The
# default accepts 1000 median intervals, and at least 10 min (a fast log's dropout); the
# shared logs' worst gap is 74 median intervals (a glider at the surface, 319 s).
GAP_MEDIANS = 1000.0
GAP_FLOOR_S = 600.0
QUANTITIES: dict[str, Quantity] = {
    q.key: q
    for q in (
        _q("t", ("t", "time"), "time", True, -MAX_TIME_S, MAX_TIME_S),
        _q("lat", ("lat", "latitude"), "angle", True, -90.0, 90.0),
        _q("lon", ("lon", "longitude", "lng"), "angle", True, -180.0, 180.0),
        _q("depth", ("depth",), "length", True, -20.0, 11000.0),
        _q("roll", ("roll", "phi"), "angle", True, -180.0, 180.0),
        _q("pitch", ("pitch", "theta"), "angle", True, -90.0, 90.0),
        _q("heading", ("heading", "yaw", "psi"), "angle", True, -360.0, 720.0),
        _q("u", ("u",), "speed", False, -10.0, 10.0),
        _q("v", ("v",), "speed", False, -10.0, 10.0),
        _q("w", ("w",), "speed", False, -10.0, 10.0),
        _q("vn", ("vn",), "speed", False, -10.0, 10.0),
        _q("ve", ("ve",), "speed", False, -10.0, 10.0),
        _q("vd", ("vd",), "speed", False, -10.0, 10.0),
        _q("p", ("p", "roll_rate"), "rate", False, -100.0, 100.0),
        _q("q", ("q", "pitch_rate"), "rate", False, -100.0, 100.0),
        _q("r", ("r", "yaw_rate"), "rate", False, -100.0, 100.0),
        _q("rudder", ("rudder",), "angle", False, -60.0, 60.0),
        _q("rudder_cmd", ("rudder_cmd",), "angle", False, -60.0, 60.0),
        _q("stern", ("stern",), "angle", False, -60.0, 60.0),
        _q("stern_cmd", ("stern_cmd",), "angle", False, -60.0, 60.0),
        _q("speed_cmd", ("speed_cmd",), "speed", False, -10.0, 10.0),
    )
}
REQUIRED = tuple(k for k, q in QUANTITIES.items() if q.required)
_BASE_INDEX = {b: q for q in QUANTITIES.values() for b in q.bases}


@dataclass
class ImportReport:
    """What ``read_trial_csv`` did: columns used and ignored, choices, drops, glitches."""

    source: str
    sha256: str
    rows_read: int = 0
    rows_kept: int = 0
    dropped: dict[str, int] = field(default_factory=dict)     # reason -> rows
    columns: dict[str, str] = field(default_factory=dict)     # quantity -> column used
    ignored: dict[str, str] = field(default_factory=dict)     # column -> why
    choices: list[str] = field(default_factory=list)
    derived: list[str] = field(default_factory=list)
    assumed: list[str] = field(default_factory=list)
    glitches: dict[str, int] = field(default_factory=dict)    # column -> values out of range
    filled: dict[str, int] = field(default_factory=dict)      # column -> empty values filled
    sampling: dict[str, Any] = field(default_factory=dict)
    stern_sign: int = 1

    @property
    def rows_dropped(self) -> int:
        return self.rows_read - self.rows_kept

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["rows_dropped"] = self.rows_dropped
        return d


# ---------------------------------------------------------------------------- names


def split_name(name: str) -> tuple[str, str | None]:
    """``'Heading_DEG '`` -> ``('heading', 'deg')``; a name without a known suffix -> (name, None)."""
    n = name.strip().lower()
    for sfx in _SUFFIXES_LONGEST_FIRST:
        if n.endswith("_" + sfx) and len(n) > len(sfx) + 1:
            return n[: -len(sfx) - 1], sfx
    return n, None


def match_name(name: str) -> tuple[Quantity, str] | None:
    """The quantity a column name gives and its unit suffix, or None."""
    base, sfx = split_name(name)
    if sfx is None:
        return None
    q = _BASE_INDEX.get(base)
    if q is None or _SUFFIX_KIND[sfx] != q.kind:
        return None
    return q, sfx


def parse_target(name: str, option: str) -> tuple[Quantity, str | None]:
    """The left side of ``--map``/``--range``: a column-style name (``vn_mps``) or a bare
    quantity (``vn``); returns the quantity and the suffix written (None if bare)."""
    n = name.strip().lower()
    if n in QUANTITIES:
        return QUANTITIES[n], None
    m = match_name(n)
    if m is None:
        known = ", ".join(q.canonical for q in QUANTITIES.values())
        raise UsageError(f"{option} {name}: not a known quantity (known: {known})")
    return m


# ---------------------------------------------------------------------------- reading


# A trial log is read whole: at most 512 MiB (26 times the largest shared log, 19.6 MB for
# 100 000 rows of 27 columns; the parsed rows take about ten times the file's size).
MAX_CSV_BYTES = 512 * 2**20


def _read_rows(path: Path) -> tuple[bytes, list[str], list[list[str]], list[int]]:
    from uuvgen.config.loader import read_bounded

    # a regular file or a pipe (``import /dev/stdin``); never a device such as /dev/zero
    raw = read_bounded(path, "a CSV file", InputError, limit=MAX_CSV_BYTES, pipes=True)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not a text (UTF-8) CSV file (byte {exc.start})") from None
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise InputError(f"{path}: empty file, expected a header row") from None
    except csv.Error as exc:
        raise InputError(f"{path}: row 1: {exc}") from None
    header = [h.strip() for h in header]
    try:
        every = list(reader)
    except csv.Error as exc:
        raise InputError(f"{path}: row {reader.line_num}: {exc}") from None
    if reader.line_num == len(every) + 1:      # one line per row: row k is line k + 2
        keep = [i for i, r in enumerate(every) if r and (len(r) > 1 or r[0].strip())]
        if len(keep) == len(every):
            return raw, header, every, list(range(2, len(every) + 2))
        return raw, header, [every[i] for i in keep], [i + 2 for i in keep]
    # quoted fields span lines: count them again, row by row
    reader = csv.reader(io.StringIO(text, newline=""))
    next(reader)
    rows: list[list[str]] = []
    lines: list[int] = []
    for row in reader:
        if row and (len(row) > 1 or row[0].strip()):
            rows.append(row)
            lines.append(reader.line_num)
    return raw, header, rows, lines


def _to_float(strings: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
    """Strings -> float array and a mask of text that is not a number (empty -> NaN)."""
    try:
        return np.array(strings, dtype=float), np.zeros(len(strings), dtype=bool)
    except ValueError:
        pass
    out = np.empty(len(strings))
    bad = np.zeros(len(strings), dtype=bool)
    for i, s in enumerate(strings):
        s = s.strip()
        if not s:
            out[i] = np.nan
            continue
        try:
            out[i] = float(s)
        except ValueError:
            out[i] = np.nan
            bad[i] = True
    return out, bad


def _fmt(v: float) -> str:
    return f"{v:g}"


def _range_text(q: Quantity, lo: float, hi: float) -> str:
    sfx = DISPLAY_SUFFIX[q.kind]
    f = SUFFIXES[q.kind][sfx]
    unit = {"mps": "m/s", "dps": "deg/s"}.get(sfx, sfx)
    return f"[{_fmt(lo / f)}, {_fmt(hi / f)}] {unit}"


# ---------------------------------------------------------------------------- the reader


Column = tuple[int, float, str]  # a quantity's column: (index, factor to SI, name in the header)


def read_trial_csv(
    path: str | Path,
    *,
    column_map: dict[str, str] | None = None,
    depth: float | None = None,
    stern_sign: int = 1,
    drop_invalid: bool = False,
    ranges: dict[str, tuple[float, float]] | None = None,
    max_gap: float | None = None,
) -> tuple[Trajectory, ImportReport]:
    """Read a trial log into a ``Trajectory`` (SI, heading in [0, 2 pi)) and a report.

    ``column_map``: quantity name (``vn_mps`` or ``vn``) -> column of the log.
    ``depth``: assumed constant depth (m) for a log without a depth column.
    ``stern_sign``: +1, or -1 for a vehicle whose positive stern plane pitches nose down.
    ``drop_invalid``: drop rows with invalid required values instead of failing.
    ``ranges``: quantity name -> (lo, hi) in the unit of that name's suffix (degrees etc.
    when bare), replacing the default range.
    ``max_gap``: the largest accepted interval between two time stamps, s (default: 1000
    median intervals, at least 600 s); a larger gap is an ``InputError`` naming the row.

    The phases run in this order, and the first that fails raises: options, ranges, column
    matching, required columns, field counts, conversion to SI, valid values, increasing
    time, gaps; then the optional columns (filled, glitches counted) and the assembly.
    """
    src = str(path)
    if stern_sign not in (1, -1):
        raise UsageError(f"--stern-sign must be 1 or -1 (got {stern_sign})")
    if max_gap is not None and not (math.isfinite(max_gap) and max_gap > 0):
        raise UsageError(f"max_gap must be a finite time > 0 s (got {max_gap:g} s)")
    raw, header, rows, lines = _read_rows(Path(path))
    rep = ImportReport(source=src, sha256=hashlib.sha256(raw).hexdigest(), stern_sign=stern_sign)
    rep.rows_read = len(rows)
    if not rows:
        raise InputError(f"{src}: no data rows after the header")
    lo_hi = _ranges(ranges)
    used = _match_columns(src, header, column_map, rep)
    _check_required(src, used, depth, rep)
    rows, lines = _drop_ragged(src, header, rows, lines, drop_invalid, rep)
    cols = list(zip(*rows, strict=True))
    values, text_bad = _convert(cols, used)
    values, line_no = _drop_invalid_values(src, cols, used, values, text_bad, np.asarray(lines),
                                           lo_hi, drop_invalid, rep)
    values, line_no = _increasing_time(src, used["t"][2], values, line_no, drop_invalid, rep)
    t = values["t"]
    rep.dropped = {k: v for k, v in rep.dropped.items() if v}
    rep.rows_kept = len(t)
    _check_gaps(src, used["t"][2], t, line_no, max_gap)
    _fill_optional(values, t, used, lo_hi, rep)
    traj = _build(values, t, depth, stern_sign, rep, used)
    return traj, rep


def _ranges(ranges: dict[str, tuple[float, float]] | None) -> dict[str, tuple[float, float]]:
    """Quantity -> valid (lo, hi) in SI: the table's, with ``ranges`` replacing some."""
    lo_hi = {k: (q.lo, q.hi) for k, q in QUANTITIES.items()}
    for name, (lo, hi) in (ranges or {}).items():
        q, sfx = parse_target(name, "--range")
        f = SUFFIXES[q.kind][sfx or DISPLAY_SUFFIX[q.kind]]
        if not lo < hi:
            raise UsageError(f"--range {name}: lower bound must be below the upper ({lo} >= {hi})")
        lo_hi[q.key] = (lo * f, hi * f)
    return lo_hi


def _match_columns(src: str, header: list[str], column_map: dict[str, str] | None,
                   rep: ImportReport) -> dict[str, Column]:
    """Quantity -> its column, by name and then by ``column_map``; the other columns are
    listed in ``rep.ignored``. Two columns giving one quantity is an ``InputError``."""
    lower = [h.lower() for h in header]
    by_name: dict[str, list[tuple[int, str]]] = {}
    for i, h in enumerate(header):
        m = match_name(h)
        if m is not None:
            by_name.setdefault(m[0].key, []).append((i, m[1]))
    for target, column in (column_map or {}).items():
        q, tsfx = parse_target(target, "--map")
        col = column.strip().lower()
        if col not in lower:
            raise UsageError(f"--map {target}={column}: {src} has no column {column!r}")
        i = lower.index(col)
        _, csfx = split_name(col)
        sfx = csfx if csfx is not None and _SUFFIX_KIND[csfx] == q.kind else tsfx
        if sfx is None:
            raise UsageError(
                f"--map {target}={column}: cannot tell the unit of {column!r}; "
                f"write the quantity with a unit suffix, e.g. {q.canonical}={column}")
        for j, _ in by_name.get(q.key, []):
            if j != i:
                rep.ignored[header[j]] = f"superseded by --map {target}={column}"
        by_name[q.key] = [(i, sfx)]
    used: dict[str, Column] = {}
    for key, found in by_name.items():
        if len(found) > 1:
            names = " and ".join(header[i] for i, _ in found)
            raise InputError(f"{src}: columns {names} both give {key}; "
                             f"choose one with --map {QUANTITIES[key].canonical}=COLUMN")
        i, sfx = found[0]
        used[key] = (i, SUFFIXES[QUANTITIES[key].kind][sfx], header[i])
    mapped_cols = {v[0] for v in used.values()}
    for i, h in enumerate(header):
        if i not in mapped_cols and h not in rep.ignored:
            rep.ignored[h] = "not a uuvgen quantity"
    return used


def _check_required(src: str, used: dict[str, Column], depth: float | None,
                    rep: ImportReport) -> None:
    """Every required quantity has a column (depth: or an assumed ``depth``, not both);
    records the columns used in ``rep.columns``."""
    if "depth" in used and depth is not None:
        raise UsageError(f"--depth: {src} has a depth column ({used['depth'][2]}); "
                         "--depth is for logs without one")
    for key in REQUIRED:
        if key in used or (key == "depth" and depth is not None):
            continue
        q = QUANTITIES[key]
        hint = ("; a surface or constant-depth run imports with --depth 0m" if key == "depth"
                else f" (accepted: {', '.join(q.accepted())}; or --map {q.canonical}=COLUMN)")
        raise InputError(f"{src}: missing required column {q.canonical}{hint}")
    rep.columns = {k: v[2] for k, v in used.items()}


def _drop_ragged(src: str, header: list[str], rows: list[list[str]], lines: list[int],
                 drop_invalid: bool, rep: ImportReport) -> tuple[list[list[str]], list[int]]:
    """The rows with as many fields as the header (another row is an ``InputError``, or
    dropped and counted with ``drop_invalid``), and their line numbers."""
    n_fields = len(header)
    lens = np.fromiter((len(r) for r in rows), dtype=np.int64, count=len(rows))
    bad_len = lens != n_fields
    if not bad_len.any():
        return rows, lines
    k = int(np.argmax(bad_len))
    if not drop_invalid:
        raise InputError(f"{src}: row {lines[k]}: {lens[k]} fields, the header has {n_fields}")
    rep.dropped["wrong number of fields"] = int(bad_len.sum())
    rows = [r for r, b in zip(rows, bad_len, strict=True) if not b]
    lines = [ln for ln, b in zip(lines, bad_len, strict=True) if not b]
    if not rows:
        raise InputError(f"{src}: no row has the header's {n_fields} fields")
    return rows, lines


def _convert(cols: list[tuple[str, ...]], used: dict[str, Column]
             ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Quantity -> its column as SI floats (empty and text -> NaN), and -> the mask of text."""
    values: dict[str, np.ndarray] = {}
    text_bad: dict[str, np.ndarray] = {}
    for key, (i, factor, _name) in used.items():
        v, bad = _to_float(cols[i])
        values[key] = v * factor if factor != 1.0 else v
        text_bad[key] = bad
    return values, text_bad


def _drop_invalid_values(src: str, cols: list[tuple[str, ...]], used: dict[str, Column],
                         values: dict[str, np.ndarray], text_bad: dict[str, np.ndarray],
                         line_no: np.ndarray, lo_hi: dict[str, tuple[float, float]],
                         drop_invalid: bool, rep: ImportReport) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The rows whose required values are numbers in range, and their line numbers.

    An invalid value, or text in an optional column, is an ``InputError`` naming the first
    such row; with ``drop_invalid`` the row is dropped and counted by reason (text in an
    optional column is left as NaN, to be filled)."""
    invalid = np.zeros(len(line_no), dtype=bool)
    problems: list[tuple[int, str]] = []       # (first bad row index, message)
    for key in REQUIRED:
        if key not in used:
            continue
        for k, msg, why, mask in _required_problems(key, cols, used[key], values[key],
                                                    text_bad[key], lo_hi[key]):
            problems.append((k, msg))
            rep.dropped[f"{used[key][2]}: {why}"] = int(mask.sum())
            invalid |= mask
    for key, bad in text_bad.items():           # optional columns: text is an error unless dropping
        if QUANTITIES[key].required or not bad.any():
            continue
        k = int(np.argmax(bad))
        col = used[key][2]
        if not drop_invalid:                # with drop_invalid: NaN, filled below
            problems.append((k, f"column {col}: expected a number, got "
                                f"{cols[used[key][0]][k].strip()!r}"))
    if problems and not drop_invalid:
        k, msg = min(problems, key=lambda x: x[0])
        raise InputError(f"{src}: row {line_no[k]}, {msg}")
    if invalid.any():                       # only reached with drop_invalid
        keep = ~invalid
        values = {k: v[keep] for k, v in values.items()}
        line_no = line_no[keep]
    if len(line_no) < 2:
        raise InputError(f"{src}: fewer than 2 valid rows remain")
    return values, line_no


def _required_problems(key: str, cols: list[tuple[str, ...]], column: Column, v: np.ndarray,
                       bad: np.ndarray, lo_hi: tuple[float, float]
                       ) -> list[tuple[int, str, str, np.ndarray]]:
    """The problems of a required column, as (first bad row index, message, reason, mask):
    text, a missing value (empty, NaN, inf), a value outside its range."""
    q, (i, factor, col) = QUANTITIES[key], column
    lo, hi = lo_hi
    with np.errstate(invalid="ignore"):
        missing = ~bad & ~np.isfinite(v)
        out = np.isfinite(v) & ((v < lo) | (v > hi))
    found = []
    for mask, why in ((bad, "not a number"), (missing, "missing value"),
                      (out, f"outside {_range_text(q, lo, hi)}")):
        if mask.any():
            k = int(np.argmax(mask))
            if why == "not a number":
                msg = f"expected a number, got {cols[i][k].strip()!r}"
            elif why == "missing value":
                got = cols[i][k].strip()
                msg = f"missing value ({got!r})" if got else "missing value (empty)"
            else:
                msg = f"{_fmt(v[k] / factor)} is {why}"
            found.append((k, f"column {col}: {msg}", why, mask))
    return found


def _increasing_time(src: str, col: str, values: dict[str, np.ndarray], line_no: np.ndarray,
                     drop_invalid: bool, rep: ImportReport) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """The rows whose time exceeds every earlier one, and their line numbers. A time that
    repeats or goes backwards is an ``InputError``, or dropped and counted with ``drop_invalid``."""
    t = values["t"]
    dt = np.diff(t)
    if not (dt <= 0).any():
        return values, line_no
    if not drop_invalid:
        k = int(np.argmax(dt <= 0)) + 1
        how = "repeats" if dt[k - 1] == 0 else "goes backwards"
        raise InputError(f"{src}: row {line_no[k]}, column {col}: time {how} "
                         f"({_fmt(t[k])} s after {_fmt(t[k - 1])} s at row {line_no[k - 1]})")
    prior_max = np.maximum.accumulate(np.concatenate([[-np.inf], t[:-1]]))
    keep = t > prior_max
    rep.dropped[f"{col}: time does not increase"] = int((~keep).sum())
    values = {k: v[keep] for k, v in values.items()}
    line_no = line_no[keep]
    if len(values["t"]) < 2:
        raise InputError(f"{src}: fewer than 2 valid rows remain")
    return values, line_no


def _check_gaps(src: str, col: str, t: np.ndarray, line_no: np.ndarray,
                max_gap: float | None) -> None:
    """Refuse a gap in the (increasing) time axis above ``max_gap`` or the default limit."""
    dt = np.diff(t)
    if not len(dt):
        return
    med = float(np.median(dt))
    limit = max_gap if max_gap is not None else max(GAP_FLOOR_S, GAP_MEDIANS * med)
    over = dt > limit
    if not np.isfinite(dt).all():  # t spans more than a float can hold
        over |= ~np.isfinite(dt)
    if not over.any():
        return
    k = int(np.argmax(over))
    why = ("max_gap" if max_gap is not None else
           f"{GAP_MEDIANS:g} x the median interval {_fmt(med)} s, at least {GAP_FLOOR_S:g} s: "
           "later stages resample on that interval")
    more = int(over.sum()) - 1
    raise InputError(
        f"{src}: row {line_no[k + 1]}, column {col}: time jumps {_fmt(dt[k])} s after "
        f"{_fmt(t[k])} s at row {line_no[k]}, more than the {_fmt(limit)} s accepted ({why})"
        + (f" [+{more} more]" if more > 0 else "")
        + "; a glitched time stamp? (max_gap, --max-gap, accepts larger gaps)")


def _fill_optional(values: dict[str, np.ndarray], t: np.ndarray, used: dict[str, Column],
                   lo_hi: dict[str, tuple[float, float]], rep: ImportReport) -> None:
    """Optional columns, in place: empty values filled by linear interpolation in time
    (counted in ``rep.filled``), values out of range counted as glitches (kept), and a
    column without any value dropped (listed in ``rep.ignored``)."""
    for key in list(values):
        q = QUANTITIES[key]
        if q.required:
            continue
        col = used[key][2]
        v = values[key]
        ok = np.isfinite(v)
        if not ok.any():
            del values[key]
            del rep.columns[key]
            rep.ignored[col] = "no values"
            rep.filled.pop(col, None)
            continue
        if not ok.all():
            rep.filled[col] = int((~ok).sum())
            values[key] = v = np.interp(t, t[ok], v[ok])
        lo, hi = lo_hi[key]
        n_out = int(((v < lo) | (v > hi)).sum())
        if n_out:
            rep.glitches[col] = n_out
    rep.filled = {k: v for k, v in rep.filled.items() if v}


# ---------------------------------------------------------------------------- assembly


def _sampling(t: np.ndarray) -> dict[str, Any]:
    dt = np.diff(t)
    med = float(np.median(dt))
    irregular = bool(np.max(np.abs(dt - med)) > max(1e-6, 1e-3 * med))
    return {
        "samples": int(len(t)),
        "duration_s": float(t[-1] - t[0]),
        "median_dt_s": med,
        "min_dt_s": float(dt.min()),
        "max_dt_s": float(dt.max()),
        "rate_hz": 1.0 / med,
        "irregular": irregular,
        "gaps": int((dt > 2.0 * med).sum()),
    }


def _build(values: dict[str, np.ndarray], t: np.ndarray, depth: float | None, stern_sign: int,
           rep: ImportReport, used: dict[str, Column]) -> Trajectory:
    """The trajectory of the checked columns (SI): position, attitude, the velocities (logged
    or derived), the body rates and the commands; every choice goes into ``rep`` and the attrs."""
    n = len(t)
    lat = values["lat"]
    lon = values["lon"]
    if depth is not None:
        z = np.full(n, float(depth))
        rep.assumed.append(f"depth = {depth:g} m throughout (no depth column; --depth)")
    else:
        z = values["depth"]
    roll, pitch = values["roll"], values["pitch"]
    heading = np.mod(values["heading"], 2 * np.pi)
    heading[heading >= 2 * np.pi] = 0.0
    att = np.column_stack([roll, pitch, heading])
    vel_n, vel_b = _velocities(values, t, z, att, depth, rep, used)
    rate_b = _body_rates(values, rep, used)
    commands = _commands(values, t, stern_sign, rep, used)
    rep.sampling = _sampling(t)
    nav = Nav(t=t, lat=lat, lon=lon, depth=z, att=att, vel_n=vel_n, vel_b=vel_b, rate_b=rate_b)
    return Trajectory(nav=nav, imu=None, commands=commands, attrs=_attrs(rep, stern_sign))


def _velocities(values: dict[str, np.ndarray], t: np.ndarray, z: np.ndarray, att: np.ndarray,
                depth: float | None, rep: ImportReport, used: dict[str, Column]
                ) -> tuple[np.ndarray, np.ndarray]:
    """(vel_n, vel_b): both as logged; one logged and the other through the attitude; neither
    logged, vel_n from lat/lon/depth by central differences and vel_b through the attitude."""
    from uuvgen.nav.earth import radii
    from uuvgen.nav.rotation import apply, apply_t, dcm_nb

    c = dcm_nb(att)
    has_b = "u" in values
    has_n = "vn" in values or "ve" in values
    if has_n and not ("vn" in values and "ve" in values):
        have, lack = ("vn", "ve") if "vn" in values else ("ve", "vn")
        raise InputError(f"{rep.source}: {used[have][2]} without {QUANTITIES[lack].canonical}: "
                         "NED velocity needs both (or --map one)")
    vel_b = _logged_body_velocity(values, len(t), rep, used)
    vel_n = _logged_ned_velocity(values, t, z, depth, rep) if has_n else None
    if vel_n is None and vel_b is not None:
        vel_n = apply(c, vel_b)
        rep.derived.append("vel_n from the body velocity and the attitude (C_b^n vel_b)")
    if vel_n is None:
        lat, lon = values["lat"], values["lon"]
        r_m, r_n = radii(lat)
        h = -z
        vn = np.gradient(lat, t) * (r_m + h)
        ve = np.gradient(np.unwrap(lon), t) * (r_n + h) * np.cos(lat)
        vd = np.gradient(z, t)
        vel_n = np.column_stack([vn, ve, vd])
        rep.derived.append("vel_n from lat/lon/depth (central differences, WGS84 radii): "
                           "no velocity columns")
    if vel_b is None:
        vel_b = apply_t(c, vel_n)
        rep.derived.append("vel_b from vel_n and the attitude (C_n^b vel_n)")
    if has_b and has_n:
        rep.choices.append("both body and NED velocities logged: both kept")
    return vel_n, vel_b


def _logged_body_velocity(values: dict[str, np.ndarray], n: int, rep: ImportReport,
                          used: dict[str, Column]) -> np.ndarray | None:
    """The logged body velocity (u, with v and w taken as 0 when not logged), or None
    without u (then v and w are ignored)."""
    if "u" in values:
        missing = [k for k in ("v", "w") if k not in values]
        if missing:
            rep.assumed.append(f"body {', '.join(missing)} = 0 m/s (not logged)")
        return np.column_stack([values.get(k, np.zeros(n)) for k in ("u", "v", "w")])
    if "v" in values or "w" in values:
        for k in ("v", "w"):
            if k in values:
                rep.ignored[used[k][2]] = "body velocity without u_mps"
                del rep.columns[k]
    return None


def _logged_ned_velocity(values: dict[str, np.ndarray], t: np.ndarray, z: np.ndarray,
                         depth: float | None, rep: ImportReport) -> np.ndarray:
    """The logged NED velocity (vn, ve; vd from the depth series when not logged, 0 with an
    assumed depth)."""
    if "vd" in values:
        vd = values["vd"]
    else:
        vd = np.zeros(len(t)) if depth is not None else np.gradient(z, t)
        rep.derived.append("vel_n down from the depth series (central differences)"
                           if depth is None else "vel_n down = 0 m/s (assumed depth)")
    return np.column_stack([values["vn"], values["ve"], vd])


def _body_rates(values: dict[str, np.ndarray], rep: ImportReport,
                used: dict[str, Column]) -> np.ndarray | None:
    """The body rates (p, q, r), or None unless all three are logged."""
    present = [k for k in ("p", "q", "r") if k in values]
    if len(present) == 3:
        return np.column_stack([values[k] for k in ("p", "q", "r")])
    if present:
        for k in present:
            rep.ignored[used[k][2]] = "rate_b needs p, q and r"
            del rep.columns[k]
        rep.choices.append(f"rate_b not stored: only {', '.join(used[k][2] for k in present)} logged")
    return None


def _commands(values: dict[str, np.ndarray], t: np.ndarray, stern_sign: int, rep: ImportReport,
              used: dict[str, Column]) -> Commands | None:
    """Rudder and stern (the deflection where logged, else the command; stern sign applied)
    and the speed command, or None when none is logged."""
    cmds: dict[str, np.ndarray] = {}
    for name in ("rudder", "stern"):
        meas, cmd = name in values, f"{name}_cmd" in values
        if meas and cmd:
            rep.choices.append(f"{name}: deflection {used[name][2]} used, command "
                               f"{used[name + '_cmd'][2]} ignored")
            rep.ignored[used[name + "_cmd"][2]] = f"{name} deflection {used[name][2]} used instead"
            del rep.columns[name + "_cmd"]
        if meas or cmd:
            cmds[name] = values[name] if meas else values[f"{name}_cmd"]
    if "stern" in cmds and stern_sign == -1:
        cmds["stern"] = -cmds["stern"]
        rep.choices.append("stern plane sign flipped (--stern-sign -1): positive = nose up")
    if "speed_cmd" in values:
        cmds["speed"] = values["speed_cmd"]
    return Commands(t=t.copy(), **cmds) if cmds else None


def _attrs(rep: ImportReport, stern_sign: int) -> dict[str, Any]:
    """The trajectory's attrs: the source, the sampling, and the report's choices."""
    return {
        "source_file": Path(rep.source).name,
        "source_sha256": rep.sha256,
        "source_columns": json.dumps(rep.columns),
        "sampling": json.dumps(rep.sampling),
        "sampling_irregular": rep.sampling["irregular"],
        "sampling_median_dt": rep.sampling["median_dt_s"],
        "assumed": json.dumps(rep.assumed),
        "derived": json.dumps(rep.derived),
        "choices": json.dumps(rep.choices),
        "stern_sign": stern_sign,
        "import_report": json.dumps(rep.to_dict()),
    }
