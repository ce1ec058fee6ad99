"""One guarded exit path: every failure is one line on stderr and a documented exit code
(docs/reliability.md), whatever else is installed beside typer."""

from __future__ import annotations

import errno
import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import typer

from uuvgen.cli.common import MAX_LINE, exit_status, guarded, one_line, print_json
from uuvgen.errors import ArtefactError, ConfigError, ResourceError, Terminated, UsageError

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "reliability.md"


def uuvgen(*args, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)],
                          capture_output=True, text=True, env=env, cwd=cwd, timeout=120)


@pytest.mark.parametrize("exc, code, text", [
    (UsageError("-o: bad"), 2, "-o: bad"),
    (ConfigError("m.yaml: rate: bad"), 2, "m.yaml: rate: bad"),
    (ArtefactError("x.h5: not an HDF5 file"), 3, "x.h5: not an HDF5 file"),
    (ResourceError("out.h5: No space left on device"), 5, "out.h5: No space left on device"),
    (OSError(errno.ENOSPC, "No space left on device", ""), 5, "No space left on device"),
    (OSError(errno.EACCES, "Permission denied", "in.yaml"), 5, "in.yaml: Permission denied"),
    (MemoryError("Unable to allocate 7.28 TiB"), 5, "out of memory (Unable to allocate 7.28 TiB)"),
    (RecursionError("maximum recursion depth exceeded"), 5, "recursion limit"),
    (KeyboardInterrupt(), 130, "interrupted"),
    (Terminated(15), 143, "terminated by SIGTERM"),
    (Terminated(1), 129, "terminated by SIGHUP"),
    (ValueError("mission shorter than one sample interval"), 1,
     "internal error: ValueError: mission shorter than one sample interval"),
])
def test_every_exception_has_a_code_and_one_line(exc, code, text):
    got, message = exit_status(exc)
    assert got == code and message is not None and text in message
    assert not message.startswith(":")  # never an empty file name
    assert "\n" not in one_line(message)


def test_broken_pipe_is_silent():
    assert exit_status(BrokenPipeError(errno.EPIPE, "Broken pipe")) == (141, None)


def test_messages_are_one_bounded_line():
    assert one_line("a\nb\r\tc\x00") == "a\\nb\\r\\tc\\x00"
    long = one_line("x" * 50_000)
    assert len(long) < MAX_LINE + 40 and long.endswith("(49000 more characters)")
    assert one_line("30 °/h é") == "30 °/h é"


def test_guarded_maps_an_unexpected_exception(capsys):
    @guarded
    def boom():
        raise ZeroDivisionError("float division by zero")

    with pytest.raises(typer.Exit) as exc:
        boom()
    err = capsys.readouterr().err
    assert exc.value.exit_code == 1
    assert err == ("uuvgen: error: internal error: ZeroDivisionError: float division by zero "
                   "(a bug: UUVGEN_DEBUG=1 shows the traceback)\n")


def test_print_json_is_strict(capsys):
    print_json({"a": math.nan, "b": [1.0, math.inf], "c": "x"})
    assert json.loads(capsys.readouterr().out) == {"a": None, "b": [1.0, None], "c": "x"}


def test_bare_commands_print_help_once():
    for args in ((), ("generate",)):
        r = uuvgen(*args)
        assert r.returncode == 2 and r.stdout.count("Usage:") == 1 and r.stderr == ""


def test_usage_errors_with_a_standalone_click_installed(tmp_path):
    """A click installed beside typer (whose release vendors its own) must not turn usage
    errors into tracebacks: typer raises its bundled click's exceptions."""
    fake = tmp_path / "click"
    fake.mkdir()
    (fake / "__init__.py").write_text("from . import exceptions\n")
    (fake / "exceptions.py").write_text(textwrap.dedent("""
        class ClickException(Exception):
            exit_code = 1
        class UsageError(ClickException):
            exit_code = 2
        class NoArgsIsHelpError(UsageError):
            pass
    """))
    import os

    env = {**os.environ, "PYTHONPATH": f"{tmp_path}{os.pathsep}{ROOT}"}
    check = subprocess.run([sys.executable, "-c", "import click.exceptions"], env=env)
    assert check.returncode == 0
    for args, text in ((("generate", "--bogus"), "generate: No such option: --bogus"),
                       (("generate", "m.yaml", "--seed", "x"), "generate: Invalid value"),
                       (("nosuchcommand",), "No such command")):
        r = uuvgen(*args, env=env)
        assert r.returncode == 2, r.stderr
        assert len(r.stderr.splitlines()) == 1 and text in r.stderr
        assert "Traceback" not in r.stderr
    r = uuvgen(env=env)
    assert r.returncode == 2 and r.stdout.count("Usage:") == 1


def test_os_error_on_an_output_names_it(tmp_path):
    """A directory as -o --force is refused (exit 2, naming it), never `.x.part: Is a
    directory` with exit 1."""
    d = tmp_path / "somedir"
    d.mkdir()
    r = uuvgen("generate", ROOT / "missions" / "table3.yaml", "-o", d, "--force")
    assert r.returncode == 2
    assert r.stderr == f"uuvgen: error: {d}: is a directory; --force replaces only regular " \
        "files\n"


def test_exit_code_table_is_documented():
    """docs/reliability.md lists every code exit_status can return."""
    text = DOC.read_text()
    for code in (0, 1, 2, 3, 4, 5, 129, 130, 141, 143):
        assert f"| {code} " in text, code
