"""A fork server for the CLI: each case runs ``uuvgen.cli.app:main`` in a freshly forked child.

The parent imports the CLI (and the heavy libraries its commands import lazily) once; each
child then starts in milliseconds instead of the ~1 s of a cold ``uuvgen`` process. A child
runs exactly what the console script runs (``main()``, then ``sys.exit``'s status, or
Python's traceback-and-exit-1 for an uncaught exception), with:

* the case directory as cwd, stdin from ``/dev/null`` (or a given file), fds 1 and 2 sent to
  files outside the case directory, and fresh ``sys.stdin/stdout/stderr`` objects on them;
* its own process group (a hang is killed with its whole group), a wall-clock limit and
  ``RLIMIT_AS`` (so an unbounded read or a GiB allocation ends as MemoryError, not an OOM);
* the signal dispositions and warning filters of a fresh interpreter (pytest's own warning
  capture or an xdist worker's signal handlers must not change what the CLI prints or how it
  dies), and ``UUVGEN_DEBUG`` unset.

``judge`` turns an outcome into the failure classes the fuzz suite counts (see ``CLASSES``).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import resource
import signal
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

# The documented exit codes (docs/reliability.md, "Exit codes"): 0 success, 2 usage,
# configuration or input, 3 unreadable or invalid HDF5, 4 evaluate --fail-below (never asked
# for here), 5 the system refused or ran out (full disk, read-only, ...), 128 + signum for
# SIGHUP 129, SIGINT 130, SIGPIPE 141, SIGTERM 143. Exit 1 is a defect (an internal error).
CLEAN_FAILURE = frozenset({2, 3})
DOCUMENTED = frozenset({0, 2, 3, 5, 129, 130, 141, 143})

TRACEBACK = "Traceback (most recent call last)"
HARNESS_ERROR = 121  # a child that could not even start the case

# Failure classes, in report order. The first seven are the acceptance classes (must be 0).
CLASSES = (
    "traceback",          # a Python traceback on stderr
    "undocumented_exit",  # an exit status outside the table (1, 139, death by a signal, ...)
    "multi_line_error",   # a failure whose message is more than one stderr line
    "hang",               # still running at the wall-clock limit
    "leftover",           # a file in the case directory that was not there and is not an output
    "damaged",            # a file that was there (an input, an existing output) was changed
    "nonfinite",          # a successful run published NaN/inf in /nav or /imu
    "bad_json",           # --json succeeded but stdout is not strict JSON (no NaN/Infinity)
    "noisy_success",      # exit 0 with warnings on stderr
    "long_error_line",    # an error line over MAX_LINE characters (an echoed 30 kB value)
    "harness_error",      # the case could not be built (a bug of the fuzzer, not of uuvgen)
    "out_of_memory",      # exit 5 for memory: a small input made it allocate GiBs (RLIMIT_AS)
)
ACCEPTANCE = CLASSES[:7]
DEFAULT_TIMEOUT = 20.0  # s, the review's limit; a clean case takes well under 2 s
MAX_LINE = 1000

_DEFAULT_FILTERS = [  # a fresh CPython 3.11's warnings.filters, without -W options
    ("default", None, DeprecationWarning, "__main__", 0),
    ("ignore", None, DeprecationWarning, None, 0),
    ("ignore", None, PendingDeprecationWarning, None, 0),
    ("ignore", None, ImportWarning, None, 0),
    ("ignore", None, ResourceWarning, None, 0),
]

_PRELOADED = False


def preload(heavy: bool = True) -> None:
    """Import the CLI and register its commands; with ``heavy``, also the libraries the
    commands import lazily (so children do not each pay for them)."""
    global _PRELOADED
    if _PRELOADED:
        return
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.pop("UUVGEN_DEBUG", None)
    import uuvgen.cli.app as app

    app._register()
    if heavy:
        import importlib

        for name in ("numpy", "h5py", "yaml", "pint", "pydantic", "scipy.signal", "scipy.optimize",
                     "scipy.interpolate", "sklearn.cluster", "sklearn.gaussian_process",
                     "matplotlib", "matplotlib.pyplot", "uuvgen.generate", "uuvgen.config.loader",
                     "uuvgen.io.artefact", "uuvgen.check", "uuvgen.segment", "uuvgen.identify",
                     "uuvgen.evaluate", "uuvgen.io.export", "uuvgen.io.trial"):
            try:
                importlib.import_module(name)
            except ImportError:
                pass
    _PRELOADED = True


@dataclass
class Outcome:
    argv: list[str]
    rc: int | None  # exit status; None when the child died by a signal
    signal: int | None  # the signal that ended the child, if any
    hung: bool  # killed by the harness at the wall-clock limit
    elapsed: float
    stdout: str
    stderr: str

    @property
    def status(self) -> str:
        if self.hung:
            return "hang"
        if self.signal is not None:
            return f"signal {signal.Signals(self.signal).name}"
        return f"exit {self.rc}"

    @property
    def err_lines(self) -> list[str]:
        return [ln for ln in self.stderr.splitlines() if ln.strip()]


class Child:
    """One forked run of ``main()``; ``wait()`` collects it (killing it at the limit)."""

    def __init__(self, argv: list[str], cwd: Path, *, timeout: float = 15.0,
                 mem_bytes: int | None = 4 << 30, env: dict[str, str] | None = None,
                 stdin: str | None = None, scratch: Path | None = None):
        preload()
        self.argv = [str(a) for a in argv]
        self.timeout = timeout
        scratch = Path(scratch or tempfile.gettempdir())
        fd_out, self._out = tempfile.mkstemp(prefix="fuzz-out.", dir=scratch)
        fd_err, self._err = tempfile.mkstemp(prefix="fuzz-err.", dir=scratch)
        os.close(fd_out)
        os.close(fd_err)
        sys.stdout.flush()
        sys.stderr.flush()
        self.t0 = time.monotonic()
        pid = os.fork()
        if pid == 0:  # pragma: no cover - runs in the child
            _child(self.argv, Path(cwd), mem_bytes, env or {}, stdin, self._out, self._err)
        self.pid = pid
        self._done: Outcome | None = None

    def poll(self) -> bool:
        if self._done is not None:
            return True
        pid, status = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            return False
        self._finish(status, hung=False)
        return True

    def signal(self, signum: int) -> None:
        if self._done is None:
            os.kill(self.pid, signum)

    def wait(self) -> Outcome:
        delay = 0.002
        deadline = self.t0 + self.timeout
        while not self.poll():
            if time.monotonic() > deadline:
                try:
                    os.killpg(self.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                _, status = os.waitpid(self.pid, 0)
                self._finish(status, hung=True)
                break
            time.sleep(delay)
            delay = min(delay * 1.5, 0.05)
        assert self._done is not None
        return self._done

    def _finish(self, status: int, hung: bool) -> None:
        elapsed = time.monotonic() - self.t0
        try:  # anything the case started in its group (none expected) goes too
            os.killpg(self.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        rc = os.WEXITSTATUS(status) if os.WIFEXITED(status) else None
        sig = os.WTERMSIG(status) if os.WIFSIGNALED(status) else None
        out = _read_text(self._out)
        err = _read_text(self._err)
        for p in (self._out, self._err):
            try:
                os.unlink(p)
            except OSError:
                pass
        if rc == HARNESS_ERROR and "FUZZ-HARNESS-ERROR" in err:
            raise RuntimeError(f"fuzz harness could not start {self.argv}: {err}")
        self._done = Outcome(self.argv, None if hung else rc, None if hung else sig, hung,
                             elapsed, out, err)


def run(argv: list[str], cwd: Path, **kw) -> Outcome:
    return Child(argv, cwd, **kw).wait()


def _read_text(path: str, limit: int = 1 << 20) -> str:
    with open(path, "rb") as fh:
        data = fh.read(limit)
    return data.decode("utf-8", "backslashreplace")


def _child(argv, cwd, mem_bytes, env, stdin, out, err):  # pragma: no cover - in the child
    code = HARNESS_ERROR
    try:
        os.setpgid(0, 0)
        for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2,
                    signal.SIGALRM, signal.SIGCHLD):
            signal.signal(sig, signal.SIG_DFL)
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.signal(signal.SIGPIPE, signal.SIG_IGN)
        signal.alarm(0)
        fd_in = os.open(stdin or os.devnull, os.O_RDONLY)
        fd_out = os.open(out, os.O_WRONLY | os.O_TRUNC)
        fd_err = os.open(err, os.O_WRONLY | os.O_TRUNC)
        os.dup2(fd_in, 0)
        os.dup2(fd_out, 1)
        os.dup2(fd_err, 2)
        for fd in (fd_in, fd_out, fd_err):
            os.close(fd)
        sys.stdin = sys.__stdin__ = open(0, closefd=False)  # noqa: SIM115
        sys.stdout = sys.__stdout__ = open(1, "w", closefd=False, encoding="utf-8")  # noqa: SIM115
        sys.stderr = sys.__stderr__ = open(2, "w", closefd=False, encoding="utf-8",  # noqa: SIM115
                                           errors="backslashreplace")
        warnings.filters[:] = list(_DEFAULT_FILTERS)
        warnings.showwarning = warnings._showwarning_orig  # type: ignore[attr-defined]
        warnings._showwarnmsg_impl = _show_warning  # type: ignore[attr-defined]
        warnings._filters_mutated()  # type: ignore[attr-defined]
        os.environ.pop("UUVGEN_DEBUG", None)
        os.environ.update(env)
        os.chdir(cwd)
        if mem_bytes:
            resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        sys.argv = ["uuvgen", *argv]
        from uuvgen.cli.app import main
    except BaseException:
        try:
            os.write(2, ("FUZZ-HARNESS-ERROR " + traceback.format_exc()).encode())
        finally:
            os._exit(HARNESS_ERROR)
    try:
        main()
        code = 0
    except SystemExit as exc:
        c = exc.code
        if c is None:
            code = 0
        elif isinstance(c, int):
            code = c & 0xFF
        else:
            try:
                print(c, file=sys.stderr)
            except BaseException:
                pass
            code = 1
    except BaseException:
        try:
            traceback.print_exc()
        except BaseException:
            pass
        code = 1
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BaseException:
            pass
    os._exit(code)


def _show_warning(msg):  # pragma: no cover - in the child
    sys.stderr.write(warnings._formatwarnmsg(msg))  # type: ignore[attr-defined]


# --------------------------------------------------------------------------- judging


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def snapshot(directory: Path) -> dict[str, str]:
    """Every entry under ``directory`` (hidden ones too): relative path -> sha256 of a regular
    file, or its kind (symlink target, fifo, char device, dir)."""
    out: dict[str, str] = {}
    for root, dirs, files in os.walk(directory, followlinks=False):
        for name in dirs + files:
            p = Path(root) / name
            rel = str(p.relative_to(directory))
            st = p.lstat()
            import stat as st_mod

            if st_mod.S_ISLNK(st.st_mode):
                out[rel] = "symlink:" + os.readlink(p)
            elif st_mod.S_ISDIR(st.st_mode):
                out[rel] = "dir"
            elif st_mod.S_ISFIFO(st.st_mode):
                out[rel] = "fifo"
            elif st_mod.S_ISCHR(st.st_mode) or st_mod.S_ISBLK(st.st_mode):
                out[rel] = f"dev:{st.st_rdev}"
            elif st_mod.S_ISREG(st.st_mode):
                out[rel] = sha256(p)
            else:
                out[rel] = "other"
    return out


def strict_json(text: str) -> bool:
    def _bad(token):
        raise ValueError(token)

    try:
        json.loads(text, parse_constant=_bad)
    except ValueError:
        return False
    return True


_FINITE_GROUPS = ("nav", "imu")


def nonfinite_datasets(path: Path) -> list[str]:
    """The float datasets under /nav and /imu of an artefact that hold NaN or inf (an
    imported trial may carry NaN in /nav for a channel the log lacks, so only generated
    trajectories, which have /imu, are checked for /nav)."""
    import h5py
    import numpy as np

    bad = []
    with h5py.File(path, "r") as f:
        if f.attrs.get("kind") not in ("trajectory", b"trajectory") or "imu" not in f:
            return []
        for grp in _FINITE_GROUPS:
            if grp not in f:
                continue
            for name, ds in f[grp].items():
                if isinstance(ds, h5py.Dataset) and ds.dtype.kind == "f":
                    if not np.all(np.isfinite(ds[()])):
                        bad.append(f"/{grp}/{name}")
    return bad


@dataclass
class Case:
    """One run: its argv and cwd, the outputs it may publish, and what to check."""

    id: str
    kind: str  # campaign class, e.g. "yaml/mission", "csv/import", "h5/segment"
    desc: str  # the mutation, enough to rebuild the case by hand
    argv: list[str]
    outputs: list[str] = field(default_factory=list)  # paths (relative to cwd) it may write
    allowed: frozenset[int] = DOCUMENTED
    timeout: float = field(default_factory=lambda: DEFAULT_TIMEOUT)
    mem_bytes: int | None = 4 << 30
    stdin: str | None = None


@dataclass
class Verdict:
    case: Case
    outcome: Outcome
    failures: list[str]
    notes: list[str]

    @property
    def clean_failure(self) -> bool:
        return self.outcome.rc in CLEAN_FAILURE and not self.failures

    def line(self) -> str:
        last = self.outcome.err_lines[-1][:160] if self.outcome.err_lines else ""
        return (f"{self.case.id} [{self.case.kind}] {self.case.desc[:200]} :: uuvgen "
                f"{' '.join(a[:60] for a in self.case.argv)} -> {self.outcome.status}, "
                f"{len(self.outcome.err_lines)} stderr lines, {','.join(self.failures) or 'ok'}"
                f"{' | ' + last if last else ''}{' | ' + '; '.join(self.notes) if self.notes else ''}")


def execute(case: Case, cwd: Path, scratch: Path | None = None,
            before: dict[str, str] | None = None) -> Verdict:
    before = snapshot(cwd) if before is None else before
    out = run(case.argv, cwd, timeout=case.timeout, mem_bytes=case.mem_bytes, stdin=case.stdin,
              scratch=scratch)
    return judge(case, out, cwd, before)


def judge(case: Case, out: Outcome, cwd: Path, before: dict[str, str]) -> Verdict:
    failures: list[str] = []
    notes: list[str] = []
    after = snapshot(cwd)
    lines = out.err_lines
    tb = TRACEBACK in out.stderr
    if out.hung:
        failures.append("hang")
    else:
        if tb:
            failures.append("traceback")
        if out.rc is None or out.rc not in case.allowed:
            failures.append("undocumented_exit")
        if out.rc not in (0, None) and not tb and len(lines) > 1:
            failures.append("multi_line_error")
        if out.rc == 5 and any("memory" in ln.lower() for ln in lines):
            failures.append("out_of_memory")
        if out.rc == 0 and any("Warning" in ln for ln in lines):
            failures.append("noisy_success")
        if out.rc not in (0, None) and any(len(ln) > MAX_LINE for ln in lines):
            failures.append("long_error_line")
    ok = out.rc == 0 and not out.hung
    outputs = {os.path.normpath(o) for o in case.outputs}

    def is_output(rel: str) -> bool:
        return any(rel == o or rel.startswith(o + os.sep) for o in outputs)

    # Files changed or removed: on failure nothing may change; on success only outputs.
    changed = [rel for rel, h in before.items() if after.get(rel) != h and not (ok and is_output(rel))]
    if changed:
        failures.append("damaged")
        notes.append("changed: " + ", ".join(sorted(changed)[:5]))
    if not out.hung:  # a killed run's temp files are the harness's doing
        new = [rel for rel in after if rel not in before and not (ok and is_output(rel))]
        if new:
            failures.append("leftover")
            notes.append("left: " + ", ".join(sorted(new)[:5]))
    if ok:
        for o in outputs:
            p = cwd / o
            if p.is_file() and p.suffix == ".h5":
                try:
                    bad = nonfinite_datasets(p)
                except Exception as exc:  # an output uuvgen published but cannot be read
                    failures.append("nonfinite")
                    notes.append(f"{o} unreadable: {type(exc).__name__}: {exc}"[:200])
                    continue
                if bad:
                    failures.append("nonfinite")
                    notes.append(f"{o}: non-finite " + ",".join(bad[:4]))
        if "--json" in case.argv and not strict_json(out.stdout):
            failures.append("bad_json")
    if tb:
        notes.append("last: " + (lines[-1][:160] if lines else ""))
    return Verdict(case, out, failures, notes)


def tally(verdicts: Iterable[Verdict]) -> dict[str, int]:
    counts = {"cases": 0, "exit_0": 0, "clean_exit_2_3": 0, **{c: 0 for c in CLASSES}}
    for v in verdicts:
        counts["cases"] += 1
        if v.outcome.rc == 0 and not v.outcome.hung:
            counts["exit_0"] += 1
        if v.outcome.rc in CLEAN_FAILURE and not v.outcome.hung:
            counts["clean_exit_2_3"] += 1
        for c in set(v.failures):
            counts[c] += 1
    return counts


def accepted(counts: dict[str, int]) -> bool:
    return all(counts[c] == 0 for c in ACCEPTANCE)


def finite(x) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


Setup = Callable[[Path], None]
