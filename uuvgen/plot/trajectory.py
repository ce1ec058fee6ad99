"""The paper's Figures 8-10 for a ``trajectory`` artefact.

- Figure 8, ``imu``: simulated inertial sensor outputs, (a) accelerometer (m/s^2) and
  (b) gyroscope (deg/s), one panel per body axis (x forward, y starboard, z down); the
  measured output in colour, the error-free output in a thin black line over it.
- Figure 9, ``avp``: (a) attitude (roll, pitch, deg; heading in [0, 360) deg, the stored
  convention, drawn without a line across a wrap) and (b) velocity (north, east, down, m/s).
- Figure 10, ``position``: (a) latitude, longitude (deg) and depth (m) against time and
  (b) the 3-D path (east and north from the start, m; depth, m, down).
- ``all``: the three, one above the other, in one image.

matplotlib is imported inside the functions, with the non-interactive Agg backend. Long
series are thinned to at most ``MAX_POINTS`` points per line for drawing (min/max pairs per
bin for the IMU, so the noise band keeps its width).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uuvgen.errors import InputError
from uuvgen.plot import style

MAX_POINTS = 8000
AXIS_COLOURS = style.AXES3
KINDS = ("all", "imu", "avp", "position")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def thin(t: np.ndarray, y: np.ndarray, envelope: bool = False, n: int = MAX_POINTS):
    """At most ``n`` points of (t, y): every k-th sample, or the min and max of each bin of k
    samples (``envelope``), so a noisy signal keeps its visible extent."""
    t = np.asarray(t)
    y = np.asarray(y)
    k = int(np.ceil(len(t) / n))
    if k <= 1:
        return t, y
    if not envelope:
        return t[::k], y[::k]
    m = (len(t) // k) * k
    tb = t[:m].reshape(-1, k)
    yb = y[:m].reshape(-1, k)
    lo, hi = yb.argmin(1), yb.argmax(1)
    first = np.minimum(lo, hi)
    second = np.maximum(lo, hi)
    rows = np.arange(len(tb))
    tt = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    yy = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    return tt, yy


def local_north_east(lat: np.ndarray, lon: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """North and east (m) from the first point, WGS84 radii there (a plotting frame)."""
    from uuvgen.nav import earth

    r_m, r_n = earth.radii(np.asarray(lat[:1]))
    return (lat - lat[0]) * r_m[0], (lon - lon[0]) * r_n[0] * np.cos(lat[0])


def draw_imu(fig, traj) -> None:
    """Figure 8 into ``fig`` (a Figure or SubFigure)."""
    imu = traj.imu
    if imu is None:
        raise InputError("the trajectory has no /imu group: no IMU figure (Figure 8)")
    axes = fig.subplots(3, 2, sharex=True, squeeze=False)
    t = imu.t
    gyro_deg = np.degrees(imu.gyro)
    gyro_true_deg = np.degrees(imu.gyro_true)
    for j, name in enumerate("xyz"):
        for col, (meas, true, unit, label) in enumerate((
                (imu.accel, imu.accel_true, "m/s$^2$", "accelerometer"),
                (gyro_deg, gyro_true_deg, "deg/s", "gyroscope"))):
            ax = axes[j, col]
            ax.plot(*thin(t, meas[:, j], envelope=True), color=AXIS_COLOURS[j], lw=0.8,
                    label="measured")
            ax.plot(*thin(t, true[:, j]), color="k", lw=0.5, label="error-free")
            ax.set_ylabel(f"{name} ({unit})")
            ax.grid(alpha=0.3)
            if j == 0:
                ax.set_title(f"({'ab'[col]}) {label} outputs")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    from matplotlib.lines import Line2D

    style.figure_legend(fig, [Line2D([], [], color=c, lw=0.8) for c in AXIS_COLOURS]
                        + [Line2D([], [], color="k", lw=0.5)],
                        ["measured x", "measured y", "measured z", "error-free"])


def draw_avp(fig, traj) -> None:
    """Figure 9 into ``fig``."""
    nav = traj.nav
    axes = fig.subplots(3, 2, sharex=True, squeeze=False)
    att = np.degrees(nav.att)
    att[:, 2] = np.mod(att[:, 2], 360.0)
    for j, (name, colour) in enumerate(zip(("roll", "pitch", "heading"), AXIS_COLOURS,
                                           strict=True)):
        ax = axes[j, 0]
        tt, yy = thin(nav.t, att[:, j])
        if name == "heading":  # [0, 360): no line across a wrap
            cut = np.flatnonzero(np.abs(np.diff(yy)) > 180.0) + 1
            tt, yy = np.insert(tt.astype(float), cut, np.nan), np.insert(yy, cut, np.nan)
            ax.set_ylim(0, 360)
            ax.set_yticks([0, 90, 180, 270, 360])
        ax.plot(tt, yy, color=colour, lw=1.0)
        ax.set_ylabel("heading (deg, 0-360)" if name == "heading" else f"{name} (deg)")
        ax.grid(alpha=0.3)
    for j, (name, colour) in enumerate(zip(("north", "east", "down"), AXIS_COLOURS,
                                           strict=True)):
        ax = axes[j, 1]
        ax.plot(*thin(nav.t, nav.vel_n[:, j]), color=colour, lw=1.0)
        ax.set_ylabel(f"v {name} (m/s)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_title("(a) attitude")
    axes[0, 1].set_title("(b) velocity")
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")


def draw_position(fig, traj) -> None:
    """Figure 10 into ``fig``."""
    nav = traj.nav
    grid = fig.add_gridspec(3, 2, width_ratios=[1, 1.15])
    series = ((np.degrees(nav.lat), "latitude (deg)"), (np.degrees(nav.lon), "longitude (deg)"),
              (nav.depth, "depth (m)"))
    axes: list = []
    for j, ((y, label), colour) in enumerate(zip(series, AXIS_COLOURS, strict=True)):
        ax = fig.add_subplot(grid[j, 0], sharex=axes[0] if axes else None)
        axes.append(ax)
        ax.plot(*thin(nav.t, y), color=colour, lw=1.0)
        ax.set_ylabel(label)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.grid(alpha=0.3)
        if j == 2:
            ax.invert_yaxis()
            ax.set_xlabel("time (s)")
        else:
            ax.tick_params(labelbottom=False)
    axes[0].set_title("(a) position")
    north, east = local_north_east(nav.lat, nav.lon)
    ax3 = fig.add_subplot(grid[:, 1], projection="3d")
    e, n = thin(east, north)
    _, d = thin(east, nav.depth)
    path = ax3.plot(e, n, d, color=style.REFERENCE, lw=1.1)[0]
    start = ax3.scatter([east[0]], [north[0]], [nav.depth[0]], color=style.GREEN, s=24,
                        depthshade=False)
    end = ax3.scatter([east[-1]], [north[-1]], [nav.depth[-1]], color=style.VERMILLION, s=24,
                      marker="s", depthshade=False)
    from uuvgen.plot.evaluation import label_3d

    label_3d(ax3)
    ax3.set_title("(b) 3-D trajectory")
    style.figure_legend(fig, [path, start, end], ["path", "start", "end"])


_DRAW = {"imu": (draw_imu, "Figure 8. Simulated outputs of inertial sensors"),
         "avp": (draw_avp, "Figure 9. AVP data: attitude and velocity"),
         "position": (draw_position, "Figure 10. AVP data: position and 3-D trajectory")}


def plot_trajectory(traj, path: str | os.PathLike, kind: str = "all", *, title: str | None = None,
                    fmt: str | None = None, dpi: int = 110) -> Path:
    """Draw Figure 8, 9 or 10 (``kind`` = imu, avp, position) or all three (``all``) of a
    :class:`uuvgen.data.Trajectory` into an image at ``path``."""
    if kind not in KINDS:
        raise InputError(f"unknown trajectory figure {kind!r}; expected one of {', '.join(KINDS)}")
    plt = _pyplot()
    parts = [k for k in ("imu", "avp", "position") if kind in (k, "all")]
    if kind == "all" and traj.imu is None:
        parts.remove("imu")
    height = {"imu": 7.0, "avp": 7.0, "position": 7.5}
    fig = plt.figure(figsize=(12, sum(height[p] for p in parts)), layout="constrained")
    try:
        if len(parts) == 1:
            draw, caption = _DRAW[parts[0]]
            draw(fig, traj)
            fig.suptitle(caption if title is None else f"{title}: {caption}")
        else:
            subs = fig.subfigures(len(parts), 1, height_ratios=[height[p] for p in parts])
            for sub, part in zip(np.atleast_1d(subs), parts, strict=True):
                draw, caption = _DRAW[part]
                draw(sub, traj)
                sub.suptitle(caption)
            if title:
                fig.suptitle(title, fontsize="x-large")
        p = style.save(fig, path, fmt, dpi)
    finally:
        plt.close(fig)
    return p
