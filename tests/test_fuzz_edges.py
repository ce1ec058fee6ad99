"""The reliability review's classes of failure (reviews/reliability-2026-12.md) as regression
tests: every case runs ``uuvgen.cli.app:main`` in a forked child (tests/helpers/fuzz/harness.py)
and must end as the README promises: exit 0 with a readable, finite artefact, or a documented
exit code with one line on stderr; never a traceback, a hang, a file left behind, or a change
to an existing file.

The classes: full disk, concurrent writers, ``--force`` onto special files, signals, deep
YAML, quantity bombs, values out of range, absurd values, unbounded reads, HDF5 inputs that
are not validated, a standalone ``click``, and logs that import but break later stages.
"""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import DATA, MISSIONS, ROOT
from helpers.fuzz import harness as h
from helpers.fuzz import mutate as m

GEN = ["generate", "mission.yaml", "-o", "out.h5", "-q"]


def _setup(d: Path, assets, names=("mission.yaml", "vehicle.yaml", "imu.yaml")) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    for n in names:
        shutil.copy2(assets.root / n, d / n)
    return d


def _write(d: Path, which: str, doc) -> None:
    (d / m.FILES[which]).write_text(m.dump(doc))


def _run(d: Path, argv, outputs=("out.h5",), **kw) -> h.Verdict:
    case = h.Case("edge", "edge", " ".join(map(str, argv)), [str(a) for a in argv],
                  outputs=list(outputs), **kw)
    return h.execute(case, d)


def _explain(v: h.Verdict) -> str:
    return f"{v.line()}\n--- stderr (tail) ---\n{v.outcome.stderr[-3000:]}"


def assert_sound(v: h.Verdict) -> None:
    """No failure of any gated class (and valid --json)."""
    bad = [f for f in v.failures if f in (*h.ACCEPTANCE, "bad_json")]
    assert not bad, _explain(v)


def assert_refused(v: h.Verdict, codes=frozenset({2}), mention: str | None = None) -> None:
    """A clean refusal: a documented failure code, one 'uuvgen: error:' line, nothing left."""
    assert_sound(v)
    assert v.outcome.rc in codes, _explain(v)
    lines = v.outcome.err_lines
    assert len(lines) == 1 and lines[0].startswith("uuvgen: error: "), _explain(v)
    assert len(lines[0]) <= h.MAX_LINE, _explain(v)
    if mention:
        assert mention in lines[0], _explain(v)


def _needs_data():
    if not (DATA / "remus100_trialG_1hz.csv").is_file():
        pytest.skip(f"the shared trial logs are not present ({DATA}; set UUVGEN_DATA)")


# --------------------------------------------------------------------------- deep YAML


@pytest.mark.parametrize("which,style,depth", [
    ("mission", "flow", 500), ("mission", "block", 1000), ("vehicle", "flow", 5000),
    ("imu", "block", 3000), ("vehicle", "value", 600), ("mission", "value", 1500),
])
def test_deep_yaml_is_one_line_exit_2(tmp_path, fuzz_assets, which, style, depth):
    d = _setup(tmp_path, fuzz_assets)
    base = m.dump(m.BASES[which])
    if style == "flow":
        text = base + "extra: " + "[" * depth + "]" * depth + "\n"
    elif style == "block":
        text = base + "deep:\n" + "".join(" " * (i + 1) + f"k{i}:\n" for i in range(depth)) \
            + " " * (depth + 1) + "v: 1\n"
    else:
        doc = m.copy.deepcopy(m.BASES[which])
        first = next(k for k in doc if k not in ("schema_version", "name"))
        doc[first] = f"@@NEST{depth}@@"
        text = m.dump(doc)
    (d / m.FILES[which]).write_text(text)
    assert_refused(_run(d, GEN, timeout=20), mention=m.FILES[which])


@pytest.mark.parametrize("which", ["mission", "vehicle"])
@pytest.mark.parametrize("tagged", ["!!float 5 m", "!!int x", "!!timestamp 2001-13-45", "!!binary ???",
                                    "!!bool maybe", "!!python/name:os.system", "!!set [1]"])
def test_explicit_yaml_tags_with_bad_values_are_one_line(tmp_path, fuzz_assets, which, tagged):
    """Found by the campaign (seed 0, cases 380, 1029, 1841): PyYAML raises a plain
    ValueError while constructing ``!!float 5 m``."""
    d = _setup(tmp_path, fuzz_assets)
    (d / m.FILES[which]).write_text(m.dump(m.BASES[which]) + f"extra: {tagged}\n")
    assert_refused(_run(d, GEN), mention=m.FILES[which])


# --------------------------------------------------------------------------- quantity bombs


