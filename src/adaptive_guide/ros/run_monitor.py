"""The bringup's ROS client: watches a run, fills the RunTrace, sends the goal, judges the end.

Runs inside the bringup process (scripts/bringup) as the node ``/bringup_monitor`` with sim time.
Samples are taken on /ground_truth/odom messages (sim-time stamps; the emulator's /odom, which
is perfect odometry there, odom = map, but never held by an odom_freeze: the trace sees the base
stop during one), decimated to ``sample_rate_hz``, so the trace does not depend on how fast the
graph runs. Ground truth for the metrics: that odometry, /ground_truth/human_pose, the handle from
/cartesian_impedance_controller/ee_pose and ee_wrench, the pedestrians from
/ground_truth/pedestrians (body centres, scenario order; their velocities by finite differences,
:class:`~adaptive_guide.evaluation.contacts.PedestrianVelocity`); clearance from the scenario
geometry and those pedestrians (:class:`adaptive_guide.evaluation.clearance.ClearanceModel`),
since the emulator publishes none, and its contact episodes
(:class:`~adaptive_guide.evaluation.contacts.ContactLog`, with the /odom twist for "standing
still"). The changes of /obstacle_avoidance/status's text after the goal give the holds
(:class:`~adaptive_guide.evaluation.holds.StatusTexts`).
The end of the walk is the :class:`adaptive_guide.evaluation.judge.GoalJudge`'s, the judge of
the in-process lane too; the runner (:mod:`adaptive_guide.bringup.running`) builds both and
gets this monitor through a factory, so the bringup package never imports this module.
The emulator's fault events (/emulator/events, JSON records) are merged per event for the
report's ``events`` (:class:`adaptive_guide.evaluation.fault_events.FaultEventLog`).
"""

from __future__ import annotations

import json
import math
import threading
from collections import deque
from collections.abc import Sequence

import rosgraph
import rospy
from geometry_msgs.msg import PoseArray, PoseStamped, Twist, Vector3Stamped, WrenchStamped
from nav_msgs.msg import OccupancyGrid, Odometry, Path
from std_msgs.msg import Float64, String

from adaptive_guide.evaluation.clearance import ClearanceModel, PedestrianBody, ee_in_odom
from adaptive_guide.evaluation.contacts import ContactLog, PedestrianVelocity
from adaptive_guide.evaluation.fault_events import FaultEventLog
from adaptive_guide.evaluation.holds import StatusTexts
from adaptive_guide.evaluation.judge import GoalJudge
from adaptive_guide.evaluation.patrol import LOOP, PatrolDriver
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.steps import Input
from adaptive_guide.navigation.planner import ABORTED as ABORTED_CODE
from adaptive_guide.navigation.planner import SUCCEEDED
from adaptive_guide.ros.bind_address import bind_to_ros_ip
from adaptive_guide.ros.geometry_msgs_io import pose2d_of_pose, quaternion_msg

CTRL = "/cartesian_impedance_controller"
STATUS_TOPIC = "/obstacle_avoidance/status"
PEDESTRIANS_TOPIC = "/ground_truth/pedestrians"  # geometry_msgs/PoseArray (contract 3)
ODOM_TRUTH_TOPIC = "/ground_truth/odom"  # nav_msgs/Odometry, /odom never held (emulator_io)
# actionlib_msgs/GoalStatus codes
REJECTED = 5  # actionlib_msgs/GoalStatus (the planner's own codes are navigation.planner's)
FRESH_S = 0.5  # an input older than this (sim time) is missing in a sample
TRUTH_SYNC_S = 0.05  # the ground truth paired with a tracked /human_pose is at most this old


