"""Messages of nodes/obstacle_avoidance about people (issue 11): the tracked people as a
geometry_msgs/PoseArray, their markers (visualization_msgs/MarkerArray: a cylinder per person
and a LINE_STRIP of its predicted path) and the TTC guard's /diagnostics status, and their
publishers (:class:`PeoplePublisher`).

The inputs are the ROS-free :class:`~adaptive_guide.navigation.people.PredictedPerson` and
:class:`~adaptive_guide.navigation.ttc_guard.GuardDecision` (the node core's CycleOutput)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseArray
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from adaptive_guide.navigation.node_core import CycleOutput
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.navigation.ttc_guard import GuardDecision
from adaptive_guide.ros.geometry_msgs_io import quaternion_msg

#: the guard's status name in /diagnostics ("<node>: people guard")
GUARD_STATUS = "people guard"
#: the OK message's reason when the guard lets the system go on (GuardDecision.mode "passing")
PASSING = "a stop would leave a part in a person's path"
#: spacing of the predicted path's points in the markers [s]
PATH_STEP_S = 0.25
#: height of the person cylinders [m] (a standing adult, for the display only)
PERSON_HEIGHT_M = 1.7

_MOVING = ColorRGBA(1.0, 0.5, 0.0, 0.8)  # orange
_STATIC = ColorRGBA(0.5, 0.5, 0.5, 0.8)  # grey: an obstacle now (static=True), not predicted
_PATH = ColorRGBA(1.0, 0.2, 0.0, 0.9)


def _person_pose(p: PredictedPerson, dt_s: float) -> Pose:
    x, y, _ = p.at(dt_s)
    pose = Pose()
    pose.position.x, pose.position.y = float(x), float(y)
    pose.orientation = quaternion_msg(math.atan2(p.vy, p.vx))  # velocity heading (0 at rest)
    return pose


def _finite(p: PredictedPerson) -> bool:
    return all(math.isfinite(v) for v in (p.x, p.y, p.vx, p.vy, p.radius_m, p.stamp_s))


def people_pose_array(
    people: Sequence[PredictedPerson], frame_id: str, stamp: rospy.Time
) -> PoseArray:
    """/obstacle_avoidance/people: one pose per moving (non-static) person, predicted to
    ``stamp``, orientation = the velocity heading; non-finite people are left out."""
    msg = PoseArray()
    msg.header.frame_id, msg.header.stamp = frame_id, stamp
    now_s = stamp.to_sec()
    msg.poses = [_person_pose(p, now_s - p.stamp_s) for p in people if not p.static and _finite(p)]
    return msg


def _marker(frame_id: str, stamp: rospy.Time, ns: str, mid: int, kind: int) -> Marker:
    m = Marker()
    m.header.frame_id, m.header.stamp = frame_id, stamp
    m.ns, m.id, m.type, m.action = ns, int(mid), kind, Marker.ADD
    m.pose.orientation.w = 1.0
    return m


def people_markers(
    people: Sequence[PredictedPerson], frame_id: str, stamp: rospy.Time, horizon_s: float
) -> MarkerArray:
    """/obstacle_avoidance/people_markers: DELETEALL first (people who are gone disappear),
    then per person a cylinder (its predicted disc now: radius incl. the uncertainty) and, for
    moving people, a LINE_STRIP of its predicted path over ``horizon_s`` [s]."""
    arr = MarkerArray()
    clear = Marker()
    clear.header.frame_id, clear.header.stamp, clear.action = frame_id, stamp, Marker.DELETEALL
    arr.markers.append(clear)
    now_s = stamp.to_sec()
    for p in people:
        if not _finite(p):
            continue
        dt0 = now_s - p.stamp_s
        x, y, r = p.at(dt0)
        cyl = _marker(frame_id, stamp, "people", p.id, Marker.CYLINDER)
        cyl.pose.position.x, cyl.pose.position.y = float(x), float(y)
        cyl.pose.position.z = PERSON_HEIGHT_M / 2.0
        cyl.scale.x = cyl.scale.y = 2.0 * float(r)
        cyl.scale.z = PERSON_HEIGHT_M
        cyl.color = _STATIC if p.static else _MOVING
        arr.markers.append(cyl)
        if p.static:
            continue
        line = _marker(frame_id, stamp, "people_paths", p.id, Marker.LINE_STRIP)
        line.scale.x = 0.04  # line width [m]
        line.color = _PATH
        n = max(int(math.ceil(horizon_s / PATH_STEP_S)), 1)
        for dt in dt0 + np.linspace(0.0, horizon_s, n + 1):
            px, py, _ = p.at(float(dt))
            line.points.append(Point(float(px), float(py), 0.0))
        arr.markers.append(line)
    return arr


def guard_diagnostics(decision: GuardDecision, stamp: rospy.Time, node: str) -> DiagnosticArray:
    """/diagnostics: one status ``<node>: people guard``, WARN while the guard holds (message =
    the hold reason, or "passing: no hold, a stop would leave a part in a person's path" when
    the guard lets the system go on), OK otherwise; values ttc_s (inf: no person on a collision
    course), person_id and part (empty when none), mode (ttc, passive, passing or empty) and
    ttc_stop_s (the stop prediction's TTC)."""
    d = decision
    st = DiagnosticStatus(
        level=DiagnosticStatus.WARN if d.stop else DiagnosticStatus.OK,
        name=f"{node}: {GUARD_STATUS}",
        message=d.text
        if d.stop
        else ("passing: no hold, " + PASSING if d.mode == "passing" else "no hold"),
        hardware_id="adaptive_guide",
    )
    st.values = [
        KeyValue("ttc_s", f"{d.ttc_s:.3f}"),
        KeyValue("person_id", "" if d.person_id is None else str(d.person_id)),
        KeyValue("part", d.part or ""),
        KeyValue("mode", d.mode),
        KeyValue("ttc_stop_s", f"{d.ttc_stop_s:.3f}"),
    ]
    arr = DiagnosticArray()
    arr.header.stamp = stamp
    arr.status.append(st)
    return arr


class PeoplePublisher:
    """nodes/obstacle_avoidance's people topics: /obstacle_avoidance/people (PoseArray),
    /obstacle_avoidance/people_markers (MarkerArray) and the TTC guard's /diagnostics status
    (only when the core says it is due: every ~1 s and on a level change)."""

    def __init__(self, node: str):
        self.node = node
        self.pub_people = rospy.Publisher("/obstacle_avoidance/people", PoseArray, queue_size=1)
        self.pub_markers = rospy.Publisher(
            "/obstacle_avoidance/people_markers", MarkerArray, queue_size=1
        )
        self.pub_diag = rospy.Publisher("/diagnostics", DiagnosticArray, queue_size=5)

    def publish(self, out: CycleOutput, stamp: rospy.Time) -> None:
        """One cycle's people (in its plan frame), their markers and the guard's status."""
        frame = out.plan_frame
        self.pub_people.publish(people_pose_array(out.people, frame, stamp))
        self.pub_markers.publish(people_markers(out.people, frame, stamp, out.people_horizon_s))
        if out.guard is not None and out.guard_diagnostics:
            self.pub_diag.publish(guard_diagnostics(out.guard, stamp, self.node))
