"""The reference filter: its error model against the nonlinear INS, its exactness on
error-free data, its consistency on noisy data, faults it must catch, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uuvgen.generate import generate, load_inputs
from uuvgen.nav import earth
from uuvgen.nav.rotation import dcm_from_quat, dcm_nb, euler_from_dcm
from uuvgen.nav.strapdown import Strapdown
from uuvgen.navigate import consistency as cons
from uuvgen.navigate.errorstate import (
    ACCEL,
    ATT,
    GYRO,
    POS,
    VEL,
    ErrorModel,
    ProcessNoise,
    attitude_error,
    discretise,
    earth_rates,
    skew,
)
from uuvgen.navigate.filter import Aiding, run

SEGMENTS = [{"duration": "100 s", "speed": "2.5 m/s"},
            {"duration": "100 s", "rudder": "-20 deg", "stern": "10 deg"},
            {"duration": "100 s", "rudder": "15 deg", "stern": "-10 deg"}]
Z3 = np.zeros(3)
PAPER_IMU = {"schema_version": 1, "gyro": {"bias": "0.001 deg/h", "arw": "0.001 deg/sqrt(h)"},
             "accel": {"bias": "100 ug", "vrw": "10 ug/sqrt(Hz)"}}


@pytest.fixture(scope="module")
def truth(tmp_path_factory):
    from helpers import write_yaml

    d = tmp_path_factory.mktemp("nav")
    import shutil
    from pathlib import Path
    shutil.copy(Path(__file__).parents[1] / "vehicles" / "table2.yaml", d / "v.yaml")
    write_yaml(d / "imu.yaml", PAPER_IMU)
    m = {"schema_version": 1, "name": "nav", "vehicle": "v.yaml", "rate": "50 Hz", "seed": 3,
         "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m",
                   "heading": "89.25 deg", "speed": "0 m/s"}, "segments": SEGMENTS}
    write_yaml(d / "m.yaml", m)
    ideal = generate(load_inputs(d / "m.yaml", imu="none"))
    noisy = generate(load_inputs(d / "m.yaml", imu=str(d / "imu.yaml")))
    return ideal, noisy


def _system_reference(lat, h, v, c_bn, f_n, noise, gg):
    """F built from its blocks as matrices (the module doc's equations, term by term)."""
    w_ie, w_en, rmh, rnh = earth_rates(lat, h, v)
    sl, cl = math.sin(lat), math.cos(lat)
    m_v = np.array([[0, 1 / rnh, 0], [-1 / rmh, 0, 0], [0, -sl / cl / rnh, 0]])
    m_ie = np.zeros((3, 3))
    m_ie[:, 0] = np.array([-earth.OMEGA_IE * sl, 0, -earth.OMEGA_IE * cl]) / rmh
    m_en = np.zeros((3, 3))
    m_en[2, 0] = -v[1] / (rnh * cl * cl) / rmh
    f = np.zeros((15, 15))
    f[ATT, ATT] = -skew(w_ie + w_en)
    f[ATT, VEL] = m_v
    f[ATT, POS] = m_ie + m_en
    f[ATT, GYRO] = c_bn
    f[VEL, ATT] = skew(f_n)
    f[VEL, VEL] = -skew(2 * w_ie + w_en) + skew(v) @ m_v
    f[VEL, POS] = skew(v) @ (2 * m_ie + m_en)
    f[5, 8] += gg
    f[VEL, ACCEL] = -c_bn
    f[POS, VEL] = np.eye(3)
    return f


def test_system_matrix_equals_its_block_equations():
    rng = np.random.default_rng(0)
    noise = ProcessNoise(*(Z3,) * 8)
    for _ in range(5):
        lat, h = rng.uniform(-1.2, 1.2), rng.uniform(-500, 0)
        v, f_n = rng.normal(0, 3, 3), rng.normal(0, 3, 3) + [0, 0, -9.8]
        c = dcm_nb(rng.uniform(-1, 1, 3))
        got = ErrorModel(noise, 3e-6).system(lat, h, v, c, f_n)
        np.testing.assert_allclose(got, _system_reference(lat, h, v, c, f_n, noise, 3e-6),
                                   rtol=1e-12, atol=1e-18)


def test_linear_error_model_predicts_the_nonlinear_ins_error(truth):
    """An initial error (attitude, velocity, position, biases) propagated 60 s by the INS
    and by Phi = prod (I + F T + (F T)^2 / 2) agree to 1 % of each component."""
    traj = truth[0]
    nav, imu, dt = traj.nav, traj.imu, traj.dt
    k0, n = 5000, 3000
    dx0 = np.zeros(15)
    dx0[ATT], dx0[VEL], dx0[POS] = [2e-4, -1e-4, 5e-4], [0.02, -0.01, 0.005], [3, -2, 0.5]
    dx0[GYRO], dx0[ACCEL] = [1e-6, -2e-6, 1.5e-6], [1e-3, -5e-4, 2e-4]
    c = (np.eye(3) - skew(dx0[ATT])) @ dcm_nb(nav.att[k0])
    _, _, rmh, rnh = earth_rates(nav.lat[k0], -nav.depth[k0], nav.vel_n[k0])
    ins = Strapdown(dt, nav.lat[k0] + dx0[6] / rmh,
                    nav.lon[k0] + dx0[7] / (rnh * math.cos(nav.lat[k0])),
                    nav.depth[k0] + dx0[8], euler_from_dcm(c), nav.vel_n[k0] + dx0[VEL],
                    "constant", traj.gravity_constant)
    ins.prev_vel = tuple(nav.vel_n[k0 - 1] + dx0[VEL])
    ins.prev_dtheta, ins.prev_dv = tuple(imu.dtheta_true[k0 - 1]), tuple(imu.dv_true[k0 - 1])
    la, lo, de, q, v = ins.advance(imu.dtheta_true[k0:k0 + n] - dx0[GYRO] * dt,
                                   imu.dv_true[k0:k0 + n] - dx0[ACCEL] * dt)
    k1 = k0 + n
    _, _, rmh, rnh = earth_rates(nav.lat[k1], -nav.depth[k1], nav.vel_n[k1])
    actual = np.concatenate([attitude_error(dcm_from_quat(q[-1]), dcm_nb(nav.att[k1])),
                             v[-1] - nav.vel_n[k1],
                             [(la[-1] - nav.lat[k1]) * rmh,
                              (lo[-1] - nav.lon[k1]) * rnh * math.cos(nav.lat[k1]),
                              de[-1] - nav.depth[k1]]])
    model = ErrorModel(ProcessNoise(*(Z3,) * 8), 0.0)
    x = dx0.copy()
    step = 10
    for k in range(k0, k1, step):
        cb = dcm_nb(nav.att[k + step // 2])
        fn = cb @ (imu.dv_true[k:k + step].sum(0) / (step * dt))
        phi, _ = discretise(model.system(nav.lat[k], -nav.depth[k], nav.vel_n[k + step // 2],
                                         cb, fn), np.zeros((15, 15)), step * dt)
        x = phi @ x
    np.testing.assert_allclose(x[:9], actual, rtol=1e-2, atol=0)


def _aiding_from_truth(nav, sd_dvl=0.0, sd_depth=0.0, seed=1, dvl_scale=0.0, depth_bias=0.0,
                       every_dvl=10, every_depth=50):
    rng = np.random.default_rng(seed)
    lever = np.array([0.6, 0.0, 0.15])
    i = np.arange(0, len(nav.t), every_dvl)
    c = dcm_nb(nav.att[i])
    vb = np.einsum("kji,kj->ki", c, nav.vel_n[i]) + np.cross(nav.rate_b[i], lever)
    vb = (1 + dvl_scale) * vb + sd_dvl * rng.standard_normal(vb.shape)
    dvl = Aiding("dvl", "dvl", nav.t[i], nav.t[i], vb, np.eye(3) * max(sd_dvl, 1e-4) ** 2,
                 lever_b=lever)
    j = np.arange(0, len(nav.t), every_depth)
    z = nav.depth[j] + depth_bias + sd_depth * rng.standard_normal(len(j))
    dep = Aiding("depth", "depth", nav.t[j], nav.t[j], z, np.array([[max(sd_depth, 1e-4) ** 2]]))
    return [dvl, dep]


def _fixes(nav, sd_m=0.3, every=200, seed=2, latency_s=0.0):
    """Position fixes of the IMU point (USBL-like), noise sd_m per axis, stamped latency_s
    after their time of validity."""
    rng = np.random.default_rng(seed)
    j = np.arange(0, len(nav.t), every)
    _, _, rmh, rnh = earth_rates(nav.lat[0], -nav.depth[0], nav.vel_n[0])
    e = sd_m * rng.standard_normal((len(j), 3))
    z = np.column_stack([nav.lat[j] + e[:, 0] / rmh,
                         nav.lon[j] + e[:, 1] / (rnh * np.cos(nav.lat[0])), nav.depth[j] + e[:, 2]])
    return Aiding("usbl", "fix", nav.t[j] + latency_s, nav.t[j], z, np.eye(3) * sd_m ** 2)


def _run(traj, aiding, noise, p0):
    nav, imu = traj.nav, traj.imu
    init = (nav.lat[0], nav.lon[0], nav.depth[0], nav.att[0], nav.vel_n[0])
    return run(imu.dtheta, imu.dv, traj.dt, nav.t[0], init, p0, noise, aiding, "constant",
               traj.gravity_constant)


P0 = np.array([1e-4, 1e-4, 1e-3, 0.01, 0.01, 0.01, 0.5, 0.5, 0.5] + [1e-9] * 3 + [1e-6] * 3)


def test_error_free_imu_and_aiding_give_the_truth(truth):
    traj = truth[0]
    noise = ProcessNoise(Z3 + 1e-8, Z3 + 1e-6, *(Z3,) * 6)
    res = _run(traj, _aiding_from_truth(traj.nav), noise, P0)
    err = cons.error_states(res, traj.nav, np.arange(len(res.t)))
    assert np.hypot(err[:, 6], err[:, 7]).max() < 1e-3       # m, over 300 s
    assert np.abs(err[:, 8]).max() < 1e-4
    assert np.abs(err[:, :2]).max() < 1e-5                    # roll, pitch (rad)
    assert np.abs(err[:, 2]).max() < 5e-5     # heading: observable only through turns (rad)


def test_gauss_markov_bias_blocks_keep_the_error_free_run_exact(truth):
    """With a Gauss-Markov bias in the spec the filter has 21 states (the GM blocks decay
    with their correlation time between epochs); on error-free data it still gives the truth
    to millimetres (1.1 mm over 300 s measured: the wider bias model follows the INS's own
    truncation residuals a little more than the 15-state filter, 0.1 mm, does)."""
    traj = truth[0]
    noise = ProcessNoise(Z3 + 1e-8, Z3 + 1e-6, Z3, Z3, Z3 + 1e-7, Z3 + 1e-4, Z3 + 300.0,
                         Z3 + 600.0)
    assert noise.dim == 21
    p0 = np.concatenate([P0, [1e-7] * 3, [1e-4] * 3])
    res = _run(traj, _aiding_from_truth(traj.nav), noise, p0)
    assert res.dim == 21 and res.sigma.shape[1] == 21
    err = cons.error_states(res, traj.nav, np.arange(len(res.t)))
    assert np.hypot(err[:, 6], err[:, 7]).max() < 2e-3 and np.abs(err[:, 8]).max() < 1e-4


def _paper_noise():
    g = 9.80665
    return (ProcessNoise(Z3 + math.radians(0.001) / 60, Z3 + 10e-6 * g, *(Z3,) * 6),
            np.concatenate([P0[:9], [math.radians(0.001) / 3600] * 3, [100e-6 * g] * 3]))


def test_noisy_run_is_consistent_nis_and_nees(truth):
    traj = truth[1]
    noise, p0 = _paper_noise()
    res = _run(traj, _aiding_from_truth(traj.nav, sd_dvl=0.003, sd_depth=0.02), noise, p0)
    nis = np.asarray(res.innovations["dvl"].nis)
    lo, hi = cons.bounds(3, len(nis), 0.999)
    assert lo <= nis.mean() <= hi
    err = cons.error_states(res, traj.nav, res.epoch_index)
    nees = cons.nees(err, res.covariance_nav).mean()
    assert 9 / 3 < nees < 9 * 3      # one run: within a factor 3 of the state dimension


@pytest.mark.parametrize("fault", [None, "dvl_scale", "depth_bias", "usbl_latency"])
def test_unmodelled_sensor_faults_show_in_nis(truth, fault):
    """A 1 % DVL scale error, a depth sensor 0.5 m off, or 2 s of USBL latency the filter is
    not told of, push a sensor's NIS above its 99.9 % bounds (or get it gated out); without
    a fault every NIS is inside. A depth offset is invisible to the depth sensor's own NIS
    (with DVL and depth alone the vertical has no other reference): it shows in the USBL
    fixes' depth. The USBL latency shows in the along-track residual (2 s x 2.5 m/s)."""
    traj = truth[1]
    noise, p0 = _paper_noise()
    kw = {"dvl_scale": 0.01} if fault == "dvl_scale" else \
        {"depth_bias": 0.5} if fault == "depth_bias" else {}
    aiding = _aiding_from_truth(traj.nav, sd_dvl=0.003, sd_depth=0.02, **kw)
    usbl = _fixes(traj.nav, latency_s=2.0 if fault == "usbl_latency" else 0.0)
    if fault == "usbl_latency":
        usbl.t_valid = usbl.t      # the filter believes the stamps
    res = _run(traj, aiding + [usbl], noise, p0)
    flagged = []
    for name, rec in res.innovations.items():
        nis = np.asarray(rec.nis)
        lo, hi = cons.bounds(rec.dim, len(nis), 0.999)
        if nis.mean() > hi or np.mean(rec.accepted) < 0.9:
            flagged.append(name)
    expected = {None: [], "dvl_scale": ["dvl"], "depth_bias": ["usbl"],
                "usbl_latency": ["usbl"]}[fault]
    assert set(expected) <= set(flagged) and (fault is not None or flagged == [])


def test_modelled_sensor_errors_are_estimated(truth):
    """The same faults, given to the filter as states, are estimated and NIS is back in
    its bounds."""
    traj = truth[1]
    noise, p0 = _paper_noise()
    aiding = _aiding_from_truth(traj.nav, sd_dvl=0.003, sd_depth=0.02, dvl_scale=0.01)
    nav, imu = traj.nav, traj.imu
    init = (nav.lat[0], nav.lon[0], nav.depth[0], nav.att[0], nav.vel_n[0])
    res = run(imu.dtheta, imu.dv, traj.dt, nav.t[0], init, p0, noise, aiding, "constant",
              traj.gravity_constant, extra_states={"dvl.scale_factor": 0.02})
    assert res.extra["dvl.scale_factor"] == pytest.approx(0.01, abs=5e-4)
    nis = np.asarray(res.innovations["dvl"].nis)
    lo, hi = cons.bounds(3, len(nis), 0.999)
    assert nis.mean() < hi


def test_chi2_bounds_of_an_average():
    lo, hi = cons.bounds(3, 100)
    assert lo < 3 < hi and hi - lo < 1.0
    rng = np.random.default_rng(0)
    s = cons.summary(rng.chisquare(3, 2000), 3)
    assert 0.9 < s["share_inside_single_bounds"] < 0.99


# --- the command, end to end -------------------------------------------------------------

SUITE = {"schema_version": 1, "name": "t",
         "dvl": {"rate": "5 Hz", "lever_arm": ["0.4 m", "0 m", "0.15 m"],
                 "misalignment": ["0 deg", "0 deg", "45 deg"], "beam_noise": "0.004 m/s",
                 "scale_factor": "0.2 %", "beam_bias": "0.0005 m/s", "max_altitude": "30 m"},
         "pressure": {"rate": "1 Hz", "noise": "0.01 dbar", "bias": "0.05 dbar"}}


@pytest.fixture(scope="module")
def aided_run(tmp_path_factory):
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    from helpers import write_yaml

    d = tmp_path_factory.mktemp("aided")
    shutil.copy(Path(__file__).parents[1] / "vehicles" / "table2.yaml", d / "v.yaml")
    write_yaml(d / "imu.yaml", PAPER_IMU)
    write_yaml(d / "suite.yaml", SUITE)
    m = {"schema_version": 1, "name": "aided", "vehicle": "v.yaml", "imu": "imu.yaml",
         "sensors": "suite.yaml", "rate": "20 Hz", "seed": 4, "date": "2026-06-15",
         "seabed": {"depth": "30 m"},
         "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m",
                   "heading": "89.25 deg", "speed": "2 m/s"}, "segments": SEGMENTS}
    write_yaml(d / "m.yaml", m)
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(d / "m.yaml"), "-o",
                        str(d / "run.h5"), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return d


def _cli(*args):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True)


def test_navigate_command_writes_a_scored_artefact_and_its_figure(aided_run):
    import json

    import h5py

    d = aided_run
    r = _cli("navigate", d / "run.h5", "-o", d / "nav.h5", "--json")
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)
    assert set(rep["nis"]) == {"dvl", "pressure"}
    assert rep["drift"]["horizontal_max_m"] < 2.0            # 300 s, DVL + depth
    assert set(rep["sensor_errors_estimated"]) == {"dvl.scale_factor", "dvl.beam_bias",
                                                   "pressure.bias"}
    with h5py.File(d / "nav.h5") as f:
        assert f.attrs["model"] == "navigate"
        assert f["navigation/sigma"].shape[1] == len(f.attrs["state_names"].split(","))
        assert len(f["navigation/innovations/dvl/nis"]) == rep["nis"]["dvl"]["samples"] \
            + rep["nis"]["dvl"]["rejected"]
    ev = _cli("evaluate", d / "nav.h5", "--reference", d / "run.h5", "--json")
    assert ev.returncode == 0, ev.stderr
    p = _cli("plot", d / "nav.h5", "-o", d / "nav.png", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["kind"] == "navigation" and (d / "nav.png").stat().st_size > 0


@pytest.mark.parametrize("args, words", [
    (["--aiding", "usbl"], "usbl"),                 # a sensor the run does not hold
    (["--initial-error", "sometimes"], "--initial-error"),
    (["--initial-sigma", "heading=2"], "--initial-sigma"),        # no unit
    (["--initial-sigma", "yaw=2 deg"], "--initial-sigma"),        # not a name
    (["--initial-sigma", "depth=-1 m"], "--initial-sigma"),
])
def test_navigate_bad_input_is_one_line_exit_2_no_file(aided_run, args, words):
    d = aided_run
    out = d / "bad.h5"
    r = _cli("navigate", d / "run.h5", "-o", out, *args)
    assert r.returncode == 2 and words in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_navigate_takes_sensor_kinds_as_names(aided_run):
    import json

    d = aided_run
    r = _cli("navigate", d / "run.h5", "-o", d / "nav-kinds.h5", "--aiding", "dvl,depth", "--json")
    assert r.returncode == 0, r.stderr
    assert set(json.loads(r.stdout)["nis"]) == {"dvl", "pressure"}


def test_initial_sigma_sets_the_prior_and_the_drawn_error(aided_run):
    """The prior given is the filter's initial covariance (its sigma at the first epoch, before
    the first update has shrunk the well-observed states, stays at least the given value for
    the unobserved horizontal position), and the drawn initial error scales with it."""
    import h5py

    from uuvgen.navigate.setup import parse_prior

    assert parse_prior("heading=2 deg, horizontal=5 m") == pytest.approx(
        {"heading_rad": math.radians(2.0), "horizontal_m": 5.0})
    d = aided_run
    for sig, out in (("horizontal=5 m", "p5.h5"), ("horizontal=50 m", "p50.h5")):
        r = _cli("navigate", d / "run.h5", "-o", d / out, "--initial-sigma", sig, "-q")
        assert r.returncode == 0, r.stderr
    with h5py.File(d / "p5.h5") as a, h5py.File(d / "p50.h5") as b:
        s5, s50 = a["navigation/sigma"][0, 6], b["navigation/sigma"][0, 6]
    assert 4.9 < s5 <= 5.01 and 49 < s50 <= 50.1


def test_navigate_needs_aiding(tmp_path, make_mission):
    p = make_mission(SEGMENTS[:1], rate="10 Hz")
    run_h5 = tmp_path / "run.h5"
    assert _cli("generate", p, "-o", run_h5, "-q").returncode == 0
    r = _cli("navigate", run_h5, "-o", tmp_path / "nav.h5")
    assert r.returncode == 2 and "/aiding" in r.stderr and not (tmp_path / "nav.h5").exists()
