"""``uuvgen batch``: a Monte Carlo study on Dask (a local cluster, or an existing one)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, fail, guarded, print_json, show_progress
from uuvgen.cli.flags import parameters

HELP = """Run many noise realisations of missions on Dask; summarize a batch.

Examples:

  uuvgen batch missions/lawnmower.yaml --runs 1000 -o runs/     # local Dask cluster

  uuvgen batch study.yaml -o runs/ --scheduler tcp://head:8786  # an existing cluster

  uuvgen batch study.yaml -o runs/ --resume                     # after a crash

  uuvgen batch study.yaml -o s3://bucket/runs                   # any fsspec URL

  uuvgen batch --summary runs/                                  # drift (and NEES/NIS) + plot

Guide: docs/guide/batch.md (the manual's "batch" page; make docs builds it).
"""

#: library parameter -> the flag that sets it
FLAGS = {"output": "-o", "workers": "--workers", "scheduler": "--scheduler",
         "memory_limit": "--memory-limit", "resume": "--resume", "force": "--force",
         "runs": "--runs", "seed": "--seed"}


def register(app: typer.Typer) -> None:
    @app.command("batch", help=HELP, no_args_is_help=True)
    @guarded
    def batch_cmd(
        study: Path | None = typer.Argument(None, help="Study YAML, or a mission YAML (with --runs)."),
        output: str | None = typer.Option(None, "-o", "--output",
                                          help="Output directory or fsspec URL (s3://..., memory://...)."),
        runs: int | None = typer.Option(None, "--runs", help="Runs per mission (a mission: required)."),
        seed: int | None = typer.Option(None, "--seed", help="Base seed (overrides the study's)."),
        workers: int | None = typer.Option(None, "--workers",
                                           help="Local cluster: worker processes (default: one per core)."),
        scheduler: str | None = typer.Option(None, "--scheduler",
                                             help="An existing Dask scheduler, e.g. tcp://head:8786."),
        threads: bool = typer.Option(False, "--threads",
                                     help="Local cluster: workers are threads of this process "
                                          "(quick to start; for small runs)."),
        memory_limit: str = typer.Option("auto", "--memory-limit",
                                         help="Local cluster: memory per worker, e.g. '4 GiB' (default: "
                                              "the machine's, shared)."),
        resume: bool = typer.Option(False, "--resume",
                                    help="Keep the finished runs whose files match the manifest; do the rest."),
        force: bool = typer.Option(False, "--force", help="Start over in an output that holds a batch."),
        summary: str | None = typer.Option(None, "--summary",
                                           help="Summarize the batch in this directory or URL instead."),
        plot: bool = typer.Option(True, "--plot/--no-plot", help="--summary: also write summary.png."),
        as_json: bool = typer.Option(False, "--json", help="Print the result as JSON on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        import sys

        if scheduler is not None and (threads or workers is not None):
            fail("batch: --workers and --threads are for the local cluster; an existing one "
                 "(--scheduler) has its own workers")
        if summary is not None:
            if study is not None or output is not None:
                fail("batch: --summary takes the batch's directory alone (no STUDY, no -o)")
            with parameters(FLAGS):
                result = _summary(summary, workers, scheduler, memory_limit, plot, not threads)
            if as_json:
                print_json(result)
            elif not quiet:
                _print_summary(result)
            return
        if study is None:
            fail("batch: give a STUDY (or MISSION --runs N) and -o, or --summary DIR")
        if output is None:
            fail("batch: -o/--output is required (a directory or an fsspec URL)")
        if resume and force:
            fail("batch: give --resume or --force, not both")
        from uuvgen.batch.planner import is_study, load_study, make_plan, study_for_mission

        if runs is not None and runs < 1:
            fail(f"batch: --runs: must be >= 1 (got {runs})")
        if seed is not None and not 0 <= seed < 2**63:
            fail(f"batch: --seed: must be in [0, 2**63) (got {seed})")
        assert study is not None and output is not None  # (fail() exits)
        if is_study(study):
            spec, text = load_study(study)
            updates = {k: v for k, v in (("runs", runs), ("seed", seed)) if v is not None}
            if updates:
                from uuvgen.batch.study import Study
                from uuvgen.config.loader import validate

                spec = validate(Study, {**spec.model_dump(mode="json"), **updates}, str(study))
        else:
            if runs is None:
                fail(f"batch: {study} is a mission; give --runs N (or a study file)")
            assert runs is not None
            spec, text = study_for_mission(study, runs, seed)
        with parameters(FLAGS):
            plan = make_plan(spec, study, text)
            result = _run(plan, output, workers, scheduler, memory_limit, resume, force,
                          not threads, " ".join(sys.argv))
        bad = result["first_failure"]
        if as_json:
            print_json(result)
        elif not quiet:
            _print_result(result)
        if bad is not None:
            fail(f"{result['failed'] + result['pending']} of {result['runs']} runs not done "
                 f"(first: {bad['file']}: {bad['error']}); the manifest lists them, --resume "
                 "redoes them", int(bad.get("exit_code") or 1))


def _bar(label: str):
    """A rich progress bar over runs on stderr (a terminal only); yields the callback."""
    import contextlib

    @contextlib.contextmanager
    def cm():
        if not show_progress():
            yield None
            return
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        with Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                      console=console(stderr=True), transient=True) as bar:
            task = bar.add_task(label, total=None)
            yield lambda done, total: bar.update(task, completed=done, total=total)

    return cm()


def _run(plan, output, workers, scheduler, memory_limit, resume, force, processes,
         command_line) -> dict:
    from uuvgen.batch.runner import run_batch

    with _bar("runs") as progress:
        return run_batch(plan, output, workers=workers, scheduler=scheduler,
                         memory_limit=memory_limit, resume=resume, force=force,
                         processes=processes, progress=progress, command_line=command_line)


def _summary(output, workers, scheduler, memory_limit, plot, processes) -> dict:
    from uuvgen.batch.summary import summarize

    with _bar("summary") as progress:
        return summarize(output, workers=workers, scheduler=scheduler, memory_limit=memory_limit,
                         plot=plot, processes=processes, progress=progress)


def _print_result(r: dict) -> None:
    from rich.table import Table

    t = Table(show_header=False, box=None, pad_edge=False)
    rows = [("study", str(r["study"])),
            ("runs", f"{r['done']} done of {r['runs']} ({r['resumed']} kept from before, "
                     f"{r['failed']} failed)"),
            ("truths", f"{r['truths']} computed once each"),
            ("wall time", f"{r['wall_s']:.1f} s"),
            ("output", f"{r['output']} (manifest.json)")]
    for k, v in rows:
        t.add_row(f"[bold]{k}[/bold]", v)
    console().print(t)


def _print_summary(s: dict) -> None:
    from rich.table import Table

    for entry in s["missions"].values():
        t = Table(title=f"{Path(entry['mission']).name}: {entry['runs']} runs, strapdown INS on "
                        "measured IMU minus truth", title_justify="left")
        for col in ("quantity", "mean", "std", "p5", "p50", "p95", "max"):
            t.add_column(col, justify="left" if col == "quantity" else "right")
        for key, stats in entry["metrics"].get("drift", {}).items():
            if stats.get("n", 0) == 0:
                continue
            t.add_row(key, *(f"{stats[c]:.4g}" for c in ("mean", "std", "p5", "p50", "p95", "max")))
        console().print(t)
        if "navigation" in entry:
            _print_navigation(Path(entry["mission"]).name, entry["navigation"])
    if "plot" in s:
        console().print(f"plot: {s['plot']}")


def _print_navigation(mission: str, nav: dict) -> None:
    """The ANEES and ANIS tests of one mission (``uuvgen.batch.summary``)."""
    from rich.table import Table

    t = Table(title=f"{mission}: reference filter over {nav['runs']} runs (Bar-Shalom ANEES / "
                    "ANIS, 95 % band)", title_justify="left")
    for col in ("test", "dof", "mean", "95 % band", "epochs inside", "verdict"):
        t.add_column(col, justify="left" if col in ("test", "verdict") else "right")
    rows = [(f"ANEES {k.split('_', 1)[1] if '_' in k else '(9 nav states)'}", v, True)
            for k, v in nav.items() if k.startswith("anees")]
    rows += [(f"ANIS {k}", v, False) for k, v in nav.get("anis", {}).items()]
    for label, v, per_epoch in rows:
        if not v.get("band"):
            t.add_row(label, "-", "-", "-", "-", "no samples")
            continue
        t.add_row(label, str(v["dof"]), f"{v['mean']:.3f}",
                  f"{v['band'][0]:.3f} .. {v['band'][1]:.3f}",
                  f"{100 * v['share_inside']:.0f} %" if per_epoch else "-", v["verdict"])
    console().print(t)
