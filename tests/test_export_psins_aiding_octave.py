"""The aiding arrays of the PSINS export in the real toolbox under GNU Octave (skipped, saying
why, without Octave or PSINS: ``apt-get install octave``, ``make psins``).

A SINS/GPS/DVL loop built from PSINS's own functions: ``insinit`` + ``insupdate`` on
``imu_true`` from ``avp0``, the GPS synchronised and read exactly as
``demos/test_SINS_GPS_186.m`` does (``imugpssyn(imu(:,7), gps(:,end))``,
``[kgps, dt] = imugpssyn(k, k1, 'F')``, ``zk = ins.pos - ins.Mpvvn*dt - posGPS``), the DVL
measurement as PSINS forms a body velocity (``ins.Cnb'*ins.vn``, ``vn2vb``). On the error-free
arrays of a mounting-free suite the innovations are the INS's own error (sub-millimetre); on the
measured arrays they are the sensors' noise (metres for GNSS, millimetres per second for the DVL).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import MISSIONS, ROOT
from helpers.sensor_suites import mounting_free_suite

pytest.importorskip("gsw", reason="the sensors extra (gsw) is not installed: pip install 'uuvgen[sensors]'")
pytest.importorskip("pygeomag", reason="the sensors extra (pygeomag) is not installed")


@pytest.fixture(scope="module")
def psins_root() -> Path:
    if shutil.which("octave-cli") is None:
        pytest.skip("GNU Octave (octave-cli) is not installed: apt-get install octave")
    root = Path(os.environ.get("PSINS_ROOT") or ROOT / ".psins")
    if not (root / "base" / "imu" / "imugpssyn.m").is_file() or not (root / "psinsenvi.m").is_file():
        pytest.skip(f"the PSINS toolbox is not at {root} (make psins, or set PSINS_ROOT)")
    return root


LOOP = r"""
glvs;
load run.mat
glv = glvf(6378137, 1/298.257223563, meta.earth_rate);
if strcmp(meta.gravity_model, 'constant'), glv.gfix = meta.gravity_constant; end
function e = sins_aided(imu, gps, dvl, avp0, ts, avp)
    % test_SINS_GPS_186.m's loop without the Kalman filter: the innovations it forms, and the
    % same innovations formed with avp's position / vn2vb(avp)'s velocity at the fix's time
    ins = insinit(avp0, ts);
    imugpssyn(imu(:,7), gps(:,end));
    vb = vn2vb(avp(:, [1:6, 10]));
    kd = 1; nd = size(dvl, 1); eg = []; ed = []; egr = []; edr = [];
    for k = 1:2:size(imu,1)-1
        k1 = k+1; t0 = imu(max(k-1,1),7); t1 = imu(k1,7);
        ins = insupdate(ins, imu(k:k1,1:6));
        [kgps, dt] = imugpssyn(k, k1, 'F');
        if kgps>0
            posGPS = gps(kgps,1:3)';
            zk = ins.pos - ins.Mpvvn*dt - posGPS;
            i = interp1(avp(:,10), 1:size(avp,1), gps(kgps,end), 'nearest');
            zr = ins.pos - ins.Mpvvn*dt - avp(i,7:9)';
            eg(end+1,:) = [zk(1)*ins.eth.RMh, zk(2)*ins.eth.clRNh, zk(3)];   % N, E, U in m
            egr(end+1,:) = [zr(1)*ins.eth.RMh, zr(2)*ins.eth.clRNh, zr(3)];
        end
        while kd<=nd && dvl(kd,end)<=t1
            if dvl(kd,end)>t0
                dt = t1 - dvl(kd,end);
                ed(end+1,:) = (ins.Cnb'*(ins.vn - ins.an*dt) - dvl(kd,1:3)')';
                i = interp1(vb(:,4), 1:size(vb,1), dvl(kd,end), 'nearest');
                edr(end+1,:) = (ins.Cnb'*(ins.vn - ins.an*dt) - vb(i,1:3)')';
            end
            kd = kd+1;
        end
    end
    e = {eg, ed, egr, edr};
end
et = sins_aided(imu_true, gps_true, dvl_true, avp0, ts, avp);
em = sins_aided(imu_true, gps, dvl, avp0, ts, avp);
vb = vn2vb(avp(:, [1:6, 10]));
iv = interp1(vb(:,4), 1:size(vb,1), dvl_true(:,4), 'nearest');
iu = interp1(avp(:,10), 1:size(avp,1), usbl_true(:,4), 'nearest');
ib = interp1(avp(:,10), 1:size(avp,1), baro_true(:,2), 'nearest');
printf('%d %d\n', size(et{1},1), size(et{2},1));
printf('%.17g\n', max(abs(et{1}(:) - et{3}(:))), max(abs(et{2}(:) - et{4}(:))), ...
       max(abs(et{1}(:))), max(abs(et{2}(:))), ...
       sqrt(mean(sum(em{1}(:,1:2).^2, 2))), max(abs(em{2}(:))), ...
       max(max(abs(dvl_true(:,1:3) - vb(iv,1:3)))), max(abs(dvl_true(:,4) - vb(iv,4))), ...
       max(max(abs(usbl_true(:,1:2) - avp(iu,7:8)))), max(abs(usbl_true(:,3) - avp(iu,9))), ...
       max(abs(baro_true(:,1) - avp(ib,9))));
"""


def test_sins_gps_dvl_loop_on_the_export(psins_root, tmp_path):
    """The survey (20 Hz, 100-1150 s: both surface runs' GNSS and the legs' bottom lock),
    mounting-free suite, in PSINS: the GPS innovation of the demo's lines and the DVL's are the
    INS's error on the _true arrays, the sensors' noise on the measured ones."""
    suite = mounting_free_suite(tmp_path / "free.sensors.yaml")
    for args in (("generate", MISSIONS / "survey.yaml", "--rate", "20Hz", "--sensors", suite,
                  "-o", tmp_path / "s.h5"),
                 ("export", tmp_path / "s.h5", "-f", "psins", "-o", tmp_path / "run.mat",
                  "--from", "100", "--to", "1150")):
        r = subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args), "-q"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
    path = f"addpath('{psins_root}'); addpath(genpath('{psins_root / 'base'}'));"
    script = tmp_path / "loop.m"
    script.write_text("1;\n" + LOOP)
    r = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", path + "source('loop.m');"],
                       cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout.split()
    n_gps, n_dvl = int(out[0]), int(out[1])
    (d_gps, d_dvl, e_gps, e_dvl, rms_gps, e_dvl_meas, e_vb, e_vbt, e_usbl_ll, e_usbl_h, e_baro) = map(float, out[2:])
    assert n_gps > 20 and n_dvl > 1000                 # both surface runs' fixes, the legs' lock
    # the error-free innovations are exactly those formed from avp: the INS's own error
    assert d_gps < 1e-6 and d_dvl < 1e-9               # m, m/s
    # which stays small: insupdate's truncation over 1050 s of manoeuvres at 20 Hz, mostly
    # the unstable vertical channel (9 mm), 2e-5 m/s
    assert e_gps < 0.02 and e_dvl < 1e-4
    assert 0.5 < rms_gps < 4.0                         # 1.5 m per horizontal axis -> ~2.1 m
    assert 1e-4 < e_dvl_meas < 0.05                    # beam noise, bias and scale factor
    assert e_vb < 1e-9 and e_vbt < 1e-9                # dvl_true = vn2vb(avp) at its time
    assert e_usbl_ll < 1e-12 and e_usbl_h < 1e-6 and e_baro < 1e-6
