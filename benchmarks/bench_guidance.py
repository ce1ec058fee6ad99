"""Route missions (issue 15): the full survey's figures and the generation speed.

1. The issue's lawnmower, 10 lines of 1 km, 50 m apart, 20 m depth, 1.5 m/s, 100 Hz, without
   and with a 0.3 m/s cross current: closest approach to every waypoint, RMS cross-track on
   the straight parts (the lines less 20 m at each end), the worst depth error and turn
   overshoot, and `uuvgen check` (true increments).
2. Speed, whole process (`uuvgen generate ... -q`, median of 3 interleaved rounds, wall and
   the child's user+sys CPU): the Table 3 hour against a 4-hour survey (20 lines of 1.05 km)
   at 100 Hz with the same IMU (paper-5.1), at the default 10 Hz autopilot and at 5 Hz; the
   issue asks for < 4x. On a shared machine the CPU ratio is the steadier figure.
Prints the figures; asserts nothing.
"""

from __future__ import annotations

import math
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PY = sys.executable


def mission(tmp: Path, name: str, lines: int, length: str, current: str = "") -> Path:
    p = tmp / f"{name}.yaml"
    p.write_text(textwrap.dedent(f"""\
        schema_version: 1
        name: {name}
        vehicle: {ROOT / 'vehicles/table2.yaml'}
        imu: {ROOT / 'vehicles/imu/paper-5.1.yaml'}
        rate: 100 Hz
        start: {{lat: 30.6333 deg, lon: 120.2 deg, depth: 20 m, heading: 0 deg, speed: 1.5 m/s}}
        {current}
        patterns:
          - {{type: lawnmower, heading: 0 deg, line_length: {length}, spacing: 50 m,
             lines: {lines}, turn: starboard, speed: 1.5 m/s, depth: 20 m}}
        """))
    return p


def figures(path: Path) -> None:
    from uuvgen.check import check
    from uuvgen.generate import generate, load_inputs
    from uuvgen.guidance.geo import LocalMap

    inputs = load_inputs(path, imu="none")
    traj = generate(inputs)
    f = inputs.flight
    lmap = LocalMap(float(traj.nav.lat[0]), float(traj.nav.lon[0]))
    n, e = lmap.to_ne(traj.nav.lat, traj.nav.lon)
    closest = [float(np.hypot(n - w.north, e - w.east).min()) for w in f.route]
    tick = np.clip(np.searchsorted(f.record.t, traj.nav.t, side="right") - 1, 0, None)
    active = f.record.waypoint[tick]
    xte, over = [], []
    for j in range(1, len(f.route), 2):
        p, q = f.route[j - 1], f.route[j]
        a = math.atan2(q.east - p.east, q.north - p.north)
        s = (n - p.north) * math.cos(a) + (e - p.east) * math.sin(a)
        y = -(n - p.north) * math.sin(a) + (e - p.east) * math.cos(a)
        length = math.hypot(q.north - p.north, q.east - p.east)
        xte.append(y[(active == j) & (s > 20) & (s < length - 20)])
        if j + 2 < len(f.route):
            nxt = f.route[j + 1]
            turn = (active == j + 1) | ((active == j + 2) & (np.hypot(n - nxt.north, e - nxt.east) < 150))
            over.append(float((e[turn] - nxt.east).max()))
    rep = check(traj)
    att = max(rep[k]["max"] for k in ("roll_rad", "pitch_rad", "heading_rad"))
    print(f"  {path.stem}: {len(f.route)} waypoints in {f.duration:.0f} s; closest approach max "
          f"{max(closest):.2f} m (acceptance 10 m); RMS cross-track on the lines "
          f"{np.sqrt(np.mean(np.concatenate(xte) ** 2)):.3f} m; depth error max "
          f"{np.abs(traj.nav.depth - 20).max():.2e} m; turn overshoot max {max(over):.2f} m")
    print(f"    check: horizontal {rep['horizontal_m']['max']:.2e} m, depth "
          f"{rep['depth_m']['max']:.2e} m, attitude {att:.2e} rad")


def run(cmd: list[str]) -> tuple[float, float]:
    """(wall, user+sys CPU) seconds of one run of ``cmd``."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    t1 = time.perf_counter()
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return t1 - t0, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        print("1. the issue's lawnmower (10 x 1 km, 50 m, 20 m, 1.5 m/s, 100 Hz)")
        figures(mission(tmp, "lawnmower-10", 10, "1 km"))
        figures(mission(tmp, "lawnmower-10-current", 10, "1 km",
                        "current: {speed: 0.3 m/s, towards: 90 deg}"))
        print("2. speed, whole process (median of 3 interleaved rounds; wall and user+sys CPU)")
        long = mission(tmp, "survey-4h", 20, "1050 m")
        slow = tmp / "survey-4h-5hz.yaml"
        slow.write_text(long.read_text().replace("patterns:", "guidance: {autopilot_rate: 5 Hz}\npatterns:"))
        out = str(tmp / "o.h5")
        gen = [PY, "-m", "uuvgen", "generate"]
        cmds = {"t3": [*gen, str(ROOT / "missions/table3.yaml"), "-o", out, "--force", "-q"],
                "10": [*gen, str(long), "-o", out, "--force", "-q"],
                "5": [*gen, str(slow), "-o", out, "--force", "-q"]}
        run(cmds["t3"])   # warm the caches
        times: dict[str, list[tuple[float, float]]] = {k: [] for k in cmds}
        for _ in range(3):
            for k, c in cmds.items():
                times[k].append(run(c))
        med = {k: (statistics.median(w for w, _ in v), statistics.median(c for _, c in v))
               for k, v in times.items()}
        from uuvgen.generate import load_inputs

        dur = load_inputs(long, imu="none").mission.duration
        (wa, ca) = med["t3"]
        print(f"  Table 3 hour: wall {wa:.2f} s, CPU {ca:.2f} s")
        for k, label in (("10", "10 Hz autopilot (the default)"), ("5", "5 Hz autopilot")):
            wb, cb = med[k]
            print(f"  survey of {dur / 3600:.2f} h, {label}: wall {wb:.2f} s, CPU {cb:.2f} s; "
                  f"ratio wall {wb / wa:.2f}, CPU {cb / ca:.2f} (target < 4)")

if __name__ == "__main__":
    main()
