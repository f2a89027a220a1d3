"""ros/guidance_io: the guidance nodes' message conversions (messages built without a roscore)."""

import math

import pytest

rospy = pytest.importorskip("rospy")
from geometry_msgs.msg import Pose, PoseStamped  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402

from adaptive_guide.geometry import Pose2D, quat_from_yaw  # noqa: E402
from adaptive_guide.ros import guidance_io as gio  # noqa: E402


def pose(x=0.0, y=0.0, q=(0.0, 0.0, 0.0, 1.0)) -> Pose:
    p = Pose()
    p.position.x, p.position.y = x, y
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = q
    return p


def stamped(frame_id: str, p: Pose | None = None) -> PoseStamped:
    m = PoseStamped()
    m.header.frame_id = frame_id
    m.pose = p or pose()
    return m


def test_position_xy_needs_finite_x_and_y_only():
    assert gio.position_xy(pose(1.5, -2.0, (0.0, 0.0, 0.0, 0.0))) == (1.5, -2.0)  # no orientation
    assert gio.position_xy(pose(math.nan, 0.0)) is None
    assert gio.position_xy(pose(0.0, math.inf)) is None


def test_frame_of_drops_a_leading_slash():
    assert gio.frame_of(stamped("/odom")) == "odom"
    assert gio.frame_of(stamped("base_link")) == "base_link"
    assert gio.frame_of(stamped("")) == ""


def test_pose_of_odometry_and_its_rejections():
    m = Odometry()
    m.pose.pose = pose(1.0, 2.0, quat_from_yaw(0.7))
    got = gio.pose2d_from_odometry(m)
    assert got == pytest.approx(Pose2D(1.0, 2.0, 0.7)) and isinstance(got, Pose2D)
    m.pose.pose = pose(1.0, 2.0, (0.0, 0.0, 2 * math.sin(0.35), 2 * math.cos(0.35)))  # scaled
    assert gio.pose2d_from_odometry(m).yaw == pytest.approx(0.7)
    m.pose.pose = pose(math.nan, 2.0)
    assert gio.pose2d_from_odometry(m) is None  # NaN position
    m.pose.pose = pose(1.0, 2.0, (0.0, 0.0, 0.0, 0.0))
    assert gio.pose2d_from_odometry(m) is None  # zero quaternion
    m.pose.pose = pose(1.0, 2.0, (0.0, 0.0, math.nan, 1.0))
    assert gio.pose2d_from_odometry(m) is None  # NaN quaternion


def test_path_conversion_drops_non_finite_poses_and_keeps_the_order():
    path = Path()
    path.header.frame_id = "odom"
    path.poses = [
        stamped("odom", pose(0.0, 0.0, quat_from_yaw(0.0))),
        stamped("odom", pose(math.nan, 1.0)),
        stamped("odom", pose(1.0, 0.0, (0.0, 0.0, 0.0, 0.0))),
        stamped("odom", pose(2.0, 1.0, quat_from_yaw(-1.0))),
    ]
    got = gio.poses_from_path(path)
    assert len(got) == 2
    assert got[0] == pytest.approx((0.0, 0.0, 0.0)) and got[1] == pytest.approx((2.0, 1.0, -1.0))
    assert gio.poses_from_path(Path()) == []


def test_pose_stamped_from_a_quaternion_or_a_yaw():
    now = rospy.Time(12, 500)
    m = gio.make_pose_stamped("odom", now, 1.0, 2.0, 0.94, (0.3825, 0.9240, 0.0, 0.0))
    assert m.header.frame_id == "odom" and m.header.stamp == now
    assert (m.pose.position.x, m.pose.position.y, m.pose.position.z) == (1.0, 2.0, 0.94)
    o = m.pose.orientation
    assert (o.x, o.y, o.z, o.w) == (0.3825, 0.9240, 0.0, 0.0)
    m = gio.make_pose_stamped("odom", now, 0.0, 0.0, 0.0, yaw=math.pi / 2)
    o = m.pose.orientation
    assert (o.x, o.y, o.z, o.w) == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))
    assert gio.pose2d_of_pose(m.pose).yaw == pytest.approx(math.pi / 2)  # round trip


def test_vector3_and_wrench_builders():
    now = rospy.Time(3)
    v = gio.make_vector3_stamped("", now, 1000.0, 4.4, 500.0)
    assert v.header.frame_id == "" and v.header.stamp == now
    assert (v.vector.x, v.vector.y, v.vector.z) == (1000.0, 4.4, 500.0)
    w = gio.make_wrench_stamped("base_link", now, 80.0, -5.0, 12.5)
    assert w.header.frame_id == "base_link"
    assert (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z) == (80.0, -5.0, 0.0)
    assert (w.wrench.torque.x, w.wrench.torque.y, w.wrench.torque.z) == (0.0, 0.0, 12.5)


def test_pulling_marker_draws_p_sat_in_the_desired_pose_frame():
    # Σ_H_des at (2, 1) heading +y: p_sat (x back 0.3 m, y 0.1 m) points to (1.9, 0.7)
    d = Pose2D(2.0, 1.0, math.pi / 2)
    m = gio.pulling_marker(d, (-0.3, 0.1), "odom", rospy.Time(5, 0), 1.0)
    start, end = m.points
    assert (start.x, start.y, start.z) == pytest.approx((2.0, 1.0, 1.0))
    assert (end.x, end.y, end.z) == pytest.approx((2.0 - 0.1, 1.0 - 0.3, 1.0))
    assert m.header.frame_id == "odom" and m.type == m.ARROW and m.lifetime.to_sec() == 1.0
