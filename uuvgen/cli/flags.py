"""Naming the command-line option behind a library error.

Library errors speak of parameters and data: a :class:`uuvgen.errors.ParameterError` names
the parameter (``get_format("kml")`` -> ``format: unknown format 'kml'; ...``). At the
command line the option that carried the value is what the user needs to fix, so
``parameters(FLAGS)`` renames the parameters to the flags that carried them::

    with parameters({"format": "--format"}):
        spec = get_format(fmt)        # -> "--format: unknown format 'kml'; ..."
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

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
