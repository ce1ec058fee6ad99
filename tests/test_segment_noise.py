"""Speed change points that adapt to the log: the white-noise estimate recovers a known
sigma, and small steps are found in clean logs while noise makes no change points in
noisy ones, with no setting changed between them."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.segment_synth import QUICK, make_trial, precision_recall, speed_switches

from uuvgen.segment.gpr import SpeedChangePoints, white_noise_std

# Relative tolerance of the white-noise estimate on 5000 samples. The MAD of a normal has
# 37 % efficiency and the second differences are correlated, so its standard error is
# about 2.5 % here; 10 % is four standard errors.
NOISE_RTOL = 0.10


def _signal(t: np.ndarray) -> np.ndarray:
    """A piecewise-smooth speed: steps, a ramp and a slow oscillation (m/s)."""
    v = 1.5 + 0.3 * (t > 1200) - 0.5 * (t > 3100) + 0.1 * np.sin(2 * np.pi * t / 900.0)
    return v + np.clip((t - 2000.0) / 200.0, 0.0, 1.0) * 0.2


@pytest.mark.parametrize("sigma", [0.002, 0.02, 0.2])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_white_noise_estimate_recovers_a_known_sigma(sigma, seed):
    rng = np.random.default_rng(seed)
    t = np.arange(5000.0)
    y = _signal(t) + rng.normal(0.0, sigma, len(t))
    assert white_noise_std(y) == pytest.approx(sigma, rel=NOISE_RTOL)
    # a few gross spikes (glitches) do not move it
    y[rng.choice(len(t), 25, replace=False)] += 50.0
    assert white_noise_std(y) == pytest.approx(sigma, rel=NOISE_RTOL)


def test_white_noise_estimate_of_a_smooth_signal_is_zero_and_short_input_is_safe():
    t = np.arange(2000.0)
    assert white_noise_std(1.2 + 0.001 * t) == pytest.approx(0.0, abs=1e-12)
    assert white_noise_std(np.array([1.0, 2.0])) == 0.0
    assert white_noise_std(np.full(10, np.nan)) == 0.0


@pytest.mark.parametrize("rate", [1.0, 10.0])
def test_the_kernel_noise_is_the_estimate_with_its_floor(rate):
    """At 10 Hz the search runs on 1-s block means: their noise is sigma / sqrt(10)."""
    rng = np.random.default_rng(5)
    t = np.arange(0.0, 3000.0, 1.0 / rate)
    sigma = 0.03
    m = SpeedChangePoints().fit(t, _signal(t) + rng.normal(0.0, sigma, len(t)))
    block_sigma = sigma / np.sqrt(m.block_)
    assert m.block_ == int(rate)
    assert m.noise_white_ == pytest.approx(block_sigma, rel=NOISE_RTOL)
    assert m.noise_mps_ == pytest.approx(np.hypot(m.noise_white_, m.noise_floor), rel=1e-12)
    assert m.noise_std_ == pytest.approx(m.noise_mps_ / m.scale_, rel=1e-12)
    # the override is in normalised units, as before
    fixed = SpeedChangePoints(noise_std=0.15).fit(t, _signal(t))
    assert fixed.noise_std_ == 0.15 and fixed.noise_mps_ == pytest.approx(0.15 * fixed.scale_)


def _mission(step: float) -> list:
    """Propeller settings around 1.5 m/s changing by one or two ``step`` every 200-400 s,
    and two large changes (a REMUS-like quick vehicle: the QUICK dynamics)."""
    deltas = [0, step, -step, -step, 2 * step, 0.6, -2 * step, step, -0.6, step, -step, -step]
    durations = [300, 250, 400, 200, 300, 350, 250, 300, 400, 250, 300, 400]
    rows, v = [], 1.5
    for d, dv in zip(durations, deltas, strict=True):
        v += dv
        rows.append((d, v, 0.0, 0.0))
    return rows


# (speed noise m/s, step m/s): a clean log with 0.05 m/s steps; a noisy log, where steps
# are four times its noise. One default setting serves both.
LEVELS = [(0.003, 0.05), (0.05, 0.2)]


@pytest.mark.parametrize("noise, step", LEVELS)
@pytest.mark.parametrize("rate", [1.0, 10.0])
def test_small_steps_at_two_noise_levels_with_the_estimated_noise(noise, step, rate):
    rows = _mission(step)
    truth = speed_switches(rows)
    recall, precision = [], []
    for seed in range(3):
        s = make_trial(rows, rate_hz=rate, dynamics=QUICK, speed_noise=noise, seed=seed,
                       initial_speed=rows[0][1])
        t = s.trajectory.nav.t
        m = SpeedChangePoints().fit(t, s.trajectory.nav.vel_b[:, 0])
        p, r = precision_recall(t[m.change_points_], truth, 30.0)
        precision.append(p)
        recall.append(r)
        assert m.noise_white_ == pytest.approx(noise / np.sqrt(m.block_), rel=0.2)
    assert min(recall) >= 0.9 and min(precision) >= 0.8, (recall, precision)


def test_a_fixed_noise_fits_one_log_only():
    """What the estimate buys: the clean log's kernel noise, fixed, over-segments the noisy
    log, and the noisy log's misses the clean log's small steps."""
    (n_clean, s_clean), (n_noisy, s_noisy) = LEVELS
    clean = make_trial(_mission(s_clean), dynamics=QUICK, speed_noise=n_clean, seed=0,
                       initial_speed=1.5)
    noisy = make_trial(_mission(s_noisy), dynamics=QUICK, speed_noise=n_noisy, seed=0,
                       initial_speed=1.5)
    fits = {}
    for name, s in (("clean", clean), ("noisy", noisy)):
        t, v = s.trajectory.nav.t, s.trajectory.nav.vel_b[:, 0]
        fits[name] = (t, v, SpeedChangePoints().fit(t, v), speed_switches(s.mission))
    t, v, _, truth = fits["noisy"]
    swap = SpeedChangePoints(noise_std=fits["clean"][2].noise_mps_ / np.std(v)).fit(t, v)
    assert precision_recall(t[swap.change_points_], truth, 30.0)[0] < 0.5
    t, v, _, truth = fits["clean"]
    swap = SpeedChangePoints(noise_std=fits["noisy"][2].noise_mps_ / np.std(v)).fit(t, v)
    assert precision_recall(t[swap.change_points_], truth, 30.0)[1] < 0.5


def test_a_coarse_noisy_log_stretches_its_windows_and_noise_alone_flags_nothing():
    """An 8-s log (a glider's) of steady speed and heavy noise: ten samples per prediction
    window (the windows stretch by 8), and no change point, where the 1-Hz windows (one
    sample per prediction window) flag noise; a step of 4 sigma is still found."""
    rng = np.random.default_rng(11)
    t = np.arange(0.0, 9600.0, 8.0)
    v = 0.4 + rng.normal(0.0, 0.3, len(t))
    m = SpeedChangePoints().fit(t, v)
    assert m.stretch_ == pytest.approx(8.0) and m.window_samples(8.0)[1] == 10
    assert len(m.change_points_) == 0
    unstretched = SpeedChangePoints(min_samples=1).fit(t, v)
    assert len(unstretched.change_points_) > 10
    m = SpeedChangePoints().fit(t, v + 1.2 * (t >= 4800.0))
    assert len(m.change_points_) == 1 and abs(t[m.change_points_[0]] - 4800.0) <= 80.0


def test_bad_noise_settings_are_refused():
    t = np.arange(500.0)
    for kw, name in (({"noise_std": 0.0}, "noise_std"), ({"noise_floor": -1.0}, "noise_floor"),
                     ({"min_samples": 0}, "min_samples"), ({"resolution_s": 0.0},
                                                           "resolution_s")):
        with pytest.raises(ValueError, match=name):
            SpeedChangePoints(**kw).fit(t, np.ones(len(t)))
    with pytest.raises(ValueError, match="noise is zero"):
        SpeedChangePoints(noise_floor=0.0).fit(t, np.ones(len(t)))


# --- the plane thresholds ------------------------------------------------------------------
PLANE_ROWS = [(600, 0.0), (400, 0.5), (500, 0.0), (300, -0.8), (600, 0.0), (400, 0.4),
              (500, 0.0)]  # (duration s, heading rate deg/s)


def _plane_fits(noise_deg_s: float, **kw):
    """PlaneSegmenter fits of the heading rate of PLANE_ROWS with white noise (before the
    segmenter's 5-s smoothing), 1 Hz, six seeds: (precision, recall, label share, model)."""
    import math

    from uuvgen.segment import PlaneSegmenter
    from uuvgen.segment.optics import smooth

    starts = np.r_[0, np.cumsum([d for d, _ in PLANE_ROWS])[:-1]]
    truth = np.radians(np.concatenate([np.full(d, v) for d, v in PLANE_ROWS]))
    labels = np.where(truth > 0, "turn_starboard", np.where(truth < 0, "turn_port", "straight"))
    t = np.arange(float(len(truth)))
    out = []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        f = smooth(truth + np.radians(rng.normal(0.0, noise_deg_s, len(t))), 1.0, 5.0)
        m = PlaneSegmenter(threshold=math.radians(0.02), **kw).fit(t, f)
        p, r = precision_recall(t[m.breakpoints_[:-1]], starts[1:], 15.0)
        pred = np.repeat(m.labels_, np.diff(np.r_[0, m.breakpoints_]))
        out.append((p, r, float(np.mean(pred == labels)), m))
    return out


@pytest.mark.parametrize("noise", [0.02, 0.2])
def test_plane_threshold_scales_with_the_feature_noise(noise):
    """One default serves both: boundaries within 15 s and labels by duration, the
    threshold 3 noise standard deviations of a window mean when that exceeds the floor."""
    fits = _plane_fits(noise)
    assert min(f[0] for f in fits) >= 0.85 and min(f[1] for f in fits) >= 0.9
    assert min(f[2] for f in fits) >= 0.97
    for _, _, _, m in fits:
        assert m.window_noise_ <= m.noise_
        assert m.threshold_ >= 3.0 * m.window_noise_ - 1e-15
        assert m.level_ >= m.level_step * m.threshold_ - 1e-15
    if noise >= 0.2:  # the noise term is what sets the threshold, and it is needed
        assert all(m.threshold_ == pytest.approx(3.0 * m.window_noise_) for *_, m in fits)
        floor_only = _plane_fits(noise, noise_kappa=0.0)
        assert min(f[0] for f in floor_only) < 0.7


def test_window_mean_noise_recovers_the_noise_of_a_mean():
    """White noise sigma averaged over 20-sample windows: sigma / sqrt(20), within 15 %
    (the MAD of a few hundred window means)."""
    from uuvgen.segment.optics import window_mean_noise

    rng = np.random.default_rng(2)
    t = np.arange(20000.0)
    f = 0.01 * (t > 7000) - 0.02 * (t > 13000) + rng.normal(0.0, 0.004, len(t))
    assert window_mean_noise(f, 1.0, 20.0) == pytest.approx(0.004 / np.sqrt(20), rel=0.15)
