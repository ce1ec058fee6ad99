"""``uuvgen plan``: a route mission's patterns expanded to the waypoints that will be flown."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, guarded, print_json


def register(app: typer.Typer) -> None:
    @app.command("plan", no_args_is_help=True)
    @guarded
    def plan_cmd(
        mission: Path = typer.Argument(..., help="Mission YAML with waypoints and/or patterns."),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Write the expanded mission here (default: stdout)."),
        vehicle: Path | None = typer.Option(None, "--vehicle", help="Vehicle YAML (overrides the mission's)."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        json_out: bool = typer.Option(False, "--json", help="Print a JSON summary on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="No summary on stderr."),
    ) -> None:
        """Expand a mission's patterns into plain waypoints, check them against the vehicle and
        fly them; write the mission with the expanded waypoints (flyable as it is).

        Example: uuvgen plan missions/lawnmower.yaml -o expanded.yaml

        Guide: docs/guide/plan.md (route missions, the guidance and the autopilot).
        """
        import yaml

        from uuvgen.config.loader import read_yaml
        from uuvgen.errors import ConfigError
        from uuvgen.generate import load_inputs
        from uuvgen.guidance.plan import to_document
        from uuvgen.io.publish import check_target, published_file

        if output is not None:
            check_target(output, force)
        raw, _ = read_yaml(mission)
        inputs = load_inputs(mission, vehicle=vehicle, imu="none", sensors="none")
        if inputs.flight is None:
            raise ConfigError(f"{mission}: segments: a segment mission has no route to plan; "
                              "expected waypoints or patterns")
        flight = inputs.flight
        text = ("# Expanded by `uuvgen plan` from " + str(mission) + "\n"
                + yaml.safe_dump(to_document(raw, flight.route), sort_keys=False, width=100))
        if output is None and not json_out:
            typer.echo(text, nl=False)
        elif output is not None:
            with published_file(output, force) as tmp:
                Path(tmp).write_text(text)
        rec = flight.record
        summary = {"mission": str(mission), "waypoints": len(flight.route),
                   "duration_s": float(flight.duration), "reached": int(rec.reached.sum()),
                   "closest_approach_max_m": float(rec.closest.max()),
                   "autopilot_period_s": float(flight.period),
                   "output": str(output) if output is not None else None}
        if json_out:
            print_json(summary)
        elif not quiet:
            console(stderr=True).print(
                f"{summary['waypoints']} waypoints, flown in {summary['duration_s']:.1f} s; "
                f"{summary['reached']} reached within their acceptance radius"
                + (f"; written to {output}" if output is not None else ""))
