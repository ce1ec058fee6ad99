"""``uuvgen.open(path).to_pandas()`` / ``.to_xarray()``: the artefact's arrays, exactly, with
their units; any kind; clear errors."""

from __future__ import annotations

import subprocess
import sys

import h5py
import numpy as np
import pytest
from helpers import MISSIONS

import uuvgen
from uuvgen.errors import ArtefactError, ParameterError, UsageError
from uuvgen.io.artefact import read_trajectory


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    p = tmp_path_factory.mktemp("open") / "t.h5"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(MISSIONS / "table3.yaml"),
                        "-o", str(p), "--rate", "1", "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return p


def test_to_pandas_is_the_artefact(run):
    pd = pytest.importorskip("pandas", reason="to_pandas needs pandas (pip install 'uuvgen[pandas]')")
    traj = read_trajectory(run)
    a = uuvgen.open(run)
    assert a.kind == "trajectory" and a.tables == ["commands", "imu", "nav"]
    df = a.to_pandas()
    assert isinstance(df, pd.DataFrame) and df.index.name == "t (s)"
    np.testing.assert_array_equal(df.index.to_numpy(), traj.nav.t)
    assert list(df.columns[:6]) == ["lat (rad)", "lon (rad)", "depth (m)", "roll (rad)",
                                    "pitch (rad)", "heading (rad)"]
    np.testing.assert_array_equal(df["heading (rad)"], traj.nav.att[:, 2])
    np.testing.assert_array_equal(df["vel_n_down (m/s)"], traj.nav.vel_n[:, 2])
    imu = a.to_pandas("imu")
    np.testing.assert_array_equal(imu.index.to_numpy(), traj.imu.t)
    np.testing.assert_array_equal(imu["dv_true_z (m/s)"], traj.imu.dv_true[:, 2])
    assert "gyro_x (rad/s)" in imu.columns and len(imu.columns) == 8 * 3


def test_to_xarray_keeps_the_hdf5_layout(run):
    pytest.importorskip("xarray", reason="to_xarray needs xarray (pip install 'uuvgen[xarray]')")
    ds = uuvgen.open(run).to_xarray()
    with h5py.File(run) as f:
        for name in ("lat", "att", "vel_n"):
            np.testing.assert_array_equal(ds[name].values, f["nav"][name][...])
            assert ds[name].attrs["units"] == f["nav"][name].attrs["units"]
        assert ds["att"].dims == ("t", "att_component")
        assert list(ds["att_component"].values) == ["roll", "pitch", "heading"]
        assert ds["t"].attrs["units"] == "s"
        assert ds.attrs["rate_hz"] == f.attrs["rate_hz"] and ds.attrs["kind"] == "trajectory"
    imu = uuvgen.open(run).to_xarray("imu")
    assert imu["gyro"].attrs["frame"].startswith("b")


def test_other_kinds_open(run, tmp_path):
    """An evaluation artefact (the run scored against itself): its error table, by row,
    one column per candidate, all zero."""
    pytest.importorskip("pandas", reason="needs pandas (pip install 'uuvgen[pandas]')")
    ev = tmp_path / "e.h5"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "evaluate", str(run), "--reference",
                        str(run), "-o", str(ev), "-q"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    a = uuvgen.open(ev)
    assert a.kind == "evaluation" and "errors" in a.tables
    df = a.to_pandas("errors")
    assert df.index.name == "row" and len(df) == len(read_trajectory(run).nav.t)
    assert any(c.startswith("heading") and c.endswith("(rad)") for c in df.columns)
    assert (df.abs().to_numpy() == 0).all()


def test_errors(run, tmp_path, monkeypatch):
    with pytest.raises(ParameterError, match="no table 'gps'.*commands, imu, nav"):
        uuvgen.open(run).to_pandas("gps")
    bad = tmp_path / "x.h5"
    bad.write_bytes(b"nope")
    with pytest.raises(ArtefactError):
        uuvgen.open(bad)
    monkeypatch.setitem(sys.modules, "xarray", None)   # as if not installed
    with pytest.raises(UsageError, match=r"pip install 'uuvgen\[xarray\]'"):
        uuvgen.open(run).to_xarray()
