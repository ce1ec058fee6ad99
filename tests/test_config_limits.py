"""Inputs checked at the boundary (reliability review, Dec 2026, section 1): what a YAML file,
a quantity string and a mission's numbers may hold, and that a run whose model overflows is
refused before anything is published."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

from uuvgen.config import limits
from uuvgen.config.loader import read_yaml
from uuvgen.config.units import parse_quantity
from uuvgen.errors import ConfigError, ParameterError

ROOT = Path(__file__).resolve().parents[1]
TABLE2 = ROOT / "vehicles" / "table2.yaml"
DEMO = """schema_version: 1
name: demo
vehicle: {vehicle}
rate: 10 Hz
start: {{lat: 30 deg, lon: 120 deg, depth: 5 m, heading: 0 deg}}
segments:
  - {{duration: 20 s, speed: 2 m/s}}
"""


@pytest.fixture
def demo(tmp_path):
    """The review's demo mission, with the Table 2 vehicle beside it; returns a writer that
    applies text replacements and returns the new file's path."""
    (tmp_path / "vehicle.yaml").write_text(TABLE2.read_text())
    base = DEMO.format(vehicle="vehicle.yaml")

    def write(changes=None, name="demo.yaml", extra=""):
        text = base
        for old, new in (changes or {}).items():
            assert old in text, old
            text = text.replace(old, new)
        p = tmp_path / name
        p.write_text(text + extra)
        return p

    return write


def uuvgen(*args, cwd=None, timeout=60):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, timeout=timeout)


def one_line(r, code=2):
    lines = r.stderr.strip().splitlines()
    assert r.returncode == code, (r.returncode, r.stderr[-2000:])
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    return lines[0]


class _Alarm:
    """Fail (instead of hanging the suite) if a block takes longer than ``seconds``."""

    def __init__(self, seconds: int):
        self.seconds = seconds

    def __enter__(self):
        def boom(*_):
            raise TimeoutError(f"took more than {self.seconds} s")

        self.old = signal.signal(signal.SIGALRM, boom)
        signal.alarm(self.seconds)

    def __exit__(self, *exc):
        signal.alarm(0)
        signal.signal(signal.SIGALRM, self.old)


# ---------------------------------------------------------------------------- reading YAML


@pytest.mark.parametrize("style", ["flow", "block"])
def test_deep_nesting_is_one_error_naming_the_line(tmp_path, style):
    depth = 500  # PyYAML's recursive composer used to raise RecursionError at ~490
    if style == "flow":
        text = "a: " + "[" * depth + "]" * depth + "\n"
    else:
        text = "a:\n" + "".join(" " * (i + 1) + "k:\n" for i in range(depth)) + " " * (depth + 1) + "k: 1\n"
    p = tmp_path / "deep.yaml"
    p.write_text(text)
    with pytest.raises(ConfigError, match=rf"deep.yaml: line \d+, column \d+: nested deeper than "
                                          rf"{limits.MAX_DEPTH} levels"):
        read_yaml(p)
    # the limit counts every node on the way down: the top mapping, the lists, the scalar
    def lists(n):
        return "a: " + "[" * n + "1" + "]" * n + "\n"

    p.write_text(lists(limits.MAX_DEPTH - 1))
    with pytest.raises(ConfigError, match="nested deeper"):
        read_yaml(p)
    p.write_text(lists(limits.MAX_DEPTH - 2))
    data, _ = read_yaml(p)
    v, levels = data["a"], 0
    while isinstance(v, list):
        v, levels = v[0], levels + 1
    assert (v, levels) == (1, limits.MAX_DEPTH - 2)


