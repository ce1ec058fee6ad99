"""A current that varies with depth and in time: the model (``uuvgen.nav.current``), the drift
and the IMU it implies, strapdown consistency, seeds, the artefact and the schema."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

from uuvgen.check import differences, strapdown
from uuvgen.generate import current_field, generate, generate_to_file, load_inputs
from uuvgen.io.artefact import read_trajectory, write_trajectory
from uuvgen.nav import earth
from uuvgen.nav.current import DepthProfile, GaussMarkov, blend

START = {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "89.25 deg"}
PROFILE = [{"depth": "0 m", "speed": "0.4 m/s", "towards": "120 deg"},
           {"depth": "15 m", "north": "0.05 m/s", "east": "0.2 m/s"},
           {"depth": "40 m", "north": "-0.1 m/s", "east": "0 m/s"}]
VARIATION = {"sigma": "0.1 m/s", "correlation_time": "300 s", "seed": 11}
TREND = {"north": "0.36 m/s/h", "east": "-0.18 m/s/h"}   # 1e-4, -5e-5 m/s^2
DIVES = [   # dives through the profile's layers (10 -> ~35 m and back), turns, a speed change
    {"duration": "60 s", "speed": "2.5 m/s", "pitch": "-8 deg"},
    {"duration": "80 s", "rudder": "-20 deg", "pitch": "-10 deg"},
    {"duration": "60 s", "speed": "3.5 m/s", "rudder": "15 deg", "pitch": "12 deg"},
    {"duration": "100 s", "pitch": "8 deg"},
]


def run(path, model="laav", **kw):
    return generate(load_inputs(path, imu="none", **kw), model=model)


def _metres(nav):
    """North and east distance from the start (m), mid-point radii (as tests/test_current.py)."""
    h = -nav.depth
    r_m, r_n = earth.radii(0.5 * (nav.lat + nav.lat[0]))
    north = (nav.lat - nav.lat[0]) * (r_m + 0.5 * (h + h[0]))
    east = (nav.lon - nav.lon[0]) * (r_n + 0.5 * (h + h[0])) * np.cos(0.5 * (nav.lat + nav.lat[0]))
    return north, east


# --- the model -----------------------------------------------------------------------------

def test_profile_is_smooth_hits_its_rows_and_holds_beyond_them():
    p = DepthProfile(np.array([0.0, 15.0, 40.0]), np.array([0.3, 0.05, -0.1]), np.array([0.2, 0.2, 0.0]))
    n, e, dn, de = p.evaluate(np.array([-5.0, 0.0, 15.0, 40.0, 60.0]))
    np.testing.assert_array_equal(n, [0.3, 0.3, 0.05, -0.1, -0.1])
    np.testing.assert_array_equal(dn, 0.0)   # zero shear at the rows and beyond
    # the gradient is the derivative of the value (central differences), and is continuous
    d = np.linspace(-3.0, 43.0, 4601)
    n, e, dn, de = p.evaluate(d)
    h = 1e-5
    np_, ep_, _, _ = p.evaluate(d + h)
    nm, em, _, _ = p.evaluate(d - h)
    np.testing.assert_allclose(dn, (np_ - nm) / (2 * h), rtol=0, atol=1e-9)
    np.testing.assert_allclose(de, (ep_ - em) / (2 * h), rtol=0, atol=1e-9)
    assert np.abs(np.diff(dn)).max() < 2e-4   # no jump in the shear
    # smooth: the second difference of the gradient stays bounded at the rows (no kink)
    dd = np.diff(dn, 2) / (d[1] - d[0]) ** 2
    assert np.abs(dd).max() < 0.1
    # no overshoot between rows, and the largest shear is twice the layer's mean
    assert n.min() >= -0.1 - 1e-15 and n.max() <= 0.3 + 1e-15
    assert abs(np.abs(dn).max() - p.max_shear_per_s) < 1e-6
    s, ds = blend(np.array([0.0, 0.5, 1.0]))
    np.testing.assert_array_equal(s, [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(ds, [0.0, 2.0, 0.0])
    # the derivative is the derivative, including next to the rows (where s is ~0 or ~1)
    x = np.linspace(0.0005, 0.9995, 2001)
    h = 1e-7
    np.testing.assert_allclose(blend(x)[1], (blend(x + h)[0] - blend(x - h)[0]) / (2 * h), rtol=0, atol=1e-6)


def test_gauss_markov_is_exact_at_its_knots_and_has_its_statistics():
    gm = GaussMarkov(0.1, 300.0, seed=3, duration_s=300.0 * 4000)
    # the spline passes through the knots, and its derivative is its derivative
    n, e, dn, de = gm.evaluate(gm.knots_t_s[3:-3])
    np.testing.assert_allclose(n, gm.knots_mps[3:-3, 0], rtol=0, atol=1e-15)
    t = np.linspace(100.0, 5000.0, 999)
    h = 1e-3
    np.testing.assert_allclose(gm.evaluate(t)[2], (gm.evaluate(t + h)[0] - gm.evaluate(t - h)[0]) / (2 * h),
                               rtol=0, atol=1e-9)
    # stationary sigma and the lag-one correlation exp(-h / tau) of the exact discretisation
    x = gm.knots_mps
    assert abs(x.std() / 0.1 - 1.0) < 0.05
    a = math.exp(-gm.spacing_s / 300.0)
    rho = [np.corrcoef(x[1:, i], x[:-1, i])[0, 1] for i in range(2)]
    assert all(abs(r - a) < 0.01 for r in rho), (rho, a)
    assert abs(np.corrcoef(x[:, 0], x[:, 1])[0, 1]) < 0.03   # north and east independent
    # same seed, same realisation; another seed, another
    short = GaussMarkov(0.1, 300.0, 3, 1000.0).knots_mps   # a prefix of the same stream
    np.testing.assert_array_equal(short, x[:len(short)])
    assert not np.array_equal(GaussMarkov(0.1, 300.0, 4, 1000.0).knots_mps[:5], x[:5])


# --- drift and specific force ----------------------------------------------------------------

def test_at_rest_in_a_varying_current_drifts_by_its_integral(make_mission):
    """Speed 0 at 10 m in a profile + trend + Gauss-Markov current: over each interval the
    displacement is the integral of c(10 m, t), in closed form (profile constant, trend t^2/2,
    the spline's antiderivative), turned into latitude and longitude with the interval's
    mid-point radii (Eq. 48-49)."""
    cur = {"profile": PROFILE, "trend": TREND, "variation": VARIATION}
    p = make_mission([{"duration": "600 s"}], start={**START, "speed": "0 m/s"}, rate="10 Hz",
                     current=cur)
    traj = run(p)
    nav = traj.nav
    field = current_field(load_inputs(p, imu="none").mission)
    t = nav.t - nav.t[0]
    pn, pe, _, _ = field.profile.evaluate(np.array(10.0))
    gm = field.variation
    spline = gm.spline.antiderivative()
    gn, ge = 1e-4, -5e-5
    moved = np.column_stack([pn * t + 0.5 * gn * t**2, pe * t + 0.5 * ge * t**2]) + spline(t) - spline(0.0)
    step = np.diff(moved, axis=0)          # closed-form integral of c over each interval
    assert np.abs(spline(t) - spline(0.0)).max() > 1.0   # the variation moved it by metres
    lat_mid = 0.5 * (nav.lat[1:] + nav.lat[:-1])
    r_m, r_n = earth.radii(lat_mid)
    lat = nav.lat[0] + np.cumsum(step[:, 0] / (r_m - 10.0))
    lon = nav.lon[0] + np.cumsum(step[:, 1] / ((r_n - 10.0) * np.cos(lat_mid)))
    assert np.abs(lat - nav.lat[1:]).max() * r_m.max() < 1e-6
    assert np.abs(lon - nav.lon[1:]).max() * r_n.max() < 1e-6
    np.testing.assert_array_equal(nav.current_n, field.values(t, nav.depth))
    np.testing.assert_allclose(nav.vel_n, nav.current_n, rtol=0, atol=1e-15)


def test_at_rest_the_specific_force_holds_dc_dt_in_closed_form(make_mission):
    """f^n = dc/dt + (2 w_ie + w_en) x c - g^n; over an interval the dc/dt part integrates to
    c(t_k) - c(t_k-1) exactly; the rest is evaluated at the mid-point (its change over 0.1 s
    is below 1e-15 m/s^2)."""
    cur = {"north": "0.1 m/s", "east": "0.2 m/s", "trend": TREND, "variation": VARIATION}
    p = make_mission([{"duration": "600 s"}], start={**START, "speed": "0 m/s"}, rate="10 Hz",
                     current=cur)
    traj = run(p)
    field = current_field(load_inputs(p, imu="none").mission)
    t = traj.nav.t - traj.nav.t[0]
    dt = float(t[1])
    c = traj.nav.current_n
    tm = 0.5 * (t[1:] + t[:-1])
    cm = field.values(tm, np.full_like(tm, 10.0))
    lat = 0.5 * (traj.nav.lat[1:] + traj.nav.lat[:-1])
    h = -10.0
    r_m, r_n = earth.radii(lat)
    w = earth.OMEGA_IE
    zero = np.zeros_like(lat)
    w_en = np.column_stack([cm[:, 1] / (r_n + h), -cm[:, 0] / (r_m + h), -cm[:, 1] * np.tan(lat) / (r_n + h)])
    w_ie = np.column_stack([w * np.cos(lat), zero, -w * np.sin(lat)])
    dcdt = np.diff(c, axis=0) / dt
    f_n = dcdt + np.cross(2 * w_ie + w_en, cm) - [0.0, 0.0, earth.G_PAPER]
    psi = math.radians(89.25)
    c_bn = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0], [0, 0, 1]])
    f_b = f_n @ c_bn
    err = np.abs(traj.imu.accel_true - f_b).max()
    assert err < 1e-11 * earth.G_PAPER, err    # 1e-11 relative (the brief: 1e-9)
    assert np.abs(dcdt).max() > 1e-4                # the dc/dt term is there and large
    np.testing.assert_allclose(traj.imu.gyro_true, (w_ie + w_en) @ c_bn, rtol=0, atol=1e-13)


def test_diving_through_a_profile_the_ground_velocity_is_water_plus_current(make_mission):
    """vel_n = C_b^n vel_b + c(depth, t) at every sample; the current is the one the mission
    gives at the sample's depth; the displacement added by the current is its integral."""
    cur = {"profile": PROFILE, "variation": VARIATION}
    still = run(make_mission(DIVES, start=START, rate="20 Hz", name="still"))
    moving = run(make_mission(DIVES, start=START, rate="20 Hz", name="moving", current=cur))
    for name in ("att", "rate_b", "vel_b", "depth"):
        np.testing.assert_array_equal(getattr(moving.nav, name), getattr(still.nav, name))
    assert moving.nav.depth.max() > 30.0   # it crossed the 15 m row
    from uuvgen.nav.rotation import dcm_nb

    water = np.einsum("nij,nj->ni", dcm_nb(moving.nav.att), moving.nav.vel_b)
    np.testing.assert_allclose(moving.nav.vel_n - water, moving.nav.current_n, rtol=0, atol=1e-14)
    field = current_field(load_inputs(make_mission(DIVES, start=START, name="moving", current=cur),
                                      imu="none").mission)
    t = moving.nav.t - moving.nav.t[0]
    np.testing.assert_array_equal(moving.nav.current_n, field.values(t, moving.nav.depth))
    # displacement minus the still-water one = integral of c (Simpson on the 20 Hz samples)
    n1, e1 = _metres(moving.nav)
    n0, e0 = _metres(still.nav)
    c = moving.nav.current_n
    dt = float(t[1])
    k = (len(t) - 1) // 2 * 2
    w = np.ones(k + 1)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    integral = dt / 3.0 * (w[:, None] * c[:k + 1]).sum(axis=0)
    assert abs((n1 - n0)[k] - integral[0]) < 1e-3 and abs((e1 - e0)[k] - integral[1]) < 1e-3


def _ins_error(traj):
    """INS minus truth per sample: north, east, down (m)."""
    ins, nav = strapdown(traj), traj.nav
    r_m, r_n = earth.radii(nav.lat)
    return np.column_stack([(ins.lat - nav.lat) * (r_m - nav.depth),
                            (ins.lon - nav.lon) * (r_n - nav.depth) * np.cos(nav.lat),
                            ins.depth - nav.depth])


@pytest.mark.parametrize("model, rate, bar", [("laav", "100 Hz", 1e-6), ("laav", "10 Hz", 5e-5),
                                              ("psins", "100 Hz", 1e-6), ("psins", "10 Hz", 1e-4)])
def test_strapdown_reproduces_truth_in_a_depth_and_time_varying_current(make_mission, model, rate, bar):
    """``uuvgen check`` stays exact (the four-point rule at 100 Hz, Lobatto nodes at 10 Hz;
    PSINS's jumping rates): the INS fed the error-free IMU misses the truth by what it misses
    in still water (its own truncation on these steep dives, h^2) plus less than ``bar``
    metres, though the current moves the vehicle by ~100 m and its dc/dt is in the IMU. (The
    faithful PSINS baseline at 10 Hz: 1e-4 m; its primitives start and end on whole steps with
    jumps in the rates, so the INS's own truncation, which differs between the two paths
    through the shear, is larger. Still 10x below the 1 mm bar of ``check``.)"""
    cur = {"profile": PROFILE, "trend": TREND, "variation": VARIATION}
    traj = run(make_mission(DIVES, start=START, rate=rate, current=cur, name="c"), model)
    still = run(make_mission(DIVES, start=START, rate=rate, name="s"), model)
    added = np.abs(_ins_error(traj) - _ins_error(still)).max(axis=0)
    assert added.max() < bar, added
    if rate == "100 Hz":   # the bars, on this 300 s run
        d = differences(traj, strapdown(traj))
        assert d["horizontal_m"].max() < 0.01 and d["depth_m"].max() < 0.001
        assert d["attitude_rad"].max() < 2e-5
    shift = np.abs(traj.nav.vel_n - still.nav.vel_n).max()
    assert shift > 0.1


def test_without_the_dc_dt_term_strapdown_would_drift(make_mission, monkeypatch):
    """The check can fail: dropping dc/dt from the specific force costs metres."""
    import uuvgen.nav.kinematics as kinematics
    from uuvgen.nav.current import CurrentSample

    real = kinematics.over_ground

    def no_rate(kin, current_n):
        if isinstance(current_n, CurrentSample):
            z = np.zeros_like(current_n.north)
            current_n = CurrentSample(current_n.north, current_n.east, z, z)
        return real(kin, current_n)

    monkeypatch.setattr("uuvgen.nav.synthesis.over_ground", no_rate)
    cur = {"profile": PROFILE, "variation": VARIATION}
    traj = run(make_mission(DIVES, start=START, rate="10 Hz", current=cur))
    assert differences(traj, strapdown(traj))["horizontal_m"].max() > 1.0


# --- seeds, artefact, streaming --------------------------------------------------------------

IMU_NOISE = {"schema_version": 1, "name": "noisy",
             "gyro": {"arw": "0.01 deg/sqrt(h)"}, "accel": {"vrw": "50 ug/sqrt(Hz)"}}


def test_seeds_reproduce_and_the_current_has_its_own_stream(make_mission):
    def go(variation, name):
        p = make_mission(DIVES[:2], start=START, rate="10 Hz", imu=IMU_NOISE, seed=5, name=name,
                         current={"north": "0.1 m/s", "variation": variation})
        return generate(load_inputs(p))

    a = go(VARIATION, "a")
    b = go(VARIATION, "b")
    np.testing.assert_array_equal(a.nav.current_n, b.nav.current_n)
    np.testing.assert_array_equal(a.imu.dv, b.imu.dv)
    other = go({**VARIATION, "seed": 12}, "c")
    assert np.abs(other.nav.current_n - a.nav.current_n).max() > 1e-3
    # the IMU noise of mission seed 5 is the same whatever the current's seed
    # (to the rounding of truth + noise - truth: the noise is ~1e-4 m/s, 1e-8 rad)
    noise = a.imu.dv - a.imu.dv_true
    assert np.abs(noise).std() > 1e-5
    np.testing.assert_allclose(other.imu.dv - other.imu.dv_true, noise, rtol=0, atol=1e-16)
    np.testing.assert_allclose(other.imu.dtheta - other.imu.dtheta_true,
                               a.imu.dtheta - a.imu.dtheta_true, rtol=0, atol=1e-18)
    # without variation.seed the mission's seed drives the current (its own stream)
    own = go({"sigma": "0.1 m/s", "correlation_time": "300 s"}, "d")
    gm = GaussMarkov(0.1, 300.0, 5, own.nav.t[-1] - own.nav.t[0])
    np.testing.assert_allclose(own.nav.current_n[:, 0] - 0.1, gm.evaluate(own.nav.t - own.nav.t[0])[0],
                               rtol=0, atol=1e-15)


def test_streamed_file_equals_the_in_memory_one(make_mission, tmp_path):
    cur = {"profile": PROFILE, "variation": VARIATION}
    p = make_mission(DIVES[:2], start=START, rate="10 Hz", current=cur,
                     vehicle=None)
    inputs = load_inputs(p, imu="none")
    a = read_trajectory(write_trajectory(tmp_path / "a.h5", generate(inputs)))
    generate_to_file(inputs, tmp_path / "b.h5")
    b = read_trajectory(tmp_path / "b.h5")
    for name in ("att", "vel_n", "vel_b", "rate_b", "lat", "lon", "depth", "current_n"):
        np.testing.assert_array_equal(getattr(a.nav, name), getattr(b.nav, name))
    np.testing.assert_array_equal(a.imu.dv_true, b.imu.dv_true)


def test_sway_and_heave_vel_b_comes_from_the_channels(make_mission):
    """vel_b = [u, k_v u r, k_w u theta] from the motion sample, not rotated back from V^n."""
    import copy

    from helpers import TABLE2

    veh = copy.deepcopy(TABLE2)
    veh["yaw"]["sway"] = "-0.5 s"
    veh["pitch"]["heave"] = 0.09
    traj = run(make_mission(DIVES, start=START, rate="10 Hz", vehicle=veh,
                            current={"profile": PROFILE}))
    nav = traj.nav
    u = nav.vel_b[:, 0]
    np.testing.assert_allclose(nav.vel_b[:, 1], -0.5 * u * nav.rate_b[:, 2], rtol=0, atol=0.02 * 0.5 * 3.5)
    from uuvgen.nav.rotation import dcm_nb

    water = np.einsum("nij,nj->ni", dcm_nb(nav.att), nav.vel_b)
    np.testing.assert_allclose(nav.vel_n - water, nav.current_n, rtol=0, atol=1e-14)


# --- the schema ------------------------------------------------------------------------------

def test_a_constant_current_keeps_its_forms(make_mission):
    field = current_field(load_inputs(make_mission(DIVES[:1], start=START,
                                                   current={"speed": "0.25 m/s", "towards": "120 deg"}),
                                      imu="none").mission)
    assert field.steady == pytest.approx((0.25 * math.cos(math.radians(120)),
                                          0.25 * math.sin(math.radians(120)), 0.0), abs=1e-15)


@pytest.mark.parametrize("current, words", [
    ({"profile": [PROFILE[1], PROFILE[0]]}, "increase strictly"),
    ({"profile": [PROFILE[0]]}, "at least two rows"),
    ({"profile": PROFILE, "north": "0.1 m/s"}, "not both"),
    ({"profile": [{"depth": "0 m", "speed": "0.1 m/s"}, PROFILE[1]]}, "both speed and towards"),
    ({"north": "0.1 m/s", "variation": {"sigma": "0.1 m/s", "correlation_time": "-5 s"}},
     "correlation_time"),
    ({"north": "0.1 m/s", "variation": {"sigma": "-0.1 m/s", "correlation_time": "600 s"}}, "sigma"),
    ({"north": "0.1 m/s", "variation": {"sigma": "0.1 m/s", "correlation_time": "600 s", "seed": -1}},
     "seed"),
    ({"north": "0.1 m/s", "variation": {"sigma": "0.1 m/s"}}, "correlation_time"),
    ({"north": "0.1 m/s", "trend": {"north": "0.1 m/s"}}, "trend"),
    ({"north": "0.1 m/s", "trend": {"north": "1 m/s^2"}}, "trend"),
])
def test_bad_varying_current_is_one_line_exit_2(make_mission, current, words):
    p = make_mission(DIVES[:1], start=START, current=current)
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(p), "-o",
                        str(p.with_suffix(".h5"))], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and "current" in line and words in line, line


