"""Per-channel fit problems: a LAAV channel simulated over a trial's segments, for a whole
population of parameter sets at once (paper Sec. 3.2).

Each channel of the LAAV model (Eq. 7, 21, 24-27, 32) is the second-order system of
``uuvgen.model.channel``::

    y'' + 2 xi wn y' + wn^2 y = wn^2 T_k        on span k, t in [t_k, t_{k+1})

A *span* (``uuvgen.identify.spans``) is a stretch of the trial over which the channel's
target T_k is constant (a segment, cut wherever the channel's input changes). Every span is
simulated from the trial's own state (y_k, y'_k) at its start, so the spans are independent
and an error in one does not propagate. With ``C``, ``S`` the state-transition terms of ``channel.Dynamics`` and
``sigma = xi wn``, the response on a span is *linear* in its target::

    y(tau) = T_k h(tau) + f(tau),   h = 1 - C - sigma S,   f = y_k (C + sigma S) + y'_k S

so every parameter that enters only through the targets is solved exactly, for each
candidate, by linear least squares (variable projection): the gains K_dwz and K_ds
(T_k = K (u_k/u_ref)^n d_ref sign(delta_k) |delta_k/d_ref|^m, K (u_k/u_ref)^n delta_k
for the paper's m = 1), the roll trim c (T_k = atan(r_k u_k/g) + c u_k^2), and, when
the trial logs no command, each span's steady target itself (the level its response
settles to). The optimisers search only the nonlinear parameters: damping ratios, natural
frequencies and the gains' speed and command exponents n, m.

``transition`` is the elementwise (population x samples) form of
``uuvgen.model.channel.Dynamics.transition``; the tests check they agree to 1e-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uuvgen.identify.spans import Spans
from uuvgen.model.params import CHANNELS, channel_rows
from uuvgen.nav.earth import G_PAPER

#: a transient is over (C = S = 0 in float64 for every purpose here) once sigma tau > this
#: (exp(-38) = 3e-17). ``uuvgen.model.channel`` cuts its transients at 45 for the same idea
#: (its docstring says "40 e-folds"); the two should become one named constant there.
SETTLED_SIGMA_TAU = 38.0
#: ridge weight pulling a free span's steady target toward the span's mean: it only
#: matters for a span whose response carries no information on its target (h ~ 0)
FREE_TARGET_RIDGE = 1e-3


def transition(zeta, omega_n, tau) -> tuple[np.ndarray, np.ndarray]:
    """(C, S) of the state-transition matrix of Eq. (1) of ``uuvgen.model.channel``,
    elementwise over broadcastable ``zeta``, ``omega_n`` (rad/s) and ``tau`` (s, >= 0).

    Underdamped, overdamped (exponential forms, stable for long tau) and critically damped
    elements may be mixed; the formulas are those of ``channel.Dynamics.transition``.
    """
    zeta = np.asarray(zeta, float)
    wn = np.asarray(omega_n, float)
    tau = np.asarray(tau, float)
    sigma = zeta * wn
    disc = 1.0 - zeta * zeta
    under = disc > 1e-12
    over = disc < -1e-12
    if np.all(under):
        wd = wn * np.sqrt(np.where(under, disc, 1.0))
        env = np.exp(-sigma * tau)
        return env * np.cos(wd * tau), env * np.sin(wd * tau) / wd
    if np.all(over):
        wh = wn * np.sqrt(np.where(over, -disc, 1.0))
        slow = np.exp((wh - sigma) * tau)
        fast = np.exp(-(wh + sigma) * tau)
        return 0.5 * (slow + fast), slow * (-np.expm1(-2.0 * wh * tau)) / (2.0 * wh)
    shape = np.broadcast_shapes(zeta.shape, wn.shape, tau.shape)
    z, w, t = (np.broadcast_to(a, shape) for a in (zeta, wn, tau))
    c = np.empty(shape)
    s = np.empty(shape)
    for mask in (np.broadcast_to(under, shape), np.broadcast_to(over, shape)):
        if mask.any():
            c[mask], s[mask] = transition(z[mask], w[mask], t[mask])
    crit = ~(np.broadcast_to(under, shape) | np.broadcast_to(over, shape))
    if crit.any():
        env = np.exp(-z[crit] * w[crit] * t[crit])
        c[crit] = env
        s[crit] = env * t[crit]
    return c, s


def _ranges(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Concatenation of ``arange(s, s + n)`` for every (s, n), without a Python loop."""
    lengths = np.asarray(lengths, np.int64)
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, np.int64)
    keep = lengths > 0
    st, ln = np.asarray(starts, np.int64)[keep], lengths[keep]
    out = np.ones(total, np.int64)
    out[0] = st[0]
    pos = np.cumsum(ln)[:-1]
    out[pos] = st[1:] - (st[:-1] + ln[:-1] - 1)
    return np.cumsum(out)


