"""``uuvgen schema``: the JSON Schema of an input file, for editors that complete YAML."""

from __future__ import annotations

import typer

from uuvgen.cli.common import guarded, print_json

KINDS = ("mission", "vehicle", "imu", "thresholds")


def register(app: typer.Typer) -> None:
    @app.command("schema", no_args_is_help=True)
    @guarded
    def schema_cmd(kind: str = typer.Argument(..., help="mission, vehicle, imu or thresholds")) -> None:
        """Print the JSON Schema of a mission, vehicle or IMU file.

        Example: uuvgen schema mission > mission.schema.json

        Guide: docs/guide/schema.md (the manual's "schema" page; make docs builds it).
        """
        from uuvgen.errors import UsageError

        if kind == "mission":
            from uuvgen.config.mission import Mission as model
        elif kind == "vehicle":
            from uuvgen.config.vehicle import Vehicle as model
        elif kind == "imu":
            from uuvgen.config.imu import ImuSpec as model
        elif kind == "thresholds":
            from uuvgen.evaluate.thresholds import Thresholds as model
        else:
            raise UsageError(f"schema: unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
        print_json(model.model_json_schema())
