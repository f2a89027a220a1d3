"""The validation study's predefined base trajectory (X_B_targets, paper Sec. III-B, Fig. 4).

A polyline of waypoints whose corners are rounded by circular arcs (fillets) of a given radius,
sampled every ``spacing_m`` of arc length; each target's yaw is the path's tangent, so
Algorithm 1's X_B_target carries the direction of motion. ROS-free, pybullet-free.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

from adaptive_guide.geometry import Pose2D


def rounded_path(waypoints: Sequence[Sequence[float]], radius_m: float, step_m: float = 0.01):
    """Dense (N, 2) points [m] of the polyline with its corners replaced by arcs of radius_m.

    The fillet at a corner is shrunk when the neighbouring segments are too short for it
    (at most half of each segment is used), so any polyline gives a continuous path.
    """
    w = np.asarray(waypoints, dtype=float).reshape(-1, 2)
    if len(w) < 2:
        raise ValueError("need at least 2 waypoints")
    keep = np.r_[True, np.linalg.norm(np.diff(w, axis=0), axis=1) > 1e-9]
    w = w[keep]
    pts = [w[0]]
    for i in range(1, len(w) - 1):
        a, b, c = w[i - 1], w[i], w[i + 1]
        u1 = (b - a) / np.linalg.norm(b - a)
        u2 = (c - b) / np.linalg.norm(c - b)
        turn = math.atan2(u1[0] * u2[1] - u1[1] * u2[0], float(u1 @ u2))
        if abs(turn) < 1e-6 or radius_m <= 0.0:
            pts.append(b)
            continue
        # tangent length of the fillet, bounded by half of each adjacent segment
        t = radius_m * math.tan(abs(turn) / 2.0)
        t = min(t, 0.5 * np.linalg.norm(b - a), 0.5 * np.linalg.norm(c - b))
        r = t / math.tan(abs(turn) / 2.0)
        p1 = b - u1 * t
        n = np.array([-u1[1], u1[0]]) * math.copysign(1.0, turn)  # towards the centre
        centre = p1 + n * r
        a0 = math.atan2(p1[1] - centre[1], p1[0] - centre[0])
        k = max(2, int(math.ceil(abs(turn) * r / step_m)))
        for s in np.linspace(0.0, turn, k + 1):
            pts.append(centre + r * np.array([math.cos(a0 + s), math.sin(a0 + s)]))
    pts.append(w[-1])
    return np.asarray(pts)


def resample(points: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points every ``spacing_m`` of arc length along the polyline (the last point kept)."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    s = np.r_[0.0, np.cumsum(seg)]
    n = max(1, int(math.floor(s[-1] / spacing_m)))
    q = (
        np.r_[np.arange(n + 1) * spacing_m, s[-1]]
        if s[-1] - n * spacing_m > 1e-6
        else (np.arange(n + 1) * spacing_m)
    )
    return np.column_stack((np.interp(q, s, points[:, 0]), np.interp(q, s, points[:, 1])))


def predefined_targets(
    waypoints: Sequence[Sequence[float]], corner_radius_m: float, spacing_m: float
) -> list[Pose2D]:
    """X_B_targets (odom) along the rounded polyline, yaw = tangent direction [rad]."""
    pts = resample(rounded_path(waypoints, corner_radius_m), spacing_m)
    d = np.diff(pts, axis=0)
    yaw = np.arctan2(d[:, 1], d[:, 0])
    yaw = np.r_[yaw, yaw[-1]]
    return [Pose2D(float(x), float(y), float(a)) for (x, y), a in zip(pts, yaw, strict=True)]


def path_length_m(targets: Sequence[Pose2D]) -> float:
    return float(sum(math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(targets)))