@pytest.mark.parametrize("which,path,value", [
    ("mission", ("start", "heading"), "9**9**9 deg"),
    ("mission", ("segments", 0, "duration"), "10**10**10 s"),
    ("vehicle", ("pitch", "omega_n"), "2**2**2**2**2**2 rad/s"),
    ("imu", ("gyro", "bias"), "9**9**9 deg/h"),
    ("mission", ("start", "heading"), "x" * 30_000),
    ("mission", ("rate",), "(" * 30_000),
    ("vehicle", ("yaw", "gain"), "1" * 100_000 + " deg/s/rad"),
])
def test_quantity_bombs_end_quickly_with_one_short_line(tmp_path, fuzz_assets, which, path, value):
    d = _setup(tmp_path, fuzz_assets)
    doc = m.copy.deepcopy(m.BASES[which])
    m._set(doc, path, value)
    _write(d, which, doc)
    v = _run(d, GEN, timeout=10)
    assert_refused(v, mention=m.FILES[which])
    assert v.outcome.elapsed < 10


# --------------------------------------------------------------------------- values out of range


def _with(which, path, value):
    def edit(d):
        doc = m.copy.deepcopy(m.BASES[which])
        m._set(doc, path, value)
        _write(d, which, doc)
    return edit


OUT_OF_RANGE = {
    "cli seed -1": ([], ["--seed", "-1"]),
    "cli seed 2**64": ([], ["--seed", str(2**64)]),
    "yaml seed -1": ([_with("mission", ("seed",), -1)], []),
    "yaml seed 2**64": ([_with("mission", ("seed",), 2**64)], []),
    "name with NUL": ([_with("mission", ("name",), "a\0b")], []),
    "note with NUL": ([_with("mission", ("segments", 3, "note"), "a\0b")], []),
    "imu name with NUL": ([_with("imu", ("name",), "a\0b")], []),
    "imu source with NUL": ([_with("imu", ("source",), "a\0b")], []),
    "vehicle name with NUL": ([_with("vehicle", ("name",), "a\0b")], []),
    "vehicle description with NUL": ([_with("vehicle", ("description",), "a\0b")], []),
    "duration 5e300 s": ([_with("mission", ("segments", 0, "duration"), "5e300 s")], []),
    "rate 1e31 Hz": ([], ["--rate", "1e31 Hz"]),
    "rate 1e301 Hz in yaml": ([_with("mission", ("rate",), "1e301 Hz")], []),
    "rate 1e-4 Hz": ([], ["--rate", "1e-4 Hz"]),
    "rate 1e-299 Hz": ([_with("mission", ("rate",), "1e-299 Hz")], []),
    "gain_reference_speed 1e-300": ([_with("vehicle", ("yaw", "gain_reference_speed"), "1e-300 m/s")], []),
    "gain_speed_exponent 1.5e6": ([_with("vehicle", ("yaw", "gain_speed_exponent"), 1.5e6)], []),
    "gain_speed_exponent 1.5e300": ([_with("vehicle", ("yaw", "gain_speed_exponent"), 1.5e300)], []),
    "segment speed 1e300": ([_with("mission", ("segments", 0, "speed"), "1e300 m/s")], []),
    "segment speed 2.5e300 psins": ([_with("mission", ("segments", 0, "speed"), "2.5e300 m/s")],
                                    ["--model", "psins"]),
    "omega_n 1e300": ([_with("vehicle", ("pitch", "omega_n"), "1e300 rad/s")], []),
    "roll omega_n 3e298": ([_with("vehicle", ("roll", "omega_n"), "2.99e298 rad/s")], []),
    "name 5000 chars vehicle path": ([_with("mission", ("vehicle",), "n" * 5000)], []),
}


# Values whose only promise is "no overflow escapes": refused, or (should the model cope
# with them) a finite artefact. The other values must be refused.
OVERFLOWS = {"gain_reference_speed 1e-300", "gain_speed_exponent 1.5e6", "gain_speed_exponent 1.5e300",
             "segment speed 1e300", "segment speed 2.5e300 psins", "omega_n 1e300", "roll omega_n 3e298"}


@pytest.mark.parametrize("label", list(OUT_OF_RANGE))
def test_values_out_of_range_are_refused(tmp_path, fuzz_assets, label):
    d = _setup(tmp_path, fuzz_assets)
    edits, extra = OUT_OF_RANGE[label]
    for e in edits:
        e(d)
    v = _run(d, [*GEN, *extra, "--json"])
    if label in OVERFLOWS and v.outcome.rc == 0:
        assert_sound(v)
    else:
        assert_refused(v)


