"""Message conversion for nodes/emulator (standard messages only; frames per INTERFACES.md),
and the fault events' ROS side (:class:`FaultOutputs`)."""

from __future__ import annotations

import json
import math

import rospy
from geometry_msgs.msg import (
    Pose,
    PoseArray,
    PoseStamped,
    TransformStamped,
    Twist,
    Vector3Stamped,
    WrenchStamped,
)
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState, LaserScan
from std_msgs.msg import Bool, String
from tf2_msgs.msg import TFMessage

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.events import START, EventRecord, EventTimeline
from adaptive_guide.emulator.pedestrian import PedestrianState
from adaptive_guide.emulator.scan import ScanData
from adaptive_guide.geometry import YawFrame, quat_from_yaw
from adaptive_guide.ros.health_io import subscribe

ODOM = "odom"


def stamp(t_s: float) -> rospy.Time:
    return rospy.Time.from_sec(t_s)


def clock_msg(t_s: float) -> Clock:
    m = Clock()
    m.clock = stamp(t_s)
    return m


def scan_msg(s: ScanData) -> LaserScan:
    m = LaserScan()
    m.header.stamp = stamp(s.stamp_s)
    m.header.frame_id = s.frame_id
    m.angle_min, m.angle_max, m.angle_increment = s.angle_min, s.angle_max, s.angle_increment
    m.time_increment = 0.0  # all beams are cast at the scan's stamp
    m.scan_time = s.scan_time
    m.range_min, m.range_max = s.range_min, s.range_max
    m.ranges = s.ranges.tolist()
    return m


def odom_msg(t_s: float, pose: tuple, twist: tuple) -> Odometry:
    """Odometry of base_link in odom; twist in base_link (child frame), as REP-105 has it."""
    m = Odometry()
    m.header.stamp = stamp(t_s)
    m.header.frame_id = ODOM
    m.child_frame_id = rd.BASE_LINK
    x, y, yaw = pose
    m.pose.pose.position.x, m.pose.pose.position.y = x, y
    q = quat_from_yaw(yaw)
    o = m.pose.pose.orientation
    o.x, o.y, o.z, o.w = q
    m.twist.twist.linear.x, m.twist.twist.linear.y = twist[0], twist[1]
    m.twist.twist.angular.z = twist[2]
    return m


def transform(t_s: float, parent: str, child: str, xyz: tuple, quat: tuple) -> TransformStamped:
    m = TransformStamped()
    m.header.stamp = stamp(t_s)
    m.header.frame_id = parent
    m.child_frame_id = child
    tr = m.transform.translation
    tr.x, tr.y, tr.z = xyz
    r = m.transform.rotation
    r.x, r.y, r.z, r.w = quat
    return m


def static_transforms(frames: dict[str, YawFrame]) -> list[TransformStamped]:
    """base_link -> arm_link0, front_laser, rear_laser."""
    return [
        transform(0.0, rd.BASE_LINK, name, (f.x, f.y, f.z), quat_from_yaw(f.yaw))
        for name, f in frames.items()
    ]


def joint_state_msg(t_s: float, names, q, dq, tau) -> JointState:
    m = JointState()
    m.header.stamp = stamp(t_s)
    m.name, m.position, m.velocity, m.effort = list(names), list(q), list(dq), list(tau)
    return m


def pose_msg(t_s: float, frame: str, pos: tuple, quat: tuple) -> PoseStamped:
    m = PoseStamped()
    m.header.stamp = stamp(t_s)
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y, m.pose.position.z = pos
    o = m.pose.orientation
    o.x, o.y, o.z, o.w = quat
    return m


def wrench_msg(t_s: float, force: tuple, torque: tuple) -> WrenchStamped:
    """The hand's wrench at ee_link in the axes of arm_link0 (Franka O_F_ext_hat_K style)."""
    m = WrenchStamped()
    m.header.stamp = stamp(t_s)
    m.header.frame_id = rd.ARM_BASE_LINK
    m.wrench.force.x, m.wrench.force.y, m.wrench.force.z = force
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = torque
    return m


