"""The reference filter: an error-state (indirect) extended Kalman filter with feedback,
around the project's strapdown INS (``nav.strapdown.Strapdown``).

Between aiding epochs the INS integrates the IMU increments minus the current bias
estimates, block by block (the INS's carry spans blocks, so an unaided run is the INS's own
bits); the covariance is propagated once per epoch over the accumulated interval
(``errorstate.discretise``), not at every IMU sample. A measurement stamped at t is used at
the first IMU sample at or after t; one that is valid earlier (latency, acoustic travel) is
compared with the INS carried back to its time of validity (``measurements.position_fix``).
Each measurement is one update: its normalised innovation squared (NIS) r^T S^-1 r is
tested against the chi-square quantile of ``gate_probability`` for its dimension; outside,
it is rejected and reported (``accepted`` False), never silently dropped. After each
accepted update the estimated error is fed back (attitude, velocity, position, biases) and
the error state returns to zero (Joseph form for the covariance).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import chi2

from uuvgen.nav import earth
from uuvgen.nav.rotation import dcm_parts_from_quat, euler_from_quat, quat_from_rotvec, quat_mul
from uuvgen.nav.strapdown import Strapdown
from uuvgen.navigate import measurements as meas
from uuvgen.navigate.errorstate import (
    ACCEL,
    ACCEL_GM,
    ATT,
    GYRO,
    GYRO_GM,
    POS,
    VEL,
    ErrorModel,
    ProcessNoise,
    discretise,
    earth_rates,
    inverse_or_zero,
)

KINDS = ("dvl", "depth", "fix", "horizontal_fix", "heading")
MAX_PROPAGATION_S = 1.0
"""Longest interval the covariance is propagated over in one step (s): an unaided stretch is
cut into steps of at most this, so the second-order transition matrix stays accurate."""


@dataclass
class Aiding:
    """One sensor's measurements, ready for the filter.

    ``kind``: ``dvl`` (z: velocity over ground of the DVL point, DVL axes, m/s; ``mount`` is
    C_b^s), ``depth`` (z: m), ``fix`` / ``horizontal_fix`` (z: lat, lon (rad), depth (m)),
    ``heading`` (z: rad). ``t`` are the time stamps, ``t_valid`` the times the measurements
    are valid at (s); ``cov`` the noise covariance, one (m, m) for all or (n, m, m)."""

    name: str
    kind: str
    t: np.ndarray
    t_valid: np.ndarray
    z: np.ndarray
    cov: np.ndarray
    lever_b: np.ndarray = field(default_factory=lambda: np.zeros(3))
    mount: np.ndarray = field(default_factory=lambda: np.eye(3))
    gate: bool = True
    bias_direction: np.ndarray | None = None
    """DVL: (n, 3) velocity error per unit common beam bias, pinv(B_v) 1 for the sample's
    valid beams B_v (m/s per m/s): [0, 0, 1/cos(beam angle)] with all four beams."""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"aiding {self.name!r}: kind must be one of {', '.join(KINDS)}")
        self.z = np.asarray(self.z, float).reshape(len(self.t), -1)

    def cov_at(self, j: int) -> np.ndarray:
        return self.cov[j] if self.cov.ndim == 3 else self.cov


@dataclass
class Innovations:
    """Per sensor: the epoch of each measurement, its residual, the diagonal of its
    innovation covariance S, NIS, and whether the gate accepted it."""

    t: list = field(default_factory=list)
    residual: list = field(default_factory=list)
    s_diag: list = field(default_factory=list)
    nis: list = field(default_factory=list)
    accepted: list = field(default_factory=list)
    dim: int = 0


@dataclass
class FilterResult:
    t: np.ndarray            # IMU sample times (M+1,)
    lat: np.ndarray
    lon: np.ndarray
    depth: np.ndarray
    att: np.ndarray          # roll, pitch, heading (rad)
    vel_n: np.ndarray
    epoch_t: np.ndarray      # aiding epochs (s)
    epoch_index: np.ndarray  # their IMU sample indices
    sigma: np.ndarray        # (epochs, dim) posterior standard deviations
    gyro_bias: np.ndarray    # (epochs, 3) estimated total gyro bias (rad/s)
    accel_bias: np.ndarray   # (epochs, 3) (m/s^2)
    innovations: dict[str, Innovations]
    dim: int
    covariance_nav: np.ndarray  # (epochs, 9, 9) posterior covariance of phi, dv, dr
    extra: dict[str, float] = field(default_factory=dict)   # final sensor-error estimates


def _epochs(aiding: list[Aiding], t0: float, dt: float, m: int):
    """(epoch index, sensor number, sample number) of every measurement, in time order."""
    rows = []
    for s, a in enumerate(aiding):
        k = np.ceil((np.asarray(a.t, float) - t0) / dt - 1e-6).astype(np.int64)
        ok = (k >= 0) & (k <= m) & np.all(np.isfinite(a.z), axis=1)
        for j in np.flatnonzero(ok):
            rows.append((int(k[j]), s, int(j)))
    rows.sort()
    return rows


class ReferenceFilter:
    """The filter's state and its steps; ``run`` is the whole pass (module doc)."""

    def __init__(self, dt: float, t0: float, init, p0_sigma: np.ndarray, noise: ProcessNoise,
                 gravity_model: str = "constant", gravity_constant: float = earth.G_PAPER,
                 gate_probability: float = 0.9999, extra_states: dict[str, float] | None = None,
                 extra_noise: dict[str, float] | None = None):
        lat0, lon0, depth0, att0, vel0 = init
        self.dt, self.t0 = float(dt), float(t0)
        self.ins = Strapdown(dt, lat0, lon0, depth0, att0, vel0, gravity_model, gravity_constant)
        self.noise = noise
        extra = dict(extra_states or {})
        self.extra = {name: noise.dim + i for i, name in enumerate(extra)}
        self.extra_estimate = dict.fromkeys(extra, 0.0)
        self.dim = noise.dim + len(extra)
        sig = np.concatenate([np.asarray(p0_sigma, float)[: noise.dim], list(extra.values())])
        self.p = np.diag(sig ** 2)
        self.bias_g = np.zeros(3)
        self.bias_a = np.zeros(3)
        self.bias_g_gm = np.zeros(3)
        self.bias_a_gm = np.zeros(3)
        self.gate_probability = gate_probability
        walks = extra_noise or {}   # random-walk densities of sensor errors
        self.model = ErrorModel(noise, 0.0 if gravity_model == "constant" else
                                2.0 * gravity_constant / earth.A_M,
                                tuple(float(walks.get(name, 0.0)) for name in extra))
        self._decay: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._chi2: dict[int, float] = {}
        self._last_rate = np.zeros(3)   # bias-corrected w_ib^b at the current sample (rad/s)
        self._prev_rate = np.zeros(3)   # mean rate of the last interval (rad/s)
        self._c_bn: np.ndarray | None = None   # C_b^n of the current quaternion (cached)

    # -- propagation -----------------------------------------------------------------------
    def propagate(self, dtheta: np.ndarray, dv: np.ndarray):
        """INS over a block of increments (bias-corrected here) and the covariance over the
        block's interval; returns the INS rows."""
        n = len(dtheta)
        bg = self.bias_g + self.bias_g_gm
        ba = self.bias_a + self.bias_a_gm
        rows = self.ins.advance(dtheta - bg * self.dt, dv - ba * self.dt)
        interval = n * self.dt
        self._c_bn = c_bn = np.array(dcm_parts_from_quat(*self.ins.q), dtype=float)
        f_n = c_bn @ ((dv.sum(axis=0) / interval) - ba)
        f = self.model.system(self.ins.lat, -self.ins.depth, self.ins.vel, c_bn, f_n)
        phi, qd = discretise(f, self.model.noise_density(c_bn), interval)
        self.p = phi @ self.p @ phi.T + qd
        if self.noise.dim == 21:   # the Gauss-Markov estimates decay with their correlation time
            if n not in self._decay:
                self._decay[n] = (np.exp(-interval * inverse_or_zero(self.noise.tc_gyro)),
                                  np.exp(-interval * inverse_or_zero(self.noise.tc_accel)))
            dg, da = self._decay[n]
            self.bias_g_gm *= dg
            self.bias_a_gm *= da
        last = dtheta[-1] / self.dt - bg
        prev = (dtheta[-2] / self.dt - bg) if n > 1 else self._prev_rate
        # w_ib^b at the block's end, extrapolated from the last two interval means
        self._last_rate = 1.5 * last - 0.5 * prev
        self._prev_rate = last
        return rows

    # -- update ----------------------------------------------------------------------------
    def threshold(self, m: int) -> float:
        if m not in self._chi2:
            self._chi2[m] = float(chi2.ppf(self.gate_probability, m))
        return self._chi2[m]

    def update(self, res: meas.Residual, gate: bool) -> tuple[float, np.ndarray, bool]:
        """One measurement: NIS, diag(S), accepted; feeds the correction back when accepted.
        Covariance: P - K S K^T, symmetrised (the feedback keeps the error state at zero, so
        the linearisation point is always the current estimate)."""
        h, r = res.h, res.r
        ph = self.p @ h.T
        s = h @ ph + res.cov
        s_inv = np.linalg.inv(s)
        nis = float(r @ s_inv @ r)
        accepted = not (gate and nis > self.threshold(len(r)))
        if accepted:
            k = ph @ s_inv
            self.p = self.p - k @ ph.T
            self.p = 0.5 * (self.p + self.p.T)
            self.feedback(k @ r)
        return nis, np.diag(s).copy(), accepted

    def feedback(self, dx: np.ndarray) -> None:
        """Remove the estimated error (computed minus true) from the INS and the biases."""
        ins = self.ins
        phi = dx[ATT]
        ins.q = quat_mul(quat_from_rotvec(float(phi[0]), float(phi[1]), float(phi[2])), ins.q)
        self._c_bn = None
        dv = dx[VEL]
        ins.vel = tuple(float(a - b) for a, b in zip(ins.vel, dv, strict=True))
        ins.prev_vel = tuple(float(a - b) for a, b in zip(ins.prev_vel, dv, strict=True))
        _, _, rmh, rnh = earth_rates(ins.lat, -ins.depth, ins.vel)
        ins.lat = float(ins.lat - dx[POS.start] / rmh)
        ins.lon = float(ins.lon - dx[POS.start + 1] / (rnh * math.cos(ins.lat)))
        ins.depth = float(ins.depth - dx[POS.start + 2])
        self.bias_g = self.bias_g - dx[GYRO]
        self.bias_a = self.bias_a - dx[ACCEL]
        if self.noise.dim == 21:
            self.bias_g_gm = self.bias_g_gm - dx[GYRO_GM]
            self.bias_a_gm = self.bias_a_gm - dx[ACCEL_GM]
        for name, i in self.extra.items():   # sensor errors: estimate minus true, like the biases
            self.extra_estimate[name] -= float(dx[i])

    # -- measurement models at the current state ----------------------------------------------
    def residual(self, a: Aiding, j: int, k: int, hist) -> meas.Residual:
        if self._c_bn is None:
            self._c_bn = np.array(dcm_parts_from_quat(*self.ins.q))
        c_bn = self._c_bn
        z = a.z[j]
        cov = a.cov_at(j)
        if a.kind == "dvl":
            w_ie, w_en, _, _ = earth_rates(self.ins.lat, -self.ins.depth, self.ins.vel)
            w_nb = self._last_rate - c_bn.T @ (w_ie + w_en)
            v_n = np.asarray(self.ins.vel)
            kv = min(max(int(round((a.t_valid[j] - self.t0) / self.dt)), 0), k)
            if kv < k:   # latency: the INS at the time of validity, with the corrections since
                q_h, v_h = hist[3], hist[4]
                c_k: np.ndarray = np.array(dcm_parts_from_quat(*q_h[k]), dtype=float)
                c_v: np.ndarray = np.array(dcm_parts_from_quat(*q_h[kv]), dtype=float)
                c_bn = c_bn @ c_k.T @ c_v
                v_n = v_h[kv] + (v_n - v_h[k])
            res = meas.dvl_bottom_track(self.dim, c_bn, v_n, w_nb, a.lever_b, a.mount, z, cov)
            i = self.extra.get(f"{a.name}.scale_factor")
            if i is not None:   # z = (1 + s) v_dvl: predicted (1 + s^) v~, error column v~
                s_hat = self.extra_estimate[f"{a.name}.scale_factor"]
                pred = res.r + z
                res.h[:, i] = pred
                res.h[:, :i] *= 1.0 + s_hat
                res.r = (1.0 + s_hat) * pred - z
            i = self.extra.get(f"{a.name}.beam_bias")
            if i is not None and a.bias_direction is not None:   # z = ... + b pinv(B_v) 1
                res.h[:, i] = a.bias_direction[j]
                res.r = res.r + self.extra_estimate[f"{a.name}.beam_bias"] * a.bias_direction[j]
            return res
        if a.kind == "depth":
            res = meas.depth_of_point(self.dim, c_bn, self.ins.depth, a.lever_b, float(z[0]),
                                      float(cov.reshape(-1)[0]))
            i = self.extra.get(f"{a.name}.bias")
            if i is not None:   # z = depth + b: predicted depth~ + b^, error column 1
                res.h[0, i] = 1.0
                res.r = res.r + self.extra_estimate[f"{a.name}.bias"]
            return res
        if a.kind == "heading":
            res = meas.heading(self.dim, c_bn, float(z[0]), float(cov.reshape(-1)[0]))
            i = self.extra.get(f"{a.name}.bias")
            if i is not None:   # z = heading + b
                res.h[0, i] = 1.0
                res.r = res.r + self.extra_estimate[f"{a.name}.bias"]
            return res
        # fixes: the INS carried back to the time of validity by its own displacement
        kv = int(round((a.t_valid[j] - self.t0) / self.dt))
        kv = min(max(kv, 0), k)
        lat_h, lon_h, dep_h = hist[:3]
        _, _, rmh, rnh = earth_rates(self.ins.lat, -self.ins.depth, self.ins.vel)
        back_n = (lat_h[k] - lat_h[kv]) * rmh
        back_e = (lon_h[k] - lon_h[kv]) * rnh * math.cos(self.ins.lat)
        back_d = dep_h[k] - dep_h[kv]
        off = np.array([(self.ins.lat - z[0]) * rmh - back_n,
                        (self.ins.lon - z[1]) * rnh * math.cos(self.ins.lat) - back_e,
                        self.ins.depth - z[2] - back_d])
        tau = (self.t0 + k * self.dt) - float(a.t_valid[j])
        fn = meas.position_fix if a.kind == "fix" else meas.horizontal_fix
        return fn(self.dim, c_bn, off, a.lever_b, tau, cov)


