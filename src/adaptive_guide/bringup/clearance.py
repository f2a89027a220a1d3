"""Clearance of base, arm and person to the scenario's obstacles, in plan view, ROS-free.

The emulator publishes no clearance topic, so the bringup computes it from the scenario file
(config/scenarios/*.yaml, :mod:`adaptive_guide.emulator.scenario`), built exactly as the
emulator's world: a wall is a box of length + thickness along its segment, a box is a yawed
rectangle, a pedestrian is two leg disks (positions from its spec at sim time). The robot is the
base rectangle (``robot_description`` footprint) plus the arm as a capsule from arm_link0 to
ee_link; the person is a disk around Σ_H. Distances are in metres; <= 0 means contact
(a negative value is an estimate of the penetration depth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.pedestrian import Pedestrian
from adaptive_guide.emulator.scenario import Scenario

#: arm_link0 in base_link (urdf/adaptive_guide.urdf): x, y [m], yaw [rad]
ARM_BASE_IN_BASE = (-0.20, 0.0, math.pi)


def rectangle(x: float, y: float, yaw: float, size_x: float, size_y: float) -> np.ndarray:
    """Corners (4 x 2, counter-clockwise) of a yawed rectangle centred at (x, y)."""
    hx, hy = 0.5 * size_x, 0.5 * size_y
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    c, s = math.cos(yaw), math.sin(yaw)
    return local @ np.array([[c, s], [-s, c]]) + np.array([x, y])


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    den = float(ab @ ab)
    u = 0.0 if den <= 0.0 else min(max(float((p - a) @ ab) / den, 0.0), 1.0)
    return float(np.linalg.norm(p - (a + u * ab)))


def _edges(poly: np.ndarray):
    return zip(poly, np.roll(poly, -1, axis=0), strict=True)


def point_polygon_signed(p: np.ndarray, poly: np.ndarray) -> float:
    """Signed distance of point ``p`` to a convex polygon (negative inside)."""
    d = min(point_segment_distance(p, a, b) for a, b in _edges(poly))
    inside = all(_cross(b - a, p - a) >= 0.0 for a, b in _edges(poly))
    return -d if inside else d


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _segments_intersect(a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray) -> bool:
    d1, d2 = _cross(b - a, c - a), _cross(b - a, d - a)
    d3, d4 = _cross(d - c, a - c), _cross(d - c, b - c)
    return d1 * d2 <= 0.0 and d3 * d4 <= 0.0 and (d1 != d2 or d3 != d4)


def segment_polygon_distance(a: np.ndarray, b: np.ndarray, poly: np.ndarray) -> float:
    """Distance from segment ab to a convex polygon; <= 0 when they overlap."""
    da, db = point_polygon_signed(a, poly), point_polygon_signed(b, poly)
    if da <= 0.0 or db <= 0.0:
        return min(da, db, 0.0)
    best = min(da, db)
    for c, d in _edges(poly):
        if _segments_intersect(a, b, c, d):
            return 0.0
        best = min(best, point_segment_distance(c, a, b))
    return best


def polygon_distance(p: np.ndarray, q: np.ndarray) -> float:
    """Distance between two convex polygons; when they overlap, minus the smallest overlap
    along the separating-axis candidates (the penetration depth)."""
    overlap = math.inf
    for poly in (p, q):
        for a, b in _edges(poly):
            n = np.array([a[1] - b[1], b[0] - a[0]])
            n /= max(float(np.linalg.norm(n)), 1e-12)
            pp, qq = p @ n, q @ n
            o = min(pp.max(), qq.max()) - max(pp.min(), qq.min())
            if o < 0.0:
                overlap = None
                break
            overlap = min(overlap, float(o))
        if overlap is None:
            break
    if overlap is not None:
        return -overlap
    d = math.inf
    for x, y in ((p, q), (q, p)):
        for v in x:
            for a, b in _edges(y):
                d = min(d, point_segment_distance(v, a, b))
    return d


@dataclass(frozen=True)
class Clearances:
    """Smallest distance [m] of each part to any obstacle (inf: no obstacle / no part)."""

    base_m: float
    arm_m: float
    person_m: float

    @property
    def min_m(self) -> float:
        return min(self.base_m, self.arm_m, self.person_m)


class ClearanceModel:
    """Obstacles of one scenario; :meth:`evaluate` per sample."""

    def __init__(
        self,
        scenario: Scenario,
        person_radius_m: float = 0.22,
        arm_radius_m: float = 0.05,
        base_length_m: float = rd.BASE_LENGTH_M,
        base_width_m: float = rd.BASE_WIDTH_M,
    ):
        self.person_radius_m = person_radius_m
        self.arm_radius_m = arm_radius_m
        self.base_size = (base_length_m, base_width_m)
        self.polygons: list[np.ndarray] = []
        for w in scenario.walls:
            length = math.hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m)
            yaw = math.atan2(w.y1_m - w.y0_m, w.x1_m - w.x0_m)
            cx, cy = 0.5 * (w.x0_m + w.x1_m), 0.5 * (w.y0_m + w.y1_m)
            self.polygons.append(rectangle(cx, cy, yaw, length + w.thickness_m, w.thickness_m))
        for b in scenario.boxes:
            self.polygons.append(rectangle(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m))
        self.pedestrians = [
            Pedestrian(
                [tuple(w) for w in s.waypoints_m],
                s.speed_mps,
                s.loop,
                s.start_delay_s,
                s.leg_radius_m,
                s.leg_separation_m,
            )
            for s in scenario.pedestrians
        ]

    def _disks(self, t_s: float) -> list[tuple[np.ndarray, float]]:
        out = []
        for ped in self.pedestrians:
            for leg in ped.legs(t_s):
                out.append((np.asarray(leg, dtype=float), ped.leg_radius_m))
        return out

    def evaluate(
        self,
        t_s: float,
        base: Sequence[float],
        ee_xy: Sequence[float] | None = None,
        person_xy: Sequence[float] | None = None,
    ) -> Clearances:
        """Clearances at sim time ``t_s`` for the base pose (x, y, yaw) in odom, the handle's
        plan position in odom (None: no arm term) and Σ_H (None: no person term)."""
        disks = self._disks(t_s)
        x, y, yaw = (float(v) for v in base)
        foot = rectangle(x, y, yaw, *self.base_size)
        base_d = min((polygon_distance(foot, q) for q in self.polygons), default=math.inf)
        for c, r in disks:
            base_d = min(base_d, point_polygon_signed(c, foot) - r)
        arm_d = math.inf
        if ee_xy is not None:
            ax, ay, _ = ARM_BASE_IN_BASE
            a = np.array(
                [
                    x + math.cos(yaw) * ax - math.sin(yaw) * ay,
                    y + math.sin(yaw) * ax + math.cos(yaw) * ay,
                ]
            )
            b = np.asarray(ee_xy, dtype=float)
            arm_d = min(
                (segment_polygon_distance(a, b, q) for q in self.polygons), default=math.inf
            )
            for c, r in disks:
                arm_d = min(arm_d, point_segment_distance(c, a, b) - r)
            arm_d -= self.arm_radius_m
        person_d = math.inf
        if person_xy is not None:
            h = np.asarray(person_xy, dtype=float)
            person_d = min((point_polygon_signed(h, q) for q in self.polygons), default=math.inf)
            for c, r in disks:
                person_d = min(person_d, float(np.linalg.norm(h - c)) - r)
            person_d -= self.person_radius_m
        return Clearances(base_d, arm_d, person_d)


def ee_in_odom(base: Sequence[float], ee_in_arm: Sequence[float]) -> tuple[float, float]:
    """Plan position in odom of ee_link given in arm_link0 (ee_pose topic), base (x, y, yaw)."""
    ax, ay, ayaw = ARM_BASE_IN_BASE
    ex, ey = float(ee_in_arm[0]), float(ee_in_arm[1])
    bx = ax + math.cos(ayaw) * ex - math.sin(ayaw) * ey
    by = ay + math.sin(ayaw) * ex + math.cos(ayaw) * ey
    x, y, yaw = (float(v) for v in base)
    return (
        x + math.cos(yaw) * bx - math.sin(yaw) * by,
        y + math.sin(yaw) * bx + math.cos(yaw) * by,
    )
