"""The paper's Figure 7: the identified model against the trial, per channel (speed, yaw
rate, roll, pitch), each unit simulated from the trial's state at its start.

matplotlib is imported inside the functions, with the non-interactive Agg backend.
``plot_artefact`` is the hook ``uuvgen plot`` calls for an ``identification`` artefact.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from uuvgen.plot import style
from uuvgen.units import RAD2DEG

_DEG = RAD2DEG
PANELS = (("speed", "surge speed", "m/s", 1.0), ("yaw", "yaw (heading) rate", "deg/s", _DEG),
          ("roll", "roll", "deg", _DEG), ("pitch", "pitch", "deg", _DEG))


_SHORT = {"speed": "speed", "yaw": "yaw rate", "roll": "roll", "pitch": "pitch"}


def plot_fits(fits: dict[str, dict[str, Any]], path: str | os.PathLike, *,
              rmse: dict[str, float] | None = None, title: str | None = None,
              fmt: str | None = None, dpi: int = 110) -> Path:
    """Draw Figure 7 from per-channel fit records (``LaavIdentifier.fits_`` or the
    channels of ``read_identification``): the trial's signal (grey) and the fitted model
    (colour, one line per unit so the restarts from the trial's state show), unit onsets
    as faint vertical lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    chans = [p for p in PANELS if p[0] in fits]
    fig, axes = plt.subplots(len(chans) or 1, 1, figsize=(11, 2.3 * max(len(chans), 1) + 0.6),
                             sharex=True, constrained_layout=True, squeeze=False)
    for ax, (ch, label, unit, scale) in zip(axes[:, 0], chans, strict=False):
        rec = fits[ch]
        t = np.asarray(rec["t"], float)
        y = np.asarray(rec["measured"], float) * scale
        m = np.asarray(rec["model"], float) * scale
        unit_of = np.asarray(rec["unit"], int)
        ax.plot(t, y, color="0.45", lw=1.6, label="trial")
        cuts = np.flatnonzero(np.diff(unit_of)) + 1
        first = True
        for a, b in zip(np.r_[0, cuts], np.r_[cuts, len(t)], strict=True):
            ax.plot(t[a:b], m[a:b], color=style.BLUE, lw=0.9, label="model" if first else None)
            first = False
        for s in np.asarray(rec["units"]["start_s"], float)[1:]:
            ax.axvline(s, color="k", lw=0.3, alpha=0.25)
        text = f"{label} ({unit})"
        if rmse and ch in rmse and np.isfinite(rmse[ch]):
            text += f"   RMSE {rmse[ch] * scale:.3g} {unit}"
        ax.set_ylabel(f"{_SHORT[ch]} ({unit})")
        ax.set_title(text, loc="left", fontsize=9)
        ax.grid(alpha=0.3)
    for n, ax in enumerate(axes[:, 0]):
        ax.set_title(f"({chr(ord('a') + n)}) " + ax.get_title(loc="left"), loc="left",
                     fontsize=9)
    axes[-1, 0].set_xlabel("time (s)")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    from matplotlib.lines import Line2D

    style.figure_legend(fig, handles + [Line2D([], [], color="k", lw=0.3, alpha=0.4)],
                        labels + ["unit onset"])
    if title:
        fig.suptitle(title, fontsize=10)
    try:
        return style.save(fig, path, fmt, dpi)
    finally:
        plt.close(fig)


def plot_artefact(path: str | os.PathLike, out: str | os.PathLike, *, fmt: str | None = None,
                  dpi: int = 110, title: str | None = None) -> Path:
    """Figure 7 of an ``identification`` artefact (the ``uuvgen plot`` hook)."""
    from uuvgen.io.identification import CHANNELS, read_identification

    data = read_identification(path)
    fits = {ch: data[ch] for ch in CHANNELS if ch in data}
    if not fits:
        from uuvgen.errors import InputError

        raise InputError(f"{path}: the identification report holds no channel fits to draw")
    rmse = data["attrs"].get("rmse") or {}
    attrs = data["attrs"]
    name = title or (f"{attrs.get('trial', Path(path).stem)}: identified LAAV model, window "
                     f"{attrs.get('window_start_s', 0):g}..{attrs.get('window_end_s', 0):g} s")
    return plot_fits(fits, out, rmse=rmse, title=name, fmt=fmt, dpi=dpi)
