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

CTRL_WRENCH = "/cartesian_impedance_controller/ee_wrench"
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


def test_fault_events_silence_a_scan_hold_odom_and_publish_e_stop(
    ros_graph, ros_client, node_procs, tmp_path
):
    """laser_dropout stops /scan_front for its duration, then it resumes; odom_freeze holds
    /odom (same stamp) and the odom->base_link tf; e_stop publishes true, then false; the at_s
    clock starts at the goal; let_go drops the hand force; every start and end goes out on
    /emulator/events with its sim time."""
    import json

    rospy = ros_client
    from geometry_msgs.msg import PoseStamped, WrenchStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import Bool, String
    from tf2_msgs.msg import TFMessage

    scn = yaml.safe_load((PACKAGE_ROOT / "config" / "scenarios" / "open_lab.yaml").read_text())
    scn["events"] = [
        {"kind": "laser_dropout", "at_s": 1.0, "topic": "/scan_front", "duration_s": 1.0},
        {"kind": "odom_freeze", "at_s": 2.5, "duration_s": 1.0},
        {"kind": "e_stop", "at_s": 4.0, "duration_s": 1.0},
        {"kind": "let_go", "at_s": 0.5},
    ]
    scn_path = tmp_path / "faults.yaml"
    scn_path.write_text(yaml.safe_dump(scn))
    cfg, path = _config(tmp_path)
    cfg["scenario"] = str(scn_path)
    path.write_text(yaml.safe_dump(cfg))
    got = {k: [] for k in ("front", "rear", "odom", "tf", "wrench", "events", "estop")}
    clock: list[float] = []
    lock = threading.Lock()

    def keep(key, f=lambda m: m):
        def cb(m):
            with lock:
                got[key].append(f(m))

        return cb

    def stamp(m):
        return m.header.stamp.to_sec()

    def base_tf_stamps(m):
        return [stamp(t) for t in m.transforms if t.child_frame_id == "base_link"]

    def wrench(m):
        f = m.wrench.force
        return (stamp(m), f.x, f.y, f.z)

    Sub = rospy.Subscriber
    subs = [
        Sub("/scan_front", LaserScan, keep("front", stamp)),
        Sub("/scan_rear", LaserScan, keep("rear", stamp)),
        Sub("/odom", Odometry, keep("odom", stamp), queue_size=500),
        Sub("/tf", TFMessage, keep("tf", base_tf_stamps), queue_size=500),
        Sub(CTRL_WRENCH, WrenchStamped, keep("wrench", wrench), queue_size=500),
        Sub("/emulator/events", String, keep("events", lambda m: json.loads(m.data))),
        Sub("/e_stop", Bool, keep("estop", lambda m: m.data)),
        Sub("/clock", Clock, lambda m: clock.append(m.clock.to_sec())),
    ]
    goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
    proc = node_procs("emulator", f"_config_file:={path}")

    def wait(pred, what: str, timeout_s: float = 60.0) -> None:
        wait_until(pred, what, timeout_s, alive=lambda: proc.poll() is None)

    try:
        wait(lambda: len(clock) > 10 and got["front"] and got["odom"], "/clock and the topics")
        t_before_goal = clock[-1]
        time.sleep(0.5)  # wall; nothing fires before the goal however long it takes
        with lock:
            assert got["events"] == []
        msg = PoseStamped()
        msg.header.frame_id = "odom"
        goal.publish(msg)
        wait(lambda: sum(e["phase"] == "end" for e in got["events"]) >= 3, "the faults' ends")
        t_last_end = max(e["t_s"] for e in got["events"] if e["phase"] == "end")
        wait(lambda: clock[-1] > t_last_end + 1.0, "1 s of sim time after the faults")
        wait(lambda: got["odom"][-1] > t_last_end + 0.5, "/odom after the faults")
    finally:
        goal.unregister()  # latched: a later node of this session must not hear it
        for s in subs:
            s.unregister()
    with lock:
        snap = {k: list(v) for k, v in got.items()}
    ev = {(e["kind"], e["phase"]): e["t_s"] for e in snap["events"]}
    t0 = ev[("let_go", "start")] - 0.5  # the event clock's origin: the goal's arrival
    assert t0 >= t_before_goal
    for kind, at, dur in (("laser_dropout", 1.0, 1.0), ("odom_freeze", 2.5, 1.0),
                          ("e_stop", 4.0, 1.0)):  # fmt: skip
        assert ev[(kind, "start")] - t0 == pytest.approx(at, abs=0.002), kind
        assert ev[(kind, "end")] - ev[(kind, "start")] == pytest.approx(dur, abs=0.002), kind
    # laser_dropout: no /scan_front stamp inside the dropout, /scan_rear goes on, then resumes
    a, b = ev[("laser_dropout", "start")], ev[("laser_dropout", "end")]
    front, rear = np.array(snap["front"]), np.array(snap["rear"])
    assert not np.any((front > a + 0.005) & (front < b - 0.005))
    assert np.sum((rear > a) & (rear < b)) >= 20  # 25 Hz for 1 s
    assert np.sum(front > b) >= 10
    # odom_freeze: /odom keeps coming with the held stamp, the base tf stops; both go on after
    a, b = ev[("odom_freeze", "start")], ev[("odom_freeze", "end")]
    odom = np.array(snap["odom"])
    assert np.all(np.diff(odom) >= 0.0)  # held, never back in time
    held = odom[int(np.searchsorted(odom, a, side="right")) - 1]
    assert a - 0.021 < held <= a  # the last message before the freeze ...
    assert np.sum(odom == held) >= 45  # ... repeated at 50 Hz for the 1 s
    assert not np.any((odom > a + 1e-6) & (odom < b - 0.005))
    tf_stamps = np.array([s for m in snap["tf"] for s in m])
    assert not np.any((tf_stamps > a + 0.005) & (tf_stamps < b - 0.005))
    assert np.sum(tf_stamps > b) >= 20 and np.sum(odom > b) >= 10
    # e_stop: true, then false, latched Bools
    assert snap["estop"] == [True, False]
    # let_go: the hand force is 0 from 0.5 s on (the ee_wrench's stamps)
    w = np.array(snap["wrench"])
    after = w[w[:, 0] > ev[("let_go", "start")] + 0.011]
    assert len(after) > 100 and np.abs(after[:, 1:]).max() == 0.0


