"""Plane segmentation by OPTICS clustering of sub-trajectories (Lin et al. 2026, Sec. 3.1.2).

The trajectory is projected onto the horizontal and the vertical plane and each is cut
separately, with its own feature: the heading rate in the horizontal plane, the pitch
angle in the vertical plane. For one plane, :class:`PlaneSegmenter` does:

1. **Dynamic sliding window.** Turning points of the (smoothed) feature curve are the
   vertices of its Ramer-Douglas-Peucker simplification with tolerance ``turning_tol``
   (vertical distance, so the time axis needs no scale). Between two turning points the
   curve is close to a straight line; that piece is cut further into equal fixed windows
   of at most ``window_s``. Fixed windows alone blur the boundaries; RDP alone gives very
   uneven pieces; the combination is the paper's "fixed windows with trajectory turning
   points".
2. **Features.** Each window (sub-trajectory) is described by the mean of the feature
   over it, scaled by the label threshold. The threshold is
   ``max(threshold, kappa * std(feature), noise_kappa * window_noise)`` (``threshold_``):
   a floor in physical units, raised to a fraction of the trial's own spread the way
   Eq. 36 sets the speed threshold, and to three standard deviations of the noise of a
   window's mean (``window_mean_noise``, measured on the log), so that noise alone labels
   a straight window a turn in under 0.3 % of windows. The level step (below) is likewise
   at least three of those standard deviations (``level_``). The RDP tolerance is twice
   the threshold, never under four times the feature's noise.
3. **OPTICS** (``uuvgen.segment.reachability``: scikit-learn's ordering and labels, for one
   dimension) on the window features. The clusters are extracted from the
   reachability ordering DBSCAN-style at ``eps`` (in threshold units): windows whose
   features chain within ``eps`` thresholds of each other, through at least
   ``min_samples`` neighbours, form one motion state. (The paper does not say how the
   clusters are extracted; the xi method fragments the dense straight-line state into
   many small leaf clusters of noise, so the DBSCAN cut is used.)
4. **Post-processing.**

   * A window takes the label of its cluster's duration-weighted mean feature: below
     ``threshold`` in magnitude the zero label (straight/level), otherwise by sign
     (``labels = (zero, negative, positive)``). The members of a cluster spread over
     more than two thresholds (5-95 % of its duration: chained through transitions)
     keep their own mean's label. A window OPTICS leaves as noise takes the label of
     the nearest coherent cluster within one threshold of its mean, else its own.
   * Runs of windows in one motion state become segments. A motion state is a cluster
     and a level in steps of ``level_step`` thresholds, so a turn that tightens is two
     segments, each with its own yaw rate for the plan.
   * A run is steady when it lasts ``min_segment_s`` and its feature changes by less than
     one level step over ``transient_s`` (the change of the median from its first half
     to its second: the overshoot a switch starts and the smoothing's ringing at the next
     switch do not make a short steady turn a ramp); every other run (short, or a ramp,
     or a piece of a slow rise) is a transient, folded into the steady run after it: a
     command switch starts a transient, and the transient belongs to the segment whose
     steady state it approaches (into the run before it at the end of the window). An
     excursion is the exception: transient runs that stay beyond both neighbouring
     steady levels (by a threshold, four times the feature's noise and ``overshoot`` of
     the step between them) for half of ``min_segment_s`` and ten samples are a
     command held too briefly to settle (a 13-s dive, a 5-s rudder pulse at 10 Hz; at
     the window's start, a short straight before a turn), and stay a segment of their
     own, kept from half the shortest segment's length. Neighbours with one label are
     then merged when their medians are within one level step, or
     the first is a short overshoot the second settles from (``overshoot``), or the
     first ends within one step of the second's median (a transient's tail).
   * Each boundary is then moved to the onset of its transient: with ``fA`` and ``fB``
     the median features of the two segments, fit a clamped ramp (``fA``, then linear,
     then ``fB``) to the feature from the middle of the first segment to the middle of
     the second, in least squares over every start and ramp length up to 120 s, and put
     the boundary at the ramp's start. Every sample counts, so feature noise on a small
     step moves it far less than it moves a level crossing; for the paper's slow pitch
     response (Table 2: xi5 = 0.69, wn5 = 0.066 rad/s) it is a few seconds late, where
     the label crossing alone lags by tens of seconds.

The segments tile the input: ``breakpoints_`` are end indices and the last equals the
sample count.
"""

