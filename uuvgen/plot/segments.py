"""The paper's Figures 4 and 5: speed with its change points; the horizontal and vertical
projections of the trajectory coloured by segment.

matplotlib is imported inside the function, with the non-interactive Agg backend.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uuvgen.plot import style

# colour-blind safe (Okabe-Ito); port red-ish and starboard green as at sea
COLOURS = {
    "constant": "0.55", "accelerating": style.GREEN, "decelerating": style.VERMILLION,
    "straight": "0.55", "turn_port": style.VERMILLION, "turn_starboard": style.GREEN,
    "level": "0.55", "dive": style.BLUE, "climb": style.ORANGE,
}


def _grid_slices(t_grid: np.ndarray, segs):
    for s in segs:
        a = int(np.searchsorted(t_grid, s.start_s, side="left"))
        b = int(np.searchsorted(t_grid, s.end_s, side="right"))
        yield s, slice(a, max(b, a + 1))


def plot_segments(segments, signals: dict, path: str | os.PathLike, *, title: str | None = None,
                  fmt: str | None = None, dpi: int = 120) -> Path:
    """Draw Figure 4 (speed, change points, speed segments) and Figure 5 (a: north/east
    coloured by horizontal segment; b: depth against distance run, coloured by vertical
    segment) into one image at ``path``.

    ``segments`` is a :class:`uuvgen.segment.SegmentSet`; ``signals`` the
    ``TrialSegmenter.signals_`` dict (grid ``t``, ``speed``, ``north``, ``east``, ``depth``).
    ``fmt`` is the image format (default: from the suffix of ``path``).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    t = np.asarray(signals["t"], float)
    speed = np.asarray(signals["speed"], float)
    north = np.asarray(signals["north"], float)
    east = np.asarray(signals["east"], float)
    depth = np.asarray(signals["depth"], float)
    run = np.r_[0.0, np.cumsum(np.hypot(np.diff(north), np.diff(east)))]

    fig = plt.figure(figsize=(11, 9), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, height_ratios=[1, 1.3])
    ax_v = fig.add_subplot(grid[0, :])
    ax_h = fig.add_subplot(grid[1, 0])
    ax_z = fig.add_subplot(grid[1, 1])

    for s, sl in _grid_slices(t, segments.speed):
        ax_v.plot(t[sl], speed[sl], color=COLOURS[s.label], lw=1.2)
    for cp in np.asarray(segments.change_points_s, float):
        ax_v.axvline(cp, color="k", lw=0.6, ls="--", alpha=0.7)
    ax_v.set_xlabel("time (s)")
    ax_v.set_ylabel("speed (m/s)")
    ax_v.set_title("(a) speed segmentation (GPR change points dashed)")
    ax_v.legend(handles=[Line2D([], [], color=COLOURS[k], label=k)
                         for k in ("constant", "accelerating", "decelerating")]
                + [Line2D([], [], color="k", ls="--", label="change point")],
                loc="best", fontsize=8)

    for s, sl in _grid_slices(t, segments.horizontal):
        ax_h.plot(east[sl], north[sl], color=COLOURS[s.label], lw=1.2)
    ax_h.plot(east[:1], north[:1], "ko", ms=4, zorder=5)
    ax_h.set_xlabel("east (m)")
    ax_h.set_ylabel("north (m)")
    ax_h.set_aspect("equal", adjustable="datalim")
    ax_h.set_title("(b) horizontal plane")
    ax_h.legend(handles=[Line2D([], [], color=COLOURS[k], label=k.replace("_", " "))
                         for k in ("straight", "turn_port", "turn_starboard")]
                + [Line2D([], [], color="k", marker="o", ms=4, ls="", label="start")],
                fontsize=8, loc="best")

    for s, sl in _grid_slices(t, segments.vertical):
        ax_z.plot(run[sl], depth[sl], color=COLOURS[s.label], lw=1.2)
    ax_z.invert_yaxis()
    ax_z.set_xlabel("distance run (m)")
    ax_z.set_ylabel("depth (m)")
    ax_z.set_title("(c) vertical plane")
    ax_z.legend(handles=[Line2D([], [], color=COLOURS[k], label=k)
                         for k in ("level", "dive", "climb")], fontsize=8)
    fig.suptitle("Figures 4 and 5. Motion segments" + (f" of {title}" if title else ""))
    try:
        return style.save(fig, path, fmt, dpi)
    finally:
        plt.close(fig)