def test_alias_bomb_refused_but_ordinary_anchors_and_merges_load(tmp_path):
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 10):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]")
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text("\n".join(lines) + "\n")
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match="expands to more than 1,000,000 values"):
        read_yaml(bomb)
    assert time.perf_counter() - t0 < 5
    recursive = tmp_path / "rec.yaml"
    recursive.write_text("a: &x [1, *x]\n")
    with pytest.raises(ConfigError, match="alias refers to the node that contains it"):
        read_yaml(recursive)
    fine = tmp_path / "fine.yaml"
    fine.write_text("base: &b {duration: 3 s, speed: 1 m/s}\n"
                    "segments: [*b, *b, {<<: *b, speed: 2 m/s}]\n")
    data, _ = read_yaml(fine)
    assert data["segments"] == [{"duration": "3 s", "speed": "1 m/s"}] * 2 + [
        {"duration": "3 s", "speed": "2 m/s"}]


def test_duplicate_keys_are_refused_with_both_lines(tmp_path):
    p = tmp_path / "dup.yaml"
    p.write_text("rate: 10 Hz\nname: x\nrate: 1 Hz\n")
    with pytest.raises(ConfigError, match=r"dup.yaml: line 3, column 1: duplicate key 'rate' "
                                          r"\(first at line 1\)"):
        read_yaml(p)
    nested = tmp_path / "dup2.yaml"
    nested.write_text("start: {lat: 1 deg, lat: 2 deg}\n")
    with pytest.raises(ConfigError, match="duplicate key 'lat'"):
        read_yaml(nested)


def test_every_shipped_yaml_reads_as_plain_pyyaml_does():
    files = [p for p in ROOT.rglob("*.yaml") if ".venv" not in p.parts]
    assert len(files) >= 7
    for p in files:
        data, text = read_yaml(p)
        assert data == yaml.safe_load(p.read_text()) and text == p.read_text(), p


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs (POSIX)")
def test_special_files_are_refused_without_reading_them(tmp_path):
    fifo = tmp_path / "f.yaml"
    os.mkfifo(fifo)
    with _Alarm(10):  # a FIFO without a writer would block for ever if opened
        with pytest.raises(ConfigError, match=r"f.yaml: not a regular file \(a FIFO\)"):
            read_yaml(fifo)
        with pytest.raises(ConfigError, match=r"/dev/zero: not a regular file \(a character device\)"):
            read_yaml("/dev/zero")
        with pytest.raises(ConfigError, match="is a directory"):
            read_yaml(tmp_path)
        with pytest.raises(ConfigError, match="a /proc file"):
            read_yaml("/proc/self/status")
        with pytest.raises(ConfigError, match="cannot read .*(too long|File name)"):
            read_yaml(tmp_path / ("a" * 5000))


def test_size_limit(tmp_path):
    p = tmp_path / "big.yaml"
    p.write_bytes(b"a: 1\n" + b"#" * limits.MAX_YAML_BYTES + b"\n")
    with pytest.raises(ConfigError, match=r"big.yaml: 4.0 MiB, larger than the 4 MiB accepted"):
        read_yaml(p)
    p.write_bytes(b"a: 1\n#" + b"x" * (limits.MAX_YAML_BYTES - 8) + b"\n")
    assert read_yaml(p)[0] == {"a": 1}


def test_a_newline_in_a_key_stays_on_one_error_line(demo):
    p = demo(extra='  - {duration: 5 s, "x\\ny": 1}\n')
    from uuvgen.generate import load_inputs

    with pytest.raises(ConfigError) as exc:
        load_inputs(p)
    assert "\n" not in str(exc.value) and "segments[1].'x\\ny': unknown key" in str(exc.value)


# ---------------------------------------------------------------------------- quantities


@pytest.mark.parametrize("text", ["9**9**9 deg", "10**10**10 s", "2**2**2**2**2**2 m",
                                  "(9**9)**(9**9) deg", "1 deg**100", "1 m^1000"])
def test_power_towers_are_refused_at_once(text):
    with _Alarm(10):
        t0 = time.perf_counter()
        with pytest.raises(ValueError, match="power|powers"):
            parse_quantity(text, "rad")
        assert time.perf_counter() - t0 < 1.0


