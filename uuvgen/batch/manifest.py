"""The batch manifest, ``manifest.json``: the study and one record per run.

Written by the client alone (workers return their records to it), always whole: each
version replaces the last atomically (:class:`uuvgen.batch.store.Store`). It lists every
planned run from the start (status ``pending``), so a manifest is complete at any moment;
a run becomes ``done`` (with its wall time, byte count and the sha256 of its file) or
``failed`` (with the error). ``--resume`` skips a ``done`` run whose file is there with
that checksum and redoes every other.

Format (``format: uuvgen-batch-manifest``, ``version: 1``)::

    {"format": ..., "version": 1, "study": {"name", "source", "sha256", "text"},
     "seeds": "derived", "base_seed": 7, "missions": [...], "truths": [...],
     "updated": "2026-12-15T12:00:00Z", "counts": {"done": 3, "pending": 17, "failed": 0},
     "runs": [{"run": 0, "file": "run-000000.h5", "mission": 0, "index": 0, "truth": 0,
               "seed": 123, "imu": "tactical.yaml", "draws": {...}, "status": "done",
               "wall_s": 0.41, "cpu_s": 0.25, "bytes": 107545712, "sha256": "...", "worker": "...",
               "error": null}, ...]}
"""

from __future__ import annotations

import datetime as _dt
import json
import time
from typing import Any

from uuvgen.batch.planner import MANIFEST, Plan
from uuvgen.batch.store import Store
from uuvgen.errors import InputError

FORMAT = "uuvgen-batch-manifest"
VERSION = 1
STATUSES = ("pending", "done", "failed")
SAVE_SHARE = 0.05   # of the client's time at most spent rewriting the manifest


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


class Manifest:
    """The manifest in memory; :meth:`save` publishes it (throttled by :meth:`maybe_save`)."""

    def __init__(self, store: Store, doc: dict[str, Any]):
        self.store = store
        self.doc = doc
        self.by_id = {r["run"]: r for r in doc["runs"]}
        self._saved = 0.0
        self._cost = 0.0

    @classmethod
    def new(cls, store: Store, plan: Plan) -> Manifest:
        doc = {
            "format": FORMAT, "version": VERSION,
            "study": {"name": plan.study.name, "source": plan.source, "sha256": plan.sha256,
                      "text": plan.text},
            "seeds": plan.study.seeds, "base_seed": plan.study.seed, "model": plan.study.model,
            "missions": plan.missions,
            "truths": [{"truth": t.index, "mission": t.mission, "draws": t.draws,
                        "runs": sum(1 for r in plan.runs if r.truth == t.index)}
                       for t in plan.truths],
            "updated": _now(), "counts": {},
            "runs": [{"run": r.run, "file": r.name, "mission": r.mission, "index": r.index,
                      "truth": r.truth, "seed": r.seed, "imu": r.imu_file, "draws": r.draws,
                      "status": "pending", "wall_s": None, "cpu_s": None, "bytes": None,
                      "sha256": None,
                      "worker": None, "error": None} for r in plan.runs],
        }
        return cls(store, doc)

    @classmethod
    def read(cls, store: Store) -> Manifest | None:
        """The manifest in ``store``, or None when there is none."""
        raw = store.read_bytes(MANIFEST)
        if raw is None:
            return None
        where = store.path(MANIFEST)
        try:
            doc = json.loads(raw)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise InputError(f"{where}: not a batch manifest (not JSON: {exc})") from None
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise InputError(f"{where}: not a batch manifest (format is not {FORMAT!r})")
        if doc.get("version") != VERSION:
            raise InputError(f"{where}: manifest version {doc.get('version')!r}; this uuvgen "
                             f"reads version {VERSION}")
        runs = doc.get("runs")
        if not isinstance(runs, list) or not all(
                isinstance(r, dict) and isinstance(r.get("run"), int) and r.get("status") in STATUSES
                for r in runs):
            raise InputError(f"{where}: not a batch manifest (runs malformed)")
        return cls(store, doc)

    # ---- records ----------------------------------------------------------------------
    def record(self, run: int, **fields: Any) -> None:
        self.by_id[run].update(fields)

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(STATUSES, 0)
        for r in self.doc["runs"]:
            out[r["status"]] += 1
        return out

    def runs(self) -> list[dict[str, Any]]:
        return list(self.doc["runs"])

    # ---- publishing -------------------------------------------------------------------
    def save(self) -> None:
        self.doc["updated"] = _now()
        self.doc["counts"] = self.counts()
        data = json.dumps(self.doc, indent=1, allow_nan=False, default=str).encode()
        t0 = time.monotonic()
        self.store.write_bytes(MANIFEST, data + b"\n")
        self._saved = time.monotonic()
        self._cost = self._saved - t0

    def maybe_save(self, every_s: float = 2.0) -> None:
        """Save when the last save is older than ``every_s``, or sooner while saving is
        cheap: at most every ``SAVE_SHARE`` of the time goes to it (a small manifest is
        saved after every run). A kill loses at most that much bookkeeping: those runs are
        redone on resume."""
        if time.monotonic() - self._saved >= min(every_s, self._cost / SAVE_SHARE):
            self.save()
