"""Read YAML inputs into their models; every error is one line naming file, field, expectation."""

from __future__ import annotations

import os
import stat
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from uuvgen.config.limits import MAX_DEPTH, MAX_NODES, MAX_YAML_BYTES, SHOWN_CHARS, shown, shown_path
from uuvgen.errors import ConfigError, UuvgenError

M = TypeVar("M", bound=BaseModel)


def _loc(loc: tuple) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            text = str(part)
            if not text.isprintable() or len(text) > SHOWN_CHARS:
                text = shown(text)  # a key with a newline must not split the error line
            out += ("." if out else "") + text
    return out or "(top level)"


def format_validation_error(source: str, exc: ValidationError) -> str:
    """First error of a pydantic ValidationError as ``file: path.to[2].field: message (got x)``."""
    err = exc.errors(include_url=False)[0]
    loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith("function-")))
    msg = err["msg"]
    for prefix in ("Value error, ", "Assertion failed, "):
        if msg.startswith(prefix):
            msg = msg[len(prefix):]
    if err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "required key is missing"
    if not msg.isprintable():
        msg = msg.encode("unicode_escape").decode("ascii")
    got = err.get("input")
    tail = ""
    if err["type"] not in ("missing",) and not isinstance(got, dict | list) and got is not None:
        tail = f" (got {shown(got)})"
    more = len(exc.errors()) - 1
    extra = f" [+{more} more]" if more > 0 else ""
    return f"{source}: {_loc(loc)}: {msg}{tail}{extra}"