def test_long_junk_is_refused_quickly_and_quoted_short():
    junk = "x" * 30000
    t0 = time.perf_counter()
    with pytest.raises(ValueError) as exc:
        parse_quantity(junk, "rad")
    assert time.perf_counter() - t0 < 1.0
    assert "30000 characters" in str(exc.value) and len(str(exc.value)) < 200


@pytest.mark.parametrize("text, unit, expected", [
    ("0.01 deg/h/sqrt(h)", "rad/s**1.5", math.radians(0.01) / 3600 / 60),
    ("0.1 deg/(m/s)^2", "s**2/m**2", math.radians(0.1)),
    ("9.80665 m/s**2", "m/s**2", 9.80665),
    ("100 ug", "m/s**2", 100e-6 * 9.80665),
    ("2**3 m", "m", 8.0),
    ("1 m/s**-1", "m*s", 1.0),
])
def test_real_quantities_still_parse(text, unit, expected):
    assert parse_quantity(text, unit) == pytest.approx(expected, rel=1e-12)


# ---------------------------------------------------------------------------- mission values


@pytest.mark.parametrize("change, message", [
    ({"name: demo": 'name: "a\\0b"'}, r"name: control character '\\x00' in a name"),
    ({"name: demo": 'name: "a\\x07b"'}, r"name: control character '\\x07' in a name"),
    ({"speed: 2 m/s}": 'speed: 2 m/s, note: "x\\0"}'}, r"segments\[0\].note: control character"),
    ({"name: demo": "name: demo\nseed: -1"}, r"seed: Input should be greater than or equal to 0"),
    ({"name: demo": "name: demo\nseed: 9223372036854775808"}, r"seed: Input should be less than"),
    ({"duration: 20 s": "duration: 5e300 s"}, r"segments\[0\].duration: duration must be <= 1e\+10 s"),
    ({"speed: 2 m/s}": "speed: 1e300 m/s}"}, r"segments\[0\]: speed must be within \+-1000 m/s"),
    ({"heading: 0 deg": "heading: 1e300 deg"}, r"start: heading must be within \+-720 deg"),
    ({"heading: 0 deg": "heading: 0 deg, time: 1e300 s"}, r"start: time must be within"),
])
def test_mission_values_out_of_range_name_the_field(demo, change, message):
    from uuvgen.generate import load_inputs

    p = demo(change)
    with pytest.raises(ConfigError, match=message) as exc:
        load_inputs(p)
    assert str(exc.value).startswith(str(p)) and "\n" not in str(exc.value)


def test_text_that_is_allowed(demo):
    from uuvgen.generate import load_inputs

    p = demo({"speed: 2 m/s}": 'speed: 2 m/s, note: "tab\\there\\nand a new line"}'})
    assert load_inputs(p).mission.segments[0].note == "tab\there\nand a new line"
    p = demo({"name: demo": "name: demo\nseed: 9223372036854775807"}, name="n.yaml")
    assert load_inputs(p).mission.seed == 2**63 - 1


@pytest.mark.parametrize("seed", [-1, 2**63, 2**64, True])
def test_seed_override_range(demo, seed):
    from uuvgen.generate import load_inputs

    with pytest.raises(ParameterError, match=r"seed: must be an integer in \[0, 2\*\*63\)") as e:
        load_inputs(demo(), seed=seed)
    assert e.value.parameters == ("seed",)
    assert load_inputs(demo(), seed=2**63 - 1).mission.seed == 2**63 - 1


def test_sample_counts_are_checked_before_any_file_exists(demo, tmp_path):
    from uuvgen.generate import generate_to_file, load_inputs

    out = tmp_path / "out.h5"
    for rate, message in ((1e31, r"rate: 20 s at 1e\+31 Hz is 2e\+32 samples"),
                          (1e-4, r"rate: 0.0001 Hz over the 20 s mission gives one sample; at "
                                 r"least two are needed \(a rate >= 0.05 Hz\)")):
        inputs = load_inputs(demo(), rate_hz=rate)
        with pytest.raises(ConfigError, match=message):
            generate_to_file(inputs, out)
        assert not out.exists() and not list(tmp_path.glob(".out.h5*"))
    # exactly two samples is a run
    info = generate_to_file(load_inputs(demo(), rate_hz=0.05), out)
    assert info["samples"] == 2 and info["imu_samples"] == 1


