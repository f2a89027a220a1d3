"""Message conversions of the obstacle avoidance nodes (no roscore: message classes only)."""

from __future__ import annotations

import math

import numpy as np
import pytest

rospy = pytest.importorskip("rospy")

from adaptive_guide.navigation.costmap import Costmap, CostmapParams  # noqa: E402
from adaptive_guide.navigation.map_io import MapError, OccupancyMap  # noqa: E402
from adaptive_guide.ros import navigation_io as io  # noqa: E402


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
    msg.info.origin.orientation = io.quaternion_from_yaw(0.3)
    with pytest.raises(MapError, match="unrotated"):
        io.occupancy_map_from_msg(msg)


def test_path_status_and_pose_algebra():
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.5, 0.4]])
    msg = io.path_msg(poses, "odom", rospy.Time(10), np.array([0.0, 0.7]))
    assert msg.header.frame_id == "odom" and len(msg.poses) == 2
    assert msg.poses[1].header.stamp.to_sec() == pytest.approx(10.7)
    assert io.yaw_from_quaternion(msg.poses[1].pose.orientation) == pytest.approx(0.4)
    st = io.status_msg(3, rospy.Time(1), 4, "goal rejected: off the map", rospy.Time(2))
    assert st.status_list[0].status == 4 and "off the map" in st.status_list[0].text
    assert io.status_msg(0, rospy.Time(0), None, "", rospy.Time(2)).status_list == []
    a = np.array([1.0, 2.0, math.pi / 2])
    b = np.array([0.5, 0.0, 0.1])
    np.testing.assert_allclose(io.compose(a, b), [1.0, 2.5, math.pi / 2 + 0.1])
    np.testing.assert_allclose(io.compose(io.inverse(a), a), [0.0, 0.0, 0.0], atol=1e-12)


def test_costmap_message_uses_the_costmap_translation():
    m = OccupancyMap(np.zeros((40, 40), dtype=np.int8), 0.05, 0.0, 0.0)
    m.data[10, 10] = 100
    cm = Costmap.from_map(CostmapParams(), 0.2, m)
    msg = io.costmap_msg(cm, rospy.Time(1))
    v = np.array(msg.data).reshape(40, 40)
    assert v[10, 10] == 100 and v[10, 12] == 99 and v[39, 39] == 0
    assert v[10, 20] >= 1  # inflated, 0.5 m away
    assert v[10, 20] <= 98
