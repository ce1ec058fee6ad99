"""``uuvgen identify``: a trial -> the LAAV parameters of its vehicle (paper Sec. 3.2,
Table 2), written as a vehicle file that ``generate`` reads, with an optional fit report
(an HDF5 ``identification`` artefact) and Figure 7."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json

HELP = """Identify the LAAV parameters of the vehicle that made a trial (paper Sec. 3.2).

Cuts the window into motion segments (or takes --segments), fits each channel over its
segments with DIGA (Table 1), polishes by least squares, and writes a vehicle file for
`uuvgen generate`, with the identified values, their units, the fit RMSE per channel and
the provenance. Prints the identified Table 2.

Examples:

  uuvgen identify trial.h5                       # writes trial.vehicle.yaml beside it

  uuvgen identify trial.h5 --to 2000 -o vehicle.yaml --report identify.h5

  uuvgen identify trial.h5 --segments segments.h5 -o vehicle.yaml --plot fits.png

  uuvgen identify trial.h5 --to 2000 --optimizer de --no-polish --json

  uuvgen identify trial.h5 --to 2000 --compare   # DIGA vs differential evolution

Without logged rudder / stern-plane commands the gains are kept from --prior (default:
the paper's Table 2 vehicle) and the dynamics are fitted against each segment's steady
target; the output and the file say so.

Guide: docs/guide/identify.md (the manual's "identify" page; make docs builds it).
"""


def register(app: typer.Typer) -> None:
    @app.command("identify", help=HELP, no_args_is_help=True)
    @guarded
    def identify_cmd(
        trial: Path = typer.Argument(..., help="Trial (a trajectory artefact, .h5)."),
        output: Path | None = typer.Option(None, "-o", "--output", help="Vehicle YAML to "
                                           "write (default: <trial stem>.vehicle.yaml beside "
                                           "the trial)."),
        segments: Path | None = typer.Option(None, "--segments", help="Segments artefact "
                                             "(uuvgen segment -o); default: segment the "
                                             "window here."),
        t_from: str | None = typer.Option(None, "--from", help="Window start, s."),
        t_to: str | None = typer.Option(None, "--to", help="Window end, s."),
        report: Path | None = typer.Option(None, "--report", help="Also write the fit "
                                           "report (HDF5 identification artefact)."),
        plot: Path | None = typer.Option(None, "--plot", help="Draw Figure 7 (trial vs fit: "
                                         "speed, yaw rate, roll, pitch) to this image."),
        seed: int = typer.Option(0, "--seed", help="Optimiser seed."),
        optimizer: str = typer.Option("diga", "--optimizer", help="diga (paper, Table 1) or "
                                      "de (scipy differential evolution)."),
        polish: bool = typer.Option(True, "--polish/--no-polish", help="Refine the global "
                                    "optimum by scipy least_squares."),
        compare: bool = typer.Option(False, "--compare", help="Also run the other optimiser "
                                     "and print the RMSE of each (global and polished)."),
        prior: Path | None = typer.Option(None, "--prior", help="Vehicle whose values are "
                                          "kept where the trial cannot identify them "
                                          "(default: the paper's Table 2)."),
        no_commands: bool = typer.Option(False, "--no-commands", help="Ignore logged "
                                         "commands (identify the dynamics only)."),
        channels: str = typer.Option("speed,yaw,pitch,roll", "--channels", help="Channels "
                                     "to identify, comma-separated; the others keep the "
                                     "prior."),
        sway_heave: bool = typer.Option(False, "--sway-heave", help="Also identify the sway "
                                        "and heave coefficients x_p, k_w (both of --sway, "
                                        "--heave)."),
        sway: bool = typer.Option(False, "--sway/--no-sway", help="Identify the sway's pivot "
                                  "point x_p (v = -x_p r) from the logged v, or the track."),
        heave: bool | None = typer.Option(None, "--heave/--no-heave", help="Identify the "
                                          "heave k_w (w = k_w u theta) from the logged w, or "
                                          "the track and depth [default: where the window "
                                          "determines it]."),
        zero: bool = typer.Option(False, "--zero/--no-zero", help="Also identify Eq. 19's "
                                  "yaw zero T3 (r = x + T3 x')."),
        population: int = typer.Option(50, "--population", help="DIGA population (Table 1: "
                                       "50)."),
        generations: int = typer.Option(200, "--generations", help="Generations (Table 1: "
                                        "200)."),
        crossover: float = typer.Option(0.85, "--crossover", help="Base crossover rate "
                                        "(Table 1: 0.85)."),
        mutation: float = typer.Option(0.08, "--mutation", help="Base mutation rate "
                                       "(Table 1: 0.08)."),
        vaccine: float = typer.Option(0.3, "--vaccine", help="Vaccine extraction ratio "
                                      "(Table 1: 0.3)."),
        as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON on "
                                     "stdout."),
        force: bool = typer.Option(False, "--force", help="Overwrite existing outputs."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        opts = dict(locals())
        if output is None:
            output = trial.parent / f"{trial.stem}.vehicle.yaml"
        _check_outputs(output, report, plot, force)
        prior_vehicle, traj, segset, ident_src = _read_inputs(trial, segments, prior, quiet)
        fit_args = {"trial_name": str(trial), "source": ident_src}
        ident = _run(_identifier(opts, optimizer, prior_vehicle), traj, segset, quiet, fit_args)
        other = _run(_identifier(opts, "de" if optimizer == "diga" else "diga", prior_vehicle),
                     traj, segset, quiet, fit_args) if compare else None
        _publish(ident, trial, output, report, plot, force)
        summary = _summary(ident, other, output, report)
        if as_json:
            from uuvgen.io.identification import jsonable

            print_json(jsonable(summary))
        elif not quiet:
            _print(ident.result_, None if other is None else other.result_, output, report,
                   plot)


def _check_outputs(output: Path, report: Path | None, plot: Path | None, force: bool) -> None:
    """The output files are distinct, and new unless ``force``."""
    from uuvgen.errors import UsageError
    from uuvgen.io.artefact import check_output_path

    outs = [p for p in (output, report, plot) if p is not None]
    if len({p.resolve() for p in outs}) != len(outs):
        raise UsageError("-o, --report and --plot must name different files")
    for p in outs:
        check_output_path(p, force)


def _read_inputs(trial: Path, segments: Path | None, prior: Path | None, quiet: bool
                 ) -> tuple[Any, Any, Any, dict]:
    """(prior vehicle or None, the trial, its segments or None, the trial's identity); warns
    on stderr when the segments were made from another file."""
    from uuvgen.config.loader import load
    from uuvgen.config.vehicle import Vehicle
    from uuvgen.io.artefact import read_trajectory
    from uuvgen.io.segments import read_segments, trial_identity

    prior_vehicle = load(Vehicle, prior)[0] if prior is not None else None
    traj = read_trajectory(trial)
    segset = read_segments(segments) if segments is not None else None
    ident_src = trial_identity(trial, traj)
    if segset is not None:
        sha = segset.source.get("sha256")
        if sha and sha != ident_src["sha256"] and not quiet:
            sys.stderr.write(f"uuvgen: warning: {segments} was made from another file "
                             f"({segset.source.get('path', '?')}), not {trial}\n")
    return prior_vehicle, traj, segset, ident_src


def _identifier(o: dict[str, Any], optimizer: str, prior_vehicle: Any) -> Any:
    """The ``LaavIdentifier`` the options describe, with ``optimizer``."""
    from uuvgen.identify import LaavIdentifier

    chans = tuple(c.strip() for c in o["channels"].split(",") if c.strip())
    return LaavIdentifier(
        t_from=cli_quantity(o["t_from"], "s", "--from"), t_to=cli_quantity(o["t_to"], "s", "--to"),
        optimizer=optimizer, polish=o["polish"], seed=o["seed"], population=o["population"],
        generations=o["generations"], crossover=o["crossover"], mutation=o["mutation"],
        vaccine=o["vaccine"], prior=prior_vehicle,
        use_commands=False if o["no_commands"] else "auto", channels=chans,
        sway_heave=o["sway_heave"], sway=o["sway"],
        heave="auto" if o["heave"] is None else o["heave"], zero=o["zero"])


def _publish(ident: Any, trial: Path, output: Path, report: Path | None, plot: Path | None,
             force: bool) -> None:
    """The vehicle file (checked as ``generate`` will read it), the fit report and Figure 7:
    all of them or none."""
    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle
    from uuvgen.identify.report import vehicle_yaml
    from uuvgen.io.artefact import atomic_path
    from uuvgen.io.publish import publishing

    vehicle = ident.vehicle_
    validate(Vehicle, vehicle, str(output))  # what generate will read
    text = vehicle_yaml(vehicle, ident.result_, str(trial))
    with publishing(force=force):  # all outputs or none
        with atomic_path(output) as tmp:
            tmp.write_text(text, encoding="utf-8")
        if report is not None:
            from uuvgen.io.identification import write_identification

            write_identification(report, ident.result_, vehicle_yaml=text, force=force)
        if plot is not None:
            from uuvgen.plot.identify import plot_fits

            fmt = plot.suffix.lstrip(".") or "png"
            t0, t1 = ident.window_
            with atomic_path(plot) as tmp:
                plot_fits(ident.fits_, tmp, rmse=ident.rmse_, fmt=fmt,
                          title=f"{trial}: identified LAAV model, window {t0:g}..{t1:g} s")


def _summary(ident: Any, other: Any, output: Path, report: Path | None) -> dict[str, Any]:
    """The summary of the fit (``--json``), with the comparison when ``other`` ran."""
    from uuvgen.identify.report import compare as compare_fits
    from uuvgen.identify.report import summary as summarize

    summary = summarize(ident.result_)
    summary["output"] = str(output)
    if report is not None:
        summary["report"] = str(report)
    if other is not None:
        summary["compare"] = compare_fits(ident.result_, other.result_)
    return summary


#: LaavIdentifier parameter -> the flag that sets it (library errors name parameters)
FLAGS = {"t_from": "--from", "t_to": "--to", "optimizer": "--optimizer", "seed": "--seed",
         "population": "--population", "generations": "--generations",
         "crossover": "--crossover", "mutation": "--mutation", "vaccine": "--vaccine",
         "channels": "--channels", "use_commands": "--no-commands", "polish": "--polish"}


def _run(ident, traj, segset, quiet: bool, fit_args: dict):
    from uuvgen.cli.common import show_progress as _sp
    from uuvgen.cli.flags import parameters

    with parameters(FLAGS):
        if quiet or not _sp():
            return ident.fit(traj, segset, **fit_args)
        return _fit_with_progress(ident, traj, segset, fit_args)


def _fit_with_progress(ident, traj, segset, fit_args: dict):
    from rich.progress import BarColumn, Progress, TaskID, TextColumn

    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"),
                  console=console(stderr=True), transient=True) as bar:
        tasks: dict[str, TaskID] = {}

        def cb(channel: str, g: int, total: int):
            if channel not in tasks:
                tasks[channel] = bar.add_task(f"{ident.optimizer} {channel}", total=total)
            bar.update(tasks[channel], completed=min(g, total), total=max(total, g))

        return ident.fit(traj, segset, progress=cb, **fit_args)


def _print(fit, other, output, report, plot) -> None:
    from rich.console import Console
    from rich.table import Table

    from uuvgen.identify.report import compare, table2_rows
    from uuvgen.model.params import SIGNALS

    out = console() if sys.stdout.isatty() else Console(width=120, highlight=False)
    t0, t1 = fit.window
    tab = Table(title=f"Identified LAAV parameters (Table 2), window {t0:g}..{t1:g} s",
                title_justify="left")
    for col in ("parameter", "meaning", "value", "unit", "std. error", "source"):
        tab.add_column(col, justify="right" if col in ("value", "std. error") else "left")
    for r in table2_rows(fit):
        se = "" if r["stderr"] is None else f"{r['stderr']:.3g}"
        tab.add_row(r["symbol"], r["meaning"], f"{r['value']:.5g}", r["unit"], se,
                    "identified" if r["identified"] else f"prior: {r['note']}")
    out.print(tab)
    rmse = Table(title="Fit RMSE per channel", title_justify="left")
    for col in ("channel", "signal", "global", "polished", "lower", "final"):
        rmse.add_column(col)
    for ch in fit.rmse:
        sig = SIGNALS[ch]
        st = fit.stages.get(ch, {})
        g = st.get("global")
        p = st.get("polish")
        f = st.get("final", fit.rmse[ch])
        rmse.add_row(ch, sig.name,
                     "" if g is None else f"{g * sig.factor:.4g} {sig.unit} ({st.get('method')})",
                     "" if p is None else f"{p * sig.factor:.4g} {sig.unit}",
                     str(st.get("best", "")),
                     f"{f * sig.factor:.4g} {sig.unit}" + (" (onsets refined)"
                                                           if st.get("onsets_refined") else ""))
    out.print(rmse)
    if other is not None:
        cmp = compare(fit, other)
        tab = Table(title="Optimisers compared (RMSE, display units)", title_justify="left")
        present = {k for row in cmp.values() for k in row if k != "lowest"}
        keys = [f"{o}{suffix}" for o in (fit.optimizer, other.optimizer)
                for suffix in ("", "+polish", " final") if f"{o}{suffix}" in present]
        tab.add_column("channel")
        for k in keys:
            tab.add_column(k, justify="right")
        tab.add_column("lowest")
        for ch, row in cmp.items():
            factor = SIGNALS[ch].factor
            tab.add_row(ch, *[("" if row.get(k) is None else f"{row[k] * factor:.5g}")
                              for k in keys], str(row.get("lowest")))
        out.print(tab)
    err = console(stderr=True)
    for note in fit.notes:
        err.print(f"note: {note}")
    written = [str(output)] + [str(p) for p in (report, plot) if p is not None]
    err.print(f"wrote {', '.join(written)}")
