"""DBSCAN clustering of the filtered points and the leg-like clusters (paper Sec. II-D).

"The system employs a DBSCAN algorithm to identify clusters within the laser data." Clusters
are kept as legs by their extent (width) and point count; walls give long clusters (rejected
by width) and their sparse far returns give few-point clusters (rejected by count).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree


@dataclass(frozen=True)
class LegCluster:
    """A leg-like cluster in the base frame."""

    centroid: np.ndarray  # (2,) [m], moved away from the sensor by the centre offset
    width_m: float  # largest distance between two of its points
    n_points: int


def dbscan_labels(points: np.ndarray, eps_m: float, min_samples: int) -> np.ndarray:
    """DBSCAN labels (-1 = noise) of finite points (N, 2), the same as scikit-learn's
    ``DBSCAN(eps_m, min_samples).fit_predict`` (Ester et al. 1996; the tests compare them).

    Why not sklearn itself: on the few hundred points of a scan its per-call checks and joblib's
    dispatch cost more than the clustering (a sixth of a study trial's CPU, docs/experiments.md),
    and its brute-force search runs OpenMP threads that stall when other processes load the
    cores. The same definition, in C-backed steps:
    - neighbours: pairs at most ``eps_m`` apart (k-d tree); a point counts itself, so it is a
      core point with at least ``min_samples - 1`` neighbours;
    - clusters: the connected components of the core points' neighbour graph, numbered as
      sklearn expands them, in the order of their lowest-index core point;
    - a border point (not core, a core neighbour) joins the lowest-numbered cluster among its
      core neighbours' (sklearn expands each cluster whole before it starts the next, so the
      first to reach the point is the lowest-numbered).
    """
    n = len(points)
    labels = np.full(n, -1, dtype=np.intp)
    if n == 0:
        return labels
    pairs = cKDTree(points).query_pairs(eps_m, output_type="ndarray")  # (M, 2), i < j
    core = np.bincount(pairs.ravel(), minlength=n) + 1 >= min_samples
    core_idx = np.flatnonzero(core)
    if core_idx.size == 0:
        return labels
    both = pairs[core[pairs[:, 0]] & core[pairs[:, 1]]]
    graph = coo_matrix((np.ones(len(both)), (both[:, 0], both[:, 1])), shape=(n, n))
    _n_comp, comp = connected_components(graph, directed=False)
    # component -> cluster number, by the first core point (in index order) of each component
    comps, first = np.unique(comp[core_idx], return_index=True)
    number = np.empty(comp.max() + 1, dtype=np.intp)
    number[comps[np.argsort(first)]] = np.arange(len(comps))
    labels[core_idx] = number[comp[core_idx]]
    one = pairs[core[pairs[:, 0]] != core[pairs[:, 1]]]  # a core point and a non-core one
    if len(one):
        c_first = core[one[:, 0]]
        border = np.where(c_first, one[:, 1], one[:, 0])
        of_core = labels[np.where(c_first, one[:, 0], one[:, 1])]
        best = np.full(n, np.iinfo(np.intp).max, dtype=np.intp)
        np.minimum.at(best, border, of_core)
        reached = best < np.iinfo(np.intp).max
        labels[reached] = best[reached]
    return labels


def _extent(p: np.ndarray) -> float:
    d = p[:, None, :] - p[None, :, :]
    return float(np.sqrt((d * d).sum(-1).max()))


def leg_clusters(
    points: np.ndarray,
    sensor_xy: np.ndarray,
    eps_m: float,
    min_samples: int,
    min_width_m: float,
    max_width_m: float,
    min_points: int,
    max_points: int,
    centre_offset_m: float,
) -> list[LegCluster]:
    """The leg-like clusters of points (N, 2) in the base frame, seen from sensor_xy (2,)."""
    labels = dbscan_labels(points, eps_m, min_samples)
    out: list[LegCluster] = []
    if labels.size == 0:
        return out
    for k in range(int(labels.max()) + 1):
        p = points[labels == k]
        n = len(p)
        if n < min_points or n > max_points:
            continue
        w = _extent(p)
        if w < min_width_m or w > max_width_m:
            continue
        c = p.mean(axis=0)
        ray = c - sensor_xy
        dist = float(np.hypot(*ray))
        if dist > 1e-6:
            c = c + ray / dist * centre_offset_m
        out.append(LegCluster(c, w, n))
    return out
