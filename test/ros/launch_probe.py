#!/usr/bin/env python3
"""A client of the launch graph's own master (test_launch_graph.py runs it as a subprocess: the
test process's rospy belongs to the session's master). Prints one JSON object:

- ``tf``: the handle ``ee_link`` in ``arm_link0`` from tf (robot_state_publisher's chain from
  /joint_states) beside the emulator's measured ``.../ee_pose`` (PoseStamped in arm_link0), and
  the links tf holds below ``base_link``;
- ``diagnostics``: per status name, the sim times of its /diagnostics arrivals, its level, its
  message and its key/values (the last one), collected for ``--diag-s`` sim seconds;
- ``tf_parents``: per child frame on /tf and /tf_static, the parents it was published under
  (with the publishing node), over at least TF_LISTEN_S wall seconds: tf2 keeps one parent
  per frame, so two mean the tree flips between them;
- ``map_base``: tf ``map -> base_link`` (the map -> odom transform's publisher and the
  emulator's odom -> base_link) at an /odom stamp, beside that /odom pose;
- with ``--displays``: ``displays``, per enabled topic display of config/rviz/guide.rviz
  (bringup/viewer.py display_inputs) the type its topic is advertised with, the frame of its
  first message and whether tf puts that frame into the config's fixed frame (what rviz's
  display status says), and ``robot_model``: /robot_description against the URDF and the
  URDF's links tf cannot put into the fixed frame;
- with ``--walk-s``: ``walk``, the planner's status codes and texts until SUCCEEDED or ABORTED
  (or that many wall seconds), and the true base pose (/ground_truth/odom) then.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatusArray
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

CTRL = "/cartesian_impedance_controller"
TF_LISTEN_S = 2.0  # [s] wall: every dynamic publisher of tf is heard (the slowest, 20 Hz)


class TfParents:
    """Every (parent, publisher) each child frame of /tf and /tf_static came with."""

    def __init__(self) -> None:
        from tf2_msgs.msg import TFMessage

        self.parents: dict[str, set[tuple[str, str]]] = {}
        self.t0 = time.monotonic()
        for topic in ("/tf", "/tf_static"):
            rospy.Subscriber(topic, TFMessage, self.on_tf, queue_size=200)

    def on_tf(self, msg) -> None:
        node = msg._connection_header.get("callerid", "?")
        for t in msg.transforms:
            child = t.child_frame_id.lstrip("/")
            self.parents.setdefault(child, set()).add((t.header.frame_id.lstrip("/"), node))

    def result(
        self, wait_for: tuple[str, ...] = (), timeout_s: float = 30.0
    ) -> dict[str, list[list[str]]]:
        """The parents heard, after TF_LISTEN_S of listening, and after TF_LISTEN_S more once
        every frame of ``wait_for`` has been heard (or ``timeout_s`` [s] wall has passed): a
        publisher that starts late (robot_state_publisher on a loaded machine starts after the
        emulator's first /odom) is heard, not taken for missing."""
        end = time.monotonic() + timeout_s
        while not all(f in self.parents for f in wait_for) and time.monotonic() < end:
            time.sleep(0.05)
        if wait_for:
            self.t0 = max(self.t0, time.monotonic())
        time.sleep(max(0.0, TF_LISTEN_S - (time.monotonic() - self.t0)))
        return {c: sorted(map(list, ps)) for c, ps in sorted(dict(self.parents).items())}


def assert_one_parent_per_tf_frame(tf_parents: dict) -> None:
    """Every frame of /tf and /tf_static has one parent (tf2 keeps one: a second flips the
    tree), the handle under arm_link8 as the URDF has it (robot_state_publisher's)."""
    many = {c: ps for c, ps in tf_parents.items() if len({p for p, _n in ps}) > 1}
    assert not many, many
    assert {p for p, _n in tf_parents["ee_link"]} == {"arm_link8"}, tf_parents["ee_link"]
    assert {n for _p, n in tf_parents["ee_link"]} == {"/robot_state_publisher"}
    # the frames of every publisher were heard: the emulator's base, map_odom's map -> odom
    assert tf_parents["base_link"][0][0] == "odom" and tf_parents["odom"][0][0] == "map"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--diag-s", type=float, default=4.0, help="sim seconds of /diagnostics")
    ap.add_argument("--timeout-s", type=float, default=60.0, help="wall guard [s]")
    ap.add_argument("--walk-s", type=float, default=0.0, help="wait for the walk's end [s]")
    ap.add_argument("--no-diag", action="store_true", help="tf only: no ee_pose, diagnostics")
    ap.add_argument("--displays", action="store_true", help="guide.rviz's displays' inputs")
    a = ap.parse_args()
    rospy.init_node("launch_probe", anonymous=True, disable_signals=True)
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
    tf_parents = TfParents()
    diags: dict[str, dict] = {}

    def on_diag(msg: DiagnosticArray) -> None:
        t = msg.header.stamp.to_sec()
        for s in msg.status:
            d = diags.setdefault(s.name, {"times": []})
            d["times"].append(t)
            d.update(level=int(s.level), message=s.message, hardware_id=s.hardware_id,
                     values={kv.key: kv.value for kv in s.values})  # fmt: skip

    rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=100)
    out: dict = {}
    status: list[tuple[int, str]] = []
    truth: list[Odometry] = []

    def on_status(msg: GoalStatusArray) -> None:
        for st in msg.status_list:
            if not status or status[-1] != (st.status, st.text):
                status.append((int(st.status), st.text))

    rospy.Subscriber("/obstacle_avoidance/status", GoalStatusArray, on_status, queue_size=10)
    rospy.Subscriber("/ground_truth/odom", Odometry, lambda m: truth.append(m), queue_size=1)
    # map -> base_link through map_odom's /tf_static and the emulator's odom -> base_link
    # an /odom pose whose stamp tf covers (the first ones may precede the listener's data)
    end = time.monotonic() + a.timeout_s
    while True:
        odom = rospy.wait_for_message("/odom", Odometry, timeout=a.timeout_s)
        stamp = odom.header.stamp
        if buf.can_transform("map", "base_link", stamp, rospy.Duration(1.0)):
            break
        if time.monotonic() > end:
            raise RuntimeError(f"no tf map -> base_link at /odom stamps for {a.timeout_s} s")
    mb = buf.lookup_transform("map", "base_link", stamp, rospy.Duration(a.timeout_s))
    mo = buf.lookup_transform("map", "odom", rospy.Time(0), rospy.Duration(a.timeout_s))
    q = mb.transform.rotation
    out["map_base"] = {
        "tf_xy_m": [mb.transform.translation.x, mb.transform.translation.y],
        "tf_qzw": [q.z, q.w],
        "odom_xy_m": [odom.pose.pose.position.x, odom.pose.pose.position.y],
        "odom_qzw": [odom.pose.pose.orientation.z, odom.pose.pose.orientation.w],
        "map_odom_xyz_m": [mo.transform.translation.x, mo.transform.translation.y,
                           mo.transform.translation.z],
        "map_odom_qzw": [mo.transform.rotation.z, mo.transform.rotation.w],
    }  # fmt: skip
    if a.displays:
        out["displays"], out["robot_model"] = displays(buf, a.timeout_s)
    # every dynamic publisher's frames: the handle (robot_state_publisher), the base (the
    # emulator), odom (map_odom)
    out["tf_parents"] = tf_parents.result(("ee_link", "base_link", "odom"), a.timeout_s)
    if a.no_diag:
        print(json.dumps(out), flush=True)
        return 0
    ee = rospy.wait_for_message(CTRL + "/ee_pose", PoseStamped, timeout=a.timeout_s)
    frame = ee.header.frame_id.lstrip("/") or "arm_link0"
    tf = buf.lookup_transform(frame, "ee_link", ee.header.stamp, rospy.Duration(a.timeout_s))
    p = tf.transform.translation
    out["tf"] = {
        "frame": frame,
        "tf_ee_m": [p.x, p.y, p.z],
        "measured_ee_m": [ee.pose.position.x, ee.pose.position.y, ee.pose.position.z],
        "frames": sorted(buf.all_frames_as_string().split("\n")),
    }
    links = [f"arm_link{i}" for i in range(9)] + ["ee_link", "front_laser", "rear_laser"]
    out["tf"]["links_in_base"] = [
        n for n in links if buf.can_transform("base_link", n, rospy.Time(0), rospy.Duration(2.0))
    ]
    t0 = rospy.get_time()
    while rospy.get_time() - t0 < a.diag_s and not rospy.is_shutdown():
        rospy.sleep(0.1)
    out["diagnostics"] = diags
    if a.walk_s > 0.0:
        deadline = time.monotonic() + a.walk_s
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if status and status[-1][0] in (3, 4):  # SUCCEEDED, ABORTED
                break
            time.sleep(0.2)
        p = truth[-1].pose.pose.position if truth else None
        out["walk"] = {
            "status": status,
            "sim_s": rospy.get_time(),
            "true_base_xy_m": [p.x, p.y] if p is not None else None,
        }
    print(json.dumps(out), flush=True)
    return 0


