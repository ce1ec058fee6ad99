"""``uuvgen segment``: a trial -> GPR speed change points, OPTICS plane segments, and the
mission plan they imply (an HDF5 ``segments`` artefact, optionally a plan YAML and a plot)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json, show_progress
from uuvgen.cli.flags import parameters
from uuvgen.errors import UsageError

HELP = """Cut a trial into motion segments (paper Sec. 3.1): speed change points by GPR,
straight/turn and level/dive/climb segments by OPTICS, and the mission plan they imply.

Examples:

  uuvgen segment trial.h5 -o segments.h5

  uuvgen segment trial.h5 -o segments.h5 --plan plan.yaml --from 0 --to 2000

  uuvgen segment trial.h5 --json > segments.json

  uuvgen segment trial.h5 -o segments.h5 --plan plan.yaml --commands --plot segments.png

  uuvgen generate plan.yaml --vehicle vehicle.yaml -o retrace.h5

Quantities may carry units ("0.05 deg/s", "2 min"); a bare number is in the unit named
in the option's help. Defaults are the paper's values where it gives one (92 % interval,
50 % outside, kappa = 0.5); the guide gives the others.

Guide: docs/guide/segment.md (the manual's "segment" page; make docs builds it).
"""


O = typer.Option

# Options of the three estimators: CLI parameter -> (estimator parameter, unit of a bare
# number or None for a plain number, flag). Quantities accept units ("2 min"); bare
# thresholds are in degrees, as their help says.
SPEED_OPTIONS = {
    "gpr_window": ("window_s", "s", "--gpr-window"),
    "gpr_predict": ("predict_s", "s", "--gpr-predict"),
    "gpr_length": ("length_scale_s", "s", "--gpr-length-scale"),
    "gpr_signal": ("signal_var", None, "--gpr-signal-var"),
    "gpr_noise": ("noise_std", None, "--gpr-noise"),
    "confidence": ("confidence", None, "--confidence"),
    "outside": ("outside_fraction", None, "--outside-fraction"),
    "min_segment": ("min_segment_s", "s", "--min-segment"),
    "kappa": ("kappa", None, "--kappa"),
    "accel_smooth": ("accel_smooth_s", "s", "--accel-smooth"),
}
PLANE_OPTIONS = {
    "plane_window": ("window_s", "s", "--plane-window"),
    "plane_kappa": ("kappa", None, "--plane-kappa"),
    "min_samples": ("min_samples", None, "--optics-min-samples"),
    "eps": ("eps", None, "--optics-eps"),
    "min_plane": ("min_segment_s", "s", "--min-plane-segment"),
    "transient": ("transient_s", "s", "--transient"),
}


def register(app: typer.Typer) -> None:
    @app.command("segment", help=HELP, no_args_is_help=True)
    @guarded
    def segment_cmd(
        trial: Path = typer.Argument(..., help="Trial (a trajectory artefact, .h5)."),
        output: Path | None = O(None, "-o", "--output", help="Output segments artefact (HDF5)."),
        plan: Path | None = O(None, "--plan", help="Also write the inferred mission plan (YAML, "
                              "no vehicle)."),
        t_from: str | None = O(None, "--from", help="Window start, s (default: trial start)."),
        t_to: str | None = O(None, "--to", help="Window end, s (default: trial end)."),
        as_json: bool = O(False, "--json", help="Print the segments as JSON on stdout."),
        commands: bool = O(False, "--commands", help="Plan rudder/stern from the trial's logged "
                           "commands instead of yaw-rate/pitch targets."),
        vehicle: Path | None = O(None, "--vehicle", help="With --plan: re-estimate the plan's "
                                 "speed settings, yaw-rate and pitch targets so this vehicle's "
                                 "own response reproduces the trial (lag compensation; see "
                                 "docs/guide/identify.md)."),
        plot: Path | None = O(None, "--plot", help="Draw Figures 4 and 5 (speed with change "
                              "points; projections coloured by segment) to this image."),
        force: bool = O(False, "--force", help="Overwrite existing outputs."),
        quiet: bool = O(False, "-q", "--quiet", help="Print nothing on success."),
        yaw_targets: str = O("mean", "--yaw-targets", help="Plan yaw-rate targets: mean (whole "
                             "segment: its heading change) or steady (after the transient)."),
        pitch_targets: str = O("mean", "--pitch-targets", help="Plan pitch targets: mean or "
                               "steady."),
        steady_fraction: float = O(0.5, "--steady-fraction", help="Share of a segment, at its "
                                   "end, averaged for its steady value."),
        speed_source: str = O("auto", "--speed-source", help="auto, u (body surge) or vel_n "
                              "(norm of NED velocity)."),
        yaw_source: str = O("auto", "--yaw-source", help="auto, rate (body rates) or heading "
                            "(derivative of heading)."),
        gpr_window: str = O("60", "--gpr-window", help="GPR sliding window, s."),
        gpr_predict: str = O("10", "--gpr-predict", help="GPR prediction window, s."),
        gpr_length: str = O("80", "--gpr-length-scale", help="Kernel length scale l, s (Eq. 35)."),
        gpr_signal: float = O(1.0, "--gpr-signal-var", help="Kernel signal variance sf^2 of the "
                              "normalised speed (Eq. 35)."),
        gpr_noise: float | None = O(None, "--gpr-noise", help="Kernel noise sn of the "
                                    "normalised speed (sn^2 in Eq. 35); default: estimated "
                                    "from the log (its white noise, at least 0.015 m/s)."),
        confidence: float = O(0.92, "--confidence", help="Confidence interval (paper: 0.92)."),
        outside: float = O(0.5, "--outside-fraction", help="Share of the prediction window "
                           "outside the interval that makes a change point (paper: 0.5)."),
        min_segment: str = O("20", "--min-segment", help="Minimum speed segment (change-point "
                             "screening), s."),
        kappa: float = O(0.5, "--kappa", help="Eq. 36: sigma_th = kappa sigma_A (paper: 0.5)."),
        accel_smooth: str = O("10", "--accel-smooth", help="Span of the smoothed acceleration, s."),
        no_split: bool = O(False, "--no-split-settling", help="Do not cut a speed segment where "
                           "its transient settles (paper as printed)."),
        smooth: str = O("5", "--smooth", help="Span of the smoothed heading rate and pitch, s."),
        plane_window: str = O("20", "--plane-window", help="Longest fixed window between "
                              "turning points, s."),
        yaw_threshold: str = O("0.02", "--yaw-threshold", help="Floor of the straight/turn "
                               "threshold, deg/s."),
        pitch_threshold: str = O("0.03", "--pitch-threshold", help="Floor of the "
                                 "level/dive-climb threshold, deg."),
        plane_kappa: float = O(0.2, "--plane-kappa", help="Plane threshold = max(floor, "
                               "plane_kappa x std of the feature)."),
        min_samples: int = O(5, "--optics-min-samples", help="OPTICS min_samples."),
        eps: float = O(0.5, "--optics-eps", help="OPTICS cluster extraction radius, in "
                       "thresholds."),
        min_plane: str = O("10", "--min-plane-segment", help="Shortest plane segment, s."),
        transient: str = O("30", "--transient", help="Longest run absorbed as a pass-through "
                           "transition, s."),
        no_refine: bool = O(False, "--no-refine", help="Keep plane boundaries where the labels "
                            "change (no onset refinement)."),
        plan_merge: str = O("0", "--plan-merge", help="Plan: drop a boundary closer than this "
                            "to the previous one, s."),
    ) -> None:
        opts = dict(locals())
        _check_outputs(output, plan, plot, as_json, force)
        _check_plan_options(opts)
        veh = _load_vehicle(vehicle)
        seg = _segmenter(opts)
        result, traj = _segment_trial(seg, trial)
        the_plan = _infer(result, traj, opts, veh) if plan is not None else None
        _write(result, seg.signals_, the_plan, opts)
        if as_json:
            doc = result.to_json()
            if the_plan is not None and the_plan.current is not None:
                doc["current"] = the_plan.current.to_json()   # the plan's estimate
            print_json(doc)
        elif not quiet:
            _print_summary(result, output, plan, plot, the_plan)


def _check_outputs(output: Path | None, plan: Path | None, plot: Path | None, as_json: bool,
                   force: bool) -> None:
    from uuvgen.io.artefact import check_output_path

    if output is None and plan is None and not as_json and plot is None:
        raise UsageError("nothing to write: give -o/--output, --plan, --plot or --json")
    outs = [p for p in (output, plan, plot) if p is not None]
    if len({p.resolve() for p in outs}) != len(outs):
        raise UsageError("-o, --plan and --plot must name different files")
    for p in outs:
        check_output_path(p, force)


def _check_plan_options(o: dict[str, Any]) -> None:
    from uuvgen.segment.plan import check_targets

    with parameters({"yaw_targets": "--yaw-targets", "pitch_targets": "--pitch-targets"}):
        check_targets("yaw_targets", o["yaw_targets"])
        check_targets("pitch_targets", o["pitch_targets"])
    if o["vehicle"] is not None and o["plan"] is None:
        raise UsageError("--vehicle: only with --plan")
    if o["vehicle"] is not None and o["commands"]:
        raise UsageError("--vehicle: retargets yaw-rate/pitch plans; not with --commands")


def _load_vehicle(path: Path | None) -> Any:
    if path is None:
        return None
    from uuvgen.config.loader import load
    from uuvgen.config.vehicle import Vehicle

    return load(Vehicle, path)[0]


def _quantities(o: dict[str, Any], table: dict[str, tuple[str, str | None, str]]) -> dict:
    """Estimator parameters from the options in ``table`` (quantities parsed, SI)."""
    return {name: (cli_quantity(o[key], unit, flag) if unit else o[key])
            for key, (name, unit, flag) in table.items()}


def _required(text: str, unit: str, flag: str) -> float:
    """A quantity option with a default (never None)."""
    value = cli_quantity(text, unit, flag)
    if value is None:  # typer gives the default string; None only from a library caller
        raise UsageError(f"{flag}: a value is required")
    return value


def _threshold(text: str, unit: str, flag: str) -> float | None:
    """A plane threshold: a bare number in degrees (deg/s), or any angle (rate) with units;
    returned in rad (rad/s)."""
    value = cli_quantity(text, unit, flag)
    return None if value is None else math.radians(value)


def _segmenter(o: dict[str, Any]) -> Any:
    """The ``TrialSegmenter`` the options describe (quantities parsed, SI)."""
    from uuvgen.segment import SpeedChangePoints, TrialSegmenter
    from uuvgen.segment.segmenter import default_horizontal, default_vertical

    plane = dict(_quantities(o, PLANE_OPTIONS), refine=not o["no_refine"])
    q = cli_quantity
    return TrialSegmenter(
        t_from=q(o["t_from"], "s", "--from"), t_to=q(o["t_to"], "s", "--to"),
        speed_source=o["speed_source"], yaw_source=o["yaw_source"],
        smooth_s=_required(o["smooth"], "s", "--smooth"), steady_fraction=o["steady_fraction"],
        speed=SpeedChangePoints(**_quantities(o, SPEED_OPTIONS),
                                split_settling=not o["no_split"]),
        horizontal=default_horizontal(
            threshold=_threshold(o["yaw_threshold"], "deg/s", "--yaw-threshold"), **plane),
        vertical=default_vertical(
            threshold=_threshold(o["pitch_threshold"], "deg", "--pitch-threshold"), **plane),
        trial_name=str(o["trial"]),
    )


def _fit(seg: Any, traj: Any) -> None:
    """Fit, with a progress bar on a terminal for a long trial (e.g. 10 Hz)."""
    if show_progress() and len(traj.nav.t) > 20_000:
        from rich.progress import Progress

        with Progress(console=console(stderr=True), transient=True) as bar:
            task = bar.add_task("segmenting", total=3)
            seg.fit(traj, progress=lambda done, total, stage: bar.update(
                task, completed=done, description=stage))
    else:
        seg.fit(traj)


def _segment_trial(seg: Any, trial: Path) -> tuple[Any, Any]:
    """(the segments, the trajectory) of ``trial`` by the segmenter ``seg``; the segments
    record the trial's identity."""
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.segments import trial_identity

    traj = read_trajectory(trial)
    with parameters():
        _fit(seg, traj)
    result = seg.segments_
    result.source = trial_identity(trial, traj)
    return result, traj


def _infer(result: Any, traj: Any, o: dict[str, Any], vehicle: Any) -> Any:
    """The plan of the segments, retargeted for ``vehicle`` when one is given."""
    from uuvgen.segment import infer_plan

    plan = infer_plan(result, traj, commands=o["commands"], yaw_targets=o["yaw_targets"],
                      pitch_targets=o["pitch_targets"],
                      merge_s=_required(o["plan_merge"], "s", "--plan-merge"))
    if vehicle is None:
        return plan
    from uuvgen.identify.targets import retarget_plan

    return retarget_plan(plan, traj, vehicle)


def _write(result: Any, signals: dict, plan: Any, o: dict[str, Any]) -> None:
    """The segments artefact, the plan YAML and the figure the options ask for."""
    from uuvgen.io.artefact import atomic_path
    from uuvgen.io.publish import publishing
    from uuvgen.io.segments import write_segments
    from uuvgen.segment import plan_to_yaml

    trial = o["trial"]
    with publishing(force=o["force"]):  # all outputs or none
        if o["output"] is not None:
            write_segments(o["output"], result, force=o["force"])
        if plan is not None:
            w0, w1 = result.window_s
            header = (f"Mission plan inferred by `uuvgen segment` from {trial}, window "
                      f"{w0:g}..{w1:g} s.\nNo vehicle: run `uuvgen generate {o['plan'].name} "
                      "--vehicle vehicle.yaml` to re-create the trial's manoeuvres.")
            with atomic_path(o["plan"]) as tmp:
                tmp.write_text(plan_to_yaml(plan, header=header))
        if o["plot"] is not None:
            from uuvgen.plot.segments import plot_segments

            fmt = o["plot"].suffix.lstrip(".") or "png"
            with atomic_path(o["plot"]) as tmp:
                plot_segments(result, signals, tmp, title=str(trial), fmt=fmt)


def _print_summary(result: Any, output: Path | None, plan: Path | None, plot: Path | None,
                   the_plan: Any) -> None:
    """The summary, on stdout (as every command prints its result)."""
    from collections import Counter

    from rich.table import Table

    t = Table(show_header=False, box=None, pad_edge=False)
    w0, w1 = result.window_s
    t.add_row("[bold]window[/bold]", f"{w0:g} .. {w1:g} s ({result.rate_hz:g} Hz)")
    for name in ("speed", "horizontal", "vertical"):
        counts = Counter(s.label for s in result.channel(name))
        text = ", ".join(f"{n} {lab}" for lab, n in sorted(counts.items()))
        if name == "speed":
            text += f"; {len(result.change_points_s)} change points"
        t.add_row(f"[bold]{name}[/bold]", f"{len(result.channel(name))} segments: {text}")
    if output is not None:
        t.add_row("[bold]output[/bold]", str(output))
    if plan is not None:
        t.add_row("[bold]plan[/bold]", f"{plan} ({len(the_plan.mission.segments)} segments)")
        c = the_plan.current
        if c is not None:
            t.add_row("[bold]current[/bold]",
                      f"north {c.north:+.4f} +- {c.sigma_north:.4f}, east {c.east:+.4f} +- "
                      f"{c.sigma_east:.4f} m/s ({c.speed:.3f} m/s towards {c.towards_deg:.1f} deg; "
                      + ("in the plan)" if c.significant else "not significant: not in the plan)"))
            d = c.drift
            if d is not None:
                t.add_row("[bold]current drift[/bold]",
                          f"north {d.rate_north * 3600:+.4f} +- {d.sigma_rate_north * 3600:.4f}, east "
                          f"{d.rate_east * 3600:+.4f} +- {d.sigma_rate_east * 3600:.4f} m/s per hour ("
                          + ("in the plan as its trend)" if c.significant and d.significant
                             else "not significant: not in the plan)"))
    if plot is not None:
        t.add_row("[bold]plot[/bold]", str(plot))
    console().print(t)
