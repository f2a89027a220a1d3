"""nodes/safety_supervisor through its topics on a real roscore (fixtures in conftest.py):
e-stop in and out along the ramp, a silent source named in the state, one diagnostic status per
check."""

from __future__ import annotations

import math
import threading
import time

import pytest

pytestmark = pytest.mark.ros

rospy = pytest.importorskip("rospy")
pytest.importorskip("diagnostic_msgs")
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import PoseStamped, WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402
from std_msgs.msg import Bool, Float64, String  # noqa: E402

SOURCES = [
    {"name": "scan_front", "topic": "/scan_front", "timeout_s": 0.5, "policy": "stop"},
    {"name": "odom", "topic": "/odom", "timeout_s": 0.5, "policy": "stop"},
    {"name": "human_pose", "topic": "/human_pose", "timeout_s": 0.5, "policy": "stop"},
    {"name": "ee_wrench", "topic": "/cartesian_impedance_controller/ee_wrench",
     "timeout_s": 0.5, "policy": "stop"},
]  # fmt: skip
CHECKS = ["scan_front", "odom", "human_pose", "ee_wrench", "tracker_lost", "tracker_coasting",
          "grip_released", "person_stopped", "person_side_step", "hand_force",
          "e_stop"]  # fmt: skip


class Record:
    """Every message on a topic, with its arrival (monotonic) time."""

    def __init__(self, topic: str, cls):
        self.msgs: list = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, cls, self._cb, queue_size=100)

    def _cb(self, m) -> None:
        with self.lock:
            self.msgs.append(m)

    def since(self, n: int) -> list:
        with self.lock:
            return self.msgs[n:]

    def wait(self, pred, timeout_s: float = 10.0):
        """The first message from now on meeting ``pred`` (None if none in the timeout)."""
        n = len(self.msgs)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for m in self.since(n):
                if pred(m):
                    return m
            time.sleep(0.02)
        return None


class Feed:
    """The inputs at 50 Hz from one thread; a topic in ``silent`` is not published."""

    def __init__(self):
        self.pubs = {
            "/scan_front": rospy.Publisher("/scan_front", LaserScan, queue_size=1),
            "/odom": rospy.Publisher("/odom", Odometry, queue_size=1),
            "/human_pose": rospy.Publisher("/human_pose", PoseStamped, queue_size=1),
            "/cartesian_impedance_controller/ee_wrench": rospy.Publisher(
                "/cartesian_impedance_controller/ee_wrench", WrenchStamped, queue_size=1
            ),
        }
        self.silent: set[str] = set()
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _msg(self, topic: str):
        if topic == "/odom":
            m = Odometry()
            m.header.frame_id, m.pose.pose.orientation.w = "odom", 1.0
            return m
        if topic == "/human_pose":
            m = PoseStamped()
            m.header.frame_id, m.pose.position.x, m.pose.orientation.w = "base_link", -1.2, 1.0
            return m
        if topic.endswith("ee_wrench"):
            m = WrenchStamped()
            m.header.frame_id, m.wrench.force.x = "arm_link0", 15.0
            return m
        return LaserScan(header=rospy.Header(frame_id="front_laser"))

    def _run(self) -> None:
        while not self._stop.is_set():
            for topic, pub in self.pubs.items():
                if topic not in self.silent:
                    pub.publish(self._msg(topic))
            time.sleep(0.02)

    def stop(self) -> None:
        self._stop.set()
        self.thread.join()
        for p in self.pubs.values():
            p.unregister()


def ramped(values: list[float], ramp_per_s: float, rate_hz: float = 50.0) -> bool:
    """Passed through every intermediate value of a ramp at ``ramp_per_s`` between 0 and 1
    (no jump): ceil(rate / ramp) - 1 of them (2 at 20 /s and 50 Hz)."""
    needed = math.ceil(rate_hz / ramp_per_s - 1e-9) - 1
    return sum(1 for v in values if 0.0 < v < 1.0) >= needed


def checks_array(m: DiagnosticArray) -> bool:
    """The supervisor's own checks (not its "safety_supervisor: health" status, issue 15)."""
    return any(s.name == "safety_supervisor: e_stop" for s in m.status)


def test_e_stop_silence_and_diagnostics(ros_client, node_procs, tmp_path):
    import yaml

    from adaptive_guide.robot_description import PACKAGE_ROOT

    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "safety_supervisor.yaml").read_text())
    cfg.update(sources=SOURCES, ramp_up_per_s=1.0)  # 1 s back to 1 keeps the test short
    (tmp_path / "ss.yaml").write_text(yaml.safe_dump(cfg))
    state = Record("/safety/state", String)
    limit = Record("/safety/alpha_limit", Float64)
    diag = Record("/diagnostics", DiagnosticArray)
    tracker = rospy.Publisher("/legs_tracker/status", String, queue_size=1, latch=True)
    e_stop = rospy.Publisher("/e_stop", Bool, queue_size=1, latch=True)
    tracker.publish(String("tracking"))
    feed = Feed()
    try:
        node_procs("safety_supervisor", f"_config_file:={tmp_path / 'ss.yaml'}")
        assert state.wait(lambda m: m.data == "ok", 30.0) is not None, state.msgs[-3:]
        assert limit.wait(lambda m: m.data == 1.0, 10.0) is not None
        m = diag.wait(checks_array, 5.0)
        assert [s.name for s in m.status] == [f"safety_supervisor: {c}" for c in CHECKS]
        assert all(s.level == DiagnosticStatus.OK for s in m.status)

        n = len(limit.msgs)
        e_stop.publish(Bool(True))
        assert state.wait(lambda m: m.data == "estop", 5.0) is not None
        assert limit.wait(lambda m: m.data == 0.0, 5.0) is not None
        assert ramped([m.data for m in limit.since(n)], cfg["ramp_down_per_s"])
        time.sleep(1.0)  # no timeout releases an e-stop
        assert state.msgs[-1].data == "estop" and limit.msgs[-1].data == 0.0
        m = diag.wait(checks_array, 5.0)
        e = next(s for s in m.status if s.name.endswith("e_stop"))
        assert e.level == DiagnosticStatus.ERROR and e.message == "e_stop engaged"

        n = len(limit.msgs)
        e_stop.publish(Bool(False))
        assert state.wait(lambda m: m.data == "ok", 5.0) is not None
        assert limit.wait(lambda m: m.data == 1.0, 10.0) is not None
        back = [m.data for m in limit.since(n)]
        assert ramped(back, cfg["ramp_up_per_s"]) and back == sorted(back)  # never back

        feed.silent = {"/scan_front"}
        m = state.wait(lambda m: m.data.startswith("stop"), 5.0)
        assert m is not None and m.data == "stop: scan_front silent"
        assert limit.wait(lambda m: m.data == 0.0, 5.0) is not None
        m = diag.wait(lambda m: any(s.level == DiagnosticStatus.ERROR for s in m.status), 5.0)
        bad = [(s.name, s.message) for s in m.status if s.level != DiagnosticStatus.OK]
        assert bad == [("safety_supervisor: scan_front", "scan_front silent")]
        feed.silent = set()
        assert state.wait(lambda m: m.data == "ok", 5.0) is not None
    finally:
        feed.stop()
        for x in (state, limit, diag):
            x.sub.unregister()
        tracker.unregister()
        e_stop.unregister()
