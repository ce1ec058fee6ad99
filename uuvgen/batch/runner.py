"""Running a plan on Dask: truths once, broadcast to the workers, then every run's noise.

The client (this process) plans, submits and keeps the manifest; workers compute. Each
truth is one task (:func:`compute_truth`); when it serves many runs it is replicated to
every worker before the runs are submitted, so no worker recomputes or waits for it, and
it keeps its lineage (a worker that dies takes its copy with it; the others still hold
one, or the scheduler recomputes it). Each run is one task (:func:`run_one`): the IMU
errors of its seed added to the truth's error-free increments
(:func:`uuvgen.generate.with_imu_errors`), with a sensor suite its aiding measurements drawn
from the run's noise seed (:func:`run_aiding`), with ``navigate:`` the reference filter run on
it from memory (``uuvgen.batch.navigation``), the file written atomically, its sha256 (and
the filter's figures) returned.
A worker that dies mid-run loses nothing: the scheduler gives its runs to another worker
(up to ``distributed.scheduler.allowed-failures`` times), and a run's file is published
only when whole, under its own name, so a retried run replaces nothing but itself.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import os
import time
import uuid
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from uuvgen.batch.manifest import Manifest
from uuvgen.batch.planner import MANIFEST, Plan, RunSpec, TruthSpec
from uuvgen.batch.store import Store
from uuvgen.errors import ParameterError, UuvgenError

CONNECT_TIMEOUT_S = 3.0       # an existing scheduler must answer within this
BROADCAST_MAX_TRUTHS = 16     # replicate truths to every worker when there are at most this many


# --------------------------------------------------------------------------------------
# Worker tasks
# --------------------------------------------------------------------------------------
def compute_truth(spec: TruthSpec):
    """The truth and error-free IMU of one mission (a Trajectory)."""
    from uuvgen.generate import generate_truth

    return generate_truth(spec.inputs, model=spec.model)


#: Per-run steps after the IMU errors, ``step(trajectory, run) -> trajectory`` (e.g. a fault
#: injected into the IMU, drawn from ``run.seed``). Whatever a step adds to the trajectory is
#: written with the run as ``write_trajectory`` writes it; the truth's own extra groups pass
#: through ``with_imu_errors`` unchanged. The list is sent with the tasks (steps must be
#: importable functions), so a step registered in the client runs on every worker.
RUN_STEPS: list[Callable[[Any, RunSpec], Any]] = []


def make_run(truth, run: RunSpec, meta: dict[str, Any]):
    """The trajectory of one run: ``truth`` with the run's IMU errors and batch attributes."""
    from uuvgen.generate import with_imu_errors

    traj = with_imu_errors(truth, run.imu, run.seed)
    for step in meta.get("steps", RUN_STEPS):
        traj = step(traj, run)
    attrs = dict(traj.attrs)
    attrs.update({
        "imu_file": run.imu_file,
        "imu_yaml": run.imu_yaml,
        "command_line": meta.get("command_line", ""),
        "batch_study": meta["study"],
        "batch_study_sha256": meta["sha256"],
        "batch_run": int(run.run),
        "batch_run_index": int(run.index),
        "batch_truth": int(run.truth),
        "batch_draws_json": json.dumps(run.draws, sort_keys=True),
    })
    for key, value in run.initial.items():
        attrs[f"initial_error_{key}"] = np.asarray(value, dtype=float)
    if run.sensors is not None:
        attrs["sensors_file"] = run.sensors_file
        attrs["sensors_yaml"] = run.sensors_yaml
    return dataclasses.replace(traj, attrs=attrs)


def run_aiding(traj, run: RunSpec) -> dict[str, Any]:
    """The run's aiding-sensor records ({name: SensorRecord}; empty without a suite): its suite
    on the truth rows the sensors sample, every random stream from the run's noise seed, as
    ``uuvgen generate --sensors SUITE --seed SEED`` draws them (``uuvgen.sensors.common``)."""
    if run.sensors is None:
        return {}
    from uuvgen.sensors import rows_needed, simulate, truth_rows

    ctx = dataclasses.replace(run.context, seed=int(run.seed))
    by_sensor = rows_needed(run.sensors, ctx)
    parts = list(by_sensor.values())
    rows = np.unique(np.concatenate(parts)) if parts else np.zeros(0, np.int64)
    return simulate(run.sensors, truth_rows(traj.nav, rows), ctx, by_sensor)


