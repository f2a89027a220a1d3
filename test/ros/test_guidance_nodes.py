"""The four guidance nodes through their topics on a real roscore (fixtures in conftest.py)."""

from __future__ import annotations

import math
import subprocess
import threading
import time

import pytest

pytestmark = pytest.mark.ros

rospy = pytest.importorskip("rospy")
from geometry_msgs.msg import PoseStamped, Twist, Vector3Stamped, WrenchStamped  # noqa: E402
from nav_msgs.msg import Odometry, Path  # noqa: E402
from std_msgs.msg import Bool, Float64  # noqa: E402


class Last:
    """The latest message on a topic."""

    def __init__(self, topic: str, cls):
        self.msg = None
        self.count = 0
        self.sub = rospy.Subscriber(topic, cls, self._cb, queue_size=10)

    def _cb(self, m) -> None:
        self.msg = m
        self.count += 1

    def wait(self, pred=lambda m: True, timeout_s: float = 10.0):
        """The first latest message meeting ``pred`` within the timeout (None if none did)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            m = self.msg
            if m is not None and pred(m):
                return m
            time.sleep(0.02)
        return None

    def close(self) -> None:
        self.sub.unregister()


class Repeater:
    """Publishes ``make()`` at rate_hz in a thread until stopped."""

    def __init__(self, topic: str, cls, make, rate_hz: float = 50.0):
        self.pub = rospy.Publisher(topic, cls, queue_size=1)
        self.make = make
        self.period = 1.0 / rate_hz
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            self.pub.publish(self.make())
            time.sleep(self.period)

    def stop(self) -> None:
        self._stop.set()
        self.thread.join()
        self.pub.unregister()


def odom_msg(x: float, y: float, yaw: float) -> Odometry:
    m = Odometry()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = "odom"
    m.child_frame_id = "base_link"
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return m


def pose_msg(frame: str, x: float, y: float, yaw: float = 0.0) -> PoseStamped:
    m = PoseStamped()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y = x, y
    m.pose.orientation.z, m.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return m


def wrench_msg(frame: str, fx: float, fy: float = 0.0, mz: float = 0.0) -> WrenchStamped:
    m = WrenchStamped()
    m.header.stamp = rospy.Time.now()
    m.header.frame_id = frame
    m.wrench.force.x, m.wrench.force.y, m.wrench.torque.z = fx, fy, mz
    return m


def yaw_of(q) -> float:
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def near(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol


def test_human_guidance(ros_client, node_procs):
    eq = Last("/cartesian_impedance_controller/equilibrium_pose", PoseStamped)
    target = Last("/human_guidance/base_target", PoseStamped)
    hdes = Last("/human_guidance/human_desired_pose", PoseStamped)
    base = {"x": 0.0}
    odom = Repeater("/odom", Odometry, lambda: odom_msg(base["x"], 0.0, 0.0))
    y = Repeater("/adaptive_pulling/y_adaptive", Float64, lambda: Float64(0.2))
    path_pub = rospy.Publisher("/obstacle_avoidance/targets", Path, queue_size=1, latch=True)
    path = Path()
    path.header.frame_id = "odom"
    path.poses = [pose_msg("odom", 0.25 * i, 0.0) for i in range(21)]  # 0 .. 5 m along x
    path_pub.publish(path)
    try:
        node_procs("human_guidance")
        # start-up: the histories are shorter than D2, D3: poses D2 and D2 + D3 behind the base
        m = eq.wait(lambda m: near(m.pose.position.x, -0.80, 1e-6), 20.0)
        assert m is not None, "no equilibrium pose at x = -0.80"
        assert m.header.frame_id == "odom"
        assert m.pose.position.y == pytest.approx(0.2)  # y_A_adaptive to the left of the motion
        assert m.pose.position.z == pytest.approx(0.94)
        q = m.pose.orientation
        assert (q.x, q.y, q.z, q.w) == pytest.approx((0.3825, 0.9240, 0.0, 0.0))
        t = target.wait(lambda m: near(m.pose.position.x, 1.0, 1e-9), 5.0)
        assert t is not None  # the first target >= D1 = 1 m from the base
        h = hdes.wait(lambda m: near(m.pose.position.x, -1.2, 1e-6), 5.0)
        assert h is not None and h.pose.position.z == pytest.approx(0.28)
        # drive 2 m along x: the poses lie on the driven path, D2 and D2 + D3 back
        for i in range(1, 41):
            base["x"] = 0.05 * i
            time.sleep(0.03)
        m = eq.wait(lambda m: near(m.pose.position.x, 1.2, 1e-6), 5.0)
        assert m is not None and m.pose.position.y == pytest.approx(0.2)
        h = hdes.wait(lambda m: near(m.pose.position.x, 0.8, 1e-6), 5.0)
        assert h is not None and h.pose.position.y == pytest.approx(0.0, abs=1e-9)
        assert yaw_of(h.pose.orientation) == pytest.approx(0.0, abs=1e-9)
        assert target.wait(lambda m: near(m.pose.position.x, 3.0, 1e-9), 5.0) is not None
    finally:
        odom.stop()
        y.stop()
        for c in (eq, target, hdes):
            c.close()
        path_pub.unregister()


def test_adaptive_pulling(ros_client, node_procs):
    k = Last("/cartesian_impedance_controller/stiffness", Vector3Stamped)
    alpha = Last("/adaptive_pulling/alpha_base", Float64)
    yad = Last("/adaptive_pulling/y_adaptive", Float64)
    pv = Last("/adaptive_pulling/pulling_vector", Vector3Stamped)
    odom = Repeater("/odom", Odometry, lambda: odom_msg(2.0, 1.0, 0.0))
    des = Repeater(
        "/human_guidance/human_desired_pose", PoseStamped, lambda: pose_msg("odom", 0.8, 1.0)
    )
    # Σ_H in base_link: 1.3 m behind and 0.2 m left -> in odom (0.7, 1.2): l = (-0.1, 0.2)
    human = Repeater("/human_pose", PoseStamped, lambda: pose_msg("base_link", -1.3, 0.2), 20.0)
    try:
        node_procs("adaptive_pulling")
        a = alpha.wait(lambda m: near(m.data, 0.8, 1e-6), 20.0)  # α_B = 1 - 0.1 / 0.5
        assert a is not None, f"alpha_base: {alpha.msg}"
        p = pv.wait(lambda m: near(m.vector.x, 0.1, 1e-6), 5.0)
        assert p is not None and p.vector.y == pytest.approx(-0.2)
        assert yad.wait(lambda m: near(m.data, -0.2, 1e-6), 5.0) is not None
        ky = 400.0 / (1.0 + math.exp((0.15 - 0.2) * 30.0))  # eq. 17: 327.0 N/m
        s = k.wait(lambda m: near(m.vector.y, ky, 1e-6), 5.0)
        assert s is not None and (s.vector.x, s.vector.z) == (1000.0, 500.0)
        # the legs tracker dies: person lost -> α_B = 0, no shift, k_y = ζ = 0
        human.stop()
        assert alpha.wait(lambda m: m.data == 0.0, 5.0) is not None
        assert yad.wait(lambda m: m.data == 0.0, 5.0) is not None
        assert k.wait(lambda m: m.vector.y == 0.0, 5.0) is not None
    finally:
        odom.stop()
        des.stop()
        for c in (k, alpha, yad, pv):
            c.close()


def test_virtual_torques(ros_client, node_procs):
    tau = Last("/base/virtual_torques", WrenchStamped)
    goal = {"x": 1.0, "y": 3.0}
    odom = Repeater("/odom", Odometry, lambda: odom_msg(1.0, 1.0, math.pi / 2))
    tgt = Repeater(
        "/human_guidance/base_target",
        PoseStamped,
        lambda: pose_msg("odom", goal["x"], goal["y"]),
    )
    alpha = Repeater("/adaptive_pulling/alpha_base", Float64, lambda: Float64(0.5))
    try:
        node_procs("virtual_torques")
        # target 2 m ahead of the base (facing +y): f_x = 80 N * 0.5
        m = tau.wait(lambda m: near(m.wrench.force.x, 40.0, 1e-6), 20.0)
        assert m is not None, f"virtual torques: {tau.msg}"
        assert m.header.frame_id == "base_link"
        assert m.wrench.force.y == pytest.approx(0.0, abs=1e-9)
        assert m.wrench.torque.z == pytest.approx(0.0, abs=1e-9)
        # target 1 m to the base's left: f_y = 40 N and the base turns left (μ_z > 0)
        goal.update(x=0.0, y=1.0)
        m = tau.wait(lambda m: near(m.wrench.force.y, 40.0, 1e-6), 5.0)
        assert m is not None and m.wrench.torque.z == pytest.approx(math.pi / 2 * 40.0 * 0.5)
        # target on the base itself: zero, not NaN
        goal.update(x=1.0, y=1.0)
        m = tau.wait(lambda m: m.wrench.force.y == 0.0, 5.0)
        assert m is not None and (m.wrench.force.x, m.wrench.torque.z) == (0.0, 0.0)
        # α_B publisher dies: zero torque
        goal.update(x=1.0, y=3.0)
        assert tau.wait(lambda m: m.wrench.force.x > 39.0, 5.0) is not None
        alpha.stop()
        assert tau.wait(lambda m: m.wrench.force.x == 0.0, 5.0) is not None
    finally:
        odom.stop()
        tgt.stop()
        for c in (tau,):
            c.close()


def test_base_admittance_and_stop_when_its_input_dies(ros_client, node_procs, ros_graph):
    cmd = Last("/cmd_vel", Twist)
    node_procs("base_admittance")
    # the input publisher is a separate process, killed by its PID below
    pub = subprocess.Popen(
        [
            "rostopic",
            "pub",
            "-r",
            "50",
            "-s",
            "/base/virtual_torques",
            "geometry_msgs/WrenchStamped",
            "{header: {stamp: now, frame_id: base_link}, wrench: {force: {x: 80.0}}}",
        ],
        env=ros_graph.env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    # the person holds back with 16 N: +x of arm_link0 (yawed by pi) is -x of base_link
    hand = Repeater(
        "/cartesian_impedance_controller/ee_wrench",
        WrenchStamped,
        lambda: wrench_msg("arm_link0", 16.0),
    )
    try:
        # eq. 10 steady state (80 - 16) / D_adm = 64 / 160 = 0.4 m/s
        m = cmd.wait(lambda m: near(m.linear.x, 0.4, 1e-3), 30.0)
        assert m is not None, f"cmd_vel: {cmd.msg}"
        assert m.linear.y == 0.0 and m.angular.z == 0.0
        hand.stop()
        assert cmd.wait(lambda m: near(m.linear.x, 0.5, 1e-3), 10.0) is not None  # 80 / 160
    finally:
        ros_graph.stop(pub)
    m = cmd.wait(lambda m: m.linear.x == 0.0, 10.0)
    assert m is not None, f"cmd_vel did not decay to zero: {cmd.msg}"
    n = cmd.count
    assert cmd.wait(lambda m: cmd.count > n + 20, 5.0) is not None  # still publishing
    assert cmd.msg.linear.x == 0.0  # and stays at zero
    cmd.close()


def test_base_admittance_brakes_and_stands_during_a_planner_hold(ros_client, node_procs):
    """/obstacle_avoidance/hold true: the base pushed on by the person (40 N forward, τ_vir 0,
    eq. 10: 40 / D_adm = 0.25 m/s) ramps to rest and stands; false, or the planner silent for
    longer than hold_timeout_s (0.5 s): eq. 12 again."""
    cmd = Last("/cmd_vel", Twist)
    hold = {"value": False, "on": True}
    node_procs("base_admittance")
    vir = Repeater("/base/virtual_torques", WrenchStamped, lambda: wrench_msg("base_link", 0.0))
    # pushing forward: -x of arm_link0 (yawed by pi) is +x of base_link
    hand = Repeater(
        "/cartesian_impedance_controller/ee_wrench",
        WrenchStamped,
        lambda: wrench_msg("arm_link0", -40.0),
    )
    pub = rospy.Publisher("/obstacle_avoidance/hold", Bool, queue_size=1)

    def planner() -> None:
        while hold["on"]:
            if hold["value"] is not None:
                pub.publish(Bool(data=hold["value"]))
            time.sleep(0.1)  # the planner's 10 Hz cycle

    th = threading.Thread(target=planner, daemon=True)
    th.start()
    try:
        assert cmd.wait(lambda m: near(m.linear.x, 0.25, 1e-3), 30.0) is not None, cmd.msg
        hold["value"] = True
        assert cmd.wait(lambda m: m.linear.x == 0.0, 5.0) is not None, cmd.msg
        n = cmd.count
        assert cmd.wait(lambda m: cmd.count > n + 100, 5.0) is not None  # 1 s on
        assert cmd.msg.linear.x == 0.0  # stands against the push
        hold["value"] = False
        assert cmd.wait(lambda m: near(m.linear.x, 0.25, 1e-3), 10.0) is not None, cmd.msg
        hold["value"] = True
        assert cmd.wait(lambda m: m.linear.x == 0.0, 5.0) is not None, cmd.msg
        hold["value"] = None  # the planner goes silent: its hold expires
        assert cmd.wait(lambda m: near(m.linear.x, 0.25, 1e-3), 10.0) is not None, cmd.msg
    finally:
        hold["on"] = False
        th.join(timeout=2.0)
        for r in (vir, hand):
            r.stop()
        pub.unregister()
        cmd.close()


def test_human_guidance_predefined_trajectory(ros_client, node_procs, tmp_path):
    """targets_file: the validation study's predefined path, resampled every 0.1 m; with
    start_on_goal (default) the base holds until the first /move_base_simple/goal."""
    import yaml

    from adaptive_guide.robot_description import PACKAGE_ROOT

    (tmp_path / "path.csv").write_text("0, 0\n8, 0\n8, 6\n")
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "human_guidance.yaml").read_text())
    cfg["targets_file"] = str(tmp_path / "path.csv")
    (tmp_path / "hg.yaml").write_text(yaml.safe_dump(cfg))
    target = Last("/human_guidance/base_target", PoseStamped)
    base = {"x": 1.0, "y": 0.0}
    odom = Repeater("/odom", Odometry, lambda: odom_msg(base["x"], base["y"], 0.0))
    goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
    try:
        node_procs("human_guidance", f"_config_file:={tmp_path / 'hg.yaml'}")
        # before the goal: the base's own pose (zero virtual torque), for several cycles
        m = target.wait(lambda m: target.count > 10, 20.0)
        assert m is not None and m.pose.position.x == pytest.approx(1.0, abs=1e-9), target.msg
        goal.publish(pose_msg("odom", 8.0, 6.0))
        m = target.wait(lambda m: near(m.pose.position.x, 2.0, 1e-6), 20.0)
        assert m is not None, f"base target: {target.msg}"  # first >= D1 = 1 m ahead
        assert m.pose.position.y == pytest.approx(0.0, abs=1e-9)
        base.update(x=8.0, y=0.5)  # after the corner: never back to the passed targets
        m = target.wait(lambda m: near(m.pose.position.y, 1.5, 1e-6), 5.0)
        assert m is not None and m.pose.position.x == pytest.approx(8.0)
    finally:
        goal.unregister()
        odom.stop()
        target.close()


def test_virtual_torques_honours_the_safety_limit(ros_client, node_procs, tmp_path):
    """α_B <= /safety/alpha_limit; with require_alpha_limit a silent supervisor is a stop."""
    import yaml

    from adaptive_guide.robot_description import PACKAGE_ROOT

    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "virtual_torques.yaml").read_text())
    cfg["require_alpha_limit"] = True
    (tmp_path / "vt.yaml").write_text(yaml.safe_dump(cfg))
    tau = Last("/base/virtual_torques", WrenchStamped)
    limit = {"value": 0.25}
    odom = Repeater("/odom", Odometry, lambda: odom_msg(0.0, 0.0, 0.0))
    tgt = Repeater("/human_guidance/base_target", PoseStamped, lambda: pose_msg("odom", 2.0, 0.0))
    alpha = Repeater("/adaptive_pulling/alpha_base", Float64, lambda: Float64(0.5))
    lim = Repeater("/safety/alpha_limit", Float64, lambda: Float64(limit["value"]))
    try:
        node_procs("virtual_torques", f"_config_file:={tmp_path / 'vt.yaml'}")
        # f_x = 80 N * min(α_B = 0.5, limit = 0.25)
        m = tau.wait(lambda m: near(m.wrench.force.x, 20.0, 1e-6), 20.0)
        assert m is not None, f"virtual torques: {tau.msg}"
        limit["value"] = 0.9  # above α_B: α_B itself
        assert tau.wait(lambda m: near(m.wrench.force.x, 40.0, 1e-6), 5.0) is not None
        limit["value"] = math.nan  # bad input: the safe side
        assert tau.wait(lambda m: m.wrench.force.x == 0.0, 5.0) is not None
        limit["value"] = 1.0
        assert tau.wait(lambda m: near(m.wrench.force.x, 40.0, 1e-6), 5.0) is not None
        lim.stop()  # the required supervisor goes silent: stop
        assert tau.wait(lambda m: m.wrench.force.x == 0.0, 5.0) is not None
    finally:
        for r in (odom, tgt, alpha, lim):
            r.stop()  # a second stop is harmless (unregister is idempotent)
        tau.close()
