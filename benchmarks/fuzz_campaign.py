"""Run the seeded fuzz campaign of the CLI and print counts per class.

    .venv/bin/python benchmarks/fuzz_campaign.py --cases 2000 --seed 0 [--jobs 2]
    .venv/bin/python benchmarks/fuzz_campaign.py --seed 0 --only 137 --keep   # one case again

Each case is a mutated mission/vehicle/IMU YAML given to `generate`, a mutated trial CSV given
to `import` (and the later commands on what it imported), or a mutated artefact given to one
of 12 command forms (tests/helpers/fuzz/campaign.py). Each runs in a forked child of a process
that imported the CLI once (tests/helpers/fuzz/harness.py), with a wall-clock limit and
RLIMIT_AS. Printed per class of case: cases, exit 0, clean exit (2/3), and the failure
classes: tracebacks, exit codes outside the documented table, multi-line errors, hangs,
leftover files, damaged existing outputs, non-finite outputs (the acceptance classes), then
invalid --json, warnings on success and over-long error lines (reported, not gated). Every
failing case is listed with its reproducer. Exit status 1 when an acceptance class is not 0.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from helpers import find_data  # noqa: E402
from helpers.fuzz import campaign as c  # noqa: E402
from helpers.fuzz import harness as h  # noqa: E402

_ASSETS: c.Assets | None = None
_WORK: Path | None = None


def _init(assets: c.Assets, work: Path) -> None:
    global _ASSETS, _WORK
    _ASSETS, _WORK = assets, work
    h.preload()


def _chunk(args: tuple[int, list[int], bool]) -> list[h.Verdict]:
    seed, indices, keep = args
    assert _ASSETS is not None and _WORK is not None
    return list(c.iter_cases(seed, indices, _ASSETS, _WORK, keep=keep))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=2000, help="number of base cases (follow-ups add more)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--start", type=int, default=0, help="first case index")
    ap.add_argument("--only", type=int, nargs="*", help="run just these case indices")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--work", type=Path, help="scratch folder (default: a temporary one)")
    ap.add_argument("--keep", action="store_true", help="keep each case's folder")
    ap.add_argument("--jsonl", type=Path, help="also write one JSON line per run here")
    ap.add_argument("--timeout", type=float, default=20.0, help="wall-clock limit of one run, s")
    ap.add_argument("--by-kind", action="store_true", help="counts for every kind of case, not just yaml/csv/h5")
    ns = ap.parse_args(argv)

    h.preload()
    h.DEFAULT_TIMEOUT = ns.timeout
    work = ns.work or Path(tempfile.mkdtemp(prefix="uuvgen-fuzz-"))
    work.mkdir(parents=True, exist_ok=True)
    data = find_data()
    assets = c.make_assets(work / "assets", data if (data / "remus100_trialG_1hz.csv").is_file() else None)
    if not assets.has_trial:
        print(f"note: no shared trial logs ({data}); csv and h5 cases skipped", file=sys.stderr)
    indices = ns.only if ns.only else list(range(ns.start, ns.start + ns.cases))
    t0 = time.monotonic()
    jobs = max(1, min(ns.jobs, len(indices)))
    if jobs == 1:
        _init(assets, work)
        verdicts = _chunk((ns.seed, indices, ns.keep))
    else:
        import multiprocessing as mp

        size = max(1, min(25, len(indices) // (4 * jobs) or 1))
        chunks = [(ns.seed, indices[i:i + size], ns.keep) for i in range(0, len(indices), size)]
        with ProcessPoolExecutor(jobs, mp_context=mp.get_context("fork"), initializer=_init,
                                 initargs=(assets, work)) as pool:
            verdicts = [v for part in pool.map(_chunk, chunks) for v in part]
    elapsed = time.monotonic() - t0
    res = c.Result(verdicts)

    print(f"uuvgen fuzz campaign: seed {ns.seed}, {len(indices)} base cases, {len(verdicts)} runs, "
          f"{elapsed:.0f} s with {jobs} job(s); work folder {work}")
    groups = sorted({v.case.kind if ns.by_kind else v.case.kind.split("/")[0] for v in verdicts})
    for g in groups:
        print(c.format_counts(g, res.counts(g)))
    total = res.counts()
    print(c.format_counts("all", total))
    bad = res.failing(h.CLASSES)
    if bad:
        print("\nfailing runs (reproduce one with --seed S --only I --keep; its folder holds the files):")
        for v in bad:
            print("  " + v.line())
    if ns.jsonl:
        with ns.jsonl.open("w") as fh:
            for v in verdicts:
                fh.write(json.dumps({"id": v.case.id, "kind": v.case.kind, "desc": v.case.desc,
                                     "argv": v.case.argv, "status": v.outcome.status, "rc": v.outcome.rc,
                                     "elapsed": round(v.outcome.elapsed, 3), "failures": v.failures,
                                     "notes": v.notes, "stderr": v.outcome.stderr[-2000:]}) + "\n")
    ok = h.accepted(total)
    print("\nacceptance (0 tracebacks, undocumented exits, multi-line errors, hangs, leftovers, "
          f"damaged outputs, non-finite outputs): {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
