"""``uuvgen batch --summary``: per-run metrics aggregated across a batch, with a plot.

A metric is a function of one run's trajectory returning scalars (and, optionally, time
series on the run's own time axis, under ``"series"``). :data:`METRICS` holds them by
name; the summary computes every registered metric on every ``done`` run (on Dask, as
the batch ran) and aggregates each scalar per mission: count, mean, std, min, 5/50/95th
percentiles, max. ``summary.json`` and ``summary.png`` are written into the batch.

Registered today: ``drift``, the ``uuvgen check --measured`` figures: a strapdown INS fed
the run's measured increments from its true initial state, minus the truth (horizontal,
depth, velocity, attitude: worst and final), and its horizontal drift over time.

Navigation (a study with ``navigate:``, ``uuvgen.batch.navigation``): each run's manifest
record holds the reference filter's figures and its file the NEES series on a 1 s grid. The
summary adds, per mission, the statistics of every per-run figure (``metrics.navigation``)
and the consistency tests across the N runs of the mission (``navigation``), after
Bar-Shalom, Li & Kirubarajan (2001), Sec. 5.4.2:

- ANEES: at each grid epoch k the ensemble average of NEES_k over the N runs; for a
  consistent filter N ANEES_k ~ chi2(N dof), so ANEES_k lies in the two-sided 95 % band
  chi2.ppf([0.025, 0.975], N dof) / N (dof 9; 3 per attitude, velocity, position block).
  Reported: the share of epochs inside, above and below, and the time average of ANEES_k
  with a verdict against the same band: ``optimistic`` above it (errors larger than the
  filter's covariance claims), ``pessimistic`` below, ``consistent`` inside. The band of one
  epoch is a conservative band of the time average: averaging identically distributed,
  correlated values never widens the spread (the epochs of one run are strongly
  correlated, so a band for N K dof would be far too narrow).
- ANIS per sensor: the average of every accepted update's NIS over the N runs, S samples of
  dimension m, against chi2.ppf([0.025, 0.975], S m) / S (the innovations of a consistent
  filter are white, so the samples are nearly independent), with the same verdict.
"""

from __future__ import annotations

import json
import math
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.batch.manifest import Manifest
from uuvgen.batch.store import Store
from uuvgen.errors import InputError

SUMMARY_JSON = "summary.json"
SUMMARY_PNG = "summary.png"
SERIES_POINTS = 200           # a metric's time series is kept at this many points per run
PERCENTILES = (5, 50, 95)

Metric = Callable[[Any], dict[str, Any]]


def drift(traj) -> dict[str, Any]:
    """The ``check --measured`` report as flat scalars, and the horizontal drift series."""
    from uuvgen.check import differences, strapdown

    d = differences(traj, strapdown(traj, measured=True))
    out: dict[str, Any] = {}
    for key in ("horizontal_m", "depth_m", "velocity_mps"):
        out[f"{key}_max"] = float(d[key].max())
        out[f"{key}_final"] = float(d[key][-1])
    for i, name in enumerate(("roll_rad", "pitch_rad", "heading_rad")):
        out[f"{name}_max"] = float(d["attitude_rad"][:, i].max())
        out[f"{name}_final"] = float(d["attitude_rad"][-1, i])
    t = d["t"] - d["t"][0]
    idx = np.unique(np.linspace(0, len(t) - 1, min(SERIES_POINTS, len(t))).round().astype(int))
    out["series"] = {"t_s": t[idx].tolist(), "horizontal_m": d["horizontal_m"][idx].tolist()}
    return out


#: name -> metric of one run's trajectory
METRICS: dict[str, Metric] = {"drift": drift}
NAVIGATION = "navigation"
_SERIES = "_consistency_series"   # a run's NEES series, taken out before the summary is written


def run_metrics(store: Store, name: str, metrics: tuple[str, ...]) -> dict[str, Any]:
    """Every metric of one run file (a worker task), and its NEES series when it has one."""
    from uuvgen.batch.navigation import read_series
    from uuvgen.io.artefact import read_trajectory

    with tempfile.TemporaryDirectory(prefix="uuvgen-summary-") as work:
        path = store.local_copy(name, Path(work))
        traj = read_trajectory(path)
        series = read_series(path)
    out: dict[str, Any] = {m: METRICS[m](traj) for m in metrics}
    if series is not None:
        out[_SERIES] = series
    return out


def verdict(mean: float, band: tuple[float, float]) -> str:
    """consistent inside the band, optimistic above it, pessimistic below."""
    lo, hi = band
    return "optimistic" if mean > hi else "pessimistic" if mean < lo else "consistent"


