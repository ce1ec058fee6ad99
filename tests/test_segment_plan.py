"""The inferred mission plan, the `segments` artefact, and `uuvgen segment` as a user runs
it: plan round trip through YAML and `generate`, retrace of generated and shipped trials,
artefact round trip, CLI outputs, errors and exit codes."""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from helpers import DATA, MISSIONS, VEHICLES
from helpers.segment_synth import TABLE3, make_trial
from test_segment_optics import _noisy, read_remus_csv

from uuvgen.errors import InputError
from uuvgen.segment import TrialSegmenter, infer_plan, plan_document, plan_durations, plan_to_yaml


@pytest.fixture(scope="module")
def table3_trial():
    from uuvgen.generate import generate, load_inputs

    clean = generate(load_inputs(MISSIONS / "table3.yaml", imu="none", rate_hz=1.0))
    return clean, _noisy(clean, seed=4)


def _validate_mission(plan):
    """The plan's YAML mapping validated as a Mission: the same Mission the plan holds."""
    from uuvgen.config.loader import validate
    from uuvgen.config.mission import Mission

    mission = validate(Mission, plan_document(plan), "plan.yaml")
    assert mission == plan.mission
    return mission


def test_plan_round_trips_through_yaml_and_the_mission_schema(table3_trial):
    _, trial = table3_trial
    seg = TrialSegmenter(t_from=50.0, t_to=3500.0, trial_name="t3.h5").fit(trial)
    plan = infer_plan(seg.segments_, trial)
    text = plan_to_yaml(plan, header="inferred\nsecond line")
    assert text.startswith("# inferred\n# second line\n")
    back = yaml.safe_load(text)
    assert back == plan_document(plan)
    assert list(back) == ["schema_version", "name", "rate", "seed", "start", "segments"]
    assert "vehicle" not in back and back["rate"] == "1 Hz" and back["seed"] == 0
    assert plan_durations(plan).sum() == pytest.approx(3450.0, abs=1e-6)
    mission = _validate_mission(plan)
    assert mission.start.time == 50.0 and mission.duration == pytest.approx(3450.0)
    # the start is the trial's state at T0
    nav = trial.nav
    assert mission.start.lat == pytest.approx(nav.lat[50], abs=1e-10)
    assert mission.start.heading == pytest.approx(nav.att[50, 2], abs=1e-5)
    assert mission.start.depth == pytest.approx(nav.depth[50], abs=1e-3)
    # the union of the three lists' boundaries
    starts = 50.0 + np.r_[0.0, np.cumsum(plan_durations(plan))[:-1]]
    bounds = {s.start_s for lst in (seg.speed_, seg.horizontal_, seg.vertical_) for s in lst}
    np.testing.assert_allclose(starts, sorted(bounds), atol=1e-6)
    for row in back["segments"]:
        assert set(row) == {"duration", "speed", "yaw_rate", "pitch"}


def test_plan_targets_are_the_commanded_ones(table3_trial):
    clean, trial = table3_trial
    seg = TrialSegmenter().fit(trial)
    mission = _validate_mission(infer_plan(seg.segments_, trial, yaw_targets="steady",
                                                 pitch_targets="steady"))
    c = clean.commands
    t = 0.0
    for s in mission.segments:
        mid = t + s.duration / 2
        t += s.duration
        k = np.searchsorted(c.t, mid, "right") - 1
        if s.duration < 60:  # slivers between the channels' estimates of one switch
            continue
        assert s.yaw_rate == pytest.approx(c.yaw_rate[k], abs=math.radians(0.005))
        assert s.pitch == pytest.approx(c.pitch[k], abs=math.radians(0.01))
        assert s.speed == pytest.approx(c.speed[k], abs=0.02)


def _retrace(trial, plan, vehicle, tmp_path):
    from uuvgen.evaluate import evaluate
    from uuvgen.generate import generate, load_inputs

    p = tmp_path / "plan.yaml"
    p.write_text(plan_to_yaml(plan))
    run = generate(load_inputs(p, vehicle=vehicle, imu="none"))
    res = evaluate(trial, [run], names=["plan"])
    return {k: v.hit_rate for k, v in res.scores[0].items()}


