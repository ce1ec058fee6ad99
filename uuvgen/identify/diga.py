"""The optimisers of ``identify``: DIGA (paper Sec. 3.2, Table 1), scipy's differential
evolution for comparison, and a local least-squares polish.

All three minimise a function of a *population*: ``func(X) -> f`` with ``X`` of shape
(P, d) in the unit cube (each parameter mapped from its physical bounds) and ``f`` of
shape (P,), so a whole generation is one vectorised call.

DIGA, the Dynamic Immune Genetic Algorithm, as this module reads Sec. 3.2 ("two-layer
cooperative optimisation: the outer layer adjusts the crossover and mutation rates by a
linear adaptive strategy; the inner layer runs the genetic search with these rates,
with vaccination to keep the population diverse"):

* **Encoding**: real numbers in [0, 1]^d (Table 1: real-number encoding).
* **Outer layer** (every generation): the linear adaptive rates of Srinivas and Patnaik
  (1994). With ``q = (f - f_min) / (f_avg - f_min)`` clipped to [0, 1] (0 = the best,
  1 = average or worse), a pairing's crossover rate is ``pc = pc0 (0.5 + 0.5 q)`` (q of
  its better parent) and a child's per-gene mutation rate
  ``pm = pm0 (0.25 + 0.75 q)``, from the base rates of Table 1 (0.85, 0.08): good
  individuals are disrupted less, poor ones explored more. The mutation step (Gaussian,
  reflected at the bounds) shrinks linearly from 0.25 to 0.02 of the range over the run.
* **Inner layer**: binary tournament on rank plus *antibody concentration* (the share of
  the population within 5 % of the range of an individual: crowded individuals are
  selected less, the immune system's suppression of similar antibodies), blend crossover
  (BLX-0.3), mutation.
* **Vaccination**: the vaccine is extracted from the best ``vaccine`` share (Table 1:
  30 %): per gene, the mean and spread of that elite. A child is vaccinated with
  probability ``vaccination`` (0.3): one random gene is redrawn from the vaccine's normal
  distribution.
* **Immune selection**: parents and children compete (mu + lambda); individuals are kept
  best first, and one closer than 1e-4 of the range to a kept one is suppressed (unless
  the population would fall short), so clones do not take over.

Seeded with ``numpy.random.default_rng(seed)``: the same seed gives the same run.

Both global optimisers are classes with one interface (``Optimizer``): hyperparameters in
the constructor, ``validate()``, ``minimize(func, dim, *, x0=None, callback=None) ->
OptimResult``; ``make_optimizer(name, **settings)`` builds one by name (``OPTIMIZERS``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from uuvgen._estimator import ParameterError, ParamsMixin

PopulationFunc = Callable[[np.ndarray], np.ndarray]
Callback = Callable[[int, float], None]

#: BLX-alpha crossover: children drawn from the parents' interval widened by this share
BLX_ALPHA = 0.3
#: the elite whose spread ``OptimResult.elite`` reports (the identification's "spread")
ELITE_SHARE = 0.3
#: antibody concentration: the share of the population within this distance (unit cube,
#: per sqrt(d)) of an individual
CROWDING_RADIUS = 0.05


@dataclass
class OptimResult:
    """Best point ``x`` (unit cube) and value ``fun``; the final ``population`` and its
    ``fitness``; ``history`` per generation (``best``, ``mean``, ``crossover``,
    ``mutation``, ``diversity``); ``evaluations`` individual evaluations."""

    x: np.ndarray
    fun: float
    population: np.ndarray
    fitness: np.ndarray
    history: dict[str, np.ndarray] = field(default_factory=dict)
    evaluations: int = 0
    method: str = "diga"

    def elite(self, share: float = ELITE_SHARE) -> np.ndarray:
        n = max(2, int(math.ceil(share * len(self.fitness))))
        return self.population[np.argsort(self.fitness, kind="stable")[:n]]


class Optimizer(Protocol):
    """A global optimiser of a population function over the unit cube."""

    population: int
    generations: int

    def validate(self) -> None: ...

    def get_params(self) -> dict[str, Any]: ...

    def minimize(self, func: PopulationFunc, dim: int, *, x0: np.ndarray | None = None,
                 callback: Callback | None = None) -> OptimResult: ...


def _check_budget(population: int, generations: int, min_population: int) -> None:
    if population < min_population:
        raise ParameterError("population", f"expected >= {min_population} (got {population})")
    if generations < 1:
        raise ParameterError("generations", f"expected >= 1 (got {generations})")


class Diga(ParamsMixin):
    """The Dynamic Immune Genetic Algorithm (Table 1 defaults). ``minimize(func, dim)``.

    ``vaccine`` is Table 1's vaccine extraction ratio (the elite share the vaccine is
    drawn from), ``vaccination`` the probability that a child is vaccinated.
    """

    def __init__(self, *, population: int = 50, generations: int = 200,
                 crossover: float = 0.85, mutation: float = 0.08, vaccine: float = 0.3,
                 vaccination: float = 0.3, seed: int | None = 0):
        self.population = population
        self.generations = generations
        self.crossover = crossover
        self.mutation = mutation
        self.vaccine = vaccine
        self.vaccination = vaccination
        self.seed = seed

    def validate(self) -> None:
        """Raise ``ParameterError`` on a setting outside its range."""
        _check_budget(self.population, self.generations, 4)
        for name in ("crossover", "mutation", "vaccine", "vaccination"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ParameterError(name, f"rate must be in [0, 1] (got {v})")

    def minimize(self, func: PopulationFunc, dim: int, *, x0: np.ndarray | None = None,
                 callback: Callback | None = None) -> OptimResult:
        """Minimise ``func`` (population -> values) over [0, 1]^dim."""
        self.validate()
        rng = np.random.default_rng(self.seed)
        n = self.population
        pop = rng.random((n, dim))
        if x0 is not None:
            pop[0] = np.clip(np.asarray(x0, float), 0.0, 1.0)
        fit = _finite(func(pop))
        evals = n
        hist = {k: np.zeros(self.generations) for k in
                ("best", "mean", "crossover", "mutation", "diversity")}
        n_elite = max(2, int(math.ceil(self.vaccine * n)))
        g_total = self.generations
        for g in range(g_total):
            s = g / max(g_total - 1, 1)
            # ---- outer layer: linear adaptive rates
            ok = np.isfinite(fit)
            f_min = float(fit[ok].min()) if ok.any() else 0.0
            f_avg = float(fit[ok].mean()) if ok.any() else 0.0
            spread = f_avg - f_min
            q = np.ones(n)
            if spread > 0:
                q[ok] = np.clip((fit[ok] - f_min) / spread, 0.0, 1.0)
            # ---- immune concentration (crowding) and tournament selection
            dist = _pairwise(pop) / math.sqrt(dim)
            conc = np.mean(dist < CROWDING_RADIUS, axis=1)
            rank = np.argsort(np.argsort(fit, kind="stable"), kind="stable") / max(n - 1, 1)
            score = rank + conc
            a = rng.integers(0, n, size=(2, n))
            parents = np.where(score[a[0]] <= score[a[1]], a[0], a[1])
            p1, p2 = parents[0::2], parents[1::2]
            # ---- crossover (BLX-0.3) at the pairing's adaptive rate
            pc = self.crossover * (0.5 + 0.5 * np.minimum(q[p1], q[p2]))
            do = rng.random(len(p1)) < pc
            alpha = BLX_ALPHA
            lam = rng.uniform(-alpha, 1 + alpha, size=(len(p1), dim))
            lam2 = rng.uniform(-alpha, 1 + alpha, size=(len(p1), dim))
            x1, x2 = pop[p1], pop[p2]
            c1 = np.where(do[:, None], x1 + lam * (x2 - x1), x1)
            c2 = np.where(do[:, None], x2 + lam2 * (x1 - x2), x2)
            kids = np.vstack([c1, c2])[:n]
            kid_q = np.r_[q[p1], q[p2]][:n]
            # ---- mutation at the child's adaptive rate, step shrinking with the run
            pm = self.mutation * (0.25 + 0.75 * kid_q)
            step = 0.25 * (1 - s) + 0.02 * s
            mut = rng.random((n, dim)) < pm[:, None]
            kids = kids + mut * rng.normal(0.0, step, size=(n, dim))
            # ---- vaccination from the elite
            order = np.argsort(fit, kind="stable")
            elite = pop[order[:n_elite]]
            v_mean = elite.mean(axis=0)
            v_std = np.maximum(elite.std(axis=0), 1e-4)
            vac = rng.random(n) < self.vaccination
            genes = rng.integers(0, dim, size=n)
            draws = rng.normal(v_mean[genes], v_std[genes])
            kids[vac, genes[vac]] = draws[vac]
            kids = _reflect(kids)
            kid_fit = _finite(func(kids))
            evals += n
            # ---- immune selection: (mu + lambda), clones suppressed
            pool = np.vstack([pop, kids])
            pool_fit = np.r_[fit, kid_fit]
            pop, fit = _survivors(pool, pool_fit, n, 1e-4 * math.sqrt(dim))
            hist["best"][g] = fit[0]
            hist["mean"][g] = float(np.mean(fit[np.isfinite(fit)])) if np.isfinite(fit).any() \
                else np.inf
            hist["crossover"][g] = float(np.mean(pc))
            hist["mutation"][g] = float(np.mean(pm))
            hist["diversity"][g] = float(np.mean(dist))
            if callback is not None:
                callback(g, float(fit[0]))
        return OptimResult(x=pop[0].copy(), fun=float(fit[0]), population=pop, fitness=fit,
                           history=hist, evaluations=evals, method="diga")


def _finite(f: np.ndarray) -> np.ndarray:
    f = np.asarray(f, float)
    return np.where(np.isfinite(f), f, np.inf)


def _pairwise(x: np.ndarray) -> np.ndarray:
    sq = np.sum(x * x, axis=1)
    d2 = sq[:, None] + sq[None, :] - 2.0 * (x @ x.T)
    return np.sqrt(np.maximum(d2, 0.0))


def _reflect(x: np.ndarray) -> np.ndarray:
    x = np.abs(x)
    x = np.where(x > 1.0, 2.0 - x, x)
    return np.clip(x, 0.0, 1.0)


def _survivors(pool: np.ndarray, fit: np.ndarray, n: int, tol: float):
    """The best ``n`` of ``pool``, clones suppressed: of individuals falling in one cell
    of a grid of spacing ``tol`` only the best survives, unless the population would
    fall short (then the best suppressed ones fill it)."""
    order = np.lexsort((np.arange(len(fit)), fit))
    cells = np.floor(pool[order] / tol).astype(np.int64)
    _, first = np.unique(cells, axis=0, return_index=True)
    unique_mask = np.zeros(len(order), bool)
    unique_mask[first] = True
    chosen = order[unique_mask]
    if len(chosen) < n:
        chosen = np.r_[chosen, order[~unique_mask][:n - len(chosen)]]
    chosen = chosen[np.lexsort((chosen, fit[chosen]))][:n]
    return pool[chosen].copy(), fit[chosen].copy()


class DifferentialEvolution(ParamsMixin):
    """scipy's ``differential_evolution`` on DIGA's budget (about ``population``
    individuals for ``generations`` generations), vectorised, unpolished."""

    def __init__(self, *, population: int = 50, generations: int = 200,
                 seed: int | None = 0):
        self.population = population
        self.generations = generations
        self.seed = seed

    def validate(self) -> None:
        _check_budget(self.population, self.generations, 1)

    def minimize(self, func: PopulationFunc, dim: int, *, x0: np.ndarray | None = None,
                 callback: Callback | None = None) -> OptimResult:
        """Minimise ``func`` (population -> values) over [0, 1]^dim."""
        from scipy.optimize import differential_evolution as de

        self.validate()
        popsize = max(1, int(math.ceil(self.population / max(dim, 1))))
        best: list[float] = []
        state = {"evals": 0}

        def f(x):
            x = np.asarray(x, float).reshape(dim, -1).T  # scipy passes (dim, S)
            state["evals"] += x.shape[0]
            return _finite(func(x))

        def cb(intermediate_result):
            best.append(float(intermediate_result.fun))
            if callback is not None:
                callback(len(best) - 1, best[-1])

        res = de(f, [(0.0, 1.0)] * dim, popsize=popsize, maxiter=self.generations,
                 seed=self.seed, vectorized=True, updating="deferred", polish=False, tol=0.0,
                 atol=0.0, x0=None if x0 is None else np.clip(x0, 0, 1), callback=cb)
        pop = np.asarray(res.population, float)
        energies = np.asarray(res.population_energies, float)
        order = np.argsort(energies, kind="stable")
        hist = {"best": np.asarray(best), "mean": np.full(len(best), np.nan)}
        return OptimResult(x=np.asarray(res.x, float), fun=float(res.fun),
                           population=pop[order], fitness=energies[order], history=hist,
                           evaluations=state["evals"], method="de")


#: optimiser name -> class
OPTIMIZERS: dict[str, type[Diga] | type[DifferentialEvolution]] = {
    "diga": Diga, "de": DifferentialEvolution}


def make_optimizer(name: str, **settings: Any) -> Optimizer:
    """The optimiser ``name`` (``OPTIMIZERS``) with those of ``settings`` it takes (the
    others belong to the other optimiser and are ignored), validated."""
    cls = OPTIMIZERS.get(name)
    if cls is None:
        raise ParameterError("optimizer", f"expected {' or '.join(OPTIMIZERS)} (got {name!r})")
    names = set(cls._param_names())
    opt = cls(**{k: v for k, v in settings.items() if k in names})
    opt.validate()
    return opt


def polish(residuals: Callable[[np.ndarray], np.ndarray], x0: np.ndarray, *,
           max_nfev: int = 200) -> tuple[np.ndarray, float, object]:
    """Local least squares (``scipy.optimize.least_squares``, trust region reflective)
    from ``x0`` in the unit cube. Returns (x, rmse, the scipy result)."""
    from scipy.optimize import least_squares

    x0 = np.clip(np.asarray(x0, float), 1e-9, 1 - 1e-9)
    res = least_squares(residuals, x0, bounds=(0.0, 1.0), method="trf", x_scale=1.0,
                        diff_step=1e-7, max_nfev=max_nfev, xtol=1e-12, ftol=1e-12,
                        gtol=1e-12)
    r = np.asarray(res.fun, float)
    return np.asarray(res.x, float), float(np.sqrt(np.mean(r * r))), res