def flat_navigation(rec: dict[str, Any]) -> dict[str, float | None]:
    """A run's navigation record as flat scalars (NIS per sensor as ``nis_<sensor>``)."""
    out = {k: v for k, v in rec.items() if k not in ("nis", "states", "nees_dof")
           and (v is None or isinstance(v, int | float))}
    for name, s in (rec.get("nis") or {}).items():
        out[f"nis_{name}"] = s.get("mean")
    return out


def anees(series: list[dict[str, np.ndarray]]) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Bar-Shalom's ANEES test over the runs' NEES series (module doc): the figures, and the
    per-epoch ensemble averages (for the plot)."""
    from uuvgen.batch.navigation import DOF, SERIES
    from uuvgen.navigate.consistency import bounds

    n = len(series)
    length = min(len(s["t"]) for s in series)
    t = np.asarray(series[0]["t"][:length]) - float(series[0]["t"][0])
    out: dict[str, Any] = {"runs": n}
    curves: dict[str, np.ndarray] = {}
    for key in SERIES:
        if not all(key in s for s in series):
            continue
        y = np.array([np.asarray(s[key][:length], float) for s in series])
        ok = np.all(np.isfinite(y), axis=0)
        if not ok.any():
            continue
        avg = y[:, ok].mean(axis=0)
        band = bounds(DOF[key], n)
        mean = float(avg.mean())
        name = "anees" if key == "nees" else "anees_" + key.split("_", 1)[1]
        out[name] = {"dof": DOF[key], "runs": n, "epochs": int(ok.sum()), "mean": mean,
                     "band": list(band), "share_inside": float(np.mean((avg >= band[0])
                                                                       & (avg <= band[1]))),
                     "share_above": float(np.mean(avg > band[1])),
                     "share_below": float(np.mean(avg < band[0])), "verdict": verdict(mean, band)}
        curves[name] = np.where(ok, y.mean(axis=0), np.nan)
    curves["t_s"] = t
    return out, curves


def anis(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Bar-Shalom's ANIS test per sensor over the runs' navigation records (module doc)."""
    from uuvgen.navigate.consistency import bounds

    out: dict[str, Any] = {}
    sensors = sorted({k for r in records for k in (r.get("nis") or {})})
    for name in sensors:
        rows = [r["nis"][name] for r in records if name in (r.get("nis") or {})
                and r["nis"][name].get("samples") and r["nis"][name].get("mean") is not None]
        total = sum(x["samples"] for x in rows)
        if not total:
            out[name] = {"runs": 0, "samples": 0}
            continue
        dof = int(rows[0]["dof"])
        mean = sum(x["mean"] * x["samples"] for x in rows) / total
        band = bounds(dof, total)
        out[name] = {"dof": dof, "runs": len(rows), "samples": int(total), "mean": float(mean),
                     "band": list(band), "rejected": int(sum(x.get("rejected", 0) for x in rows)),
                     "verdict": verdict(mean, band)}
    return out


def _navigation(manifest: Manifest, missions: dict[str, Any], per_run: dict[int, dict],
                series: dict[int, dict]) -> dict[int, dict[str, np.ndarray]]:
    """Adds each mission's navigation statistics and tests to ``missions``; returns the
    ANEES curves per mission (for the plot)."""
    records = {r["run"]: r for r in manifest.runs()}
    curves: dict[int, dict[str, np.ndarray]] = {}
    for m in range(len(manifest.doc.get("missions", []))):
        runs = sorted(rid for rid in per_run if records[rid]["mission"] == m
                      and records[rid].get(NAVIGATION) is not None)
        if not runs:
            continue
        navs = [records[rid][NAVIGATION] for rid in runs]
        flats = [flat_navigation(x) for x in navs]
        keys = sorted({k for f in flats for k in f})
        entry = missions[str(m)]
        entry["metrics"][NAVIGATION] = {k: _stats([f.get(k) for f in flats]) for k in keys}
        tests: dict[str, Any] = {"runs": len(runs), "anis": anis(navs)}
        with_series = [series[rid] for rid in runs if rid in series]
        if with_series:
            figures, curve = anees(with_series)
            tests.update({k: v for k, v in figures.items() if k != "runs"})
            idx = np.unique(np.linspace(0, len(curve["t_s"]) - 1,
                                        min(SERIES_POINTS, len(curve["t_s"]))).round().astype(int))
            tests["series"] = {"t_s": curve["t_s"][idx].tolist(),
                               "anees": curve["anees"][idx].tolist() if "anees" in curve else []}
            curves[m] = {**curve, "band": np.asarray(figures.get("anees", {}).get("band", []))}
        entry[NAVIGATION] = tests
    return curves


