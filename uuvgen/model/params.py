"""The LAAV vehicle parameters: one type and one table (paper Table 2 and the terms beyond it).

``PARAMETERS`` is the table: one ``ParamSpec`` row per term, naming it in every vocabulary
the project uses (the field of ``LaavParams``, the paper's key ``xi_4`` and symbol ``ξ4``,
its meaning, channel, the path in the vehicle file, the SI and display units, the search
bounds of the identification). ``LaavParams`` is the frozen parameter set in SI with one
field per row (except the derived ``recovery_decay``, a property). Everything else derives
from these two: the vehicle document (``LaavParams.to_vehicle_doc``), reading a vehicle
(``LaavParams.from_vehicle``), the identified Table 2 and the report's keys
(``uuvgen.identify.report``), the optimisers' search bounds (``uuvgen.identify.objectives``)
and the tests.

**Adding a term** is one row here, one field of ``LaavParams`` (the tests check the two
agree), the field of the YAML schema (``uuvgen.config.vehicle``: the units a user may type;
the tests check every schema field has a row) and the model code that uses it.

The paper's Table 2 is ``TABLE2``'s file, ``uuvgen/resources/table2.yaml`` (packaged;
``vehicles/table2.yaml`` is a link to it); ``table2()`` reads it once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from importlib import resources
from typing import TYPE_CHECKING, Any, Literal

from uuvgen.units import RAD2DEG

if TYPE_CHECKING:
    from uuvgen.config.vehicle import Vehicle

_DEG = RAD2DEG

#: the channels of the LAAV model, in the order the identification solves them
CHANNELS = ("speed", "yaw", "pitch", "roll")


@dataclass(frozen=True)
class ChannelSignal:
    """What a channel's fit compares: the signal's name, its SI and display units, and the
    SI -> display factor."""

    name: str
    si_unit: str
    unit: str
    factor: float


#: channel -> its measured signal
SIGNALS = {
    "speed": ChannelSignal("surge speed", "m/s", "m/s", 1.0),
    "yaw": ChannelSignal("heading rate", "rad/s", "deg/s", RAD2DEG),
    "roll": ChannelSignal("roll", "rad", "deg", RAD2DEG),
    "pitch": ChannelSignal("pitch", "rad", "deg", RAD2DEG),
}

# Search bounds (physical meaning, Sec. 2): damping ratios of a vehicle's channels lie
# between lightly damped and strongly overdamped; surge is overdamped (Eq. 7: zeta > 1).
# Natural frequencies from a fraction of a mHz (a slow roll) up to ~5 rad/s (a fin
# response of 0.2 s); speed exponents from none to beyond the n = 2 of lift ~ u^2.
ZETA_SURGE = (1.0005, 6.0)
ZETA = (0.05, 3.0)
OMEGA = (1e-3, 5.0)
EXPONENT = (-1.0, 4.0)
# command exponents m (steady response ~ |command|^m): from strongly sublinear (a fin
# stalling, m = 0.2) to quadratic-and-beyond
COMMAND_EXPONENT = (0.2, 2.5)
# Eq. 19's zero T3 (s): none up to a lead of several seconds
ZERO_S = (0.0, 10.0)

Kind = Literal["dynamics", "derived", "reference", "limit", "kinematic"]


@dataclass(frozen=True)
class ParamSpec:
    """One vehicle term in every vocabulary.

    ``name``: the ``LaavParams`` attribute. ``key``/``symbol``: the paper's (Table 2) key
    and symbol, the keys of reports and the identification artefact. ``channel``: the LAAV
    channel it belongs to. ``path``: where the vehicle file holds it; ``read``: the
    attribute path of a validated ``Vehicle`` giving its SI value (default ``path``).
    ``si_unit``/``unit``/``factor``: SI unit, display unit (the vehicle file's), SI ->
    display factor; ``digits``: significant digits written. ``bounds``/``log``: the
    identification's search range (SI; None = not searched: a gain or trim is solved
    linearly, a limit is not identified). ``fit_name``: its name in the channel problem
    (``zeta``, ``omega_n``, ``gain``, ...). ``kind``: ``dynamics`` (identified, in Table
    2), ``derived`` (a function of other rows: varsigma = xi_4 omega_n4), ``reference``
    (the u_ref of a gain law, reported with the gain), ``limit`` (an actuator limit, taken
    from the prior, not identified), ``kinematic`` (a sway/heave coefficient: identified by
    linear least squares from logged v, w, not searched; omitted from ``as_keys`` when 0).
    ``optional``: the field whose value (not None, NaN or
    0) decides whether the term is written to the vehicle file at all.
    """

    name: str
    key: str
    symbol: str
    meaning: str
    channel: str
    path: str
    si_unit: str
    unit: str
    factor: float = 1.0
    bounds: tuple[float, float] | None = None
    log: bool = False
    fit_name: str | None = None
    kind: Kind = "dynamics"
    optional: str | None = None
    read: str | None = None
    digits: int = 6

    @property
    def in_table2(self) -> bool:
        """Listed in the identified Table 2 (the report's rows)."""
        return self.kind in ("dynamics", "derived")

    @property
    def dimensionless(self) -> bool:
        return self.si_unit == "1" and not self.unit

    def display(self, value: float) -> float:
        return value * self.factor


def _p(name, key, symbol, meaning, channel, path, si_unit, unit, **kw) -> ParamSpec:
    return ParamSpec(name, key, symbol, meaning, channel, path, si_unit, unit, **kw)


#: The table. Order: Table 2's, then the terms beyond the paper (the reports list rows in
#: this order, and the vehicle file's keys follow it within each channel).
PARAMETERS: tuple[ParamSpec, ...] = (
    _p("surge_zeta", "xi_1", "ξ1", "surge damping ratio", "speed", "surge.zeta", "1", "",
       bounds=ZETA_SURGE, fit_name="zeta"),
    _p("surge_omega_n", "omega_n1", "ωn1", "surge natural frequency", "speed",
       "surge.omega_n", "rad/s", "rad/s", bounds=OMEGA, log=True, fit_name="omega_n"),
    _p("yaw_gain", "K_dwz", "K_δωz", "rudder yaw gain", "yaw", "yaw.gain", "1/s",
       "deg/s/rad", factor=_DEG, fit_name="gain"),
    _p("yaw_zeta", "xi_2", "ξ2", "yaw damping ratio", "yaw", "yaw.zeta", "1", "",
       bounds=ZETA, fit_name="zeta"),
    _p("yaw_omega_n", "omega_n2", "ωn2", "yaw natural frequency", "yaw", "yaw.omega_n",
       "rad/s", "rad/s", bounds=OMEGA, log=True, fit_name="omega_n"),
    _p("roll_zeta", "xi_3", "ξ3", "roll damping ratio", "roll", "roll.zeta", "1", "",
       bounds=ZETA, fit_name="zeta"),
    _p("roll_omega_n", "omega_n3", "ωn3", "roll natural frequency", "roll", "roll.omega_n",
       "rad/s", "rad/s", bounds=OMEGA, log=True, fit_name="omega_n"),
    _p("recovery_decay", "varsigma", "ς", "roll recovery decay (ξ4 ωn4)", "roll",
       "roll.recovery.decay", "1/s", "1/s", fit_name="decay", kind="derived"),
    _p("recovery_zeta", "xi_4", "ξ4", "roll recovery damping ratio", "roll",
       "roll.recovery.zeta", "1", "", bounds=ZETA, fit_name="recovery_zeta",
       read="roll.recovery_xi"),
    _p("recovery_omega_n", "omega_n4", "ωn4", "roll recovery natural frequency", "roll",
       "roll.recovery.omega_n", "rad/s", "rad/s", bounds=OMEGA, log=True,
       fit_name="recovery_omega_n", read="roll.recovery_wn"),
    _p("pitch_gain", "K_ds", "K_δs", "stern plane pitch gain", "pitch", "pitch.gain", "1",
       "deg/rad", factor=_DEG, fit_name="gain"),
    _p("pitch_zeta", "xi_5", "ξ5", "pitch damping ratio", "pitch", "pitch.zeta", "1", "",
       bounds=ZETA, fit_name="zeta"),
    _p("pitch_omega_n", "omega_n5", "ωn5", "pitch natural frequency", "pitch",
       "pitch.omega_n", "rad/s", "rad/s", bounds=OMEGA, log=True, fit_name="omega_n"),
    # ---- beyond the paper
    _p("roll_trim", "roll_trim", "c", "roll trim (c u²)", "roll", "roll.trim", "s^2/m^2",
       "deg/(m/s)^2", factor=_DEG, fit_name="trim"),
    _p("yaw_gain_speed_exponent", "yaw_gain_speed_exponent", "n_ψ",
       "yaw gain speed exponent", "yaw", "yaw.gain_speed_exponent", "1", "",
       bounds=EXPONENT, fit_name="gain_speed_exponent", optional="yaw_gain_speed_exponent"),
    _p("yaw_gain_reference_speed", "yaw_gain_reference_speed", "u_ref,ψ",
       "yaw gain reference speed", "yaw", "yaw.gain_reference_speed", "m/s", "m/s",
       kind="reference", optional="yaw_gain_speed_exponent", digits=4),
    _p("pitch_gain_speed_exponent", "pitch_gain_speed_exponent", "n_θ",
       "pitch gain speed exponent", "pitch", "pitch.gain_speed_exponent", "1", "",
       bounds=EXPONENT, fit_name="gain_speed_exponent",
       optional="pitch_gain_speed_exponent"),
    _p("pitch_gain_reference_speed", "pitch_gain_reference_speed", "u_ref,θ",
       "pitch gain reference speed", "pitch", "pitch.gain_reference_speed", "m/s", "m/s",
       kind="reference", optional="pitch_gain_speed_exponent", digits=4),
    _p("yaw_zero", "T_3", "T3", "yaw zero time constant (Eq. 19: r = x + T3 x')", "yaw",
       "yaw.zero", "s", "s", bounds=ZERO_S, fit_name="zero", optional="yaw_zero"),
    _p("yaw_gain_command_exponent", "yaw_gain_command_exponent", "m_ψ",
       "yaw gain command exponent", "yaw", "yaw.gain_command_exponent", "1", "",
       bounds=COMMAND_EXPONENT, fit_name="gain_command_exponent",
       optional="yaw_gain_reference_command"),
    _p("yaw_gain_reference_command", "yaw_gain_reference_command", "δ_ref,ψ",
       "yaw gain reference rudder", "yaw", "yaw.gain_reference_command", "rad", "deg",
       factor=_DEG, kind="reference", optional="yaw_gain_reference_command", digits=4),
    _p("pitch_gain_command_exponent", "pitch_gain_command_exponent", "m_θ",
       "pitch gain command exponent", "pitch", "pitch.gain_command_exponent", "1", "",
       bounds=COMMAND_EXPONENT, fit_name="gain_command_exponent",
       optional="pitch_gain_reference_command"),
    _p("pitch_gain_reference_command", "pitch_gain_reference_command", "δ_ref,θ",
       "pitch gain reference stern plane", "pitch", "pitch.gain_reference_command", "rad",
       "deg", factor=_DEG, kind="reference", optional="pitch_gain_reference_command",
       digits=4),
    _p("rudder_limit", "rudder_limit", "δr,max", "rudder saturation limit", "yaw",
       "yaw.rudder_limit", "rad", "deg", factor=_DEG, kind="limit", optional="rudder_limit"),
    _p("stern_limit", "stern_limit", "δs,max", "stern plane saturation limit", "pitch",
       "pitch.stern_limit", "rad", "deg", factor=_DEG, kind="limit", optional="stern_limit"),
    _p("sway", "k_v", "k_v", "sway coefficient (v = k_v u r)", "yaw", "yaw.sway", "s", "s",
       kind="kinematic", optional="sway", digits=5),
    _p("pivot", "x_p", "x_p", "pivot point (sway v = -x_p r)", "yaw", "yaw.pivot", "m", "m",
       kind="kinematic", optional="pivot", digits=5),
    _p("heave", "k_w", "k_w", "heave coefficient (w = k_w u θ)", "pitch", "pitch.heave", "1",
       "", kind="kinematic", optional="heave", digits=5),
)

#: name -> row, key -> row
BY_NAME = {p.name: p for p in PARAMETERS}
BY_KEY = {p.key: p for p in PARAMETERS}


def channel_rows(channel: str, *, searched: bool = False) -> list[ParamSpec]:
    """The rows of ``channel`` in table order; ``searched``: only those with bounds."""
    return [p for p in PARAMETERS
            if p.channel == channel and (not searched or p.bounds is not None)]


def channel_key(channel: str, fit_name: str) -> str:
    """The key (``xi_2``) of the parameter ``fit_name`` (``zeta``) of ``channel``'s problem."""
    for p in PARAMETERS:
        if p.channel == channel and p.fit_name == fit_name:
            return p.key
    return fit_name


def _get(obj: Any, path: str) -> Any:
    for part in path.split("."):
        obj = getattr(obj, part)
    return obj


def _set(doc: dict[str, Any], path: str, value: Any) -> None:
    *head, last = path.split(".")
    for part in head:
        doc = doc.setdefault(part, {})
    doc[last] = value


def _round(value: float, digits: int) -> float:
    return float(f"{float(value):.{digits}g}")


def _is_set(value: float | None) -> bool:
    return value is not None and not (isinstance(value, float) and math.isnan(value)) \
        and value != 0.0


@dataclass(frozen=True)
class LaavParams:
    """The LAAV parameters of a vehicle, SI (rad, s, m), one field per ``PARAMETERS`` row.

    Gains are per radian of command: ``yaw_gain`` in 1/s (steady yaw rate per radian of
    rudder), ``pitch_gain`` dimensionless. ``recovery_decay`` (the paper's varsigma) is
    ``recovery_zeta * recovery_omega_n``. A gain law K(u) = K (u/u_ref)^n has its
    reference speed only when n != 0 (None otherwise); the steady response
    K(u) d_ref sign(d) |d/d_ref|^m to a command d has its reference command d_ref only when
    m != 1 (None: the paper's K(u) d); a limit of None is no limit.
    """

    surge_zeta: float
    surge_omega_n: float
    yaw_gain: float
    yaw_zeta: float
    yaw_omega_n: float
    roll_zeta: float
    roll_omega_n: float
    recovery_zeta: float
    recovery_omega_n: float
    pitch_gain: float
    pitch_zeta: float
    pitch_omega_n: float
    roll_trim: float = 0.0
    yaw_gain_speed_exponent: float = 0.0
    yaw_gain_reference_speed: float | None = None
    pitch_gain_speed_exponent: float = 0.0
    pitch_gain_reference_speed: float | None = None
    yaw_zero: float = 0.0
    yaw_gain_command_exponent: float = 1.0
    yaw_gain_reference_command: float | None = None
    pitch_gain_command_exponent: float = 1.0
    pitch_gain_reference_command: float | None = None
    rudder_limit: float | None = None
    stern_limit: float | None = None
    sway: float = 0.0
    pivot: float = 0.0
    heave: float = 0.0

    @property
    def recovery_decay(self) -> float:
        """varsigma = xi_4 omega_n4, the recovery's envelope decay rate (1/s)."""
        return self.recovery_zeta * self.recovery_omega_n

    # ------------------------------------------------------------------ conversions
    @classmethod
    def from_vehicle(cls, vehicle: Vehicle) -> LaavParams:
        """The parameters of a validated ``uuvgen.config.vehicle.Vehicle``."""
        names = {f.name for f in fields(cls)}
        return cls(**{p.name: _get(vehicle, p.read or p.path)
                      for p in PARAMETERS if p.name in names})

    def value(self, name: str) -> float | None:
        """The SI value of the row ``name`` (a field or the derived ``recovery_decay``)."""
        return getattr(self, name)

    def rounded(self, digits: int | None = None) -> LaavParams:
        """The values the vehicle file holds: each rounded to its row's significant digits
        in its display unit (``digits`` overrides), back in SI."""
        out = {}
        for f in fields(self):
            p = BY_NAME[f.name]
            v = getattr(self, f.name)
            if v is not None and math.isfinite(v):
                d = digits or p.digits
                v = _round(v, d) if p.factor == 1.0 else _round(v * p.factor, d) / p.factor
            out[f.name] = v
        return replace(self, **out)

    def to_vehicle_doc(self, name: str = "vehicle", description: str | None = None
                       ) -> dict[str, Any]:
        """The vehicle file as a dict (``Vehicle`` schema): dimensionless values as numbers,
        the others as strings with their display unit, rounded to each row's digits (a
        derived value from the rounded values it derives from)."""
        shown = self.rounded()
        doc: dict[str, Any] = {"schema_version": 1, "name": name}
        if description is not None:
            doc["description"] = description
        body: dict[str, Any] = {}
        for p in PARAMETERS:
            if p.optional is not None and not _is_set(getattr(self, p.optional)):
                continue
            v = shown.value(p.name)
            if v is None:
                continue
            if p.dimensionless:
                _set(body, p.path, _round(v, p.digits))
            else:
                _set(body, p.path, f"{p.display(v):.{p.digits}g} {p.unit}")
        doc.update(body)
        return doc

    def as_keys(self) -> dict[str, float]:
        """key -> SI value of the Table 2 terms and the gain laws' reference speeds (NaN when
        unset): the identification's ``params_`` and its artefact's ``params_json``."""
        out = {}
        for p in PARAMETERS:
            if p.kind == "limit" or (p.kind == "kinematic" and not _is_set(self.value(p.name))):
                continue
            v = self.value(p.name)
            out[p.key] = math.nan if v is None else float(v)
        return out

    @classmethod
    def from_keys(cls, values: dict[str, float]) -> LaavParams:
        """Inverse of ``as_keys`` (NaN -> None)."""
        names = {f.name for f in fields(cls)}
        kw: dict[str, Any] = {}
        for p in PARAMETERS:
            if p.name in names and p.key in values:
                v = values[p.key]
                kw[p.name] = None if v is None or (isinstance(v, float) and math.isnan(v)) \
                    else float(v)
        return cls(**kw)


TABLE2_RESOURCE = "resources/table2.yaml"


def table2_text() -> str:
    """The packaged Table 2 vehicle file (``uuvgen/resources/table2.yaml``)."""
    return (resources.files("uuvgen") / TABLE2_RESOURCE).read_text(encoding="utf-8")


@lru_cache(maxsize=1)
def table2_vehicle() -> Vehicle:
    """The paper's Table 2 vehicle, validated (the identification's default prior)."""
    import yaml

    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle

    return validate(Vehicle, yaml.safe_load(table2_text()), "uuvgen/resources/table2.yaml")


def table2() -> LaavParams:
    """The paper's Table 2 as ``LaavParams``."""
    return LaavParams.from_vehicle(table2_vehicle())