def human_pose_msg(t_s: float, pose: tuple) -> PoseStamped:
    x, y, heading = pose
    return pose_msg(t_s, ODOM, (x, y, 0.0), quat_from_yaw(heading))


#: ground truth of every scenario pedestrian (tests and metrics only, like human_pose)
PEDESTRIANS_TOPIC = "/ground_truth/pedestrians"
#: the true base (nav_msgs/Odometry, as /odom but never held by an odom_freeze): metrics only
ODOM_TRUTH_TOPIC = "/ground_truth/odom"


def pedestrians_msg(t_s: float, states: list[PedestrianState]) -> PoseArray:
    """The pedestrians (Emulator.pedestrian_states(), scenario order) as a PoseArray in odom:
    one pose per pedestrian, position = body centre (z = 0), orientation = heading (contract 3
    of issue 11)."""
    m = PoseArray()
    m.header.stamp = stamp(t_s)
    m.header.frame_id = ODOM
    for st in states:
        pose = Pose()
        pose.position.x, pose.position.y = st.x, st.y
        o = pose.orientation
        o.x, o.y, o.z, o.w = quat_from_yaw(st.heading_rad)
        m.poses.append(pose)
    return m


def twist_values(m: Twist) -> tuple[float, float, float]:
    """(vx, vy, wz) of a cmd_vel; the emulator drops non-finite values."""
    return m.linear.x, m.linear.y, m.angular.z


def pose_values(m: PoseStamped) -> tuple[str, tuple, tuple]:
    """(frame, position, quaternion xyzw); an empty frame means arm_link0."""
    p, o = m.pose.position, m.pose.orientation
    frame = m.header.frame_id.lstrip("/") or rd.ARM_BASE_LINK
    return frame, (p.x, p.y, p.z), (o.x, o.y, o.z, o.w)


def stiffness_values(m: Vector3Stamped) -> tuple[float, float, float] | None:
    """(k_x, k_y, k_z) [N/m]; None when non-finite or negative."""
    k = (m.vector.x, m.vector.y, m.vector.z)
    if not all(math.isfinite(v) and v >= 0.0 for v in k):
        return None
    return k


# ==================================================================== fault events
EVENTS_TOPIC = "/emulator/events"
E_STOP_TOPIC = "/e_stop"
#: the emulator's scanner names -> their topics
SCAN_TOPIC = {"front": "/scan_front", "rear": "/scan_rear"}


CTRL = "/cartesian_impedance_controller"
#: the node's inputs: key of apply_inputs -> (topic, message type); each stale after
#: INPUT_STALE_S [s] for the node's /diagnostics health
INPUTS = {
    "cmd_vel": ("/cmd_vel", Twist),
    "eq": (CTRL + "/equilibrium_pose", PoseStamped),
    "k": (CTRL + "/stiffness", Vector3Stamped),
}
INPUT_STALE_S = 0.5


def apply_inputs(emu, pending: dict) -> list[str]:
    """The latest /cmd_vel ("cmd_vel"), equilibrium pose ("eq") and stiffness ("k") messages
    handed to the Emulator ``emu``; returns a warning line for each input it dropped or
    clamped (NaN, a frame it does not know, negative stiffness)."""
    warnings = []
    if "cmd_vel" in pending:
        msg = emu.set_cmd_vel(*twist_values(pending["cmd_vel"]))
        if msg:
            warnings.append(msg)
    if "eq" in pending:
        frame, pos, quat = pose_values(pending["eq"])
        if not emu.set_equilibrium(pos, quat, frame):
            warnings.append(f"equilibrium pose in {frame!r} dropped")
    if "k" in pending:
        k = stiffness_values(pending["k"])
        if k is None or not emu.set_stiffness(k):
            warnings.append("bad stiffness dropped")
    return warnings


