"""``uuvgen identify``: a trial -> the LAAV parameters of its vehicle (paper Sec. 3.2,
Table 2), written as a vehicle file that ``generate`` reads, with an optional fit report
(an HDF5 ``identification`` artefact) and Figure 7."""

from __future__ import annotations

import sys
from pathlib import Path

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
target; the output and the file say so. See the README, "identify".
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
        from uuvgen.config.loader import load, validate
        from uuvgen.config.vehicle import Vehicle
        from uuvgen.errors import UsageError
        from uuvgen.identify import LaavIdentifier
        from uuvgen.io.artefact import atomic_path, check_output_path, read_trajectory
        from uuvgen.io.segments import read_segments, trial_identity

        if optimizer not in ("diga", "de"):
            raise UsageError(f"--optimizer: expected diga or de (got {optimizer!r})")
        chans = tuple(c.strip() for c in channels.split(",") if c.strip())
        if output is None:
            output = trial.parent / f"{trial.stem}.vehicle.yaml"
        outs = [p for p in (output, report, plot) if p is not None]
        if len({p.resolve() for p in outs}) != len(outs):
            raise UsageError("-o, --report and --plot must name different files")
        for p in outs:
            check_output_path(p, force)
        prior_vehicle = load(Vehicle, prior)[0] if prior is not None else None
        traj = read_trajectory(trial)
        segset = read_segments(segments) if segments is not None else None
        ident_src = trial_identity(trial, traj)
        if segset is not None:
            sha = segset.source.get("sha256")
            if sha and sha != ident_src["sha256"] and not quiet:
                sys.stderr.write(f"uuvgen: warning: {segments} was made from another file "
                                 f"({segset.source.get('path', '?')}), not {trial}\n")

        def make(opt: str):
            return LaavIdentifier(
                t_from=cli_quantity(t_from, "s", "--from"), t_to=cli_quantity(t_to, "s", "--to"),
                optimizer=opt, polish=polish, seed=seed, population=population,
                generations=generations, crossover=crossover, mutation=mutation,
                vaccine=vaccine, prior=prior_vehicle,
                use_commands=False if no_commands else "auto", channels=chans,
                trial_name=str(trial), source=ident_src)

        ident = _run(make(optimizer), traj, segset, quiet)
        other = _run(make("de" if optimizer == "diga" else "diga"), traj, segset, quiet) \
            if compare else None

        vehicle = ident.vehicle_
        validate(Vehicle, vehicle, str(output))  # what generate will read
        text = _vehicle_yaml(vehicle, trial, ident)
        from uuvgen.io.publish import publishing

        with publishing(force=force):  # all outputs or none
            with atomic_path(output) as tmp:
                tmp.write_text(text, encoding="utf-8")
            if report is not None:
                from uuvgen.io.identification import write_identification

                write_identification(report, ident, vehicle_yaml=text, force=force)
            if plot is not None:
                from uuvgen.plot.identify import plot_fits

                fmt = plot.suffix.lstrip(".") or "png"
                t0, t1 = ident.window_
                with atomic_path(plot) as tmp:
                    plot_fits(ident.fits_, tmp, rmse=ident.rmse_, fmt=fmt,
                              title=f"{trial}: identified LAAV model, window {t0:g}..{t1:g} s")
        summary = ident.summary()
        summary["output"] = str(output)
        if report is not None:
            summary["report"] = str(report)
        if other is not None:
            summary["compare"] = _comparison(ident, other)
        if as_json:
            from uuvgen.io.identification import _clean

            print_json(_clean(summary))
        elif not quiet:
            _print(ident, other, output, report, plot)


def _run(ident, traj, segset, quiet: bool):
    from uuvgen.cli.common import show_progress as _sp

    if quiet or not _sp():
        return ident.fit(traj, segset)
    from rich.progress import BarColumn, Progress, TextColumn

    with Progress(TextColumn("{task.description}"), BarColumn(),
                  TextColumn("{task.completed}/{task.total}"),
                  console=console(stderr=True), transient=True) as bar:
        tasks: dict[str, int] = {}

        def cb(channel: str, g: int, total: int):
            if channel not in tasks:
                tasks[channel] = bar.add_task(f"{ident.optimizer} {channel}", total=total)
            bar.update(tasks[channel], completed=min(g, total), total=max(total, g))

        ident.progress = cb
        return ident.fit(traj, segset)


