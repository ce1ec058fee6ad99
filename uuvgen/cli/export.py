"""``uuvgen export``: a ``trajectory`` artefact -> CSV, PSINS .mat, EuRoC, TUM, a ROS 2 bag or
gnss-ins-sim's logged data."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json, show_progress
from uuvgen.cli.flags import parameters

HELP = """Export a trajectory into the formats INS and SLAM tools read.

Examples:

  uuvgen export run.h5 --format psins -o run.mat          # PSINS avp + imu (ENU, RFU, 3-1-2)

  uuvgen export run.h5 --format csv -o run_csv            # truth.csv, imu.csv (deg, s)

  uuvgen export run.h5 --format tum -o run.tum --frame ned --from 100 --to 900

  uuvgen export run.h5 --format euroc -o run_euroc        # mav0/imu0, ground truth (ENU)

  uuvgen export run.h5 --format rosbag -o run_bag         # needs the rosbags library

  uuvgen export run.h5 --format gnss-ins-sim -o run_gis   # gnss-ins-sim logged data

Formats (local frames have their origin at the first exported sample):

  csv: a directory; uuvgen's NED/FRD frames, degrees, seconds

  psins: a .mat file; ENU, right-forward-up body, \\[pitch roll yaw] 3-1-2

  euroc: a directory; local ENU tangent plane, forward-left-up body, ns

  tum: a file; local ENU/FLU, or with --frame ned NED/FRD

  rosbag: a directory; map/base_link (ENU/FLU), or with --frame ned map_ned/base_link_frd

  gnss-ins-sim: a directory; one CSV per quantity (time.csv, ref_pos.csv, gyro-0.csv, ...), NED/FRD, degrees

--from/--to are seconds on the artefact's time axis (a number, or with units: "2 min");
they cut the window, the stamps stay on the artefact's axis. tum, euroc and rosbag are
stamped in UTC from the mission's start.utc or --epoch (rosbag without either: from
2000-01-01T00:00:00Z, never 0).

Guide: docs/guide/export.md (the manual's "export" page; make docs builds it).
"""


def register(app: typer.Typer) -> None:
    @app.command("export", help=HELP, no_args_is_help=True)
    @guarded
    def export_cmd(
        run: Path = typer.Argument(..., help="A trajectory artefact (.h5)."),
        fmt: str = typer.Option(..., "-f", "--format", help="csv, psins, euroc, tum, rosbag or gnss-ins-sim."),
        output: Path = typer.Option(..., "-o", "--output",
                                    help="Output file (psins, tum) or directory (csv, euroc, rosbag, gnss-ins-sim)."),
        frame: str | None = typer.Option(None, "--frame",
                                         help="tum, rosbag: enu (default) or ned."),
        t_from: str | None = typer.Option(None, "--from", help="Window start, s."),
        t_to: str | None = typer.Option(None, "--to", help="Window end, s."),
        epoch: str | None = typer.Option(
            None, "--epoch", metavar="UTC",
            help="UTC time of the run's first sample, ISO 8601 (2026-12-15T08:30:00Z): "
                 "tum, euroc and rosbag are stamped from it (default: the mission's start.utc)."),
        force: bool = typer.Option(False, "--force", help="Overwrite a previous export."),
        as_json: bool = typer.Option(False, "--json", help="Print what was written as JSON."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        from uuvgen.io.artefact import read_trajectory
        from uuvgen.io.export import check_export_path, export, get_format, resolve_frame
        from uuvgen.io.export.common import parse_utc

        with parameters({"format": "--format", "frame": "--frame", "epoch": "--epoch"}):
            spec = get_format(fmt.lower())
            frame = resolve_frame(spec, frame)  # fail before reading the artefact
            if epoch is not None:
                parse_utc(epoch, "epoch")
        check_export_path(output, spec.layout, force)
        t0, t1 = cli_quantity(t_from, "s", "--from"), cli_quantity(t_to, "s", "--to")
        if spec.name == "rosbag":
            from uuvgen.io.export.rosbag import require

            require()
        traj = read_trajectory(run)
        with parameters():
            n = len(traj.nav.t) + (len(traj.imu.t) if traj.imu is not None else 0)
            if spec.name == "rosbag" and show_progress() and n > 50_000:
                from rich.progress import Progress

                with Progress(console=console(stderr=True), transient=True) as bar:
                    task = bar.add_task("writing bag", total=n)
                    result = export(traj, spec.name, output, t_from=t0, t_to=t1, frame=frame,
                                    force=force, source=str(run), epoch=epoch,
                                    progress=lambda done, total: bar.update(task, completed=done,
                                                                            total=total))
            else:
                result = export(traj, spec.name, output, t_from=t0, t_to=t1, frame=frame,
                                force=force, source=str(run), epoch=epoch)
        if as_json:
            print_json(result.to_json())
        elif not quiet:
            _print_summary(result)
            err = console(stderr=True)
            for note in result.notes:  # notes on stderr, as every command prints them
                err.print(f"note: {note}")


def _print_summary(r) -> None:
    from rich.table import Table

    t = Table(show_header=False, box=None, pad_edge=False)
    t.add_row("[bold]format[/bold]", f"{r.format} ({r.frame})")
    t.add_row("[bold]window[/bold]", f"{r.window_s[0]:g} .. {r.window_s[1]:g} s")
    t.add_row("[bold]rows[/bold]", ", ".join(f"{v} {k}" for k, v in r.counts.items()))
    if r.origin:
        o = r.origin
        t.add_row("[bold]origin[/bold]",
                  f"{o['origin_lat_deg']:.8f} deg, {o['origin_lon_deg']:.8f} deg, "
                  f"depth {o['origin_depth_m']:.3f} m ({o['world']})")
    t.add_row("[bold]output[/bold]", str(r.output))
    t.add_row("[bold]files[/bold]", ", ".join(r.files))
    console().print(t)
