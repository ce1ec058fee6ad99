"""Aiding-sensor errors recovered from long runs: white-noise levels, biases and scale
factors within 5 %, dropout and outlier rates within their binomial bounds (4 sigma)."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("gsw", reason="the sensors extra (gsw) is not installed: pip install 'uuvgen[sensors]'")
pytest.importorskip("pygeomag", reason="the sensors extra (pygeomag) is not installed")

from uuvgen.config.sensors import Seabed, SensorSuite, UsblSite  # noqa: E402
from uuvgen.sensors import Context, simulate  # noqa: E402
from uuvgen.sensors.common import TruthRows  # noqa: E402
from uuvgen.sensors.seabed import SeabedModel  # noqa: E402

N = 200_000
DT = 0.01
LAT0, LON0 = math.radians(30.0), math.radians(120.0)


def synthetic_truth(n=N, depth=20.0):
    """A vehicle weaving at 1-2 m/s with rolling, pitching and yawing attitude."""
    t = np.arange(n) * DT
    w = 2 * np.pi / 97.0
    att = np.stack([0.1 * np.sin(w * t), 0.2 * np.sin(0.7 * w * t), np.mod(0.3 * t, 2 * np.pi)], -1)
    vel_b = np.stack([1.5 + 0.5 * np.sin(1.3 * w * t), 0.2 * np.cos(w * t), 0.1 * np.sin(2 * w * t)], -1)
    from uuvgen.nav.rotation import dcm_nb

    vel_n = np.einsum("kij,kj->ki", dcm_nb(att), vel_b)
    rate_b = np.stack([0.02 * np.cos(w * t), 0.03 * np.sin(w * t), np.full(n, 0.3)], -1)
    return TruthRows(np.arange(n), t, LAT0 + 1e-7 * np.sin(w * t), LON0 + 1e-7 * np.cos(w * t),
                     depth + 2.0 * np.sin(0.5 * w * t), att, vel_n, vel_b, rate_b, np.zeros((n, 3)))


def ctx(n=N, seabed_depth=50.0, usbl=None, seed=11):
    seabed = SeabedModel(Seabed.model_validate({"depth": f"{seabed_depth} m"}), LAT0, LON0)
    return Context(seed, 0.0, DT, n, seabed, usbl, 2026.0)


def suite(**sensors):
    return SensorSuite.model_validate({"schema_version": 1, **sensors})


def within(got, want, rel=0.05):
    assert abs(got - want) <= rel * abs(want), (got, want)


def binomial_ok(count, n, p):
    assert abs(count - n * p) <= 4 * math.sqrt(n * p * (1 - p)), (count, n * p)


def test_dvl_beam_noise_bias_scale_factor_and_dropouts():
    s = suite(dvl={"rate": "100 Hz", "beam_noise": "0.004 m/s", "beam_bias": "0.002 m/s",
                   "scale_factor": "0.5 %", "beam_dropout_probability": 0.02,
                   "lever_arm": ["0.5 m", "0 m", "0.2 m"], "misalignment": ["0 deg", "0 deg", "45 deg"],
                   "altitude_noise": "0.05 m"})
    rec = simulate(s, synthetic_truth(), ctx())["dvl"]
    valid = rec["beam_valid"].astype(bool)
    binomial_ok(int((~valid).sum()), valid.size, 0.02)
    x, y = rec["beams_true"][valid], rec["beams"][valid]
    slope, intercept = np.polyfit(x, y, 1)
    within(slope - 1.0, 0.005)
    within(intercept, 0.002)
    within(float(np.std(y - (slope * x + intercept))), 0.004)
    within(float(np.nanstd(rec["altitude"] - rec["altitude_true"])), 0.05)
    # velocity from >= 3 beams; fewer give none
    few = rec["valid_beams"] < 3
    assert np.isnan(rec["vel"][few]).all() and np.isfinite(rec["vel"][~few]).all()
    # the 4-beam least-squares solution's noise: sigma^2 (B^T B)^-1 (x, y: 1/(2 sin^2 a))
    four = rec["valid_beams"] == 4
    e = rec["vel"][four] - (1.005 * rec["vel_true"][four])
    a = math.radians(30)
    want_xy = 0.004 / math.sqrt(2 * math.sin(a) ** 2)
    within(float(np.std(e[:, 0])), want_xy)
    within(float(np.std(e[:, 2])), 0.004 / math.sqrt(4 * math.cos(a) ** 2))
    # a beam bias beta adds beta / cos a on z (the sum of the four beams)
    within(float(np.mean(e[:, 2])), 0.002 / math.cos(a))


def test_pressure_bias_and_noise():
    s = suite(pressure={"rate": "100 Hz", "bias": "0.05 dbar", "noise": "0.01 dbar",
                        "resolution": "0.001 dbar"})
    rec = simulate(s, synthetic_truth(), ctx())["pressure"]
    e = rec["pressure"] - rec["pressure_true"]
    within(float(e.mean()), 0.05)
    within(float(e.std()), math.sqrt(0.01 ** 2 + 0.001 ** 2 / 12))
    np.testing.assert_allclose(np.rint(rec["pressure"] / 0.001) * 0.001, rec["pressure"], atol=1e-9)


def test_gnss_horizontal_and_vertical_noise():
    s = suite(gnss={"rate": "100 Hz", "horizontal_noise": "1.5 m", "vertical_noise": "3 m",
                    "max_depth": "100 m"})
    rec = simulate(s, synthetic_truth(), ctx())["gnss"]
    assert rec["fix"].all()
    from uuvgen.nav.earth import radii

    r_m, r_n = radii(rec["lat_true"])
    h = rec["height_true"]
    north = (rec["lat"] - rec["lat_true"]) * (r_m + h)
    east = (rec["lon"] - rec["lon_true"]) * (r_n + h) * np.cos(rec["lat_true"])
    within(float(north.std()), 1.5)
    within(float(east.std()), 1.5)
    within(float((rec["height"] - h).std()), 3.0)
    assert abs(float(np.corrcoef(north, east)[0, 1])) < 0.02


def test_usbl_range_dependent_noise_dropouts_and_outliers():
    site = UsblSite.model_validate({"lat": "29.99 deg", "lon": "120 deg"})  # ~1.1 km south
    s = suite(usbl={"rate": "100 Hz", "range_noise": "0.5 %", "noise_floor": "0.5 m",
                    "dropout_probability": 0.05, "outlier_probability": 0.02,
                    "outlier_noise": "30 m", "max_range": "5000 m"})
    rec = simulate(s, synthetic_truth(), ctx(usbl=site))["usbl"]
    n = len(rec["t"])
    valid = rec["valid"].astype(bool)
    binomial_ok(int((~valid).sum()), n, 0.05)
    outlier = rec["outlier"].astype(bool)
    binomial_ok(int(outlier.sum()), int(valid.sum()), 0.02)
    good = valid & ~outlier
    depth_err = (rec["depth"] - rec["depth_true"])[good] / rec["sigma"][good]
    within(float(depth_err.std()), 1.0)
    within(float(rec["sigma"].mean()), 0.005 * float(rec["range_true"].mean()) + 0.5, rel=1e-9)
    bad = (rec["depth"] - rec["depth_true"])[outlier]
    within(float(bad.std()), math.sqrt(30.0 ** 2 + float(np.mean(rec["sigma"][outlier] ** 2))))


def test_lbl_range_noise_and_dropouts():
    from dataclasses import replace

    from uuvgen.config.sensors import Site

    sites = tuple(Site.model_validate({"lat": f"{la} deg", "lon": "120 deg", "depth": "100 m"})
                  for la in (29.995, 30.004))
    s = suite(lbl={"rate": "100 Hz", "range_noise": "0.2 m", "dropout_probability": 0.1})
    rec = simulate(s, synthetic_truth(), replace(ctx(), lbl_sites=sites))["lbl"]
    valid = rec["valid"].astype(bool)
    binomial_ok(int((~valid).sum()), valid.size, 0.1)
    e = (rec["range"] - rec["range_true"])[valid]
    within(float(e.std()), 0.2)
    assert abs(float(e.mean())) < 4 * 0.2 / math.sqrt(e.size)


def test_magnetometer_hard_soft_iron_and_noise():
    soft = [[1.02, 0.01, 0.0], [0.01, 0.97, 0.005], [0.0, 0.005, 1.01]]
    s = suite(magnetometer={"rate": "100 Hz", "hard_iron": ["300 nT", "-200 nT", "150 nT"],
                            "soft_iron": soft, "noise": "80 nT"})
    rec = simulate(s, synthetic_truth(n=60_000), ctx(n=60_000))["magnetometer"]
    x, y = rec["field_true"] * 1e9, rec["field"] * 1e9
    design = np.column_stack([x, np.ones(len(x))])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    np.testing.assert_allclose(coef[:3].T, soft, atol=2e-3)
    for j, h in enumerate((300.0, -200.0, 150.0)):
        within(float(coef[3, j]), h, rel=0.1)  # hard iron: the intercept of a 50 uT field
    resid = y - design @ coef
    for j in range(3):
        within(float(resid[:, j].std()), 80.0)
