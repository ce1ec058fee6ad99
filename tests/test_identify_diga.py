"""DIGA (Table 1) and the comparison optimisers on test functions: they find the minimum,
evaluate a whole generation per call, are reproducible from a seed, and keep the
population diverse."""

from __future__ import annotations

import numpy as np
import pytest

from uuvgen.errors import ParameterError
from uuvgen.identify.diga import OPTIMIZERS, DifferentialEvolution, Diga, make_optimizer, polish


def _rastrigin(center):
    center = np.asarray(center, float)

    def f(x):
        z = 10.0 * (np.atleast_2d(x) - center)
        return 10 * z.shape[1] + np.sum(z * z - 10 * np.cos(2 * np.pi * z), axis=1)

    return f


def test_diga_finds_the_global_minimum_of_a_multimodal_function():
    f = _rastrigin([0.37, 0.71, 0.2])
    res = Diga(seed=1).minimize(f, 3)
    assert res.fun < 1e-3
    np.testing.assert_allclose(res.x, [0.37, 0.71, 0.2], atol=2e-3)
    assert res.evaluations == 50 * 201
    assert res.history["best"].shape == (200,)
    assert np.all(np.diff(res.history["best"]) <= 0)       # elitist
    # the outer layer's rates stay within the Table 1 base values
    assert np.all(res.history["crossover"] <= 0.85 + 1e-12)
    assert np.all(res.history["mutation"] <= 0.08 + 1e-12)


def test_one_vectorised_call_per_generation_and_same_seed_same_run():
    calls = []

    def f(x):
        calls.append(x.shape)
        return np.sum((x - 0.3) ** 2, axis=1)

    a = Diga(generations=30, seed=5).minimize(f, 2)
    assert calls[0] == (50, 2) and len(calls) == 31
    b = Diga(generations=30, seed=5).minimize(f, 2)
    np.testing.assert_array_equal(a.population, b.population)
    c = Diga(generations=30, seed=6).minimize(f, 2)
    assert not np.array_equal(a.population, c.population)


def test_immune_selection_keeps_no_clones():
    res = Diga(generations=100, seed=0).minimize(lambda x: np.sum((x - 0.5) ** 2, axis=1), 2)
    cells = np.floor(res.population / (1e-4 * np.sqrt(2)))
    assert len(np.unique(cells, axis=0)) >= len(res.population) - 1


def test_bad_settings_are_refused():
    for kw in ({"population": 2}, {"generations": 0}, {"crossover": 1.5}, {"mutation": -0.1}):
        with pytest.raises(ParameterError):
            Diga(**kw).minimize(lambda x: np.zeros(len(x)), 2)


def test_differential_evolution_and_polish():
    f = _rastrigin([0.25, 0.6])
    res = DifferentialEvolution(seed=3).minimize(f, 2)
    assert res.method == "de" and res.fun < 1e-2
    target = np.array([0.25, 0.6])
    x, rmse, _ = polish(lambda x: 3.0 * (x - target), res.x)
    np.testing.assert_allclose(x, target, atol=1e-9)
    assert rmse < 1e-9


def test_a_bad_setting_names_its_parameter():
    for key, value in (("population", 2), ("generations", 0), ("crossover", 1.5),
                       ("vaccination", 2.0)):
        with pytest.raises(ParameterError) as exc:
            Diga(**{key: value}).validate()
        assert exc.value.parameters == (key,) and str(exc.value).startswith(f"{key}: ")
    with pytest.raises(ParameterError) as exc:
        make_optimizer("sa")
    assert exc.value.parameters == ("optimizer",)


def test_both_optimisers_share_one_interface_and_derive_their_parameters():
    f = _rastrigin([0.3, 0.7])
    for name, cls in OPTIMIZERS.items():
        opt = make_optimizer(name, population=20, generations=40, seed=2, crossover=0.9)
        assert isinstance(opt, cls)
        # the parameters are the constructor's signature; DE ignores DIGA's own settings
        assert set(opt.get_params()) == set(cls._param_names())
        assert opt.get_params()["population"] == 20 and opt.get_params()["seed"] == 2
        seen: list[int] = []
        res = opt.minimize(f, 2, callback=lambda g, best, seen=seen: seen.append(g))
        assert res.method == name and res.x.shape == (2,) and seen[:3] == [0, 1, 2]
        again = cls(**opt.get_params()).minimize(f, 2)
        np.testing.assert_array_equal(res.x, again.x)
    with pytest.raises(ParameterError):
        Diga().set_params(speed=3)


def test_vaccination_probability_is_a_parameter_not_the_elite_share():
    f = _rastrigin([0.25, 0.6])
    base = Diga(generations=20, seed=4).minimize(f, 2)
    assert base.x.tolist() == Diga(generations=20, seed=4, vaccination=0.3).minimize(f, 2).x.tolist()
    assert base.x.tolist() != Diga(generations=20, seed=4, vaccination=0.0).minimize(f, 2).x.tolist()
