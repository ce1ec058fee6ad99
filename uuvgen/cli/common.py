"""Shared CLI plumbing: error mapping to one line + exit code, stdout/stderr helpers."""

from __future__ import annotations

import contextlib
import functools
import json
import math
import os
import sys
from collections.abc import Callable
from typing import Any

import typer

from uuvgen.errors import PENDING, raise_pending

DEBUG = os.environ.get("UUVGEN_DEBUG", "") not in ("", "0")
MAX_LINE = 1000  # characters of an error line; the rest is cut, saying how much


REDELIVER_S = 0.25  # a signal's exception is raised again this often until it lands


def _on_signal(signum: int, frame: Any) -> None:
    import signal

    if not PENDING:
        PENDING.append(signum)
    # a raise may be swallowed (in a weakref callback, a __del__): raise again soon
    if _swallowing(frame):
        signal.setitimer(signal.ITIMER_REAL, 0.01)
        return
    signal.setitimer(signal.ITIMER_REAL, REDELIVER_S)
    raise_pending()


def _on_alarm(signum: int, frame: Any) -> None:
    import signal

    if PENDING:
        signal.setitimer(signal.ITIMER_REAL, 0.01 if _swallowing(frame) else REDELIVER_S)
        if not _swallowing(frame):
            raise_pending()


def _swallowing(frame: Any) -> bool:
    """Whether an exception raised in ``frame`` would be swallowed by Python (a weakref
    callback or a finaliser: "Exception ignored in ...")."""
    code = getattr(frame, "f_code", None)
    return code is not None and (code.co_name in ("__del__", "remove", "_remove_dead_weakref")
                                 or code.co_filename.endswith("weakref.py"))


def _unraisable(info: Any) -> None:
    """Silence a signal's exception that Python could not raise (it is raised again)."""
    from uuvgen.errors import Terminated

    if info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt | Terminated):
        return
    sys.__unraisablehook__(info)


def delivered() -> None:
    """The process is ending (a signal's exception reached the top, or any exit): stop
    re-raising, and ignore further signals while the error is reported."""
    import signal

    if not PENDING:
        return
    with contextlib.suppress(Exception):
        for sig in (signal.SIGALRM, signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_IGN)
        signal.setitimer(signal.ITIMER_REAL, 0)


def install_signal_handlers() -> None:
    """SIGINT, SIGTERM and SIGHUP raise KeyboardInterrupt / :class:`~uuvgen.errors.Terminated`
    (again every REDELIVER_S until the exception reaches the top), so temporaries are
    removed and nothing is published. Only in the main thread; an ignored signal (nohup)
    stays ignored."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        if signal.getsignal(sig) == signal.SIG_IGN:
            continue
        signal.signal(sig, _on_signal)
    signal.signal(signal.SIGALRM, _on_alarm)
    sys.unraisablehook = _unraisable


def one_line(message: str) -> str:
    """``message`` as one line: control characters escaped, at most MAX_LINE characters."""
    text = "".join(c if c.isprintable() or c == " " else
                   {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(c, f"\\x{ord(c):02x}")
                   if ord(c) < 0x100 else f"\\u{ord(c):04x}" for c in str(message))
    if len(text) > MAX_LINE:
        cut = len(text) - MAX_LINE
        text = f"{text[:MAX_LINE]}... ({cut} more characters)"
    return text


def fail(message: str, code: int = 2) -> None:
    """Print one line on stderr and exit with ``code``."""
    with contextlib.suppress(Exception):
        sys.stderr.write(f"uuvgen: error: {one_line(message)}\n")
        sys.stderr.flush()
    raise typer.Exit(code)


def _looks_like_usage_error(exc: BaseException) -> bool:
    """A click-style usage error, from typer's bundled click or any installed click."""
    code = getattr(exc, "exit_code", None)
    return callable(getattr(exc, "format_message", None)) and isinstance(code, int) and \
        any(c.__name__ in ("UsageError", "ClickException") for c in type(exc).__mro__)


def exit_status(exc: BaseException) -> tuple[int, str | None]:
    """The exit code and the one-line message (None: exit silently) for ``exc``."""
    import signal

    from uuvgen.errors import (
        EXIT_INTERNAL,
        EXIT_RESOURCE,
        EXIT_SIGNAL_BASE,
        Terminated,
        UuvgenError,
    )

    if isinstance(exc, UuvgenError):
        return exc.exit_code, str(exc)
    if isinstance(exc, KeyboardInterrupt):
        return EXIT_SIGNAL_BASE + signal.SIGINT, "interrupted"
    if isinstance(exc, Terminated):
        return EXIT_SIGNAL_BASE + exc.signum, \
            f"terminated by {signal.Signals(exc.signum).name}"
    if isinstance(exc, BrokenPipeError):  # the reader of stdout went away
        return EXIT_SIGNAL_BASE + signal.SIGPIPE, None
    if isinstance(exc, MemoryError):
        detail = str(exc).strip()
        return EXIT_RESOURCE, "out of memory" + (f" ({detail})" if detail else "")
    if isinstance(exc, RecursionError):
        return EXIT_RESOURCE, ("input nested too deeply (Python's recursion limit was "
                               "reached)")
    if isinstance(exc, OSError):
        from uuvgen.io.publish import os_reason

        name = exc.filename
        return EXIT_RESOURCE, (f"{name}: {os_reason(exc)}" if name not in (None, "")
                               else os_reason(exc))
    if _looks_like_usage_error(exc):
        ctx = getattr(exc, "ctx", None)
        sub = _subcommand_path(ctx)
        path = f"uuvgen {sub}" if sub else "uuvgen"
        format_message: Callable[[], str] = exc.format_message  # type: ignore[attr-defined]
        text = format_message()
        return int(getattr(exc, "exit_code", 2) or 2), \
            f"{sub + ': ' if sub else ''}{text} (see {path} --help)"
    first = (str(exc).strip().splitlines() or [""])[0]
    return EXIT_INTERNAL, (f"internal error: {type(exc).__name__}: {first} (a bug: "
                           "UUVGEN_DEBUG=1 shows the traceback)")


