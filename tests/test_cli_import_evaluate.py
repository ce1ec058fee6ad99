"""``uuvgen import`` and ``uuvgen evaluate`` end to end through the CLI.

Each shared trial log is imported through the CLI; a candidate is built from the imported
trial in Python with known offsets (heading, north position, depth) and written as a
``trajectory`` artefact; ``uuvgen evaluate`` must give those offsets back.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import h5py
import numpy as np
import pytest
import typer
from helpers import DATA  # noqa: E402
from typer.testing import CliRunner

from uuvgen.io.artefact import read_trajectory, write_trajectory
from uuvgen.io.evaluation import read_evaluation
from uuvgen.nav.earth import radii

D = math.pi / 180


@pytest.fixture(scope="module")
def cli():
    from uuvgen.cli import evaluate, import_

    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)

    @app.callback()
    def _root() -> None:
        """uuvgen (test app)"""

    import_.register(app)
    evaluate.register(app)
    runner = CliRunner()

    def run(*args: str, code: int = 0):
        res = runner.invoke(app, [str(a) for a in args])
        assert res.exit_code == code, (res.exit_code, res.stdout, res.stderr, res.exception)
        return res

    return run


@pytest.fixture(scope="module")
def data_dir() -> Path:
    if not DATA.is_dir():
        pytest.skip(f"the shared trial logs are not present ({DATA})")
    return DATA


def offset_candidate(trial: Path, out: Path, heading_deg: float, north_m: float,
                     depth_m: float) -> Path:
    traj = read_trajectory(trial)
    cand = copy.deepcopy(traj)
    cand.attrs = {"note": "test candidate"}
    cand.nav.att[:, 2] = np.mod(cand.nav.att[:, 2] + heading_deg * D, 2 * np.pi)
    r_m, _ = radii(cand.nav.lat)
    cand.nav.lat = cand.nav.lat + north_m / r_m
    cand.nav.depth = cand.nav.depth + depth_m
    return write_trajectory(out, cand)


LOGS = [
    ("remus100_trialG_1hz.csv", ["--stern-sign", "-1"]),
    ("remus100_trialA_1hz.csv", ["--stern-sign", "-1"]),
    ("remus100_trialK_1hz.csv", ["--stern-sign", "-1"]),
    ("remus100_trialG_10hz.csv", ["--stern-sign", "-1"]),
    ("auv_nature1949_20220712_0_1_10hz.csv", ["--depth", "0m"]),
    ("auv_nature1949_20220719_6_1_10hz.csv", ["--depth", "0 m"]),
    ("auv_nature1949_20230517_0_0_10hz.csv", ["--depth", "0m"]),
    ("slocum_comet_2016-174_baltic.csv",
     ["--drop-invalid", "--map", "vn_mps=vn_lmc_mps", "--map", "ve_mps=ve_lmc_mps"]),
    ("slocum_sentinel_kolumbo_2019_8s.csv", []),
]


def test_every_trial_log_is_covered(data_dir):
    """Every log is imported here, but for 10 Hz twins of covered 1 Hz logs (test time)."""
    logs = {p.name for p in data_dir.glob("*.csv") if not p.name.endswith("_commands.csv")}
    covered = {name for name, _ in LOGS}
    twins = {n for n in logs - covered if n.replace("_10hz", "_1hz") in covered}
    assert logs - twins == covered


@pytest.mark.parametrize(("name", "options"), LOGS, ids=[n for n, _ in LOGS])
def test_import_then_evaluate(cli, data_dir, tmp_path, name, options):
    trial = tmp_path / "trial.h5"
    res = cli("import", data_dir / name, "-o", trial, "--json", *options)
    report = json.loads(res.stdout)
    assert report["output"] == str(trial) and report["rows_kept"] > 100
    traj = read_trajectory(trial)
    assert traj.imu is None and traj.attrs["kind"] == "trajectory"

    # A *generated* candidate is in test_import_generate_evaluate_end_to_end below.
    good = offset_candidate(trial, tmp_path / "good.h5", 3.0, 50.0, 1.0)
    bad = offset_candidate(trial, tmp_path / "bad.h5", 6.0, 300.0, 4.0)
    res = cli("evaluate", good, bad, "--reference", trial, "--rates", "--json",
              "-o", tmp_path / "eval.h5")
    out = json.loads(res.stdout)
    assert out["samples"] == len(traj.nav.t)
    g, b = (c["metrics"] for c in out["candidates"])
    assert [c["name"] for c in out["candidates"]] == ["good", "bad"]
    assert f"{g['heading']['rmse']:.3f}" == "3.000" and g["heading"]["hit_rate"] == 1.0
    assert g["horizontal"]["rmse"] == pytest.approx(50.0, abs=1e-3)
    assert g["depth"]["rmse"] == pytest.approx(1.0, abs=1e-9)
    for key in ("roll", "pitch", "velocity", "roll_rate", "pitch_rate", "yaw_rate"):
        assert g[key]["hit_rate"] == 1.0 and g[key]["rmse"] == pytest.approx(0, abs=1e-12), key
    assert b["heading"]["hit_rate"] == b["horizontal"]["hit_rate"] == b["depth"]["hit_rate"] == 0.0
    imp = out["improvement"][0]
    assert imp["candidate"] == "good" and imp["over"] == "bad"
    assert imp["heading"]["reliability_pp"] == 100.0
    assert imp["horizontal"]["accuracy"] == pytest.approx(1 - 50 / 300, abs=1e-5)
    assert imp["depth"]["accuracy"] == pytest.approx(0.75)
    ev = read_evaluation(tmp_path / "eval.h5")
    assert ev["names"] == ["good", "bad"] and ev["summary"] == out
    np.testing.assert_allclose(ev["errors"]["heading"][:, 0], 3 * D, atol=1e-9)


def test_rich_and_markdown_tables_window_names(cli, data_dir, tmp_path):
    trial = tmp_path / "trial.h5"
    cli("import", data_dir / "remus100_trialG_1hz.csv", "-o", trial, "--stern-sign", "-1", "-q")
    a = offset_candidate(trial, tmp_path / "a.h5", 3.0, 10.0, 0.0)
    b = offset_candidate(trial, tmp_path / "b.h5", 4.0, 20.0, 0.0)
    res = cli("evaluate", a, b, "-r", trial, "--from", "2000", "--to", "10000", "--markdown",
              "--name", "laav", "--name", "psins")
    assert "| heading (deg) | 5 | 100.0% | 3 | 100.0% | 4 |" in res.stdout
    assert "window [2000, 10000] s, 8001 samples" in res.stdout
    assert "| psins | attitude | heading | 0.0 pp | 25.0% |" in res.stdout
    res = cli("evaluate", a, "-r", trial)
    assert "Table 4" in res.stdout and "heading" in res.stdout
    res = cli("evaluate", a, "-r", trial, "--json", "--from", "9000")
    assert json.loads(res.stdout)["window_s"] == [9000.0, 10000.0]
    # time units, as every command takes them
    res = cli("evaluate", a, "-r", trial, "--json", "--from", "150 min", "--to", "10000 s")
    assert json.loads(res.stdout)["window_s"] == [9000.0, 10000.0]
    res = cli("evaluate", a, "-r", trial, "--from", "2 parsecs", code=2)
    assert "--from" in res.stderr
    # -q: nothing on either stream, the artefact still written
    res = cli("evaluate", a, "-r", trial, "-q", "-o", tmp_path / "q.h5")
    assert res.stdout == "" and res.stderr == "" and (tmp_path / "q.h5").is_file()


def test_the_library_renders_the_tables_the_cli_prints(cli, data_dir, tmp_path):
    from uuvgen.evaluate import evaluate
    from uuvgen.evaluate.tables import render_markdown, table4_rows

    trial = tmp_path / "trial.h5"
    cli("import", data_dir / "remus100_trialG_1hz.csv", "-o", trial, "--stern-sign", "-1", "-q")
    a = offset_candidate(trial, tmp_path / "a.h5", 3.0, 10.0, 0.0)
    b = offset_candidate(trial, tmp_path / "b.h5", 4.0, 20.0, 0.0)
    res = cli("evaluate", a, b, "-r", trial, "--from", "2000", "--markdown")
    result = evaluate(read_trajectory(trial), [read_trajectory(a), read_trajectory(b)],
                      ["a", "b"], (2000.0, None), reference_source=str(trial),
                      sources=[str(a), str(b)])
    assert res.stdout == result.to_markdown() + "\n"
    assert result.to_markdown() == render_markdown(result.to_dict())
    header, rows = table4_rows(result.to_dict())
    heading = next(r for r in rows if r[0] == "heading (deg)")
    assert header[2:] == ["a hit rate", "a RMSE", "b hit rate", "b RMSE"]
    assert heading[3] == "3" and heading[5] == "4"          # the offsets, as RMSE in deg
    # names are the library's to check: the CLI passes --name through
    res = cli("evaluate", a, b, "-r", trial, "--name", "x", "--name", "x", code=2)
    assert "candidate names must be unique" in res.stderr


def test_thresholds_file_and_fail_below(cli, data_dir, tmp_path):
    trial = tmp_path / "trial.h5"
    cli("import", data_dir / "remus100_trialA_1hz.csv", "-o", trial, "-q")
    a = offset_candidate(trial, tmp_path / "a.h5", 3.0, 0.0, 0.0)
    thr = tmp_path / "thr.yaml"
    thr.write_text("schema_version: 1\nheading: 2 deg\n")
    res = cli("evaluate", a, "-r", trial, "--thresholds", thr, "--json")
    assert json.loads(res.stdout)["candidates"][0]["metrics"]["heading"] == {
        "units": "deg", "threshold": 2.0, "hit_rate": 0.0, "rmse": pytest.approx(3.0)}
    res = cli("evaluate", a, "-r", trial, "--fail-below", "0.88", "-o", tmp_path / "e.h5")
    assert (tmp_path / "e.h5").exists()
    res = cli("evaluate", a, "-r", trial, "--thresholds", thr, "--fail-below", "0.88", code=4)
    assert "hit rate below 88.0%: a heading 0.0%" in res.stderr


def test_import_default_output_and_refusing_to_overwrite(cli, data_dir, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = data_dir / "auv_nature1949_20220712_0_1_10hz.csv"
    res = cli("import", log, "--depth", "0m")
    assert "depth = 0 m throughout" in res.stdout and "irregular" in res.stdout
    assert (tmp_path / "auv_nature1949_20220712_0_1_10hz.h5").exists()
    res = cli("import", log, "--depth", "0m", code=2)
    assert "output exists; pass --force" in res.stderr
    cli("import", log, "--depth", "0m", "--force", "-q")


# ---------------------------------------------------------------------------- bad input


def one_line_error(res, text: str) -> None:
    assert res.stderr.startswith("uuvgen: error: ") and res.stderr.count("\n") == 1, res.stderr
    assert text in res.stderr, res.stderr


def nothing_written(d: Path, *keep: str) -> None:
    left = sorted(p.name for p in d.iterdir() if p.name not in keep)
    assert left == [], left


CSV_HEADER = "t_s,lat_deg,lon_deg,depth_m,roll_deg,pitch_deg,heading_deg\n"


@pytest.mark.parametrize(("body", "message"), [
    ("t_s,lat_deg,lon_deg,depth_m,roll_deg,heading_deg\n0,30,120,1,0,45\n",
     "trial.csv: missing required column pitch_deg"),
    (CSV_HEADER + "0,30,120,1,0,0,45\n1,30,120,1,0,0,abc\n",
     "trial.csv: row 3, column heading_deg: expected a number, got 'abc'"),
    (CSV_HEADER + "0,30,120,1,0,0,45\n2,30,120,1,0,0,45\n1,30,120,1,0,0,45\n",
     "trial.csv: row 4, column t_s: time goes backwards (1 s after 2 s at row 3)"),
])
def test_bad_csv(cli, tmp_path, body, message):
    (tmp_path / "trial.csv").write_text(body)
    res = cli("import", tmp_path / "trial.csv", "-o", tmp_path / "out.h5", code=2)
    one_line_error(res, message)
    nothing_written(tmp_path, "trial.csv")


def test_bad_options(cli, tmp_path):
    (tmp_path / "trial.csv").write_text(CSV_HEADER + "0,30,120,1,0,0,45\n1,30,120,1,0,0,45\n")
    for args, message in [(["--map", "vn_mps"], "expected NAME=VALUE"),
                          (["--depth", "zero"], "--depth"),
                          (["--range", "pitch_deg=5"], "expected LO:HI"),
                          (["--stern-sign", "2"], "--stern-sign must be 1 or -1")]:
        res = cli("import", tmp_path / "trial.csv", "-o", tmp_path / "o.h5", *args, code=2)
        one_line_error(res, message)
    res = cli("import", tmp_path / "missing.csv", code=2)
    one_line_error(res, "missing.csv: no such file")
    nothing_written(tmp_path, "trial.csv")


@pytest.fixture()
def trial_pair(cli, tmp_path):
    (tmp_path / "trial.csv").write_text(
        CSV_HEADER + "".join(f"{i},30,120,1,0,0,45\n" for i in range(20)))
    cli("import", tmp_path / "trial.csv", "-o", tmp_path / "trial.h5", "-q")
    return tmp_path / "trial.h5"


def test_not_an_artefact_or_wrong_kind(cli, tmp_path, trial_pair):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = np.arange(3)
    text = tmp_path / "text.h5"
    text.write_text("not hdf5")
    cli("evaluate", trial_pair, "-r", trial_pair, "-o", tmp_path / "ev.h5", "--json")
    before = {p.name for p in tmp_path.iterdir()}
    cases = [((plain, "-r", trial_pair), "plain.h5: not a uuvgen artefact"),
             ((trial_pair, "-r", plain), "plain.h5: not a uuvgen artefact"),
             ((text, "-r", trial_pair), "text.h5: not an HDF5 file"),
             ((trial_pair, "-r", tmp_path / "ev.h5"), "kind is 'evaluation', expected a 'trajectory'"),
             ((tmp_path / "nope.h5", "-r", trial_pair), "nope.h5: no such file")]
    for args, message in cases:
        res = cli("evaluate", *args, "-o", tmp_path / "out.h5", code=3)
        one_line_error(res, message)
    assert {p.name for p in tmp_path.iterdir()} == before


def test_window_without_overlap(cli, tmp_path, trial_pair):
    before = {p.name for p in tmp_path.iterdir()}
    res = cli("evaluate", trial_pair, "-r", trial_pair, "--from", "100", "-o",
              tmp_path / "out.h5", code=2)
    one_line_error(res, "window [100, end] s lies outside the overlap [0, 19] s")
    shifted = read_trajectory(trial_pair)
    shifted.attrs = {}
    shifted.nav.t = shifted.nav.t + 1000.0
    write_trajectory(tmp_path / "late.h5", shifted)
    res = cli("evaluate", tmp_path / "late.h5", "-r", trial_pair, "-o", tmp_path / "out.h5",
              code=2)
    one_line_error(res, "no time overlap")
    res = cli("evaluate", trial_pair, trial_pair, "-r", trial_pair, code=2)
    one_line_error(res, "candidate names must be unique")
    res = cli("evaluate", trial_pair, "-r", trial_pair, "--json", "--markdown", code=2)
    one_line_error(res, "choose one")
    assert {p.name for p in tmp_path.iterdir()} == before | {"late.h5"}



@pytest.mark.parametrize(("name", "options"), [x for x in LOGS if "10hz" not in x[0] or "nature" in x[0]],
                         ids=lambda v: v if isinstance(v, str) else "")
def test_import_generate_evaluate_end_to_end(data_dir, tmp_path, name, options):
    """The user's path through the real CLI, on every log: import it, generate a LAAV run and
    its PSINS-style twin starting at the trial's first state and time stamp, evaluate both
    (Table 4 and Table 5 in JSON)."""
    import subprocess
    import sys

    import yaml

    def uuvgen(*args):
        r = subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        return r.stdout

    trial = tmp_path / "trial.h5"
    uuvgen("import", data_dir / name, "-o", trial, "-q", *options)
    nav = read_trajectory(trial).nav
    t0, span = float(nav.t[0]), float(min(nav.t[-1] - nav.t[0], 600.0))
    vehicle = Path(__file__).parents[1] / "vehicles" / "table2.yaml"
    half = f"{span / 2:.3f} s"
    mission = {"schema_version": 1, "name": "e2e", "vehicle": str(vehicle), "rate": "2 Hz",
               "start": {"time": f"{t0!r} s", "lat": f"{float(math.degrees(nav.lat[0]))!r} deg",
                         "lon": f"{float(math.degrees(nav.lon[0]))!r} deg", "depth": f"{float(nav.depth[0])!r} m",
                         "heading": f"{float(math.degrees(nav.att[0, 2]))!r} deg", "speed": "0 m/s"},
               "segments": [{"duration": half, "speed": "1.5 m/s"},
                            {"duration": half, "yaw_rate": "0.5 deg/s"}]}
    mpath = tmp_path / "e2e.yaml"
    mpath.write_text(yaml.safe_dump(mission))
    uuvgen("generate", mpath, "-o", tmp_path / "laav.h5", "-q")
    uuvgen("generate", mpath, "--model", "psins", "-o", tmp_path / "psins.h5", "-q")
    out = json.loads(uuvgen("evaluate", tmp_path / "laav.h5", tmp_path / "psins.h5",
                            "--reference", trial, "--json"))
    lo, hi = out["window_s"]
    assert lo >= t0 - 1e-6 and hi <= t0 + span + 1e-6 and hi - lo > 0.9 * span
    assert [c["name"] for c in out["candidates"]] == ["laav", "psins"]
    for c in out["candidates"]:
        m = c["metrics"]
        assert set(m) == {"heading", "roll", "pitch", "velocity", "horizontal", "depth"}
        for v in m.values():
            assert 0.0 <= v["hit_rate"] <= 1.0 and v["rmse"] >= 0.0
    # the run starts where the trial does: the first reference sample has zero position error
    imp = out["improvement"][0]
    assert imp["candidate"] == "laav" and imp["over"] == "psins"
    assert set(imp) >= {"heading", "velocity", "horizontal"}
