"""Plan-view distances between points, segments and convex polygons [m], ROS-free.

Polygons are (N, 2) arrays of corners in counter-clockwise order. A signed distance is negative
inside (minus the penetration depth).
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from adaptive_guide.geometry import se2_apply


def rectangle(x: float, y: float, yaw: float, size_x: float, size_y: float) -> np.ndarray:
    """Corners (4 x 2, counter-clockwise) of a rectangle of size_x x size_y [m] centred at
    (x, y) [m], yawed by ``yaw`` [rad]."""
    hx, hy = 0.5 * size_x, 0.5 * size_y
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return se2_apply(np.array([x, y, yaw]), local)


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Distance [m] of point ``p`` to the segment ab."""
    ab = b - a
    den = float(ab @ ab)
    u = 0.0 if den <= 0.0 else min(max(float((p - a) @ ab) / den, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + u * ab)))


def _edges(poly: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    return zip(poly, np.roll(poly, -1, axis=0), strict=True)


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def point_polygon_signed(p: np.ndarray, poly: np.ndarray) -> float:
    """Signed distance [m] of point ``p`` to a convex polygon (negative inside)."""
    d = min(point_segment_distance(p, a, b) for a, b in _edges(poly))
    inside = all(_cross(b - a, p - a) >= 0.0 for a, b in _edges(poly))
    return -d if inside else d


def _segments_intersect(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> bool:
    d1, d2 = _cross(b - a, c - a), _cross(b - a, d - a)
    d3, d4 = _cross(d - c, a - c), _cross(d - c, b - c)
    return d1 * d2 <= 0.0 and d3 * d4 <= 0.0 and (d1 != d2 or d3 != d4)


def segment_polygon_distance(a: np.ndarray, b: np.ndarray, poly: np.ndarray) -> float:
    """Distance [m] from segment ab to a convex polygon; <= 0 when they overlap."""
    da, db = point_polygon_signed(a, poly), point_polygon_signed(b, poly)
    if da <= 0.0 or db <= 0.0:
        return min(da, db, 0.0)
    best = min(da, db)
    for c, d in _edges(poly):
        if _segments_intersect(a, b, c, d):
            return 0.0
        best = min(best, point_segment_distance(c, a, b))
    return best


def _overlap_depth(p: np.ndarray, q: np.ndarray) -> float | None:
    """Smallest overlap [m] of two convex polygons along the separating-axis candidates (their
    edge normals), or None when one of the axes separates them."""
    overlap = math.inf
    for poly in (p, q):
        for a, b in _edges(poly):
            n = np.array([a[1] - b[1], b[0] - a[0]])
            n /= max(float(np.linalg.norm(n)), 1e-12)
            pp, qq = p @ n, q @ n
            o = min(pp.max(), qq.max()) - max(pp.min(), qq.min())
            if o < 0.0:
                return None
            overlap = min(overlap, float(o))
    return overlap


def polygon_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Distance [m] between two convex polygons; when they overlap, minus the smallest overlap
    along the separating-axis candidates (the penetration depth)."""
    overlap = _overlap_depth(p, q)
    if overlap is not None:
        return -overlap
    d = math.inf
    for x, y in ((p, q), (q, p)):
        for v in x:
            for a, b in _edges(y):
                d = min(d, point_segment_distance(v, a, b))
    return d
