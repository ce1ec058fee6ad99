"""The paper's validation (Sec. 5.2) on the REMUS 100 trial G (the paper's regime):
identify on [0, 2000] s, plan the rest from the trial, re-create it with the identified
vehicle (LAAV) and the PSINS-style baseline, score both (Table 4). Plus the plan targets
re-estimated for the identified vehicle (lag compensation), the body rates against the
10 Hz log, the aggressive trial A, and the open-loop prediction from the logged
commands."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers import DATA

from uuvgen.evaluate.metrics import TABLE4

_DEG = 180 / math.pi


def _import(name):
    from uuvgen.io.trial_csv import read_trial_csv

    path = DATA / name
    if not path.is_file():
        pytest.skip(f"{path} not found")
    return read_trial_csv(path, stern_sign=-1)[0]


def _plan_runs(trial, vehicle_doc, tmp_path, *, retarget=False, commands=False, rate=None):
    import yaml

    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle
    from uuvgen.generate import generate, load_inputs
    from uuvgen.identify.targets import retarget_plan
    from uuvgen.segment import TrialSegmenter, infer_plan, plan_to_yaml

    vpath = tmp_path / "vehicle.yaml"
    vpath.write_text(yaml.safe_dump(vehicle_doc, sort_keys=False, allow_unicode=True))
    seg = TrialSegmenter(t_from=2000.0).fit(trial)
    plan = infer_plan(seg.segments_, trial, commands=commands)
    if retarget:
        plan = retarget_plan(plan, trial, validate(Vehicle, vehicle_doc, "vehicle"))
    ppath = tmp_path / "plan.yaml"
    ppath.write_text(plan_to_yaml(plan))
    return [generate(load_inputs(ppath, vehicle=vpath, imu="none", rate_hz=rate), model=m)
            for m in ("laav", "psins")]


def _scores(reference, runs, rates=False):
    from uuvgen.evaluate import evaluate

    res = evaluate(reference, runs, names=["laav", "psins"], window=(2000.0, None),
                   rates=rates)
    return res, [{k: (s.hit_rate, s.rmse) for k, s in sc.items()} for sc in res.scores]


@pytest.fixture(scope="module")
def trial_g():
    return _import("remus100_trialG_1hz.csv")


@pytest.fixture(scope="module")
def identified_g(trial_g):
    from uuvgen.identify import LaavIdentifier

    return LaavIdentifier(t_to=2000.0).fit(trial_g, trial_name="remus100_trialG_1hz.csv")


def test_trial_g_identification(identified_g):
    ident = identified_g
    # every term is identified but the opt-in Eq. 19 zero; G's turns hold several rudder
    # magnitudes and speeds, so both exponents of the gain law are identified too
    opt_in = {"T_3"}
    assert all(v is True for k, v in ident.identified_.items() if k not in opt_in), \
        ident.identified_
    assert ident.identified_["T_3"] == "not requested"
    p = ident.params_
    assert p["yaw_gain_command_exponent"] == pytest.approx(0.77, abs=0.03)   # sublinear rudder
    # REMUS's propeller-torque roll, 0.44 deg at 1.67 m/s: c = 0.157 deg/(m/s)^2
    assert p["roll_trim"] * _DEG == pytest.approx(0.157, abs=0.003)
    # the fits: speed 6 mm/s, heading rate 0.064 deg/s, roll 0.011 deg, pitch 0.12 deg
    assert ident.rmse_["speed"] < 0.01
    assert ident.rmse_["yaw"] * _DEG < 0.08
    assert ident.rmse_["roll"] * _DEG < 0.015
    assert ident.rmse_["pitch"] * _DEG < 0.15
    for st in ident.stages_.values():
        assert st["polish"] <= st["global"] * (1 + 1e-9)


def test_trial_g_table4_laav_beats_the_psins_baseline(trial_g, identified_g, tmp_path):
    res, (laav, psins) = _scores(trial_g, _plan_runs(trial_g, identified_g.vehicle_, tmp_path))
    # measured: laav 100 / 99.7 / 99.9 / 99.7 / 100 / 100 %; psins 100 / 97.1 / 97.2 /
    # 99.6 / 100 / 100 %
    for k in TABLE4:
        assert laav[k][0] >= 0.95, (k, laav[k])
        assert laav[k][0] >= psins[k][0], (k, laav[k], psins[k])
    assert laav["roll"][1] < 0.5 * psins["roll"][1]          # 0.026 vs 0.072 deg
    assert laav["pitch"][1] < 0.5 * psins["pitch"][1]        # 0.086 vs 0.349 deg
    # the two exceptions, on RMSE: depth (1.64 vs 0.95 m: the plan's mean pitch and LAAV's
    # missing heave; PSINS's 10-s pitch ramps happen to cut the pitch integral by about
    # the REMUS angle of attack) and lat/lon (53.5 vs 52.7 m: the trial's current, which
    # neither model has)
    assert laav["depth"][1] < 2.0 and laav["horizontal"][1] < 1.05 * psins["horizontal"][1]


def test_trial_g_plan_retargeted_for_the_identified_vehicle(trial_g, identified_g, tmp_path):
    _, (laav, psins) = _scores(trial_g, _plan_runs(trial_g, identified_g.vehicle_, tmp_path,
                                                   retarget=True))
    # measured: heading 0.31 deg (mean targets 0.86), depth 0.083 m (1.64), lat/lon 38.7 m
    for k in TABLE4:
        assert laav[k][0] >= 0.95
    assert laav["depth"][1] < 0.2 and laav["heading"][1] * _DEG < 0.5
    assert laav["horizontal"][1] < 45.0


def test_trial_g_body_rates_at_10hz(identified_g, tmp_path):
    ref = _import("remus100_trialG_10hz.csv")
    trial = _import("remus100_trialG_1hz.csv")
    _, (laav, psins) = _scores(ref, _plan_runs(trial, identified_g.vehicle_, tmp_path, rate=10),
                               rates=True)
    # measured (deg/s): roll rate 0.027 vs 0.031, pitch rate 0.040 vs 0.118, yaw rate
    # 0.111 vs 0.149
    for k in ("roll_rate", "pitch_rate", "yaw_rate"):
        assert laav[k][1] < psins[k][1], (k, laav[k], psins[k])


def test_trial_a_outside_the_paper_regime(tmp_path):
    from uuvgen.identify import LaavIdentifier

    trial = _import("remus100_trialA_1hz.csv")
    ident = LaavIdentifier(t_to=2000.0).fit(trial)
    _, (laav, psins) = _scores(trial, _plan_runs(trial, ident.vehicle_, tmp_path))
    # measured: laav heading 76 %, roll 95 %, pitch 82 %, velocity 93 %, lat/lon 100 %,
    # depth 47 %; psins 75 / 85 / 72 / 93 / 100 / 11 %
    for k in ("roll", "pitch", "depth"):
        assert laav[k][0] > psins[k][0]
    _, (fit, _) = _scores(trial, _plan_runs(trial, ident.vehicle_, tmp_path, retarget=True))
    assert fit["depth"][0] > 0.9 and fit["heading"][0] > laav["heading"][0]


def test_trial_g_open_loop_prediction_from_the_logged_commands(trial_g, identified_g,
                                                               tmp_path):
    res, (laav, psins) = _scores(trial_g, _plan_runs(trial_g, identified_g.vehicle_, tmp_path,
                                                     commands=True))
    # heading drifts (5767 deg of turning; a 1 % yaw-gain error is 58 deg): it leaves the
    # 5 deg band after ~50 s; roll, pitch, velocity stay >= 99 %
    err = res.errors[0]
    first_out = {k: (res.t[np.flatnonzero(np.abs(err[k]) > res.thresholds.band(k))[0]] - 2000.0
                     if np.any(np.abs(err[k]) > res.thresholds.band(k)) else np.inf)
                 for k in TABLE4}
    assert first_out["heading"] < 500.0
    assert laav["roll"][0] > 0.95 and laav["pitch"][0] > 0.95 and laav["velocity"][0] > 0.95
