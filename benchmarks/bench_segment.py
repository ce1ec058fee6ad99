"""Benchmark `uuvgen segment`: a 10 000-s synthetic trial at 1 Hz and at 10 Hz.

Targets (issue): under 2 s at 1 Hz, under 10 s at 10 Hz. Prints the seconds of
``TrialSegmenter().fit`` on a warm process (imports done) and of the first call in the
process (scikit-learn import included), plus the parts.

    .venv/bin/python benchmarks/bench_segment.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from helpers.segment_synth import PAPER, TABLE3, make_trial  # noqa: E402


def mission_10000s():
    """Table 3 repeated (3 x 3600 s) and cut at 10 000 s."""
    rows, total = [], 0.0
    while total < 10000.0:
        for row in TABLE3:
            d = min(row[0], 10000.0 - total)
            if d <= 0:
                break
            rows.append((d,) + tuple(row[1:]))
            total += d
    return rows


def main() -> None:
    t_start = time.perf_counter()
    from uuvgen.segment import TrialSegmenter, infer_plan

    results = {}
    for rate in (1.0, 10.0):
        trial = make_trial(mission_10000s(), rate_hz=rate, dynamics=PAPER, seed=0).trajectory
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            seg = TrialSegmenter().fit(trial)
            infer_plan(seg.segments_, trial)
            runs.append(time.perf_counter() - t0)
        # parts, warm
        sp = seg.speed_model_
        t0 = time.perf_counter()
        sp.fit(seg.grid_t_, seg.signals_["speed"])
        t_gpr = time.perf_counter() - t0
        t0 = time.perf_counter()
        seg.horizontal_model_.fit(seg.grid_t_, seg.signals_["heading_rate"])
        seg.vertical_model_.fit(seg.grid_t_, seg.signals_["pitch"])
        t_optics = time.perf_counter() - t0
        results[rate] = runs
        n = len(trial.nav.t)
        print(f"{rate:>4g} Hz  {n:>6d} samples  first {runs[0]:.2f} s  warm {min(runs[1:]):.2f} s"
              f"  (GPR {t_gpr:.2f} s, OPTICS planes {t_optics:.2f} s;"
              f" {len(seg.speed_)} speed / {len(seg.horizontal_)} horizontal /"
              f" {len(seg.vertical_)} vertical segments)")
    ok = min(results[1.0][1:]) < 2.0 and min(results[10.0][1:]) < 10.0
    print(f"targets (1 Hz < 2 s, 10 Hz < 10 s): {'met' if ok else 'MISSED'};"
          f" whole script {time.perf_counter() - t_start:.1f} s")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
