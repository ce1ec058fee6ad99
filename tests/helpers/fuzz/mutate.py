"""Seeded mutators for the fuzz campaign: YAML (structural and text), trial CSV, HDF5.

Each mutator takes a ``random.Random`` and returns the mutated content plus a description
that is enough to rebuild the case by hand. Everything depends only on the generator's
state, so a (seed, case index) pair always gives the same case.
"""

from __future__ import annotations

import copy
import os
import random
from pathlib import Path
from typing import Any

import yaml

# --------------------------------------------------------------------------- base inputs
# The review's Appendix A0: a 20-s, 10 Hz, five-segment mission using every segment kind; the
# Table 2 vehicle plus speed-scaled gains, trim and recovery; an IMU using every error term.

MISSION: dict[str, Any] = {
    "schema_version": 1, "name": "fuzz", "vehicle": "vehicle.yaml", "imu": "imu.yaml",
    "rate": "10 Hz", "seed": 0, "gravity": "constant",
    "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "89.25 deg",
              "speed": "0 m/s"},
    "segments": [
        {"duration": "5 s", "speed": "2.5 m/s"},
        {"duration": "5 s", "rudder": "10 deg"},
        {"duration": "4 s", "yaw_rate": "0.2 deg/s"},
        {"duration": "3 s", "pitch": "-1 deg", "note": "dive"},
        {"duration": "3 s", "stern": "5 deg"},
    ],
}
VEHICLE: dict[str, Any] = {
    "schema_version": 1, "name": "paper-table2",
    "surge": {"zeta": 1.1098, "omega_n": "0.1017 rad/s"},
    "yaw": {"gain": "1.2197 deg/s/rad", "zeta": 0.4231, "omega_n": "1.2350 rad/s",
            "gain_speed_exponent": 1.5, "gain_reference_speed": "2 m/s"},
    "roll": {"zeta": 0.6183, "omega_n": "0.0299 rad/s",
             "recovery": {"decay": "0.018487 1/s", "zeta": 0.6183, "omega_n": "0.0299 rad/s"},
             "trim": "0.1 deg/(m/s)^2"},
    "pitch": {"gain": "1.2839 deg/rad", "zeta": 0.6926, "omega_n": "0.0656 rad/s"},
}
IMU: dict[str, Any] = {
    "schema_version": 1, "name": "fuzz-imu", "source": "fuzz",
    "gyro": {"bias": "0.001 deg/h", "arw": "0.15 deg/sqrt(h)", "bias_instability": "2 deg/h",
             "correlation_time": "100 s", "rrw": "0.01 deg/h/sqrt(h)",
             "scale_factor": ["150 ppm", "-150 ppm", "150 ppm"], "misalignment": "10 arcsec",
             "bias_repeatability": "1 deg/h"},
    "accel": {"bias": "100 ug", "vrw": "10 ug/sqrt(Hz)", "bias_instability": "3.6 ug",
              "correlation_time": "100 s", "arrw": "1 ug/sqrt(s)", "scale_factor": "300 ppm",
              "misalignment": ["5 arcsec", "5 arcsec", "5 arcsec"], "bias_repeatability": "1 mg"},
}
BASES = {"mission": MISSION, "vehicle": VEHICLE, "imu": IMU}
FILES = {"mission": "mission.yaml", "vehicle": "vehicle.yaml", "imu": "imu.yaml"}


def dump(doc: Any) -> str:
    """Block-style YAML; a ``@@NEST<n>@@`` placeholder becomes flow nesting n levels deep
    (alternating sequences and mappings), which PyYAML's own dumper could not write."""
    import re

    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=10**9)

    def nest(mt):
        n = int(mt.group(1))
        opens = "".join("[" if i % 2 == 0 else "{a: " for i in range(n))
        closes = "".join("]" if i % 2 == 0 else "}" for i in reversed(range(n)))
        return opens + "1" + closes

    return re.sub(r"'?@@NEST(\d+)@@'?", nest, text)


# Fields whose scale sets the job's size (samples = duration x rate). Scaling them up by
# 1e2..1e20 gives a valid but long job (the review's "just long jobs"), not a defect, so the
# magnitude mutations never do that to them.
SIZE_FIELDS = {"rate", "duration"}

