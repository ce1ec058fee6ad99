"""The identification's report derives from the parameter table: the vehicle document
round-trips the fitted parameters, Table 2 lists the table's rows, and two fits compare."""

from __future__ import annotations

import dataclasses
import math

import pytest

from uuvgen.config.loader import validate
from uuvgen.config.vehicle import Vehicle
from uuvgen.identify.report import compare, summary, table2_rows, vehicle_document, vehicle_yaml
from uuvgen.identify.result import LaavFit
from uuvgen.model.params import PARAMETERS, LaavParams, table2


def _fit(params: LaavParams, optimizer: str = "diga", stages=None) -> LaavFit:
    values = params.as_keys()
    return LaavFit(
        params=params, values=values,
        identified={k: True for k in values if not k.endswith("reference_speed")},
        rmse={"speed": 0.01, "yaw": 0.001, "pitch": 0.002, "roll": 0.0003},
        stages=stages or {}, stderr={"xi_1": 0.01}, spread={}, history={}, fits={}, notes=["n"],
        window=(0.0, 2000.0), commands_used={"rudder": True, "stern": True, "speed": False},
        prior_name="paper-table2",
        settings={"optimizer": optimizer, "polish": True, "seed": 0, "population": 50,
                  "generations": 200},
        trial_name="trial.h5", source={"path": "trial.h5", "sha256": "ab"})


def test_the_vehicle_document_round_trips_the_fitted_parameters():
    p = dataclasses.replace(table2(), yaw_gain_speed_exponent=1.5,
                            yaw_gain_reference_speed=2.5, rudder_limit=math.radians(25.0))
    doc = vehicle_document(_fit(p), "0.0")
    v = validate(Vehicle, doc, "doc")
    assert LaavParams.from_vehicle(v) == p.rounded()
    assert doc["provenance"]["trial_sha256"] == "ab" and doc["name"] == "trial-identified"
    assert doc["yaw"]["rudder_limit"] == "25 deg"      # the prior's limit is carried over
    text = vehicle_yaml(doc, _fit(p), "trial.h5")
    assert text.startswith("# LAAV vehicle identified by `uuvgen identify` from trial.h5")


def test_table2_lists_the_tables_rows_in_display_units():
    p = table2()
    rows = table2_rows(_fit(p))
    assert [r["key"] for r in rows] == [q.key for q in PARAMETERS if q.in_table2]
    by_key = {r["key"]: r for r in rows}
    assert by_key["K_dwz"]["value"] == pytest.approx(1.2197, rel=1e-12)
    assert by_key["K_dwz"]["unit"] == "deg/s/rad"
    assert by_key["xi_1"]["stderr"] == 0.01 and by_key["xi_2"]["stderr"] is None
    s = summary(_fit(p))
    assert s["rmse"]["yaw"]["units"] == "deg/s"
    assert s["gain_reference_speed_mps"] == {"yaw": None, "pitch": None}
    assert s["gain_reference_command_rad"] == {"yaw": None, "pitch": None}
    law = summary(_fit(dataclasses.replace(p, yaw_gain_command_exponent=0.77,
                                           yaw_gain_reference_command=math.radians(2.6))))
    assert law["gain_reference_command_rad"]["yaw"] == pytest.approx(math.radians(2.6))
    by_key = {r["key"]: r for r in law["table2"]}
    assert by_key["yaw_gain_command_exponent"]["value"] == pytest.approx(0.77)


def test_compare_names_the_lowest_rmse_and_ties():
    a = _fit(table2(), "diga", {"yaw": {"global": 2.0, "polish": 1.0, "final": 0.9}})
    b = _fit(table2(), "de", {"yaw": {"global": 1.0, "final": 0.8}})
    row = compare(a, b)["yaw"]
    assert row["lowest"] == "tie: de, diga+polish"
    assert row["diga final"] == 0.9 and row["de"] == 1.0
    c = _fit(table2(), "de", {"yaw": {"global": 3.0}})
    assert compare(a, c)["yaw"]["lowest"] == "diga+polish"
