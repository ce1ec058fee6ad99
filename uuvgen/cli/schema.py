"""``uuvgen schema``: the JSON Schema of an input file, for editors that complete YAML."""

from __future__ import annotations

import typer

from uuvgen.cli.common import guarded, print_json

KINDS = ("mission", "vehicle", "imu", "sensors", "thresholds")
MODELS = {"mission": ("uuvgen.config.mission", "Mission"),
          "vehicle": ("uuvgen.config.vehicle", "Vehicle"),
          "imu": ("uuvgen.config.imu", "ImuSpec"),
          "sensors": ("uuvgen.config.sensors", "SensorSuite"),
          "thresholds": ("uuvgen.evaluate.thresholds", "Thresholds")}


def register(app: typer.Typer) -> None:
    @app.command("schema", no_args_is_help=True)
    @guarded
    def schema_cmd(kind: str = typer.Argument(..., help="mission, vehicle, imu, sensors or thresholds")) -> None:
        """Print the JSON Schema of a mission, vehicle, IMU, sensor-suite or thresholds file.

        Example: uuvgen schema mission > mission.schema.json

        Guide: docs/guide/schema.md (the manual's "schema" page; make docs builds it).
        """
        import importlib

        from uuvgen.errors import UsageError

        if kind not in MODELS:
            raise UsageError(f"schema: unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
        module, name = MODELS[kind]
        model = getattr(importlib.import_module(module), name)
        print_json(model.model_json_schema())
