"""Issue 11's walkthrough on an aggressive trial in a current (slow: `make test-slow`).

Trial A re-flown exactly in a uniform 0.5 m/s current setting towards 250 deg
(``helpers.current_trial``: the motion through the water is unchanged, the track, vel_n and
the over-ground body velocity gain the current). Identify on 0..2000 s, judge the rest:
every Table 4 parameter at least 95 % (issue 11's bar for A), lat/lon RMSE at most 50 m (its
bar for K), and the plan's current within 1 cm/s of the true one (the logged columns are the
check: never read).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import yaml
from helpers import DATA
from helpers.current_trial import trial_in_current

from uuvgen.config.units import parse_quantity


def _uuvgen(*args, cwd):
    return subprocess.run([sys.executable, "-m", "uuvgen", *args], cwd=cwd, check=True,
                          capture_output=True, text=True).stdout


@pytest.mark.slow
def test_aggressive_trial_in_a_current_meets_the_bars(tmp_path):
    src = DATA / "remus100_trialA_10hz.csv"
    if not src.exists():
        pytest.skip(f"{src}: the shared trial logs are not here (set UUVGEN_DATA)")
    cn, ce = trial_in_current(src, tmp_path / "ad.csv", 0.5, 250.0)
    _uuvgen("import", "ad.csv", "--stern-sign", "-1", "-o", "trial.h5", "-q", cwd=tmp_path)
    _uuvgen("identify", "trial.h5", "--to", "2000", "-o", "vehicle.yaml", "-q", cwd=tmp_path)
    _uuvgen("segment", "trial.h5", "--from", "2000", "-o", "seg.h5", "--plan", "plan.yaml",
            "--vehicle", "vehicle.yaml", "-q", cwd=tmp_path)
    plan = yaml.safe_load((tmp_path / "plan.yaml").read_text())
    assert abs(parse_quantity(plan["current"]["north"], "m/s") - cn) < 0.01
    assert abs(parse_quantity(plan["current"]["east"], "m/s") - ce) < 0.01
    _uuvgen("generate", "plan.yaml", "--vehicle", "vehicle.yaml", "--rate", "10", "-o",
            "laav.h5", "-q", cwd=tmp_path)
    out = json.loads(_uuvgen("evaluate", "laav.h5", "--reference", "trial.h5", "--from", "2000",
                             "--json", cwd=tmp_path))
    metrics = out["candidates"][0]["metrics"]
    assert len(metrics) == 6
    for name, m in metrics.items():
        assert m["hit_rate"] >= 0.95, (name, m)
    assert metrics["horizontal"]["rmse"] <= 50.0
