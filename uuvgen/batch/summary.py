"""``uuvgen batch --summary``: per-run metrics aggregated across a batch, with a plot.

A metric is a function of one run's trajectory returning scalars (and, optionally, time
series on the run's own time axis, under ``"series"``). :data:`METRICS` holds them by
name; the summary computes every registered metric on every ``done`` run (on Dask, as
the batch ran) and aggregates each scalar per mission: count, mean, std, min, 5/50/95th
percentiles, max. ``summary.json`` and ``summary.png`` are written into the batch.

Registered today: ``drift``, the ``uuvgen check --measured`` figures: a strapdown INS fed
the run's measured increments from its true initial state, minus the truth (horizontal,
depth, velocity, attitude: worst and final), and its horizontal drift over time.

Extension point: NEES and NIS need a navigation filter's state estimates, covariances and
innovations, which uuvgen does not have yet. When it does, a filter metric is registered
here (``METRICS["nees"] = nees``, reading the filter's output for the run) and is then
aggregated and plotted like ``drift``; nothing else changes. No such metric is faked here.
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


#: name -> metric; a navigation filter's NEES/NIS register here when the filter exists
METRICS: dict[str, Metric] = {"drift": drift}


def run_metrics(store: Store, name: str, metrics: tuple[str, ...]) -> dict[str, Any]:
    """Every metric of one run file (a worker task)."""
    from uuvgen.io.artefact import read_trajectory

    with tempfile.TemporaryDirectory(prefix="uuvgen-summary-") as work:
        traj = read_trajectory(store.local_copy(name, Path(work)))
    return {m: METRICS[m](traj) for m in metrics}


def _stats(values: list[float]) -> dict[str, float | int]:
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
    summary = {
        "format": "uuvgen-batch-summary", "version": 1,
        "study": manifest.doc.get("study", {}).get("name"),
        "output": store.url,
        "runs": len(manifest.runs()), "summarized": len(per_run),
        "not_done": len(manifest.runs()) - len(done),
        "metrics": list(names),
        "missions": aggregate(manifest, per_run),
        "per_run": {str(rid): {m: {k: v for k, v in vals.items() if k != "series"}
                               for m, vals in per_run[rid].items()} for rid in sorted(per_run)},
    }
    store.write_bytes(SUMMARY_JSON, (json.dumps(_finite(summary), indent=1, allow_nan=False)
                                     + "\n").encode())
    if plot:
        store.write_file(SUMMARY_PNG, lambda p: plot_summary(p, manifest, per_run))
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


def plot_summary(path: Path, manifest: Manifest, per_run: dict[int, dict[str, Any]]) -> None:
    """Horizontal drift over time (median and 5-95 % band per mission) and the spread of
    the final drift across runs."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    records = {r["run"]: r for r in manifest.runs()}
    missions = manifest.doc.get("missions", [])
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.5))
    try:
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
