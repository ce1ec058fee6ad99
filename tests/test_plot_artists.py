"""Image regression on the figures' artists, not their pixels: every figure keeps its
panels, their letters (each once, in order), axis labels with units (3-D: all three), its
legend entries in the fixed order and colours (reference black, LAAV, PSINS), and no
legend covers plotted data. A panel, label or legend that goes missing fails here.

Figures are captured where they are saved (``uuvgen.plot.style.save``) and drawn once so
the legend and data positions are those of the image."""

from __future__ import annotations

import re

import numpy as np
import pytest
from helpers import TABLE2, VEHICLES, write_yaml

mpl = pytest.importorskip("matplotlib")
mpl.use("Agg")
from matplotlib.colors import to_hex  # noqa: E402

from uuvgen.plot import style  # noqa: E402

LETTER = re.compile(r"^\(([a-z])\)")
SEGMENTS = [{"duration": "40 s", "speed": "2 m/s"}, {"duration": "60 s", "rudder": "15 deg"},
            {"duration": "50 s", "stern": "-10 deg"}, {"duration": "50 s", "rudder": "-20 deg"}]


@pytest.fixture
def captured(monkeypatch):
    figs = []
    real = style.save

    def save(fig, path, fmt, dpi):
        fig.canvas.draw()
        figs.append(fig)
        return real(fig, path, fmt, dpi)

    monkeypatch.setattr(style, "save", save)
    return figs


def _run(tmp, name, model="laav", heading="45 deg", imu=VEHICLES / "imu" / "mems.yaml"):
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    veh = write_yaml(tmp / f"{name}.v.yaml", TABLE2)
    m = {"schema_version": 1, "name": name, "vehicle": veh.name, "rate": "2 Hz", "seed": 1,
         "imu": str(imu), "start": {"lat": "30.6 deg", "lon": "120.2 deg", "depth": "10 m",
                                    "heading": heading, "speed": "0 m/s"},
         "segments": SEGMENTS}
    traj = generate(load_inputs(write_yaml(tmp / f"{name}.yaml", m)), model=model)
    return write_trajectory(tmp / f"{name}.h5", traj), traj


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A run, a PSINS rendering and a reference 3 deg off in heading (across north, so the
    heading wraps), scored: an evaluation artefact with its files."""
    from uuvgen.evaluate import evaluate
    from uuvgen.io.artefact import read_trajectory, write_trajectory
    from uuvgen.io.evaluation import write_evaluation

    tmp = tmp_path_factory.mktemp("artists")
    laav, _ = _run(tmp, "laav", heading="355 deg")
    psins, _ = _run(tmp, "psins", model="psins", heading="355 deg")
    ref = read_trajectory(laav)
    ref.nav.att[:, 2] = np.mod(ref.nav.att[:, 2] + np.radians(3), 2 * np.pi)
    ref_path = write_trajectory(tmp / "ref.h5", ref)
    res = evaluate(ref, [read_trajectory(laav), read_trajectory(psins)], ["laav", "psins"],
                   reference_source=str(ref_path), sources=[str(laav), str(psins)])
    ev = write_evaluation(tmp / "eval.h5", res.t, res.error_arrays(), res.names, res.to_dict(),
                          res.thresholds.as_si())
    return {"dir": tmp, "laav": laav, "eval": ev}


def _axes(fig):
    return [a for a in fig.get_axes() if a.get_visible()]


def _titles(fig):
    out = []
    for ax in _axes(fig):
        for loc in ("left", "center", "right"):
            t = ax.get_title(loc=loc)
            if t:
                out.append(t)
    return out


def check_letters(fig, n):
    letters = [m.group(1) for t in _titles(fig) if (m := LETTER.match(t))]
    assert letters == [chr(ord("a") + k) for k in range(n)], letters


def check_labels(fig):
    for ax in _axes(fig):
        if ax.name == "3d":
            for get in (ax.get_xlabel, ax.get_ylabel, ax.get_zlabel):
                assert re.search(r"\(.+\)", get()), f"3-D label {get()!r}"
            continue
        if ax.get_xlabel() == "" and ax.xaxis.get_ticklabels() and \
                any(t.get_text() for t in ax.xaxis.get_ticklabels()):
            pytest.fail(f"an axes with x tick labels has no x label: {_titles(fig)}")
        assert re.search(r"\(.+\)", ax.get_ylabel()), f"y label {ax.get_ylabel()!r} has no unit"


def _legends(fig):
    out = list(fig.legends)
    for ax in fig.get_axes():
        if ax.get_legend() is not None:
            out.append(ax.get_legend())
    return out


def check_legends_clear(fig, max_share=0.002):
    """No legend box over the plotted data: at most a few of any line's points fall in it."""
    for leg in _legends(fig):
        box = leg.get_window_extent()
        for ax in _axes(fig):
            if ax.name == "3d":
                continue
            for line in ax.get_lines():
                xy = np.asarray(line.get_xydata(), float)
                xy = xy[np.isfinite(xy).all(axis=1)]
                if len(xy) < 2:
                    continue
                d = ax.transData.transform(xy)
                inside = ((d[:, 0] > box.x0) & (d[:, 0] < box.x1) & (d[:, 1] > box.y0)
                          & (d[:, 1] < box.y1)).mean()
                assert inside <= max_share, (f"legend {[t.get_text() for t in leg.get_texts()]}"
                                             f" covers {inside:.1%} of a line in "
                                             f"{ax.get_title(loc='left') or ax.get_title()!r}")


