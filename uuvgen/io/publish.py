"""Publishing outputs safely: a temporary beside each output, made visible only when whole.

Every file or directory uuvgen writes is first written under a hidden temporary name in
the output's own directory, ``.NAME.PID-HOST.XXXXXXXX.part`` (``PID`` the writer's process
id, ``HOST`` a tag of its machine), and *published* -- given its real name -- only when it
is complete. The rules (docs/reliability.md, "Publishing"):

- Without ``force`` the output must not exist, and publishing never replaces anything:
  a file is hard-linked to its name (``link(2)`` fails if the name exists), a directory
  renamed with ``renameat2(RENAME_NOREPLACE)``. Of two runs racing for one name the second
  loses with :class:`~uuvgen.errors.UsageError` ("output exists"), its work discarded.
- With ``force`` an existing output is replaced atomically (``rename(2)``), but only a
  regular file (for a directory output, a directory ``replaceable`` accepts, e.g. a
  previous export). Symlinks, directories, device nodes, FIFOs and sockets are refused.
- :func:`publishing` groups outputs into one transaction: all are published, or none
  (outputs already published are rolled back, replaced ones restored).
- Temporaries are removed on every failure, including KeyboardInterrupt and the SIGTERM /
  SIGHUP the CLI turns into exceptions. A run killed by SIGKILL cannot clean up: its
  temporaries are swept by the next publish into the same directory, when they belong to
  the current user and their writer is gone (its PID no longer runs on this machine) or
  they are older than a day.
- An operating-system error (disk full, read-only, permission denied, ...) becomes a
  :class:`~uuvgen.errors.ResourceError` naming the *output*, never the temporary.
"""

from __future__ import annotations

import contextlib
import contextvars
import errno
import os
import re
import signal
import stat
import tempfile
import time
import zlib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from uuvgen.errors import ResourceError, UsageError, raise_pending

STALE_AGE_S = 24 * 3600.0     # a temporary this old is swept whatever its writer
_NAME_KEEP = 96               # characters of the output name kept in a temporary's name
_PART = re.compile(r"^\.(?P<name>.*?)\.(?:(?P<pid>\d+)-(?P<host>[0-9a-f]{8})\.)?"
                   r"[a-z0-9_]{8}\.part$")


def _host_tag() -> str:
    return f"{zlib.crc32(os.uname().nodename.encode()) & 0xFFFFFFFF:08x}"


_HOST = ""


def temp_prefix(path: Path) -> str:
    """The prefix of ``path``'s temporaries: ``.NAME.PID-HOST.``."""
    global _HOST
    if not _HOST:
        _HOST = _host_tag()
    return f".{path.name[:_NAME_KEEP]}.{os.getpid()}-{_HOST}."


# --------------------------------------------------------------------------------------
# Errors
# --------------------------------------------------------------------------------------
_ERRNO = re.compile(r"\berrno = (\d+)")


def error_number(exc: BaseException) -> int | None:
    """The errno of an OS error, or the one HDF5 reports in its message ("errno = 28")."""
    code = getattr(exc, "errno", None)
    if isinstance(code, int) and code > 0:
        return code
    m = _ERRNO.search(str(exc))
    return int(m.group(1)) if m else None


def os_reason(exc: BaseException) -> str:
    """The short reason of an OS error: ``strerror`` of its errno, else its first line."""
    code = error_number(exc)
    if code is not None:
        return os.strerror(code)
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def output_error(target: Path, exc: BaseException, *hide: Path) -> ResourceError:
    """``exc`` (an OSError while writing ``target``) as a ResourceError naming ``target``."""
    reason = os_reason(exc)
    for tmp in hide:
        reason = reason.replace(str(tmp), str(target))
    other = getattr(exc, "filename", None)
    if other and all(str(other) != str(t) for t in (target, *hide)) \
            and not any(str(other).startswith(str(t)) for t in hide) \
            and not _PART.match(os.path.basename(str(other))):  # a temporary: not news
        return ResourceError(f"{target}: {other}: {reason}")
    return ResourceError(f"{target}: {reason}")