def test_slow_rate_on_a_short_repository_mission_is_refused(tmp_path):
    v = _run(tmp_path, ["generate", MISSIONS / "table3.yaml", "--rate", "1e-4 Hz", "-o", "out.h5"])
    assert_refused(v)


# --------------------------------------------------------------------------- absurd values


@pytest.mark.parametrize("which,path,value,extra", [
    ("vehicle", ("pitch", "zeta"), 6.926e299, []),
    ("vehicle", ("roll", "zeta"), 6.183e299, []),
    ("vehicle", ("surge", "zeta"), 1.1098e300, []),
    ("vehicle", ("yaw", "zeta"), 4.231e299, []),
    ("vehicle", ("roll", "omega_n"), "2.99e-302 rad/s", []),
    ("vehicle", ("pitch", "omega_n"), "6.56e-302 rad/s", []),
    ("mission", ("start", "speed"), "1e300 m/s", ["--model", "psins"]),
    ("mission", ("start", "speed"), "1e300 m/s", []),
])
def test_absurd_values_never_publish_nan(tmp_path, fuzz_assets, which, path, value, extra):
    """Refused (exit 2), or a finite artefact: never NaN with exit 0."""
    d = _setup(tmp_path, fuzz_assets)
    doc = m.copy.deepcopy(m.BASES[which])
    m._set(doc, path, value)
    _write(d, which, doc)
    v = _run(d, [*GEN, *extra, "--json"], timeout=30)
    assert_sound(v)
    if v.outcome.rc != 0:
        assert_refused(v)


def test_table2_with_absurd_pitch_zeta_on_table3(tmp_path):
    """The review's Y10: exit 0 with 2 101 NaN latitudes. Refused or finite."""
    doc = (ROOT / "vehicles" / "table2.yaml").read_text().replace("zeta: 0.6926", "zeta: 6.9e299")
    (tmp_path / "zeta.yaml").write_text(doc)
    v = _run(tmp_path, ["generate", MISSIONS / "table3.yaml", "--vehicle", "zeta.yaml", "--rate", "1Hz",
                        "-o", "out.h5"], timeout=30)
    assert_sound(v)
    if v.outcome.rc != 0:
        assert_refused(v)


# --------------------------------------------------------------------------- unbounded reads


def _fifo(d: Path, name: str) -> str:
    os.mkfifo(d / name)
    return name


UNBOUNDED = {
    "--vehicle /dev/zero": (lambda d: GEN + ["--vehicle", "/dev/zero"], {2}),
    "--imu /dev/zero": (lambda d: GEN + ["--imu", "/dev/zero"], {2}),
    "mission /dev/zero": (lambda d: ["generate", "/dev/zero", "-o", "out.h5"], {2}),
    "mission key vehicle: /dev/zero": (lambda d: (_with("mission", ("vehicle",), "/dev/zero")(d), GEN)[1], {2}),
    "--vehicle fifo": (lambda d: GEN + ["--vehicle", _fifo(d, "v.fifo")], {2}),
    "mission fifo": (lambda d: ["generate", _fifo(d, "m.yaml"), "-o", "out.h5"], {2}),
    "evaluate --thresholds /dev/zero": (
        lambda d: ["evaluate", "run.h5", "--reference", "run.h5", "--thresholds", "/dev/zero"], {2}),
    "evaluate --thresholds fifo": (
        lambda d: ["evaluate", "run.h5", "--reference", "run.h5", "--thresholds", _fifo(d, "t.yaml")], {2}),
    "identify --prior /dev/zero": (
        lambda d: ["identify", "run.h5", "--prior", "/dev/zero", "-o", "out.yaml", "-q"], {2}),
    "import /dev/zero": (lambda d: ["import", "/dev/zero", "-o", "out.h5"], {2}),
    "import fifo": (lambda d: ["import", _fifo(d, "trial.csv"), "-o", "out.h5"], {2}),
    "info fifo.h5": (lambda d: ["info", _fifo(d, "x.h5")], {2, 3}),
    "check fifo.h5": (lambda d: ["check", _fifo(d, "x.h5")], {2, 3}),
    "info /dev/zero": (lambda d: ["info", "/dev/zero"], {2, 3}),
}


@pytest.mark.parametrize("label", list(UNBOUNDED))
def test_unbounded_inputs_are_refused_without_hanging(tmp_path, fuzz_assets, label):
    d = _setup(tmp_path, fuzz_assets, ("mission.yaml", "vehicle.yaml", "imu.yaml", "run.h5"))
    make_argv, codes = UNBOUNDED[label]
    argv = make_argv(d)
    v = _run(d, argv, outputs=("out.h5", "out.yaml"), timeout=10, mem_bytes=2 << 30)
    assert_refused(v, codes=frozenset(codes))


# --------------------------------------------------------------------------- HDF5 not validated


