"""The four channels' fits: which parameters a window can identify, the problem each
channel solves, and what its solution means for the vehicle (paper Sec. 3.2).

Each ``fit_<channel>`` builds the channel's spans (``spans``), decides what is identifiable
(a channel with no speed change, turn, dive or climb in the window keeps the prior's
dynamics; a gain needs the command logged; a gain's speed exponent needs more than one
speed setting), solves with ``fit.fit_channel`` and records the outcome in the ``Ledger``:
values, identified-or-why-not, notes, standard errors and spreads, keyed by the Table 2
keys of ``uuvgen.model.params.PARAMETERS``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.identify.fit import ChannelFit, Search, fit_channel, uncertainty
from uuvgen.identify.objectives import ChannelProblem, Signal
from uuvgen.identify.spans import (
    Spans,
    SpeedSettings,
    commanded,
    moving_spans,
    plane_spans,
    roll_spans,
    segment_starts,
    speed_spans,
)

#: a set of speeds spans "more than one speed setting" when max > this x min
SPEED_SPREAD = 1.1
#: an identified gain reference speed is rounded to this many decimals (m/s)
U_REF_DECIMALS = 2
#: the commanded spans hold "several command magnitudes" when max |d| >= this x min |d|:
#: the command exponent m is then identified (two magnitudes 1.5x apart already give the
#: slope of log(response) over log(command) a lever arm of log 1.5 = 0.41)
COMMAND_SPREAD = 1.5
#: an identified reference command d_ref is rounded to this step (deg)
D_REF_STEP_DEG = 0.1


@dataclass
class Ledger:
    """What the channel fits decide, by Table 2 key: ``params`` (SI; starts as the prior's
    ``prior``), ``identified`` (True, or why the value is the prior's), ``notes``,
    ``stderr``, ``spread``; and ``fits``: channel -> ``ChannelFit``."""

    prior: dict[str, float]
    params: dict[str, float] = field(default_factory=dict)
    identified: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    stderr: dict[str, float] = field(default_factory=dict)
    spread: dict[str, float] = field(default_factory=dict)
    fits: dict[str, ChannelFit] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.params:
            self.params = dict(self.prior)

    def mark(self, key: str, identified: bool, reason: str | None = None) -> None:
        self.identified[key] = True if identified else (reason or "kept from the prior")

    def keep(self, keys: tuple[str, ...], reason: str | None) -> None:
        for key in keys:
            self.mark(key, False, reason)

    def set(self, values: dict[str, float]) -> None:
        """Identified values: set, then marked, in the order given."""
        self.params.update(values)
        for key in values:
            self.mark(key, True)

    def solved(self, fit: ChannelFit) -> None:
        self.fits[fit.channel] = fit
        self.notes.extend(fit.notes)

    def add_uncertainty(self, fit: ChannelFit, names: dict[str, str],
                        linear: str | None = None) -> None:
        stderr, spread = uncertainty(fit, names, linear)
        self.stderr.update(stderr)
        self.spread.update(spread)


@dataclass(frozen=True)
class Run:
    """What every channel's fit shares: the window [``t0``, ``t1``] (s), how far a segment
    boundary's onset may move (``onset_range_s``), the ``search`` settings and the
    ``ledger`` the outcomes go to."""

    t0: float
    t1: float
    onset_range_s: float
    search: Search
    ledger: Ledger


# ---------------------------------------------------------------------------------------
def fit_speed(run: Run, signal: Signal, speed_segments, switches, active: bool
              ) -> SpeedSettings:
    """The surge (xi_1, omega_n1) over the speed spans; returns the speed settings the
    other channels' targets take."""
    t1, ledger = run.t1, run.ledger
    spans, mode = speed_spans(switches, speed_segments, run.t0, t1, run.onset_range_s)
    identifiable = active and len(spans) >= 2
    fixed: dict[str, float] = {}
    if not identifiable:
        why = ("not requested" if not active else
               "the window holds no speed change (one speed setting)")
        fixed = {"zeta": ledger.prior["xi_1"], "omega_n": ledger.prior["omega_n1"]}
        if active:
            ledger.notes.append(f"speed: {why}: xi_1, omega_n1 cannot be identified and "
                                "are kept from the prior vehicle")
        ledger.keep(("xi_1", "omega_n1"), why)

    def build(u: Spans) -> ChannelProblem:
        return ChannelProblem("speed", signal, u, t1, mode=mode, fixed=fixed)

    fit = fit_channel("speed", build, spans, run.search)
    ledger.solved(fit)
    if identifiable:
        v = fit.values()
        ledger.set({"xi_1": v["zeta"], "omega_n1": v["omega_n"]})
        ledger.add_uncertainty(fit, {"zeta": "xi_1", "omega_n": "omega_n1"})
    return SpeedSettings(fit.spans.start.copy(), fit.evaluation()["targets"][0].copy())


@dataclass(frozen=True)
class _Plane:
    """The keys and words of a plane channel."""

    gain: str
    zeta: str
    omega_n: str
    exponent: str
    u_ref: str
    command_exponent: str
    d_ref: str
    what: str
    moving: tuple[str, ...]
    manoeuvres: str


_PLANES = {
    "yaw": _Plane("K_dwz", "xi_2", "omega_n2", "yaw_gain_speed_exponent",
                  "yaw_gain_reference_speed", "yaw_gain_command_exponent",
                  "yaw_gain_reference_command", "turn", ("turn_port", "turn_starboard"),
                  "turns"),
    "pitch": _Plane("K_ds", "xi_5", "omega_n5", "pitch_gain_speed_exponent",
                    "pitch_gain_reference_speed", "pitch_gain_command_exponent",
                    "pitch_gain_reference_command", "dive or climb", ("dive", "climb"),
                    "dives and climbs"),
}


@dataclass
class PlaneFit:
    """A plane channel's outcome the roll needs: its spans, steady targets, turning."""

    spans: Spans
    targets: np.ndarray
    turning: np.ndarray


def fit_plane(run: Run, channel: str, signal: Signal, segs, switches, speed: SpeedSettings,
              active: bool, zero: bool = False) -> PlaneFit:
    """Yaw (rudder; K_dwz, xi_2, omega_n2, n, m; with ``zero`` also Eq. 19's T3) or pitch
    (stern plane; K_ds, xi_5, omega_n5, n, m) over the channel's spans."""
    t0, t1, ledger = run.t0, run.t1, run.ledger
    k = _PLANES[channel]
    seg_starts, seg_labels = segment_starts(segs, t0, t1)
    spans, mode = plane_spans(switches, seg_starts, speed, t0, t1, run.onset_range_s)
    if mode == "gain":
        has_move = bool(np.any(commanded(spans)))
    else:
        has_move = any(lab in k.moving for lab in seg_labels)
    identifiable = active and has_move
    fixed: dict[str, float] = {}
    why = None
    if not identifiable:
        why = "not requested" if not active else f"the window holds no {k.what} segment"
        fixed = {"zeta": ledger.prior[k.zeta], "omega_n": ledger.prior[k.omega_n]}
        if active:
            ledger.notes.append(f"{channel}: {why}: {k.zeta}, {k.omega_n}"
                                + (f", {k.gain}" if mode == "gain" else "")
                                + " cannot be identified and are kept from the prior")
        ledger.keep((k.zeta, k.omega_n), why)
    u_ref, fit_exponent = _gain_law(channel, k, spans, mode, identifiable, why, t1, fixed,
                                    ledger)
    d_ref, fit_m = _command_law(channel, k, spans, mode, identifiable, why, t1, fixed, ledger)
    fit_zero = channel == "yaw" and zero and identifiable
    if channel == "yaw" and not fit_zero:
        fixed["zero"] = ledger.prior["T_3"]
        ledger.mark("T_3", False, why if zero else "not requested")

    def build(u: Spans) -> ChannelProblem:
        uu = u.copy_with_starts(u.start)
        uu.speed = speed.at(uu.start)
        return ChannelProblem(channel, signal, uu, t1, mode=mode, fixed=fixed, u_ref=u_ref,
                              d_ref=d_ref)

    fit = fit_channel(channel, build, spans, run.search)
    ledger.solved(fit)
    ev = fit.evaluation()
    v = fit.values()
    if identifiable:
        ledger.set({k.zeta: v["zeta"], k.omega_n: v["omega_n"]})
    if mode == "gain" and identifiable:
        ledger.set({k.gain: float(ev["linear"][0])})
    else:
        ledger.mark(k.gain, False, "no command logged" if mode == "free" else why)
    if fit_exponent:
        ledger.params[k.exponent] = v["gain_speed_exponent"]
        ledger.params[k.u_ref] = u_ref
        ledger.mark(k.exponent, True)
    elif ledger.params[k.exponent] != 0.0:
        ledger.params[k.u_ref] = u_ref
    if fit_zero:
        ledger.set({"T_3": v["zero"]})
    if fit_m:
        ledger.params[k.command_exponent] = v["gain_command_exponent"]
        ledger.params[k.d_ref] = d_ref
        ledger.mark(k.command_exponent, True)
    elif ledger.params[k.command_exponent] != 1.0:
        ledger.params[k.d_ref] = d_ref
    if identifiable:
        ledger.add_uncertainty(fit, {"zeta": k.zeta, "omega_n": k.omega_n,
                                     "gain_speed_exponent": k.exponent,
                                     "gain_command_exponent": k.command_exponent,
                                     "zero": "T_3"},
                               linear=k.gain if mode == "gain" else None)
    turning = moving_spans(fit.spans, mode, seg_starts, seg_labels, k.moving, t1)
    return PlaneFit(fit.spans, ev["targets"][0], turning)


def _gain_law(channel: str, k: _Plane, spans: Spans, mode: str, identifiable: bool,
              why: str | None, t1: float, fixed: dict[str, float],
              ledger: Ledger) -> tuple[float, bool]:
    """The gain's reference speed u_ref and whether its speed exponent n is fitted (the
    commanded spans hold more than one speed setting); else n is fixed at the prior's."""
    u_ref = ledger.prior[k.u_ref]
    moving = commanded(spans) if mode == "gain" else np.zeros(len(spans), bool)
    moving_speeds = spans.speed[moving]
    n_speeds_ok = (len(moving_speeds) > 0 and
                   np.max(moving_speeds) > SPEED_SPREAD * max(np.min(moving_speeds), 1e-6))
    fit_exponent = identifiable and mode == "gain" and bool(n_speeds_ok)
    if not math.isfinite(u_ref):
        if fit_exponent:
            # the duration-weighted mean speed of the commanded spans
            w = np.array([spans.duration(j, t1) for j in range(len(spans))])
            u_ref = round(float(np.sum(spans.speed[moving] * w[moving])
                                / max(np.sum(w[moving]), 1e-9)), U_REF_DECIMALS)
        else:
            u_ref = 1.0
    if not fit_exponent:
        fixed["gain_speed_exponent"] = ledger.prior[k.exponent]
        if mode == "gain" and identifiable:
            ledger.mark(k.exponent, False, f"the window's {'turns' if channel == 'yaw' else 'dives/climbs'} "
                        "span one speed setting")
            ledger.notes.append(f"{channel}: {k.exponent} kept at the prior "
                                f"({ledger.prior[k.exponent]:g}): the window's "
                                f"{k.manoeuvres} hold one speed setting")
        else:
            ledger.mark(k.exponent, False, "no command logged" if mode == "free" else why)
    return u_ref, fit_exponent


def _command_law(channel: str, k: _Plane, spans: Spans, mode: str, identifiable: bool,
                 why: str | None, t1: float, fixed: dict[str, float],
                 ledger: Ledger) -> tuple[float, bool]:
    """The gain's reference command d_ref (rad) and whether its command exponent m is fitted:
    the commanded spans hold several command magnitudes (max |d| >= ``COMMAND_SPREAD`` x
    min |d|); else m is fixed at the prior's (the paper's 1 for Table 2). A fitted law's
    d_ref is the duration-weighted mean |d| of the commanded spans (rounded to
    ``D_REF_STEP_DEG``), where K is the secant gain response / command."""
    d_ref = ledger.prior[k.d_ref]
    moving = commanded(spans) if mode == "gain" else np.zeros(len(spans), bool)
    mags = np.abs(np.nan_to_num(np.asarray(spans.command, float)))[moving]
    several = len(mags) > 1 and float(np.max(mags)) >= COMMAND_SPREAD * float(np.min(mags))
    fit_m = identifiable and mode == "gain" and several
    if not math.isfinite(d_ref):
        if fit_m:
            w = np.array([spans.duration(j, t1) for j in range(len(spans))])[moving]
            mean = float(np.sum(mags * w) / max(float(np.sum(w)), 1e-9))
            step = math.radians(D_REF_STEP_DEG)
            d_ref = max(round(mean / step), 1) * step
        else:
            d_ref = 1.0
    if not fit_m:
        fixed["gain_command_exponent"] = ledger.prior[k.command_exponent]
        if mode == "gain" and identifiable:
            what = "rudder" if channel == "yaw" else "stern-plane"
            ledger.mark(k.command_exponent, False,
                        f"the window's {what} commands hold one magnitude")
            ledger.notes.append(f"{channel}: {k.command_exponent} kept at the prior "
                                f"({ledger.prior[k.command_exponent]:g}): the window's "
                                f"{what} commands hold one magnitude (max/min < "
                                f"{COMMAND_SPREAD:g})")
        else:
            ledger.mark(k.command_exponent, False, "no command logged" if mode == "free" else why)
    return d_ref, fit_m


# ---------------------------------------------------------------------------------------
def fit_roll(run: Run, signal: Signal, yaw: PlaneFit, speed: SpeedSettings, active: bool,
             gravity: float) -> None:
    """Roll: turning (xi_3, omega_n3) and recovery (xi_4, omega_n4, varsigma) dynamics and
    the trim c, over the yaw's spans."""
    t1, ledger = run.t1, run.ledger
    spans = roll_spans(yaw.spans, yaw.targets, yaw.turning, speed)
    fixed = _roll_identifiability(signal, spans, t1, active, ledger)
    trim = None if active else ledger.prior["roll_trim"]

    def build(u: Spans) -> ChannelProblem:
        return ChannelProblem("roll", signal, u, t1, mode="roll", fixed=fixed,
                              gravity=gravity, trim=trim)

    fit = fit_channel("roll", build, spans, run.search)
    ledger.solved(fit)
    prob = fit.problem
    v = fit.values()
    names: dict[str, str] = {}
    if "zeta" not in fixed:
        ledger.set({"xi_3": v["zeta"], "omega_n3": v["omega_n"]})
        names.update(zeta="xi_3", omega_n="omega_n3")
    if "recovery_zeta" not in fixed:
        z4, w4 = v["recovery_zeta"], v["recovery_omega_n"]
        ledger.set({"xi_4": z4, "omega_n4": w4, "varsigma": z4 * w4})
        names.update(recovery_zeta="xi_4", recovery_omega_n="omega_n4")
    if active:
        ledger.set({"roll_trim": float(fit.evaluation()["linear"][0])})
        speeds = spans.speed[prob.counts > 0]
        if len(speeds) and np.max(speeds) <= SPEED_SPREAD * max(np.min(speeds), 1e-6):
            ledger.notes.append("roll: the window holds one speed setting: the trim c is "
                                "the roll offset there over u^2; its u^2 law is not tested")
    else:
        ledger.mark("roll_trim", False, "not requested")
    if names or active:
        ledger.add_uncertainty(fit, names, linear="roll_trim" if active else None)
        if ledger.identified.get("varsigma") is True:
            _varsigma_uncertainty(ledger)


def _roll_identifiability(signal: Signal, spans: Spans, t1: float, active: bool,
                          ledger: Ledger) -> dict[str, float]:
    """The roll parameters the window cannot identify (no turn; no straight run after a
    turn), fixed at the prior's, with the notes and marks that say so."""
    counts = ChannelProblem("roll", signal, spans, t1, mode="roll",
                            fixed={"zeta": 1, "omega_n": 1, "recovery_zeta": 1,
                                   "recovery_omega_n": 1}).counts
    has_turn = bool(np.any(spans.turning & (counts > 0)))
    after_turn = np.r_[False, spans.turning[:-1]]
    has_recovery = bool(np.any(~spans.turning & after_turn & (counts > 0)))
    fixed: dict[str, float] = {}
    if not (active and has_turn):
        why = "not requested" if not active else "the window holds no turn"
        fixed.update(zeta=ledger.prior["xi_3"], omega_n=ledger.prior["omega_n3"])
        ledger.keep(("xi_3", "omega_n3"), why)
        if active:
            ledger.notes.append(f"roll: {why}: xi_3, omega_n3 kept from the prior")
    if not (active and has_recovery):
        why = "not requested" if not active else "the window holds no straight run after a turn"
        fixed.update(recovery_zeta=ledger.prior["xi_4"],
                     recovery_omega_n=ledger.prior["omega_n4"])
        ledger.keep(("xi_4", "omega_n4", "varsigma"), why)
        if active:
            ledger.notes.append(f"roll: {why}: the recovery (varsigma, xi_4, omega_n4) is "
                                "kept from the prior")
    return fixed


def _varsigma_uncertainty(ledger: Ledger) -> None:
    """varsigma = xi_4 omega_n4: its error and spread from theirs (first order)."""
    p = ledger.params
    s4, w4 = ledger.stderr.get("xi_4", np.nan), ledger.stderr.get("omega_n4", np.nan)
    ledger.stderr["varsigma"] = math.hypot(s4 * p["omega_n4"], w4 * p["xi_4"])
    e4 = ledger.spread.get("xi_4", np.nan), ledger.spread.get("omega_n4", np.nan)
    ledger.spread["varsigma"] = math.hypot(e4[0] * p["omega_n4"], e4[1] * p["xi_4"])
