"""``uuvgen check``: strapdown re-integration of a run's IMU increments against its truth."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, guarded, print_json


def register(app: typer.Typer) -> None:
    @app.command("check", no_args_is_help=True)
    @guarded
    def check_cmd(
        run: Path = typer.Argument(..., help="A trajectory artefact with an /imu group."),
        measured: bool = typer.Option(False, "--measured",
                                      help="Integrate the measured increments (with errors)."),
        as_json: bool = typer.Option(False, "--json", help="Print the report as JSON on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        """Re-integrate the IMU increments with a strapdown INS and compare to the truth.

        Examples:

          uuvgen check table3.h5

          uuvgen check table3.h5 --measured --json

        Guide: docs/guide/check.md (the manual's "check" page; make docs builds it).
        """
        from uuvgen.check import check
        from uuvgen.io.artefact import read_trajectory

        report = check(read_trajectory(run), measured=measured)
        report["file"] = str(run)
        if as_json:
            print_json(report)
            return
        if quiet:
            return
        from rich.table import Table

        t = Table(title=f"{run}: strapdown INS ({report['increments']} increments) minus truth")
        for col in ("quantity", "worst", "at (s)", "final"):
            t.add_column(col, justify="right" if col != "quantity" else "left")
        for key, label, scale, unit in (
            ("horizontal_m", "horizontal position", 1.0, "m"),
            ("depth_m", "depth", 1.0, "m"),
            ("velocity_mps", "velocity", 1.0, "m/s"),
            ("roll_rad", "roll", 1.0, "rad"),
            ("pitch_rad", "pitch", 1.0, "rad"),
            ("heading_rad", "heading", 1.0, "rad"),
        ):
            r = report[key]
            t.add_row(label, f"{r['max'] * scale:.3e} {unit}", f"{r['t_max_s']:.2f}",
                      f"{r['final'] * scale:.3e} {unit}")
        console().print(t)