def legend_entries(fig):
    (leg,) = fig.legends
    return [t.get_text() for t in leg.get_texts()], leg


def _colour(handle):
    getter = getattr(handle, "get_color", None) or handle.get_facecolor
    c = getter()
    return to_hex(c[0] if np.ndim(c) == 2 else c)


def test_figure_11(files, captured, tmp_path):
    from uuvgen.plot.render import render

    assert render(files["eval"], tmp_path / "f11.png")["kind"] == "evaluation"
    (fig,) = captured
    check_letters(fig, 5)
    check_labels(fig)
    check_legends_clear(fig)
    labels, leg = legend_entries(fig)
    assert labels[:3] == ["reference", "laav", "psins"]
    colours = [_colour(h) for h in leg.legend_handles[:3]]
    assert colours == [style.REFERENCE.lower(), style.BLUE.lower(), style.VERMILLION.lower()]
    # the heading panel is the error, wrapped: near 0 (the reference 3 deg off), never a turn
    heading = next(a for a in _axes(fig) if a.get_ylabel().startswith("heading error"))
    ys = np.concatenate([np.asarray(line.get_ydata(), float) for line in heading.get_lines()])
    ys = ys[np.isfinite(ys)]
    assert np.abs(ys).max() < 20.0
    assert heading.get_ylim()[1] - heading.get_ylim()[0] < 60.0   # the +-5 deg band is visible
    # drawn in the legend's order: the reference at the bottom, then LAAV, then PSINS, the
    # later candidate more transparent (it must not hide the earlier ones)
    lines = {ln.get_label(): ln for ln in heading.get_lines()}
    assert lines["reference"].get_zorder() < lines["laav"].get_zorder() < lines["psins"].get_zorder()
    assert lines["psins"].get_alpha() < lines["laav"].get_alpha() < 1.0


def test_errors_figure(files, captured, tmp_path):
    from uuvgen.plot.render import render

    render(files["eval"], tmp_path / "err.png", kind="errors")
    (fig,) = captured
    check_letters(fig, len([a for a in _axes(fig)]))
    check_labels(fig)
    check_legends_clear(fig)
    labels, _ = legend_entries(fig)
    assert labels.index("laav") < labels.index("psins")


