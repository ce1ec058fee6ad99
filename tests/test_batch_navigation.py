"""``uuvgen batch`` with aiding sensors and the reference filter: sensor noise drawn per run
like ``uuvgen generate --sensors --seed``, the filter run in the worker from memory like
``uuvgen navigate`` on the file, Bar-Shalom's ANEES/ANIS tests across runs (a tuned filter
inside the chi-square band, a mistuned one flagged optimistic), bad input, the schema."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time

import distributed  # noqa: F401  (uuvgen[batch], installed by make install: never skipped)
import h5py
import numpy as np
import pytest
from helpers import VEHICLES, write_yaml
from scipy.stats import chi2

from uuvgen.batch.planner import MANIFEST, load_study, make_plan
from uuvgen.batch.runner import run_batch
from uuvgen.batch.summary import summarize
from uuvgen.errors import ConfigError

SEGMENTS = [{"duration": "40 s", "speed": "2.5 m/s"},
            {"duration": "40 s", "rudder": "-20 deg", "stern": "10 deg"},
            {"duration": "40 s", "rudder": "15 deg", "stern": "-10 deg"}]
# a tactical IMU without scale factor and misalignment (the filter does not model those)
IMU = {"schema_version": 1, "name": "tactical-no-sf",
       "gyro": {"arw": "0.125 deg/sqrt(h)", "bias_instability": "1 deg/h",
                "correlation_time": "300 s"},
       "accel": {"bias_repeatability": "1 mg", "vrw": "0.065 ft/s/sqrt(h)"}}
# the filter told the IMU is ten times better than it is
IMU_10X_BETTER = {"schema_version": 1, "name": "told-10x-better",
                  "gyro": {"arw": "0.0125 deg/sqrt(h)", "bias_instability": "0.1 deg/h",
                           "correlation_time": "300 s"},
                  "accel": {"bias_repeatability": "0.1 mg", "vrw": "0.0065 ft/s/sqrt(h)"}}
SUITE = {"schema_version": 1, "name": "dvl-depth",
         "dvl": {"rate": "5 Hz", "latency": "0.05 s", "lever_arm": ["0.4 m", "0 m", "0.15 m"],
                 "misalignment": ["0 deg", "0 deg", "45 deg"], "beam_noise": "0.004 m/s",
                 "scale_factor": "0.2 %", "beam_bias": "0.0005 m/s", "max_altitude": "30 m"},
         "pressure": {"rate": "1 Hz", "lever_arm": ["-0.3 m", "0 m", "0 m"], "noise": "0.01 dbar",
                      "bias": "0.05 dbar"}}
RUNS = 15


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """A 120 s, 10 Hz mission with a seabed (no suite of its own), its IMU and a suite."""
    d = tmp_path_factory.mktemp("batchnav")
    shutil.copy(VEHICLES / "table2.yaml", d / "v.yaml")
    write_yaml(d / "imu.yaml", IMU)
    write_yaml(d / "better.yaml", IMU_10X_BETTER)
    write_yaml(d / "suite.yaml", SUITE)
    write_yaml(d / "m.yaml", {
        "schema_version": 1, "name": "aided", "vehicle": "v.yaml", "imu": "imu.yaml",
        "rate": "10 Hz", "seed": 1, "date": "2026-06-15", "seabed": {"depth": "30 m"},
        "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m",
                  "heading": "89.25 deg", "speed": "2 m/s"}, "segments": SEGMENTS})
    return d


def _study(d, name, **extra):
    doc = {"schema_version": 1, "name": name, "missions": ["m.yaml"], "runs": RUNS, "seed": 11,
           "sensors": "suite.yaml"}
    doc.update(extra)
    return write_yaml(d / f"{name}.yaml", doc)


def _plan(path):
    study, text = load_study(path)
    return make_plan(study, path, text)


def _uuvgen(*args):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True)


def _aiding(path) -> dict[str, np.ndarray]:
    with h5py.File(path, "r") as f:
        out = {}
        f["aiding"].visititems(lambda n, o: out.__setitem__(n, o[()])
                               if isinstance(o, h5py.Dataset) else None)
        for k in ("imu/dv", "imu/dtheta", "nav/att", "nav/lat", "nav/depth"):
            out[k] = f[k][()]
        if "consistency" in f:
            for k, ds in f["consistency"].items():
                out[f"consistency/{k}"] = ds[()]
        return out


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)


# ---- aiding sensors in a study ------------------------------------------------------------
def test_aiding_is_drawn_per_run_as_generate_draws_it_on_any_number_of_workers(world, tmp_path):
    """Sequential seeds: run j is `uuvgen generate --sensors SUITE --seed seed+j`, /aiding
    included, with the run's drawn suite (its sensors_yaml) as SUITE; 1 and 2 workers give
    the same arrays (the filter's NEES series too); the runs' noise differs, their truth (and
    error-free sensor values) not."""
    study = _study(world, "draws", runs=3, seeds="sequential", navigate={}, vary={
        "sensors.dvl.beam_noise": {"dist": "uniform", "low": "2 mm/s", "high": "6 mm/s"},
        "sensors.dvl.lever_arm": {"dist": "normal", "mean": "0.2 m", "std": "0.1 m",
                                  "per_axis": True}})
    plan = _plan(study)
    assert len(plan.truths) == 1    # sensor terms (mounting included) leave the truth alone
    one = run_batch(plan, tmp_path / "w1", workers=1, processes=False)
    two = run_batch(plan, tmp_path / "w2", workers=2, processes=False)
    assert one["done"] == two["done"] == 3
    runs = [_aiding(tmp_path / "w1" / r.name) for r in plan.runs]
    for r, a in zip(plan.runs, runs, strict=True):
        assert _same(a, _aiding(tmp_path / "w2" / r.name)), r.name
    assert not np.array_equal(runs[0]["dvl/vel"], runs[1]["dvl/vel"], equal_nan=True)
    assert np.array_equal(runs[0]["nav/att"], runs[1]["nav/att"])
    assert np.array_equal(runs[0]["pressure/depth_true"], runs[1]["pressure/depth_true"])
    # the drawn terms are the run's: in its suite, its file and the manifest
    r = plan.runs[2]
    with h5py.File(tmp_path / "w1" / r.name, "r") as f:
        drawn = f.attrs["sensors_yaml"]
    assert r.sensors.dvl.beam_noise == pytest.approx(float(
        r.draws["sensors.dvl.beam_noise"].split()[0]), rel=1e-12)
    assert 0.002 <= r.sensors.dvl.beam_noise <= 0.006 and len(set(r.sensors.dvl.lever_arm)) == 3
    assert json.loads((tmp_path / "w1" / MANIFEST).read_text())["runs"][2]["draws"] == \
        json.loads(json.dumps(r.draws))
    # ... and `generate` with that suite and the run's seed makes the same run
    (tmp_path / "drawn.yaml").write_text(drawn)
    g = _uuvgen("generate", world / "m.yaml", "--sensors", tmp_path / "drawn.yaml", "--seed",
                r.seed, "-o", tmp_path / "gen.h5", "-q")
    assert g.returncode == 0, g.stderr
    gen = _aiding(tmp_path / "gen.h5")
    assert "consistency/nees" in runs[2] and "consistency/nees" not in gen
    assert r.seed == 11 + 2 and _same({k: v for k, v in runs[2].items()
                                       if not k.startswith("consistency/")}, gen)


def test_sensor_terms_are_validated_like_the_other_keys(world):
    def refused(**extra):
        with pytest.raises(ConfigError) as err:
            _plan(_study(world, "bad", **extra))
        msg = str(err.value)
        assert "\n" not in msg and msg.startswith(str(world / "bad.yaml"))
        return msg

    assert "sensors.dvl has rate, offset, latency, lever_arm" in refused(
        vary={"sensors.dvl.noise": {"dist": "normal", "std": "1 mm/s"}})
    assert "sensors.<dvl|pressure|gnss|usbl|lbl|magnetometer>.<field>" in refused(
        vary={"sensors.sonar.noise": {"dist": "normal", "std": "1 mm/s"}})
    assert "suite.yaml has no usbl (it has: dvl, pressure)" in refused(
        vary={"sensors.usbl.range_noise": {"dist": "uniform", "low": "0.1 %", "high": "1 %"}})
    assert "drawn sensors: dvl.rate: 20 Hz is above the mission's 10 Hz" in refused(
        vary={"sensors.dvl.rate": {"dist": "constant", "value": "20 Hz"}})
    assert "run 0: drawn sensors: dvl: beam_noise must be >= 0" in refused(  # the model refuses
        vary={"sensors.dvl.beam_noise": {"dist": "constant", "value": "-1 mm/s"}})
    assert "no sensor suite" in refused(
        sensors="none", vary={"sensors.dvl.beam_noise": {"dist": "normal", "std": "1 mm/s"}})
    assert "m.yaml have no aiding sensors (give sensors: FILE" in refused(
        sensors="none", navigate={})
    assert "navigate.aiding: 'usbl' is not a sensor of the runs' suite (it has: dvl, pressure)" \
        in refused(navigate={"aiding": ["dvl", "usbl"]})
    assert "navigate.initial_sigma: yaw: not a prior" in refused(
        navigate={"initial_sigma": {"yaw": "1 deg"}})


@pytest.mark.parametrize("case", ["sensor", "field", "no-aiding"])
def test_bad_sensor_or_navigate_input_exits_2_one_line_no_output(world, tmp_path, case):
    extra = {"sensor": {"vary": {"sensors.sonar.noise": {"dist": "normal", "std": "1 mm/s"}}},
             "field": {"vary": {"sensors.dvl.noise": {"dist": "normal", "std": "1 mm/s"}}},
             "no-aiding": {"sensors": "none", "navigate": {"aiding": ["dvl"]}}}[case]
    study = _study(world, f"bad-{case}", **extra)
    t0 = time.monotonic()
    r = _uuvgen("batch", study, "-o", tmp_path / "out", "--threads")
    assert time.monotonic() - t0 < 10
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and lines[0].startswith("uuvgen: error: "), lines
    assert not (tmp_path / "out").exists() and r.stdout == ""


# ---- NEES/NIS across runs -----------------------------------------------------------------
def _band(dof: int, n: int) -> tuple[float, float]:
    lo, hi = chi2.ppf([0.025, 0.975], n * dof)
    return lo / n, hi / n


def test_anees_of_a_tuned_filter_is_in_the_chi2_band_and_a_mistuned_one_is_optimistic(
        world, tmp_path):
    """15 runs, the filter started from an error drawn from its prior: tuned with the run's
    own IMU and suite its ensemble-averaged NEES lies inside chi2.ppf([.025, .975], 15 x 9) / 15
    (measured 9.42 against 6.98 .. 11.27; its ANIS too: DVL 2.98 in 2.95 .. 3.05, depth 0.97
    in 0.94 .. 1.07); told the IMU is ten times better than it is (noise and biases), it is far
    above (measured 317: optimistic), and so are its innovations. The filter runs in the
    worker from memory: its figures equal `uuvgen navigate` on the written file."""
    from uuvgen.io.artefact import open_artefact
    from uuvgen.navigate import navigate

    tuned = _plan(_study(world, "tuned", navigate={"aiding": ["dvl", "depth"]}))
    mistuned = _plan(_study(world, "mistuned", navigate={"aiding": ["dvl", "depth"],
                                                         "imu": "better.yaml"}))
    lo, hi = _band(9, RUNS)
    verdicts = {}
    for plan, out in ((tuned, tmp_path / "tuned"), (mistuned, tmp_path / "mistuned")):
        res = run_batch(plan, out, workers=2, processes=False)
        assert res["done"] == RUNS, res
        s = summarize(str(out), workers=1)
        nav = s["missions"]["0"]["navigation"]
        a = nav["anees"]
        assert a["runs"] == RUNS and a["band"] == pytest.approx([lo, hi], rel=1e-12)
        verdicts[plan.study.name] = (a["mean"], a["verdict"], nav)
        # the summary's ANEES is the mean over runs of the files' NEES series
        series = []
        for r in plan.runs:
            with open_artefact(out / r.name, "trajectory") as f:   # the contract holds
                series.append(f["consistency/nees"][()])
        assert a["mean"] == pytest.approx(np.mean(np.mean(series, axis=0)), rel=1e-12)
        assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    mean, verdict, nav = verdicts["tuned"]
    assert lo <= mean <= hi and verdict == "consistent", (mean, lo, hi)
    for block in ("attitude", "velocity", "position"):
        b = nav[f"anees_{block}"]
        assert b["dof"] == 3 and b["band"] == pytest.approx(list(_band(3, RUNS)))
    assert set(nav["anis"]) == {"dvl", "pressure"}
    for sensor, dof in (("dvl", 3), ("pressure", 1)):
        a = nav["anis"][sensor]
        assert a["dof"] == dof and a["band"] == pytest.approx(list(_band(dof, a["samples"])))
        assert a["verdict"] == "consistent", (sensor, a)
    bad_mean, bad_verdict, bad = verdicts["mistuned"]
    assert bad_mean > 3 * hi and bad_verdict == "optimistic", bad_mean
    assert bad["anis"]["dvl"]["verdict"] == "optimistic"
    # from memory in the worker = `uuvgen navigate` on the file (same seed, same settings)
    m = json.loads((tmp_path / "tuned" / MANIFEST).read_text())
    rec = m["runs"][4]["navigation"]
    ref = navigate(tmp_path / "tuned" / m["runs"][4]["file"], use=["dvl", "depth"],
                   initial_error="drawn").report
    assert rec["nees"] == ref["nees"]["mean"] and rec["nis"]["dvl"]["mean"] == ref["nis"]["dvl"]["mean"]
    assert rec["nis"]["dvl"]["samples"] == ref["nis"]["dvl"]["samples"]
    assert rec["horizontal_final_m"] == pytest.approx(ref["drift"]["horizontal_final_m"], rel=1e-12)
    # resume keeps the finished runs and their figures
    again = run_batch(tuned, tmp_path / "tuned", resume=True, workers=1, processes=False)
    assert again["resumed"] == RUNS
    kept = json.loads((tmp_path / "tuned" / MANIFEST).read_text())["runs"][4]["navigation"]
    assert kept == rec


def test_initial_error_study_starts_the_filter_from_the_runs_draws(world):
    """initial_error: study: the filter's error at the start is the run's initial.* draws
    (attitude to second order in the drawn angles, velocity and position exactly)."""
    from uuvgen.batch.navigation import aiding_groups, initial_dx, navigate_run
    from uuvgen.batch.runner import compute_truth, make_run, run_aiding
    from uuvgen.navigate import navigate_trajectory

    vary = {"initial.att": {"dist": "normal", "mean": "0 deg", "std": "0.05 deg", "per_axis": True},
            "initial.vel_n": {"dist": "normal", "mean": "0 m/s", "std": "0.05 m/s",
                              "per_axis": True},
            "initial.pos_ned": {"dist": "normal", "mean": "0 m", "std": "2 m", "per_axis": True}}
    plan = _plan(_study(world, "start", runs=2, vary=vary,
                        navigate={"initial_error": "study", "aiding": ["dvl"]}))
    truth = compute_truth(plan.truths[0])
    r = plan.runs[1]
    traj = make_run(truth, r, {"study": "s", "sha256": "x"})
    records = run_aiding(traj, r)
    dx = initial_dx(traj, r.initial)
    run = navigate_trajectory(traj, aiding_groups(records), use=["dvl"], initial_error="given",
                              initial_dx=dx)
    e0 = run.errors_all[0]
    np.testing.assert_allclose(e0[3:6], r.initial["vel_n"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(e0[6:9], r.initial["pos_ned"], rtol=0, atol=1e-6)
    np.testing.assert_allclose(run.estimate.att[0] - traj.nav.att[0], r.initial["att"], rtol=0,
                               atol=1e-6)
    assert np.abs(np.asarray(r.initial["att"])).max() > 1e-4      # the test is not of zeros
    rec, _ = navigate_run(traj, records, plan.navigate, r.name, r.initial)
    assert rec["nees"] == run.report["nees"]["mean"]
    with pytest.raises(ConfigError, match="navigate.initial_error: study starts the filter"):
        _plan(_study(world, "start", navigate={"initial_error": "study"}))


def test_the_ensemble_tests_on_chi_square_draws():
    """On NEES drawn from chi2(dof) the ANEES of N runs is inside its N-run band at about 95 %
    of the epochs and its verdict is consistent; scaled by 1.5 it is optimistic, by 1 / 1.5
    pessimistic. ANIS the same over the runs' NIS records."""
    from uuvgen.batch.navigation import DOF, SERIES
    from uuvgen.batch.summary import anees, anis

    rng = np.random.default_rng(5)
    n, k = 20, 2000
    draws = {key: rng.chisquare(DOF[key], (n, k)) for key in SERIES}
    for scale, want in ((1.0, "consistent"), (1.5, "optimistic"), (1 / 1.5, "pessimistic")):
        series = [{"t": np.arange(k, dtype=float), **{key: scale * draws[key][i] for key in SERIES}}
                  for i in range(n)]
        figures, curves = anees(series)
        a = figures["anees"]
        assert a["band"] == pytest.approx(list(_band(9, n))) and a["epochs"] == k
        assert a["verdict"] == want and figures["anees_velocity"]["verdict"] == want
        if scale == 1.0:
            assert 0.93 < a["share_inside"] < 0.97 and abs(a["mean"] - 9) < 0.1
        assert np.allclose(curves["anees"], np.mean([s["nees"] for s in series], axis=0))
        nis = [{"nis": {"dvl": {"mean": float(scale * rng.chisquare(3, 500).mean()), "dof": 3,
                                "samples": 500, "rejected": 0}}} for _ in range(n)]
        x = anis(nis)["dvl"]
        assert x["samples"] == n * 500 and x["band"] == pytest.approx(list(_band(3, n * 500)))
        assert x["verdict"] == want


# ---- the study in `uuvgen schema` ----------------------------------------------------------
def test_schema_lists_the_study():
    r = _uuvgen("schema", "study")
    assert r.returncode == 0, r.stderr
    schema = json.loads(r.stdout)
    assert schema["type"] == "object" and {"missions", "runs", "vary", "sensors", "navigate"} \
        <= set(schema["properties"]) and set(schema["required"]) >= {"missions", "runs"}
    nav = schema["$defs"]["Navigate"]["properties"]
    assert set(nav["initial_error"]["enum"]) == {"drawn", "none", "study"}
    assert "study" in _uuvgen("schema", "boat").stderr


def test_navigation_on_worker_processes_of_an_existing_cluster_is_the_same(world, tmp_path):
    """The filter in real worker processes of a LocalCluster given as the scheduler gives the
    same files (aiding, NEES series) and the same manifest figures as one worker thread."""
    from distributed import LocalCluster

    plan = _plan(_study(world, "procs", runs=3, navigate={"aiding": ["dvl", "depth"]}))
    here = run_batch(plan, tmp_path / "thread", workers=1, processes=False)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    try:
        there = run_batch(plan, tmp_path / "procs", scheduler=cluster.scheduler_address)
    finally:
        cluster.close()
    assert here["done"] == there["done"] == 3
    a = json.loads((tmp_path / "thread" / MANIFEST).read_text())["runs"]
    b = json.loads((tmp_path / "procs" / MANIFEST).read_text())["runs"]
    workers = set()
    for r, ra, rb in zip(plan.runs, a, b, strict=True):
        assert _same(_aiding(tmp_path / "thread" / r.name), _aiding(tmp_path / "procs" / r.name))
        nav_a = {k: v for k, v in ra["navigation"].items() if k != "wall_s"}
        nav_b = {k: v for k, v in rb["navigation"].items() if k != "wall_s"}
        assert nav_a == nav_b and np.isfinite(nav_a["nees"])
        workers.add(rb["worker"])
    assert all(w.startswith("tcp://") for w in workers)