def _stats(values: list[float | None] | list[float]) -> dict[str, float | int]:
    a = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if a.size == 0:
        return {"n": 0}
    out: dict[str, float | int] = {"n": int(a.size), "mean": float(a.mean()),
                                   "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
                                   "min": float(a.min()), "max": float(a.max())}
    for p in PERCENTILES:
        out[f"p{p}"] = float(np.percentile(a, p))
    return out


def aggregate(manifest: Manifest, per_run: dict[int, dict[str, Any]]) -> dict[str, Any]:
    """Per-mission statistics of every scalar of every metric."""
    missions = manifest.doc.get("missions", [])
    records = {r["run"]: r for r in manifest.runs()}
    out: dict[str, Any] = {}
    for m, mpath in enumerate(missions):
        runs = [rid for rid in per_run if records[rid]["mission"] == m]
        entry: dict[str, Any] = {"mission": mpath, "runs": len(runs), "metrics": {}}
        for metric in METRICS:
            scalars = sorted({k for rid in runs for k in per_run[rid].get(metric, {})
                              if k != "series"})
            entry["metrics"][metric] = {k: _stats([per_run[rid][metric].get(k) for rid in runs])
                                        for k in scalars}
        out[str(m)] = entry
    return out


def summarize(output: str, *, workers: int | None = None, scheduler: str | None = None,
              memory_limit: str | int | None = "auto", plot: bool = True, processes: bool = True,
              progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Compute the metrics of every done run of the batch in ``output``; write
    ``summary.json`` (and ``summary.png``) there; return the summary."""
    store = Store(output)
    manifest = Manifest.read(store)
    if manifest is None:
        raise InputError(f"{store.path('manifest.json')}: no batch manifest (not a batch output)")
    done = [r for r in manifest.runs() if r["status"] == "done"]
    if not done:
        raise InputError(f"{store.url}: the batch has no finished run to summarize")
    names = tuple(METRICS)
    per_run: dict[int, dict[str, Any]] = {}
    if workers == 1 and scheduler is None:
        for i, r in enumerate(done):
            per_run[r["run"]] = run_metrics(store, r["file"], names)
            if progress is not None:
                progress(i + 1, len(done))
    else:
        from uuvgen.batch.runner import _dask, client

        distributed = _dask()
        with client(workers, scheduler, memory_limit, processes) as c:
            futs = {c.submit(run_metrics, store, r["file"], names, pure=False): r["run"]
                    for r in done}
            for i, f in enumerate(distributed.as_completed(list(futs), loop=c.loop)):
                per_run[futs[f]] = f.result()
                if progress is not None:
                    progress(i + 1, len(done))
    series = {rid: vals.pop(_SERIES) for rid, vals in per_run.items() if _SERIES in vals}
    missions = aggregate(manifest, per_run)
    curves = _navigation(manifest, missions, per_run, series)
    records = {r["run"]: r for r in manifest.runs()}
    summary = {
        "format": "uuvgen-batch-summary", "version": 1,
        "study": manifest.doc.get("study", {}).get("name"),
        "output": store.url,
        "runs": len(manifest.runs()), "summarized": len(per_run),
        "not_done": len(manifest.runs()) - len(done),
        "metrics": list(names) + ([NAVIGATION] if any(NAVIGATION in e for e in missions.values())
                                  else []),
        "missions": missions,
        "per_run": {str(rid): {**{m: {k: v for k, v in vals.items() if k != "series"}
                                  for m, vals in per_run[rid].items()},
                               **({NAVIGATION: flat_navigation(records[rid][NAVIGATION])}
                                  if records[rid].get(NAVIGATION) is not None else {})}
                    for rid in sorted(per_run)},
    }
    store.write_bytes(SUMMARY_JSON, (json.dumps(_finite(summary), indent=1, allow_nan=False)
                                     + "\n").encode())
    if plot:
        store.write_file(SUMMARY_PNG, lambda p: plot_summary(p, manifest, per_run, curves,
                                                             missions))
        summary["plot"] = store.path(SUMMARY_PNG)
    return summary


def _finite(obj: Any) -> Any:
    """``obj`` with NaN and infinities as None (strict JSON)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    return obj


def plot_summary(path: Path, manifest: Manifest, per_run: dict[int, dict[str, Any]],
                 curves: dict[int, dict[str, np.ndarray]] | None = None,
                 summary: dict[str, Any] | None = None) -> None:
    """Horizontal drift over time (median and 5-95 % band per mission) and the spread of
    the final drift across runs; with navigation, below them the ANEES over time with its
    95 % band and the ANIS of each sensor with its band."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    records = {r["run"]: r for r in manifest.runs()}
    missions = manifest.doc.get("missions", [])
    nav = {m: e[NAVIGATION] for m, e in (summary or {}).items() if NAVIGATION in e}
    if nav:
        fig, axes = plt.subplots(2, 2, figsize=(12, 9))
        (ax1, ax2), (ax3, ax4) = axes
    else:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    try:
        if nav:
            _plot_navigation(ax3, ax4, missions, curves or {}, nav)
        finals = []
        for m, mpath in enumerate(missions):
            runs = [rid for rid in per_run if records[rid]["mission"] == m]
            if not runs:
                continue
            series = [per_run[rid]["drift"]["series"] for rid in runs]
            t = np.asarray(series[0]["t_s"])
            y = np.asarray([np.interp(t, s["t_s"], s["horizontal_m"]) for s in series])
            lo, mid, hi = np.percentile(y, PERCENTILES, axis=0)
            label = Path(mpath).stem
            ax1.fill_between(t, lo, hi, alpha=0.25)
            ax1.plot(t, mid, label=f"{label}: median of {len(runs)} runs (band 5-95 %)")
            finals.append((label, [per_run[rid]["drift"]["horizontal_m_final"] for rid in runs]))
        ax1.set_xlabel("time since start (s)")
        ax1.set_ylabel("horizontal INS drift (m)")
        ax1.set_title("strapdown on measured IMU, minus truth")
        ax1.legend(fontsize="small")
        for label, values in finals:
            ax2.hist(values, bins=min(30, max(5, len(values) // 3)), alpha=0.6, label=label)
        ax2.set_xlabel("final horizontal drift (m)")
        ax2.set_ylabel("runs")
        ax2.set_title("across runs")
        study = manifest.doc.get("study", {}).get("name")
        fig.suptitle(f"batch {study}: {len(per_run)} runs")
        fig.tight_layout()
        fig.savefig(path, format="png", dpi=100)
    finally:
        plt.close(fig)


def _plot_navigation(ax3, ax4, missions: list[str], curves: dict[int, dict[str, np.ndarray]],
                     nav: dict[str, dict[str, Any]]) -> None:
    """ANEES over time with its band (per mission); ANIS per sensor with its band."""
    for m, c in curves.items():
        if "anees" not in c:
            continue
        label = Path(missions[m]).stem
        line = ax3.plot(c["t_s"], c["anees"], lw=1,
                        label=f"{label}: ANEES of {nav[str(m)]['runs']} runs")[0]
        if len(c["band"]) == 2:
            ax3.axhspan(c["band"][0], c["band"][1], color=line.get_color(), alpha=0.15,
                        label=f"{label}: 95 % band (chi2 of N x 9 dof / N)")
    ax3.axhline(9.0, color="k", lw=0.8, ls=":")
    ax3.set_yscale("log")
    ax3.set_xlabel("time since start (s)")
    ax3.set_ylabel("ensemble-average NEES (9 nav states)")
    ax3.set_title("filter consistency over time")
    ax3.legend(fontsize="small")
    x = 0
    ticks, names = [], []
    for key, tests in nav.items():
        for sensor, a in tests.get("anis", {}).items():
            if not a.get("samples"):
                continue
            lo, hi = a["band"]
            ax4.errorbar([x], [a["mean"] / a["dof"]], fmt="o",
                         color={"consistent": "tab:green", "optimistic": "tab:red",
                                "pessimistic": "tab:blue"}[a["verdict"]])
            ax4.fill_between([x - 0.3, x + 0.3], lo / a["dof"], hi / a["dof"], color="0.8")
            ticks.append(x)
            names.append(f"{sensor}\n{Path(missions[int(key)]).stem}" if len(nav) > 1 else sensor)
            x += 1
    ax4.axhline(1.0, color="k", lw=0.8, ls=":")
    ax4.set_xticks(ticks, names)
    ax4.set_ylabel("ANIS / dof (1: consistent)")
    ax4.set_title("ANIS per sensor (grey: 95 % band; red: optimistic, blue: pessimistic)",
                  fontsize="medium")