@pytest.mark.parametrize(("kind", "panels", "legend"), [
    ("imu", 2, ["measured x", "measured y", "measured z", "error-free"]),
    ("avp", 2, None),
    ("position", 2, ["path", "start", "end"]),
])
def test_trajectory_figures(files, captured, tmp_path, kind, panels, legend):
    from uuvgen.plot.render import render

    render(files["laav"], tmp_path / f"{kind}.png", kind=kind)
    (fig,) = captured
    check_letters(fig, panels)
    check_labels(fig)
    check_legends_clear(fig)
    if legend is not None:
        assert legend_entries(fig)[0] == legend
    if kind == "avp":   # heading in [0, 360), the stored convention, no line across a wrap
        ax = next(a for a in _axes(fig) if a.get_ylabel().startswith("heading"))
        y = np.asarray(ax.get_lines()[0].get_ydata(), float)
        y = y[np.isfinite(y)]
        assert y.min() >= 0.0 and y.max() < 360.0 and ax.get_ylim() == (0.0, 360.0)
        assert np.isnan(np.asarray(ax.get_lines()[0].get_ydata(), float)).any()  # it wraps
    if kind == "position":   # the 3-D labels clear of the tick labels
        ax3 = next(a for a in _axes(fig) if a.name == "3d")
        assert ax3.yaxis.labelpad >= 10 and ax3.xaxis.labelpad >= 8


def test_allan_figure(files, captured, tmp_path):
    from uuvgen.plot.render import render

    render(files["laav"], tmp_path / "allan.png", kind="allan")
    (fig,) = captured
    check_letters(fig, 2)
    check_labels(fig)
    check_legends_clear(fig)


def test_identification_figure(captured, tmp_path):
    from uuvgen.plot.identify import plot_fits

    t = np.arange(0.0, 200.0)
    fits = {ch: {"t": t, "measured": np.sin(t / 20) + 1.5, "model": np.sin(t / 20) + 1.45,
                 "unit": (t // 50).astype(int), "units": {"start_s": np.array([0, 50, 100, 150.0])}}
            for ch in ("speed", "yaw", "roll", "pitch")}
    plot_fits(fits, tmp_path / "f7.png", rmse={"speed": 0.05}, title="trial")
    (fig,) = captured
    check_letters(fig, 4)
    check_labels(fig)
    check_legends_clear(fig)
    assert legend_entries(fig)[0] == ["trial", "model", "unit onset"]


def test_segments_figure(captured, tmp_path):
    from helpers import segment_synth  # noqa: F401  (the synthetic trial helpers)

    from uuvgen.plot.segments import plot_segments
    from uuvgen.segment import SegmentSet  # noqa: F401

    pytest.importorskip("uuvgen.segment")
    seg = _toy_segments()
    t = np.arange(0.0, 300.0)
    signals = {"t": t, "speed": np.where(t < 100, 1.0, 2.0), "north": t * 1.5,
               "east": np.where(t < 150, 0.0, (t - 150) * 1.2), "depth": 10 + 0.01 * t}
    plot_segments(seg, signals, tmp_path / "f45.png", title="trialG")
    (fig,) = captured
    check_letters(fig, 3)
    check_labels(fig)
    assert fig.get_suptitle().startswith("Figures 4 and 5") and "trialG" in fig.get_suptitle()
    plan = next(a for a in _axes(fig) if a.get_title().startswith("(b)"))
    assert "start" in [t.get_text() for t in plan.get_legend().get_texts()]


def _toy_segments():
    from types import SimpleNamespace as S

    def seg(a, b, label):
        return S(start_s=a, end_s=b, label=label)

    return S(speed=[seg(0, 100, "constant"), seg(100, 120, "accelerating"), seg(120, 299, "constant")],
             change_points_s=[100.0, 120.0],
             horizontal=[seg(0, 150, "straight"), seg(150, 299, "turn_starboard")],
             vertical=[seg(0, 299, "dive")])
