"""Benchmark: the Table 3 hour at 100 Hz with the full REMUS-100-like aiding suite against
the IMU-only run, whole process (``uuvgen generate`` in a subprocess, best of ``--repeat``).
The issue's target (issue 13): at most 1.3 x the IMU-only time.

    python benchmarks/bench_sensors.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]


def run(mission: Path, out: Path, *extra: str) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(mission), "-o", str(out), "-q",
                    "--force", *extra], check=True)
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        m = yaml.safe_load((ROOT / "missions" / "table3.yaml").read_text())
        m["vehicle"] = str(ROOT / "vehicles" / "table2.yaml")
        m["imu"] = str(ROOT / "vehicles" / "imu" / "paper-5.1.yaml")
        m["sensors"] = str(ROOT / "vehicles" / "sensors" / "remus100.yaml")
        m["seabed"] = {"depth": "400 m"}
        m["date"] = "2026-06-15"
        m["acoustics"] = {"usbl": {"lat": "30.63 deg", "lon": "120.21 deg"},
                          "lbl": [{"lat": "30.63 deg", "lon": "120.21 deg", "depth": "390 m"}]}
        mission = Path(tmp) / "table3-sensors.yaml"
        mission.write_text(yaml.safe_dump(m, sort_keys=False))
        out = Path(tmp) / "run.h5"
        base = min(run(mission, out, "--sensors", "none") for _ in range(args.repeat))
        full = min(run(mission, out) for _ in range(args.repeat))
    ratio = full / base
    print(f"Table 3 hour, 100 Hz: IMU only {base:.2f} s, with the full suite {full:.2f} s: "
          f"{ratio:.2f} x (target <= 1.3 x)")
    return 0 if ratio <= 1.3 else 1


if __name__ == "__main__":
    sys.exit(main())