def _vehicle_yaml(vehicle: dict, trial: Path, ident) -> str:
    import yaml

    t0, t1 = ident.window_
    head = (f"# LAAV vehicle identified by `uuvgen identify` from {trial}, window "
            f"{t0:g}..{t1:g} s.\n"
            "# Gains are per radian of command; values kept from the prior are listed in\n"
            "# provenance.kept_from_prior. Use: uuvgen generate plan.yaml --vehicle "
            "<this file>\n")
    return head + yaml.safe_dump(vehicle, sort_keys=False, allow_unicode=True, width=100)


def _comparison(a, b) -> dict:
    out = {}
    for ident in (a, b):
        for ch, st in ident.stages_.items():
            row = out.setdefault(ch, {})
            row[ident.optimizer] = st.get("global")
            if "polish" in st:
                row[f"{ident.optimizer}+polish"] = st["polish"]
            if "final" in st:
                row[f"{ident.optimizer} final"] = st["final"]
    for row in out.values():
        vals = {k: v for k, v in row.items() if v is not None and not k.endswith("final")}
        if not vals:
            row["lowest"] = None
            continue
        best = min(vals.values())
        tied = sorted(k for k, v in vals.items() if v <= best * (1 + 1e-6))
        row["lowest"] = tied[0] if len(tied) == 1 else "tie: " + ", ".join(tied)
    return out


def _print(ident, other, output, report, plot) -> None:
    from rich.console import Console
    from rich.table import Table

    out = console() if sys.stdout.isatty() else Console(width=120, highlight=False)
    t0, t1 = ident.window_
    tab = Table(title=f"Identified LAAV parameters (Table 2), window {t0:g}..{t1:g} s",
                title_justify="left")
    for col in ("parameter", "meaning", "value", "unit", "std. error", "source"):
        tab.add_column(col, justify="right" if col in ("value", "std. error") else "left")
    for r in ident.table2():
        se = "" if r["stderr"] is None else f"{r['stderr']:.3g}"
        tab.add_row(r["symbol"], r["meaning"], f"{r['value']:.5g}", r["unit"], se,
                    "identified" if r["identified"] else f"prior: {r['note']}")
    out.print(tab)
    from uuvgen.identify.estimator import SIGNALS

    fit = Table(title="Fit RMSE per channel", title_justify="left")
    for col in ("channel", "signal", "global", "polished", "lower", "final"):
        fit.add_column(col)
    for ch in ident.rmse_:
        name, _, unit, factor = SIGNALS[ch]
        st = ident.stages_.get(ch, {})
        g = st.get("global")
        p = st.get("polish")
        f = st.get("final", ident.rmse_[ch])
        fit.add_row(ch, name,
                    "" if g is None else f"{g * factor:.4g} {unit} ({st.get('method')})",
                    "" if p is None else f"{p * factor:.4g} {unit}",
                    str(st.get("best", "")),
                    f"{f * factor:.4g} {unit}" + (" (onsets refined)"
                                                   if st.get("onsets_refined") else ""))
    out.print(fit)
    if other is not None:
        cmp = _comparison(ident, other)
        tab = Table(title="Optimisers compared (RMSE, display units)", title_justify="left")
        present = {k for row in cmp.values() for k in row if k != "lowest"}
        keys = [f"{o}{suffix}" for o in (ident.optimizer, other.optimizer)
                for suffix in ("", "+polish", " final") if f"{o}{suffix}" in present]
        tab.add_column("channel")
        for k in keys:
            tab.add_column(k, justify="right")
        tab.add_column("lowest")
        for ch, row in cmp.items():
            factor = SIGNALS[ch][3]
            tab.add_row(ch, *[("" if row.get(k) is None else f"{row[k] * factor:.5g}")
                              for k in keys], str(row.get("lowest")))
        out.print(tab)
    err = console(stderr=True)
    for note in ident.notes_:
        err.print(f"note: {note}")
    written = [str(output)] + [str(p) for p in (report, plot) if p is not None]
    err.print(f"wrote {', '.join(written)}")