from __future__ import annotations

import numpy as np

from uuvgen._estimator import ParamsMixin
from uuvgen.data import euler_rates
from uuvgen.segment.reachability import optics_dbscan
from uuvgen.segment.smoothing import smooth

HORIZONTAL_LABELS = ("straight", "turn_port", "turn_starboard")
VERTICAL_LABELS = ("level", "dive", "climb")


def heading_rate(dt: float, att: np.ndarray, rate_b: np.ndarray | None = None, *,
                 smooth_s: float = 5.0) -> np.ndarray:
    """Heading rate psi_dot (rad/s), smoothed over ``smooth_s``.

    From the body rates when given, by the exact Euler-rate relation
    ``psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)``; otherwise the Savitzky-Golay
    derivative of the unwrapped heading.
    """
    att = np.asarray(att, float)
    if rate_b is not None:
        return smooth(euler_rates(att, rate_b)[2], dt, smooth_s)
    return smooth(np.unwrap(att[:, 2]), dt, smooth_s, deriv=1)


def pitch_feature(dt: float, att: np.ndarray, *, smooth_s: float = 5.0) -> np.ndarray:
    """Pitch (rad), smoothed over ``smooth_s``."""
    return smooth(np.asarray(att, float)[:, 1], dt, smooth_s)


def turning_points(f: np.ndarray, tol: float, max_points: int | None = None) -> np.ndarray:
    """Vertices of the Ramer-Douglas-Peucker simplification of the curve ``(i, f[i])``.

    The distance is vertical (``|f - chord|``), so the result does not depend on how time
    is scaled against the feature. Returns sorted indices including 0 and ``len(f) - 1``.
    ``max_points`` caps the count (the largest deviations are split first).
    """
    import heapq

    f = np.asarray(f, float)
    n = len(f)
    if n <= 2:
        return np.arange(n)
    keep = [0, n - 1]
    cap = max_points if max_points is not None else n
    heap: list[tuple[float, int, int, int]] = []

    def push(a: int, b: int) -> None:
        if b - a < 2:
            return
        x = np.arange(a + 1, b)
        chord = f[a] + (f[b] - f[a]) * (x - a) / (b - a)
        d = np.abs(f[a + 1:b] - chord)
        k = int(np.argmax(d))
        if d[k] > tol:
            heapq.heappush(heap, (-float(d[k]), a, b, a + 1 + k))

    push(0, n - 1)
    while heap and len(keep) < cap:
        _, a, b, m = heapq.heappop(heap)
        keep.append(m)
        push(a, m)
        push(m, b)
    return np.unique(keep)


def dynamic_windows(vertices: np.ndarray, n: int, max_len: int) -> np.ndarray:
    """Windows ``[start, end)`` tiling ``[0, n)``: cut at the turning points ``vertices``
    and into equal pieces of at most ``max_len`` samples in between. Shape (K, 2)."""
    cuts = np.unique(np.r_[np.asarray(vertices, np.int64), n])
    cuts = cuts[(cuts > 0) & (cuts <= n)]
    starts = np.r_[0, cuts[:-1]]
    out: list[tuple[int, int]] = []
    for s, e in zip(starts, cuts, strict=True):
        k = max(int(np.ceil((e - s) / max_len)), 1)
        edges = np.round(np.linspace(s, e, k + 1)).astype(np.int64)
        out.extend(zip(edges[:-1].tolist(), edges[1:].tolist(), strict=True))
    return np.asarray([(s, e) for s, e in out if e > s], dtype=np.int64).reshape(-1, 2)


