"""Estimating a current that drifts in time (``uuvgen.segment.current``), writing it into the
plan, and ``identify``'s speed through the water when a trial logs no surge u."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import yaml
from helpers import MISSIONS

from uuvgen.generate import generate, load_inputs
from uuvgen.segment.current import estimate_current

C_N, C_E = 0.25 * math.cos(math.radians(120)), 0.25 * math.sin(math.radians(120))
G_N, G_E = 0.12 / 3600.0, -0.06 / 3600.0     # m/s^2 (0.12 and -0.06 m/s per hour)


def _table3(tmp_path, current, rate_hz=1.0):
    doc = yaml.safe_load((MISSIONS / "table3.yaml").read_text())
    doc["current"] = current
    doc["vehicle"] = str((MISSIONS / doc["vehicle"]).resolve())
    doc.pop("imu")
    p = tmp_path / "t3.yaml"
    p.write_text(yaml.safe_dump(doc))
    return generate(load_inputs(p, imu="none", rate_hz=rate_hz))


def _noisy(clean, seed=7):
    """2 cm/s on the logged velocity, 0.02 deg on the attitude; the logged current dropped."""
    rng = np.random.default_rng(seed)
    noisy = copy.deepcopy(clean)
    noisy.nav.vel_n = noisy.nav.vel_n + rng.normal(0, 0.02, noisy.nav.vel_n.shape)
    noisy.nav.att = noisy.nav.att + rng.normal(0, math.radians(0.02), noisy.nav.att.shape)
    noisy.nav.att[:, 2] %= 2 * math.pi
    noisy.nav.current_n = None   # the check, never the input
    return noisy


@pytest.fixture(scope="module")
def drifting(tmp_path_factory):
    """Table 3 at 1 Hz in 0.25 m/s towards 120 deg drifting by (0.12, -0.06) m/s per hour."""
    clean = _table3(tmp_path_factory.mktemp("drift"),
                    {"north": f"{C_N} m/s", "east": f"{C_E} m/s",
                     "trend": {"north": "0.12 m/s/h", "east": "-0.06 m/s/h"}})
    return clean, _noisy(clean)


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    clean = _table3(tmp_path_factory.mktemp("steady"), {"speed": "0.25 m/s", "towards": "120 deg"})
    return clean, _noisy(clean)


def test_a_drift_is_recovered_exactly_without_noise(drifting):
    clean, _ = drifting
    d = estimate_current(clean.nav, drift=True).drift
    assert d is not None and d.significant
    t0 = clean.nav.t[0]
    north, east = d.at(t0)
    assert abs(north - C_N) < 1e-9 and abs(east - C_E) < 1e-9
    assert abs(d.rate_north - G_N) < 1e-12 and abs(d.rate_east - G_E) < 1e-12


def test_a_drift_is_recovered_from_a_noisy_trial_with_its_uncertainty(drifting):
    _, trial = drifting
    est = estimate_current(trial.nav, drift=True)
    d = est.drift
    assert d is not None and d.significant
    for t in (trial.nav.t[0], d.t_ref_s, trial.nav.t[-1]):   # the current within 1 cm/s throughout
        north, east = d.at(t)
        dt = t - trial.nav.t[0]
        assert math.hypot(north - (C_N + G_N * dt), east - (C_E + G_E * dt)) < 0.01
    # the drift rate within 3 sigma, sigma small against the rate (0.13 m/s per hour)
    assert abs(d.rate_north - G_N) < 3 * d.sigma_rate_north and abs(d.rate_east - G_E) < 3 * d.sigma_rate_east
    assert d.sigma_rate < 0.2 * d.rate
    # the steady fit is the mean current (what it was before), drift or not
    mid = d.t_ref_s - trial.nav.t[0]
    assert math.hypot(est.north - (C_N + G_N * mid), est.east - (C_E + G_E * mid)) < 0.01
    js = est.to_json()["drift"]
    assert js["significant"] and abs(js["rate_north_mps_per_h"] - 0.12) < 3 * js["sigma_rate_north_mps_per_h"]


def test_a_steady_current_has_no_significant_drift(steady):
    _, trial = steady
    d = estimate_current(trial.nav, drift=True).drift
    assert d is not None and not d.significant
    assert d.rate * d.span_s < 0.01


def test_the_plan_carries_a_significant_drift_and_only_then(drifting, steady, tmp_path):
    from uuvgen.segment import TrialSegmenter, infer_plan, plan_document

    for (_, trial), has_trend in ((drifting, True), (steady, False)):
        seg = TrialSegmenter().fit(trial)
        plan = infer_plan(seg.segments_, trial)
        doc = plan_document(plan)
        assert ("trend" in doc["current"]) is has_trend
        cur = plan.mission.current
        if not has_trend:
            assert cur.trend is None
            continue
        assert abs(cur.trend.north - G_N) < 3 * plan.current.drift.sigma_rate_north
        assert abs(cur.trend.east - G_E) < 3 * plan.current.drift.sigma_rate_east
        t0 = plan.mission.start.time - trial.nav.t[0]
        north, east = cur.n_e     # at the plan's start
        assert math.hypot(north - (C_N + G_N * t0), east - (C_E + G_E * t0)) < 0.01
        # the plan generates: its current at the start and the trend round-trip
        p = tmp_path / "plan.yaml"
        p.write_text(yaml.safe_dump({**doc, "vehicle": str((MISSIONS / "../vehicles/table2.yaml").resolve())}))
        run = generate(load_inputs(p, imu="none"))
        dt = run.nav.t - run.nav.t[0]
        np.testing.assert_allclose(run.nav.current_n[:, 0], north + cur.trend.north * dt, rtol=0, atol=1e-12)


@pytest.mark.parametrize("which", ["steady", "drifting"])
def test_identify_speed_is_through_the_water_when_u_is_not_logged(which, steady, drifting):
    """A trial without vel_b: identify's speed signal is x . (vel_n - c_estimated), the surge
    through the water within 1 cm/s (|vel_n| is off by up to the current, 0.25 m/s)."""
    from uuvgen.identify.signals import channel_signals

    clean, noisy = steady if which == "steady" else drifting
    u_true = clean.nav.vel_b[:, 0]
    trial = copy.deepcopy(noisy)
    trial.nav.vel_b = None
    sig, notes = channel_signals(trial, 0, len(trial.nav.t))
    u = sig["speed"].y
    moving = u_true > 1.0
    err = np.abs(u - u_true)[moving]
    assert np.sqrt(np.mean(err**2)) < 0.03   # the 2 cm/s velocity noise, not the current
    assert abs(np.mean((u - u_true)[moving])) < 0.005
    over_ground = np.linalg.norm(trial.nav.vel_n, axis=1)
    assert np.abs(over_ground - u_true)[moving].max() > 0.2
    assert any("estimated current" in n for n in notes), notes
    assert ("drifting" in " ".join(notes)) is (which == "drifting")
    # a logged current is the check, never the input: a wrong one changes nothing
    trial.nav.current_n = np.full((len(trial.nav.t), 3), 5.0)
    np.testing.assert_array_equal(channel_signals(trial, 0, len(trial.nav.t))[0]["speed"].y, u)


@pytest.mark.parametrize("frame", ["over ground", "through the water"])
def test_identify_speed_is_through_the_water_whichever_frame_the_logged_u_is_in(frame, steady):
    """A trial logging u: over ground (vel_b = C_n^b vel_n, as a bottom-tracking DVL or
    trial K logs it) the current's part along the body axis is removed; through the water
    (the generator's own /nav/vel_b) it is used as it is. Either way identify's speed is
    the surge through the water within the noise (the logged u over ground is off by up
    to the 0.25 m/s current)."""
    from uuvgen.identify.signals import channel_signals
    from uuvgen.nav.rotation import apply_t, dcm_nb

    clean, noisy = steady
    u_true = clean.nav.vel_b[:, 0]
    trial = copy.deepcopy(noisy)
    if frame == "over ground":
        trial.nav.vel_b = apply_t(dcm_nb(trial.nav.att), trial.nav.vel_n)
        assert np.abs(trial.nav.vel_b[:, 0] - u_true)[u_true > 1.0].max() > 0.2
    sig, notes = channel_signals(trial, 0, len(trial.nav.t))
    moving = u_true > 1.0
    err = (sig["speed"].y - u_true)[moving]
    assert np.sqrt(np.mean(err**2)) < 0.03
    assert abs(np.mean(err)) < 0.005
    assert any(f"the logged u is {frame}" in n for n in notes), notes


def test_a_current_does_not_move_the_speed_change_points(tmp_path, monkeypatch):
    """Galilean invariance: trial A re-flown in a uniform 0.5 m/s current has the same motion
    through the water, so the same propeller changes. Brought through the water, the speed
    is segmented as A's own: all but a marginal point or two of each set of change points is
    within 2 s of one of the other's (two of A's own points are not propeller switches and
    flip with the 3 mm/s error of the estimated current). Segmented as logged (u over
    ground), it swings by the current's part along the body axis at every turn: 28 change
    points for A's 19 here, and A's own are missed."""
    from helpers import DATA
    from helpers.current_trial import trial_in_current

    import uuvgen.segment.segmenter as segmenter
    from uuvgen.io.trial_csv import read_trial_csv
    from uuvgen.segment import TrialSegmenter

    src = DATA / "remus100_trialA_1hz.csv"
    if not src.is_file():
        pytest.skip(f"{src} not found (the shared trial logs: set UUVGEN_DATA)")
    trial_in_current(src, tmp_path / "ad.csv", 0.5, 250.0)
    still = read_trial_csv(src, stern_sign=-1)[0]
    moving = read_trial_csv(tmp_path / "ad.csv", stern_sign=-1)[0]
    a = TrialSegmenter(t_from=2000).fit(still).segments_
    b = TrialSegmenter(t_from=2000).fit(moving).segments_
    assert b.speed_through_water and not a.speed_through_water

    def unmatched(x, y):
        return int(np.sum(np.min(np.abs(x[:, None] - y[None, :]), axis=1) > 2.0))

    ca, cb = np.asarray(a.change_points_s), np.asarray(b.change_points_s)
    assert len(ca) >= 15
    assert unmatched(ca, cb) <= 2 and unmatched(cb, ca) <= 2, (ca, cb)
    monkeypatch.setattr(segmenter, "speed_through_water",
                        lambda nav, i0, i1, speed, used: (speed, None, False))
    ground = TrialSegmenter(t_from=2000).fit(moving).segments_
    assert unmatched(np.asarray(ground.change_points_s), ca) >= 6
    assert unmatched(ca, np.asarray(ground.change_points_s)) >= 4
