"""OPTICS on a one-dimensional feature: the reachability ordering and its DBSCAN-style
clusters (the clustering of the paper's Sec. 3.1 step 2, window features of one plane).

OPTICS (Ankerst, Breunig, Kriegel and Sander, SIGMOD 1999) orders points by how densely
they are reachable from each other. For a point p with ``min_samples`` = m,

    core distance       c(p) = distance to its m-th nearest point (p itself counted),
                               infinite when that exceeds ``max_eps``;
    reachability of o   r(o) = min over the points p processed before o, within
                               ``max_eps`` of it, of max(c(p), |p - o|).

The next point processed is the unprocessed one of least reachability (the lowest index on
a tie, an infinite one starting a new sweep). Extracting clusters at a radius ``eps``
(Ankerst et al., Sec. 4.1; scikit-learn's ``cluster_method="dbscan"``): walking the
ordering, a point whose reachability exceeds ``eps`` but whose core distance does not
starts a new cluster, one that is not reachable and not core is noise (-1), every other
point joins the current cluster.

This is scikit-learn's ``compute_optics_graph`` + ``cluster_optics_dbscan`` specialised to
one dimension, where the neighbours within a radius are a contiguous run of the sorted
values. Distances are exact, |x_p - x_o|, rounded to 15 decimals as scikit-learn rounds
them; the tests check the ordering, distances and labels equal scikit-learn's run on the
same exact distances (``metric="precomputed"``). On raw features scikit-learn computes some
distances by the expansion |a|^2 - 2ab + |b|^2, 1e-14 off, which can break a tie between
equally reachable points the other way; the labels agree all the same (tested). It exists because
the general estimator costs ``segment`` and ``identify`` about a second to import and a
per-point Python call into the neighbour tree (0.65 s for the 900 windows of a 10 Hz
trial), against milliseconds here; memory is O(n), not O(n^2).
"""

from __future__ import annotations

import numpy as np

#: decimals the distances are rounded to (float64's precision, as scikit-learn does)
DECIMALS = int(np.finfo(np.float64).precision)


def core_distances(x: np.ndarray, min_samples: int, max_eps: float) -> np.ndarray:
    """c(p) of the module doc for every value of ``x`` (n,): the distance to the
    ``min_samples``-th nearest value, itself included; inf beyond ``max_eps``."""
    x = np.asarray(x, float)
    n = len(x)
    m = int(min_samples)
    if not 1 <= m <= n:
        raise ValueError(f"min_samples must be in [1, {n}] (got {min_samples})")
    order = np.argsort(x, kind="stable")
    xs = x[order]
    # the m nearest of a sorted value lie among the m - 1 on each side of it: the
    # m-th smallest of those 2m - 1 distances (itself, 0, among them)
    pad = np.r_[np.full(m - 1, np.inf), xs, np.full(m - 1, np.inf)]
    offsets = np.arange(-(m - 1), m)
    d = np.abs(pad[(np.arange(n) + (m - 1))[:, None] + offsets[None, :]] - xs[:, None])
    kth = np.partition(d, m - 1, axis=1)[:, m - 1]
    out = np.empty(n)
    out[order] = kth
    out[out > max_eps] = np.inf
    return np.around(out, decimals=DECIMALS)


def optics_ordering(x: np.ndarray, min_samples: int, max_eps: float
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(ordering, core distances, reachability) of the values ``x`` (n,)."""
    x = np.asarray(x, float)
    n = len(x)
    core = core_distances(x, min_samples, max_eps)
    reach = np.full(n, np.inf)
    processed = np.zeros(n, bool)
    ordering = np.zeros(n, dtype=np.int64)
    order = np.argsort(x, kind="stable")
    xs = x[order]
    for i in range(n):
        todo = np.flatnonzero(~processed)
        p = int(todo[np.argmin(reach[todo])])
        processed[p] = True
        ordering[i] = p
        if core[p] == np.inf:
            continue
        lo = int(np.searchsorted(xs, x[p] - max_eps, side="left"))
        hi = int(np.searchsorted(xs, x[p] + max_eps, side="right"))
        near = order[lo:hi]
        near = near[np.abs(x[near] - x[p]) <= max_eps]
        near = near[~processed[near]]
        if not near.size:
            continue
        r = np.around(np.maximum(np.abs(x[near] - x[p]), core[p]), decimals=DECIMALS)
        better = r < reach[near]
        reach[near[better]] = r[better]
    return ordering, core, reach


def dbscan_labels(ordering: np.ndarray, core: np.ndarray, reach: np.ndarray,
                  eps: float) -> np.ndarray:
    """Cluster labels (0, 1, ...; -1 noise) at radius ``eps`` from an OPTICS ordering."""
    labels = np.zeros(len(core), dtype=np.int64)
    far = reach > eps
    near_core = core <= eps
    labels[ordering] = np.cumsum(far[ordering] & near_core[ordering]) - 1
    labels[far & ~near_core] = -1
    return labels


def optics_dbscan(x: np.ndarray, min_samples: int, eps: float, max_eps: float
                  ) -> np.ndarray:
    """Labels of the values ``x`` (n,): OPTICS with ``min_samples`` and ``max_eps``,
    clusters extracted at ``eps`` <= ``max_eps`` (``sklearn.cluster.OPTICS(min_samples,
    cluster_method="dbscan", eps, max_eps).fit(x[:, None]).labels_``)."""
    if not eps <= max_eps:
        raise ValueError(f"eps must be <= max_eps (got {eps} > {max_eps})")
    ordering, core, reach = optics_ordering(x, min_samples, max_eps)
    return dbscan_labels(ordering, core, reach, eps)