def read_bounded(path: str | Path, what: str, error: type[UuvgenError] = ConfigError,
                 limit: int = MAX_YAML_BYTES, pipes: bool = False) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, or ``error`` naming the file.

    Only regular files are read (and, with ``pipes``, a pipe or FIFO such as a shell's
    ``<(zcat log.csv.gz)``: it is opened without blocking and must deliver its first bytes
    within ``PIPE_WAIT_S``, so a FIFO nobody writes to is refused, not waited on for ever).
    A FIFO would otherwise block for ever, ``/dev/zero`` never
    ends, a directory or a ``/proc`` file is not an input. The file is checked with ``stat``
    before it is opened, opened without blocking, and checked again on the open descriptor
    (it may have been replaced in between); at most ``limit + 1`` bytes are read.
    """
    p = Path(path)
    name = shown_path(p)
    try:
        st = os.stat(p)
    except (FileNotFoundError, NotADirectoryError):
        raise error(f"{name}: no such file") from None
    except OSError as exc:  # name too long, a symlink loop, no permission, ...
        raise error(f"{name}: cannot read ({exc.strerror or exc})") from None
    except ValueError:  # a NUL in the name
        raise error(f"{name}: not a valid file name (it holds a NUL character)") from None
    fifo = pipes and stat.S_ISFIFO(st.st_mode)
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{name}: is a directory, expected {what}") from None
    if not (stat.S_ISREG(st.st_mode) or fifo):
        raise error(f"{name}: not a regular file ({_kind(st.st_mode)}), expected {what}")
    if not fifo:
        real = Path(os.path.realpath(p))
        if len(real.parts) > 1 and real.parts[1] in ("proc", "sys"):
            raise error(f"{name}: a /{real.parts[1]} file, expected {what}")
    if st.st_size > limit:
        raise error(f"{name}: {st.st_size / 2**20:.1f} MiB, larger than the "
                    f"{limit / 2**20:g} MiB accepted for {what}")
    flags = os.O_RDONLY | getattr(os, "O_CLOEXEC", 0) | os.O_NONBLOCK
    try:
        fd = os.open(p, flags)
    except OSError as exc:
        raise error(f"{name}: cannot read ({exc.strerror or exc})") from None
    try:
        mode = os.fstat(fd).st_mode
        if not (stat.S_ISREG(mode) or (fifo and stat.S_ISFIFO(mode))):
            raise error(f"{name}: not a regular file ({_kind(mode)}), expected {what}")
        if fifo:
            _await_writer(fd, name, what, error)
        chunks = []
        size = 0
        while size <= limit:
            chunk = os.read(fd, min(1 << 20, limit + 1 - size))
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise error(f"{name}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if size > limit:
        raise error(f"{name}: larger than the {limit / 2**20:g} MiB accepted for {what}")
    return b"".join(chunks)


#: how long a FIFO given as an input may take to deliver its first bytes, s
PIPE_WAIT_S = 5.0


def _await_writer(fd: int, name: str, what: str, error: type[UuvgenError]) -> None:
    """Wait up to ``PIPE_WAIT_S`` for the FIFO ``fd`` (opened non-blocking) to have data or
    to be closed by its writer, then make it blocking; refuse a FIFO nobody writes to."""
    import select

    poll = select.poll()
    poll.register(fd, select.POLLIN)
    if not poll.poll(int(PIPE_WAIT_S * 1000)):
        raise error(f"{name}: a FIFO that nothing was written to in {PIPE_WAIT_S:g} s, "
                    f"expected {what}")
    os.set_blocking(fd, True)


def _kind(mode: int) -> str:
    for test, kind in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return kind
    return "a special file"


class _Limit(Exception):
    def __init__(self, message: str, mark):
        super().__init__(message)
        self.mark = mark


def _loader_class():
    """A SafeLoader that refuses deep nesting, runaway alias expansion and duplicate keys."""
    import yaml

    class BoundedLoader(yaml.SafeLoader):
        def __init__(self, stream):
            super().__init__(stream)
            self._depth = 0
            self._meta: dict[int, tuple[int, int]] = {}   # id(node) -> (nodes, depth) expanded

        def compose_node(self, parent, index):
            event = self.peek_event()
            if isinstance(event, yaml.AliasEvent):
                node = super().compose_node(parent, index)
                if id(node) not in self._meta:
                    raise _Limit("an alias refers to the node that contains it", event.start_mark)
                return node
            self._depth += 1
            if self._depth > MAX_DEPTH:
                raise _Limit(f"nested deeper than {MAX_DEPTH} levels", event.start_mark)
            node = super().compose_node(parent, index)
            self._depth -= 1
            if isinstance(node, yaml.SequenceNode):
                children = node.value
            elif isinstance(node, yaml.MappingNode):
                children = [n for pair in node.value for n in pair]
            else:
                children = []
            meta = [self._meta[id(c)] for c in children]
            nodes = 1 + sum(m[0] for m in meta)
            depth = 1 + max((m[1] for m in meta), default=0)
            if nodes > MAX_NODES:
                raise _Limit(f"expands to more than {MAX_NODES:,} values (aliases repeat "
                             "nodes)", event.start_mark)
            if depth > MAX_DEPTH:
                raise _Limit(f"nested deeper than {MAX_DEPTH} levels (through aliases)",
                             event.start_mark)
            self._meta[id(node)] = (nodes, depth)
            return node

        def construct_mapping(self, node, deep=False):
            if isinstance(node, yaml.MappingNode):
                seen: dict[Any, Any] = {}
                for key_node, _ in node.value:
                    if key_node.tag == "tag:yaml.org,2002:merge":
                        continue
                    key = self.construct_object(key_node, deep=True)
                    try:
                        first = seen.setdefault(key, key_node.start_mark)
                    except TypeError:  # unhashable: PyYAML's own error follows
                        continue
                    if first is not key_node.start_mark:
                        raise _Limit(f"duplicate key {shown(key)} (first at line {first.line + 1})",
                                     key_node.start_mark)
            return super().construct_mapping(node, deep=deep)

    return BoundedLoader


def read_yaml(path: str | Path) -> tuple[dict, str]:
    """Return (mapping, verbatim text) of a YAML file, or raise ConfigError."""
    import yaml

    p = Path(path)
    name = shown_path(p)
    raw = read_bounded(p, "a YAML file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{name}: not a UTF-8 text file (byte {exc.start})") from None
    text = text.replace("\r\n", "\n").replace("\r", "\n")  # as text-mode reading did
    try:
        loader = _loader_class()(text)   # the reader refuses control characters here
    except yaml.YAMLError as exc:
        raise ConfigError(f"{name}: not YAML text ({shown(str(exc))})") from None
    try:
        data = loader.get_single_data()
    except _Limit as exc:
        where = f"line {exc.mark.line + 1}, column {exc.mark.column + 1}: " if exc.mark else ""
        raise ConfigError(f"{name}: {where}{exc}") from None
    except RecursionError:  # not expected below MAX_DEPTH; never a traceback
        raise ConfigError(f"{name}: nested too deeply") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"{name}: {where}YAML syntax error: {problem}") from None
    except (ValueError, TypeError, KeyError, OverflowError) as exc:  # a tag: !!float 5 m
        raise ConfigError(f"{name}: a value does not read as its YAML tag says "
                          f"({shown(str(exc))})") from None
    finally:
        loader.dispose()
    if not isinstance(data, dict):
        raise ConfigError(f"{name}: (top level): expected a mapping of keys, got {type(data).__name__}")
    return data, text


def validate(model: type[M], data: dict, source: str) -> M:
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(source, exc)) from None


def load(model: type[M], path: str | Path) -> tuple[M, str]:
    """Load and validate ``path`` as ``model``; returns (model, YAML text)."""
    data, text = read_yaml(path)
    return validate(model, data, str(path)), text
