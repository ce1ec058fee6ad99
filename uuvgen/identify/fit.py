"""One channel's fit: global search, least-squares polish and onset refinement of a
``ChannelProblem``, with its uncertainty and quality notes.

``fit_channel(build, spans, search)`` is the pure core every channel shares: ``build``
turns spans into the channel's ``ChannelProblem``; ``search`` holds how to solve it (the
optimiser, polish, refinement passes, the global search's sample rate, a progress
callback). The result, a ``ChannelFit``, carries the problem at its final onsets, the
optimum (unit cube), the stages' RMSE, the optimiser's history and elite, and notes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uuvgen.errors import InputError
from uuvgen.identify.diga import Optimizer, OptimResult, polish
from uuvgen.identify.objectives import ChannelProblem, polish_with_onsets
from uuvgen.identify.spans import Spans
from uuvgen.model.params import SIGNALS, channel_key

#: the global search sees at most this many samples per second (the polish and the onset
#: refinement see all): 1 Hz, the rate of the 1-Hz logs, which identify as well as 10-Hz
#: ones. On trial G's 10-Hz window 2 Hz took 2 s longer and moved the vehicle in its 6th
#: digit; the walkthrough's hit rates and RMSE are unchanged on G, A and K
GLOBAL_RATE_HZ = 1.0
#: a searched parameter within this of its bound (unit cube) is "at the bound"
AT_BOUND = 1e-3
#: a channel whose model explains less than this share of its signal's variance is noted
EXPLAINED_SHARE = 0.5
#: central-difference step of the Jacobian for the standard errors (unit cube)
JACOBIAN_STEP = 1e-6

Progress = Callable[[str, int, int], None]


@dataclass(frozen=True)
class Search:
    """How a channel problem is solved. ``optimizer``: the global search; ``polish``:
    least squares from its optimum; ``refine_passes``: onset refinements where switch times
    are uncertain; ``dt``: the trial's sample interval (s; the global search thins a log
    faster than ``GLOBAL_RATE_HZ``); ``progress(channel, generation, generations)``."""

    optimizer: Optimizer
    polish: bool = True
    refine_passes: int = 2
    dt: float = 1.0
    progress: Progress | None = None


@dataclass
class ChannelFit:
    """A solved channel: ``problem`` at its final onsets, optimum ``x`` (unit cube),
    ``rmse`` (SI), ``stages`` (see ``LaavIdentifier.stages_``), the global search's
    ``history`` and ``elite`` (physical units; None without a search) and ``notes``."""

    channel: str
    problem: ChannelProblem
    x: np.ndarray
    rmse: float
    stages: dict[str, Any]
    history: dict[str, np.ndarray] | None = None
    elite: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def spans(self) -> Spans:
        return self.problem.spans

    @property
    def theta(self) -> np.ndarray:
        """The optimum in physical units, (1, d)."""
        return self.problem.from_unit(self.x[None, :]) if len(self.x) else np.zeros((1, 0))

    def evaluation(self) -> dict[str, np.ndarray]:
        return self.problem.evaluate(self.theta)

    def values(self) -> dict[str, float]:
        """Every parameter of the channel problem (searched and fixed) at the optimum."""
        return {k: float(v[0]) for k, v in self.problem.full(self.theta).items()}

    def record(self) -> dict[str, Any]:
        """Per-sample and per-span details: the report's content (``LaavIdentifier.fits_``)."""
        prob = self.problem
        theta = self.theta
        ev = prob.evaluate(theta)
        u = prob.spans
        ends = np.r_[u.start[1:], prob.t_end]
        return {
            "t": prob.t, "measured": prob.y, "model": ev["model"][0],
            "residual": ev["residuals"][0], "unit": prob.span_of,
            "units": {"start_s": u.start.copy(), "end_s": ends, "target": ev["targets"][0],
                      "initial_value": prob.y0, "initial_rate": prob.v0,
                      "command": u.command.copy(), "speed": np.asarray(u.speed, float),
                      "yaw_rate": np.asarray(u.yaw_rate, float),
                      "turning": np.asarray(u.turning, bool), "source": list(u.source),
                      "samples": prob.counts},
            "mode": prob.mode, "params": {p.name: float(theta[0, i])
                                          for i, p in enumerate(prob.params)},
            "linear": float(ev["linear"][0]),
        }