def _h5_variant(name: str, assets, dst: Path) -> None:
    import h5py
    import numpy as np

    src, how = H5_VARIANTS[name]
    shutil.copy2(assets.root / src, dst)
    with h5py.File(dst, "r+") as f:
        def replace(key, value):
            del f[key]
            f[key] = value

        if how == "version_text":
            f.attrs["format_version"] = "abc"
        elif how == "version_array":
            f.attrs["format_version"] = np.array([1, 1])
        elif how == "version_float":
            f.attrs["format_version"] = 1.5
        elif how == "att_short":
            replace("nav/att", f["nav/att"][:50])
        elif how == "att_1d":
            replace("nav/att", f["nav/att"][:, 0])
        elif how == "att_2col":
            replace("nav/att", f["nav/att"][:, :2])
        elif how == "att_4col":
            replace("nav/att", np.c_[f["nav/att"][()], np.zeros(len(f["nav/att"]))])
        elif how == "t_2d":
            replace("nav/t", f["nav/t"][()].reshape(-1, 1))
        elif how == "t_scalar":
            replace("nav/t", np.float64(0.0))
        elif how == "t_strings":
            replace("nav/t", np.array([b"x"] * len(f["nav/t"])))
        elif how == "t_compound":
            replace("nav/t", np.zeros(len(f["nav/t"]), dtype=[("a", "f8"), ("b", "i4")]))
        elif how == "t_complex":
            replace("nav/t", f["nav/t"][()].astype(complex))
        elif how == "t_group":
            del f["nav/t"]
            f.create_group("nav/t")
        elif how == "t_empty":
            replace("nav/t", np.zeros(0))
        elif how == "t_inf":
            t = f["nav/t"][()]
            t[len(t) // 2] = np.inf
            replace("nav/t", t)
        elif how == "imu_dataset":
            del f["imu"]
            f["imu"] = np.zeros(3)
        elif how == "imu_no_dtheta_true":
            del f["imu/dtheta_true"]
        elif how == "rate_garbage":
            f.attrs["rate_hz"] = "garbage"
            f.attrs["dt"] = "garbage"
        elif how == "vel_b_1col":
            replace("nav/vel_b", f["nav/vel_b"][:, 0])
        elif how == "rate_b_short":
            replace("nav/rate_b", f["nav/rate_b"][:10])
        elif how == "att_nan_half":
            a = f["nav/att"][()]
            a[: len(a) // 2] = np.nan
            replace("nav/att", a)
        elif how == "summary_bad":
            f.attrs["summary"] = "not json {"
        elif how == "thresholds_bad":
            f.attrs["thresholds"] = "[]"
        elif how == "errors_shape":
            key = next(f"errors/{k}" for k in f["errors"])
            replace(key, f[key][()].reshape(-1))
        else:  # pragma: no cover
            raise AssertionError(how)


H5_VARIANTS = {
    "run: format_version 'abc'": ("run.h5", "version_text"),
    "run: format_version [1, 1]": ("run.h5", "version_array"),
    "trial: format_version 'abc'": ("trial.h5", "version_text"),
    "run: nav/att 50 rows": ("run.h5", "att_short"),
    "run: nav/att 1-D": ("run.h5", "att_1d"),
    "run: nav/att 2 columns": ("run.h5", "att_2col"),
    "run: nav/att 4 columns": ("run.h5", "att_4col"),
    "run: nav/t 2-D": ("run.h5", "t_2d"),
    "run: nav/t scalar": ("run.h5", "t_scalar"),
    "run: nav/t strings": ("run.h5", "t_strings"),
    "run: nav/t compound": ("run.h5", "t_compound"),
    "run: nav/t complex": ("run.h5", "t_complex"),
    "run: nav/t a group": ("run.h5", "t_group"),
    "run: nav/t empty": ("run.h5", "t_empty"),
    "run: nav/t inf": ("run.h5", "t_inf"),
    "run: /imu a dataset": ("run.h5", "imu_dataset"),
    "run: no imu/dtheta_true": ("run.h5", "imu_no_dtheta_true"),
    "run: rate_hz, dt 'garbage'": ("run.h5", "rate_garbage"),
    "trial: vel_b 1 column": ("trial.h5", "vel_b_1col"),
    "trial: rate_b 10 rows": ("trial.h5", "rate_b_short"),
    "trial: NaN attitude first half": ("trial.h5", "att_nan_half"),
    "eval: summary not JSON": ("eval.h5", "summary_bad"),
    "eval: thresholds '[]'": ("eval.h5", "thresholds_bad"),
    "eval: errors 1-D": ("eval.h5", "errors_shape"),
}
VERSION_BROKEN = {"version_text", "version_array"}


@pytest.mark.parametrize("variant", list(H5_VARIANTS))
def test_malformed_artefacts_are_refused_by_every_reader(tmp_path, fuzz_assets, variant):
    """check, info, evaluate (either side), segment, identify (either input), export (tum, csv,
    psins) and plot: a bad artefact is refused with one line (exit 2 or 3; 3 when its
    format_version cannot be read) or, where the command does not need the bad part, read."""
    from helpers.fuzz.campaign import _forms

    _needs_data()
    d = _setup(tmp_path, fuzz_assets, ("trial.h5",))
    _h5_variant(variant, fuzz_assets, d / "bad.h5")
    problems = []
    for form, argv, outs in _forms("bad.h5"):
        v = _run(d, argv, outputs=outs, timeout=30)
        bad = [f for f in v.failures if f in (*h.ACCEPTANCE, "bad_json")]
        if H5_VARIANTS[variant][1] in VERSION_BROKEN and v.outcome.rc != 3:
            bad.append("not refused with exit 3")
        if v.outcome.rc not in (0, None) and len(v.outcome.err_lines) != 1:
            bad.append("not one stderr line")
        if bad:
            problems.append(f"{form}: {','.join(bad)}: {v.line()}")
        for o in outs:  # outputs of one form must not feed the next
            p = d / o
            if p.is_dir():
                shutil.rmtree(p)
            elif p.exists():
                p.unlink()
    assert not problems, "\n".join(problems)


# --------------------------------------------------------------------------- signals


def _long_generate(d: Path, extra=()) -> list[str]:
    """A generate that runs for a few seconds: table3's 2 100 s at 200 Hz (420 k samples)."""
    return ["generate", str(MISSIONS / "table3.yaml"), "--rate", "200 Hz", "-o", "out.h5", "-q", *extra]


def _wait_for_part(d: Path, child: h.Child, limit: float = 30.0) -> bool:
    """Wait until the run has a new file in ``d`` (its temporary output, whatever its name)."""
    t0 = time.monotonic()
    known = set(os.listdir(d))
    while time.monotonic() - t0 < limit:
        if set(os.listdir(d)) - known:
            return True
        if child.poll():
            return False
        time.sleep(0.005)
    return False


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
@pytest.mark.parametrize("existing", [False, True])
def test_signal_during_generate_leaves_no_part(tmp_path, fuzz_assets, signum, existing):
    d = tmp_path
    extra = []
    if existing:
        shutil.copy2(fuzz_assets.root / "run.h5", d / "out.h5")
        extra = ["--force"]
    before = h.snapshot(d)
    child = h.Child(_long_generate(d, extra), d, timeout=60)
    assert _wait_for_part(d, child), "generate finished before its temporary file was seen"
    time.sleep(0.1)
    child.signal(signum)
    out = child.wait()
    case = h.Case("sig", "signal", signal.Signals(signum).name, child.argv, outputs=[])
    v = h.judge(case, out, d, before)
    assert not out.hung, _explain(v)
    ok_codes = {128 + signum}
    assert out.rc in ok_codes or out.signal == signum, _explain(v)
    assert h.TRACEBACK not in out.stderr, _explain(v)
    assert len(out.err_lines) <= 1, _explain(v)
    assert "leftover" not in v.failures and "damaged" not in v.failures, _explain(v)  # no temp file


def test_sigkill_part_is_swept_or_ignored_by_the_next_run(tmp_path, fuzz_assets):
    d = tmp_path
    shutil.copy2(fuzz_assets.root / "run.h5", d / "out.h5")
    known = set(os.listdir(d))
    child = h.Child(_long_generate(d, ["--force"]), d, timeout=60)
    assert _wait_for_part(d, child)
    time.sleep(0.1)
    child.signal(signal.SIGKILL)
    out = child.wait()
    assert out.signal == signal.SIGKILL
    stale = set(os.listdir(d)) - known
    assert stale, "a SIGKILL mid-write leaves its temporary file (nothing can remove it then)"
    assert h.sha256(d / "out.h5") == h.sha256(fuzz_assets.root / "run.h5")  # the old output is intact
    # The next run to the same output succeeds; the stale file is removed or left alone,
    # and the run leaves no temporary file of its own.
    v = _run(d, ["generate", str(MISSIONS / "table3.yaml"), "--rate", "1 Hz", "-o", "out.h5", "--force", "-q"],
             outputs=["out.h5", *stale])
    assert_sound(v)
    assert v.outcome.rc == 0, _explain(v)
    parts = set(os.listdir(d)) - known
    assert parts <= stale, f"new temporary files: {parts - stale}"


# --------------------------------------------------------------------------- concurrent writers


@pytest.mark.parametrize("rate", ["20 Hz", "50 Hz"])
def test_concurrent_writers_without_force_one_wins(tmp_path, rate):
    """Two generates to the same new -o, started together: one exits 0, the other 2 (output
    exists); the file is the winner's, complete."""
    import h5py

    d = tmp_path
    before = h.snapshot(d)
    argv = ["generate", str(MISSIONS / "table3.yaml"), "--rate", rate, "-o", "same.h5", "-q"]
    a = h.Child([*argv, "--seed", "1"], d, timeout=60)
    b = h.Child([*argv, "--seed", "2"], d, timeout=60)
    oa, ob = a.wait(), b.wait()
    rcs = sorted([oa.rc, ob.rc], key=lambda x: -1 if x is None else x)
    assert rcs == [0, 2], f"{oa.status}: {oa.stderr[-500:]}\n{ob.status}: {ob.stderr[-500:]}"
    win, lose = (oa, ob) if oa.rc == 0 else (ob, oa)
    assert len(lose.err_lines) == 1 and "exists" in lose.err_lines[0], lose.stderr
    with h5py.File(d / "same.h5", "r") as f:
        assert int(f.attrs["seed"]) == (1 if win is oa else 2)
    after = h.snapshot(d)
    assert set(after) - set(before) == {"same.h5"}, set(after) - set(before)


# --------------------------------------------------------------------------- --force on special files


def _mknod(d: Path) -> str:
    try:
        os.mknod(d / "nulldev", 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except PermissionError:
        pytest.skip("creating a device node needs root (CAP_MKNOD)")
    return "nulldev"


SPECIAL = {
    "device": _mknod,
    "fifo": lambda d: _fifo(d, "pipe.h5"),
    "symlink to a file": lambda d: (d.joinpath("target.txt").write_text("keep\n"),
                                    os.symlink("target.txt", d / "link.h5"), "link.h5")[2],
    "dangling symlink": lambda d: (os.symlink("nowhere.h5", d / "dangle.h5"), "dangle.h5")[1],
    "symlink to a device": lambda d: (os.symlink("/dev/null", d / "devlink.h5"), "devlink.h5")[1],
}


@pytest.mark.parametrize("command", ["generate", "export"])
@pytest.mark.parametrize("kind", list(SPECIAL))
def test_force_onto_special_files_never_replaces_them(tmp_path, fuzz_assets, kind, command):
    """--force replaces regular files only: a device node, FIFO or symlink is refused (exit 2,
    one line) or written through, and stays what it was."""
    d = _setup(tmp_path, fuzz_assets, ("mission.yaml", "vehicle.yaml", "imu.yaml", "run.h5"))
    target = SPECIAL[kind](d)
    before = h.snapshot(d)
    if command == "generate":
        argv = ["generate", "mission.yaml", "-o", target, "--force", "-q"]
    else:
        argv = ["export", "run.h5", "-f", "tum", "-o", target, "--force", "-q"]
    out = h.run(argv, d, timeout=15)
    after = h.snapshot(d)
    case = h.Case("force", "force", kind, argv, outputs=[])
    v = h.judge(case, out, d, before)
    assert not out.hung and h.TRACEBACK not in out.stderr, _explain(v)
    assert after.get(target, "").split(":")[0] == before[target].split(":")[0], \
        f"{target} was {before[target]}, now {after.get(target)}: {_explain(v)}"
    if out.rc == 0:  # written through: the only change is the link's target
        assert after[target] == before[target]
    else:
        assert_refused(v)
    if kind == "symlink to a file" and out.rc != 0:
        assert (d / "target.txt").read_text() == "keep\n"


# --------------------------------------------------------------------------- full disk


@pytest.fixture(scope="module")
def small_disk(tmp_path_factory):
    """A 20 MB tmpfs mounted at <tmp>/small (unmounted afterwards)."""
    base = tmp_path_factory.mktemp("fulldisk")
    mnt = base / "small"
    mnt.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=20m", "tmpfs", str(mnt)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill (needs root / CAP_SYS_ADMIN): {r.stderr.strip()}")
    try:
        yield base
    finally:
        subprocess.run(["umount", str(mnt)], capture_output=True)
        if os.path.ismount(mnt):
            subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def _free(needs) -> int:
    return (1 << 20) if "1MB" in needs else (40 << 10) if "40kB" in needs else 0


def _fill(mnt: Path, leave: int) -> None:
    """Fill the tmpfs until ``leave`` bytes are free."""
    for p in mnt.iterdir():
        if p.name == "filler":
            p.unlink()
    st = os.statvfs(mnt)
    free = st.f_bavail * st.f_frsize
    n = max(0, free - leave)
    chunk = b"\0" * (1 << 20)
    try:
        with open(mnt / "filler", "wb") as fh:
            while n > 0:
                fh.write(chunk[: min(n, len(chunk))])
                n -= min(n, len(chunk))
    except OSError:  # full a little early: all the better
        pass


FULL_DISK = {
    "generate": (["generate", "mission.yaml", "-o", "small/run.h5", "--rate", "100 Hz"], []),
    "generate --force over an existing output": (
        ["generate", "mission.yaml", "-o", "small/existing.h5", "--force", "--rate", "100 Hz"], []),
    "generate, 1 MB free": (["generate", "mission.yaml", "-o", "small/run.h5", "--rate", "1 kHz"], ["1MB"]),
    "generate --force, 1 MB free": (
        ["generate", "mission.yaml", "-o", "small/existing.h5", "--force", "--rate", "1 kHz"], ["1MB"]),
    "import, 40 kB free": (["import", "trial.csv", "-o", "small/t.h5"], ["trial", "40kB"]),
    "import": (["import", "trial.csv", "-o", "small/t.h5"], ["trial"]),
    "evaluate -o": (["evaluate", "run.h5", "--reference", "trial.h5", "-o", "small/eval.h5"], ["trial"]),
    "identify --report": (["identify", "trial.h5", "-o", "v.yaml", "--report", "small/id.h5", "-q"], ["trial"]),
    "export psins": (["export", "run.h5", "-f", "psins", "-o", "small/run.mat", "-q"], []),
    "export csv": (["export", "run.h5", "-f", "csv", "-o", "small/csvdir", "-q"], []),
    "export tum": (["export", "run.h5", "-f", "tum", "-o", "small/run.tum", "-q"], []),
    "export rosbag": (["export", "run.h5", "-f", "rosbag", "-o", "small/bag", "-q"], ["rosbags"]),
    "plot": (["plot", "run.h5", "-o", "small/fig.png", "-q"], []),
    "segment --plot": (["segment", "trial.h5", "-o", "seg.h5", "--plan", "plan.yaml", "--plot", "small/seg.png",
                        "-q"], ["trial"]),
}


@pytest.mark.parametrize("label", list(FULL_DISK))
def test_full_disk_is_one_line_and_leaves_nothing(small_disk, fuzz_assets, label):
    argv, needs = FULL_DISK[label]
    if "trial" in needs:
        _needs_data()
    if "rosbags" in needs:
        pytest.importorskip("rosbags", reason="export rosbag needs the optional rosbags package")
    d = small_disk
    mnt = d / "small"
    for p in list(mnt.iterdir()):
        p.unlink() if p.is_file() else shutil.rmtree(p)
    for p in list(d.iterdir()):
        if p != mnt:
            p.unlink() if p.is_file() or p.is_symlink() else shutil.rmtree(p)
    names = ["mission.yaml", "vehicle.yaml", "imu.yaml", "run.h5"]
    if "trial" in needs:
        names += ["trial.csv", "trial.h5"]
    _setup(d, fuzz_assets, names)
    if "existing" in label:
        shutil.copy2(fuzz_assets.root / "run.h5", mnt / "existing.h5")
    _fill(mnt, _free(needs))
    v = _run(d, argv, outputs=[], timeout=60)
    assert_refused(v, codes=frozenset({5}))  # 5: the system refused or ran out


# --------------------------------------------------------------------------- a standalone click


@pytest.fixture(scope="module")
def click_path(tmp_path_factory):
    """``click`` installed on its own (``pip install --target``), put first on PYTHONPATH."""
    target = tmp_path_factory.mktemp("click")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target", str(target),
                        "click"], capture_output=True, text=True, timeout=300)
    if r.returncode != 0:
        pytest.skip(f"cannot install click with pip: {r.stderr.strip()[-300:]}")
    return target


