"""The ``generate`` stage: mission (+ vehicle, IMU spec) -> a ``trajectory`` with truth and IMU.

Library use::

    from uuvgen.generate import load_inputs, generate
    traj = generate(load_inputs("missions/table3.yaml"))
    traj.nav.att, traj.imu.dtheta_true, ...
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from uuvgen.config.limits import check_name, check_text, shown, shown_path, vehicle_problems
from uuvgen.config.loader import load, read_bounded, read_yaml, validate
from uuvgen.config.mission import Mission
from uuvgen.config.vehicle import Vehicle
from uuvgen.data import Commands, ImuData, Nav, Trajectory
from uuvgen.errors import ConfigError, ParameterError
from uuvgen.nav import earth

if TYPE_CHECKING:
    from uuvgen.config.imu import ImuSpec
    from uuvgen.config.sensors import SensorSuite
    from uuvgen.guidance import Flight

MODELS = ("laav", "psins")


@dataclass(frozen=True)
class Inputs:
    """Validated inputs of one run and the verbatim YAML texts that made them."""

    mission: Mission
    vehicle: Vehicle
    imu: ImuSpec
    mission_path: str
    vehicle_path: str
    imu_path: str | None
    mission_text: str
    vehicle_text: str
    imu_text: str | None
    sensors: SensorSuite | None = None      # the aiding-sensor suite (uuvgen.sensors); None: none
    sensors_path: str | None = None
    sensors_text: str | None = None
    flight: Flight | None = None            # a route mission flown (uuvgen.guidance); None: segments


def _resolve(base: Path, ref: str) -> Path:
    p = Path(ref).expanduser()
    return p if p.is_absolute() else (base.parent / p)


def load_inputs(mission_path: str | Path, vehicle: str | Path | None = None,
                imu: str | Path | None = None, rate_hz: float | None = None,
                seed: int | None = None, sensors: str | Path | None = None) -> Inputs:
    """Read a mission and the files it names; command-line style overrides take precedence.

    ``imu="none"`` gives an error-free IMU, ``sensors="none"`` no aiding sensors. Paths
    inside the mission are relative to it.
    """
    from uuvgen.config.imu import ImuSpec

    mpath = Path(mission_path)
    data, mtext = read_yaml(mpath)
    mission = validate(Mission, data, str(mpath))
    updates: dict[str, float | int] = {}
    if rate_hz is not None:
        if not (math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError("rate_hz", f"must be a finite rate > 0 Hz (got {rate_hz:g} Hz)")
        updates["rate"] = float(rate_hz)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or not 0 <= seed < 2**63:
            raise ParameterError("seed", f"must be an integer in [0, 2**63) (got {shown(seed)})")
        updates["seed"] = int(seed)
    if updates:
        mission = mission.model_copy(update=updates)
    if vehicle is not None:
        vpath = Path(vehicle)
    elif mission.vehicle is not None:
        vpath = _resolve(mpath, mission.vehicle)
    else:
        raise ConfigError(f"{mpath}: vehicle: required key is missing "
                          "(name a vehicle file in the mission, or give one)")
    if vehicle is None:
        _readable(mpath, "vehicle", vpath)
    veh, vtext = load(Vehicle, vpath)
    if imu is not None and str(imu).lower() == "none":
        ipath, spec, itext = None, ImuSpec.ideal(), None
    else:
        ref = Path(imu) if imu is not None else (
            _resolve(mpath, mission.imu) if mission.imu is not None else None)
        if ref is None:
            ipath, spec, itext = None, ImuSpec.ideal(), None
        else:
            if imu is None:
                _readable(mpath, "imu", ref)
            spec, itext = load(ImuSpec, ref)
            ipath = str(ref)
    suite, spath, stext = _load_sensors(mpath, mission, sensors)
    flight = None
    if mission.guided:  # a route: flown here, so the run's duration is known from now on
        from uuvgen.guidance import fly_mission

        mission, flight = fly_mission(mission, veh, _gravity(mission), shown_path(mpath), str(mpath))
    return Inputs(mission, veh, spec, str(mpath), str(vpath), ipath, mtext, vtext, itext,
                  suite, spath, stext, flight)


def _load_sensors(mpath: Path, mission: Mission, sensors):
    """The aiding-sensor suite: ``sensors`` ("none" or a file) over the mission's key."""
    from uuvgen.config.sensors import SensorSuite

    if sensors is not None and str(sensors).lower() == "none":
        return None, None, None
    ref = Path(sensors) if sensors is not None else (
        _resolve(mpath, mission.sensors) if mission.sensors is not None else None)
    if ref is None:
        return None, None, None
    if sensors is None:
        _readable(mpath, "sensors", ref)
    suite, text = load(SensorSuite, ref)
    return suite, str(ref), text


