"""The manual builds: `mkdocs build --strict` (every warning an error: a broken link or anchor,
a page missing from the nav, a docstring the API reference cannot render), and what it
promises is there."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = ("generate", "check", "schema", "import", "evaluate", "segment", "identify",
            "export", "plot", "info", "navigate", "batch", "plan")


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    r = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "WARNING" not in r.stderr, r.stderr
    return out


def test_strict_build_has_a_guide_page_per_command(site):
    for cmd in COMMANDS:
        page = site / "guide" / f"{cmd}.html"
        assert page.is_file(), page
        assert f"uuvgen {cmd}" in page.read_text()


def test_api_reference_is_rendered_from_the_docstrings(site):
    # a function of each stage, rendered with its docstring, under its full name
    for page, name in (("generate", "uuvgen.generate.generate"), ("segment", "uuvgen.segment.gpr"),
                       ("identify", "uuvgen.identify.diga"), ("nav", "uuvgen.nav.strapdown"),
                       ("io", "uuvgen.io.artefact"), ("evaluate", "uuvgen.evaluate.metrics")):
        html = (site / "reference" / f"{page}.html").read_text()
        assert f'id="{name}"' in html, (page, name)


def test_every_package_module_is_in_the_reference(site):
    # package pages list their submodules: a new module appears without editing the manual
    ids = set()
    for page in (site / "reference").glob("*.html"):
        ids |= set(re.findall(r'id="(uuvgen[\w.]*)"', page.read_text()))
    public = []
    for path in (ROOT / "uuvgen").rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        if "cli" in parts or any(p.startswith("_") for p in parts):
            continue
        public.append(".".join(parts))
    missing = sorted(m for m in public if m not in ids)
    assert not missing, missing


def test_nothing_points_users_at_the_shared_folder():
    # a user has no ../shared/: the example logs are found through UUVGEN_DATA
    for path in [ROOT / "README.md", *(ROOT / "docs").rglob("*.md"), *(ROOT / "uuvgen").rglob("*.py")]:
        text = path.read_text()
        assert "../shared" not in text and "shared/DESIGN" not in text, path


@pytest.mark.parametrize("cmd", COMMANDS)
def test_help_points_at_the_commands_guide_page(cmd):
    r = subprocess.run([sys.executable, "-m", "uuvgen", cmd, "--help"], cwd=ROOT,
                       capture_output=True, text=True, env={**os.environ, "COLUMNS": "200"})
    assert r.returncode == 0, r.stderr
    link = re.search(r"Guide: (docs/guide/(\w+)\.md)", r.stdout)
    assert link and link.group(2) == cmd, r.stdout
    assert (ROOT / link.group(1)).is_file()
    assert "README" not in r.stdout


def test_readme_links_resolve():
    # the README is outside the built site, so mkdocs does not check its links
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", (ROOT / "README.md").read_text())
    local = [link for link in links if "://" not in link]
    assert local, "the README links to the manual"
    missing = [link for link in local if not (ROOT / link).exists()]
    assert not missing, missing
