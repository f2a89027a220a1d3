"""Clearance of base, arm and person to the scenario's obstacles, in plan view, ROS-free.

The emulator publishes no clearance topic, so both lanes compute it from the scenario file
(config/scenarios/*.yaml, :mod:`adaptive_guide.emulator.scenario`), built exactly as the
emulator's world: a wall is a box of length + thickness along its segment, a box is a yawed
rectangle, a pedestrian is two leg disks (positions from its spec at sim time). The robot is the
base rectangle (``robot_description`` footprint) plus the arm as a capsule from arm_link0 (its
mount read from the URDF) to ee_link; the person is a disk around Σ_H. Distances are in metres;
<= 0 means contact (a negative value is an estimate of the penetration depth).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.pedestrian import Pedestrian
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.evaluation.polygons import (
    point_polygon_signed,
    point_segment_distance,
    polygon_distance,
    rectangle,
    segment_polygon_distance,
)
from adaptive_guide.geometry import Pose2D
from adaptive_guide.robot_description import ARM_BASE_IN_BASE  # arm_link0 in base_link (URDF)

#: the walker's body around Σ_H [m] and the arm capsule's radius [m] (config/bringup.yaml's
#: person_radius_m and arm_radius_m by default)
PERSON_RADIUS_M = 0.22
ARM_RADIUS_M = 0.05


@dataclass(frozen=True)
class Clearances:
    """Smallest distance [m] of each part to any obstacle (inf: no obstacle / no part)."""

    base_m: float
    arm_m: float
    person_m: float

    @property
    def min_m(self) -> float:
        return min(self.base_m, self.arm_m, self.person_m)


def obstacle_polygons(scenario: Scenario) -> list[np.ndarray]:
    """The scenario's walls and boxes as convex polygons in odom (the emulator's world)."""
    polygons = []
    for w in scenario.walls:
        length = math.hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m)
        yaw = math.atan2(w.y1_m - w.y0_m, w.x1_m - w.x0_m)
        cx, cy = 0.5 * (w.x0_m + w.x1_m), 0.5 * (w.y0_m + w.y1_m)
        polygons.append(rectangle(cx, cy, yaw, length + w.thickness_m, w.thickness_m))
    for b in scenario.boxes:
        polygons.append(rectangle(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m))
    return polygons


class ClearanceModel:
    """Obstacles of one scenario; :meth:`evaluate` per sample."""

    def __init__(
        self,
        scenario: Scenario,
        person_radius_m: float = PERSON_RADIUS_M,
        arm_radius_m: float = ARM_RADIUS_M,
        base_length_m: float = rd.BASE_LENGTH_M,
        base_width_m: float = rd.BASE_WIDTH_M,
    ):
        self.person_radius_m = person_radius_m
        self.arm_radius_m = arm_radius_m
        self.base_size = (base_length_m, base_width_m)
        self.polygons = obstacle_polygons(scenario)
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

    def _base(self, base: Pose2D, disks) -> float:
        foot = rectangle(base.x, base.y, base.yaw, *self.base_size)
        d = min((polygon_distance(foot, q) for q in self.polygons), default=math.inf)
        for c, r in disks:
            d = min(d, point_polygon_signed(c, foot) - r)
        return d

    def _arm(self, base: Pose2D, ee_xy: Sequence[float], disks) -> float:
        a = np.array(base.transform_point(ARM_BASE_IN_BASE.x, ARM_BASE_IN_BASE.y))
        b = np.asarray(ee_xy, dtype=float)
        d = min((segment_polygon_distance(a, b, q) for q in self.polygons), default=math.inf)
        for c, r in disks:
            d = min(d, point_segment_distance(c, a, b) - r)
        return d - self.arm_radius_m

    def _person(self, person_xy: Sequence[float], disks) -> float:
        h = np.asarray(person_xy, dtype=float)
        d = min((point_polygon_signed(h, q) for q in self.polygons), default=math.inf)
        for c, r in disks:
            d = min(d, float(np.linalg.norm(h - c)) - r)
        return d - self.person_radius_m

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
        pose = Pose2D(*(float(v) for v in base))
        arm_d = math.inf if ee_xy is None else self._arm(pose, ee_xy, disks)
        person_d = math.inf if person_xy is None else self._person(person_xy, disks)
        return Clearances(self._base(pose, disks), arm_d, person_d)


def ee_in_odom(base: Sequence[float], ee_in_arm: Sequence[float]) -> tuple[float, float]:
    """Plan position [m] in odom of ee_link given in arm_link0 (the ee_pose topic), for the
    base pose (x [m], y [m], yaw [rad]) in odom."""
    bx, by = ARM_BASE_IN_BASE.transform_point(float(ee_in_arm[0]), float(ee_in_arm[1]))
    return Pose2D(*(float(v) for v in base)).transform_point(bx, by)
