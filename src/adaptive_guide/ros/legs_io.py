"""ROS glue of the legs tracker: LaserScan -> arrays, outputs -> PoseStamped / PoseArray, and
the reader of the annotated real bag (../shared/data/legs/). The sensor's planar pose from tf2
is :func:`adaptive_guide.ros.geometry_msgs_io.pose2d_of_transform`."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class ScanArrays:
    """The fields of a sensor_msgs/LaserScan the core needs."""

    stamp_s: float
    frame_id: str
    ranges: np.ndarray
    angle_min_rad: float
    angle_increment_rad: float
    range_min_m: float
    range_max_m: float


def scan_to_arrays(msg) -> ScanArrays:
    """sensor_msgs/LaserScan -> ScanArrays (ranges as float64)."""
    return ScanArrays(
        msg.header.stamp.to_sec(),
        msg.header.frame_id.lstrip("/"),
        np.asarray(msg.ranges, dtype=float),
        float(msg.angle_min),
        float(msg.angle_increment),
        float(msg.range_min),
        float(msg.range_max),
    )


def arrays_to_scan(s: ScanArrays, seq: int = 0):
    """ScanArrays -> sensor_msgs/LaserScan (for tests and replays)."""
    import rospy
    from sensor_msgs.msg import LaserScan

    msg = LaserScan()
    msg.header.seq = seq
    msg.header.stamp = rospy.Time.from_sec(s.stamp_s)
    msg.header.frame_id = s.frame_id
    msg.angle_min = s.angle_min_rad
    msg.angle_increment = s.angle_increment_rad
    msg.angle_max = s.angle_min_rad + s.angle_increment_rad * max(len(s.ranges) - 1, 0)
    msg.range_min = s.range_min_m
    msg.range_max = s.range_max_m
    msg.ranges = [float(r) for r in s.ranges]
    return msg


def person_pose_msg(xy: np.ndarray, stamp, frame_id: str):
    """Sigma_H as geometry_msgs/PoseStamped (identity orientation: a position estimate)."""
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.pose.position.x, msg.pose.position.y = float(xy[0]), float(xy[1])
    msg.pose.orientation.w = 1.0
    return msg


def legs_msg(legs: list[np.ndarray], stamp, frame_id: str):
    """The guided person's leg centroids as geometry_msgs/PoseArray."""
    from geometry_msgs.msg import Pose, PoseArray

    msg = PoseArray()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    for leg in legs:
        p = Pose()
        p.position.x, p.position.y = float(leg[0]), float(leg[1])
        p.orientation.w = 1.0
        msg.poses.append(p)
    return msg


def lookup_planar(tf_buffer, parent: str, child: str, stamp, max_age_s: float):
    """The planar pose (Pose2D) of ``child`` in ``parent`` at ``stamp`` (rospy.Time) from a
    tf2 buffer, without waiting: at the stamp if the buffer holds it, else the latest one if
    it is at most max_age_s [s] older than the stamp (e.g. odom's tf is a few ms behind a
    scan). Returns (pose or None, reason of the failure or "")."""
    import rospy
    import tf2_ros

    from adaptive_guide.ros.geometry_msgs_io import pose2d_of_transform

    errors = (
        tf2_ros.LookupException,
        tf2_ros.ConnectivityException,
        tf2_ros.ExtrapolationException,
        tf2_ros.TimeoutException,
    )
    try:
        tf = tf_buffer.lookup_transform(parent, child, stamp)
    except errors:
        try:
            tf = tf_buffer.lookup_transform(parent, child, rospy.Time(0))
        except errors as e:
            return None, str(e).strip() or type(e).__name__
        age_s = (stamp - tf.header.stamp).to_sec()
        if age_s > max_age_s:
            return None, f"latest transform {age_s:.2f} s older than the scan"
    pose = pose2d_of_transform(tf)
    return (pose, "") if pose is not None else (None, "transform not finite")


