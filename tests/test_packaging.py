"""The wheel: built from the source tree, installed in a fresh venv with nothing of the
source tree on its path, it carries its metadata (SPDX license, LICENSE file, classifiers)
and runs ``uuvgen --help`` and a tiny generate -> check.

The fresh venv gets the wheel with ``--no-deps`` and sees the already installed
dependencies through a ``.pth`` line naming this interpreter's site-packages (a path line:
no editable-install hook of the source tree is loaded), so the test needs no index and fits
in ``make test``; ``make test-wheel`` (``UUVGEN_WHEEL_DEPS=1``) installs the dependencies
from the index as a user's ``pip install`` would."""

from __future__ import annotations

import email
import os
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest
from helpers import ROOT

pytestmark = pytest.mark.packaging


def _run(cmd, cwd, timeout=600, env=None):
    p = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True,
                       timeout=timeout, env=env)
    assert p.returncode == 0, f"{cmd[:4]}: exit {p.returncode}\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
    return p


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    # copy the tree without build debris, so the wheel is made from the sources alone
    src = out / "src"
    _run(["git", "-C", ROOT, "ls-files", "-z"], ROOT)  # a checkout (fails loudly otherwise)
    files = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-co", "--exclude-standard",
                            "-z"], capture_output=True, check=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        f = ROOT / rel
        if f.is_file() and not rel.startswith(("tests/", "docs/", "benchmarks/")):
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            (src / rel).write_bytes(f.read_bytes())
    p = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", out / "dist", src],
             out)
    assert "SetuptoolsDeprecationWarning" not in p.stderr and "deprecated" not in p.stderr
    (whl,) = (out / "dist").glob("uuvgen-*.whl")
    return whl


def test_wheel_metadata(wheel):
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        meta_name = next(n for n in names if n.endswith(".dist-info/METADATA"))
        meta = email.message_from_bytes(z.read(meta_name))
    assert meta["License-Expression"] == "MIT"
    assert any(n.endswith("licenses/LICENSE") for n in names)
    assert meta["Author"] or meta["Author-email"]
    assert "Programming Language :: Python :: 3.11" in meta.get_all("Classifier")
    assert meta["Keywords"]
    assert any(n.startswith("uuvgen/resources/") and n.endswith(".yaml") for n in names)
    assert "uuvgen/py.typed" in names
    assert not any(n.startswith(("tests/", "docs/")) for n in names)


def test_wheel_runs_in_a_fresh_venv(wheel, tmp_path):
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, clear=True).create(env_dir)
    py = env_dir / "bin" / "python"
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    if os.environ.get("UUVGEN_WHEEL_DEPS"):
        _run([py, "-m", "pip", "install", "-q", wheel], tmp_path, timeout=1800, env=clean)
    else:
        _run([py, "-m", "pip", "install", "-q", "--no-deps", wheel], tmp_path, env=clean)
        site = Path(_run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         tmp_path, env=clean).stdout.strip())
        (site / "zz_uuvgen_test_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    where = _run([py, "-c", "import uuvgen; print(uuvgen.__file__)"], tmp_path, env=clean)
    assert Path(where.stdout.strip()).is_relative_to(env_dir)       # the wheel's copy
    exe = env_dir / "bin" / "uuvgen"
    p = _run([exe, "--help"], tmp_path, env=clean)
    assert "generate" in p.stdout and "export" in p.stdout
    assert _run([exe, "--version"], tmp_path, env=clean).stdout.startswith("uuvgen ")
    # generate -> check with the installed package, on a copy of Table 3's inputs
    import shutil

    shutil.copytree(ROOT / "vehicles", tmp_path / "vehicles")
    (tmp_path / "missions").mkdir()
    shutil.copy(ROOT / "missions" / "table3.yaml", tmp_path / "missions")
    _run([exe, "generate", "missions/table3.yaml", "-o", "r.h5", "--rate", "1", "-q"], tmp_path,
         env=clean)
    p = _run([exe, "check", "r.h5", "--json"], tmp_path, env=clean)
    assert '"horizontal_m"' in p.stdout
