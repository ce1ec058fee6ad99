"""Speed change points by Gaussian process regression (Lin et al. 2026, Sec. 3.1.1).

The paper's procedure, and what this module does for each step:

1. *Normalise the speed, configure a fixed sliding window and a prediction window.*
   ``z = (v - mean v) / max(std v, norm_floor)`` over the analysed window. The floor keeps
   a trial at one steady speed from having its noise blown up to unit variance.
   The windows are in seconds; a log too coarse to put ``min_samples`` (10) samples in
   the prediction window has the windows and the length scale stretched by one factor.
2. *GPR on the sliding window, squared-exponential kernel with fixed hyperparameters*
   (Eq. 35): ``k(x_i, x_j) = sf2 exp(-(x_i - x_j)^2 / (2 l^2)) + sn2 delta_ij`` with the
   input ``x`` the time in seconds, so one set of defaults serves 1 Hz and 10 Hz logs.
   Each window's GP has its own unknown constant mean (Rasmussen & Williams Eq. 2.42),
   so a window is predicted from its own level, not pulled towards the trial's mean.
   *The noise ``sn`` is the log's own* (beyond the paper, which fixes it): the robust
   white-noise estimate of the speed (MAD of its second differences, which cancel the
   signal's level and trend; steps touch too few of them to move the median), combined
   in quadrature with a floor of 0.015 m/s for a noise-free log, in m/s, then
   normalised. A clean simulated log gets the floor (steps of about 0.04 m/s and more are
   resolved), a noisy field log its noise (no change point from noise alone).
   ``noise_std`` overrides the estimate (normalised units, as before).
3. *A point is a change point when more than 50 % of the prediction window falls outside
   the 92 % confidence interval.* The interval is for an observation (latent variance
   plus noise ``sn2``, as scikit-learn's ``predict(return_std=True)`` gives with a
   ``WhiteKernel``). The point is the first sample of the prediction window; after the
   screening (4.) it is moved to the onset of the change (``_onsets``: a window that
   starts before a quick step is flagged when most of it follows the step, and a slow
   response only once it has grown).
4. *Remove the latter of two adjacent change points that are too close.* Applied to the
   ordered list of flagged points as the paper words it (adjacent in that list), so a run
   of consecutive flags collapses onto its earliest point, and kept points are at least
   ``min_segment_s`` apart. Beyond the paper: a point whose training window holds the
   previous change point is that change's echo and is dropped (``drop_echoes``), so
   change points are at least one training window (60 s) apart.
5. *Classify each segment by its mean acceleration against sigma_th = kappa sigma_A*
   (Eq. 36, kappa = 0.5); sigma_A is the standard deviation of the instantaneous
   acceleration over the whole analysed window. The instantaneous acceleration is a
   Savitzky-Golay derivative over ``accel_smooth_s`` (a raw difference of a logged speed
   is mostly noise). Beyond the paper (``split_settling=True``): a segment whose
   acceleration dies out before its end is cut where ``|a|`` falls below sigma_th for
   good, into an accelerating/decelerating head and a constant tail. The LAAV surge
   channel (Eq. 7) is a step response, so a change-point segment is a transient followed
   by a steady speed; the cut lets the labels describe the motion, and leaves the change
   points (the command switches) alone.

Batching: with fixed hyperparameters and a uniform time base, every window shares one
kernel matrix ``K`` (W x W) and one cross-covariance ``K*`` (P x W). One Cholesky
factorisation gives ``A = K* K^-1``; the predictive means of all windows are then one
matrix product ``Y A^T`` (Y the windows stacked as rows, a strided view of the series),
and the predictive variance, which does not depend on the data, is one vector.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import ndtri

from uuvgen._estimator import ParamsMixin

SPEED_LABELS = ("constant", "accelerating", "decelerating")
_CHUNK_WINDOWS = 8192


def se_kernel(xa: np.ndarray, xb: np.ndarray, signal_var: float, length_scale: float) -> np.ndarray:
    """Squared-exponential part of Eq. 35: ``sf2 exp(-(xa_i - xb_j)^2 / (2 l^2))``."""
    d = np.subtract.outer(np.asarray(xa, float), np.asarray(xb, float))
    return signal_var * np.exp(-0.5 * (d / length_scale) ** 2)


def predictive_operator(x_train: np.ndarray, x_pred: np.ndarray, *, signal_var: float,
                        length_scale: float, noise_var: float, alpha: float = 0.0,
                        constant_mean: bool = False):
    """The shared GP posterior operator: ``(A, var)`` with mean = ``A @ y`` for any window.

    ``A = K*(x_pred, x_train) (K(x_train, x_train) + (noise_var + alpha) I)^-1`` from one
    Cholesky factorisation; ``var`` is the predictive variance of an observation at
    ``x_pred`` (signal + noise - explained), the same for every window. ``alpha`` is extra
    diagonal jitter on the training matrix only (scikit-learn's ``alpha``).

    ``constant_mean=True``: the GP has an unknown constant mean ``b`` with a flat prior
    (Rasmussen & Williams 2006, Sec. 2.7, Eq. 2.42, with ``h(x) = 1``): ``b`` is the
    generalised least-squares mean of the window, ``b = 1' K^-1 y / 1' K^-1 1``, the
    prediction ``K* K^-1 (y - b) + b`` (still linear in ``y``, so ``A`` absorbs it) and the
    variance gains ``R^2 / (1' K^-1 1)`` with ``R = 1 - K* K^-1 1``. The prediction then
    does not shrink towards zero (the trial's mean): a window far from the mean is
    predicted as well as one at it.
    """
    x_train = np.asarray(x_train, float)
    x_pred = np.asarray(x_pred, float)
    k = se_kernel(x_train, x_train, signal_var, length_scale)
    k[np.diag_indices_from(k)] += noise_var + alpha
    k_star = se_kernel(x_pred, x_train, signal_var, length_scale)
    factor = cho_factor(k, lower=True, check_finite=False)
    a = cho_solve(factor, k_star.T, check_finite=False).T  # (P, W) = K* K^-1
    var = signal_var + noise_var - np.einsum("ij,ij->i", a, k_star)
    if constant_mean:
        ones = np.ones(len(x_train))
        k_inv_1 = cho_solve(factor, ones, check_finite=False)
        total = float(ones @ k_inv_1)
        r = 1.0 - a @ ones
        a = a + np.outer(r, k_inv_1 / total)
        var = var + r * r / total
    return a, np.maximum(var, 0.0)


def predictive_stats(x_train: np.ndarray, x_pred: np.ndarray, y_windows: np.ndarray, *,
                     signal_var: float, length_scale: float, noise_var: float,
                     alpha: float = 0.0, constant_mean: bool = False
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Predictive mean (n, P) and standard deviation (P,) for many windows at once.

    ``y_windows`` (n, W) holds the training targets of ``n`` windows that share the inputs
    ``x_train``; all are predicted at ``x_pred``. With ``constant_mean=False``, equal (to
    rounding) to fitting ``GaussianProcessRegressor(ConstantKernel(sf2, "fixed") *
    RBF(l, "fixed") + WhiteKernel(sn2, "fixed"), optimizer=None, normalize_y=False,
    alpha=alpha)`` to each window and calling ``predict(x_pred, return_std=True)``; with
    ``constant_mean=True``, the limit of adding ``ConstantKernel(c)`` as ``c -> inf``.
    """
    a, var = predictive_operator(x_train, x_pred, signal_var=signal_var,
                                 length_scale=length_scale, noise_var=noise_var, alpha=alpha,
                                 constant_mean=constant_mean)
    y = np.atleast_2d(np.asarray(y_windows, float))
    return y @ a.T, np.sqrt(var)


def outside_fraction(z: np.ndarray, dt: float, *, window: int, horizon: int, signal_var: float,
                     length_scale: float, noise_var: float, confidence: float,
                     constant_mean: bool = True) -> np.ndarray:
    """For each window start ``i``: the fraction of ``z[i+window : i+window+horizon]`` that
    falls outside the central ``confidence`` interval of the GP fitted to
    ``z[i : i+window]`` (with its own constant mean unless ``constant_mean=False``).
    Length ``len(z) - window - horizon + 1``."""
    z = np.ascontiguousarray(z, float)
    n_win = len(z) - window - horizon + 1
    if n_win <= 0:
        return np.zeros(0)
    x_train = np.arange(window) * dt
    x_pred = (window + np.arange(horizon)) * dt
    a, var = predictive_operator(x_train, x_pred, signal_var=signal_var,
                                 length_scale=length_scale, noise_var=noise_var,
                                 constant_mean=constant_mean)
    half_width = ndtri(0.5 + 0.5 * confidence) * np.sqrt(var)  # (P,)
    train = np.lib.stride_tricks.sliding_window_view(z, window)
    pred = np.lib.stride_tricks.sliding_window_view(z[window:], horizon)
    at = np.ascontiguousarray(a.T)
    frac = np.empty(n_win)
    for s in range(0, n_win, _CHUNK_WINDOWS):
        e = min(s + _CHUNK_WINDOWS, n_win)
        mean = train[s:e] @ at
        frac[s:e] = (np.abs(pred[s:e] - mean) > half_width).mean(axis=1)
    return frac


def white_noise_std(y: np.ndarray, lag: int = 1) -> float:
    """Robust standard deviation of the white noise on a piecewise-smooth series ``y``.

    The second differences ``d_i = y[i+2L] - 2 y[i+L] + y[i]`` (lag ``L`` samples) cancel a
    constant and a linear trend, so a smooth signal leaves them near zero, and white noise
    of standard deviation ``s`` makes them normal with variance ``6 s^2``. Steps and spikes
    touch a few of them only, so the median absolute value ignores them:
    ``s = 1.4826 median |d| / sqrt(6)`` (1.4826 = 1 / Phi^-1(3/4), the MAD of a normal).
    Samples that are not finite are left out. A lag longer than one sample sees noise
    correlated over fewer than ``L`` samples too.
    """
    y = np.asarray(y, float)
    lag = max(int(lag), 1)
    if len(y) < 2 * lag + 1:
        return 0.0
    d = y[2 * lag:] - 2.0 * y[lag:-lag] + y[:-2 * lag]
    d = d[np.isfinite(d)]
    if len(d) == 0:
        return 0.0
    return float(1.482602218505602 * np.median(np.abs(d)) / np.sqrt(6.0))


def thin_change_points(points: np.ndarray, min_gap: int) -> np.ndarray:
    """Remove the latter of two adjacent points closer than ``min_gap`` samples.

    "Adjacent" in the ordered list of flagged points (the paper's wording), so a run of
    flags spaced closer than ``min_gap`` keeps only its first point."""
    points = np.unique(np.asarray(points, dtype=np.int64))
    if len(points) == 0:
        return points
    keep = np.r_[True, np.diff(points) >= min_gap]
    return points[keep]


def drop_echoes(points: np.ndarray, window: int) -> np.ndarray:
    """Keep a change point only when the previous kept one lies outside its training
    window (at least ``window`` samples before it).

    A step inside the training window is fitted by the smooth GP as a slope, so every
    window that straddles it mispredicts: with noise, that run of flags breaks into pieces
    that the screening keeps apart. Those later pieces echo the step, not a new change."""
    kept: list[int] = []
    for c in np.asarray(points, dtype=np.int64).tolist():
        if not kept or c - kept[-1] >= window:
            kept.append(c)
    return np.asarray(kept, dtype=np.int64)


class SpeedChangePoints(ParamsMixin):
    """GPR change points of a speed series and their constant/accelerating/decelerating segments.

    Parameters (keyword-only; defaults are the paper's where it gives one)
    ----------
    window_s : sliding (training) window, s. Paper: not given; 60 s.
    predict_s : prediction window, s. Paper: not given; 10 s.
    length_scale_s : kernel length scale l, s (Eq. 35). Paper: not given; 80 s.
    signal_var : kernel signal variance sf2 of the normalised speed (Eq. 35); 1.
    noise_std : kernel noise sn (sn2 = noise_std^2), normalised units (Eq. 35). Default
        None: estimated from the log (see ``noise_mps_``); a number overrides it.
    noise_floor : the least speed noise assumed, m/s; 0.015 m/s. The estimate is
        ``hypot(white_noise_std(speed), noise_floor)``: the log's own white noise, and a
        floor that stands for what the GP cannot predict in a noise-free log (a turn's
        drag, a current's projection on the body axis after a rudder switch). Steps
        smaller than about 2.5 times the noise (0.04 m/s at the floor) are not resolved.
    noise_lag_s : lag of the second differences of the noise estimate, s; 1 s (one
        sample at 1 Hz or slower).
    min_samples : the prediction window holds at least this many samples; 10. A coarser
        log (fewer than ``min_samples`` samples in ``predict_s``) has its three time
        constants (``window_s``, ``predict_s``, ``length_scale_s``) stretched by one
        factor ``min_samples dt / predict_s``, so that "more than half the prediction
        window outside" is a test on ten samples, not a coin of one or two (an 8-s
        glider log: 480 s, 80 s, 640 s).
    resolution_s : the search runs on block means of the speed over this span, s; 1 s. A
        faster log (10 Hz) is averaged to 1 Hz first: a change on the scale of the 10-s
        prediction window gains nothing from more samples, while the manoeuvres' speed
        wander, which is not white noise, would count as ten times the evidence. Change
        points are the first samples of their blocks (at most 1 s early).
    confidence : confidence interval (paper: 92 %).
    outside_fraction : share of the prediction window outside the interval that makes a
        change point (paper: more than 50 %).
    min_segment_s : minimum segment length for the screening step, s; 20 s.
    kappa : Eq. 36 coefficient (paper: 0.5).
    accel_smooth_s : span of the Savitzky-Golay derivative for accelerations, s; 10 s.
    norm_floor : lower bound of the normalising standard deviation, m/s; 0.1 m/s.
    split_settling : cut a segment where its acceleration has died out (see module doc).
    min_transient_s : shortest accelerating/decelerating head that ``split_settling`` cuts
        off, s; 5 s. (The constant tail must be at least ``min_segment_s`` long.)

    Learned attributes (after ``fit(t, speed)``)
    ------------------
    change_points_ : sample indices of the change points (after screening).
    flagged_ : sample indices flagged before screening.
    scale_ : the normalising standard deviation, m/s.
    noise_white_ : the white-noise estimate ``white_noise_std`` of the (block-mean)
        speed, m/s.
    noise_mps_ : the kernel noise used, m/s; ``noise_std_`` the same normalised
        (``noise_mps_ / scale_``).
    stretch_ : the factor the time constants were stretched by (1 unless coarse).
    block_ : samples per block mean (1 at 1 Hz or slower, 10 at 10 Hz).
    outside_fraction_ : per sample, the outside fraction of the window whose prediction
        starts there (NaN where no window predicts).
    accel_ : instantaneous (smoothed) acceleration, m/s^2.
    sigma_a_, threshold_ : sigma_A and sigma_th = kappa sigma_A, m/s^2.
    breakpoints_ : segment end indices; the last equals the sample count.
    labels_ : one label per segment (``SPEED_LABELS``).
    settings_ : per segment, the speed setting it implies, m/s: for a change-point segment
        without a transient (constant throughout) its mean; for one with a transient, the
        speed at its end (mean of its last ``min(min_segment_s / 2, 10 s)``), which both
        of its pieces (the transient and the constant tail) share.
    """

    def __init__(self, *, window_s: float = 60.0, predict_s: float = 10.0,
                 length_scale_s: float = 80.0, signal_var: float = 1.0,
                 noise_std: float | None = None, noise_floor: float = 0.015,
                 noise_lag_s: float = 1.0, min_samples: int = 10, resolution_s: float = 1.0,
                 confidence: float = 0.92, outside_fraction: float = 0.5,
                 min_segment_s: float = 20.0, kappa: float = 0.5, accel_smooth_s: float = 10.0,
                 norm_floor: float = 0.1, split_settling: bool = True,
                 min_transient_s: float = 5.0):
        self.window_s = window_s
        self.predict_s = predict_s
        self.length_scale_s = length_scale_s
        self.signal_var = signal_var
        self.noise_std = noise_std
        self.noise_floor = noise_floor
        self.noise_lag_s = noise_lag_s
        self.min_samples = min_samples
        self.resolution_s = resolution_s
        self.confidence = confidence
        self.outside_fraction = outside_fraction
        self.min_segment_s = min_segment_s
        self.kappa = kappa
        self.accel_smooth_s = accel_smooth_s
        self.norm_floor = norm_floor
        self.split_settling = split_settling
        self.min_transient_s = min_transient_s

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first parameter out of range."""
        for name in ("window_s", "predict_s", "length_scale_s", "signal_var",
                     "min_segment_s", "accel_smooth_s", "norm_floor", "min_transient_s",
                     "noise_lag_s", "resolution_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)})")
        if self.noise_std is not None and not self.noise_std > 0:
            raise ValueError(f"noise_std must be > 0 or None (estimated) (got {self.noise_std})")
        if not self.noise_floor >= 0:
            raise ValueError(f"noise_floor must be >= 0 m/s (got {self.noise_floor})")
        if int(self.min_samples) != self.min_samples or not self.min_samples >= 1:
            raise ValueError(f"min_samples must be an integer >= 1 (got {self.min_samples})")
        if not 0 < self.confidence < 1:
            raise ValueError(f"confidence must be in (0, 1) (got {self.confidence})")
        if not 0 <= self.outside_fraction < 1:
            raise ValueError(f"outside_fraction must be in [0, 1) (got {self.outside_fraction})")
        if not self.kappa >= 0:
            raise ValueError(f"kappa must be >= 0 (got {self.kappa})")

    def stretch(self, dt: float) -> float:
        """The factor the time constants are stretched by at sample interval ``dt``: 1, or
        ``min_samples dt / predict_s`` when fewer samples would fill the prediction window."""
        return max(1.0, int(self.min_samples) * dt / self.predict_s)

    def window_samples(self, dt: float) -> tuple[int, int]:
        """Training and prediction window lengths in samples for sample interval ``dt``
        (after the stretch of a coarse log)."""
        f = self.stretch(dt)
        return (max(int(round(f * self.window_s / dt)), 2),
                max(int(round(f * self.predict_s / dt)), 1))

    def estimate_noise(self, speed: np.ndarray, dt: float) -> tuple[float, float]:
        """(white-noise estimate, kernel noise), both in m/s, of the speed series sampled
        at ``dt``: ``white_noise_std`` at the lag ``noise_lag_s`` and its root sum of
        squares with ``noise_floor``."""
        lag = max(int(round(self.noise_lag_s / dt)), 1)
        white = white_noise_std(speed, lag)
        return white, float(np.hypot(white, self.noise_floor))

    def fit(self, t: np.ndarray, speed: np.ndarray) -> SpeedChangePoints:
        """Detect change points in ``speed`` (m/s) sampled uniformly at times ``t`` (s)."""
        self.validate()
        t = np.asarray(t, float)
        v = np.asarray(speed, float)
        n = len(v)
        dt = float(np.median(np.diff(t))) if n > 1 else 1.0
        # the search runs on block means of at most resolution_s (1 Hz by default)
        k = max(int(self.resolution_s / dt + 1e-9), 1)
        nb = n // k
        vb = v[:nb * k].reshape(nb, k).mean(axis=1) if k > 1 else v
        dtb = dt * k
        w, p = self.window_samples(dtb)
        if nb < w + p:
            raise ValueError(f"{n} samples are fewer than one window ({w * k} + {p * k})")
        scale = max(float(np.std(v)), self.norm_floor)
        self.scale_ = scale
        self.block_ = k
        self.stretch_ = self.stretch(dtb)
        self.noise_white_, noise = self.estimate_noise(vb, dtb)
        self.noise_std_ = noise / scale
        if self.noise_std is not None:
            self.noise_std_ = float(self.noise_std)
            noise = self.noise_std_ * scale
        self.noise_mps_ = noise
        if not self.noise_std_ > 0:
            raise ValueError("the speed noise is zero: the log is exactly smooth and "
                             "noise_floor is 0; give noise_floor > 0 or noise_std")
        z = (vb - v.mean()) / scale
        frac = outside_fraction(z, dtb, window=w, horizon=p, signal_var=self.signal_var,
                                length_scale=self.stretch_ * self.length_scale_s,
                                noise_var=self.noise_std_ ** 2, confidence=self.confidence)
        frac_b = np.full(nb, np.nan)
        frac_b[w:w + len(frac)] = frac
        self.outside_fraction_ = np.full(n, np.nan)
        self.outside_fraction_[:nb * k] = np.repeat(frac_b, k)
        flagged = np.flatnonzero(frac > self.outside_fraction) + w
        self.flagged_ = flagged * k
        gap_b = max(int(round(self.min_segment_s / dtb)), 1)
        if len(flagged) and flagged[0] == w:
            # A run of flags from the very first window is a change that began at or before
            # the start of the window (a trial starting from rest): the start is its boundary.
            # The run ends at the first gap of a prediction window (flags closer than that
            # see overlapping predictions: one event).
            run_end = np.flatnonzero(np.r_[np.diff(flagged) >= min(p, gap_b), True])[0]
            flagged = flagged[run_end + 1:]
        cps = drop_echoes(thin_change_points(flagged, gap_b), w)
        cps = self._onsets(z, cps, w, p, dtb) * k
        min_gap = max(int(round(self.min_segment_s / dt)), 1)
        cps = cps[(cps >= min_gap) & (cps <= n - min_gap)]
        self.change_points_ = cps
        self.dt_ = dt

        from uuvgen.segment.smoothing import smooth

        self.accel_ = smooth(v, dt, self.accel_smooth_s, deriv=1)
        self.sigma_a_ = float(np.std(self.accel_))
        self.threshold_ = self.kappa * self.sigma_a_
        self._classify(v, min_gap)
        return self

    def _onsets(self, z: np.ndarray, points: np.ndarray, w: int, p: int,
                dt: float) -> np.ndarray:
        """Each change point moved to the onset of its change.

        More than half of a prediction window must be outside the interval, so a window
        that starts up to half its length before a quick step is flagged already, and a
        slow response is flagged only once it has grown. The onset is found on the
        residual ``r`` of the GP trained on the window ending one prediction window before
        the flagged one, over two prediction windows from there (it holds the old level,
        then the change): the start of the clamped ramp from 0 to the residual's final
        level (the mean of its last half window) that fits ``r`` best in least squares
        (``uuvgen.segment.optics._ramp_onset``; every sample counts, so noise moves it
        little). A quick step is a ramp of one sample; a slow response a longer one."""
        from uuvgen.segment.optics import _ramp_onset

        if len(points) == 0:
            return points
        h = 2 * p
        a, _ = predictive_operator(np.arange(w) * dt, (w + np.arange(h)) * dt,
                                   signal_var=self.signal_var,
                                   length_scale=self.stretch_ * self.length_scale_s,
                                   noise_var=self.noise_std_ ** 2, constant_mean=True)
        out = points.copy()
        for i, c in enumerate(points.tolist()):
            c0 = max(c - p, w)
            if c0 + h > len(z):
                continue
            r = z[c0:c0 + h] - a @ z[c0 - w:c0]
            level = float(np.mean(r[-max(p // 2, 1):]))
            # one sample before the ramp: a response leaves its level before the best
            # clamped ramp does (a second-order one starts with zero slope), and a
            # boundary early by a sample costs a segment less than one late by a sample
            onset = c0 + int(round(_ramp_onset(r, 0.0, level, h))) - 1
            out[i] = min(max(onset, c0), c + p - 1)
        return out

    def _classify(self, v: np.ndarray, min_gap: int) -> None:
        n = len(v)
        bounds = np.r_[0, self.change_points_, n]
        thr = self.threshold_
        ends: list[int] = []
        labels: list[str] = []
        settings: list[float] = []
        tail = max(min(min_gap // 2, 10), 1)
        min_head = max(int(round(self.min_transient_s / self.dt_)), 3)
        for s, e in zip(bounds[:-1], bounds[1:], strict=True):
            pieces = [(s, e)]
            if self.split_settling and thr > 0:
                abs_a = np.abs(self.accel_[s:e])
                cut = _settling_index(abs_a > thr, abs_a)
                if cut is not None and min_head <= cut <= (e - s) - min_gap:
                    head = self._label(s, s + cut)
                    if head != "constant":
                        pieces = [(s, s + cut), (s + cut, e)]
            seg_labels = [self._label(ps, pe) for ps, pe in pieces]
            if len(pieces) == 2:
                seg_labels[1] = "constant"  # |a| <= sigma_th throughout, by construction
            # The setting: the speed this change-point segment settles to. Without a
            # transient, its mean; with one, the speed at its end (the last few seconds).
            if len(pieces) == 1 and seg_labels[0] == "constant":
                setting = float(np.mean(v[s:e]))
            else:
                setting = float(np.mean(v[max(e - tail, s):e]))
            for (_, pe), lab in zip(pieces, seg_labels, strict=True):
                ends.append(int(pe))
                labels.append(lab)
                settings.append(setting)
        self.breakpoints_ = np.asarray(ends, dtype=np.int64)
        self.labels_ = labels
        self.settings_ = np.asarray(settings)

    def _label(self, s: int, e: int) -> str:
        """Eq. 36: the segment's mean acceleration against sigma_th."""
        mean_a = float(np.mean(self.accel_[s:e]))
        if mean_a > self.threshold_:
            return "accelerating"
        if mean_a < -self.threshold_:
            return "decelerating"
        return "constant"


def _settling_index(active: np.ndarray, abs_a: np.ndarray) -> int | None:
    """End of the first transient: the first sample after the peak of the first run of
    ``active`` samples where ``active`` is False again; None if nothing is active or the
    transient lasts to the end."""
    idx = np.flatnonzero(active)
    if len(idx) == 0:
        return None
    first = int(idx[0])
    quiet = np.flatnonzero(~active[first:])
    run_end = first + (int(quiet[0]) if len(quiet) else len(active) - first)
    peak = first + int(np.argmax(abs_a[first:run_end]))
    after = np.flatnonzero(~active[peak:])
    return peak + int(after[0]) if len(after) else None