def feature_noise(f: np.ndarray, dt: float, span_s: float = 30.0) -> float:
    """Robust standard deviation of the high-frequency part of ``f``: the median absolute
    deviation of its residual from a Savitzky-Golay fit over ``span_s`` (transients are a
    small share of the samples and do not move the median)."""
    r = f - smooth(f, dt, span_s)
    return float(1.4826 * np.median(np.abs(r - np.median(r))))


def window_mean_noise(f: np.ndarray, dt: float, window_s: float) -> float:
    """Robust standard deviation of the noise of the mean feature over a window of
    ``window_s``: the feature averaged over consecutive windows of ``window_s``, and the
    white-noise estimate of that series (``uuvgen.segment.gpr.white_noise_std``: the MAD of
    its second differences, which cancel the level and trend of the motion; a turn's start
    and end touch a few of them only). The windows' averaging and the noise's correlation
    are measured, not assumed. Fewer than eight windows: ``feature_noise``."""
    from uuvgen.segment.gpr import white_noise_std

    f = np.asarray(f, float)
    k = max(int(round(window_s / dt)), 1)
    m = len(f) // k
    if m < 8:
        return feature_noise(f, dt)
    return white_noise_std(f[:m * k].reshape(m, k).mean(axis=1))


def _weighted_quantiles(x: np.ndarray, w: np.ndarray, qs) -> tuple[float, ...]:
    order = np.argsort(x)
    cw = np.cumsum(w[order])
    cw = cw / cw[-1]
    return tuple(float(x[order][min(np.searchsorted(cw, q), len(x) - 1)]) for q in qs)


def _label(value: float, threshold: float, labels: tuple[str, str, str]) -> str:
    if value > threshold:
        return labels[2]
    if value < -threshold:
        return labels[1]
    return labels[0]


