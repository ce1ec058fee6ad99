"""The data model's own behaviour (``uuvgen.data``): time checks, windows, Euler rates,
speed source, gap bridging, trajectory windows and typed run metadata."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvgen.data import (
    Commands,
    ImuData,
    Nav,
    Trajectory,
    bridge_gaps,
    check_times,
    euler_rates,
    time_window,
    usable,
)
from uuvgen.errors import InputError, ParameterError, UsageError
from uuvgen.nav.kinematics import body_rates


def _nav(n: int = 11, dt: float = 1.0, t0: float = 0.0) -> Nav:
    t = t0 + dt * np.arange(n)
    rng = np.random.default_rng(0)
    att = np.column_stack([rng.normal(0, 0.1, n), rng.normal(0, 0.1, n),
                           np.mod(rng.normal(0, 1, n), 2 * np.pi)])
    vel_n = rng.normal(0, 1, (n, 3))
    return Nav(t=t, lat=np.full(n, 0.5), lon=np.full(n, 0.1), depth=np.linspace(0, 5, n),
               att=att, vel_n=vel_n, vel_b=rng.normal(1.5, 0.1, (n, 3)),
               rate_b=rng.normal(0, 0.01, (n, 3)))


# --- time axis -------------------------------------------------------------------------
@pytest.mark.parametrize(("t", "message"), [
    ([0.0], "needs at least 2 samples"),
    ([0.0, np.nan, 2.0], r"/nav/t\[1\] is not finite"),
    ([0.0, 1.0, 1.0, 2.0], r"not strictly increasing \(t\[2\] = 1 s after t\[1\] = 1 s\)"),
    ([0.0, 2.0, 1.0], r"t\[2\] = 1 s after t\[1\] = 2 s"),
])
def test_bad_time_axes_are_refused_naming_the_data_and_sample(t, message):
    with pytest.raises(InputError, match=message) as e:
        check_times(np.asarray(t), "trial G")
    assert str(e.value).startswith("trial G: ")


def test_an_increasing_time_axis_passes_as_floats():
    t = check_times([0, 1, 3])
    assert t.dtype == float and list(t) == [0.0, 1.0, 3.0]


# --- windows ---------------------------------------------------------------------------
def test_window_indices_are_the_samples_inside_bounds_included():
    t = np.arange(0.0, 101.0)          # 0..100 s at 1 Hz
    assert time_window(t) == (0, 101)
    assert time_window(t, 10.0, 20.0) == (10, 21)
    assert time_window(t, 10.5, 20.5) == (11, 21)
    assert time_window(t, None, 50.0) == (0, 51)
    # a bound typed from a printed time catches its sample
    assert time_window(t, 10.0 + 1e-8, 20.0 - 1e-8) == (10, 21)
    # the indices select exactly t0 <= t <= t1
    i0, i1 = time_window(t, 33.3, 66.6)
    assert np.all((t[i0:i1] >= 33.3) & (t[i0:i1] <= 66.6))
    assert t[i0 - 1] < 33.3 and t[i1] > 66.6


def test_window_errors_speak_of_the_window_and_the_data():
    t = np.arange(0.0, 101.0)
    with pytest.raises(ParameterError, match=r"t0/t1: window 20\.\.10 s is empty") as e:
        time_window(t, 20.0, 10.0)
    assert e.value.parameters == ("t0", "t1")
    with pytest.raises(ParameterError, match="t0: nan s is not a finite time"):
        time_window(t, math.nan, 10.0)
    with pytest.raises(ParameterError, match=r"t1: 200 s lies outside the trial \(0\.\.100 s\)"):
        time_window(t, 50.0, 200.0, what="trial")
    # a bound beyond the other end of the data is outside too, not an empty window
    with pytest.raises(ParameterError, match=r"t0: 500 s lies outside") as e:
        time_window(t, 500.0, None)
    # the caller names its own parameters
    with pytest.raises(ParameterError) as e:
        time_window(t, 500.0, None, names=("t_from", "t_to"))
    assert e.value.parameters == ("t_from",)
    assert str(e.value.renamed({"t_from": "--from"})).startswith("--from: 500 s")
    with pytest.raises(InputError, match=r"holds 2 sample\(s\) of the trial .* needs at least 10"):
        time_window(t, 10.0, 11.0, what="trial", min_samples=10)
    for message in ("--from", "--to"):
        with pytest.raises(UsageError) as e:
            time_window(t, 50.0, 200.0)
        assert message not in str(e.value)
    # clipped to the span instead of refused
    assert time_window(t, 50.0, 200.0, clip=True) == (50, 101)


def test_nav_window_slice_keeps_every_array_and_absent_ones():
    nav = _nav()
    nav.rate_b = None
    i0, i1 = nav.window_indices(2.0, 5.0)
    part = nav.slice(i0, i1)
    assert list(part.t) == [2.0, 3.0, 4.0, 5.0] and part.rate_b is None
    np.testing.assert_array_equal(part.att, nav.att[2:6])
    part.att[0, 0] = 99.0                  # a copy: the original is untouched
    assert nav.att[2, 0] != 99.0


# --- signals ---------------------------------------------------------------------------
def test_euler_rates_invert_eq13_over_random_attitudes():
    rng = np.random.default_rng(1)
    n = 1000
    roll, pitch = rng.uniform(-1.2, 1.2, n), rng.uniform(-1.4, 1.4, n)
    heading = rng.uniform(0, 2 * np.pi, n)
    d = rng.normal(0, 0.5, (n, 3))
    p, q, r = body_rates(roll, pitch, d[:, 0], d[:, 1], d[:, 2])
    att = np.column_stack([roll, pitch, heading])
    back = euler_rates(att, np.column_stack([p, q, r]))
    for k in range(3):
        np.testing.assert_allclose(back[k], d[:, k], rtol=1e-12, atol=1e-12)
    nav = _nav()
    np.testing.assert_array_equal(nav.euler_rates()[2], euler_rates(nav.att, nav.rate_b)[2])
    nav.rate_b = None
    assert nav.euler_rates() is None


def test_speed_source_is_u_when_usable_else_the_norm_of_vel_n():
    nav = _nav()
    speed, used = nav.speed()
    assert used == "u" and np.array_equal(speed, nav.vel_b[:, 0])
    speed, used = nav.speed("vel_n")
    assert used == "vel_n"
    np.testing.assert_allclose(speed, np.linalg.norm(nav.vel_n, axis=1), rtol=1e-15)
    # u mostly NaN (6 of 11): auto falls back; "u" refuses, naming the data
    nav.vel_b[:6, 0] = np.nan
    assert not usable(nav.vel_b[:, 0])
    assert nav.speed()[1] == "vel_n"
    with pytest.raises(InputError, match=r"no usable body speed u \(/nav/vel_b\)"):
        nav.speed("u")
    nav.vel_n = np.full_like(nav.vel_n, np.nan)
    with pytest.raises(InputError, match="has no speed"):
        nav.speed()
    with pytest.raises(UsageError, match="speed source must be one of auto, u, vel_n"):
        nav.speed("rpm")


def test_bridge_gaps_interpolates_linearly_between_finite_samples():
    t = np.arange(10.0)
    x = 2.0 * t + 1.0
    holed = x.copy()
    holed[[0, 3, 4, 9]] = np.nan
    filled = bridge_gaps(t, holed)
    np.testing.assert_allclose(filled[1:9], x[1:9], rtol=1e-15)   # exact on a line
    assert filled[0] == x[1] and filled[9] == x[8]                   # held at the ends
    assert bridge_gaps(t, x) is x                                    # nothing to bridge
    assert np.array_equal(bridge_gaps(t, np.full(10, np.nan)), np.zeros(10))


# --- trajectories ----------------------------------------------------------------------
def _trajectory(dt_attr: bool = True) -> Trajectory:
    nav = _nav(n=101, dt=1.0)
    ti = np.arange(0.1, 100.01, 0.1)        # 10 Hz IMU: intervals (t - 0.1, t]
    z = np.zeros((len(ti), 3))
    imu = ImuData(t=ti, gyro=z, accel=z, gyro_true=z, accel_true=z, dtheta=z, dv=z,
                  dtheta_true=z, dv_true=z)
    cmd = Commands(t=np.array([0.0, 30.0, 60.0]), speed=np.array([1.0, 1.5, 2.0]))
    attrs = {"gravity_model": "constant", "gravity_constant": np.float64(9.8),
             "mission_name": "m", "imu_yaml": "none (ideal)"}
    if dt_attr:
        attrs["dt"] = 0.1
    return Trajectory(nav=nav, imu=imu, commands=cmd, attrs=attrs)


def test_trajectory_window_keeps_whole_imu_intervals_and_the_commands_in_force():
    traj = _trajectory()
    part = traj.window(40.0, 70.0)
    assert part.nav.t[0] == 40.0 and part.nav.t[-1] == 70.0
    # every kept IMU interval lies inside [40, 70]; the first starts at 40
    assert part.imu.t[0] - 0.1 == pytest.approx(40.0) and part.imu.t[-1] == pytest.approx(70.0)
    assert len(part.imu.t) == 300
    # the 30 s command is in force at 40 s (re-timed), the 60 s one follows
    assert list(part.commands.t) == [40.0, 60.0] and list(part.commands.speed) == [1.5, 2.0]
    assert part.attrs == traj.attrs and part.attrs is not traj.attrs
    assert traj.window() is traj
    with pytest.raises(InputError, match="holds 0 sample"):
        traj.window(500.0, 600.0)
    with pytest.raises(UsageError, match="is empty"):
        traj.window(70.0, 40.0)


def test_typed_metadata_reads_the_root_attributes():
    traj = _trajectory()
    assert traj.dt == 0.1 and traj.gravity_model == "constant"
    assert traj.gravity_constant == 9.8 and type(traj.gravity_constant) is float
    assert traj.mission_name == "m" and traj.imu_yaml.startswith("none")
    assert traj.earth_rate is None
    # without a dt attribute: the median IMU spacing, else the navigation spacing
    traj = _trajectory(dt_attr=False)
    assert traj.dt == pytest.approx(0.1, rel=1e-12)
    traj.imu = None
    assert traj.dt == 1.0
