"""The PSINS baseline (``--model psins``) and its PSINS script, without Octave.

- the plan -> ``trjsegment`` mapping, primitive by primitive (docs/model/psins.md): coturns roll
  in and out with no yaw, climbs pitch and come back, no roll trim, ramps shortened to fit,
  primitives on whole samples;
- the golden PSINS runs in tests/data/psins (the real toolbox under GNU Octave, made by
  ``make_golden.sh``): ``--model psins`` agrees with them at every kept sample;
- the emitted script: its calls are the model's, and the CLI's ``--psins-script`` errors.
The live comparison against the toolbox is tests/test_psins_octave.py.
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
from helpers import MISSIONS, ROOT

from uuvgen.errors import ParameterError
from uuvgen.generate import build_motion, generate, load_inputs
from uuvgen.model.psins import DPS, PSINS_G, Call, PsinsMotion, trjsegment_calls, wat_rows
from uuvgen.model.psins_script import avp_differences, check_script_path, psins_script, write_psins_script

GOLDEN = ROOT / "tests" / "data" / "psins"
TABLE3 = MISSIONS / "table3.yaml"

#: golden plan -> (mission, transition s or None, bars: horizontal m, attitude rad, velocity m/s).
#: table3's are issue 12's bars. The attitude is the same function of time in both (Euler
#: angles linear within each row), so its bar is rounding; velocity and position carry
#: trjsimu's first-order steps (docs/model/psins.md, "Against the toolbox"): they grow with
#: the turn rates, 0.64 deg/s on table3, 2 deg/s on combo, 2.7 deg/s on the trial excerpt,
#: whose plan has no uniform row to pull the velocity back onto the body axis.
PLANS = {
    "table3": (TABLE3, 5.0, (10.0, 1e-4, 5e-3)),
    "combo": (GOLDEN / "combo.yaml", 4.0, (2.0, 1e-9, 15e-3)),
    "trialg": (GOLDEN / "trialg.yaml", None, (30.0, 1e-9, 30e-3)),
}


def _motion(path, transition=5.0, rate=10.0):
    inputs = load_inputs(path, rate_hz=rate, imu="none")
    motion, table = build_motion(inputs, "psins", transition)
    return inputs, motion, table


def _at(motion, t):
    return motion.evaluate(np.atleast_1d(np.asarray(t, float)))


# ---------------------------------------------------------------------------------------
# The mapping
# ---------------------------------------------------------------------------------------
def test_table3_calls_are_the_plan_segment_by_segment():
    _, motion, table = _motion(TABLE3)
    kinds = [(c.segment, c.kind) for c in motion.calls]
    assert kinds == [(0, "accelerate"), (1, "accelerate"), (2, "coturnright"), (3, "uniform"),
                     (4, "coturnleft"), (5, "deaccelerate"), (6, "descent"), (7, "climb"),
                     (8, "uniform"), (9, "accelerate"), (10, "coturnright"), (11, "descent"),
                     (12, "deaccelerate")]
    for c in motion.calls:
        d = table.duration[c.segment]
        if c.kind in ("accelerate", "deaccelerate"):  # over the whole segment
            assert c.lasting == d
            assert c.a == pytest.approx(abs(table.speed[c.segment] - table.speed[c.segment - 1]
                                            if c.segment else table.speed[0]) / d)
        if c.kind.startswith("coturn"):  # roll T + turn + roll T = the segment
            assert c.var1 == 5.0 and c.lasting == d - 10.0
            assert c.w == pytest.approx(abs(math.degrees(table.yaw_rate[c.segment])), rel=1e-12)
        if c.kind in ("climb", "descent"):  # headup T + uniform + headdown T
            assert c.lasting * c.w * DPS == pytest.approx(abs(table.pitch[c.segment]), rel=1e-12)
            assert 2 * c.lasting + c.var1 == d


def test_coturn_rolls_without_yaw_then_turns_then_rolls_back():
    """trjsegment.m's coturn: the heading moves only in the middle primitive, so a turn of
    duration D at yaw rate w turns w (D - 2T); the roll reaches atan(w v / 9.8) and returns."""
    _, motion, table = _motion(TABLE3)
    k, t_seg, d, T = 4, table.t[4], table.duration[4], 5.0
    w, u = table.yaw_rate[k], table.speed[k]
    s = _at(motion, [t_seg, t_seg + T / 2, t_seg + T, t_seg + d - T, t_seg + d - T / 2, t_seg + d])
    assert np.all(s.dheading[[0, 1, 4]] == 0.0)             # roll ramps: no yaw
    assert s.dheading[2] == pytest.approx(w, rel=1e-12)     # the turn
    assert s.heading[5] - s.heading[0] == pytest.approx(w * (d - 2 * T), rel=1e-12)
    roll = -math.atan(abs(w) * u / PSINS_G)                  # port turn: left wing down
    assert s.roll[2] == pytest.approx(roll, rel=1e-12) and s.roll[3] == pytest.approx(roll, rel=1e-12)
    assert s.roll[1] == pytest.approx(roll / 2, rel=1e-9)    # constant roll rate
    assert abs(s.roll[5]) < 1e-15                            # back to the start roll


def test_no_roll_trim_a_straight_segment_keeps_its_roll(make_mission):
    """A vehicle with a roll trim c u^2: PSINS has none; the start roll is kept on straight
    segments and every coturn returns to it."""
    from helpers import TABLE2

    veh = {**TABLE2, "roll": {**TABLE2["roll"], "trim": "0.5 deg/(m/s)^2"}}
    start = {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "10 deg",
             "speed": "2 m/s", "roll": "1.5 deg"}
    p = make_mission([{"duration": "50 s", "speed": "3 m/s"}, {"duration": "60 s", "rudder": "20 deg"},
                      {"duration": "40 s"}], start=start, vehicle=veh)
    _, motion, table = _motion(p)
    assert table.roll_trim[0] > 0                            # the LAAV model would hold c u^2
    t = np.linspace(0, 150, 1501)
    s = _at(motion, t)
    straight = (t <= 50) | (t >= 110)
    assert np.all(s.roll[straight] == pytest.approx(math.radians(1.5), abs=1e-15))
    assert s.roll[np.searchsorted(t, 80)] == pytest.approx(
        math.radians(1.5) + math.atan(table.yaw_rate[1] * 3.0 / PSINS_G), rel=1e-12)


def test_climb_reaches_the_steady_pitch_and_returns_to_the_start_pitch(make_mission):
    start = {"lat": "30 deg", "lon": "120 deg", "depth": "10 m", "heading": "10 deg",
             "speed": "2 m/s", "pitch": "1 deg"}
    p = make_mission([{"duration": "60 s", "pitch": "-4 deg"}, {"duration": "30 s"}], start=start)
    _, motion, _ = _motion(p, transition=8.0)
    assert [c.kind for c in motion.calls] == ["descent", "uniform"]
    s = _at(motion, [0, 4, 8, 52, 60, 75, 90])
    assert s.pitch == pytest.approx(np.radians([1, -1.5, -4, -4, 1, 1, 1]), abs=1e-15)
    assert np.all(s.u == 2.0) and np.all(s.dheading == 0.0)


def test_combined_segment_speed_first_then_climb_around_the_coturn(make_mission):
    """Speed + pitch + turn in one segment: accelerate for T, headdown T, roll T, turn at the
    pitch (a 'user' row with the centripetal acceleration w v cos(pitch)), roll back T, headup
    T; the held part is D - 5 T and the rows fill exactly D."""
    p = make_mission([{"duration": "100 s", "speed": "2 m/s", "pitch": "-6 deg", "yaw_rate": "-1 deg/s"}])
    _, motion, _ = _motion(p, transition=5.0)
    assert [c.kind for c in motion.calls] == ["accelerate", "headdown", "rollleft", "user",
                                              "rollright", "headup"]
    acc, _, _, user, _, _ = motion.calls
    assert acc.lasting == 5.0 and acc.a == pytest.approx(2.0 / 5.0)
    assert user.lasting == 75.0 and user.w == (0.0, 0.0, 1.0)
    cf = (1.0 * DPS) * 2.0
    assert user.a == pytest.approx((-cf * math.cos(math.radians(-6)), 0.0, 0.0), rel=1e-12)
    assert sum(r.lasting for r in motion.rows) == 100.0
    s = _at(motion, [5.0, 10.0, 50.0, 95.0, 100.0])
    assert s.u[0] == pytest.approx(2.0) and s.pitch[1] == pytest.approx(math.radians(-6))
    assert s.dheading[2] == pytest.approx(math.radians(-1.0)) and s.dpitch[2] == 0.0
    assert s.pitch[4] == pytest.approx(0.0, abs=1e-15)


def test_short_segments_shrink_their_ramps_to_whole_samples(make_mission):
    p = make_mission([{"duration": "3 s", "speed": "1 m/s", "yaw_rate": "1 deg/s", "pitch": "2 deg"},
                      {"duration": "0.2 s", "yaw_rate": "1 deg/s"}, {"duration": "10 s"}])
    _, motion, table = _motion(p, transition=4.0)
    first = [c for c in motion.calls if c.segment == 0]
    assert [c.lasting for c in first if c.kind != "user"] == [0.5] * 5   # 3 s / (5 + 1)
    assert [c.kind for c in motion.calls if c.segment == 1] == ["uniform"]  # 0.2 s / 3 < 1 sample
    steps = motion.knots / 0.1
    assert np.all(np.abs(steps - np.rint(steps)) < 1e-9)                 # every boundary a sample
    assert np.all(np.isin(np.round(np.append(table.t, table.end), 9), np.round(motion.knots, 9)))


def test_rows_are_trjsegment_expansion():
    """wat_rows mirrors trjsegment.m: a coturn's three rows with cf = w v, rollw = atan(cf/9.8)/T,
    a climb's three, accelerate carrying the nominal speed on."""
    rows = wat_rows([Call(0, "accelerate", 10.0, None, 0.2), Call(1, "coturnleft", 20.0, 3.0, None, 5.0),
                     Call(2, "climb", 4.0, 0.5, None, 12.0)], 1.0)
    assert [r.vel for r in rows] == [1.0] + [3.0] * 6
    cf = 3.0 * DPS * 3.0
    roll_w = math.atan(cf / 9.8) / 5.0
    assert rows[1].w == pytest.approx((0.0, -roll_w, 0.0)) and rows[1].lasting == 5.0
    assert rows[2].w == pytest.approx((0.0, 0.0, 3.0 * DPS)) and rows[2].a == pytest.approx((-cf, 0.0, 0.0))
    assert rows[3].w == pytest.approx((0.0, roll_w, 0.0))
    assert rows[4].a == pytest.approx((0.0, 0.0, 0.5 * DPS * 3.0)) and rows[5].lasting == 12.0
    assert rows[6].w == pytest.approx((-0.5 * DPS, 0.0, 0.0))


