"""EuRoC's bias terms: the ground truth's bias columns are the biases the IMU was generated
with, and ``sensor.yaml``'s random walks are the ones equivalent to the spec's bias wander."""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from helpers import TABLE2, VEHICLES, write_yaml

from uuvgen.io.export import export

SEGMENTS = [{"duration": "20 s", "speed": "2 m/s"}, {"duration": "20 s", "rudder": "20 deg"}]
DEG_H = math.radians(1.0) / 3600.0
UG = 9.80665e-6

# every bias term, no white noise and no scale factor: measured - true is the bias exactly
BIASES_ONLY = {"schema_version": 1, "name": "biases-only",
               "gyro": {"bias": ["1 deg/h", "-2 deg/h", "3 deg/h"], "bias_instability": "2 deg/h",
                        "correlation_time": "100 s", "rrw": "0.5 deg/h/sqrt(h)",
                        "bias_repeatability": "5 deg/h"},
               "accel": {"bias": "100 ug", "bias_instability": "3.6 ug",
                         "correlation_time": "50 s", "arrw": "2 ug/sqrt(s)",
                         "bias_repeatability": "20 ug"}}


def _run(tmp_path, imu, seed=5, rate="20 Hz"):
    from uuvgen.generate import generate, load_inputs

    veh = write_yaml(tmp_path / "v.yaml", TABLE2)
    mission = {"schema_version": 1, "name": "b", "vehicle": veh.name, "rate": rate,
               "seed": seed, "imu": str(write_yaml(tmp_path / "imu.yaml", imu).name),
               "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m",
                         "heading": "45 deg", "speed": "0 m/s"},
               "segments": SEGMENTS}
    return generate(load_inputs(write_yaml(tmp_path / "m.yaml", mission)))


def _gt(out):
    return np.loadtxt(out / "mav0/state_groundtruth_estimate0/data.csv", delimiter=",",
                      skiprows=1, ndmin=2)


FLU = np.array([1.0, -1.0, -1.0])


@pytest.mark.parametrize("t_from", [None, 13.0])
def test_bias_columns_are_the_generated_biases(tmp_path, t_from):
    traj = _run(tmp_path, BIASES_ONLY)
    out = tmp_path / f"e{t_from}"
    export(traj, "euroc", out, t_from=t_from)
    gt = _gt(out)
    imu = traj.imu
    dt = traj.dt
    # the truth row at t[k] (k >= 1) carries the bias of the IMU row ending at t[k]
    t_gt = gt[1:, 0] * 1e-9
    rows = np.searchsorted(imu.t, t_gt - 1e-9)
    assert np.allclose(imu.t[rows], t_gt, atol=1e-9)
    gyro_bias = (imu.dtheta - imu.dtheta_true)[rows] / dt * FLU
    accel_bias = (imu.dv - imu.dv_true)[rows] / dt * FLU
    assert np.abs(gt[1:, 11:14] - gyro_bias).max() < 1e-9 * np.abs(gyro_bias).max()
    assert np.abs(gt[1:, 14:17] - accel_bias).max() < 1e-9 * np.abs(accel_bias).max()
    # the biases wander (Gauss-Markov + random walk), not a constant column
    assert np.ptp(gt[:, 11]) > 0.01 * DEG_H and np.ptp(gt[:, 14]) > 0.01 * UG


def test_bias_columns_with_white_noise_leave_only_the_noise(tmp_path):
    """The MEMS spec: what is left after the bias columns is white noise of the stated ARW
    (std N / sqrt(dt)), uncorrelated from row to row."""
    imu_yaml = yaml.safe_load((VEHICLES / "imu" / "mems.yaml").read_text())
    imu_yaml["gyro"].pop("misalignment")  # (a misalignment error is not a bias)
    traj = _run(tmp_path, imu_yaml, rate="50 Hz")
    out = tmp_path / "mems"
    export(traj, "euroc", out)
    gt = _gt(out)
    dt = traj.dt
    resid = ((traj.imu.dtheta - traj.imu.dtheta_true) / dt * FLU) - gt[1:, 11:14]
    n = math.radians(0.15) / 60.0  # 0.15 deg/sqrt(h) in rad/s^0.5
    assert resid.std(axis=0) == pytest.approx(np.full(3, n / math.sqrt(dt)), rel=0.05)
    lag1 = np.corrcoef(resid[1:, 0], resid[:-1, 0])[0, 1]
    assert abs(lag1) < 0.05


def test_sensor_yaml_random_walk_equivalent_to_the_gauss_markov_bias(tmp_path):
    traj = _run(tmp_path, BIASES_ONLY)
    out = tmp_path / "y"
    export(traj, "euroc", out)
    y = yaml.safe_load((out / "mav0/imu0/sensor.yaml").read_text())
    sigma_g = 2 * DEG_H / 0.6173642831444415
    k_g = math.radians(0.5) / 3600.0 / 60.0         # deg/h/sqrt(h) -> rad/s^1.5
    assert y["gyroscope_random_walk"] == pytest.approx(math.sqrt(k_g ** 2 + 2 * sigma_g ** 2 / 100),
                                                       rel=1e-9)
    sigma_a = 3.6 * UG / 0.6173642831444415
    k_a = 2 * UG                                     # ug/sqrt(s) -> m/s^2.5
    assert y["accelerometer_random_walk"] == pytest.approx(math.sqrt(k_a ** 2 + 2 * sigma_a ** 2 / 50),
                                                           rel=1e-9)
    assert y["gyroscope_noise_density"] == 0.0 and y["rate_hz"] == 20.0
    text = (out / "mav0/imu0/sensor.yaml").read_text()
    assert "sqrt(2 / Tc)" in text                    # says how


def test_ideal_imu_writes_zero_biases_and_noise(tmp_path):
    traj = _run(tmp_path, {"schema_version": 1, "name": "ideal"})
    out = tmp_path / "i"
    export(traj, "euroc", out)
    assert np.all(_gt(out)[:, 11:17] == 0.0)
    y = yaml.safe_load((out / "mav0/imu0/sensor.yaml").read_text())
    assert y["gyroscope_random_walk"] == 0.0 and y["accelerometer_random_walk"] == 0.0