# --------------------------------------------------------------------------------------
# Output checks
# --------------------------------------------------------------------------------------
def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISLNK, "a symlink"), (stat.S_ISDIR, "a directory"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISFIFO, "a FIFO"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


_CHECKED: dict[str, bool] = {}


def checked_force(path: str | os.PathLike) -> bool:
    """The ``force`` an output was last checked with (False if never checked)."""
    return _CHECKED.get(os.path.abspath(path), False)


def check_target(path: str | os.PathLike, force: bool, *, directory: bool = False,
                 replaceable: Callable[[Path], bool] | None = None) -> Path:
    """Refuse an output whose directory is missing, that exists without ``force``, or that
    ``force`` may not replace (anything but a regular file; for ``directory`` outputs, a
    directory ``replaceable`` accepts). Returns the path; later publishing of the same path
    without an explicit ``force`` uses this one."""
    p = Path(path)
    _CHECKED[os.path.abspath(p)] = bool(force)
    if p.name in ("", ".", ".."):
        raise UsageError(f"{p}: not a file name")
    parent = p.parent
    if not parent.is_dir():
        raise UsageError(f"{p}: output directory {parent} does not exist")
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        return p
    except OSError as exc:
        raise output_error(p, exc) from None
    if not force:
        raise UsageError(f"{p}: output exists; pass --force to overwrite")
    mode = st.st_mode
    if directory and stat.S_ISDIR(mode):
        if replaceable is not None and not replaceable(p):
            raise UsageError(f"{p}: refusing to replace a directory this format did not write")
        return p
    if directory and stat.S_ISREG(mode):
        raise UsageError(f"{p}: is a file; this format writes a directory")
    if not stat.S_ISREG(mode):
        raise UsageError(f"{p}: is {_kind(mode)}; --force replaces only regular files")
    return p


# --------------------------------------------------------------------------------------
# Stale temporaries
# --------------------------------------------------------------------------------------
def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True
    return True


def sweep(directory: str | os.PathLike, now: float | None = None) -> list[Path]:
    """Remove stale uuvgen temporaries (``.*.part``) in ``directory``: those owned by the
    current user whose writer no longer runs on this machine, or older than a day.
    Returns what was removed; errors are ignored (a sweep never fails a publish)."""
    removed: list[Path] = []
    now = time.time() if now is None else now
    uid = os.geteuid() if hasattr(os, "geteuid") else None
    global _HOST
    if not _HOST:
        _HOST = _host_tag()
    try:
        entries = list(os.scandir(os.fspath(directory)))
    except OSError:
        return removed
    for e in entries:
        m = _PART.match(str(e.name))
        if m is None:
            continue
        try:
            st = e.stat(follow_symlinks=False)
            if uid is not None and st.st_uid != uid or stat.S_ISLNK(st.st_mode):
                continue
            old = now - st.st_mtime > STALE_AGE_S
            pid = m.group("pid")
            dead = pid is not None and m.group("host") == _HOST and int(pid) != os.getpid() \
                and not _alive(int(pid))
            if not (old or dead):
                continue
            if stat.S_ISDIR(st.st_mode):
                import shutil

                shutil.rmtree(e.path)
            else:
                os.unlink(e.path)
            removed.append(Path(e.path))
        except OSError:
            continue
    return removed


# --------------------------------------------------------------------------------------
# Primitive moves
# --------------------------------------------------------------------------------------
_RENAME_NOREPLACE = 1
_renameat2: Any = None


def _rename_noreplace(src: Path, dst: Path) -> None:
    """Rename ``src`` to ``dst``, failing with FileExistsError if ``dst`` exists."""
    global _renameat2
    if _renameat2 is None:
        _renameat2 = False
        with contextlib.suppress(Exception):
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            fn = libc.renameat2
            fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                           ctypes.c_uint]
            _renameat2 = (fn, ctypes)
    if _renameat2:
        fn, ctypes = _renameat2
        at_fdcwd = -100
        if fn(at_fdcwd, os.fsencode(src), at_fdcwd, os.fsencode(dst), _RENAME_NOREPLACE) == 0:
            return
        code = ctypes.get_errno()
        if code not in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
            raise OSError(code, os.strerror(code), str(dst))
    # no renameat2 here (or not on this file system): check, then rename
    if os.path.lexists(dst):
        raise FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST), str(dst))
    os.rename(src, dst)


def _publish_new(tmp: Path, target: Path, is_dir: bool) -> None:
    """Give ``tmp`` the name ``target``, which must not exist (no clobbering, ever)."""
    if not is_dir:
        try:
            os.link(tmp, target)
        except FileExistsError:
            raise
        except OSError as exc:  # a file system without hard links
            if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV,
                                 errno.EMLINK, errno.ENOSYS):
                raise
            _rename_noreplace(tmp, target)
            return
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        return
    _rename_noreplace(tmp, target)


def _remove(path: Path) -> None:
    with contextlib.suppress(FileNotFoundError, NotADirectoryError):
        if path.is_dir() and not path.is_symlink():
            import shutil

            shutil.rmtree(path)
        else:
            os.unlink(path)


def default_mode(directory: bool = False) -> int:
    """The permission bits a plain ``open``/``mkdir`` gives under the current umask
    (temporaries are created private, 0600 / 0700)."""
    mask = os.umask(0)
    os.umask(mask)
    return (0o777 if directory else 0o666) & ~mask


