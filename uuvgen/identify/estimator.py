"""``LaavIdentifier``: the LAAV parameters of a vehicle from one trial window (Sec. 3.2).

The trial is cut into motion segments (``uuvgen.segment``, Sec. 3.1) unless segments are
given. Each channel is then its own small problem (the channels are decoupled):

=========== ====================================== ==========================================
channel     fitted signal, over                    parameters
=========== ====================================== ==========================================
speed       surge u, every speed segment           xi_1, omega_n1
yaw         heading rate, turns and the straight   K_dwz, xi_2, omega_n2 (+ exponent n)
            runs between them (the return to 0)
pitch       pitch, dives, climbs, the level runs   K_ds, xi_5, omega_n5 (+ exponent n)
            between them
roll        roll, turns (turning dynamics) and     xi_3, omega_n3; recovery xi_4, omega_n4
            straight runs (recovery)               (varsigma = xi_4 omega_n4); trim c
=========== ====================================== ==========================================

solved in this order, because the roll's target atan(r u / g) + c u^2 takes each unit's
speed setting u and steady yaw rate r from the speed and yaw fits (as ``generate`` takes
them from the plan).

**Spans.** A channel's *spans* are the stretches over which its target is constant: cut at
its own command switches (a logged rudder or stern plane; a logged speed setting) or,
without commands, at the boundaries of its segments, and at every speed-setting switch
(the gains K(u) and the roll target depend on the speed setting). Each span is simulated
from the trial's state at its start (``objectives``).

**Commands and gains.** A gain is identifiable only when the trial logs the command. With
the rudder (stern plane) logged, the yaw (pitch) target of a span is K (u/u_ref)^n times
the span's command. Without it, each span's steady target is estimated with the
dynamics (the level the response settles to) and the gain is kept from the prior vehicle.

**Onsets.** Switch times known exactly (a generated trajectory's command table) are used
as they are. Otherwise (a segment boundary, or a per-sample command log, where a switch
lies somewhere between two samples) each onset is refined within its range after the
global search, and the local polish re-run: ``refine_passes`` times.

**Beyond the paper.** The roll trim c is identified whenever the window has roll data;
the speed exponent n of a gain only when its spans cover more than one speed setting
(max/min > 1.1), otherwise it stays at the prior's value. Either way the notes say so.

**Sway and heave** (``sway``, ``heave``; ``sway_heave`` = both): the pivot point x_p in
v = -x_p r and k_w in w = k_w u theta by linear least squares from the logged v, w or the
track and depth (``kinematic``), after the channels; what the window cannot determine (or
finds negligible) stays at the prior's, with a note. The heave is on by default
(``heave="auto"``: identified where the window determines it, silently kept otherwise);
the sway is opt-in (on trial G it costs lat/lon: docs, guide/identify.md).

**Where the code is.** This module orchestrates: window, segments, signals and commands
(``signals``), then per channel the spans (``spans``), the identifiability and meaning
(``channels``) and the solve (``fit``); ``report`` renders the resulting ``LaavFit``.
The parameters' names, units and search bounds are ``uuvgen.model.params.PARAMETERS``.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import Any

import numpy as np

from uuvgen._estimator import ParameterError, ParamsMixin
from uuvgen.errors import InputError
from uuvgen.identify.channels import Ledger, Run, fit_plane, fit_roll, fit_speed
from uuvgen.identify.diga import Diga, make_optimizer
from uuvgen.identify.fit import Progress, Search
from uuvgen.identify.report import vehicle_document
from uuvgen.identify.result import LaavFit
from uuvgen.identify.signals import (
    Switch,
    channel_signals,
    check_grid,
    command_switches,
    window_indices,
)
from uuvgen.identify.spans import COMMAND_TOL, SPEED_TOL
from uuvgen.model.params import CHANNELS, LaavParams, table2_vehicle
from uuvgen.nav.earth import G_PAPER

#: g in the roll target atan(r u / g), m/s^2: the paper's
G_DEFAULT = G_PAPER
#: per-sample command changes closer than max(MERGE_S, MERGE_SAMPLES * dt) are one switch
MERGE_S = 2.0
MERGE_SAMPLES = 1.5
#: the segments must cover the window to within this (s)
COVER_TOL_S = 1e-6


def prior_vehicle(prior=None):
    """The prior as a validated ``Vehicle``: a ``Vehicle``, a dict, or None (Table 2)."""
    from uuvgen.config.loader import validate
    from uuvgen.config.vehicle import Vehicle

    if prior is None:
        return table2_vehicle()
    if isinstance(prior, Vehicle):
        return prior
    return validate(Vehicle, dict(prior), "prior vehicle")


class LaavIdentifier(ParamsMixin):
    """Identify the LAAV parameters (Table 2, plus trim and gain speed exponents).

    Parameters (keyword-only)
    ----------
    t_from, t_to : the window, s on the trial's time axis (default: the whole trial, or
        the segments' window when segments are given).
    optimizer : ``"diga"`` (default, Table 1) or ``"de"`` (scipy's differential evolution
        on the same budget).
    polish : refine the global optimum by ``scipy.optimize.least_squares``; default True.
    seed : seed of the optimiser (an integer).
    population, generations, crossover, mutation, vaccine : DIGA's Table 1 settings
        (50, 200, 0.85, 0.08, 0.3).
    prior : the vehicle whose values are kept where the trial cannot identify one (a
        ``Vehicle``, a dict, or None for Table 2); its actuator limits are carried over.
    use_commands : ``"auto"`` (use a command when the trial logs it), True (require
        rudder and stern plane) or False (ignore logged commands).
    refine_passes : onset refinements (each followed by a polish) where switch times are
        uncertain; 2.
    onset_range_s : how far a segment boundary's onset may move, s; 10.
    gravity : g in the roll target atan(r u / g), m/s^2; the paper's 9.8.
    channels : the channels to identify (others keep the prior).
    sway, heave, sway_heave : identify the sway's pivot point x_p, the heave k_w, or both
        (``kinematic``); ``heave="auto"`` (default) identifies k_w where the window
        determines it and keeps the prior's silently otherwise.
    zero : also identify Eq. 19's yaw zero T3 (off by default).
    segmenter : a ``TrialSegmenter`` to use when no segments are given.

    Learned attributes
    ------------------
    result_ : the ``LaavFit`` (what ``report`` and ``uuvgen.io.identification`` read).
    params_ : Table 2 key (``uuvgen.model.params.PARAMETERS``) -> value (SI), every
        parameter (identified or prior), plus ``yaw_gain_reference_speed``,
        ``pitch_gain_reference_speed`` (NaN when unset).
    identified_ : key -> True if identified from the trial, else the reason it is not.
    rmse_ : channel -> fit RMSE (SI) of the final parameters.
    stages_ : channel -> {"method", "global": RMSE of the global optimum, "polish": after
        the least-squares polish (both on the first onsets, every sample), "best": the
        lower of the two, "final": after the onsets are refined, "onsets_refined"}.
    stderr_ : key -> standard error (SI) from the fit's Jacobian.
    spread_ : key -> spread (standard deviation, SI) of the optimiser's final elite.
    history_ : channel -> {"best", "mean", ...} per generation of the (first) global run.
    fits_ : channel -> per-sample and per-span details (the report's content).
    vehicle_ : the vehicle file as a dict (quantities as strings with units), valid for
        ``uuvgen.config.vehicle.Vehicle``.
    notes_ : what could not be identified and why; what was assumed; parameters on a
        search bound; channels the model explains poorly.
    window_ : (t0, t1) analysed, s. segments_ : the ``SegmentSet`` used.
    commands_used_ : {"rudder", "stern", "speed"} -> whether the command was used.
    problems_, x_ : channel -> the final ``ChannelProblem`` and its optimum (unit cube).
    """

    def __init__(self, *, t_from: float | None = None, t_to: float | None = None,
                 optimizer: str = "diga", polish: bool = True, seed: int = 0,
                 population: int = 50, generations: int = 200, crossover: float = 0.85,
                 mutation: float = 0.08, vaccine: float = 0.3, prior=None,
                 use_commands: bool | str = "auto", refine_passes: int = 2,
                 onset_range_s: float = 10.0, gravity: float = G_DEFAULT,
                 channels: tuple[str, ...] = CHANNELS, segmenter=None,
                 sway_heave: bool = False, sway: bool = False, heave: bool | str = "auto",
                 zero: bool = False):
        self.t_from = t_from
        self.t_to = t_to
        self.optimizer = optimizer
        self.polish = polish
        self.seed = seed
        self.population = population
        self.generations = generations
        self.crossover = crossover
        self.mutation = mutation
        self.vaccine = vaccine
        self.prior = prior
        self.use_commands = use_commands
        self.refine_passes = refine_passes
        self.onset_range_s = onset_range_s
        self.gravity = gravity
        self.channels = channels
        self.segmenter = segmenter
        self.sway_heave = sway_heave
        self.sway = sway
        self.heave = heave
        self.zero = zero

    # -----------------------------------------------------------------------------
    def _search(self, progress: Progress | None) -> Search:
        """The validated search settings (``ParameterError`` names a bad parameter)."""
        if self.use_commands not in ("auto", True, False):
            raise ParameterError("use_commands", f"expected 'auto', True or False "
                                 f"(got {self.use_commands!r})")
        bad = [c for c in self.channels if c not in CHANNELS]
        if bad:
            raise ParameterError("channels", f"unknown channel(s) {', '.join(bad)}; expected "
                                 f"{', '.join(CHANNELS)}")
        if not isinstance(self.seed, int | np.integer):
            raise ParameterError("seed", f"expected an integer (got {self.seed!r})")
        if self.heave not in ("auto", True, False):
            raise ParameterError("heave", f"expected 'auto', True or False (got {self.heave!r})")
        if self.refine_passes < 0:
            raise ParameterError("refine_passes", f"expected >= 0 (got {self.refine_passes})")
        settings: dict[str, Any] = dict(population=self.population, generations=self.generations,
                        crossover=self.crossover, mutation=self.mutation,
                        vaccine=self.vaccine, seed=int(self.seed))
        # DIGA's Table 1 settings are this estimator's parameters whichever optimiser runs
        Diga(**settings).validate()
        return Search(optimizer=make_optimizer(self.optimizer, **settings), polish=self.polish,
                      refine_passes=self.refine_passes, progress=progress)

    # -----------------------------------------------------------------------------
    def fit(self, trajectory, segments=None, *, trial_name: str = "trial",
            source: dict[str, Any] | None = None,
            progress: Progress | None = None) -> LaavIdentifier:
        """Identify from ``trajectory`` (a ``uuvgen.data.Trajectory``), segmented by
        ``segments`` (a ``SegmentSet``) or, when None, by a ``TrialSegmenter`` over the
        window.

        ``trial_name``: how the trial is named in notes and provenance; ``source``: the
        trial file's identity (``uuvgen.io.segments.trial_identity``), recorded in the
        vehicle file's provenance; ``progress(channel, generation, generations)``: called
        every generation.
        """
        search = self._search(progress)      # parameters first, before any work
        prior = prior_vehicle(self.prior)
        t_all = trajectory.nav.check_times("trial")
        i0, i1 = window_indices(t_all, self.t_from, self.t_to,
                                None if segments is None else segments.window_s)
        t0, t1 = float(t_all[i0]), float(t_all[i1 - 1])
        check_grid(t_all[i0:i1], trial_name)
        segments = self._segments(trajectory, segments, t0, t1, trial_name)
        signals, notes = channel_signals(trajectory, i0, i1)
        dt = float(np.median(np.diff(signals["speed"].t)))
        prior_params = LaavParams.from_vehicle(prior)
        cmds = self._commands(trajectory.commands, t_all, t0, t1, dt, prior_params, notes)
        ledger = Ledger(prior=prior_params.as_keys(), notes=notes)
        search = replace(search, dt=dt)
        steps = [c for c in CHANNELS if c in self.channels]
        run = Run(t0, t1, self.onset_range_s, search, ledger)
        # speed first: the others need its settings; the roll needs the yaw's
        speed = fit_speed(run, signals["speed"], segments.speed, cmds["speed"], "speed" in steps)
        yaw = fit_plane(run, "yaw", signals["yaw"], segments.horizontal, cmds["rudder"], speed,
                        "yaw" in steps, zero=bool(self.zero))
        fit_plane(run, "pitch", signals["pitch"], segments.vertical, cmds["stern"], speed,
                  "pitch" in steps)
        fit_roll(run, signals["roll"], yaw, speed, "roll" in steps, self.gravity)
        heave = self.heave if not self.sway_heave else True
        terms = tuple(k for k, on in (("x_p", self.sway or self.sway_heave),
                                      ("k_w", heave is True or heave == "auto")) if on)
        if terms:
            from uuvgen.identify.kinematic import fit_sway_heave

            values, stderr, more = fit_sway_heave(trajectory, i0, i1, signals, terms,
                                                  quiet=("k_w",) if heave == "auto" else ())
            ledger.set(values)
            ledger.stderr.update(stderr)
            ledger.notes.extend(more)

        self.prior_, self.window_, self.segments_ = prior, (t0, t1), segments
        self.signals_, self.dt_ = signals, dt
        self.commands_used_ = {k: v is not None for k, v in cmds.items()}
        self._store(ledger, prior_params, prior.name, trial_name, source)
        return self

    def _segments(self, trajectory, segments, t0: float, t1: float, trial_name: str):
        """The given segments (which must cover the window), or the window segmented."""
        if segments is None:
            from uuvgen.segment import TrialSegmenter

            seg = copy.deepcopy(self.segmenter or TrialSegmenter())
            seg.t_from, seg.t_to = t0, t1
            if getattr(seg, "trial_name", "trial") == "trial":
                seg.trial_name = trial_name
            return seg.fit(trajectory).segments_
        w0, w1 = segments.window_s
        if w0 > t0 + COVER_TOL_S or w1 < t1 - COVER_TOL_S:
            raise InputError(f"the segments cover {w0:g}..{w1:g} s, not the whole window "
                             f"{t0:g}..{t1:g} s")
        return segments

    def _commands(self, commands, t_all: np.ndarray, t0: float, t1: float, dt: float,
                  prior: LaavParams, notes: list[str]) -> dict[str, list[Switch] | None]:
        """The logged command switches (None: not logged or not used), fins clipped to the
        prior's saturation limits; notes on the gains that cannot be identified."""
        cmds: dict[str, list[Switch] | None] = {}
        use = self.use_commands
        limits = {"rudder": prior.rudder_limit, "stern": prior.stern_limit, "speed": None}
        for name, tol in (("rudder", COMMAND_TOL), ("stern", COMMAND_TOL), ("speed", SPEED_TOL)):
            sw = None
            if use is not False:
                sw = command_switches(commands, name, t_all, t0, t1, tol=tol,
                                      merge_s=max(MERGE_S, MERGE_SAMPLES * dt))
            limit = limits[name]
            if sw is not None and limit is not None:
                for s in sw:
                    s.value = float(np.clip(s.value, -limit, limit))
            cmds[name] = sw
        if use is True and (cmds["rudder"] is None or cmds["stern"] is None):
            raise InputError("the trial logs no rudder/stern commands (/commands); "
                             "identify without commands (use_commands='auto' or False)")
        for k, label in (("rudder", "yaw gain K_dwz"), ("stern", "pitch gain K_ds")):
            if cmds[k] is None:
                what = "stern plane" if k == "stern" else k
                why = (f"the {what} commands are ignored (use_commands=False)" if use is False
                       else f"the trial logs no {what} command")
                notes.append(f"{why}: the {label} is kept from the prior vehicle; the "
                             "dynamics are identified against each segment's steady target")
        return cmds

    def _store(self, ledger: Ledger, prior: LaavParams, prior_name: str, trial_name: str,
               source: dict[str, Any] | None) -> None:
        """The learned attributes and the ``LaavFit``."""
        from uuvgen import __version__

        fits = ledger.fits
        self.rmse_ = {ch: f.rmse for ch, f in fits.items()}
        self.stages_ = {ch: f.stages for ch, f in fits.items()}
        self.history_ = {ch: f.history for ch, f in fits.items() if f.history is not None}
        self.fits_ = {ch: f.record() for ch, f in fits.items()}
        self.problems_ = {ch: f.problem for ch, f in fits.items()}
        self.x_ = {ch: f.x for ch, f in fits.items()}
        self.stderr_, self.spread_ = ledger.stderr, ledger.spread
        self.params_ = dict(ledger.params)
        self.identified_ = dict(ledger.identified)
        self.notes_ = ledger.notes
        params = replace(LaavParams.from_keys(self.params_), rudder_limit=prior.rudder_limit,
                         stern_limit=prior.stern_limit)
        self.result_ = LaavFit(
            params=params, values=self.params_, identified=self.identified_,
            rmse=self.rmse_, stages=self.stages_, stderr=self.stderr_, spread=self.spread_,
            history=self.history_, fits=self.fits_, notes=self.notes_, window=self.window_,
            commands_used=self.commands_used_, prior_name=str(prior_name),
            settings={"optimizer": self.optimizer, "polish": bool(self.polish),
                      "seed": int(self.seed), "population": int(self.population),
                      "generations": int(self.generations)},
            trial_name=trial_name, source=dict(source or {}))
        self.vehicle_ = vehicle_document(self.result_, __version__)