def test_bad_ramp_and_step_are_refused():
    _, _, table = _motion(TABLE3)
    start = load_inputs(TABLE3).mission.start
    for kw, name in (({"transition_s": 0.0}, "transition_s"), ({"transition_s": math.inf}, "transition_s"),
                     ({"step_s": -1.0}, "step_s")):
        with pytest.raises(ParameterError, match=name):
            trjsegment_calls(table, start, **kw)
    with pytest.raises(ParameterError, match="calls: unknown trjsegment type 'spin'"):
        wat_rows([Call(0, "spin", 1.0)], 0.0)


# ---------------------------------------------------------------------------------------
# Against the real toolbox: the golden runs
# ---------------------------------------------------------------------------------------
def _code(text: str) -> list[str]:
    """A PSINS script's code lines, without comments and the output-name line."""
    lines = [ln.split("%")[0].rstrip() for ln in text.splitlines()]
    return [ln for ln in lines if ln and not ln.startswith("out =")]


@pytest.mark.parametrize("name", sorted(PLANS))
def test_golden_script_is_what_uuvgen_writes_today(name):
    """The golden PSINS run was made from this script: if the mapping changes, the script
    changes, and the golden files must be re-made (tests/data/psins/make_golden.sh)."""
    mission, transition, _ = PLANS[name]
    inputs = load_inputs(mission, rate_hz=10.0, imu="none")
    now = psins_script(inputs, transition, f"{name}_psins.mat")
    kept = (GOLDEN / f"{name}.m").read_text()
    assert _code(now) == _code(kept), "the PSINS mapping changed: run tests/data/psins/make_golden.sh"