def _readable(mission_path: Path, key: str, path: Path) -> None:
    """A file named in the mission must be readable; the error names the mission's key."""
    if os.path.isfile(path):
        return
    try:
        read_bounded(path, f"a {key} YAML file")
    except ConfigError as exc:
        raise ConfigError(f"{shown_path(mission_path)}: {key}: {exc} "
                          "(paths are relative to the mission)") from None


def check_inputs(inputs: Inputs) -> None:
    """Refuse, before anything is allocated, a run the model cannot compute or the machine
    cannot hold: implausible vehicle values (naming the YAML field), fewer than two samples,
    more samples than memory, a start time too large to resolve the sample interval."""
    veh = inputs.vehicle
    vsource = shown_path(inputs.vehicle_path)
    for field, text in (("name", veh.name), ("description", veh.description)):
        if text is not None:
            try:
                (check_name if field == "name" else check_text)(text)
            except ValueError as exc:
                raise ConfigError(f"{vsource}: {field}: {exc}") from None
    speeds = [inputs.mission.start.speed] + [s.speed for s in inputs.mission.segments
                                             if s.speed is not None]
    if inputs.flight is not None:
        speeds += [w.speed for w in inputs.flight.route]
    problems = vehicle_problems(veh, speeds)
    if problems:
        field, what = problems[0]
        more = f" [+{len(problems) - 1} more]" if len(problems) > 1 else ""
        raise ConfigError(f"{vsource}: {field}: {what}{more}")
    _check_size(inputs.mission, shown_path(inputs.mission_path))
    if inputs.sensors is not None:
        from uuvgen.sensors import check_suite

        check_suite(inputs.sensors, inputs.mission, str(inputs.sensors_path), inputs.mission_path)


def build_motion(inputs: Inputs, model: str = "laav", transition_s: float | None = None):
    """The motion model of a run: LAAV channels or the PSINS-style baseline."""
    from uuvgen.model.laav import LaavMotion, command_table

    if inputs.flight is not None:  # a route mission: the commands its autopilot flew
        if model != "laav":
            raise ParameterError("model", f"{model!r} renders segment missions only; a route "
                                 "(waypoints/patterns) is flown by the LAAV model")
        return inputs.flight.motion, inputs.flight.table
    if inputs.mission.guided:
        raise ParameterError("inputs", "a route mission must be flown first (load_inputs does)")
    g = _gravity(inputs.mission)
    table = command_table(inputs.mission, inputs.vehicle, g, source=inputs.mission_path)
    if model == "laav":
        return LaavMotion(table, inputs.vehicle, inputs.mission.start), table
    if model == "psins":
        from uuvgen.model.psins import DEFAULT_TRANSITION_S, PsinsMotion

        ts = DEFAULT_TRANSITION_S if transition_s is None else transition_s
        if not ts > 0:
            raise ParameterError("transition_s", f"must be > 0 s (got {ts:g})")
        return PsinsMotion(table, inputs.mission.start, ts, step_s=1.0 / inputs.mission.rate), table
    raise ParameterError("model", f"unknown model {model!r}; expected one of {', '.join(MODELS)}")


