"""From a trajectory artefact to the filter's inputs: process noise and the initial
uncertainty from the IMU spec the run was made with, measurement noise from the sensor
suite's spec (the artefact's ``imu_yaml`` and ``sensors_yaml``): no tuning per dataset.

How each spec figure enters the filter:

- IMU white noise (ARW, VRW) -> Q of phi and dv; bias random walks -> Q of the bias blocks;
  a Gauss-Markov bias instability (with its correlation time) -> its own state block;
  constant bias and turn-on repeatability -> the prior std of the constant bias block.
  Scale factor and misalignment of the IMU are not estimated (unmodelled; they are listed
  in the report).
- DVL: R = beam_noise^2 (B_v^T B_v)^-1 in DVL axes for the valid beams B_v of each sample
  (Janus geometry at the spec's beam angle); the scale factor is a state (prior std = the
  spec's figure), and so is the common beam bias b (prior std = the spec's figure): it shows
  as b pinv(B_v) 1, i.e. b / cos(beam angle) on the DVL z axis with four beams (0.6 mm/s for
  the REMUS suite), which unmodelled the filter reads as a pitch error of b / (u cos) (2e-4
  rad at 2.5 m/s: NEES 22 instead of 9 on missions/survey.yaml). Only bottom-lock
  samples are used; water track is not (it needs a current state).
- Pressure depth: the depth a user computes from the pressure; R from the pressure noise
  and the quantisation step (q^2 / 12), at 1 dbar = ``M_PER_DBAR`` m; its bias is a state.
- GNSS: horizontal and vertical noise of the spec; only samples with a fix.
- USBL: per-axis std = range_noise x slant range + floor, the slant range taken between the
  measured fix and the transceiver (no truth enters); the outlier flag is never read: the
  gate finds outliers, and the report compares what it rejected with what was injected.
- Magnetometer: the compass heading, with R from the field noise over the horizontal
  field; the uncompensated hard and soft iron give a heading error that changes slowly as
  the vehicle turns, modelled as a heading-bias state (prior std = the iron's worst-case
  heading error, random walk over ``IRON_CORRELATION_S``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import yaml

from uuvgen.errors import InputError
from uuvgen.navigate.errorstate import ProcessNoise
from uuvgen.navigate.filter import Aiding

M_PER_DBAR = 1e4 / (1025.0 * 9.80665)
"""Depth per decibar of sea pressure (m), seawater of 1025 kg/m^3 (TEOS-10 gives 0.99 to
1.00 m/dbar over the top 1000 m)."""
IRON_CORRELATION_S = 60.0
ERROR_FREE_FLOOR = 1e-6
"""Smallest measurement std used (in the measurement's SI unit): an error-free sensor is
still given a finite R so the innovation covariance stays invertible."""

DEFAULT_P0 = {"roll_pitch_rad": math.radians(0.05), "heading_rad": math.radians(0.5),
              "velocity_mps": 0.05, "horizontal_m": 2.0, "depth_m": 0.5}
"""Initial uncertainty of the navigation states (1 sigma), the alignment a UUV has at the
start of a dive: level from the accelerometers, heading from a compass or GNSS, position
from GNSS at the surface."""

PRIOR_UNITS = {"roll_pitch": ("roll_pitch_rad", "rad"), "heading": ("heading_rad", "rad"),
               "velocity": ("velocity_mps", "m/s"), "horizontal": ("horizontal_m", "m"),
               "depth": ("depth_m", "m")}
"""The names ``parse_prior`` takes, the DEFAULT_P0 key each sets and its SI unit."""


def parse_prior(text: str) -> dict[str, float]:
    """``"heading=2 deg, horizontal=5 m"`` -> DEFAULT_P0 overrides (SI). Names: roll_pitch,
    heading, velocity, horizontal, depth; each value a quantity with units. ValueError names
    what is wrong."""
    from uuvgen.config.units import parse_quantity

    out: dict[str, float] = {}
    for item in filter(None, (x.strip() for x in text.split(","))):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or name not in PRIOR_UNITS:
            raise ValueError(f"expected NAME=VALUE with NAME one of {', '.join(PRIOR_UNITS)} "
                             f"(got {item!r})")
        key, unit = PRIOR_UNITS[name]
        v = parse_quantity(value.strip(), unit)
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive {unit} quantity (got {value.strip()!r})")
        out[key] = v
    return out


SENSOR_KINDS = ("dvl", "pressure", "gnss", "usbl", "magnetometer")
ALIASES = {"depth": "pressure", "compass": "magnetometer", "mag": "magnetometer", "gps": "gnss"}
"""Names ``--aiding`` also takes for a sensor kind (``--aiding dvl,depth``)."""


def _resolve(name: str, groups: dict) -> str | None:
    """The /aiding group a name means: the group itself, else the one group of that kind
    (or of the kind an alias names)."""
    if name in groups:
        return name
    kind = ALIASES.get(name, name)
    hits = [g for g, v in groups.items() if v.get("attrs", {}).get("kind", g) == kind]
    return hits[0] if len(hits) == 1 else None


@dataclass
class FilterInputs:
    noise: ProcessNoise
    p0_sigma: np.ndarray
    aiding: list[Aiding]
    extra_states: dict[str, float]
    extra_noise: dict[str, float]
    unmodelled: list[str] = field(default_factory=list)
    unused: list[str] = field(default_factory=list)
    outliers: dict[str, np.ndarray] = field(default_factory=dict)


def _spec(attrs: dict, key: str, what: str, path: str) -> dict:
    text = attrs.get(key)
    if not text:
        return {}
    try:
        return yaml.safe_load(text) or {}
    except yaml.YAMLError as exc:
        raise InputError(f"{path}: root attribute {key}: not the {what} YAML it should be "
                         f"({exc.__class__.__name__})") from None


def process_noise(imu_yaml: str | None) -> tuple[ProcessNoise, np.ndarray, list[str]]:
    """ProcessNoise and the prior std of the bias blocks from the run's IMU spec text."""
    from uuvgen.config.imu import ImuSpec
    from uuvgen.nav.errors import gauss_markov_sigma

    spec = ImuSpec.from_recorded(imu_yaml)
    g, a = spec.gyro, spec.accel
    arr = lambda v: np.asarray(v, float)  # noqa: E731
    tc_g = arr(g.correlation_time) if g.correlation_time is not None else np.zeros(3)
    tc_a = arr(a.correlation_time) if a.correlation_time is not None else np.zeros(3)
    gm_g = arr(gauss_markov_sigma(arr(g.bias_instability)))
    gm_a = arr(gauss_markov_sigma(arr(a.bias_instability)))
    tc_g = np.where(gm_g > 0, tc_g, 0.0)
    tc_a = np.where(gm_a > 0, tc_a, 0.0)
    noise = ProcessNoise(arw=arr(g.white_noise), vrw=arr(a.white_noise),
                         rrw=arr(g.bias_random_walk), arrw=arr(a.bias_random_walk),
                         gm_gyro=gm_g, gm_accel=gm_a, tc_gyro=tc_g, tc_accel=tc_a)
    floor_g, floor_a = 1e-12, 1e-9   # keeps P positive definite for an ideal IMU
    sd_g = np.maximum(np.hypot(arr(g.bias), arr(g.bias_repeatability)), floor_g)
    sd_a = np.maximum(np.hypot(arr(a.bias), arr(a.bias_repeatability)), floor_a)
    prior = [sd_g, sd_a]
    if noise.gauss_markov:
        prior += [np.maximum(gm_g, floor_g), np.maximum(gm_a, floor_a)]
    unmodelled = []
    for name, s in (("gyro", g), ("accel", a)):
        if np.any(arr(s.scale_factor) != 0):
            unmodelled.append(f"IMU {name} scale factor")
        if np.any(arr(s.misalignment) != 0):
            unmodelled.append(f"IMU {name} misalignment")
    return noise, np.concatenate(prior), unmodelled


def nav_prior(p0: dict | None = None) -> np.ndarray:
    p = {**DEFAULT_P0, **(p0 or {})}
    return np.array([p["roll_pitch_rad"]] * 2 + [p["heading_rad"]] + [p["velocity_mps"]] * 3
                    + [p["horizontal_m"]] * 2 + [p["depth_m"]])


def _dvl(name: str, spec, g: dict, out: FilterInputs) -> Aiding | None:
    from uuvgen.config.sensors import DvlSpec
    from uuvgen.sensors.common import euler_dcm
    from uuvgen.sensors.dvl import beam_matrix

    s = DvlSpec.model_validate(spec)
    lock = np.asarray(g["bottom_lock"]).astype(bool) & np.all(np.isfinite(g["vel"]), axis=1)
    mat = beam_matrix(s.beam_angle)
    valid = np.asarray(g["beam_valid"]).astype(bool)
    sd = max(s.beam_noise, ERROR_FREE_FLOOR)
    n = int(lock.sum())
    cov = np.empty((n, 3, 3))
    bias_dir = np.empty((n, 3))
    for i, row in enumerate(valid[lock]):
        b = mat[row]
        cov[i] = sd ** 2 * np.linalg.inv(b.T @ b)
        bias_dir[i] = np.linalg.pinv(b) @ np.ones(int(row.sum()))
    if s.scale_factor:
        out.extra_states[f"{name}.scale_factor"] = abs(s.scale_factor)
    if s.beam_bias:
        out.extra_states[f"{name}.beam_bias"] = abs(s.beam_bias)
    t, tv = np.asarray(g["t"]), np.asarray(g.get("t_valid", g["t"]))
    return Aiding(name, "dvl", t[lock], tv[lock], np.asarray(g["vel"])[lock], cov,
                  lever_b=np.asarray(s.lever_arm), mount=euler_dcm(s.misalignment).T,
                  bias_direction=bias_dir)


def _pressure(name: str, spec, g: dict, out: FilterInputs) -> Aiding:
    from uuvgen.config.sensors import PressureSpec

    s = PressureSpec.model_validate(spec)
    var = (s.noise / 1e4 * M_PER_DBAR) ** 2 + (s.resolution / 1e4 * M_PER_DBAR) ** 2 / 12.0
    var = max(var, ERROR_FREE_FLOOR ** 2)
    if s.bias:
        out.extra_states[f"{name}.bias"] = abs(s.bias) / 1e4 * M_PER_DBAR
    ok = np.isfinite(g["depth"])
    t, tv = np.asarray(g["t"]), np.asarray(g.get("t_valid", g["t"]))
    return Aiding(name, "depth", t[ok], tv[ok], np.asarray(g["depth"])[ok], np.array([[var]]),
                  lever_b=np.asarray(s.lever_arm))


def _gnss(name: str, spec, g: dict, out: FilterInputs) -> Aiding:
    from uuvgen.config.sensors import GnssSpec

    s = GnssSpec.model_validate(spec)
    ok = np.asarray(g["fix"]).astype(bool) & np.isfinite(g["lat"])
    cov = np.diag([max(s.horizontal_noise, ERROR_FREE_FLOOR) ** 2] * 2
                  + [max(s.vertical_noise, ERROR_FREE_FLOOR) ** 2])
    z = np.column_stack([g["lat"], g["lon"], -np.asarray(g["height"])])[ok]
    t, tv = np.asarray(g["t"]), np.asarray(g.get("t_valid", g["t"]))
    return Aiding(name, "fix", t[ok], tv[ok], z, cov, lever_b=np.asarray(s.lever_arm))


def _usbl(name: str, spec, g: dict, out: FilterInputs, gate: bool) -> Aiding:
    from uuvgen.config.sensors import UsblSpec
    from uuvgen.sensors.usbl import slant_range

    s = UsblSpec.model_validate(spec)
    ok = np.asarray(g["valid"]).astype(bool) & np.isfinite(g["lat"])
    z = np.column_stack([g["lat"], g["lon"], g["depth"]])
    r = slant_range(z[:, 0], z[:, 1], z[:, 2], np.asarray(g["transceiver_lat"]),
                    np.asarray(g["transceiver_lon"]), np.asarray(g["transceiver_depth"]))
    sd = np.maximum(s.range_noise * r + s.noise_floor, ERROR_FREE_FLOOR)
    cov = np.einsum("k,ij->kij", sd ** 2, np.eye(3))[ok]
    if "outlier" in g:
        out.outliers[name] = np.asarray(g["outlier"]).astype(bool)[ok]
    t, tv = np.asarray(g["t"]), np.asarray(g.get("t_valid", g["t"]))
    return Aiding(name, "fix", t[ok], tv[ok], z[ok], cov, lever_b=np.asarray(s.lever_arm),
                  gate=gate)


def _magnetometer(name: str, spec, g: dict, out: FilterInputs) -> Aiding:
    from uuvgen.config.sensors import MagnetometerSpec

    s = MagnetometerSpec.model_validate(spec)
    b_n = np.asarray(g["field_n"])
    horizontal = float(np.median(np.hypot(b_n[:, 0], b_n[:, 1])))
    sd = max(s.noise / horizontal, ERROR_FREE_FLOOR)
    iron = math.hypot(*np.asarray(s.hard_iron)[:2]) / horizontal \
        + float(np.linalg.norm(np.asarray(s.soft_iron) - np.eye(3), 2))
    if iron > 0:
        out.extra_states[f"{name}.bias"] = iron
        out.extra_noise[f"{name}.bias"] = iron ** 2 / IRON_CORRELATION_S
    ok = np.isfinite(g["heading"])
    t, tv = np.asarray(g["t"]), np.asarray(g.get("t_valid", g["t"]))
    return Aiding(name, "heading", t[ok], tv[ok], np.asarray(g["heading"])[ok],
                  np.array([[sd ** 2]]))


def filter_inputs(traj, aiding_groups: dict, use: list[str] | None, source: str,
                  usbl_gate: bool = True, p0: dict | None = None) -> FilterInputs:
    """The filter's inputs for a trajectory and its /aiding groups; ``use``: sensor names to
    use (all when None). A name not in the artefact is an InputError."""
    attrs = traj.attrs
    noise, bias_prior, unmodelled = process_noise(attrs.get("imu_yaml"))
    out = FilterInputs(noise, np.concatenate([nav_prior(p0), bias_prior]), [], {}, {},
                       unmodelled)
    suite = _spec(attrs, "sensors_yaml", "sensor-suite", source)
    names = list(aiding_groups) if use is None else use
    for asked in names:
        name = _resolve(asked, aiding_groups)
        if name is None:
            have = ", ".join(aiding_groups) or "none"
            raise InputError(f"{source}: --aiding names {asked!r}, which the artefact does not "
                             f"hold (it has: {have})")
        g = aiding_groups[name]
        kind = g.get("attrs", {}).get("kind", name)
        spec = suite.get(name, suite.get(kind, {}))
        spec = {k: v for k, v in (spec or {}).items()}
        build = {"dvl": _dvl, "pressure": _pressure, "gnss": _gnss,
                 "magnetometer": _magnetometer}.get(kind)
        a: Aiding | None
        if kind == "usbl":
            a = _usbl(name, spec, g, out, usbl_gate)
        elif build is not None:
            a = build(name, spec, g, out)
        elif use is None:   # all sensors asked for: say which one is left out
            out.unused.append(f"{name} ({kind}: not a measurement this filter uses)")
            continue
        else:
            raise InputError(f"{source}: --aiding names {name!r}, a {kind} sensor, which the "
                             f"filter does not use (it uses: {', '.join(SENSOR_KINDS)})")
        if a is not None and len(a.t):
            out.aiding.append(a)
    return out
