"""OPTICS in one dimension (uuvgen.segment.reachability) against scikit-learn's estimator,
the independent implementation it specialises, on random clustered sets with ties and noise:
given the same exact distances (metric="precomputed") the same ordering, core and
reachability distances and labels, bit for bit; on the raw features (scikit-learn's own
distances, 1e-14 off by its |a|^2 - 2ab + |b|^2 expansion) the same labels."""

import warnings

import numpy as np
import pytest

from uuvgen.segment.reachability import core_distances, optics_dbscan, optics_ordering

sklearn_cluster = pytest.importorskip("sklearn.cluster",
                                      reason="scikit-learn is the reference (pip install 'uuvgen[dev]')")


def _sets(n_sets: int, seed: int):
    rng = np.random.default_rng(seed)
    for i in range(n_sets):
        k = int(rng.integers(4, 120))
        centres = rng.normal(0.0, 5.0, int(rng.integers(1, 6)))
        x = centres[rng.integers(0, len(centres), k)] + rng.normal(0.0, rng.uniform(0.05, 1.0), k)
        if i % 4 == 0:
            x = np.round(x, 1)                      # repeated values: ties everywhere
        ms = int(rng.integers(2, min(8, k)))
        eps = float(rng.uniform(0.1, 1.0))
        yield x, ms, eps, max(4.0 * eps, 1.0)


@pytest.mark.parametrize("seed", [0, 1])
def test_same_ordering_labels_and_distances_as_sklearn(seed):
    for x, ms, eps, max_eps in _sets(25, seed):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")           # "all reachability values are inf"
            exact = sklearn_cluster.OPTICS(min_samples=ms, cluster_method="dbscan", eps=eps,
                                           max_eps=max_eps, metric="precomputed"
                                           ).fit(np.abs(x[:, None] - x[None, :]))
            raw = sklearn_cluster.OPTICS(min_samples=ms, cluster_method="dbscan", eps=eps,
                                         max_eps=max_eps).fit(x[:, None])
        ordering, core, reach = optics_ordering(x, ms, max_eps)
        labels = optics_dbscan(x, ms, eps, max_eps)
        assert np.array_equal(ordering, exact.ordering_)
        assert np.array_equal(core, exact.core_distances_)
        assert np.array_equal(reach, exact.reachability_)
        assert np.array_equal(labels, exact.labels_)
        assert np.array_equal(labels, raw.labels_)


def test_core_distance_is_the_mth_nearest_by_brute_force():
    rng = np.random.default_rng(3)
    x = rng.normal(0, 1, 80)
    d = np.abs(x[:, None] - x[None, :])
    for m in (1, 2, 5, 80):
        brute = np.sort(d, axis=1)[:, m - 1]
        np.testing.assert_allclose(core_distances(x, m, np.inf), brute, rtol=0, atol=1e-15)
    capped = core_distances(x, 5, 0.1)
    assert np.all(np.isinf(capped[np.sort(d, axis=1)[:, 4] > 0.1]))


def test_two_separated_groups_are_two_clusters_and_a_stray_point_is_noise():
    x = np.r_[np.linspace(0.0, 1.0, 20), np.linspace(10.0, 11.0, 20), 50.0]
    labels = optics_dbscan(x, 3, eps=0.5, max_eps=2.0)
    assert len(set(labels[:20])) == 1 and len(set(labels[20:40])) == 1
    assert labels[0] != labels[20] and labels[0] >= 0 and labels[20] >= 0
    assert labels[40] == -1


def test_bad_parameters_are_refused():
    with pytest.raises(ValueError, match="min_samples"):
        core_distances(np.zeros(3), 4, 1.0)
    with pytest.raises(ValueError, match="eps"):
        optics_dbscan(np.zeros(5), 2, eps=2.0, max_eps=1.0)
