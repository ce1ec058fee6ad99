"""The reference filter in a batch: ``uuvgen navigate`` on every run, in the worker that made
it, from memory, and the consistency figures it sends back.

A study's ``navigate:`` key (``uuvgen.batch.study.Navigate``) makes each worker run the
filter (``uuvgen.navigate.navigate_trajectory``) on its run right after making it, on the
trajectory and aiding records it holds (the run's file is never read back). What goes back
to the client is small and lands in the run's manifest record under ``navigation``:

- ``nees``: the time average of NEES_k = e_k^T P_k^-1 e_k over the filter's epochs (9 nav
  states: attitude, velocity, position), and per 3-state block ``nees_attitude``,
  ``nees_velocity``, ``nees_position`` (each against chi2(3));
- ``nis``: per sensor the mean NIS of the accepted updates, its degrees of freedom (the
  measurement's dimension), the number of samples and of gated-out ones;
- the errors of the estimate minus the truth over every IMU sample: final and RMS horizontal
  and depth error, RMS velocity error, RMS roll/pitch/heading error.

The per-epoch NEES goes into the run's file, group ``/consistency`` (``t``, ``nees``,
``nees_attitude``, ``nees_velocity``, ``nees_position``), sampled on a grid of
:data:`SERIES_STEP_S` from the run's start: each value is the NEES of the filter's last epoch at
or before the grid time (its posterior there). Why a 1 s grid in the run file: the ensemble
average of ``--summary`` (Bar-Shalom's ANEES, an average over the N runs at each epoch) needs
the runs' series on common epochs. The filter's own epochs are the union of its sensors'
sample times and differ between runs (DVL dropouts, gated fixes), and there are thousands of
them per hour; a fixed 1 s grid is common to every run of a mission, small (4 x 3600 numbers
for an hour, against the run's 100 MB at 100 Hz) and finer than any change of the covariance
a summary can show. In the run file it is covered by the run's checksum, kept by
``--resume`` with the run, and read by ``--summary`` like the other metrics; the manifest
stays small numbers only.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.config.limits import shown_path
from uuvgen.errors import ConfigError

GROUP = "consistency"
SERIES_STEP_S = 1.0
BLOCKS = {"attitude": slice(0, 3), "velocity": slice(3, 6), "position": slice(6, 9)}
SERIES = ("nees", *(f"nees_{b}" for b in BLOCKS))
DOF = {"nees": 9, **{f"nees_{b}": 3 for b in BLOCKS}}
BYTES_PER_SAMPLE = 600
"""Peak memory the filter adds per IMU sample (its estimate, the errors against the truth and
their temporaries; measured with tracemalloc: 579 B on a 100 Hz DVL + depth run)."""


# --------------------------------------------------------------------------------------
# Plan time (the client)
# --------------------------------------------------------------------------------------
def _resolve_names(asked: list[str] | None, sensors: list[str]) -> list[str]:
    """The suite's sensors the filter uses (``uuvgen.navigate.setup``'s names and kinds);
    ValueError naming the problem."""
    from uuvgen.navigate.setup import ALIASES, SENSOR_KINDS

    usable = [s for s in sensors if s in SENSOR_KINDS]
    if asked is None:
        if not usable:
            raise ValueError(f"the suite has no sensor the filter uses (it has: "
                             f"{', '.join(sensors) or 'none'}; the filter uses: "
                             f"{', '.join(SENSOR_KINDS)})")
        return usable
    out = []
    for name in asked:
        kind = ALIASES.get(name, name)
        if kind not in sensors:
            raise ValueError(f"{name!r} is not a sensor of the runs' suite (it has: "
                             f"{', '.join(sensors) or 'none'})")
        if kind not in SENSOR_KINDS:
            raise ValueError(f"{name!r} is a sensor the filter does not use (it uses: "
                             f"{', '.join(SENSOR_KINDS)})")
        out.append(kind)
    return out


def settings(nav: Any, plan: Any, where: str) -> dict[str, Any]:
    """The filter's settings for every run (sent to the workers with the tasks); refuses,
    naming the study and the key, runs without aiding sensors, sensors the suite does not
    have, and tuning files that cannot be read."""
    from uuvgen.batch.planner import _resolve
    from uuvgen.config.imu import ImuSpec
    from uuvgen.config.loader import load
    from uuvgen.config.sensors import SensorSuite

    src = Path(plan.source)
    if nav.initial_error == "study" and not any(k.startswith("initial.") for k in plan.study.vary):
        raise ConfigError(f"{where}: navigate.initial_error: study starts the filter from the "
                          "runs' initial.* draws, and the study varies none (vary initial.att, "
                          "initial.vel_n or initial.pos_ned)")
    seen: set[str] = set()
    for r in plan.runs:
        if r.sensors is None:
            raise ConfigError(f"{where}: navigate: the runs of {shown_path(plan.missions[r.mission])} "
                              "have no aiding sensors (give sensors: FILE in the study or the "
                              "mission)")
        names = [n for n, _ in r.sensors.sensors()]
        key = ",".join(names)
        if key in seen:
            continue
        seen.add(key)
        try:
            _resolve_names(nav.aiding, names)
        except ValueError as exc:
            raise ConfigError(f"{where}: navigate.aiding: {exc}") from None
    out: dict[str, Any] = {
        "use": nav.aiding, "initial_error": nav.initial_error, "p0": nav.prior() or None,
        "usbl_gate": nav.usbl_gate, "gate_probability": nav.gate_probability,
        "imu_file": None, "imu_yaml": None, "sensors_file": None, "sensors_yaml": None}
    if nav.imu is not None:
        path = _resolve(src, nav.imu)
        try:
            _, text = load(ImuSpec, path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: navigate.imu: {exc}") from None
        out["imu_file"], out["imu_yaml"] = str(path), text
    if nav.sensors is not None:
        path = _resolve(src, nav.sensors)
        try:
            suite, text = load(SensorSuite, path)
        except ConfigError as exc:
            raise ConfigError(f"{where}: navigate.sensors: {exc}") from None
        have = [n for n, _ in suite.sensors()]
        for r in plan.runs[:1] if nav.aiding is not None else plan.runs:
            used = _resolve_names(nav.aiding, [n for n, _ in r.sensors.sensors()])
            missing = [u for u in used if u not in have]
            if missing:
                raise ConfigError(f"{where}: navigate.sensors: {shown_path(path)} has no "
                                  f"{missing[0]}, which the filter uses (it has: "
                                  f"{', '.join(have) or 'none'})")
        out["sensors_file"], out["sensors_yaml"] = str(path), text
    return out


# --------------------------------------------------------------------------------------
# In the worker
# --------------------------------------------------------------------------------------
def aiding_groups(records: dict) -> dict[str, dict[str, Any]]:
    """Sensor records ({name: SensorRecord}) in the form ``uuvgen.io.aiding.read_aiding``
    gives for the same groups in a file."""
    out: dict[str, dict[str, Any]] = {}
    for name, rec in records.items():
        entry: dict[str, Any] = {"attrs": dict(rec.attrs), "units": {}, "columns": {}}
        for ds_name, ds in rec.datasets.items():
            entry[ds_name] = ds.data
            entry["units"][ds_name] = ds.units
            if ds.columns:
                entry["columns"][ds_name] = list(ds.columns)
        out[name] = entry
    return out


def _number(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def initial_dx(traj: Any, initial: dict[str, tuple[float, float, float]]) -> np.ndarray:
    """A run's ``initial.*`` draws as the filter's error state at the start: phi (the attitude
    error of roll/pitch/heading errors at the truth's first attitude, rad), the velocity error
    (m/s) and the position error north/east/down (m); zero where not drawn."""
    from uuvgen.nav.rotation import dcm_nb
    from uuvgen.navigate.errorstate import attitude_error

    att0 = np.asarray(traj.nav.att[0], float)
    dx = np.zeros(9)
    if "att" in initial:
        dx[0:3] = attitude_error(dcm_nb(att0 + np.asarray(initial["att"])), dcm_nb(att0))
    if "vel_n" in initial:
        dx[3:6] = initial["vel_n"]
    if "pos_ned" in initial:
        dx[6:9] = initial["pos_ned"]
    return dx


def navigate_run(traj: Any, records: dict, cfg: dict[str, Any], source: str = "run",
                 initial: dict[str, tuple[float, float, float]] | None = None
                 ) -> tuple[dict[str, Any], dict[str, np.ndarray] | None]:
    """The filter on one run: (its manifest figures, its NEES series on the 1 s grid or None
    when the estimate is not on the truth's time axis). ``initial``: the run's ``initial.*``
    draws (``initial_error: study``)."""
    import time

    from uuvgen.navigate import consistency as cons
    from uuvgen.navigate import navigate_trajectory

    wall = time.perf_counter()
    attrs = dict(traj.attrs)
    if str(attrs.get("imu_yaml", "")).startswith("none"):
        attrs["imu_yaml"] = ""      # an error-free IMU: the filter's floors (setup.process_noise)
    if cfg.get("imu_yaml"):
        attrs["imu_yaml"] = cfg["imu_yaml"]
    if cfg.get("sensors_yaml"):
        attrs["sensors_yaml"] = cfg["sensors_yaml"]
    mode = cfg.get("initial_error", "drawn")
    dx = initial_dx(traj, initial or {}) if mode == "study" else None
    run = navigate_trajectory(dataclasses.replace(traj, attrs=attrs), aiding_groups(records),
                              source=source, use=cfg.get("use"),
                              usbl_gate=cfg.get("usbl_gate", True),
                              gate_probability=cfg.get("gate_probability", 0.9999),
                              initial_error="given" if mode == "study" else mode,
                              p0=cfg.get("p0"), initial_dx=dx)
    rec: dict[str, Any] = {"states": int(run.report["states"]),
                           "epochs": int(run.report["epochs"]), "nis": {}}
    for name, s in run.report["nis"].items():
        rec["nis"][name] = {"mean": _number(s["mean"]) if s.get("samples") else None,
                            "dof": int(s.get("dim", 0)), "samples": int(s.get("samples", 0)),
                            "rejected": int(s.get("rejected", 0))}
    series = None
    if run.errors is not None and run.errors_all is not None:
        e, cov = run.errors, run.result.covariance_nav
        values = {"nees": cons.nees(e, cov)}
        for b, sl in BLOCKS.items():
            values[f"nees_{b}"] = cons.nees(e[:, sl], cov[:, sl, sl])
        for key, v in values.items():
            rec[key] = _number(v.mean()) if len(v) else None
        rec["nees_dof"] = DOF["nees"]
        ea = run.errors_all
        horiz = np.hypot(ea[:, 6], ea[:, 7])
        rec.update({
            "horizontal_final_m": _number(horiz[-1]),
            "horizontal_rms_m": _number(np.sqrt(np.mean(horiz ** 2))),
            "depth_final_m": _number(abs(ea[-1, 8])),
            "depth_rms_m": _number(np.sqrt(np.mean(ea[:, 8] ** 2))),
            "velocity_rms_mps": _number(np.sqrt(np.mean(np.sum(ea[:, 3:6] ** 2, axis=1)))),
            "roll_rms_rad": _number(np.sqrt(np.mean(ea[:, 0] ** 2))),
            "pitch_rms_rad": _number(np.sqrt(np.mean(ea[:, 1] ** 2))),
            "heading_rms_rad": _number(np.sqrt(np.mean(ea[:, 2] ** 2)))})
        series = _on_grid(run.result.epoch_t, float(traj.nav.t[0]), float(traj.nav.t[-1]), values)
    rec["wall_s"] = round(time.perf_counter() - wall, 4)
    return rec, series


def _on_grid(epoch_t: np.ndarray, t0: float, t1: float,
             values: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Each series at t0, t0 + step, ...: the value of the last epoch at or before (NaN before
    the first epoch)."""
    grid = np.arange(0.0, t1 - t0 + 1e-9, SERIES_STEP_S)
    idx = np.searchsorted(np.asarray(epoch_t) - t0, grid + 1e-6, side="right") - 1
    out = {"t": t0 + grid}
    for key, v in values.items():
        out[key] = np.where(idx >= 0, np.asarray(v)[np.maximum(idx, 0)], np.nan) if len(v) \
            else np.full(len(grid), np.nan)
    return out


def write_series(f: Any, series: dict[str, np.ndarray], cfg: dict[str, Any]) -> None:
    """The ``/consistency`` group of a run file (open h5py file ``f``)."""
    from uuvgen.io.artefact import _attr_value, write_dataset

    g = f.create_group(GROUP)
    g.attrs["source"] = "uuvgen batch: the reference filter (uuvgen navigate) on this run"
    g.attrs["step_s"] = SERIES_STEP_S
    g.attrs["sampling"] = "the NEES of the filter's last epoch at or before t"
    g.attrs["dof"] = _attr_value(",".join(f"{k}={DOF[k]}" for k in SERIES))
    g.attrs["initial_error"] = str(cfg.get("initial_error", "drawn"))
    write_dataset(g, "t", series["t"], "s", None, None)
    for key in SERIES:
        write_dataset(g, key, series[key], "1", None, None)


def read_series(path: str | Path) -> dict[str, np.ndarray] | None:
    """The ``/consistency`` group of a run file, or None when it has none."""
    import h5py

    with h5py.File(path, "r") as f:
        if GROUP not in f:
            return None
        g = f[GROUP]
        return {k: np.asarray(g[k][()], float) for k in ("t", *SERIES) if k in g}
