"""Benchmark: ``uuvgen navigate`` beside pyins's feedback filter (``pyins.filters.
run_feedback_filter``, python-ins 1.0.1, numba-compiled strapdown) on the same data: the
Table 3 hour at 100 Hz (WGS84 gravity, as pyins's own Earth model has), the paper's IMU, a
DVL's body-frame velocity at 5 Hz and USBL position fixes every 10 s
(``benchmarks/navigate/pyins-compare.yaml``). Both filters get the same IMU increments, the
same measurement values at the same times of validity, the same initial state (the truth's)
and the same priors; each is timed on the filter alone (best of ``--repeat``) over the first
``--seconds`` of the hour (pyins steps its increments one pandas row at a time, so the whole
hour takes it tens of minutes), and its horizontal error against the truth is printed.

    pip install 'uuvgen[bench]'     # python-ins (pyins) and its numba; make bench does it
    python benchmarks/bench_navigate_pyins.py [--repeat 2] [--seconds 600]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "benchmarks" / "navigate"


def make_run(tmp: Path) -> Path:
    import yaml

    from uuvgen.generate import generate_to_file, load_inputs

    m = yaml.safe_load((BENCH / "table3-aided.yaml").read_text())
    m["gravity"] = "wgs84"
    m["vehicle"] = str(ROOT / "vehicles" / "table2.yaml")
    m["imu"] = str(ROOT / "vehicles" / "imu" / "paper-5.1.yaml")
    m["sensors"] = str(BENCH / "pyins-compare.yaml")
    p = tmp / "m.yaml"
    p.write_text(yaml.safe_dump(m, sort_keys=False))
    out = tmp / "run.h5"
    generate_to_file(load_inputs(p), out, force=True)
    return out


def horizontal_error(lat, lon, truth) -> float:
    from uuvgen.nav import earth

    r_m, r_n = earth.radii(truth.lat)
    return float(np.hypot((lat - truth.lat) * r_m,
                          (lon - truth.lon) * r_n * np.cos(truth.lat)).max())


def run_pyins(traj, aiding, inputs):
    import pandas as pd
    from pyins import filters, inertial_sensor, measurements

    nav, imu = traj.nav, traj.imu
    deg = 180.0 / math.pi
    t = imu.t
    inc = pd.DataFrame({"dt": np.diff(np.concatenate([[nav.t[0]], t]))}, index=t)
    for i, ax in enumerate("xyz"):
        inc[f"theta_{ax}"] = imu.dtheta[:, i]
        inc[f"dv_{ax}"] = imu.dv[:, i]
    pva0 = pd.Series({"lat": nav.lat[0] * deg, "lon": nav.lon[0] * deg, "alt": -nav.depth[0],
                      "VN": nav.vel_n[0, 0], "VE": nav.vel_n[0, 1], "VD": nav.vel_n[0, 2],
                      "roll": nav.att[0, 0] * deg, "pitch": nav.att[0, 1] * deg,
                      "heading": nav.att[0, 2] * deg}, name=nav.t[0])
    dvl = next(a for a in inputs.aiding if a.kind == "dvl")
    usbl = next(a for a in inputs.aiding if a.kind == "fix")
    vel = pd.DataFrame(dvl.z @ dvl.mount, index=dvl.t_valid, columns=["VX", "VY", "VZ"])
    pos = pd.DataFrame({"lat": usbl.z[:, 0] * deg, "lon": usbl.z[:, 1] * deg,
                        "alt": -usbl.z[:, 2]}, index=usbl.t_valid)
    sd_v = float(np.sqrt(np.median(np.einsum("kii->k", dvl.cov) / 3)))
    sd_p = float(np.sqrt(np.median(np.einsum("kii->k", usbl.cov) / 3)))
    p0 = inputs.p0_sigma
    noise = inputs.noise
    gyro = inertial_sensor.EstimationModel(bias_sd=p0[9:12], noise=noise.arw)
    accel = inertial_sensor.EstimationModel(bias_sd=p0[12:15], noise=noise.vrw)
    w, c = time.perf_counter(), time.process_time()
    res = filters.run_feedback_filter(
        pva0, position_sd=float(p0[6]), velocity_sd=float(p0[3]),
        level_sd=float(p0[0]) * deg, azimuth_sd=float(p0[2]) * deg, increments=inc,
        gyro_model=gyro, accel_model=accel,
        measurements=[measurements.BodyVelocity(vel, sd_v), measurements.Position(pos, sd_p)],
        time_step=0.2)
    wall, cpu = time.perf_counter() - w, time.process_time() - c
    tr = res.trajectory.reindex(nav.t, method="nearest")
    return wall, cpu, horizontal_error(tr["lat"].to_numpy() / deg, tr["lon"].to_numpy() / deg, nav)


def _cut(group: dict, t1: float) -> dict:
    """An /aiding group's rows stamped at or before t1."""
    keep = np.asarray(group["t"]) <= t1 + 1e-9
    n = len(keep)
    return {k: (v[keep] if isinstance(v, np.ndarray) and len(v) == n and v.ndim >= 1 else v)
            for k, v in group.items()}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=600.0)
    args = ap.parse_args()
    try:
        import pyins  # noqa: F401
    except ImportError:
        print("pyins (python-ins) is not installed: pip install 'uuvgen[bench]' (make bench does)")
        return 1
    from uuvgen.io.aiding import read_aiding
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.navigate import navigate_trajectory
    from uuvgen.navigate.setup import filter_inputs

    with tempfile.TemporaryDirectory() as d:
        run = make_run(Path(d))
        traj = read_trajectory(run).window(None, args.seconds)
        aiding = {name: _cut(g, args.seconds) for name, g in read_aiding(run).items()}
        inputs = filter_inputs(traj, aiding, None, str(run))
        ours = []
        for _ in range(args.repeat):
            w, c = time.perf_counter(), time.process_time()
            r = navigate_trajectory(traj, aiding)
            ours.append((time.perf_counter() - w, time.process_time() - c))
        err_ours = r.report["drift"]["horizontal_max_m"]
        theirs = [run_pyins(traj, aiding, inputs) for _ in range(args.repeat)]
    wo, co = min(o[0] for o in ours), min(o[1] for o in ours)
    wp, cp = min(t[0] for t in theirs), min(t[1] for t in theirs)
    print(f"Table 3 mission, first {args.seconds:g} s at 100 Hz, DVL 5 Hz + USBL 0.1 Hz "
          f"({r.report['epochs']} epochs):")
    print(f"  uuvgen navigate  {wo:7.2f} s wall, {co:7.2f} s CPU; horizontal error max "
          f"{err_ours:.2f} m")
    print(f"  pyins feedback   {wp:7.2f} s wall, {cp:7.2f} s CPU; horizontal error max "
          f"{theirs[0][2]:.2f} m")
    print(f"  uuvgen is {cp / co:.1f} x faster (CPU)")
    return 0 if co < cp else 1


if __name__ == "__main__":
    sys.exit(main())
