"""``uuvgen import``: a trial log (CSV) -> an HDF5 ``trajectory`` (no /imu)."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import cli_quantity, console, guarded, print_json

HELP = """Import a trial log (CSV, unit-suffixed column names) as a trajectory artefact.

Examples:

  uuvgen import remus100_trialG_1hz.csv --stern-sign -1        # writes remus100_trialG_1hz.h5 here

  uuvgen import auv_run.csv --depth 0m -o run.h5               # a log with no depth channel

  uuvgen import glider.csv --drop-invalid --map vn_mps=vn_lmc_mps --map ve_mps=ve_lmc_mps

  uuvgen import sentinel.csv --range pitch_deg=-45:45 --drop-invalid --json

  uuvgen import glider.csv --max-gap "2 h"                     # accept longer dropouts

Guide: docs/guide/import.md (the manual's "import" page; make docs builds it).
"""


def _assignments(items: list[str] | None, option: str) -> dict[str, str]:
    from uuvgen.errors import UsageError

    out: dict[str, str] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise UsageError(f"{option} {item!r}: expected NAME=VALUE, e.g. {option} "
                             + ("vn_mps=vn_lmc_mps" if option == "--map" else "pitch_deg=-45:45"))
        out[key.strip()] = value.strip()
    return out


def _ranges(items: list[str] | None) -> dict[str, tuple[float, float]]:
    from uuvgen.errors import UsageError

    out = {}
    for key, value in _assignments(items, "--range").items():
        lo, sep, hi = value.partition(":")
        try:
            if not sep:
                raise ValueError
            out[key] = (float(lo), float(hi))
        except ValueError:
            raise UsageError(f"--range {key}={value}: expected LO:HI in the unit of {key}, "
                             "e.g. pitch_deg=-45:45") from None
    return out


def _depth(text: str | None) -> float | None:
    if text is None:
        return None
    from uuvgen.config.units import parse_quantity
    from uuvgen.errors import UsageError

    try:
        return parse_quantity(text, "m")
    except ValueError as exc:
        raise UsageError(f"--depth: {exc} (got {text!r}; write e.g. --depth 0m)") from None


def register(app: typer.Typer) -> None:
    @app.command("import", help=HELP, no_args_is_help=True)
    @guarded
    def import_cmd(
        trial: Path = typer.Argument(..., help="Trial log, CSV with one header row."),
        output: Path | None = typer.Option(None, "-o", "--output",
                                           help="Output HDF5 (default: <csv stem>.h5 here)."),
        maps: list[str] | None = typer.Option(
            None, "--map", help="QUANTITY=COLUMN: read a quantity from another column "
                                "(repeatable), e.g. vn_mps=vn_lmc_mps."),
        depth: str | None = typer.Option(
            None, "--depth", help="Assumed constant depth for a log without one, e.g. 0m."),
        stern_sign: int = typer.Option(
            1, "--stern-sign", help="-1 for a vehicle whose positive stern plane pitches nose down."),
        drop_invalid: bool = typer.Option(
            False, "--drop-invalid", help="Drop rows with invalid required values (and report them)."),
        ranges: list[str] | None = typer.Option(
            None, "--range", help="QUANTITY=LO:HI: replace a valid range (repeatable), "
                                  "e.g. pitch_deg=-45:45."),
        max_gap: str | None = typer.Option(
            None, "--max-gap", help="Largest accepted gap between two time stamps, e.g. '2 h' "
                                    "(bare: seconds; default: 1000 median intervals, at least "
                                    "10 min)."),
        force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
        as_json: bool = typer.Option(False, "--json", help="Print the import report as JSON on stdout."),
        quiet: bool = typer.Option(False, "-q", "--quiet", help="Print nothing on success."),
    ) -> None:
        from uuvgen.errors import UsageError
        from uuvgen.io.artefact import check_output_path, write_trajectory
        from uuvgen.io.trial_csv import read_trial_csv

        out = output if output is not None else Path(trial.stem + ".h5")
        check_output_path(out, force)
        gap = cli_quantity(max_gap, "s", "--max-gap")
        if gap is not None and not gap > 0:
            raise UsageError(f"--max-gap: must be > 0 s (got {max_gap!r})")
        traj, report = read_trial_csv(
            trial, column_map=_assignments(maps, "--map"), depth=_depth(depth),
            stern_sign=stern_sign, drop_invalid=drop_invalid, ranges=_ranges(ranges),
            max_gap=gap)
        write_trajectory(out, traj, force=force)
        info = report.to_dict()
        info["output"] = str(out)
        if as_json:
            print_json(info)
        elif not quiet:
            _print_summary(info)


def _print_summary(info: dict) -> None:
    from rich.table import Table

    s = info["sampling"]
    t = Table(show_header=False, box=None, pad_edge=False)
    rate = (f"{s['rate_hz']:.4g} Hz (median dt {s['median_dt_s']:.4g} s, "
            f"min {s['min_dt_s']:.4g} s, max {s['max_dt_s']:.4g} s)")
    if s["irregular"]:
        rate += f", irregular, {s['gaps']} gaps > 2 dt"
    rows = [
        ("source", f"{info['source']} (sha256 {info['sha256'][:12]}...)"),
        ("rows", f"{info['rows_kept']} kept of {info['rows_read']}"
                 + (f", {info['rows_dropped']} dropped" if info["rows_dropped"] else "")),
        ("span", f"{s['duration_s']:.1f} s"),
        ("sampling", rate),
        ("columns", ", ".join(f"{k}={v}" for k, v in info["columns"].items())),
    ]
    for reason, n in info["dropped"].items():
        rows.append(("dropped", f"{n} rows: {reason}"))
    for label, key in (("choice", "choices"), ("derived", "derived"), ("assumed", "assumed")):
        for item in info[key]:
            rows.append((label, item))
    for col, n in info["glitches"].items():
        plural = "s" if n != 1 else ""
        rows.append(("glitches", f"{col}: {n} value{plural} outside the plausible range (kept)"))
    for col, n in info["filled"].items():
        rows.append(("filled", f"{col}: {n} empty values interpolated in time"))
    if info["ignored"]:
        by_reason: dict[str, list[str]] = {}
        for col, why in info["ignored"].items():
            by_reason.setdefault(why, []).append(col)
        for why, cols in by_reason.items():
            rows.append(("ignored", f"{', '.join(cols)} ({why})"))
    rows.append(("output", info["output"]))
    for k, v in rows:
        t.add_row(f"[bold]{k}[/bold]", v)
    console().print(t)
