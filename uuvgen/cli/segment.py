"""``uuvgen segment``: a trial -> GPR speed change points, OPTICS plane segments, and the
mission plan they imply (an HDF5 ``segments`` artefact, optionally a plan YAML and a plot)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json, show_progress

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
50 % outside, kappa = 0.5); see the README, "segment", for the others.
"""


def register(app: typer.Typer) -> None:
    @app.command("segment", help=HELP, no_args_is_help=True)
    @guarded
    def segment_cmd(
        trial: Path = typer.Argument(..., help="Trial (a trajectory artefact, .h5)."),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Output segments artefact (HDF5)."),
        plan: Path | None = typer.Option(None, "--plan", help="Also write the inferred "
                                         "mission plan (YAML, no vehicle)."),
        t_from: str | None = typer.Option(None, "--from", help="Window start, s (default: "
                                          "trial start)."),
        t_to: str | None = typer.Option(None, "--to", help="Window end, s (default: trial end)."),
        as_json: bool = typer.Option(False, "--json", help="Print the segments as JSON on "
                                     "stdout."),
        commands: bool = typer.Option(False, "--commands", help="Plan rudder/stern from the "
                                      "trial's logged commands instead of yaw-rate/pitch "
                                      "targets."),
        vehicle: Path | None = typer.Option(
            None, "--vehicle", help="With --plan: re-estimate the plan's yaw-rate and pitch "
            "targets so this vehicle's own response reproduces the trial (lag compensation; "
            "see README, identify)."),
        plot: Path | None = typer.Option(None, "--plot", help="Draw Figures 4 and 5 "
                                         "(speed with change points; projections coloured "
                                         "by segment) to this image."),
        force: bool = typer.Option(False, "--force", help="Overwrite existing outputs."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
        yaw_targets: str = typer.Option("mean", "--yaw-targets", help="Plan yaw-rate "
                                        "targets: mean (whole segment: its heading change) "
                                        "or steady (after the transient)."),
        pitch_targets: str = typer.Option("mean", "--pitch-targets", help="Plan pitch "
                                          "targets: mean or steady."),
        steady_fraction: float = typer.Option(0.5, "--steady-fraction", help="Share of a "
                                              "segment, at its end, averaged for its steady "
                                              "value."),
        speed_source: str = typer.Option("auto", "--speed-source", help="auto, u (body "
                                         "surge) or vel_n (norm of NED velocity)."),
        yaw_source: str = typer.Option("auto", "--yaw-source", help="auto, rate (body "
                                       "rates) or heading (derivative of heading)."),
        gpr_window: str = typer.Option("30", "--gpr-window", help="GPR sliding window, s."),
        gpr_predict: str = typer.Option("10", "--gpr-predict", help="GPR prediction window, s."),
        gpr_length: str = typer.Option("80", "--gpr-length-scale", help="Kernel length scale "
                                       "l, s (Eq. 35)."),
        gpr_signal: float = typer.Option(1.0, "--gpr-signal-var", help="Kernel signal "
                                         "variance sf^2 of the normalised speed (Eq. 35)."),
        gpr_noise: float = typer.Option(0.15, "--gpr-noise", help="Kernel noise sn of the "
                                        "normalised speed (sn^2 in Eq. 35)."),
        confidence: float = typer.Option(0.92, "--confidence", help="Confidence interval "
                                         "(paper: 0.92)."),
        outside: float = typer.Option(0.5, "--outside-fraction", help="Share of the "
                                      "prediction window outside the interval that makes a "
                                      "change point (paper: 0.5)."),
        min_segment: str = typer.Option("20", "--min-segment", help="Minimum speed segment "
                                        "(change-point screening), s."),
        kappa: float = typer.Option(0.5, "--kappa", help="Eq. 36: sigma_th = kappa sigma_A "
                                    "(paper: 0.5)."),
        accel_smooth: str = typer.Option("10", "--accel-smooth", help="Span of the smoothed "
                                         "acceleration, s."),
        no_split: bool = typer.Option(False, "--no-split-settling", help="Do not cut a speed "
                                      "segment where its transient settles (paper as "
                                      "printed)."),
        smooth: str = typer.Option("5", "--smooth", help="Span of the smoothed heading rate "
                                   "and pitch, s."),
        plane_window: str = typer.Option("20", "--plane-window", help="Longest fixed window "
                                         "between turning points, s."),
        yaw_threshold: str = typer.Option("0.02", "--yaw-threshold", help="Floor of the "
                                          "straight/turn threshold, deg/s."),
        pitch_threshold: str = typer.Option("0.03", "--pitch-threshold", help="Floor of the "
                                            "level/dive-climb threshold, deg."),
        plane_kappa: float = typer.Option(0.2, "--plane-kappa", help="Plane threshold = "
                                          "max(floor, plane_kappa x std of the feature)."),
        min_samples: int = typer.Option(5, "--optics-min-samples", help="OPTICS min_samples."),
        eps: float = typer.Option(0.5, "--optics-eps", help="OPTICS cluster extraction "
                                  "radius, in thresholds."),
        min_plane: str = typer.Option("10", "--min-plane-segment", help="Shortest plane "
                                      "segment, s."),
        transient: str = typer.Option("30", "--transient", help="Longest run absorbed as a "
                                      "pass-through transition, s."),
        no_refine: bool = typer.Option(False, "--no-refine", help="Keep plane boundaries "
                                       "where the labels change (no onset refinement)."),
        plan_merge: str = typer.Option("0", "--plan-merge", help="Plan: drop a boundary "
                                       "closer than this to the previous one, s."),
    ) -> None:
        import math

        from uuvgen.errors import UsageError
        from uuvgen.io.artefact import atomic_path, check_output_path, read_trajectory
        from uuvgen.io.segments import trial_identity, write_segments
        from uuvgen.segment import SpeedChangePoints, TrialSegmenter, infer_plan, plan_to_yaml
        from uuvgen.segment.segmenter import default_horizontal, default_vertical

        if output is None and plan is None and not as_json and plot is None:
            raise UsageError("nothing to write: give -o/--output, --plan, --plot or --json")
        for opt, value in (("--yaw-targets", yaw_targets), ("--pitch-targets", pitch_targets)):
            if value not in ("steady", "mean"):
                raise UsageError(f"{opt}: expected mean or steady (got {value!r})")
        outs = [p for p in (output, plan, plot) if p is not None]
        if len({p.resolve() for p in outs}) != len(outs):
            raise UsageError("-o, --plan and --plot must name different files")
        for p in outs:
            check_output_path(p, force)

        q = cli_quantity
        speed = SpeedChangePoints(
            window_s=q(gpr_window, "s", "--gpr-window"),
            predict_s=q(gpr_predict, "s", "--gpr-predict"),
            length_scale_s=q(gpr_length, "s", "--gpr-length-scale"),
            signal_var=gpr_signal, noise_std=gpr_noise, confidence=confidence,
            outside_fraction=outside, min_segment_s=q(min_segment, "s", "--min-segment"),
            kappa=kappa, accel_smooth_s=q(accel_smooth, "s", "--accel-smooth"),
            split_settling=not no_split)
        plane_kw = dict(window_s=q(plane_window, "s", "--plane-window"), kappa=plane_kappa,
                        min_samples=min_samples, eps=eps,
                        min_segment_s=q(min_plane, "s", "--min-plane-segment"),
                        transient_s=q(transient, "s", "--transient"), refine=not no_refine)
        horizontal = default_horizontal(
            threshold=q(yaw_threshold, "rad/s", "--yaw-threshold")
            if _has_unit(yaw_threshold) else math.radians(float(yaw_threshold)), **plane_kw)
        vertical = default_vertical(
            threshold=q(pitch_threshold, "rad", "--pitch-threshold")
            if _has_unit(pitch_threshold) else math.radians(float(pitch_threshold)),
            **plane_kw)

        traj = read_trajectory(trial)
        seg = TrialSegmenter(
            t_from=q(t_from, "s", "--from"), t_to=q(t_to, "s", "--to"),
            speed_source=speed_source, yaw_source=yaw_source,
            smooth_s=q(smooth, "s", "--smooth"), steady_fraction=steady_fraction,
            speed=speed, horizontal=horizontal, vertical=vertical, trial_name=str(trial),
        )
        if show_progress() and len(traj.nav.t) > 20_000:  # e.g. a 10 Hz trial
            from rich.progress import Progress

            with Progress(console=console(stderr=True), transient=True) as bar:
                task = bar.add_task("segmenting", total=3)
                seg.fit(traj, progress=lambda done, total, stage: bar.update(
                    task, completed=done, description=stage))
        else:
            seg.fit(traj)
        result = seg.segments_
        result.source = trial_identity(trial, traj)

        plan_dict = None
        if plan is not None:
            plan_dict = infer_plan(result, traj, commands=commands, yaw_targets=yaw_targets,
                                   pitch_targets=pitch_targets,
                                   merge_s=q(plan_merge, "s", "--plan-merge"))
            if vehicle is not None:
                if commands:
                    raise UsageError("--vehicle: retargets yaw-rate/pitch plans; not with --commands")
                from uuvgen.config.loader import load
                from uuvgen.config.vehicle import Vehicle
                from uuvgen.identify.targets import retarget_plan

                plan_dict = retarget_plan(plan_dict, traj, load(Vehicle, vehicle)[0])
        elif vehicle is not None:
            raise UsageError("--vehicle: only with --plan")
        from uuvgen.io.publish import publishing

        with publishing(force=force):  # all outputs or none
            if output is not None:
                write_segments(output, result, force=force)
            if plan is not None:
                w0, w1 = result.window_s
                header = (f"Mission plan inferred by `uuvgen segment` from {trial}, window "
                          f"{w0:g}..{w1:g} s.\nNo vehicle: run `uuvgen generate {plan.name} "
                          "--vehicle vehicle.yaml` to re-create the trial's manoeuvres.")
                with atomic_path(plan) as tmp:
                    tmp.write_text(plan_to_yaml(plan_dict, header=header))
            if plot is not None:
                from uuvgen.plot.segments import plot_segments

                fmt = plot.suffix.lstrip(".") or "png"
                with atomic_path(plot) as tmp:
                    plot_segments(result, seg.signals_, tmp, title=str(trial), fmt=fmt)
        if as_json:
            print_json(result.to_json())
        elif not quiet:
            _print_summary(result, output, plan, plot, len(plan_dict["segments"])
                           if plan_dict else None)


def _has_unit(text: str) -> bool:
    return any(c.isalpha() for c in str(text).replace("e", "").replace("E", ""))


def _print_summary(result, output, plan, plot, n_plan) -> None:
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
        t.add_row("[bold]plan[/bold]", f"{plan} ({n_plan} segments)")
    if plot is not None:
        t.add_row("[bold]plot[/bold]", str(plot))
    console(stderr=True).print(t)
