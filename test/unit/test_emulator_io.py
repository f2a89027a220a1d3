"""Message conversions of nodes/emulator (ros/emulator_io.py), without a roscore: the message
classes only. Frames, stamps, quaternions, scan fields, the equilibrium pose's frame handling and
bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest

rospy = pytest.importorskip("rospy")

from geometry_msgs.msg import PoseStamped, Twist, Vector3Stamped  # noqa: E402

from adaptive_guide import robot_description as rd  # noqa: E402
from adaptive_guide.emulator.scan import ScanData  # noqa: E402
from adaptive_guide.geometry import YawFrame, quat_from_yaw, yaw_from_quat  # noqa: E402
from adaptive_guide.ros import emulator_io as io  # noqa: E402


def _quat(q) -> tuple[float, float, float, float]:
    return (q.x, q.y, q.z, q.w)


def test_stamps_and_clock_are_sim_time_to_the_nanosecond():
    s = io.stamp(12.375)  # exact in binary
    assert (s.secs, s.nsecs) == (12, 375000000)
    s = io.stamp(1234.567)  # a physics step of a long run: within 1 ns
    assert s.secs == 1234 and abs(s.nsecs - 567000000) <= 1
    assert io.stamp(0.0) == rospy.Time(0)
    c = io.clock_msg(3.25)
    assert (c.clock.secs, c.clock.nsecs) == (3, 250000000)


def test_scan_msg_copies_every_field_and_keeps_inf_returns():
    ranges = np.array([1.5, np.inf, 0.25, 29.0], dtype=np.float32)
    s = ScanData(
        frame_id=rd.REAR_LASER,
        stamp_s=2.02,
        angle_min=-2.356,
        angle_max=2.356,
        angle_increment=0.0087,
        scan_time=0.04,
        range_min=0.1,
        range_max=30.0,
        ranges=ranges,
        hit_ids=np.array([3, -1, 4, 3]),
    )
    m = io.scan_msg(s)
    assert m.header.frame_id == "rear_laser" and m.header.stamp == io.stamp(2.02)
    assert (m.angle_min, m.angle_max, m.angle_increment) == (-2.356, 2.356, 0.0087)
    assert (m.scan_time, m.time_increment) == (0.04, 0.0)  # all beams cast at the stamp
    assert (m.range_min, m.range_max) == (0.1, 30.0)
    assert m.ranges[1] == math.inf  # REP 117: no return
    np.testing.assert_array_equal(np.array(m.ranges, dtype=np.float32), ranges)


def test_odom_msg_frames_pose_quaternion_and_twist_in_base_link():
    m = io.odom_msg(1.5, (2.0, -1.0, 2.5), (0.4, -0.1, 0.3))
    assert (m.header.frame_id, m.child_frame_id) == ("odom", "base_link")
    assert m.header.stamp == io.stamp(1.5)
    p = m.pose.pose.position
    assert (p.x, p.y, p.z) == (2.0, -1.0, 0.0)
    assert _quat(m.pose.pose.orientation) == quat_from_yaw(2.5)
    assert yaw_from_quat(_quat(m.pose.pose.orientation)) == pytest.approx(2.5, abs=1e-12)
    t = m.twist.twist
    assert (t.linear.x, t.linear.y, t.linear.z, t.angular.z) == (0.4, -0.1, 0.0, 0.3)


def test_transform_and_static_transforms_of_the_robot_frames():
    m = io.transform(0.7, "odom", "base_link", (1.0, 2.0, 0.0), quat_from_yaw(-0.5))
    assert (m.header.frame_id, m.child_frame_id, m.header.stamp) == (
        "odom",
        "base_link",
        io.stamp(0.7),
    )
    tr = m.transform.translation
    assert (tr.x, tr.y, tr.z) == (1.0, 2.0, 0.0)
    assert _quat(m.transform.rotation) == quat_from_yaw(-0.5)
    frames = {
        rd.ARM_BASE_LINK: YawFrame(-0.2, 0.0, 0.581, math.pi),
        rd.FRONT_LASER: YawFrame(0.45, 0.27, 0.28, math.pi / 4),
        rd.REAR_LASER: YawFrame(-0.45, -0.27, 0.28, -3 * math.pi / 4),
    }
    msgs = io.static_transforms(frames)
    assert [t.child_frame_id for t in msgs] == list(frames)
    for t, f in zip(msgs, frames.values(), strict=True):
        assert t.header.frame_id == "base_link" and t.header.stamp == rospy.Time(0)
        tr = t.transform.translation
        assert (tr.x, tr.y, tr.z) == (f.x, f.y, f.z)
        assert yaw_from_quat(_quat(t.transform.rotation)) == pytest.approx(f.yaw, abs=1e-12)
    # a point of the rear laser's x axis, rotated by the published quaternion, points at -135 deg
    q = _quat(msgs[2].transform.rotation)
    assert math.atan2(2 * (q[3] * q[2]), 1 - 2 * q[2] ** 2) == pytest.approx(-3 * math.pi / 4)


def test_joint_state_pose_wrench_and_human_pose_messages():
    names = rd.ARM_JOINTS
    q, dq, tau = [0.1 * i for i in range(7)], [0.0] * 7, [-1.0] * 7
    js = io.joint_state_msg(0.5, names, q, dq, tau)
    assert js.header.stamp == io.stamp(0.5) and js.header.frame_id == ""
    assert (list(js.name), list(js.position), list(js.effort)) == (list(names), q, tau)
    pm = io.pose_msg(0.5, rd.ARM_BASE_LINK, (0.6, 0.0, 0.36), (1.0, 0.0, 0.0, 0.0))
    assert pm.header.frame_id == "arm_link0"
    assert (pm.pose.position.x, pm.pose.position.z) == (0.6, 0.36)
    assert _quat(pm.pose.orientation) == (1.0, 0.0, 0.0, 0.0)
    w = io.wrench_msg(0.5, (3.0, -4.0, 1.0), (0.0, 0.0, 0.0))
    assert w.header.frame_id == "arm_link0"  # Franka O_F_ext_hat_K: the axes of arm_link0
    assert (w.wrench.force.x, w.wrench.force.y, w.wrench.force.z) == (3.0, -4.0, 1.0)
    h = io.human_pose_msg(0.5, (-1.2, 0.3, -3.0))
    assert h.header.frame_id == "odom"
    assert (h.pose.position.x, h.pose.position.y, h.pose.position.z) == (-1.2, 0.3, 0.0)
    assert yaw_from_quat(_quat(h.pose.orientation)) == pytest.approx(-3.0, abs=1e-12)


def test_twist_values_pass_everything_to_the_emulator_which_drops_nan():
    t = Twist()
    t.linear.x, t.linear.y, t.angular.z, t.linear.z = 0.5, -0.2, 0.1, 9.0
    assert io.twist_values(t) == (0.5, -0.2, 0.1)  # z and roll/pitch rates ignored
    t.linear.x = float("nan")
    vx, _, _ = io.twist_values(t)
    assert math.isnan(vx)  # BaseDrive.command drops it (test_emulator_base_drive)


def test_pose_values_frame_handling():
    m = PoseStamped()
    m.pose.position.x, m.pose.position.y, m.pose.position.z = -0.8, 0.1, 0.94
    m.pose.orientation.y = 1.0
    for given, frame in (("", "arm_link0"), ("/odom", "odom"), ("base_link", "base_link"),
                         ("/arm_link0", "arm_link0"), ("map", "map")):  # fmt: skip
        m.header.frame_id = given
        assert io.pose_values(m) == (frame, (-0.8, 0.1, 0.94), (0.0, 1.0, 0.0, 0.0)), given
    # an unknown frame ("map") is passed on: Emulator.set_equilibrium drops it with a log line


def test_stiffness_values_reject_negative_and_non_finite():
    m = Vector3Stamped()
    m.vector.x, m.vector.y, m.vector.z = 1000.0, 0.0, 500.0
    assert io.stiffness_values(m) == (1000.0, 0.0, 500.0)  # k_y = 0 is the paper's baseline
    for bad in (-1.0, float("nan"), float("inf")):
        m.vector.y = bad
        assert io.stiffness_values(m) is None, bad


class _FakePub:
    """Stands in for rospy.Publisher (no roscore): keeps what is published."""

    def __init__(self, topic, msg_type, **kw):
        self.topic, self.kw, self.sent = topic, kw, []

    def publish(self, msg):
        self.sent.append(msg)


def test_fault_outputs_silence_hold_and_e_stop(monkeypatch):
    import json

    from adaptive_guide.emulator.events import EventTimeline
    from adaptive_guide.emulator.scenario import parse_events

    monkeypatch.setattr(io.rospy, "Publisher", _FakePub)
    monkeypatch.setattr(io.rospy, "loginfo", lambda *a: None)
    # without events everything passes and nothing is published
    none = io.FaultOutputs(None)
    assert none.scan_allowed("front") and none.scan_allowed("rear") and none.base_tf_allowed
    m = io.odom_msg(1.0, (1, 2, 0.5), (0.1, 0, 0))
    assert none.odom(m) is m and none.pub_events is None and none.pub_e_stop is None
    tl = EventTimeline(
        parse_events(
            [
                {"kind": "laser_dropout", "at_s": 1.0, "topic": "/scan_rear", "duration_s": 1.0},
                {"kind": "odom_freeze", "at_s": 1.0, "duration_s": 1.0},
                {"kind": "e_stop", "at_s": 1.0, "duration_s": 1.0},
            ]
        )
    )
    out = io.FaultOutputs(tl)
    assert out.pub_e_stop.topic == "/e_stop" and out.pub_e_stop.kw["latch"]
    held = io.odom_msg(0.98, (1.0, 2.0, 0.5), (0.3, 0.0, 0.0))
    assert out.odom(held) is held  # not frozen yet
    out.publish_records(tl.step(1.0, 0.0))
    assert not out.scan_allowed("rear") and out.scan_allowed("front")
    assert not out.base_tf_allowed
    later = io.odom_msg(1.5, (1.4, 2.0, 0.5), (0.3, 0.0, 0.0))
    assert out.odom(later) is held  # same pose, same stamp
    assert [b.data for b in out.pub_e_stop.sent] == [True]
    out.publish_records(tl.step(2.0, 0.0))
    assert out.scan_allowed("rear") and out.base_tf_allowed
    assert out.odom(later) is later
    assert [b.data for b in out.pub_e_stop.sent] == [True, False]
    sent = [json.loads(s.data) for s in out.pub_events.sent]
    assert [(d["kind"], d["phase"], d["t_s"]) for d in sent] == [
        ("laser_dropout", "start", 1.0),
        ("odom_freeze", "start", 1.0),
        ("e_stop", "start", 1.0),
        ("laser_dropout", "end", 2.0),
        ("odom_freeze", "end", 2.0),
        ("e_stop", "end", 2.0),
    ]
    assert sent[0]["topic"] == "/scan_rear" and sent[2]["duration_s"] == 1.0


class _FakeEmulator:
    """What apply_inputs and ee_messages use of adaptive_guide.emulator.Emulator: records the
    inputs and answers like the core (set_* return False / a message on bad input)."""

    time = 2.5

    def __init__(self):
        self.calls: list[tuple] = []

    def set_cmd_vel(self, vx, vy, wz):
        self.calls.append(("cmd_vel", vx, vy, wz))
        return "vx 9.0 clamped to 0.5" if vx > 0.5 else None

    def set_equilibrium(self, pos, quat, frame):
        self.calls.append(("eq", frame, tuple(pos)))
        return frame in ("arm_link0", "base_link", "odom")

    def set_stiffness(self, k):
        self.calls.append(("k", k))
        return True

    def ee_pose(self):
        return (0.6, 0.0, 0.36), (1.0, 0.0, 0.0, 0.0)

    def base_pose(self):
        return (1.0, 2.0, math.pi / 2)

    def ee_wrench(self):
        return (3.0, -4.0, 1.0), (0.0, 0.0, 0.0)


def test_apply_inputs_hands_each_input_over_and_names_what_was_dropped():
    emu = _FakeEmulator()
    twist = Twist()
    twist.linear.x = 0.3
    eq = PoseStamped()
    eq.header.frame_id = "map"  # a frame the emulator does not know
    eq.pose.orientation.w = 1.0
    k = Vector3Stamped()
    k.vector.x, k.vector.y, k.vector.z = -1.0, 100.0, 100.0  # negative: rejected before the core
    warnings = io.apply_inputs(emu, {"cmd_vel": twist, "eq": eq, "k": k})
    assert emu.calls == [("cmd_vel", 0.3, 0.0, 0.0), ("eq", "map", (0.0, 0.0, 0.0))]
    assert warnings == ["equilibrium pose in 'map' dropped", "bad stiffness dropped"]
    twist.linear.x = 9.0
    assert io.apply_inputs(emu, {"cmd_vel": twist}) == ["vx 9.0 clamped to 0.5"]
    assert io.apply_inputs(emu, {}) == []


@pytest.mark.parametrize("ee_tf", [True, False])
@pytest.mark.parametrize("base_tf", [True, False])
def test_ee_messages_pose_wrench_and_the_tf_at_sim_now(base_tf, ee_tf):
    pose, wrench, tfs = io.ee_messages(_FakeEmulator(), base_tf, ee_tf)
    assert pose.header.stamp == wrench.header.stamp == io.stamp(2.5)
    assert pose.header.frame_id == "arm_link0" and pose.pose.position.z == 0.36
    assert wrench.wrench.force.y == -4.0
    pairs = [(t.header.frame_id, t.child_frame_id) for t in tfs.transforms]
    # ee_link only where robot_state_publisher does not publish it (one parent per frame)
    assert pairs == [("odom", "base_link")] * base_tf + [("arm_link0", "ee_link")] * ee_tf
    assert all(t.header.stamp == io.stamp(2.5) for t in tfs.transforms)
    if base_tf:
        base = tfs.transforms[0].transform
        assert (base.translation.x, base.translation.y) == (1.0, 2.0)
        assert yaw_from_quat(_quat(base.rotation)) == pytest.approx(math.pi / 2, abs=1e-12)


def test_pedestrians_msg_one_pose_per_pedestrian_in_odom():
    from adaptive_guide.emulator.pedestrian import PedestrianState

    states = [
        PedestrianState("pedestrian_0", 1.5, -2.0, 0.3, 1.0, 0.3, 0.22, ((1.5, -1.9), (1.5, -2.1)),
                        0.055),
        PedestrianState("pedestrian_2", -4.0, 7.25, -2.5, 0.0, 0.0, 0.3, ((0, 0), (0, 0)), 0.05),
    ]  # fmt: skip
    m = io.pedestrians_msg(12.345, states)
    assert m.header.frame_id == "odom" and m.header.stamp.to_nsec() == 12_345_000_000
    assert len(m.poses) == 2
    for pose, st in zip(m.poses, states, strict=True):
        assert (pose.position.x, pose.position.y, pose.position.z) == (st.x, st.y, 0.0)
        o = pose.orientation
        assert yaw_from_quat((o.x, o.y, o.z, o.w)) == pytest.approx(st.heading_rad, abs=1e-12)
    assert io.pedestrians_msg(0.0, []).poses == []
    assert io.PEDESTRIANS_TOPIC == "/ground_truth/pedestrians"