def displays(buf: tf2_ros.Buffer, timeout_s: float) -> tuple[dict, dict]:
    """guide.rviz's displays' inputs as rviz would find them (module doc)."""
    import xml.etree.ElementTree as ET

    import rosgraph
    import roslib.message

    from adaptive_guide.bringup.viewer import display_inputs, fixed_frame
    from adaptive_guide.robot_description import urdf_xml

    fixed = fixed_frame()
    inputs = display_inputs()
    first: dict[str, object] = {}
    subs = []
    for d in inputs:
        cls = roslib.message.get_message_class(d.msg_type)
        cb = lambda m, n=d.name: first.setdefault(n, m)  # noqa: E731
        subs.append(rospy.Subscriber(d.topic, cls, cb, queue_size=1))
    end = time.monotonic() + timeout_s
    while len(first) < len(inputs) and time.monotonic() < end and not rospy.is_shutdown():
        time.sleep(0.1)
    for sub in subs:
        sub.unregister()
    types = dict(rosgraph.Master("/launch_probe").getTopicTypes())
    out = {}
    for d in inputs:
        m = first.get(d.name)
        if m is None:
            frame = None
        elif hasattr(m, "markers"):  # a MarkerArray: its first marker's ("" when empty)
            frame = m.markers[0].header.frame_id if m.markers else ""
        else:
            frame = m.header.frame_id
        tf_ok = frame == "" or (
            frame is not None
            and buf.can_transform(fixed, frame.lstrip("/"), rospy.Time(0), rospy.Duration(2.0))
        )
        out[d.name] = {"topic": d.topic, "expected": d.msg_type, "type": types.get(d.topic),
                       "received": m is not None, "frame": frame, "tf_ok": bool(tf_ok)}  # fmt: skip
    links = [e.get("name") for e in ET.fromstring(urdf_xml()).iter("link")]
    missing = [
        n for n in links
        if not buf.can_transform(fixed, n, rospy.Time(0), rospy.Duration(2.0))
    ]  # fmt: skip
    model = {"description_is_the_urdf": rospy.get_param("/robot_description", "") == urdf_xml(),
             "links": len(links), "links_without_tf": missing}  # fmt: skip
    return out, model


if __name__ == "__main__":
    sys.exit(main())
