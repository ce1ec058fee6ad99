"""Artefacts are checked against their contract on read: a file of the right ``kind`` with a
malformed attribute or a dataset of the wrong dtype, shape or length is refused by every
reader with one line and exit 3 (never a traceback), and ``info`` lists what is wrong."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    """A small generated trajectory (nav, imu, commands)."""
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    tmp = tmp_path_factory.mktemp("valid")
    mission = tmp / "m.yaml"
    mission.write_text(yaml.safe_dump({
        "schema_version": 1, "name": "valid", "vehicle": str(ROOT / "vehicles" / "table2.yaml"),
        "imu": str(ROOT / "vehicles" / "imu" / "paper-5.1.yaml"), "rate": "10 Hz", "seed": 3,
        "start": {"lat": "30 deg", "lon": "120 deg", "depth": "5 m", "heading": "0 deg"},
        "segments": [{"duration": "10 s", "speed": "1 m/s"},
                     {"duration": "10 s", "rudder": "5 deg"}]}))
    return write_trajectory(tmp / "run.h5", generate(load_inputs(mission)))


@pytest.fixture(scope="module")
def cli():
    """Invoke the CLI in-process: (exit code, stdout, stderr)."""
    from typer.testing import CliRunner

    from uuvgen.cli.app import _register, app

    _register()
    runner = CliRunner()

    def invoke(*args):
        r = runner.invoke(app, [str(a) for a in args])
        return r.exit_code, r.stdout, r.stderr

    return invoke


def _replace(f: h5py.File, name: str, value) -> None:
    units = f[name].attrs.get("units", "")
    del f[name]
    f[name] = value
    f[name].attrs["units"] = units


# mutation name -> (function of the open file, text the message must contain)
MUTATIONS = {
    "format_version_text": (lambda f: f.attrs.__setitem__("format_version", "abc"),
                            "format_version"),
    "format_version_array": (lambda f: f.attrs.__setitem__("format_version", np.array([1, 2])),
                             "format_version"),
    "format_version_float": (lambda f: f.attrs.__setitem__("format_version", 1.5),
                             "format_version"),
    "att_short": (lambda f: _replace(f, "nav/att", f["nav/att"][:50]), "/nav/att"),
    "att_1d": (lambda f: _replace(f, "nav/att", f["nav/att"][:, 0]), "/nav/att"),
    "att_2col": (lambda f: _replace(f, "nav/att", f["nav/att"][:, :2]), "/nav/att"),
    "att_4col": (lambda f: _replace(f, "nav/att", np.c_[f["nav/att"][()], f["nav/lat"][()]]),
                 "/nav/att"),
    "t_2d": (lambda f: _replace(f, "nav/t", f["nav/t"][()][:, None]), "/nav/t"),
    "t_scalar": (lambda f: _replace(f, "nav/t", np.float64(1.0)), "/nav/t"),
    "t_strings": (lambda f: _replace(f, "nav/t", np.array([b"x"] * len(f["nav/t"]))), "/nav/t"),
    "t_complex": (lambda f: _replace(f, "nav/t", f["nav/t"][()] * (1 + 1j)), "/nav/t"),
    "t_compound": (lambda f: _replace(f, "nav/t", np.zeros(len(f["nav/t"]),
                                                           dtype=[("a", "f8"), ("b", "f8")])),
                   "/nav/t"),
    "t_group": (lambda f: (f.__delitem__("nav/t"), f.create_group("nav/t")), "/nav/t"),
    "t_empty": (lambda f: [_replace(f, f"nav/{k}", f[f"nav/{k}"][:0]) for k in list(f["nav"])],
                "/nav/t"),
    "t_long": (lambda f: _replace(f, "nav/t", np.r_[f["nav/t"][()], 99.0]), "rows"),
    "t_nan": (lambda f: f["nav/t"].__setitem__(5, np.nan), "/nav/t[5]"),
    "t_backwards": (lambda f: f["nav/t"].__setitem__(5, -1.0), "does not increase"),
    "lat_missing": (lambda f: f.__delitem__("nav/lat"), "/nav/lat is missing"),
    "imu_is_dataset": (lambda f: (f.__delitem__("imu"), f.__setitem__("imu", np.zeros(3))),
                       "/imu is a dataset"),
    "imu_no_dtheta_true": (lambda f: f.__delitem__("imu/dtheta_true"), "/imu/dtheta_true"),
    "rate_b_short": (lambda f: _replace(f, "nav/rate_b", f["nav/rate_b"][:10]), "/nav/rate_b"),
    "vel_b_1col": (lambda f: _replace(f, "nav/vel_b", f["nav/vel_b"][:, 0]), "/nav/vel_b"),
    "commands_mismatch": (lambda f: _replace(f, "commands/speed", f["commands/speed"][:1]),
                          "/commands/speed"),
    "dt_garbage": (lambda f: f.attrs.__setitem__("dt", "garbage"), "dt"),
    "gravity_garbage": (lambda f: f.attrs.__setitem__("gravity_constant", "garbage"),
                        "gravity_constant"),
}


@pytest.fixture(params=sorted(MUTATIONS))
def bad(request, run, tmp_path):
    """A copy of ``run`` with one contract breach; yields (path, expected text)."""
    mutate, text = MUTATIONS[request.param]
    p = tmp_path / f"{request.param}.h5"
    p.write_bytes(run.read_bytes())
    with h5py.File(p, "r+") as f:
        mutate(f)
    return p, text


def test_sound_artefact_passes(run, cli):
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.info import describe

    traj = read_trajectory(run)
    assert len(traj.nav.t) == 201 and traj.imu is not None and len(traj.imu.t) == 200
    assert describe(run)["problems"] == []
    code, _, err = cli("info", run)
    assert code == 0 and err == ""


def test_reader_refuses_each_breach(bad):
    from uuvgen.errors import ArtefactError
    from uuvgen.io.artefact import read_trajectory

    p, text = bad
    with pytest.raises(ArtefactError) as exc:
        read_trajectory(p)
    msg = str(exc.value)
    assert str(p) in msg and text in msg and "\n" not in msg


@pytest.mark.parametrize("command", ["check", "export", "evaluate_candidate",
                                     "evaluate_reference", "segment", "plot"])
def test_every_command_exits_3_with_one_line(bad, run, command, cli, tmp_path):
    p, text = bad
    args = {"check": ["check", p],
            "export": ["export", p, "-f", "tum", "-o", tmp_path / "x.tum"],
            "evaluate_candidate": ["evaluate", p, "--reference", run, "--json"],
            "evaluate_reference": ["evaluate", run, "--reference", p, "--json"],
            "segment": ["segment", p, "--json"],
            "plot": ["plot", p, "-o", tmp_path / "x.png", "-q"]}[command]
    code, _, err = cli(*args)
    assert code == 3, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("uuvgen: error: ") and text in lines[0]
    assert not (tmp_path / "x.tum").exists() and not (tmp_path / "x.png").exists()


def test_info_reports_what_is_wrong(bad, cli):
    from uuvgen.io.info import describe

    p, text = bad
    if "format_version" in text:  # not an artefact this version can describe
        code, out, err = cli("info", p)
        assert code == 3 and "format_version" in err and len(err.splitlines()) == 1
        return
    d = describe(p)
    assert d["problems"] and any(text in x for x in d["problems"]) or \
        text in ("does not increase",) or text.startswith("/nav/t[")
    code, out, err = cli("info", p, "--json")
    if d["problems"]:
        assert code == 3 and len(err.splitlines()) == 1
        body = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))
        assert body["problems"] == d["problems"]
    else:  # content breaches (time order, NaN) are read errors, not layout problems
        assert code == 0


def test_info_json_is_strict_for_non_finite_times(run, tmp_path, cli):
    p = tmp_path / "inf.h5"
    p.write_bytes(run.read_bytes())
    with h5py.File(p, "r+") as f:
        f["nav/t"][-1] = np.inf
    code, out, _ = cli("info", p, "--json")
    body = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON {c}"))
    assert code == 0 and body["time_span_s"]["nav/t"][1] is None


def _evaluation(tmp_path: Path, **attrs) -> Path:
    from uuvgen.io.evaluation import write_evaluation

    t = np.linspace(0, 10, 11)
    summary = {"reference": None, "candidates": [{"name": "a", "file": None}],
               "window_s": [0.0, 10.0]}
    p = write_evaluation(tmp_path / "eval.h5", t, {"depth": ("m", np.zeros((11, 1)))}, ["a"],
                         summary, {"depth": 0.5})
    with h5py.File(p, "r+") as f:
        for k, v in attrs.items():
            if v is None:
                del f.attrs[k]
            else:
                f.attrs[k] = v
    return p


@pytest.mark.parametrize("attrs, text", [
    ({"summary": "{not json"}, "summary is not JSON"),
    ({"thresholds": "[1, 2]"}, "thresholds is JSON list"),
    ({"summary": None}, "summary is missing"),
    ({"candidates": "a,b"}, "/errors/depth has shape"),
])
def test_evaluation_contract(tmp_path, cli, attrs, text):
    from uuvgen.errors import ArtefactError
    from uuvgen.io.evaluation import read_evaluation

    sound = _evaluation(tmp_path)
    assert read_evaluation(sound)["names"] == ["a"]
    sound.unlink()
    p = _evaluation(tmp_path, **attrs)
    with pytest.raises(ArtefactError, match="not a valid evaluation artefact"):
        read_evaluation(p)
    code, _, err = cli("plot", p, "-o", tmp_path / "e.png", "-q")
    assert code == 3 and text in err and len(err.splitlines()) == 1


def test_evaluation_errors_of_wrong_length(tmp_path, cli):
    p = _evaluation(tmp_path)
    with h5py.File(p, "r+") as f:
        del f["errors/depth"]
        f["errors/depth"] = np.zeros((5, 1))
    code, _, err = cli("plot", p, "-o", tmp_path / "e.png", "-q")
    assert code == 3 and "/errors/depth has 5 rows, expected 11 (as /reference/t)" in err


def test_evaluation_errors_need_their_units(tmp_path, cli):
    """An errors dataset rewritten without its units (the fuzz campaign's seed 0 case 427):
    every reader needs the units, so it is a contract breach (exit 3), not a KeyError."""
    p = _evaluation(tmp_path)
    with h5py.File(p, "r+") as f:
        del f["errors/depth"].attrs["units"]
    code, _, err = cli("plot", p, "-o", tmp_path / "e.png", "-q")
    assert code == 3 and "/errors/depth has no units attribute" in err
    assert not (tmp_path / "e.png").exists()


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_fifo_and_devices_are_refused_not_read(tmp_path):
    fifo = tmp_path / "x.h5"
    os.mkfifo(fifo)
    for target in (fifo, "/dev/zero", tmp_path):
        r = subprocess.run([sys.executable, "-m", "uuvgen", "info", str(target)],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 3, r.stderr
        assert len(r.stderr.splitlines()) == 1 and str(target) in r.stderr
        assert "FIFO" in r.stderr or "device" in r.stderr or "directory" in r.stderr
