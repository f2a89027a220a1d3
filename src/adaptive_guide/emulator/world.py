"""Static obstacles and moving leg bodies in the PyBullet client, from a Scenario."""

from __future__ import annotations

import math

import pybullet as p

from adaptive_guide.emulator.map_world import map_boxes
from adaptive_guide.emulator.robot import GROUP_VISIBLE, RAY_ONLY
from adaptive_guide.emulator.scenario import Scenario

LEG_HEIGHT_M = 0.8  # leg cylinders stand from the floor to above the scan plane

#: the 6 faces of a box as quads of its 8 corners (bottom 0-3, top 4-7, counter-clockwise)
_QUADS = ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))


def box_mesh(boxes) -> tuple[list[list[float]], list[int]]:
    """Vertices and triangle indices of standing boxes (x, y, yaw, size_x, size_y, height)."""
    vertices: list[list[float]] = []
    indices: list[int] = []
    for x, y, yaw, sx, sy, h in boxes:
        c, s = math.cos(yaw), math.sin(yaw)
        base = len(vertices)
        for z in (0.0, h):
            for ux, uy in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                lx, ly = 0.5 * ux * sx, 0.5 * uy * sy
                vertices.append([x + c * lx - s * ly, y + s * lx + c * ly, z])
        for a, b, cc, d in _QUADS:
            indices += [base + a, base + b, base + cc, base + a, base + cc, base + d]
    return vertices, indices


class World:
    """The scenario's walls, boxes and map (one static body), and leg cylinders that the
    emulator moves.

    Walls and boxes are merged into one static concave triangle mesh: Bullet casts rays
    against a triangle BVH several times faster than against many convex boxes (GJK), and one
    static body costs less per physics step than many (its AABB is updated every step).
    A scenario's ``map:`` adds its occupied cells as merged boxes (emulator/map_world.py);
    ``map_box_count`` says how many.
    """

    def __init__(self, client: int, scenario: Scenario):
        self.cid = client
        self.obstacles: list[int] = []
        boxes = []
        for w in scenario.walls:
            length = math.hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m)
            yaw = math.atan2(w.y1_m - w.y0_m, w.x1_m - w.x0_m)
            # walls overlap by half their thickness at joints, so corners are closed
            boxes.append(
                (
                    0.5 * (w.x0_m + w.x1_m),
                    0.5 * (w.y0_m + w.y1_m),
                    yaw,
                    length + w.thickness_m,
                    w.thickness_m,
                    w.height_m,
                )
            )
        for b in scenario.boxes:
            boxes.append((b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m, b.height_m))
        self.map_box_count = 0
        if scenario.grid is not None:
            from_map = map_boxes(
                scenario.grid, scenario.map_wall_height_m, scenario.map_occupied_threshold
            )
            self.map_box_count = len(from_map)
            boxes += from_map
        self.boxes = boxes  # (x, y, yaw, size_x, size_y, height) in odom [m, rad]
        if boxes:
            vertices, indices = box_mesh(boxes)
            shape = p.createCollisionShape(
                p.GEOM_MESH,
                vertices=vertices,
                indices=indices,
                flags=p.GEOM_FORCE_CONCAVE_TRIMESH,
                physicsClientId=client,
            )
            body = p.createMultiBody(0.0, shape, physicsClientId=client)
            p.setCollisionFilterGroupMask(body, -1, GROUP_VISIBLE, RAY_ONLY, physicsClientId=client)
            self.obstacles.append(body)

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
