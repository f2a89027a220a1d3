"""A world from a map through a real roscore (issue 13 item 2): for willow_walk the bringup's
map_publisher serves the very grid the emulator builds its world from, and the emulator's
/scan_front returns, carried through /odom and the static laser tf into the map frame (odom:
nobody publishes map -> odom), end on occupied cells of the served /map."""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest
import yaml

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.planning import plan_nodes
from adaptive_guide.emulator.map_world import gap_to_occupied
from adaptive_guide.emulator.scenario import load_scenario
from adaptive_guide.geometry import yaw_from_quat
from adaptive_guide.navigation.map_io import OccupancyMap
from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.ros

WILLOW = PACKAGE_ROOT.parent / "shared" / "data" / "maps" / "willow-full-0.05.yaml"


def wait_until(pred, what: str, timeout_s: float, alive=lambda: True) -> None:
    deadline = time.monotonic() + timeout_s
    while not pred():
        assert alive(), f"a node exited while waiting for {what}"
        assert time.monotonic() < deadline, f"no {what} within {timeout_s} s"
        time.sleep(0.05)


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not there")
def test_willow_map_served_is_the_world_scanned(ros_graph, ros_client, node_procs, tmp_path):
    rospy = ros_client
    from nav_msgs.msg import OccupancyGrid, Odometry
    from sensor_msgs.msg import LaserScan
    from tf2_msgs.msg import TFMessage

    scenario_file = PACKAGE_ROOT / "config" / "scenarios" / "willow_walk.yaml"
    scn = load_scenario(scenario_file)
    specs, _ = plan_nodes(BringupParams(), scenario_file, scn, tmp_path)
    mp = {n.name: n.params for n in specs}["map_publisher"]
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "emulator.yaml").read_text())
    cfg.update(real_time_factor=2.0, subject_id=0, scenario=str(scenario_file))
    cfg["lidar"].update(noise_sigma_m=0.0, dropout_prob=0.0)  # exact ranges to check
    (tmp_path / "emulator.yaml").write_text(yaml.safe_dump(cfg))

    got: dict[str, list] = {"map": [], "scan": [], "odom": [], "tf": []}
    lock = threading.Lock()

    def keep(key):
        def cb(m):
            with lock:
                got[key].append(m)

        return cb

    subs = [
        rospy.Subscriber("/map", OccupancyGrid, keep("map")),
        rospy.Subscriber("/scan_front", LaserScan, keep("scan"), queue_size=5),
        rospy.Subscriber("/odom", Odometry, keep("odom"), queue_size=5),
        rospy.Subscriber("/tf_static", TFMessage, keep("tf")),
    ]
    try:
        pub = node_procs("map_publisher", f"_map_file:={mp['map_file']}", "_frame_id:=map")
        emu = node_procs("emulator", f"_config_file:={tmp_path / 'emulator.yaml'}")

        def alive():
            return pub.poll() is None and emu.poll() is None

        wait_until(lambda: got["map"], "/map", 30.0, alive)
        wait_until(
            lambda: len(got["scan"]) >= 3 and got["odom"] and got["tf"], "scans", 60.0, alive
        )
        with lock:
            grid_msg, scan, odom = got["map"][0], got["scan"][-1], got["odom"][-1]
            statics = [t for m in got["tf"] for t in m.transforms]
    finally:
        for s in subs:
            s.unregister()
    # the served map is the scenario's grid, cell for cell, in the map frame
    info = grid_msg.info
    served = OccupancyMap(
        np.asarray(grid_msg.data, dtype=np.int8).reshape(info.height, info.width),
        info.resolution,
        info.origin.position.x,
        info.origin.position.y,
    )
    assert grid_msg.header.frame_id == "map"
    assert (info.width, info.height, info.resolution) == (1165, 945, pytest.approx(0.05))
    np.testing.assert_array_equal(served.data, scn.grid.data)
    # the base stands at the scenario's start in odom (= map)
    pose = odom.pose.pose
    yaw_b = yaw_from_quat(
        (pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w)
    )
    assert (pose.position.x, pose.position.y, yaw_b) == pytest.approx((20.0, 17.5, 0.0), abs=1e-6)
    laser = next(t for t in statics if t.child_frame_id == "front_laser")
    assert laser.header.frame_id == "base_link"
    lt, lq = laser.transform.translation, laser.transform.rotation
    yaw_l = yaw_from_quat((lq.x, lq.y, lq.z, lq.w))
    c, s = np.cos(yaw_b), np.sin(yaw_b)
    lx = pose.position.x + c * lt.x - s * lt.y
    ly = pose.position.y + s * lt.x + c * lt.y
    r = np.asarray(scan.ranges, dtype=float)
    a = scan.angle_min + scan.angle_increment * np.arange(r.size) + yaw_b + yaw_l
    ok = np.isfinite(r)
    assert ok.sum() > 300  # a corridor: most beams hit a wall
    gaps = [
        gap_to_occupied(served, x, y)
        for x, y in zip(lx + r[ok] * np.cos(a[ok]), ly + r[ok] * np.sin(a[ok]), strict=True)
    ]
    assert max(gaps) < 2e-3  # float32 ranges: every return is on a wall of the served map