def test_plan_retraces_a_generated_trial(table3_trial, tmp_path):
    clean, trial = table3_trial
    seg = TrialSegmenter().fit(trial)
    hits = _retrace(clean, infer_plan(seg.segments_, trial), VEHICLES / "table2.yaml", tmp_path)
    # the Table 4 thresholds: heading 5 deg, roll 0.2 deg, pitch 1 deg, 0.2 m/s, 250 m, 3 m
    assert min(hits.values()) >= 0.95, hits


def test_plan_retraces_the_remus_trial_with_the_shipped_vehicle(tmp_path):
    path = DATA / "remus100_trialG_1hz.csv"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    trial, _ = read_remus_csv(path)
    seg = TrialSegmenter().fit(trial)
    hits = _retrace(trial, infer_plan(seg.segments_, trial), VEHICLES / "table2.yaml", tmp_path)
    # measured: heading 0.99, pitch 0.95, velocity 0.97, position 1.00, depth 0.72, roll
    # 0.02. Roll: the paper's vehicle has no roll trim, REMUS rolls 0.3-1.7 deg from its
    # propeller torque (identify's job). Depth: the LAAV model's depth rate is -u sin(theta)
    # (no heave w), and the paper's pitch is slow (wn5 = 0.066 rad/s) where REMUS settles in
    # seconds, so each dive/climb leaves a metre or so (DESIGN.md: a known limit).
    assert hits["heading"] >= 0.95 and hits["velocity"] >= 0.95 and hits["horizontal"] >= 0.95
    assert hits["pitch"] >= 0.9 and hits["depth"] >= 0.6


def test_plan_from_logged_commands(tmp_path):
    path = DATA / "remus100_trialG_1hz.csv"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    trial, d = read_remus_csv(path)
    seg = TrialSegmenter(t_to=2000.0).fit(trial)
    plan = infer_plan(seg.segments_, trial, commands=True)
    mission = _validate_mission(plan)
    for row in plan_document(plan)["segments"]:
        assert set(row) == {"duration", "speed", "rudder", "stern"}
    # a segment inside the first rudder command (60-155.5 s: 1.1 deg) plans 1.1 deg
    t = np.r_[0.0, np.cumsum([s.duration for s in mission.segments])]
    k = int(np.searchsorted(t, 100.0, "right") - 1)
    assert math.degrees(mission.segments[k].rudder) == pytest.approx(1.1, abs=1e-6)
    no_cmd = copy.deepcopy(trial)
    no_cmd.commands = None
    with pytest.raises(InputError, match="no rudder/stern commands"):
        infer_plan(seg.segments_, no_cmd, commands=True)


def test_a_commands_plan_starts_its_segments_at_the_logged_switches():
    # the log states when each command switched: the plan cuts there (the first sample
    # at or after), not at the plane segments' estimates of it, so every segment holds
    # one command exactly
    path = DATA / "remus100_trialA_1hz.csv"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    trial, _ = read_remus_csv(path)
    seg = TrialSegmenter(t_from=2000.0, t_to=3000.0).fit(trial)
    mission = _validate_mission(infer_plan(seg.segments_, trial, commands=True))
    table = np.genfromtxt(DATA / "remus100_trialA_commands.csv", delimiter=",", names=True)
    starts = 2000.0 + np.r_[0.0, np.cumsum([s.duration for s in mission.segments])[:-1]]
    ts = table["t_start_s"]
    inside = (ts > 2000.0) & (ts < 3000.0)
    for name in ("rudder_cmd_deg", "stern_cmd_deg"):
        changed = np.r_[False, np.diff(table[name]) != 0] & inside
        for t_sw in ts[changed]:
            # the 1 Hz log holds the new value from the first whole second after it
            assert np.min(np.abs(starts - np.ceil(t_sw))) < 1e-6, (name, t_sw)
    for s, t0 in zip(mission.segments, starts, strict=True):
        k = int(np.searchsorted(ts, t0 + 0.5 * s.duration, "right") - 1)
        assert math.degrees(s.rudder) == pytest.approx(table["rudder_cmd_deg"][k], abs=1e-6)
        # read_remus_csv flips the stern plane to uuvgen's sign (nose up)
        assert math.degrees(s.stern) == pytest.approx(-table["stern_cmd_deg"][k], abs=1e-6)


