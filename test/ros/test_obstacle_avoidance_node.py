"""nodes/obstacle_avoidance + nodes/map_publisher under a real roscore: a map and a goal in,
collision-free X_B_targets and a global plan out, and the status transitions of move_base
(ACTIVE -> SUCCEEDED; ABORTED with the reason for goals in an unknown frame, inside an
obstacle, off the map). Without a map: a goal 40 m away planned on the grown lasers-only
costmap, one beyond its bound rejected with the reason. A bad map file: map_publisher exits
with one clear line. A walking leg pair in a scan: one person on /obstacle_avoidance/people at
its speed, the people guard on /diagnostics."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
import yaml

from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.ros

ACTIVE, SUCCEEDED, ABORTED = 1, 3, 4


def _wait(pred, timeout_s: float, what: str):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        v = pred()
        if v:
            return v
        time.sleep(0.05)
    raise AssertionError(f"timed out waiting for {what}")


def _config(tmp_path):
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "obstacle_avoidance.yaml").read_text())
    cfg["planner_patience_s"] = 1.0
    path = tmp_path / "obstacle_avoidance.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_map_goal_in_targets_out_and_status(ros_client, node_procs, tmp_path):
    rospy = ros_client
    import tf2_ros
    from actionlib_msgs.msg import GoalStatusArray
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from nav_msgs.msg import OccupancyGrid, Odometry, Path

    from adaptive_guide.navigation.costmap import Costmap, CostmapParams
    from adaptive_guide.navigation.footprint import GuidedFootprint
    from adaptive_guide.navigation.map_io import load_map

    got = {"status": [], "targets": [], "plan": [], "costmap": []}
    lock = threading.Lock()

    def keep(key):
        def cb(m):
            with lock:
                got[key].append(m)

        return cb

    subs = [
        rospy.Subscriber("/obstacle_avoidance/status", GoalStatusArray, keep("status")),
        rospy.Subscriber("/obstacle_avoidance/targets", Path, keep("targets")),
        rospy.Subscriber("/obstacle_avoidance/global_plan", Path, keep("plan")),
        rospy.Subscriber("/obstacle_avoidance/costmap", OccupancyGrid, keep("costmap")),
    ]
    pub_goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=False)
    pub_odom = rospy.Publisher("/odom", Odometry, queue_size=1)
    tfb = tf2_ros.TransformBroadcaster()
    robot = {"pose": (0.0, 0.0, 0.0)}
    stop = threading.Event()

    def publish_pose():
        while not stop.is_set():
            x, y, yaw = robot["pose"]
            now = rospy.Time.now()
            t = TransformStamped()
            t.header.stamp, t.header.frame_id, t.child_frame_id = now, "odom", "base_link"
            t.transform.translation.x, t.transform.translation.y = x, y
            t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
            tfb.sendTransform(t)
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.position.x, o.pose.pose.position.y = x, y
            o.pose.pose.orientation = t.transform.rotation
            pub_odom.publish(o)
            time.sleep(0.05)

    th = threading.Thread(target=publish_pose, daemon=True)
    th.start()
    try:
        node_procs("map_publisher", "_map_file:=corridor_two_turns", "_frame_id:=map")
        node_procs("obstacle_avoidance", f"_config_file:={_config(tmp_path)}")
        # the costmap on the static map (not a lasers-only window in odom)
        _wait(
            lambda: got["costmap"] and got["costmap"][-1].header.frame_id == "map",
            30.0,
            "the costmap on /map",
        )
        _wait(lambda: pub_goal.get_num_connections() > 0, 10.0, "the goal subscriber")

        def goal(x, y, frame="map"):
            m = PoseStamped()
            m.header.frame_id = frame
            m.header.stamp = rospy.Time.now()
            m.pose.position.x, m.pose.position.y = x, y
            m.pose.orientation.w = 1.0
            with lock:
                got["status"].clear()
                got["targets"].clear()
            pub_goal.publish(m)

        def last_status():
            with lock:
                for arr in reversed(got["status"]):
                    if arr.status_list:
                        return arr.status_list[0]
            return None

        # a reachable goal around both turns: ACTIVE, a global plan, targets clear of walls
        goal(14.0, 6.0)
        _wait(lambda: (s := last_status()) is not None and s.status == ACTIVE, 10.0, "ACTIVE")
        _wait(
            lambda: got["plan"] and got["targets"] and got["targets"][-1].poses,
            10.0,
            "plan and targets",
        )
        plan = got["plan"][-1]
        assert plan.header.frame_id == "map"
        pxy = np.array([[p.pose.position.x, p.pose.position.y] for p in plan.poses])
        assert np.linalg.norm(pxy[0]) < 0.1 and np.linalg.norm(pxy[-1] - [14.0, 6.0]) < 0.1
        # the plan goes around both corners: up to y = 6 via x ~ 8
        assert pxy[:, 1].max() > 5.5 and 7.0 < pxy[np.argmin(np.abs(pxy[:, 1] - 3.0)), 0] < 9.0
        tg = got["targets"][-1]
        assert tg.header.frame_id == "odom"
        txy = np.array([[p.pose.position.x, p.pose.position.y] for p in tg.poses])
        assert len(txy) >= 3 and np.linalg.norm(txy[0]) < 0.05
        assert 2.0 < np.linalg.norm(txy[-1]) < 3.5  # the band covers the 3 m horizon
        # collision-free: the base circles at the targets keep the local planner's clearance
        fp = GuidedFootprint()
        cm = Costmap.from_map(
            CostmapParams(),
            fp.inscribed_radius_m,
            load_map(PACKAGE_ROOT / "config/maps/corridor_two_turns.yaml"),
        )
        yaw = np.array(
            [2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w) for p in tg.poses]
        )
        cx, cr = fp.base_circles()
        centres = (
            txy[:, None, :]
            + cx[None, :, None] * np.stack([np.cos(yaw), np.sin(yaw)], axis=1)[:, None, :]
        ).reshape(-1, 2)
        assert (cm.distance_at(centres) - cr).min() > 0.05
        # pose stamps carry the band's times (increasing)
        ts = np.array([p.header.stamp.to_sec() for p in tg.poses])
        assert np.all(np.diff(ts) > 0)

        # reaching the goal: SUCCEEDED, then empty targets (hold)
        robot["pose"] = (13.9, 6.0, 0.0)
        _wait(lambda: (s := last_status()) is not None and s.status == SUCCEEDED, 10.0, "SUCCEEDED")
        assert "reached" in last_status().text
        _wait(lambda: got["targets"] and not got["targets"][-1].poses, 5.0, "empty targets")

        # bad goals: ABORTED with the reason, and the node keeps running
        for args, words in (
            ((3.0, 0.0, "no_such_frame"), "unknown frame"),
            ((4.0, 0.85), "inside an obstacle"),
            ((40.0, 3.0), "off the map"),
        ):
            goal(*args)
            # (a status of the previous goal may still arrive after the clear: match the text)
            s = _wait(
                lambda w=words: (
                    (s := last_status()) is not None and s.status == ABORTED and w in s.text and s
                ),
                10.0,
                f"ABORTED ({words}) for {args}",
            )
    finally:
        stop.set()
        th.join(timeout=2.0)
        for s in subs:
            s.unregister()


def test_scans_block_the_corridor_then_clear_it(ros_client, node_procs, tmp_path):
    """A wall seen by the front laser across the corridor: ABORTED (no path) after the
    patience, /obstacle_avoidance/hold true while the goal waits for a path and false once it
    is aborted; once the rays pass through (no returns: inf) the cells are cleared and a new
    goal is ACTIVE with targets through the old wall (and no hold)."""
    rospy = ros_client
    import tf2_ros
    from actionlib_msgs.msg import GoalStatusArray
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from nav_msgs.msg import OccupancyGrid, Odometry, Path
    from sensor_msgs.msg import LaserScan
    from std_msgs.msg import Bool

    got = {"status": [], "targets": [], "hold": []}
    lock = threading.Lock()
    subs = [
        rospy.Subscriber(
            "/obstacle_avoidance/status", GoalStatusArray, lambda m: got["status"].append(m)
        ),
        rospy.Subscriber("/obstacle_avoidance/targets", Path, lambda m: got["targets"].append(m)),
        rospy.Subscriber("/obstacle_avoidance/hold", Bool, lambda m: got["hold"].append(m.data)),
    ]
    pub_goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
    pub_odom = rospy.Publisher("/odom", Odometry, queue_size=1)
    pub_scan = rospy.Publisher("/scan_front", LaserScan, queue_size=1)
    tfb = tf2_ros.TransformBroadcaster()
    wall = {"on": True}
    stop = threading.Event()
    ang = np.linspace(-1.2, 1.2, 241)

    def publish():
        while not stop.is_set():
            now = rospy.Time.now()
            for parent, child, x in (("odom", "base_link", 0.0), ("base_link", "front_laser", 0.4)):
                t = TransformStamped()
                t.header.stamp, t.header.frame_id, t.child_frame_id = now, parent, child
                t.transform.translation.x = x
                t.transform.rotation.w = 1.0
                tfb.sendTransform(t)
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.orientation.w = 1.0
            pub_odom.publish(o)
            sc = LaserScan()
            sc.header.stamp, sc.header.frame_id = now, "front_laser"
            sc.angle_min, sc.angle_max = float(ang[0]), float(ang[-1])
            sc.angle_increment = float(ang[1] - ang[0])
            sc.range_min, sc.range_max = 0.05, 20.0
            # the wall at x = 2.0 (1.6 m ahead of the laser) across the whole corridor
            r = 1.6 / np.cos(ang)
            r[np.abs(np.tan(ang) * 1.6) > 1.2] = np.inf
            sc.ranges = (r if wall["on"] else np.full_like(r, np.inf)).tolist()
            pub_scan.publish(sc)
            time.sleep(0.1)

    th = threading.Thread(target=publish, daemon=True)
    th.start()

    def last_status():
        with lock:
            for arr in reversed(got["status"]):
                if arr.status_list:
                    return arr.status_list[0]
        return None

    def goal(x, y):
        m = PoseStamped()
        m.header.frame_id = "map"
        m.header.stamp = rospy.Time.now()
        m.pose.position.x, m.pose.position.y = x, y
        m.pose.orientation.w = 1.0
        got["status"].clear()
        got["targets"].clear()
        pub_goal.publish(m)

    try:
        node_procs("map_publisher", "_map_file:=corridor_two_turns", "_frame_id:=map")
        node_procs("obstacle_avoidance", f"_config_file:={_config(tmp_path)}")
        _wait(lambda: pub_goal.get_num_connections() > 0, 20.0, "the goal subscriber")

        def costmap_on_map() -> bool:
            try:
                m = rospy.wait_for_message("/obstacle_avoidance/costmap", OccupancyGrid, 5.0)
            except rospy.ROSException:
                return False
            return m.header.frame_id == "map"

        _wait(costmap_on_map, 30.0, "the costmap on /map")
        time.sleep(1.0)  # the wall marked
        goal(6.0, 0.0)
        s = _wait(
            lambda: (s := last_status()) is not None and s.status == ABORTED and s,
            15.0,
            "ABORTED in the blocked corridor",
        )
        assert "no path" in s.text, s.text
        assert any(got["hold"]), got["hold"]  # the active goal without a path held the base
        n = len(got["hold"])
        _wait(lambda: len(got["hold"]) > n + 3, 5.0, "/obstacle_avoidance/hold after the abort")
        assert not any(got["hold"][n:])  # aborted: no goal to hold for
        wall["on"] = False  # the obstacle left: rays with no return clear its cells
        time.sleep(1.5)
        goal(6.0, 0.0)
        _wait(lambda: (s := last_status()) is not None and s.status == ACTIVE, 10.0, "ACTIVE")
        _wait(lambda: got["targets"] and len(got["targets"][-1].poses) >= 3, 10.0, "targets")
        time.sleep(2.0)  # still active (not aborted) with targets through x = 2
        assert last_status().status == ACTIVE
        txy = np.array([[p.pose.position.x, p.pose.position.y] for p in got["targets"][-1].poses])
        assert txy[:, 0].max() > 2.2
        assert got["hold"][-5:] == [False] * 5  # a band: no hold
    finally:
        stop.set()
        th.join(timeout=2.0)
        for s in subs:
            s.unregister()


def test_without_a_map_a_goal_40_m_away_and_one_beyond_the_bound(ros_client, node_procs, tmp_path):
    """No /map (use_map off): a wall seen by the front laser at x = 5 m, |y| <= 1 m, and a
    goal 40 m away in odom: ACTIVE, the lasers-only costmap grown to hold it (published in
    odom, wider than the 20 m start window, the wall still in it), a global plan from the robot
    to the goal around the wall; a goal 500 m away: ABORTED with the bound in the reason."""
    rospy = ros_client
    import tf2_ros
    from actionlib_msgs.msg import GoalStatusArray
    from geometry_msgs.msg import PoseStamped, TransformStamped
    from nav_msgs.msg import OccupancyGrid, Odometry, Path
    from sensor_msgs.msg import LaserScan

    got = {"status": [], "plan": [], "costmap": []}
    lock = threading.Lock()

    def keep(key):
        def cb(m):
            with lock:
                got[key].append(m)

        return cb

    subs = [
        rospy.Subscriber("/obstacle_avoidance/status", GoalStatusArray, keep("status")),
        rospy.Subscriber("/obstacle_avoidance/global_plan", Path, keep("plan")),
        rospy.Subscriber("/obstacle_avoidance/costmap", OccupancyGrid, keep("costmap")),
    ]
    pub_goal = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1)
    pub_odom = rospy.Publisher("/odom", Odometry, queue_size=1)
    pub_scan = rospy.Publisher("/scan_front", LaserScan, queue_size=1)
    tfb = tf2_ros.TransformBroadcaster()
    stop = threading.Event()
    ang = np.linspace(-0.5, 0.5, 201)
    r = 4.6 / np.cos(ang)  # the laser at x = 0.4: the wall 4.6 m ahead
    r[np.abs(np.tan(ang) * 4.6) > 1.0] = np.inf

    def publish():
        while not stop.is_set():
            now = rospy.Time.now()
            for parent, child, x in (("odom", "base_link", 0.0), ("base_link", "front_laser", 0.4)):
                t = TransformStamped()
                t.header.stamp, t.header.frame_id, t.child_frame_id = now, parent, child
                t.transform.translation.x = x
                t.transform.rotation.w = 1.0
                tfb.sendTransform(t)
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.orientation.w = 1.0
            pub_odom.publish(o)
            sc = LaserScan()
            sc.header.stamp, sc.header.frame_id = now, "front_laser"
            sc.angle_min, sc.angle_max = float(ang[0]), float(ang[-1])
            sc.angle_increment = float(ang[1] - ang[0])
            sc.range_min, sc.range_max = 0.05, 20.0
            sc.ranges = r.tolist()
            pub_scan.publish(sc)
            time.sleep(0.1)

    def last_status():
        with lock:
            for arr in reversed(got["status"]):
                if arr.status_list:
                    return arr.status_list[0]
        return None

    def goal(x, y):
        m = PoseStamped()
        m.header.frame_id = "odom"
        m.header.stamp = rospy.Time.now()
        m.pose.position.x, m.pose.position.y = x, y
        m.pose.orientation.w = 1.0
        with lock:
            got["status"].clear()
            got["plan"].clear()
            got["costmap"].clear()
        pub_goal.publish(m)

    cfg = yaml.safe_load(_config(tmp_path).read_text())
    cfg["use_map"] = False
    path = tmp_path / "obstacle_avoidance_no_map.yaml"
    path.write_text(yaml.safe_dump(cfg))
    th = threading.Thread(target=publish, daemon=True)
    th.start()
    try:
        node_procs("obstacle_avoidance", f"_config_file:={path}")
        _wait(lambda: got["costmap"], 30.0, "the lasers-only costmap")
        start = got["costmap"][-1]
        assert start.header.frame_id == "odom" and start.info.width == 400
        _wait(lambda: pub_goal.get_num_connections() > 0, 10.0, "the goal subscriber")
        time.sleep(0.5)  # the wall marked
        goal(40.0, 0.0)
        _wait(lambda: (s := last_status()) is not None and s.status == ACTIVE, 10.0, "ACTIVE")
        _wait(lambda: got["plan"], 10.0, "a global plan")
        pxy = np.array([[p.pose.position.x, p.pose.position.y] for p in got["plan"][-1].poses])
        assert np.linalg.norm(pxy[0]) < 0.1 and np.linalg.norm(pxy[-1] - [40.0, 0.0]) < 0.1
        assert abs(pxy[np.argmin(np.abs(pxy[:, 0] - 5.0)), 1]) > 1.3  # around the wall
        cm = _wait(lambda: got["costmap"] and got["costmap"][-1], 5.0, "the grown costmap")
        info = cm.info
        assert cm.header.frame_id == "odom" and info.width * info.resolution > 40.0 + 2 * 8.0
        grid = np.array(cm.data, dtype=np.int8).reshape(info.height, info.width)
        col = int((5.0 - info.origin.position.x) / info.resolution)
        row = int((0.0 - info.origin.position.y) / info.resolution)
        assert grid[row, col] == 100  # the wall, marked before the grow, at its place
        goal(500.0, 300.0)
        s = _wait(
            lambda: (s := last_status()) is not None and s.status == ABORTED and s,
            10.0,
            "ABORTED beyond the bound",
        )
        assert "beyond the lasers-only costmap's bound" in s.text, s.text
        assert s.text.endswith("costmap.window_max_cells (4000000)"), s.text
    finally:
        stop.set()
        th.join(timeout=2.0)
        for s in subs:
            s.unregister()


def _leg_ranges(laser_xy, ang: np.ndarray, legs, leg_r_m: float = 0.06) -> np.ndarray:
    """Ranges [m] of rays from ``laser_xy`` (laser yawed 0) at ``ang`` to the nearest of the
    leg discs (centres ``legs``); inf: no return."""
    d = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    best = np.full(len(ang), np.inf)
    for c in np.asarray(legs, float):
        oc = np.asarray(laser_xy, float) - c
        b = d @ oc
        disc = b * b - (oc @ oc - leg_r_m**2)
        t = -b - np.sqrt(np.where(disc >= 0.0, disc, 0.0))
        best = np.where((disc >= 0.0) & (t > 0.0) & (t < best), t, best)
    return best


def test_a_walking_leg_pair_is_published_as_one_person(ros_client, node_procs, tmp_path):
    """Two legs side by side (0.2 m apart) walking along the corridor ahead of the robot at
    rest, 0.8 m/s, back and forth between x = 2.0 and 5.5 m: /obstacle_avoidance/people has one
    pose, moving at 0.8 +- 0.15 m/s along +x while it walks away, its orientation the walk's;
    the markers carry it; /diagnostics has the people guard: OK while it walks away, WARN
    ("hold: ttc ... (base)", ttc < 1.5 s) while it comes head-on, OK again after the release."""
    rospy = ros_client
    import tf2_ros
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseArray, TransformStamped
    from nav_msgs.msg import OccupancyGrid, Odometry
    from sensor_msgs.msg import LaserScan
    from visualization_msgs.msg import MarkerArray

    from adaptive_guide.ros.geometry_msgs_io import yaw_of

    got = {"people": [], "markers": [], "diag": []}
    lock = threading.Lock()

    def keep(key):
        def cb(m):
            with lock:
                got[key].append(m)

        return cb

    subs = [
        rospy.Subscriber("/obstacle_avoidance/people", PoseArray, keep("people")),
        rospy.Subscriber("/obstacle_avoidance/people_markers", MarkerArray, keep("markers")),
        rospy.Subscriber("/diagnostics", DiagnosticArray, keep("diag")),
    ]
    pub_odom = rospy.Publisher("/odom", Odometry, queue_size=1)
    pub_scan = rospy.Publisher("/scan_front", LaserScan, queue_size=1)
    tfb = tf2_ros.TransformBroadcaster()
    stop = threading.Event()
    ang = np.linspace(-1.0, 1.0, 401)  # 0.005 rad: >= 3 points per leg up to 5 m away
    v_mps, x_near, x_far, t0 = 0.8, 2.0, 5.5, time.monotonic()

    def walker_legs(t: float):
        s = (v_mps * t) % (2.0 * (x_far - x_near))  # away from x_near, then back
        x = x_near + (s if s < x_far - x_near else 2.0 * (x_far - x_near) - s)
        return [(x, -0.1), (x, 0.1)]

    def publish():
        while not stop.is_set():
            now = rospy.Time.now()
            for parent, child, x in (("odom", "base_link", 0.0), ("base_link", "front_laser", 0.4)):
                t = TransformStamped()
                t.header.stamp, t.header.frame_id, t.child_frame_id = now, parent, child
                t.transform.translation.x = x
                t.transform.rotation.w = 1.0
                tfb.sendTransform(t)
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = now, "odom", "base_link"
            o.pose.pose.orientation.w = 1.0
            pub_odom.publish(o)
            legs = walker_legs(time.monotonic() - t0)
            sc = LaserScan()
            sc.header.stamp, sc.header.frame_id = now, "front_laser"
            sc.angle_min, sc.angle_max = float(ang[0]), float(ang[-1])
            sc.angle_increment = float(ang[1] - ang[0])
            sc.range_min, sc.range_max = 0.05, 20.0
            sc.ranges = _leg_ranges((0.4, 0.0), ang, legs).tolist()
            pub_scan.publish(sc)
            time.sleep(0.05)

    th = threading.Thread(target=publish, daemon=True)
    th.start()
    try:
        node_procs("map_publisher", "_map_file:=corridor_two_turns", "_frame_id:=map")
        node_procs("obstacle_avoidance", f"_config_file:={_config(tmp_path)}")

        def costmap_on_map() -> bool:
            try:
                m = rospy.wait_for_message("/obstacle_avoidance/costmap", OccupancyGrid, 5.0)
            except rospy.ROSException:
                return False
            return m.header.frame_id == "map"

        _wait(costmap_on_map, 30.0, "the costmap on /map")

        def walking_away():  # 1.2 s of one person walking away, >= 1 s after the turn
            with lock:
                tail = list(got["people"][-12:])
            if len(tail) < 12 or any(len(m.poses) != 1 for m in tail):
                return None
            xs = np.array([m.poses[0].position.x for m in tail])
            if xs[0] < x_near + v_mps or xs[-1] > x_far - 0.3 or np.any(np.diff(xs) <= 0.0):
                return None
            return tail

        tail = _wait(walking_away, 30.0, "one person walking away on /obstacle_avoidance/people")
        ts = np.array([m.header.stamp.to_sec() for m in tail])
        xy = np.array([[m.poses[0].position.x, m.poses[0].position.y] for m in tail])
        assert tail[-1].header.frame_id == "map"
        vx = np.polyfit(ts - ts[0], xy[:, 0], 1)[0]
        vy = np.polyfit(ts - ts[0], xy[:, 1], 1)[0]
        assert math.hypot(vx, vy) == pytest.approx(v_mps, abs=0.15)
        assert np.abs(xy[:, 1]).max() < 0.15  # on the walker's line y = 0
        assert abs(yaw_of(tail[-1].poses[0].orientation)) < 0.5  # heading +x
        with lock:
            markers = got["markers"][-1]
        kinds = sorted((m.ns, m.type) for m in markers.markers if m.action == 0)
        assert ("people", 3) in kinds and ("people_paths", 4) in kinds  # CYLINDER, LINE_STRIP

        def guard_status(level: int):
            with lock:
                arrs = list(got["diag"][-3:])
            for arr in reversed(arrs):
                for st in arr.status:
                    if st.name == "obstacle_avoidance: people guard":
                        return st if st.level == level else None
            return None

        st = _wait(lambda: guard_status(0), 10.0, "the people guard OK on /diagnostics")
        assert st.message == "no hold"
        # head-on toward the robot at rest: the guard holds, then releases
        st = _wait(lambda: guard_status(1), 15.0, "the guard holding (WARN) for the walker")
        values = {v.key: v.value for v in st.values}
        assert st.message.startswith("hold: ttc ") and st.message.endswith("(base)"), st.message
        assert values["part"] == "base" and values["person_id"].isdigit()
        assert 0.0 <= float(values["ttc_s"]) < 1.5
        st = _wait(lambda: guard_status(0), 15.0, "the guard released (OK) as it walks away")
        assert {v.key: v.value for v in st.values}["ttc_s"] == "inf"
    finally:
        stop.set()
        th.join(timeout=2.0)
        for s in subs:
            s.unregister()


def test_map_publisher_bad_file_exits_with_a_clear_line(ros_graph, node_procs, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    proc = node_procs(
        "map_publisher", f"_map_file:={bad}", "_frame_id:=map", log_name="map_publisher_bad"
    )
    assert proc.wait(timeout=30.0) == 1
    log = (ros_graph.log_dir / "map_publisher_bad.log").read_text()
    assert "map image not found" in log
