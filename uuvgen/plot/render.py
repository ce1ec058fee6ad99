"""Which figure for which artefact: the dispatcher behind ``uuvgen plot``.

=================== ==================== ==============================================
artefact kind       ``kind``             figure
=================== ==================== ==============================================
trajectory          ``trajectory``       Figures 8-10 on one page (the default)
                    ``imu`` / ``fig8``   Figure 8: accelerometer and gyroscope outputs
                    ``avp`` / ``fig9``   Figure 9: attitude and velocity
                    ``position``/``fig10`` Figure 10: position and the 3-D path
                    ``allan``            Allan deviation of the IMU errors vs the spec
                    ``navigation``       a ``navigate`` output's errors with their 3-sigma
                                         envelopes and NEES (its default)
evaluation          ``evaluation``/``fig11`` Figure 11 with the threshold bands (default;
                                         the errors figure when the trajectories are gone)
                    ``errors``           the stored per-sample errors with their bands
segments            ``segments``/``fig4``/``fig5`` Figures 4 and 5 (``uuvgen.plot.segments``)
identification      ``identification``/``fig7`` Figure 7 (``uuvgen.plot.identify``)
=================== ==================== ==============================================

Each kind is drawn by its module: ``uuvgen.plot.trajectory``, ``allan``, ``evaluation``,
``segments`` (its signals rebuilt here from the segments' source trial) and ``identify``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from uuvgen.errors import InputError, ParameterError, UsageError

ALIASES = {"fig8": "imu", "fig9": "avp", "fig10": "position", "fig11": "evaluation",
           "fig4": "segments", "fig5": "segments", "fig7": "identification", "all": "trajectory"}
KINDS = {
    "trajectory": ("trajectory", "imu", "avp", "position", "allan", "navigation"),
    "evaluation": ("evaluation", "errors"),
    "segments": ("segments",),
    "identification": ("identification",),
}
ALL_KINDS = tuple(k for ks in KINDS.values() for k in ks)
IMAGE_FORMATS = ("png", "pdf", "svg", "jpg", "jpeg", "tif", "tiff", "webp", "eps", "ps")


def artefact_kind(path: str | os.PathLike) -> str:
    """The ``kind`` root attribute of an artefact (checked as ``open_artefact`` checks)."""
    from uuvgen.io.artefact import open_artefact

    with open_artefact(path) as f:
        return str(f.attrs["kind"])


def resolve_kind(kind: str | None, artefact: str, path) -> str:
    """The figure to draw: the artefact's default, or ``kind`` if it fits the artefact."""
    if kind is None or kind == "auto":
        if artefact == "trajectory" and _has_navigation(path):
            return "navigation"
        return KINDS[artefact][0]
    k = ALIASES.get(kind.lower(), kind.lower())
    if k not in ALL_KINDS:
        raise ParameterError("kind", f"unknown figure {kind!r}; expected one of "
                             f"{', '.join(('auto',) + ALL_KINDS)}")
    if k not in KINDS[artefact]:
        owner = next(a for a, ks in KINDS.items() if k in ks)
        raise ParameterError("kind", f"figure {k} needs {_a(owner)} artefact; {path} is "
                             f"{_a(artefact)} artefact (its figures: "
                             f"{', '.join(KINDS[artefact])})")
    return k


def _has_navigation(path) -> bool:
    """A ``navigate`` output (a trajectory with a /navigation group)?"""
    from uuvgen.plot.navigation import read_navigation

    return bool(read_navigation(path))


def _a(word: str) -> str:
    return f"{'an' if word[0] in 'aeiou' else 'a'} {word}"


def image_format(out: Path, fmt: str | None) -> str:
    f = (fmt or out.suffix.lstrip(".") or "png").lower()
    if f not in IMAGE_FORMATS:
        raise UsageError(f"{out}: unknown image format {f!r}; use one of {', '.join(IMAGE_FORMATS)}")
    return f