# --------------------------------------------------------------------------- YAML structural

ODD_KEYS = ["ünïcödé", "", "k" * 10_000, 7, None, "a\nb", "schema_version2", " name", "NAME",
            "\u200b", "x" * 300]
BOMBS = ["9**9**9 deg", "10**10**10 s", "2**2**2**2**2**2 m", "9**9**9**9 m/s", "(10**10)**10**10 Hz"]
ODD_VALUES: list[Any] = [
    None, True, False, [], {}, [1, 2], {"a": 1}, "", " ", "abc", "5 kg", "5 furlong/fortnight",
    "nan", "NaN m", "inf", "-inf deg", "1e309 m", "-1e309 s", "٣ m", "3\u00a0m", "3\u200bm",
    "1/0 m", "0/0 deg", "2**0.5 m", "(1 m) * 3", "3 m m", "3 m/s/s/s", "1e-400 Hz", "-0 s",
    9223372036854775808, -9223372036854775809, 10**30, 1e308, -1e308, 5e-324, float("nan"),
    float("inf"), "x" * 2000, "0x10 m", "1_000 m", "+5 deg", ".5 deg", "5.", "e5 m", "deg",
    "5 DEG", "5 Deg", "5 degree", "5 degrees", "5 °", "5°", "5 rad/s2", "True", "yes", "~",
]
PATHS = ["somedir", "/dev/zero", "/dev/null", "/proc/self/mem", "mission.yaml", "missing.yaml",
         "sub/../missing.yaml", "~/vehicle.yaml", "n" * 5000, "loop.yaml", "fifo.yaml",
         "dangling.yaml", "", "vehicle.yaml\x00x", "/", "."]


def _leaves(doc: Any, prefix: tuple = ()) -> list[tuple]:
    out = []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out.append(prefix + (k,))
            out.extend(_leaves(v, prefix + (k,)))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out.append(prefix + (i,))
            out.extend(_leaves(v, prefix + (i,)))
    return out


def _get(doc, path):
    for p in path:
        doc = doc[p]
    return doc


def _set(doc, path, value):
    _get(doc, path[:-1])[path[-1]] = value


def _scaled(value: Any, factor: float) -> Any:
    """``value`` (a number, or "number unit") times ``factor``; None if it is neither."""
    if isinstance(value, bool):
        return None
    if isinstance(value, int | float):
        return value * factor
    if isinstance(value, str):
        head, _, unit = value.partition(" ")
        try:
            x = float(head)
        except ValueError:
            return None
        return f"{x * factor!r} {unit}".strip()
    return None