def _gravity(mission) -> float:
    """The gravity (m/s^2) the steady roll targets use: the constant, or WGS84 at the start."""
    return earth.G_PAPER if mission.gravity == "constant" else float(
        earth.gravity_down(np.array(mission.start.lat), np.array(-mission.start.depth),
                           "wgs84", earth.G_PAPER))


BYTES_PER_SAMPLE = 400  # peak memory per IMU sample, measured (1.3 GB for 3.6 M samples)


def _available_memory() -> float:
    """Bytes this process may use: physical memory, lowered by a cgroup limit or RLIMIT_AS."""
    import resource

    try:
        avail = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        avail = 64.0 * 2**30
    try:
        text = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if text.isdigit():
            avail = min(avail, float(text))
    except OSError:
        pass
    try:
        soft = resource.getrlimit(resource.RLIMIT_AS)[0]
        if soft != resource.RLIM_INFINITY and soft > 0:
            avail = min(avail, float(soft))
    except (ValueError, OSError):
        pass
    return avail


def _check_size(mission: Mission, source: str) -> None:
    """Refuse a run that cannot fit in memory or has fewer than two samples, before
    allocating anything. The sample count is computed in floating point (a duration of
    5e300 s must not become an integer first)."""
    duration, rate = mission.duration, mission.rate
    samples = duration * rate
    if not math.isfinite(samples):
        raise ConfigError(f"{source}: rate: {duration:g} s at {rate:g} Hz is not a finite number "
                          "of samples")
    if math.floor(samples + 1e-9) < 1:
        raise ConfigError(
            f"{source}: rate: {rate:g} Hz over the {duration:g} s mission gives one sample; "
            f"at least two are needed (a rate >= {1.0 / duration:.4g} Hz)")
    available = _available_memory()
    need = samples * BYTES_PER_SAMPLE
    if need > 0.8 * available:
        raise ConfigError(
            f"{source}: rate: {duration:g} s at {rate:g} Hz is {samples:.3g} samples, "
            f"about {need / 2**30:.3g} GiB; this machine allows {available / 2**30:.1f} GiB "
            "(lower the rate or split the mission)")
    t0 = mission.start.time
    if np.spacing(abs(t0) + duration) > 1e-3 / rate:
        raise ConfigError(f"{source}: start.time: {t0:g} s is too large to resolve the "
                          f"{1.0 / rate:g} s sample interval")


def _all_finite(a: np.ndarray) -> bool:
    """True when every element is finite. A NaN or inf makes the sum NaN or inf, so a finite
    sum proves it without a temporary array; only a non-finite sum (a NaN, or finite values
    near 1e308 that overflow) is looked at element by element."""
    if a.flags.c_contiguous:  # summed as one flat run (numpy's fastest reduction path)
        with np.errstate(over="ignore", invalid="ignore"):
            total = np.add.reduce(a.reshape(-1))
        if np.isfinite(total):
            return True
    return bool(np.isfinite(a).all())


class _NonFinite:
    """Refuses output that holds NaN or inf (a model overflowed on extreme values). The truth
    comes from the vehicle and the mission; the measured increments also from the IMU file."""

    def __init__(self, inputs: Inputs):
        self.inputs = inputs

    def check(self, what: str, *arrays: np.ndarray, first_row: int = 0,
              measured: bool = False) -> None:
        for a in arrays:
            if _all_finite(a):
                continue
            row = first_row + int(np.argwhere(~np.isfinite(a))[0][0])
            t = row / self.inputs.mission.rate
            if measured:
                source = f"{shown_path(self.inputs.imu_path or 'the ideal IMU')}: the IMU errors give"
            else:
                source = (f"{shown_path(self.inputs.vehicle_path)} with "
                          f"{shown_path(self.inputs.mission_path)}: the model gives")
            raise ConfigError(f"{source} non-finite {what} from sample {row} (t = {t:g} s); "
                              "the values are outside what can be computed (no output written)")

    def check_imu(self, truth: tuple[np.ndarray, ...], measured: tuple[np.ndarray, ...]) -> None:
        """The measured increments are (I + E) truth + errors: a NaN or inf in the truth
        reaches them, so they alone are scanned; the truth only when naming the culprit."""
        if all(_all_finite(a) for a in measured):
            return
        self.check("IMU increments", *truth)
        self.check("measured IMU increments", *measured, measured=True)