class LegsFrames:
    """nodes/legs_tracker's frame questions over a tf2 buffer: each laser's fixed mount in the
    base frame (looked up once, then cached), and per scan the base in odom and the handle in
    the base frame at the scan's stamp (None: the core holds the last one). ``warn_once(key,
    text)`` is the tracker's one-line-per-problem log."""

    #: odom's tf comes every 10 ms: a latest transform more than this before the scan means
    #: odometry is gone (an odom freeze), not late [s]
    ODOM_MAX_AGE_S = 0.2
    #: the handle's tf comes at 50 Hz (robot_state_publisher from /joint_states; the emulator
    #: alone: with ee_pose, 100 Hz); older than this it is not used [s]
    HANDLE_MAX_AGE_S = 0.5

    def __init__(self, tf_buffer, base_frame: str, odom_frame: str, handle_frame: str,
                 tf_timeout_s: float, warn_once, info=None):  # fmt: skip
        from adaptive_guide.geometry import Pose2D

        self.tf = tf_buffer
        self.base_frame = base_frame.lstrip("/")
        self.odom_frame = odom_frame.lstrip("/")
        self.handle_frame = handle_frame.lstrip("/")
        self.tf_timeout_s = tf_timeout_s
        self.warn_once = warn_once
        self.info = info or (lambda _text: None)
        self.sensor_poses: dict = {self.base_frame: Pose2D()}

    def sensor_pose(self, frame: str, topic: str):
        """The laser ``frame``'s planar pose in the base frame (the laser is assumed level: roll
        and pitch dropped); None (and one log line) without a frame_id or a finite tf."""
        pose = self.sensor_poses.get(frame)
        if pose is not None:
            return pose
        if not frame:
            self.warn_once(f"noframe:{topic}", f"{topic}: scan without frame_id; skipped")
            return None
        import rospy
        import tf2_ros

        from adaptive_guide.ros.geometry_msgs_io import pose2d_of_transform

        try:
            tf = self.tf.lookup_transform(
                self.base_frame, frame, rospy.Time(0), rospy.Duration(self.tf_timeout_s)
            )
        except (tf2_ros.LookupException, tf2_ros.ConnectivityException,
                tf2_ros.ExtrapolationException, tf2_ros.TimeoutException) as e:  # fmt: skip
            self.warn_once(
                f"tf:{frame}",
                f"{topic}: no transform {self.base_frame} <- {frame} ({e}); scans skipped",
            )
            return None
        pose = pose2d_of_transform(tf)
        if pose is None:
            self.warn_once(
                f"badtf:{frame}",
                f"{topic}: transform {self.base_frame} <- {frame} is not finite; scans skipped",
            )
            return None
        self.sensor_poses[frame] = pose
        self.info(f"legs_tracker: {frame} at ({pose.x:.3f}, {pose.y:.3f}) m, "
                  f"yaw {pose.yaw:.3f} rad in {self.base_frame}")  # fmt: skip
        return pose

    def moving(self, stamp) -> tuple:
        """(the base in odom, the handle (x, y) in the base frame) at ``stamp``; each None
        when not configured ("" frame) or when tf has none (e.g. during an odom freeze)."""
        odom = handle = None
        if self.odom_frame:
            odom, err = lookup_planar(
                self.tf, self.odom_frame, self.base_frame, stamp, self.ODOM_MAX_AGE_S
            )
            if odom is None:
                self.warn_once(
                    "tf:odom", f"no {self.odom_frame} <- {self.base_frame} ({err}); base held"
                )
        if self.handle_frame:
            pose, err = lookup_planar(
                self.tf, self.base_frame, self.handle_frame, stamp, self.HANDLE_MAX_AGE_S
            )
            if pose is None:
                self.warn_once(
                    "tf:handle",
                    f"no {self.base_frame} <- {self.handle_frame} ({err}); last handle place held",
                )
            else:
                handle = np.array([pose.x, pose.y])
        return odom, handle


# ---------------------------------------------------------------------------- the real bag
BAG_DIR = Path(__file__).resolve().parents[4] / "shared" / "data" / "legs"
BAG_PATH = BAG_DIR / "person_following_outdoor_1_first240s.bag"
BAG_SCAN_TOPIC = "/scan_base2"
BAG_TRUTH_TOPIC = "/ground_truth_people_tracks"


@dataclass
class AnnotatedBag:
    """Scans in recording order, and per annotation the index of its scan and the truth."""

    scans: list  # sensor_msgs/LaserScan messages (as deserialised from the bag)
    bag_times_s: np.ndarray
    annotated_scan: np.ndarray  # (K,) index into scans: the latest scan before the annotation
    truth_xy: np.ndarray  # (K, 2) [m] in the laser frame


