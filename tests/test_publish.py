"""Safe publishing (uuvgen.io.publish): no clobbering without --force, --force replaces only
regular files, all-or-none transactions, stale temporaries swept, signals clean up."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from uuvgen.errors import ResourceError, UsageError
from uuvgen.io import publish
from uuvgen.io.artefact import atomic_path, check_output_path
from uuvgen.io.publish import publishing, sweep

ROOT = Path(__file__).resolve().parents[1]


def _parts(d: Path) -> list[str]:
    return sorted(p.name for p in d.iterdir() if p.name.endswith(".part"))


def test_publish_new_file_with_normal_permissions(tmp_path):
    out = tmp_path / "a.txt"
    with atomic_path(out, force=False) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".a.txt.") and \
            tmp.name.endswith(".part")
        tmp.write_text("new")
    assert out.read_text() == "new" and _parts(tmp_path) == []
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask


def test_no_clobber_loses_cleanly_to_a_concurrent_writer(tmp_path):
    out = tmp_path / "same.h5"
    with pytest.raises(UsageError, match="another process wrote it first"):
        with atomic_path(out, force=False) as tmp:
            tmp.write_text("mine")
            out.write_text("theirs")  # the other run published first
    assert out.read_text() == "theirs" and _parts(tmp_path) == []


def test_force_replaces_a_regular_file(tmp_path):
    out = tmp_path / "a.txt"
    out.write_text("old")
    with pytest.raises(UsageError, match="output exists"):
        check_output_path(out, force=False)
    with atomic_path(check_output_path(out, force=True)) as tmp:  # force as checked
        tmp.write_text("new")
    assert out.read_text() == "new" and _parts(tmp_path) == []


@pytest.mark.parametrize("kind", ["symlink", "dangling symlink", "directory", "fifo",
                                  "device"])
def test_force_refuses_what_is_not_a_regular_file(tmp_path, kind):
    target = tmp_path / "target.txt"
    target.write_text("keep")
    out = tmp_path / "out"
    if kind == "symlink":
        out.symlink_to(target)
    elif kind == "dangling symlink":
        out.symlink_to(tmp_path / "nowhere")
    elif kind == "directory":
        out.mkdir()
    elif kind == "fifo":
        os.mkfifo(out)
    else:
        out = Path("/dev/null")  # a character device every system has
    with pytest.raises(UsageError, match="replaces only regular files"):
        check_output_path(out, force=True)
    with pytest.raises(UsageError):
        with atomic_path(out, force=True) as tmp:
            tmp.write_text("x")
    assert target.read_text() == "keep" and _parts(tmp_path) == []
    if kind == "device":
        assert Path("/dev/null").is_char_device()
    else:
        assert out.is_symlink() or out.is_dir() or out.is_fifo()


def test_transaction_publishes_all_or_none_on_failure(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.yaml"
    with pytest.raises(RuntimeError, match="plot failed"):
        with publishing(force=False):
            with atomic_path(a) as tmp:
                tmp.write_text("a")
            with atomic_path(b) as tmp:
                raise RuntimeError("plot failed")
    assert not a.exists() and not b.exists() and _parts(tmp_path) == []


def test_transaction_rolls_back_when_a_later_output_appeared(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.yaml"
    with pytest.raises(UsageError, match="b.yaml: output exists"):
        with publishing(force=False) as pub:
            pub.path(a).write_text("a")
            pub.path(b).write_text("b")
            b.write_text("theirs")  # another run published b meanwhile
    assert not a.exists() and b.read_text() == "theirs" and _parts(tmp_path) == []


def test_forced_transaction_restores_old_outputs_on_failure(tmp_path, monkeypatch):
    a, b = tmp_path / "a.h5", tmp_path / "b.yaml"
    a.write_text("old a")
    b.write_text("old b")
    real = os.rename
    temps: dict[str, Path] = {}

    def flaky(src, dst):  # publishing the second output fails (e.g. EIO)
        if Path(src) == temps.get("b") and Path(dst) == b:
            raise OSError(5, "Input/output error", str(src))
        return real(src, dst)

    monkeypatch.setattr(publish.os, "rename", flaky)
    with pytest.raises(ResourceError) as exc:
        with publishing(force=True) as pub:
            pub.path(a).write_text("new a")
            temps["b"] = pub.path(b)
            temps["b"].write_text("new b")
    assert str(exc.value) == f"{b}: Input/output error"  # the output, not the temporary
    assert a.read_text() == "old a" and b.read_text() == "old b"
    assert _parts(tmp_path) == []


def test_forced_transaction_replaces_all(tmp_path):
    a, b = tmp_path / "a.h5", tmp_path / "b.yaml"
    a.write_text("old a")
    with publishing(force=True) as pub:
        pub.path(a).write_text("new a")
        pub.path(b).write_text("new b")
    assert a.read_text() == "new a" and b.read_text() == "new b" and _parts(tmp_path) == []


def test_directory_outputs_never_clobber(tmp_path):
    from uuvgen.io.publish import published_directory

    out = tmp_path / "export"
    with published_directory(out, force=False) as new:
        new.mkdir()
        (new / "x.csv").write_text("1")
    assert (out / "x.csv").read_text() == "1"
    with pytest.raises(UsageError, match="output exists"):
        with published_directory(out, force=False) as new:
            new.mkdir()
    with pytest.raises(UsageError, match="did not write"):  # force: only replaceable ones
        with published_directory(out, force=True, replaceable=lambda p: False) as new:
            new.mkdir()
    with published_directory(out, force=True, replaceable=lambda p: True) as new:
        new.mkdir()
        (new / "y.csv").write_text("2")
    assert sorted(os.listdir(out)) == ["y.csv"] and _parts(tmp_path) == []


def test_os_errors_name_the_output_not_the_temporary(tmp_path):
    out = tmp_path / "run.h5"
    with pytest.raises(ResourceError) as exc:
        with atomic_path(out, force=False) as tmp:
            raise OSError(28, "No space left on device", str(tmp))
    assert str(exc.value) == f"{out}: No space left on device" and exc.value.exit_code == 5
    with pytest.raises(ResourceError, match=r"run.h5: No space left on device$"):
        with atomic_path(out, force=False) as tmp:  # h5py reports some as RuntimeError
            raise RuntimeError(f"Can't decrement id ref count (file write failed: filename = "
                               f"'{tmp}', errno = 28, error message = 'No space')")
    assert _parts(tmp_path) == []


def _finished_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_sweep_removes_only_stale_temporaries_of_this_user(tmp_path):
    host = publish.temp_prefix(tmp_path / "x").split("-")[-1].rstrip(".")
    dead = _finished_pid()
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        names = {
            "dead": f".run.h5.{dead}-{host}.abcdefgh.part",           # killed writer
            "alive": f".run.h5.{sleeper.pid}-{host}.abcdefgh.part",   # still writing
            "mine": f".run.h5.{os.getpid()}-{host}.abcdefgh.part",    # this process
            "other_host": f".run.h5.{dead}-00000000.abcdefgh.part",   # another machine
            "legacy_old": ".run.h5.k3j4h5g6.part",                    # pre-PID name, 2 days
            "legacy_new": ".run.h5.a1b2c3d4.part",                    # pre-PID name, recent
            "not_ours": "run.h5.part",
        }
        for key, name in names.items():
            (tmp_path / name).write_text(key)
        (tmp_path / f".dir.{dead}-{host}.zzzzzzzz.part").mkdir()  # an export's work dir
        two_days = time.time() - 2 * 86400
        os.utime(tmp_path / names["legacy_old"], (two_days, two_days))
        removed = {p.name for p in sweep(tmp_path)}
        assert removed == {names["dead"], names["legacy_old"], f".dir.{dead}-{host}.zzzzzzzz.part"}
        if os.geteuid() == 0:  # another user's temporary is never touched
            other = tmp_path / f".x.{dead}-{host}.qqqqqqqq.part"
            other.write_text("theirs")
            os.chown(other, 65534, 65534)
            assert sweep(tmp_path) == [] and other.exists()
    finally:
        sleeper.kill()
        sleeper.wait()


def test_publish_sweeps_its_directory(tmp_path):
    host = publish.temp_prefix(tmp_path / "x").split("-")[-1].rstrip(".")
    stale = tmp_path / f".big.h5.{_finished_pid()}-{host}.abcdefgh.part"
    stale.write_bytes(b"\0" * 1000)
    with atomic_path(tmp_path / "new.txt", force=False) as tmp:
        tmp.write_text("x")
    assert not stale.exists() and _parts(tmp_path) == []


_WRITER = textwrap.dedent("""
    import sys, time
    from uuvgen.cli.common import guarded, install_signal_handlers, finish
    from uuvgen.io.artefact import atomic_path

    @guarded
    def body():
        with atomic_path(sys.argv[1], force=False) as tmp:
            tmp.write_text("partial")
            print("ready", flush=True)
            while True:
                time.sleep(0.01)

    install_signal_handlers()
    try:
        body()
    except BaseException as exc:  # typer.Exit from guarded
        finish(getattr(exc, "exit_code", 99))