def _attrs(inputs: Inputs, model: str, motion, nodes: int) -> dict:
    from uuvgen.config.imu import ImuSpec

    mission = inputs.mission
    attrs = {
        "mission_name": mission.name,
        "mission_file": inputs.mission_path,
        "vehicle_file": inputs.vehicle_path,
        "imu_file": inputs.imu_path or "none",
        "mission_yaml": inputs.mission_text,
        "vehicle_yaml": inputs.vehicle_text,
        "imu_yaml": inputs.imu_text or ImuSpec.IDEAL_TEXT,
        "model": model,
        "seed": int(mission.seed),
        "rate_hz": float(mission.rate),
        "dt": 1.0 / mission.rate,
        "gravity_model": mission.gravity,
        "gravity_constant": earth.G_PAPER,
        "earth_rate": earth.OMEGA_IE,
        "earth_model": "WGS84 (a = 6378137 m, f = 1/298.257223563)",
        "quadrature_nodes": nodes,
    }
    if model == "psins":
        attrs["psins_transition_s"] = motion.transition_s
    if inputs.flight is not None:
        from uuvgen.guidance.record import plan_attrs

        attrs.update(plan_attrs(inputs.flight))
    if inputs.sensors is not None:
        attrs["sensors_file"] = inputs.sensors_path
        attrs["sensors_yaml"] = inputs.sensors_text
    if mission.start.utc is not None:  # (only when given: runs without one are unchanged)
        attrs["start_utc"] = mission.start.utc
    return attrs


def _commands(table, t0: float) -> Commands:
    return Commands(t=table.t + t0, speed=table.speed, rudder=table.rudder, stern=table.stern,
                    yaw_rate=table.yaw_rate, pitch=table.pitch)


def current_vector(mission) -> tuple[float, float, float] | None:
    """The mission's current as a NED vector (m/s) when it is uniform and steady, else None
    (none, or one that varies: ``current_field``)."""
    if mission.current is None or not mission.current.steady:
        return None
    north, east = mission.current.n_e
    return (north, east, 0.0)


def current_field(mission, source: str = "mission"):
    """The mission's current as a ``uuvgen.nav.current.CurrentField`` (None when it gives
    none); a realisation it cannot hold is a ``ConfigError`` naming ``source``."""
    from uuvgen.nav.current import from_mission

    try:
        return from_mission(mission)
    except ValueError as exc:
        raise ConfigError(f"{source}: current.variation: {exc}") from None


def _current_rows(mission, field, t: np.ndarray, depth: np.ndarray) -> np.ndarray | None:
    """The current at every truth sample (n, 3), NED m/s; None without one. A uniform steady
    current is its vector on every row; a varying one is evaluated at the samples' times
    (from the mission start) and depths, the values the synthesis used."""
    if field is None:
        return None
    c = current_vector(mission)
    if c is not None:
        return np.tile(np.asarray(c, float), (len(t), 1))
    return field.values(t, depth)


def _max_speed(mission) -> float:
    """The largest speed setting (m/s): a bound on the depth rate for the current's bandwidth."""
    return max([mission.start.speed] + [s.speed for s in mission.segments if s.speed is not None])