def read_annotated_bag(path: Path | str = BAG_PATH) -> AnnotatedBag:
    """Read the bag; pair each annotation with the latest scan recorded before it (bag time).

    leg_tracker/Person is not installed: rosbag builds its class from the bag's definition.
    """
    import rosbag

    scans, times, truth_t, truth = [], [], [], []
    with rosbag.Bag(str(path)) as bag:
        for topic, msg, t in bag.read_messages(topics=[BAG_SCAN_TOPIC, BAG_TRUTH_TOPIC]):
            if topic == BAG_SCAN_TOPIC:
                scans.append(msg)
                times.append(t.to_sec())
            else:
                truth_t.append(t.to_sec())
                truth.append((msg.pose.position.x, msg.pose.position.y))
    bag_times = np.asarray(times)
    idx = np.searchsorted(bag_times, np.asarray(truth_t), side="right") - 1
    ok = idx >= 0
    return AnnotatedBag(scans, bag_times, idx[ok], np.asarray(truth, dtype=float)[ok])


class LockstepReplayer:
    """Publish scans to a running legs_tracker one at a time and wait for its answer on /legs
    (published for every processed scan), so a replay is deterministic whatever the load.

    Call from a process that is already a rospy node.
    """

    def __init__(self, scan_topic: str = BAG_SCAN_TOPIC, timeout_s: float = 2.0):
        import rospy
        from geometry_msgs.msg import PoseArray, PoseStamped
        from sensor_msgs.msg import LaserScan

        self.timeout_s = timeout_s
        # filled by the subscriber threads (single dict stores are atomic under the GIL);
        # step() polls them: a Condition shared with rospy's threads missed wake-ups here
        self._legs: dict[float, tuple[float, object]] = {}  # stamp -> (receipt time, msg)
        self._poses: dict[float, object] = {}
        self.pub = rospy.Publisher(scan_topic, LaserScan, queue_size=100)
        # tcp_nodelay: without it Nagle's algorithm holds small messages ~40 ms
        self.sub_legs = rospy.Subscriber(
            "/legs", PoseArray, self._on_legs, queue_size=100, tcp_nodelay=True
        )
        self.sub_pose = rospy.Subscriber(
            "/human_pose", PoseStamped, self._on_pose, queue_size=100, tcp_nodelay=True
        )

    def _on_legs(self, msg) -> None:
        import time

        self._legs[msg.header.stamp.to_sec()] = (time.perf_counter(), msg)

    def _on_pose(self, msg) -> None:
        self._poses[msg.header.stamp.to_sec()] = msg

    def close(self) -> None:
        self.pub.unregister()
        self.sub_legs.unregister()
        self.sub_pose.unregister()

    def connections(self) -> tuple[int, int, int]:
        """(node subscribed to our scans, our /legs and /human_pose connections)."""
        return (
            self.pub.get_num_connections(),
            self.sub_legs.get_num_connections(),
            self.sub_pose.get_num_connections(),
        )

    def wait_connected(self, timeout_s: float = 30.0) -> bool:
        """Until the node subscribes to the scans and publishes /legs to us."""
        import time

        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if min(self.connections()) > 0:
                return True
            time.sleep(0.05)
        return False

    def step(self, scan) -> tuple[np.ndarray | None, float | None]:
        """Publish one LaserScan; (Sigma_H or None, round-trip latency [s] or None on timeout).

        The node sends a scan's /human_pose before its /legs, on another connection: when
        /legs names the person's legs, the pose is waited for too. The latency is taken at the
        /legs callback, so the polling period does not enter it.
        """
        import time

        stamp = scan.header.stamp.to_sec()
        t0 = time.perf_counter()
        deadline = t0 + self.timeout_s
        self.pub.publish(scan)
        while stamp not in self._legs:
            if time.perf_counter() > deadline:
                return None, None
            time.sleep(0.0002)
        t1, legs = self._legs.pop(stamp)
        if legs.poses:
            while stamp not in self._poses and time.perf_counter() < deadline:
                time.sleep(0.0002)
        pose = self._poses.pop(stamp, None)
        xy = None if pose is None else np.array([pose.pose.position.x, pose.pose.position.y])
        return xy, t1 - t0