""")


@pytest.mark.parametrize("sig, code, message", [
    (signal.SIGTERM, 143, "uuvgen: error: terminated by SIGTERM"),
    (signal.SIGHUP, 129, "uuvgen: error: terminated by SIGHUP"),
    (signal.SIGINT, 130, "uuvgen: error: interrupted"),
])
def test_signals_clean_up_like_ctrl_c(tmp_path, sig, code, message):
    out = tmp_path / "out.txt"
    p = subprocess.Popen([sys.executable, "-c", _WRITER, str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, cwd=ROOT,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert p.stdout is not None and p.stdout.readline().strip() == "ready"
    assert len(_parts(tmp_path)) == 1
    p.send_signal(sig)
    _, err = p.communicate(timeout=60)
    assert p.returncode == code and err.strip() == message
    assert not out.exists() and _parts(tmp_path) == []


def _tmpfs(where: Path, size: str) -> bool:
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    where.mkdir()
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)],
                          capture_output=True).returncode == 0


@pytest.fixture
def full_disk(tmp_path, request):
    """A small tmpfs (1 MB, or the size given by indirect parametrization)."""
    size = getattr(request, "param", "1m")
    small = tmp_path / "small"
    if not _tmpfs(small, size):
        pytest.skip(f"mounting a {size} tmpfs needs root and mount(8); not available here")
    yield small
    subprocess.run(["umount", str(small)], check=False)


def test_full_disk_is_one_line_exit_5_and_no_leftovers(full_disk, tmp_path):
    mission = tmp_path / "m.yaml"
    mission.write_text(textwrap.dedent(f"""
        schema_version: 1
        name: full
        vehicle: {ROOT / 'vehicles' / 'table2.yaml'}
        rate: 100 Hz
        start: {{lat: 30 deg, lon: 120 deg, depth: 5 m, heading: 0 deg}}
        segments:
          - {{duration: 200 s, speed: 2 m/s}}
    """))
    out = full_disk / "run.h5"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "generate", str(mission), "-o", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 5, r.stderr
    assert r.stderr == f"uuvgen: error: {out}: No space left on device\n"
    assert os.listdir(full_disk) == []


@pytest.mark.parametrize("full_disk", ["64k"], indirect=True)
def test_segment_outputs_are_all_or_none_on_a_full_disk(full_disk, tmp_path, data_dir):
    """`segment -o seg.h5 --plan plan.yaml --plot <full disk>`: the plot fails, so neither the
    segments artefact nor the plan (which fit elsewhere) is left behind."""
    csv = data_dir / "remus100_trialG_1hz.csv"
    trial = tmp_path / "trial.h5"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "import", str(csv), "--stern-sign", "-1",
                        "-o", str(trial), "-q"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    seg, plan, plot = tmp_path / "seg.h5", tmp_path / "plan.yaml", full_disk / "seg.png"
    r = subprocess.run([sys.executable, "-m", "uuvgen", "segment", str(trial), "--to", "3000",
                        "-o", str(seg), "--plan", str(plan), "--plot", str(plot), "-q"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 5 and r.stderr == f"uuvgen: error: {plot}: No space left on device\n"
    assert not seg.exists() and not plan.exists() and os.listdir(full_disk) == []
    assert _parts(tmp_path) == []