def test_start_time_must_resolve_the_sample_interval(demo):
    from uuvgen.generate import generate, load_inputs

    p = demo({"heading: 0 deg": "heading: 0 deg, time: 9e9 s"})
    with pytest.raises(ConfigError, match=r"start.time: 9e\+09 s is too large to resolve the "
                                          r"0.0001 s sample interval"):
        generate(load_inputs(p, rate_hz=10000.0))
    traj = generate(load_inputs(p, rate_hz=1.0))  # 1 s steps at 9e9 s: fine
    assert np.all(np.diff(traj.nav.t) == 1.0)


# ---------------------------------------------------------------------------- vehicle values


def _vehicle(tmp_path, filename="v.yaml", **changes):
    data = yaml.safe_load(TABLE2.read_text())
    for dotted, value in changes.items():
        *parents, leaf = dotted.split(".")
        d = data
        for key in parents:
            d = d.setdefault(key, {})
        d[leaf] = value
    p = tmp_path / filename
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.parametrize("field, value, message", [
    ("pitch.zeta", 6.9e299, r"pitch.zeta: 6.9e\+299 is outside the plausible range \[0, 1000\]"),
    ("roll.zeta", 1e12, r"roll.zeta: 1e\+12 is outside"),
    ("surge.omega_n", "1e-300 rad/s", r"surge.omega_n: 1e-300 rad/s is outside"),
    ("roll.omega_n", "1e300 rad/s", r"roll.omega_n: 1e\+300 rad/s is outside"),
    ("yaw.gain_reference_speed", "1e-300 m/s", r"yaw.gain_reference_speed: 1e-300 m/s is outside"),
    ("yaw.gain_speed_exponent", 1.5e6, r"yaw.gain_speed_exponent: 1.5e\+06 \(magnitude\) is outside"),
    ("name", "a\0b", r"name: control character '\\x00' in a name"),
    ("description", "a\0b", r"description: control character '\\x00' in the text"),
])
def test_implausible_vehicle_values_are_refused_naming_the_field(demo, tmp_path, field, value,
                                                                message):
    from uuvgen.generate import generate_to_file, load_inputs

    veh = _vehicle(tmp_path, **{field: value})
    if field.startswith("yaw.gain_"):
        other = "gain_reference_speed" if field.endswith("exponent") else "gain_speed_exponent"
        veh = _vehicle(tmp_path, **{field: value,
                                    f"yaw.{other}": "2 m/s" if other.endswith("speed") else 1.5})
    inputs = load_inputs(demo(), vehicle=veh)
    out = tmp_path / "out.h5"
    with pytest.raises(ConfigError, match=message) as exc:
        generate_to_file(inputs, out)
    assert str(exc.value).startswith(str(veh))
    assert not out.exists() and not list(tmp_path.glob(".out.h5*"))


def test_table2_and_its_identified_neighbours_stay_plausible():
    from uuvgen.config.loader import load
    from uuvgen.config.vehicle import Vehicle

    veh, _ = load(Vehicle, TABLE2)
    assert limits.vehicle_problems(veh, [0.0, 1.0, 2.5, 4.0]) == []


# ---------------------------------------------------------------------------- non-finite output


