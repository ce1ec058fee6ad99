"""``uuvgen navigate``: the reference INS/DVL/depth/USBL/GNSS/compass filter.

An error-state extended Kalman filter with feedback (``filter``) around the project's
strapdown INS, its error model in ``errorstate``, its measurement models in
``measurements``, its noise from the run's own specs (``setup``), and its self-assessment
against the truth (``consistency``). Library use::

    from uuvgen.navigate import navigate
    run = navigate("run.h5")                    # every aiding sensor in the artefact
    run.report["nees"], run.report["nis"]["dvl"]
    run.estimate                                # a Nav: lat, lon, depth, att, vel_n
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.data import Nav, Trajectory
from uuvgen.errors import InputError
from uuvgen.nav import earth

__all__ = ["NavigationRun", "navigate", "navigate_trajectory"]


@dataclass
class NavigationRun:
    estimate: Nav
    result: Any            # filter.FilterResult
    inputs: Any            # setup.FilterInputs
    errors: np.ndarray | None     # (epochs, 9) estimate minus truth at the epochs
    errors_all: np.ndarray | None  # (M+1, 9) at every IMU sample
    report: dict


def _initial_state(nav: Nav, p0_sigma: np.ndarray, initial_error: str, seed: int,
                   initial_dx: np.ndarray | None = None):
    """The filter's start: the truth's first row, plus an error drawn from the prior
    (``initial_error='drawn'``, seeded), the error ``initial_dx`` (``'given'``: phi, dv,
    dr north/east/down; SI) or none."""
    lat, lon, depth = float(nav.lat[0]), float(nav.lon[0]), float(nav.depth[0])
    att, vel = np.array(nav.att[0], float), np.array(nav.vel_n[0], float)
    if initial_error == "none":
        return (lat, lon, depth, att, vel), np.zeros(9)
    if initial_error == "given" and initial_dx is not None and np.shape(initial_dx) == (9,):
        dx = np.asarray(initial_dx, float)
    elif initial_error != "drawn":
        raise InputError(f"initial_error must be 'none', 'drawn' or 'given' with a 9-element "
                         f"initial_dx (got {initial_error!r})")
    else:
        dx = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(7, 1))) \
            .standard_normal(9) * p0_sigma[:9]
    from uuvgen.nav.rotation import dcm_nb, euler_from_dcm
    from uuvgen.navigate.errorstate import skew

    c = (np.eye(3) - skew(dx[0:3])) @ dcm_nb(att)
    u, _, vt = np.linalg.svd(c)
    att = euler_from_dcm(u @ vt)
    r_m, r_n = earth.radii(lat)
    h = -depth
    lat += dx[6] / (float(r_m) + h)
    lon += dx[7] / ((float(r_n) + h) * np.cos(lat))
    return (lat, lon, depth + dx[8], att, vel + dx[3:6]), dx


def navigate_trajectory(traj: Trajectory, aiding_groups: dict, source: str = "run",
                        use: list[str] | None = None, usbl_gate: bool = True,
                        gate_probability: float = 0.9999, initial_error: str = "none",
                        seed: int | None = None, p0: dict | None = None,
                        initial_dx: np.ndarray | None = None) -> NavigationRun:
    """Run the filter on a trajectory's measured IMU and its aiding (see module doc).
    ``initial_error='given'`` starts it from the error ``initial_dx`` (``uuvgen batch``)."""
    from uuvgen.navigate import consistency as cons
    from uuvgen.navigate.filter import run
    from uuvgen.navigate.setup import filter_inputs

    if traj.imu is None:
        raise InputError(f"{source}: has no /imu group: navigate needs the IMU increments")
    if not aiding_groups:
        raise InputError(f"{source}: has no /aiding group: navigate needs aiding sensors "
                         "(generate the run with a sensor suite: mission key 'sensors')")
    inputs = filter_inputs(traj, aiding_groups, use, source, usbl_gate, p0)
    if not inputs.aiding:
        raise InputError(f"{source}: the aiding sensors named hold no usable measurement")
    nav, imu = traj.nav, traj.imu
    seed = int(traj.attrs.get("seed", 0)) if seed is None else seed
    init, dx0 = _initial_state(nav, inputs.p0_sigma, initial_error, seed, initial_dx)
    t0 = float(nav.t[0])
    wall = time.perf_counter()
    res = run(imu.dtheta, imu.dv, traj.dt, t0, init, inputs.p0_sigma, inputs.noise,
              inputs.aiding, traj.gravity_model or "constant",
              earth.G_PAPER if traj.gravity_constant is None else traj.gravity_constant,
              gate_probability, inputs.extra_states, inputs.extra_noise)
    wall = time.perf_counter() - wall
    estimate = Nav(t=res.t, lat=res.lat, lon=res.lon, depth=res.depth, att=res.att,
                   vel_n=res.vel_n)
    report: dict[str, Any] = {
        "states": res.dim, "epochs": int(len(res.epoch_t)), "wall_s": wall,
        "sensors": {a.name: {"kind": a.kind, "samples": int(len(a.t))} for a in inputs.aiding},
        "sensor_errors_estimated": res.extra, "unmodelled": inputs.unmodelled,
        "unused": inputs.unused,
        "initial_error": initial_error, "gate_probability": gate_probability,
        "usbl_gate": usbl_gate, "nis": {}}
    for name, rec in res.innovations.items():
        nis = np.asarray(rec.nis)
        acc = np.asarray(rec.accepted, bool)
        entry = cons.summary(nis[acc], rec.dim)
        entry["rejected"] = int((~acc).sum())
        if name in inputs.outliers:
            out = inputs.outliers[name]
            entry["injected_outliers"] = int(out.sum())
            entry["rejected_injected"] = int((~acc & out[: len(acc)]).sum())
        report["nis"][name] = entry
    errors = errors_all = None
    if len(nav.t) == len(res.t) and np.allclose(nav.t, res.t, atol=1e-6):
        errors_all = cons.error_states(estimate, nav, np.arange(len(nav.t)))
        errors = errors_all[res.epoch_index]
        report["nees"] = cons.summary(cons.nees(errors, res.covariance_nav), cons.NAV_DIM)
        report["drift"] = cons.drift(errors_all, nav)
    return NavigationRun(estimate, res, inputs, errors, errors_all, report)


def navigate(path: str | Path, **kwargs) -> NavigationRun:
    """Read a trajectory artefact (with /imu and /aiding) and run the filter on it."""
    from uuvgen.io.aiding import read_aiding
    from uuvgen.io.artefact import read_trajectory

    traj = read_trajectory(path)
    return navigate_trajectory(traj, read_aiding(path), source=str(path), **kwargs)