def structural(rng: random.Random, which: str) -> tuple[Any, list[str], list[str]]:
    """Mutate the parsed ``which`` document 1-3 times. Returns (doc, descriptions, setups)."""
    doc = copy.deepcopy(BASES[which])
    descs: list[str] = []
    setups: list[str] = []
    for _ in range(rng.choice((1, 1, 1, 2, 3))):
        leaves = _leaves(doc) if isinstance(doc, dict | list) else []
        kind = rng.choice(["delete", "add", "odd", "odd", "odd", "magnitude", "magnitude", "nest",
                           "swap", "schema", "segments", "path", "bomb", "junk"])
        if not leaves:
            kind = "replace_doc"
        if kind in ("schema", "segments", "path") and not isinstance(doc, dict):
            continue
        if kind == "delete":
            path = rng.choice(leaves)
            parent = _get(doc, path[:-1])
            if isinstance(parent, dict):
                del parent[path[-1]]
            else:
                parent.pop(path[-1])
            descs.append(f"delete {path}")
        elif kind == "add":
            containers = ([()] if isinstance(doc, dict) else []) + [
                p for p in leaves if isinstance(_get(doc, p), dict)]
            if not containers:
                continue
            path = rng.choice(containers)
            key = rng.choice(ODD_KEYS)
            _get(doc, path)[key] = rng.choice(["1 m", 1, None, "x"])
            descs.append(f"add key {key!r:.40} at {path}")
        elif kind == "odd":
            path = rng.choice(leaves)
            value = rng.choice(ODD_VALUES)
            _set(doc, path, value)
            descs.append(f"set {path} = {value!r:.60}")
        elif kind == "magnitude":
            numeric = [p for p in leaves if _scaled(_get(doc, p), 1.0) is not None]
            if not numeric:
                continue
            path = rng.choice(numeric)
            size = bool(SIZE_FIELDS & {str(p) for p in path})
            factors = [-1.0, 0.0, 1e-300, 1e-6, 1e300, -1e300]
            if not size:
                factors += [1e6, 1e30]
            f = rng.choice(factors)
            old = _get(doc, path)
            _set(doc, path, _scaled(old, f))
            descs.append(f"scale {path}: {old!r} x {f:g} -> {_get(doc, path)!r}")
        elif kind == "nest":
            path = rng.choice(leaves)
            depth = rng.choice([10, 100, 400, 500, 600, 1000, 1500])
            _set(doc, path, f"@@NEST{depth}@@")
            descs.append(f"set {path} = nested {depth} deep")
        elif kind == "swap":
            path = rng.choice(leaves)
            old = _get(doc, path)
            new = list(old.values()) if isinstance(old, dict) else (
                {str(i): v for i, v in enumerate(old)} if isinstance(old, list) else [old])
            _set(doc, path, new)
            descs.append(f"swap container at {path}")
        elif kind == "schema":
            v = rng.choice([0, 2, -1, "1", 1.0, 1.5, None, [1], "v1", 10**20, True])
            doc["schema_version"] = v
            descs.append(f"schema_version = {v!r}")
        elif kind == "segments" and which == "mission":
            n = rng.choice([0, 1, 2, 50, 300, 1000])  # ~2 ms a segment: 20 000 is a long job
            doc["segments"] = [{"duration": "1 s", "rudder": f"{(i % 7) - 3} deg"} for i in range(n)]
            descs.append(f"{n} segments of 1 s")
        elif kind == "path" and which == "mission":
            key = rng.choice(["vehicle", "imu"])
            p = rng.choice(PATHS)
            doc[key] = p
            setups.append("special-paths")
            descs.append(f"{key}: {p!r:.60}")
        elif kind == "bomb":
            strings = [p for p in leaves if isinstance(_get(doc, p), str) and " " in _get(doc, p)]
            if not strings:
                continue
            path = rng.choice(strings)
            b = rng.choice(BOMBS)
            _set(doc, path, b)
            descs.append(f"set {path} = {b!r}")
        elif kind == "junk":
            path = rng.choice(leaves)
            n = rng.choice([2_000, 10_000, 30_000, 100_000])
            v = rng.choice(["x", "1", "m", "*", "("]) * n
            _set(doc, path, v)
            descs.append(f"set {path} = {v[0]!r} x {n}")
        else:
            doc = rng.choice([None, [], "text", 5, [doc]])
            descs.append(f"document replaced by {type(doc).__name__}")
    return doc, descs, setups


# --------------------------------------------------------------------------- YAML text


def _alias_bomb(levels: int, fan: int = 9) -> str:
    lines = ["a0: &a0 [lol]"]
    for i in range(1, levels):
        refs = ", ".join(f"*a{i - 1}" for _ in range(fan))
        lines.append(f"a{i}: &a{i} [{refs}]")
    return "\n".join(lines) + "\n"


