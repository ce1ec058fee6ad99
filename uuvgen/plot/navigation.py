"""The navigation figure of a ``uuvgen navigate`` output: the estimate's errors against the
truth with the filter's own 3-sigma envelopes, per state, and the NEES over time.

Panels (a)-(c) position error north, east, down (m); (d)-(f) velocity error (m/s); (g)-(i)
attitude error phi north, east, down (deg; phi_D is minus the heading error); (j) the NEES of
the 9 navigation states with its single-epoch 95 % chi-square bounds. Without truth in the
input (no ``/navigation/errors``), the envelopes alone are drawn. A consistent filter keeps
each error inside its envelope about 99.7 % of the time.
"""

from __future__ import annotations

import os

import numpy as np

from uuvgen.plot import style
from uuvgen.units import RAD2DEG

PANELS = (("north position", "m", 6, 1.0), ("east position", "m", 7, 1.0),
          ("down position", "m", 8, 1.0), ("north velocity", "m/s", 3, 1.0),
          ("east velocity", "m/s", 4, 1.0), ("down velocity", "m/s", 5, 1.0),
          ("attitude phi_N", "deg", 0, RAD2DEG), ("attitude phi_E", "deg", 1, RAD2DEG),
          ("attitude phi_D", "deg", 2, RAD2DEG))
LETTERS = "abcdefghij"


def read_navigation(path: str | os.PathLike) -> dict:
    """The /navigation group's arrays (errors and nees only when the input had truth)."""
    import h5py

    from uuvgen.io.artefact import open_artefact

    out: dict = {}
    with open_artefact(path, "trajectory") as f:
        if "navigation" not in f or not isinstance(f["navigation"], h5py.Group):
            return out
        g = f["navigation"]
        for k in ("epoch_t", "sigma", "errors", "nees"):
            if k in g:
                out[k] = np.asarray(g[k][()])
    return out


def plot_navigation(path: str | os.PathLike, out: str | os.PathLike, *, title: str | None = None,
                    fmt: str | None = None, dpi: int = 110) -> None:
    from scipy.stats import chi2

    from uuvgen.plot.trajectory import _pyplot, thin

    nav = read_navigation(path)
    plt = _pyplot()
    fig, axes = plt.subplots(4, 3, figsize=(12, 11), layout="constrained")
    t = nav["epoch_t"]
    handles = {}
    for i, (name, unit, col, scale) in enumerate(PANELS):
        ax = axes.flat[i]
        s = 3.0 * nav["sigma"][:, col] * scale
        tt, hi = thin(t, s)
        handles["3-sigma envelope"] = ax.fill_between(tt, -hi, hi, **style.BAND)
        if "errors" in nav:
            te, e = thin(t, nav["errors"][:, col] * scale, envelope=True)
            (handles["estimate minus truth"],) = ax.plot(te, e, color=style.BLUE, lw=0.8)
        ax.set_title(f"({LETTERS[i]}) {name} error", fontsize=9, loc="left")
        ax.set_ylabel(unit)
    ax = axes.flat[9]
    if "nees" in nav:
        tn, n = thin(t, nav["nees"], envelope=True)
        (handles["NEES (9 states)"],) = ax.plot(tn, n, color=style.VERMILLION, lw=0.6)
        lo, hi = chi2.ppf([0.025, 0.975], 9)
        handles["95 % bounds"] = ax.axhline(hi, color="0.3", ls="--", lw=0.8)
        ax.axhline(lo, color="0.3", ls="--", lw=0.8)
        ax.set_yscale("log")
    ax.set_title(f"({LETTERS[9]}) NEES", fontsize=9, loc="left")
    ax.set_ylabel("1")
    for a in axes.flat[10:]:
        a.set_visible(False)
    for a in axes.flat[:10]:
        a.set_xlabel("t (s)")
    fig.suptitle(title or "navigation errors and the filter's 3-sigma envelopes", fontsize=11)
    style.figure_legend(fig, list(handles.values()), list(handles))
    style.save(fig, out, fmt, dpi)
    plt.close(fig)
