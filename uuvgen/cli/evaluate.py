"""``uuvgen evaluate``: score trajectories against a reference (the paper's Tables 4 and 5)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import cli_quantity, console, fail, guarded, print_json
from uuvgen.cli.flags import parameters

HELP = """Score trajectories against a reference (the paper's Tables 4 and 5).

Hit rate and RMSE per parameter (Table 4) and, with two or more candidates, the
improvement of the first over each of the others (Table 5).

Examples:

  uuvgen evaluate laav.h5 psins.h5 --reference trial.h5 --from 2000 --to 10000

  uuvgen evaluate run.h5 --reference trial.h5 --rates --markdown

  uuvgen evaluate run.h5 --reference trial.h5 --thresholds thresholds.yaml --json -o eval.h5

  uuvgen evaluate run.h5 --reference trial.h5 --fail-below 0.88      # exit 4 below 88 %

--from/--to are seconds on the reference's time axis (a number, or with units: "2 min").

Guide: docs/guide/evaluate.md (the manual's "evaluate" page; make docs builds it).
"""

FAIL_BELOW_EXIT = 4


def register(app: typer.Typer) -> None:
    @app.command("evaluate", help=HELP, no_args_is_help=True)
    @guarded
    def evaluate_cmd(
        candidates: list[Path] = typer.Argument(..., help="Candidate trajectory artefacts (HDF5)."),
        reference: Path = typer.Option(..., "--reference", "-r",
                                       help="Reference trajectory (e.g. an imported trial)."),
        t_from: str | None = typer.Option(None, "--from", help="Window start, s."),
        t_to: str | None = typer.Option(None, "--to", help="Window end, s."),
        thresholds: Path | None = typer.Option(None, "--thresholds",
                                               help="Thresholds YAML (default: Table 4's)."),
        rates: bool = typer.Option(False, "--rates", help="Also score roll, pitch and yaw rate."),
        names: list[str] | None = typer.Option(
            None, "--name", help="Candidate name (repeatable, in order; default: file stem)."),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Write an evaluation artefact with the per-sample errors."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        fail_below: float | None = typer.Option(
            None, "--fail-below", help="Exit 4 when any hit rate is below this share (0..1)."),
        as_json: bool = typer.Option(False, "--json", help="Print the results as JSON on stdout."),
        markdown: bool = typer.Option(False, "--markdown", help="Print the tables as Markdown."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        from uuvgen.errors import UsageError
        from uuvgen.evaluate import evaluate
        from uuvgen.evaluate.tables import render_markdown
        from uuvgen.evaluate.thresholds import DEFAULT, load_thresholds
        from uuvgen.io.artefact import check_output_path, read_trajectory

        if as_json and markdown:
            raise UsageError("--json and --markdown: choose one")
        if fail_below is not None and not 0.0 <= fail_below <= 1.0:
            raise UsageError(f"--fail-below is a share in [0, 1] (got {fail_below:g}); "
                             "e.g. 0.88 for 88 %")
        window = (cli_quantity(t_from, "s", "--from"), cli_quantity(t_to, "s", "--to"))
        if output is not None:
            check_output_path(output, force)
        thr, thr_text = load_thresholds(thresholds) if thresholds is not None else (DEFAULT, None)
        ref = read_trajectory(reference)
        cands = [read_trajectory(p) for p in candidates]
        labels = list(names) if names else [p.stem for p in candidates]
        with parameters():
            result = evaluate(ref, cands, labels, window, thr, rates,
                              reference_source=str(reference),
                              sources=[str(p) for p in candidates])
        summary = result.to_dict()
        if output is not None:
            from uuvgen.io.evaluation import write_evaluation

            attrs = {"thresholds_yaml": thr_text} if thr_text is not None else {}
            write_evaluation(output, result.t, result.error_arrays(), result.names, summary,
                             thr.as_si(), attrs=attrs, force=force)
        if as_json:
            print_json(summary)
        elif quiet:
            pass
        elif markdown:
            typer.echo(render_markdown(summary))
        else:
            _print_rich(summary)
        if not (as_json or quiet):
            err = console(stderr=True)
            for note in summary["notes"]:
                err.print(f"note: {note}")
        if fail_below is not None:
            low = result.below(fail_below)
            if low:
                shown = ", ".join(f"{n} {k} {h:.1%}" for n, k, h in low[:6])
                more = f" (+{len(low) - 6} more)" if len(low) > 6 else ""
                fail(f"hit rate below {fail_below:.1%}: {shown}{more}", FAIL_BELOW_EXIT)


def _print_rich(summary: dict) -> None:
    from rich.table import Table

    from uuvgen.evaluate.tables import caption, improved_candidate, table4_rows, table5_rows

    con = console()
    header, rows = table4_rows(summary)
    t = Table(title="Thresholds and results (Table 4)", caption=caption(summary))
    for i, h in enumerate(header):
        t.add_column(h, justify="left" if i == 0 else "right")
    for r in rows:
        t.add_row(*r)
    con.print(t)
    first = improved_candidate(summary)
    if first is not None:
        header, rows = table5_rows(summary)
        t = Table(title=f"Improvement of {first} (Table 5)")
        for i, h in enumerate(header):
            t.add_column(h, justify="left" if i < 3 else "right")
        for r in rows:
            t.add_row(*r)
        con.print(t)
