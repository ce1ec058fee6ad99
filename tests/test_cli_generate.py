"""The generate / check / schema commands as a user runs them: outputs, errors, exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from helpers import MISSIONS, TABLE2, write_yaml

GOOD_SEGMENTS = [{"duration": "20 s", "speed": "2 m/s"}, {"duration": "10 s", "rudder": "10 deg"}]


def uuvgen(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


def test_generate_default_output_is_mission_stem_and_json_summary(make_mission, tmp_path):
    p = make_mission(GOOD_SEGMENTS, name="demo")
    r = uuvgen("generate", p, "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert (tmp_path / "demo.h5").exists() and info["output"] == "demo.h5"
    assert info["duration_s"] == 30.0 and info["samples"] == 301
    assert info["max_abs_roll_deg"] > 0 and info["distance_m"] > 20
    # refuses to overwrite; --force does
    r2 = uuvgen("generate", p, cwd=tmp_path)
    assert r2.returncode == 2 and "--force" in r2.stderr
    assert uuvgen("generate", p, "--force", "-q", cwd=tmp_path).returncode == 0
    # check through the CLI
    r3 = uuvgen("check", tmp_path / "demo.h5", "--json")
    rep = json.loads(r3.stdout)
    assert rep["horizontal_m"]["max"] < 1e-3 and rep["heading_rad"]["max"] < 1e-9


def test_help_lists_commands_and_schema_prints_json():
    r = uuvgen("--help")
    assert r.returncode == 0 and "generate" in r.stdout and "check" in r.stdout
    for kind in ("mission", "vehicle", "imu"):
        r = uuvgen("schema", kind)
        assert r.returncode == 0, r.stderr
        assert json.loads(r.stdout)["type"] == "object"
    assert uuvgen("schema", "boat").returncode == 2


def _bad_cases(tmp_path):
    veh = write_yaml(tmp_path / "v.yaml", TABLE2)
    base = {"schema_version": 1, "name": "b", "vehicle": veh.name, "rate": "10 Hz",
            "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "0 deg"},
            "segments": GOOD_SEGMENTS}

    def variant(name, **changes):
        m = {**base, **changes}
        return write_yaml(tmp_path / f"{name}.yaml", m)

    syntax = tmp_path / "syntax.yaml"
    syntax.write_text("schema_version: 1\nsegments: [ {duration: 10 s\n")
    return {
        "missing file": (tmp_path / "nope.yaml", "no such file"),
        "yaml syntax": (syntax, "YAML syntax error"),
        "unknown key": (variant("unknown", colour="red"), "colour: unknown key"),
        "missing unit": (variant("nounit", rate="10"), "rate: missing unit"),
        "wrong unit kind": (variant("kind", segments=[{"duration": "10 m"}]),
                            "segments[0].duration: wrong kind of unit"),
        "negative duration": (variant("neg", segments=[{"duration": "-5 s"}]),
                              "segments[0].duration: duration must be > 0 s"),
        "empty segments": (variant("empty", segments=[]), "segments:"),
        "bad vehicle": (variant("badveh", vehicle="nope.yaml"), "nope.yaml: no such file"),
    }


@pytest.mark.parametrize("case", ["missing file", "yaml syntax", "unknown key", "missing unit",
                                  "wrong unit kind", "negative duration", "empty segments",
                                  "bad vehicle"])
def test_bad_input_one_line_exit_2_no_output(tmp_path, case):
    path, expected = _bad_cases(tmp_path)[case]
    out = tmp_path / "out.h5"
    r = uuvgen("generate", path, "-o", out)
    assert r.returncode == 2, (r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    assert expected in lines[0] and str(path.name) in lines[0], lines[0]
    assert not out.exists()
    assert not list(tmp_path.glob(".out.h5.*"))  # no half-written temporary left behind


def test_bad_options(make_mission, tmp_path):
    p = make_mission(GOOD_SEGMENTS)
    out = ["-o", tmp_path / "o.h5"]
    for args, msg in ((["--model", "magic", *out], "--model"), (["--rate", "fast", *out], "--rate"),
                      (["--imu", tmp_path / "none.yaml", *out], "no such file"),
                      (["-o", tmp_path / "missing" / "x.h5"], "does not exist")):
        r = uuvgen("generate", p, *args)
        assert r.returncode == 2, (args, r.stderr)
        assert msg in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_check_rejects_non_artefacts(tmp_path):
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    r = uuvgen("check", junk)
    assert r.returncode == 3 and "not an HDF5 file" in r.stderr
    r = uuvgen("check", tmp_path / "absent.h5")
    assert r.returncode == 3 and "no such file" in r.stderr


def test_table3_mission_file_reconstructs_the_paper_plan():
    from uuvgen.generate import build_motion, load_inputs

    inputs = load_inputs(MISSIONS / "table3.yaml")
    assert inputs.mission.duration == 3600.0 and inputs.mission.rate == 100.0
    _, table = build_motion(inputs)
    import numpy as np

    assert np.allclose(np.degrees(table.rudder[[2, 4, 10]]), [10, -30, 20])
    assert np.allclose(np.degrees(table.stern[[6, 7, 11]]), [-10, 10, -3])
    assert np.count_nonzero(table.rudder) == 3 and np.count_nonzero(table.stern) == 3
    assert inputs.vehicle.yaw.gain == pytest.approx(0.021287780886574837)
    assert inputs.imu.gyro.arw[0] == pytest.approx(math_radians(0.001) / 60)


def math_radians(x):
    import math

    return math.radians(x)


def test_usage_errors_are_one_line(tmp_path):
    for args, msg in ((["nosuch"], "No such command"), (["generate", "x.yaml", "--bogus"], "--bogus"),
                      (["check"], None)):
        r = uuvgen(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert "Traceback" not in r.stderr
        if msg is not None:
            lines = r.stderr.strip().splitlines()
            assert len(lines) == 1 and msg in lines[0], r.stderr
    r = uuvgen("--version")
    assert r.returncode == 0 and r.stdout.strip()


def test_non_finite_and_oversized_runs_are_refused(make_mission, tmp_path):
    p = make_mission(GOOD_SEGMENTS, rate="inf Hz", name="inf")
    r = uuvgen("generate", p, "-o", tmp_path / "a.h5")
    assert r.returncode == 2 and "rate: expected a finite quantity" in r.stderr
    p = make_mission([{"duration": "1e7 s"}], rate="1 MHz", name="huge")
    r = uuvgen("generate", p, "-o", tmp_path / "b.h5")
    assert r.returncode == 2 and "GiB" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "b.h5").exists()


def test_transition_takes_a_time_quantity_and_check_is_quiet_with_q(make_mission, tmp_path):
    import h5py
    import numpy as np

    p = make_mission(GOOD_SEGMENTS, name="tr")
    outs = {}
    for label, value in (("bare", "0.25"), ("ms", "250 ms")):
        outs[label] = tmp_path / f"{label}.h5"
        r = uuvgen("generate", p, "--model", "psins", "--transition", value, "-o", outs[label], "-q")
        assert r.returncode == 0 and r.stdout == "" and r.stderr == "", r.stderr
    with h5py.File(outs["bare"]) as a, h5py.File(outs["ms"]) as b:
        assert a.attrs["psins_transition_s"] == b.attrs["psins_transition_s"] == 0.25
        assert np.array_equal(a["nav/att"][()], b["nav/att"][()])
    r = uuvgen("generate", p, "--model", "psins", "--transition", "1 m", "-o", tmp_path / "x.h5")
    assert r.returncode == 2 and "--transition: wrong kind of unit" in r.stderr
    r = uuvgen("check", outs["bare"], "-q")
    assert r.returncode == 0 and r.stdout == "" and r.stderr == ""
    r = uuvgen("check", outs["bare"])
    assert r.returncode == 0 and "strapdown INS" in r.stdout and r.stderr == ""
