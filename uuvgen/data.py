"""The in-memory data model: SI arrays with their units, shared by every stage.

Only ``uuvgen.io`` reads and writes these types to files. Column layouts of the N x 3
arrays are the constants below, imported by readers and writers alike.

The types own what every stage needs of them, once (evo's trajectory habit):

* time axis: :func:`check_times` (finite, strictly increasing, at least two samples);
* windowing: :func:`time_window` turns a window ``(t0, t1)`` in seconds into sample
  indices, :meth:`Nav.window_indices`, :meth:`Nav.slice` and :meth:`Trajectory.window`
  cut the arrays;
* signals: :func:`euler_rates` (Euler-angle rates from body rates, the inverse of Eq. 13),
  :meth:`Nav.speed` (body surge ``u`` when logged, else ``|vel_n|``),
  :func:`bridge_gaps` (NaN gaps bridged by linear interpolation) and :func:`usable`
  (at least ``USABLE_FRACTION`` finite);
* run metadata: typed properties of :class:`Trajectory` (``dt``, ``gravity_model``, ...)
  over the root attributes stored in ``attrs``.

Their errors speak of the data and the parameters (``t0``, ``t1``, ``source``), never of
command-line options: the CLI names its own flags.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.errors import InputError, ParameterError, UsageError

ATT_COLUMNS = ("roll", "pitch", "heading")
NED_COLUMNS = ("north", "east", "down")
BODY_COLUMNS = ("x", "y", "z")
VEL_B_COLUMNS = ("u", "v", "w")
RATE_B_COLUMNS = ("p", "q", "r")

# dataset name -> (units, columns or None, frame or None)
NAV_DATASETS: dict[str, tuple[str, tuple[str, ...] | None, str | None]] = {
    "t": ("s", None, None),
    "lat": ("rad", None, None),
    "lon": ("rad", None, None),
    "depth": ("m", None, None),
    "att": ("rad", ATT_COLUMNS, "n->b ZYX Euler"),
    "vel_n": ("m/s", NED_COLUMNS, "n"),
    "vel_b": ("m/s", VEL_B_COLUMNS, "b"),
    "rate_b": ("rad/s", RATE_B_COLUMNS, "b (omega_nb^b)"),
    "current_n": ("m/s", NED_COLUMNS, "n (ocean current over ground)"),
}
IMU_DATASETS: dict[str, tuple[str, tuple[str, ...] | None, str | None]] = {
    "t": ("s", None, None),
    "gyro": ("rad/s", BODY_COLUMNS, "b (omega_ib^b)"),
    "accel": ("m/s^2", BODY_COLUMNS, "b (specific force)"),
    "gyro_true": ("rad/s", BODY_COLUMNS, "b (omega_ib^b)"),
    "accel_true": ("m/s^2", BODY_COLUMNS, "b (specific force)"),
    "dtheta": ("rad", BODY_COLUMNS, "b"),
    "dv": ("m/s", BODY_COLUMNS, "b"),
    "dtheta_true": ("rad", BODY_COLUMNS, "b"),
    "dv_true": ("m/s", BODY_COLUMNS, "b"),
}
COMMAND_DATASETS: dict[str, tuple[str, tuple[str, ...] | None, str | None]] = {
    "t": ("s", None, None),
    "speed": ("m/s", None, None),
    "rudder": ("rad", None, None),
    "stern": ("rad", None, None),
    "yaw_rate": ("rad/s", None, None),
    "pitch": ("rad", None, None),
}


#: A signal is usable when at least this share of its samples is finite; its NaN gaps are
#: then bridged by linear interpolation (:func:`bridge_gaps`).
USABLE_FRACTION = 0.5

#: Relative tolerance of a window bound: samples within ``WINDOW_RTOL * max(1, |t|)`` s of
#: ``t0``/``t1`` are inside (a bound typed from a printed time must catch its sample).
WINDOW_RTOL = 1e-9

#: Speed sources of :meth:`Nav.speed`.
SPEED_SOURCES = ("auto", "u", "vel_n")


# ---------------------------------------------------------------------------------------
# time axis and windows
def check_times(t: np.ndarray, what: str = "trajectory") -> np.ndarray:
    """``t`` as a float array, checked: 1-D, at least two samples, finite, strictly
    increasing. ``what`` names the data in the error (an :class:`InputError`)."""
    t = np.asarray(t, float)
    if t.ndim != 1 or len(t) < 2:
        raise InputError(f"{what}: needs at least 2 samples (got {t.size})")
    bad = np.flatnonzero(~np.isfinite(t))
    if len(bad):
        raise InputError(f"{what}: sample time /nav/t[{bad[0]}] is not finite")
    back = np.flatnonzero(np.diff(t) <= 0)
    if len(back):
        k = int(back[0]) + 1
        raise InputError(f"{what}: sample times /nav/t are not strictly increasing "
                         f"(t[{k}] = {t[k]:g} s after t[{k - 1}] = {t[k - 1]:g} s)")
    return t


def check_window(t0: float | None, t1: float | None,
                 names: tuple[str, str] = ("t0", "t1")) -> None:
    """A requested window ``(t0, t1)``, s (None = open end): finite, ``t0 < t1``; a
    :class:`ParameterError` naming the bound(s) by ``names`` (the caller's parameters)
    otherwise."""
    for name, v in zip(names, (t0, t1), strict=True):
        if v is not None and not math.isfinite(float(v)):
            raise ParameterError(name, f"{v} s is not a finite time")
    if t0 is not None and t1 is not None and not float(t0) < float(t1):
        raise ParameterError(names, f"window {float(t0):g}..{float(t1):g} s is empty "
                             "(its start must be before its end)")


def time_window(t: np.ndarray, t0: float | None = None, t1: float | None = None, *,
                what: str = "trajectory", min_samples: int = 2, clip: bool = False,
                rtol: float = WINDOW_RTOL, names: tuple[str, str] = ("t0", "t1")
                ) -> tuple[int, int]:
    """Sample indices ``(i0, i1)`` (first, one past the last) of ``t0 <= t <= t1`` on the
    increasing time axis ``t``; a bound of None is the data's own end.

    A bound within ``rtol * max(1, |t_end|)`` s of a sample includes it. With
    ``clip=False`` a bound beyond the data's span is a :class:`ParameterError` naming it by
    ``names`` (the caller's parameter names); with ``clip=True`` the window is cut to the
    span. Fewer than ``min_samples`` samples inside is an :class:`InputError` naming
    ``what``.
    """
    check_window(t0, t1, names)
    lo, hi = float(t[0]), float(t[-1])
    tol = rtol * max(1.0, abs(hi))
    a = lo if t0 is None else float(t0)
    b = hi if t1 is None else float(t1)
    if not clip:
        for name, v in zip(names, (a, b), strict=True):
            if v < lo - tol or v > hi + tol:
                raise ParameterError(name, f"{v:g} s lies outside the {what} "
                                     f"({lo:g}..{hi:g} s)")
    i0 = int(np.searchsorted(t, a - tol, side="left"))
    i1 = int(np.searchsorted(t, b + tol, side="right"))
    if i1 - i0 < min_samples:
        raise InputError(f"window {a:g}..{b:g} s holds {max(i1 - i0, 0)} sample(s) of the "
                         f"{what} ({lo:g}..{hi:g} s); needs at least {min_samples}")
    return i0, i1


# ---------------------------------------------------------------------------------------
# signals
def finite_fraction(x: np.ndarray | None) -> float:
    """The share of finite samples of ``x`` (0 for None or empty)."""
    if x is None or np.size(x) == 0:
        return 0.0
    return float(np.mean(np.isfinite(np.asarray(x, float))))


def usable(x: np.ndarray | None) -> bool:
    """Whether ``x`` is logged and at least ``USABLE_FRACTION`` finite."""
    return finite_fraction(x) >= USABLE_FRACTION


def bridge_gaps(t: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``x`` (at times ``t``) with its NaN/inf samples replaced by linear interpolation
    between the finite neighbours (held at the ends); all-NaN gives zeros. ``x`` itself
    when it is all finite."""
    x = np.asarray(x, float)
    ok = np.isfinite(x)
    if ok.all():
        return x
    if not ok.any():
        return np.zeros_like(x)
    return np.interp(t, np.asarray(t, float)[ok], x[ok])


def euler_rates(att: np.ndarray, rate_b: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """ZYX Euler-angle rates (phi_dot, theta_dot, psi_dot), rad/s, from the attitude
    ``att`` (N, 3: roll, pitch, heading) and the body rates ``rate_b`` = omega_nb^b
    (N, 3: p, q, r): the inverse of Eq. 13 (``uuvgen.nav.kinematics.body_rates``)::

        phi_dot   = p + tan(theta) (q sin(phi) + r cos(phi))
        theta_dot = q cos(phi) - r sin(phi)
        psi_dot   = (q sin(phi) + r cos(phi)) / cos(theta)
    """
    att = np.asarray(att, float)
    rate_b = np.asarray(rate_b, float)
    phi, theta = att[:, 0], att[:, 1]
    p, q, r = rate_b[:, 0], rate_b[:, 1], rate_b[:, 2]
    sp, cp = np.sin(phi), np.cos(phi)
    psi_dot = (q * sp + r * cp) / np.cos(theta)
    phi_dot = p + np.tan(theta) * (q * sp + r * cp)
    theta_dot = q * cp - r * sp
    return phi_dot, theta_dot, psi_dot


def _sliced(obj: Any, index: slice | np.ndarray) -> dict[str, Any]:
    """Every array field of a dataclass ``obj`` under ``index`` (copies; None stays)."""
    return {f.name: (None if getattr(obj, f.name) is None
                     else np.array(getattr(obj, f.name)[index]))
            for f in dataclasses.fields(obj)}


@dataclass
class Nav:
    """Truth (or a trial's logged) navigation state at times ``t`` (s).

    ``att`` is (roll, pitch, heading) in rad, heading in [0, 2 pi); ``vel_n`` is NED m/s;
    ``vel_b`` body (u, v, w) m/s and ``rate_b`` omega_nb^b (p, q, r) rad/s, either may be
    absent for an imported log. ``vel_n`` is over ground; ``vel_b`` through the water; the
    ocean current ``current_n`` (NED m/s, present when the mission gives one) is the
    difference, ``vel_n = C_b^n vel_b + current_n``.
    """

    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    depth: np.ndarray
    att: np.ndarray
    vel_n: np.ndarray
    vel_b: np.ndarray | None = None
    rate_b: np.ndarray | None = None
    current_n: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t)

    def check_times(self, what: str = "trajectory") -> np.ndarray:
        """The checked time axis (:func:`check_times`)."""
        return check_times(self.t, what)

    def window_indices(self, t0: float | None = None, t1: float | None = None, *,
                       what: str = "trajectory", min_samples: int = 2,
                       clip: bool = False) -> tuple[int, int]:
        """``(i0, i1)`` of the samples in ``t0 <= t <= t1`` (:func:`time_window`); the time
        axis is checked first."""
        return time_window(self.check_times(what), t0, t1, what=what,
                           min_samples=min_samples, clip=clip)

    def slice(self, i0: int, i1: int) -> Nav:
        """Samples ``[i0, i1)`` of every array (copies)."""
        return Nav(**_sliced(self, slice(i0, i1)))

    def euler_rates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(phi_dot, theta_dot, psi_dot) from the logged body rates (:func:`euler_rates`),
        or None when ``rate_b`` is absent."""
        if self.rate_b is None:
            return None
        return euler_rates(self.att, self.rate_b)

    def speed(self, source: str = "auto") -> tuple[np.ndarray, str]:
        """The speed (m/s, NaN where not logged) and the source used: ``"u"`` the body
        surge ``vel_b[:, 0]``, ``"vel_n"`` the norm of the NED velocity; ``"auto"`` takes u
        when it is usable (:func:`usable`), else |vel_n|."""
        if source not in SPEED_SOURCES:
            raise UsageError(f"speed source must be one of {', '.join(SPEED_SOURCES)} "
                             f"(got {source!r})")
        u = None if self.vel_b is None else np.asarray(self.vel_b, float)[:, 0]
        if source in ("auto", "u") and u is not None and usable(u):
            return u, "u"
        if source == "u":
            raise InputError("the trajectory has no usable body speed u (/nav/vel_b); "
                             "use the speed source 'vel_n'")
        if self.vel_n is not None:
            vnorm = np.linalg.norm(np.asarray(self.vel_n, float), axis=1)
            if usable(vnorm):
                return vnorm, "vel_n"
        raise InputError("the trajectory has no speed: /nav/vel_b and /nav/vel_n are "
                         "missing or mostly not finite")


@dataclass
class ImuData:
    """IMU output over intervals ``(t[k]-dt, t[k]]``: rates (rad/s, m/s^2) and increments."""

    t: np.ndarray
    gyro: np.ndarray
    accel: np.ndarray
    gyro_true: np.ndarray
    accel_true: np.ndarray
    dtheta: np.ndarray
    dv: np.ndarray
    dtheta_true: np.ndarray
    dv_true: np.ndarray

    def __len__(self) -> int:
        return len(self.t)

    def select(self, mask: np.ndarray) -> ImuData:
        """The samples under ``mask`` (copies)."""
        return ImuData(**_sliced(self, mask))


@dataclass
class Commands:
    """Command history: each value is held from ``t[k]`` until ``t[k+1]``.

    For a generated mission a row per segment; for an imported log a row per sample.
    Any of the fields but ``t`` may be None (not logged).
    """

    t: np.ndarray
    speed: np.ndarray | None = None
    rudder: np.ndarray | None = None
    stern: np.ndarray | None = None
    yaw_rate: np.ndarray | None = None
    pitch: np.ndarray | None = None

    def select(self, mask: np.ndarray) -> Commands:
        """The rows under ``mask`` (copies)."""
        return Commands(**_sliced(self, mask))


@dataclass
class Trajectory:
    """A ``trajectory`` artefact: truth nav, optional IMU, optional commands, and metadata.

    ``attrs`` holds root attributes such as ``gravity_model``, ``gravity_constant``,
    ``earth_rate``, ``seed``, ``mission_yaml``; they are written verbatim to HDF5. The
    ones stages read have typed properties below (None when the artefact lacks them).
    """

    nav: Nav
    imu: ImuData | None = None
    commands: Commands | None = None
    attrs: dict[str, Any] = field(default_factory=dict)

    # -- run metadata ------------------------------------------------------------------
    def _attr(self, key: str, kind: type) -> Any:
        v = self.attrs.get(key)
        if v is None:
            return None
        return kind(v.item() if isinstance(v, np.generic) else v)

    @property
    def dt(self) -> float:
        """The IMU interval, s: the ``dt`` attribute, else the median spacing of /imu/t,
        else of /nav/t."""
        v = self._attr("dt", float)
        if v is not None:
            return v
        if self.imu is not None and len(self.imu.t) > 1:
            return float(np.median(np.diff(self.imu.t)))
        return float(np.median(np.diff(self.nav.t)))

    @property
    def gravity_model(self) -> str | None:
        """``"constant"`` or ``"wgs84"`` for a generated run; None when not recorded."""
        return self._attr("gravity_model", str)

    @property
    def gravity_constant(self) -> float | None:
        """g of the constant gravity model, m/s^2; None when not recorded."""
        return self._attr("gravity_constant", float)

    @property
    def earth_rate(self) -> float | None:
        """The Earth rate the run used, rad/s; None when not recorded."""
        return self._attr("earth_rate", float)

    @property
    def mission_name(self) -> str | None:
        """The generating mission's ``name``; None for an imported trial."""
        return self._attr("mission_name", str)

    @property
    def imu_yaml(self) -> str | None:
        """The IMU spec file's text a run was generated with (``"none ..."`` for an ideal
        IMU); None when not recorded."""
        return self._attr("imu_yaml", str)

    # -- behaviour ---------------------------------------------------------------------
    def window(self, t0: float | None = None, t1: float | None = None, *,
               what: str = "trajectory") -> Trajectory:
        """The part inside ``t0 <= t <= t1`` (s, on the trajectory's time axis; a bound of
        None is the data's end, both None return ``self``).

        Truth samples inside are kept (at least two; a window reaching beyond the data is
        cut to it); an IMU sample is kept when its whole interval (t - dt, t] lies between
        the first and last kept truth samples, so an INS started from the first state
        integrates exactly the kept increments. Commands keep the rows in force during
        the window, the first re-timed to its start. ``attrs`` are copied.
        """
        check_window(t0, t1)
        if t0 is None and t1 is None:
            return self
        i0, i1 = time_window(np.asarray(self.nav.t, float), t0, t1, what=what, clip=True,
                             rtol=0.0)
        nav = self.nav.slice(i0, i1)
        w0, w1 = float(nav.t[0]), float(nav.t[-1])
        imu = None
        if self.imu is not None:
            ti = np.asarray(self.imu.t, float)
            dt = self.dt if "dt" in self.attrs or len(ti) > 1 else 0.0
            tol = WINDOW_RTOL * max(1.0, abs(w1))
            imu = self.imu.select((ti - dt >= w0 - tol) & (ti <= w1 + tol))
        cmd = None
        if self.commands is not None:
            tc = np.asarray(self.commands.t, float)
            held = (np.r_[tc[1:], np.inf] > w0) & (tc <= w1)
            if held.any():
                cmd = self.commands.select(held)
                cmd.t = np.maximum(cmd.t, w0)
        return Trajectory(nav=nav, imu=imu, commands=cmd, attrs=dict(self.attrs))
