"""Speed change points by Gaussian process regression (Lin et al. 2026, Sec. 3.1.1).

The paper's procedure, and what this module does for each step:

1. *Normalise the speed, configure a fixed sliding window and a prediction window.*
   ``z = (v - mean v) / max(std v, norm_floor)`` over the analysed window. The floor keeps
   a trial at one steady speed from having its noise blown up to unit variance.
2. *GPR on the sliding window, squared-exponential kernel with fixed hyperparameters*
   (Eq. 35): ``k(x_i, x_j) = sf2 exp(-(x_i - x_j)^2 / (2 l^2)) + sn2 delta_ij`` with the
   input ``x`` the time in seconds, so one set of defaults serves 1 Hz and 10 Hz logs.
3. *A point is a change point when more than 50 % of the prediction window falls outside
   the 92 % confidence interval.* The interval is for an observation (latent variance
   plus noise ``sn2``, as scikit-learn's ``predict(return_std=True)`` gives with a
   ``WhiteKernel``). The point is the first sample of the prediction window.
4. *Remove the latter of two adjacent change points that are too close.* Applied to the
   ordered list of flagged points as the paper words it (adjacent in that list), so a run
   of consecutive flags collapses onto its earliest point, and kept points are at least
   ``min_segment_s`` apart.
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
                        length_scale: float, noise_var: float, alpha: float = 0.0):
    """The shared GP posterior operator: ``(A, var)`` with mean = ``A @ y`` for any window.

    ``A = K*(x_pred, x_train) (K(x_train, x_train) + (noise_var + alpha) I)^-1`` from one
    Cholesky factorisation; ``var`` is the predictive variance of an observation at
    ``x_pred`` (signal + noise - explained), the same for every window. ``alpha`` is extra
    diagonal jitter on the training matrix only (scikit-learn's ``alpha``).
    """
    x_train = np.asarray(x_train, float)
    x_pred = np.asarray(x_pred, float)
    k = se_kernel(x_train, x_train, signal_var, length_scale)
    k[np.diag_indices_from(k)] += noise_var + alpha
    k_star = se_kernel(x_pred, x_train, signal_var, length_scale)
    factor = cho_factor(k, lower=True, check_finite=False)
    a = cho_solve(factor, k_star.T, check_finite=False).T  # (P, W) = K* K^-1
    var = signal_var + noise_var - np.einsum("ij,ij->i", a, k_star)
    return a, np.maximum(var, 0.0)


def predictive_stats(x_train: np.ndarray, x_pred: np.ndarray, y_windows: np.ndarray, *,
                     signal_var: float, length_scale: float, noise_var: float,
                     alpha: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Predictive mean (n, P) and standard deviation (P,) for many windows at once.

    ``y_windows`` (n, W) holds the training targets of ``n`` windows that share the inputs
    ``x_train``; all are predicted at ``x_pred``. Equal (to rounding) to fitting
    ``GaussianProcessRegressor(ConstantKernel(sf2, "fixed") * RBF(l, "fixed")
    + WhiteKernel(sn2, "fixed"), optimizer=None, normalize_y=False, alpha=alpha)`` to each
    window and calling ``predict(x_pred, return_std=True)``.
    """
    a, var = predictive_operator(x_train, x_pred, signal_var=signal_var,
                                 length_scale=length_scale, noise_var=noise_var, alpha=alpha)
    y = np.atleast_2d(np.asarray(y_windows, float))
    return y @ a.T, np.sqrt(var)


def outside_fraction(z: np.ndarray, dt: float, *, window: int, horizon: int, signal_var: float,
                     length_scale: float, noise_var: float, confidence: float) -> np.ndarray:
    """For each window start ``i``: the fraction of ``z[i+window : i+window+horizon]`` that
    falls outside the central ``confidence`` interval of the GP fitted to
    ``z[i : i+window]``. Length ``len(z) - window - horizon + 1``."""
    z = np.ascontiguousarray(z, float)
    n_win = len(z) - window - horizon + 1
    if n_win <= 0:
        return np.zeros(0)
    x_train = np.arange(window) * dt
    x_pred = (window + np.arange(horizon)) * dt
    a, var = predictive_operator(x_train, x_pred, signal_var=signal_var,
                                 length_scale=length_scale, noise_var=noise_var)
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


def thin_change_points(points: np.ndarray, min_gap: int) -> np.ndarray:
    """Remove the latter of two adjacent points closer than ``min_gap`` samples.

    "Adjacent" in the ordered list of flagged points (the paper's wording), so a run of
    flags spaced closer than ``min_gap`` keeps only its first point."""
    points = np.unique(np.asarray(points, dtype=np.int64))
    if len(points) == 0:
        return points
    keep = np.r_[True, np.diff(points) >= min_gap]
    return points[keep]


def _odd_samples(seconds: float, dt: float, minimum: int) -> int:
    n = max(int(round(seconds / dt)), minimum)
    return n if n % 2 else n + 1


def smooth_derivative(y: np.ndarray, dt: float, smooth_s: float) -> np.ndarray:
    """Savitzky-Golay (quadratic) first derivative over about ``smooth_s`` seconds."""
    from scipy.signal import savgol_filter

    n = _odd_samples(smooth_s, dt, 5)
    if len(y) < n:
        return np.gradient(y, dt) if len(y) > 1 else np.zeros_like(y)
    return savgol_filter(y, n, 2, deriv=1, delta=dt, mode="interp")


class SpeedChangePoints(ParamsMixin):
    """GPR change points of a speed series and their constant/accelerating/decelerating segments.

    Parameters (keyword-only; defaults are the paper's where it gives one)
    ----------
    window_s : sliding (training) window, s. Paper: not given; 30 s.
    predict_s : prediction window, s. Paper: not given; 10 s.
    length_scale_s : kernel length scale l, s (Eq. 35). Paper: not given; 80 s.
    signal_var : kernel signal variance sf2 of the normalised speed (Eq. 35); 1.
    noise_std : kernel noise sn (sn2 = noise_std^2), normalised units (Eq. 35); 0.15.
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

    def __init__(self, *, window_s: float = 30.0, predict_s: float = 10.0,
                 length_scale_s: float = 80.0, signal_var: float = 1.0, noise_std: float = 0.15,
                 confidence: float = 0.92, outside_fraction: float = 0.5,
                 min_segment_s: float = 20.0, kappa: float = 0.5, accel_smooth_s: float = 10.0,
                 norm_floor: float = 0.1, split_settling: bool = True,
                 min_transient_s: float = 5.0):
        self.window_s = window_s
        self.predict_s = predict_s
        self.length_scale_s = length_scale_s
        self.signal_var = signal_var
        self.noise_std = noise_std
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
        for name in ("window_s", "predict_s", "length_scale_s", "signal_var", "noise_std",
                     "min_segment_s", "accel_smooth_s", "norm_floor", "min_transient_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0 (got {getattr(self, name)})")
        if not 0 < self.confidence < 1:
            raise ValueError(f"confidence must be in (0, 1) (got {self.confidence})")
        if not 0 <= self.outside_fraction < 1:
            raise ValueError(f"outside_fraction must be in [0, 1) (got {self.outside_fraction})")
        if not self.kappa >= 0:
            raise ValueError(f"kappa must be >= 0 (got {self.kappa})")

    def window_samples(self, dt: float) -> tuple[int, int]:
        """Training and prediction window lengths in samples for sample interval ``dt``."""
        return max(int(round(self.window_s / dt)), 2), max(int(round(self.predict_s / dt)), 1)

    def fit(self, t: np.ndarray, speed: np.ndarray) -> SpeedChangePoints:
        """Detect change points in ``speed`` (m/s) sampled uniformly at times ``t`` (s)."""
        self.validate()
        t = np.asarray(t, float)
        v = np.asarray(speed, float)
        n = len(v)
        dt = float(np.median(np.diff(t))) if n > 1 else 1.0
        w, p = self.window_samples(dt)
        if n < w + p:
            raise ValueError(f"{n} samples are fewer than one window ({w} + {p})")
        scale = max(float(np.std(v)), self.norm_floor)
        z = (v - v.mean()) / scale
        frac = outside_fraction(z, dt, window=w, horizon=p, signal_var=self.signal_var,
                                length_scale=self.length_scale_s,
                                noise_var=self.noise_std ** 2, confidence=self.confidence)
        self.outside_fraction_ = np.full(n, np.nan)
        self.outside_fraction_[w:w + len(frac)] = frac
        self.flagged_ = np.flatnonzero(frac > self.outside_fraction) + w
        min_gap = max(int(round(self.min_segment_s / dt)), 1)
        flagged = self.flagged_
        if len(flagged) and flagged[0] == w:
            # A run of flags from the very first window is a change that began at or before
            # the start of the window (a trial starting from rest): the start is its boundary.
            run_end = np.flatnonzero(np.r_[np.diff(flagged) >= min_gap, True])[0]
            flagged = flagged[run_end + 1:]
        cps = thin_change_points(flagged, min_gap)
        cps = cps[(cps >= min_gap) & (cps <= n - min_gap)]
        self.change_points_ = cps
        self.dt_ = dt

        self.accel_ = smooth_derivative(v, dt, self.accel_smooth_s)
        self.sigma_a_ = float(np.std(self.accel_))
        self.threshold_ = self.kappa * self.sigma_a_
        self._classify(v, min_gap)
        return self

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
