"""Time stamps and values of the text exports: from the integer sample index with the
digits the rate needs, no float noise, no -0.0; a mission's UTC start (``start.utc``) and
``--epoch`` stamp TUM, EuRoC and ROS bags; a bag is never stamped 0."""

from __future__ import annotations

import csv
import datetime as dt
import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import TABLE2, write_yaml

from uuvgen.errors import UuvgenError
from uuvgen.io.export import export, read

SEGMENTS = [{"duration": "3 s", "speed": "1.5 m/s"}, {"duration": "3 s", "rudder": "-30 deg"},
            {"duration": "2 s", "stern": "-3 deg"}]
UTC = "2026-12-15T08:30:00Z"


def _unix(text):
    return dt.datetime.fromisoformat(text).timestamp()


def _mission(tmp_path, rate="100 Hz", utc=None, name="m", time=None, heading="0 deg"):
    veh = write_yaml(tmp_path / "v.yaml", TABLE2)
    start = {"lat": "30 deg", "lon": "120 deg", "depth": "0 m", "heading": heading,
             "speed": "0 m/s"}
    if utc is not None:
        start["utc"] = utc
    if time is not None:
        start["time"] = time
    m = {"schema_version": 1, "name": name, "vehicle": veh.name, "rate": rate, "seed": 1,
         "start": start, "segments": SEGMENTS}
    return write_yaml(tmp_path / f"{name}.yaml", m)


def _run(tmp_path, **kw):
    from uuvgen.generate import generate, load_inputs

    return generate(load_inputs(_mission(tmp_path, **kw)))


def _tum_times(path):
    return [line.split()[0] for line in open(path) if not line.startswith("#")]


@pytest.mark.parametrize(("rate", "digits"), [("100 Hz", 2), ("200 Hz", 3), ("8 Hz", 3),
                                             ("1 Hz", 0)])
def test_tum_times_from_the_sample_index(tmp_path, rate, digits):
    traj = _run(tmp_path, rate=rate)
    export(traj, "tum", tmp_path / "a.tum")
    times = _tum_times(tmp_path / "a.tum")
    r = traj.attrs["rate_hz"]
    # the exact decimal of k / rate, with the digits the rate needs, for every sample
    assert times == [f"{k / r:.{digits}f}" for k in range(len(traj.nav.t))]
    # while the artefact's own axis is k * dt, with float noise at some samples
    if rate == "100 Hz":
        assert any(len(repr(v)) > 6 for v in traj.nav.t.tolist())


def test_windowed_times_keep_the_run_grid(tmp_path):
    traj = _run(tmp_path, time="0.35 s")
    export(traj, "tum", tmp_path / "w.tum", t_from=2.0, t_to=3.0)
    times = _tum_times(tmp_path / "w.tum")
    assert times[0] == "2.00" or times[0] == "2.01"
    assert all(len(t.split(".")[1]) == 2 for t in times)
    np.testing.assert_allclose([float(t) for t in times],
                               traj.nav.t[(traj.nav.t >= 2.0 - 1e-9) & (traj.nav.t <= 3.0 + 1e-9)],
                               atol=1e-12)


