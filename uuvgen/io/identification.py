"""The ``identification`` artefact (HDF5): what `uuvgen identify` fitted, and how well.

Layout (every dataset has a ``units`` attribute; SI, angles in rad)::

    /                      root attributes: format, format_version, kind = "identification",
                           uuvgen_version, created, command_line, and
                           trial              the source as named on the command line
                           window_start_s, window_end_s   the identification window (s)
                           seed, optimizer, polish
                           params_json        identified values, SI: {key: value}
                           identified_json    {key: true | reason kept from the prior}
                           stderr_json, spread_json       standard errors, elite spread (SI)
                           rmse_json          {channel: RMSE in SI}
                           stages_json        {channel: {global, polish, best}} (SI)
                           summary_json       the ``--json`` summary (display units)
                           notes_json         list of notes
                           vehicle_yaml       the vehicle file written
                           source_*           the trial's identity (path, sha256, ...)
    /<channel>/            channel = speed | yaw | roll | pitch; attributes ``signal``
                           (what was fitted), ``mode``, ``rmse``, ``params_json``
        t            (M,)  s          sample times fitted (the window, unit by unit)
        measured     (M,)  SI         the trial's signal (m/s; rad/s; rad; rad)
        model        (M,)  SI         the identified model, each unit from the trial's state
        residual     (M,)  SI         measured - model
        unit         (M,)  1          index of the unit of each sample
        units/start_s, end_s     (K,) s      each unit's onset and end
        units/target             (K,) SI     the unit's steady target
        units/initial_value      (K,) SI     the trial's state at the onset
        units/initial_rate       (K,) SI/s
        units/command            (K,) rad | m/s   the command held (NaN: not logged)
        units/speed              (K,) m/s    the speed setting on the unit
        units/turning            (K,) 1      roll: turning (1) or recovery (0) dynamics
        units/samples            (K,) 1      samples in the unit
        history/best, history/mean   (G,) SI    the global search's best and mean RMSE
                                                per generation
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from uuvgen.errors import ArtefactError
from uuvgen.identify.report import summary
from uuvgen.io.artefact import _decode, create_artefact, open_artefact, write_dataset
from uuvgen.model.params import SIGNALS

if TYPE_CHECKING:
    from uuvgen.identify.result import LaavFit

CHANNELS = ("speed", "yaw", "roll", "pitch")
#: the ``signal`` attribute of each channel's group
_SIGNAL = {"speed": "surge speed u", "yaw": "heading rate", "roll": "roll", "pitch": "pitch"}


def jsonable(o: Any) -> Any:
    """``o`` with NaN/inf as None, numpy scalars and arrays as numbers and lists, keys as
    strings: what ``json.dumps`` accepts and a reader can rely on."""
    if isinstance(o, dict):
        return {str(k): jsonable(v) for k, v in o.items()}
    if isinstance(o, list | tuple):
        return [jsonable(v) for v in o]
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    if isinstance(o, np.ndarray):
        return jsonable(o.tolist())
    return o


def dumps(o: Any) -> str:
    """JSON of ``o`` with NaN/inf as null and numpy scalars as numbers."""
    return json.dumps(jsonable(o), sort_keys=True)


def write_identification(path: str | os.PathLike, result: LaavFit, *, vehicle_yaml: str = "",
                         force: bool = False, attrs: dict[str, Any] | None = None) -> Path:
    """Write an identification's ``LaavFit`` (``LaavIdentifier.result_``) as an
    ``identification`` artefact, atomically."""
    s = result.settings
    root: dict[str, Any] = {
        "trial": result.trial_name,
        "window_start_s": float(result.window[0]),
        "window_end_s": float(result.window[1]),
        "seed": int(s["seed"]),
        "optimizer": s["optimizer"],
        "polish": bool(s["polish"]),
        "params_json": dumps(result.values),
        "identified_json": dumps(result.identified),
        "stderr_json": dumps(result.stderr),
        "spread_json": dumps(result.spread),
        "rmse_json": dumps(result.rmse),
        "stages_json": dumps(result.stages),
        "summary_json": dumps(summary(result)),
        "notes_json": dumps(result.notes),
        "vehicle_yaml": vehicle_yaml,
    }
    for key, value in (result.source or {}).items():
        root[f"source_{key}"] = value
    root.update(attrs or {})
    with create_artefact(path, "identification", root, force=force) as f:
        for ch in CHANNELS:
            fit = result.fits.get(ch)
            if fit is None:
                continue
            g = f.create_group(ch)
            si = SIGNALS[ch].si_unit
            g.attrs["signal"] = _SIGNAL[ch]
            g.attrs["mode"] = fit["mode"]
            g.attrs["rmse"] = float(result.rmse.get(ch, np.nan))
            g.attrs["params_json"] = dumps(fit["params"])
            write_dataset(g, "t", fit["t"], "s")
            write_dataset(g, "measured", fit["measured"], si)
            write_dataset(g, "model", fit["model"], si)
            write_dataset(g, "residual", fit["residual"], si)
            write_dataset(g, "unit", np.asarray(fit["unit"], np.int64), "1")
            u = fit["units"]
            gu = g.create_group("units")
            write_dataset(gu, "start_s", u["start_s"], "s")
            write_dataset(gu, "end_s", u["end_s"], "s")
            write_dataset(gu, "target", u["target"], si)
            write_dataset(gu, "initial_value", u["initial_value"], si)
            write_dataset(gu, "initial_rate", u["initial_rate"], f"{si}/s")
            write_dataset(gu, "command", u["command"], "m/s" if ch == "speed" else "rad")
            write_dataset(gu, "speed", u["speed"], "m/s")
            write_dataset(gu, "turning", np.asarray(u["turning"], np.int8), "1")
            write_dataset(gu, "samples", np.asarray(u["samples"], np.int64), "1")
            hist = result.history.get(ch)
            if hist:
                gh = g.create_group("history")
                for key in ("best", "mean"):
                    if key in hist:
                        write_dataset(gh, key, np.asarray(hist[key], float), si)
    return Path(path)


def read_identification(path: str | os.PathLike) -> dict[str, Any]:
    """Read an ``identification`` artefact: ``{"attrs": {...}, "<channel>": {...}}`` with
    the JSON attributes decoded (``params``, ``identified``, ``rmse``, ``summary``, ...)."""
    p = Path(path)
    out: dict[str, Any] = {}
    with open_artefact(p, "identification") as f:
        attrs = {k: _decode(v) for k, v in f.attrs.items()}
        for ch in CHANNELS:
            if ch not in f:
                continue
            g = f[ch]
            try:
                rec = {k: g[k][()] for k in ("t", "measured", "model", "residual", "unit")}
                rec["units"] = {k: g["units"][k][()] for k in g["units"]}
            except KeyError as exc:
                raise ArtefactError(f"{p}: /{ch} lacks a dataset ({exc})") from None
            rec["history"] = {k: g["history"][k][()] for k in g["history"]} \
                if "history" in g else {}
            rec["attrs"] = {k: _decode(v) for k, v in g.attrs.items()}
            out[ch] = rec
    for key in ("params", "identified", "stderr", "spread", "rmse", "stages", "summary",
                "notes"):
        text = attrs.get(f"{key}_json")
        if text is not None:
            try:
                attrs[key] = json.loads(text)
            except json.JSONDecodeError:
                raise ArtefactError(f"{p}: root attribute {key}_json is not JSON") from None
    out["attrs"] = attrs
    return out
