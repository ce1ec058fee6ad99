"""Aiding sensors generated from the same truth as the IMU: DVL, pressure depth, GNSS at the
surface, USBL, magnetometer (one module each).

Every sensor samples the truth rows of the run (``common.schedule``), computes its error-free
measurement as an exact function of those rows (``*_true`` datasets), then adds the errors
its spec (``uuvgen.config.sensors``) describes, from its own random streams
(``common.rng``: adding a sensor changes no other noise, the IMU's included).

Library use::

    from uuvgen.generate import load_inputs, generate
    from uuvgen.sensors import simulate_trajectory
    inputs = load_inputs("missions/survey.yaml")
    traj = generate(inputs)
    records = simulate_trajectory(inputs, traj)      # {"dvl": SensorRecord, ...}
    records["dvl"]["vel"], records["dvl"]["vel_true"]

``uuvgen generate`` writes them into the artefact as ``/aiding/<sensor>/`` groups
(``uuvgen.io.aiding``).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.config.limits import shown_path
from uuvgen.config.sensors import SensorSuite, UsblSite, mission_date
from uuvgen.errors import ConfigError
from uuvgen.sensors.common import SensorRecord, TruthRows, schedule
from uuvgen.sensors.seabed import SeabedModel

__all__ = ["Context", "SensorRecord", "TruthRows", "Collector", "simulate", "simulate_trajectory",
           "check_suite", "context"]


@dataclass(frozen=True)
class Context:
    """What the sensors need beyond the truth: seed, time axis, the world of the mission."""

    seed: int
    t0: float
    dt: float
    n_rows: int
    seabed: SeabedModel | None
    usbl_site: UsblSite | None
    year: float
    lbl_sites: tuple = ()


def _module(kind: str):
    from uuvgen.sensors import dvl, gnss, lbl, magnetometer, pressure, usbl

    return {"dvl": dvl, "pressure": pressure, "gnss": gnss, "usbl": usbl, "lbl": lbl,
            "magnetometer": magnetometer}[kind]


def context(mission, mission_path: str | None = None) -> Context:
    """The sensors' context of a validated mission (reads a seabed grid if it names one)."""
    base = Path(mission_path) if mission_path else None
    source = shown_path(mission_path) if mission_path else "mission"
    seabed = None if mission.seabed is None else SeabedModel(
        mission.seabed, mission.start.lat, mission.start.lon, base, source)
    usbl = mission.acoustics.usbl if mission.acoustics is not None else None
    lbl = tuple(mission.acoustics.lbl or ()) if mission.acoustics is not None else ()
    n = int(np.floor(mission.duration * mission.rate + 1e-9)) + 1
    return Context(int(mission.seed), float(mission.start.time), 1.0 / mission.rate, n, seabed,
                   usbl, mission_date(mission.date), lbl)


def check_suite(suite: SensorSuite, mission, suite_path: str, mission_path: str) -> Context:
    """Refuse a suite this mission cannot drive (before anything is computed): a rate above
    the mission's, a DVL without a seabed or a seabed above the start, a USBL without a
    transceiver, a date the magnetic model does not cover. Returns the context."""
    src = shown_path(suite_path)
    msrc = shown_path(mission_path)
    for name, spec in suite.sensors():
        if spec.rate > mission.rate * (1 + 1e-9):
            raise ConfigError(f"{src}: {name}.rate: {spec.rate:g} Hz is above the mission's "
                              f"{mission.rate:g} Hz (a sensor samples the truth)")
        if spec.offset > mission.duration:
            raise ConfigError(f"{src}: {name}.offset: {spec.offset:g} s is after the "
                              f"{mission.duration:g} s mission")
    for name, module in (("pressure", "gsw"), ("magnetometer", "pygeomag")):
        if getattr(suite, name) is not None and importlib.util.find_spec(module) is None:
            raise ConfigError(f"{src}: {name}: needs the Python package {module} "
                              "(pip install 'uuvgen[sensors]')")
    ctx = context(mission, mission_path)
    if suite.dvl is not None:
        if ctx.seabed is None:
            raise ConfigError(f"{msrc}: seabed: required key is missing (the suite {src} has a "
                              "DVL; give seabed: {depth: ...} or {grid: ...})")
        z = float(ctx.seabed.depth_at(np.array([mission.start.lat]), np.array([mission.start.lon]))[0])
        if not z > mission.start.depth:
            raise ConfigError(f"{msrc}: seabed: the seabed at the start ({z:g} m) is not below the "
                              f"vehicle's start depth ({mission.start.depth:g} m)")
    if suite.usbl is not None and ctx.usbl_site is None:
        raise ConfigError(f"{msrc}: acoustics.usbl: required key is missing (the suite {src} has "
                          "a USBL; give the transceiver's lat, lon or a ship track)")
    if suite.lbl is not None and not ctx.lbl_sites:
        raise ConfigError(f"{msrc}: acoustics.lbl: required key is missing (the suite {src} has "
                          "an LBL; give the transponders as a list of lat, lon, depth)")
    if suite.magnetometer is not None:
        from uuvgen.sensors.magnetometer import check_date

        why = check_date(ctx.year)
        if why is not None:
            raise ConfigError(f"{msrc}: date: {why}")
    return ctx


