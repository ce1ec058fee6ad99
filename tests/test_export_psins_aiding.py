"""The aiding sensors in the PSINS export (issue 13, item 6): ``dvl``, ``gps``, ``usbl``, ``baro``
and their ``_true`` twins equal the artefact's /aiding values under the documented conversion
(FRD -> RFU, depth -> height), on the valid rows of the window; with a mounting-free suite the
error-free DVL is PSINS's body velocity ``Cnb' * vn`` of ``avp`` and the fixes are avp's
position, at the same times. Bad aiding groups are one-line errors."""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np
import pytest
from helpers import MISSIONS
from helpers.sensor_suites import mounting_free_suite

from uuvgen.io.aiding import read_aiding
from uuvgen.io.export.frames import psins_dcm

pytest.importorskip("gsw", reason="the sensors extra (gsw) is not installed: pip install 'uuvgen[sensors]'")
pytest.importorskip("pygeomag", reason="the sensors extra (pygeomag) is not installed")

T0, T1 = 100.0, 1150.0       # the window: the end of the first surface run to the second


def uuvgen(*args):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True)


def _export(tmp, name, *gen_args):
    h5, mat = tmp / f"{name}.h5", tmp / f"{name}.mat"
    r = uuvgen("generate", MISSIONS / "survey.yaml", "--rate", "20Hz", "-o", h5, "-q", *gen_args)
    assert r.returncode == 0, r.stderr
    r = uuvgen("export", h5, "-f", "psins", "-o", mat, "--from", T0, "--to", T1, "-q")
    assert r.returncode == 0, r.stderr
    from scipy.io import loadmat

    return h5, loadmat(mat, squeeze_me=True, struct_as_record=False)


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    """The survey with the REMUS-100-like suite as shipped (lever arms, a 45 deg DVL, latency)."""
    return _export(tmp_path_factory.mktemp("psins_aid"), "ship")


