"""``uuvgen navigate``: the reference error-state EKF on a run's measured IMU and aiding."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, guarded, print_json


def register(app: typer.Typer) -> None:
    @app.command("navigate", no_args_is_help=True)
    @guarded
    def navigate_cmd(
        run: Path = typer.Argument(..., help="A trajectory artefact with /imu and /aiding."),
        output: Path = typer.Option(..., "-o", "--output", help="The navigation artefact to write."),
        aiding: str = typer.Option(None, "--aiding",
                                   help="Comma-separated sensors to use (default: all in the run)."),
        usbl_gate: bool = typer.Option(True, "--usbl-outlier-gate/--no-usbl-outlier-gate",
                                       help="Chi-square gate on USBL fixes."),
        initial_error: str = typer.Option("none", "--initial-error",
                                          help="none: start from the truth; drawn: add an "
                                               "error drawn from the prior (seeded)."),
        seed: int = typer.Option(None, "--seed", help="Seed of the drawn initial error "
                                                      "(default: the run's seed)."),
        initial_sigma: str = typer.Option(None, "--initial-sigma",
                                          help="The prior (1 sigma) of the start, e.g. "
                                               "'heading=2 deg, horizontal=5 m' (names: "
                                               "roll_pitch, heading, velocity, horizontal, "
                                               "depth; defaults 0.05 deg, 0.5 deg, 0.05 m/s, "
                                               "2 m, 0.5 m)."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        as_json: bool = typer.Option(False, "--json", help="Print the report as JSON on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        """Run the reference INS/DVL/depth/USBL/GNSS/compass filter on a run.

        Examples:

          uuvgen navigate run.h5 -o nav.h5

          uuvgen navigate run.h5 -o nav.h5 --aiding dvl,depth --no-usbl-outlier-gate

          uuvgen navigate run.h5 -o nav.h5 --initial-error drawn --initial-sigma 'heading=2 deg'


          uuvgen evaluate nav.h5 --reference run.h5

        Guide: docs/guide/navigate.md (the manual's "navigate" page; make docs builds it).
        """
        from uuvgen.errors import UsageError
        from uuvgen.io.aiding import read_aiding
        from uuvgen.io.artefact import check_output_path, read_trajectory
        from uuvgen.io.navigation import write_navigation
        from uuvgen.navigate import navigate_trajectory

        if initial_error not in ("none", "drawn"):
            raise UsageError(f"--initial-error must be none or drawn (got {initial_error!r})")
        from uuvgen.navigate.setup import parse_prior

        try:
            p0 = parse_prior(initial_sigma) if initial_sigma else None
        except ValueError as exc:
            raise UsageError(f"--initial-sigma: {exc}") from None
        check_output_path(output, force=force)
        traj = read_trajectory(run)
        use = None if aiding is None else [s.strip() for s in aiding.split(",") if s.strip()]
        result = navigate_trajectory(traj, read_aiding(run), source=str(run), use=use,
                                     usbl_gate=usbl_gate, initial_error=initial_error,
                                     seed=seed, p0=p0)
        write_navigation(output, result, traj.attrs, str(run), force=force)
        rep = result.report
        if as_json:
            print_json({"file": str(output), **rep})
            return
        if quiet:
            return
        _print(rep, output)


def _print(rep: dict, output: Path) -> None:
    from rich.table import Table

    c = console()
    t = Table(title=f"{output}: consistency ({rep['states']} states, {rep['epochs']} epochs)")
    for col in ("test", "samples", "mean", "95 % bounds", "inside", "rejected"):
        t.add_column(col, justify="left" if col == "test" else "right")
    rows = ([("NEES (9 nav states)", rep["nees"], None)] if "nees" in rep else []) + \
        [(f"NIS {k}", v, v.get("rejected")) for k, v in rep["nis"].items()]
    for label, s, rej in rows:
        if not s.get("samples"):
            t.add_row(label, "0", "-", "-", "-", "-")
            continue
        t.add_row(label, str(s["samples"]), f"{s['mean']:.3f}",
                  f"{s['bounds'][0]:.3f} .. {s['bounds'][1]:.3f}", "yes" if s["inside"] else "NO",
                  "-" if rej is None else str(rej))
    c.print(t)
    if "drift" in rep:
        d = rep["drift"]
        c.print(f"horizontal error: max {d['horizontal_max_m']:.3f} m "
                f"({d['horizontal_max_pct_distance']:.4f} % of {d['distance_m']:.0f} m), "
                f"final {d['horizontal_final_m']:.3f} m; depth max {d['depth_max_m']:.3f} m")
    if rep.get("unmodelled"):
        c.print("not modelled by the filter: " + "; ".join(rep["unmodelled"]))
