"""Each export loaded in its real consumer, where that consumer is installed; skipped with
the reason (and how to install it) where not. ``make test-consumers`` runs them; the install
lines are in docs/guide/export.md ("Checked in the consumers").

=============== ======================================================================
consumer        found by
=============== ======================================================================
evo             ``evo_traj`` on PATH, or ``$UUVGEN_EVO`` (its bin directory); evo runs
                in its own interpreter (the script's ``#!`` line)
rosbags         ``import rosbags`` (the ``ros`` extra; in ``dev``)
pandas          ``import pandas`` (the ``pandas`` extra; in ``dev``)
gnss-ins-sim    ``$GNSS_INS_SIM_DIR``, or ``../gnss-ins-sim`` beside the checkout: a
                checkout of github.com/Aceinna/gnss-ins-sim (not on PyPI), run from source
Octave + PSINS  ``octave-cli`` on PATH and ``$PSINS_DIR`` (or ``../PSINS``): a checkout of
                github.com/WangShanpeng/PSINS with its ``base/`` folder
=============== ======================================================================
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import ROOT, TABLE2, write_yaml

pytestmark = pytest.mark.consumer

SEGMENTS = [{"duration": "20 s", "speed": "2 m/s"}, {"duration": "20 s", "rudder": "20 deg"},
            {"duration": "20 s", "stern": "-10 deg", "rudder": "-15 deg"}]
FLU = np.array([1.0, -1.0, -1.0])
UTC = "2026-12-15T08:30:00Z"


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 60 s turning, diving run at 100 Hz with a MEMS IMU and a UTC start."""
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    d = tmp_path_factory.mktemp("consumers")
    veh = write_yaml(d / "v.yaml", TABLE2)
    m = {"schema_version": 1, "name": "c", "vehicle": veh.name, "rate": "100 Hz", "seed": 4,
         "imu": str(ROOT / "vehicles" / "imu" / "mems.yaml"),
         "start": {"lat": "30.6 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "350 deg",
                   "speed": "1 m/s", "utc": UTC}, "segments": SEGMENTS}
    traj = generate(load_inputs(write_yaml(d / "m.yaml", m)))
    return d, write_trajectory(d / "run.h5", traj), traj


def _export(run, fmt, name, **kw):
    from uuvgen.io.export import export

    d, _, traj = run
    out = d / name
    if not out.exists():
        export(traj, fmt, out, **kw)
    return out


def _beside(name):
    return ROOT.parent / name


# --------------------------------------------------------------------------------------
# evo (TUM, EuRoC)
# --------------------------------------------------------------------------------------
def _evo_python():
    where = os.environ.get("UUVGEN_EVO")
    exe = Path(where) / "evo_traj" if where else shutil.which("evo_traj")
    if not exe or not Path(exe).is_file():
        pytest.skip("evo not installed (evo_traj not on PATH, UUVGEN_EVO unset): "
                    "python3 -m venv evo && evo/bin/pip install evo; UUVGEN_EVO=evo/bin")
    first = Path(exe).read_text(errors="replace").splitlines()[0]
    return first[2:].strip() if first.startswith("#!") else sys.executable


EVO_SCRIPT = r"""
import json, sys
import numpy as np
from evo.tools import file_interface
from evo.core import metrics, sync
tum = file_interface.read_tum_trajectory_file(sys.argv[1])
eu = file_interface.read_euroc_csv_trajectory(sys.argv[2])
ok_t, det_t = tum.check()
ok_e, det_e = eu.check()
ape = metrics.APE(metrics.PoseRelation.full_transformation)
a, b = sync.associate_trajectories(tum, eu, max_diff=1e-6)
ape.process_data((a, b))
print(json.dumps({"tum_ok": bool(ok_t), "euroc_ok": bool(ok_e), "n_tum": tum.num_poses,
                  "n_euroc": eu.num_poses, "length": tum.path_length,
                  "t0": float(tum.timestamps[0]), "t1": float(tum.timestamps[-1]),
                  "xyz_end": tum.positions_xyz[-1].tolist(), "ape_rmse": ape.get_statistic(
                      metrics.StatisticsType.rmse), "details": [str(det_t), str(det_e)]}))
"""


