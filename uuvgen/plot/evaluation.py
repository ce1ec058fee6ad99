"""The paper's Figure 11 for an ``evaluation`` artefact: generated against reference, with the
Table 4 thresholds shaded.

With the reference and candidate trajectories at hand (found from the artefact's
``reference`` and ``candidate_files`` attributes, or given), the figure has

- (a) attitude: the heading error (candidate - reference, wrapped to +-180 deg) with the
  band +- threshold around the reference's 0, then roll and pitch of the reference with the
  band reference +- threshold shaded and each candidate on it;
- (b) velocity: speed (norm of the NED velocity) likewise;
- (c) position: depth with its band, and the horizontal distance of each candidate from
  the reference with the band [0, threshold];
- (d) the plan view (north, east from the reference's first sample);
- (e) the 3-D paths.

Colours and order are fixed (``uuvgen.plot.style``): reference black, LAAV blue, PSINS
vermillion; one legend for the figure, below the panels.

Without them (files moved), the ``errors`` figure: every stored per-sample error against
time with its band +- threshold ([0, threshold] for the horizontal distance). Both read the
errors' window, thresholds and names from the artefact, so what is drawn is what was scored.
Candidates are interpolated onto the reference's samples exactly as ``uuvgen evaluate`` does
(``uuvgen.evaluate.align.resample``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uuvgen.errors import InputError
from uuvgen.plot import style
from uuvgen.plot.trajectory import local_north_east, thin

BAND = style.BAND
_ANGLE = {"heading", "roll", "pitch", "roll_rate", "pitch_rate", "yaw_rate"}
_LABEL = {"heading": "heading", "roll": "roll", "pitch": "pitch", "velocity": "speed",
          "horizontal": "horizontal distance", "depth": "depth", "roll_rate": "roll rate p",
          "pitch_rate": "pitch rate q", "yaw_rate": "yaw rate r"}
_UNIT = {"heading": "deg", "roll": "deg", "pitch": "deg", "velocity": "m/s", "horizontal": "m",
         "depth": "m", "roll_rate": "deg/s", "pitch_rate": "deg/s", "yaw_rate": "deg/s"}


def _display(key: str, x):
    return np.degrees(x) if key in _ANGLE else np.asarray(x, float)


def resolve(name: str | None, base: Path) -> Path | None:
    """A file named in an artefact: as given (relative to the current directory), else
    relative to the artefact's own directory; None when neither exists."""
    if not name:
        return None
    p = Path(name)
    for cand in (p, base / p, base / p.name):
        if cand.is_file():
            return cand
    return None


def find_trajectories(eval_path: Path, evaluation: dict, reference: str | None = None,
                      candidates: list[str] | None = None):
    """(reference, [candidates]) trajectories of an evaluation, or None when any is missing."""
    from uuvgen.io.artefact import read_trajectory

    base = Path(eval_path).parent
    summary = evaluation["summary"]
    ref = resolve(reference or summary.get("reference"), base)
    files = candidates or [c.get("file") for c in summary["candidates"]]
    if len(files) != len(evaluation["names"]):
        raise InputError(f"{len(files)} candidate files given for "
                         f"{len(evaluation['names'])} candidates in the evaluation")
    cands = [resolve(f, base) for f in files]
    found = [c for c in cands if c is not None]
    if ref is None or len(found) < len(cands):
        return None
    return read_trajectory(ref), [read_trajectory(c) for c in found]


def _aligned(t, trajs):
    from uuvgen.evaluate.align import resample

    return [resample(tr.nav, t, None) for tr in trajs]


def _band(ax, t, centre, thr, label=True):
    ax.fill_between(t, centre - thr, centre + thr, label="reference +- threshold" if label else None,
                    **BAND)


def _wrap180(x):
    return np.mod(np.asarray(x, float) + 180.0, 360.0) - 180.0


def _broken(t, y, jump=180.0):
    """(t, y) with NaN inserted where y jumps by more than ``jump`` (a wrap): no line is
    drawn across it."""
    t, y = np.asarray(t, float), np.asarray(y, float)
    cut = np.flatnonzero(np.abs(np.diff(y)) > jump) + 1
    return np.insert(t, cut, np.nan), np.insert(y, cut, np.nan)


