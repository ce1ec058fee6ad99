"""The ``uuvgen`` Typer application. Commands live in sibling modules and import the
library lazily inside their bodies, so ``uuvgen --help`` stays instant."""

from __future__ import annotations

import os

# numpy asks the kernel for transparent huge pages on large arrays (madvise). Where THP
# defrag is "madvise" (common on VMs) every first touch then pays for direct compaction:
# allocating the 1 kHz outputs cost seconds. Decline it, unless the user chose otherwise.
# (Read by numpy at import; the CLI imports numpy only inside commands.)
os.environ.setdefault("NUMPY_MADVISE_HUGEPAGE", "0")

import typer  # noqa: E402

app = typer.Typer(
    name="uuvgen",
    help="High-fidelity UUV motion data: LAAV model -> truth AVP + IMU; trial logs in; scores out.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


def _register() -> None:
    from uuvgen.cli import check, generate, schema

    for module in (generate, check, schema):
        module.register(app)
    # Commands added by later issues register themselves here when present.
    import importlib

    for name in ("import_", "evaluate", "segment", "identify", "export", "plot", "info"):
        try:
            mod = importlib.import_module(f"uuvgen.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"uuvgen.cli.{name}":
                raise
            continue
        mod.register(app)


def _click_exceptions():
    # typer >= 0.23 vendors click as typer._click and raises its exceptions even when click
    # itself is installed too (mkdocs, in the docs extra, brings it): ask typer's copy first.
    try:
        from typer._click import exceptions
    except ImportError:  # pragma: no cover - typer < 0.23 depends on click
        from click import exceptions
    return exceptions


def main() -> None:
    """Entry point. Usage errors become one line on stderr and exit code 2."""
    import sys

    _register()
    exc_mod = _click_exceptions()
    no_args = getattr(exc_mod, "NoArgsIsHelpError", ())
    try:
        rv = app(standalone_mode=False)
    except no_args as exc:  # a bare command: show its help
        sys.stdout.write(exc.ctx.get_help() + "\n")
        sys.exit(2)
    except exc_mod.UsageError as exc:
        where = f"{exc.ctx.command_path}: " if exc.ctx is not None else ""
        sys.stderr.write(f"uuvgen: error: {where}{exc.format_message()} (see --help)\n")
        sys.exit(2)
    except typer.Abort:
        sys.stderr.write("uuvgen: error: aborted\n")
        sys.exit(130)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    sys.exit(rv if isinstance(rv, int) else 0)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: bool = typer.Option(False, "--version", help="Print the version and exit."),
) -> None:
    if version:
        from uuvgen import __version__

        typer.echo(__version__)
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:
        typer.echo(ctx.get_help())
        raise typer.Exit(2)
