"""Naming the command-line option behind a library error.

Library errors speak of parameters and data ("unknown format 'kml'"); at the command
line the option that carried the value is what the user needs to fix. ``option(flag)``
prefixes a :class:`uuvgen.errors.UsageError` raised inside it with the flag::

    with option("--format"):
        spec = get_format(fmt)        # -> "--format: unknown format 'kml'; ..."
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