class PlaneSegmenter(ParamsMixin):
    """Segments of one plane from its feature (heading rate or pitch), by OPTICS.

    Parameters (keyword-only)
    ----------
    threshold : the floor of the label threshold, in the feature's SI unit (rad/s or
        rad). Required.
    kappa : the label threshold is ``max(threshold, kappa * std(feature))``; 0.2. The
        paper gives no plane threshold; this is Eq. 36's adaptive idea (a fraction of the
        trial's own spread), so a vehicle that turns at 5 deg/s does not call its
        0.1 deg/s wander in a straight line a turn, while a vehicle with the paper's
        0.2 deg/s turns keeps the floor.
    labels : ``(zero, negative, positive)`` label names.
    window_s : longest fixed window between turning points, s; 20 s.
    turning_tol : RDP tolerance for the turning points, feature units; default twice the
        threshold. Never below four times the feature's noise (``noise_``), so noise
        does not cut the trajectory into slivers.
    min_samples : OPTICS ``min_samples``; 5.
    eps : cluster extraction radius in threshold units; 0.5.
    min_segment_s : shortest segment kept, s; 10 s.
    refine : move boundaries to the transient onsets (see module doc); True.
    max_turning_points : cap on the RDP vertices; default one per 2 s of data.
    transient_s : a run whose feature changes by a level step or more over this time is
        a transient, s; 30 s.
    level_step : neighbouring segments with one label but median features at least
        ``level_step`` thresholds apart stay separate segments (a turn that tightens);
        0.5.
    overshoot : a segment of at most ``3 transient_s`` that went past its same-label
        successor's level by less than this share of the step into it is an overshoot
        the successor settles from, and the two are merged; 0.25 (the overshoot of a
        second-order step response with zeta = 0.4).
    noise_kappa : the threshold and the level step are at least ``noise_kappa`` standard
        deviations of a window mean's noise (``window_noise_``); 3. A clean log (a
        simulation) has none, so only a noisy log's threshold rises; 0 switches it off.

    Learned attributes (after ``fit(t, feature)``)
    ------------------
    threshold_ : the label threshold used (feature units).
    noise_ : robust noise level of the feature (see ``feature_noise``).
    window_noise_ : robust noise of a ``window_s`` window's mean feature:
        ``window_mean_noise``, capped by ``noise_`` (the noise of a mean never exceeds
        its samples'; the cap keeps motion that changes every few windows from counting).
    level_ : the level step used, feature units: ``max(level_step threshold_,
        noise_kappa window_noise_)``.
    turning_tol_ : the RDP tolerance used.
    turning_points_ : RDP vertex indices.
    windows_ : (K, 2) window index ranges ``[start, end)``.
    window_features_ : (K,) window mean feature (SI).
    clusters_ : (K,) OPTICS cluster per window (-1 noise).
    cluster_means_ : dict cluster -> duration-weighted mean feature.
    window_labels_ : (K,) label per window before the segment post-processing.
    breakpoints_ : segment end indices; the last equals the sample count.
    labels_ : label per segment.
    """

    def __init__(self, *, threshold: float, labels: tuple[str, str, str] = HORIZONTAL_LABELS,
                 window_s: float = 20.0, turning_tol: float | None = None,
                 min_samples: int = 5, eps: float = 0.5, min_segment_s: float = 10.0,
                 refine: bool = True, max_turning_points: int | None = None,
                 transient_s: float = 30.0, kappa: float = 0.2, level_step: float = 0.5,
                 overshoot: float = 0.25, noise_kappa: float = 3.0):
        self.threshold = threshold
        self.labels = labels
        self.window_s = window_s
        self.turning_tol = turning_tol
        self.min_samples = min_samples
        self.eps = eps
        self.min_segment_s = min_segment_s
        self.refine = refine
        self.max_turning_points = max_turning_points
        self.transient_s = transient_s
        self.kappa = kappa
        self.level_step = level_step
        self.overshoot = overshoot
        self.noise_kappa = noise_kappa

    def validate(self) -> None:
        for name in ("threshold", "window_s", "eps", "min_segment_s", "transient_s",
                     "level_step"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)})")
        if self.turning_tol is not None and not self.turning_tol > 0:
            raise ValueError(f"turning_tol must be > 0 (got {self.turning_tol})")
        if not 0 <= self.overshoot < 1:
            raise ValueError(f"overshoot must be in [0, 1) (got {self.overshoot})")
        if not self.kappa >= 0:
            raise ValueError(f"kappa must be >= 0 (got {self.kappa})")
        if not self.noise_kappa >= 0:
            raise ValueError(f"noise_kappa must be >= 0 (got {self.noise_kappa})")
        if int(self.min_samples) < 2:
            raise ValueError(f"min_samples must be >= 2 (got {self.min_samples})")

    def fit(self, t: np.ndarray, feature: np.ndarray) -> PlaneSegmenter:
        """Segment the ``feature`` series sampled uniformly at times ``t`` (s)."""
        self.validate()
        t = np.asarray(t, float)
        f = np.asarray(feature, float)
        n = len(f)
        if n < 2:
            raise ValueError("need at least two samples")
        dt = float(np.median(np.diff(t)))
        self.dt_ = dt
        self.noise_ = feature_noise(f, dt)
        # the noise of a mean never exceeds the noise of its samples: the cap keeps a log
        # whose motion changes within a few windows (trial A) from reading it as noise
        self.window_noise_ = min(window_mean_noise(f, dt, self.window_s), self.noise_)
        self.threshold_ = max(float(self.threshold), float(self.kappa) * float(np.std(f)),
                              float(self.noise_kappa) * self.window_noise_)
        self.level_ = max(float(self.level_step) * self.threshold_,
                          float(self.noise_kappa) * self.window_noise_)
        tol = self.turning_tol if self.turning_tol is not None else 2.0 * self.threshold_
        tol = max(tol, 4.0 * self.noise_)
        self.turning_tol_ = tol
        cap = self.max_turning_points
        if cap is None:
            cap = max(int(n * dt / 2.0), 16)
        self.turning_points_ = turning_points(f, tol, cap)
        max_len = max(int(round(self.window_s / dt)), 1)
        self.windows_ = dynamic_windows(self.turning_points_, n, max_len)
        w = self.windows_
        csum = np.r_[0.0, np.cumsum(f)]
        lengths = (w[:, 1] - w[:, 0]).astype(float)
        self.window_features_ = (csum[w[:, 1]] - csum[w[:, 0]]) / lengths
        self._cluster(lengths)
        self._segments(f)
        return self

    # -- clustering -----------------------------------------------------------------------
    def _cluster(self, lengths: np.ndarray) -> None:
        x = self.window_features_ / self.threshold_
        k = len(x)
        clusters = np.full(k, -1, dtype=np.int64)
        min_samples = int(self.min_samples)
        if k > min_samples:
            clusters = optics_dbscan(x, min_samples, eps=self.eps,
                                     max_eps=max(4.0 * self.eps, 1.0))
        self.clusters_ = clusters
        self.cluster_means_ = {}
        thr = self.threshold_
        own = [_label(v, thr, self.labels) for v in self.window_features_]
        labels = np.asarray(own, dtype=object)
        # the motion state of each window: its cluster (or its own label when the cluster
        # is not coherent or it is noise) and its level in steps of ``level_step``
        # thresholds (neighbours closer than one step are merged again later)
        step = self.level_
        bins = np.floor(self.window_features_ / step + 0.5).astype(np.int64)
        states = np.empty(k, dtype=object)
        for i, lab in enumerate(own):
            states[i] = ("own", lab, int(bins[i]))
        coherent: dict[int, float] = {}
        for c in np.unique(clusters[clusters >= 0]):
            m = clusters == c
            mean = float(np.average(self.window_features_[m], weights=lengths[m]))
            self.cluster_means_[int(c)] = mean
            lo, hi = _weighted_quantiles(self.window_features_[m], lengths[m], (0.05, 0.95))
            if hi - lo <= 2.0 * thr:
                coherent[int(c)] = mean
                labels[m] = _label(mean, thr, self.labels)
                for i in np.flatnonzero(m).tolist():
                    states[i] = ("cluster", int(c), int(bins[i]))
        if coherent:
            # a noise window within one threshold of a coherent state belongs to it
            ids = np.asarray(list(coherent))
            centres = np.asarray([coherent[c] for c in ids])
            for i in np.flatnonzero(clusters < 0).tolist():
                d = np.abs(centres - self.window_features_[i])
                j = int(np.argmin(d))
                if d[j] < thr:
                    labels[i] = _label(float(centres[j]), thr, self.labels)
                    states[i] = ("cluster", int(ids[j]), int(bins[i]))
        self.window_labels_ = labels
        self.window_states_ = states

    # -- post-processing ------------------------------------------------------------------
    def _segments(self, f: np.ndarray) -> None:
        n = len(f)
        segs = _merge_equal([[int(s), int(e), lab, st] for (s, e), lab, st in
                             zip(self.windows_, self.window_labels_, self.window_states_,
                                 strict=True)])
        min_len = max(int(round(self.min_segment_s / self.dt_)), 1)
        tol = self.level_
        segs = _absorb_transients(segs, f, min_len, tol / (self.transient_s / self.dt_),
                                  max(self.threshold_, 4.0 * self.noise_), self.overshoot)
        segs = _absorb_short(segs, min_len)
        hump = int(round(3.0 * self.transient_s / self.dt_))
        segs = _merge_close(segs, f, tol, self.overshoot, hump)
        if self.refine and len(segs) > 1:
            segs = self._refine(f, segs)
            segs = _absorb_short(segs, min_len)
            segs = _merge_close(segs, f, tol, self.overshoot, hump)
        self.breakpoints_ = np.asarray([seg[1] for seg in segs], dtype=np.int64)
        self.labels_ = [seg[2] for seg in segs]
        self.levels_ = np.asarray([float(np.median(f[seg[0]:seg[1]])) for seg in segs])
        assert self.breakpoints_[-1] == n

    def _refine(self, f: np.ndarray, segs: list[list]) -> list[list]:
        new = []
        for i in range(1, len(segs)):
            a0, b = segs[i - 1][0], segs[i][0]
            b1 = segs[i][1]
            fa = float(np.median(f[a0:b]))
            fb = float(np.median(f[b:b1]))
            nb = b
            if abs(fb - fa) >= 0.5 * self.level_:
                lo = a0 + (b - a0) // 2
                hi = b + (b1 - b) // 2
                onset = _ramp_onset(f[lo:hi], fa, fb, max(int(round(120.0 / self.dt_)), 2))
                nb = lo + int(round(min(max(onset, 1.0), hi - lo - 1.0)))
            new.append(nb)
        # keep boundaries strictly increasing; a boundary that cannot be placed is dropped
        out = [list(segs[0])]
        for nb, seg in zip(new, segs[1:], strict=True):
            nb = min(max(nb, out[-1][0] + 1), seg[1] - 1)
            if nb <= out[-1][0]:
                out[-1][1] = seg[1]
                continue
            out[-1][1] = nb
            out.append([nb, seg[1], seg[2], seg[3]])
        return _merge_equal(out)


