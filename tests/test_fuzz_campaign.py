"""The seeded fuzz campaign (tests/helpers/fuzz/campaign.py) as tests.

``make test`` runs a small campaign (seed 0, 160 base cases in chunks, about 30-45 s on two
cores); ``make test-slow`` a campaign of 2 000 base cases (seed 1). Each chunk fails with
the list of its failing runs and their reproducers: ``python benchmarks/fuzz_campaign.py
--seed S --only I --keep`` reruns case I of seed S and keeps its folder. The gated classes
are the issue's acceptance classes (tracebacks, exit codes outside the documented table,
multi-line errors, hangs, leftover files, damaged existing outputs, non-finite outputs) and
invalid ``--json``; warnings on success and over-long error lines are counted but not gated.
"""

from __future__ import annotations

import pytest
from helpers.fuzz import campaign as c
from helpers.fuzz import harness as h

GATED = (*h.ACCEPTANCE, "bad_json", "harness_error", "out_of_memory")
QUICK_SEED, QUICK_CASES, QUICK_CHUNK = 0, 160, 20
SLOW_SEED, SLOW_CASES, SLOW_CHUNK = 1, 2000, 50


def _run_chunk(assets, tmp_path, seed, start, size):
    res = c.run_campaign(seed, size, assets, tmp_path, start=start)
    counts = res.counts()
    bad = res.failing(GATED)
    summary = c.format_counts(f"seed {seed} [{start}, {start + size})", counts)
    assert counts["cases"] >= size  # every base case ran (follow-ups add more)
    assert not bad, summary + "\n" + "\n".join(v.line() for v in bad)


@pytest.mark.parametrize("start", range(0, QUICK_CASES, QUICK_CHUNK))
def test_quick_campaign(fuzz_assets, tmp_path, start):
    _run_chunk(fuzz_assets, tmp_path, QUICK_SEED, start, QUICK_CHUNK)


@pytest.mark.slow
@pytest.mark.parametrize("start", range(0, SLOW_CASES, SLOW_CHUNK))
def test_large_campaign(fuzz_assets, tmp_path, start):
    _run_chunk(fuzz_assets, tmp_path, SLOW_SEED, start, SLOW_CHUNK)


def test_campaign_cases_are_a_function_of_seed_and_index(fuzz_assets, tmp_path):
    """Rebuilding a case gives the same files and the same command (reproducers hold)."""
    seen = []
    for rep in range(2):
        for i in (3, 17, 42):
            d = tmp_path / f"r{rep}-{i}"
            d.mkdir()
            planned = c.plan_case(5, i, fuzz_assets, d)
            seen.append((i, planned.case.argv, planned.case.desc, h.snapshot(d)))
    assert seen[:3] == seen[3:]
    assert len({s[2] for s in seen[:3]}) == 3  # and different indices differ


def test_the_judge_sees_each_failure_class(tmp_path):
    """The harness's own check: hand-made outcomes land in the class they belong to."""
    d = tmp_path
    (d / "in.yaml").write_text("x")
    before = h.snapshot(d)
    case = h.Case("t", "t", "t", ["generate", "in.yaml", "--json"], outputs=["out.h5"])

    def verdict(rc=2, err="uuvgen: error: x\n", out="", hung=False, sig=None, touch=None):
        if touch:
            touch()
        o = h.Outcome(case.argv, rc, sig, hung, 0.0, out, err)
        v = h.judge(case, o, d, before)
        for p in d.iterdir():
            if p.name != "in.yaml":
                p.unlink()
        (d / "in.yaml").write_text("x")
        return set(v.failures)

    assert verdict() == set()
    assert verdict(rc=1, err="Traceback (most recent call last):\n  File x\nValueError: y\n") == {
        "traceback", "undocumented_exit"}
    assert verdict(rc=2, err="uuvgen: error: a\nb\n") == {"multi_line_error"}
    assert verdict(rc=None, sig=11) == {"undocumented_exit"}
    assert verdict(hung=True, rc=None) == {"hang"}
    assert verdict(touch=lambda: (d / ".out.h5.abc.part").write_text("p")) == {"leftover"}
    assert verdict(touch=lambda: (d / "in.yaml").write_text("changed")) == {"damaged"}
    assert verdict(rc=0, err="", out='{"a": NaN}') == {"bad_json"}
    assert verdict(rc=0, err="x.py:1: RuntimeWarning: overflow\n", out="{}") == {"noisy_success"}
    assert verdict(rc=2, err="uuvgen: error: " + "x" * 2000 + "\n") == {"long_error_line"}


def test_the_judge_finds_nan_in_a_published_artefact(fuzz_assets, tmp_path):
    import shutil

    import h5py
    import numpy as np

    shutil.copy2(fuzz_assets.root / "run.h5", tmp_path / "ok.h5")
    assert h.nonfinite_datasets(tmp_path / "ok.h5") == []
    with h5py.File(tmp_path / "ok.h5", "r+") as f:
        lat = f["nav/lat"][()]
        lat[3] = np.nan
        f["nav/lat"][...] = lat
    assert h.nonfinite_datasets(tmp_path / "ok.h5") == ["/nav/lat"]
