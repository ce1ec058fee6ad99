"""Throughput of `uuvgen batch` (issue 16 targets), on this machine.

N one-hour 100 Hz runs of Table 3 (missions/table3.yaml: 3600 s, 360 001 samples, the
paper's IMU), each seed its own file on disk, made three ways:

A. `uuvgen batch missions/table3.yaml --runs N -o DIR` (the whole command: planning, the
   LocalCluster, one truth broadcast to the workers, N noise realisations written);
B. N sequential `uuvgen generate missions/table3.yaml --seed k -o DIR/run-k.h5` processes
   (a user's loop); with ``--generate-runs K < N`` only K are timed and the time scaled by N/K;
C. the same bytes written with h5py alone: the arrays of one run held in memory and written
   N times with the artefact's layout (datasets, chunks, attributes), in one process: the
   floor of the storage, without any computation.

Targets: A at least 1.7x faster than B; A within 1.3x of C (wall time). Prints the figures,
the CPU time of each (user + system, children included: robust to other load on the machine)
and the ratios against the targets; asserts nothing. The runs land in the page cache as they do for
a user (no fsync, for any of the three). Each phase's files are removed before the next.

    python benchmarks/batch_throughput.py [--runs 200] [--generate-runs K] [--dir PATH]
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MISSION = ROOT / "missions" / "table3.yaml"
PY = sys.executable


def cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def cpu_self() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def run(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def size_gb(path: Path) -> float:
    return sum(p.stat().st_size for p in path.iterdir() if p.is_file()) / 1e9


def h5py_alone(template: Path, out: Path, n: int) -> float:
    """Write ``template``'s datasets and attributes ``n`` times with h5py (same chunking)."""
    import h5py

    with h5py.File(template, "r") as f:
        attrs = dict(f.attrs)
        groups = {g: [(name, f[g][name][()], f[g][name].chunks, dict(f[g][name].attrs))
                      for name in f[g]] for g in f}
    t0 = time.perf_counter()
    for k in range(n):
        with h5py.File(out / f"h5-{k:06d}.h5", "w") as f:
            for key, value in attrs.items():
                f.attrs[key] = value
            for g, items in groups.items():
                grp = f.create_group(g)
                for name, data, chunks, dattrs in items:
                    ds = grp.create_dataset(name, data=data, chunks=chunks)
                    for key, value in dattrs.items():
                        ds.attrs[key] = value
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--generate-runs", type=int, default=None,
                    help="time only this many `uuvgen generate` processes and scale (default: all)")
    ap.add_argument("--dir", default=None, help="where the runs go (default: a temporary dir)")
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    n = args.runs
    k = min(args.generate_runs or n, n)
    base = Path(args.dir) if args.dir else Path(tempfile.mkdtemp(prefix="uuvgen-bench-batch-"))
    base.mkdir(parents=True, exist_ok=True)
    print(f"{n} runs of {MISSION.name} (1 h at 100 Hz), {os.cpu_count()} cores, in {base}")
    try:
        # warm-up: pint's cache, the OS file cache of the package
        run([PY, "-m", "uuvgen", "generate", str(MISSION), "-o", str(base / "warm.h5"), "--force",
             "-q"])
        template = base / "warm.h5"

        a_dir = base / "batch"
        cmd = [PY, "-m", "uuvgen", "batch", str(MISSION), "--runs", str(n), "-o", str(a_dir), "-q"]
        if args.workers:
            cmd += ["--workers", str(args.workers)]
        c0 = cpu_children()
        t_batch = run(cmd)
        cpu_batch = cpu_children() - c0
        gb = size_gb(a_dir)
        print(f"A  uuvgen batch            {t_batch:8.1f} s   {n / t_batch:6.2f} runs/s   "
              f"CPU {cpu_batch:7.1f} s   {gb:.2f} GB written")
        shutil.rmtree(a_dir)

        b_dir = base / "generate"
        b_dir.mkdir()
        t0 = time.perf_counter()
        c0 = cpu_children()
        for s in range(k):
            run([PY, "-m", "uuvgen", "generate", str(MISSION), "--seed", str(s), "-o",
                 str(b_dir / f"run-{s:06d}.h5"), "-q"])
        t_gen = (time.perf_counter() - t0) * n / k
        cpu_gen = (cpu_children() - c0) * n / k
        scaled = f" (timed {k}, scaled x{n / k:g})" if k < n else ""
        print(f"B  {n} x uuvgen generate    {t_gen:8.1f} s   {n / t_gen:6.2f} runs/s   "
              f"CPU {cpu_gen:7.1f} s{scaled}")
        shutil.rmtree(b_dir)

        c_dir = base / "h5py"
        c_dir.mkdir()
        c0 = cpu_self()
        t_h5 = h5py_alone(template, c_dir, n)
        cpu_h5 = cpu_self() - c0
        print(f"C  h5py alone, same bytes  {t_h5:8.1f} s   {n / t_h5:6.2f} runs/s   "
              f"CPU {cpu_h5:7.1f} s")
        shutil.rmtree(c_dir)

        print(f"batch vs generate loop: {t_gen / t_batch:.2f}x faster (target >= 1.7x); "
              f"CPU {cpu_gen / cpu_batch:.2f}x less")
        print(f"batch vs h5py alone:    {t_batch / t_h5:.2f}x its time (target <= 1.3x); "
              f"CPU {cpu_batch / cpu_h5:.2f}x")
        print(f"load average at the end: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores "
              "(other processes share the machine: wall times include their share)")
    finally:
        if args.dir is None:
            shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