def _ramp_onset(y: np.ndarray, fa: float, fb: float, max_ramp: int) -> float:
    """Onset of the change of ``y`` from level ``fa`` to level ``fb``: the start of the
    clamped ramp (``fa`` until ``t0``, linear over ``T`` samples, ``fb`` after) that fits
    ``y`` best in least squares, over every ``t0`` and ``T`` up to ``max_ramp`` samples.

    Every sample counts, so noise on a small step moves the fit far less than it moves
    any single level crossing. Sums over the ramp come from prefix sums, so each (t0, T)
    costs O(1)."""
    y = np.asarray(y, float)
    m = len(y)
    if m < 3:
        return m / 2.0
    s = fb - fa
    z = y - fa
    zero = np.r_[0.0, np.cumsum(z * z)]                 # SSE of level fa on [0, a)
    w = (y - fb) ** 2
    one = np.r_[np.cumsum(w[::-1])[::-1], 0.0]          # SSE of level fb on [a, m)
    idx = np.arange(m, dtype=float)
    c1 = np.r_[0.0, np.cumsum(z)]
    ci = np.r_[0.0, np.cumsum(z * idx)]
    ramps = np.unique(np.r_[np.arange(1, min(m, 30) + 1),
                            np.geomspace(30, max(min(max_ramp, m - 1), 30), 40).astype(int)])
    best = (np.inf, 0.0)
    for ramp in ramps:
        if ramp >= m:
            continue
        a = np.arange(0, m - ramp + 1)
        e = a + ramp
        sum_z2 = zero[e] - zero[a]
        sum_zi = (ci[e] - ci[a]) - a * (c1[e] - c1[a])
        sum_i2 = (ramp - 1) * ramp * (2 * ramp - 1) / 6.0
        k = s / ramp
        sse = zero[a] + (sum_z2 - 2 * k * sum_zi + k * k * sum_i2) + one[e]
        j = int(np.argmin(sse))
        if sse[j] < best[0]:
            best = (float(sse[j]), float(a[j]))
    return best[1]