def test_csv_values_are_clean(tmp_path):
    traj = _run(tmp_path)
    out = tmp_path / "c"
    export(traj, "csv", out)
    for name in ("truth.csv", "imu.csv", "commands.csv"):
        text = (out / name).read_text()
        fields = [f for line in text.splitlines()[1:] for f in line.split(",")]
        assert not any(f in ("-0.0", "-0") for f in fields), name
        times = [line.split(",", 1)[0] for line in text.splitlines()[1:]]
        if name != "commands.csv":
            assert all(len(t.partition(".")[2]) == 2 for t in times), name
        else:  # segment starts: whole seconds here, printed without float noise
            assert times == ["0.0", "3.0", "6.0"]
    rows = list(csv.DictReader(open(out / "commands.csv")))
    assert [r["rudder (deg)"] for r in rows][1] == "-30.0"
    assert [r["stern (deg)"] for r in rows][2] == "-3.0"
    truth = list(csv.DictReader(open(out / "truth.csv")))
    assert truth[35]["time (s)"] == "0.35"
    # still the artefact's values: read back within float64 rounding of degrees
    back = read("csv", out)
    np.testing.assert_allclose(back.nav.t, traj.nav.t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(back.nav.att, traj.nav.att, rtol=1e-13, atol=1e-15)


def test_start_utc_stamps_tum_euroc_and_the_bag(tmp_path):
    traj = _run(tmp_path, utc="2026-12-15T09:30:00+01:00", time="10 s")
    assert traj.attrs["start_utc"] == UTC              # normalised to UTC
    e = _unix(UTC)
    export(traj, "tum", tmp_path / "u.tum")
    times = _tum_times(tmp_path / "u.tum")
    assert times[0] == f"{int(e)}.00" and times[35] == f"{int(e)}.35"
    export(traj, "euroc", tmp_path / "eu")
    gt = np.loadtxt(tmp_path / "eu/mav0/state_groundtruth_estimate0/data.csv", delimiter=",",
                    skiprows=1, usecols=0, dtype=np.int64)
    assert gt[0] == int(e) * 10**9 and gt[1] - gt[0] == 10_000_000
    marker = json.loads((tmp_path / "eu/uuvgen-export.json").read_text())
    assert marker["time"]["start_utc"] == UTC
    # read back: the artefact's axis (start.time = 10 s)
    for fmt, p in (("tum", tmp_path / "u.tum"), ("euroc", tmp_path / "eu")):
        np.testing.assert_allclose(read(fmt, p).nav.t, traj.nav.t, rtol=0, atol=1e-9)
    # the CSV, PSINS and gnss-ins-sim keep mission seconds and record the epoch
    export(traj, "csv", tmp_path / "c")
    assert json.loads((tmp_path / "c/uuvgen-export.json").read_text())["time"]["start_utc"] == UTC
    export(traj, "gnss-ins-sim", tmp_path / "g")
    assert json.loads((tmp_path / "g/uuvgen-export.json").read_text())["time"]["start_utc"] == UTC
    from scipy.io import loadmat

    export(traj, "psins", tmp_path / "p.mat")
    meta = loadmat(tmp_path / "p.mat", simplify_cells=True)["meta"]
    assert meta["start_utc"] == UTC
    assert loadmat(tmp_path / "p.mat")["avp"][0, 9] == 10.0


def test_epoch_overrides_start_utc(tmp_path):
    traj = _run(tmp_path, utc=UTC)
    export(traj, "tum", tmp_path / "o.tum", epoch="2030-01-01T00:00:00.5Z")
    assert _tum_times(tmp_path / "o.tum")[0] == f"{int(_unix('2030-01-01T00:00:00Z'))}.50"
    with pytest.raises(UuvgenError, match="epoch.*no time zone"):
        export(traj, "tum", tmp_path / "p.tum", epoch="2030-01-01T00:00:00")


def test_bad_start_utc_is_an_input_error(tmp_path):
    from uuvgen.generate import load_inputs

    with pytest.raises(UuvgenError, match="utc"):
        load_inputs(_mission(tmp_path, utc="yesterday"))


def test_bag_is_never_stamped_zero(tmp_path):
    pytest.importorskip("rosbags", reason="the rosbag export needs rosbags (pip install 'uuvgen[ros]')")
    from rosbags.rosbag2 import Reader

    traj = _run(tmp_path)
    out = tmp_path / "bag"
    export(traj, "rosbag", out)
    with Reader(out) as r:
        stamps = [s for _, s, _ in r.messages()]
    assert min(stamps) == int(_unix("2000-01-01T00:00:00Z")) * 10**9
    np.testing.assert_allclose(read("rosbag", out).nav.t, traj.nav.t, rtol=0, atol=1e-9)
    traj = _run(tmp_path, utc=UTC, name="u")
    export(traj, "rosbag", tmp_path / "bag2")
    with Reader(tmp_path / "bag2") as r:
        stamps = sorted(s for _, s, _ in r.messages())
    assert stamps[0] == int(_unix(UTC)) * 10**9 and stamps[-1] == stamps[0] + 8 * 10**9


def test_cli_epoch_errors_name_the_flag(tmp_path):
    traj_path = tmp_path / "r.h5"
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    write_trajectory(traj_path, generate(load_inputs(_mission(tmp_path, rate="10 Hz"))))
    p = subprocess.run([sys.executable, "-m", "uuvgen", "export", str(traj_path), "-f", "tum",
                        "-o", str(tmp_path / "x.tum"), "--epoch", "noon"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "--epoch" in p.stderr
    assert not (tmp_path / "x.tum").exists()
