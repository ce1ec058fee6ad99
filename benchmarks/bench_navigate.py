"""Benchmark: ``uuvgen navigate`` on the Table 3 hour (issue 14's figures).

1. Speed: the hour at 100 Hz with DVL at 5 Hz, depth at 1 Hz and USBL every 10 s
   (``benchmarks/navigate/table3-aided.yaml``), the filter alone (wall and CPU, best of
   ``--repeat``); target < 10 s.
2. Accuracy: horizontal error as % of distance travelled, with the paper's IMU (Sec. 5.1) and
   DVL + depth (bar 0.3 %), the tactical IMU with DVL + depth + magnetometer (bar 2 %), and
   with USBL added (bounded by the USBL's own accuracy), each with NEES and NIS.
3. Consistency: NEES averaged over ``--seeds`` runs (different IMU/sensor noise seeds and
   initial errors drawn from the prior), paper IMU, DVL + depth + USBL: bar 9 +- 20 %.

    python benchmarks/bench_navigate.py [--repeat 3] [--seeds 20]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks" / "navigate"


def make(tmp: Path, name: str, imu: str, sensors: Path, seed: int = 0) -> Path:
    from uuvgen.generate import generate_to_file, load_inputs

    out = tmp / f"{name}-{seed}.h5"
    inputs = load_inputs(BENCH / "table3-aided.yaml", imu=str(ROOT / "vehicles" / "imu" / imu),
                         sensors=str(sensors), seed=seed)
    generate_to_file(inputs, out, force=True)
    return out


def main() -> int:
    from uuvgen.io.aiding import read_aiding
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.navigate import navigate_trajectory

    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    ok = True
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        # 1. speed
        run = make(tmp, "speed", "paper-5.1.yaml", BENCH / "dvl-depth-usbl.yaml")
        traj, aiding = read_trajectory(run), read_aiding(run)
        walls, cpus = [], []
        for _ in range(args.repeat):
            w, c = time.perf_counter(), time.process_time()
            r = navigate_trajectory(traj, aiding)
            walls.append(time.perf_counter() - w)
            cpus.append(time.process_time() - c)
        print(f"speed: Table 3 hour at 100 Hz, DVL 5 Hz + depth 1 Hz + USBL 0.1 Hz "
              f"({r.report['epochs']} epochs, {r.report['states']} states): "
              f"{min(walls):.2f} s wall, {min(cpus):.2f} s CPU (target < 10 s)")
        ok &= min(walls) < 10.0
        # 2. accuracy
        suite = BENCH / "remus100-no-lbl.yaml"
        runs = {imu: make(tmp, imu, f"{imu}.yaml", suite) for imu in ("paper-5.1", "tactical")}
        print("accuracy (horizontal error, % of distance travelled; NEES of 9 nav states):")
        for imu, use, bar in (("paper-5.1", "dvl,pressure", 0.3),
                              ("paper-5.1", "dvl,pressure,usbl", None),
                              ("tactical", "dvl,pressure,magnetometer", 2.0),
                              ("tactical", "dvl,pressure,magnetometer,usbl", None)):
            t, a = read_trajectory(runs[imu]), read_aiding(runs[imu])
            r = navigate_trajectory(t, a, use=use.split(","), initial_error="drawn", seed=1)
            dr, ne = r.report["drift"], r.report["nees"]
            nis = ", ".join(f"{k} {v['mean']:.2f}" for k, v in r.report["nis"].items())
            met = "met" if dr["horizontal_max_pct_distance"] < (bar or 0) else "NOT met"
            verdict = "" if bar is None else f" (bar {bar:.1f} %: {met})"
            if bar is not None:
                ok &= dr["horizontal_max_pct_distance"] < bar
            print(f"  {imu:9s} {use:32s} max {dr['horizontal_max_m']:7.2f} m = "
                  f"{dr['horizontal_max_pct_distance']:.4f} % of {dr['distance_m']:.0f} m, "
                  f"final {dr['horizontal_final_m']:.2f} m{verdict}; NEES {ne['mean']:.2f}; "
                  f"NIS {nis}")
        # 3. NEES over seeds
        if args.seeds < 1:
            return 0 if ok else 1
        means = []
        for s in range(args.seeds):
            p = make(tmp, "seed", "paper-5.1.yaml", BENCH / "dvl-depth-usbl.yaml", seed=s)
            r = navigate_trajectory(read_trajectory(p), read_aiding(p), initial_error="drawn",
                                    seed=s)
            means.append(r.report["nees"]["mean"])
            p.unlink()
        m = float(np.mean(means))
        inside = 0.8 * 9 <= m <= 1.2 * 9
        ok &= inside
        print(f"consistency: NEES averaged over {args.seeds} seeds = {m:.2f} (state dimension 9, "
              f"bar 7.2 .. 10.8: {'met' if inside else 'NOT met'}); per seed "
              f"{np.min(means):.2f} .. {np.max(means):.2f}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
