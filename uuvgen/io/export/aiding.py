"""Exports of the aiding sensors (``/aiding/<sensor>``): a CSV per sensor, and ROS 2 bag topics.

Both read the sensors from the source artefact and keep the samples whose validity time
``t_valid`` lies in the exported window.

CSV (``csv`` format, beside ``truth.csv``): ``aiding_<sensor>.csv``, one row per sample,
one column per dataset column, units in the headers; angles (rad in the artefact) in
degrees, as every CSV export; NaN where the sensor gave nothing.

ROS 2 topics (``rosbag`` format; header.stamp = the sensor's time stamp ``t``):

================== ============================================= ===============================
topic              type                                          content
================== ============================================= ===============================
``/dvl/twist``     ``geometry_msgs/TwistWithCovarianceStamped``  bottom-track velocity with lock,
                                                                 frame ``dvl``; covariance of
                                                                 the 4-beam solution
``/dvl/altitude``  ``sensor_msgs/Range``                         altitude with lock
``/pressure``      ``sensor_msgs/FluidPressure``                 absolute pressure, Pa
``/gnss/fix``      ``sensor_msgs/NavSatFix``                     fixes only (at the surface)
``/usbl/fix``      ``sensor_msgs/NavSatFix``                     valid fixes only
``/mag``           ``sensor_msgs/MagneticField``                 field, T, frame ``magnetometer``
================== ============================================= ===============================

USBL as a NavSatFix, not a PoseWithCovarianceStamped: a USBL fix is a geodetic position of
the vehicle with a covariance and no attitude, exactly what NavSatFix carries (deg, deg,
ellipsoidal height; ENU covariance), without inventing a local frame or an orientation;
robot_localization's navsat_transform takes it as it takes GNSS. Its ``altitude`` is -depth.

Frames: with ``enu`` (REP-103 FLU body) the sensor frames ``dvl`` and ``magnetometer`` are the
sensors' FRD frames turned 180 deg about x (y and z negated); with ``ned`` they are FRD as in
the artefact (``dvl_frd``, ``magnetometer_frd``).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

DVL_T = "geometry_msgs/msg/TwistWithCovarianceStamped"
RANGE_T = "sensor_msgs/msg/Range"
PRESSURE_T = "sensor_msgs/msg/FluidPressure"
FIX_T = "sensor_msgs/msg/NavSatFix"
MAG_T = "sensor_msgs/msg/MagneticField"
PA_PER_DBAR = 1e4


def _in_window(rec: dict, window: tuple[float, float]) -> np.ndarray:
    tv = np.asarray(rec.get("t_valid", rec["t"]), float)
    return (tv >= window[0] - 1e-9) & (tv <= window[1] + 1e-9)


def _records(source) -> dict:
    from uuvgen.io.aiding import read_aiding

    return read_aiding(source) if source else {}


# -- CSV ---------------------------------------------------------------------------------

def write_csv(source, out_dir: Path, window: tuple[float, float]) -> tuple[list[str], dict[str, int]]:
    """``aiding_<sensor>.csv`` in ``out_dir`` for each sensor of ``source``; returns (files, counts)."""
    files, counts = [], {}
    for name, rec in _records(source).items():
        keep = _in_window(rec, window)
        header, cols = [], []
        order = [d for d in ("t", "t_valid") if d in rec["units"]] + \
            [d for d in rec["units"] if d not in ("t", "t_valid")]
        for ds in order:
            units = rec["units"][ds]
            a = np.asarray(rec[ds])[keep]
            scale, unit = (180.0 / math.pi, "deg") if units == "rad" else (1.0, units)
            a2 = a.reshape(len(a), -1).astype(float) * scale
            names = _column_names(rec, ds, a2.shape[1])
            for j, col in enumerate(names):
                header.append(f"{col} ({unit})")
                cols.append(a2[:, j])
        path = out_dir / f"aiding_{name}.csv"
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for row in zip(*cols, strict=True):
                w.writerow([repr(float(x)) for x in row])
        files.append(path.name)
        counts[f"aiding_{name}"] = int(keep.sum())
    return files, counts


def _column_names(rec: dict, ds: str, n: int) -> list[str]:
    """``ds`` for a 1-D dataset, ``ds_<column>`` (the dataset's ``columns``) otherwise."""
    if n == 1 and np.ndim(rec[ds]) == 1:
        return [ds]
    labels = rec.get("columns", {}).get(ds)
    if not labels or len(labels) != n:
        labels = [str(i + 1) for i in range(n)]
    return [f"{ds}_{c}" for c in labels]


# -- ROS 2 -------------------------------------------------------------------------------

def write_ros(writer, ts, source, window: tuple[float, float], frame: str) -> dict[str, int]:
    """Add the aiding topics of ``source`` to the open rosbags ``writer``; returns counts."""
    counts: dict[str, int] = {}
    recs = _records(source)
    flip = np.array([1.0, -1.0, -1.0]) if frame == "enu" else np.ones(3)
    suffix = "" if frame == "enu" else "_frd"
    T = ts.types

    def header(t_s: float, frame_id: str):
        ns = int(round(t_s * 1e9))
        return ns, T["std_msgs/msg/Header"](
            stamp=T["builtin_interfaces/msg/Time"](sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000),
            frame_id=frame_id)

    def emit(topic, typ, msgs):
        if not msgs:
            return
        conn = writer.add_connection(topic, typ, typestore=ts)
        for ns, msg in msgs:
            writer.write(conn, ns, ts.serialize_cdr(msg, typ))
        counts[topic] = len(msgs)

    for name, rec in recs.items():
        kind = rec["attrs"].get("kind", name)
        keep = np.flatnonzero(_in_window(rec, window))
        t = np.asarray(rec["t"], float)
        msgs = []
        if kind == "dvl":
            spec = _spec(rec)
            sigma = float(spec.get("beam_noise", 0.0))
            a = float(rec["attrs"].get("beam_angle_rad", math.radians(30)))
            var = np.array([sigma**2 / (2 * math.sin(a) ** 2)] * 2 + [sigma**2 / (4 * math.cos(a) ** 2)])
            cov = np.zeros(36)
            cov[[0, 7, 14]] = var
            cov[[21, 28, 35]] = -1.0  # no angular velocity
            alt_msgs = []
            for k in keep:
                if not rec["bottom_lock"][k]:
                    continue
                v = rec["vel"][k] * flip
                ns, h = header(t[k], f"dvl{suffix}")
                V3 = T["geometry_msgs/msg/Vector3"]
                msgs.append((ns, T[DVL_T](header=h, twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=T["geometry_msgs/msg/Twist"](linear=V3(x=float(v[0]), y=float(v[1]), z=float(v[2])),
                                                       angular=V3(x=0.0, y=0.0, z=0.0)),
                    covariance=cov))))
                alt_msgs.append((ns, T[RANGE_T](
                    header=h, radiation_type=0, field_of_view=float(2 * a),
                    min_range=float(spec.get("min_altitude", 0.0)),
                    max_range=float(spec.get("max_altitude", 0.0)), range=float(rec["altitude"][k]),
                    **_range_variance(T))))
            emit("/dvl/twist", DVL_T, msgs)
            emit("/dvl/altitude", RANGE_T, alt_msgs)
        elif kind == "pressure":
            noise = float(_spec(rec).get("noise", 0.0))
            for k in keep:
                ns, h = header(t[k], "pressure")
                msgs.append((ns, T[PRESSURE_T](header=h, fluid_pressure=float(rec["pressure"][k]) * PA_PER_DBAR,
                                                variance=noise**2)))
            emit("/pressure", PRESSURE_T, msgs)
        elif kind in ("gnss", "usbl"):
            ok = rec["fix"] if kind == "gnss" else rec["valid"]
            spec = _spec(rec)
            for k in keep:
                if not ok[k]:
                    continue
                if kind == "gnss":
                    hv, vv = float(spec.get("horizontal_noise", 0.0)) ** 2, float(spec.get("vertical_noise", 0.0)) ** 2
                    alt = float(rec["height"][k])
                else:
                    hv = vv = float(rec["sigma"][k]) ** 2
                    alt = -float(rec["depth"][k])
                ns, h = header(t[k], kind)
                msgs.append((ns, T[FIX_T](
                    header=h, status=T["sensor_msgs/msg/NavSatStatus"](status=0, service=1 if kind == "gnss" else 0),
                    latitude=math.degrees(float(rec["lat"][k])), longitude=math.degrees(float(rec["lon"][k])),
                    altitude=alt, position_covariance=np.diag([hv, hv, vv]).reshape(9),
                    position_covariance_type=2)))
            emit(f"/{kind}/fix", FIX_T, msgs)
        elif kind == "magnetometer":
            noise = float(_spec(rec).get("noise", 0.0))
            cov = np.diag([noise**2] * 3).reshape(9)
            for k in keep:
                m = rec["field"][k] * flip
                ns, h = header(t[k], f"magnetometer{suffix}")
                V3 = T["geometry_msgs/msg/Vector3"]
                msgs.append((ns, T[MAG_T](header=h, magnetic_field=V3(x=float(m[0]), y=float(m[1]), z=float(m[2])),
                                           magnetic_field_covariance=cov)))
            emit("/mag", MAG_T, msgs)
    return counts


def _range_variance(T) -> dict:
    """``variance`` exists in sensor_msgs/Range from ROS 2 Jazzy on; Humble has none."""
    fields = getattr(T[RANGE_T], "__dataclass_fields__", {})
    return {"variance": 0.0} if "variance" in fields else {}


def _spec(rec: dict) -> dict:
    """The sensor's spec in SI floats (from ``spec_json``: "0.004 m/s" -> 0.004)."""
    import json

    text = rec["attrs"].get("spec_json")
    out: dict[str, float] = {}
    if not isinstance(text, str):
        return out
    for k, v in json.loads(text).items():
        if isinstance(v, str):
            try:
                out[k] = float(v.split()[0])
            except (ValueError, IndexError):
                continue
        elif isinstance(v, int | float):
            out[k] = float(v)
    return out
