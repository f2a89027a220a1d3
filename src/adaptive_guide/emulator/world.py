"""Static obstacles and moving leg bodies in the PyBullet client, from a Scenario."""

from __future__ import annotations

import math

import pybullet as p

from adaptive_guide.emulator.frames import quat_from_yaw
from adaptive_guide.emulator.robot import GROUP_VISIBLE, RAY_ONLY
from adaptive_guide.emulator.scenario import Scenario

LEG_HEIGHT_M = 0.8  # leg cylinders stand from the floor to above the scan plane


class World:
    """The scenario's walls and boxes (static), and leg cylinders that the emulator moves."""

    def __init__(self, client: int, scenario: Scenario):
        self.cid = client
        self.obstacles: list[int] = []
        for w in scenario.walls:
            length = math.hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m)
            yaw = math.atan2(w.y1_m - w.y0_m, w.x1_m - w.x0_m)
            # walls overlap by half their thickness at joints, so corners are closed
            self._box(
                0.5 * (w.x0_m + w.x1_m),
                0.5 * (w.y0_m + w.y1_m),
                yaw,
                length + w.thickness_m,
                w.thickness_m,
                w.height_m,
            )
        for b in scenario.boxes:
            self._box(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m, b.height_m)

    def _box(self, x: float, y: float, yaw: float, sx: float, sy: float, h: float) -> int:
        shape = p.createCollisionShape(
            p.GEOM_BOX, halfExtents=[0.5 * sx, 0.5 * sy, 0.5 * h], physicsClientId=self.cid
        )
        body = p.createMultiBody(
            0.0,
            shape,
            basePosition=[x, y, 0.5 * h],
            baseOrientation=quat_from_yaw(yaw),
            physicsClientId=self.cid,
        )
        p.setCollisionFilterGroupMask(body, -1, GROUP_VISIBLE, RAY_ONLY, physicsClientId=self.cid)
        self.obstacles.append(body)
        return body

    def add_leg(self, radius_m: float) -> int:
        """A leg cylinder (static; moved by move_leg before each scan)."""
        shape = p.createCollisionShape(
            p.GEOM_CYLINDER, radius=radius_m, height=LEG_HEIGHT_M, physicsClientId=self.cid
        )
        body = p.createMultiBody(0.0, shape, basePosition=[0, 0, -10.0], physicsClientId=self.cid)
        p.setCollisionFilterGroupMask(body, -1, GROUP_VISIBLE, RAY_ONLY, physicsClientId=self.cid)
        return body

    def move_leg(self, body: int, x: float, y: float) -> None:
        p.resetBasePositionAndOrientation(
            body, (x, y, 0.5 * LEG_HEIGHT_M), (0.0, 0.0, 0.0, 1.0), physicsClientId=self.cid
        )
