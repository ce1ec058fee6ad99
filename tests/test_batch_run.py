"""``uuvgen batch`` on Dask: determinism across workers and clusters, fsspec output, a killed
worker, a killed batch resumed, summaries, and bad input (exit 2, one line, no output)."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import socket
import subprocess
import sys
import time
import uuid

import distributed  # noqa: F401  (uuvgen[batch], installed by make install: never skipped)
import numpy as np
import pytest
from helpers import write_yaml

from uuvgen.batch.planner import MANIFEST, load_study, make_plan
from uuvgen.batch.runner import compute_truth, make_run, run_batch
from uuvgen.io.artefact import read_trajectory

SEGMENTS = [{"duration": "60 s", "speed": "2 m/s"}, {"duration": "60 s", "rudder": "10 deg"}]
IMU = {"schema_version": 1, "name": "t",
       "gyro": {"arw": "0.1 deg/sqrt(h)", "bias_instability": "1 deg/h", "correlation_time": "300 s",
                "scale_factor": "100 ppm"},
       "accel": {"vrw": "30 ug/sqrt(Hz)", "bias_repeatability": "1 mg", "arrw": "1 ug/sqrt(s)"}}
ARRAYS = ("imu/dtheta", "imu/dv", "imu/gyro", "imu/accel", "imu/dtheta_true", "nav/att",
          "nav/vel_n", "nav/lat", "nav/depth")


def uuvgen(*args, cwd=None, **kw):
    return subprocess.run([sys.executable, "-m", "uuvgen", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd, **kw)


def _study(tmp_path, make_mission, runs=20, rate="10 Hz", segments=SEGMENTS, name="study",
           **extra):
    mission = make_mission(segments, rate=rate, imu=IMU, seed=1, name=f"{name}-mission")
    doc = {"schema_version": 1, "name": name, "missions": [mission.name], "runs": runs, "seed": 4,
           "vary": {"imu.gyro.arw": {"dist": "loguniform", "low": "0.05 deg/sqrt(h)",
                                     "high": "0.2 deg/sqrt(h)"},
                    "initial.att": {"dist": "normal", "mean": "0 deg", "std": "0.1 deg",
                                    "per_axis": True}}}
    doc.update(extra)
    return write_yaml(tmp_path / f"{name}.yaml", doc)


def _plan(path):
    study, text = load_study(path)
    return make_plan(study, path, text)


def _arrays(path) -> dict[str, np.ndarray]:
    import h5py

    with h5py.File(path, "r") as f:
        return {k: f[k][()] for k in ARRAYS}


def _same(a: dict, b: dict) -> bool:
    return all(np.array_equal(a[k], b[k]) for k in ARRAYS)


def _manifest(out) -> dict:
    return json.loads((out / MANIFEST).read_text())


def _sha(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _check_complete(out, plan):
    """Every planned run done once, its file there with the manifest's checksum, no temporary."""
    m = _manifest(out)
    assert m["counts"] == {"done": len(plan.runs), "pending": 0, "failed": 0}
    assert sorted(r["run"] for r in m["runs"]) == [r.run for r in plan.runs]
    files = sorted(p.name for p in out.iterdir() if p.name.startswith("run-"))
    assert files == sorted(plan.run_names())
    assert not [p for p in out.iterdir() if p.name.endswith(".part")]
    for r in m["runs"]:
        assert _sha(out / r["file"]) == r["sha256"] and r["bytes"] == (out / r["file"]).stat().st_size
    return m


