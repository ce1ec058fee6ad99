"""Command-line conventions: -V/--version, one error prefix, help notation (``--force``,
``RUN``), shell completion, ``--json -q``, -q on every reporting command, ``schema -o``,
no wrapping when stdout is not a terminal."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from uuvgen import __version__

COMMANDS = ("generate", "check", "schema", "import", "evaluate", "segment", "identify",
            "export", "plot", "info")


def uuvgen(*args, env=None, cwd=None):
    e = {k: v for k, v in os.environ.items() if k != "COLUMNS"}
    e.update(env or {})
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)],
                          capture_output=True, text=True, env=e, cwd=cwd, timeout=120)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """A 1 Hz Table 3 run, written once."""
    from helpers import MISSIONS

    d = tmp_path_factory.mktemp("cli")
    p = uuvgen("generate", MISSIONS / "table3.yaml", "-o", d / "t.h5", "--rate", "1", "-q")
    assert p.returncode == 0, p.stderr
    return d / "t.h5"


@pytest.mark.parametrize("flag", ["-V", "--version"])
def test_version(flag):
    p = uuvgen(flag)
    assert p.returncode == 0 and p.stdout == f"uuvgen {__version__}\n" and p.stderr == ""


@pytest.mark.parametrize("args", [("-Z",), ("export", "x.h5", "-f", "tum"), ("nosuch",)])
def test_usage_errors_have_one_prefix(args):
    p = uuvgen(*args)
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("uuvgen: error: ")
    assert "uuvgen: " not in p.stderr[len("uuvgen: error: "):].split("(see")[0]


@pytest.mark.parametrize("command", COMMANDS)
def test_help_notation(command):
    p = uuvgen(command, "--help")
    assert p.returncode == 0
    text = p.stdout
    assert "<bool>" not in text                      # flags take no value
    usage = next(line for line in text.splitlines() if "Usage:" in line)
    assert "{" not in usage and "}" not in usage     # arguments in capitals, RUN not {run}
    if command == "export":
        assert "[OPTIONS] RUN" in usage
        assert "--force " in text and "[pitch roll yaw]" in text  # not eaten as markup


def test_shell_completion():
    """Completion answers through the installed ``uuvgen`` script (the variable is named
    after the program: _UUVGEN_COMPLETE)."""
    script = Path(sys.executable).parent / "uuvgen"
    if not script.is_file():
        pytest.skip(f"no installed uuvgen script beside {sys.executable} (pip install -e .)")

    def complete(words, cword):
        env = {**os.environ, "_UUVGEN_COMPLETE": "complete_bash", "COMP_WORDS": words,
               "COMP_CWORD": str(cword)}
        return subprocess.run([str(script)], capture_output=True, text=True, env=env,
                              timeout=60)

    p = complete("uuvgen exp", 1)
    assert p.returncode == 0 and p.stdout.split() == ["export"]
    p = complete("uuvgen export x --fr", 3)
    assert set(p.stdout.split()) == {"--frame", "--from"}
    assert "--install-completion" in uuvgen("--help").stdout


def test_json_with_quiet_is_only_the_json(run, tmp_path):
    """--json prints the JSON on stdout, -q silences the rest (notes): together, only JSON."""
    p = uuvgen("export", run, "-f", "tum", "-o", tmp_path / "a.tum", "--json", "-q")
    assert p.returncode == 0 and p.stderr == ""
    assert json.loads(p.stdout)["format"] == "tum"
    p = uuvgen("export", run, "-f", "tum", "-o", tmp_path / "b.tum")
    assert "note: TUM holds poses only" in p.stderr      # (the note -q silenced)
    p = uuvgen("check", run, "--json", "-q")
    assert p.returncode == 0 and "horizontal_m" in json.loads(p.stdout)


@pytest.mark.parametrize("command", ["check", "info"])
def test_quiet_prints_nothing(run, command):
    p = uuvgen(command, run, "-q")
    assert p.returncode == 0 and p.stdout == "" and p.stderr == ""
    assert uuvgen(command, run).stdout != ""


def test_info_quiet_still_fails_on_a_bad_file(tmp_path):
    bad = tmp_path / "bad.h5"
    bad.write_bytes(b"not hdf5")
    p = uuvgen("info", bad, "-q")
    assert p.returncode == 3 and p.stdout == "" and p.stderr.count("\n") == 1


def test_evaluate_quiet(run):
    p = uuvgen("evaluate", run, "--reference", run, "-q")
    assert p.returncode == 0 and p.stdout == ""


def test_schema_output(tmp_path):
    out = tmp_path / "m.json"
    p = uuvgen("schema", "mission", "-o", out)
    assert p.returncode == 0 and p.stdout == ""
    assert json.loads(out.read_text()) == json.loads(uuvgen("schema", "mission").stdout)
    p = uuvgen("schema", "mission", "-o", out)
    assert p.returncode == 2 and "--force" in p.stderr
    assert uuvgen("schema", "imu", "-o", out, "--force").returncode == 0
    assert "AccelErrors" in out.read_text()


def test_no_wrapping_when_piped(run, tmp_path):
    deep = tmp_path / ("a-rather-long-directory-name-" * 4)
    deep.mkdir()
    out = deep / "run.tum"
    p = uuvgen("export", run, "-f", "tum", "-o", out)
    assert p.returncode == 0
    lines = p.stdout.splitlines()
    assert any(line.split(None, 1)[1].strip() == str(out) for line in lines
               if line.startswith("output"))
    origin = next(line for line in lines if line.startswith("origin"))
    assert origin.rstrip().endswith("(x east, y north, z up)")
