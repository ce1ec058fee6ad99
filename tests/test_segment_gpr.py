"""GPR speed change points (Sec. 3.1.1): the batched GP against scikit-learn, the screening
rule, Eq. 36, and change points/labels on closed-form trials with known switch times."""

from __future__ import annotations

import numpy as np
import pytest
from helpers.segment_synth import (
    CRUISE,
    PAPER,
    QUICK,
    QUICKMISSION,
    TABLE3,
    make_trial,
    precision_recall,
    speed_switches,
)

from uuvgen.segment.gpr import (
    SpeedChangePoints,
    outside_fraction,
    predictive_stats,
    thin_change_points,
)

MISSIONS = {"table3": (TABLE3, PAPER), "cruise": (CRUISE, PAPER), "quick": (QUICKMISSION, QUICK)}


@pytest.mark.parametrize("dt, window, horizon, length, noise", [
    (1.0, 30, 10, 80.0, 0.15),   # the defaults at 1 Hz
    (0.1, 300, 100, 80.0, 0.15),  # the defaults at 10 Hz
    (1.0, 25, 7, 5.0, 0.05),
    (0.5, 40, 12, 20.0, 0.3),
])
@pytest.mark.parametrize("alpha", [0.0, 1e-10])
def test_batched_gpr_matches_sklearn_to_1e9(dt, window, horizon, length, noise, alpha):
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    rng = np.random.default_rng(7)
    s = make_trial(TABLE3[:6], rate_hz=1.0 / dt, seed=3)
    v = s.trajectory.nav.vel_b[:, 0]
    z = (v - v.mean()) / v.std()
    starts = rng.choice(len(z) - window - horizon, size=6, replace=False)
    x_train = np.arange(window) * dt
    x_pred = (window + np.arange(horizon)) * dt
    y = np.stack([z[i:i + window] for i in starts])
    mean, std = predictive_stats(x_train, x_pred, y, signal_var=1.0, length_scale=length,
                                 noise_var=noise ** 2, alpha=alpha)
    kernel = (ConstantKernel(1.0, "fixed") * RBF(length, "fixed")
              + WhiteKernel(noise ** 2, "fixed"))
    for k, i in enumerate(starts):
        gp = GaussianProcessRegressor(kernel=kernel, optimizer=None, normalize_y=False,
                                      alpha=alpha).fit(x_train[:, None], z[i:i + window])
        m_ref, s_ref = gp.predict(x_pred[:, None], return_std=True)
        np.testing.assert_allclose(mean[k], m_ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(std, s_ref, rtol=0, atol=1e-9)


def _constant_mean_gp(x_train, x_pred, y, sf2, length, sn2):
    """Rasmussen & Williams Eq. 2.42 (h(x) = 1, flat prior on the mean), written out with
    dense solves: predictive mean and observation standard deviation."""
    d = np.subtract.outer(x_train, x_train)
    k = sf2 * np.exp(-0.5 * (d / length) ** 2) + sn2 * np.eye(len(x_train))
    ks = sf2 * np.exp(-0.5 * (np.subtract.outer(x_pred, x_train) / length) ** 2)
    ones = np.ones(len(x_train))
    k_inv_y, k_inv_1 = np.linalg.solve(k, y), np.linalg.solve(k, ones)
    beta = (ones @ k_inv_y) / (ones @ k_inv_1)
    mean = beta + ks @ np.linalg.solve(k, y - beta)
    r = 1.0 - ks @ k_inv_1
    var = sf2 + sn2 - np.einsum("ij,ji->i", ks, np.linalg.solve(k, ks.T)) + r ** 2 / (ones @ k_inv_1)
    return mean, np.sqrt(var)


def test_outside_fraction_is_the_per_window_rule():
    """The chunked, strided computation equals the rule applied window by window, each
    window's GP with its own constant mean (the default) or with mean zero."""
    from scipy.stats import norm

    s = make_trial(TABLE3[:4], rate_hz=1.0, seed=1)
    v = s.trajectory.nav.vel_b[:, 0]
    z = (v - v.mean()) / v.std()
    w, p = 30, 10
    x_train, x_pred = np.arange(w, dtype=float), w + np.arange(p, dtype=float)
    zc = norm.ppf(0.96)
    for constant_mean in (True, False):
        frac = outside_fraction(z, 1.0, window=w, horizon=p, signal_var=1.0,
                                length_scale=80.0, noise_var=0.15 ** 2, confidence=0.92,
                                constant_mean=constant_mean)
        assert len(frac) == len(z) - w - p + 1
        for i in (0, 77, 101, 250, len(frac) - 1):
            if constant_mean:
                m, sd = _constant_mean_gp(x_train, x_pred, z[i:i + w], 1.0, 80.0, 0.15 ** 2)
            else:
                m, sd = predictive_stats(x_train, x_pred, z[i:i + w], signal_var=1.0,
                                         length_scale=80.0, noise_var=0.15 ** 2)
                m = m[0]
            expect = np.mean(np.abs(z[i + w:i + w + p] - m) > zc * sd)
            assert frac[i] == pytest.approx(expect)


def test_constant_mean_is_the_limit_of_a_large_constant_kernel():
    """The flat-prior constant mean equals scikit-learn's GP with a ConstantKernel(c) added,
    as c grows (to O(1/c)); and a window at any level is predicted at that level."""
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    rng = np.random.default_rng(4)
    x_train, x_pred = np.arange(30.0), 30.0 + np.arange(10.0)
    y = 3.0 + 0.2 * np.sin(x_train / 9.0) + rng.normal(0, 0.05, 30)
    mean, std = predictive_stats(x_train, x_pred, y, signal_var=1.0, length_scale=20.0,
                                 noise_var=0.05 ** 2, constant_mean=True)
    kernel = (ConstantKernel(1.0, "fixed") * RBF(20.0, "fixed") + ConstantKernel(1e6, "fixed")
              + WhiteKernel(0.05 ** 2, "fixed"))
    gp = GaussianProcessRegressor(kernel=kernel, optimizer=None).fit(x_train[:, None], y)
    m_ref, s_ref = gp.predict(x_pred[:, None], return_std=True)
    np.testing.assert_allclose(mean[0], m_ref, atol=1e-5)
    np.testing.assert_allclose(std, s_ref, atol=1e-5)
    # a constant window is predicted exactly, at whatever level (no pull towards zero)
    flat, _ = predictive_stats(x_train, x_pred, np.full(30, 7.5), signal_var=1.0,
                               length_scale=80.0, noise_var=0.01, constant_mean=True)
    np.testing.assert_allclose(flat, 7.5, rtol=0, atol=1e-9)
    zero_mean, _ = predictive_stats(x_train, x_pred, np.full(30, 7.5), signal_var=1.0,
                                    length_scale=80.0, noise_var=0.01)
    assert np.all(zero_mean < 7.5 - 1e-3)


def test_screening_removes_the_latter_of_close_points():
    pts = np.array([100, 101, 102, 103, 150, 180, 400, 405])
    # adjacent in the flagged list: 101-103 follow 100, 405 follows 400; 150 is 47 after 103
    assert list(thin_change_points(pts, 20)) == [100, 150, 180, 400]
    assert list(thin_change_points(pts, 40)) == [100, 150, 400]
    assert len(thin_change_points(np.array([], int), 5)) == 0


def _labels_per_sample(model, n):
    out = np.empty(n, dtype=object)
    start = 0
    for end, lab in zip(model.breakpoints_, model.labels_, strict=True):
        out[start:end] = lab
        start = end
    return out


@pytest.mark.parametrize("rate", [1.0, 10.0])
@pytest.mark.parametrize("mission", sorted(MISSIONS))
@pytest.mark.parametrize("from_rest", [True, False])
def test_change_points_and_labels_on_known_switches(mission, rate, from_rest):
    rows, dyn = MISSIONS[mission]
    s = make_trial(rows, rate_hz=rate, dynamics=dyn, seed=11, speed_noise=0.01,
                   initial_speed=0.0 if from_rest else rows[0][1])
    t = s.trajectory.nav.t
    m = SpeedChangePoints().fit(t, s.trajectory.nav.vel_b[:, 0])
    precision, recall = precision_recall(t[m.change_points_], speed_switches(rows), 10.0)
    assert precision >= 0.95 and recall >= 0.95, (t[m.change_points_], speed_switches(rows))
    # labels by duration against the physics: the true acceleration against Eq. 36
    a = s.accel_true
    thr = 0.5 * np.std(a)
    truth = np.where(a > thr, "accelerating", np.where(a < -thr, "decelerating", "constant"))
    assert np.mean(_labels_per_sample(m, len(t)) == truth) >= 0.95
    # invariants: breakpoints end at n, change points are segment starts, Eq. 36
    assert m.breakpoints_[-1] == len(t) and np.all(np.diff(m.breakpoints_) > 0)
    assert set(m.change_points_) <= set(np.r_[0, m.breakpoints_[:-1]])
    assert m.threshold_ == pytest.approx(0.5 * np.std(m.accel_))
    assert len(m.settings_) == len(m.labels_)


def test_settings_are_the_settled_speeds():
    s = make_trial(TABLE3, rate_hz=1.0, seed=2)
    m = SpeedChangePoints().fit(s.trajectory.nav.t, s.trajectory.nav.vel_b[:, 0])
    # every segment's setting is one of the mission's settings, to the noise
    settings = np.unique([row[1] for row in TABLE3])
    assert np.all(np.min(np.abs(np.subtract.outer(m.settings_, settings)), axis=1) < 0.02)


def test_steady_speed_has_no_change_points_and_short_series_is_refused():
    rng = np.random.default_rng(0)
    t = np.arange(2000.0)
    m = SpeedChangePoints().fit(t, 1.5 + rng.normal(0, 0.01, len(t)))
    assert len(m.change_points_) == 0 and m.labels_ == ["constant"]
    with pytest.raises(ValueError, match="fewer than one window"):
        SpeedChangePoints().fit(t[:39], np.ones(39))
    with pytest.raises(ValueError, match="confidence"):
        SpeedChangePoints(confidence=1.5).fit(t, np.ones(len(t)))