def test_same_study_same_arrays_on_1_and_2_workers_and_a_scheduler_and_a_killed_worker(
        tmp_path, make_mission):
    from distributed import LocalCluster

    plan = _plan(_study(tmp_path, make_mission))
    assert len(plan.truths) == 1
    one = run_batch(plan, tmp_path / "w1", workers=1, processes=False)
    two = run_batch(plan, tmp_path / "w2", workers=2, processes=False)
    assert one["done"] == two["done"] == 20
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    try:
        sched = run_batch(plan, tmp_path / "sched", scheduler=cluster.scheduler_address)
        assert sched["done"] == 20
        m = _check_complete(tmp_path / "sched", plan)
        assert len({r["worker"] for r in m["runs"]}) == 2  # both worker processes took runs
        first = None
        for r in plan.runs:
            a = _arrays(tmp_path / "w1" / r.name)
            assert _same(a, _arrays(tmp_path / "w2" / r.name)), r.name
            assert _same(a, _arrays(tmp_path / "sched" / r.name)), r.name
            if first is None:
                first = a
            else:  # every run has its own noise, all share the truth
                assert not np.array_equal(a["imu/dv"], first["imu/dv"])
                assert np.array_equal(a["imu/dtheta_true"], first["imu/dtheta_true"])
        # the drawn values are in the run file and the manifest
        traj = read_trajectory(tmp_path / "sched" / plan.runs[3].name)
        assert np.allclose(traj.attrs["initial_error_att"], plan.runs[3].initial["att"])
        assert json.loads(traj.attrs["batch_draws_json"]) == json.loads(json.dumps(plan.runs[3].draws))
        assert m["runs"][3]["draws"] == json.loads(json.dumps(plan.runs[3].draws))
        assert traj.attrs["seed"] == plan.runs[3].seed

        # a worker process killed mid-batch: its runs go to the other, nothing lost or doubled
        heavy = _plan(_study(tmp_path, make_mission, runs=10, rate="20 Hz", name="heavy"))
        killed: list[int] = []

        def kill_one(rec, c):
            if killed:
                return
            busy = {w: ts for w, ts in c.processing().items() if ts}
            pids = c.run(os.getpid)
            victim = next(w for w in busy if w != rec["worker"]) if len(busy) > 1 else next(iter(busy))
            os.kill(pids[victim], signal.SIGKILL)
            killed.append(pids[victim])

        res = run_batch(heavy, tmp_path / "killed", scheduler=cluster.scheduler_address,
                        on_result=kill_one)
        assert killed and res["done"] == 10 and res["failed"] == 0
        _check_complete(tmp_path / "killed", heavy)
        truth = compute_truth(heavy.truths[0])
        meta = {"study": heavy.study.name, "sha256": heavy.sha256}
        for r in heavy.runs:  # every file holds its own run's arrays
            want = make_run(truth, r, meta)
            got = _arrays(tmp_path / "killed" / r.name)
            assert np.array_equal(got["imu/dv"], want.imu.dv)
            assert np.array_equal(got["imu/dtheta"], want.imu.dtheta)
    finally:
        cluster.close()