@pytest.mark.parametrize("args", [
    ["generate", "--bogus"],
    ["bogus-command"],
    ["generate", "m.yaml", "--seed", "abc"],
    ["generate", "m.yaml", "--rate"],
    ["info", "a.h5", "b.h5"],
    ["evaluate", "a.h5"],
    ["export", "a.h5", "-f"],
    ["segment", "t.h5", "--confidence", "x"],
])
def test_usage_errors_stay_one_line_with_a_standalone_click(tmp_path, click_path, args):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(click_path), os.environ.get("PYTHONPATH")]))}
    env.pop("UUVGEN_DEBUG", None)
    probe = subprocess.run([sys.executable, "-c", "import click, sys; print(click.__file__)"], env=env,
                           capture_output=True, text=True)
    assert probe.stdout.startswith(str(click_path)), probe
    r = subprocess.run([sys.executable, "-m", "uuvgen", *args], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2, r.stderr[-2000:]
    assert h.TRACEBACK not in r.stderr and len(lines) == 1, r.stderr[-2000:]
    assert lines[0].startswith("uuvgen: error: ")


# --------------------------------------------------------------------------- logs that break later stages


def _trial_rows(assets) -> tuple[str, list[list[str]]]:
    lines = (assets.root / "trial.csv").read_text().splitlines()
    return lines[0], [ln.split(",") for ln in lines[1:]]


def _time_edit(how):
    def edit(rows, t):
        if how == "glitch_last":
            rows[-1][t] = "1700000000"
        elif how == "gap_1e6":
            for r in rows[150:]:
                r[t] = repr(float(r[t]) + 1e6)
        elif how == "gap_1e12":
            for r in rows[150:]:
                r[t] = repr(float(r[t]) + 1e12)
        elif how == "first_-1e308":
            rows[0][t] = "-1e308"
        elif how == "scaled_1e300":
            for r in rows:
                r[t] = repr(float(r[t]) * 1e300)
    return edit


def _column_edit(name, value):
    def edit(rows, t, header):
        i = header.index(name)
        for r in rows:
            r[i] = value
    return edit


@pytest.mark.parametrize("how", ["glitch_last", "gap_1e6", "gap_1e12", "first_-1e308", "scaled_1e300",
                                 "p_dps_1e308", "vd_mps_1e300"])
def test_logs_that_import_do_not_break_later_stages(tmp_path, fuzz_assets, how):
    """Import refuses the log (exit 2), or segment and identify on what it imported refuse
    cleanly or succeed: never a hang, a traceback or an allocation of GiBs (RLIMIT_AS 2 GiB)."""
    _needs_data()
    header, rows = _trial_rows(fuzz_assets)
    cols = header.split(",")
    t = cols.index("t_s")
    if how.startswith("p_dps") or how.startswith("vd_mps"):
        name, _, v = how.rpartition("_")
        _column_edit(name, v)(rows, t, cols)
    else:
        _time_edit(how)(rows, t)
    (tmp_path / "trial.csv").write_text("\n".join([header] + [",".join(r) for r in rows]) + "\n")
    v = _run(tmp_path, ["import", "trial.csv", "-o", "t.h5", "-q"], outputs=["t.h5"], mem_bytes=2 << 30)
    assert_sound(v)
    if v.outcome.rc != 0:
        assert_refused(v, mention="trial.csv")
        return
    for argv, outs in ((["segment", "t.h5", "--json"], []),
                       (["identify", "t.h5", "-o", "v.yaml", "-q"], ["v.yaml"]),
                       (["evaluate", "t.h5", "--reference", "t.h5", "--json"], [])):
        w = _run(tmp_path, argv, outputs=outs, timeout=30, mem_bytes=2 << 30)
        assert_sound(w)
        if w.outcome.rc != 0:
            assert_refused(w)


@pytest.mark.parametrize("label", ["generate", "generate, 1 MB free", "generate --force, 1 MB free",
                                   "import, 40 kB free"])
def test_full_disk_in_a_real_process(small_disk, fuzz_assets, label):
    """The same through ``python -m uuvgen``: the review's segfaults happened while the
    interpreter unwound and freed h5py objects, which a forked child that calls os._exit
    after main() would not reach."""
    argv, needs = FULL_DISK[label]
    if "trial" in needs:
        _needs_data()
    d = small_disk
    mnt = d / "small"
    for p in list(mnt.iterdir()):
        p.unlink() if p.is_file() else shutil.rmtree(p)
    names = ["mission.yaml", "vehicle.yaml", "imu.yaml", "trial.csv"] if "trial" in needs else \
        ["mission.yaml", "vehicle.yaml", "imu.yaml"]
    _setup(d, fuzz_assets, names)
    if "existing" in argv[3]:
        shutil.copy2(fuzz_assets.root / "run.h5", mnt / "existing.h5")
    _fill(mnt, _free(needs))
    before = h.snapshot(d)
    env = {k: v for k, v in os.environ.items() if k != "UUVGEN_DEBUG"}
    r = subprocess.run([sys.executable, "-m", "uuvgen", *argv], cwd=d, env=env, capture_output=True, text=True,
                       timeout=120, stdin=subprocess.DEVNULL)
    out = h.Outcome(argv, r.returncode if r.returncode >= 0 else None, -r.returncode if r.returncode < 0 else None,
                    False, 0.0, r.stdout, r.stderr)
    v = h.judge(h.Case("disk", "disk", label, argv, outputs=[]), out, d, before)
    assert_refused(v, codes=frozenset({5}))  # 5: the system refused or ran out