def _synthesize(inputs: Inputs, model: str, transition_s, progress, sink=None):
    from uuvgen.nav.synthesis import synthesize

    mission = inputs.mission
    field = current_field(mission, shown_path(inputs.mission_path))
    try:
        motion, table = build_motion(inputs, model, transition_s)
        s = synthesize(motion, mission.start.lat, mission.start.lon, mission.start.depth,
                       mission.rate, mission.duration, mission.gravity, earth.G_PAPER,
                       progress=progress, sink=sink,
                       current_n=current_vector(mission) if field is None or field.steady else field,
                       max_depth_rate_mps=1.5 * _max_speed(mission))
    except (OverflowError, FloatingPointError, ZeroDivisionError) as exc:
        raise ConfigError(f"{shown_path(inputs.vehicle_path)} with "
                          f"{shown_path(inputs.mission_path)}: the model overflows "
                          f"({type(exc).__name__}: {exc}); the vehicle or mission values are "
                          "outside what it can compute") from None
    return motion, table, s, field


def generate(inputs: Inputs, model: str = "laav", transition_s: float | None = None,
             progress=None) -> Trajectory:
    """Run the mission: truth AVP at every IMU time, exact IMU increments, IMU errors."""
    from uuvgen.nav.errors import apply_imu_errors

    mission = inputs.mission
    check_inputs(inputs)
    motion, table, s, field = _synthesize(inputs, model, transition_s, progress)
    dt = 1.0 / mission.rate
    dtheta, dv = apply_imu_errors(s.dtheta, s.dv, dt, inputs.imu, mission.seed)
    finite = _NonFinite(inputs)
    finite.check("truth (attitude, velocity, rates)", s.att, s.vel_n, s.rate_b, s.vel_b)
    finite.check("positions", s.lat, s.lon, s.depth)
    finite.check_imu((s.dtheta, s.dv), (dtheta, dv))
    t = s.t + mission.start.time
    nav = Nav(t=t, lat=s.lat, lon=s.lon, depth=s.depth, att=s.att, vel_n=s.vel_n,
              vel_b=s.vel_b, rate_b=s.rate_b, current_n=_current_rows(mission, field, s.t, s.depth))
    imu = ImuData(t=t[1:], gyro=dtheta / dt, accel=dv / dt, gyro_true=s.dtheta / dt,
                  accel_true=s.dv / dt, dtheta=dtheta, dv=dv, dtheta_true=s.dtheta,
                  dv_true=s.dv)
    return Trajectory(nav=nav, imu=imu, commands=_commands(table, mission.start.time),
                      attrs=_attrs(inputs, model, motion, s.nodes))


def generate_truth(inputs: Inputs, model: str = "laav", transition_s: float | None = None,
                   progress=None) -> Trajectory:
    """``generate`` without the IMU errors: the truth and the error-free IMU, computed once for
    runs that differ only in their noise (``uuvgen batch``). Its measured IMU arrays are the
    true ones (the same objects: not copies); :func:`with_imu_errors` adds a seed's errors.
    ``with_imu_errors(generate_truth(inputs), inputs.imu, inputs.mission.seed, inputs)``
    holds the arrays of ``generate(inputs)``, bit for bit."""
    mission = inputs.mission
    check_inputs(inputs)
    motion, table, s, field = _synthesize(inputs, model, transition_s, progress)
    dt = 1.0 / mission.rate
    finite = _NonFinite(inputs)
    finite.check("truth (attitude, velocity, rates)", s.att, s.vel_n, s.rate_b, s.vel_b)
    finite.check("positions", s.lat, s.lon, s.depth)
    finite.check("IMU increments", s.dtheta, s.dv)
    t = s.t + mission.start.time
    nav = Nav(t=t, lat=s.lat, lon=s.lon, depth=s.depth, att=s.att, vel_n=s.vel_n,
              vel_b=s.vel_b, rate_b=s.rate_b,
              current_n=_current_rows(mission, field, s.t, s.depth))
    gyro_true, accel_true = s.dtheta / dt, s.dv / dt
    imu = ImuData(t=t[1:], gyro=gyro_true, accel=accel_true, gyro_true=gyro_true,
                  accel_true=accel_true, dtheta=s.dtheta, dv=s.dv, dtheta_true=s.dtheta,
                  dv_true=s.dv)
    return Trajectory(nav=nav, imu=imu, commands=_commands(table, mission.start.time),
                      attrs=_attrs(inputs, model, motion, s.nodes))


