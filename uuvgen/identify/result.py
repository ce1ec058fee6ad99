"""``LaavFit``: what one identification produced, the type ``report`` and
``uuvgen.io.identification`` read (neither needs the estimator)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.model.params import LaavParams


@dataclass
class LaavFit:
    """The outcome of ``LaavIdentifier.fit`` (SI throughout).

    ``params``: every parameter (identified or the prior's); ``values``: the same by Table 2
    key (``LaavParams.as_keys``, NaN = unset); ``identified``: key -> True or why the value
    is the prior's; ``rmse``/``stages``/``history``/``fits``: per channel (see
    ``LaavIdentifier``); ``stderr``/``spread``: key -> standard error / elite spread;
    ``window``: (t0, t1) s; ``commands_used``: rudder/stern/speed -> logged and used;
    ``prior_name``: the prior vehicle's name; ``settings``: the optimiser's (``optimizer``,
    ``polish``, ``seed``, ``population``, ``generations``); ``trial_name``/``source``: the
    trial as named by the caller and its identity (``uuvgen.io.segments.trial_identity``).
    """

    params: LaavParams
    values: dict[str, float]
    identified: dict[str, Any]
    rmse: dict[str, float]
    stages: dict[str, dict[str, Any]]
    stderr: dict[str, float]
    spread: dict[str, float]
    history: dict[str, dict[str, np.ndarray]]
    fits: dict[str, dict[str, Any]]
    notes: list[str]
    window: tuple[float, float]
    commands_used: dict[str, bool]
    prior_name: str
    settings: dict[str, Any]
    trial_name: str = "trial"
    source: dict[str, Any] = field(default_factory=dict)

    @property
    def optimizer(self) -> str:
        return str(self.settings["optimizer"])
