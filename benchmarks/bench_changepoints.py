"""Speed change points against the trials' command logs: recall and precision.

For each REMUS 100 trial (G, K, A; 1 Hz by default) the log is read as ``uuvgen import
--stern-sign -1`` reads it, segmented with ``TrialSegmenter`` at its defaults (the whole
trial), and the speed change points are matched to the truth: every change of the
propeller command (``rpm_cmd``) in ``remus100_trial?_commands.csv``. A change point counts
as found within +-TOL s (default 30 s) of a switch; precision is the share of change
points near a switch, recall the share of switches near a change point. The Sentinel
glider log (no propeller command: its speed is judged by eye, docs/validation/segment.md)
is reported by its change-point count and times.

    .venv/bin/python benchmarks/bench_changepoints.py [--rate 1hz,10hz] [--tol 30]
        [--gpr-noise SN] [--data DIR] [--inject] [--plot-sentinel FIGURE.png]

``--gpr-noise`` fixes the kernel noise (normalised units) instead of the estimate, to
compare. Exit status 0 when trials G and K meet recall >= 0.9 and precision >= 0.8 at every
rate run, 1 otherwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from helpers import DATA  # noqa: E402

BARS = {"recall": 0.9, "precision": 0.8}
GATED = ("G", "K")


def match(found: np.ndarray, truth: np.ndarray, tol: float) -> tuple[float, float, np.ndarray,
                                                                      np.ndarray]:
    """(precision, recall, change points far from every switch, switches far from every
    change point)."""
    found, truth = np.asarray(found, float), np.asarray(truth, float)
    if len(found) == 0 or len(truth) == 0:
        p = 1.0 if len(found) == 0 else 0.0
        return p, 1.0 if len(truth) == 0 else 0.0, found, truth
    d = np.abs(np.subtract.outer(found, truth))
    near_f, near_t = d.min(axis=1) <= tol, d.min(axis=0) <= tol
    return float(near_f.mean()), float(near_t.mean()), found[~near_f], truth[~near_t]


def speed_model(gpr_noise: float | None):
    from uuvgen.segment import SpeedChangePoints

    return SpeedChangePoints() if gpr_noise is None else SpeedChangePoints(noise_std=gpr_noise)


def remus(trial: str, rate: str, tol: float, gpr_noise: float | None, data: Path) -> bool:
    from uuvgen.io.trial_csv import read_trial_csv
    from uuvgen.segment import TrialSegmenter

    traj, _ = read_trial_csv(data / f"remus100_trial{trial}_{rate}.csv", stern_sign=-1)
    cmd = np.genfromtxt(data / f"remus100_trial{trial}_commands.csv", delimiter=",", names=True)
    truth = cmd["t_start_s"][1:][np.diff(cmd["rpm_cmd"]) != 0]
    t0 = time.perf_counter()
    seg = TrialSegmenter(speed=speed_model(gpr_noise)).fit(traj)
    elapsed = time.perf_counter() - t0
    sp = seg.speed_model_
    p, r, false, missed = match(seg.change_points_, truth, tol)
    ok = r >= BARS["recall"] and p >= BARS["precision"]
    gate = ("meets" if ok else "MISSES") if trial in GATED else "(reported)"
    print(f"trial {trial} {rate:>4}: {len(truth):2d} propeller switches, "
          f"{len(seg.change_points_):2d} change points: recall {r:.2f}, precision {p:.2f} "
          f"{gate}; noise {sp.noise_mps_:.4f} m/s (white {sp.noise_white_:.4f}); "
          f"{elapsed:.1f} s")
    if len(missed):
        print(f"    missed switches (s): {', '.join(f'{x:g}' for x in missed)}")
    if len(false):
        print(f"    change points far from a switch (s): {', '.join(f'{x:g}' for x in false)}")
    return ok or trial not in GATED


def inject(trial: str, rate: str, tol: float, gpr_noise: float | None, data: Path,
           seeds: int = 3) -> None:
    """A stand-in for held-back gentle trials: the trial's logged surge with eight more
    propeller-like steps of 0.04-0.08 m/s (either sign; 2-s rise, REMUS's) added at random
    times at least 120 s from any switch, half of them within 3 s of a rudder switch.
    Recall of the added steps, precision against all switches."""
    cols = np.genfromtxt(data / f"remus100_trial{trial}_{rate}.csv", delimiter=",", names=True,
                         usecols=(0, 6))
    t, u = cols["t_s"], cols["u_mps"]
    cmd = np.genfromtxt(data / f"remus100_trial{trial}_commands.csv", delimiter=",", names=True)
    truth = cmd["t_start_s"][1:][np.diff(cmd["rpm_cmd"]) != 0]
    rudder = cmd["t_start_s"][1:][np.diff(cmd["rudder_cmd_deg"]) != 0]
    rec, prec = [], []
    for seed in range(seeds):
        rng = np.random.default_rng(seed)
        v, added = u.copy(), []
        while len(added) < 8:
            ts = (rng.choice(rudder) + rng.uniform(-3, 3) if rng.random() < 0.5
                  else rng.uniform(100, t[-1] - 100))
            if np.min(np.abs(np.r_[truth, added] - ts)) < 120:
                continue
            step = rng.choice([0.04, 0.05, 0.06, 0.08]) * rng.choice([-1, 1])
            v += step * np.where(t > ts, -np.expm1(-np.maximum(t - ts, 0.0) / 2.0), 0.0)
            added.append(ts)
        m = speed_model(gpr_noise).fit(t, v)
        found = t[m.change_points_]
        prec.append(match(found, np.r_[truth, added], tol)[0])
        rec.append(match(found, np.asarray(added), tol)[1])
    print(f"trial {trial} {rate:>4} + 8 steps of 0.04-0.08 m/s, {seeds} seeds: recall of the "
          f"added steps {np.mean(rec):.2f} (min {min(rec):.2f}), precision {np.mean(prec):.2f}")


def plot_sentinel(seg, out: Path) -> None:
    """The figure the Sentinel log is judged on: its speed (u, the DVL's), a running median,
    the change points, and its depth."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from scipy.ndimage import median_filter

    sig = seg.signals_
    t, u = sig["t"], sig["speed"]
    fig, ax = plt.subplots(2, 1, figsize=(11, 5.5), sharex=True)
    ax[0].plot(t, u, ".", ms=2, color="0.55", label="u (DVL), 8 s samples")
    ax[0].plot(t, median_filter(u, 31, mode="nearest"), "r", lw=1,
               label="running median, 248 s")
    for k, c in enumerate(seg.change_points_):
        ax[0].axvline(c, color="b", ls="--", lw=1, label="change point" if k == 0 else None)
    ax[0].set_ylim(-1.5, 1.5)
    ax[0].set_ylabel("u, m/s")
    ax[0].legend(loc="upper left", fontsize=8, ncol=3)
    ax[1].plot(t, -sig["depth"], "k", lw=1)
    ax[1].set_ylabel("-depth, m")
    ax[1].set_xlabel("t, s")
    for a in ax:
        a.grid(True, lw=0.3)
    fig.suptitle("Slocum Sentinel, Kolumbo 2019: speed change points (uuvgen segment)")
    fig.tight_layout()
    fig.savefig(out, dpi=80)


def sentinel(gpr_noise: float | None, data: Path, plot: Path | None = None) -> None:
    from uuvgen.io.trial_csv import read_trial_csv
    from uuvgen.segment import TrialSegmenter

    path = data / "slocum_sentinel_kolumbo_2019_8s.csv"
    if not path.is_file():
        return
    for name, kw in (("as imported", {}),
                     ("--range pitch_deg=-45:45 --drop-invalid",
                      {"ranges": {"pitch_deg": (-45.0, 45.0)}, "drop_invalid": True})):
        traj, _ = read_trial_csv(path, **kw)
        seg = TrialSegmenter(speed=speed_model(gpr_noise)).fit(traj)
        sp = seg.speed_model_
        cps = ", ".join(f"{x:g}" for x in seg.change_points_)
        print(f"Sentinel ({name}): {len(seg.change_points_)} change points [{cps}]; noise "
              f"{sp.noise_mps_:.3f} m/s, windows stretched x{sp.stretch_:g}")
        if plot is not None and not kw:
            plot_sentinel(seg, plot)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rate", default="1hz", help="comma-separated: 1hz, 10hz")
    ap.add_argument("--trials", default="G,K,A")
    ap.add_argument("--tol", type=float, default=30.0, help="match tolerance, s")
    ap.add_argument("--gpr-noise", type=float, default=None,
                    help="fixed kernel noise (normalised) instead of the estimate")
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--inject", action="store_true",
                    help="also: G and K with eight added small propeller-like steps")
    ap.add_argument("--plot-sentinel", type=Path, default=None,
                    help="draw the Sentinel speed, depth and change points to this image")
    a = ap.parse_args(argv)
    ok = True
    for rate in a.rate.split(","):
        for trial in a.trials.split(","):
            ok &= remus(trial, rate, a.tol, a.gpr_noise, a.data)
    if a.inject:
        for rate in a.rate.split(","):
            for trial in GATED:
                inject(trial, rate, a.tol, a.gpr_noise, a.data)
    sentinel(a.gpr_noise, a.data, a.plot_sentinel)
    print(f"bars (G, K: recall >= {BARS['recall']}, precision >= {BARS['precision']} within "
          f"+-{a.tol:g} s): {'met' if ok else 'MISSED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    np.seterr(all="ignore")
    sys.exit(main())
