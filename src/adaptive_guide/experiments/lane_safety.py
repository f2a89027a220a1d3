"""nodes/safety_supervisor in the in-process lane (``run_trial(..., safety=True)``): the same
core (:class:`adaptive_guide.safety.SafetySupervisor`) fed as the node is, its limit applied as
virtual_torques and base_admittance apply /safety/alpha_limit, its state changes kept for
report.json's ``safety_stops``.

What the lane can and cannot show: the content checks (the person's stance, the grip, the hand
force, the tracker's status) see the lane's own streams (odom and the hand's wrench each tick,
Σ_H and the tracker's status per scan, the handle); the streams the lane has no transport for
(the nodes' outputs, the targets) are marked alive every cycle, and the lane does not emulate
laser dropouts or odom freezes (the emulator node does): the sensor checks are the ROS lane's
(test/ros/test_bringup_fault_answers.py).
"""

from __future__ import annotations

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D
from adaptive_guide.safety import SafetySupervisor, SafetySupervisorParams
from adaptive_guide.safety.supervisor import (
    E_STOP_TOPIC,
    EE_POSE_TOPIC,
    HUMAN_TOPIC,
    ODOM_TOPIC,
    TRACKER_TOPIC,
    WRENCH_TOPIC,
)

#: the lasers' frames -> their scan topics (INTERFACES.md)
SCAN_TOPICS = {rd.FRONT_LASER: "/scan_front", rd.REAR_LASER: "/scan_rear"}
#: topics fed with their content (or, scans, on arrival), never marked alive blindly
FED = {ODOM_TOPIC, HUMAN_TOPIC, WRENCH_TOPIC, EE_POSE_TOPIC, TRACKER_TOPIC, E_STOP_TOPIC}
FED |= set(SCAN_TOPICS.values())


class LaneSafety:
    """The supervisor's core at its rate on the lane's tick."""

    def __init__(self, params: SafetySupervisorParams, tick_s: float):
        self.core = SafetySupervisor(params)
        self.every = max(1, round(1.0 / (params.rate_hz * tick_s)))
        self.alive = [s.topic for s in params.sources if s.topic not in FED]
        self.changes: list[tuple[float, str]] = []  # (t [s] sim, /safety/state) on change

    def on_scan(self, now_s: float, frame_id: str, stamp_s: float) -> None:
        topic = SCAN_TOPICS.get(frame_id)
        if topic is not None:
            self.core.on_topic(topic, now_s, stamp_s)

    def on_tracker(self, now_s: float, status: str, person_xy, stamp_s: float) -> None:
        """One legs_tracker output: its status, and Σ_H in base_link when it has one."""
        self.core.on_tracker_status(now_s, status)
        if person_xy is not None:
            self.core.on_human(now_s, person_xy, rd.BASE_LINK, stamp_s)

    def cycle(self, k: int, now_s: float, emu, steps) -> None:
        """Tick ``k`` at ``now_s`` [s]: odom, the wrench and the handle as the emulator node
        publishes them, then (at the supervisor's rate) a step, its limit to the two nodes."""
        base = Pose2D(*emu.base_pose())
        self.core.on_odom(now_s, base)
        f, _ = emu.ee_wrench()
        self.core.on_wrench(now_s, f)
        ee_a, _ = emu.ee_pose()
        self.core.on_ee_pose(now_s, ee_a, rd.ARM_BASE_LINK)
        if k % self.every:
            return
        for topic in self.alive:
            self.core.on_topic(topic, now_s)
        out = self.core.step(now_s)
        steps.vt.on_alpha_limit(now_s, out.alpha_limit)
        steps.adm.on_alpha_limit(now_s, out.alpha_limit)
        if not self.changes or self.changes[-1][1] != out.state:
            self.changes.append((now_s, out.state))