def _context(context):
    """The sensors' context of a truth, as a task (``_execute``)."""
    return context


def run_one(truth, run: RunSpec, store: Store, meta: dict[str, Any],
            context=None) -> dict[str, Any]:
    """Make and publish one run; returns its manifest record. ``context``: the sensors'
    context of its truth, when it travels apart from ``run``."""
    from uuvgen.io.artefact import write_trajectory

    t0, c0 = time.perf_counter(), time.thread_time()
    if context is not None:
        run = dataclasses.replace(run, context=context)
    traj = make_run(truth, run, meta)
    records = run_aiding(traj, run)
    nav, series = None, None
    cfg = meta.get("navigate")
    if cfg is not None:
        from uuvgen.batch.navigation import navigate_run

        nav, series = navigate_run(traj, records, cfg, run.name, run.initial)
    extra = None
    if records or series is not None:   # without them the file is write_trajectory's alone
        extra = functools.partial(_write_extra, records=records, series=series, cfg=cfg or {})
    digest, size = store.write_file(run.name, lambda p: write_trajectory(p, traj, force=True,
                                                                         extra=extra))
    rec = {"status": "done", "wall_s": round(time.perf_counter() - t0, 4),
           "cpu_s": round(time.thread_time() - c0, 4), "bytes": size,
           "sha256": digest, "worker": _worker_name(), "error": None}
    if nav is not None:
        rec["navigation"] = nav
    return rec


def _write_extra(f, records: dict, series: dict | None, cfg: dict) -> None:
    """A run's /aiding groups and its /consistency series, into its open file."""
    from uuvgen.batch.navigation import write_series
    from uuvgen.io.aiding import write_aiding

    write_aiding(f, records)
    if series is not None:
        write_series(f, series, cfg)


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


# --------------------------------------------------------------------------------------
# The cluster
# --------------------------------------------------------------------------------------
def _dask():
    try:
        import distributed
    except ImportError:
        from uuvgen.errors import UsageError

        raise UsageError("uuvgen batch needs Dask: pip install 'uuvgen[batch]'") from None
    return distributed


def parse_memory(limit: str | int | float | None) -> str | int:
    """``"auto"`` (the machine's memory shared among the workers), or bytes ("4 GiB")."""
    if limit is None or str(limit).strip().lower() == "auto":
        return "auto"
    from dask.utils import parse_bytes

    try:
        n = int(parse_bytes(str(limit).replace(" ", "")))
    except (ValueError, TypeError):
        raise ParameterError("memory_limit", f"expected 'auto' or a size such as '4 GiB' "
                                             f"(got {limit!r})") from None
    if n <= 0:
        raise ParameterError("memory_limit", f"must be > 0 bytes (got {limit!r})")
    return n