def _merge_equal(segs: list[list]) -> list[list]:
    """Merge neighbours in the same motion state (``[start, end, label, state]`` rows)."""
    out: list[list] = []
    for seg in segs:
        if out and out[-1][3] == seg[3]:
            out[-1][1] = int(seg[1])
        else:
            out.append([int(seg[0]), int(seg[1]), seg[2], seg[3]])
    return out


def _merge_close(segs: list[list], f: np.ndarray, tol: float, overshoot: float = 0.0,
                 max_overshoot_len: int = 0) -> list[list]:
    """Merge neighbours with the same label when they are one motion state.

    They are when their median features differ by less than ``tol``; or when the first
    ends (its last tenth) within ``tol`` of the second's median (it is the tail of the
    transient into the second); or when the first, at most ``max_overshoot_len``
    samples long, ends past the second's level by less than ``overshoot`` times the step
    it made from the segment before and closes half its distance to that level over its
    length (an overshoot of a second-order response, which the second settles from; a
    steady turn that a milder one follows does not converge). Neighbours further apart
    stay separate (a turn that tightens is two segments, so each keeps its own yaw
    rate)."""
    def med(seg):
        return float(np.median(f[seg[0]:seg[1]]))

    out = [list(segs[0])]
    for seg in segs[1:]:
        prev = out[-1]
        if prev[2] == seg[2]:
            k = max((prev[1] - prev[0]) // 10, 1)
            m_prev, m_next = med(prev), med(seg)
            tail = float(np.mean(f[prev[1] - k:prev[1]]))
            settles = False
            if len(out) > 1 and prev[1] - prev[0] <= max_overshoot_len:
                m_before = med(out[-2])
                head = float(np.mean(f[prev[0]:prev[0] + k]))
                settles = (min(m_before, tail) < m_next < max(m_before, tail)
                           and abs(tail - m_next) < overshoot * abs(tail - m_before)
                           and abs(tail - m_next) < 0.5 * abs(head - m_next))
            if abs(m_prev - m_next) < tol or settles or abs(tail - m_next) < tol:
                prev[1] = seg[1]
                prev[3] = seg[3]
                continue
        out.append(list(seg))
    return out


def _slope(y: np.ndarray) -> float:
    """Least-squares slope of ``y`` against its index."""
    n = len(y)
    if n < 2:
        return 0.0
    x = np.arange(n) - (n - 1) / 2.0
    return float(np.dot(x, y - y.mean()) / np.dot(x, x))


def _drift(y: np.ndarray) -> float:
    """Robust slope of ``y`` per sample: the change of its median from the first half to
    the second over the half-length. A transient at either end (the overshoot a switch
    starts, the smoothing's ringing at the next switch) shorter than a quarter of ``y``
    moves neither median, where it tilts a least-squares line."""
    n = len(y)
    if n < 4:
        return _slope(y)
    h = n // 2
    return float(np.median(y[n - h:]) - np.median(y[:h])) / float(n - h)


def _absorb_transients(segs: list[list], f: np.ndarray, min_len: int,
                       max_slope: float, threshold: float = 0.0,
                       overshoot: float = 0.0) -> list[list]:
    """Fold every transient run into the steady run after it (before it, at the end).

    A run is steady when it lasts ``min_len`` samples and its drift (``_drift``) is
    under ``max_slope`` (feature units per sample); anything else - a short run, a ramp,
    the pieces of a slow rise cut by the level steps - is the transient that a command
    switch starts, and belongs to the segment whose steady state it approaches.

    Except an excursion: consecutive transient runs that stay for ``min_len / 2``
    beyond both neighbouring steady levels (by more than ``threshold``, the label
    threshold or the feature's noise, and than ``overshoot`` times the step between them)
    are a command held too briefly for its response to settle (a 13-s dive, a 5-s rudder
    pulse on an aggressive trial; one neighbour at the window's ends), not the
    way from one level to the next: they stay a segment of their own (``_excursions``).
    ``threshold`` = 0 (default) keeps no excursion."""
    steady = [seg[1] - seg[0] >= min_len and abs(_drift(f[seg[0]:seg[1]])) < max_slope
              for seg in segs]
    if not any(steady):
        return segs
    if threshold > 0:
        segs, steady = _excursions(segs, steady, f, min_len, threshold, overshoot)
    out: list[list] = []
    pending: int | None = None
    for seg, ok in zip(segs, steady, strict=True):
        if ok:
            out.append([seg[0] if pending is None else pending, seg[1], seg[2], seg[3]])
            pending = None
        elif pending is None:
            pending = seg[0]
    if pending is not None:
        out[-1][1] = segs[-1][1]
    return _merge_equal(out)


#: An excursion holds at least this many samples beyond its neighbours: twice the
#: shortest smoothing window (``smooth``), so one smoothed spike of a sparse log, or the
#: 5-s pitch blip a propeller switch gives REMUS in a 1 Hz log, is none (as a segment of
#: its own that blip cost trial G's plain 1 Hz plan 13 points of depth hits).
MIN_EXCURSION_SAMPLES = 10


def _excursions(segs: list[list], steady: list[bool], f: np.ndarray, min_len: int,
                threshold: float, overshoot: float) -> tuple[list[list], list[bool]]:
    """``segs`` and ``steady`` with every excursion (``_absorb_transients``) made one
    steady run: from the transient group's start to the end of its longest stretch
    beyond both neighbouring levels (which must last ``min_len / 2`` and
    ``MIN_EXCURSION_SAMPLES``); the transient after it is left to fold into the next
    steady run."""
    out: list[list] = []
    flags: list[bool] = []
    k, n = 0, len(segs)
    while k < n:
        if steady[k]:
            out.append(segs[k])
            flags.append(True)
            k += 1
            continue
        j = k
        while j < n and not steady[j]:
            j += 1
        a, e = segs[k][0], segs[j - 1][1]
        span = None
        if e - a >= max(min_len // 2, MIN_EXCURSION_SAMPLES):
            levels = [float(np.median(f[segs[i][0]:segs[i][1]])) for i in (k - 1, j)
                      if 0 <= i < n]
            lo, hi = min(levels), max(levels)
            margin = max(threshold, overshoot * (hi - lo))
            y = f[a:e]
            span = max(_longest_run(y > hi + margin), _longest_run(y < lo - margin),
                       key=lambda r: r[1] - r[0])
            if span[1] - span[0] < max(min_len // 2, MIN_EXCURSION_SAMPLES):
                span = None
        if span is None:
            out.extend(segs[k:j])
            flags.extend([False] * (j - k))
        else:
            b = a + span[1]
            mid = (a + span[0] + b) // 2
            label = next(seg[2] for seg in segs[k:j] if seg[0] <= mid < seg[1])
            out.append([a, b, label, ("excursion", int(a))])
            flags.append(True)
            if b < e:
                out.append([b, e, label, ("transient", int(b))])
                flags.append(False)
        k = j
    return out, flags


def _longest_run(mask: np.ndarray) -> tuple[int, int]:
    """(start, end) of the longest run of True in ``mask``; (0, 0) when there is none."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    if len(edges) == 0:
        return 0, 0
    starts, ends = edges[::2], edges[1::2]
    i = int(np.argmax(ends - starts))
    return int(starts[i]), int(ends[i])


def _is_excursion(seg: list) -> bool:
    state = seg[3]
    return isinstance(state, tuple) and len(state) > 0 and state[0] == "excursion"


def _absorb_short(segs: list[list], min_len: int) -> list[list]:
    """Absorb runs shorter than ``min_len`` into the next run (the previous at the end),
    shortest first, merging equal neighbours as they meet."""
    segs = [list(s) for s in segs]
    while len(segs) > 1:
        # an excursion (``_excursions``) is kept from half the length
        lengths = [(s[1] - s[0]) * (2 if _is_excursion(s) else 1) for s in segs]
        i = int(np.argmin(lengths))
        if lengths[i] >= min_len:
            break
        if i + 1 < len(segs):
            segs[i + 1][0] = segs[i][0]
        else:
            segs[i - 1][1] = segs[i][1]
        del segs[i]
        segs = _merge_equal(segs)
    return segs
