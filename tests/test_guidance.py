"""Route missions flown by the guidance and autopilot (uuvgen.guidance): the closed forms the
loop steps agree with the model's, the issue's lawnmower survey is flown as an operator
expects (waypoints reached, straight lines, depth held, no overshoot), it is as exact as a
segment mission, and an unreachable waypoint is a one-line error."""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from uuvgen.check import check
from uuvgen.generate import generate, load_inputs
from uuvgen.guidance.channels import Step, TickChannel
from uuvgen.guidance.geo import LocalMap
from uuvgen.model.channel import Dynamics, PiecewiseChannel, State
from uuvgen.model.laav import CommandTable, LaavMotion

ROOT = Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "vehicles" / "table2.yaml"
STRAIGHT_MARGIN_M = 20.0   # the turns' extent at each end of a line (wheel-over: R + U t_lag = 16.6 m)


def _survey(tmp_path: Path, name: str, current: str = "", lines: int = 3, extra: str = "",
            start_depth: float = 2.0) -> Path:
    """The issue's survey: 1 km lines 50 m apart at 20 m depth and 1.5 m/s, after a dive
    from 2 m on a 300-m approach leg."""
    p = tmp_path / f"{name}.yaml"
    p.write_text(textwrap.dedent(f"""\
        schema_version: 1
        name: {name}
        vehicle: {VEHICLE}
        rate: 100 Hz
        start: {{lat: 30.6333 deg, lon: 120.2 deg, depth: {start_depth:g} m, heading: 0 deg, speed: 1.5 m/s}}
        {current}
        waypoints:
          - {{north: 300 m, east: 0 m, speed: 1.5 m/s, depth: 20 m}}
        patterns:
          - {{type: lawnmower, north: 350 m, east: 0 m, heading: 0 deg, line_length: 1 km,
             spacing: 50 m, lines: {lines}, turn: starboard, speed: 1.5 m/s, depth: 20 m}}
        {extra}
        """))
    return p


def test_tick_channel_matches_piecewise_channel():
    rng = np.random.default_rng(5)
    starts = np.cumsum(np.r_[0.0, rng.uniform(0.05, 3.0, 40)])
    targets = rng.normal(0, 1, 41)
    for dyns in ([Dynamics(0.42, 1.235)], [Dynamics(1.11, 0.1)], [Dynamics(0.6, 0.03), Dynamics(1.0, 0.5)]):
        which = rng.integers(0, len(dyns), 41) if len(dyns) > 1 else np.zeros(41, int)
        ref = PiecewiseChannel(starts, targets, [dyns[j] for j in which], State(0.3, -0.1))
        y0 = [s.y for s in ref.segment_states]
        v0 = [s.dy for s in ref.segment_states]
        fast = TickChannel(starts, targets, dyns, which, y0, v0, ref.segment_integrals)
        t = np.sort(rng.uniform(0, starts[-1] + 2, 3000))
        for a, b in zip(fast.evaluate(t), ref.evaluate(t), strict=True):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * (1 + np.abs(b).max()))


def test_settled_tick_channel_is_constant():
    starts = np.arange(5.0)
    fast = TickChannel(starts, np.full(5, 0.3), [Dynamics(0.42, 1.235)], np.zeros(5, int),
                       np.full(5, 0.3), np.zeros(5), 0.3 * starts)
    assert fast.settled
    y, dy, integ = fast.evaluate(np.linspace(0, 6, 50))
    assert np.all(y == 0.3) and np.all(dy == 0) and np.allclose(integ, 0.3 * np.linspace(0, 6, 50))


def test_step_is_the_closed_form():
    dyn = Dynamics(0.42, 1.235)
    step = Step.of(dyn, 0.1)
    y, v, integ = 0.2, -0.05, 0.0
    for _ in range(50):
        y, v, i = step.advance(y, v, 0.7)
        integ += i
    ref = PiecewiseChannel([0.0], [0.7], [dyn], State(0.2, -0.05)).evaluate(np.array([5.0]))
    assert abs(y - ref[0][0]) < 1e-13 and abs(v - ref[1][0]) < 1e-13 and abs(integ - ref[2][0]) < 1e-12


