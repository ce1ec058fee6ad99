"""Plan targets re-estimated for a vehicle (lag compensation): on a trajectory that the
vehicle itself made, the re-estimated targets are the commanded ones, and the plan
re-creates the trial better than the segments' means do."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from helpers.identify_synth import KNOWN, generated

from uuvgen.config.loader import validate
from uuvgen.config.units import parse_quantity
from uuvgen.config.vehicle import Vehicle
from uuvgen.identify.targets import retarget_plan
from uuvgen.segment import TrialSegmenter, infer_plan, plan_document, plan_to_yaml
from uuvgen.segment.plan import validated_plan


def test_retargeted_plan_recovers_the_commanded_targets(tmp_path):
    from uuvgen.evaluate import evaluate
    from uuvgen.generate import generate, load_inputs

    trial = generated(tmp_path)
    vehicle = validate(Vehicle, KNOWN, "known")
    plan = infer_plan(TrialSegmenter().fit(trial).segments_, trial)
    fitted = retarget_plan(plan, trial, vehicle)
    assert ([r.duration for r in fitted.mission.segments]
            == [r.duration for r in plan.mission.segments])
    # the plan's file states its values: written and read back, the same Mission
    assert validated_plan(yaml.safe_load(plan_to_yaml(fitted))).mission == fitted.mission
    # long segments: the target is the command table's steady yaw rate and pitch
    c = trial.commands
    t = plan.mission.start.time
    yaw_err, pitch_err = [], []
    for row in plan_document(fitted)["segments"]:
        d = parse_quantity(row["duration"], "s")
        k = int(np.searchsorted(c.t, t + d / 2, "right") - 1)
        # inside one command segment, up to the boundaries' few seconds of uncertainty
        inside = c.t[k] <= t + 3 and (k + 1 == len(c.t) or c.t[k + 1] >= t + d - 3)
        if d > 60 and inside:
            yaw_err.append(parse_quantity(row["yaw_rate"], "rad/s") - c.yaw_rate[k])
            pitch_err.append(parse_quantity(row["pitch"], "rad") - c.pitch[k])
        t += d
    assert len(yaw_err) >= 10
    # measured: within 0.007 deg/s (commanded 0.3-1.2 deg/s) and 0.003 deg (0.1-0.4 deg)
    assert np.max(np.abs(yaw_err)) < math.radians(0.01)
    assert np.max(np.abs(pitch_err)) < math.radians(0.01)
    vpath = tmp_path / "known.yaml"
    runs = []
    for p, name in ((plan, "mean"), (fitted, "fitted")):
        path = tmp_path / f"{name}.yaml"
        path.write_text(plan_to_yaml(p))
        runs.append(generate(load_inputs(path, vehicle=vpath, imu="none")))
    res = evaluate(trial, runs, names=["mean", "fitted"])
    mean, fit = res.scores
    for k in ("heading", "depth", "horizontal"):
        assert fit[k].rmse <= mean[k].rmse, (k, fit[k].rmse, mean[k].rmse)
    # measured: heading 0.55 -> 0.22 deg (what is left is the boundaries' few seconds),
    # lat/lon 32 -> 4.4 m, depth 0.16 -> 0.003 m, pitch 0.016 -> 0.002 deg
    assert fit["heading"].rmse < 0.5 * mean["heading"].rmse
    assert fit["horizontal"].rmse < 0.25 * mean["horizontal"].rmse
    assert fit["depth"].rmse < 0.05 * mean["depth"].rmse
    assert fit["pitch"].rmse < 0.25 * mean["pitch"].rmse


def test_retargeted_speed_settings_are_the_commanded_ones(tmp_path):
    """On the vehicle's own trajectory the re-estimated speed settings of long segments are
    the commanded settings (the surge channel is linear in them), even from a plan whose
    settings were all biased by +0.1 m/s."""
    trial = generated(tmp_path)
    vehicle = validate(Vehicle, KNOWN, "known")
    doc = plan_document(infer_plan(TrialSegmenter().fit(trial).segments_, trial))
    for row in doc["segments"]:
        if row.get("speed") is not None:
            row["speed"] = f"{parse_quantity(row['speed'], 'm/s') + 0.1:.5f} m/s"
    plan = validated_plan(doc)
    fitted = retarget_plan(plan, trial, vehicle)
    assert all(seg.speed is not None for seg in fitted.mission.segments)
    c = trial.commands
    t = plan.mission.start.time
    err = []
    for row in plan_document(fitted)["segments"]:
        d = parse_quantity(row["duration"], "s")
        k = int(np.searchsorted(c.t, t + d / 2, "right") - 1)
        inside = c.t[k] <= t + 3 and (k + 1 == len(c.t) or c.t[k + 1] >= t + d - 3)
        if d > 60 and inside:
            err.append(parse_quantity(row["speed"], "m/s") - c.speed[k])
        t += d
    assert len(err) >= 10
    # measured: median 2e-4 m/s, worst 0.011 m/s where a boundary sits a few seconds off the
    # switch and the setting absorbs it; the plan started 0.1 m/s off everywhere
    assert np.median(np.abs(err)) < 0.002, err
    assert np.max(np.abs(err)) < 0.02, err


def test_a_speed_setting_inside_a_hard_deceleration_stays_flyable(monkeypatch):
    """A 2-s plan segment cut into a speed drop the vehicle's lag cannot follow (the trial
    falls from 2.5 to 1.0 m/s at once): free least squares gives that segment a setting
    below zero (a plan no vehicle can fly, its yaw gain 0 there: trial A in a 0.5 m/s
    current). The bounded fit keeps it at half the slowest speed flown in the segment and
    the settings around it where the trial holds them."""
    from types import SimpleNamespace

    from uuvgen.identify.targets import _fit_speeds, _Samples, _setting_floor, _Span
    from uuvgen.model.channel import Dynamics

    t = np.arange(0.0, 200.0, 1.0)
    speed = np.where(t < 60.0, 2.5, 1.0)
    obs = _Samples(t=t, psi=np.zeros_like(t), rate=np.zeros_like(t), theta=np.zeros_like(t),
                   depth=np.zeros_like(t), speed=speed)
    span = _Span(np.array([0.0, 60.0, 62.0]), 200.0, SimpleNamespace(speed=2.5))
    surge = Dynamics(1.0, 0.1)                       # a 10-s lag: slower than the drop
    w = {"speed": 0.2, "distance": 250.0}
    floor = _setting_floor(obs, span)
    np.testing.assert_allclose(floor, [1.25, 0.5, 0.5])  # half the slowest speed flown in each
    speeds = _fit_speeds(surge, obs, span, np.array([2.5, 1.0, 1.0]), w, 1e-4)
    assert np.all(speeds >= floor - 1e-12)
    assert speeds[1] == pytest.approx(floor[1], abs=1e-9)    # the bound holds it
    assert 0.9 < speeds[2] < 1.1
    # unbounded, the same problem puts the short segment below zero
    from uuvgen.identify import targets

    monkeypatch.setattr(targets, "_setting_floor", lambda obs, span: np.full(3, -np.inf))
    assert _fit_speeds(surge, obs, span, np.array([2.5, 1.0, 1.0]), w, 1e-4)[1] < 0.0