def run(dtheta: np.ndarray, dv: np.ndarray, dt: float, t0: float, init, p0_sigma: np.ndarray,
        noise: ProcessNoise, aiding: list[Aiding], gravity_model: str = "constant",
        gravity_constant: float = earth.G_PAPER, gate_probability: float = 0.9999,
        extra_states: dict[str, float] | None = None,
        extra_noise: dict[str, float] | None = None) -> FilterResult:
    """The whole pass over an IMU record (M increments) with its aiding (module doc).
    ``extra_states``: sensor errors estimated as random constants, {name: prior std}:
    ``<dvl>.scale_factor`` (1) and ``<depth>.bias`` (m)."""
    m = len(dtheta)
    flt = ReferenceFilter(dt, t0, init, p0_sigma, noise, gravity_model, gravity_constant,
                          gate_probability, extra_states, extra_noise)
    lat = np.empty(m + 1)
    lon = np.empty(m + 1)
    dep = np.empty(m + 1)
    qs = np.empty((m + 1, 4))
    vel = np.empty((m + 1, 3))

    def store(k: int) -> None:
        lat[k], lon[k], dep[k] = flt.ins.lat, flt.ins.lon, flt.ins.depth
        qs[k] = flt.ins.q
        vel[k] = flt.ins.vel

    max_steps = max(1, int(MAX_PROPAGATION_S / dt + 1e-9))

    def advance(k0: int, k1: int) -> None:
        for a0 in range(k0, k1, max_steps):
            a1 = min(a0 + max_steps, k1)
            la, lo, de, q, v = flt.propagate(dtheta[a0:a1], dv[a0:a1])
            lat[a0 + 1:a1 + 1], lon[a0 + 1:a1 + 1], dep[a0 + 1:a1 + 1] = la, lo, de
            qs[a0 + 1:a1 + 1], vel[a0 + 1:a1 + 1] = q, v

    store(0)
    inn = {a.name: Innovations(dim=a.z.shape[1]) for a in aiding}
    k_prev = 0
    events = _epochs(aiding, t0, dt, m)
    n_ep = len({e[0] for e in events})
    ep_k = np.empty(n_ep, dtype=np.int64)
    var = np.empty((n_ep, flt.dim))
    pnav = np.empty((n_ep, 9, 9))
    bg = np.empty((n_ep, 3))
    ba = np.empty((n_ep, 3))
    e = 0
    for i, (k, s, j) in enumerate(events):
        if k > k_prev:
            advance(k_prev, k)
            k_prev = k
        a = aiding[s]
        res = flt.residual(a, j, k, (lat, lon, dep, qs, vel))
        nis, s_diag, ok = flt.update(res, a.gate)
        rec = inn[a.name]
        rec.t.append(t0 + k * dt)
        rec.residual.append(res.r)
        rec.s_diag.append(s_diag)
        rec.nis.append(nis)
        rec.accepted.append(ok)
        last_at_epoch = i + 1 == len(events) or events[i + 1][0] != k
        if last_at_epoch:
            store(k)
            ep_k[e] = k
            var[e] = flt.p.diagonal()
            pnav[e] = flt.p[:9, :9]
            bg[e] = flt.bias_g + flt.bias_g_gm
            ba[e] = flt.bias_a + flt.bias_a_gm
            e += 1
    advance(k_prev, m)
    epoch_index = ep_k
    return FilterResult(
        t=t0 + np.arange(m + 1) * dt, lat=lat, lon=lon, depth=dep, att=euler_from_quat(qs),
        vel_n=vel, epoch_t=t0 + epoch_index * dt, epoch_index=epoch_index,
        sigma=np.sqrt(var), gyro_bias=bg, accel_bias=ba, innovations=inn, dim=flt.dim,
        covariance_nav=pnav, extra=dict(flt.extra_estimate))