@pytest.mark.parametrize("rate_hz", [10.0, 100.0])
def test_the_quadrature_has_converged_with_a_varying_current(make_mission, rate_hz):
    """The default rule (the four-point rule at 100 Hz, the node count the current's bandwidth
    asks for at 10 Hz) agrees with 8 Gauss-Lobatto nodes: increments to 1e-12 relative (also
    where the vehicle crosses a profile row), positions to a micrometre. Both integrate the
    same current c(d_H(t), t)."""
    from uuvgen.generate import build_motion
    from uuvgen.nav.synthesis import synthesize

    cur = {"profile": PROFILE, "trend": TREND, "variation": {**VARIATION, "correlation_time": "60 s"}}
    inputs = load_inputs(make_mission(DIVES, start=START, current=cur), imu="none", rate_hz=rate_hz)
    m = inputs.mission
    motion, _ = build_motion(inputs)
    field = current_field(m)
    args = (motion, m.start.lat, m.start.lon, m.start.depth, m.rate, m.duration)
    a = synthesize(*args, current_n=field, max_depth_rate_mps=6.0)
    b = synthesize(*args, nodes=8, current_n=field, max_depth_rate_mps=6.0)
    assert np.abs(a.dv - b.dv).max() < 1e-12 * 9.8 / rate_hz
    # rad; the motion's own floor (the current enters dtheta only through w_en ~ c / R)
    assert np.abs(a.dtheta - b.dtheta).max() < 5e-12 / rate_hz
    r = 6.4e6
    assert np.abs(a.lat - b.lat).max() * r < 1e-6 and np.abs(a.lon - b.lon).max() * r < 1e-6
    np.testing.assert_array_equal(a.depth[:1], b.depth[:1])
    assert np.abs(a.depth - b.depth).max() < 1e-9
