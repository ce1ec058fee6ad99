"""``uuvgen schema``: the JSON Schema of an input file, for editors that complete YAML."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import guarded, print_json

KINDS = ("mission", "vehicle", "imu", "sensors", "thresholds", "study")
MODELS = {"mission": ("uuvgen.config.mission", "Mission"),
          "vehicle": ("uuvgen.config.vehicle", "Vehicle"),
          "imu": ("uuvgen.config.imu", "ImuSpec"),
          "sensors": ("uuvgen.config.sensors", "SensorSuite"),
          "thresholds": ("uuvgen.evaluate.thresholds", "Thresholds"),
          "study": ("uuvgen.batch.study", "Study")}


def register(app: typer.Typer) -> None:
    @app.command("schema", no_args_is_help=True)
    @guarded
    def schema_cmd(
        kind: str = typer.Argument(..., metavar="KIND",
                                   help="mission, vehicle, imu, sensors, thresholds or study"),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Write the schema to this file (default: stdout)."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
    ) -> None:
        """Print the JSON Schema of a mission, vehicle, IMU, sensor-suite, thresholds or study file.

        Examples:

          uuvgen schema mission > mission.schema.json

          uuvgen schema vehicle -o vehicle.schema.json

          uuvgen schema study -o study.schema.json       # uuvgen batch's study file

        Guide: docs/guide/schema.md (the manual's "schema" page; make docs builds it).
        """
        import importlib

        from uuvgen.errors import UsageError

        if kind not in MODELS:
            raise UsageError(f"schema: unknown kind {kind!r}; expected one of {', '.join(KINDS)}")
        module, name = MODELS[kind]
        model = getattr(importlib.import_module(module), name)
        if output is None:
            print_json(model.model_json_schema())
            return
        import json

        from uuvgen.io.publish import check_target, published_file

        check_target(output, force)
        with published_file(output, force=force) as tmp:
            tmp.write_text(json.dumps(model.model_json_schema(), indent=2) + "\n", encoding="utf-8")