def step_and_free(zeta, omega_n, tau, y0, v0, t3=None) -> tuple[np.ndarray, np.ndarray]:
    """h, f of the module doc: the response on a span is T h + f, elementwise over
    broadcastable arrays. With Eq. 19's zero (``t3`` = T3, s) the signal is r = x + T3 x'
    of the channel state x; x starts from x0 = y0 - T3 v0, x0' = v0 (the trial's value y0
    and rate v0 at the span's start: exact when the state before it is settled, x'' = 0),
    and with h' = wn^2 S, a' = -wn^2 S, S' = C - sigma S (a = C + sigma S)

        h_z = h + T3 wn^2 S,   f_z = x0 (a - T3 wn^2 S) + x0' (S + T3 (C - sigma S))
    """
    c, s = transition(zeta, omega_n, tau)
    sg = np.asarray(zeta, float) * np.asarray(omega_n, float)
    a = c + sg * s
    if t3 is None:
        return 1.0 - a, y0 * a + v0 * s
    lead = t3 * np.asarray(omega_n, float) ** 2 * s
    x0 = y0 - t3 * v0
    return 1.0 - a + lead, x0 * (a - lead) + v0 * (s + t3 * (c - sg * s))


@dataclass(frozen=True)
class Param:
    """A nonlinear parameter searched by the optimisers: bounds from its physical meaning;
    ``log`` = searched on a log scale (natural frequencies)."""

    name: str
    lo: float
    hi: float
    log: bool = False
    unit: str = ""

    def from_unit(self, x: np.ndarray) -> np.ndarray:
        x = np.clip(x, 0.0, 1.0)
        if self.log:
            return np.exp(math.log(self.lo) + x * (math.log(self.hi) - math.log(self.lo)))
        return self.lo + x * (self.hi - self.lo)

    def to_unit(self, v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, float)
        if self.log:
            return (np.log(v) - math.log(self.lo)) / (math.log(self.hi) - math.log(self.lo))
        return (v - self.lo) / (self.hi - self.lo)


def channel_params(channel: str) -> list[Param]:
    """Every nonlinear parameter of a channel, in the order of its ``theta`` vector: the
    rows of ``uuvgen.model.params.PARAMETERS`` with search bounds, in table order."""
    if channel not in CHANNELS:
        raise ValueError(f"unknown channel {channel!r}")
    return [Param(r.fit_name or r.name, r.bounds[0], r.bounds[1], log=r.log,
                  unit="" if r.si_unit == "1" else r.si_unit)
            for r in channel_rows(channel, searched=True) if r.bounds is not None]


@dataclass
class Signal:
    """A channel's measured value ``y`` and rate ``dy`` (None: differentiate ``y``) at the
    trial's sample times ``t`` over the window."""

    t: np.ndarray
    y: np.ndarray
    dy: np.ndarray | None = None


def _line_at(x: np.ndarray, y: np.ndarray, w: np.ndarray) -> tuple[float, float]:
    """Weighted straight line y = a - b x through (x, y); returns (a, b): the value at
    x = 0 and the slope with respect to time (x is time before the point)."""
    sw = w.sum()
    xm = float(np.sum(w * x) / sw)
    ym = float(np.sum(w * y) / sw)
    sxx = float(np.sum(w * (x - xm) ** 2))
    if sxx <= 0:
        return ym, 0.0
    b = float(np.sum(w * (x - xm) * (y - ym)) / sxx)
    return ym - b * xm, -b