def test_flown_commands_are_the_laav_model(tmp_path):
    """The loop's carried states are the closed form: GuidedMotion equals LaavMotion on the
    first 300 command segments of a flight (LaavMotion re-propagates them itself)."""
    inputs = load_inputs(_survey(tmp_path, "short", lines=1), imu="none")
    f = inputs.flight
    k = 300
    c = f.table
    sub = CommandTable(**{name: getattr(c, name)[:k] for name in (
        "t", "duration", "speed", "rudder", "stern", "yaw_rate", "pitch", "roll", "roll_trim",
        "turning")})
    laav = LaavMotion(sub, inputs.vehicle, inputs.mission.start)
    t = np.linspace(0, c.t[k - 1], 5000)
    a, b = f.motion.evaluate(t), laav.evaluate(t)
    for name in ("u", "du", "roll", "droll", "pitch", "dpitch", "heading", "dheading"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-11)


def test_flown_sway_and_heave_are_the_laav_model(tmp_path):
    """A vehicle with a pivot point, speed-proportional sway and heave: the flown motion's
    v, w and their rates equal LaavMotion's on the same commands (the truth of a route
    mission carries the vehicle's sway and heave, not just the paper's [u, 0, 0])."""
    import yaml

    veh = yaml.safe_load(Path(VEHICLE).read_text())
    veh["yaw"].update({"pivot": "4 m", "sway": "-0.3 s"})
    veh["pitch"]["heave"] = 0.05
    vpath = tmp_path / "sway.vehicle.yaml"
    vpath.write_text(yaml.safe_dump(veh))
    mission = _survey(tmp_path, "sway", lines=2).read_text().replace(str(VEHICLE), str(vpath))
    mpath = tmp_path / "sway.yaml"
    mpath.write_text(mission)
    inputs = load_inputs(mpath, imu="none")
    f = inputs.flight
    k = len(f.table.t)   # the whole flight: its turns give the sway
    c = f.table
    sub = CommandTable(**{name: getattr(c, name)[:k] for name in (
        "t", "duration", "speed", "rudder", "stern", "yaw_rate", "pitch", "roll", "roll_trim",
        "turning")})
    laav = LaavMotion(sub, inputs.vehicle, inputs.mission.start)
    t = np.linspace(0, c.t[k - 1], 5000)
    a, b = f.motion.evaluate(t), laav.evaluate(t)
    assert b.v is not None and np.abs(b.v).max() > 0 and b.w is not None
    for name in ("v", "dv", "w", "dw"):
        np.testing.assert_allclose(getattr(a, name), getattr(b, name), rtol=0, atol=1e-11)


def test_a_route_refuses_a_vehicle_with_a_yaw_zero(tmp_path):
    """The closed loop steps the yaw channel without Eq. 19's zero, so its truth would not be
    the vehicle's: a one-line error (exit 2), not a silently different vehicle."""
    import subprocess
    import sys

    import yaml

    veh = yaml.safe_load(Path(VEHICLE).read_text())
    veh["yaw"]["zero"] = "2 s"
    vpath = tmp_path / "zero.vehicle.yaml"
    vpath.write_text(yaml.safe_dump(veh))
    mpath = tmp_path / "zero.yaml"
    mpath.write_text(_survey(tmp_path, "zero", lines=1).read_text().replace(str(VEHICLE),
                                                                            str(vpath)))
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(mpath), "-o",
                        str(tmp_path / "z.h5")], capture_output=True, text=True)
    assert r.returncode == 2 and "yaw.zero" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "z.h5").exists()


def _metrics(traj, flight):
    """From the truth: closest approach per waypoint, RMS cross-track on the straight parts
    of the survey lines, worst depth error on the lines, worst overshoot past each next line."""
    lmap = LocalMap(float(traj.nav.lat[0]), float(traj.nav.lon[0]))
    n, e = lmap.to_ne(traj.nav.lat, traj.nav.lon)
    route = flight.route
    closest = np.array([np.hypot(n - w.north, e - w.east).min() for w in route])
    rec = flight.record
    tick = np.searchsorted(rec.t, traj.nav.t, side="right") - 1
    active = rec.waypoint[np.clip(tick, 0, len(rec.t) - 1)]
    first = 1   # route[0] is the approach waypoint; the survey's points follow
    xte, depth_err, overshoot = [], [], []
    for j in range(first + 1, len(route), 2):     # survey line from route[j-1] to route[j]
        p, q = route[j - 1], route[j]
        alpha = math.atan2(q.east - p.east, q.north - p.north)
        s = (n - p.north) * math.cos(alpha) + (e - p.east) * math.sin(alpha)
        y = -(n - p.north) * math.sin(alpha) + (e - p.east) * math.cos(alpha)
        on = active == j
        length = math.hypot(q.north - p.north, q.east - p.east)
        straight = on & (s > STRAIGHT_MARGIN_M) & (s < length - STRAIGHT_MARGIN_M)
        xte.append(y[straight])
        depth_err.append(np.abs(traj.nav.depth[on] - 20.0).max())
        if j + 2 < len(route):   # the turn onto the next line: beyond it, eastwards (starboard step-over)
            nxt = route[j + 1]
            turn = (active == j + 1) | ((active == j + 2) & (np.hypot(n - nxt.north, e - nxt.east) < 150))
            overshoot.append((e[turn] - nxt.east).max())
    rms = float(np.sqrt(np.mean(np.concatenate(xte) ** 2)))
    return closest, rms, max(depth_err), max(overshoot)