@contextlib.contextmanager
def signals_deferred() -> Iterator[None]:
    """Hold SIGINT/SIGTERM/SIGHUP (and the CLI's re-delivery alarm) while outputs change
    names or temporaries are removed; they are delivered right after."""
    sigs = {signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGALRM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
    except (AttributeError, OSError, ValueError):  # pragma: no cover - not POSIX
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


# --------------------------------------------------------------------------------------
# Transactions
# --------------------------------------------------------------------------------------
class _Entry:
    """One reserved output: its target, temporary, and how it is published."""

    __slots__ = ("target", "tmp", "force", "work", "replaceable", "backup", "published")

    def __init__(self, target: Path, tmp: Path, force: bool, work: Path | None = None,
                 replaceable: Callable[[Path], bool] | None = None) -> None:
        self.target = target
        self.tmp = tmp
        self.force = force
        self.work = work  # a directory output's private working directory
        self.replaceable = replaceable
        self.backup: Path | None = None
        self.published = False

    @property
    def is_dir(self) -> bool:
        return self.work is not None


class Publication:
    """One all-or-none set of outputs (see :func:`publishing`)."""

    def __init__(self, force: bool = False) -> None:
        self.force = force
        self.entries: list[_Entry] = []
        self.swept: set[Path] = set()

    def _reserve(self, target: Path, force: bool | None, is_dir: bool,
                 replaceable: Callable[[Path], bool] | None) -> bool:
        force = self.force if force is None else force
        if any(e.target.absolute() == target.absolute() for e in self.entries):
            raise UsageError(f"{target}: named twice as an output")
        check_target(target, force, directory=is_dir, replaceable=replaceable)
        key = target.parent.absolute()
        if key not in self.swept:
            self.swept.add(key)
            sweep(target.parent)
        return force

    def path(self, target: str | os.PathLike, force: bool | None = None) -> Path:
        """Reserve a temporary file for ``target``; returns the path to write to."""
        p = Path(target)
        force = self._reserve(p, force, False, None)
        try:
            fd, name = tempfile.mkstemp(prefix=temp_prefix(p), suffix=".part", dir=p.parent)
        except OSError as exc:
            raise output_error(p, exc) from None
        os.close(fd)
        self.entries.append(_Entry(p, Path(name), force))
        return Path(name)

    def directory(self, target: str | os.PathLike, force: bool | None = None,
                  replaceable: Callable[[Path], bool] | None = None) -> Path:
        """Reserve a not-yet-existing path, named like ``target`` inside a private
        temporary directory, for a directory output; returns that path."""
        p = Path(target)
        force = self._reserve(p, force, True, replaceable)
        try:
            work = Path(tempfile.mkdtemp(prefix=temp_prefix(p), suffix=".part", dir=p.parent))
        except OSError as exc:
            raise output_error(p, exc) from None
        entry = _Entry(p, work / p.name, force, work, replaceable)
        self.entries.append(entry)
        return entry.tmp

    def drop(self, tmp: Path) -> None:
        """Forget (and remove) the temporary ``tmp`` reserved by this transaction."""
        with signals_deferred():
            for e in list(self.entries):
                if e.tmp == tmp:
                    _remove(e.work if e.work is not None else e.tmp)
                    self.entries.remove(e)

    # ---- the end of a transaction --------------------------------------------------
    def discard(self) -> None:
        """Remove every temporary (after a failure, and after publishing)."""
        with signals_deferred():
            for e in self.entries:
                _remove(e.work if e.work is not None else e.tmp)

    def commit(self) -> None:
        """Publish every output, or none of them (none once a signal was caught)."""
        with signals_deferred():
            try:
                raise_pending()
                self._commit()
            except BaseException:
                self._rollback()
                raise
            finally:
                self.discard()

    def _commit(self) -> None:
        many = len(self.entries) > 1
        for e in self.entries:
            if e.is_dir and not e.tmp.is_dir():
                raise RuntimeError(f"the writer did not create the directory {e.tmp}")
            try:
                _chmod_tree(e.tmp, e.is_dir)
            except OSError as exc:
                raise output_error(e.target, exc, e.tmp) from None
            if e.force:  # the output may have changed since it was checked
                check_target(e.target, True, directory=e.is_dir, replaceable=e.replaceable)
        for e in self.entries:
            try:
                if not os.path.lexists(e.target):
                    _publish_new(e.tmp, e.target, e.is_dir)
                elif not e.force:
                    raise FileExistsError(errno.EEXIST, "exists", str(e.target))
                elif e.is_dir or many:
                    # keep the old output until everything is in place (for a rollback)
                    e.backup = (e.work / f"{e.target.name}.old") if e.work is not None else \
                        Path(tempfile.mktemp(prefix=temp_prefix(e.target), suffix=".part",
                                             dir=e.target.parent))
                    os.rename(e.target, e.backup)
                    os.rename(e.tmp, e.target)
                else:
                    os.replace(e.tmp, e.target)
                e.published = True
            except FileExistsError:
                raise UsageError(f"{e.target}: output exists (another process wrote it "
                                 "first); pass --force to overwrite") from None
            except OSError as exc:
                hide = [e.tmp] + ([e.work] if e.work is not None else [])
                raise output_error(e.target, exc, *hide) from None
        for e in self.entries:
            if e.backup is not None:
                with contextlib.suppress(OSError):  # a leftover is swept later
                    _remove(e.backup)
                e.backup = None

    def _rollback(self) -> None:
        for e in reversed(self.entries):
            with contextlib.suppress(OSError):
                if e.published:
                    _remove(e.target)
                if e.backup is not None and not os.path.lexists(e.target):
                    os.rename(e.backup, e.target)


def _chmod_tree(path: Path, is_dir: bool) -> None:
    """Give an output the permissions of a normally created file or directory tree."""
    if not is_dir:
        os.chmod(path, default_mode(False))
        return
    path.chmod(default_mode(True))
    for sub in path.rglob("*"):
        if not sub.is_symlink():
            sub.chmod(default_mode(sub.is_dir()))


_ACTIVE: contextvars.ContextVar[Publication | None] = contextvars.ContextVar(
    "uuvgen_publication", default=None)


def active() -> Publication | None:
    """The transaction opened by an enclosing :func:`publishing`, if any."""
    return _ACTIVE.get()


@contextlib.contextmanager
def publishing(force: bool = False) -> Iterator[Publication]:
    """Publish several outputs together, all or none::

        with publishing(force=force) as pub:
            write_a(pub.path("a.h5"))
            write_b(pub.path("b.yaml"))
        # both are in place here; after an exception, neither is

    Writers that publish on their own (``atomic_path``, ``create_artefact``,
    ``write_segments``, ...) join the enclosing transaction instead, so wrapping existing
    code in ``with publishing(force=force):`` makes its outputs all-or-none.
    """
    outer = _ACTIVE.get()
    if outer is not None:  # nested: the outermost transaction decides
        yield outer
        return
    pub = Publication(force=force)
    token = _ACTIVE.set(pub)
    try:
        yield pub
    except BaseException:
        pub.discard()
        raise
    finally:
        _ACTIVE.reset(token)
    pub.commit()


@contextlib.contextmanager
def published_file(target: str | os.PathLike, force: bool | None = None) -> Iterator[Path]:
    """Yield a temporary path for ``target``; publish it when the block ends without an
    exception (inside :func:`publishing`: when that transaction ends). ``force`` None:
    the transaction's, else the one ``target`` was checked with (:func:`check_target`)."""
    p = Path(target)
    outer = _ACTIVE.get()
    if force is None:
        force = outer.force if outer is not None else checked_force(p)
    pub = outer if outer is not None else Publication(force=force)
    tmp = pub.path(p, force=force)
    try:
        yield tmp
    except BaseException as exc:
        pub.drop(tmp)
        if isinstance(exc, OSError) or isinstance(exc, Exception) and \
                error_number(exc) is not None:  # h5py reports some as RuntimeError
            raise output_error(p, exc, tmp) from exc
        raise
    if outer is None:
        pub.commit()


@contextlib.contextmanager
def published_directory(target: str | os.PathLike, force: bool | None = None,
                        replaceable: Callable[[Path], bool] | None = None) -> Iterator[Path]:
    """Like :func:`published_file` for a directory output: yields a path to create the
    directory at (named like ``target``, inside a private temporary directory)."""
    p = Path(target)
    outer = _ACTIVE.get()
    if force is None:
        force = outer.force if outer is not None else checked_force(p)
    pub = outer if outer is not None else Publication(force=force)
    tmp = pub.directory(p, force=force, replaceable=replaceable)
    try:
        yield tmp
    except BaseException as exc:
        pub.drop(tmp)
        if isinstance(exc, OSError) or isinstance(exc, Exception) and \
                error_number(exc) is not None:
            raise output_error(p, exc, tmp, tmp.parent) from exc
        try:
            import sqlite3
        except ImportError:  # pragma: no cover
            raise exc from None
        if isinstance(exc, sqlite3.Error):  # the rosbag writer's disk-full
            raise ResourceError(f"{p}: {os_reason(exc)}") from exc
        raise
    if outer is None:
        pub.commit()
