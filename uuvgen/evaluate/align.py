"""Bring candidates onto the reference's samples: the window, interpolation, derived rates.

- The window is the overlap of the reference's and every candidate's time spans,
  narrowed by the requested ``(t0, t1)`` (either may be None). There is no extrapolation:
  a requested window that does not meet the overlap is an error.
- The reference is used at its own samples inside the window; each candidate is linearly
  interpolated onto those times. Angles (roll, pitch, heading, longitude) are interpolated
  along the shorter arc between neighbouring samples (unwrapped locally), so 359 deg ->
  1 deg passes through 0, not 180; heading is wrapped back to [0, 2 pi).
- Body rates missing from a trajectory are derived from its attitude: Euler-angle rates by
  central differences (``numpy.gradient``) of the unwrapped angles, then the exact ZYX
  relation (Eq. 13) ``p = phi' - psi' sin(theta)``, ``q = theta' cos(phi) + psi' sin(phi)
  cos(theta)``, ``r = -theta' sin(phi) + psi' cos(phi) cos(theta)``.

Aligned samples are :class:`uuvgen.data.Nav` s (no ``vel_b``); time axes are checked by
``uuvgen.data.check_times`` and windows cut by ``uuvgen.data.time_window``.
"""

from __future__ import annotations

import numpy as np

from uuvgen.data import Nav, check_window, time_window
from uuvgen.errors import UsageError


def window(ref_t: np.ndarray, cand_ts: list[np.ndarray], names: list[str],
           t0: float | None = None, t1: float | None = None) -> tuple[float, float]:
    """The evaluation window: the overlap of all spans, narrowed by ``t0``/``t1``."""
    check_window(t0, t1)
    lo = max([float(ref_t[0])] + [float(t[0]) for t in cand_ts])
    hi = min([float(ref_t[-1])] + [float(t[-1]) for t in cand_ts])
    if lo >= hi:
        spans = ", ".join(f"{n} [{t[0]:g}, {t[-1]:g}] s" for n, t in zip(names, cand_ts,
                                                                         strict=True))
        raise UsageError(f"no time overlap: reference [{ref_t[0]:g}, {ref_t[-1]:g}] s, {spans}")
    w0 = lo if t0 is None else max(lo, float(t0))
    w1 = hi if t1 is None else min(hi, float(t1))
    if w0 >= w1:
        asked = f"[{'start' if t0 is None else f'{t0:g}'}, {'end' if t1 is None else f'{t1:g}'}] s"
        raise UsageError(f"window {asked} lies outside the overlap [{lo:g}, {hi:g}] s "
                         "of the reference and candidates")
    return w0, w1


def rates_from_attitude(t: np.ndarray, att: np.ndarray) -> np.ndarray:
    """omega_nb^b (N, 3) from Euler angles (N, 3) sampled at ``t`` (module doc)."""
    from uuvgen.nav.kinematics import body_rates

    ang = np.unwrap(att, axis=0)
    d = np.gradient(ang, t, axis=0)
    p, q, r = body_rates(att[:, 0], att[:, 1], d[:, 0], d[:, 1], d[:, 2])
    return np.column_stack([p, q, r])


def _interp_angle(t: np.ndarray, tp: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Linear interpolation of an angle along the shorter arc between neighbours; exact
    (bit for bit) where ``t`` falls on a sample of ``tp``."""
    n = len(tp)
    i0 = np.clip(np.searchsorted(tp, t, side="right") - 1, 0, n - 1)
    i1 = np.minimum(i0 + 1, n - 1)
    span = tp[i1] - tp[i0]
    frac = np.divide(t - tp[i0], span, out=np.zeros(len(t)), where=span > 0)
    step = np.mod(a[i1] - a[i0] + np.pi, 2 * np.pi) - np.pi
    return np.where(frac == 0.0, a[i0], a[i0] + frac * step)


def take(nav: Nav, w: tuple[float, float], rate_b: np.ndarray | None,
         what: str = "reference") -> Nav:
    """The reference's own samples inside the window ``w`` (bounds included exactly),
    with ``rate_b`` (the logged or derived body rates, or None)."""
    i0, i1 = time_window(nav.t, w[0], w[1], what=what, min_samples=1, clip=True, rtol=0.0)
    return Nav(t=nav.t[i0:i1], lat=nav.lat[i0:i1], lon=nav.lon[i0:i1],
               depth=nav.depth[i0:i1], att=nav.att[i0:i1], vel_n=nav.vel_n[i0:i1],
               rate_b=None if rate_b is None else rate_b[i0:i1])


def resample(nav: Nav, t: np.ndarray, rate_b: np.ndarray | None) -> Nav:
    """``nav`` linearly interpolated onto ``t`` (inside its span), angles unwrapped first."""
    tp = nav.t
    att = np.column_stack([_interp_angle(t, tp, nav.att[:, j]) for j in range(3)])
    att[:, 2] = np.mod(att[:, 2], 2 * np.pi)
    vel = np.column_stack([np.interp(t, tp, nav.vel_n[:, j]) for j in range(3)])
    rates = None
    if rate_b is not None:
        rates = np.column_stack([np.interp(t, tp, rate_b[:, j]) for j in range(3)])
    return Nav(t=t, lat=np.interp(t, tp, nav.lat), lon=_interp_angle(t, tp, nav.lon),
               depth=np.interp(t, tp, nav.depth), att=att, vel_n=vel, rate_b=rates)
