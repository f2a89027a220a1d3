"""Message conversions for the guidance nodes (human_guidance, adaptive_pulling,
virtual_torques, base_admittance). Standard messages only; planar poses and quaternions come
from adaptive_guide.geometry through adaptive_guide.ros.geometry_msgs_io. The nodes' per-cycle
logic (inputs, staleness, buffers) is adaptive_guide.guidance.steps, ROS-free."""

from __future__ import annotations

import math
from collections.abc import Sequence

import rospy
from geometry_msgs.msg import Point, Pose, PoseStamped, Vector3Stamped, WrenchStamped
from nav_msgs.msg import Odometry, Path
from visualization_msgs.msg import Marker

from adaptive_guide.geometry import Pose2D, quat_from_yaw
from adaptive_guide.ros.geometry_msgs_io import pose2d_of_pose

__all__ = [
    "frame_of",
    "make_pose_stamped",
    "make_vector3_stamped",
    "make_wrench_stamped",
    "pose2d_from_odometry",
    "pose2d_of_pose",
    "poses_from_path",
    "position_xy",
    "pulling_marker",
]


def position_xy(p: Pose) -> tuple[float, float] | None:
    """(x, y) [m] of a pose used as a position only (Σ_H; its orientation may be unset)."""
    x, y = p.position.x, p.position.y
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def frame_of(msg) -> str:
    """The header's frame_id without a leading '/' (tf1 style names are accepted)."""
    return msg.header.frame_id.lstrip("/")


def pose2d_from_odometry(msg: Odometry) -> Pose2D | None:
    """X_B of a nav_msgs/Odometry; None when non-finite or a zero quaternion."""
    return pose2d_of_pose(msg.pose.pose)


def poses_from_path(msg: Path) -> list[Pose2D]:
    """X_B_targets of a nav_msgs/Path (non-finite poses and zero quaternions dropped)."""
    out = []
    for ps in msg.poses:
        p = pose2d_of_pose(ps.pose)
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
    """A PoseStamped at (x, y, z) [m]; orientation ``quaternion_xyzw`` or else ``yaw`` [rad]
    about z."""
    m = PoseStamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.pose.position.x, m.pose.position.y, m.pose.position.z = x, y, z
    if quaternion_xyzw is None:
        quaternion_xyzw = quat_from_yaw(yaw)
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_xyzw
    return m


def make_vector3_stamped(
    frame_id: str, stamp: rospy.Time, x: float, y: float, z: float
) -> Vector3Stamped:
    m = Vector3Stamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.vector.x, m.vector.y, m.vector.z = x, y, z
    return m


def make_wrench_stamped(
    frame_id: str, stamp: rospy.Time, fx: float, fy: float, mz: float
) -> WrenchStamped:
    """τ_B^vir = (f_x [N], f_y [N], μ_z [N m]) as a WrenchStamped (the other components zero)."""
    m = WrenchStamped()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.wrench.force.x, m.wrench.force.y, m.wrench.torque.z = fx, fy, mz
    return m


def pulling_marker(
    desired: Pose2D, p_sat: Sequence[float], frame_id: str, stamp: rospy.Time, height_m: float
) -> Marker:
    """p_sat (eq. 14, in X_H_des's frame: x along its heading) as an arrow from Σ_H_des
    (``desired``, in ``frame_id``) at ``height_m``, for rviz (/adaptive_pulling/pulling_marker)."""
    c, s = math.cos(desired.yaw), math.sin(desired.yaw)
    px, py = float(p_sat[0]), float(p_sat[1])
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    m.ns, m.id, m.type, m.action = "pulling_vector", 0, Marker.ARROW, Marker.ADD
    start = (desired.x, desired.y)
    end = (desired.x + c * px - s * py, desired.y + s * px + c * py)
    m.points = [Point(start[0], start[1], height_m), Point(end[0], end[1], height_m)]
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = 0.03, 0.06, 0.08  # shaft, head diameter, head length [m]
    m.color.r, m.color.g, m.color.b, m.color.a = 0.0, 1.0, 1.0, 1.0
    m.lifetime = rospy.Duration(1.0)  # a silent node's arrow fades
    return m