def test_segments_artefact_round_trip(tmp_path, table3_trial):
    from uuvgen.errors import ArtefactError
    from uuvgen.io.artefact import open_artefact, write_trajectory
    from uuvgen.io.segments import read_segments, trial_identity, write_segments

    _, trial = table3_trial
    src = write_trajectory(tmp_path / "t.h5", trial)
    seg = TrialSegmenter(trial_name=str(src)).fit(trial)
    result = seg.segments_
    result.source = trial_identity(src, trial)
    out = write_segments(tmp_path / "s.h5", result)
    back = read_segments(out)
    assert back.to_json() == result.to_json()
    assert back.params == json.loads(json.dumps(result.params))
    # the trial logs u (generated): the segmenter analysed it, and the artefact says so
    assert result.speed_source_used == back.speed_source_used == "u"
    assert back.source["sha256"] == result.source["sha256"] and len(back.source["sha256"]) == 64
    back.check_tiling()
    with open_artefact(out, "segments") as f:
        assert f.attrs["kind"] == "segments"
        for ch in ("speed", "horizontal", "vertical"):
            for name, ds in f[ch].items():
                assert "units" in ds.attrs, (ch, name)
        assert f["horizontal/mean_yaw_rate"].attrs["units"] == "rad/s"
    with pytest.raises(ArtefactError, match="expected a 'segments'"):
        read_segments(src)
    with pytest.raises(Exception, match="exists"):
        write_segments(out, result)


# --- the command line ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def trial_file(tmp_path_factory):
    from uuvgen.io.artefact import write_trajectory

    d = tmp_path_factory.mktemp("seg")
    s = make_trial(TABLE3, rate_hz=1.0, seed=1)
    write_trajectory(d / "trial.h5", s.trajectory)
    short = make_trial([(30.0, 1.5, 0, 0)], rate_hz=1.0, seed=0)
    write_trajectory(d / "short.h5", short.trajectory)
    return d


def _runner():
    import typer
    from typer.testing import CliRunner

    from uuvgen.cli import segment

    app = typer.Typer()
    segment.register(app)

    @app.callback()
    def _root() -> None:  # keep `segment` a subcommand
        pass

    return app, CliRunner()