def with_imu_errors(truth: Trajectory, spec: ImuSpec, seed: int,
                    inputs: Inputs | None = None) -> Trajectory:
    """``truth`` (from :func:`generate_truth`) with the measured IMU of ``spec`` and ``seed``
    (``uuvgen.nav.errors.apply_imu_errors`` on its error-free increments). The truth arrays
    are shared, not copied; ``attrs`` gets the seed. ``inputs`` (with ``spec`` as its IMU)
    names the files in a non-finite error."""
    from uuvgen.nav.errors import apply_imu_errors

    imu = truth.imu
    if imu is None:
        raise ParameterError("truth", "has no IMU to add errors to")
    dt = truth.dt
    dtheta, dv = apply_imu_errors(imu.dtheta_true, imu.dv_true, dt, spec, seed)
    if inputs is not None:
        _NonFinite(inputs).check_imu((imu.dtheta_true, imu.dv_true), (dtheta, dv))
    elif not (_all_finite(dtheta) and _all_finite(dv)):
        raise ConfigError("the IMU errors give non-finite measured IMU increments")
    measured = ImuData(t=imu.t, gyro=dtheta / dt, accel=dv / dt, gyro_true=imu.gyro_true,
                       accel_true=imu.accel_true, dtheta=dtheta, dv=dv,
                       dtheta_true=imu.dtheta_true, dv_true=imu.dv_true)
    import dataclasses

    # replace: whatever else the truth carries passes through unchanged
    return dataclasses.replace(truth, imu=measured, attrs={**truth.attrs, "seed": int(seed)})


def generate_to_file(inputs: Inputs, path, model: str = "laav",
                     transition_s: float | None = None, force: bool = False,
                     progress=None) -> dict:
    """``generate`` streamed into a ``trajectory`` artefact at ``path``; returns the summary.

    The same datasets, byte for byte, as ``write_trajectory(path, generate(...))``, without
    holding the truth rows and the rates in memory (at 1 kHz that is 0.7 GB less to touch).
    """
    from uuvgen.io.artefact import TrajectoryStream
    from uuvgen.nav.errors import apply_imu_errors

    mission = inputs.mission
    check_inputs(inputs)  # before the file and its datasets are created
    dt = 1.0 / mission.rate
    n = int(np.floor(mission.duration * mission.rate + 1e-9)) + 1
    stats = _StreamStats()
    finite = _NonFinite(inputs)
    aiding = _aiding_collector(inputs)
    with TrajectoryStream(path, n, force=force) as out:
        def sink(first, att, vel_n, rate_b, vel_b):
            finite.check("truth (attitude, velocity, rates)", att, vel_n, rate_b, vel_b,
                         first_row=first)
            out.write_truth_rows(first, att, vel_n, rate_b, vel_b)
            if aiding is not None:
                aiding.take(first, att, vel_n, rate_b, vel_b)
            stats.add(first, att, np.ascontiguousarray(vel_b[:, 0]))

        motion, table, s, field = _synthesize(inputs, model, transition_s, progress, sink)
        finite.check("positions", s.lat, s.lon, s.depth)
        t = s.t + mission.start.time
        out.write_positions(t, s.lat, s.lon, s.depth)
        current = _current_rows(mission, field, s.t, s.depth)
        if current is not None:
            out.write_current(current)
        dtheta, dv = apply_imu_errors(s.dtheta, s.dv, dt, inputs.imu, mission.seed)
        finite.check_imu((s.dtheta, s.dv), (dtheta, dv))
        out.write_imu(t[1:], dt, dtheta, dv, s.dtheta, s.dv)
        out.write_commands(_commands(table, mission.start.time))
        if inputs.flight is not None:
            from uuvgen.io.guidance import write_guidance

            write_guidance(out.f, inputs.flight, mission.start.time)
        records = {}
        if aiding is not None:
            from uuvgen.io.aiding import write_aiding

            records = aiding.finish(t, s.lat, s.lon, s.depth, current)
            write_aiding(out.f, records)
        out.set_attrs(_attrs(inputs, model, motion, s.nodes))
    info = stats.summary(out.attrs, t, s.lat, s.lon, s.depth, dt, path)
    if records:
        info["sensors"] = {name: rec.samples for name, rec in records.items()}
    return info


