"""Goal message to first plan through the real ROS node (issue 13 item 1, `make bench
ARGS=global_planner`).

A roscore on a free loopback port, `nodes/map_publisher` serving the Willow map padded to
2000 x 2000 (bench_global_planner.padded_willow, written to a temporary map_server YAML + PGM)
and `nodes/obstacle_avoidance` with its default config; this process publishes the robot's tf
and /odom at a start cell, sends /move_base_simple/goal 50 m away (straight line) and takes the
time until /obstacle_avoidance/global_plan arrives with a plan to that goal (wall clock, no sim
time). It includes the node's wait for its next timer tick (controller_frequency_hz) and the
message conversions. Only the processes started here are stopped, by their process group.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
from bench_global_planner import padded_willow, pairs_50m

from adaptive_guide.bringup.supervisor import (
    free_port,
    ros_env,
    stop_process_group,
    wait_for_master,
)
from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.map_io import save_map

BENCH = "global_planner_ros"
ROOT = Path(__file__).resolve().parents[1]
GOAL_TIMEOUT_S = 10.0


def emit(metric, value, unit):
    line = {"bench": BENCH, "metric": metric, "value": round(float(value), 4), "unit": unit}
    print(json.dumps(line), flush=True)


def _start(cmd: list[str], env: dict, log: Path) -> subprocess.Popen:
    return subprocess.Popen(
        cmd, env=env, stdout=open(log, "w"), stderr=subprocess.STDOUT, start_new_session=True
    )


class _Client:
    """This process as a rospy node: the robot's tf and /odom, goals out, plans in."""

    def __init__(self):
        import rospy
        import tf2_ros
        from geometry_msgs.msg import PoseStamped
        from nav_msgs.msg import OccupancyGrid, Odometry, Path

        rospy.init_node("bench_global_planner", anonymous=True, disable_signals=True)
        self.rospy = rospy
        self.plans: list[tuple[float, np.ndarray]] = []
        self.costmap_frame: str | None = None
        self.lock = threading.Lock()
        self.pose = (0.0, 0.0)
        self.subs = [
            rospy.Subscriber("/obstacle_avoidance/global_plan", Path, self._on_plan),
            rospy.Subscriber("/obstacle_avoidance/costmap", OccupancyGrid, self._on_costmap),
        ]
        self.pub_goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
        self.pub_odom = rospy.Publisher("/odom", Odometry, queue_size=1)
        self.tfb = tf2_ros.TransformBroadcaster()
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._publish_pose, daemon=True)
        self.thread.start()

    def _on_plan(self, msg) -> None:
        xy = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])
        with self.lock:
            self.plans.append((time.monotonic(), xy))

    def _on_costmap(self, msg) -> None:
        self.costmap_frame = msg.header.frame_id

    def _publish_pose(self) -> None:
        from geometry_msgs.msg import TransformStamped
        from nav_msgs.msg import Odometry

        while not self.stop.is_set():
            now = self.rospy.Time.now()
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = now, "odom", "base_link"
            t.transform.translation.x, t.transform.translation.y = self.pose
            t.transform.rotation.w = 1.0
            self.tfb.sendTransform(t)
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.position.x, o.pose.pose.position.y = self.pose
            o.pose.pose.orientation.w = 1.0
            self.pub_odom.publish(o)
            time.sleep(0.05)

    def goal_to_plan_s(self, goal_xy) -> float | None:
        """Send a goal in map; the time until a plan ending at it arrives (None: none)."""
        from geometry_msgs.msg import PoseStamped

        m = PoseStamped()
        m.header.frame_id, m.header.stamp = "map", self.rospy.Time.now()
        m.pose.position.x, m.pose.position.y = goal_xy
        m.pose.orientation.w = 1.0
        t0 = time.monotonic()
        self.pub_goal.publish(m)
        while time.monotonic() - t0 < GOAL_TIMEOUT_S:
            with self.lock:
                for t, xy in self.plans:
                    if t >= t0 and len(xy) and math.dist(xy[-1], goal_xy) < 0.1:
                        return t - t0
            time.sleep(0.005)
        return None

    def drop_costmap(self) -> None:
        self.subs.pop().unregister()

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=2.0)
        for s in self.subs:
            s.unregister()
        self.rospy.signal_shutdown("bench done")


def _wait(pred, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _cell_xy(m, cell) -> tuple[float, float]:
    return (m.origin_x_m + (cell[0] + 0.5) * m.resolution_m,
            m.origin_y_m + (cell[1] + 0.5) * m.resolution_m)  # fmt: skip


def main() -> None:
    emit("load_average_1min_start", os.getloadavg()[0], "")
    tmp = Path(tempfile.mkdtemp(prefix="bench_global_planner_ros_"))
    m = padded_willow()
    yaml_path = save_map(m, tmp / "willow_2000.yaml")
    cm = Costmap.from_map(CostmapParams(), GuidedFootprint().inscribed_radius_m, m)
    pairs = pairs_50m(cm.cost, m.resolution_m, np.random.default_rng(0))
    (tmp / "ros").mkdir()
    port = free_port()
    env = ros_env(port, tmp / "ros")
    procs = [_start(["roscore", "-p", str(port)], env, tmp / "roscore.log")]
    client = None
    try:
        wait_for_master(env["ROS_MASTER_URI"], 30.0)
        keys = ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_LOG_DIR", "ROS_HOME")
        os.environ.update({k: env[k] for k in keys})
        py = sys.executable
        procs.append(_start([py, str(ROOT / "nodes/map_publisher"), f"_map_file:={yaml_path}",
                             "_frame_id:=map"], env, tmp / "map_publisher.log"))  # fmt: skip
        t0 = time.monotonic()
        procs.append(_start([py, str(ROOT / "nodes/obstacle_avoidance")], env,
                            tmp / "obstacle_avoidance.log"))  # fmt: skip
        client = _Client()
        client.pose = _cell_xy(m, pairs[0][0])
        _wait(lambda: client.costmap_frame == "map", 120.0, "the costmap on /map")
        emit("node_start_to_costmap_on_map_s", time.monotonic() - t0, "s")
        client.drop_costmap()  # 4 MB a second: its deserialisation here would delay the plans
        times, failed = [], 0
        for start, goal in pairs[:5]:
            client.pose = _cell_xy(m, start)
            time.sleep(0.5)  # the node's /odom and tf at the new start
            dt = client.goal_to_plan_s(_cell_xy(m, goal))
            if dt is None:
                failed += 1
            else:
                times.append(dt)
        emit("ros_goal_to_first_plan_median_s", np.median(times), "s")
        emit("ros_goal_to_first_plan_max_s", np.max(times), "s")
        emit("ros_goals_without_a_plan", failed, "goals")
    finally:
        if client is not None:
            client.close()
        for p in reversed(procs):
            stop_process_group(p, timeout_s=10.0)
    emit("load_average_1min_end", os.getloadavg()[0], "")


if __name__ == "__main__":
    main()