def text(rng: random.Random, which: str) -> tuple[bytes, str]:
    """A text mutation of the block-style YAML of ``which``."""
    base = dump(BASES[which])
    raw = base.encode()
    kind = rng.choice(["empty", "nonmapping", "garbage", "flips", "truncate", "tabs", "crlf", "bom",
                       "utf16", "latin1", "nul", "controls", "flow_deep", "block_deep", "alias",
                       "duplicate", "merge", "tag", "two_docs", "directive", "unhashable",
                       "comment", "many_keys", "quoting"])
    if kind == "empty":
        return rng.choice([b"", b"\n", b"   \n", b"# only a comment\n"]), "empty file"
    if kind == "nonmapping":
        t = rng.choice(["- a\n- b\n", "42\n", "null\n", "'text'\n", "[1, 2]\n", "~\n", "!!set {a}\n"])
        return t.encode(), f"non-mapping document {t!r}"
    if kind == "garbage":
        n = rng.choice([1, 100, 10_000, 100_000])
        return bytes(rng.getrandbits(8) for _ in range(n)), f"{n} random bytes"
    if kind == "flips":
        b = bytearray(raw)
        k = rng.randint(1, 10)
        for _ in range(k):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        return bytes(b), f"{k} random bit flips"
    if kind == "truncate":
        i = rng.randrange(len(raw))
        return raw[:i], f"truncated at byte {i}"
    if kind == "tabs":
        return base.replace("  ", "\t", rng.randint(1, 3)).encode(), "tabs for indentation"
    if kind == "crlf":
        return base.replace("\n", "\r\n").encode(), "CRLF line ends"
    if kind == "bom":
        return b"\xef\xbb\xbf" + raw, "UTF-8 BOM"
    if kind == "utf16":
        return base.encode("utf-16"), "UTF-16 with BOM"
    if kind == "latin1":
        return (base + "note: caf\u00e9\n").encode("latin-1"), "latin-1 byte in an extra key"
    if kind == "nul":
        i = rng.randrange(len(raw))
        return raw[:i] + b"\x00" + raw[i:], f"NUL byte at {i}"
    if kind == "controls":
        c = rng.choice(["\u202e", "\u200f", "\x1b[31m", "\x07", "\u2028", "\ufeff", "\x85"])
        i = rng.randrange(len(base))
        return (base[:i] + c + base[i:]).encode(), f"control {c!r} at char {i}"
    if kind == "flow_deep":
        n = rng.choice([100, 400, 500, 1000, 5000, 50_000])
        return (base + "extra: " + "[" * n + "]" * n + "\n").encode(), f"flow nesting {n} deep (extra key)"
    if kind == "block_deep":
        n = rng.choice([100, 500, 1000, 3000])
        lines = [" " * i + f"k{i}:" for i in range(n)] + [" " * n + "1"]
        body = "\n".join(lines[:-2] + [lines[-2] + " 1"])
        return (base + "deep:\n" + "\n".join(" " + ln for ln in body.splitlines()) + "\n").encode(), \
            f"block mapping nesting {n} deep (extra key)"
    if kind == "alias":
        levels = rng.choice([6, 8, 10])
        key = rng.choice(list(BASES[which])[:3] + ["extra"])
        bomb = _alias_bomb(levels)
        doc = base + "_bomb:\n" + "".join("  " + ln + "\n" for ln in bomb.splitlines())
        doc += f"{key}_alias: *a{levels - 1}\n"
        return doc.encode(), f"billion-laughs {levels} levels x 9 on {key}_alias"
    if kind == "duplicate":
        key = rng.choice([k for k in BASES[which] if k != "segments"])
        val = rng.choice(["1 Hz", "2", "x", "null", "[1]"])
        return (base + f"{key}: {val}\n").encode(), f"duplicate key {key}: {val}"
    if kind == "merge":
        return (base + "defaults: &d {x: 1}\nmerged:\n  <<: *d\n  y: 2\n").encode(), "merge key"
    if kind == "tag":
        t = rng.choice(["!!python/object/apply:os.system ['true']", "!!python/name:os.system",
                        "!!binary aGVsbG8=", "!custom 5", "!!timestamp 2001-12-14", "!!float 5 m",
                        "!!int x", "!!bool maybe", "!!timestamp 2001-13-45", "!!binary ???"])
        return (base + f"extra: {t}\n").encode(), f"tag {t}"
    if kind == "two_docs":
        return (base + "---\n" + base).encode(), "two documents"
    if kind == "directive":
        return ("%YAML 1.1\n---\n" + base).encode(), "%YAML directive"
    if kind == "unhashable":
        return (base + "? [a, b]\n: 1\n").encode(), "unhashable (list) key"
    if kind == "comment":
        return (base + "# " + "c" * 1_000_000 + "\n").encode(), "1 MB comment"
    if kind == "many_keys":
        return (base + "".join(f"k{i}: {i}\n" for i in range(20_000))).encode(), "20 000 unknown keys"
    # quoting / spacing
    return base.replace(": ", ":  ").replace("'", '"').encode(), "spacing and quoting"


