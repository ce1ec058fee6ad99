"""Generated trajectories: physics at rest, continuity, duality with a strapdown INS, noise."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest
from helpers import MISSIONS

from uuvgen.check import check, differences, strapdown
from uuvgen.generate import generate, load_inputs
from uuvgen.io.artefact import read_trajectory, write_trajectory
from uuvgen.nav import earth

START = {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "89.25 deg"}


def run(path, **kw):
    return generate(load_inputs(path, **{k: v for k, v in kw.items() if k != "model"}),
                    model=kw.get("model", "laav"))


def test_vehicle_at_rest_reads_earth_rate_and_minus_g(make_mission):
    lat, heading = math.radians(30.6333), math.radians(89.25)
    p = make_mission([{"duration": "60 s"}], start={**START, "speed": "0 m/s"}, rate="10 Hz")
    traj = run(p, imu="none")
    w = earth.OMEGA_IE
    # omega_ie^n = [W cos L, 0, -W sin L] resolved in a level body frame at heading psi.
    expected_gyro = np.array([w * math.cos(lat) * math.cos(heading),
                              -w * math.cos(lat) * math.sin(heading), -w * math.sin(lat)])
    np.testing.assert_allclose(traj.imu.gyro_true, np.broadcast_to(expected_gyro, (600, 3)),
                               rtol=0, atol=1e-19)
    np.testing.assert_allclose(traj.imu.accel_true, np.broadcast_to([0, 0, -earth.G_PAPER], (600, 3)),
                               rtol=0, atol=1e-15)
    assert np.all(traj.nav.lat == traj.nav.lat[0]) and np.all(traj.nav.depth == 10.0)


def test_vehicle_at_rest_wgs84_gravity(make_mission):
    p = make_mission([{"duration": "10 s"}], start={**START, "speed": "0 m/s"}, gravity="wgs84")
    traj = run(p, imu="none")
    g = float(earth.gravity_down(np.array(math.radians(30.6333)), np.array(-10.0), "wgs84", 0))
    assert 9.79 < g < 9.80  # normal gravity at 30.6 deg N, 10 m below the ellipsoid
    np.testing.assert_allclose(traj.imu.accel_true[:, 2], -g, rtol=0, atol=1e-14)
    assert read_back_attr(traj, "gravity_model") == "wgs84"


def read_back_attr(traj, key):
    return traj.attrs[key]


def _max_step(a):
    return np.max(np.abs(np.diff(a, axis=0)))


CONTINUITY_SEGMENTS = [
    {"duration": "40 s", "speed": "2.5 m/s"},
    {"duration": "30 s", "rudder": "-30 deg", "stern": "10 deg"},
    {"duration": "30 s", "speed": "4 m/s", "rudder": "20 deg"},
    {"duration": "20 s", "stern": "-10 deg"},
]


@pytest.mark.parametrize("model, expect_smooth", [("laav", True), ("psins", False)])
def test_continuity_rates_halve_when_rate_doubles(make_mission, model, expect_smooth):
    """C1 truth <=> the largest sample-to-sample change of the ideal IMU halves with dt."""
    steps = {}
    for rate in (20, 40):
        p = make_mission(CONTINUITY_SEGMENTS, start={**START, "speed": "0 m/s"}, rate=f"{rate} Hz",
                         name=f"c{rate}")
        traj = run(p, imu="none", model=model)
        steps[rate] = (_max_step(traj.imu.gyro_true), _max_step(traj.imu.accel_true),
                       _max_step(traj.nav.att[:, :2]), _max_step(traj.nav.vel_n))
    ratios = [a / b for a, b in zip(steps[20], steps[40], strict=True)]
    if expect_smooth:
        for r in ratios:
            assert 1.8 < r < 2.2, ratios
    else:  # PSINS switches rates and accelerations instantly: the jumps do not shrink
        assert ratios[0] < 1.2 and ratios[1] < 1.2, ratios


def test_duality_table3_100hz_strapdown_reproduces_truth(tmp_path):
    """DESIGN.md consistency 1 / issue bar: < 1 cm horizontal, 1 mm depth, 2e-5 rad, every sample."""
    traj = run(MISSIONS / "table3.yaml")
    assert len(traj.nav.t) == 360001 and len(traj.imu.t) == 360000
    d = differences(traj, strapdown(traj))
    assert d["horizontal_m"].max() < 0.01
    assert d["depth_m"].max() < 0.001
    assert d["attitude_rad"].max() < 2e-5
    # and it is a real trajectory: 12 km run, turns, dives
    assert abs(np.degrees(traj.nav.att[-1, 2]) - 131.8) < 1.0


def test_measured_drift_matches_accel_bias(make_mission):
    """Fed measured increments with an accelerometer bias b only, the INS position error at rest
    grows as b t^2 / 2 (Schuler correction (w_s t)^2/12 < 1e-4 over 60 s)."""
    imu = {"schema_version": 1, "accel": {"bias": ["100 ug", "0 ug", "0 ug"]}}
    p = make_mission([{"duration": "60 s"}], start={**START, "heading": "0 deg", "speed": "0 m/s"},
                     rate="100 Hz", imu=imu)
    traj = run(p)
    ins = strapdown(traj, measured=True)
    r_m, _ = earth.radii(traj.nav.lat[-1])
    north = (ins.lat[-1] - traj.nav.lat[-1]) * (r_m - 10.0)
    b = 100e-6 * 9.80665
    assert north == pytest.approx(0.5 * b * 60.0**2, rel=2e-3)
    report = check(traj, measured=True)
    assert report["horizontal_m"]["final"] == pytest.approx(0.5 * b * 3600, rel=2e-3)


def test_same_seed_identical_different_seed_independent(make_mission):
    imu = {"schema_version": 1, "gyro": {"arw": "0.01 deg/sqrt(h)"}, "accel": {"vrw": "50 ug/sqrt(Hz)"}}
    p = make_mission(CONTINUITY_SEGMENTS, rate="20 Hz", imu=imu, seed=7)
    a, b, c = run(p), run(p), run(p, seed=8)
    for name in ("gyro", "accel", "dtheta", "dv"):
        assert np.array_equal(getattr(a.imu, name), getattr(b.imu, name))
    assert np.array_equal(a.nav.att, b.nav.att)
    na = (a.imu.gyro - a.imu.gyro_true).ravel()
    nc = (c.imu.gyro - c.imu.gyro_true).ravel()
    assert not np.array_equal(na, nc)
    assert abs(np.corrcoef(na, nc)[0, 1]) < 0.05
    # the truth does not depend on the seed
    assert np.array_equal(a.imu.gyro_true, c.imu.gyro_true)


def test_artefact_layout_and_round_trip(make_mission, tmp_path):
    p = make_mission(CONTINUITY_SEGMENTS, rate="10 Hz")
    traj = run(p, imu="none")
    out = write_trajectory(tmp_path / "run.h5", traj)
    with h5py.File(out) as f:
        assert f.attrs["format"] == "uuvgen" and f.attrs["kind"] == "trajectory"
        assert f.attrs["gravity_model"] == "constant" and f.attrs["gravity_constant"] == 9.8
        assert f.attrs["earth_rate"] == earth.OMEGA_IE and f.attrs["seed"] == 0
        assert "schema_version: 1" in f.attrs["mission_yaml"]
        n = len(f["nav/t"])
        assert f["imu/t"].shape == (n - 1,)
        for g in ("nav", "imu", "commands"):
            for name, ds in f[g].items():
                assert "units" in ds.attrs, f"/{g}/{name}"
        assert f["nav/att"].attrs["units"] == "rad" and f["nav/att"].shape == (n, 3)
        np.testing.assert_allclose(f["imu/t"][()], f["nav/t"][1:], rtol=0, atol=1e-12)
        np.testing.assert_allclose(f["imu/gyro_true"][()] * 0.1, f["imu/dtheta_true"][()], rtol=1e-15)
        assert f["commands/t"].shape == (4,)
    back = read_trajectory(out)
    assert np.array_equal(back.nav.att, traj.nav.att)
    assert np.array_equal(back.imu.dv, traj.imu.dv)
    assert 0 <= back.nav.att[:, 2].min() and back.nav.att[:, 2].max() < 2 * np.pi


def test_rate_override_and_low_rate_consistency(make_mission):
    """At 1 Hz the quadrature takes more nodes; the INS still closes on the truth."""
    p = make_mission(CONTINUITY_SEGMENTS, rate="10 Hz")
    traj = run(p, imu="none", rate_hz=1.0)
    assert traj.attrs["rate_hz"] == 1.0 and traj.attrs["quadrature_nodes"] > 3
    d = differences(traj, strapdown(traj))
    # two-sample INS truncation at 1 Hz with the yaw channel at 1.2 rad/s is the limit here
    assert d["horizontal_m"].max() < 0.05 and d["attitude_rad"].max() < 1e-4


@pytest.mark.parametrize("model", ["laav", "psins"])
def test_sample_rule_agrees_with_high_order_lobatto(make_mission, model):
    """Two quadratures of the same functions: the four-point rule on the samples (with one-sided
    stencils at breakpoints) and 6-node Gauss-Lobatto agree to rounding-level differences."""
    from uuvgen.generate import build_motion
    from uuvgen.nav.synthesis import synthesize

    p = make_mission(CONTINUITY_SEGMENTS, rate="100 Hz")
    inputs = load_inputs(p, imu="none")
    motion, _ = build_motion(inputs, model)
    args = (motion, inputs.mission.start.lat, inputs.mission.start.lon, inputs.mission.start.depth,
            100.0, inputs.mission.duration)
    grid = synthesize(*args)
    lob = synthesize(*args, nodes=6)
    assert grid.nodes == 0 and lob.nodes == 6
    scale_g = np.abs(lob.dtheta).max()
    scale_f = np.abs(lob.dv).max()
    assert np.abs(grid.dtheta - lob.dtheta).max() < 1e-9 * scale_g
    assert np.abs(grid.dv - lob.dv).max() < 1e-9 * scale_f
    np.testing.assert_allclose(grid.lat, lob.lat, rtol=0, atol=1e-13)
    np.testing.assert_allclose(grid.depth, lob.depth, rtol=0, atol=1e-9)


def test_latitude_fixed_point_has_converged():
    """_positions' R_M fixed point: its passes equal a long iteration to rounding, at 10 m/s
    north for a whole block at 100 Hz (the fastest latitude change a block sees)."""
    from uuvgen.nav.synthesis import BLOCK, _positions

    dt = 0.01
    dn = np.full(BLOCK, 10.0 * dt)
    de = np.full(BLOCK, 3.0 * dt)
    dd = np.full(BLOCK, 0.1 * dt)
    lat0, lon0, depth0 = math.radians(45.0), 0.2, 10.0
    lat, lon, depth = _positions(lat0, lon0, depth0, dn, de, dd)
    # reference: iterate to a fixed point
    h_mid = -(depth0 + np.cumsum(dd) - 0.5 * dd)
    ref = lat.copy()
    for _ in range(10):
        prev = np.concatenate([[lat0], ref[:-1]])
        r_m, _ = earth.radii(0.5 * (ref + prev))
        ref = lat0 + np.cumsum(dn / (r_m + h_mid))
    assert np.abs(lat - ref).max() < 1e-15