@contextlib.contextmanager
def client(workers: int | None = None, scheduler: str | None = None,
           memory_limit: str | int | None = "auto", processes: bool = True,
           timeout_s: float = CONNECT_TIMEOUT_S) -> Iterator[Any]:
    """A Dask client: on a new LocalCluster (``workers`` processes, one thread each, default
    one per core, each under ``memory_limit``) or on the scheduler at ``scheduler``."""
    distributed = _dask()
    import logging

    if scheduler is not None:
        if workers is not None:
            raise ParameterError(("workers", "scheduler"), "give one: an existing cluster has "
                                                          "its own workers")
        try:
            c = distributed.Client(scheduler, timeout=f"{timeout_s}s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as exc:
            reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ParameterError("scheduler", f"{scheduler}: no Dask scheduler answered within "
                                              f"{timeout_s:g} s ({reason[:200]})") from None
        try:
            yield c
        finally:
            with contextlib.suppress(Exception):
                c.close(timeout=10)
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("workers", f"must be an integer >= 1 (got {workers!r})")
    cluster = distributed.LocalCluster(
        n_workers=n, threads_per_worker=1, processes=processes,
        memory_limit=parse_memory(memory_limit), dashboard_address=":0",
        silence_logs=logging.CRITICAL)
    try:
        c = distributed.Client(cluster, set_as_default=False)
        try:
            yield c
        finally:
            with contextlib.suppress(Exception):
                c.close(timeout=10)
    finally:
        with contextlib.suppress(Exception):
            cluster.close(timeout=10)


def _worker_limits(c) -> tuple[int, float]:
    """(workers, the smallest memory limit among them in bytes; inf when unlimited)."""
    info = c.scheduler_info(n_workers=-1) if _takes_n_workers(c) else c.scheduler_info()
    ws = info.get("workers", {})
    limits = [float(w.get("memory_limit") or 0) for w in ws.values()]
    limits = [x for x in limits if x > 0]
    return len(ws), (min(limits) if limits else float("inf"))


def _takes_n_workers(c) -> bool:
    import inspect

    return "n_workers" in inspect.signature(c.scheduler_info).parameters


def check_memory(plan: Plan, limit: float) -> None:
    """Refuse a plan whose largest run cannot fit a worker's memory limit."""
    from uuvgen.generate import BYTES_PER_SAMPLE

    worst = max(t.inputs.mission.duration * t.inputs.mission.rate for t in plan.truths)
    per_sample = BYTES_PER_SAMPLE
    if plan.navigate is not None:   # the filter's estimate and errors on top
        from uuvgen.batch.navigation import BYTES_PER_SAMPLE as NAVIGATE_BYTES

        per_sample += NAVIGATE_BYTES
    need = worst * per_sample
    if need > 0.8 * limit:
        raise ParameterError("memory_limit", f"a run of {worst:.3g} samples needs about "
                                             f"{need / 2**30:.3g} GiB; a worker is allowed "
                                             f"{limit / 2**30:.3g} GiB (fewer workers, a larger "
                                             "limit, or a lower rate)")


# --------------------------------------------------------------------------------------
# The batch
# --------------------------------------------------------------------------------------
def verify_done(store: Store, old: Manifest, plan: Plan, threads: int = 4) -> dict[int, dict]:
    """The records of ``old`` whose run is done and whose file is there with its checksum."""
    from concurrent.futures import ThreadPoolExecutor

    planned = {r.run: r for r in plan.runs}
    candidates = [r for r in old.runs() if r["status"] == "done" and r["run"] in planned
                  and r.get("file") == planned[r["run"]].name and r.get("sha256")]
    with ThreadPoolExecutor(max_workers=threads) as pool:
        sums = list(pool.map(lambda r: store.sha256(r["file"]), candidates))
    return {r["run"]: r for r, s in zip(candidates, sums, strict=True) if s == r["sha256"]}


def prepare_output(store: Store, plan: Plan, resume: bool, force: bool) -> tuple[Manifest, dict]:
    """The new manifest (with the verified records of a resumed batch) and those records.
    Writes nothing: the output is created by :meth:`Store.prepare` once work can start."""
    store.check()
    old = Manifest.read(store)
    runs = [n for n in store.names() if n.startswith("run-") and n.endswith(".h5")]
    if old is None and resume and runs:
        raise ParameterError("resume", f"{store.path(MANIFEST)}: no manifest beside the run "
                                       "files; nothing to resume from")
    if not resume and not force and (old is not None or runs):
        raise ParameterError(("resume", "force"), f"{store.url}: holds a batch; resume it or "
                                                  "start over")
    kept: dict[int, dict] = {}
    if resume and old is not None:
        study = old.doc.get("study", {})
        if study.get("sha256") != plan.sha256:
            raise ParameterError("resume", f"{store.path(MANIFEST)}: is the manifest of another "
                                           f"study ({study.get('name')!r}, {study.get('source')}); "
                                           "resume with the study that made it")
        kept = verify_done(store, old, plan)
    manifest = Manifest.new(store, plan)
    for rid, rec in kept.items():
        manifest.record(rid, **{k: rec.get(k) for k in ("status", "wall_s", "cpu_s", "bytes",
                                                        "sha256", "worker", "error")})
        if rec.get("navigation") is not None:   # the filter's figures stay with their run
            manifest.record(rid, navigation=rec["navigation"])
    return manifest, kept


def run_batch(plan: Plan, output: str | os.PathLike, *, workers: int | None = None,
              scheduler: str | None = None, memory_limit: str | int | None = "auto",
              resume: bool = False, force: bool = False, processes: bool = True,
              progress: Callable[[int, int], None] | None = None,
              on_result: Callable[[dict, Any], None] | None = None,
              command_line: str = "", save_every_s: float = 2.0) -> dict[str, Any]:
    """Run ``plan`` into ``output`` (a directory or an fsspec URL); returns a summary.

    ``resume``: keep the runs a previous manifest records as done whose files match their
    checksums, do the rest. ``force``: start over in an output that holds a batch.
    ``on_result(record, client)`` is called in the client after each run (tests use it).
    """
    t_start = time.perf_counter()
    store = Store(output)
    manifest, kept = prepare_output(store, plan, resume, force)
    todo = [r for r in plan.runs if r.run not in kept]
    total = len(plan.runs)
    done = len(kept)
    meta = {"study": plan.study.name, "sha256": plan.sha256, "command_line": command_line,
            "steps": list(RUN_STEPS), "navigate": plan.navigate}
    with contextlib.ExitStack() as stack:
        c = None
        if todo:  # a scheduler that does not answer leaves no output behind
            c = stack.enter_context(client(workers, scheduler, memory_limit, processes))
            n_workers, limit = _worker_limits(c)
            check_memory(plan, limit)
        store.prepare()
        manifest.save()
        if progress is not None:
            progress(done, total)
        try:
            if c is not None:
                done = _execute(c, plan, todo, store, meta, manifest, n_workers, done, total,
                                progress, on_result, save_every_s)
        finally:
            manifest.save()
            store.sweep()
    counts = manifest.counts()
    failed = [r for r in manifest.runs() if r["status"] != "done"]
    return {"study": plan.study.name, "output": store.url, "runs": total,
            "done": counts["done"], "failed": counts["failed"], "pending": counts["pending"],
            "resumed": len(kept), "truths": len(plan.truths),
            "wall_s": round(time.perf_counter() - t_start, 3),
            "first_failure": ({"run": failed[0]["run"], "file": failed[0]["file"],
                               "error": failed[0]["error"],
                               "exit_code": failed[0].get("exit_code") or 1}
                              if failed else None)}


def _execute(c, plan: Plan, todo: list[RunSpec], store: Store, meta: dict, manifest: Manifest,
             n_workers: int, done: int, total: int, progress, on_result,
             save_every_s: float) -> int:
    distributed = _dask()
    token = uuid.uuid4().hex[:12]
    needed = sorted({r.truth for r in todo})
    truths = {i: c.submit(compute_truth, plan.truths[i], key=f"truth-{i}-{token}", pure=False)
              for i in needed}
    # the sensors' context of each truth (a seabed grid can be megabytes) travels once, as a
    # task of its own (it keeps its lineage like the truth), not with every run
    contexts = {}
    for r in todo:
        if r.context is not None and r.truth not in contexts:
            contexts[r.truth] = c.submit(_context, r.context, key=f"context-{r.truth}-{token}",
                                         pure=False)
    per_truth = {i: sum(1 for r in todo if r.truth == i) for i in needed}
    if len(needed) <= BROADCAST_MAX_TRUTHS and max(per_truth.values()) > 1 and n_workers > 1:
        ok = [f for f in [*truths.values(), *contexts.values()]
              if f.exception() is None]  # (waits for each)
        if ok:
            c.replicate(ok)  # every worker holds every truth before the runs start
    futures = {}
    for r in todo:
        f = c.submit(run_one, truths[r.truth], dataclasses.replace(r, context=None), store, meta,
                     contexts.get(r.truth), key=f"run-{r.run}-{token}", pure=False)
        futures[f.key] = (f, r)
    by_key = {k: r for k, (f, r) in futures.items()}
    for f in distributed.as_completed([f for f, _ in futures.values()], loop=c.loop):
        run = by_key[f.key]
        try:
            rec = f.result()
        except Exception as exc:  # noqa: BLE001 - a failed run is recorded, the batch goes on
            rec = {"status": "failed", "error": _one_line(exc), "exit_code": _exit_code(exc)}
        manifest.record(run.run, **rec)
        done += 1
        if progress is not None:
            progress(done, total)
        if on_result is not None:
            on_result({"run": run.run, **rec}, c)
        manifest.maybe_save(save_every_s)
        f.release()
    return done


def _exit_code(exc: BaseException) -> int:
    """The exit code a failed run stands for: its error's, 5 for a worker that kept dying
    (out of memory, killed), else 1."""
    from uuvgen.errors import EXIT_INTERNAL, EXIT_RESOURCE

    if isinstance(exc, UuvgenError):
        return exc.exit_code
    if type(exc).__name__ == "KilledWorker" or isinstance(exc, MemoryError | OSError):
        return EXIT_RESOURCE
    return EXIT_INTERNAL


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, UuvgenError):
        text = str(exc)
    else:
        first = (str(exc).strip().splitlines() or [""])[0]
        text = f"{type(exc).__name__}: {first}"
    return text[:1000]
