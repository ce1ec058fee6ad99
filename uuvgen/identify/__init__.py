"""Identification of the LAAV parameters from a trial (Lin et al. 2026, Sec. 3.2).

``LaavIdentifier(...).fit(trajectory, segments=None)`` segments the trial window (unless
segments are given), fits each channel over its spans with DIGA (``diga``), optionally
polishes with least squares, and returns the vehicle (``vehicle_``, a ``Vehicle``-valid
dict) and the ``LaavFit`` (``result_``) that ``report`` renders.

Modules: ``signals`` (window, time checks, the channels' signals, command switches),
``spans`` (each channel's spans), ``objectives`` (the per-channel simulations, vectorised
over a population), ``fit`` (one channel's solve), ``channels`` (what each channel
identifies), ``estimator`` (the orchestration), ``report``, ``targets`` (re-estimates a
plan's steady targets for an identified vehicle).
"""

from uuvgen.identify.diga import (
    OPTIMIZERS,
    DifferentialEvolution,
    Diga,
    OptimResult,
    make_optimizer,
    polish,
)
from uuvgen.identify.estimator import LaavIdentifier, prior_vehicle
from uuvgen.identify.result import LaavFit

__all__ = [
    "OPTIMIZERS",
    "DifferentialEvolution",
    "Diga",
    "LaavFit",
    "LaavIdentifier",
    "OptimResult",
    "make_optimizer",
    "polish",
    "prior_vehicle",
]
