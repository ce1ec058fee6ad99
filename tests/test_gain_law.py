"""The fins' gain law K(u, d) = K (u/u_ref)^n d_ref sign(d) |d/d_ref|^m: a trial generated
with known command exponents (sublinear rudder, superlinear stern plane) gives them back
within 3 % when its window holds several command magnitudes, and keeps the prior's m
(the paper's 1) when it holds one."""

from __future__ import annotations

import copy
import math

import pytest
from helpers.identify_synth import KNOWN, MISSION, noisy
from helpers.vehicle_trials import generate_with as _generate

from uuvgen.identify import LaavIdentifier

M_YAW, M_PITCH = 0.79, 1.25
D_REF = math.radians(20.0)


def _known() -> dict:
    known = copy.deepcopy(KNOWN)
    known["yaw"].update(gain_command_exponent=M_YAW, gain_reference_command="20 deg")
    known["pitch"].update(gain_command_exponent=M_PITCH, gain_reference_command="20 deg")
    return known


def _response(params: dict, channel: str, command: float, speed: float) -> float:
    gain = params["K_dwz" if channel == "yaw" else "K_ds"]
    n = params[f"{channel}_gain_speed_exponent"]
    u_ref = params[f"{channel}_gain_reference_speed"]
    m = params[f"{channel}_gain_command_exponent"]
    d_ref = params[f"{channel}_gain_reference_command"]
    scale = (speed / u_ref) ** n if n else 1.0
    law = command if m == 1.0 else d_ref * math.copysign(abs(command / d_ref) ** m, command)
    return gain * scale * law


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    trial = noisy(_generate(tmp_path_factory.mktemp("gainlaw"), _known(), MISSION))
    return LaavIdentifier(generations=50).fit(trial)


def test_command_exponents_recovered_within_3_percent(identified):
    p = identified.params_
    assert identified.identified_["yaw_gain_command_exponent"] is True
    assert identified.identified_["pitch_gain_command_exponent"] is True
    assert p["yaw_gain_command_exponent"] == pytest.approx(M_YAW, rel=0.03)
    assert p["pitch_gain_command_exponent"] == pytest.approx(M_PITCH, rel=0.03)
    for key in ("yaw_gain_command_exponent", "pitch_gain_command_exponent"):
        assert 0 < identified.stderr_[key] < 0.03 * p[key]
    # the whole law: the steady response at the known reference and at the extremes
    true = dict(p)
    true.update(K_dwz=1.7076 * math.pi / 180, K_ds=0.8987 * math.pi / 180,
                yaw_gain_speed_exponent=1.0, pitch_gain_speed_exponent=2.0,
                yaw_gain_reference_speed=3.0, pitch_gain_reference_speed=3.0,
                yaw_gain_command_exponent=M_YAW, pitch_gain_command_exponent=M_PITCH,
                yaw_gain_reference_command=D_REF, pitch_gain_reference_command=D_REF)
    for ch, cmds in (("yaw", (15, -20, 30)), ("pitch", (10, -15))):
        for d in cmds:
            for u in (2.0, 3.0, 4.0):
                got = _response(p, ch, math.radians(d), u)
                want = _response(true, ch, math.radians(d), u)
                assert got == pytest.approx(want, rel=0.03), (ch, d, u)


def test_one_command_magnitude_keeps_the_prior_exponent(tmp_path):
    mission = copy.deepcopy(MISSION)
    for seg in mission["segments"]:
        if "rudder" in seg:
            seg["rudder"] = "20 deg" if not seg["rudder"].startswith("-") else "-20 deg"
    trial = noisy(_generate(tmp_path, _known(), mission))
    ident = LaavIdentifier(generations=30, channels=("speed", "yaw")).fit(trial)
    assert ident.params_["yaw_gain_command_exponent"] == 1.0
    assert "one magnitude" in ident.identified_["yaw_gain_command_exponent"]
    assert any("yaw_gain_command_exponent kept at the prior" in n for n in ident.notes_)
