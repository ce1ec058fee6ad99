"""The aiding sensors of a PSINS export: the arrays PSINS's SINS/GPS and SINS/DVL code reads.

Layouts (PSINS snapshot ``c1706f1``, "PSINS 2024.11.09"), one row per sample, time last::

    dvl       K x 4   [vR vF vU (m/s), t (s)]   bottom-track velocity over ground, with lock
    gps       K x 4   [lat lon (rad), hgt (m), t (s)]   GNSS fixes only
    usbl      K x 4   [lat lon (rad), hgt (m), t (s)]   valid USBL fixes (outliers included)
    baro      K x 2   [hgt (m), t (s)]          hgt = -depth from the pressure sensor

and ``<name>_true`` (the ``*_true`` twins on the same rows). Sources in PSINS:

- ``dvl``: ``base/plot/dvlplot.m`` ("dvl - [vb_right, vb_front, vb_up, t]"), the columns of
  ``base/base1/vn2vb.m`` (``vb = [vx, vy, vz, t]``, ``vb = Cnb'*vn``) and ``od2vb.m``
  (``[vR, vF, vU]``): RFU axes. The artefact's DVL velocity is in the DVL's own FRD axes;
  it is converted with ``frames.T_FRD_RFU`` (the avp/imu conversion) and otherwise kept in
  the DVL's frame: its mounting (``meta.aiding.<name>.lever_arm``, RFU, m, and ``C_b_s``, the
  3 x 3 matrix taking RFU body components to the sensor's RFU components) is PSINS's
  installation angle / lever arm to estimate or to apply, as its SINS/OD code does.
- ``gps``: the position form of ``base/plot/gpsplot.m`` ("[posGPS, tag, t]", the tag
  column absent) and of ``base/base1/gpssimu.m``'s ``[VE VN VU lat lon height t]`` without
  the velocity (uuvgen's GNSS gives positions only); ``demos/test_SINS_GPS_186.m`` and
  ``test_SINS_GPS_153.m`` read it as ``imugpssyn(imu(:,7), gps(:,end))``,
  ``posGPS = gps(kgps, end-3:end-1)'`` and ``zk = ins.pos - posGPS``.
- ``usbl``: a position fix like ``gps``. ``baro``: ``base/plot/baroplot.m`` ("barometer
  output in meter", ``baro(:,1)``, ``baro(:,end)``), PSINS's height (up).

Time column: in the measured arrays the sensor's time stamp ``t``, what the device reports
(its latency ``meta.aiding.<name>.latency`` included, and for the USBL the acoustic travel
time too); in the ``_true`` arrays the instant the value holds, uuvgen's ``t_valid``, so
``gps_true(:, 1:3)`` is the antenna's position at ``gps_true(:, 4)``. With zero latency the two
columns are equal (except the USBL's). Rows are those whose ``t_valid`` lies in the exported
window.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uuvgen.errors import InputError
from uuvgen.io.export import frames

#: uuvgen's sensor kind -> the PSINS variable
NAMES = {"dvl": "dvl", "gnss": "gps", "usbl": "usbl", "pressure": "baro"}
COLUMNS = {"dvl": "vR vF vU (m/s), t (s)", "gps": "lat lon (rad), hgt (m), t (s)",
           "usbl": "lat lon (rad), hgt (m), t (s)", "baro": "hgt (m), t (s)"}


def _rows(kind: str, rec: dict, suffix: str) -> tuple[np.ndarray, np.ndarray]:
    """(valid-row mask, K x n values without time) of one sensor."""
    if kind == "dvl":
        ok = np.asarray(rec["bottom_lock"]).astype(bool)
        vals = frames.apply(frames.T_FRD_RFU, np.asarray(rec["vel" + suffix], float))
    elif kind == "pressure":
        ok = np.isfinite(np.asarray(rec["depth"], float))
        vals = -np.asarray(rec["depth" + suffix], float).reshape(-1, 1)
    else:
        flag = "fix" if kind == "gnss" else "valid"
        ok = np.asarray(rec[flag]).astype(bool)
        hgt = rec["height" + suffix] if kind == "gnss" else -np.asarray(rec["depth" + suffix], float)
        vals = np.column_stack([rec["lat" + suffix], rec["lon" + suffix], hgt])
    return ok, np.asarray(vals, float)


def arrays(source: str | None, window: tuple[float, float]) -> tuple[dict[str, Any], dict[str, Any],
                                                                        dict[str, int]]:
    """({variable: array}, {variable: meta}, {variable: rows}) of the aiding sensors of the
    artefact ``source`` in ``window`` (t_valid, s); empty when it has none."""
    from uuvgen.io.aiding import read_aiding
    from uuvgen.io.export.aiding import _in_window

    out: dict[str, Any] = {}
    meta: dict[str, Any] = {}
    counts: dict[str, int] = {}
    recs = read_aiding(source) if source else {}
    for name, rec in recs.items():
        kind = str(rec["attrs"].get("kind", name))
        if kind not in NAMES:
            continue
        var = NAMES[kind]
        if var in out:   # a second sensor of a kind: its group name after the PSINS name
            var = f"{var}_{name}"
        try:
            ok, meas = _rows(kind, rec, "")
            _, true = _rows(kind, rec, "_true")
        except KeyError as exc:
            raise InputError(f"{source}: /aiding/{name}/{exc.args[0]} is missing (a {kind} sensor "
                             f"needs it for the PSINS {var!r} array)") from None
        if len(ok) != len(rec["t"]) or meas.shape != true.shape:
            raise InputError(f"{source}: /aiding/{name}: the {kind} datasets do not have one row "
                             f"per time stamp t (expected {len(rec['t'])} rows)")
        keep = ok & _in_window(rec, window)
        t = np.asarray(rec["t"], float)[keep].reshape(-1, 1)
        t_valid = np.asarray(rec.get("t_valid", rec["t"]), float)[keep].reshape(-1, 1)
        out[var] = np.hstack([meas[keep], t])
        out[var + "_true"] = np.hstack([true[keep], t_valid])
        lever = np.asarray(rec["attrs"].get("lever_arm_m", np.zeros(3)), float).reshape(3)
        m: dict[str, Any] = {"group": f"/aiding/{name}", "kind": kind, "columns": COLUMNS[var.split("_")[0]],
                             "latency": float(rec["attrs"].get("latency_s", 0.0)),
                             "lever_arm": frames.apply(frames.T_FRD_RFU, lever).reshape(3, 1)}
        if kind == "dvl":
            from uuvgen.sensors.common import euler_dcm

            c_s_b = euler_dcm(rec["attrs"].get("misalignment_rad", np.zeros(3)))  # C_s^b (FRD)
            t_ = frames.T_FRD_RFU
            m["C_b_s"] = t_ @ c_s_b.T @ t_.T                                   # RFU body -> RFU sensor
            m["frame"] = "the DVL's own axes, RFU; = body when its misalignment is zero"
        meta[var] = m
        counts[var] = int(keep.sum())
    return out, meta, counts
