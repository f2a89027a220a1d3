"""Message conversions and input bookkeeping for the guidance nodes (human_guidance,
adaptive_pulling, virtual_torques, base_admittance). Standard messages only."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Generic, TypeVar

import rospy
from geometry_msgs.msg import (
    Pose,
    PoseStamped,
    Quaternion,
    Vector3Stamped,
    WrenchStamped,
)
from nav_msgs.msg import Odometry, Path

from adaptive_guide.guidance.history import Pose2D

T = TypeVar("T")


def yaw_from_quaternion(q: Quaternion) -> float:
    """Yaw [rad] of a quaternion (rotation about z of its x axis' projection)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose2d_from_pose(p: Pose) -> Pose2D | None:
    """Planar pose of a geometry_msgs/Pose; None when non-finite or a zero quaternion."""
    q = p.orientation
    vals = (p.position.x, p.position.y, q.x, q.y, q.z, q.w)
    if (
        not all(math.isfinite(v) for v in vals)
        or q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w < 1e-9
    ):
        return None
    return Pose2D(p.position.x, p.position.y, yaw_from_quaternion(q))


def position_xy(p: Pose) -> tuple[float, float] | None:
    """(x, y) of a pose used as a position only (Σ_H; its orientation may be unset)."""
    x, y = p.position.x, p.position.y
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def frame_of(msg) -> str:
    """The header's frame_id without a leading '/' (tf1 style names are accepted)."""
    return msg.header.frame_id.lstrip("/")


def pose2d_from_odometry(msg: Odometry) -> Pose2D | None:
    return pose2d_from_pose(msg.pose.pose)


def poses_from_path(msg: Path) -> list[Pose2D]:
    """X_B_targets of a nav_msgs/Path (non-finite poses dropped)."""
    out = []
    for ps in msg.poses:
        p = pose2d_from_pose(ps.pose)
        if p is not None:
            out.append(p)
    return out


def make_pose_stamped(
    frame_id: str,
    stamp: rospy.Time,
    x: float,
    y: float,
    z: float,
    quaternion_xyzw: Sequence[float] | None = None,
    yaw: float = 0.0,
) -> PoseStamped:
    """A PoseStamped; orientation from ``quaternion_xyzw`` or else from ``yaw`` about z."""
    m = PoseStamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    if quaternion_xyzw is None:
        quaternion_xyzw = (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_xyzw
    return m


def make_vector3_stamped(frame_id: str, stamp: rospy.Time, x: float, y: float, z: float):
    m = Vector3Stamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.vector.x, m.vector.y, m.vector.z = x, y, z
    return m


def make_wrench_stamped(frame_id: str, stamp: rospy.Time, fx: float, fy: float, mz: float):
    """τ_B^vir = (f_x, f_y, μ_z) as a WrenchStamped (the other components zero)."""
    m = WrenchStamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.wrench.force.x, m.wrench.force.y, m.wrench.torque.z = fx, fy, mz
    return m


class Latest(Generic[T]):
    """The latest value of an input and the ROS time [s] it arrived (sim time in sim).

    Staleness is judged on arrival time, not on header stamps, so a publisher that leaves
    stamps at zero still works and a dead publisher is always noticed.
    """

    def __init__(self, timeout_s: float):
        self.timeout_s = timeout_s
        self.value: T | None = None
        self.frame_id = ""
        self.received_s = -math.inf

    def set(self, value: T | None, frame_id: str = "") -> None:
        self.value = value
        self.frame_id = frame_id
        self.received_s = rospy.get_time()

    def fresh(self, now_s: float | None = None) -> T | None:
        """The value if it arrived within the timeout (and time did not run back), else None."""
        now_s = rospy.get_time() if now_s is None else now_s
        age = now_s - self.received_s
        if self.value is None or age > self.timeout_s or age < -self.timeout_s:
            return None
        return self.value
