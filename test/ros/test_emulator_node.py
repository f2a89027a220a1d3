"""nodes/emulator under a real roscore: /clock advances, every topic it owns is published at
its rate (measured on the stamps, in sim time) in the right frame, /cmd_vel moves the base."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
import yaml

from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.ros

RTF = 2.0  # throttled, so that a 100 Hz /cmd_vel from this process is fresh in sim time


def wait_until(pred, what: str, timeout_s: float, alive=lambda: True, poll_s: float = 0.05):
    """Poll ``pred()`` until it is true; fail naming ``what`` after ``timeout_s`` [s] of wall
    time, or as soon as ``alive()`` is false (the node died)."""
    deadline = time.monotonic() + timeout_s
    while not pred():
        assert alive(), f"the node exited while waiting for {what}"
        assert time.monotonic() < deadline, f"no {what} within {timeout_s} s"
        time.sleep(poll_s)


def _config(tmp_path):
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "emulator.yaml").read_text())
    cfg.update(real_time_factor=RTF, subject_id=5, scenario="config/scenarios/open_lab.yaml")
    path = tmp_path / "emulator.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return cfg, path


def test_emulator_node_publishes_everything_at_its_rate(
    ros_graph, ros_client, node_procs, tmp_path
):
    rospy = ros_client
    from geometry_msgs.msg import PoseStamped, Twist, WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState, LaserScan
    from tf2_msgs.msg import TFMessage

    cfg, path = _config(tmp_path)
    rates = cfg["rates"]
    topics = {
        # topic: (type, rate [Hz], frame)
        "/scan_front": (LaserScan, cfg["lidar"]["rate_hz"], "front_laser"),
        "/scan_rear": (LaserScan, cfg["lidar"]["rate_hz"], "rear_laser"),
        "/odom": (Odometry, rates["odom_rate_hz"], "odom"),
        "/joint_states": (JointState, rates["joint_states_rate_hz"], ""),
        "/cartesian_impedance_controller/ee_pose": (PoseStamped, rates["ee_rate_hz"], "arm_link0"),
        "/cartesian_impedance_controller/ee_wrench": (
            WrenchStamped,
            rates["ee_rate_hz"],
            "arm_link0",
        ),
        "/ground_truth/human_pose": (PoseStamped, rates["ground_truth_rate_hz"], "odom"),
    }
    got: dict[str, list] = {t: [] for t in topics}
    clock: list[float] = []
    tf_static: list = []
    tf_dyn: set = set()
    lock = threading.Lock()

    def keep(topic):
        def cb(m):
            with lock:
                got[topic].append(m)

        return cb

    subs = [rospy.Subscriber(t, ty, keep(t), queue_size=1000) for t, (ty, _, _) in topics.items()]
    subs.append(rospy.Subscriber("/clock", Clock, lambda m: clock.append(m.clock.to_sec())))
    subs.append(rospy.Subscriber("/tf_static", TFMessage, lambda m: tf_static.extend(m.transforms)))
    subs.append(
        rospy.Subscriber(
            "/tf",
            TFMessage,
            lambda m: tf_dyn.update((t.header.frame_id, t.child_frame_id) for t in m.transforms),
        )
    )
    cmd = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    rospy.set_param("/use_sim_time", True)  # as the bringup sets it (this process started before)
    proc = node_procs("emulator", f"_config_file:={path}")
    log_path = ros_graph.log_dir / "emulator.log"

    def wait(pred, what: str, timeout_s: float = 30.0) -> None:
        wait_until(pred, what, timeout_s, alive=lambda: proc.poll() is None)

    try:
        wait(lambda: clock, "/clock")
        t_first = clock[0]
        # every topic flowing, and 1 s of sim time (the latched /tf_static and first /tf too)
        wait(lambda: clock[-1] - t_first >= 1.0 and all(got.values()) and tf_static and tf_dyn,
             "every topic and 1 s of sim time", 60.0)  # fmt: skip
        # drive forward at 0.4 m/s for 3 s of sim time (measured on /clock, not on the wall:
        # a loaded machine may not keep the requested real-time factor)
        x_before = got["/odom"][-1].pose.pose.position.x
        t_start_sim = clock[-1]
        wall_deadline = time.monotonic() + 30.0
        tw = Twist()
        tw.linear.x = 0.4
        while clock[-1] - t_start_sim < 3.0 and time.monotonic() < wall_deadline:
            cmd.publish(tw)
            time.sleep(0.01)  # the command's rate (100 Hz), not a wait
        t_end_sim = clock[-1]
        # the odometry of the end of the drive has arrived
        wait(lambda: got["/odom"][-1].header.stamp.to_sec() >= t_end_sim, "/odom of the drive")
        # NaN commands are dropped with a log line, the node keeps running
        bad = Twist()
        bad.linear.x = float("nan")
        n_odom = len(got["/odom"])
        for _ in range(5):
            cmd.publish(bad)
            time.sleep(0.02)  # the command's rate, not a wait
        wait(lambda: log_path.exists() and "NaN" in log_path.read_text(), "the NaN log line")
        wait(lambda: len(got["/odom"]) > n_odom + 10, "/odom after the NaN commands")
        assert proc.poll() is None
    finally:
        rospy.delete_param("/use_sim_time")
        for s in subs:
            s.unregister()
    with lock:
        snap = {t: list(v) for t, v in got.items()}
    # /clock advances monotonically
    c = np.array(clock)
    assert c[-1] - c[0] > 3.0
    assert np.all(np.diff(c) > 0)
    for topic, (_, rate, frame) in topics.items():
        msgs = snap[topic]
        assert len(msgs) > 20, topic
        stamps = np.array([m.header.stamp.to_sec() for m in msgs])
        assert np.median(np.diff(stamps)) == pytest.approx(1.0 / rate, rel=0.1), topic
        assert {m.header.frame_id for m in msgs} == {frame}, topic
    scan = snap["/scan_front"][-1]
    assert len(scan.ranges) == 541 and scan.angle_min == pytest.approx(-np.radians(135))
    assert snap["/odom"][-1].child_frame_id == "base_link"
    assert len(snap["/joint_states"][-1].name) == 7
    assert {(t.header.frame_id, t.child_frame_id) for t in tf_static} >= {
        ("base_link", "front_laser"),
        ("base_link", "rear_laser"),
        ("base_link", "arm_link0"),
    }
    assert ("odom", "base_link") in tf_dyn and ("arm_link0", "ee_link") in tf_dyn
    # the base followed /cmd_vel, and the walker followed the base
    odom = snap["/odom"][-1]
    assert odom.pose.pose.position.x - x_before > 0.6
    truth = snap["/ground_truth/human_pose"]
    assert truth[-1].pose.position.x - truth[0].pose.position.x > 0.3
    assert "NaN" in log_path.read_text()