def global_search(prob: ChannelProblem, search: Search, *, x0: np.ndarray | None = None,
                  channel: str = "") -> OptimResult:
    """The optimiser's run on ``prob``, thinned to ``GLOBAL_RATE_HZ`` (the polish and the
    onset refinement use every sample)."""
    stride = max(1, int(math.floor(1.0 / (search.dt * GLOBAL_RATE_HZ) + 1e-9)))
    thin = prob.thinned(stride)
    cb = None
    if search.progress is not None:
        report, total = search.progress, search.optimizer.generations

        def cb(g: int, f: float) -> None:
            report(channel, g + 1, total)
    return search.optimizer.minimize(thin.objective_unit, len(prob.params), x0=x0,
                                     callback=cb)


def fit_channel(channel: str, build: Callable[[Spans], ChannelProblem], spans: Spans,
                search: Search) -> ChannelFit:
    """Global search, polish and onset refinement of ``build(spans)``."""
    prob = build(spans)
    if prob.n_samples == 0:
        raise InputError(f"{channel}: the window holds no samples")
    if not prob.params:
        return ChannelFit(channel, prob, np.zeros(0), float(prob.rmse(np.zeros((1, 0)))[0]),
                          {})
    glob = global_search(prob, search, channel=channel)
    history = {k: np.asarray(v) for k, v in glob.history.items()}
    # stages, each on the problem it solved: the global optimum and its polish on the
    # first onsets; the final fit after the onsets are refined
    x_glob = glob.x
    x = x_glob
    f_glob = float(prob.objective_unit(x_glob[None, :])[0])   # every sample
    stage: dict[str, Any] = {"method": glob.method, "global": f_glob}
    if search.polish:
        x, f_pol, _ = polish(prob.residuals_unit, x)
        if f_pol > f_glob:            # never worse than where it started
            x, f_pol = x_glob, f_glob
        stage["polish"] = f_pol
        stage["best"] = "polish" if f_pol < f_glob else glob.method
    else:
        stage["best"] = glob.method
    refined = bool(np.any(spans.refine & (spans.hi > spans.lo)))
    if refined:
        for _ in range(search.refine_passes):
            prob = prob.with_starts(prob.refine_onsets(prob.from_unit(x[None, :])))
            if search.polish:
                prob, x = polish_with_onsets(prob, x)
            else:
                glob = global_search(prob, search, x0=x, channel=channel)
                x = glob.x
    f_fin = float(prob.objective_unit(x[None, :])[0])
    stage["final"] = f_fin
    stage["onsets_refined"] = refined
    return ChannelFit(channel, prob, x, f_fin, stage, history, prob.from_unit(glob.elite()),
                      quality_notes(channel, prob, x, f_fin))


def quality_notes(channel: str, prob: ChannelProblem, x: np.ndarray, rmse: float) -> list[str]:
    """Notes on parameters that end on a search bound and on a channel the model explains
    poorly."""
    notes = []
    theta = prob.from_unit(x[None, :])[0]
    for i, p in enumerate(prob.params):
        if x[i] < AT_BOUND or x[i] > 1 - AT_BOUND:
            key = channel_key(channel, p.name)
            side = "lower" if x[i] < 0.5 else "upper"
            notes.append(
                f"{channel}: {key} = {theta[i]:.5g} is at the {side} bound of its "
                f"search range [{p.lo:g}, {p.hi:g}]: the trial does not determine it "
                "beyond that" + (" (the surge responds like a first-order lag)"
                                 if key == "xi_1" and side == "lower" else ""))
    var = float(np.var(prob.y)) if prob.n_samples else 0.0
    if var > 0:
        share = 1.0 - rmse * rmse / var
        if share < EXPLAINED_SHARE:
            sig = SIGNALS[channel]
            notes.append(
                f"{channel}: the LAAV model explains {max(share, 0.0):.0%} of the "
                f"{sig.name}'s variance over the window (RMSE {rmse * sig.factor:.3g} "
                f"{sig.unit}): the vehicle or the manoeuvres are outside the model's regime")
    return notes