def special_paths(directory: Path) -> None:
    """The odd things a mission's vehicle/imu key may name (see PATHS)."""
    (directory / "somedir").mkdir(exist_ok=True)
    for name, target in (("loop.yaml", "loop.yaml"), ("dangling.yaml", "nowhere.yaml")):
        if not os.path.lexists(directory / name):
            os.symlink(target, directory / name)
    if not os.path.lexists(directory / "fifo.yaml"):
        os.mkfifo(directory / "fifo.yaml")


# --------------------------------------------------------------------------- CSV

TIME_KINDS = ("gap", "scale", "first", "glitch_last")


def csv_mutation(rng: random.Random, text_: str) -> tuple[bytes, list[str], str, bool]:
    """Mutate a trial CSV. Returns (bytes, extra import options, description, interesting):
    ``interesting`` marks the mutations whose imported file later commands must also survive."""
    lines = text_.splitlines()
    header = lines[0].split(",")
    rows = [ln.split(",") for ln in lines[1:]]
    col = {name: i for i, name in enumerate(header)}
    opts: list[str] = []
    kind = rng.choice(["header", "missing", "unit", "time_order", "time", "time", "time", "value",
                       "rows", "delimiter", "encoding", "damage", "huge", "edge", "options", "reduced"])

    def render(h=header, r=rows, sep=",", nl="\n"):
        return (nl.join([sep.join(h)] + [sep.join(x) for x in r]) + nl).encode()

    if kind == "header":
        h = list(header)
        i = rng.randrange(len(h))
        new = rng.choice([h[i].upper(), " " + h[i], h[i] + " ", h[0], "", "a\x00b", "a\nb", "\u202ex",
                          "h" * 100_000, h[i] + h[i]])
        h[i] = new
        if rng.random() < 0.2:
            return render(r=rows), opts, "no header row", False
        return render(h=h), opts, f"column {i} renamed to {new!r:.40}", False
    if kind == "missing":
        name = rng.choice(["t_s", "lat_deg", "lon_deg", "depth_m", "heading_deg", "u_mps", "roll_deg",
                           "pitch_deg", "r_dps"])
        i = col[name]
        h = header[:i] + header[i + 1:]
        r = [x[:i] + x[i + 1:] for x in rows]
        if name == "depth_m" and rng.random() < 0.5:
            opts += ["--depth", "10 m"]
        return render(h=h, r=r), opts, f"column {name} removed {' '.join(opts)}", False
    if kind == "unit":
        name, new = rng.choice([("t_s", "t_ms"), ("lat_deg", "lat_rad"), ("depth_m", "depth_ft"),
                                ("p_dps", "p_rps"), ("heading_deg", "heading_rad"), ("u_mps", "u_kn")])
        h = [new if x == name else x for x in header]
        return render(h=h), opts, f"column {name} renamed {new}", True
    if kind == "time_order":
        r = [list(x) for x in rows]
        how = rng.choice(["swap", "duplicate", "constant", "reversed"])
        t = col["t_s"]
        if how == "swap":
            i = rng.randrange(len(r) - 1)
            r[i][t], r[i + 1][t] = r[i + 1][t], r[i][t]
        elif how == "duplicate":
            i = rng.randrange(1, len(r))
            r[i][t] = r[i - 1][t]
        elif how == "constant":
            for x in r:
                x[t] = "5.0"
        else:
            r = r[::-1]
        if rng.random() < 0.5:
            opts.append("--drop-invalid")
        return render(r=r), opts, f"time {how} {' '.join(opts)}", True
    if kind == "time":
        r = [list(x) for x in rows]
        t = col["t_s"]
        how = rng.choice(TIME_KINDS)
        if how == "gap":
            i = rng.randrange(1, len(r))
            g = rng.choice([1e3, 1e6, 1e12, 1e300])  # a one-day gap is a long job, not a defect
            for x in r[i:]:
                x[t] = repr(float(x[t]) + g)
            desc = f"time gap of {g:g} s after data row {i}"
        elif how == "scale":
            f = rng.choice([1e-300, 1e-9, 1e6, 1e300])
            for x in r:
                x[t] = repr(float(x[t]) * f)
            desc = f"time scaled by {f:g}"
        elif how == "first":
            v = rng.choice([-1e308, -1e300, -1e6])
            r[0][t] = repr(v)
            desc = f"first time = {v:g}"
        else:
            r[-1][t] = "1700000000"
            desc = "last row's t_s = 1700000000 (a Unix-time glitch)"
        return render(r=r), opts, desc, True
    if kind == "value":
        r = [list(x) for x in rows]
        i, j = rng.randrange(len(r)), rng.randrange(len(header))
        v = rng.choice(["nan", "", "text", "1,5", "0x10", "٣", "inf", "-inf", "1e400", " 5 ", '"5"'])
        r[i][j] = v
        if rng.random() < 0.4:
            opts.append("--drop-invalid")
        return render(r=r), opts, f"row {i + 2} column {header[j]} = {v!r} {' '.join(opts)}", False
    if kind == "rows":
        n = rng.choice([0, 1, 2, 3])
        return render(r=rows[:n]), opts, f"{n} data rows", True
    if kind == "delimiter":
        sep = rng.choice([";", "\t", "|", " "])
        return render(sep=sep), opts, f"delimiter {sep!r}", False
    if kind == "encoding":
        how = rng.choice(["bom", "crlf", "cr", "lfcr", "utf16", "latin1", "nul"])
        if how == "bom":
            return b"\xef\xbb\xbf" + render(), opts, "UTF-8 BOM", False
        if how in ("crlf", "cr", "lfcr"):
            nl = {"crlf": "\r\n", "cr": "\r", "lfcr": "\n\r"}[how]
            return render(nl=nl), opts, f"line ends {nl!r}", False
        if how == "utf16":
            return render().decode().encode("utf-16"), opts, "UTF-16", False
        if how == "latin1":
            h = list(header)
            h[-1] = "caf\u00e9"
            return render(h=h).decode().encode("latin-1"), opts, "latin-1 header byte", False
        b = render()
        i = rng.randrange(len(b))
        return b[:i] + b"\x00" + b[i:], opts, f"NUL at byte {i}", False
    if kind == "damage":
        b = render()
        how = rng.choice(["truncate", "garbage", "blank", "comment", "quote", "fields", "bigfield"])
        if how == "truncate":
            i = rng.randrange(len(b))
            return b[:i], opts, f"truncated at byte {i}", True
        if how == "garbage":
            i = rng.randrange(1, len(rows))
            r = rows[:i] + [["\x01\x02garbage"]] + rows[i:]
            return render(r=r), opts, f"garbage line after row {i}", False
        if how == "blank":
            return render().replace(b"\n", b"\n\n", 3), opts, "blank lines", False
        if how == "comment":
            return b"# a comment\n" + render(), opts, "comment line", False
        if how == "quote":
            r = [list(x) for x in rows]
            r[5][1] = '"30.6'
            return render(r=r), opts, "unterminated quote in row 7", False
        if how == "fields":
            r = [list(x) for x in rows]
            r[9] = r[9][:5]
            return render(r=r), opts, "row 11 has 5 fields", False
        r = [list(x) for x in rows]
        r[3][-1] = "9" * 200_000
        return render(r=r), opts, "200 kB field", False
    if kind == "huge":
        name = rng.choice(["p_dps", "q_dps", "r_dps", "vd_mps", "u_mps", "v_mps", "rudder_deg", "rpm"])
        v = rng.choice(["1e30", "1e300", "-1e308", "1e308"])
        r = [list(x) for x in rows]
        for x in r:
            x[col[name]] = v
        return render(r=r), opts, f"{name} = {v} everywhere", True
    if kind == "edge":
        name, v = rng.choice([("lat_deg", "90"), ("lat_deg", "90.0001"), ("lon_deg", "180"),
                              ("lon_deg", "-180.5"), ("depth_m", "-0.5"), ("depth_m", "12000"),
                              ("pitch_deg", "90"), ("roll_deg", "-180.1"), ("heading_deg", "360"),
                              ("heading_deg", "-720")])
        r = [list(x) for x in rows]
        i = rng.randrange(len(r))
        r[i][col[name]] = v
        return render(r=r), opts, f"row {i + 2} {name} = {v}", False
    if kind == "reduced":
        how = rng.choice(["required", "still", "vn_only", "jitter"])
        r = [list(x) for x in rows]
        h = list(header)
        if how == "required":
            keep = [col[n] for n in ("t_s", "lat_deg", "lon_deg", "depth_m", "roll_deg", "pitch_deg",
                                     "heading_deg")]
            h = [header[i] for i in keep]
            r = [[x[i] for i in keep] for x in r]
        elif how == "still":
            for x in r:
                for n in ("lat_deg", "lon_deg", "north_m", "east_m", "depth_m"):
                    x[col[n]] = rows[0][col[n]]
                for n in ("u_mps", "v_mps", "w_mps", "vn_mps", "ve_mps", "vd_mps", "speed_mps"):
                    x[col[n]] = "0"
        elif how == "vn_only":
            i = col["ve_mps"]
            h = header[:i] + header[i + 1:]
            r = [x[:i] + x[i + 1:] for x in r]
        else:
            for k, x in enumerate(r):
                x[col["t_s"]] = repr(k + rng.uniform(-0.3, 0.3))
        return render(h=h, r=r), opts, f"reduced: {how}", True
    opt = rng.choice([["--map", "heading=heading_deg"], ["--map", "heading=nope"], ["--map", "bogus"],
                      ["--map", "depth=lat_deg"], ["--range", "depth=0:5"], ["--range", "depth=5:0"],
                      ["--range", "lat=a:b"], ["--range", "heading=-1e308:1e308"], ["--stern-sign", "-1"],
                      ["--stern-sign", "2"], ["--stern-sign", "0"], ["--depth", "10 m"], ["--depth", "x"],
                      ["--depth", "-1e300 m"], ["--drop-invalid"]])
    return render(), opt, f"options {' '.join(opt)}", False