class RunMonitor:
    """One per bringup process (rospy allows one node per process)."""

    def __init__(
        self,
        goal: tuple[float, float, float],
        judge: GoalJudge,
        clearance: ClearanceModel,
        sample_rate_hz: float = 20.0,
        contact_m: float = 0.0,
        static_targets: Sequence[tuple[float, float, float]] | None = None,
        relay_ground_truth: bool = False,
        goal_frame: str = "odom",
        patrol: Sequence[tuple[float, float, float]] | None = None,
        patrol_switch_m: float = 1.5,
        patrol_stall_s: float = 120.0,
        patrol_mode: str = LOOP,
        patrol_budgets_s: Sequence[float] | None = None,
        destination: str | None = None,
    ):
        """Watch the run that sends ``goal`` (x [m], y [m], yaw [rad] in ``goal_frame``) and
        ends by ``judge``; samples at ``sample_rate_hz`` (sim time) with ``clearance``, a
        contact at a clearance <= ``contact_m`` [m]. With ``destination`` (a place name,
        ``goal`` its pose) the goal is sent as that name on /guide/destination, and
        nodes/destination sends the planner its goal."""
        self.goal = goal
        self.destination = destination
        self.judge = judge
        self.sample_period_s = 1.0 / sample_rate_hz
        # a patrol (evaluation.patrol): "loop" (benchmarks) cycles through the goals, the next
        # one sent (pre-empting the current) once the base is within patrol_switch_m, until the
        # timeout (no goal for patrol_stall_s: aborted); "sequence" (--patrol random) judges
        # each goal as a single run's and ends after the last
        self.patrol = None
        if patrol:
            self.patrol = PatrolDriver(
                patrol,
                lambda xy: GoalJudge(xy, judge.region, judge.base_from_planner),
                mode=patrol_mode,
                switch_m=patrol_switch_m,
                stall_s=patrol_stall_s,
                budgets_s=patrol_budgets_s,
            )
        self.goal_frame = goal_frame
        self.model = clearance
        self.trace = RunTrace()
        if static_targets:
            self.trace.targets = [(t[0], t[1]) for t in static_targets]
        self.all_targets: dict[tuple[int, int], tuple[float, float]] = {}
        # /human_pose vs truth; where the largest error was (sim time, both positions in odom)
        self.tracking_error = {"n": 0, "sum_m": 0.0, "max_m": 0.0, "max_at": None}
        self.tracker_status: list[tuple[float, str]] = []  # (t, /legs_tracker/status) changes
        self.fault_events = FaultEventLog()  # the emulator's /emulator/events
        self.safety_state: list[tuple[float, str]] = []  # (t, /safety/state) changes
        self.part_min = {"base": math.inf, "arm": math.inf, "person": math.inf}
        self.contacts = ContactLog(contact_m=contact_m)
        self.status_texts = StatusTexts()  # /obstacle_avoidance/status text after the goal
        self.pedestrian_velocity = PedestrianVelocity()
        self.pedestrians: list[PedestrianBody] = []  # the latest /ground_truth/pedestrians
        self._pedestrians_s = -math.inf  # its arrival (sim time)
        self.lock = threading.Lock()
        self.map_msg: OccupancyGrid | None = None
        self.counts: dict[str, int] = {}
        self.last = {
            k: Input(FRESH_S)
            for k in ("human", "hdes", "eedes", "ee", "force", "psat", "k", "alpha", "odom")
        }
        self.last["human_sync"] = Input(TRUTH_SYNC_S)
        self.speed_mps = 0.0
        self.yaw_rate_radps = 0.0
        self.speed_log: deque[tuple[float, float]] = deque(maxlen=20000)  # (t [s], |v| [m/s])
        self.sim_now_s = 0.0
        self.goal_sent_s: float | None = None
        self.outcome: str | None = None
        self.reason = ""
        self.planner_status: int | None = None
        self.planner_text = ""
        self._next_sample_s = -math.inf
        self._status_sub = None
        self._pub_human = None
        self._start_node(relay_ground_truth)

    def _start_node(self, relay_ground_truth: bool) -> None:
        bind_to_ros_ip()  # the bringup's process has no bind shim: ROS_IP's address alone
        rospy.init_node("bringup_monitor", disable_signals=True)
        self.pub_goal = rospy.Publisher(
            "/move_base_simple/goal", PoseStamped, queue_size=1, latch=True
        )
        # latched: nodes/destination subscribes once it has read and checked its places
        self.pub_destination = rospy.Publisher(
            "/guide/destination", String, queue_size=1, latch=True
        )
        if relay_ground_truth:
            self._pub_human = rospy.Publisher("/human_pose", PoseStamped, queue_size=5)
        sub = rospy.Subscriber
        sub(ODOM_TRUTH_TOPIC, Odometry, self._on_odom, queue_size=50)
        sub("/ground_truth/human_pose", PoseStamped, self._on_truth, queue_size=10)
        sub(PEDESTRIANS_TOPIC, PoseArray, self._on_pedestrians, queue_size=10)
        sub("/human_guidance/human_desired_pose", PoseStamped, self._pose_cb("hdes"), queue_size=5)
        sub(CTRL + "/equilibrium_pose", PoseStamped, self._pose_cb("eedes"), queue_size=5)
        sub(CTRL + "/ee_pose", PoseStamped, self._on_ee, queue_size=5)
        sub(CTRL + "/ee_wrench", WrenchStamped, self._on_wrench, queue_size=5)
        sub(CTRL + "/stiffness", Vector3Stamped, self._on_stiffness, queue_size=5)
        sub("/adaptive_pulling/pulling_vector", Vector3Stamped, self._on_psat, queue_size=5)
        sub("/adaptive_pulling/alpha_base", Float64, self._on_alpha, queue_size=5)
        sub("/human_pose", PoseStamped, self._on_tracked, queue_size=5)
        sub("/cmd_vel", Twist, self._count("/cmd_vel"), queue_size=5)
        sub("/obstacle_avoidance/targets", Path, self._on_targets, queue_size=2)
        sub("/obstacle_avoidance/costmap", OccupancyGrid, self._count("costmap"), queue_size=1)
        sub("/map", OccupancyGrid, self._on_map, queue_size=1)
        sub("/legs_tracker/status", String, self._on_tracker_status, queue_size=5)
        sub("/emulator/events", String, self._on_fault_event, queue_size=50)
        sub("/safety/state", String, self._on_safety_state, queue_size=20)

    # ------------------------------------------------------------------ callbacks
    def _now(self) -> float:
        return rospy.get_time()

    def _count(self, key: str):
        def cb(_msg) -> None:
            self.counts[key] = self.counts.get(key, 0) + 1

        return cb

    def _pose_cb(self, key: str):
        def cb(msg: PoseStamped) -> None:
            self.counts[key] = self.counts.get(key, 0) + 1
            if msg.header.frame_id.lstrip("/") not in ("odom", "map", ""):
                rospy.logwarn_throttle(5.0, "monitor: %s in %r ignored", key, msg.header.frame_id)
                return
            self.last[key].set(pose2d_of_pose(msg.pose), self._now())

        return cb

    def _on_truth(self, msg: PoseStamped) -> None:
        self.counts["truth"] = self.counts.get("truth", 0) + 1
        pose = pose2d_of_pose(msg.pose)
        xy, now = None if pose is None else pose[:2], self._now()
        self.last["human"].set(xy, now)
        self.last["human_sync"].set(xy, now)
        if self._pub_human is not None:
            self._pub_human.publish(msg)

    def _on_pedestrians(self, msg: PoseArray) -> None:
        """The pedestrians' body centres (odom, scenario order): their bodies, with the
        scenario's radii and velocities from their motion; a pose with a non-finite position
        is left out (logged), the others keep their names."""
        self.counts["pedestrians"] = self.counts.get("pedestrians", 0) + 1
        if msg.header.frame_id.lstrip("/") not in ("odom", "map", ""):
            rospy.logwarn_throttle(5.0, "monitor: %s in %r", PEDESTRIANS_TOPIC, msg.header.frame_id)
            return
        xy = [(p.position.x, p.position.y) for p in msg.poses]
        if not all(math.isfinite(v) for q in xy for v in q):  # that pedestrian is left out
            rospy.logwarn_throttle(5.0, "monitor: %s with a non-finite pose", PEDESTRIANS_TOPIC)
        t = msg.header.stamp.to_sec() or self._now()
        bodies = self.model.pedestrian_bodies(xy, self.pedestrian_velocity.update(t, xy))
        with self.lock:
            self.pedestrians, self._pedestrians_s = bodies, self._now()

    def _on_tracked(self, msg: PoseStamped) -> None:
        self.counts["human_pose"] = self.counts.get("human_pose", 0) + 1
        if self._pub_human is not None:
            return
        pose = pose2d_of_pose(msg.pose)
        base = self.last["odom"].value
        if pose is None or base is None:
            return
        if msg.header.frame_id.lstrip("/") in ("base_link", ""):
            pose = (*Pose2D(*base).transform_point(pose.x, pose.y), 0.0)
        now = self._now()
        truth = self.last["human_sync"].fresh(now)
        with self.lock:
            if truth is not None:
                e = math.hypot(pose[0] - truth[0], pose[1] - truth[1])
                te = self.tracking_error
                te["n"] += 1
                te["sum_m"] += e
                if e > te["max_m"]:
                    te["max_m"] = e
                    te["max_at"] = {"t_s": now, "estimate_xy_m": [pose[0], pose[1]],
                                    "truth_xy_m": [truth[0], truth[1]],
                                    "stamp_s": msg.header.stamp.to_sec()}  # fmt: skip

    def _on_tracker_status(self, msg: String) -> None:
        with self.lock:
            if len(self.tracker_status) < 1000:
                self.tracker_status.append((self._now(), msg.data))

    def _on_safety_state(self, msg: String) -> None:
        self.counts["safety_state"] = self.counts.get("safety_state", 0) + 1
        with self.lock:
            if not self.safety_state or self.safety_state[-1][1] != msg.data:
                if len(self.safety_state) < 100000:  # bounded; a change per fault
                    self.safety_state.append((self._now(), msg.data))

    def _on_fault_event(self, msg: String) -> None:
        try:
            rec = json.loads(msg.data)
        except ValueError:
            rec = None
        with self.lock:
            ok = isinstance(rec, dict) and self.fault_events.add(rec)
        if not ok:
            rospy.logwarn_throttle(5.0, "monitor: bad /emulator/events record %r", msg.data[:200])

    def _on_ee(self, msg: PoseStamped) -> None:
        p = msg.pose.position
        if all(math.isfinite(v) for v in (p.x, p.y)):
            self.last["ee"].set((p.x, p.y), self._now())

    def _on_wrench(self, msg: WrenchStamped) -> None:
        f = msg.wrench.force
        n = math.sqrt(f.x * f.x + f.y * f.y + f.z * f.z)
        if math.isfinite(n):
            self.last["force"].set(n, self._now())

    def _on_stiffness(self, msg: Vector3Stamped) -> None:
        self.last["k"].set(msg.vector.y, self._now())  # k_ŷ [N/m]

    def _on_psat(self, msg: Vector3Stamped) -> None:
        self.last["psat"].set((msg.vector.x, msg.vector.y), self._now())

    def _on_alpha(self, msg: Float64) -> None:
        self.last["alpha"].set(msg.data, self._now())

    def _on_map(self, msg: OccupancyGrid) -> None:
        self.map_msg = msg

    def _on_targets(self, msg: Path) -> None:
        self.counts["targets"] = self.counts.get("targets", 0) + 1
        pts = [
            (ps.pose.position.x, ps.pose.position.y)
            for ps in msg.poses
            if math.isfinite(ps.pose.position.x) and math.isfinite(ps.pose.position.y)
        ]
        with self.lock:
            self.trace.targets = pts
            for x, y in pts:  # every target ever planned, on a 5 cm grid (bounded by area)
                self.all_targets.setdefault((round(x / 0.05), round(y / 0.05)), (x, y))

    def _on_status(self, msg) -> None:
        self.counts["status"] = self.counts.get("status", 0) + 1
        code, text = None, ""
        if hasattr(msg, "status_list"):  # actionlib_msgs/GoalStatusArray
            if msg.status_list:
                code, text = msg.status_list[-1].status, msg.status_list[-1].text
        elif hasattr(msg, "status"):  # actionlib_msgs/GoalStatus
            code, text = msg.status, getattr(msg, "text", "")
        if code is None or self.goal_sent_s is None:
            return
        if self._now() < self.goal_sent_s:
            return
        self.planner_status, self.planner_text = int(code), text
        with self.lock:
            self.status_texts.observe(self._now(), text)  # the holds (contract 2, issue 11)

    def _on_odom(self, msg: Odometry) -> None:
        t = msg.header.stamp.to_sec() or self._now()
        base = pose2d_of_pose(msg.pose.pose)
        if base is None:
            return
        v = msg.twist.twist.linear
        self.speed_mps = math.hypot(v.x, v.y)
        self.yaw_rate_radps = msg.twist.twist.angular.z
        self.sim_now_s = t
        self.speed_log.append((t, self.speed_mps))
        self.last["odom"].set(base, t)
        # the trace runs from the goal to the outcome (duration_s is the guided walk's)
        if self.goal_sent_s is None or self.outcome is not None or t < self._next_sample_s:
            return
        self._next_sample_s = t + self.sample_period_s
        self._sample(t, base)

    # ------------------------------------------------------------------ sampling
    def _sample(self, t: float, base: tuple[float, float, float]) -> None:
        L = self.last
        human = L["human"].fresh(t)
        ee = L["ee"].fresh(t)
        ee_xy = None if ee is None else ee_in_odom(base, ee)
        peds = self._fresh_pedestrians(t)
        c = self.model.evaluate(base, ee_xy, human, peds)
        eedes = L["eedes"].fresh(t)
        force = L["force"].fresh(t)
        speeds = {p.name: math.hypot(p.vx, p.vy) for p in peds}
        with self.lock:
            for k, v in (("base", c.base_m), ("arm", c.arm_m), ("person", c.person_m)):
                self.part_min[k] = min(self.part_min[k], v)
            self.contacts.add(t, c, self.speed_mps, self.yaw_rate_radps, speeds)
            self.trace.add(
                t,
                base,
                human,
                L["hdes"].fresh(t),
                None if eedes is None else eedes[:2],
                0.0 if force is None else force,
                c.min_m,
                L["psat"].fresh(t),
                L["k"].fresh(t),
                L["alpha"].fresh(t),
            )
        self._judge(t, base, human)

    def _fresh_pedestrians(self, t: float) -> list[PedestrianBody]:
        """The pedestrians' bodies if /ground_truth/pedestrians is fresh at ``t`` [s] sim;
        a scenario with pedestrians and no fresh message is counted and logged (the sample's
        pedestrian clearances are missing)."""
        with self.lock:
            peds, at = self.pedestrians, self._pedestrians_s
        if t - at <= FRESH_S:
            return peds
        if self.model.pedestrian_radii_m:
            self.counts["pedestrians_missing"] = self.counts.get("pedestrians_missing", 0) + 1
            rospy.logwarn_throttle(5.0, "monitor: no fresh %s", PEDESTRIANS_TOPIC)
        return []

    def _judge(self, t: float, base: Pose2D, human) -> None:
        if self.outcome is not None or self.goal_sent_s is None:
            return
        status = self.planner_status
        if self.patrol is not None:
            self._patrol_step(t, base, human, status)
            return
        verdict = self.judge.step(
            t,
            base[:2],
            human,
            planner_aborted=status in (ABORTED_CODE, REJECTED),
            planner_succeeded=status == SUCCEEDED,
            planner_text=self.planner_text,
        )
        if verdict is not None:
            self.outcome, self.reason = verdict.outcome, verdict.reason

    def _patrol_step(self, t: float, base: Pose2D, human, status: int | None) -> None:
        """The patrol driver's sample: send its next goal, or end the run with its outcome."""
        step = self.patrol.step(
            t,
            base[:2],
            human,
            planner_aborted=status in (ABORTED_CODE, REJECTED),
            planner_succeeded=status == SUCCEEDED,
            planner_text=self.planner_text,
        )
        if step.send is not None:
            self.goal = step.send
            self.send_goal(reset_clock=False)
        if step.outcome is not None:
            self.outcome, self.reason = step.outcome, step.reason

    @property
    def goals_reached(self) -> int:
        """Patrol goals reached so far (0 without a patrol)."""
        return 0 if self.patrol is None else self.patrol.goals_reached

    # ------------------------------------------------------------------ API
    def topic_types(self) -> dict[str, str]:
        master = rosgraph.Master(rospy.get_name())
        return dict(master.getTopicTypes())

    def subscribe_status(self) -> bool:
        """Subscribe /obstacle_avoidance/status once its type is known (published)."""
        if self._status_sub is not None:
            return True
        typ = self.topic_types().get(STATUS_TOPIC)
        if typ is None:
            return False
        import roslib.message

        cls = roslib.message.get_message_class(typ)
        if cls is None:
            rospy.logwarn("monitor: unknown type %s of %s", typ, STATUS_TOPIC)
            return False
        self._status_sub = rospy.Subscriber(STATUS_TOPIC, cls, self._on_status, queue_size=5)
        return True

    def published(self, topics: Sequence[str]) -> list[str]:
        """Those of ``topics`` that have a publisher now."""
        have = self.topic_types()
        return [t for t in topics if t in have]

    def send_goal(self, reset_clock: bool = True) -> None:
        """X_B_goal on /move_base_simple/goal (latched, so a late planner gets it too); with a
        destination (and no patrol) its name on /guide/destination instead."""
        if self.destination is not None and self.patrol is None:
            if reset_clock or self.goal_sent_s is None:
                self.goal_sent_s = self._now()
            self.planner_status = None
            self.pub_destination.publish(String(self.destination))
            return
        gx, gy, gyaw = self.goal
        msg = PoseStamped()
        msg.header.frame_id, msg.header.stamp = self.goal_frame, rospy.Time.now()
        msg.pose.position.x, msg.pose.position.y = gx, gy
        msg.pose.orientation = quaternion_msg(gyaw)
        if reset_clock or self.goal_sent_s is None:
            self.goal_sent_s = self._now()
        self.planner_status = None
        self.pub_goal.publish(msg)

    def travelled_m(self) -> float:
        """Straight-line distance of the base from its pose at the goal [m]."""
        with self.lock:
            if not self.trace.base:
                return 0.0
            (x0, y0, _), (x1, y1, _) = self.trace.base[0], self.trace.base[-1]
        return math.hypot(x1 - x0, y1 - y0)

    def elapsed_since_goal_s(self) -> float:
        return 0.0 if self.goal_sent_s is None else self.sim_now_s - self.goal_sent_s

    def snapshot(self) -> dict:
        """Extras for the report and the plots (copied under the lock)."""
        with self.lock:
            return {
                "all_targets": list(self.all_targets.values()),
                "part_min_clearance_m": dict(self.part_min),
                "message_counts": dict(self.counts),
                "planner_status": self.planner_status,
                "planner_text": self.planner_text,
                "base_arrived_s": self.judge.base_arrived_s,
                "goal_sent_s": self.goal_sent_s,
                "goals_reached": self.goals_reached,
                "patrol_goals": None if self.patrol is None else self.patrol.summary(),
                "tracking_error": dict(self.tracking_error),
                "tracker_status": list(self.tracker_status),
                "events": self.fault_events.events(self.goal_sent_s),
                "safety_state": list(self.safety_state),
                "contacts": self.contacts.summary(),
                "status_texts": list(self.status_texts.changes),
            }

    def shutdown(self) -> None:
        rospy.signal_shutdown("bringup done")
