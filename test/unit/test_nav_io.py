"""Message conversions of the obstacle avoidance nodes (no roscore: message classes only)."""

from __future__ import annotations

import math

import numpy as np
import pytest

rospy = pytest.importorskip("rospy")

from adaptive_guide.geometry import Pose2D  # noqa: E402
from adaptive_guide.navigation.costmap import Costmap, CostmapParams  # noqa: E402
from adaptive_guide.navigation.frames import (  # noqa: E402
    ShutdownError,
    TransformUnavailableError,
)
from adaptive_guide.navigation.map_io import MapError, OccupancyMap  # noqa: E402
from adaptive_guide.ros import navigation_io as io  # noqa: E402
from adaptive_guide.ros.geometry_msgs_io import quaternion_msg, yaw_of  # noqa: E402


def test_occupancy_grid_round_trip_and_validation():
    data = np.zeros((5, 7), dtype=np.int8)
    data[1, 2], data[4, 6] = 100, -1
    m = OccupancyMap(data, 0.1, -1.0, 2.0, "map")
    msg = io.occupancy_grid_msg(m, rospy.Time(3))
    m2 = io.occupancy_map_from_msg(msg)
    np.testing.assert_array_equal(m2.data, data)
    assert (m2.resolution_m, m2.origin_x_m, m2.origin_y_m, m2.frame_id) == (0.1, -1.0, 2.0, "map")
    msg.data = msg.data[:-1]
    with pytest.raises(MapError, match="cells"):
        io.occupancy_map_from_msg(msg)
    msg = io.occupancy_grid_msg(m, rospy.Time(3))
    msg.info.origin.orientation = quaternion_msg(0.3)
    with pytest.raises(MapError, match="unrotated"):
        io.occupancy_map_from_msg(msg)


def test_path_and_status():
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.4]])
    msg = io.path_msg(poses, "odom", rospy.Time(10), np.array([0.0, 0.7]))
    assert msg.header.frame_id == "odom" and len(msg.poses) == 2
    assert msg.poses[1].header.stamp.to_sec() == pytest.approx(10.7)
    assert yaw_of(msg.poses[1].pose.orientation) == pytest.approx(0.4)
    st = io.status_msg(3, rospy.Time(1), 4, "goal rejected: off the map", rospy.Time(2))
    assert st.status_list[0].status == 4 and "off the map" in st.status_list[0].text
    assert io.status_msg(0, rospy.Time(0), None, "", rospy.Time(2)).status_list == []
    assert msg.poses[1].pose.position.x == 1.0 and msg.poses[1].pose.position.y == 0.5


def test_tf_lookup_maps_tf2_failures_for_the_frame_resolver():
    import tf2_ros
    from geometry_msgs.msg import TransformStamped

    class Buffer:
        def __init__(self, result):
            self.result, self.calls = result, []

        def lookup_transform(self, target, source, stamp, timeout):
            self.calls.append((target, source, stamp, timeout))
            if isinstance(self.result, Exception):
                raise self.result
            return self.result

    t = TransformStamped()
    t.transform.translation.x, t.transform.translation.y = 1.0, -2.0
    t.transform.rotation = quaternion_msg(0.7)
    buf = Buffer(t)
    lookup = io.tf_lookup(buf, 0.05)
    pose = lookup("odom", "base_link", rospy.Time(3))
    assert pose == pytest.approx(Pose2D(1.0, -2.0, 0.7))
    assert lookup("odom", "base_link", None) is not None
    (_, _, st0, timeout), (_, _, st1, _) = buf.calls
    assert st0 == rospy.Time(3) and st1 == rospy.Time(0) and timeout.to_sec() == 0.05
    t.transform.translation.x = math.nan  # a non-finite transform is no pose
    assert lookup("odom", "base_link", None) is None
    for exc in (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException):  # fmt: skip
        with pytest.raises(TransformUnavailableError):
            io.tf_lookup(Buffer(exc("x")), 0.05)("odom", "base_link", None)
    with pytest.raises(ShutdownError):
        io.tf_lookup(Buffer(rospy.ROSInterruptException("x")), 0.05)("odom", "x", None)


def test_costmap_message_uses_the_costmap_translation():
    m = OccupancyMap(np.zeros((40, 40), dtype=np.int8), 0.05, 0.0, 0.0)
    m.data[10, 10] = 100
    cm = Costmap.from_map(CostmapParams(), 0.2, m)
    msg = io.costmap_msg(cm, rospy.Time(1))
    v = np.array(msg.data).reshape(40, 40)
    assert v[10, 10] == 100 and v[10, 12] == 99 and v[39, 39] == 0
    assert v[10, 20] >= 1  # inflated, 0.5 m away
    assert v[10, 20] <= 98
