"""Sensor suites derived from the shipped ones, for the aiding-sensor tests."""

from __future__ import annotations

import yaml

from helpers import VEHICLES


def mounting_free_suite(path):
    """remus100.yaml with every lever arm, misalignment and latency zero (noise kept)."""
    suite = yaml.safe_load((VEHICLES / "sensors" / "remus100.yaml").read_text())
    for spec in suite.values():
        if isinstance(spec, dict):
            spec.update(lever_arm=["0 m"] * 3, latency="0 s")
            if "misalignment" in spec:
                spec["misalignment"] = ["0 deg"] * 3
    path.write_text(yaml.safe_dump(suite))
    return path
