"""DBSCAN clustering of the filtered points and the leg-like clusters (paper Sec. II-D).

"The system employs a DBSCAN algorithm to identify clusters within the laser data." Clusters
are kept as legs by their extent (width) and point count; walls give long clusters (rejected
by width) and their sparse far returns give few-point clusters (rejected by count).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sklearn
from sklearn.cluster import DBSCAN


@dataclass(frozen=True)
class LegCluster:
    """A leg-like cluster in the base frame."""

    centroid: np.ndarray  # (2,) [m], moved away from the sensor by the centre offset
    width_m: float  # largest distance between two of its points
    n_points: int


def dbscan_labels(points: np.ndarray, eps_m: float, min_samples: int) -> np.ndarray:
    """scikit-learn DBSCAN labels (-1 = noise) of finite points (N, 2)."""
    if len(points) == 0:
        return np.zeros(0, dtype=int)
    # the points are finite by construction (ranges_to_points): skip sklearn's per-call checks,
    # which cost more than the clustering itself on a few hundred points. A ball tree, not
    # "brute": brute force runs OpenMP threads that stall (x20) when other processes load the
    # cores; the tree search is single-threaded
    with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
        return DBSCAN(eps=eps_m, min_samples=min_samples, algorithm="ball_tree").fit_predict(points)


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
