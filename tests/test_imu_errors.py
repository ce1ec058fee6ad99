"""IMU error model: the YAML spec and the generated errors, checked against the specification.

Statistics, not stored outputs: means against the bias, Allan deviations (allantools, rate
mode) against the random-walk coefficients and the bias instability, exact algebra for the
deterministic terms, and the seeding contract.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time
from pathlib import Path

import allantools
import numpy as np
import pytest
import yaml
from pydantic import ValidationError

from uuvgen.config.imu import AccelErrors, GyroErrors, ImuSpec
from uuvgen.nav.errors import (
    GM_ADEV_PEAK,
    GM_ADEV_PEAK_TAU,
    apply_imu_errors,
    error_matrix,
    gauss_markov_adev,
    gauss_markov_sigma,
    misalignment_matrix,
)
from uuvgen.units import DEG

IMU_DIR = Path(__file__).resolve().parents[1] / "vehicles" / "imu"
HOUR = 3600.0
G0 = 9.80665  # standard gravity, m/s^2 (the "g" of ug and mg)


def load(name: str) -> ImuSpec:
    return ImuSpec.model_validate(yaml.safe_load((IMU_DIR / name).read_text(encoding="utf-8")))


def spec(**sensors) -> ImuSpec:
    return ImuSpec.model_validate({"schema_version": 1, **sensors})


def zeros(m: int) -> np.ndarray:
    return np.zeros((m, 3))


def oadev_rate(rate_error: np.ndarray, dt: float, taus) -> np.ndarray:
    """Overlapping Allan deviation of a rate signal (one axis), at the given taus (s)."""
    t, ad, _, _ = allantools.oadev(rate_error, rate=1.0 / dt, data_type="freq", taus=taus)
    assert np.allclose(t, taus)
    return ad


# --------------------------------------------------------------------------- configuration


def test_paper_spec_loads_in_si():
    s = load("paper-5.1.yaml")
    assert s.schema_version == 1
    assert s.name and "Sec. 5.1" in s.source and "10 ug/sqrt(Hz)" in s.source
    np.testing.assert_allclose(s.gyro.bias, [4.8481368e-9] * 3, rtol=1e-7)
    np.testing.assert_allclose(s.gyro.bias, [0.001 * DEG / HOUR] * 3, rtol=1e-14)
    np.testing.assert_allclose(s.gyro.arw, [0.001 * DEG / 60.0] * 3, rtol=1e-14)  # rad/s^0.5
    np.testing.assert_allclose(s.accel.bias, [9.80665e-4] * 3, rtol=1e-14)
    np.testing.assert_allclose(s.accel.vrw, [10e-6 * G0] * 3, rtol=1e-14)  # m/s^1.5
    assert isinstance(s.gyro.arw, tuple) and len(s.gyro.arw) == 3
    assert s.gyro.bias_instability == (0.0, 0.0, 0.0) and s.gyro.correlation_time is None
    assert not s.is_ideal


def test_tactical_and_mems_specs_load():
    t = load("tactical.yaml")
    np.testing.assert_allclose(t.gyro.arw, [0.125 * DEG / 60.0] * 3, rtol=1e-14)
    np.testing.assert_allclose(t.gyro.bias_instability, [1.0 * DEG / HOUR] * 3, rtol=1e-14)
    assert t.gyro.correlation_time is not None and min(t.gyro.correlation_time) >= 100.0
    np.testing.assert_allclose(t.gyro.scale_factor, [150e-6, -150e-6, 150e-6], rtol=1e-12)
    np.testing.assert_allclose(t.accel.vrw, [0.065 * 0.3048 / 60.0] * 3, rtol=1e-12)
    np.testing.assert_allclose(t.accel.bias_repeatability, [1e-3 * G0] * 3, rtol=1e-14)
    assert "HG1700" in t.source

    m = load("mems.yaml")
    np.testing.assert_allclose(m.gyro.bias_instability, [2.0 * DEG / HOUR] * 3, rtol=1e-14)
    np.testing.assert_allclose(m.gyro.arw, [0.15 * DEG / 60.0] * 3, rtol=1e-14)
    np.testing.assert_allclose(m.gyro.misalignment, [0.05 * DEG] * 3, rtol=1e-14)
    np.testing.assert_allclose(m.accel.bias_instability, [3.6e-6 * G0] * 3, rtol=1e-14)
    assert "ADIS16465" in m.source


def test_per_axis_lists_and_units():
    s = spec(
        gyro={
            "rrw": "0.01 deg/h/sqrt(h)",
            "scale_factor": ["100 ppm", "-50 ppm", "0 ppm"],
            "misalignment": ["10 arcsec", "0 arcsec", "-20 arcsec"],
            "bias_instability": ["1 deg/h", "0 deg/h", "2 deg/h"],
            "correlation_time": ["100 s", "200 s", "300 s"],
        },
        accel={"arrw": "1 ug/sqrt(s)", "bias": ["1 mg", "-2 mg", "0.5 mg"]},
    )
    np.testing.assert_allclose(s.gyro.rrw, [0.01 * DEG / HOUR / 60.0] * 3, rtol=1e-14)
    np.testing.assert_allclose(s.gyro.scale_factor, [1e-4, -5e-5, 0.0], rtol=1e-12, atol=0)
    np.testing.assert_allclose(
        s.gyro.misalignment, np.array([10, 0, -20]) * DEG / 3600.0, rtol=1e-14
    )
    np.testing.assert_allclose(s.gyro.correlation_time, [100.0, 200.0, 300.0])
    np.testing.assert_allclose(s.accel.arrw, [1e-6 * G0] * 3, rtol=1e-14)
    np.testing.assert_allclose(s.accel.bias, np.array([1, -2, 0.5]) * 1e-3 * G0, rtol=1e-14)


def test_dump_round_trips():
    for name in ("paper-5.1.yaml", "tactical.yaml", "mems.yaml"):
        s = load(name)
        again = ImuSpec.model_validate(s.model_dump())
        for sensor in ("gyro", "accel"):
            a, b = getattr(s, sensor), getattr(again, sensor)
            for field in type(a).model_fields:
                va, vb = getattr(a, field), getattr(b, field)
                if va is None:
                    assert vb is None
                else:
                    np.testing.assert_allclose(va, vb, rtol=1e-12, atol=0)


def test_ideal_spec():
    s = ImuSpec.ideal()
    assert s.is_ideal and s.gyro.is_ideal and s.accel.is_ideal
    assert spec().is_ideal
    assert spec(gyro=None).is_ideal  # "gyro:" with nothing under it
    assert spec(gyro={"correlation_time": "10 s"}).is_ideal  # Tc alone does nothing
    assert not spec(accel={"misalignment": "1 arcsec"}).is_ideal


@pytest.mark.parametrize(
    "data",
    [
        {"schema_version": 1, "gyro": {"bias": "0.001 deg/h", "drift": "1 deg/h"}},  # unknown
        {"schema_version": 1, "gyroscope": {}},  # unknown top-level key
        {"schema_version": 1, "gyro": {"bias": "0.001"}},  # missing unit (string)
        {"schema_version": 1, "gyro": {"bias": 0.001}},  # bare number
        {"schema_version": 1, "gyro": {"arw": "1 m"}},  # wrong kind of unit
        {"schema_version": 1, "accel": {"vrw": "10 ug/sqrt(h)"}},  # the paper's misprint
        {"schema_version": 1, "gyro": {"bias_instability": "1 deg/h"}},  # no correlation_time
        {"schema_version": 1, "accel": {"bias": ["1 mg", "2 mg"]}},  # list of 2
        {"schema_version": 1, "accel": {"bias": ["1 mg", "2 mg", "3 mg", "4 mg"]}},
        {"schema_version": 1, "accel": {"bias": ["1 mg", "2", "3 mg"]}},  # one unitless axis
        {"schema_version": 1, "gyro": {"arw": "-0.1 deg/sqrt(h)"}},  # negative noise
        {"schema_version": 1, "gyro": {"bias_instability": "1 deg/h", "correlation_time": "0 s"}},
        {"schema_version": 1, "gyro": {"scale_factor": "nan ppm"}},
        {"schema_version": 2},  # unknown schema version
        {"gyro": {}},  # schema_version missing
    ],
)
def test_bad_specs_are_rejected(data):
    with pytest.raises(ValidationError):
        ImuSpec.model_validate(data)


def test_bad_spec_messages_name_the_problem():
    with pytest.raises(ValidationError, match="missing unit"):
        spec(gyro={"arw": "0.001"})
    with pytest.raises(ValidationError, match="wrong kind of unit"):
        spec(gyro={"arw": "1 m"})
    with pytest.raises(ValidationError, match="needs correlation_time"):
        spec(gyro={"bias_instability": ["0 deg/h", "1 deg/h", "0 deg/h"]})
    with pytest.raises(ValidationError, match="list of three"):
        spec(accel={"bias": ["1 mg", "2 mg"]})


def test_models_are_frozen():
    s = load("paper-5.1.yaml")
    with pytest.raises(ValidationError):
        s.gyro.bias = (0.0, 0.0, 0.0)
    assert isinstance(s.gyro, GyroErrors) and isinstance(s.accel, AccelErrors)


# --------------------------------------------------------------------------- deterministic terms


def test_ideal_spec_returns_inputs_unchanged():
    rng = np.random.default_rng(3)
    th, dv = rng.standard_normal((1000, 3)), rng.standard_normal((1000, 3))
    out_th, out_dv = apply_imu_errors(th, dv, 0.01, ImuSpec.ideal(), seed=0)
    assert np.array_equal(out_th, th) and np.array_equal(out_dv, dv)
    assert out_th is not th and out_dv is not dv
    assert not np.shares_memory(out_th, th)


def test_scale_factor_is_exact():
    rng = np.random.default_rng(4)
    th, dv = rng.standard_normal((5000, 3)) * 1e-2, rng.standard_normal((5000, 3)) * 0.1
    s = spec(
        gyro={"scale_factor": ["100 ppm", "-250 ppm", "1000 ppm"]},
        accel={"scale_factor": "300 ppm"},
    )
    out_th, out_dv = apply_imu_errors(th, dv, 0.01, s, seed=1)
    np.testing.assert_allclose(out_th, (1.0 + np.array(s.gyro.scale_factor)) * th, rtol=1e-15)
    np.testing.assert_allclose(out_dv, (1.0 + np.array(s.accel.scale_factor)) * dv, rtol=1e-15)


def test_misalignment_is_exact_and_geometric():
    gamma = np.array([20.0, -35.0, 50.0]) * DEG / 3600.0  # arcsec
    g = misalignment_matrix(gamma)
    assert np.array_equal(g, g.T) and np.all(np.diag(g) == 0)
    # Row i of I + G is sensor i's sensitive axis: the y-z angle is 90 deg - gamma_x, etc.
    axes = np.eye(3) + g
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    for i, (j, k) in enumerate(((1, 2), (2, 0), (0, 1))):
        shortfall = math.pi / 2 - math.acos(axes[j] @ axes[k])
        assert shortfall == pytest.approx(gamma[i], rel=1e-3)  # first order in gamma

    rng = np.random.default_rng(5)
    th, dv = rng.standard_normal((5000, 3)), rng.standard_normal((5000, 3))
    s = spec(
        gyro={"misalignment": ["20 arcsec", "-35 arcsec", "50 arcsec"], "scale_factor": "80 ppm"},
        accel={"misalignment": "1 mrad"},
    )
    out_th, out_dv = apply_imu_errors(th, dv, 0.01, s, seed=1)
    e = error_matrix(s.gyro)
    np.testing.assert_allclose(e, np.diag([80e-6] * 3) + g, rtol=1e-14, atol=0)
    np.testing.assert_allclose(out_th, th @ (np.eye(3) + e).T, rtol=0, atol=1e-15)
    np.testing.assert_allclose(out_dv, dv @ (np.eye(3) + misalignment_matrix([1e-3] * 3)).T,
                               rtol=0, atol=1e-15)


# --------------------------------------------------------------------------- statistics


def test_mean_error_equals_bias():
    dt, m = 0.01, 200_000
    s = spec(
        gyro={"bias": ["1 deg/h", "-2 deg/h", "0.5 deg/h"], "arw": "0.1 deg/sqrt(h)"},
        accel={"bias": ["100 ug", "-1 mg", "0 ug"], "vrw": "50 ug/sqrt(Hz)"},
    )
    rng = np.random.default_rng(6)
    th, dv = rng.standard_normal((m, 3)) * 1e-3, rng.standard_normal((m, 3)) * 0.05
    out_th, out_dv = apply_imu_errors(th, dv, dt, s, seed=11)
    for sensor, out, true in (("gyro", out_th, th), ("accel", out_dv, dv)):
        sens = getattr(s, sensor)
        rate_err = (out - true) / dt
        stderr = np.array(sens.white_noise) / math.sqrt(dt) / math.sqrt(m)
        assert np.all(np.abs(rate_err.mean(axis=0) - np.array(sens.bias)) < 4 * stderr)


def test_paper_spec_mean_and_noise():
    """The paper's IMU: the bias is below the noise's standard error here, so check both."""
    dt, m = 0.01, 200_000
    s = load("paper-5.1.yaml")
    out_th, out_dv = apply_imu_errors(zeros(m), zeros(m), dt, s, seed=2)
    for sens, out in ((s.gyro, out_th), (s.accel, out_dv)):
        rate_err = out / dt
        std = np.array(sens.white_noise) / math.sqrt(dt)
        assert np.all(np.abs(rate_err.mean(axis=0) - np.array(sens.bias)) < 4 * std / math.sqrt(m))
        np.testing.assert_allclose(rate_err.std(axis=0), std, rtol=0.02)


def test_turn_on_bias_std_across_seeds():
    s = spec(gyro={"bias_repeatability": "1 deg/h"}, accel={"bias_repeatability": "1 mg"})
    dt, m = 0.01, 4
    th = np.array([apply_imu_errors(zeros(m), zeros(m), dt, s, seed=k)[0][0] for k in range(500)])
    dv = np.array([apply_imu_errors(zeros(m), zeros(m), dt, s, seed=k)[1][0] for k in range(500)])
    # constant within a run
    out_th, _ = apply_imu_errors(zeros(m), zeros(m), dt, s, seed=9)
    assert np.all(out_th == out_th[0])
    # 1500 draws per sensor: the std is known to 1.8 %; 10 % is > 5 standard errors
    assert np.std(th / dt) == pytest.approx(DEG / HOUR, rel=0.10)
    assert np.std(dv / dt) == pytest.approx(1e-3 * G0, rel=0.10)
    assert abs(np.mean(th / dt)) < 4 * DEG / HOUR / math.sqrt(th.size)


@pytest.mark.parametrize("seed", [1, 2])
def test_allan_white_noise_recovers_arw_and_vrw(seed):
    # 2000 s at 100 Hz: sigma_A(1 s) known to 1.2 % (1 std, measured over 72 runs), ~2 % at 3 s
    dt, m = 0.01, 200_000
    s = spec(
        gyro={
            "arw": ["0.15 deg/sqrt(h)", "0.001 deg/sqrt(h)", "0.5 deg/sqrt(h)"],
            "bias": "5 deg/h",
        },
        accel={"vrw": ["10 ug/sqrt(Hz)", "0.065 ft/s/sqrt(h)", "0.012 m/s/sqrt(h)"]},
    )
    out_th, out_dv = apply_imu_errors(zeros(m), zeros(m), dt, s, seed=seed)
    for sens, out in ((s.gyro, out_th), (s.accel, out_dv)):
        for j in range(3):
            ad = oadev_rate(out[:, j] / dt, dt, [0.1, 1.0, 3.0])
            n = sens.white_noise[j]
            assert ad[1] == pytest.approx(n, rel=0.10)  # sigma_A(1 s) = N
            np.testing.assert_allclose(ad * np.sqrt([0.1, 1.0, 3.0]), n, rtol=0.10)


def test_gauss_markov_factor():
    """The peak of the closed-form GM Allan deviation is 0.6174 sigma at tau = 1.89 Tc."""
    x = np.linspace(0.5, 5.0, 200_001)
    ad = gauss_markov_adev(x, 1.0, 1.0)
    assert ad.max() == pytest.approx(GM_ADEV_PEAK, rel=1e-9)
    assert x[ad.argmax()] == pytest.approx(GM_ADEV_PEAK_TAU, rel=1e-4)
    assert gauss_markov_sigma(1.0) == pytest.approx(1 / 0.6173642831444415)
    # Limits: tau >> Tc, white-like sigma sqrt(2 Tc / tau); tau << Tc, a rate random walk of
    # K^2 = 2 sigma^2 / Tc, so sigma sqrt(2 tau / (3 Tc))
    assert gauss_markov_adev(1e4, 2.0, 1.0) == pytest.approx(2.0 * math.sqrt(2e-4), rel=1e-3)
    assert gauss_markov_adev(1e-3, 2.0, 1.0) == pytest.approx(2.0 * math.sqrt(2e-3 / 3), rel=1e-3)


@pytest.mark.parametrize("seed", [3, 4])
def test_allan_gauss_markov_recovers_bias_instability(seed):
    dt, m, tc = 0.01, 500_000, 0.5  # 5000 s = 10^4 Tc
    s = spec(
        gyro={
            "bias_instability": ["1 deg/h", "10 deg/h", "0.1 deg/h"],
            "correlation_time": f"{tc} s",
        },
        accel={"bias_instability": "50 ug", "correlation_time": f"{tc} s"},
    )
    out_th, out_dv = apply_imu_errors(zeros(m), zeros(m), dt, s, seed=seed)
    # std of the estimates (measured over 36 runs): 0.9 % at the peak, 1.9 % at 5 s
    taus = np.array([0.1, 0.3, 0.6, 0.8, 0.95, 1.1, 1.3, 2.0, 5.0])
    for sens, out in ((s.gyro, out_th), (s.accel, out_dv)):
        for j in range(3):
            b = sens.bias_instability[j]
            rate_err = out[:, j] / dt
            ad = oadev_rate(rate_err, dt, taus)
            assert ad.max() == pytest.approx(b, rel=0.10)  # the peak/floor is B
            assert 0.6 <= taus[ad.argmax()] <= 1.3  # the flat top around 1.89 Tc = 0.95 s
            # the whole curve follows the closed form, and the process std is sigma
            sigma = gauss_markov_sigma(b)
            np.testing.assert_allclose(ad, gauss_markov_adev(taus, sigma, tc), rtol=0.10)
            assert rate_err.std() == pytest.approx(sigma, rel=0.05)


def test_gauss_markov_is_stationary_from_the_start():
    """Started from its stationary distribution: the first sample already has std sigma."""
    s = spec(gyro={"bias_instability": "1 deg/h", "correlation_time": "100 s"})
    first = np.array(
        [apply_imu_errors(zeros(2), zeros(2), 0.01, s, seed=k)[0][0] for k in range(600)]
    )
    sigma = gauss_markov_sigma(DEG / HOUR)
    assert np.std(first / 0.01) == pytest.approx(sigma, rel=0.10)


@pytest.mark.parametrize("seed", [5, 6])
def test_allan_rate_random_walk_recovers_k(seed):
    dt, m = 0.01, 500_000  # 5000 s
    s = spec(
        gyro={"rrw": ["0.01 deg/h/sqrt(h)", "1 deg/h/sqrt(h)", "1e-5 rad/s**1.5"]},
        accel={"arrw": "1 ug/sqrt(s)"},
    )
    out_th, out_dv = apply_imu_errors(zeros(m), zeros(m), dt, s, seed=seed)
    taus = np.array([0.3, 1.0, 3.0])  # estimate std (36 runs): 0.6 %, 1.1 %, 1.6 %
    for sens, out in ((s.gyro, out_th), (s.accel, out_dv)):
        for j in range(3):
            k = sens.bias_random_walk[j]
            ad = oadev_rate(out[:, j] / dt, dt, taus)
            np.testing.assert_allclose(ad, k * np.sqrt(taus / 3.0), rtol=0.10)
    # starts at zero: the first rate error is one step, K sqrt(dt) w
    assert abs(out_th[0, 0] / dt) < 6 * s.gyro.rrw[0] * math.sqrt(dt)


# --------------------------------------------------------------------------- seeding contract


def _full_spec() -> ImuSpec:
    return spec(
        gyro={
            "bias": "1 deg/h",
            "arw": "0.1 deg/sqrt(h)",
            "bias_instability": "1 deg/h",
            "correlation_time": "50 s",
            "rrw": "0.1 deg/h/sqrt(h)",
            "bias_repeatability": "1 deg/h",
            "scale_factor": "100 ppm",
            "misalignment": "20 arcsec",
        },
        accel={
            "bias": "100 ug",
            "vrw": "20 ug/sqrt(Hz)",
            "bias_instability": "20 ug",
            "correlation_time": "60 s",
            "arrw": "1 ug/sqrt(s)",
            "bias_repeatability": "1 mg",
        },
    )


def test_same_seed_identical_different_seed_uncorrelated():
    rng = np.random.default_rng(8)
    m = 20_000
    th, dv = rng.standard_normal((m, 3)) * 1e-3, rng.standard_normal((m, 3)) * 0.1
    s = _full_spec()
    a = apply_imu_errors(th, dv, 0.01, s, seed=42)
    b = apply_imu_errors(th, dv, 0.01, s, seed=42)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert a[0].tobytes() == b[0].tobytes()

    white = spec(gyro={"arw": "0.1 deg/sqrt(h)"}, accel={"vrw": "20 ug/sqrt(Hz)"})
    x = apply_imu_errors(zeros(m), zeros(m), 0.01, white, seed=42)
    y = apply_imu_errors(zeros(m), zeros(m), 0.01, white, seed=43)
    assert not np.array_equal(x[0], y[0])
    for sx, sy in zip(x, y, strict=True):
        for j in range(3):
            assert abs(np.corrcoef(sx[:, j], sy[:, j])[0, 1]) < 0.05
    # axes and sensors are independent of each other too
    assert abs(np.corrcoef(x[0][:, 0], x[0][:, 1])[0, 1]) < 0.05
    assert abs(np.corrcoef(x[0][:, 0], x[1][:, 0])[0, 1]) < 0.05


def test_terms_have_independent_streams():
    """Adding or changing one term leaves every other term's noise unchanged."""
    m, dt, seed = 10_000, 0.01, 7
    base = {"arw": "0.1 deg/sqrt(h)"}
    gm = {"bias_instability": "1 deg/h", "correlation_time": "20 s"}
    rw = {"rrw": "1 deg/h/sqrt(h)"}
    only_white = apply_imu_errors(zeros(m), zeros(m), dt, spec(gyro=base), seed)[0]
    only_gm = apply_imu_errors(zeros(m), zeros(m), dt, spec(gyro=gm), seed)[0]
    only_rw = apply_imu_errors(zeros(m), zeros(m), dt, spec(gyro=rw), seed)[0]
    all_three = apply_imu_errors(zeros(m), zeros(m), dt, spec(gyro={**base, **gm, **rw}), seed)[0]
    np.testing.assert_allclose(all_three, only_white + only_gm + only_rw, rtol=0, atol=1e-20)

    # the accelerometer's noise does not depend on the gyro's spec, and vice versa
    vrw = {"vrw": "1 ug/sqrt(Hz)"}
    a1 = apply_imu_errors(zeros(m), zeros(m), dt, spec(gyro=base, accel=vrw), seed)
    a2 = apply_imu_errors(zeros(m), zeros(m), dt, spec(accel=vrw), seed)
    assert np.array_equal(a1[1], a2[1])

    # doubling the white noise doubles it exactly: same draws
    twice = spec(gyro={"arw": "0.2 deg/sqrt(h)"})
    doubled = apply_imu_errors(zeros(m), zeros(m), dt, twice, seed)[0]
    np.testing.assert_allclose(doubled, 2 * only_white, rtol=1e-14)


