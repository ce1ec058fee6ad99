"""Benchmark `uuvgen identify`: a 2000-s window at 1 Hz, all channels, DIGA defaults
(Table 1: population 50, 200 generations) plus the least-squares polish.

Target (issue): under 10 s on this machine. Windows timed:

* REMUS 100 trial G, 0..2000 s (../shared/data; skipped when absent): logged rudder and
  stern plane, speed settings from segmentation, every onset refined;
* a `generate` trajectory of the known test vehicle (tests/helpers/identify_synth.py), the first
  2000 s, with and without its commands.

Each is timed from the trajectory in memory to the fitted identifier (segmentation
included), first call and warm; the parts (segmentation, each channel) are printed too.

    .venv/bin/python benchmarks/bench_identify.py
"""

from __future__ import annotations

import copy
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

TARGET_S = 10.0


def _windows():
    from helpers import DATA
    from helpers.identify_synth import generated, noisy

    out = []
    csv = DATA / "remus100_trialG_1hz.csv"
    if csv.is_file():
        from uuvgen.io.trial_csv import read_trial_csv

        out.append(("REMUS trial G 0..2000 s, commands", read_trial_csv(csv, stern_sign=-1)[0]))
    with tempfile.TemporaryDirectory() as d:
        synth = noisy(generated(Path(d)))
    out.append(("generated, 0..2000 s, commands", synth))
    blind = copy.deepcopy(synth)
    blind.commands = None
    out.append(("generated, 0..2000 s, no commands", blind))
    return out


def main() -> int:
    t_imp = time.perf_counter()
    from uuvgen.identify import LaavIdentifier
    from uuvgen.segment import TrialSegmenter

    imports = time.perf_counter() - t_imp
    print(f"imports {imports:.2f} s")
    worst = 0.0
    for name, traj in _windows():
        runs = []
        for _ in range(2):
            t0 = time.perf_counter()
            ident = LaavIdentifier(t_to=2000.0).fit(traj)
            runs.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        TrialSegmenter(t_to=2000.0).fit(traj)
        t_seg = time.perf_counter() - t0
        samples = {ch: p.n_samples for ch, p in ident.problems_.items()}
        print(f"{name:38s} first {runs[0]:5.2f} s  warm {runs[1]:5.2f} s  "
              f"(segmentation {t_seg:.2f} s; {samples['speed']} samples per channel)")
        worst = max(worst, runs[1])
    ok = worst < TARGET_S
    print(f"worst warm run {worst:.2f} s: {'within' if ok else 'OVER'} the {TARGET_S:g} s target")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