def draw_comparison(fig, ev: dict, ref, cands) -> None:
    """Figure 11 with trajectories: (a) heading error, roll, pitch, (b) speed, (c) depth and
    horizontal distance, (d) plan view, (e) 3-D paths; the reference with its threshold
    band, the candidates on it; one figure legend above the panels."""
    t = np.asarray(ev["t"], float)
    names, thr = ev["names"], ev["thresholds"]
    r = _aligned(t, [ref])[0]
    cs = _aligned(t, cands)
    grid = fig.add_gridspec(4, 2, height_ratios=[1, 1, 1, 1.8])
    looks = style.candidate_style(names)
    axes: dict = {}
    for row, key in enumerate(("heading", "roll", "pitch")):
        axes[key] = fig.add_subplot(grid[row, 0], sharex=axes.get("heading"))
    for row, key in enumerate(("velocity", "depth", "horizontal")):
        axes[key] = fig.add_subplot(grid[row, 1], sharex=axes["heading"])
    _draw_series(axes, t, r, cs, names, looks, thr)
    axes["depth"].invert_yaxis()
    _draw_horizontal(axes["horizontal"], t, ev["errors"].get("horizontal"), thr["horizontal"],
                     names, looks)
    axes["heading"].set_title("(a) attitude: heading error, roll, pitch")
    axes["velocity"].set_title("(b) velocity")
    axes["depth"].set_title("(c) position: depth and horizontal distance")
    for key in ("pitch", "horizontal"):
        axes[key].set_xlabel("time (s)")
    for key in ("heading", "roll", "velocity", "depth"):
        axes[key].tick_params(labelbottom=False)
    _draw_paths(fig.add_subplot(grid[3, 0]), fig.add_subplot(grid[3, 1], projection="3d"),
                r, cs, names, looks)
    handles, labels = axes["heading"].get_legend_handles_labels()
    style.figure_legend(fig, handles, labels)


def _series(a, key: str):
    """The drawn series of a resampled navigation ``a``: heading in [0, 360), roll and
    pitch in degrees, speed (norm of vel_n), depth."""
    if key == "heading":
        return np.mod(np.degrees(a.att[:, 2]), 360.0)
    if key == "roll":
        return np.degrees(a.att[:, 0])
    if key == "pitch":
        return np.degrees(a.att[:, 1])
    if key == "velocity":
        return np.linalg.norm(a.vel_n, axis=1)
    if key == "depth":
        return np.asarray(a.depth, float)
    raise KeyError(key)


def _draw_series(axes: dict, t, r, cs, names, looks, thr: dict) -> None:
    """Heading error, roll, pitch, speed and depth: the reference (black; 0 for the heading
    error) with its band, each candidate on it (legend order: reference, LAAV, PSINS)."""
    ref_h = _series(r, "heading")
    order = style.legend_order(names)
    for key in ("heading", "roll", "pitch", "velocity", "depth"):
        ax = axes[key]
        y = np.zeros_like(t) if key == "heading" else _series(r, key)
        band = _display(key, thr[key])
        ax.plot(*thin(t, y), color=style.REFERENCE, lw=style.REFERENCE_LW,
                zorder=style.REFERENCE_Z,
                label="reference" if key == "heading" else None)
        for i in order:
            yc = _series(cs[i], key)
            if key == "heading":  # the heading error, wrapped: the band is what is scored
                yc = _wrap180(yc - ref_h)
            tt, yy = thin(t, yc)
            if key == "heading":
                tt, yy = _broken(tt, yy)
            ax.plot(tt, yy, lw=1.0, label=names[i] if key == "heading" else None, **looks[i])
        _band(ax, t, y, band, label=key == "heading")
        label = "heading error" if key == "heading" else _LABEL[key]
        ax.set_ylabel(f"{label} ({_UNIT[key]})")
        ax.grid(alpha=0.3)


def _draw_horizontal(ax, t, err, thr: float, names, looks) -> None:
    """The stored horizontal distance of each candidate (``err``: (N, candidates), or None)
    over the band [0, threshold]."""
    ax.fill_between(t, 0, thr, **BAND)
    for j in style.legend_order(names):
        if err is not None:
            ax.plot(*thin(t, err[:, j]), lw=1.0, **looks[j])
    ax.set_ylabel("horizontal distance (m)")
    ax.grid(alpha=0.3)


def _draw_paths(ax_p, ax_3, r, cs, names, looks) -> None:
    """The plan view (``ax_p``) and the 3-D paths (``ax_3``), north/east from the
    reference's first scored sample."""
    lat0, lon0 = r.lat[:1], r.lon[:1]

    def ne(a):
        n, e = local_north_east(np.r_[lat0, a.lat], np.r_[lon0, a.lon])
        return n[1:], e[1:]

    n, e = ne(r)
    ref_look = {"color": style.REFERENCE, "zorder": style.REFERENCE_Z, "lw": style.REFERENCE_LW}
    ax_p.plot(*thin(e, n), **ref_look)
    ax_3.plot(*thin(e, n), thin(e, r.depth)[1], **ref_look)
    for i in style.legend_order(names):
        nc, ec = ne(cs[i])
        ax_p.plot(*thin(ec, nc), lw=1.0, **looks[i])
        ax_3.plot(*thin(ec, nc), thin(ec, cs[i].depth)[1], lw=1.0, **looks[i])
    ax_p.set_xlabel("east (m)")
    ax_p.set_ylabel("north (m)")
    ax_p.set_aspect("equal", adjustable="datalim")
    ax_p.grid(alpha=0.3)
    ax_p.set_title("(d) position, plan view")
    label_3d(ax_3)
    ax_3.set_title("(e) 3-D trajectory")


