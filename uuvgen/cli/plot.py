"""``uuvgen plot``: the paper's figures of an artefact, as an image (matplotlib, headless)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import guarded, print_json
from uuvgen.cli.flags import parameters

HELP = """Draw the standard figures of an artefact into an image.

Examples:

  uuvgen plot run.h5 -o run.png                    # Figures 8-10 of a trajectory

  uuvgen plot run.h5 -o imu.png --kind imu         # Figure 8 (also: avp, position)

  uuvgen plot run.h5 -o allan.png --kind allan     # Allan deviation vs the IMU spec

  uuvgen plot eval.h5 -o fig11.pdf                 # Figure 11 with the threshold bands

  uuvgen plot segments.h5 -o fig45.png             # Figures 4 and 5

Kinds:

  trajectory: trajectory (the default; Figures 8-10), imu (fig8), avp (fig9), position (fig10), allan,
  navigation (the default for a navigate output: errors with 3-sigma envelopes, NEES)

  evaluation: evaluation (the default; fig11), errors

  segments: segments (fig4, fig5); identification: identification (fig7)

The image format follows the suffix of -o (png, pdf, svg, ...).

Guide: docs/guide/plot.md (the manual's "plot" page; make docs builds it).
"""


def register(app: typer.Typer) -> None:
    @app.command("plot", help=HELP, no_args_is_help=True)
    @guarded
    def plot_cmd(
        artefact: Path = typer.Argument(..., help="A uuvgen artefact (.h5)."),
        output: Path = typer.Option(..., "-o", "--output", help="Image file (png, pdf, svg, ...)."),
        kind: str = typer.Option("auto", "--kind", help="Figure to draw (see above)."),
        title: str | None = typer.Option(None, "--title", help="Title prefix."),
        dpi: int = typer.Option(110, "--dpi", help="Resolution of raster images."),
        reference: str | None = typer.Option(
            None, "--reference", help="evaluation: the reference trajectory, if it moved."),
        candidate: list[str] | None = typer.Option(
            None, "--candidate", help="evaluation: a candidate trajectory, once per candidate "
            "in order, if they moved."),
        trial: str | None = typer.Option(None, "--trial",
                                         help="segments: the trial, if it moved."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing image."),
        as_json: bool = typer.Option(False, "--json", help="Print what was drawn as JSON."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        from uuvgen.errors import UsageError
        from uuvgen.io.artefact import atomic_path, check_output_path
        from uuvgen.plot.render import artefact_kind, image_format, render, resolve_kind

        if dpi < 10 or dpi > 1200:
            raise UsageError(f"--dpi: expected 10..1200 (got {dpi})")
        out = check_output_path(output, force)
        fmt = image_format(out, None)
        with parameters({"kind": "--kind"}):
            resolve_kind(kind, artefact_kind(artefact), artefact)  # fail before drawing anything
        from uuvgen.io.export import publish

        with atomic_path(out) as tmp:
            info = render(artefact, tmp, kind, fmt=fmt, dpi=dpi, title=title,
                          reference=reference, candidates=candidate or None, trial=trial)
            publish(tmp)
        info.update({"artefact_file": str(artefact), "output": str(out),
                     "bytes": out.stat().st_size})
        if info["kind"] == "errors" and kind.lower() in ("auto", "evaluation", "fig11") \
                and not quiet:
            import sys

            sys.stderr.write("uuvgen: note: the evaluated trajectories were not found; drew the "
                             "errors figure (give them with --reference and --candidate)\n")
        if as_json:
            print_json(info)
        elif not quiet:
            typer.echo(f"{out}: {info['kind']} figure of {artefact} ({info['artefact']})")
