"""``uuvgen check`` over the Table 3 hour at 100 Hz in a current that varies with depth and
in time (issue 11's bars: < 1 cm horizontal, < 1 mm depth, < 2e-5 rad), beside still water
and a uniform steady current; with the generate time of each (in-process, error-free IMU).

Run: ``.venv/bin/python benchmarks/bench_current.py [rate_hz]``. Prints the figures; asserts
nothing (the test suite asserts the same property on shorter runs).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]

CURRENTS = {
    "still water": None,
    "uniform 0.25 m/s": {"speed": "0.25 m/s", "towards": "120 deg"},
    "profile": {"profile": None},
    "profile + trend + Gauss-Markov": {
        # rows inside Table 3's depth range (10-13.8 m): a shear of up to 0.28 /s
        "profile": [{"depth": "0 m", "speed": "0.5 m/s", "towards": "120 deg"},
                    {"depth": "11 m", "north": "0.1 m/s", "east": "0.3 m/s"},
                    {"depth": "13 m", "north": "-0.15 m/s", "east": "0.05 m/s"},
                    {"depth": "30 m", "north": "0 m/s", "east": "0 m/s"}],
        "trend": {"north": "0.1 m/s/h", "east": "-0.05 m/s/h"},
        "variation": {"sigma": "0.1 m/s", "correlation_time": "600 s", "seed": 1},
    },
}


def main(rate_hz: float = 100.0) -> None:
    from uuvgen.check import check
    from uuvgen.generate import generate, load_inputs

    doc = yaml.safe_load((ROOT / "missions" / "table3.yaml").read_text())
    doc["vehicle"] = str((ROOT / "missions" / doc["vehicle"]).resolve())
    doc.pop("imu")
    print(f"Table 3, {sum(1 for _ in doc['segments'])} segments, 3600 s at {rate_hz:g} Hz, "
          "error-free IMU; uuvgen check (INS from the true start, true increments)")
    print(f"{'current':34s} {'generate s':>10s} {'horiz m':>10s} {'depth m':>10s} "
          f"{'att rad':>10s} {'vel m/s':>10s} {'nodes':>5s} {'depth range m':>14s} {'|c| range m/s':>14s}")
    with tempfile.TemporaryDirectory() as tmp:
        for label, cur in CURRENTS.items():
            d = dict(doc)
            if cur is not None and cur.get("profile", 1) is None:
                cur = {"profile": CURRENTS["profile + trend + Gauss-Markov"]["profile"]}
            if cur is not None:
                d["current"] = cur
            path = Path(tmp) / "m.yaml"
            path.write_text(yaml.safe_dump(d))
            t0 = time.perf_counter()
            traj = generate(load_inputs(path, imu="none", rate_hz=rate_hz))
            wall = time.perf_counter() - t0
            r = check(traj)
            att = max(r[k]["max"] for k in ("roll_rad", "pitch_rad", "heading_rad"))
            depth = traj.nav.depth
            c = traj.nav.current_n
            cs = None if c is None else np.hypot(c[:, 0], c[:, 1])
            speed = "-" if cs is None else f"{cs.min():.3f}-{cs.max():.3f}"
            print(f"{label:34s} {wall:10.2f} {r['horizontal_m']['max']:10.2e} {r['depth_m']['max']:10.2e} "
                  f"{att:10.2e} {r['velocity_mps']['max']:10.2e} {traj.attrs['quadrature_nodes']:5d} "
                  f"{depth.min():6.1f}-{depth.max():6.1f} {speed:>14s}")
    print("bars: horizontal < 1e-2 m, depth < 1e-3 m, attitude < 2e-5 rad")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 100.0)
