"""Allan deviation of a trajectory's IMU errors against its IMU specification.

The IMU errors are measured minus error-free output, per body axis:
``/imu/dtheta - /imu/dtheta_true`` and ``/imu/dv - /imu/dv_true`` over each interval, so the
rate errors are those divided by dt. Their overlapping Allan deviation (IEEE Std 952-1997,
Annex C) at averaging time tau = m dt is computed from the integrated error
x_k = sum_{j<=k} e_j (x_0 = 0; N + 1 points for N intervals):

    AVAR(tau) = sum_{i=0}^{N-2m} (x_{i+2m} - 2 x_{i+m} + x_i)^2 / (2 tau^2 (N - 2m + 1))

(what ``allantools.oadev`` returns for frequency data; the tests check it against it).

The specification's lines, from the artefact's ``imu_yaml`` (``uuvgen.config.imu.ImuSpec``):
white noise N / sqrt(tau) (ARW, VRW), the bias-instability floor B, the bias random walk
K sqrt(tau / 3), and the sum of the three terms the generator draws (white noise, the
Gauss-Markov bias whose Allan curve peaks at B, the random walk: ``uuvgen.nav.errors``).
A constant bias does not show (the Allan deviation of a constant is zero); scale-factor and
misalignment errors, which follow the motion, do.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uuvgen.errors import InputError
from uuvgen.plot.style import AXES3 as AXIS_COLOURS
from uuvgen.units import RAD2DEG

DEG_H = RAD2DEG * 3600.0     # rad/s -> deg/h
UG = 1.0 / 9.80665e-6              # m/s^2 -> micro standard gravity


def octave_taus(n: int, per_decade: int = 8) -> np.ndarray:
    """Averaging factors m, log-spaced from 1 to n // 4 (at least ~4 independent pairs)."""
    top = max(1, n // 4)
    m = np.unique(np.round(np.logspace(0, np.log10(top), max(2, int(per_decade *
                                                               np.log10(top)) + 1))))
    return m.astype(np.int64)


def allan_deviation(increments: np.ndarray, dt: float, m: np.ndarray | None = None):
    """Overlapping Allan deviation of the rate whose increments over ``dt`` are given.

    Returns ``(tau, adev)``; ``increments`` may be (N,) or (N, k) (one column per axis).
    """
    e = np.asarray(increments, float)
    squeeze = e.ndim == 1
    e = e.reshape(len(e), -1)
    n = len(e)
    if n < 4:
        raise InputError(f"{n} IMU samples: too few for an Allan deviation")
    if m is None:
        m = octave_taus(n)
    m = np.asarray(m, np.int64)
    m = m[(m >= 1) & (2 * m <= n)]
    x = np.vstack([np.zeros((1, e.shape[1])), np.cumsum(e, axis=0)])
    out = np.empty((len(m), e.shape[1]))
    for i, mm in enumerate(m):
        d = x[2 * mm:] - 2 * x[mm:-mm] + x[:-2 * mm]
        tau = mm * dt
        out[i] = np.sqrt(np.sum(d * d, axis=0) / (2 * tau * tau * (n - 2 * mm + 1)))
    tau = m * dt
    return tau, (out[:, 0] if squeeze else out)


def spec_curves(sensor, tau: np.ndarray) -> dict[str, np.ndarray]:
    """The spec's lines (SI) for a ``GyroErrors``/``AccelErrors``: per term, (len(tau), 3)."""
    from uuvgen.nav.errors import gauss_markov_sigma

    n = np.asarray(sensor.white_noise, float)
    b = np.asarray(sensor.bias_instability, float)
    k = np.asarray(sensor.bias_random_walk, float)
    t = tau[:, None]
    curves = {}
    if np.any(n > 0):
        curves["white noise N/sqrt(tau)"] = n / np.sqrt(t)
    if np.any(b > 0):
        curves["bias instability B"] = np.broadcast_to(b, (len(tau), 3)).copy()
    if np.any(k > 0):
        curves["random walk K sqrt(tau/3)"] = k * np.sqrt(t / 3.0)
    total = (n / np.sqrt(t)) ** 2 + (k * np.sqrt(t / 3.0)) ** 2
    if np.any(b > 0):
        tc = np.asarray(sensor.correlation_time, float)
        sigma = np.asarray(gauss_markov_sigma(b), float)
        x = t / tc
        total = total + sigma**2 * (2.0 / x) * (1 - (3 - 4 * np.exp(-x) + np.exp(-2 * x)) / (2 * x))
    if curves:
        curves["model total"] = np.sqrt(total)
    return curves


def imu_errors(traj) -> tuple[np.ndarray, np.ndarray, float]:
    """(gyro, accel) increment errors (N, 3) and dt of a trajectory's IMU."""
    imu = traj.imu
    if imu is None:
        raise InputError("the trajectory has no /imu group: no Allan deviation to plot")
    dt = traj.dt
    eg = np.asarray(imu.dtheta) - np.asarray(imu.dtheta_true)
    ea = np.asarray(imu.dv) - np.asarray(imu.dv_true)
    if not (np.any(eg) or np.any(ea)):
        raise InputError("the IMU is error free (measured = true): no Allan deviation to plot")
    return eg, ea, dt


def plot_allan(traj, path: str | os.PathLike, *, spec=None, title: str | None = None,
               fmt: str | None = None, dpi: int = 110) -> Path:
    """Gyro (deg/h) and accelerometer (ug) Allan deviations of the IMU errors, per axis,
    with the specification's lines. ``spec`` defaults to the artefact's ``imu_yaml``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from uuvgen.io.export.common import imu_spec

    eg, ea, dt = imu_errors(traj)
    spec = spec if spec is not None else imu_spec(traj)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), layout="constrained")
    styles = {"white noise N/sqrt(tau)": "--", "bias instability B": ":",
              "random walk K sqrt(tau/3)": "-.", "model total": "-"}
    try:
        for ax, err, scale, unit, name, sensor in (
                (axes[0], eg, DEG_H, "deg/h", "gyroscope", None if spec is None else spec.gyro),
                (axes[1], ea, UG, "ug", "accelerometer", None if spec is None else spec.accel)):
            tau, adev = allan_deviation(err, dt)
            for j, axis in enumerate("xyz"):
                ax.loglog(tau, adev[:, j] * scale, color=AXIS_COLOURS[j], lw=1.6, marker="o",
                          ms=2.5, label=f"{axis} (measured - true)")
            if sensor is not None:
                for label, c in spec_curves(sensor, tau).items():
                    same = np.allclose(c, c[:, :1])
                    for j in range(1 if same else 3):
                        ax.loglog(tau, c[:, j] * scale, color="k" if same else AXIS_COLOURS[j],
                                  ls=styles[label], lw=0.9 if label == "model total" else 1.2,
                                  alpha=0.85, label=label if j == 0 else None)
            ax.set_xlabel("averaging time tau (s)")
            ax.set_ylabel(f"Allan deviation ({unit})")
            ax.set_title(f"({'a' if name == 'gyroscope' else 'b'}) {name} errors")
            ax.grid(which="both", alpha=0.3)
            ax.legend(fontsize=7)
        spec_name = None if spec is None else (spec.name or "IMU spec")
        caption = "Allan deviation of the IMU errors" + (f" vs {spec_name}" if spec_name else
                                                         " (no IMU spec in the artefact)")
        fig.suptitle(caption if title is None else f"{title}: {caption}")
        from uuvgen.plot import style

        p = style.save(fig, path, fmt, dpi)
    finally:
        plt.close(fig)
    return p