# --------------------------------------------------------------------------- HDF5


def h5_mutation(rng: random.Random, src: Path, dst: Path) -> str:
    """Copy the artefact ``src`` to ``dst`` with one mutation; returns its description."""
    import h5py
    import numpy as np

    data = src.read_bytes()
    kind = rng.choice(["version", "version", "kind", "format", "shape", "shape", "shape", "dtype",
                       "dtype", "values", "missing", "attrs", "json", "imu_dataset", "bytes"])
    if kind == "bytes":
        how = rng.choice(["zero", "truncate512", "truncate", "random", "flip", "csv"])
        if how == "zero":
            dst.write_bytes(b"")
        elif how == "truncate512":
            dst.write_bytes(data[:512])
        elif how == "truncate":
            frac = rng.choice([0.1, 0.5, 0.99])
            dst.write_bytes(data[: int(len(data) * frac)])
            how = f"truncated to {frac:.0%}"
        elif how == "random":
            dst.write_bytes(bytes(rng.getrandbits(8) for _ in range(50_000)))
        elif how == "flip":
            b = bytearray(data)
            for i in range(0, len(b), 997):
                b[i] ^= 0xFF
            dst.write_bytes(bytes(b))
            how = "every 997th byte flipped"
        else:
            dst.write_bytes(b"t_s,lat_deg\n0,30\n")
            how = "a CSV named .h5"
        return f"file bytes: {how}"
    dst.write_bytes(data)
    with h5py.File(dst, "r+") as f:
        datasets: list[str] = []
        f.visititems(lambda n, o: datasets.append(n) if isinstance(o, h5py.Dataset) else None)
        if kind == "version":
            v = rng.choice(["abc", "1", np.array([1, 1]), 1.5, 2, -1, 0, b"1", 2**40])
            f.attrs["format_version"] = v
            return f"format_version = {v!r}"
        if kind == "kind":
            v = rng.choice(["bogus", "segments", "trajectory", "evaluation", "", "identification"])
            f.attrs["kind"] = v
            return f"kind = {v!r}"
        if kind == "format":
            if rng.random() < 0.5:
                del f.attrs["format"]
                return "format attribute deleted"
            f.attrs["format"] = "other"
            return "format = 'other'"
        if not datasets:
            return "unchanged (no datasets)"
        name = rng.choice(datasets)
        ds = f[name]
        arr = ds[()]
        if kind == "shape":
            how = rng.choice(["half", "1d", "extra_col", "2d", "scalar", "empty", "long"])
            a = np.asarray(arr)
            if a.dtype.kind == "O":  # variable-length strings: store them as bytes
                a = a.astype("S")
            if a.ndim == 0:
                how = "1d"
            if a.size == 0:
                how = "long"
            new = {
                "half": lambda: a[: max(1, len(a) // 2)],
                "1d": lambda: a.reshape(-1) if a.ndim > 1 else a.reshape(-1)[:1],
                "extra_col": lambda: np.c_[a.reshape(len(a), -1), np.zeros(len(a))],
                "2d": lambda: a.reshape(len(a), -1)[:, :1].repeat(2, axis=1) if a.ndim else a,
                "scalar": lambda: a.reshape(-1)[0] if a.size else np.float64(0),
                "empty": lambda: a[:0],
                "long": lambda: np.concatenate([a, a]),
            }[how]()
            del f[name]
            f[name] = new
            return f"{name}: shape {a.shape} -> {np.shape(new)} ({how})"
        if kind == "dtype":
            how = rng.choice(["strings", "complex", "compound", "group", "int", "bool"])
            a = np.asarray(arr)
            del f[name]
            if how == "strings":
                f[name] = np.array([b"x"] * max(1, len(a.reshape(-1))))
            elif how == "complex":
                f[name] = a.astype(complex) if a.dtype.kind in "fiu" else np.zeros(3, complex)
            elif how == "compound":
                f[name] = np.zeros(max(1, len(a)), dtype=[("a", "f8"), ("b", "i4")])
            elif how == "group":
                f.create_group(name)
            elif how == "int":
                f[name] = a.astype(np.int64) if a.dtype.kind in "fiu" else np.zeros(3, np.int64)
            else:
                f[name] = a.astype(bool) if a.dtype.kind in "fiub" else np.zeros(3, bool)
            return f"{name}: dtype {a.dtype} -> {how}"
        if kind == "values":
            a = np.array(arr, dtype=float, copy=True) if np.asarray(arr).dtype.kind in "fiu" else None
            if a is None or a.size == 0:
                return "unchanged (non-numeric dataset)"
            how = rng.choice(["nan_all", "nan_half", "inf_one", "huge", "negative_time"])
            flat = a.reshape(-1)
            if how == "nan_all":
                flat[:] = np.nan
            elif how == "nan_half":
                flat[: len(flat) // 2] = np.nan
            elif how == "inf_one":
                flat[rng.randrange(len(flat))] = np.inf
            elif how == "huge":
                flat[:] = 1e300
            else:
                flat[:] = -flat
            del f[name]
            f[name] = a
            return f"{name}: values {how}"
        if kind == "missing":
            del f[name]
            return f"{name} deleted"
        if kind == "attrs":
            keys = [k for k in f.attrs if k not in ("format", "format_version", "kind")]
            if not keys:
                return "unchanged (no attributes)"
            k = rng.choice(keys)
            v = rng.choice(["garbage", np.array([1.0, 2.0]), -1.0, float("nan"), ""])
            f.attrs[k] = v
            return f"attribute {k} = {v!r}"
        if kind == "json":
            k = rng.choice(["summary", "thresholds", "import_report", "mission_yaml", "candidates"])
            v = rng.choice(["not json", "[]", "{", "null", '{"a": NaN}'])
            f.attrs[k] = v
            return f"attribute {k} = {v!r}"
        # imu_dataset
        if "imu" in f:
            del f["imu"]
            f["imu"] = np.zeros(3)
            return "/imu made a dataset"
        del f[name]
        return f"{name} deleted"
