"""From a study to a plan: every run's seed and drawn values, and the truths they share.

Runs whose mission, vehicle and current are the same (no truth-changing draw, or equal
ones) share one truth: it is computed once and every such run only adds its IMU noise and,
with a sensor suite, its aiding sensors' measurements (drawn in the worker from the run's
noise seed, like ``uuvgen generate --sensors SUITE --seed SEED``: a sensor samples the
truth, its mounting included, and never changes it).
Everything here is decided before any work starts, from the study alone, so the plan (and
the runs) are the same on any number of workers. Every drawn input is validated here: a
draw the input's model refuses is an error naming the run and the key, before any work.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from uuvgen.batch.draws import Sampler, key_stream, noise_seed
from uuvgen.batch.study import INITIAL, SENSOR_SPECS, Distribution, Study, truth_key
from uuvgen.config.imu import ImuSpec
from uuvgen.config.limits import shown_path
from uuvgen.config.loader import load, read_yaml
from uuvgen.config.mission import Mission
from uuvgen.config.vehicle import Vehicle
from uuvgen.errors import ConfigError

MANIFEST = "manifest.json"


@dataclass(frozen=True)
class TruthSpec:
    """One truth: a mission with its vehicle (and drawn terms), computed once."""

    index: int
    mission: int
    inputs: Any               # uuvgen.generate.Inputs with an ideal IMU
    model: str
    draws: dict[str, Any]     # the truth-changing draws, as the inputs hold them


@dataclass(frozen=True)
class RunSpec:
    """One run: its truth, noise seed, IMU and every drawn value."""

    run: int                  # global id (mission-major)
    index: int                # j, the run's index within its mission (keys its draws)
    mission: int
    name: str                 # file name in the output
    truth: int
    seed: int                 # IMU noise seed
    imu: ImuSpec
    imu_file: str
    imu_yaml: str
    draws: dict[str, Any]     # every drawn value (inputs' form; initial errors in SI)
    initial: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    sensors: Any = None       # the run's SensorSuite (None: no aiding sensors)
    sensors_file: str = ""
    sensors_yaml: str = ""
    context: Any = None       # uuvgen.sensors.Context of its truth (the seed is the run's)


@dataclass
class Plan:
    study: Study
    source: str               # the study file (or the mission, for the shorthand)
    text: str                 # its verbatim text
    sha256: str               # of the study's canonical form: resume refuses another study
    missions: list[str]
    truths: list[TruthSpec]
    runs: list[RunSpec]
    navigate: dict[str, Any] | None = None   # the filter's settings (batch.navigation.settings)

    def run_names(self) -> list[str]:
        return [r.name for r in self.runs]


def _resolve(base: Path, ref: str) -> Path:
    p = Path(ref).expanduser()
    return p if p.is_absolute() else base.parent / p


def _get(data: Any, parts: list[str]) -> Any:
    for part in parts:
        if not isinstance(data, dict) or part not in data:
            return None
        data = data[part]
    return data


def _set(data: dict, parts: list[str], value: Any) -> None:
    for part in parts[:-1]:
        nxt = data.get(part)
        if not isinstance(nxt, dict):
            nxt = data[part] = {}
        data = nxt
    data[parts[-1]] = value


def load_study(path: str | Path) -> tuple[Study, str]:
    """Read and validate a study file (ConfigError naming file and field)."""
    return load(Study, path)


def is_study(path: str | Path) -> bool:
    """Whether ``path`` (YAML) is a study (it has ``missions``) rather than a mission."""
    data, _ = read_yaml(path)
    return "missions" in data


def study_for_mission(mission: str | Path, runs: int, seed: int | None = None) -> tuple[Study, str]:
    """The shorthand ``uuvgen batch MISSION --runs N``: N runs of one mission differing in
    their noise seeds (base seed: ``seed``, else the mission's)."""
    from uuvgen.config.loader import validate

    p = Path(mission)
    data, _ = read_yaml(p)
    base = seed if seed is not None else data.get("seed", 0)
    doc = {"schema_version": 1, "name": str(data.get("name", p.stem)),
           "missions": [str(p.resolve())], "runs": runs, "seed": base}
    study = validate(Study, doc, str(p))
    return study, json.dumps(doc, indent=2)


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def make_plan(study: Study, source: str | Path, text: str) -> Plan:
    """Draw every run's values and group the runs by truth. Paths in the study are
    relative to ``source``."""
    from uuvgen.generate import check_inputs, load_inputs

    src = Path(source)
    where = shown_path(src)
    missions = [str(_resolve(src, m)) for m in study.missions]
    vehicle_path = str(_resolve(src, study.vehicle)) if study.vehicle else None
    imu_override = study.imu
    if imu_override is not None and imu_override.lower() != "none":
        imu_override = str(_resolve(src, imu_override))
    sensors_override = study.sensors
    if sensors_override is not None and sensors_override.lower() != "none":
        sensors_override = str(_resolve(src, sensors_override))
    # a file the study names is reported with the study and its field
    named: list[tuple[str, str | None]] = [(f"missions[{i}]", p) for i, p in enumerate(missions)]
    named += [("vehicle", vehicle_path), ("imu", imu_override), ("sensors", sensors_override)]
    for key, p in named:
        if p is not None and p.lower() != "none" and not Path(p).is_file():
            what = "is not a file" if Path(p).exists() else "no such file"
            raise ConfigError(f"{where}: {key}: {shown_path(Path(p))}: {what}")

    imu_files: dict[str, tuple[dict, str]] = {}

    def imu_doc(path: str | None) -> tuple[dict, str]:
        key = path or "none"
        if key not in imu_files:
            if path is None or path.lower() == "none":
                imu_files[key] = ({"schema_version": 1, "name": "ideal", "source": "no errors"},
                                  ImuSpec.IDEAL_TEXT)
            else:
                try:
                    data, itext = read_yaml(path)
                except ConfigError as exc:
                    raise ConfigError(f"{where}: imu: {exc}") from None
                load(ImuSpec, path)  # the file must be valid by itself
                imu_files[key] = (data, itext)
        return imu_files[key]

    spread = _spread(study, src) if study.vehicle_spread is not None else []
    keys = sorted(study.vary)
    truths: list[TruthSpec] = []
    runs: list[RunSpec] = []
    width = max(6, len(str(study.runs * len(missions) - 1)))
    suites: dict[str, tuple[dict, str]] = {}
    for m, mpath in enumerate(missions):
        base = load_inputs(mpath, vehicle=vehicle_path, imu="none", rate_hz=study.rate,
                           sensors=sensors_override)
        mdata, _ = read_yaml(base.mission_path)
        vdata, _ = read_yaml(base.vehicle_path)
        mission_imu = imu_override if imu_override is not None else (
            str(_resolve(Path(mpath), base.mission.imu)) if base.mission.imu else None)
        spath = base.sensors_path
        if spath is not None and spath not in suites:
            suites[spath] = read_yaml(spath)
        sdoc = suites[spath] if spath is not None else None
        _check_sensor_keys(where, keys, sdoc, spath, base.mission_path)
        samplers = {k: _sampler(where, k, study.vary[k], mdata, vdata,
                                imu_doc(mission_imu)[0], sdoc[0] if sdoc else {})
                    for k in keys if k != "imu"}
        by_truth: dict[str, int] = {}
        imu_cache: dict[str, tuple[ImuSpec, str]] = {}
        suite_cache: dict[str, tuple[Any, str]] = {}
        contexts: dict[int, Any] = {}
        for j in range(study.runs):
            draws: dict[str, Any] = {}
            initial: dict[str, tuple[float, float, float]] = {}
            ifile = mission_imu
            if "imu" in study.vary:
                values = study.vary["imu"].values or []
                pick = values[int(key_stream(study.seed, j, "imu").integers(len(values)))]
                ifile = str(_resolve(src, str(pick)))
                draws["imu"] = str(pick)
            for k, s in samplers.items():
                v = s.draw(key_stream(study.seed, j, k))
                if k.startswith("initial."):
                    vec = v * 3 if len(v) == 1 else v
                    initial[k.split(".", 1)[1]] = (vec[0], vec[1], vec[2])
                    draws[k] = list(vec)
                elif k.startswith("sensors.") and s.axes == 3 and not isinstance(
                        s.as_input(v), list):
                    draws[k] = [s.as_input(v)] * 3   # a sensor's vector term is a list of three
                else:
                    draws[k] = s.as_input(v)
            for p, sd in spread:
                nominal = base_value(base.vehicle, p)
                x = nominal + sd * float(key_stream(study.seed, j, "vehicle_spread." + p.key)
                                         .standard_normal())
                draws["vehicle." + p.path] = f"{p.display(x)!r} {p.unit}" if p.unit else x
            tdraws = {k: v for k, v in draws.items() if truth_key(k)}
            tkey = _canonical(tdraws)
            if tkey not in by_truth:
                by_truth[tkey] = len(truths)
                truths.append(_truth(len(truths), m, base, mdata, vdata, tdraws, study, where, j,
                                     check_inputs))
            idraws = {k: v for k, v in draws.items() if k.startswith("imu.")}
            ikey = _canonical([ifile, idraws])
            if ikey not in imu_cache:
                imu_cache[ikey] = _imu(imu_doc(ifile), idraws, where, j)
            spec, iyaml = imu_cache[ikey]
            truth = truths[by_truth[tkey]]
            suite, syaml, ctx = None, "", None
            if sdoc is not None:
                sdraws = {k: v for k, v in draws.items() if k.startswith("sensors.")}
                skey = _canonical(sdraws)
                if skey not in suite_cache:
                    suite_cache[skey] = _suite(sdoc, sdraws, where, j)
                suite, syaml = suite_cache[skey]
                if truth.index not in contexts:
                    from uuvgen.sensors import context

                    contexts[truth.index] = context(truth.inputs.mission,
                                                    truth.inputs.mission_path)
                ctx = contexts[truth.index]
                if sdraws:
                    _check_timing(suite, truth.inputs.mission, where, j)
            rid = m * study.runs + j
            runs.append(RunSpec(run=rid, index=j, mission=m, name=f"run-{rid:0{width}d}.h5",
                                truth=by_truth[tkey],
                                seed=noise_seed(study.seed, j, study.seeds), imu=spec,
                                imu_file=ifile or "none", imu_yaml=iyaml, draws=draws,
                                initial=initial, sensors=suite, sensors_file=spath or "",
                                sensors_yaml=syaml, context=ctx))
    dump = study.model_dump(mode="json")
    for key in ("sensors", "navigate"):   # absent keys leave the digest of older studies
        if dump.get(key) is None:
            dump.pop(key, None)
    digest = hashlib.sha256(_canonical(dump).encode()).hexdigest()
    plan = Plan(study, str(src), text, digest, missions, truths, runs)
    if study.navigate is not None:
        from uuvgen.batch.navigation import settings

        plan.navigate = settings(study.navigate, plan, where)
    return plan


def _check_sensor_keys(where: str, keys: list[str], sdoc: tuple[dict, str] | None,
                       spath: str | None, mission_path: str) -> None:
    """A varied sensor term needs a suite that has the sensor."""
    for k in keys:
        if not k.startswith("sensors."):
            continue
        sensor = k.split(".")[1]
        if sdoc is None:
            raise ConfigError(f"{where}: vary.{k}: the runs of {shown_path(mission_path)} have no "
                              "sensor suite (give sensors: FILE in the study or the mission)")
        if not isinstance(sdoc[0].get(sensor), dict):
            have = [n for n in SENSOR_SPECS if isinstance(sdoc[0].get(n), dict)]
            raise ConfigError(f"{where}: vary.{k}: the suite {shown_path(spath or '')} has no "
                              f"{sensor} (it has: {', '.join(have) or 'no sensor'})")


def _suite(doc: tuple[dict, str], sdraws: dict, where: str, j: int) -> tuple[Any, str]:
    """The run's sensor suite: the file's, with its drawn terms."""
    from uuvgen.config.loader import validate
    from uuvgen.config.sensors import SensorSuite

    data, text = doc
    if not sdraws:
        return SensorSuite.model_validate(data), text
    import yaml

    d = copy.deepcopy(data)
    for k, v in sdraws.items():
        _set(d, k.split(".")[1:], v)
    suite = validate(SensorSuite, d, f"{where}: run {j}: drawn sensors")
    return suite, "# drawn by uuvgen batch\n" + yaml.safe_dump(d, sort_keys=False)


def _check_timing(suite: Any, mission: Mission, where: str, j: int) -> None:
    """A drawn rate or offset must fit the mission (``uuvgen.sensors.check_suite``'s rules)."""
    for name, spec in suite.sensors():
        if spec.rate > mission.rate * (1 + 1e-9):
            raise ConfigError(f"{where}: run {j}: drawn sensors: {name}.rate: {spec.rate:g} Hz is "
                              f"above the mission's {mission.rate:g} Hz (a sensor samples the "
                              "truth)")
        if spec.offset > mission.duration:
            raise ConfigError(f"{where}: run {j}: drawn sensors: {name}.offset: {spec.offset:g} s "
                              f"is after the {mission.duration:g} s mission")


def _sampler(where: str, key: str, dist: Distribution, mdata: dict, vdata: dict,
             idata: dict, sdata: dict | None = None) -> Sampler:
    parts = key.split(".")
    head, rest = parts[0], parts[1:]
    if head == "initial":
        nominal, axes = None, 3
    elif head == "sensors":
        default = SENSOR_SPECS[rest[0]].model_fields[rest[1]].default
        nominal, axes = _get(sdata or {}, rest), 3 if isinstance(default, tuple) else 1
    else:
        doc = {"mission": mdata, "vehicle": vdata, "imu": idata}[head]
        nominal, axes = _get(doc, rest), 3 if head == "imu" else 1
    try:
        s = Sampler(key, dist, nominal, axes)
        if head == "initial":
            si_unit = INITIAL[rest[0]][0]
            unit = s.unit
            if unit is None or unit == "dimensionless" and si_unit != "rad":
                raise ValueError(f"expected quantities in units of {si_unit}")
            from uuvgen.config.units import parse_quantity

            parse_quantity(f"1 {unit}", si_unit)  # the dimension must be right
    except ValueError as exc:
        raise ConfigError(f"{where}: vary.{key}: {exc}") from None
    return s


def base_value(vehicle: Vehicle, p: Any) -> float:
    """The vehicle's SI value of the ``PARAMETERS`` row ``p``."""
    from uuvgen.model.params import LaavParams

    v = LaavParams.from_vehicle(vehicle).value(p.name)
    return float("nan") if v is None else float(v)


def _spread(study: Study, src: Path) -> list[tuple[Any, float]]:
    """(parameter row, standard deviation in SI) of every vehicle term drawn per run."""
    from uuvgen.io.identification import read_identification
    from uuvgen.model.params import PARAMETERS

    assert study.vehicle_spread is not None
    vs = study.vehicle_spread
    where = shown_path(src)
    ident = read_identification(_resolve(src, vs.identification))
    stderr = ident["attrs"].get("stderr") or {}
    rows = [p for p in PARAMETERS if p.kind in ("dynamics", "kinematic")]
    known = {p.key for p in rows}
    if vs.parameters is not None:
        bad = [k for k in vs.parameters if k not in known]
        if bad:
            raise ConfigError(f"{where}: vehicle_spread.parameters: unknown key {bad[0]!r}; "
                              f"expected one of {', '.join(sorted(known))}")
        missing = [k for k in vs.parameters if not _finite(stderr.get(k))]
        if missing:
            raise ConfigError(f"{where}: vehicle_spread.parameters: {missing[0]} has no standard "
                              f"error in {vs.identification}")
    chosen = [p for p in rows if _finite(stderr.get(p.key))
              and (vs.parameters is None or p.key in vs.parameters)]
    if not chosen:
        raise ConfigError(f"{where}: vehicle_spread: {vs.identification} reports no standard error")
    return [(p, vs.scale * float(stderr[p.key])) for p in chosen]


def _finite(x: Any) -> bool:
    return isinstance(x, int | float) and math.isfinite(x) and x >= 0


def _truth(index: int, m: int, base: Any, mdata: dict, vdata: dict, tdraws: dict, study: Study,
           where: str, j: int, check_inputs: Any) -> TruthSpec:
    """The inputs of one truth: the mission and vehicle with their drawn terms."""
    if not tdraws:
        inputs = base
    else:
        import yaml

        mission, vehicle = copy.deepcopy(mdata), copy.deepcopy(vdata)
        for k, v in tdraws.items():
            head, *rest = k.split(".")
            _set(mission if head == "mission" else vehicle, rest, v)
        if any(k.startswith("vehicle.roll.recovery.") for k in tdraws):
            rec = vehicle["roll"]["recovery"]
            if "zeta" in rec and "omega_n" in rec:
                rec.pop("decay", None)  # the two drawn terms define it
        from uuvgen.config.loader import validate

        mm = validate(Mission, mission, f"{where}: run {j}: drawn mission")
        vv = validate(Vehicle, vehicle, f"{where}: run {j}: drawn vehicle")
        if study.rate is not None:
            mm = mm.model_copy(update={"rate": float(study.rate)})
        inputs = dataclasses.replace(
            base, mission=mm, vehicle=vv,
            mission_text=yaml.safe_dump(mission, sort_keys=False) if any(
                k.startswith("mission.") for k in tdraws) else base.mission_text,
            vehicle_text=yaml.safe_dump(vehicle, sort_keys=False) if any(
                k.startswith("vehicle.") for k in tdraws) else base.vehicle_text)
    try:
        check_inputs(inputs)
    except ConfigError as exc:
        raise ConfigError(f"{where}: run {j}: {exc}") from None
    return TruthSpec(index, m, inputs, study.model, tdraws)


def _imu(doc: tuple[dict, str], idraws: dict, where: str, j: int) -> tuple[ImuSpec, str]:
    data, text = doc
    if not idraws:
        spec = ImuSpec.model_validate(data)
        return spec, text
    import yaml

    d = copy.deepcopy(data)
    for k, v in idraws.items():
        _set(d, k.split(".")[1:], v)
    from uuvgen.config.loader import validate

    spec = validate(ImuSpec, d, f"{where}: run {j}: drawn imu")
    return spec, "# drawn by uuvgen batch\n" + yaml.safe_dump(d, sort_keys=False)