@pytest.fixture(scope="module")
def mounting_free(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("psins_aid0")
    return _export(tmp, "free", "--sensors", mounting_free_suite(tmp / "free.sensors.yaml"))


def _in(rec):
    tv = rec["t_valid"]
    return (tv >= T0 - 1e-9) & (tv <= T1 + 1e-9)


def test_arrays_are_the_artefacts_values_converted(shipped):
    """Column by column, written out by hand: RFU = (y, x, -z) of FRD; hgt = -depth; only the
    rows with lock / fix / a valid reply / a value; t the sensor's time stamp in the measured
    arrays, the instant of validity t_valid in the _true ones."""
    h5, m = shipped
    aid = read_aiding(h5)
    for sfx in ("", "_true"):
        tk = "t" if sfx == "" else "t_valid"
        d = aid["dvl"]
        keep = d["bottom_lock"].astype(bool) & _in(d)
        v = d["vel" + sfx][keep]
        want = np.column_stack([v[:, 1], v[:, 0], -v[:, 2], d[tk][keep]])
        np.testing.assert_allclose(m["dvl" + sfx], want, rtol=0, atol=1e-12)
        g = aid["gnss"]
        keep = g["fix"].astype(bool) & _in(g)
        want = np.column_stack([g["lat" + sfx], g["lon" + sfx], g["height" + sfx], g[tk]])[keep]
        np.testing.assert_allclose(m["gps" + sfx], want, rtol=0, atol=1e-12)
        u = aid["usbl"]
        keep = u["valid"].astype(bool) & _in(u)
        want = np.column_stack([u["lat" + sfx], u["lon" + sfx], -u["depth" + sfx], u[tk]])[keep]
        np.testing.assert_allclose(m["usbl" + sfx], want, rtol=0, atol=1e-12)
        p = aid["pressure"]
        keep = np.isfinite(p["depth"]) & _in(p)
        np.testing.assert_allclose(m["baro" + sfx], np.column_stack([-p["depth" + sfx], p[tk]])[keep],
                                   rtol=0, atol=1e-12)
    # every kind is there and non-trivial in the window: fixes at both surface runs' ends,
    # bottom lock on the legs
    assert len(m["gps"]) > 20 and m["gps"][:, 3].min() < 121 and m["gps"][:, 3].max() > 1020
    assert len(m["dvl"]) > 1000 and len(m["usbl"]) > 100 and len(m["baro"]) == 1051
    assert not np.isnan(np.concatenate([m[k].ravel() for k in ("dvl", "gps", "usbl", "baro")])).any()
    assert "magnetometer" not in m and "lbl" not in m        # no PSINS layout: not exported


def test_meta_states_mounting_and_latency(shipped):
    """meta.aiding: the lever arm in RFU, C_b_s of the 45 deg DVL yaw, each sensor's latency;
    the measured DVL rotated back by C_b_s' is the body velocity's (x, y swapped)."""
    h5, m = shipped
    a = m["meta"].aiding
    np.testing.assert_allclose(a.dvl.lever_arm, [0.0, 0.40, -0.15], atol=1e-15)     # FRD (0.4, 0, 0.15)
    np.testing.assert_allclose(a.gps.lever_arm, [0.0, 0.0, 0.30], atol=1e-15)
    assert a.dvl.latency == 0.05 and a.usbl.latency == 0.2 and a.gps.latency == 0.0
    c, s = np.cos(np.pi / 4), np.sin(np.pi / 4)
    # the DVL's x is 45 deg to starboard of forward: a forward body velocity (0, 1, 0) RFU reads
    # (-s, c, 0) in the DVL's RFU axes, a +45 deg turn about up
    np.testing.assert_allclose(a.dvl.C_b_s, [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-15)
    # turned back, the error-free DVL is the body velocity Cnb' vn of avp up to the lever
    # arm's omega x l (a few cm/s in the turn); unturned it is off by ~speed x 0.77
    np.testing.assert_allclose(m["dvl"][:, 3] - m["dvl_true"][:, 3], a.dvl.latency, atol=1e-9)
    r = _rows_at(m["avp"], m["dvl_true"][:, 3])
    vb = np.einsum("kji,kj->ki", psins_dcm(r[:, 0:3]), r[:, 3:6])
    back = m["dvl_true"][:, :3] @ a.dvl.C_b_s          # rows: C_b_s' v
    assert np.abs(back - vb).max() < 0.05 < 1.0 < np.abs(m["dvl_true"][:, :3] - vb).max()
    assert a.dvl.group == "/aiding/dvl" and a.gps.kind == "gnss"


def _rows_at(avp, t):
    i = np.searchsorted(avp[:, 9], t - 1e-6)
    assert np.abs(avp[i, 9] - t).max() < 1e-9
    return avp[i]


def test_mounting_free_dvl_is_psins_body_velocity_and_fixes_are_avp(mounting_free):
    """Zero lever arms, misalignment and latency: dvl_true = Cnb' * vn (PSINS's vn2vb of avp
    at the row of the same time), gps_true / usbl_true = avp(:, 7:9), baro_true = avp(:, 9)."""
    _, m = mounting_free
    avp = m["avp"]
    r = _rows_at(avp, m["dvl_true"][:, 3])
    vb = np.einsum("kji,kj->ki", psins_dcm(r[:, 0:3]), r[:, 3:6])
    np.testing.assert_allclose(m["dvl_true"][:, :3], vb, rtol=0, atol=1e-9)
    assert np.abs(vb[:, 1]).min() > 1.0          # forward at survey speed, not a zero match
    for var in ("gps_true", "usbl_true"):
        r = _rows_at(avp, m[var][:, 3])
        np.testing.assert_allclose(m[var][:, :2], r[:, 6:8], rtol=0, atol=1e-12)
        np.testing.assert_allclose(m[var][:, 2], r[:, 8], rtol=0, atol=1e-6)
    r = _rows_at(avp, m["baro_true"][:, 1])
    np.testing.assert_allclose(m["baro_true"][:, 0], r[:, 8], rtol=0, atol=1e-6)
    # the measured values differ from the truth by the suite's errors, not by a frame
    assert 0.5 < np.abs(m["gps"][:, 2] - m["gps_true"][:, 2]).std() < 6.0     # 3 m vertical noise
    assert np.abs(m["dvl"][:, :3] - m["dvl_true"][:, :3]).max() < 0.05


def test_run_without_sensors_has_avp_and_imu_only(tmp_path):
    _, m = _export(tmp_path, "none", "--sensors", "none")
    assert {"avp", "imu"} <= set(m) and not {"dvl", "gps", "usbl", "baro"} & set(m)
    assert "aiding" not in m["meta"]._fieldnames


@pytest.mark.parametrize("drop", ["vel_true", "bottom_lock"])
def test_a_dvl_group_without_its_datasets_is_one_line(shipped, tmp_path, drop):
    h5 = tmp_path / "bad.h5"
    h5.write_bytes(shipped[0].read_bytes())
    with h5py.File(h5, "a") as f:
        del f["aiding/dvl"][drop]
    out = tmp_path / "bad.mat"
    r = uuvgen("export", h5, "-f", "psins", "-o", out)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert f"/aiding/dvl/{drop}" in lines[0] and "bad.h5" in lines[0] and not out.exists()