def test_fsspec_memory_output_resume_and_summary(tmp_path, make_mission):
    import fsspec

    from uuvgen.batch.summary import summarize
    from uuvgen.check import check

    plan = _plan(_study(tmp_path, make_mission, runs=4))
    url = f"memory://uuvgen-{uuid.uuid4().hex[:8]}/runs"
    res = run_batch(plan, url, workers=2, processes=False)
    assert res["done"] == 4
    fs = fsspec.filesystem("memory")
    root = url[len("memory://"):]
    names = sorted(p.rsplit("/", 1)[-1] for p in fs.ls(root, detail=False))
    assert names == sorted([MANIFEST, *plan.run_names()])
    m = json.loads(fs.cat_file(f"{root}/{MANIFEST}"))
    truth = compute_truth(plan.truths[0])
    for r, rec in zip(plan.runs, m["runs"], strict=True):
        data = fs.cat_file(f"{root}/{r.name}")
        assert hashlib.sha256(data).hexdigest() == rec["sha256"] and rec["status"] == "done"
        local = tmp_path / r.name
        local.write_bytes(data)
        want = make_run(truth, r, {"study": plan.study.name, "sha256": plan.sha256})
        assert np.array_equal(_arrays(local)["imu/dv"], want.imu.dv)
    # resume: every run is there with its checksum, nothing is redone
    again = run_batch(plan, url, resume=True, workers=1, processes=False)
    assert again["resumed"] == 4 and again["done"] == 4
    # a run whose file changed is redone
    fs.pipe_file(f"{root}/{plan.runs[1].name}", b"not the run")
    again = run_batch(plan, url, resume=True, workers=1, processes=False)
    assert again["resumed"] == 3 and again["done"] == 4
    assert hashlib.sha256(fs.cat_file(f"{root}/{plan.runs[1].name}")).hexdigest() == \
        json.loads(fs.cat_file(f"{root}/{MANIFEST}"))["runs"][1]["sha256"]
    # the summary aggregates the check --measured drift of every run
    s = summarize(url, workers=1)
    finals = [check(read_trajectory(tmp_path / r.name), measured=True)["horizontal_m"]["final"]
              for r in plan.runs]
    stats = s["missions"]["0"]["metrics"]["drift"]["horizontal_m_final"]
    assert stats["n"] == 4 and np.isclose(stats["mean"], np.mean(finals), rtol=1e-12)
    assert np.isclose(stats["std"], np.std(finals, ddof=1), rtol=1e-9)
    assert [s["per_run"][str(r.run)]["drift"]["horizontal_m_final"] for r in plan.runs] == finals
    assert fs.cat_file(f"{root}/summary.png")[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads(fs.cat_file(f"{root}/summary.json"))["summarized"] == 4


def test_killed_batch_resumes_without_redoing_finished_runs(tmp_path, make_mission):
    study = _study(tmp_path, make_mission, runs=20, rate="20 Hz", name="long")
    out = tmp_path / "runs"
    # the whole batch (client and its workers: threads of one process) is SIGKILLed right
    # after its 6th run came back: a kill at a known point, whatever the machine's speed
    script = tmp_path / "kill.py"
    script.write_text(
        "import os, signal, sys\n"
        "from uuvgen.batch.planner import load_study, make_plan\n"
        "from uuvgen.batch.runner import run_batch\n"
        "study, text = load_study(sys.argv[1])\n"
        "seen = []\n"
        "def kill(rec, c):\n"
        "    seen.append(rec)\n"
        "    if len(seen) == 6:\n"
        "        os.kill(os.getpid(), signal.SIGKILL)\n"
        "run_batch(make_plan(study, sys.argv[1], text), sys.argv[2], workers=2, processes=False,\n"
        "          on_result=kill)\n")
    proc = subprocess.run([sys.executable, script, study, out], capture_output=True, text=True)
    assert proc.returncode == -signal.SIGKILL, proc.stderr
    m = _manifest(out)  # whole, as left by the kill
    finished = [r for r in m["runs"] if r["status"] == "done"]
    assert 1 <= len(finished) <= 6
    before = {r["file"]: (out / r["file"]).stat() for r in finished}
    r = uuvgen("batch", study, "-o", out, "--resume", "--threads", "--workers", "2", "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["resumed"] == len(finished) and result["done"] == 20
    m = _check_complete(out, _plan(study))
    for name, st in before.items():  # not redone: the very same files
        now = (out / name).stat()
        assert (now.st_ino, now.st_mtime_ns) == (st.st_ino, st.st_mtime_ns), name
    assert {x["file"]: x["sha256"] for x in finished}.items() <= \
        {x["file"]: x["sha256"] for x in m["runs"]}.items()
    # without --resume an existing batch is refused
    r = uuvgen("batch", study, "-o", out, "--threads")
    assert r.returncode == 2 and "--resume/--force" in r.stderr


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("case", ["distribution", "key", "scheduler"])
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, make_mission, case):
    study = _study(tmp_path, make_mission, runs=3)
    extra: list[str] = []
    if case == "distribution":
        study = _study(tmp_path, make_mission, vary={"imu.gyro.arw": {"dist": "gaussian",
                                                                      "std": "1 deg/sqrt(h)"}})
        expect = "vary.imu.gyro.arw.dist: Input should be 'constant'"
    elif case == "key":
        study = _study(tmp_path, make_mission, vary={"imu.gyro.noise": {"dist": "normal",
                                                                        "std": "1 deg/sqrt(h)"}})
        expect = "vary: imu.gyro.noise: no such key"
    else:
        extra = ["--scheduler", f"tcp://127.0.0.1:{_free_port()}"]
        expect = "--scheduler: tcp://127.0.0.1:"
    t0 = time.monotonic()
    r = uuvgen("batch", study, "-o", tmp_path / "out", *extra)
    assert time.monotonic() - t0 < 10
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("uuvgen: error: ") and expect in lines[0], lines
    assert not (tmp_path / "out").exists() and r.stdout == ""


def test_mission_shorthand_and_cli_summary(tmp_path, make_mission):
    mission = make_mission(SEGMENTS[:1], rate="5 Hz", imu=IMU, seed=2, name="m")
    out = tmp_path / "runs"
    r = uuvgen("batch", mission, "--runs", 3, "-o", out, "--threads", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["done"] == 3 and _manifest(out)["base_seed"] == 2
    r = uuvgen("batch", "--summary", out, "--workers", "1", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["summarized"] == 3 and (out / "summary.png").is_file()
    assert s["missions"]["0"]["metrics"]["drift"]["horizontal_m_max"]["n"] == 3
    r = uuvgen("batch", mission, "-o", tmp_path / "x")
    assert r.returncode == 2 and "give --runs N" in r.stderr


def _fail_run_2(traj, run):
    from uuvgen.errors import ConfigError

    if run.index == 2:
        raise ConfigError("run 2: the drawn values cannot be computed")
    return traj


def test_a_failed_run_is_recorded_and_the_others_finish(tmp_path, make_mission, monkeypatch):
    import uuvgen.batch.runner as runner

    plan = _plan(_study(tmp_path, make_mission, runs=5))
    monkeypatch.setattr(runner, "RUN_STEPS", [_fail_run_2])
    res = run_batch(plan, tmp_path / "out", workers=2, processes=False)
    assert (res["done"], res["failed"], res["pending"]) == (4, 1, 0)
    assert res["first_failure"] == {"run": 2, "file": plan.runs[2].name, "exit_code": 2,
                                    "error": "run 2: the drawn values cannot be computed"}
    m = _manifest(tmp_path / "out")
    assert [r["status"] for r in m["runs"]] == ["done", "done", "failed", "done", "done"]
    assert not (tmp_path / "out" / plan.runs[2].name).exists()
    # resume redoes only the failed run
    monkeypatch.setattr(runner, "RUN_STEPS", [])
    again = run_batch(plan, tmp_path / "out", resume=True, workers=1, processes=False)
    assert again["resumed"] == 4 and again["done"] == 5


def test_fsspec_local_filesystem_output(tmp_path, make_mission):
    """An fsspec URL on fsspec's own local filesystem (``local://``: the upload-and-move path
    an object store takes, against a real filesystem, not a mock): every run whole under its
    name, no temporary left, checksums those of the files on disk."""
    plan = _plan(_study(tmp_path, make_mission, runs=3))
    out = tmp_path / "remote" / "runs"
    out.parent.mkdir()
    url = f"local://{out}"
    from uuvgen.batch.store import Store

    assert Store(url).local is None            # through fsspec, not the local publisher
    res = run_batch(plan, url, workers=1, processes=False)
    assert res["done"] == 3 and res["output"] == url
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([MANIFEST, *plan.run_names()])      # no .part left behind
    m = json.loads((out / MANIFEST).read_text())
    for r, rec in zip(plan.runs, m["runs"], strict=True):
        assert hashlib.sha256((out / r.name).read_bytes()).hexdigest() == rec["sha256"]
    again = run_batch(plan, url, resume=True, workers=1, processes=False)
    assert again["resumed"] == 3
