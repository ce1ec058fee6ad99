"""The output of ``uuvgen navigate``: a ``trajectory`` artefact whose ``/nav`` is the
filter's estimate at every IMU sample (so ``evaluate``, ``plot``, ``export`` and ``info``
take it like any run), plus a ``/navigation`` group:

    /navigation/epoch_t            (E,)      s       aiding epochs
    /navigation/sigma              (E, n)    SI      posterior std of each error state
    /navigation/gyro_bias          (E, 3)    rad/s   estimated gyro bias
    /navigation/accel_bias         (E, 3)    m/s^2   estimated accelerometer bias
    /navigation/nees               (E,)      1       when the input had truth
    /navigation/errors             (E, 9)    SI      estimate minus truth: phi, dv, dr
    /navigation/innovations/<sensor>/{t, residual, s_diag, nis, accepted}

The root attribute ``navigation_json`` holds the consistency report (``navigate.report``);
``state_names`` and ``state_units`` name the columns of ``sigma``.
"""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np


def write_navigation(path: str | os.PathLike, run, source_attrs: dict[str, Any],
                     source: str, force: bool = False) -> None:
    from uuvgen.io.artefact import NAV_DATASETS, _write_group, create_artefact, write_dataset
    from uuvgen.navigate.errorstate import STATE_NAMES, STATE_UNITS

    res = run.result
    n_base = run.inputs.noise.dim
    names = list(STATE_NAMES[:n_base]) + list(run.inputs.extra_states)
    units = list(STATE_UNITS[:n_base]) + ["1" if k.endswith("scale_factor") else
                                          "m/s" if k.endswith("beam_bias") else
                                          "rad" if k.startswith("magnet") else "m"
                                          for k in run.inputs.extra_states]
    keep = ("mission_name", "mission_yaml", "imu_yaml", "sensors_yaml", "vehicle_yaml",
            "gravity_model", "gravity_constant", "earth_rate", "earth_model", "dt", "rate_hz",
            "seed")
    attrs = {k: v for k, v in source_attrs.items() if k in keep}
    attrs.update({"model": "navigate", "navigation_source": source,
                  "navigation_json": json.dumps(run.report, default=float),
                  "state_names": ",".join(names), "state_units": ",".join(units)})
    with create_artefact(path, "trajectory", attrs, force=force) as f:
        _write_group(f, "nav", run.estimate, NAV_DATASETS)
        g = f.create_group("navigation")
        write_dataset(g, "epoch_t", res.epoch_t, "s")
        write_dataset(g, "sigma", res.sigma, "SI (see state_units)")
        write_dataset(g, "gyro_bias", res.gyro_bias, "rad/s")
        write_dataset(g, "accel_bias", res.accel_bias, "m/s^2")
        if run.errors is not None:
            from uuvgen.navigate.consistency import nees

            write_dataset(g, "errors", run.errors, "rad, m/s, m")
            write_dataset(g, "nees", nees(run.errors, res.covariance_nav), "1")
        inn = g.create_group("innovations")
        for name, rec in res.innovations.items():
            s = inn.create_group(name)
            m = rec.dim
            write_dataset(s, "t", np.asarray(rec.t, float), "s")
            write_dataset(s, "residual", np.asarray(rec.residual, float).reshape(-1, m), "SI")
            write_dataset(s, "s_diag", np.asarray(rec.s_diag, float).reshape(-1, m), "SI^2")
            write_dataset(s, "nis", np.asarray(rec.nis, float), "1")
            write_dataset(s, "accepted", np.asarray(rec.accepted, np.uint8), "1")