def segment_signals(segments, traj) -> dict[str, np.ndarray]:
    """The grid signals ``plot_segments`` draws (t, speed, north, east, depth), rebuilt from
    the trial over the segments' window with the speed source the segmenter used (through
    the water when it brought it there)."""
    from uuvgen.plot.trajectory import local_north_east

    w0, w1 = segments.window_s
    i0, i1 = traj.nav.window_indices(w0, w1, what="trial", clip=True)
    win = traj.nav.slice(i0, i1)
    speed, used = win.speed("vel_n" if segments.speed_source_used == "vel_n" else "auto")
    if segments.speed_through_water:   # the speed the segmenter saw
        from uuvgen.segment.current import speed_through_water

        speed, _, _ = speed_through_water(traj.nav, i0, i1, speed, used)
    north, east = local_north_east(win.lat, win.lon)
    return {"t": win.t, "speed": speed, "north": north, "east": east,
            "depth": np.asarray(win.depth, float)}


def _plot_segments(path: Path, out: Path, fmt: str, dpi: int, title: str | None,
                   trial: str | None) -> Path:
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.segments import read_segments
    from uuvgen.plot.evaluation import resolve
    from uuvgen.plot.segments import plot_segments

    segs = read_segments(path)
    name = trial or segs.source.get("path") or segs.trial
    src = resolve(name, Path(path).parent)
    if src is None:
        raise InputError(f"the segments' trial {name!r} is not found; give the trial file "
                         "(trial)")
    signals = segment_signals(segs, read_trajectory(src))
    return plot_segments(segs, signals, out, title=title or Path(str(name)).stem, fmt=fmt, dpi=dpi)


def render(path: str | os.PathLike, out: str | os.PathLike, kind: str | None = None, *,
           fmt: str | None = None, dpi: int = 110, title: str | None = None,
           reference: str | None = None, candidates: list[str] | None = None,
           trial: str | None = None) -> dict:
    """Draw the figure ``kind`` of the artefact at ``path`` into ``out`` (written directly;
    the CLI makes it atomic). Returns ``{"kind": figure drawn, "artefact": its kind}``."""
    path, out = Path(path), Path(out)
    artefact = artefact_kind(path)
    k = resolve_kind(kind, artefact, path)
    f = image_format(out, fmt)
    if k == "navigation":
        from uuvgen.plot.navigation import plot_navigation

        if not _has_navigation(path):
            raise InputError(f"{path}: has no /navigation group (figure navigation needs a "
                             "uuvgen navigate output)")
        plot_navigation(path, out, title=title, fmt=f, dpi=dpi)
        return {"kind": k, "artefact": artefact}
    if k in ("trajectory", "imu", "avp", "position", "allan"):
        from uuvgen.io.artefact import read_trajectory

        traj = read_trajectory(path)
        if k == "allan":
            from uuvgen.plot.allan import plot_allan

            plot_allan(traj, out, title=title, fmt=f, dpi=dpi)
        else:
            from uuvgen.plot.trajectory import plot_trajectory

            name = title or traj.mission_name or path.stem
            plot_trajectory(traj, out, "all" if k == "trajectory" else k, title=str(name),
                            fmt=f, dpi=dpi)
        return {"kind": k, "artefact": artefact}
    if k in ("evaluation", "errors"):
        from uuvgen.plot.evaluation import plot_evaluation

        _, drawn = plot_evaluation(path, out, kind=k, reference=reference, candidates=candidates,
                                   title=title, fmt=f, dpi=dpi)
        return {"kind": drawn, "artefact": artefact}
    if k == "segments":
        _plot_segments(path, out, f, dpi, title, trial)
        return {"kind": k, "artefact": artefact}
    from uuvgen.plot.identify import plot_artefact

    plot_artefact(path, out, fmt=f, dpi=dpi, title=title)
    return {"kind": k, "artefact": artefact}
