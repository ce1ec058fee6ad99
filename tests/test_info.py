"""``uuvgen info``: kind, version, inputs, groups, sample counts, time span, provenance."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from helpers import TABLE2, VEHICLES, write_yaml


def uuvgen(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    tmp = tmp_path_factory.mktemp("info")
    veh = write_yaml(tmp / "v.yaml", TABLE2)
    m = write_yaml(tmp / "m.yaml", {
        "schema_version": 1, "name": "infotest", "vehicle": veh.name, "rate": "10 Hz", "seed": 5,
        "imu": str(VEHICLES / "imu" / "paper-5.1.yaml"),
        "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "0 deg",
                  "time": "100 s"},
        "segments": [{"duration": "20 s", "speed": "1 m/s"}, {"duration": "10 s", "rudder": "5 deg"}]})
    return write_trajectory(tmp / "run.h5", generate(load_inputs(m)))


def test_describe_trajectory(run):
    from uuvgen.io.info import describe

    d = describe(run)
    assert d["kind"] == "trajectory" and d["format"] == "uuvgen" and d["format_version"] == 1
    assert d["samples"] == {"nav": 301, "imu": 300, "commands": 2}
    assert d["time_span_s"]["nav/t"] == [100.0, 130.0]
    assert d["time_span_s"]["imu/t"][0] == pytest.approx(100.1)
    assert d["groups"]["nav"]["att"]["units"] == "rad"
    assert d["groups"]["nav"]["att"]["columns"] == "roll,pitch,heading"
    assert d["groups"]["imu"]["gyro"]["shape"] == [300, 3]
    assert set(d["inputs"]) >= {"mission_yaml", "vehicle_yaml", "imu_yaml"}
    assert d["inputs"]["mission_yaml"]["first"] == "schema_version: 1"
    assert "text" not in d["inputs"]["mission_yaml"]
    prov = d["provenance"]
    assert prov["seed"] == 5 and prov["mission_name"] == "infotest" and "command_line" in prov
    assert prov["gravity_model"] == "constant"
    full = describe(run, full=True)
    assert "name: infotest" in full["inputs"]["mission_yaml"]["text"]


def test_cli_info_text_json_and_errors(run, tmp_path):
    r = uuvgen("info", run)
    assert r.returncode == 0, r.stderr
    for expected in ("trajectory", "format uuvgen version 1", "/nav", "301 samples",
                     "100 .. 130 s", "mission_yaml", "seed", "gravity_model"):
        assert expected in r.stdout, expected
    r = uuvgen("info", run, "--json")
    assert json.loads(r.stdout)["samples"]["imu"] == 300
    bad = tmp_path / "bad.h5"
    bad.write_text("nope")
    r = uuvgen("info", bad)
    assert r.returncode == 3 and r.stderr.count("\n") == 1 and "not an HDF5 file" in r.stderr


def test_describe_evaluation(run, tmp_path):
    from uuvgen.evaluate import evaluate
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.evaluation import write_evaluation
    from uuvgen.io.info import describe

    t = read_trajectory(run)
    res = evaluate(t, [t], ["self"], reference_source=str(run), sources=[str(run)])
    out = write_evaluation(tmp_path / "e.h5", res.t, res.error_arrays(), res.names,
                           res.to_dict(), res.thresholds.as_si())
    d = describe(out)
    assert d["kind"] == "evaluation"
    assert d["samples"]["errors"] == 301 and d["groups"]["errors"]["heading"]["columns"] == "self"
    assert d["time_span_s"]["reference/t"] == [100.0, 130.0]
    assert d["time_span_s"]["window"] == [100.0, 130.0]
    assert "summary" in d["inputs"] and d["provenance"]["candidates"] == "self"
