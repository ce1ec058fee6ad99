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
    add_completion=True,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)


_registered = False


def _conventional_help() -> None:
    """Help in the usual notation (``--force``, not ``--force <bool>``; ``RUN``, not
    ``{run}``): typer >= 0.2x prints a type after every option, flags included, and braces
    around required arguments. Applied where those hooks exist; older typers already print
    the usual notation."""
    core = getattr(typer, "core", None)
    opt = getattr(core, "TyperOption", None)
    arg = getattr(core, "TyperArgument", None)
    if opt is not None and hasattr(opt, "display_type_rich"):
        shown = opt.display_type_rich

        def display_type_rich(self, ctx):
            if getattr(self, "is_flag", False) or getattr(self, "count", False):
                return None
            return shown(self, ctx)

        opt.display_type_rich = display_type_rich
    if arg is not None and hasattr(arg, "_usage_display_name"):
        def _name(self) -> str:
            return str(self.metavar or self.name).upper()

        def _usage_display_name(self) -> str:
            name = _name(self) if self.required else f"[{_name(self)}]"
            return name + ("..." if self.nargs != 1 else "")

        def _rich_display_name(self) -> str:
            return _name(self) + ("..." if self.metavar is None and self.nargs != 1 else "")

        arg._usage_display_name = _usage_display_name
        if hasattr(arg, "_rich_display_name"):
            arg._rich_display_name = _rich_display_name
        if hasattr(arg, "display_type_rich"):
            arg.display_type_rich = lambda self, ctx: None


_conventional_help()


def _register() -> None:
    """Add every command to ``app`` (once)."""
    global _registered
    if _registered:
        return
    _registered = True
    from uuvgen.cli import (
        batch,
        check,
        evaluate,
        export,
        generate,
        identify,
        import_,
        info,
        navigate,
        plan,
        plot,
        schema,
        segment,
    )

    for module in (generate, check, schema, import_, evaluate, segment, identify, export, plot,
                   info, navigate, batch, plan):
        module.register(app)


def _is_no_args_help(exc: BaseException) -> bool:
    """Typer's "bare command: show its help" signal (from whichever click it bundles)."""
    return any(c.__name__ == "NoArgsIsHelpError" for c in type(exc).__mro__)


def main() -> None:
    """Entry point. Every failure is one line on stderr and a documented exit code
    (docs/reliability.md): usage errors 2, whatever click is installed beside typer."""
    import sys

    from uuvgen.cli.common import DEBUG, finish, install_signal_handlers, report

    if not DEBUG:
        # numpy's RuntimeWarnings (overflow on absurd input) and library deprecations are
        # not messages for the user: every outcome is one line (results are checked for
        # finiteness where it matters); UUVGEN_DEBUG=1 shows them.
        import warnings

        warnings.simplefilter("ignore")
    install_signal_handlers()
    try:
        _register()
        rv = app(standalone_mode=False)
    except SystemExit:
        raise
    except typer.Exit as exc:
        from uuvgen.errors import PENDING

        if PENDING and exc.exit_code == 130:  # typer turned our KeyboardInterrupt into this
            sys.stderr.write("uuvgen: error: interrupted\n")
        finish(exc.exit_code)
    except typer.Abort:
        sys.stderr.write("uuvgen: error: aborted\n")
        finish(130)
    except BaseException as exc:  # noqa: BLE001 - the one exit path
        if _is_no_args_help(exc):  # a bare command: its help, once, on stdout
            text = exc.format_message() if hasattr(exc, "format_message") else ""
            if text.strip():  # (typer's rich help printed itself when the error was made)
                sys.stdout.write(text.rstrip("\n") + "\n")
            sys.exit(2)
        from uuvgen.cli.common import DEBUG
        from uuvgen.errors import Terminated

        if DEBUG and not isinstance(exc, KeyboardInterrupt | Terminated):
            raise
        finish(report(exc))
    finish(rv if isinstance(rv, int) else 0)


@app.callback(invoke_without_command=True)
def _root(
    ctx: typer.Context,
    version: bool = typer.Option(False, "-V", "--version",
                                 help="Print the version (uuvgen X.Y.Z) and exit."),
) -> None:
    if version:
        from uuvgen import __version__

        typer.echo(f"uuvgen {__version__}")
        raise typer.Exit(0)
    if ctx.invoked_subcommand is None:
        text = ctx.get_help()  # rich help prints itself and returns ""
        if text.strip():
            typer.echo(text)
        raise typer.Exit(2)