@pytest.mark.parametrize("name", sorted(PLANS))
def test_model_agrees_with_the_psins_toolbox(name):
    """--model psins against trjsimu's own avp (kept every 10 s), within the plan's bars."""
    mission, transition, (horizontal, attitude, velocity) = PLANS[name]
    golden = np.load(GOLDEN / f"{name}_golden.npz")
    traj = generate(load_inputs(mission, rate_hz=10.0, imu="none"), "psins", transition)
    d = avp_differences(golden["avp"], traj.nav, float(golden["t0"]))
    assert len(d["t"]) == len(golden["avp"]) >= 60
    assert int(golden["rows"]) == len(traj.nav.t) - 1          # PSINS ran every sample
    assert d["attitude"].max() < attitude
    assert d["velocity"].max() < velocity
    assert d["horizontal"].max() < horizontal
    assert d["height"].max() < horizontal / 10


def test_old_baseline_would_fail_the_bar():
    """The bar has teeth: the baseline before issue 12 held the yaw rate over the whole turn
    segment. The faithful one turns only between the roll ramps, so after each turn its
    heading is 2 T w behind (summed over the turns so far): 0.07 rad on table3, 700 times the
    attitude bar that the toolbox run meets."""
    golden = np.load(GOLDEN / "table3_golden.npz")
    traj = generate(load_inputs(TABLE3, rate_hz=10.0, imu="none"), "psins", 5.0)
    _, motion, table = _motion(TABLE3)
    ends = np.rint((table.t + table.duration) * 10).astype(int)
    heading_old = motion.start.heading + np.cumsum(table.yaw_rate * table.duration)
    lag = np.angle(np.exp(1j * (np.unwrap(traj.nav.att[:, 2])[ends] - heading_old)))
    assert lag == pytest.approx(-np.cumsum(2 * 5.0 * table.yaw_rate), abs=1e-12)
    d = avp_differences(golden["avp"], traj.nav, 0.0)
    assert d["attitude"].max() < 1e-4 < 1e-2 < np.abs(lag).max()


