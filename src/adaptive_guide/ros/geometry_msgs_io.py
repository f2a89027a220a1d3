"""geometry_msgs <-> adaptive_guide.geometry: the one place a ROS message becomes a planar pose.

Every conversion checks finiteness (and a non-zero quaternion) and returns None on bad input, so
a node logs and holds instead of propagating NaN.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Pose, Quaternion, TransformStamped

from adaptive_guide.geometry import Pose2D, quat_from_yaw, yaw_from_quat


def yaw_of(q: Quaternion) -> float:
    """Yaw [rad] of a geometry_msgs/Quaternion (rotation about z of its x axis' projection)."""
    return yaw_from_quat((q.x, q.y, q.z, q.w))


def quaternion_msg(yaw: float) -> Quaternion:
    """A geometry_msgs/Quaternion of a rotation by ``yaw`` [rad] about z."""
    return Quaternion(*quat_from_yaw(float(yaw)))


def _valid_quaternion(q: Quaternion) -> bool:
    vals = (q.x, q.y, q.z, q.w)
    return all(math.isfinite(v) for v in vals) and sum(v * v for v in vals) >= 1e-9


def pose2d_of_pose(p: Pose) -> Pose2D | None:
    """Planar pose of a geometry_msgs/Pose; None when non-finite or a zero quaternion."""
    if not (math.isfinite(p.position.x) and math.isfinite(p.position.y)):
        return None
    if not _valid_quaternion(p.orientation):
        return None
    return Pose2D(float(p.position.x), float(p.position.y), yaw_of(p.orientation))


def pose2d_of_transform(t: TransformStamped) -> Pose2D | None:
    """Planar part of a TransformStamped (roll and pitch dropped: frames here are level);
    None when non-finite or a zero quaternion."""
    tr, q = t.transform.translation, t.transform.rotation
    if not (math.isfinite(tr.x) and math.isfinite(tr.y)) or not _valid_quaternion(q):
        return None
    return Pose2D(float(tr.x), float(tr.y), yaw_of(q))
