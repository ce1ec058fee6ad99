"""Naming the command-line option behind a library error.

Library errors speak of parameters and data ("unknown format 'kml'"); at the command
line the option that carried the value is what the user needs to fix. ``option(flag)``
prefixes a :class:`uuvgen.errors.UsageError` raised inside it with the flag::

    with option("--format"):
        spec = get_format(fmt)        # -> "--format: unknown format 'kml'; ..."

A :class:`uuvgen.errors.ParameterError` names its parameters; ``parameters(FLAGS)``
renames them to the flags that carried them (``t_from`` -> ``--from``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator


@contextlib.contextmanager
def option(flag: str) -> Iterator[None]:
    """Re-raise a ``UsageError`` from the block as ``"<flag>: <message>"`` (same class)."""
    from uuvgen.errors import UsageError

    try:
        yield
    except UsageError as exc:
        raise type(exc)(f"{flag}: {exc}") from None


#: the library's names of a time window's bounds -> the flags every command gives them
WINDOW_FLAGS = {"t0": "--from", "t1": "--to", "t_from": "--from", "t_to": "--to"}


@contextlib.contextmanager
def parameters(flags: dict[str, str] = WINDOW_FLAGS) -> Iterator[None]:
    """Re-raise a ``ParameterError`` from the block with its parameters renamed to
    ``flags`` (by default the window bounds)."""
    from uuvgen.errors import ParameterError

    try:
        yield
    except ParameterError as exc:
        raise exc.renamed(flags) from None
