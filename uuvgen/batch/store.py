"""Where a batch is written: a local directory, or any fsspec URL (``s3://bucket/runs``).

Every file appears whole or not at all. Locally through :mod:`uuvgen.io.publish` (a
temporary beside the output, published by link or rename); elsewhere the file is made in
a local temporary directory, uploaded under a temporary name beside its target and moved
onto it (on an object store the upload of one object is itself atomic).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import uuid
from collections.abc import Callable
from pathlib import Path
from typing import Any

from uuvgen.errors import ParameterError

CHUNK = 1 << 22


def _fsspec() -> Any:
    """fsspec (the ``batch`` extra), for an output that is a URL."""
    import importlib

    try:
        return importlib.import_module("fsspec")
    except ImportError:
        from uuvgen.errors import UsageError

        raise UsageError("an output URL needs fsspec: pip install 'uuvgen[batch]'") from None


def file_sha256(path: str | os.PathLike) -> str:
    """The sha256 of a local file (read into one reused buffer)."""
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


class Store:
    """A batch's output location. Picklable: workers open it from its URL."""

    def __init__(self, url: str | os.PathLike):
        text = os.fspath(url)
        self.url = text
        if "://" not in text or text.startswith("file://"):
            self.local: Path | None = Path(text[len("file://"):] if text.startswith("file://")
                                           else text)
            self.root = str(self.local)
        else:
            self.local = None
            self.root = text.rstrip("/")

    def __repr__(self) -> str:
        return f"Store({self.url!r})"

    # fsspec is imported lazily (a local batch never needs it)
    @property
    def fs(self) -> Any:
        return _fsspec().get_fs_token_paths(self.root)[0]

    def _remote(self, name: str) -> str:
        paths = _fsspec().get_fs_token_paths(self.root)[2]
        return f"{paths[0].rstrip('/')}/{name}"

    def check(self) -> None:
        """Refuse a local output whose parent is missing or that is not a directory."""
        if self.local is not None:
            if not self.local.parent.is_dir():
                raise ParameterError("output", f"{self.local}: directory {self.local.parent} "
                                               "does not exist")
            if self.local.exists() and not self.local.is_dir():
                raise ParameterError("output", f"{self.local}: is not a directory")

    def prepare(self) -> None:
        """Create the output directory (its parent must exist, for a local one)."""
        self.check()
        if self.local is not None:
            self.local.mkdir(exist_ok=True)
        else:
            self.fs.makedirs(self._remote("").rstrip("/"), exist_ok=True)

    def path(self, name: str) -> str:
        return str(self.local / name) if self.local is not None else self._remote(name)

    def exists(self, name: str) -> bool:
        if self.local is not None:
            return (self.local / name).is_file()
        return bool(self.fs.exists(self._remote(name)))

    def names(self) -> list[str]:
        if self.local is not None:
            return sorted(p.name for p in self.local.iterdir()) if self.local.is_dir() else []
        fs = self.fs
        try:
            return sorted(os.path.basename(p.rstrip("/")) for p in fs.ls(self._remote(""), detail=False))
        except FileNotFoundError:
            return []

    def sha256(self, name: str) -> str | None:
        """The checksum of ``name``, or None if it does not exist."""
        if self.local is not None:
            p = self.local / name
            return file_sha256(p) if p.is_file() else None
        fs, target = self.fs, self._remote(name)
        if not fs.exists(target):
            return None
        h = hashlib.sha256()
        with fs.open(target, "rb") as f:
            while chunk := f.read(CHUNK):
                h.update(chunk)
        return h.hexdigest()

    def read_bytes(self, name: str) -> bytes | None:
        if self.local is not None:
            p = self.local / name
            return p.read_bytes() if p.is_file() else None
        fs, target = self.fs, self._remote(name)
        return fs.cat_file(target) if fs.exists(target) else None

    def write_bytes(self, name: str, data: bytes) -> None:
        """Replace ``name`` with ``data``, atomically."""
        def write(tmp: Path) -> None:
            tmp.write_bytes(data)

        self.write_file(name, write)

    def write_file(self, name: str, writer: Callable[[Path], Any]) -> tuple[str, int]:
        """Make ``name`` with ``writer(path)`` (a local path it creates) and publish it,
        replacing an older one; returns (sha256, bytes) of what was published."""
        if self.local is not None:
            from uuvgen.io.publish import published_file

            with published_file(self.local / name, force=True) as tmp:
                os.unlink(tmp)  # the writer creates it
                writer(tmp)
                digest, size = file_sha256(tmp), os.path.getsize(tmp)
            return digest, size
        work = Path(tempfile.mkdtemp(prefix="uuvgen-batch-"))
        try:
            local = work / name
            writer(local)
            digest, size = file_sha256(local), os.path.getsize(local)
            fs, target = self.fs, self._remote(name)
            part = self._remote(f".{name}.{uuid.uuid4().hex[:8]}.part")
            fs.put_file(str(local), part)
            try:
                fs.mv(part, target)
            except BaseException:
                try:
                    fs.rm(part)
                finally:
                    raise
            return digest, size
        finally:
            shutil.rmtree(work, ignore_errors=True)

    def local_copy(self, name: str, work: Path) -> Path:
        """A local path holding ``name`` (the file itself for a local store)."""
        if self.local is not None:
            return self.local / name
        dest = work / name
        self.fs.get_file(self._remote(name), str(dest))
        return dest

    def sweep(self) -> None:
        """Remove temporaries of writers that are gone (a killed worker's)."""
        if self.local is not None:
            from uuvgen.io.publish import sweep

            sweep(self.local)
