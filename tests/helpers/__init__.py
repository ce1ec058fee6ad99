"""Shared test helpers: repository paths, the shared trial logs, YAML writing, Table 2.

Tests import from here (``from helpers import DATA``; ``tests/`` is on ``sys.path`` through
pytest's rootdir conftest), never from ``conftest``. Synthetic trials live in the
``helpers.identify_synth`` and ``helpers.segment_synth`` modules; the fuzz harness in
``helpers.fuzz``.
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
MISSIONS = ROOT / "missions"
VEHICLES = ROOT / "vehicles"

# A file every copy of the shared logs holds; used to tell the folder from an empty one.
_MARKER = "remus100_trialG_1hz.csv"


def find_data() -> Path:
    """The shared trial logs: ``$UUVGEN_DATA``, else ``../shared/data`` beside the checkout,
    else ``/work/shared/data`` (this workplace's copy, which a clone elsewhere still sees).
    When none holds the logs, the first candidate is returned and tests that need the logs
    skip, naming it."""
    candidates = [os.environ.get("UUVGEN_DATA"), ROOT.parent / "shared" / "data", "/work/shared/data"]
    for cand in candidates:
        if cand and (Path(cand) / _MARKER).is_file():
            return Path(cand)
    first = next(c for c in candidates if c)
    return Path(first)


DATA = find_data()


def write_yaml(path: Path, data: dict) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def read_yaml(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


# The paper's vehicle, read from vehicles/table2.yaml (the one copy of Table 2). Its explicit
# roll recovery equals the turning dynamics, which is what an absent recovery means, and its
# trim is 0, the default: the same vehicle as a dict without them.
TABLE2 = read_yaml(VEHICLES / "table2.yaml")
