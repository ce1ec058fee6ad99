"""Figures: each kind renders to a non-trivial PNG (size, several colours), not its pixels;
the Allan deviation behind the figure is right; wrong kinds and paths are one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from helpers import DATA, TABLE2, VEHICLES, write_yaml

pytest.importorskip("matplotlib")

SEGMENTS = [{"duration": "40 s", "speed": "2 m/s"}, {"duration": "60 s", "rudder": "15 deg"},
            {"duration": "50 s", "stern": "-10 deg"}, {"duration": "50 s", "rudder": "-20 deg"}]


def _trajectory(tmp, name, imu=VEHICLES / "imu" / "mems.yaml", model="laav", rate="10 Hz"):
    from uuvgen.generate import generate, load_inputs
    from uuvgen.io.artefact import write_trajectory

    veh = write_yaml(tmp / f"{name}.vehicle.yaml", TABLE2)
    m = {"schema_version": 1, "name": name, "vehicle": veh.name, "rate": rate, "seed": 1,
         "start": {"lat": "30.6 deg", "lon": "120.2 deg", "depth": "10 m", "heading": "45 deg",
                   "speed": "0 m/s"}, "segments": SEGMENTS}
    if imu is not None:
        m["imu"] = str(imu)
    traj = generate(load_inputs(write_yaml(tmp / f"{name}.yaml", m)), model=model)
    return write_trajectory(tmp / f"{name}.h5", traj), traj


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("plot")


@pytest.fixture(scope="module")
def run(work):
    return _trajectory(work, "run")


@pytest.fixture(scope="module")
def evaluation(work, run):
    """laav and psins renderings of a mission scored against the laav one with a turn-on
    heading offset (a stand-in reference): an evaluation artefact with its files."""
    from uuvgen.evaluate import evaluate
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.evaluation import write_evaluation

    psins_path, _ = _trajectory(work, "psins", model="psins")
    ref = read_trajectory(run[0])
    ref.nav.att[:, 2] = np.mod(ref.nav.att[:, 2] + np.radians(3), 2 * np.pi)
    ref.nav.depth = ref.nav.depth + 1.0
    from uuvgen.io.artefact import write_trajectory

    ref_path = write_trajectory(work / "ref.h5", ref)
    cands = [read_trajectory(run[0]), read_trajectory(psins_path)]
    res = evaluate(ref, cands, ["laav", "psins"], rates=True, reference_source=str(ref_path),
                   sources=[str(run[0]), str(psins_path)])
    out = write_evaluation(work / "eval.h5", res.t, res.error_arrays(), res.names,
                           res.to_dict(), res.thresholds.as_si())
    return out


def check_png(path, min_colours=6, min_bytes=20_000):
    """A real figure: a PNG of some size with several distinct colours."""
    import matplotlib.image as mpimg

    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > min_bytes
    img = mpimg.imread(path)
    assert img.shape[0] > 300 and img.shape[1] > 300
    rgb = np.round(img[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    colours, counts = np.unique(rgb, axis=0, return_counts=True)
    # colours covering at least 50 pixels each: lines and fills, not antialiasing dust
    assert (counts >= 50).sum() >= min_colours, (counts >= 50).sum()


DPI = 60  # small images draw faster; the checks are about content, not resolution


@pytest.mark.parametrize("kind", ["auto", "imu", "avp", "position", "allan"])
def test_trajectory_figures(run, work, kind):
    import matplotlib.image as mpimg

    from uuvgen.plot.render import render

    out = work / f"traj-{kind}.png"
    info = render(run[0], out, kind, dpi=DPI)
    assert info["artefact"] == "trajectory"
    check_png(out)
    if kind == "auto":   # the default: Figures 8, 9 and 10 one above the other
        assert info["kind"] == "trajectory"
        h, w = mpimg.imread(out).shape[:2]
        assert h > 1.5 * w


def test_kind_aliases_and_mismatches():
    from uuvgen.errors import UsageError
    from uuvgen.plot.render import resolve_kind

    assert resolve_kind("fig9", "trajectory", "x.h5") == "avp"
    assert resolve_kind("FIG11", "evaluation", "x.h5") == "evaluation"
    assert resolve_kind(None, "segments", "x.h5") == "segments"
    with pytest.raises(UsageError, match="needs a trajectory artefact; x.h5 is an evaluation"):
        resolve_kind("allan", "evaluation", "x.h5")


def test_evaluation_figure_with_bands_and_fallback(evaluation, work):
    from uuvgen.plot.evaluation import find_trajectories
    from uuvgen.plot.render import render

    out = work / "fig11.png"
    assert render(evaluation, out, dpi=DPI)["kind"] == "evaluation"
    check_png(out, min_colours=8)
    out2 = work / "errors.png"
    assert render(evaluation, out2, "errors", dpi=DPI)["kind"] == "errors"
    check_png(out2)
    # the trajectories gone: the errors figure, not an error
    from uuvgen.io.evaluation import read_evaluation

    ev = read_evaluation(evaluation)
    assert find_trajectories(evaluation, ev) is not None
    (work / "psins.h5").rename(work / "psins-moved.h5")
    try:
        assert find_trajectories(evaluation, ev) is None
        assert render(evaluation, work / "fallback.png", dpi=30)["kind"] == "errors"
        given = [str(work / "run.h5"), str(work / "psins-moved.h5")]
        assert render(evaluation, work / "given.png", candidates=given, dpi=30)["kind"] \
            == "evaluation"
    finally:
        (work / "psins-moved.h5").rename(work / "psins.h5")


def test_allan_deviation_matches_allantools_and_the_spec(run):
    allantools = pytest.importorskip("allantools")
    from uuvgen.io.export import imu_spec
    from uuvgen.plot.allan import allan_deviation, imu_errors, spec_curves

    traj = run[1]
    eg, ea, dt = imu_errors(traj)
    tau, ad = allan_deviation(eg, dt)
    t2, ad2, _, _ = allantools.oadev(eg[:, 0] / dt, rate=1 / dt, data_type="freq", taus=tau)
    assert np.allclose(tau, t2) and np.allclose(ad[:, 0], ad2, rtol=1e-10)
    spec = imu_spec(traj)
    lines = spec_curves(spec.gyro, tau)
    white = lines["white noise N/sqrt(tau)"]
    # at the shortest averaging time the error is the white noise: within 10 %
    assert np.allclose(ad[0], white[0], rtol=0.1)
    assert np.allclose(lines["bias instability B"], spec.gyro.bias_instability)
    total = lines["model total"]
    assert np.all(total >= white - 1e-30)


def test_thin_keeps_the_envelope():
    from uuvgen.plot.trajectory import thin

    rng = np.random.default_rng(0)
    t = np.arange(100_000.0)
    y = rng.normal(size=t.size)
    tt, yy = thin(t, y, envelope=True, n=1000)
    assert len(tt) <= 2000 and yy.max() == y.max() and yy.min() == y.min()
    assert np.all(np.diff(tt) >= 0)


def test_segments_dispatch(work):
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.segments import trial_identity, write_segments
    from uuvgen.io.trial_csv import read_trial_csv
    from uuvgen.plot.render import render
    from uuvgen.segment import TrialSegmenter

    src = DATA / "remus100_trialG_1hz.csv"
    if not src.is_file():
        pytest.skip("trial logs not available")
    from uuvgen.io.artefact import write_trajectory

    trial_path = work / "trial.h5"
    write_trajectory(trial_path, read_trial_csv(src, stern_sign=-1)[0])
    traj = read_trajectory(trial_path)
    seg = TrialSegmenter(t_to=1500.0, trial_name=str(trial_path)).fit(traj)
    res = seg.segments_
    res.source = trial_identity(trial_path, traj)
    write_segments(work / "seg.h5", res)
    out = work / "fig45.png"
    assert render(work / "seg.h5", out, dpi=DPI)["kind"] == "segments"
    check_png(out)


def test_identification_artefact_dispatches_to_figure_7(work):
    """`plot` hands identification reports to uuvgen.plot.identify (Figure 7); a report with
    no fits in it is refused with a one-line error, not drawn empty."""
    from uuvgen.errors import UuvgenError
    from uuvgen.io.artefact import create_artefact
    from uuvgen.plot.render import render

    path = work / "ident-empty.h5"
    with create_artefact(path, "identification", {}, force=True):
        pass
    with pytest.raises(UuvgenError):
        render(path, work / "ident.png")
    assert not (work / "ident.png").exists()


def uuvgen(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd)


def test_cli_plot_and_errors(run, evaluation, work):
    out = work / "cli.png"
    r = uuvgen("plot", run[0], "-o", out, "--kind", "avp", "--json", "--dpi", DPI)
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["kind"] == "avp" and info["bytes"] == out.stat().st_size
    check_png(out)
    no_imu = work / "noimu.h5"
    from uuvgen.io.artefact import read_trajectory, write_trajectory

    t = read_trajectory(run[0])
    t.imu = None
    write_trajectory(no_imu, t)
    cases = [
        (["plot", evaluation, "-o", work / "a.png", "--kind", "allan"], 2, "needs a trajectory"),
        (["plot", run[0], "-o", work / "a.png", "--kind", "fig11"], 2, "needs an evaluation"),
        (["plot", run[0], "-o", work / "a.png", "--kind", "nope"], 2, "unknown figure"),
        (["plot", run[0], "-o", work / "missing" / "a.png"], 2, "does not exist"),
        (["plot", run[0], "-o", work / "a.bmpx"], 2, "unknown image format"),
        (["plot", run[0], "-o", out], 2, "--force"),
        (["plot", no_imu, "-o", work / "a.png", "--kind", "allan"], 2, "no /imu"),
        (["plot", work / "nothing.h5", "-o", work / "a.png"], 3, "no such file"),
    ]
    for args, code, expected in cases:
        r = uuvgen(*args)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == code and len(lines) == 1 and expected in lines[0], (args, r.stderr)
    assert not (work / "a.png").exists()
