"""Planar and quaternion helpers for frames that differ by a yaw (all frames here keep z up).
Quaternions are (x, y, z, w). ROS-free and pybullet-free."""

from __future__ import annotations

import math

from adaptive_guide.geometry import quat_mul

Quat = tuple[float, float, float, float]
__all__ = ["Quat", "YawFrame", "quat_from_yaw", "quat_mul", "rot2", "yaw_from_quat"]


def quat_from_yaw(yaw: float) -> Quat:
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def yaw_from_quat(q: Quat) -> float:
    x, y, z, w = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def rot2(x: float, y: float, yaw: float) -> tuple[float, float]:
    """(x, y) rotated by yaw."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * x - s * y, s * x + c * y


class YawFrame:
    """A frame at (x, y, z) yawed by ``yaw`` in its parent: maps points and vectors."""

    def __init__(self, x: float, y: float, z: float, yaw: float):
        self.x, self.y, self.z, self.yaw = x, y, z, yaw

    def to_parent(self, p: tuple[float, float, float]) -> tuple[float, float, float]:
        px, py = rot2(p[0], p[1], self.yaw)
        return self.x + px, self.y + py, self.z + p[2]

    def from_parent(self, p: tuple[float, float, float]) -> tuple[float, float, float]:
        px, py = rot2(p[0] - self.x, p[1] - self.y, -self.yaw)
        return px, py, p[2] - self.z

    def quat_to_parent(self, q: Quat) -> Quat:
        return quat_mul(quat_from_yaw(self.yaw), q)

    def quat_from_parent(self, q: Quat) -> Quat:
        return quat_mul(quat_from_yaw(-self.yaw), q)

    def compose(self, child: YawFrame) -> YawFrame:
        """This frame's child frame expressed in this frame's parent."""
        x, y, z = self.to_parent((child.x, child.y, child.z))
        return YawFrame(x, y, z, self.yaw + child.yaw)
