"""nodes/legs_tracker through a real roscore: a slice of the real bag (accuracy bound, same
answers as the in-process core), and our robot's rear laser with its tf (person behind)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import LegsTracker, LegsTrackerParams
from adaptive_guide.legs.metrics import clear_mot
from adaptive_guide.legs.synthetic import LaserModel, Scene, cast
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.ros

BAG_CONFIG = PACKAGE_ROOT / "config" / "legs_tracker_bag.yaml"
SLICE = slice(0, 250)  # the first 25 s: standing, then walking and turning


@pytest.fixture(scope="module")
def bag():
    from adaptive_guide.ros.legs_io import BAG_PATH, read_annotated_bag

    if not BAG_PATH.exists():
        pytest.skip(f"real bag not found at {BAG_PATH}")
    return read_annotated_bag()


def test_bag_slice_through_the_node(ros_client, node_procs, bag):
    from adaptive_guide.ros.legs_io import LockstepReplayer, arrays_to_scan, scan_to_arrays

    proc = node_procs("legs_tracker", f"_config_file:={BAG_CONFIG}")
    rep = LockstepReplayer("/scan_base2", timeout_s=5.0)
    assert rep.wait_connected(), "legs_tracker did not connect"
    scans = bag.scans[SLICE]
    node_est = []
    for k, msg in enumerate(scans):
        xy, _ = rep.step(arrays_to_scan(scan_to_arrays(msg), seq=k))
        node_est.append(xy)
    assert proc.poll() is None
    rep.close()
    # the in-process core on the same scans
    tracker = LegsTracker(load_yaml(LegsTrackerParams, BAG_CONFIG), info=lambda m: None)
    core_est = []
    for msg in scans:
        s = scan_to_arrays(msg)
        out = tracker.process_scan(s.stamp_s, s.ranges, s.angle_min_rad, s.angle_increment_rad,
                                   s.range_min_m, s.range_max_m, Pose2D())  # fmt: skip
        core_est.append(out.person_xy)
    for a, b in zip(node_est, core_est, strict=True):
        assert (a is None) == (b is None)
        if a is not None:
            assert np.hypot(*(a - b)) < 1e-6
    inside = bag.annotated_scan < len(scans)
    m = clear_mot([node_est[k] for k in bag.annotated_scan[inside]], list(bag.truth_xy[inside]))
    assert m.frames > 200
    assert m.motp_m < 0.08  # the published tracker: 0.09 m on the whole sequence
    assert m.miss_rate < 0.02 and m.fp_rate < 0.01


def test_robot_rear_laser_with_tf_person_behind(ros_client, node_procs):
    import rospy
    import tf2_ros
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from std_msgs.msg import String

    from adaptive_guide.ros.legs_io import LockstepReplayer, ScanArrays, arrays_to_scan

    rear = Pose2D(-0.45, -0.27, -3 * math.pi / 4)  # urdf/adaptive_guide.urdf rear_laser
    bc = tf2_ros.StaticTransformBroadcaster()
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = "base_link", "rear_laser"
    t.transform.translation.x, t.transform.translation.y = rear.x, rear.y
    t.transform.translation.z = 0.28
    t.transform.rotation.z = math.sin(rear.yaw / 2)
    t.transform.rotation.w = math.cos(rear.yaw / 2)
    bc.sendTransform(t)

    statuses: list[str] = []
    poses: list[PoseStamped] = []
    rospy.Subscriber("/legs_tracker/status", String, lambda m: statuses.append(m.data))
    rospy.Subscriber("/human_pose", PoseStamped, poses.append)
    # config/legs_tracker.yaml: /scan_front, /scan_rear (named: the bag test's private
    # ~config_file stays on the parameter server)
    proc = node_procs(
        "legs_tracker", f"_config_file:={PACKAGE_ROOT / 'config' / 'legs_tracker.yaml'}"
    )
    rep = LockstepReplayer("/scan_rear", timeout_s=2.0)
    assert rep.wait_connected(), f"connections {rep.connections()}"

    laser = LaserModel()
    scene = Scene()
    legs = scene.add_person((-1.4, 0.1), heading_rad=0.0)
    truth = np.mean(legs, axis=0)
    ranges = cast(scene, rear, laser)
    t0 = 1000.0

    def scan(k: int, frame: str = "rear_laser"):
        return arrays_to_scan(
            ScanArrays(t0 + 0.1 * k, frame, ranges, laser.angle_min_rad,
                       laser.angle_increment_rad, laser.range_min_m, laser.range_max_m),
            seq=k,
        )  # fmt: skip

    # the first scans may come before the node has the static transform: it skips them
    answered = []
    for k in range(30):
        xy, dt = rep.step(scan(k))
        if dt is not None:
            answered.append((k, xy))
        if len(answered) >= 5:
            break
    assert len(answered) >= 5
    xy = answered[-1][1]
    assert xy is not None and np.hypot(*(xy - truth)) < 0.03
    last = poses[-1]
    assert last.header.frame_id == "base_link"
    assert last.header.stamp == scan(answered[-1][0]).header.stamp  # stamp = the scan's
    # a scan in an unknown frame: skipped (logged once), no crash, good scans still answered
    k = answered[-1][0] + 1
    assert rep.step(scan(k, frame="nowhere")) == (None, None)
    assert proc.poll() is None
    xy, dt = rep.step(scan(k + 1))
    assert dt is not None and np.hypot(*(xy - truth)) < 0.03
    deadline = rospy.Time.now() + rospy.Duration(2.0)
    while "tracking" not in statuses and rospy.Time.now() < deadline:
        rospy.sleep(0.05)
    assert statuses[0] == "searching" and "tracking" in statuses
    rep.close()


def _tf(frame: str, child: str, pose: Pose2D, stamp, z: float = 0.0):
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id, t.child_frame_id = frame, child
    t.transform.translation.x, t.transform.translation.y = pose.x, pose.y
    t.transform.translation.z = z
    t.transform.rotation.z = math.sin(pose.yaw / 2)
    t.transform.rotation.w = math.cos(pose.yaw / 2)
    return t


def test_robot_turning_with_odom_and_a_swung_handle(ros_client, node_procs):
    """Issue 12: the node reads odom -> base_link and base_link -> ee_link from tf with every
    scan. The handle has swung to (-0.75, 0.6) (a sharp turn); the person stands beside it at
    (-0.45, 0.95), outside the window behind the base and beyond the lock radius around the
    nominal expected place, seen by the front laser; the base then turns in place (-0.03 rad
    per scan), the person sweeping in base_link. The node locks them and its answers are the
    in-process core's given the same odometry and handle (so it used both transforms)."""
    import rospy
    import tf2_ros

    from adaptive_guide.ros.legs_io import LockstepReplayer, ScanArrays, arrays_to_scan

    front = Pose2D(0.45, 0.27, math.pi / 4)  # urdf/adaptive_guide.urdf front_laser
    handle = Pose2D(-0.75, 0.6, 0.0)
    static = tf2_ros.StaticTransformBroadcaster()
    now = rospy.Time.now()
    static.sendTransform([_tf("base_link", "front_laser", front, now, 0.28),
                          _tf("base_link", "ee_link", handle, now, 0.94)])  # fmt: skip
    odom_tf = tf2_ros.TransformBroadcaster()
    proc = node_procs(
        "legs_tracker",
        f"_config_file:={PACKAGE_ROOT / 'config' / 'legs_tracker.yaml'}",
        log_name="legs_tracker_turning",
    )
    rep = LockstepReplayer("/scan_front", timeout_s=2.0)
    assert rep.wait_connected(), f"connections {rep.connections()}"
    params = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
    core = LegsTracker(params, warn=lambda m: None, info=lambda m: None)
    laser = LaserModel()
    person_odom = np.array([-0.45, 0.95])  # the base starts at the odom origin
    t0, answers = 2000.0, []
    for k in range(25):
        base = Pose2D(0.0, 0.0, -0.03 * max(k - 5, 0))
        stamp = rospy.Time.from_sec(t0 + 0.1 * k)
        odom_tf.sendTransform(_tf("odom", "base_link", base, stamp))
        rospy.sleep(0.03)  # the node's listener has this scan's odometry
        scene = Scene()
        legs = scene.add_person(tuple(person_odom), heading_rad=math.pi / 2)
        ranges = cast(scene, base.compose(front), laser)
        s = ScanArrays(t0 + 0.1 * k, "front_laser", ranges, laser.angle_min_rad,
                       laser.angle_increment_rad, laser.range_min_m, laser.range_max_m)  # fmt: skip
        xy, dt = rep.step(arrays_to_scan(s, seq=k))
        if dt is None:  # before the node had the static transforms: skipped
            continue
        out = core.process_scan(s.stamp_s, s.ranges, s.angle_min_rad, s.angle_increment_rad,
                                s.range_min_m, s.range_max_m, front, base_in_odom=base,
                                handle_xy=np.array([handle.x, handle.y]))  # fmt: skip
        truth = np.array(base.inverse().transform_point(*np.mean(legs, axis=0)))
        answers.append((xy, out.person_xy, truth))
    assert proc.poll() is None
    assert len(answers) >= 15
    tracked = [(a, b, g) for a, b, g in answers if b is not None]
    assert len(tracked) >= len(answers) - 3  # locked within acquire_scans
    for node_xy, core_xy, truth in tracked:
        assert node_xy is not None and np.hypot(*(node_xy - core_xy)) < 1e-6
        assert np.hypot(*(node_xy - truth)) < 0.05
    # it swept > 0.3 m in base_link while tracked
    assert np.hypot(*(tracked[0][2] - tracked[-1][2])) > 0.3
    rep.close()
