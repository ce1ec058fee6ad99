"""``uuvgen generate``: mission -> truth AVP + IMU (an HDF5 ``trajectory``)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json, show_progress
from uuvgen.cli.flags import parameters

HELP = """Generate a mission's truth AVP and IMU data.

Examples:

  uuvgen generate missions/table3.yaml                  # writes table3.h5 here

  uuvgen generate missions/table3.yaml -o run.h5 --json

  uuvgen generate plan.yaml --vehicle vehicle.yaml --imu none --rate 10Hz

  uuvgen generate missions/table3.yaml --model psins -o psins.h5

  uuvgen generate missions/table3.yaml --model psins --rate 10Hz --psins-script table3.m
                                                        # + the PSINS script of the same run

Guide: docs/guide/generate.md (the manual's "generate" page; make docs builds it).
"""


def register(app: typer.Typer) -> None:
    @app.command("generate", help=HELP, no_args_is_help=True)
    @guarded
    def generate_cmd(
        mission: Path = typer.Argument(..., help="Mission YAML file."),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Output HDF5 (default: <mission stem>.h5 here)."),
        vehicle: Path | None = typer.Option(None, "--vehicle", help="Vehicle YAML (overrides the mission's)."),
        imu: str | None = typer.Option(None, "--imu", help="IMU spec YAML, or 'none' for an error-free IMU."),
        sensors: str | None = typer.Option(None, "--sensors",
                                           help="Aiding-sensor suite YAML (overrides the mission's), or 'none'."),
        rate: str | None = typer.Option(None, "--rate", help="Sample rate, e.g. '1 kHz' (overrides the mission's)."),
        seed: int | None = typer.Option(None, "--seed", help="Noise seed (overrides the mission's)."),
        model: str = typer.Option("laav", "--model", help="Motion model: laav or psins (the paper's baseline)."),
        transition: str | None = typer.Option(
            None, "--transition", help="psins model: roll/pitch ramp time, e.g. '10 s' "
                                       "(bare: seconds; default 10 s)."),
        psins_script: Path | None = typer.Option(
            None, "--psins-script", help="psins model: also write the PSINS toolbox script "
                                         "(trjsegment + trjsimu) that renders the run, NAME.m."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        from uuvgen.generate import load_inputs
        from uuvgen.io.artefact import check_output_path

        out = output if output is not None else Path(mission.stem + ".h5")
        if psins_script is not None:
            _check_psins_script(psins_script, model, out, force)
        check_output_path(out, force)
        with parameters(FLAGS):
            inputs = load_inputs(mission, vehicle=vehicle, imu=imu,
                                 rate_hz=cli_quantity(rate, "Hz", "--rate"), seed=seed,
                                 sensors=sensors)
            ramp = cli_quantity(transition, "s", "--transition")
            if psins_script is None:
                info = _run(inputs, out, model, ramp, force)
            else:
                from uuvgen.io.publish import publishing
                from uuvgen.model.psins_script import write_psins_script

                with publishing(force=force):  # both outputs or none
                    info = _run(inputs, out, model, ramp, force)
                    write_psins_script(inputs, psins_script, ramp, force=force)
                info["psins_script"] = str(psins_script)
        if as_json:
            print_json(info)
        elif not quiet:
            _print_summary(info)


#: load_inputs / generate parameter -> the flag that sets it (library errors name parameters)
FLAGS = {"rate_hz": "--rate", "seed": "--seed", "model": "--model", "transition_s": "--transition",
         "path": "--psins-script"}


def _check_psins_script(path: Path, model: str, out: Path, force: bool) -> None:
    """--psins-script: only with --model psins, a runnable script name, not the HDF5 output."""
    from uuvgen.errors import UsageError
    from uuvgen.io.publish import check_target
    from uuvgen.model.psins_script import check_script_path

    if model != "psins":
        raise UsageError(f"--psins-script: writes the script of the PSINS baseline; expected "
                         f"--model psins (got --model {model})")
    with parameters(FLAGS):
        check_script_path(path)
    if path.resolve() == out.resolve():
        raise UsageError(f"--psins-script: {path} is also the output (-o); expected another file")
    check_target(path, force)


def _run(inputs, out, model, transition, force) -> dict:
    """Stream the run into ``out`` (a progress bar on a terminal for long runs)."""
    from uuvgen.generate import generate_to_file

    n = int(inputs.mission.duration * inputs.mission.rate)
    if not show_progress() or n < 2_000_000:
        return generate_to_file(inputs, out, model=model, transition_s=transition, force=force)
    from rich.progress import Progress

    with Progress(console=console(stderr=True), transient=True) as bar:
        task = bar.add_task("generating", total=n)
        return generate_to_file(inputs, out, model=model, transition_s=transition, force=force,
                                progress=lambda done, total: bar.update(task, completed=done))


def _print_summary(info: dict) -> None:
    from rich.table import Table

    t = Table(show_header=False, box=None, pad_edge=False)
    fp = info["final_position"]
    rows = [
        ("mission", f"{info['mission']} ({info['model']} model)"),
        ("duration", f"{info['duration_s']:.1f} s at {info['rate_hz']:g} Hz"),
        ("samples", f"{info['samples']} truth, {info['imu_samples']} IMU"),
        ("distance run", f"{info['distance_m'] / 1000:.3f} km"),
        ("depth range", f"{info['depth_range_m'][0]:.2f} .. {info['depth_range_m'][1]:.2f} m"),
        ("max |roll|, |pitch|", f"{info['max_abs_roll_deg']:.3f} deg, {info['max_abs_pitch_deg']:.3f} deg"),
        ("final position", f"{fp['lat_deg']:.6f} deg N, {fp['lon_deg']:.6f} deg E, {fp['depth_m']:.2f} m"),
        ("IMU errors", f"{info['imu']} (seed {info['seed']})"),
        ("output", info["output"]),
    ]
    if info.get("sensors"):  # the aiding sensors: samples per sensor
        rows.insert(-1, ("aiding sensors", ", ".join(f"{k} {n}" for k, n in info["sensors"].items())))
    if "psins_script" in info:
        rows.append(("PSINS script", info["psins_script"]))
    for k, v in rows:
        t.add_row(f"[bold]{k}[/bold]", v)
    console().print(t)