def ee_messages(
    emu, base_tf: bool = True, ee_tf: bool = True
) -> tuple[PoseStamped, WrenchStamped, TFMessage]:
    """ee_pose, ee_wrench and one /tf message at the ee rate, at sim now: odom -> base_link
    unless ``base_tf`` is False (an odom freeze), arm_link0 -> ee_link unless ``ee_tf`` is
    False (robot_state_publisher's then: ~publish_robot_tf). The message may be empty."""
    t = emu.time
    pos, quat = emu.ee_pose()
    x, y, yaw = emu.base_pose()
    tfs = []
    if base_tf:
        tfs.append(transform(t, ODOM, rd.BASE_LINK, (x, y, 0.0), quat_from_yaw(yaw)))
    if ee_tf:
        tfs.append(transform(t, rd.ARM_BASE_LINK, rd.EE_LINK, pos, quat))
    return (
        pose_msg(t, rd.ARM_BASE_LINK, pos, quat),
        wrench_msg(t, *emu.ee_wrench()),
        TFMessage(transforms=tfs),
    )


def event_msg(rec: EventRecord) -> String:
    """An event record as JSON in a std_msgs/String (ground truth for the run's report)."""
    return String(data=json.dumps(rec.as_dict(), sort_keys=True))


class FaultOutputs:
    """What the scenario's fault events do to the node's outputs: a silenced scan topic, the
    held /odom (same message, same stamp) without the odom -> base_link tf, /e_stop true then
    false (latched). Every record also goes out on /emulator/events. Without events
    (``timeline`` None) it lets everything through and publishes nothing."""

    def __init__(self, timeline: EventTimeline | None):
        self.timeline = timeline
        self._held_odom: Odometry | None = None
        self.pub_events = self.pub_e_stop = None
        if timeline is None:
            return
        self.pub_events = rospy.Publisher(EVENTS_TOPIC, String, queue_size=50, latch=True)
        if any(e.kind == "e_stop" for e in timeline.events):
            self.pub_e_stop = rospy.Publisher(E_STOP_TOPIC, Bool, queue_size=5, latch=True)

    def publish_records(self, records: list[EventRecord]) -> None:
        for rec in records:
            rospy.loginfo("emulator: fault event %s %s at %.3f s sim", rec.kind, rec.phase,
                          rec.t_s)  # fmt: skip
            self.pub_events.publish(event_msg(rec))
            if rec.kind == "e_stop":
                self.pub_e_stop.publish(Bool(data=rec.phase == START))

    def scan_allowed(self, scanner: str) -> bool:
        """Is the scanner's (``front`` / ``rear``) topic published now?"""
        tl = self.timeline
        return tl is None or not tl.laser_dropped(SCAN_TOPIC[scanner])

    def odom(self, fresh: Odometry) -> Odometry:
        """The /odom to publish: ``fresh``, or during an odom_freeze the one held at its start
        (a driver republishing its cached message)."""
        if self.timeline is not None and self.timeline.odom_frozen and self._held_odom:
            return self._held_odom
        self._held_odom = fresh
        return fresh

    @property
    def base_tf_allowed(self) -> bool:
        return self.timeline is None or not self.timeline.odom_frozen


GOAL_TOPIC = "/move_base_simple/goal"


class FirstGoalClock:
    """The scenario's clock for fault events (at_s) and pedestrians, started at the first
    /move_base_simple/goal (the walk's start, as the bringup counts its faults) when
    ``starts_at_goal`` (~events/clock_starts_at_goal) and the scenario has events or
    pedestrians; until then the pedestrians stand at their first waypoints. ``callback`` is
    the node's queueing subscriber callback: the goal is applied in the stepping thread by
    :meth:`apply` (the emulator is not thread-safe)."""

    KEY = "goal"

    def __init__(self, emu, starts_at_goal: bool, callback) -> None:
        self.emu = emu
        self._sub = None
        timed = emu.faults is not None or bool(emu.pedestrians)
        if timed and starts_at_goal:
            emu.start_event_clock(None)  # events and pedestrians wait for the first goal
            self._sub = subscribe(GOAL_TOPIC, PoseStamped, callback, queue_size=1)

    def apply(self, pending: dict) -> None:
        """Start the clock at sim now if ``pending`` holds the first goal; later goals are
        ignored (the subscription ends with the first)."""
        if self.KEY not in pending or self._sub is None:
            return
        self.emu.start_event_clock(self.emu.time)
        self._sub.unregister()
        self._sub = None
        rospy.loginfo(
            "emulator: goal heard, the events' and pedestrians' clock starts at %.3f s",
            self.emu.time,
        )
