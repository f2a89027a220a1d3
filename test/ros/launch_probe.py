#!/usr/bin/env python3
"""A client of the launch graph's own master (test_launch_graph.py runs it as a subprocess: the
test process's rospy belongs to the session's master). Prints one JSON object:

- ``tf``: the handle ``ee_link`` in ``arm_link0`` from tf (robot_state_publisher's chain from
  /joint_states) beside the emulator's measured ``.../ee_pose`` (PoseStamped in arm_link0), and
  the links tf holds below ``base_link``;
- ``diagnostics``: per status name, the sim times of its /diagnostics arrivals, its level, its
  message and its key/values (the last one), collected for ``--diag-s`` sim seconds.
"""

from __future__ import annotations

import argparse
import json
import sys

import rospy
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped

CTRL = "/cartesian_impedance_controller"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--diag-s", type=float, default=4.0, help="sim seconds of /diagnostics")
    ap.add_argument("--timeout-s", type=float, default=60.0, help="wall guard [s]")
    a = ap.parse_args()
    rospy.init_node("launch_probe", anonymous=True, disable_signals=True)
    buf = tf2_ros.Buffer()
    tf2_ros.TransformListener(buf)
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
    print(json.dumps(out), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