@pytest.mark.parametrize("rate", ["10 Hz", "5 Hz"])   # the default, and a slower autopilot
@pytest.mark.parametrize("current, rms_limit", [("", 1.0), ("current: {speed: 0.3 m/s, towards: 90 deg}", 2.0)])
def test_lawnmower_is_flown_as_planned_and_exactly(tmp_path, current, rms_limit, rate):
    inputs = load_inputs(_survey(tmp_path, "survey", current, extra=f"guidance: {{autopilot_rate: {rate}}}"),
                         imu="none")
    assert inputs.flight.period == pytest.approx(1.0 / float(rate.split()[0]))
    traj = generate(inputs)
    closest, rms, depth_err, overshoot = _metrics(traj, inputs.flight)
    accept = np.array([w.acceptance_radius for w in inputs.flight.route])
    assert np.all(closest <= accept), closest
    assert inputs.flight.record.reached.all()
    assert rms < rms_limit
    assert depth_err < 0.2
    assert overshoot < 10.0


def test_lawnmower_is_exact(tmp_path):
    """`uuvgen check` of the survey, started at its depth (after a 12-deg dive the check's
    depth drifts by 5e-7 m/s, as after the same dive in a segment mission: docs/guide/plan.md)."""
    inputs = load_inputs(_survey(tmp_path, "exact", "current: {speed: 0.3 m/s, towards: 90 deg}",
                                 start_depth=20.0), imu="none")
    traj = generate(inputs)
    rep = check(traj)
    assert rep["horizontal_m"]["max"] < 0.01
    assert rep["depth_m"]["max"] < 1e-3
    assert max(rep[k]["max"] for k in ("roll_rad", "pitch_rad", "heading_rad")) < 2e-5


def test_default_autopilot_rate_is_10_hz(tmp_path):
    assert load_inputs(_survey(tmp_path, "rate", lines=1), imu="none").flight.period == pytest.approx(0.1)


@pytest.mark.parametrize("current", ["", "current: {speed: 0.3 m/s, towards: 90 deg}"])
def test_loop_commands_are_the_laws(tmp_path, current):
    """The loop inlines ``law`` (hot loop): at every command segment the yaw-rate command is
    exactly law.yaw_rate_command of the recorded heading target and the carried heading, and
    on the first tick of every leg (ILOS integral 0) the heading target is law.los_course of
    the recorded cross-track error, through law.crab in the current."""
    from uuvgen.guidance import current_function, law
    from uuvgen.guidance.flight import Settings, yaw_rate_limit

    inputs = load_inputs(_survey(tmp_path, "laws", current, lines=2), imu="none")
    f, veh, start = inputs.flight, inputs.vehicle, inputs.mission.start
    settings = Settings.of(inputs.mission.guidance)
    rec, tab = f.record, f.table
    tick = np.searchsorted(rec.t, tab.t)
    assert np.array_equal(rec.t[tick], tab.t)
    psi = start.heading + f.motion.yaw.integral0
    for i in range(len(tab.t)):
        j = tick[i]
        lim = yaw_rate_limit(veh, settings, float(tab.speed[i]))
        assert tab.yaw_rate[i] == law.yaw_rate_command(float(rec.heading_target[j]), float(psi[i]), lim)
    first = np.flatnonzero(np.diff(rec.waypoint, prepend=-1))   # the first tick of every leg
    seg = {int(j): i for i, j in enumerate(tick)}
    route, checked = f.route, 0
    for j in first:
        w = int(rec.waypoint[j])
        if w == 0 or int(j) not in seg:
            continue
        p, q = route[w - 1], route[w]
        alpha = math.atan2(q.east - p.east, q.north - p.north)
        chi = law.los_course(alpha, float(rec.cross_track[j]), 0.0, settings.lookahead,
                             settings.integral_gain)
        if current:
            i = seg[int(j)]
            uw = float(f.motion.surge.y0[i]) * math.cos(float(f.motion.pitch.y0[i]))
            cn, ce = current_function(inputs.mission)
            chi = law.crab(chi, cn, ce, uw)
        assert rec.heading_target[j] == chi
        checked += 1
    assert checked >= 3


