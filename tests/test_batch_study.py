"""The batch study file, its draws and the plan (no Dask here: tests/test_batch_run.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import TABLE2, VEHICLES, write_yaml

from uuvgen.batch.draws import Sampler, key_stream, noise_seed
from uuvgen.batch.planner import load_study, make_plan, study_for_mission
from uuvgen.batch.study import Distribution
from uuvgen.errors import ConfigError

SEGMENTS = [{"duration": "20 s", "speed": "2 m/s"}, {"duration": "20 s", "rudder": "10 deg"}]


@pytest.fixture
def mission(make_mission):
    return make_mission(SEGMENTS, rate="10 Hz", imu=_imu(), seed=5, name="short")


def _imu():
    return {"schema_version": 1, "name": "t",
            "gyro": {"arw": "0.1 deg/sqrt(h)", "bias_instability": "1 deg/h",
                     "correlation_time": "300 s"},
            "accel": {"vrw": "30 ug/sqrt(Hz)", "bias_repeatability": "1 mg"}}


def _study(tmp_path, mission, **extra):
    doc = {"schema_version": 1, "name": "s", "missions": [mission.name], "runs": 4, "seed": 9}
    doc.update(extra)
    return write_yaml(tmp_path / "study.yaml", doc)


def _plan(path):
    study, text = load_study(path)
    return make_plan(study, path, text)


# ---- bad input: one line naming file and field --------------------------------------
@pytest.mark.parametrize("vary, expect", [
    ({"imu.gyro.arw": {"dist": "gauss", "std": "1 deg/sqrt(h)"}},
     "vary.imu.gyro.arw.dist: Input should be 'constant', 'normal', 'uniform', 'loguniform' or "
     "'choice'"),
    ({"imu.gyro.arx": {"dist": "normal", "std": "1 deg/sqrt(h)"}},
     "vary: imu.gyro.arx: no such key; imu.gyro has bias, arw,"),
    ({"vehicle.yaw.gian": {"dist": "normal", "std": 0.1}}, "gain, zeta, omega_n"),
    ({"speed": {"dist": "normal", "std": "1 m/s"}}, "a varied key starts with imu., vehicle."),
    ({"initial.heading": {"dist": "normal", "std": "1 deg"}},
     "initial errors are initial.att, initial.vel_n, initial.pos_ned"),
    ({"imu.gyro.arw": {"dist": "uniform", "low": "1 deg/sqrt(h)"}}, "uniform needs low and high"),
    ({"imu.gyro.arw": {"dist": "normal", "std": "1 deg/sqrt(h)", "low": "0 deg/sqrt(h)"}},
     "normal takes mean, std, not low"),
    ({"vehicle.roll.recovery": {"dist": "normal", "std": 0.1}}, "is a group; vary one of its fields"),
])
def test_bad_study_is_one_line_naming_file_and_field(tmp_path, mission, vary, expect):
    path = _study(tmp_path, mission, vary=vary)
    with pytest.raises(ConfigError) as err:
        load_study(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: ") and expect in msg and "\n" not in msg


@pytest.mark.parametrize("vary, expect", [
    ({"imu.gyro.arw": {"dist": "normal", "mean": "1 deg/sqrt(h)", "std": "1 m/s"}},
     "std"),  # units that do not agree
    ({"imu.gyro.arw": {"dist": "loguniform", "low": "0 deg/sqrt(h)", "high": "1 deg/sqrt(h)"}},
     "loguniform needs low > 0"),
    ({"imu.gyro.arw": {"dist": "uniform", "low": "2 deg/sqrt(h)", "high": "1 deg/sqrt(h)"}},
     "must be <= high"),
    ({"initial.att": {"dist": "normal", "mean": "0 m", "std": "1 m"}}, "units of rad"),
    ({"vehicle.yaw.zeta": {"dist": "normal", "std": 0.1, "per_axis": True}}, "per_axis"),
])
def test_bad_distribution_parameters_name_the_key(tmp_path, mission, vary, expect):
    with pytest.raises(ConfigError) as err:
        _plan(_study(tmp_path, mission, vary=vary))
    msg = str(err.value)
    assert f"vary.{next(iter(vary))}:" in msg and expect in msg, msg


def test_a_draw_the_model_refuses_names_run_and_field(tmp_path, mission):
    # a normal draw of a noise density can be negative: the IMU model refuses it at plan time
    vary = {"imu.gyro.arw": {"dist": "normal", "mean": "0 deg/sqrt(h)", "std": "1 deg/sqrt(h)"}}
    with pytest.raises(ConfigError) as err:
        _plan(_study(tmp_path, mission, vary=vary, runs=50))
    msg = str(err.value)
    assert ": run " in msg and "drawn imu: gyro.arw: axis x: must be >= 0" in msg, msg



@pytest.mark.parametrize("field, value", [("imu", "nope-imu.yaml"), ("vehicle", "nope-v.yaml"),
                                          ("sensors", "nope-s.yaml"), ("missions", ["nope-m.yaml"])])
def test_a_file_the_study_names_that_is_missing_names_the_study_and_field(tmp_path, mission,
                                                                          field, value):
    path = _study(tmp_path, mission, **{field: value})
    with pytest.raises(ConfigError) as err:
        _plan(path)
    msg = str(err.value)
    shown = field + ("[0]" if field == "missions" else "")
    name = value[0] if isinstance(value, list) else value
    assert msg.startswith(f"{path}: {shown}: ") and name in msg and "no such file" in msg, msg

# ---- distributions ------------------------------------------------------------------
def test_normal_draws_have_the_given_mean_and_std_in_si():
    s = Sampler("imu.accel.bias", Distribution(dist="normal", mean="50 ug", std="100 ug"),
                None, 3)
    rng = np.random.default_rng(1)
    x = np.array([s.draw(rng)[0] for _ in range(20000)])
    g = 9.80665e-6
    assert abs(x.mean() - 50 * g) < 4 * 100 * g / math.sqrt(len(x))
    assert abs(x.std() / (100 * g) - 1) < 0.03


def test_loguniform_and_uniform_and_choice():
    rng = np.random.default_rng(2)
    lu = Sampler("k", Distribution(dist="loguniform", low="0.01 deg/h", high="1 deg/h"), None, 3)
    x = np.log10([lu.draw(rng)[0] / (math.radians(1) / 3600) for _ in range(20000)])
    assert x.min() >= -2 and x.max() <= 0 and abs(x.mean() + 1) < 0.02  # uniform in log10
    u = Sampler("k", Distribution(dist="uniform", low="1 km", high="2 km"), None, 1)
    y = np.array([u.draw(rng)[0] for _ in range(20000)])
    assert y.min() >= 1000 and y.max() <= 2000 and abs(y.mean() - 1500) < 5
    c = Sampler("k", Distribution(dist="choice", values=[0.5, 0.6]), None, 1)
    z = np.array([c.draw(rng)[0] for _ in range(2000)])
    assert set(z) == {0.5, 0.6} and abs((z == 0.5).mean() - 0.5) < 0.05


def test_per_axis_draws_three_independent_values():
    s = Sampler("imu.accel.bias", Distribution(dist="normal", mean="0 ug", std="1 ug",
                                               per_axis=True), None, 3)
    v = s.draw(np.random.default_rng(3))
    assert len(v) == 3 and len(set(v)) == 3
    assert isinstance(s.as_input(v), list)


def test_normal_mean_defaults_to_the_inputs_value():
    s = Sampler("vehicle.yaw.zeta", Distribution(dist="normal", std=0.0), 0.42, 1)
    assert s.draw(np.random.default_rng(0)) == (0.42,)


# ---- seeds and streams ----------------------------------------------------------------
def test_seeds_are_derived_per_run_and_sequential_on_request():
    derived = [noise_seed(7, j, "derived") for j in range(100)]
    assert len(set(derived)) == 100 and all(0 <= s < 2**63 for s in derived)
    assert derived == [noise_seed(7, j, "derived") for j in range(100)]
    assert [noise_seed(7, j, "sequential") for j in range(3)] == [7, 8, 9]
    a = key_stream(7, 3, "imu.gyro.arw").standard_normal(4)
    assert np.array_equal(a, key_stream(7, 3, "imu.gyro.arw").standard_normal(4))
    assert not np.array_equal(a, key_stream(7, 4, "imu.gyro.arw").standard_normal(4))


def test_adding_a_varied_key_leaves_the_other_draws(tmp_path, mission):
    arw = {"imu.gyro.arw": {"dist": "loguniform", "low": "0.05 deg/sqrt(h)",
                            "high": "0.2 deg/sqrt(h)"}}
    one = _plan(_study(tmp_path, mission, vary=arw))
    both = _plan(_study(tmp_path, mission, vary={
        **arw, "initial.att": {"dist": "normal", "mean": "0 deg", "std": "0.1 deg",
                               "per_axis": True}}))
    assert [r.draws["imu.gyro.arw"] for r in one.runs] == \
        [r.draws["imu.gyro.arw"] for r in both.runs]
    assert [r.seed for r in one.runs] == [r.seed for r in both.runs]
    r = both.runs[1]
    assert np.allclose(r.initial["att"], r.draws["initial.att"])
    assert max(abs(x) for x in r.initial["att"]) < math.radians(1)  # SI (rad), not deg


# ---- the plan -----------------------------------------------------------------------
def test_drawn_imu_terms_reach_the_runs_spec(tmp_path, mission):
    plan = _plan(_study(tmp_path, mission, vary={
        "imu.gyro.arw": {"dist": "uniform", "low": "0.05 deg/sqrt(h)", "high": "0.2 deg/sqrt(h)"},
        "imu.gyro.scale_factor": {"dist": "normal", "mean": "0 ppm", "std": "100 ppm",
                                  "per_axis": True}}))
    for r in plan.runs:
        arw = r.imu.gyro.arw
        assert arw[0] == arw[1] == arw[2]
        assert math.radians(0.05) / 60 <= arw[0] <= math.radians(0.2) / 60
        assert len(set(r.imu.gyro.scale_factor)) == 3
        assert r.imu.gyro.bias_instability == plan.runs[0].imu.gyro.bias_instability  # kept
        assert "drawn by uuvgen batch" in r.imu_yaml
    assert len({r.imu.gyro.arw for r in plan.runs}) == len(plan.runs)


def test_runs_that_share_a_truth_share_it(tmp_path, mission):
    noise_only = _plan(_study(tmp_path, mission, vary={
        "imu.gyro.arw": {"dist": "uniform", "low": "0.05 deg/sqrt(h)", "high": "0.2 deg/sqrt(h)"}}))
    assert len(noise_only.truths) == 1 and {r.truth for r in noise_only.runs} == {0}
    two = _plan(_study(tmp_path, mission, runs=12,
                       vary={"vehicle.yaw.zeta": {"dist": "choice", "values": [0.5, 0.6]}}))
    assert len(two.truths) == 2
    for r in two.runs:
        assert two.truths[r.truth].inputs.vehicle.yaw.zeta == r.draws["vehicle.yaw.zeta"]
    current = _plan(_study(tmp_path, mission, vary={
        "mission.current.north": {"dist": "uniform", "low": "-0.2 m/s", "high": "0.2 m/s"}}))
    assert len(current.truths) == 4
    norths = [current.truths[r.truth].inputs.mission.current.n_e[0] for r in current.runs]
    assert all(-0.2 <= n <= 0.2 for n in norths) and len(set(norths)) == 4


def test_two_missions_run_j_shares_seed_and_draws(tmp_path, make_mission):
    a = make_mission(SEGMENTS, imu=_imu(), name="a")
    b = make_mission(SEGMENTS[:1], imu=_imu(), name="b")
    doc = {"schema_version": 1, "name": "s", "missions": [a.name, b.name], "runs": 3, "seed": 1,
           "vary": {"imu.gyro.arw": {"dist": "uniform", "low": "0.05 deg/sqrt(h)",
                                     "high": "0.2 deg/sqrt(h)"}}}
    plan = _plan(write_yaml(tmp_path / "two.yaml", doc))
    assert [r.run for r in plan.runs] == list(range(6)) and len(plan.truths) == 2
    assert [r.seed for r in plan.runs[:3]] == [r.seed for r in plan.runs[3:]]
    assert [r.draws for r in plan.runs[:3]] == [r.draws for r in plan.runs[3:]]
    assert len({r.name for r in plan.runs}) == 6


def test_imu_grade_drawn_per_run(tmp_path, mission):
    plan = _plan(_study(tmp_path, mission, runs=20, vary={"imu": {
        "dist": "choice", "values": [str(VEHICLES / "imu/tactical.yaml"),
                                     str(VEHICLES / "imu/mems.yaml")]}}))
    names = {r.imu.name for r in plan.runs}
    assert len(names) == 2 and len(plan.truths) == 1


def test_mission_shorthand(mission):
    study, _ = study_for_mission(mission, 3)
    assert study.runs == 3 and study.seed == 5  # the mission's seed is the base
    plan = make_plan(study, mission, "")
    assert len(plan.runs) == 3 and len(plan.truths) == 1


def test_vehicle_spread_draws_within_standard_errors(tmp_path, mission, monkeypatch):
    import uuvgen.io.identification as ident

    ses = {"xi_2": 0.01, "omega_n2": 0.002}
    monkeypatch.setattr(ident, "read_identification",
                        lambda path: {"attrs": {"stderr": {**ses, "K_ds": float("nan")}}})
    plan = _plan(_study(tmp_path, mission, runs=200,
                        vehicle_spread={"identification": "ident.h5", "scale": 2.0}))
    assert len(plan.truths) == 200
    zeta = np.array([t.inputs.vehicle.yaw.zeta for t in plan.truths])
    wn = np.array([t.inputs.vehicle.yaw.omega_n for t in plan.truths])
    z0 = TABLE2["yaw"]["zeta"]
    assert abs(zeta.mean() - z0) < 4 * 0.02 / math.sqrt(200)
    assert abs(zeta.std() / 0.02 - 1) < 0.15 and abs(wn.std() / 0.004 - 1) < 0.15
    with pytest.raises(ConfigError, match="vehicle_spread.parameters: K_ds has no standard error"):
        _plan(_study(tmp_path, mission, vehicle_spread={"identification": "ident.h5",
                                                         "parameters": ["K_ds"]}))


# ---- the library seam: truth once, noise per seed -----------------------------------
def test_truth_plus_noise_is_generate_bit_for_bit(mission):
    from uuvgen.generate import generate, generate_truth, load_inputs, with_imu_errors

    inputs = load_inputs(mission)
    truth = generate_truth(inputs)
    assert np.array_equal(truth.imu.dtheta, truth.imu.dtheta_true)
    for seed in (0, 17):
        ref = generate(load_inputs(mission, seed=seed))
        run = with_imu_errors(truth, inputs.imu, seed)
        for name in ("dtheta", "dv", "gyro", "accel", "dtheta_true", "gyro_true"):
            assert np.array_equal(getattr(run.imu, name), getattr(ref.imu, name)), name
        for name in ("att", "vel_n", "vel_b", "lat", "lon", "depth", "t"):
            assert np.array_equal(getattr(run.nav, name), getattr(ref.nav, name)), name
        assert run.attrs["seed"] == seed
    assert not np.array_equal(with_imu_errors(truth, inputs.imu, 0).imu.dv,
                              with_imu_errors(truth, inputs.imu, 1).imu.dv)


# ---- resources and the command's help ------------------------------------------------
def test_a_run_larger_than_a_workers_memory_is_refused_before_it_starts(mission):
    from uuvgen.batch.runner import check_memory, parse_memory
    from uuvgen.errors import ParameterError
    from uuvgen.generate import BYTES_PER_SAMPLE

    plan = make_plan(study_for_mission(mission, 2)[0], mission, "")
    samples = 40 * 10  # 40 s at 10 Hz
    check_memory(plan, samples * BYTES_PER_SAMPLE / 0.79)
    with pytest.raises(ParameterError, match="memory_limit: a run of 400 samples needs about"):
        check_memory(plan, samples * BYTES_PER_SAMPLE / 0.81)
    assert parse_memory("4 GiB") == 4 * 2**30 and parse_memory("auto") == "auto"
    with pytest.raises(ParameterError, match="memory_limit: expected 'auto' or a size"):
        parse_memory("lots")


def test_help_points_at_the_guide_page():
    import os
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "uuvgen", "batch", "--help"], capture_output=True,
                       text=True, env={**os.environ, "COLUMNS": "200"})
    assert r.returncode == 0 and "Guide: docs/guide/batch.md" in r.stdout, r.stdout + r.stderr


def _mark_step(traj, run):
    import dataclasses

    return dataclasses.replace(traj, attrs={**traj.attrs, "step_seed": run.seed})


def test_run_steps_extend_a_run_and_extra_fields_pass_through(mission):
    from uuvgen.batch.runner import compute_truth, make_run

    plan = make_plan(study_for_mission(mission, 2)[0], mission, "")
    truth = compute_truth(plan.truths[0])
    r = plan.runs[1]
    meta = {"study": "s", "sha256": "x", "steps": [_mark_step]}
    run = make_run(truth, r, meta)
    assert run.attrs["step_seed"] == r.seed and run.attrs["batch_run"] == r.run
    assert run.nav is truth.nav  # the truth is shared, not copied
    assert "step_seed" not in make_run(truth, r, {**meta, "steps": []}).attrs
