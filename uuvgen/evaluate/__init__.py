"""Score trajectories against a reference, as the paper's Section 5.2 does (Tables 4 and 5).

``evaluate(reference, candidates, ...)`` aligns every candidate onto the reference's samples
inside the window (``align``), computes the per-sample errors, hit rates and RMSEs
(``metrics``) and, with two or more candidates, the improvement of the first over each of
the others. Estimator-free and pure: trajectories in, an ``EvaluationResult`` out;
``tables`` renders its summary as the paper's Tables 4 and 5.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.data import Trajectory
from uuvgen.errors import InputError, UsageError
from uuvgen.evaluate import align, metrics
from uuvgen.evaluate.metrics import PARAMETERS, RATES, SI_UNITS, TABLE4, Improvement, Score
from uuvgen.evaluate.thresholds import DEFAULT, Thresholds

__all__ = ["EvaluationResult", "Thresholds", "evaluate"]


@dataclass
class EvaluationResult:
    """Everything ``evaluate`` found. Errors and RMSEs are SI; ``to_dict`` shows display units."""

    names: list[str]
    parameters: tuple[str, ...]
    window: tuple[float, float]
    t: np.ndarray                                   # reference times scored
    thresholds: Thresholds
    errors: list[dict[str, np.ndarray]]             # per candidate: parameter -> (N,) SI
    scores: list[dict[str, Score]]                  # per candidate
    improvement: list[tuple[str, str, dict[str, Improvement]]]   # (first, other, rows)
    notes: list[str] = field(default_factory=list)
    reference_source: str | None = None
    sources: list[str | None] = field(default_factory=list)

    @property
    def samples(self) -> int:
        return int(len(self.t))

    def below(self, share: float) -> list[tuple[str, str, float]]:
        """(candidate, parameter, hit rate) of every hit rate below ``share``."""
        return [(n, k, s.hit_rate) for n, sc in zip(self.names, self.scores, strict=True)
                for k, s in sc.items() if s.hit_rate < share]

    def error_arrays(self) -> dict[str, tuple[str, np.ndarray]]:
        """parameter -> (SI units, errors (N, n_candidates)) for the evaluation artefact."""
        return {k: (SI_UNITS[k], np.column_stack([e[k] for e in self.errors]))
                for k in self.parameters}

    def to_dict(self) -> dict[str, Any]:
        """The JSON summary (the layout in docs/guide/evaluate.md, "Output"): display units, hit rates as shares."""

        def metric(key: str, s: Score) -> dict[str, Any]:
            p = PARAMETERS[key]
            return {"units": p.unit, "threshold": self.thresholds.band(key) * p.scale,
                    "hit_rate": s.hit_rate, "rmse": s.rmse * p.scale}

        cands = []
        for i, name in enumerate(self.names):
            src = self.sources[i] if i < len(self.sources) else None
            cands.append({"name": name, "file": src,
                          "metrics": {k: metric(k, s) for k, s in self.scores[i].items()}})
        imp = []
        for first, other, rows in self.improvement:
            entry: dict[str, Any] = {"candidate": first, "over": other}
            for k, r in rows.items():
                entry[k] = {"reliability_pp": r.reliability_pp, "accuracy": r.accuracy}
            imp.append(entry)
        return {
            "reference": self.reference_source,
            "window_s": [self.window[0], self.window[1]],
            "samples": self.samples,
            "candidates": cands,
            "improvement": imp,
            "notes": list(self.notes),
        }

    def to_json(self, indent: int | None = 2) -> str:
        return json.dumps(self.to_dict(), indent=indent)

    def to_markdown(self) -> str:
        """Tables 4 and 5 as Markdown (``uuvgen.evaluate.tables``)."""
        from uuvgen.evaluate.tables import render_markdown

        return render_markdown(self.to_dict())


def _rates_of(traj: Trajectory, label: str, notes: list[str]) -> np.ndarray:
    if traj.nav.rate_b is not None:
        return traj.nav.rate_b
    notes.append(f"{label} has no body rates: derived from its attitude (Euler-rate relation)")
    return align.rates_from_attitude(traj.nav.t, traj.nav.att)


def evaluate(
    reference: Trajectory,
    candidates: list[Trajectory],
    names: list[str] | None = None,
    window: tuple[float | None, float | None] | None = None,
    thresholds: Thresholds | None = None,
    rates: bool = False,
    *,
    reference_source: str | None = None,
    sources: list[str | None] | None = None,
) -> EvaluationResult:
    """Score ``candidates`` against ``reference`` over ``window`` = (t0, t1) in seconds.

    ``names`` default to ``candidate1``, ``candidate2``, ...; ``thresholds`` to Table 4's;
    ``rates`` adds roll, pitch and yaw rate. ``reference_source`` and ``sources`` are the
    labels (file names) carried into the JSON summary.
    """
    if not candidates:
        raise UsageError("evaluate needs at least one candidate")
    names = list(names) if names is not None else [f"candidate{i + 1}"
                                                   for i in range(len(candidates))]
    if len(names) != len(candidates):
        raise UsageError(f"{len(names)} names for {len(candidates)} candidates")
    if len(set(names)) != len(names):
        raise UsageError(f"candidate names must be unique (got {', '.join(names)})")
    thresholds = thresholds or DEFAULT
    ref_label = reference_source or "reference"
    labels = [s or n for s, n in zip(sources or [None] * len(names), names, strict=True)]
    reference.nav.check_times(ref_label)
    for c, label in zip(candidates, labels, strict=True):
        c.nav.check_times(label)

    t0, t1 = window if window is not None else (None, None)
    w = align.window(reference.nav.t, [c.nav.t for c in candidates], labels, t0, t1)
    notes: list[str] = []
    parameters = TABLE4 + (RATES if rates else ())

    ref_rates = _rates_of(reference, f"reference {ref_label}", notes) if rates else None
    ref = align.take(reference.nav, w, ref_rates, what=f"reference {ref_label}")
    errors, scores = [], []
    for c, label in zip(candidates, labels, strict=True):
        c_rates = _rates_of(c, f"candidate {label}", notes) if rates else None
        cand = align.resample(c.nav, ref.t, c_rates)
        e = metrics.errors(ref, cand, parameters)
        for key, err in e.items():
            if not np.all(np.isfinite(err)):
                raise InputError(f"{label} vs {ref_label}: {key} errors are not finite "
                                 "(NaN or inf in a trajectory inside the window)")
        errors.append(e)
        scores.append(metrics.score(e, thresholds))
    improvement = [(names[0], names[i], metrics.improvement(scores[0], scores[i]))
                   for i in range(1, len(names))]
    return EvaluationResult(
        names=names, parameters=parameters, window=w, t=ref.t, thresholds=thresholds,
        errors=errors, scores=scores, improvement=improvement, notes=notes,
        reference_source=reference_source, sources=list(sources or [None] * len(names)),
    )