def test_flight_is_deterministic_and_recorded(tmp_path):
    path = _survey(tmp_path, "det", lines=1)
    a, b = load_inputs(path, imu="none").flight, load_inputs(path, imu="none").flight
    np.testing.assert_array_equal(a.table.yaw_rate, b.table.yaw_rate)
    np.testing.assert_array_equal(a.record.cross_track, b.record.cross_track)
    assert a.duration == pytest.approx(a.record.t[-1] + a.period)


def uuvgen(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, timeout=120, cwd=cwd)


@pytest.mark.parametrize("extra, expect", [
    ("waypoints: [{north: 5 m, east: 12 m, speed: 1.5 m/s, depth: 20 m}]",
     "waypoints[0]: inside the turning circle"),
    ("seabed: {depth: 30 m}\nwaypoints: [{north: 300 m, east: 0 m, speed: 1.5 m/s, depth: 40 m}]",
     "waypoints[0].depth: 40 m is below the seabed"),
    ("waypoints: [{north: 300 m, east: 0 m, speed: 1.5 m/s, depth: 20 m},\n"
     "            {north: 600 m, east: 0 m, speed: 4 m/s}]",
     "waypoints[1].speed: 4 m/s is above the vehicle's top speed"),
    ("waypoints: [{north: 300 m, east: 0 m, speed: 1.5 m/s, altitude: 5 m}]",
     "waypoints[0].altitude: an altitude needs the mission's seabed"),
])
def test_unreachable_waypoint_is_one_line(tmp_path, extra, expect):
    p = tmp_path / "bad.yaml"
    p.write_text(textwrap.dedent(f"""\
        schema_version: 1
        name: bad
        vehicle: {VEHICLE}
        rate: 10 Hz
        start: {{lat: 30 deg, lon: 120 deg, depth: 20 m, heading: 0 deg, speed: 1.5 m/s}}
        """) + extra + "\n")
    for cmd in (("generate", p, "-o", tmp_path / "x.h5"), ("plan", p)):
        r = uuvgen(*cmd)
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and expect in lines[0] and "bad.yaml" in lines[0], r.stderr
    assert not (tmp_path / "x.h5").exists()


def test_plan_writes_a_mission_that_flies_the_same(tmp_path):
    src = _survey(tmp_path, "p", lines=2)
    out = tmp_path / "expanded.yaml"
    r = uuvgen("plan", src, "-o", out, "-q")
    assert r.returncode == 0, r.stderr
    a, b = load_inputs(src, imu="none").flight, load_inputs(out, imu="none").flight
    assert len(b.route) == len(a.route) == 1 + 4
    np.testing.assert_allclose([w.north for w in b.route], [w.north for w in a.route], atol=1e-3)
    assert b.duration == pytest.approx(a.duration, abs=0.5)
    r = uuvgen("plan", src, "-o", out)
    assert r.returncode != 0 and len(r.stderr.strip().splitlines()) == 1   # no clobber without --force


def test_artefact_has_commands_guidance_and_plan(tmp_path):
    from uuvgen.io.artefact import open_artefact
    from uuvgen.io.guidance import read_guidance

    out = tmp_path / "run.h5"
    r = uuvgen("generate", _survey(tmp_path, "a", lines=1), "-o", out, "-q", "--imu", "none")
    assert r.returncode == 0, r.stderr
    g = read_guidance(out)
    assert set(g) >= {"t", "waypoint", "cross_track", "along_track", "heading_target", "depth_target"}
    assert g["reached"].all() and np.all(np.diff(g["waypoint"]) >= 0)
    with open_artefact(out, "trajectory") as f:
        assert "waypoints:" in f.attrs["guidance_plan"]
        assert len(f["commands/t"]) > 100 and f["guidance/cross_track"].attrs["units"] == "m"
    assert uuvgen("info", out).returncode == 0


