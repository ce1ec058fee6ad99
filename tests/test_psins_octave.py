"""Against the real PSINS toolbox under GNU Octave (skipped, saying why, without them).

PSINS is found at ``$PSINS_ROOT``, else at ``.psins`` in the repository (``make psins`` puts it
there): a folder with PSINS's ``base/`` and a ``psinsenvi.m``. Each test runs what a PSINS user
runs: the script ``uuvgen generate --psins-script`` writes, and the export recipe of
docs/guide/export.md, exactly as the docs print it.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import MISSIONS, ROOT

from uuvgen.generate import generate, load_inputs
from uuvgen.model.psins_script import avp_differences

GOLDEN = ROOT / "tests" / "data" / "psins"


@pytest.fixture(scope="module")
def psins_root() -> Path:
    if shutil.which("octave-cli") is None:
        pytest.skip("GNU Octave (octave-cli) is not installed: apt-get install octave")
    root = Path(os.environ.get("PSINS_ROOT") or ROOT / ".psins")
    if not (root / "base" / "base1" / "trjsimu.m").is_file() or not (root / "psinsenvi.m").is_file():
        pytest.skip(f"the PSINS toolbox is not at {root} (make psins, or set PSINS_ROOT)")
    return root


def _octave(root: Path, code: str, cwd: Path, timeout: float = 900.0) -> str:
    path = f"addpath('{root}'); addpath(genpath('{root / 'base'}'));"
    r = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", path + code], cwd=cwd,
                       capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def _uuvgen(*args):
    r = subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return r


def _run_script(root, tmp_path, mission, rate, transition, name="plan"):
    """generate --psins-script, run the script in PSINS; (PSINS's .mat, our trajectory)."""
    from scipy.io import loadmat

    script = tmp_path / f"{name}.m"
    _uuvgen("generate", mission, "--model", "psins", "--rate", rate, "--transition", transition,
            "--imu", "none", "-o", tmp_path / f"{name}.h5", "--psins-script", script, "-q")
    _octave(root, f"run('{script}');", tmp_path)
    mat = loadmat(tmp_path / f"{name}_psins.mat")
    inputs = load_inputs(mission, rate_hz=float(rate.rstrip("Hz")), imu="none")
    return mat, generate(inputs, "psins", float(transition.rstrip(" s")))


def test_table3_toolbox_run_agrees_at_every_sample(psins_root, tmp_path):
    """Issue 12's bar: the real trjsegment + trjsimu run of the emitted script and --model psins
    agree on Table 3 (10 Hz, 5-s transitions) to 10 m, 1e-4 rad and 5 mm/s at every sample."""
    mat, traj = _run_script(psins_root, tmp_path, MISSIONS / "table3.yaml", "10Hz", "5 s")
    avp = mat["avp"]
    assert len(avp) == len(traj.nav.t) - 1 == 36000
    d = avp_differences(avp, traj.nav, float(mat["t0"].squeeze()))
    assert len(d["t"]) == len(avp)
    assert d["attitude"].max() < 1e-4 and d["velocity"].max() < 5e-3
    assert d["horizontal"].max() < 10.0 and d["height"].max() < 1e-3
    # PSINS's speed |vn| wanders around the plan's by millimetres per second (forward-Euler
    # turns at a fixed centripetal acceleration), never more
    speed = np.linalg.norm(avp[:, 3:6], axis=1)
    assert np.abs(speed - traj.nav.vel_b[1:, 0]).max() < 3e-3


def test_residual_is_trjsimus_step(psins_root, tmp_path):
    """The velocity residual is trjsimu's first-order stepping: halving the step halves it,
    while the attitude agrees to rounding at both rates (the same Euler angles, row by row)."""
    res = {}
    for rate in ("10Hz", "20Hz"):
        mat, traj = _run_script(psins_root, tmp_path, GOLDEN / "combo.yaml", rate, "4 s", f"c{rate[:2]}")
        d = avp_differences(mat["avp"], traj.nav, float(mat["t0"].squeeze()))
        assert d["attitude"].max() < 1e-9
        res[rate] = d["velocity"].max()
    assert 1.7 < res["10Hz"] / res["20Hz"] < 2.3, res


def _export_recipe() -> str:
    text = (ROOT / "docs" / "guide" / "export.md").read_text()
    section = text.split("\n## psins", 1)[1].split("\n## ", 1)[0]
    return re.search(r"```matlab\n(.*?)```", section, re.S).group(1)


def test_export_recipe_reproduces_the_truth(psins_root, tmp_path):
    """docs/guide/export.md's recipe, verbatim, on a Table 3 export (50 Hz, 250-450 s: speed-up
    and the start of the first turn): PSINS's insupdate on the measured-free increments lands on
    the exported truth. Without glv.gfix (the recipe before issue 12 set only glv.wie) PSINS's
    normal gravity replaces the constant 9.8 and the height runs away."""
    _uuvgen("generate", MISSIONS / "table3.yaml", "--rate", "50Hz", "-o", tmp_path / "t.h5", "-q")
    _uuvgen("export", tmp_path / "t.h5", "-f", "psins", "-o", tmp_path / "run.mat",
            "--from", "250", "--to", "450", "-q")
    recipe = _export_recipe()
    assert "glv.gfix = meta.gravity_constant" in recipe and recipe.lstrip().startswith("glvs")
    true = recipe.replace("imu(k:k+1,:)", "imu_true(k:k+1,:)")   # the error-free increments
    report = "e = ins.avp - avp(end, 1:9)'; printf('%.17g\\n', e);"
    err = np.array(_octave(psins_root, true + report, tmp_path).split(), float)
    old = true.replace("glv.gfix = meta.gravity_constant;", "glv.wie = meta.earth_rate;")
    err_old = np.array(_octave(psins_root, old + report, tmp_path).split(), float)
    r = 6378137.0
    assert np.abs(err[0:3]).max() < 1e-9                     # attitude, rad
    assert np.abs(err[3:6]).max() < 1e-6                     # velocity, m/s
    assert np.abs(err[6:8]).max() * r < 1e-4 and abs(err[8]) < 1e-4   # position, m
    assert abs(err_old[8]) > 100.0                           # 200 s of 9.8 vs ~9.79 m/s^2