def test_block_size_does_not_change_the_result():
    m = 10_007
    rng = np.random.default_rng(9)
    th, dv = rng.standard_normal((m, 3)) * 1e-3, rng.standard_normal((m, 3)) * 0.1
    s = _full_spec()
    a = apply_imu_errors(th, dv, 0.01, s, seed=5)
    for block in (1, 1000, 4096, 10**6):
        b = apply_imu_errors(th, dv, 0.01, s, seed=5, block_rows=block)
        # the random-walk running sum is the only term whose rounding depends on blocking
        np.testing.assert_allclose(b[0], a[0], rtol=0, atol=1e-17)
        np.testing.assert_allclose(b[1], a[1], rtol=0, atol=1e-16)
    white = load("paper-5.1.yaml")
    a = apply_imu_errors(th, dv, 0.01, white, seed=5)
    b = apply_imu_errors(th, dv, 0.01, white, seed=5, block_rows=333)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


# --------------------------------------------------------------------------- interface


def test_bad_arguments():
    s = load("paper-5.1.yaml")
    with pytest.raises(ValueError, match=r"\(M, 3\)"):
        apply_imu_errors(np.zeros((5, 2)), np.zeros((5, 2)), 0.01, s, 0)
    with pytest.raises(ValueError, match="differs"):
        apply_imu_errors(zeros(5), zeros(6), 0.01, s, 0)
    for dt in (0.0, -0.01, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="dt"):
            apply_imu_errors(zeros(5), zeros(5), dt, s, 0)
    with pytest.raises(ValueError, match="seed"):
        apply_imu_errors(zeros(5), zeros(5), 0.01, s, -1)
    with pytest.raises(TypeError):
        apply_imu_errors(zeros(5), zeros(5), 0.01, s, 1.5)
    out = apply_imu_errors(zeros(0), zeros(0), 0.01, s, np.int64(3))
    assert out[0].shape == (0, 3) and out[1].shape == (0, 3)


def test_speed_paper_spec():
    """M = 360 000 (1 h at 100 Hz) with the paper's IMU: ~0.04 s here; bound loose for CI."""
    m = 360_000
    th, dv = zeros(m), zeros(m)
    s = load("paper-5.1.yaml")
    apply_imu_errors(th, dv, 0.01, s, seed=0)
    best = min(_timed(apply_imu_errors, th, dv, 0.01, s, 0) for _ in range(3))
    assert best < 0.5


def _timed(f, *args) -> float:
    t0 = time.perf_counter()
    f(*args)
    return time.perf_counter() - t0


def test_module_does_not_import_scipy():
    code = (
        "import sys, uuvgen.nav\n"
        "pre = 'scipy' in sys.modules\n"
        "import uuvgen.nav.errors\n"
        "print(pre, 'scipy' in sys.modules)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    pre, post = res.stdout.split()
    if pre == "True":
        pytest.skip("uuvgen.nav itself imports scipy")
    assert post == "False"
