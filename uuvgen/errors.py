"""One exception hierarchy. The CLI maps each class to one line on stderr and an exit code."""

from __future__ import annotations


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
    """An HDF5 file is unreadable, not a uuvgen artefact, or of an unknown format version."""

    exit_code = 3