def rows_needed(suite: SensorSuite, ctx: Context) -> dict[str, np.ndarray]:
    """Truth rows each sensor samples."""
    t_end = (ctx.n_rows - 1) * ctx.dt
    return {name: schedule(spec.rate, spec.offset, t_end, ctx.dt, ctx.n_rows)
            for name, spec in suite.sensors()}


def simulate(suite: SensorSuite, truth: TruthRows, ctx: Context,
             rows: dict[str, np.ndarray] | None = None) -> dict[str, SensorRecord]:
    """Every sensor of ``suite`` from the truth rows (which hold every row a sensor needs)."""
    rows = rows_needed(suite, ctx) if rows is None else rows
    out = {}
    for name, spec in suite.sensors():
        with np.errstate(invalid="ignore"):
            out[name] = _module(name).simulate(name, spec, truth.take(rows[name]), ctx)
    return out


class Collector:
    """Gathers the truth rows a suite needs while synthesis streams them (``generate_to_file``)."""

    def __init__(self, suite: SensorSuite, ctx: Context, current_n=None):
        self.suite, self.ctx = suite, ctx
        self.rows_by_sensor = rows_needed(suite, ctx)
        parts = list(self.rows_by_sensor.values())
        self.rows = np.unique(np.concatenate(parts)) if parts else np.zeros(0, np.int64)
        k = len(self.rows)
        self._blocks: dict[str, np.ndarray] = {f: np.zeros((k, 3)) for f in
                                               ("att", "vel_n", "rate_b", "vel_b")}

    def take(self, first: int, att, vel_n, rate_b, vel_b) -> None:
        lo = np.searchsorted(self.rows, first)
        hi = np.searchsorted(self.rows, first + len(att))
        if hi <= lo:
            return
        local = self.rows[lo:hi] - first
        for name, block in (("att", att), ("vel_n", vel_n), ("rate_b", rate_b), ("vel_b", vel_b)):
            self._blocks[name][lo:hi] = np.asarray(block)[local]

    def finish(self, t, lat, lon, depth, current_n=None) -> dict[str, SensorRecord]:
        r = self.rows
        cur = np.zeros((len(r), 3)) if current_n is None else np.asarray(current_n)[r]
        truth = TruthRows(r, np.asarray(t)[r], np.asarray(lat)[r], np.asarray(lon)[r],
                          np.asarray(depth)[r], self._blocks["att"], self._blocks["vel_n"],
                          self._blocks["vel_b"], self._blocks["rate_b"], cur)
        return simulate(self.suite, truth, self.ctx, self.rows_by_sensor)


def truth_rows(nav, rows: np.ndarray | None = None) -> TruthRows:
    """TruthRows of a ``uuvgen.data.Nav`` (all rows, or ``rows``)."""
    r = np.arange(len(nav.t)) if rows is None else np.asarray(rows)
    cur = nav.current_n[r] if nav.current_n is not None else np.zeros((len(r), 3))
    vel_b = nav.vel_b[r] if nav.vel_b is not None else np.zeros((len(r), 3))
    return TruthRows(r, nav.t[r], nav.lat[r], nav.lon[r], nav.depth[r], nav.att[r], nav.vel_n[r],
                     vel_b, nav.rate_b[r], cur)


def simulate_trajectory(inputs: Any, traj) -> dict[str, SensorRecord]:
    """The suite of ``inputs`` on a generated trajectory (empty without a suite)."""
    suite = getattr(inputs, "sensors", None)
    if suite is None:
        return {}
    ctx = check_suite(suite, inputs.mission, inputs.sensors_path, inputs.mission_path)
    return simulate(suite, truth_rows(traj.nav), ctx)