class ChannelProblem:
    """One channel's fit: the spans' samples flattened, and the residuals of a population.

    ``mode``: ``"free"`` (each span's steady target solved per candidate), ``"fixed"``
    (known targets: ``spans.command``, the speed channel with a logged speed setting),
    ``"gain"`` (T = K (u/u_ref)^n command, K solved), ``"roll"`` (T = atan(r u/g) + c u^2,
    c solved unless ``trim`` is given). ``fixed`` holds the values of the parameters of
    ``channel_params(channel)`` that are not searched.
    """

    def __init__(self, channel: str, signal: Signal, spans: Spans, t_end: float, *,
                 mode: str, fixed: dict[str, float] | None = None,
                 u_ref: float = 1.0, gravity: float = G_PAPER, trim: float | None = None,
                 backward_samples: int = 6, d_ref: float = 1.0):
        self.channel = channel
        self.signal = signal
        self.spans = spans
        self.t_end = float(t_end)
        self.mode = mode
        self.all_params = channel_params(channel)
        self.fixed = dict(fixed or {})
        self.params = [p for p in self.all_params if p.name not in self.fixed]
        self.u_ref = float(u_ref)
        self.d_ref = float(d_ref)
        self.gravity = float(gravity)
        self.trim = trim
        self.backward_samples = int(backward_samples)
        self._build()

    # ------------------------------------------------------------------ construction
    def _build(self) -> None:
        t, y = self.signal.t, self.signal.y
        self._dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        u = self.spans
        starts = np.asarray(u.start, float)
        k = len(starts)
        bounds = np.searchsorted(t, starts - 1e-9, side="left")
        bounds = np.r_[bounds, np.searchsorted(t, self.t_end + 1e-9, side="right")]
        counts = np.diff(bounds)
        if np.any(counts < 0):
            raise ValueError("unit starts must be increasing")
        self.counts = counts
        idx = np.concatenate([np.arange(bounds[j], bounds[j + 1]) for j in range(k)]) \
            if k else np.zeros(0, int)
        self.sample_index = idx
        self.span_of = np.repeat(np.arange(k), counts)
        self.t = t[idx]
        self.y = y[idx]
        self.tau = self.t - starts[self.span_of]
        # initial state of each unit: the trial's state at its start
        y0 = np.empty(k)
        v0 = np.empty(k)
        for j in range(k):
            first = int(bounds[j - 1]) if j > 0 else 0
            y0[j], v0[j] = self.initial_state(float(starts[j]), first)
        self.y0 = y0
        self.v0 = v0
        self.y0_s = y0[self.span_of]
        self.v0_s = v0[self.span_of]
        # reduceat needs non-empty groups: keep the offsets of non-empty units
        self.nonempty = counts > 0
        self.offsets = np.r_[0, np.cumsum(counts)][:-1][self.nonempty]
        self.turning_s = np.asarray(u.turning, bool)[self.span_of]
        # unit means (the ridge target of a free unit with no information)
        self.ymean = np.zeros(k)
        if len(idx):
            sums = np.add.reduceat(self.y, self.offsets) if len(self.offsets) else np.zeros(0)
            self.ymean[self.nonempty] = sums / counts[self.nonempty]
        self.ymean[~self.nonempty] = y0[~self.nonempty]
        self._span_lo = np.r_[0, np.cumsum(counts)][:-1].astype(np.int64)
        self._span_hi = (self._span_lo + counts).astype(np.int64)
        self._cy = np.r_[0.0, np.cumsum(self.y)]
        self._cyy = np.r_[0.0, np.cumsum(self.y * self.y)]

    def with_starts(self, start: np.ndarray) -> ChannelProblem:
        """The same problem with the spans' onsets moved to ``start``."""
        return ChannelProblem(self.channel, self.signal, self.spans.copy_with_starts(start),
                              self.t_end, mode=self.mode, fixed=self.fixed, u_ref=self.u_ref,
                              gravity=self.gravity, trim=self.trim,
                              backward_samples=self.backward_samples, d_ref=self.d_ref)

    def thinned(self, stride: int) -> ChannelProblem:
        """A view keeping every ``stride``-th sample of each unit (its first included),
        with the same units and initial states: a cheaper objective for the global
        search on a high-rate log."""
        if stride <= 1:
            return self
        new = object.__new__(ChannelProblem)
        new.__dict__.update(self.__dict__)
        keep = np.zeros(self.n_samples, bool)
        for a, b in zip(self._span_lo, self._span_hi, strict=True):
            keep[a:b:stride] = True
        idx = np.flatnonzero(keep)
        new.t, new.y, new.tau = self.t[idx], self.y[idx], self.tau[idx]
        new.span_of = self.span_of[idx]
        new.sample_index = self.sample_index[idx]
        new.counts = np.bincount(new.span_of, minlength=len(self.counts))
        new.y0_s, new.v0_s = self.y0[new.span_of], self.v0[new.span_of]
        new.turning_s = np.asarray(self.spans.turning, bool)[new.span_of]
        new.nonempty = new.counts > 0
        new.offsets = np.r_[0, np.cumsum(new.counts)][:-1][new.nonempty]
        new._span_lo = np.r_[0, np.cumsum(new.counts)][:-1].astype(np.int64)
        new._span_hi = (new._span_lo + new.counts).astype(np.int64)
        new._cy = np.r_[0.0, np.cumsum(new.y)]
        new._cyy = np.r_[0.0, np.cumsum(new.y * new.y)]
        return new

    @property
    def n_samples(self) -> int:
        return int(len(self.t))

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.params]

    def from_unit(self, x: np.ndarray) -> np.ndarray:
        x = np.atleast_2d(x)
        return np.column_stack([p.from_unit(x[:, i]) for i, p in enumerate(self.params)]) \
            if self.params else np.zeros((len(x), 0))

    def to_unit(self, theta: np.ndarray) -> np.ndarray:
        theta = np.atleast_2d(theta)
        return np.column_stack([p.to_unit(theta[:, i]) for i, p in enumerate(self.params)])

    def full(self, theta: np.ndarray) -> dict[str, np.ndarray]:
        """name -> (P,) values of every parameter (searched and fixed)."""
        theta = np.atleast_2d(np.asarray(theta, float))
        out = {}
        j = 0
        for p in self.all_params:
            if p.name in self.fixed:
                out[p.name] = np.full(len(theta), float(self.fixed[p.name]))
            else:
                out[p.name] = theta[:, j]
                j += 1
        return out

    # ------------------------------------------------------------------ the model
    def _dynamics(self, v: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        z = v["zeta"][:, None]
        w = v["omega_n"][:, None]
        if self.channel == "roll" and not self.turning_s.all():
            z = np.where(self.turning_s[None, :], z, v["recovery_zeta"][:, None])
            w = np.where(self.turning_s[None, :], w, v["recovery_omega_n"][:, None])
        return z, w

    def _basis(self, z: np.ndarray, w: np.ndarray, t3: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray]:
        """h, f of the module doc on every sample, (P, M). Samples whose transient has
        decayed below rounding for every candidate skip the transcendental functions."""
        p = max(z.shape[0], w.shape[0])
        m = self.n_samples
        sigma = z * w
        if sigma.shape[1] == 1:
            live = self.tau * float(sigma.min()) < SETTLED_SIGMA_TAU
        else:
            live = self.tau * sigma.min(axis=0) < SETTLED_SIGMA_TAU
        h = np.ones((p, m))
        f = np.zeros((p, m))
        if live.any():
            cols = np.flatnonzero(live) if not live.all() else slice(None)
            zz = z if z.shape[1] == 1 else z[:, cols]
            ww = w if w.shape[1] == 1 else w[:, cols]
            h[:, cols], f[:, cols] = step_and_free(
                zz, ww, self.tau[cols][None, :], self.y0_s[cols][None, :],
                self.v0_s[cols][None, :], t3)
        return h, f

    def _zero(self, v: dict[str, np.ndarray]) -> np.ndarray | None:
        """(P, 1) T3 of Eq. 19's zero, or None when the channel has none (or all are 0:
        the paper's response, computed as before)."""
        z = v.get("zero")
        if z is None or not np.any(z != 0.0):
            return None
        return np.asarray(z, float)[:, None]

    def basis(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """h, f of the module doc (P, M) for a population ``theta`` (P, d)."""
        v = self.full(theta)
        return self._basis(*self._dynamics(v), self._zero(v))

    def _sum(self, x: np.ndarray) -> np.ndarray:
        """Per-unit sums of (P, M) -> (P, K) (0 for empty units)."""
        out = np.zeros((x.shape[0], len(self.counts)))
        if len(self.offsets):
            out[:, self.nonempty] = np.add.reduceat(x, self.offsets, axis=1)
        return out

    def gain_scale(self, v: dict[str, np.ndarray]) -> np.ndarray:
        """(P, K) what the gain K multiplies on each span: the speed scale (u_k/u_ref)^n
        times the command law d_ref sign(d_k) |d_k/d_ref|^m (the command d_k itself for
        m = 1, the paper's law); ``v`` holds the population's ``gain_speed_exponent`` and
        ``gain_command_exponent``."""
        # a speed setting of 0 (or below) is held at 0.1 % of u_ref: finite for n < 0
        u = np.maximum(np.nan_to_num(np.asarray(self.spans.speed, float)),
                       1e-3 * self.u_ref) / self.u_ref
        n = np.asarray(v["gain_speed_exponent"], float)[:, None]
        scale = np.where(n == 0.0, 1.0, np.power(u[None, :], n))
        cmd = np.nan_to_num(np.asarray(self.spans.command, float))[None, :]
        m = np.asarray(v.get("gain_command_exponent", np.ones(len(n))), float)[:, None]
        if np.all(m == 1.0):
            return scale * cmd
        d = self.d_ref
        law = np.where(m == 1.0, cmd, d * np.sign(cmd) * np.power(np.abs(cmd) / d, m))
        return scale * law

    def evaluate(self, theta: np.ndarray) -> dict[str, np.ndarray]:
        """Residuals (P, M), per-unit targets (P, K) and the solved linear parameter (P,)
        (gain, trim or NaN) of a population ``theta`` (P, d) in physical units."""
        v = self.full(theta)
        z, w = self._dynamics(v)
        h, f = self._basis(z, w, self._zero(v))
        d = self.y[None, :] - f
        p = h.shape[0]
        lin = np.full(p, np.nan)
        uo = self.span_of
        if self.mode == "free":
            lam = FREE_TARGET_RIDGE
            num = self._sum(h * d) + lam * self.ymean[None, :]
            den = self._sum(h * h) + lam
            targets = num / den
            r = d - targets[:, uo] * h
        elif self.mode == "fixed":
            targets = np.tile(np.asarray(self.spans.command, float), (p, 1))
            r = d - targets[:, uo] * h
        elif self.mode == "gain":
            s = self.gain_scale(v)                                  # (P, K)
            g = s[:, uo] * h
            den = np.sum(g * g, axis=1)
            lin = np.where(den > 0, np.sum(g * d, axis=1) / np.where(den > 0, den, 1.0), 0.0)
            targets = lin[:, None] * s
            r = d - lin[:, None] * g
        elif self.mode == "roll":
            uu = np.asarray(self.spans.speed, float)
            a_k = np.arctan(np.asarray(self.spans.yaw_rate, float) * uu / self.gravity)
            b_k = uu * uu
            d2 = d - a_k[uo][None, :] * h
            g = b_k[uo][None, :] * h
            if self.trim is None:
                den = np.sum(g * g, axis=1)
                lin = np.where(den > 0, np.sum(g * d2, axis=1) / np.where(den > 0, den, 1.0),
                               0.0)
            else:
                lin = np.full(p, float(self.trim))
            targets = a_k[None, :] + lin[:, None] * b_k[None, :]
            r = d2 - lin[:, None] * g
        else:
            raise ValueError(f"unknown mode {self.mode!r}")
        return {"residuals": r, "targets": targets, "linear": lin, "model": self.y[None, :] - r}

    def rmse(self, theta: np.ndarray) -> np.ndarray:
        """Root-mean-square residual of every candidate, (P,); equal to that of
        ``evaluate`` (to rounding) but cheaper: on each unit, the samples after every
        candidate's transient has decayed (h = 1, f = 0) enter through their count, sum
        and sum of squares only."""
        theta = np.atleast_2d(np.asarray(theta, float))
        v = self.full(theta)
        p = theta.shape[0]
        m = self.n_samples
        if m == 0:
            return np.zeros(p)
        k = len(self.counts)
        two = self.channel == "roll" and not self.turning_s.all()
        s_turn = float(np.min(v["zeta"] * v["omega_n"]))
        if two:
            s_rec = float(np.min(v["recovery_zeta"] * v["recovery_omega_n"]))
            smin_u = np.where(np.asarray(self.spans.turning, bool), s_turn, s_rec)
        else:
            smin_u = np.full(k, s_turn)
        tau_cut = SETTLED_SIGMA_TAU / np.maximum(smin_u, 1e-300)
        # per unit: live samples [a_k, c_k), settled [c_k, b_k) (tau increases in a unit)
        a = self._span_lo
        b = self._span_hi
        c = a + self._count_below(tau_cut)
        n_live = c - a
        live_idx = slice(None) if int(n_live.sum()) == m else _ranges(a, n_live)
        uo = self.span_of[live_idx]
        ml = len(uo)
        tau = self.tau[live_idx]
        if ml:
            zz = v["zeta"][:, None]
            ww = v["omega_n"][:, None]
            if two:
                turn = self.turning_s[live_idx][None, :]
                zz = np.where(turn, zz, v["recovery_zeta"][:, None])
                ww = np.where(turn, ww, v["recovery_omega_n"][:, None])
            h, f = step_and_free(zz, ww, tau[None, :], self.y0_s[live_idx][None, :],
                                 self.v0_s[live_idx][None, :], self._zero(v))
            d = self.y[live_idx][None, :] - f
        else:
            h = f = d = np.zeros((p, 0))
        lo_l = np.r_[0, np.cumsum(n_live)][:-1]
        hi_l = lo_l + n_live

        def usum(x):
            cs = np.zeros((x.shape[0], x.shape[1] + 1))
            np.cumsum(x, axis=1, out=cs[:, 1:])
            return cs[:, hi_l] - cs[:, lo_l]

        hd = usum(h * d)
        hh = usum(h * h)
        n_s = (b - c).astype(float)
        sy = self._cy[b] - self._cy[c]
        syy = self._cyy[b] - self._cyy[c]
        targets = self._span_targets(v, hd, hh, sy, n_s)
        r = d - targets[:, uo] * h if ml else d
        rss = np.sum(r * r, axis=1) + np.sum(syy[None, :] - 2.0 * targets * sy[None, :]
                                             + targets * targets * n_s[None, :], axis=1)
        return np.sqrt(np.maximum(rss, 0.0) / m)

    def _span_targets(self, v: dict[str, np.ndarray], hd: np.ndarray, hh: np.ndarray,
                      sy: np.ndarray, n_s: np.ndarray) -> np.ndarray:
        """(P, K) span targets of ``rmse`` from the per-span sums of the live samples
        (``hd`` = sum h d, ``hh`` = sum h^2) and of the settled ones (``sy`` = sum y,
        ``n_s`` their count; there h = 1, d = y): the least squares of ``evaluate``."""
        p = hd.shape[0]
        k = len(self.counts)
        if self.mode == "free":
            lam = FREE_TARGET_RIDGE
            return (hd + sy[None, :] + lam * self.ymean[None, :]) / (hh + n_s[None, :] + lam)
        elif self.mode == "fixed":
            return np.tile(np.asarray(self.spans.command, float), (p, 1))
        elif self.mode == "gain":
            sc = self.gain_scale(v)
            if sc.shape[0] != p:
                sc = np.broadcast_to(sc, (p, k))
            num = np.sum(sc * (hd + sy[None, :]), axis=1)
            den = np.sum(sc * sc * (hh + n_s[None, :]), axis=1)
            gain = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
            return gain[:, None] * sc
        elif self.mode == "roll":
            uu = np.asarray(self.spans.speed, float)
            a_k = np.arctan(np.asarray(self.spans.yaw_rate, float) * uu / self.gravity)
            b_k = uu * uu
            if self.trim is None:
                num = np.sum(b_k[None, :] * (hd - a_k[None, :] * hh + sy - a_k * n_s), axis=1)
                den = np.sum(b_k[None, :] ** 2 * (hh + n_s[None, :]), axis=1)
                trim = np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)
            else:
                trim = np.full(p, float(self.trim))
            return a_k[None, :] + trim[:, None] * b_k[None, :]
        else:
            raise ValueError(f"unknown mode {self.mode!r}")

    def _count_below(self, tau_cut: np.ndarray) -> np.ndarray:
        """Per unit, the number of samples with tau < tau_cut[k]."""
        out = np.empty(len(self.counts), dtype=np.int64)
        for k in range(len(self.counts)):
            a, b = self._span_lo[k], self._span_hi[k]
            out[k] = np.searchsorted(self.tau[a:b], tau_cut[k], side="left")
        return out

    def objective_unit(self, x: np.ndarray) -> np.ndarray:
        """``rmse`` of candidates given in the unit cube (the optimisers' coordinates)."""
        return self.rmse(self.from_unit(x))

    def residuals_unit(self, x: np.ndarray) -> np.ndarray:
        """Residual vector (M,) of one candidate in unit-cube coordinates (least squares)."""
        return self.evaluate(self.from_unit(np.asarray(x, float)[None, :]))["residuals"][0]

    # ------------------------------------------------------------------ onsets
    def span_model(self, j: int, start: float, t: np.ndarray, target: float,
                   v: dict[str, float], y0: float, v0: float) -> np.ndarray:
        """The model on unit ``j`` started at ``start`` from (y0, v0), at times ``t``."""
        turning = bool(self.spans.turning[j]) or self.channel != "roll"
        z = v["zeta"] if turning else v["recovery_zeta"]
        w = v["omega_n"] if turning else v["recovery_omega_n"]
        tau = np.maximum(t - start, 0.0)
        if v.get("zero"):
            h, f = step_and_free(z, w, tau, y0, v0, v["zero"])
            return target * h + f
        c, s = transition(z, w, tau)
        sg = z * w
        e0 = y0 - target
        return target + c * e0 + s * (sg * e0 + v0)

    def initial_state(self, start: float, first: int = 0) -> tuple[float, float]:
        """The trial's (value, rate) at ``start``, from the samples just before it.

        A straight line is fitted, in weighted least squares, to the samples in the
        ``backward_samples`` intervals before ``start`` (not before sample ``first``, the
        previous unit's start) and evaluated at ``start``; the rate is the line's slope,
        or the same fit of the measured rate when the trial logs one. The weights
        ``x (W - x)`` (x = start - t_i, W the span) vanish at both ends, so the state
        moves continuously with ``start``: a sample entering or leaving the span does not
        make it jump, which is what lets an uncertain onset be refined smoothly. The
        sample at ``start`` itself has weight 0: the state is the one before the switch.
        With fewer than two usable samples, the nearest sample at or before ``start``.
        """
        t, y = self.signal.t, self.signal.y
        dt = self._dt
        span = self.backward_samples * dt
        i = int(np.searchsorted(t, start - 1e-9 * max(1.0, abs(start)), side="left"))
        a = max(first, int(np.searchsorted(t, start - span, side="right")), 0)
        x = start - t[a:i]
        w = x * (span - x)
        if i - a >= 2 and np.count_nonzero(w > 0) >= 2:
            y0, slope = _line_at(x, y[a:i], w)
            if self.signal.dy is not None:
                v, _ = _line_at(x, self.signal.dy[a:i], w)
            else:
                v = slope
            return y0, v
        j = max(int(np.searchsorted(t, start + 1e-9, side="right") - 1), 0)
        v = float(self.signal.dy[j]) if self.signal.dy is not None else 0.0
        return float(y[j]) + v * max(start - t[j], 0.0), v

    def refine_onsets(self, theta: np.ndarray, *, step_s: float | None = None,
                      horizon_s: float = 120.0) -> np.ndarray:
        """Onset times that best explain the data around each refinable boundary, given
        the candidate ``theta`` (1, d) and its targets: for each candidate onset c in
        [lo, hi], the samples before c follow the previous unit's response, those after
        it the unit's response started from the trial's state at c."""
        theta = np.atleast_2d(theta)
        ev = self.evaluate(theta)
        targets = ev["targets"][0]
        v = {k: float(a[0]) for k, a in self.full(theta).items()}
        t, y = self.signal.t, self.signal.y
        dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        step = step_s or dt / 5.0
        starts = np.asarray(self.spans.start, float).copy()
        k = len(starts)
        for j in range(1, k):
            if not self.spans.refine[j]:
                continue
            lo = max(float(self.spans.lo[j]), starts[j - 1] + dt)
            nxt = starts[j + 1] if j + 1 < k else self.t_end
            hi = min(float(self.spans.hi[j]), nxt - dt)
            if hi <= lo:
                continue
            cand = np.arange(lo, hi + 1e-9, step)
            if len(cand) < 2:
                continue
            e_hi = min(nxt, hi + horizon_s)
            sel = (t >= lo - 1e-9) & (t < e_hi)
            ts, ys = t[sel], y[sel]
            if len(ts) < 2:
                continue
            prev = self.span_model(j - 1, starts[j - 1], ts, targets[j - 1], v,
                                   self.y0[j - 1], self.v0[j - 1])
            cost = np.empty(len(cand))
            i_prev0 = int(np.searchsorted(t, starts[j - 1] - 1e-9))
            for n, c in enumerate(cand):
                y0, v0 = self.initial_state(c, i_prev0)
                new = self.span_model(j, c, ts, targets[j], v, y0, v0)
                model = np.where(ts < c - 1e-9, prev, new)
                cost[n] = float(np.sum((ys - model) ** 2))
            starts[j] = float(cand[int(np.argmin(cost))])
        return starts


def polish_with_onsets(prob: ChannelProblem, x0: np.ndarray, *, max_nfev: int = 60
                       ) -> tuple[ChannelProblem, np.ndarray]:
    """Least squares over the nonlinear parameters and the refinable onsets together.

    Refining onsets with the dynamics held, then the dynamics with the onsets held,
    creeps along the valley where a later onset trades for a quicker response; the joint
    problem does not. Each onset stays between the midpoints to its neighbours (and inside
    its range); the Jacobian is sparse (an onset moves only its unit and the one before),
    so its finite differences take a few evaluations. Returns the problem at the new
    onsets and the parameters (unit cube).
    """
    from scipy.optimize import least_squares
    from scipy.sparse import lil_matrix

    u = prob.spans
    starts = np.asarray(u.start, float)
    k = len(starts)
    idx = [j for j in range(1, k) if u.refine[j] and u.hi[j] > u.lo[j]]
    d = len(x0)
    if not idx:
        return prob, x0
    nxt = np.r_[starts[1:], prob.t_end]
    lo = np.array([max(u.lo[j], 0.5 * (starts[j - 1] + starts[j])) for j in idx])
    hi = np.array([min(u.hi[j], 0.5 * (starts[j] + nxt[j])) for j in idx])
    c0 = np.clip(starts[idx], lo, hi)
    ok = hi > lo
    width = np.where(ok, hi - lo, 1.0)

    def unpack(z):
        st = starts.copy()
        st[idx] = np.where(ok, lo + np.clip(z[d:], 0, 1) * width, c0)
        return st

    def fun(z):
        return prob.with_starts(unpack(z)).residuals_unit(z[:d])

    m = prob.n_samples
    t = prob.t
    sp = lil_matrix((m, d + len(idx)), dtype=int)
    sp[:, :d] = 1
    bounds_t = np.r_[starts, prob.t_end]
    for col, j in enumerate(idx):
        a = np.searchsorted(t, bounds_t[j - 1] - 1e-9)
        b = np.searchsorted(t, bounds_t[min(j + 1, k)] + 1e-9, side="right")
        sp[a:b, d + col] = 1
    z0 = np.r_[np.clip(x0, 1e-9, 1 - 1e-9), np.where(ok, (c0 - lo) / width, 0.5)]
    res = least_squares(fun, z0, bounds=(0.0, 1.0), method="trf", jac_sparsity=sp,
                        diff_step=1e-6, max_nfev=max_nfev, xtol=1e-10, ftol=1e-10,
                        gtol=1e-10, x_scale=1.0)
    z = res.x
    return prob.with_starts(unpack(z)), np.asarray(z[:d], float)