def _aiding_collector(inputs: Inputs):
    """Gathers the truth rows the aiding sensors sample (None without a suite)."""
    if inputs.sensors is None:
        return None
    from uuvgen.sensors import Collector, context

    return Collector(inputs.sensors, context(inputs.mission, inputs.mission_path))


class _StreamStats:
    """The summary's quantities, accumulated over the streamed truth rows (each row once)."""

    def __init__(self):
        self.next_row = 0
        self.speed_sum = 0.0
        self.speed_ends: list[float | None] = [None, None]
        self.max_roll = 0.0
        self.max_pitch = 0.0
        self.last_heading = 0.0

    def add(self, first: int, att: np.ndarray, speed: np.ndarray) -> None:
        skip = max(0, self.next_row - first)
        att, speed = att[skip:], speed[skip:]
        if len(speed) == 0:
            return
        if self.speed_ends[0] is None:
            self.speed_ends[0] = float(speed[0])
        self.speed_ends[1] = float(speed[-1])
        self.speed_sum += float(speed.sum())
        self.max_roll = max(self.max_roll, float(np.abs(att[:, 0]).max()))
        self.max_pitch = max(self.max_pitch, float(np.abs(att[:, 1]).max()))
        self.last_heading = float(att[-1, 2])
        self.next_row = first + skip + len(speed)

    def summary(self, attrs, t, lat, lon, depth, dt, path) -> dict:
        first, last = self.speed_ends
        distance = dt * (self.speed_sum - 0.5 * ((first or 0.0) + (last or 0.0)))
        return _summary_dict(attrs, t, lat, lon, depth, distance, self.max_roll, self.max_pitch,
                             self.last_heading, len(t) - 1, path)


def summary(traj: Trajectory, path: str | None = None) -> dict:
    """The short run summary that ``uuvgen generate`` prints (SI values, degrees for angles)."""
    nav = traj.nav
    # Path length: the trapezoid of the speed |V^n| = u over the samples (uniform steps).
    speed, _ = nav.speed()
    dt = float(nav.t[1] - nav.t[0]) if len(nav.t) > 1 else 0.0
    distance = float(dt * (speed.sum() - 0.5 * (speed[0] + speed[-1])))
    return _summary_dict(traj.attrs, nav.t, nav.lat, nav.lon, nav.depth, distance,
                         float(np.abs(nav.att[:, 0]).max()), float(np.abs(nav.att[:, 1]).max()),
                         float(nav.att[-1, 2]), len(traj.imu.t) if traj.imu is not None else 0,
                         path)


def _summary_dict(attrs, t, lat, lon, depth, distance, max_roll, max_pitch, heading, imu_samples,
                  path) -> dict:
    out = {
        "mission": attrs.get("mission_name"),
        "model": attrs.get("model"),
        "duration_s": float(t[-1] - t[0]),
        "rate_hz": attrs.get("rate_hz"),
        "samples": int(len(t)),
        "imu_samples": int(imu_samples),
        "distance_m": float(distance),
        "depth_range_m": [float(depth.min()), float(depth.max())],
        "max_abs_roll_deg": math.degrees(max_roll),
        "max_abs_pitch_deg": math.degrees(max_pitch),
        "final_position": {
            "lat_deg": math.degrees(float(lat[-1])),
            "lon_deg": math.degrees(float(lon[-1])),
            "depth_m": float(depth[-1]),
        },
        "final_heading_deg": math.degrees(heading),
        "seed": attrs.get("seed"),
        "imu": attrs.get("imu_file"),
    }
    if path is not None:
        out["output"] = str(path)
    return out