def _subcommand_path(ctx: Any) -> str:
    """The sub-command names of a click context (``"export"``), without the program's
    name, however it was started (``uuvgen``, ``python -m uuvgen``)."""
    names = []
    while ctx is not None and getattr(ctx, "parent", None) is not None:
        names.append(str(ctx.info_name or ""))
        ctx = ctx.parent
    return " ".join(reversed([n for n in names if n]))


def _silence_stdout() -> None:
    """After a broken pipe: point stdout at /dev/null so the final flush cannot fail."""
    with contextlib.suppress(Exception):
        nul = os.open(os.devnull, os.O_WRONLY)
        os.dup2(nul, sys.stdout.fileno())
        os.close(nul)


def report(exc: BaseException) -> int:
    """Print ``exc`` as one line on stderr (or nothing); return its exit code."""
    delivered()
    artefact = sys.modules.get("uuvgen.io.artefact")
    if artefact is not None:
        artefact.bury(exc)  # its traceback may hold handles of an abandoned HDF5 file
    code, message = exit_status(exc)
    if message is None:
        _silence_stdout()
    else:
        with contextlib.suppress(Exception):
            sys.stderr.write(f"uuvgen: error: {one_line(message)}\n")
            sys.stderr.flush()
    return code


def finish(code: int) -> None:
    """End the process with ``code``. After an HDF5 file was abandoned on a failed write,
    without interpreter teardown (``os._exit``), which would release its handles."""
    delivered()
    artefact = sys.modules.get("uuvgen.io.artefact")  # (not imported: nothing to bury)
    if artefact is not None and artefact.poisoned():
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):
                stream.flush()
        os._exit(code)
    sys.exit(code)


def guarded(func: Callable) -> Callable:
    """Run a command body; every failure becomes one line on stderr and its exit code
    (docs/reliability.md). ``UUVGEN_DEBUG=1`` re-raises, for the traceback."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any):
        try:
            return func(*args, **kwargs)
        except (typer.Exit, SystemExit, GeneratorExit):
            raise
        except BaseException as exc:
            from uuvgen.errors import Terminated

            if DEBUG and not isinstance(exc, KeyboardInterrupt | Terminated):
                raise
            raise typer.Exit(report(exc)) from None

    return wrapper


def finite_json(obj: Any) -> Any:
    """``obj`` with NaN and infinities as None (strict JSON has no such numbers)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite_json(v) for v in obj]
    return obj


def print_json(obj: Any) -> None:
    """Print ``obj`` as strict JSON (non-finite numbers as null) on stdout."""
    try:
        text = json.dumps(obj, indent=2, allow_nan=False)
    except ValueError:
        text = json.dumps(finite_json(obj), indent=2, allow_nan=False)
    sys.stdout.write(text + "\n")


def console(stderr: bool = False):
    """A rich console on stdout (or stderr). Piped or redirected (not a terminal), lines are
    not wrapped at 80 columns: a summary's line stays one line for grep and friends."""
    from rich.console import Console

    stream = sys.stderr if stderr else sys.stdout
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    if tty or os.environ.get("COLUMNS"):
        return Console(stderr=stderr, highlight=False)
    return Console(stderr=stderr, highlight=False, width=100_000, soft_wrap=True)


def show_progress() -> bool:
    """Progress bars only on an interactive terminal (stderr)."""
    return sys.stderr.isatty()


def cli_quantity(text: str | None, unit: str, option: str) -> float | None:
    """A command-line quantity: a bare number in ``unit``, or a number with its own units
    ("2 min", "10 Hz"); None passes through. Bad text is a UsageError naming ``option``."""
    if text is None:
        return None
    import math

    from uuvgen.config.units import parse_quantity
    from uuvgen.errors import UsageError

    text = str(text).strip()
    try:
        if any(c.isalpha() for c in text.replace("e", "").replace("E", "")):
            return parse_quantity(text, unit)
        value = float(text)
        if not math.isfinite(value):
            raise ValueError(f"expected a finite number in {unit}")
        return value
    except ValueError as exc:
        raise UsageError(f"{option}: {exc} (got {text!r})") from None