def label_3d(ax) -> None:
    """East, north and depth labels on a 3-D axes, clear of the tick labels."""
    ax.set_xlabel("east (m)", labelpad=10)
    ax.set_ylabel("north (m)", labelpad=14)
    ax.set_zlabel("depth (m)", labelpad=10)
    ax.tick_params(axis="y", pad=4)
    ax.invert_zaxis()
    ax.set_box_aspect(None, zoom=0.8)


def draw_errors(fig, ev: dict) -> None:
    """The stored errors with their bands (the fallback without trajectories)."""
    t = np.asarray(ev["t"], float)
    names, thr = ev["names"], ev["thresholds"]
    keys = [k for k in _LABEL if k in ev["errors"]]
    ncol = 2
    nrow = int(np.ceil(len(keys) / ncol))
    axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, squeeze=False)).ravel()
    looks = style.candidate_style(names)
    for n, (ax, key) in enumerate(zip(axes, keys, strict=False)):
        ax.set_title(f"({chr(ord('a') + n)}) {_LABEL[key]}", loc="left", fontsize=9)
        e = _display(key, ev["errors"][key])
        band = _display(key, thr[key])
        lo = 0.0 if key == "horizontal" else -band
        ax.fill_between(t, lo, band, label="threshold", **BAND)
        for j in style.legend_order(names):
            tt, yy = thin(t, e[:, j])
            if key == "heading":  # wrapped to +-180 deg: no line across a wrap
                tt, yy = _broken(tt, yy)
            ax.plot(tt, yy, lw=0.9, label=names[j], **looks[j])
        ax.axhline(0, color=style.REFERENCE, lw=0.6, zorder=style.REFERENCE_Z)
        ax.set_ylabel(f"{_LABEL[key]} error ({_UNIT[key]})")
        ax.grid(alpha=0.3)
    for ax in axes[len(keys):]:
        ax.set_visible(False)
    handles, labels = axes[0].get_legend_handles_labels()
    style.figure_legend(fig, handles, labels)
    for ax in axes[max(0, len(keys) - ncol):len(keys)]:
        ax.set_xlabel("time (s)")
        ax.tick_params(labelbottom=True)


def plot_evaluation(path: str | os.PathLike, out: str | os.PathLike, *, kind: str = "evaluation",
                    reference: str | None = None, candidates: list[str] | None = None,
                    title: str | None = None, fmt: str | None = None, dpi: int = 110) -> tuple[Path, str]:
    """Draw an evaluation artefact at ``path`` into ``out``: Figure 11 (``kind="evaluation"``,
    falling back to the errors figure when the trajectories are not found) or the errors
    figure (``kind="errors"``). Returns (image path, the figure drawn)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from uuvgen.io.evaluation import read_evaluation

    ev = read_evaluation(path)
    found = None
    if kind == "evaluation":
        found = find_trajectories(Path(path), ev, reference, candidates)
        if found is None and (reference or candidates):
            raise InputError("plot: the reference or a candidate trajectory was not found")
    drawn = "evaluation" if found is not None else "errors"
    w = ev["summary"].get("window_s", [ev["t"][0], ev["t"][-1]])
    ref_name = ev["summary"].get("reference") or "reference"
    caption = (f"Figure 11. {', '.join(ev['names'])} against {ref_name}, "
               f"{w[0]:g}..{w[1]:g} s" if drawn == "evaluation" else
               f"Errors of {', '.join(ev['names'])} against {ref_name}, {w[0]:g}..{w[1]:g} s "
               "(thresholds shaded)")
    fig = plt.figure(figsize=(12, 13 if drawn == "evaluation" else 9), layout="constrained")
    try:
        if found is not None:
            draw_comparison(fig, ev, found[0], found[1])
        else:
            draw_errors(fig, ev)
        fig.suptitle(caption if title is None else f"{title}: {caption}")
        p = style.save(fig, out, fmt, dpi)
    finally:
        plt.close(fig)
    return p, drawn