# ---------------------------------------------------------------------------------------
# The script and the CLI
# ---------------------------------------------------------------------------------------
_CALL = re.compile(r"^seg = trjsegment\(seg, '(\w+)', (.*)\);$")


def _parse(text: str) -> list[tuple[str, list]]:
    out = []
    for ln in text.splitlines():
        m = _CALL.match(ln)
        if m:
            args = [a for a in re.split(r",\s*(?![^\[]*\])", m.group(2))]
            vals = [None if a == "[]" else tuple(float(x) for x in a.strip("[]").split(";"))
                    if a.startswith("[") else float(a) for a in args]
            out.append((m.group(1), vals))
    return out


def test_script_calls_round_trip_to_the_models_rows():
    """The script's trjsegment calls, read back as numbers, expand to exactly the model's rows."""
    inputs, motion, _ = _motion(GOLDEN / "combo.yaml", transition=4.0)
    text = psins_script(inputs, 4.0, "combo_psins.mat")
    calls = []
    for kind, vals in _parse(text):
        lasting, *rest = vals
        if kind == "user":
            calls.append(Call(0, kind, lasting, rest[0], rest[1]))
        elif kind in ("accelerate", "deaccelerate"):
            calls.append(Call(0, kind, lasting, None, rest[1]))
        else:
            calls.append(Call(0, kind, lasting, rest[0] if rest else None, None,
                              rest[2] if len(rest) > 2 else None))
    assert len(calls) == len(motion.calls)
    rows = wat_rows(calls, inputs.mission.start.speed)
    assert [(r.lasting, r.vel, r.w, r.a) for r in rows] == [(r.lasting, r.vel, r.w, r.a) for r in motion.rows]
    assert "ts = 0.1;" in text and "t0 = 1000;" in text
    assert "trj = trjsimu(avp0, seg.wat, ts, 1);" in text
    assert "'combo_psins.mat'" in text.splitlines()[5]          # the output, named at the top


@pytest.mark.parametrize("name", ["plan.txt", "my-plan.m", "1plan.m", "a" * 64 + ".m", "plan"])
def test_script_names_matlab_cannot_run_are_refused(name):
    with pytest.raises(ParameterError, match="path: .* not a MATLAB script name"):
        check_script_path(name)


def _uuvgen(*args):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True, text=True)


def test_cli_psins_script_writes_both_outputs(tmp_path):
    out, script = tmp_path / "t3.h5", tmp_path / "t3.m"
    r = _uuvgen("generate", TABLE3, "--model", "psins", "--rate", "1Hz", "--transition", "5 s",
                "-o", out, "--psins-script", script, "--json")
    assert r.returncode == 0, r.stderr
    assert out.is_file() and "'t3_psins.mat'" in script.read_text()
    inputs = load_inputs(TABLE3, rate_hz=1.0)
    assert _code(script.read_text()) == _code(psins_script(inputs, 5.0, "t3_psins.mat"))


@pytest.mark.parametrize("args, message", [
    (["--psins-script", "{d}/a.m"], "--psins-script: writes the script of the PSINS baseline; expected --model psins"),
    (["--model", "psins", "--psins-script", "{d}/a-b.m"], "--psins-script: 'a-b.m' is not a MATLAB script name"),
    (["--model", "psins", "--psins-script", "{d}/none/a.m"], "output directory"),
    (["--model", "psins", "--psins-script", "{d}/old.m"], "old.m: output exists; pass --force"),
])
def test_cli_psins_script_errors(tmp_path, args, message):
    (tmp_path / "old.m").write_text("% a user's script\n")
    r = _uuvgen("generate", TABLE3, "-o", tmp_path / "x.h5", *[a.format(d=tmp_path) for a in args])
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not (tmp_path / "x.h5").exists() and (tmp_path / "old.m").read_text() == "% a user's script\n"


def test_library_writer_refuses_to_clobber(tmp_path):
    from uuvgen.errors import UsageError

    inputs = load_inputs(GOLDEN / "combo.yaml")
    p = write_psins_script(inputs, tmp_path / "combo.m", 4.0)
    with pytest.raises(UsageError, match="output exists"):
        write_psins_script(inputs, p, 4.0)
    write_psins_script(inputs, p, 4.0, force=True, mat_name="elsewhere.mat")
    assert "'elsewhere.mat'" in p.read_text()
    with pytest.raises(ParameterError, match="mat_name"):
        write_psins_script(inputs, p, 4.0, force=True, mat_name="it's.mat")
    assert isinstance(build_motion(inputs, "psins", 4.0)[0], PsinsMotion)