def test_ground_truth_pedestrians_published_and_moving(ros_graph, ros_client, node_procs, tmp_path):
    """/ground_truth/pedestrians: a PoseArray in odom at the odom rate, one pose per scenario
    pedestrian (social_crossing: a social one, an oblivious one), standing at their first
    waypoints until the first goal, then walking."""
    rospy = ros_client
    from geometry_msgs.msg import PoseArray, PoseStamped

    cfg, path = _config(tmp_path)
    cfg["scenario"] = "config/scenarios/social_crossing.yaml"
    path.write_text(yaml.safe_dump(cfg))
    got: list = []
    lock = threading.Lock()

    def keep(m):
        with lock:
            got.append((m.header.stamp.to_sec(), m.header.frame_id,
                        [(p.position.x, p.position.y) for p in m.poses]))  # fmt: skip

    sub = rospy.Subscriber("/ground_truth/pedestrians", PoseArray, keep, queue_size=1000)
    # the goal remapped: no latched goal of another test of this session reaches the node
    goal = rospy.Publisher("/test_pedestrians/goal", PoseStamped, queue_size=1, latch=True)
    proc = node_procs(
        "emulator", f"_config_file:={path}", "/move_base_simple/goal:=/test_pedestrians/goal"
    )

    def wait(pred, what: str, timeout_s: float = 60.0) -> None:
        wait_until(pred, what, timeout_s, alive=lambda: proc.poll() is None)

    try:
        wait(lambda: len(got) > 25, "/ground_truth/pedestrians")
        with lock:
            before = list(got)
        msg = PoseStamped()
        msg.header.frame_id = "odom"
        goal.publish(msg)
        # the social one's start_delay_s is 5.3 s after the goal: 8 s of sim time after it
        wait(lambda: got[-1][0] > before[-1][0] + 8.0, "8 s of pedestrians after the goal")
    finally:
        goal.unregister()
        sub.unregister()
    with lock:
        snap = list(got)
    assert {m[1] for m in snap} == {"odom"}
    assert {len(m[2]) for m in snap} == {2}
    stamps = np.array([m[0] for m in snap])
    assert np.median(np.diff(stamps)) == pytest.approx(1.0 / cfg["rates"]["odom_rate_hz"], rel=0.1)
    # before the goal both stand at their first waypoints
    for _, _, poses in before:
        assert poses == [(4.0, -3.0), (-1.0, 3.2)]
    (sx, sy), (ox, oy) = snap[-1][2]
    assert ox - (-1.0) > 0.9 * 6.0 and oy == pytest.approx(3.2)  # oblivious: 0.9 m/s along y = 3.2
    assert sy > -3.0 + 1.0 and sx == pytest.approx(4.0, abs=0.3)  # social: crossing north
