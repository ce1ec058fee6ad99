"""What an identification produces for people and for ``generate``: the vehicle document
(YAML-ready, quantities with units) and its file text, the identified Table 2, the JSON
summary and the comparison of two fits. Everything reads a ``LaavFit`` and the parameter
table (``uuvgen.model.params``).

The vehicle document holds no time stamp, so the same trial, window and seed give a
byte-identical vehicle file; the report artefact records when it was made.
"""

from __future__ import annotations

import math
from typing import Any

from uuvgen.identify.result import LaavFit
from uuvgen.model.params import BY_KEY, PARAMETERS, SIGNALS

#: two optimisers' RMSE within this relative difference are a tie
TIE_RTOL = 1e-6


def _q(x: float, unit: str, digits: int = 6) -> str:
    return f"{float(x):.{digits}g} {unit}"


def _finite(x: float) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def _display(key: str, value: float) -> tuple[float, str]:
    p = BY_KEY[key]
    return p.display(value), p.unit


def _provenance(fit: LaavFit, version: str) -> dict[str, Any]:
    t0, t1 = fit.window
    rmse = {}
    for ch in ("speed", "yaw", "roll", "pitch"):
        if ch in fit.rmse:
            sig = SIGNALS[ch]
            rmse["yaw_rate" if ch == "yaw" else ch] = _q(fit.rmse[ch] * sig.factor, sig.unit, 4)
    source = fit.source or {}
    s = fit.settings
    prov: dict[str, Any] = {
        "tool": f"uuvgen {version} identify".strip(),
        "method": (("DIGA (Lin et al. 2026, Sec. 3.2, Table 1)" if s["optimizer"] == "diga"
                    else "scipy differential_evolution")
                   + (" + scipy least_squares polish" if s["polish"] else "")),
        "trial": str(source.get("path", fit.trial_name)),
    }
    if "sha256" in source:
        prov["trial_sha256"] = str(source["sha256"])
    prov.update({
        "window": [_q(t0, "s", 9), _q(t1, "s", 9)],
        "seed": int(s["seed"]),
        "population": int(s["population"]), "generations": int(s["generations"]),
        "commands": {k: ("logged" if v else "not logged") for k, v in fit.commands_used.items()},
        "fit_rmse": rmse,
        "identified": [k for k, v in fit.identified.items() if v is True],
        "kept_from_prior": {k: v for k, v in fit.identified.items() if v is not True},
        "prior": str(fit.prior_name),
        "notes": list(fit.notes),
    })
    return prov


def vehicle_document(fit: LaavFit, version: str = "") -> dict[str, Any]:
    """The vehicle file of a fit as a dict (``Vehicle`` schema), with its provenance."""
    prov = _provenance(fit, version)
    t0, t1 = fit.window
    name = prov["trial"].rsplit("/", 1)[-1].rsplit(".", 1)[0]
    doc = fit.params.to_vehicle_doc(
        name=f"{name}-identified",
        description=(f"LAAV parameters identified by uuvgen identify from {prov['trial']}, "
                     f"window {t0:g}..{t1:g} s (seed {int(fit.settings['seed'])})."))
    doc["provenance"] = prov
    return doc


def vehicle_yaml(vehicle: dict[str, Any], fit: LaavFit, trial: str) -> str:
    """The vehicle file's text: a header naming the trial and window, then ``vehicle``."""
    import yaml

    t0, t1 = fit.window
    head = (f"# LAAV vehicle identified by `uuvgen identify` from {trial}, window "
            f"{t0:g}..{t1:g} s.\n"
            "# Gains are per radian of command; values kept from the prior are listed in\n"
            "# provenance.kept_from_prior. Use: uuvgen generate plan.yaml --vehicle "
            "<this file>\n")
    return head + yaml.safe_dump(vehicle, sort_keys=False, allow_unicode=True, width=100)


def table2_rows(fit: LaavFit) -> list[dict[str, Any]]:
    """The identified Table 2 (and the terms beyond it) in display units."""
    rows = []
    for p in PARAMETERS:
        if not (p.in_table2 or (p.kind == "kinematic" and p.key in fit.values)):
            continue
        value = fit.values[p.key]
        se = fit.stderr.get(p.key)
        status = fit.identified.get(p.key, "kept from the prior")
        rows.append({
            "key": p.key, "symbol": p.symbol, "meaning": p.meaning,
            "value": p.display(value), "unit": p.unit,
            "stderr": None if se is None or not math.isfinite(se) else p.display(se),
            "identified": status is True,
            "note": "" if status is True else str(status),
        })
    return rows


def summary(fit: LaavFit) -> dict[str, Any]:
    """The JSON summary: window, Table 2 rows, RMSE per channel (display units) and the
    optimiser's stages, notes."""
    rmse = {}
    stages = {}
    for ch, value in fit.rmse.items():
        sig = SIGNALS[ch]
        rmse[ch] = {"value": value * sig.factor, "units": sig.unit}
        st = fit.stages.get(ch, {})
        stages[ch] = {k: (v * sig.factor if isinstance(v, float) and not isinstance(v, bool)
                          else v) for k, v in st.items()}
    p = fit.values
    s = fit.settings
    return {
        "trial": fit.trial_name,
        "window_s": [float(fit.window[0]), float(fit.window[1])],
        "seed": int(s["seed"]),
        "optimizer": s["optimizer"],
        "polish": bool(s["polish"]),
        "commands": dict(fit.commands_used),
        "table2": table2_rows(fit),
        "gain_reference_speed_mps": {"yaw": _finite(p["yaw_gain_reference_speed"]),
                                     "pitch": _finite(p["pitch_gain_reference_speed"])},
        "gain_reference_command_rad": {
            "yaw": _finite(p.get("yaw_gain_reference_command", math.nan)),
            "pitch": _finite(p.get("pitch_gain_reference_command", math.nan))},
        "rmse": rmse,
        "stages": stages,
        "notes": list(fit.notes),
    }


def compare(a: LaavFit, b: LaavFit) -> dict[str, dict[str, Any]]:
    """Per channel, each fit's RMSE (SI) global (``<optimizer>``), polished
    (``<optimizer>+polish``) and final (``<optimizer> final``), and which of the global and
    polished values is lowest (``lowest``; ``"tie: a, b"`` within ``TIE_RTOL``)."""
    out: dict[str, dict[str, Any]] = {}
    for fit in (a, b):
        for ch, st in fit.stages.items():
            row = out.setdefault(ch, {})
            row[fit.optimizer] = st.get("global")
            if "polish" in st:
                row[f"{fit.optimizer}+polish"] = st["polish"]
            if "final" in st:
                row[f"{fit.optimizer} final"] = st["final"]
    for row in out.values():
        vals = {k: v for k, v in row.items() if v is not None and not k.endswith("final")}
        if not vals:
            row["lowest"] = None
            continue
        best = min(vals.values())
        tied = sorted(k for k, v in vals.items() if v <= best * (1 + TIE_RTOL))
        row["lowest"] = tied[0] if len(tied) == 1 else "tie: " + ", ".join(tied)
    return out
