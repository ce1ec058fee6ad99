"""A known vehicle (Table 2 with every parameter moved by up to +-40 %, plus a roll trim and
speed exponents) and a mission that excites every channel at several speeds, rendered by
`uuvgen generate` at 1 Hz, with white noise on the logged states."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import yaml

# Table 2 -> known: surge zeta +15 %, wn +30 %; yaw gain +40 %, zeta -25 %, wn +25 %;
# roll zeta +20 %, wn +35 %, recovery zeta -35 %, wn -20 %; pitch gain -30 %, zeta +15 %,
# wn +40 %. Beyond the paper: trim 0.15 deg/(m/s)^2, exponents 1 (yaw) and 2 (pitch).
KNOWN = {
    "schema_version": 1, "name": "known",
    "surge": {"zeta": 1.276, "omega_n": "0.1322 rad/s"},
    "yaw": {"gain": "1.7076 deg/s/rad", "zeta": 0.3173, "omega_n": "1.5438 rad/s",
            "gain_speed_exponent": 1.0, "gain_reference_speed": "3 m/s"},
    "roll": {"zeta": 0.742, "omega_n": "0.04037 rad/s",
             "recovery": {"zeta": 0.4019, "omega_n": "0.02392 rad/s"},
             "trim": "0.15 deg/(m/s)^2"},
    "pitch": {"gain": "0.8987 deg/rad", "zeta": 0.7965, "omega_n": "0.09184 rad/s",
              "gain_speed_exponent": 2.0, "gain_reference_speed": "3 m/s"},
}
U_REF = 3.0


def _seg(d, **kw):
    return {"duration": f"{d} s", **kw}


SEGMENTS = [
    _seg(150, speed="2 m/s"), _seg(200, rudder="25 deg"), _seg(250),
    _seg(100, stern="-15 deg"), _seg(100),
    _seg(150, speed="4 m/s"), _seg(200, rudder="-30 deg"), _seg(250),
    _seg(100, stern="10 deg"), _seg(100),
    _seg(150, speed="3 m/s"), _seg(200, rudder="15 deg"), _seg(250),
    _seg(100, stern="15 deg"), _seg(100, stern="-10 deg"), _seg(100),
    _seg(200, rudder="-20 deg", speed="2 m/s"), _seg(250),
]
MISSION = {"schema_version": 1, "name": "recovery", "rate": "1 Hz", "seed": 0,
           "start": {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "50 m",
                     "heading": "0 deg", "speed": "2 m/s"},
           "segments": SEGMENTS}
# noise on the logged states (1 sigma, white, per sample): a navigation-grade INS/DVL
NOISE = {"speed_mps": 0.005, "angle_deg": 0.002, "rate_dps": 0.0005}


def write_inputs(directory: Path) -> tuple[Path, Path]:
    v = directory / "known.yaml"
    m = directory / "recovery.yaml"
    v.write_text(yaml.safe_dump(KNOWN, sort_keys=False))
    m.write_text(yaml.safe_dump(MISSION, sort_keys=False))
    return m, v


def generated(directory: Path):
    from uuvgen.generate import generate, load_inputs

    m, v = write_inputs(directory)
    return generate(load_inputs(m, vehicle=v, imu="none"))


def noisy(traj, seed: int = 7, scale: float = 1.0):
    tr = copy.deepcopy(traj)
    g = np.random.default_rng(seed)
    n = len(tr.nav.t)
    su = NOISE["speed_mps"] * scale
    sa = math.radians(NOISE["angle_deg"]) * scale
    sr = math.radians(NOISE["rate_dps"]) * scale
    tr.nav.vel_b = tr.nav.vel_b + np.c_[g.normal(0, su, n), np.zeros((n, 2))]
    tr.nav.att = tr.nav.att + g.normal(0, sa, (n, 3))
    tr.nav.att[:, 2] %= 2 * np.pi
    tr.nav.rate_b = tr.nav.rate_b + g.normal(0, sr, (n, 3))
    return tr


def truth() -> dict[str, float]:
    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle
    from uuvgen.model.params import LaavParams

    return LaavParams.from_vehicle(validate(Vehicle, KNOWN, "known")).as_keys()


def relative_errors(ident) -> dict[str, float]:
    """Identified vs known, for every identified parameter (gains compared at the known
    vehicle's reference speed)."""
    true = truth()
    p = ident.params_
    out = {}
    for key, status in ident.identified_.items():
        if status is not True or key not in true:
            continue
        value = p[key]
        if key in ("K_dwz", "K_ds"):
            ch = "yaw" if key == "K_dwz" else "pitch"
            value *= (U_REF / p[f"{ch}_gain_reference_speed"]) ** p[f"{ch}_gain_speed_exponent"]
        out[key] = value / true[key] - 1.0
    return out
