"""The paper's Table 4 (thresholds, hit rates, RMSEs) and Table 5 (improvements) as rows of
text, and as Markdown, from an evaluation summary (``EvaluationResult.to_dict()``, or the
``summary`` an evaluation artefact stores).

A library user gets the same tables the CLI prints: ``render_markdown(result.to_dict())``;
``table4_rows``/``table5_rows`` give header and rows for any other renderer (the CLI's rich
tables).
"""

from __future__ import annotations

from typing import Any

from uuvgen.evaluate.metrics import PARAMETERS

Rows = tuple[list[str], list[list[str]]]


def _label(key: str) -> str:
    p = PARAMETERS[key]
    return f"{p.label} ({p.unit})"


def _num(x: float) -> str:
    return f"{x:.4g}" if abs(x) < 1e4 else f"{x:.0f}"


def table4_rows(summary: dict[str, Any]) -> Rows:
    """Header and rows of the Table 4 layout: parameter, threshold, then per candidate hit
    rate and RMSE (display units)."""
    cands = summary["candidates"]
    header = ["parameter", "threshold"]
    for c in cands:
        header += [f"{c['name']} hit rate", f"{c['name']} RMSE"]
    rows = []
    for key, m0 in cands[0]["metrics"].items():
        row = [_label(key), _num(m0["threshold"])]
        for c in cands:
            m = c["metrics"][key]
            row += [f"{100 * m['hit_rate']:.1f}%", _num(m["rmse"])]
        rows.append(row)
    return header, rows


def table5_rows(summary: dict[str, Any]) -> Rows:
    """Header and rows of the Table 5 layout, one block per (first, other) pair."""
    header = ["over", "category", "parameter", "reliability improvement", "accuracy improvement"]
    rows = []
    for imp in summary["improvement"]:
        for key, r in imp.items():
            if key in ("candidate", "over"):
                continue
            acc = "n/a" if r["accuracy"] is None else f"{100 * r['accuracy']:.1f}%"
            p = PARAMETERS[key]
            rows.append([imp["over"], p.category, p.label, f"{r['reliability_pp']:.1f} pp", acc])
    return header, rows


def caption(summary: dict[str, Any]) -> str:
    """What was scored: the reference, the window and the sample count."""
    w = summary["window_s"]
    return (f"reference {summary['reference']}, window [{w[0]:g}, {w[1]:g}] s, "
            f"{summary['samples']} samples")


def improved_candidate(summary: dict[str, Any]) -> str | None:
    """The candidate Table 5 is about (the first), or None with a single candidate."""
    return summary["improvement"][0]["candidate"] if summary["improvement"] else None


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def render_markdown(summary: dict[str, Any]) -> str:
    """Table 4 and (with two or more candidates) Table 5 as Markdown."""
    out = [f"Table 4: thresholds and results ({caption(summary)})", "",
           markdown_table(*table4_rows(summary))]
    first = improved_candidate(summary)
    if first is not None:
        out += ["", f"Table 5: improvement of {first}", "", markdown_table(*table5_rows(summary))]
    return "\n".join(out)
