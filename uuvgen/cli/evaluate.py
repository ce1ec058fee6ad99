"""``uuvgen evaluate``: score trajectories against a reference (the paper's Tables 4 and 5)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, fail, guarded, print_json

HELP = """Score trajectories against a reference (the paper's Tables 4 and 5).

Hit rate and RMSE per parameter (Table 4) and, with two or more candidates, the
improvement of the first over each of the others (Table 5).

Examples:

  uuvgen evaluate laav.h5 psins.h5 --reference trial.h5 --from 2000 --to 10000

  uuvgen evaluate run.h5 --reference trial.h5 --rates --markdown

  uuvgen evaluate run.h5 --reference trial.h5 --thresholds thresholds.yaml --json -o eval.h5

  uuvgen evaluate run.h5 --reference trial.h5 --fail-below 0.88      # exit 4 below 88 %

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
        t_from: float | None = typer.Option(None, "--from", help="Window start, s."),
        t_to: float | None = typer.Option(None, "--to", help="Window end, s."),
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
    ) -> None:
        from uuvgen.errors import UsageError
        from uuvgen.evaluate import evaluate
        from uuvgen.evaluate.thresholds import DEFAULT, load_thresholds
        from uuvgen.io.artefact import check_output_path, read_trajectory

        if as_json and markdown:
            raise UsageError("--json and --markdown: choose one")
        if fail_below is not None and not 0.0 <= fail_below <= 1.0:
            raise UsageError(f"--fail-below is a share in [0, 1] (got {fail_below:g}); "
                             "e.g. 0.88 for 88 %")
        labels = list(names) if names else [p.stem for p in candidates]
        if len(labels) != len(candidates):
            raise UsageError(f"--name given {len(labels)} times for {len(candidates)} candidates")
        if len(set(labels)) != len(labels):
            raise UsageError(f"candidate names must be unique (got {', '.join(labels)}); "
                             "set them with --name")
        if output is not None:
            check_output_path(output, force)
        thr, thr_text = load_thresholds(thresholds) if thresholds is not None else (DEFAULT, None)
        ref = read_trajectory(reference)
        cands = [read_trajectory(p) for p in candidates]
        result = evaluate(ref, cands, labels, (t_from, t_to), thr, rates,
                          reference_source=str(reference), sources=[str(p) for p in candidates])
        summary = result.to_dict()
        if output is not None:
            from uuvgen.io.evaluation import write_evaluation

            attrs = {"thresholds_yaml": thr_text} if thr_text is not None else {}
            write_evaluation(output, result.t, result.error_arrays(), result.names, summary,
                             thr.as_si(), attrs=attrs, force=force)
        if as_json:
            print_json(summary)
        elif markdown:
            typer.echo(render_markdown(summary))
        else:
            _print_rich(summary)
        err = console(stderr=True)
        if not as_json:
            for note in summary["notes"]:
                err.print(f"note: {note}")
        if fail_below is not None:
            low = result.below(fail_below)
            if low:
                shown = ", ".join(f"{n} {k} {h:.1%}" for n, k, h in low[:6])
                more = f" (+{len(low) - 6} more)" if len(low) > 6 else ""
                fail(f"hit rate below {fail_below:.1%}: {shown}{more}", FAIL_BELOW_EXIT)


# ---------------------------------------------------------------------------- rendering


def _label(key: str) -> str:
    from uuvgen.evaluate.metrics import PARAMETERS

    p = PARAMETERS[key]
    return f"{p.label} ({p.unit})"


def _num(x: float) -> str:
    return f"{x:.4g}" if abs(x) < 1e4 else f"{x:.0f}"


def table4_rows(summary: dict) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the Table 4 layout: parameter, threshold, then per candidate hit
    rate and RMSE."""
    cands = summary["candidates"]
    header = ["parameter", "threshold"]
    for c in cands:
        header += [f"{c['name']} hit rate", f"{c['name']} RMSE"]
    rows = []
    for key, m0 in cands[0]["metrics"].items():
        row = [_label(key), _num(m0["threshold"])]
        for c in cands:
            m = c["metrics"][key]
            row += [f"{100 * m['hit_rate']:.1f}%", _num(m["rmse"])]
        rows.append(row)
    return header, rows


def table5_rows(summary: dict) -> tuple[list[str], list[list[str]]]:
    """Header and rows of the Table 5 layout, one block per (first, other) pair."""
    from uuvgen.evaluate.metrics import PARAMETERS

    header = ["over", "category", "parameter", "reliability improvement", "accuracy improvement"]
    rows = []
    for imp in summary["improvement"]:
        for key, r in imp.items():
            if key in ("candidate", "over"):
                continue
            acc = "n/a" if r["accuracy"] is None else f"{100 * r['accuracy']:.1f}%"
            p = PARAMETERS[key]
            rows.append([imp["over"], p.category, p.label, f"{r['reliability_pp']:.1f} pp", acc])
    return header, rows


def _caption(summary: dict) -> str:
    w = summary["window_s"]
    return (f"reference {summary['reference']}, window [{w[0]:g}, {w[1]:g}] s, "
            f"{summary['samples']} samples")


def render_markdown(summary: dict) -> str:
    def md(header, rows):
        lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        lines += ["| " + " | ".join(r) + " |" for r in rows]
        return "\n".join(lines)

    out = [f"Table 4: thresholds and results ({_caption(summary)})", "", md(*table4_rows(summary))]
    if summary["improvement"]:
        first = summary["improvement"][0]["candidate"]
        out += ["", f"Table 5: improvement of {first}", "", md(*table5_rows(summary))]
    return "\n".join(out)


def _print_rich(summary: dict) -> None:
    from rich.table import Table

    con = console()
    header, rows = table4_rows(summary)
    t = Table(title="Thresholds and results (Table 4)", caption=_caption(summary))
    for i, h in enumerate(header):
        t.add_column(h, justify="left" if i == 0 else "right")
    for r in rows:
        t.add_row(*r)
    con.print(t)
    if summary["improvement"]:
        header, rows = table5_rows(summary)
        first = summary["improvement"][0]["candidate"]
        t = Table(title=f"Improvement of {first} (Table 5)")
        for i, h in enumerate(header):
            t.add_column(h, justify="left" if i < 3 else "right")
        for r in rows:
            t.add_row(*r)
        con.print(t)