def test_evo_reads_tum_and_euroc(run):
    py = _evo_python()
    tum = _export(run, "tum", "run.tum")
    eu = _export(run, "euroc", "run_euroc")
    p = subprocess.run([py, "-c", EVO_SCRIPT, str(tum), str(eu / "mav0/state_groundtruth_estimate0/data.csv")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr[-2000:]
    r = json.loads(p.stdout.strip().splitlines()[-1])
    _, _, traj = run
    assert r["tum_ok"] and r["euroc_ok"], r["details"]
    assert r["n_tum"] == r["n_euroc"] == len(traj.nav.t)
    # UTC stamps from the mission's start.utc, 100 Hz
    import datetime as dt

    e = dt.datetime.fromisoformat(UTC).timestamp()
    assert r["t0"] == pytest.approx(e, abs=1e-6) and r["t1"] == pytest.approx(e + 60.0, abs=1e-6)
    # the path length evo measures is the distance run (local ENU metres)
    from uuvgen.plot.trajectory import local_north_east

    n, east = local_north_east(traj.nav.lat, traj.nav.lon)
    run_m = np.hypot(np.diff(n), np.diff(east)).sum()
    assert r["length"] == pytest.approx(run_m, rel=2e-3)
    assert r["ape_rmse"] < 1e-9                       # TUM and EuRoC hold the same poses


# --------------------------------------------------------------------------------------
# rosbags (ROS 2 bag)
# --------------------------------------------------------------------------------------
def test_rosbags_reads_the_bag(run):
    pytest.importorskip("rosbags", reason="rosbags not installed: pip install 'uuvgen[ros]'")
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    bag = _export(run, "rosbag", "run_bag")
    _, _, traj = run
    import datetime as dt

    e_ns = int(dt.datetime.fromisoformat(UTC).timestamp()) * 10**9
    ts = get_typestore(Stores.ROS2_JAZZY)
    gyro, stamps, odom = [], [], 0
    with Reader(bag) as reader:
        assert {c.topic for c in reader.connections} == {"/imu/data_raw", "/ground_truth/odom",
                                                         "/ground_truth/origin"}
        for conn, t_ns, raw in reader.messages():
            m = ts.deserialize_cdr(raw, conn.msgtype)
            stamp = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            assert stamp == t_ns and stamp >= e_ns         # header = bag time, UTC, never 0
            stamps.append(t_ns)
            if conn.topic == "/imu/data_raw":
                gyro.append([m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z])
            elif conn.topic == "/ground_truth/odom":
                odom += 1
    assert np.all(np.diff(stamps) >= 0) and stamps[0] == e_ns
    assert odom == len(traj.nav.t) and len(gyro) == len(traj.imu.t)
    np.testing.assert_array_equal(np.asarray(gyro), traj.imu.gyro * FLU)


# --------------------------------------------------------------------------------------
# pandas (CSV, uuvgen.open)
# --------------------------------------------------------------------------------------
def test_pandas_reads_the_csv(run):
    pd = pytest.importorskip("pandas", reason="pandas not installed: pip install 'uuvgen[pandas]'")
    import uuvgen

    out = _export(run, "csv", "run_csv")
    _, path, traj = run
    truth = pd.read_csv(out / "truth.csv")
    imu = pd.read_csv(out / "imu.csv")
    assert all(c.endswith(")") and " (" in c for c in [*truth.columns, *imu.columns])
    assert (truth.dtypes == "float64").all() and len(truth) == len(traj.nav.t)
    np.testing.assert_allclose(truth["heading (deg)"], np.degrees(traj.nav.att[:, 2]), rtol=1e-14)
    np.testing.assert_array_equal(truth["depth (m)"], traj.nav.depth)
    np.testing.assert_array_equal(imu["accel_z (m/s^2)"], traj.imu.accel[:, 2])
    np.testing.assert_allclose(truth["time (s)"], traj.nav.t, rtol=0, atol=1e-12)
    # uuvgen.open gives the same table from the artefact, in SI
    nav = uuvgen.open(path).to_pandas()
    np.testing.assert_allclose(np.radians(truth["roll (deg)"].to_numpy()), nav["roll (rad)"],
                               rtol=1e-13, atol=1e-16)


# --------------------------------------------------------------------------------------
# gnss-ins-sim (logged-data mode, from source)
# --------------------------------------------------------------------------------------
GIS_SCRIPT = r"""
import json, sys
import numpy as np
sys.path.insert(0, sys.argv[1])
from gnss_ins_sim.sim import ins_sim
from demo_algorithms import free_integration
d, fs = sys.argv[2], float(sys.argv[3])
ini = np.genfromtxt(d + "/ini.txt")
ini[0:2] = np.radians(ini[0:2]); ini[6:9] = np.radians(ini[6:9])
sim = ins_sim.Sim([fs, 0.0, 0.0], d, ref_frame=0, imu=None, mode=None, env=None,
                  algorithm=[free_integration.FreeIntegration(ini)])
sim.run(1)
pos = list(sim.dmgr.get_data_all("pos").data.values())[0]
ref = sim.dmgr.get_data_all("ref_pos").data
gyro = sim.dmgr.get_data_all("gyro").data
gyro = gyro[0] if isinstance(gyro, dict) else gyro
R = 6378137.0
dn = (pos[:, 0] - ref[:, 0]) * R
de = (pos[:, 1] - ref[:, 1]) * R * np.cos(ref[:, 0])
print(json.dumps({"rows": len(pos), "horizontal": float(np.hypot(dn, de).max()),
                  "vertical": float(np.abs(pos[:, 2] - ref[:, 2]).max()),
                  "gyro0": np.asarray(gyro)[0].tolist()}))
"""


def _gnss_ins_sim_dir():
    d = Path(os.environ.get("GNSS_INS_SIM_DIR") or _beside("gnss-ins-sim"))
    if not (d / "gnss_ins_sim" / "sim" / "ins_sim.py").is_file():
        pytest.skip(f"gnss-ins-sim not found ({d}): git clone https://github.com/Aceinna/"
                    "gnss-ins-sim and set GNSS_INS_SIM_DIR (it is not on PyPI)")
    return d


def test_gnss_ins_sim_loads_and_integrates(run, tmp_path):
    src = _gnss_ins_sim_dir()
    out = _export(run, "gnss-ins-sim", "run_gis")
    _, _, traj = run
    # its FreeIntegration on the error-free IMU (ref_gyro/ref_accel as the measured set)
    ideal = tmp_path / "ideal"
    shutil.copytree(out, ideal)
    for sensor in ("gyro", "accel"):
        text = (out / f"ref_{sensor}.csv").read_text()
        (ideal / f"{sensor}-0.csv").write_text(text.replace("ref_", "", 3))
    for d, tol in ((out, None), (ideal, (0.05, 0.005))):
        p = subprocess.run([sys.executable, "-c", GIS_SCRIPT, str(src), str(d), "100"],
                           capture_output=True, text=True, timeout=600, cwd=tmp_path)
        assert p.returncode == 0, p.stderr[-2000:]
        r = json.loads(p.stdout.strip().splitlines()[-1])
        assert r["rows"] == len(traj.imu.t)
        if tol is None:  # the measured set, read with its units: rad/s inside
            np.testing.assert_allclose(r["gyro0"], traj.imu.gyro[0], rtol=1e-12)
        else:            # 60 s of free inertial integration stay on the truth
            assert r["horizontal"] < tol[0] and r["vertical"] < tol[1], r


# --------------------------------------------------------------------------------------
# Octave + PSINS (.mat)
# --------------------------------------------------------------------------------------
PSINS_SCRIPT = r"""
addpath(genpath(fullfile('{psins}', 'base'))); addpath('{env}');
glvs; global glv
S = load('{mat}');
glv = glvf(6378137, 1/298.257223563, S.meta.earth_rate);
if strcmp(S.meta.gravity_model, 'constant'), glv.gfix = S.meta.gravity_constant; end
ins = insinit(S.avp0, S.ts);
n = size(S.imu_true, 1); res = zeros(floor(n/2), 10); j = 0;
for k = 1:2:n-1
  ins = insupdate(ins, S.imu_true(k:k+1, :)); j = j + 1; res(j, :) = [ins.avp; S.imu_true(k+1, end)]';
end
res = res(1:j, :); ref = S.avp(3:2:2*j+1, :);
dh = [(res(:,7)-ref(:,7))*glv.Re, (res(:,8)-ref(:,8))*glv.Re.*cos(ref(:,7))];
da = res(:,1:3)-ref(:,1:3); da(:,3) = mod(da(:,3)+pi, 2*pi)-pi;
printf('{{"rows": %d, "horizontal": %.6e, "height": %.6e, "att": %.6e}}\n', j, ...
       max(hypot(dh(:,1), dh(:,2))), max(abs(res(:,9)-ref(:,9))), max(abs(da(:))));
"""


def test_octave_psins_reintegrates_the_mat(run, tmp_path):
    octave = shutil.which("octave-cli")
    psins = Path(os.environ.get("PSINS_DIR") or _beside("PSINS"))
    if octave is None:
        pytest.skip("GNU Octave not installed: apt-get install octave")
    if not (psins / "base" / "glvs.m").is_file():
        pytest.skip(f"PSINS not found ({psins}): git clone https://github.com/WangShanpeng/PSINS "
                    "and set PSINS_DIR (its base/ folder is enough)")
    mat = _export(run, "psins", "run.mat")
    env = tmp_path / "env"
    env.mkdir()   # what PSINS's psinsinit writes once: psinsenvi.m (headless here)
    (env / "psinsenvi.m").write_text(
        "function [rpath, dpath, mytestflag] = psinsenvi()\n"
        f"  rpath = '{psins}'; dpath = '{tmp_path}'; mytestflag = 0;\n")
    script = tmp_path / "check.m"
    script.write_text(PSINS_SCRIPT.format(psins=psins, env=env, mat=mat))
    p = subprocess.run([octave, "--no-gui", "--quiet", str(script)], capture_output=True,
                       text=True, timeout=900, cwd=tmp_path)
    line = next((x for x in p.stdout.splitlines() if x.startswith("{")), None)
    assert line is not None, (p.stdout[-1000:], p.stderr[-2000:])
    r = json.loads(line)
    _, _, traj = run
    assert r["rows"] == len(traj.imu.t) // 2
    # PSINS's own two-sample strapdown update stays on the exported avp
    assert r["horizontal"] < 1e-4 and r["height"] < 1e-5 and r["att"] < 1e-9, r
    assert math.isfinite(r["att"])
