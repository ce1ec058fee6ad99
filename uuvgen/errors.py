"""One exception hierarchy. The CLI maps each class to one line on stderr and an exit code.

Exit codes (the complete table, with the CLI's own, is in docs/reliability.md):

==== ==================================================================================
0    success
1    internal error: an exception no check foresaw (a bug; ``UUVGEN_DEBUG=1`` shows it)
2    usage, configuration or input error (:class:`UsageError`, :class:`ConfigError`,
     :class:`InputError`), an existing output without ``--force``, a lost race
3    an unreadable or invalid HDF5 artefact (:class:`ArtefactError`)
4    ``evaluate --fail-below``: a hit rate below the given share
5    the system refused or ran out: disk full, permission denied, read-only file system,
     I/O error, out of memory, recursion limit (:class:`ResourceError`)
130  interrupted (SIGINT, Ctrl-C); 129 SIGHUP, 143 SIGTERM (128 + signal number)
==== ==================================================================================
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_USAGE = 2
EXIT_ARTEFACT = 3
EXIT_FAIL_BELOW = 4
EXIT_RESOURCE = 5
EXIT_SIGNAL_BASE = 128


class UuvgenError(Exception):
    """Base of every error uuvgen raises on purpose. ``exit_code`` is what the CLI returns."""

    exit_code = 1


class ConfigError(UuvgenError):
    """A YAML input (mission, vehicle, IMU, thresholds) is missing, malformed or invalid."""

    exit_code = 2


class UsageError(UuvgenError):
    """Bad command-line usage: an option value, an output path, a window, ..."""

    exit_code = 2


class ParameterError(UsageError):
    """A bad value of the named parameter(s) of a library call (an ``__init__``, ``fit`` or
    function argument, by its Python name): ``str()`` is ``"t_from: <detail>"``. The CLI
    maps the names to its flags (:meth:`renamed`), so the library never speaks of flags."""

    def __init__(self, parameter: str | tuple[str, ...], detail: str):
        self.parameters = (parameter,) if isinstance(parameter, str) else tuple(parameter)
        self.detail = detail
        super().__init__(f"{'/'.join(self.parameters)}: {detail}")

    def renamed(self, names: dict[str, str]) -> ParameterError:
        """The same error with its parameters renamed (to another call's names, or to CLI
        flags); names not in ``names`` stay."""
        return ParameterError(tuple(names.get(p, p) for p in self.parameters), self.detail)


class InputError(UuvgenError):
    """A data input (trial CSV, artefact content) cannot be used for the requested operation."""

    exit_code = 2


class ArtefactError(UuvgenError):
    """An HDF5 file is unreadable, not a uuvgen artefact, of an unknown format version, or
    breaks the artefact contract (a dataset of the wrong dtype, shape or length)."""

    exit_code = 3


class ResourceError(UuvgenError):
    """The operating system refused or ran out: no space left on the device, permission
    denied, a read-only file system, an I/O error, memory. The message names the file the
    user gave (an output, not its temporary)."""

    exit_code = 5


class Terminated(BaseException):
    """SIGTERM or SIGHUP arrived (the CLI turns them into this): unwinds like
    KeyboardInterrupt, so temporaries are removed. Exit code 128 + ``signum``."""

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum


# Signals the CLI caught (SIGINT, SIGTERM, SIGHUP). Its handler raises at once, but a raise
# can land where Python swallows it (a weakref callback, a __del__): nothing is published
# while one is pending (``uuvgen.io.publish``), whatever happened to the exception.
PENDING: list[int] = []
_SIGINT = 2


def raise_pending() -> None:
    """Raise KeyboardInterrupt / :class:`Terminated` for a signal caught and pending."""
    if PENDING:
        if PENDING[0] == _SIGINT:
            raise KeyboardInterrupt
        raise Terminated(PENDING[0])
