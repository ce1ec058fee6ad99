"""Closed-form synthetic trials for the segmentation tests (no dependency on `generate`).

A mission is a list of ``(duration_s, speed_mps, yaw_rate_dps, pitch_deg)`` segments: the
commanded speed setting and steady yaw-rate and pitch targets held over each segment.
Every channel is a sum of second-order step responses to the changes of its command
(speed overdamped, Eq. 7; yaw rate and pitch underdamped, Eq. 21/32), so the state carries
across boundaries. Heading, depth and position are integrated on a fine grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uuvgen.data import Commands, Nav, Trajectory

# Table 2 of the paper: (zeta, omega_n)
PAPER = {"speed": (1.1098, 0.1017), "yaw": (0.4231, 1.2350), "pitch": (0.6926, 0.0656)}
# A quick vehicle, like the REMUS 100 trial logs
QUICK = {"speed": (1.2, 0.8), "yaw": (0.6, 1.5), "pitch": (0.7, 1.0)}

A_WGS84 = 6378137.0
E2_WGS84 = 6.69437999014e-3


def step_response(t: np.ndarray, zeta: float, omega_n: float) -> tuple[np.ndarray, np.ndarray]:
    """Unit step response of 1 / (s^2/wn^2 + 2 zeta s/wn + 1) and its derivative (0 for t<0)."""
    t = np.asarray(t, float)
    tp = np.maximum(t, 0.0)
    if zeta < 1:
        wd = omega_n * np.sqrt(1 - zeta**2)
        sig = zeta * omega_n
        ex = np.exp(-sig * tp)
        y = 1 - ex * (np.cos(wd * tp) + sig / wd * np.sin(wd * tp))
        dy = ex * (omega_n**2 / wd) * np.sin(wd * tp)
    elif zeta > 1:
        r = np.sqrt(zeta**2 - 1)
        s1 = 1 / (omega_n * (zeta - r))
        s2 = 1 / (omega_n * (zeta + r))
        y = 1 - (s1 * np.exp(-tp / s1) - s2 * np.exp(-tp / s2)) / (s1 - s2)
        dy = (np.exp(-tp / s1) - np.exp(-tp / s2)) / (s1 - s2)
    else:
        y = 1 - np.exp(-omega_n * tp) * (1 + omega_n * tp)
        dy = omega_n**2 * tp * np.exp(-omega_n * tp)
    y = np.where(t < 0, 0.0, y)
    dy = np.where(t < 0, 0.0, dy)
    return y, dy


def channel(t: np.ndarray, starts: np.ndarray, values: np.ndarray, initial: float,
            zeta: float, omega_n: float) -> tuple[np.ndarray, np.ndarray]:
    y = np.full_like(t, initial, dtype=float)
    dy = np.zeros_like(t, dtype=float)
    prev = initial
    for t0, v in zip(starts, values, strict=True):
        if v != prev:
            h, dh = step_response(t - t0, zeta, omega_n)
            y += (v - prev) * h
            dy += (v - prev) * dh
        prev = v
    return y, dy


@dataclass
class Synth:
    trajectory: Trajectory
    starts: np.ndarray          # segment start times, s
    mission: list               # the segments
    accel_true: np.ndarray      # at nav.t, m/s^2
    speed_true: np.ndarray
    yaw_rate_true: np.ndarray   # rad/s
    pitch_true: np.ndarray      # rad


def make_trial(mission, *, rate_hz: float = 1.0, dynamics=PAPER, speed_noise: float = 0.01,
               att_noise_deg: float = 0.02, seed: int = 0, initial_speed: float = 0.0,
               with_rates: bool = False, heading0_deg: float = 89.25,
               fine_dt: float = 0.05) -> Synth:
    durations = np.array([m[0] for m in mission], float)
    starts = np.r_[0.0, np.cumsum(durations)[:-1]]
    total = float(durations.sum())
    tf = np.arange(0.0, total + fine_dt / 2, fine_dt)
    u, du = channel(tf, starts, np.array([m[1] for m in mission], float), initial_speed,
                    *dynamics["speed"])
    r, _ = channel(tf, starts, np.radians([m[2] for m in mission]), 0.0, *dynamics["yaw"])
    th, dth = channel(tf, starts, np.radians([m[3] for m in mission]), 0.0, *dynamics["pitch"])

    def cumint(y):
        return np.r_[0.0, np.cumsum(0.5 * (y[1:] + y[:-1]) * fine_dt)]

    psi = np.radians(heading0_deg) + cumint(r)
    vn = u * np.cos(th) * np.cos(psi)
    ve = u * np.cos(th) * np.sin(psi)
    vd = -u * np.sin(th)
    lat0, lon0 = np.radians(30.633), np.radians(120.2)
    rm = A_WGS84 * (1 - E2_WGS84) / (1 - E2_WGS84 * np.sin(lat0) ** 2) ** 1.5
    rn = A_WGS84 / np.sqrt(1 - E2_WGS84 * np.sin(lat0) ** 2)
    lat = lat0 + cumint(vn) / rm
    lon = lon0 + cumint(ve) / (rn * np.cos(lat0))
    depth = 10.0 + cumint(vd)
    phi = np.arctan(r * u / 9.8) * 0.3

    step = int(round(1.0 / (rate_hz * fine_dt)))
    idx = np.arange(0, len(tf), step)
    rng = np.random.default_rng(seed)
    n = len(idx)
    att_sig = np.radians(att_noise_deg)
    att = np.column_stack([phi[idx], th[idx], psi[idx]]) + rng.normal(0, att_sig, (n, 3))
    att[:, 2] = np.mod(att[:, 2], 2 * np.pi)
    u_meas = u[idx] + rng.normal(0, speed_noise, n)
    vel_b = np.column_stack([u_meas, np.zeros(n), np.zeros(n)])
    vel_n = np.column_stack([vn[idx], ve[idx], vd[idx]]) * (u_meas / np.maximum(u[idx], 1e-9))[:, None]
    rate_b = None
    if with_rates:
        rate_b = np.column_stack([np.zeros(n), dth[idx], r[idx]])
    nav = Nav(t=tf[idx], lat=lat[idx], lon=lon[idx], depth=depth[idx], att=att, vel_n=vel_n,
              vel_b=vel_b, rate_b=rate_b)
    cmd = Commands(t=starts, speed=np.array([m[1] for m in mission], float),
                   yaw_rate=np.radians([m[2] for m in mission]),
                   pitch=np.radians([m[3] for m in mission]))
    traj = Trajectory(nav=nav, commands=cmd, attrs={"source": "synthetic"})
    return Synth(traj, starts, list(mission), du[idx], u[idx], r[idx], th[idx])


# --- missions with known switch times -------------------------------------------------------

# Table 3 of the paper (DESIGN.md reading), as steady targets for the paper's gains:
# K_dwz = 1.2197 deg/s/rad -> 10 deg rudder = 0.2129 deg/s; K_ds = 1.2839 deg/rad.
def _yaw(rudder_deg):
    return 1.2197 * np.radians(rudder_deg)


def _pitch(stern_deg):
    return 1.2839 * np.radians(stern_deg)


TABLE3 = [
    (100, 2.5, 0, 0), (200, 4.0, 0, 0), (400, 4.0, _yaw(10), 0), (200, 4.0, 0, 0),
    (400, 4.0, _yaw(-30), 0), (200, 2.5, 0, 0), (400, 2.5, 0, _pitch(-10)),
    (200, 2.5, 0, _pitch(10)), (400, 2.5, 0, 0), (200, 4.0, 0, 0), (500, 4.0, _yaw(20), 0),
    (200, 4.0, 0, _pitch(-3)), (200, 2.5, 0, 0),
]

# Cruising with larger manoeuvres and several speed settings.
CRUISE = [
    (120, 1.5, 0, 0), (300, 1.5, 0.5, 0), (250, 1.5, 0, 0), (200, 2.0, 0, 0),
    (300, 2.0, -0.8, 0), (150, 2.0, 0, -0.5), (300, 2.0, 0, 0), (200, 1.2, 0, 0),
    (250, 1.2, 0.3, 0.4), (250, 1.2, 0, 0), (200, 1.8, -0.4, 0), (300, 1.8, 0, 0),
    (250, 1.8, 0, 0.6), (300, 1.8, 0, 0),
]

# Quick vehicle, short-ish segments, turns reversing directly port <-> starboard.
QUICKMISSION = [
    (100, 1.6, 0, 0), (150, 1.6, 1.0, 0), (150, 1.6, -1.0, 0), (200, 1.6, 0, 0),
    (100, 2.2, 0, 0), (200, 2.2, 0, -1.5), (200, 2.2, 0, 1.5), (150, 2.2, 0, 0),
    (100, 1.3, 0, 0), (200, 1.3, 2.0, 0), (200, 1.3, 0, 0), (150, 1.9, 0, 0),
    (200, 1.9, -0.6, -1.0), (200, 1.9, 0, 0),
]


def speed_switches(mission) -> np.ndarray:
    starts = np.r_[0.0, np.cumsum([m[0] for m in mission])[:-1]]
    v = np.array([m[1] for m in mission])
    return starts[1:][np.diff(v) != 0]


def label_of(value: float, threshold: float, zero: str, neg: str, pos: str) -> str:
    if value > threshold:
        return pos
    if value < -threshold:
        return neg
    return zero


def plane_truth(mission, column: int, threshold: float, labels: tuple[str, str, str]):
    """Commanded labels per mission segment and the times where the label changes.

    ``labels`` is ``(zero, negative, positive)``; ``threshold`` in the mission's units."""
    starts = np.r_[0.0, np.cumsum([m[0] for m in mission])[:-1]]
    labs = [label_of(m[column], threshold, *labels) for m in mission]
    switches = [s for s, a, b in zip(starts[1:], labs[:-1], labs[1:], strict=True) if a != b]
    return starts, labs, np.array(switches)


def precision_recall(found: np.ndarray, truth: np.ndarray, tol: float) -> tuple[float, float]:
    found = np.asarray(found, float)
    truth = np.asarray(truth, float)
    if len(found) == 0 or len(truth) == 0:
        return (1.0 if len(found) == len(truth) else 0.0,) * 2
    d = np.abs(np.subtract.outer(found, truth))
    precision = float(np.mean(d.min(axis=1) <= tol))
    recall = float(np.mean(d.min(axis=0) <= tol))
    return precision, recall
