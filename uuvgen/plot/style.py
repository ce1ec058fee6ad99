"""What every figure shares: a fixed colour-blind-safe palette and drawing order, the
figure-level legend outside the panels, and the one place a figure is saved.

Colours are Okabe and Ito's palette (distinguishable with every common colour-vision
deficiency, and in grey scale by lightness): the reference is black, LAAV blue, the
PSINS-style baseline vermillion, further candidates orange, bluish green, reddish purple,
sky blue. The order is fixed: reference, LAAV, PSINS, then the others as given, in the
legend and in drawing: the reference first (black, a little wider, at the bottom), then
LAAV, then PSINS, the candidates transparent so that a line drawn later never hides one
drawn before it.
"""

from __future__ import annotations

import os
from pathlib import Path

REFERENCE = "#000000"
BLUE, VERMILLION, ORANGE, GREEN, PURPLE, SKY, YELLOW = (
    "#0072B2", "#D55E00", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#F0E442")
NAMED = {"laav": BLUE, "psins": VERMILLION}
OTHERS = (ORANGE, GREEN, PURPLE, SKY)
AXES3 = (BLUE, ORANGE, GREEN)        # x / y / z (or roll / pitch / heading) components
CANDIDATE_ALPHA = (0.85, 0.7)      # the first candidate drawn, the later ones
BAND = dict(color="0.82", alpha=0.8, lw=0)
REFERENCE_Z, FIRST_CANDIDATE_Z = 2, 3
REFERENCE_LW = 1.4


def _key(name: str) -> str:
    n = str(name).lower()
    return next((k for k in NAMED if k in n), n)


def candidate_style(names: list[str]) -> list[dict]:
    """Per candidate (in the given order): colour, z-order and alpha. LAAV and PSINS keep
    their colours whatever their position; the reference is below both, LAAV below PSINS
    (drawn in the legend's order, each later line more transparent)."""
    rank = {"laav": 0, "psins": 1}
    order = sorted(range(len(names)), key=lambda i: (rank.get(_key(names[i]), 2), i))
    others = iter(OTHERS * (1 + len(names) // len(OTHERS)))
    out: list[dict] = [{}] * len(names)
    for pos, i in enumerate(order):
        colour = NAMED.get(_key(names[i])) or next(others)
        out[i] = {"color": colour, "zorder": FIRST_CANDIDATE_Z + 0.1 * pos,
                  "alpha": CANDIDATE_ALPHA[min(pos, 1)]}
    return out


def legend_order(names: list[str]) -> list[int]:
    """Indices of ``names`` in the legend's order (LAAV, PSINS, then the rest)."""
    rank = {"laav": 0, "psins": 1}
    return sorted(range(len(names)), key=lambda i: (rank.get(_key(names[i]), 2), i))


def figure_legend(fig, handles, labels, ncols: int | None = None):
    """One legend for the whole figure, below the panels (outside every axes, so it covers
    no data, and clear of the title); needs the constrained layout."""
    return fig.legend(handles, labels, loc="outside lower center",
                      ncols=ncols or min(len(labels), 6), fontsize=8, frameon=False)


def save(fig, path: str | os.PathLike, fmt: str | None, dpi: int) -> Path:
    """Save ``fig`` (the one place figures are written; tests look at the figure here)."""
    p = Path(path)
    fig.savefig(p, format=fmt or (p.suffix.lstrip(".") or "png"), dpi=dpi)
    return p
