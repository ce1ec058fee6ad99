"""How well the filter knows its own error: NEES against the truth, NIS per sensor, both
against their chi-square bounds (Bar-Shalom, Li & Kirubarajan 2001, Sec. 5.4), and the
drift as a share of the distance travelled.

- NEES_k = e_k^T P_k^-1 e_k over the 9 navigation states (attitude, velocity, position;
  ``errorstate.NAV``), e_k the estimate minus the truth at epoch k. For a consistent filter
  NEES_k ~ chi2(9); its time average over N epochs lies, with 95 % probability, inside
  chi2.ppf([0.025, 0.975], 9 N) / N if the epochs were independent. They are not
  (neighbouring epochs share most of their error), so the averaged bound is reported with
  the share of epochs whose NEES lies inside the single-epoch 95 % bounds (ideally 95 %).
- NIS per sensor: the same with the innovation and its covariance S, dimension m; its
  samples are nearly independent, so the averaged bound applies as it is.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.stats import chi2

from uuvgen.nav import earth
from uuvgen.nav.rotation import dcm_nb
from uuvgen.navigate.errorstate import ATT, POS, VEL, attitude_error

NAV_DIM = 9
CONFIDENCE = 0.95


def error_states(est, truth, index: np.ndarray) -> np.ndarray:
    """(len(index), 9) errors (estimate minus truth) at IMU sample indices ``index``:
    phi (rad), dv (m/s), dr north/east/down (m)."""
    out = np.empty((len(index), NAV_DIM))
    r_m, r_n = earth.radii(truth.lat[index])
    h = -truth.depth[index]
    out[:, POS.start] = (est.lat[index] - truth.lat[index]) * (r_m + h)
    out[:, POS.start + 1] = (est.lon[index] - truth.lon[index]) * (r_n + h) * np.cos(truth.lat[index])
    out[:, POS.start + 2] = est.depth[index] - truth.depth[index]
    out[:, VEL] = est.vel_n[index] - truth.vel_n[index]
    out[:, ATT] = attitude_error(dcm_nb(est.att[index]), dcm_nb(truth.att[index]))
    return out


def nees(errors: np.ndarray, cov: np.ndarray) -> np.ndarray:
    return np.einsum("ki,ki->k", errors, np.linalg.solve(cov, errors[..., None])[..., 0])


def bounds(dim: int, samples: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Two-sided bounds of the average of ``samples`` chi2(dim) values."""
    lo, hi = chi2.ppf([(1 - confidence) / 2, (1 + confidence) / 2], dim * samples)
    return float(lo / samples), float(hi / samples)


def summary(values: np.ndarray, dim: int) -> dict:
    """Mean, its bounds, whether it lies inside, and the share of single values inside the
    single-sample bounds."""
    values = np.asarray(values, float)
    if not len(values):
        return {"samples": 0}
    lo, hi = bounds(dim, len(values))
    one_lo, one_hi = bounds(dim, 1)
    mean = float(values.mean())
    return {"dim": dim, "samples": int(len(values)), "mean": mean, "bounds": [lo, hi],
            "inside": bool(lo <= mean <= hi),
            "share_inside_single_bounds": float(np.mean((values >= one_lo) & (values <= one_hi)))}


def distance_travelled(truth) -> float:
    r_m, r_n = earth.radii(truth.lat)
    dn = np.diff(truth.lat) * r_m[1:]
    de = np.diff(truth.lon) * r_n[1:] * np.cos(truth.lat[1:])
    return float(np.sum(np.hypot(dn, de)))


def drift(errors_all: np.ndarray, truth) -> dict:
    """Horizontal error statistics and the final/max error as % of distance travelled."""
    horiz = np.hypot(errors_all[:, POS.start], errors_all[:, POS.start + 1])
    dist = distance_travelled(truth)
    pct = (lambda x: 100.0 * x / dist) if dist > 0 else (lambda x: math.nan)
    return {"distance_m": dist, "horizontal_max_m": float(horiz.max()),
            "horizontal_final_m": float(horiz[-1]),
            "horizontal_rms_m": float(np.sqrt(np.mean(horiz ** 2))),
            "horizontal_max_pct_distance": pct(float(horiz.max())),
            "horizontal_final_pct_distance": pct(float(horiz[-1])),
            "depth_max_m": float(np.abs(errors_all[:, POS.start + 2]).max())}
