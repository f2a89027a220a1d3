"""Moving obstacles from laser points: clusters tracked at constant velocity.

TEB's ``include_dynamic_obstacles`` needs obstacle positions and velocities; move_base gets
them from costmap_converter. Here the laser points that are not on the static map are grouped
into clusters (points closer than ``cluster_distance_m`` belong together; clusters wider than
``max_cluster_size_m`` are structure, not people), each cluster's centroid is associated with
the nearest track within ``gate_m``, and the track's velocity is a low-pass of the centroid's
displacement rate. A track faster than ``moving_speed_mps`` for ``confirm_updates`` updates is a
moving obstacle: its points are left out of the costmap's marking (the local planner predicts
it at constant velocity instead, the global planner ignores it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from adaptive_guide.navigation.teb import DynamicObstacle
from adaptive_guide.params import param


@dataclass(frozen=True)
class TrackerParams:
    cluster_distance_m: float = param(0.15, lo=0.01, hi=2.0)
    max_cluster_size_m: float = param(0.9, lo=0.05, hi=5.0)  # diameter of a person-like blob
    min_cluster_points: int = param(3, lo=1, hi=100)
    gate_m: float = param(0.6, lo=0.01, hi=5.0)  # association distance per update
    velocity_filter_gain: float = param(0.5, lo=0.0, hi=1.0)  # 1 = no filtering
    moving_speed_mps: float = param(0.2, lo=0.0, hi=5.0)
    confirm_updates: int = param(2, lo=1, hi=100)
    max_age_s: float = param(0.6, lo=0.0, hi=10.0)  # drop tracks not seen for this long
    obstacle_radius_padding_m: float = param(0.10, lo=0.0, hi=2.0)


@dataclass
class Track:
    id: int
    xy: np.ndarray
    v: np.ndarray
    radius: float
    stamp_s: float
    moving_count: int = 0
    hits: int = 1


class MovingObstacleTracker:
    def __init__(self, params: TrackerParams | None = None):
        self.p = params or TrackerParams()
        self.tracks: list[Track] = []
        self._next = 0

    def update(self, points: np.ndarray, stamp_s: float) -> np.ndarray:
        """Feed one set of candidate points (N, 2) [m] (not on the static map) at stamp_s.

        Returns a boolean mask (N,): the points that belong to a moving track.
        """
        p = self.p
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        moving_pts = np.zeros(len(points), dtype=bool)
        self.tracks = [t for t in self.tracks if stamp_s - t.stamp_s <= p.max_age_s]
        if len(points) == 0:
            return moving_pts
        tree = cKDTree(points)
        pairs = tree.query_pairs(p.cluster_distance_m, output_type="ndarray")
        n = len(points)
        g = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
        ncl, labels = connected_components(g, directed=False)
        used = set()
        for c in range(ncl):
            idx = np.nonzero(labels == c)[0]
            if len(idx) < p.min_cluster_points:
                continue
            pts = points[idx]
            centre = pts.mean(axis=0)
            size = 2.0 * float(np.max(np.linalg.norm(pts - centre, axis=1)))
            if size > p.max_cluster_size_m:
                continue
            best, bd = None, p.gate_m
            for t in self.tracks:
                if t.id in used:
                    continue
                dt = stamp_s - t.stamp_s
                pred = t.xy + t.v * max(dt, 0.0)
                d = float(np.linalg.norm(pred - centre))
                if d < bd:
                    best, bd = t, d
            radius = 0.5 * size + p.obstacle_radius_padding_m
            if best is None:
                t = Track(self._next, centre, np.zeros(2), radius, stamp_s)
                self._next += 1
                self.tracks.append(t)
                used.add(t.id)
                continue
            dt = stamp_s - best.stamp_s
            if dt > 1e-6:
                v_meas = (centre - best.xy) / dt
                a = p.velocity_filter_gain if best.hits > 1 else 1.0
                best.v = a * v_meas + (1.0 - a) * best.v
            best.xy = centre
            best.radius = max(radius, 0.5 * best.radius + 0.5 * radius)
            best.stamp_s = stamp_s
            best.hits += 1
            if float(np.linalg.norm(best.v)) > p.moving_speed_mps:
                best.moving_count += 1
            else:
                best.moving_count = 0
            used.add(best.id)
            if best.moving_count >= p.confirm_updates:
                moving_pts[idx] = True
        return moving_pts

    def moving_obstacles(self, now_s: float) -> list[DynamicObstacle]:
        """Confirmed moving tracks, positions predicted to now_s."""
        out = []
        for t in self.tracks:
            if t.moving_count >= self.p.confirm_updates:
                xy = t.xy + t.v * max(now_s - t.stamp_s, 0.0)
                out.append(
                    DynamicObstacle(
                        float(xy[0]), float(xy[1]), float(t.v[0]), float(t.v[1]), float(t.radius)
                    )
                )
        return out