def test_cli_writes_artefact_plan_plot_and_json(trial_file):
    app, runner = _runner()
    d = trial_file
    r = runner.invoke(app, ["segment", str(d / "trial.h5"), "-o", str(d / "s.h5"),
                            "--plan", str(d / "plan.yaml"), "--plot", str(d / "s.png"),
                            "--json", "--from", "0", "--to", "3600 s"])
    assert r.exit_code == 0, r.output
    js = json.loads(r.stdout)
    assert js["trial"] == str(d / "trial.h5") and js["window_s"] == [0.0, 3600.0]
    for ch in ("speed", "horizontal", "vertical"):
        rows = js[ch]
        assert rows[0]["start_s"] == 0.0 and rows[-1]["end_s"] == 3600.0
        assert all(a["end_s"] == b["start_s"] for a, b in zip(rows[:-1], rows[1:], strict=True))
    assert {r["label"] for r in js["horizontal"]} == {"straight", "turn_port", "turn_starboard"}
    assert {r["label"] for r in js["vertical"]} == {"level", "dive", "climb"}
    from uuvgen.segment.plan import validated_plan

    plan = validated_plan(yaml.safe_load((d / "plan.yaml").read_text()))
    assert plan_durations(plan).sum() == pytest.approx(3600.0)
    assert (d / "s.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # refuses to overwrite without --force; --force does
    r = runner.invoke(app, ["segment", str(d / "trial.h5"), "-o", str(d / "s.h5")])
    assert r.exit_code == 2
    r = runner.invoke(app, ["segment", str(d / "trial.h5"), "-o", str(d / "s.h5"), "--force",
                            "-q", "--gpr-window", "40 s", "--yaw-threshold", "0.03 deg/s"])
    assert r.exit_code == 0, r.output


@pytest.mark.parametrize("args, message", [
    (["short.h5", "--json"], "needs at least 70 s"),
    (["trial.h5", "--json", "--from", "100", "--to", "5000"], "outside the trial"),
    (["trial.h5", "--json", "--from", "1 h", "--to", "10 min"], "is empty"),
    (["trial.h5"], "nothing to write"),
    (["trial.h5", "--json", "--yaw-targets", "median"], "--yaw-targets"),
    (["trial.h5", "--json", "--gpr-window", "3 m"], "--gpr-window"),
    (["trial.h5", "--plan", "p.yaml", "--commands"], "no rudder/stern commands"),
    (["nosuch.h5", "--json"], "no such file"),
])
def test_cli_bad_input_one_line_exit_2(trial_file, args, message):
    import os

    app, runner = _runner()
    cwd = os.getcwd()
    os.chdir(trial_file)
    try:
        r = runner.invoke(app, ["segment", *args])
    finally:
        os.chdir(cwd)
    assert r.exit_code in (2, 3), r.output
    assert message in r.output and r.output.count("uuvgen: error:") == 1


def test_cli_summary_is_data_on_stdout_like_every_command(trial_file):
    d = trial_file
    r = subprocess.run([sys.executable, "-m", "uuvgen", "segment", str(d / "trial.h5"), "-o",
                        str(d / "summary.h5"), "--to", "60 min", "--force"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert "window" in r.stdout and "0 .. 3600 s" in r.stdout
    assert "segments:" in r.stdout and str(d / "summary.h5") in r.stdout


def test_cli_no_speed_or_attitude_and_real_exit_code(trial_file):
    import h5py

    d = trial_file
    for drop, message in (("att", "no attitude"), ("vel", "no speed")):
        bad = d / f"no_{drop}.h5"
        bad.write_bytes((d / "trial.h5").read_bytes())
        with h5py.File(bad, "r+") as f:
            if drop == "att":
                f["nav/att"][...] = np.nan
            else:
                del f["nav/vel_b"]
                f["nav/vel_n"][...] = np.nan
        r = subprocess.run([sys.executable, "-m", "uuvgen", "segment", str(bad), "--json"],
                           capture_output=True, text=True)
        assert r.returncode == 2, r.stderr
        assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1
        assert r.stdout == ""


def test_cli_plan_with_vehicle_is_lag_compensated_and_generates(tmp_path):
    """`segment --plan --vehicle`: the plan's targets are re-estimated for that vehicle, the
    plan still validates as a mission, and generate runs it; --vehicle without --plan is an
    error."""
    import subprocess
    import sys

    from helpers import DATA, VEHICLES

    def run(*args):
        return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)],
                              capture_output=True, text=True)

    trial = tmp_path / "trial.h5"
    assert run("import", DATA / "remus100_trialG_1hz.csv", "--stern-sign", "-1", "-o", trial,
               "-q").returncode == 0
    plain, lag = tmp_path / "plain.yaml", tmp_path / "lag.yaml"
    veh = VEHICLES / "table2.yaml"
    assert run("segment", trial, "--to", "1500", "--plan", plain, "-q").returncode == 0
    r = run("segment", trial, "--to", "1500", "--plan", lag, "--vehicle", veh, "-q")
    assert r.returncode == 0, r.stderr
    a, b = (yaml.safe_load(p.read_text()) for p in (plain, lag))
    assert len(a["segments"]) == len(b["segments"])
    assert a["segments"] != b["segments"]            # targets changed for the vehicle
    r = run("generate", lag, "--vehicle", veh, "--imu", "none", "-o", tmp_path / "g.h5", "-q")
    assert r.returncode == 0, r.stderr
    r = run("segment", trial, "-o", tmp_path / "s.h5", "--vehicle", veh)
    assert r.returncode == 2 and "--vehicle" in r.stderr