@pytest.mark.parametrize("pattern, count", [
    ("{type: racetrack, length: 400 m, width: 100 m, laps: 2}", 9),
    ("{type: expanding_square, spacing: 60 m, legs: 6}", 7),
    ("{type: dive_profile, length: 600 m, shallow: 5 m, deep: 25 m, glide_angle: 10 deg}", None),
])
def test_patterns_expand_and_fly(tmp_path, pattern, count):
    p = tmp_path / "pat.yaml"
    p.write_text(textwrap.dedent(f"""\
        schema_version: 1
        name: pat
        vehicle: {VEHICLE}
        rate: 10 Hz
        start: {{lat: 30 deg, lon: 120 deg, depth: 5 m, heading: 0 deg, speed: 1.5 m/s}}
        patterns: [{pattern}]
        """))
    f = load_inputs(p, imu="none").flight
    if count is not None:
        assert len(f.route) == count
    else:   # a yo-yo: turn-arounds every (deep - shallow) / tan(glide) = 113 m, alternating depths
        depths = [w.depth for w in f.route]
        assert depths[0] == 5 and depths[1] == pytest.approx(25) and depths[2] == pytest.approx(5)
        assert f.route[1].north == pytest.approx(20 / math.tan(math.radians(10)))
    assert f.record.reached.all()


def test_altitude_is_held_over_a_sloping_seabed(tmp_path):
    from uuvgen.guidance import seabed_model

    p = tmp_path / "alt.yaml"
    p.write_text(textwrap.dedent(f"""\
        schema_version: 1
        name: alt
        vehicle: {VEHICLE}
        rate: 20 Hz
        start: {{lat: 30.6333 deg, lon: 120.2 deg, depth: 32 m, heading: 0 deg, speed: 1.8 m/s}}
        seabed: {{depth: 40 m, slope_north: 1 %, slope_east: -0.5 %}}
        patterns:
          - {{type: racetrack, heading: 0 deg, length: 800 m, width: 200 m, turn: starboard,
             speed: 1.8 m/s, altitude: 8 m}}
        """))
    inputs = load_inputs(p, imu="none")
    traj = generate(inputs)
    floor = seabed_model(inputs.mission, str(p)).depth_at(traj.nav.lat, traj.nav.lon)
    altitude = floor - traj.nav.depth
    settled = traj.nav.t > 200.0
    assert np.ptp(floor) > 5.0                     # the seabed changes by metres under the track
    assert np.abs(altitude[settled] - 8.0).max() < 0.2
    assert inputs.flight.record.reached.all()


def test_a_varying_current_function_flies_like_the_steady_current(tmp_path):
    """The (t, depth) current path (a depth/time-varying current) agrees with the tuple path
    when the function is constant."""
    from uuvgen.guidance import Settings, expand, fly

    inputs = load_inputs(_survey(tmp_path, "c", "current: {speed: 0.3 m/s, towards: 90 deg}", lines=1),
                         imu="none")
    m = inputs.mission
    c = m.current.n_e
    args = (expand(m), m.start, inputs.vehicle, Settings.of(m.guidance), m.rate, 9.8)
    a = fly(*args, current=c)
    b = fly(*args, current=lambda t, d: c)
    assert len(a.table.t) == len(b.table.t)
    np.testing.assert_allclose(a.record.cross_track, b.record.cross_track, atol=1e-9)


def test_psins_baseline_refuses_a_route(tmp_path):
    r = uuvgen("generate", _survey(tmp_path, "ps", lines=1), "--model", "psins", "-o",
               tmp_path / "p.h5")
    assert r.returncode == 2 and "segment missions only" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_mission_needs_segments_or_a_route(tmp_path):
    p = tmp_path / "none.yaml"
    p.write_text(f"schema_version: 1\nname: n\nvehicle: {VEHICLE}\nrate: 10 Hz\n"
                 "start: {lat: 30 deg, lon: 120 deg, depth: 5 m, heading: 0 deg}\n")
    r = uuvgen("generate", p, "-o", tmp_path / "n.h5")
    assert r.returncode == 2 and "segments" in r.stderr and len(r.stderr.strip().splitlines()) == 1
