"""Savitzky-Golay smoothing and differentiation of a uniformly sampled series.

Savitzky and Golay (Anal. Chem. 36, 1964): on each window of ``window`` samples a
polynomial of degree ``polyorder`` is fitted by least squares and its value (or ``deriv``-th
derivative) taken at the window's centre. For uniform samples that fit is one fixed
convolution, whose weights c solve A c = e_deriv deriv! / delta^deriv with A the Vandermonde
matrix of the window's offsets (the minimum-norm solution of the under-determined system:
Numerical Recipes Sec. 14.9). The first and last ``window // 2`` samples, which have no
centred window, take the polynomial fitted to the first and last whole window ("interp"
edges).

This is ``scipy.signal.savgol_filter(y, window, polyorder, deriv, delta, mode="interp")``
for one-dimensional input, bit for bit (tested). It exists because importing
``scipy.signal`` costs ``segment`` and ``identify`` 0.7 s each (it loads ``scipy.stats``),
more than the segmentation it serves.
"""

from __future__ import annotations

import math

import numpy as np


def savgol_coefficients(window: int, polyorder: int, deriv: int = 0,
                        delta: float = 1.0) -> np.ndarray:
    """Convolution weights (``window``,) of the centred fit; ``delta`` the sample interval."""
    if window < 1 or window % 2 == 0:
        raise ValueError(f"window must be a positive odd number of samples (got {window})")
    if not 0 <= polyorder < window:
        raise ValueError(f"polyorder must be in [0, window) (got {polyorder})")
    if deriv < 0:
        raise ValueError(f"deriv must be >= 0 (got {deriv})")
    if deriv > polyorder:
        return np.zeros(window)
    half = window // 2
    offsets = np.arange(-half, window - half, dtype=float)[::-1]   # reversed: a convolution
    vander = offsets ** np.arange(polyorder + 1, dtype=float)[:, None]
    rhs = np.zeros(polyorder + 1)
    rhs[deriv] = math.factorial(deriv) / delta ** deriv
    return np.linalg.lstsq(vander, rhs, rcond=None)[0]


def savgol(y: np.ndarray, window: int, polyorder: int, deriv: int = 0,
           delta: float = 1.0) -> np.ndarray:
    """The Savitzky-Golay smoothing (``deriv`` = 0) or ``deriv``-th derivative of ``y``
    (samples ``delta`` apart, units of y per unit of delta^deriv), edges as the module doc."""
    y = np.asarray(y, float)
    n = len(y)
    if window > n:
        raise ValueError(f"window ({window}) must not exceed the samples ({n})")
    from scipy.ndimage import convolve1d  # scipy's own summation order: the same bits

    out = convolve1d(y, savgol_coefficients(window, polyorder, deriv, delta), mode="constant")
    half = window // 2
    t = np.arange(window, dtype=float)
    for lo, a, b in ((0, 0, half), (n - window, n - half, n)):
        poly = np.polyfit(t, y[lo:lo + window], polyorder)
        if deriv:
            poly = np.polyder(poly, deriv) if deriv <= polyorder else np.zeros(1)
        out[a:b] = np.polyval(poly, np.arange(a - lo, b - lo, dtype=float)) / delta ** deriv
    return out


def odd_samples(seconds: float, dt: float, minimum: int) -> int:
    """The odd number of samples ``dt`` apart nearest ``seconds``, at least ``minimum``."""
    n = max(int(round(seconds / dt)), minimum)
    return n if n % 2 else n + 1


def smooth(y: np.ndarray, dt: float, smooth_s: float, deriv: int = 0) -> np.ndarray:
    """Quadratic Savitzky-Golay smoothing (``deriv`` 0) or derivative of ``y`` (samples
    ``dt`` s apart) over about ``smooth_s`` seconds (at least 5 samples); a series shorter
    than the window is returned as it is (its ``np.gradient`` for a derivative)."""
    y = np.asarray(y, float)
    n = odd_samples(smooth_s, dt, 5)
    if len(y) < n:
        if deriv == 0:
            return y.copy()
        return np.gradient(y, dt) if len(y) > 1 else np.zeros_like(y)
    return savgol(y, n, 2, deriv=deriv, delta=dt)
