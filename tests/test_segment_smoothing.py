"""Savitzky-Golay smoothing (uuvgen.segment.smoothing) against scipy.signal.savgol_filter,
the independent implementation: the same bits, for smoothing and derivatives, every window
and sample interval, and the closed form (a quadratic is its own smoothing; its derivative
is exact)."""

import numpy as np
import pytest
from scipy.signal import savgol_filter

from uuvgen.segment.smoothing import savgol


def test_bit_for_bit_scipy_savgol_filter_interp():
    rng = np.random.default_rng(0)
    for _ in range(120):
        n = int(rng.integers(5, 2000))
        w = min(int(rng.integers(1, 151)) | 1, n if n % 2 else n - 1)
        po = int(rng.integers(0, min(4, w)))
        d = int(rng.integers(0, 3))
        dt = float(rng.uniform(0.05, 2.0))
        y = np.cumsum(rng.normal(0, 1, n))
        ref = savgol_filter(y, w, po, deriv=d, delta=dt, mode="interp")
        assert np.array_equal(savgol(y, w, po, d, dt), ref), (n, w, po, d, dt)


def test_a_quadratic_is_reproduced_and_differentiated_exactly():
    dt = 0.1
    t = np.arange(400) * dt
    y = 3.0 - 0.5 * t + 0.02 * t**2
    np.testing.assert_allclose(savgol(y, 51, 2, 0, dt), y, rtol=0, atol=1e-10)
    np.testing.assert_allclose(savgol(y, 51, 2, 1, dt), -0.5 + 0.04 * t, rtol=0, atol=1e-10)
    np.testing.assert_allclose(savgol(y, 51, 2, 2, dt), np.full_like(t, 0.04), rtol=0, atol=1e-9)


def test_bad_windows_are_refused():
    with pytest.raises(ValueError, match="odd"):
        savgol(np.zeros(10), 4, 2)
    with pytest.raises(ValueError, match="exceed"):
        savgol(np.zeros(5), 7, 2)
    with pytest.raises(ValueError, match="polyorder"):
        savgol(np.zeros(10), 3, 3)