def uncertainty(fit: ChannelFit, names: dict[str, str], linear: str | None = None
                ) -> tuple[dict[str, float], dict[str, float]]:
    """Standard errors and elite spreads (SI) of the searched parameters named in ``names``
    (problem name -> key) and of the linearly solved one (key ``linear``).

    Standard errors from the Jacobian of the residuals (central differences in the unit
    cube, mapped to physical units): cov = s^2 (J^T J)^+, s^2 = RSS / dof. The linear
    parameter's variance adds its own least-squares variance s^2 / |g|^2 and the
    propagation (dc/dtheta) cov (dc/dtheta)^T through the searched ones.
    """
    stderr: dict[str, float] = {}
    spread: dict[str, float] = {}
    x, prob, elite = fit.x, fit.problem, fit.elite
    if not len(x):
        return stderr, spread
    jac, dlin = _jacobian(prob, x)
    theta = prob.from_unit(x[None, :])[0]
    r = prob.evaluate(theta[None, :])["residuals"][0]
    dof = max(len(r) - len(x) - 1, 1)
    s2 = float(np.sum(r * r)) / dof                       # s^2 = RSS / dof
    cov = s2 * np.linalg.pinv(jac.T @ jac)                 # cov = s^2 (J^T J)^+
    for i, p in enumerate(prob.params):
        if p.name in names:
            stderr[names[p.name]] = float(math.sqrt(max(cov[i, i], 0.0)))
    if elite is not None:
        for i, p in enumerate(prob.params):
            if p.name in names:
                spread[names[p.name]] = float(np.std(elite[:, i]))
    if linear is not None:
        g = linear_basis(prob, theta)
        gg = float(np.sum(g * g))
        var_c = s2 / gg if gg > 0 else math.nan            # var(c | theta) = s^2 / |g|^2
        var = var_c + float(dlin @ cov @ dlin)             # + (dc/dtheta) cov (dc/dtheta)^T
        stderr[linear] = float(math.sqrt(max(var, 0.0)))
        if elite is not None and len(elite):
            spread[linear] = float(np.std(prob.evaluate(elite)["linear"]))
    return stderr, spread


def _jacobian(prob: ChannelProblem, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d residuals / d theta (M, d) and d linear / d theta (d,) by central differences."""
    cols, dlin = [], []
    for i in range(len(x)):
        xp, xm = x.copy(), x.copy()
        xp[i] = min(x[i] + JACOBIAN_STEP, 1.0)
        xm[i] = max(x[i] - JACOBIAN_STEP, 0.0)
        step = xp[i] - xm[i]
        ep = prob.evaluate(prob.from_unit(xp[None, :]))
        em = prob.evaluate(prob.from_unit(xm[None, :]))
        tp = prob.from_unit(xp[None, :])[0, i]
        tm = prob.from_unit(xm[None, :])[0, i]
        dth = (tp - tm) if tp != tm else step
        cols.append((ep["residuals"][0] - em["residuals"][0]) / dth)
        dlin.append((ep["linear"][0] - em["linear"][0]) / dth)
    return np.column_stack(cols), np.asarray(dlin)


def linear_basis(prob: ChannelProblem, theta: np.ndarray) -> np.ndarray:
    """g (M,): the residuals' derivative with respect to the linear parameter (gain or
    trim) at ``theta`` (d,): the model is f + (a + c g) on every sample."""
    h, _ = prob.basis(theta[None, :])
    if prob.mode == "gain":
        s = prob.gain_scale(prob.full(theta[None, :]))
        return (s[:, prob.span_of] * h)[0]
    uu = np.asarray(prob.spans.speed, float)
    return ((uu * uu)[prob.span_of][None, :] * h)[0]
