"""``uuvgen info``: what an artefact holds, at a glance."""

from __future__ import annotations

from pathlib import Path

import typer

from uuvgen.cli.common import console, guarded, print_json

HELP = """Print what an artefact holds: kind, version, inputs, groups, sample counts, time span and provenance.

A file that breaks the artefact contract (a dataset of the wrong dtype, shape or length,
a malformed attribute) is described with its problems listed, and the exit code is 3.

Examples:

  uuvgen info run.h5

  uuvgen info eval.h5 --json

  uuvgen info run.h5 --json --full | jq -r .inputs.mission_yaml.text

Guide: docs/guide/info.md (the manual's "info" page; make docs builds it).
"""


def register(app: typer.Typer) -> None:
    @app.command("info", help=HELP, no_args_is_help=True)
    @guarded
    def info_cmd(
        artefact: Path = typer.Argument(..., help="A uuvgen artefact (.h5)."),
        as_json: bool = typer.Option(False, "--json", help="Print the description as JSON."),
        full: bool = typer.Option(False, "--full", help="With --json: include the input texts."),
        quiet: bool = typer.Option(False, "-q", "--quiet",
                                   help="Print nothing: the exit status says whether the file "
                                        "is a valid artefact (0) or not (3)."),
    ) -> None:
        from uuvgen.errors import ArtefactError
        from uuvgen.io.info import describe

        d = describe(artefact, full=full)
        if as_json:
            print_json(d)
        elif not quiet:
            _print(d)
        if d["problems"]:  # described above; the exit code says the file is unusable
            n = len(d["problems"])
            raise ArtefactError(f"{artefact}: not a valid {d.get('kind')} artefact: "
                                f"{d['problems'][0]}" + (f" (and {n - 1} more, "
                                                         f"{'uuvgen info lists them' if quiet else 'listed above'})"
                                                         if n > 1 else ""))


def _fmt_bytes(n: int) -> str:
    x = float(n)
    for unit in ("B", "kB", "MB", "GB"):
        if x < 1000 or unit == "GB":
            return f"{x:.0f} {unit}" if unit == "B" else f"{x:.1f} {unit}"
        x /= 1000
    return f"{x} B"


def _short(v, width: int = 100) -> str:
    s = str(v)
    return s if len(s) <= width else s[:width - 3] + "..."


def _spec_text(text: str) -> str:
    """A sensor's error terms, ``key=value`` (its timing is in the other columns)."""
    import json

    try:
        spec = json.loads(text)
    except ValueError:
        return str(text)
    if not isinstance(spec, dict):
        return str(text)
    skip = ("rate", "offset", "latency", "lever_arm")
    return ", ".join(f"{k}={v}" for k, v in spec.items() if k not in skip and v not in (0, "0.0 m/s"))


def _print(d: dict) -> None:
    from rich.markup import escape
    from rich.table import Table

    c = console()
    head = Table(show_header=False, box=None, pad_edge=False)
    head.add_row("[bold]file[/bold]", escape(f"{d['file']} ({_fmt_bytes(d['bytes'])})"))
    head.add_row("[bold]kind[/bold]", escape(f"{d.get('kind')} (format {d.get('format')} "
                                             f"version {d.get('format_version')})"))
    head.add_row("[bold]written by[/bold]", escape(f"uuvgen {d.get('uuvgen_version')} at "
                                                   f"{d.get('created')}"))
    for axis, (t0, t1) in d["time_span_s"].items():
        span = f"{t0:g} .. {t1:g} s ({t1 - t0:g} s)" if t0 is not None and t1 is not None \
            else f"{t0} .. {t1} (not finite)"
        head.add_row(f"[bold]time span[/bold] {escape(axis)}", span)
    c.print(head)
    if d["problems"]:
        probs = Table(title="problems", title_justify="left",
                      show_header=False, box=None, pad_edge=False)
        for text in d["problems"]:
            probs.add_row("[bold red]![/bold red]", escape(text))
        c.print(probs)

    groups = Table(title="groups", title_justify="left", box=None, pad_edge=False)
    for col in ("dataset", "shape", "units", "columns / frame"):
        groups.add_column(col)
    for g, ds in d["groups"].items():
        groups.add_row(f"[bold]/{escape(g)}[/bold]", f"{d['samples'][g]} samples", "", "")
        for name, e in ds.items():
            extra = ", ".join(str(e[k]) for k in ("columns", "frame") if k in e)
            groups.add_row(f"  {escape(name)}", "x".join(map(str, e["shape"])) or "scalar",
                           escape(str(e["units"])), escape(extra))
    c.print(groups)

    if d.get("sensors"):
        sens = Table(title="aiding sensors (spec: the sensors_yaml input)", title_justify="left",
                     box=None, pad_edge=False)
        for col in ("sensor", "kind", "rate", "samples", "valid", "spec"):
            sens.add_column(col)
        for name, e in d["sensors"].items():
            valid = next((f"{e[k]} ({k})" for k in ("bottom_lock", "fix", "valid") if k in e), "")
            rate = f"{e['rate_hz']:g} Hz" if e.get("rate_hz") is not None else "?"
            spec = _short(_spec_text(e.get("spec", "")), 60)
            sens.add_row(escape(name), escape(str(e["kind"])), rate, str(e["samples"]), valid,
                         escape(spec))
        c.print(sens)

    if d["inputs"]:
        ins = Table(title="inputs (verbatim; --json --full prints them)", title_justify="left",
                    box=None, pad_edge=False)
        for col in ("attribute", "size", "first line"):
            ins.add_column(col)
        for k, v in d["inputs"].items():
            size = f"{v['lines']} lines" if v["lines"] > 1 else f"{v['chars']} chars"
            ins.add_row(escape(k), size, escape(_short(v["first"], 70)))
        c.print(ins)

    prov = Table(title="provenance", title_justify="left", show_header=False, box=None,
                 pad_edge=False)
    for k, v in d["provenance"].items():
        prov.add_row(f"[bold]{escape(k)}[/bold]", escape(_short(v)))
    c.print(prov)