def _poison_synthesis(monkeypatch, where):
    """Make synthesis emit one NaN (in the streamed truth rows or the IMU increments)."""
    import uuvgen.nav.synthesis as synthesis

    real = synthesis.synthesize

    def fake(*args, sink=None, **kwargs):
        if where == "truth" and sink is not None:
            def bad_sink(first, att, vel_n, rate_b, speed):
                att = att.copy()
                if first == 0:
                    att[3, 1] = np.nan
                sink(first, att, vel_n, rate_b, speed)

            return real(*args, sink=bad_sink, **kwargs)
        s = real(*args, sink=sink, **kwargs)
        if where == "truth":
            s.att[3, 1] = np.nan
        else:
            s.dv[7, 2] = np.inf
        return s

    monkeypatch.setattr(synthesis, "synthesize", fake)


@pytest.mark.parametrize("where", ["truth", "imu"])
def test_non_finite_output_is_never_published(demo, tmp_path, monkeypatch, where):
    from uuvgen.generate import generate, generate_to_file, load_inputs

    inputs = load_inputs(demo())
    out = tmp_path / "out.h5"
    out.write_bytes(b"an existing output")
    _poison_synthesis(monkeypatch, where)
    what = "truth" if where == "truth" else "IMU increments"
    with pytest.raises(ConfigError, match=rf"vehicle.yaml with .*demo.yaml: the model gives "
                                          rf"non-finite {what}.* from sample {3 if where == 'truth' else 7}"):
        generate_to_file(inputs, out, force=True)
    assert out.read_bytes() == b"an existing output"  # untouched; the temporary is gone
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.yaml", "out.h5", "vehicle.yaml"]
    with pytest.raises(ConfigError, match=f"non-finite {what}"):
        generate(inputs)


def test_cli_reproducers_exit_2_with_one_line(demo, tmp_path):
    """The review's Y4, Y8, Y10 and Y12 as a user types them."""
    (tmp_path / "zeta.yaml").write_text(TABLE2.read_text().replace("zeta: 0.6926", "zeta: 6.9e299"))
    cases = [
        (["--seed", "-1"], "--seed: must be an integer in [0, 2**63)"),
        (["--rate", "1e-4 Hz"], "at least two are needed"),
        (["--vehicle", tmp_path / "zeta.yaml"], "zeta.yaml: pitch.zeta: 6.9e+299 is outside"),
        (["--vehicle", "/dev/zero"], "/dev/zero: not a regular file"),
    ]
    p = demo()
    for args, expected in cases:
        r = uuvgen("generate", p, "-o", tmp_path / "o.h5", *args, cwd=tmp_path)
        assert expected in one_line(r), (args, r.stderr)
        assert not (tmp_path / "o.h5").exists()


def test_non_finite_measured_increments_name_the_imu_file(demo, tmp_path, monkeypatch):
    import uuvgen.nav.errors as errors
    from uuvgen.generate import generate_to_file, load_inputs

    imu = tmp_path / "imu.yaml"
    imu.write_text("schema_version: 1\ngyro: {bias: 1 deg/h}\n")
    real = errors.apply_imu_errors

    def fake(*args, **kwargs):
        dtheta, dv = real(*args, **kwargs)
        dtheta[5, 0] = np.nan
        return dtheta, dv

    monkeypatch.setattr(errors, "apply_imu_errors", fake)
    out = tmp_path / "out.h5"
    with pytest.raises(ConfigError, match=r"imu.yaml: the IMU errors give non-finite measured IMU "
                                          r"increments from sample 5 \(t = 0.5 s\)"):
        generate_to_file(load_inputs(demo(), imu=imu), out)
    assert not out.exists() and not list(tmp_path.glob(".out.h5*"))


def test_finite_scan_is_exact():
    from uuvgen.generate import _all_finite

    assert _all_finite(np.array([1e308, 1e308, -1e308]))     # the sum overflows; values do not
    assert _all_finite(np.zeros((4, 3))[:, 1])                # a strided view
    for bad in (np.nan, np.inf, -np.inf):
        a = np.ones((5, 3))
        a[4, 2] = bad
        assert not _all_finite(a) and not _all_finite(a[:, 2]) and _all_finite(a[:4])
    a = np.array([np.inf, -np.inf])                           # inf - inf: the sum is NaN
    assert not _all_finite(a)
