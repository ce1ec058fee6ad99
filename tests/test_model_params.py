"""The vehicle parameter table (``uuvgen.model.params``): one row per term, every vocabulary
derived from it, and the vehicle file round trip."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pydantic
import pytest
import yaml

from uuvgen.config.loader import validate
from uuvgen.config.vehicle import Vehicle
from uuvgen.model.params import (
    BY_KEY,
    BY_NAME,
    CHANNELS,
    PARAMETERS,
    LaavParams,
    channel_rows,
    table2,
    table2_text,
)

ROOT = Path(__file__).resolve().parents[1]


def _leaf_paths(model: type[pydantic.BaseModel], prefix: str = "") -> set[str]:
    out = set()
    for name, info in model.model_fields.items():
        sub = [a for a in getattr(info.annotation, "__args__", (info.annotation,))
               if isinstance(a, type) and issubclass(a, pydantic.BaseModel)]
        if sub:
            out |= _leaf_paths(sub[0], f"{prefix}{name}.")
        else:
            out.add(f"{prefix}{name}")
    return out


def test_every_vehicle_field_has_one_row_and_every_row_a_field():
    meta = {"schema_version", "name", "description", "provenance"}
    paths = _leaf_paths(Vehicle) - meta
    rows = [p.path for p in PARAMETERS]
    assert len(rows) == len(set(rows))
    assert paths == set(rows)


def test_every_laavparams_field_has_a_row_and_only_derived_rows_are_properties():
    names = [f.name for f in dataclasses.fields(LaavParams)]
    assert names == [p.name for p in PARAMETERS if p.kind != "derived"]
    for p in PARAMETERS:
        if p.kind == "derived":
            assert isinstance(getattr(LaavParams, p.name), property)
    assert len(BY_KEY) == len(PARAMETERS) == len(BY_NAME)
    assert {p.channel for p in PARAMETERS} == set(CHANNELS)


def test_table2_is_the_packaged_file_and_vehicles_links_to_it():
    assert (ROOT / "vehicles" / "table2.yaml").read_text() == table2_text()
    p = table2()
    assert p.surge_zeta == 1.1098 and p.yaw_zeta == 0.4231 and p.pitch_omega_n == 0.0656
    assert p.yaw_gain == pytest.approx(math.radians(1.2197), rel=1e-15)
    assert p.recovery_decay == pytest.approx(0.6183 * 0.0299, rel=1e-15)
    assert p.rudder_limit is None and p.stern_limit is None


def _roundtrip(p: LaavParams) -> LaavParams:
    return LaavParams.from_vehicle(validate(Vehicle, p.to_vehicle_doc(), "doc"))


def test_table2_round_trips_through_the_vehicle_file_exactly():
    p = table2()
    assert _roundtrip(p) == p
    # and through YAML text, as generate reads it
    doc = yaml.safe_load(yaml.safe_dump(p.to_vehicle_doc()))
    assert LaavParams.from_vehicle(validate(Vehicle, doc, "doc")) == p


def test_random_vehicles_round_trip_to_the_written_digits():
    rng = np.random.default_rng(3)
    for _ in range(50):
        kw = {}
        for f in dataclasses.fields(LaavParams):
            spec = BY_NAME[f.name]
            if spec.bounds is not None:
                lo, hi = spec.bounds
                kw[f.name] = float(math.exp(rng.uniform(math.log(lo), math.log(hi)))
                                   if spec.log else rng.uniform(lo, hi))
            elif spec.kind == "limit":
                kw[f.name] = None if rng.random() < 0.5 else float(rng.uniform(0.1, 1.5))
            else:
                kw[f.name] = float(rng.uniform(0.01, 3.0))
        for ch in ("yaw", "pitch"):
            if rng.random() < 0.3:
                kw[f"{ch}_gain_speed_exponent"] = 0.0
                kw[f"{ch}_gain_reference_speed"] = None
        p = LaavParams(**kw).rounded()
        q = _roundtrip(p)
        for f in dataclasses.fields(LaavParams):
            a, b = getattr(p, f.name), getattr(q, f.name)
            assert (a is None and b is None) or math.isclose(a, b, rel_tol=1e-12), f.name
        assert q.to_vehicle_doc() == p.to_vehicle_doc()


def test_the_new_limit_term_is_written_only_when_set_and_read_in_si():
    p = dataclasses.replace(table2(), rudder_limit=math.radians(30.0))
    doc = p.to_vehicle_doc()
    assert doc["yaw"]["rudder_limit"] == "30 deg"
    assert "stern_limit" not in doc["pitch"] and "rudder_limit" not in table2().to_vehicle_doc()["yaw"]
    assert _roundtrip(p).rudder_limit == pytest.approx(math.radians(30.0), rel=1e-15)


def test_search_bounds_derive_from_the_table():
    from uuvgen.identify.objectives import channel_params

    for ch in CHANNELS:
        rows = channel_rows(ch, searched=True)
        params = channel_params(ch)
        assert [q.name for q in params] == [r.fit_name for r in rows]
        assert [(q.lo, q.hi, q.log) for q in params] == [(*r.bounds, r.log) for r in rows]


def test_as_keys_inverts():
    p = table2()
    keys = p.as_keys()
    assert keys["xi_1"] == p.surge_zeta and keys["varsigma"] == p.recovery_decay
    assert math.isnan(keys["yaw_gain_reference_speed"])
    assert LaavParams.from_keys(keys) == p


def _mission(segments):
    from uuvgen.config.mission import Mission

    return validate(Mission, {
        "schema_version": 1, "name": "m", "rate": "1 Hz", "seed": 0,
        "start": {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "0 deg",
                  "speed": "2 m/s"},
        "segments": segments}, "m")


def test_a_fin_command_beyond_the_vehicles_limit_saturates_and_a_target_beyond_it_is_refused():
    from uuvgen.errors import ConfigError
    from uuvgen.model.laav import command_table

    doc = table2().to_vehicle_doc()
    free = validate(Vehicle, doc, "v")
    doc["yaw"]["rudder_limit"] = "20 deg"
    doc["pitch"]["stern_limit"] = "5 deg"
    limited = validate(Vehicle, doc, "v")
    m = _mission([{"duration": "10 s", "rudder": "30 deg"}, {"duration": "10 s", "stern": "-8 deg"},
                  {"duration": "10 s", "rudder": "-10 deg", "stern": "4 deg"}])
    a = command_table(m, free, 9.8)
    b = command_table(m, limited, 9.8)
    np.testing.assert_array_equal(a.rudder, np.radians([30.0, 0.0, -10.0]))
    np.testing.assert_allclose(b.rudder, np.radians([20.0, 0.0, -10.0]), rtol=1e-15)
    np.testing.assert_allclose(b.stern, np.radians([0.0, -5.0, 4.0]), rtol=1e-15)
    np.testing.assert_allclose(b.yaw_rate, limited.yaw.gain * b.rudder, rtol=1e-15)
    np.testing.assert_allclose(b.pitch, limited.pitch.gain * b.stern, rtol=1e-15)
    # within the limit nothing changes
    np.testing.assert_array_equal(a.yaw_rate[2:], b.yaw_rate[2:])
    # a yaw-rate target the saturated rudder cannot hold: 25 deg of rudder needed
    need = limited.yaw.gain * math.radians(25.0)
    with pytest.raises(ConfigError, match=r"segments\[0\]\.yaw_rate: needs a fin angle of 25"):
        command_table(_mission([{"duration": "10 s", "yaw_rate": f"{math.degrees(need)} deg/s"}]),
                      limited, 9.8)


def test_a_limit_outside_0_to_90_deg_is_refused():
    from uuvgen.errors import ConfigError

    doc = table2().to_vehicle_doc()
    for bad in ("0 deg", "120 deg", "-5 deg"):
        doc["yaw"]["rudder_limit"] = bad
        with pytest.raises(ConfigError, match="rudder_limit must be in"):
            validate(Vehicle, doc, "v")
