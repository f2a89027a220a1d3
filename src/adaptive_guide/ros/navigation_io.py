"""Message conversions for nodes/obstacle_avoidance and nodes/map_publisher (standard messages:
nav_msgs/OccupancyGrid, nav_msgs/Path, actionlib_msgs/GoalStatusArray), the node's tf lookup
function for :class:`~adaptive_guide.navigation.frames.FrameResolver` and its rospy log.
Poses and quaternions go through :mod:`adaptive_guide.ros.geometry_msgs_io`."""

from __future__ import annotations

import math

import numpy as np
import rospy
import tf2_ros
from actionlib_msgs.msg import GoalID, GoalStatus, GoalStatusArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import OccupancyGrid, Path

from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.costmap import Costmap
from adaptive_guide.navigation.frames import LookupFn, ShutdownError, TransformUnavailableError
from adaptive_guide.navigation.map_io import MapError, OccupancyMap
from adaptive_guide.ros.geometry_msgs_io import pose2d_of_transform, quaternion_msg, yaw_of


def occupancy_map_from_msg(msg: OccupancyGrid) -> OccupancyMap:
    """An OccupancyGrid as an OccupancyMap; MapError when inconsistent."""
    info = msg.info
    w, h, res = int(info.width), int(info.height), float(info.resolution)
    if w <= 0 or h <= 0 or not (math.isfinite(res) and res > 0.0):
        raise MapError(f"/map: bad geometry {w}x{h} at {res} m")
    if len(msg.data) != w * h:
        raise MapError(f"/map: {len(msg.data)} cells for {w}x{h}")
    o = info.origin
    yaw = yaw_of(o.orientation)
    if abs(yaw) > 1e-6 or not (math.isfinite(o.position.x) and math.isfinite(o.position.y)):
        raise MapError(f"/map: origin must be finite and unrotated (yaw {yaw:.3g})")
    data = np.asarray(msg.data, dtype=np.int8).reshape(h, w)
    return OccupancyMap(
        data.copy(), res, float(o.position.x), float(o.position.y), msg.header.frame_id or "map"
    )


def occupancy_grid_msg(m: OccupancyMap, stamp: rospy.Time) -> OccupancyGrid:
    g = OccupancyGrid()
    g.header.frame_id = m.frame_id
    g.header.stamp = stamp
    g.info.map_load_time = stamp
    g.info.resolution = m.resolution_m
    g.info.width, g.info.height = m.width, m.height
    g.info.origin.position.x, g.info.origin.position.y = m.origin_x_m, m.origin_y_m
    g.info.origin.orientation.w = 1.0
    g.data = m.data.ravel().tolist()
    return g


def costmap_msg(cm: Costmap, stamp: rospy.Time) -> OccupancyGrid:
    """The master costmap as an OccupancyGrid (costmap_2d's 0..100 / -1 translation)."""
    m = OccupancyMap(
        cm.to_occupancy_values(), cm.resolution_m, cm.origin_x_m, cm.origin_y_m, cm.frame_id
    )
    return occupancy_grid_msg(m, stamp)


def path_msg(
    poses: np.ndarray, frame_id: str, stamp: rospy.Time, times_s: np.ndarray | None = None
) -> Path:
    """A nav_msgs/Path of planar poses (N, 3); pose stamps = stamp + times_s when given."""
    msg = Path()
    msg.header.frame_id = frame_id
    msg.header.stamp = stamp
    for i, (x, y, yaw) in enumerate(np.asarray(poses, dtype=float).reshape(-1, 3)):
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        ps.header.stamp = (
            stamp + rospy.Duration.from_sec(float(times_s[i]))
            if (times_s is not None and i < len(times_s))
            else stamp
        )
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        ps.pose.orientation = quaternion_msg(float(yaw))
        msg.poses.append(ps)
    return msg


def status_msg(
    goal_id: int, goal_stamp: rospy.Time, status: int | None, text: str, stamp: rospy.Time
) -> GoalStatusArray:
    """GoalStatusArray with the current goal's status (empty before the first goal)."""
    arr = GoalStatusArray()
    arr.header.stamp = stamp
    if status is None:
        return arr
    st = GoalStatus()
    st.goal_id = GoalID(stamp=goal_stamp, id=f"obstacle_avoidance_goal_{goal_id}")
    st.status = int(status)
    st.text = text
    arr.status_list.append(st)
    return arr


def tf_lookup(buffer: tf2_ros.Buffer, timeout_s: float) -> LookupFn:
    """The FrameResolver's lookup over a tf2 buffer: the planar pose of ``source`` in
    ``target`` at ``stamp`` (a rospy.Time; None = the latest), waiting up to ``timeout_s``."""
    timeout = rospy.Duration(timeout_s)

    def lookup(target: str, source: str, stamp: rospy.Time | None) -> Pose2D | None:
        try:
            t = buffer.lookup_transform(target, source, stamp or rospy.Time(0), timeout)
        except (
            tf2_ros.LookupException,
            tf2_ros.ConnectivityException,
            tf2_ros.ExtrapolationException,
        ) as e:
            raise TransformUnavailableError(str(e)) from e
        except rospy.ROSInterruptException as e:  # shutting down
            raise ShutdownError() from e
        return pose2d_of_transform(t)  # None when non-finite

    return lookup


class RosLog:
    """A core's log lines as rospy log lines prefixed with the node's name."""

    def __init__(self, node: str):
        self.node = node

    def info(self, text: str) -> None:
        rospy.loginfo("%s: %s", self.node, text)

    def warn(self, text: str) -> None:
        rospy.logwarn("%s: %s", self.node, text)

    def error(self, text: str) -> None:
        rospy.logerr("%s: %s", self.node, text)
