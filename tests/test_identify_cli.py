"""`uuvgen identify` as a user runs it: the design card's bare usage, the vehicle file that
`generate` reads unchanged, the report artefact and Figure 7, JSON, reproducibility, and
bad input (a window outside the trial, a channel without segments of its kind)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
import typer
import yaml
from helpers import write_yaml
from helpers.identify_synth import KNOWN, MISSION, noisy
from typer.testing import CliRunner

# a short trial: a speed change, a turn and its recovery, a dive and its return
SHORT = [
    {"duration": "100 s", "speed": "2 m/s"}, {"duration": "60 s", "speed": "3 m/s"},
    {"duration": "200 s", "rudder": "25 deg"}, {"duration": "250 s"},
    {"duration": "100 s", "stern": "-15 deg"}, {"duration": "100 s"},
]


@pytest.fixture(scope="module")
def trial_file(tmp_path_factory):
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    d = tmp_path_factory.mktemp("identify_cli")
    v = write_yaml(d / "known.yaml", KNOWN)
    m = write_yaml(d / "short.yaml", {**MISSION, "segments": SHORT})
    traj = noisy(generate(load_inputs(m, vehicle=v, imu="none")))
    return write_trajectory(d / "trial.h5", traj)


@pytest.fixture(scope="module")
def cli():
    from uuvgen.cli import identify

    app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)

    @app.callback()
    def _root() -> None:
        """uuvgen (test app)"""

    identify.register(app)
    runner = CliRunner()

    def run(*args, code: int = 0):
        res = runner.invoke(app, ["identify", *map(str, args)])
        assert res.exit_code == code, (res.exit_code, res.stdout, res.stderr, res.exception)
        return res

    return run


def test_bare_usage_prints_table2_and_writes_the_vehicle_beside_the_trial(cli, trial_file):
    out = trial_file.parent / "trial.vehicle.yaml"
    res = cli(trial_file)
    assert out.is_file()
    for symbol in ("ξ1", "ωn1", "K_δωz", "ξ2", "ωn2", "ξ3", "ωn3", "ς", "ξ4", "ωn4", "K_δs",
                   "ξ5", "ωn5"):
        assert symbol in res.stdout
    assert "Fit RMSE" in res.stdout
    # generate reads it unchanged, units and all
    from uuvgen.config.loader import load
    from uuvgen.config.vehicle import Vehicle

    veh, text = load(Vehicle, out)
    doc = yaml.safe_load(text)
    assert doc["yaw"]["gain"].endswith("deg/s/rad") and doc["roll"]["trim"].endswith("(m/s)^2")
    rec = doc["roll"]["recovery"]
    assert veh.roll.recovery.decay == pytest.approx(veh.roll.recovery_xi * veh.roll.recovery_wn,
                                                    rel=1e-4)
    assert set(rec) == {"decay", "zeta", "omega_n"}
    prov = doc["provenance"]
    assert prov["trial"] == str(trial_file) and prov["seed"] == 0 and len(prov["trial_sha256"]) == 64
    assert prov["window"] == ["0 s", "810 s"]
    assert set(prov["fit_rmse"]) == {"speed", "yaw_rate", "roll", "pitch"}
    assert prov["tool"].startswith("uuvgen ")
    assert veh.yaw.gain == pytest.approx(np.radians(1.7076), rel=0.03)   # K at 3 m/s
    out.unlink()


def test_vehicle_drives_generate_and_same_seed_gives_the_same_file(cli, trial_file, tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    cli(trial_file, "-o", a, "--generations", 30, "-q")
    cli(trial_file, "-o", b, "--generations", 30, "-q")
    assert a.read_bytes() == b.read_bytes()
    cli(trial_file, "-o", a, "--generations", 30, "-q", code=2)        # exists: --force
    from uuvgen.generate import generate, load_inputs

    plan = write_yaml(tmp_path / "plan.yaml", {**MISSION, "segments": SHORT})
    run = generate(load_inputs(plan, vehicle=a, imu="none"))
    assert np.all(np.isfinite(run.nav.att))


def test_json_report_and_figure7(cli, trial_file, tmp_path):
    rep, fig = tmp_path / "identify.h5", tmp_path / "fits.png"
    res = cli(trial_file, "-o", tmp_path / "v.yaml", "--report", rep, "--plot", fig,
              "--generations", 30, "--json", "--seed", 3)
    info = json.loads(res.stdout)
    assert info["seed"] == 3 and info["window_s"] == [0.0, 810.0]
    rows = {r["key"]: r for r in info["table2"]}
    assert rows["omega_n2"]["identified"] and rows["omega_n2"]["unit"] == "rad/s"
    assert set(info["stages"]["yaw"]) >= {"global", "polish", "best"}
    from uuvgen.io.identification import read_identification
    from uuvgen.plot.identify import plot_artefact

    data = read_identification(rep)
    assert data["attrs"]["kind"] == "identification" and data["attrs"]["seed"] == 3
    for ch in ("speed", "yaw", "roll", "pitch"):
        rec = data[ch]
        np.testing.assert_allclose(rec["measured"] - rec["model"], rec["residual"], atol=1e-12)
        assert len(rec["history"]["best"]) == 30
        rmse = float(np.sqrt(np.mean(rec["residual"] ** 2)))
        assert rmse == pytest.approx(data["attrs"]["rmse"][ch], rel=1e-9)
    assert yaml.safe_load(data["attrs"]["vehicle_yaml"])["name"] == "trial-identified"
    assert fig.stat().st_size > 10_000
    assert plot_artefact(rep, tmp_path / "again.png").stat().st_size > 10_000


def test_a_channel_without_its_segments_is_named_and_the_rest_identified(cli, trial_file,
                                                                       tmp_path):
    # 0..150 s: the speed change only, no turn, no dive
    res = cli(trial_file, "--to", 150, "-o", tmp_path / "v.yaml", "--generations", 20,
              "--json")
    info = json.loads(res.stdout)
    rows = {r["key"]: r for r in info["table2"]}
    assert rows["xi_1"]["identified"] and rows["omega_n1"]["identified"]
    for key in ("xi_2", "omega_n2", "K_dwz", "xi_5", "omega_n5", "K_ds", "xi_3", "omega_n3"):
        assert not rows[key]["identified"]
    notes = " ".join(info["notes"])
    assert "yaw: the window holds no turn" in notes
    assert "pitch: the window holds no dive or climb" in notes
    assert "roll: the window holds no turn" in notes
    doc = yaml.safe_load((tmp_path / "v.yaml").read_text())
    assert doc["yaw"]["omega_n"] == "1.235 rad/s"          # the prior (Table 2)
    assert "xi_2" in doc["provenance"]["kept_from_prior"]


def test_segments_artefact_and_no_commands(cli, trial_file, tmp_path):
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.segments import write_segments
    from uuvgen.segment import TrialSegmenter

    seg = TrialSegmenter().fit(read_trajectory(trial_file)).segments_
    seg_file = write_segments(tmp_path / "seg.h5", seg)
    res = cli(trial_file, "--segments", seg_file, "--no-commands", "-o", tmp_path / "v.yaml",
              "--generations", 20, "--json")
    info = json.loads(res.stdout)
    rows = {r["key"]: r for r in info["table2"]}
    assert not rows["K_dwz"]["identified"] and rows["K_dwz"]["note"] == "no command logged"
    assert rows["xi_2"]["identified"]
    assert any("kept from the prior" in n for n in info["notes"])


def test_bad_input_is_one_line_and_exit_2(trial_file, tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "uuvgen", "identify", *map(str, args)],
                              capture_output=True, text=True)

    r = run(trial_file, "--from", 5000, "-o", tmp_path / "v.yaml")
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("uuvgen: error: --from: ") and "outside the trial" in r.stderr
    assert r.stderr.count("\n") == 1 and not (tmp_path / "v.yaml").exists()
    r = run(trial_file, "--optimizer", "sa", "-o", tmp_path / "v.yaml")
    assert r.returncode == 2 and "--optimizer: expected diga or de" in r.stderr
    r = run(tmp_path / "missing.h5")
    assert r.returncode == 3 and "no such file" in r.stderr


def test_compare_runs_both_optimisers(cli, trial_file, tmp_path):
    res = cli(trial_file, "-o", tmp_path / "v.yaml", "--generations", 15, "--compare",
              "--json")
    cmp = json.loads(res.stdout)["compare"]
    for ch in ("speed", "yaw", "roll", "pitch"):
        row = cmp[ch]
        assert {"diga", "diga+polish", "de", "de+polish"} <= set(row) and row["lowest"]
    res = cli(trial_file, "-o", tmp_path / "w.yaml", "--generations", 15, "--compare",
              "--optimizer", "de", "--no-polish")
    assert "Optimisers compared" in res.stdout and "de final" in res.stdout
