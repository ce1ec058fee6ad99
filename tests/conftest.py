"""Shared fixtures. Constants and helpers live in the ``helpers`` package (``tests/helpers``)."""

from __future__ import annotations

import pytest
from helpers import DATA, TABLE2, write_yaml


@pytest.fixture(scope="session")
def data_dir():
    """The folder of the shared trial logs (see ``helpers.find_data``); skips when absent."""
    if not (DATA / "remus100_trialG_1hz.csv").is_file():
        pytest.skip(f"the shared trial logs are not present ({DATA}; set UUVGEN_DATA)")
    return DATA


@pytest.fixture
def make_mission(tmp_path):
    """Write a mission (and optionally a vehicle/IMU) into tmp_path; returns its path."""

    def _make(segments, start=None, rate="10 Hz", vehicle=None, imu=None, seed=0, name="m",
              gravity=None, current=None):
        vpath = write_yaml(tmp_path / f"{name}.vehicle.yaml", vehicle or TABLE2)
        mission = {
            "schema_version": 1,
            "name": name,
            "vehicle": vpath.name,
            "rate": rate,
            "seed": seed,
            "start": start or {"lat": "30.6333 deg", "lon": "120.2 deg", "depth": "10 m",
                               "heading": "89.25 deg", "speed": "0 m/s"},
            "segments": segments,
        }
        if gravity:
            mission["gravity"] = gravity
        if current is not None:
            mission["current"] = current
        if imu is not None:
            mission["imu"] = str(write_yaml(tmp_path / f"{name}.imu.yaml", imu).name)
        return write_yaml(tmp_path / f"{name}.yaml", mission)

    return _make


@pytest.fixture(scope="session")
def fuzz_assets(tmp_path_factory):
    """Valid inputs for the fuzz tests (helpers.fuzz.campaign.make_assets): the review's base
    mission/vehicle/IMU and a run generated from them; with the shared logs, also a 300-row
    trial (CSV and imported), its segments and an evaluation."""
    from helpers.fuzz import campaign

    has_data = (DATA / "remus100_trialG_1hz.csv").is_file()
    return campaign.make_assets(tmp_path_factory.mktemp("fuzz-assets"), DATA if has_data else None)
