"""Plane segmentation by OPTICS (Sec. 3.1.2) and the whole `TrialSegmenter`: building
blocks, boundaries and labels on closed-form and generated trials with known switches,
the REMUS 100 trial end to end, and bad input."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from helpers import DATA, MISSIONS
from helpers.segment_synth import (
    CRUISE,
    PAPER,
    QUICK,
    QUICKMISSION,
    TABLE3,
    make_trial,
    plane_truth,
    precision_recall,
)

from uuvgen.data import Commands, Nav, Trajectory
from uuvgen.errors import InputError, UsageError
from uuvgen.segment import (
    HORIZONTAL_LABELS,
    VERTICAL_LABELS,
    PlaneSegmenter,
    TrialSegmenter,
)
from uuvgen.segment.optics import (
    _ramp_onset,
    dynamic_windows,
    heading_rate,
    pitch_feature,
    turning_points,
)

SYNTH = {"table3": (TABLE3, PAPER), "cruise": (CRUISE, PAPER), "quick": (QUICKMISSION, QUICK)}
YAW_T, PITCH_T = math.radians(0.02), math.radians(0.03)


# --- building blocks -------------------------------------------------------------------
def test_turning_points_find_the_corners_of_a_polyline():
    x = np.arange(301.0)
    f = np.interp(x, [0, 100, 120, 200, 300], [0, 0, 1, 1, -0.5])
    tp = turning_points(f, 0.01)
    assert list(tp) == [0, 100, 120, 200, 300]
    assert list(turning_points(f, 0.01, max_points=3)) in ([0, 120, 300], [0, 200, 300])


def test_dynamic_windows_tile_and_respect_the_turning_points():
    w = dynamic_windows(np.array([0, 35, 36, 100]), 101, 20)
    assert w[0, 0] == 0 and w[-1, 1] == 101 and np.all(w[1:, 0] == w[:-1, 1])
    assert np.all(w[:, 1] - w[:, 0] <= 20) and {35, 36, 100} <= set(w[:, 0])


@pytest.mark.parametrize("noise", [0.0, 0.02])
def test_ramp_onset_finds_the_start_of_a_ramp(noise):
    rng = np.random.default_rng(1)
    x = np.arange(400.0)
    y = np.interp(x, [0, 150, 180, 400], [0.1, 0.1, 0.3, 0.3]) + rng.normal(0, noise, 400)
    assert abs(_ramp_onset(y, 0.1, 0.3, 120) - 150) <= (0 if noise == 0 else 3)


def test_heading_rate_from_rates_and_from_heading_agree():
    s = make_trial(TABLE3[:6], rate_hz=10.0, att_noise_deg=0.0, with_rates=True)
    nav = s.trajectory.nav
    a = heading_rate(0.1, nav.att, nav.rate_b)
    b = heading_rate(0.1, nav.att)
    # the two filters differ only in yaw transients: compare away from the switches
    far = np.min(np.abs(np.subtract.outer(nav.t, s.starts)), axis=1) > 20.0
    far &= (nav.t > 10.0) & (nav.t < nav.t[-1] - 10.0)
    assert np.max(np.abs(a[far] - b[far])) < math.radians(0.001)


# --- plane segments on closed-form trials ------------------------------------------------
def _per_sample(breakpoints, labels, n):
    out = np.empty(n, dtype=object)
    a = 0
    for e, lab in zip(breakpoints, labels, strict=True):
        out[a:e] = lab
        a = e
    return out


@pytest.mark.parametrize("rate", [1.0, 10.0])
@pytest.mark.parametrize("mission", sorted(SYNTH))
@pytest.mark.parametrize("plane", ["horizontal", "vertical"])
def test_plane_boundaries_and_labels_on_known_switches(mission, rate, plane):
    rows, dyn = SYNTH[mission]
    s = make_trial(rows, rate_hz=rate, dynamics=dyn, seed=7, att_noise_deg=0.02)
    nav = s.trajectory.nav
    t, dt = nav.t, 1.0 / rate
    if plane == "horizontal":
        feat, col, thr, labels = heading_rate(dt, nav.att), 2, YAW_T, HORIZONTAL_LABELS
    else:
        feat, col, thr, labels = pitch_feature(dt, nav.att), 3, PITCH_T, VERTICAL_LABELS
    m = PlaneSegmenter(threshold=thr, labels=labels).fit(t, feat)
    starts, truth_labels, switches = plane_truth(rows, col, 1e-9, labels)
    p, r = precision_recall(t[m.breakpoints_[:-1]], switches, 10.0)
    assert p >= 0.95 and r >= 0.95, (t[m.breakpoints_[:-1]], switches)
    truth = np.asarray(truth_labels, dtype=object)[np.searchsorted(starts, t, "right") - 1]
    assert np.mean(_per_sample(m.breakpoints_, m.labels_, len(t)) == truth) >= 0.95
    assert m.breakpoints_[-1] == len(t) and np.all(np.diff(m.breakpoints_) > 0)
    assert m.threshold_ >= thr


# --- TrialSegmenter on `generate` trajectories ----------------------------------------------
def _noisy(traj, seed, speed_sigma=0.01, att_sigma_deg=0.02):
    """IMU-grade noise on the logged speed and attitude (rates left as logged)."""
    rng = np.random.default_rng(seed)
    out = copy.deepcopy(traj)
    nav = out.nav
    u = nav.vel_b[:, 0].copy()
    nav.vel_b = nav.vel_b.copy()
    nav.vel_b[:, 0] = u + rng.normal(0, speed_sigma, len(u))
    nav.vel_n = nav.vel_n * (nav.vel_b[:, 0] / np.maximum(u, 1e-6))[:, None]
    nav.att = nav.att + rng.normal(0, math.radians(att_sigma_deg), nav.att.shape)
    nav.att[:, 2] %= 2 * math.pi
    return out


def _truth(traj):
    """Switches and per-sample labels from the generated commands (speed: physics)."""
    c, t = traj.commands, traj.nav.t
    k = np.searchsorted(c.t, t, "right") - 1

    def lab(x, labels):
        return np.where(x > 0, labels[2], np.where(x < 0, labels[1], labels[0]))

    h, v = lab(c.yaw_rate, HORIZONTAL_LABELS), lab(c.pitch, VERTICAL_LABELS)
    u = traj.nav.vel_b[:, 0]
    a = np.gradient(u, t)
    thr = 0.5 * np.std(a)
    speed_labels = np.where(a > thr, "accelerating", np.where(a < -thr, "decelerating",
                                                               "constant"))
    return {
        "speed": (c.t[1:][np.diff(c.speed) != 0], speed_labels),
        "horizontal": (c.t[1:][h[1:] != h[:-1]], h[k]),
        "vertical": (c.t[1:][v[1:] != v[:-1]], v[k]),
    }


@pytest.mark.parametrize("mission, rate, yaw_source", [
    ("table3", 1.0, "auto"), ("table3", 1.0, "heading"), ("table3", 10.0, "heading"),
    ("dive-climb", 1.0, "heading"), ("dive-climb", 10.0, "auto"),
    ("lawnmower-segments", 1.0, "heading"), ("lawnmower-segments", 10.0, "heading"),
])
def test_generated_missions_switches_and_labels(mission, rate, yaw_source):
    from uuvgen.generate import generate, load_inputs

    clean = generate(load_inputs(MISSIONS / f"{mission}.yaml", imu="none", rate_hz=rate))
    seg = TrialSegmenter(yaw_source=yaw_source).fit(_noisy(clean, seed=int(rate) + 5))
    n = len(clean.nav.t)
    for channel, (switches, truth) in _truth(clean).items():
        segs = getattr(seg, channel + "_")
        found = (seg.change_points_ if channel == "speed"
                 else np.array([s.start_s for s in segs[1:]]))
        p, r = precision_recall(found, switches, 10.0)
        assert p >= 0.95 and r >= 0.95, (channel, found, switches)
        pred = np.empty(n, dtype=object)
        for s in segs:
            pred[s.start_index:s.end_index] = s.label
        assert np.mean(pred == truth) >= 0.95, channel
    seg.segments_.check_tiling()


# --- a shipped trial, read with numpy -----------------------------------------------------
def read_remus_csv(path) -> tuple[Trajectory, np.ndarray]:
    """The REMUS 100 CSV as a Trajectory (stern sign flipped to uuvgen's convention)."""
    d = np.genfromtxt(path, delimiter=",", names=True)
    rad = np.radians
    att = rad(np.column_stack([d["roll_deg"], d["pitch_deg"], d["heading_deg"] % 360.0]))
    nav = Nav(t=d["t_s"], lat=rad(d["lat_deg"]), lon=rad(d["lon_deg"]), depth=d["depth_m"],
              att=att, vel_n=np.column_stack([d["vn_mps"], d["ve_mps"], d["vd_mps"]]),
              vel_b=np.column_stack([d["u_mps"], d["v_mps"], d["w_mps"]]),
              rate_b=rad(np.column_stack([d["p_dps"], d["q_dps"], d["r_dps"]])))
    cmd = Commands(t=d["t_s"], rudder=rad(d["rudder_cmd_deg"]), stern=-rad(d["stern_cmd_deg"]))
    return Trajectory(nav=nav, commands=cmd, attrs={"source": str(path)}), d


@pytest.fixture(scope="module")
def remus_g():
    path = DATA / "remus100_trialG_1hz.csv"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    return read_remus_csv(path)


def test_remus_trial_runs_end_to_end_with_plausible_segments(remus_g):
    traj, d = remus_g
    seg = TrialSegmenter(trial_name="remus100_trialG_1hz.csv").fit(traj)
    seg.segments_.check_tiling()
    commands = np.genfromtxt(DATA / "remus100_trialG_commands.csv", delimiter=",", names=True)
    t_cmd = commands["t_start_s"]
    # speed: change points at the propeller switches (the 0.06 m/s step 825->775 rpm is
    # below the GPR's sensitivity, so one of 11 is missed)
    rpm = t_cmd[1:][np.diff(commands["rpm_cmd"]) != 0]
    p, r = precision_recall(seg.change_points_, rpm, 10.0)
    assert p >= 0.95 and r >= 0.9
    # horizontal/vertical labels against the signs of the commands, by duration
    k = np.searchsorted(t_cmd, traj.nav.t, "right") - 1
    rudder = commands["rudder_cmd_deg"][k]
    stern = -commands["stern_cmd_deg"][k]
    for segs, cmd, labels in ((seg.horizontal_, rudder, HORIZONTAL_LABELS),
                              (seg.vertical_, stern, VERTICAL_LABELS)):
        truth = np.where(cmd > 0, labels[2], np.where(cmd < 0, labels[1], labels[0]))
        pred = np.empty(len(truth), dtype=object)
        for s in segs:
            pred[s.start_index:s.end_index] = s.label
        assert np.mean(pred == truth) >= 0.95
    # every rudder switch is a horizontal boundary within 10 s, and most boundaries are one
    rud = t_cmd[1:][np.diff(commands["rudder_cmd_deg"]) != 0]
    p, r = precision_recall([s.start_s for s in seg.horizontal_[1:]], rud, 10.0)
    assert p >= 0.85 and r >= 0.9
    # turn rates are the trial's: the segment means reproduce its heading changes
    psi = np.unwrap(traj.nav.att[:, 2])
    for s in seg.horizontal_[:-1]:
        change = s.stats["mean_yaw_rate"] * s.duration_s
        assert change == pytest.approx(psi[s.end_index] - psi[s.start_index], abs=1e-9)
    js = seg.to_json()
    assert js["window_s"] == [0.0, 10000.0] and js["trial"] == "remus100_trialG_1hz.csv"
    assert {"start_s", "end_s", "label", "mean_speed_mps", "mean_accel_mps2"} <= set(
        js["speed"][0])
    assert "mean_yaw_rate_dps" in js["horizontal"][0] and "mean_pitch_deg" in js["vertical"][0]


def test_window_selection_and_irregular_sampling(remus_g):
    traj, _ = remus_g
    seg = TrialSegmenter(t_from=1000.0, t_to=3000.5).fit(traj)
    assert seg.window_ == (1000.0, 3000.0) and seg.index_window_ == (1000, 3001)
    for segs in (seg.speed_, seg.horizontal_, seg.vertical_):
        assert segs[0].start_index == 1000 and segs[-1].end_index == 3001
    # drop a third of the samples at random: resampled onto a 1 s grid, same answer
    rng = np.random.default_rng(3)
    keep = np.sort(rng.choice(np.arange(1, 9999), size=6600, replace=False))
    keep = np.r_[0, keep, 10000]
    sub = copy.deepcopy(traj)
    for name in ("t", "lat", "lon", "depth", "att", "vel_n", "vel_b", "rate_b"):
        setattr(sub.nav, name, getattr(traj.nav, name)[keep])
    s2 = TrialSegmenter().fit(sub)
    assert s2.resampled_
    s2.segments_.check_tiling()
    full = TrialSegmenter().fit(traj)
    p, r = precision_recall(s2.change_points_, full.change_points_, 10.0)
    assert p >= 0.9 and r >= 0.9


# --- bad input -----------------------------------------------------------------------------
def _short_trial(duration, rate=1.0):
    return make_trial([(duration, 1.5, 0, 0)], rate_hz=rate, seed=0).trajectory


def test_bad_input_is_refused_with_one_clear_error():
    with pytest.raises(InputError, match="needs at least 70 s") as e:
        TrialSegmenter().fit(_short_trial(30.0))
    assert e.value.exit_code == 2
    traj = _short_trial(300.0)
    with pytest.raises(UsageError, match="outside the trial"):
        TrialSegmenter(t_from=100.0, t_to=500.0).fit(traj)
    with pytest.raises(UsageError, match="empty"):
        TrialSegmenter(t_from=200.0, t_to=100.0).fit(traj)
    no_speed = copy.deepcopy(traj)
    no_speed.nav.vel_b = None
    no_speed.nav.vel_n = np.full_like(traj.nav.vel_n, np.nan)
    with pytest.raises(InputError, match="no speed"):
        TrialSegmenter().fit(no_speed)
    no_att = copy.deepcopy(traj)
    no_att.nav.att = np.full_like(traj.nav.att, np.nan)
    with pytest.raises(InputError, match="no attitude"):
        TrialSegmenter().fit(no_att)
    with pytest.raises(UsageError, match="kappa"):
        TrialSegmenter(horizontal=PlaneSegmenter(threshold=0.01, kappa=-1)).fit(traj)
    # a short window is refused the same way as a short trial
    with pytest.raises(InputError, match="window is 20.0 s long"):
        TrialSegmenter(t_from=0.0, t_to=20.0).fit(traj)


@pytest.mark.parametrize(("where", "shift"), [
    ("a 1e6 s gap", 1e6),                   # a log resumed eleven days later
    ("a glitched Unix time stamp", 1.7e9),  # the last stamp in Unix time, the rest from 0
])
def test_grids_it_cannot_hold_are_refused_naming_the_gap(where, shift):
    """A uniform grid over a long gap would invent millions (or billions: 12.7 GiB and
    more) of samples: refused at once with the gap's size and place, while a window on one
    side of it is segmented as usual."""
    import time

    traj = _short_trial(400.0)
    cut = 300 if shift < 1e9 else len(traj.nav.t) - 1
    traj.nav.t = traj.nav.t.copy()
    traj.nav.t[cut:] += shift
    start = time.perf_counter()
    with pytest.raises(InputError, match="gap in the sample times") as e:
        TrialSegmenter().fit(traj)
    assert time.perf_counter() - start < 5.0, where
    msg = str(e.value)
    assert msg.startswith("trial: ") and f"after t = {traj.nav.t[cut - 1]:g} s" in msg
    assert "t_from, t_to" in msg and "--" not in msg
    seg = TrialSegmenter(t_to=float(traj.nav.t[cut - 1])).fit(traj)
    assert not seg.resampled_ and seg.window_[1] == traj.nav.t[cut - 1]


def test_a_grid_with_short_gaps_is_resampled_not_refused():
    traj = _short_trial(400.0)
    keep = np.r_[0:100, 130:401]        # a 30 s dropout: 371 samples on a 401-sample grid
    for name in ("t", "lat", "lon", "depth", "att", "vel_n", "vel_b", "rate_b"):
        v = getattr(traj.nav, name)
        if v is not None:
            setattr(traj.nav, name, v[keep])
    seg = TrialSegmenter().fit(traj)
    assert seg.resampled_ and len(seg.grid_t_) == 401
