"""The obstacle avoidance node's ROS-free core (navigation/node_core.ObstacleAvoidanceCore) over
a fake tf: goal handling (frames, NaN, no map), the status transitions ACTIVE -> SUCCEEDED with
the final empty Path, targets in odom, the throttled costmap, stale scans and a stale human
pose ignored, the lasers-only window without a map (issue 13 item 4: it grows to a goal 40 m
away and plans through the laser-marked obstacles, rejects a goal beyond its memory bound with
the reason, follows the robot, aborts a goal it can no longer hold; with a map nothing moves),
and logged failures; the people and the TTC guard's decision in each cycle's output, with
/diagnostics due at 1 Hz and on a change."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest
from test_nav_frames import FakeTf

from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.costmap import INSCRIBED, LETHAL, UNKNOWN, CostmapParams
from adaptive_guide.navigation.map_io import corridor_two_turns_map
from adaptive_guide.navigation.node_core import DIAGNOSTICS_PERIOD_S, ObstacleAvoidanceCore
from adaptive_guide.navigation.people import PredictedPerson
from adaptive_guide.navigation.planner import (
    ABORTED,
    ACTIVE,
    SUCCEEDED,
    NavigationParams,
    StepResult,
)
from adaptive_guide.navigation.ttc_guard import GuardDecision

LASER = Pose2D(0.4, 0.0, 0.0)  # front_laser in base_link


class Log:
    def __init__(self):
        self.lines: list[tuple[str, str]] = []

    def info(self, text):
        self.lines.append(("info", text))

    def warn(self, text):
        self.lines.append(("warn", text))

    def error(self, text):
        self.lines.append(("error", text))

    def having(self, words: str) -> list[tuple[str, str]]:
        return [ln for ln in self.lines if words in ln[1]]


def _core(with_map: bool = True, map_to_odom: Pose2D | None = None, **kw):
    edges = {"base_link": ("odom", Pose2D()), "front_laser": ("base_link", LASER)}
    if map_to_odom is not None:
        edges["odom"] = ("map", map_to_odom)
    tf = FakeTf(edges)
    log = Log()
    core = ObstacleAvoidanceCore(NavigationParams(**kw), tf, 0.0, log)
    if with_map:
        core.on_map(corridor_two_turns_map())
    return core, tf, log


def _wall_scan(core, now_s, stamp_s, y0=-0.1, y1=0.1, wall_x=2.5):
    """A front-laser scan (laser at x = 0.4 with the base at the origin) whose rays hit a
    short wall piece across x = wall_x from y0 to y1, and return nothing elsewhere."""
    ang = np.linspace(-0.5, 0.5, 201)
    r = (wall_x - 0.4) / np.cos(ang)
    r[~((np.tan(ang) * (wall_x - 0.4) >= y0) & (np.tan(ang) * (wall_x - 0.4) <= y1))] = np.inf
    core.on_scan(now_s, "front_laser", stamp_s, stamp_s, r, ang[0], ang[1] - ang[0], 0.05, 20.0)


def _marked(core, xy) -> bool:
    cm = core.planner.costmap
    cells = cm.world_to_cell(np.array([xy]))
    return bool(cm.marks[cells[0, 1], cells[0, 0]])


def test_goal_handling_frames_nan_and_no_map():
    core, _, log = _core(with_map=False)
    r = core.on_goal(0.0, "map", 1.0, Pose2D(3.0, 0.0, 0.0))
    assert (r.status, r.text) == (ABORTED, "goal rejected: no map/costmap yet")
    assert r.goal_stamp == 1.0 and r.goal_id == 1
    core.on_map(corridor_two_turns_map())
    assert log.having("map 4")  # "map WxH at 0.050 m in map"
    r = core.on_goal(0.1, "foo", 2.0, Pose2D(3.0, 0.0, 0.0))
    assert r.status == ABORTED and r.text == "goal rejected: unknown frame 'foo' (no tf to 'map')"
    r = core.on_goal(0.2, "", 3.0, Pose2D(3.0, 0.0, 0.0))
    assert r.status == ABORTED and "empty frame_id" in r.text
    r = core.on_goal(0.3, "map", 4.0, None)  # geometry_msgs_io: NaN or a zero quaternion
    assert r.status == ABORTED and r.text == "goal rejected: non-finite pose"
    assert ("warn", "goal rejected: non-finite pose") in log.lines
    # a goal in base_link (the robot at (1, 0), yawed 90 deg): 2 m ahead of it, in map
    core.frames.lookup.edges["base_link"] = ("odom", Pose2D(1.0, 0.0, math.pi / 2))
    r = core.on_goal(0.4, "base_link", 5.0, Pose2D(0.0, -0.5, 0.0))
    assert r.status == ACTIVE and r.goal_id == 5
    np.testing.assert_allclose(core.planner.goal, [1.5, 0.0, math.pi / 2], atol=1e-12)
    assert ("info", "goal 5 active") in log.lines


def test_status_transitions_targets_and_the_throttled_costmap():
    core, tf, _ = _core()
    assert core.cycle(0.0).targets is None  # no goal: no Path, an empty status
    assert core.on_goal(0.0, "map", 0.0, Pose2D(3.0, 0.0, 0.0)).status == ACTIVE
    out = core.cycle(0.1)
    assert out.status.status == ACTIVE and out.costmap is None  # published at t = 0.0
    assert out.global_plan is not None and out.plan_frame == "map"
    assert np.linalg.norm(out.global_plan[-1, :2] - [3.0, 0.0]) < 1e-9
    assert out.targets_frame == "odom" and len(out.targets) >= 3
    np.testing.assert_allclose(out.targets[0], [0.0, 0.0, 0.0], atol=1e-9)  # the robot
    assert len(out.target_times_s) == len(out.targets)
    assert np.all(np.diff(out.target_times_s) > 0)
    out = core.cycle(0.2)
    assert out.global_plan is None and out.costmap is None
    snap = core.cycle(1.0).costmap  # 1 Hz: a snapshot of the planner's costmap
    np.testing.assert_array_equal(snap.cost, core.planner.costmap.cost)
    assert (snap.width, snap.origin_x_m, snap.frame_id) == (
        core.planner.costmap.width, core.planner.costmap.origin_x_m, "map",
    )  # fmt: skip
    tf.edges["base_link"] = ("odom", Pose2D(2.9, 0.05, 0.0))
    out = core.cycle(1.1)
    assert out.status.status == SUCCEEDED and "reached" in out.status.text
    assert out.targets is not None and len(out.targets) == 0  # the last Path: empty = hold
    out = core.cycle(1.2)
    assert out.status.status == SUCCEEDED and out.targets is None


def test_targets_are_published_in_odom_with_a_map_to_odom_tf():
    m2o = Pose2D(0.5, -0.2, 0.1)
    core, tf, _ = _core(map_to_odom=m2o)
    base = Pose2D(0.2, 0.1, -0.1)  # base_link in odom
    tf.edges["base_link"] = ("odom", base)
    assert core.on_goal(0.0, "map", 0.0, Pose2D(3.0, 0.0, 0.0)).status == ACTIVE
    out = core.cycle(0.1)
    # the band starts at the robot: in odom that is base_link's odom pose
    np.testing.assert_allclose(out.targets[0], np.array(base), atol=1e-9)
    np.testing.assert_allclose(out.global_plan[0, :2], m2o.compose(base)[:2], atol=1e-9)


def test_stale_scans_are_ignored():
    core, _, _ = _core()
    core.cycle(0.0)
    _wall_scan(core, 2.0, stamp_s=1.0)  # 1.0 s old at the cycle (scan_timeout_s 0.5)
    core.cycle(2.0)
    assert not _marked(core, (2.5, 0.0))
    _wall_scan(core, 3.0, stamp_s=2.9)
    core.cycle(3.0)
    assert _marked(core, (2.5, 0.0))


def test_a_stale_human_pose_does_not_hide_laser_points():
    core, _, _ = _core()
    core.on_human(0.0, "map", 0.0, 2.5, 0.0)
    _wall_scan(core, 0.1, stamp_s=0.1)
    core.cycle(0.1)  # fresh: the points at the person are not obstacles
    assert not _marked(core, (2.5, 0.0))
    _wall_scan(core, 1.0, stamp_s=1.0)  # the pose is 1.0 s old (human_pose_timeout_s 0.5)
    core.cycle(1.0)
    assert _marked(core, (2.5, 0.0))
    # in base_link (empty frame_id): the same person, fresh again
    core2, _, _ = _core()
    core2.on_human(2.0, "", 2.0, 2.5, 0.0)
    _wall_scan(core2, 2.0, stamp_s=2.0)
    core2.cycle(2.0)
    assert not _marked(core2, (2.5, 0.0))


def test_bad_inputs_are_logged_once_per_period_and_ignored():
    core, tf, log = _core()
    for k in range(3):
        core.on_scan(0.1 * k, "rear_laser", 0.0, 0.0, np.ones(10), 0.0, 0.1, 0.05, 20.0)
        core.on_scan(0.1 * k, "front_laser", 0.0, 0.0, np.zeros(0), 0.0, 0.1, 0.05, 20.0)
        core.on_odom(0.1 * k, None, (0.0, 0.0, 0.0))
        core.on_odom(0.1 * k, Pose2D(0.0, 0.0, 0.0), (math.nan, 0.0, 0.0))
    assert len(log.having("no tf map -> rear_laser: scan ignored")) == 1
    assert len(log.having("empty/invalid scan on front_laser ignored")) == 1
    assert len(log.having("non-finite /odom ignored")) == 1
    core.on_odom(6.0, None, (0.0, 0.0, 0.0))  # 5 s later: logged again
    assert len(log.having("non-finite /odom ignored")) == 2
    assert core.planner.scans == []
    # a world velocity from a valid /odom (base_link twist rotated by the yaw)
    core.on_odom(6.1, Pose2D(0.0, 0.0, math.pi / 2), (1.0, 0.0, 0.2))
    np.testing.assert_allclose(core._odom_vel, [0.0, 1.0, 0.2], atol=1e-12)

    def broken(*a):
        raise RuntimeError("bug")

    core.planner.step = broken
    assert core.cycle(7.0) is None
    assert log.having("planning cycle failed: RuntimeError('bug')")[0][0] == "error"
    del tf.edges["base_link"]  # no pose of the robot (and no /odom fallback: none valid)
    core.frames.set_odom(None)
    assert core.cycle(8.0) is None and log.having("no pose of base_link in map")


def test_without_a_map_a_lasers_only_window_in_odom():
    core, tf, log = _core(with_map=False, map_wait_s=1.0)
    tf.edges["base_link"] = ("odom", Pose2D(4.0, -2.0, 0.0))
    assert core.cycle(0.5) is None  # still waiting for /map
    out = core.cycle(1.5)
    assert out is not None and core.planner.global_frame == "odom"
    cm = core.planner.costmap
    centre = (
        cm.origin_x_m + 0.5 * cm.width * cm.resolution_m,
        cm.origin_y_m + 0.5 * cm.height * cm.resolution_m,
    )
    assert centre == pytest.approx((4.0, -2.0), abs=cm.resolution_m)
    assert log.having("no /map: planning in odom on the lasers alone")


def _robot_held(cm, xy, margin_m) -> bool:
    """The cell of ``xy`` is on the grid with ``margin_m`` of cells around it."""
    col, row = cm.world_to_cell(np.array([xy]))[0]
    m = int(margin_m / cm.resolution_m)
    return bool(m <= col < cm.width - m and m <= row < cm.height - m)


def test_without_a_map_a_goal_40_m_away_is_planned_through_the_laser_marked_obstacles():
    core, _, log = _core(with_map=False, map_wait_s=0.0)
    core.cycle(0.0)  # the lasers-only window, 20 m x 20 m around the start
    cm = core.planner.costmap
    assert (cm.width, cm.height) == (400, 400)
    # a wall across x = 5, |y| <= 1 m
    _wall_scan(core, 0.1, stamp_s=0.1, y0=-1.0, y1=1.0, wall_x=5.0)
    core.cycle(0.1)
    assert _marked(core, (5.0, 0.0)) and _marked(core, (5.0, 0.9))
    r = core.on_goal(0.15, "odom", 1.0, Pose2D(40.0, 0.0, 0.0))
    assert r.status == ACTIVE, r.text
    cm = core.planner.costmap
    margin = cm.p.window_margin_m
    assert _robot_held(cm, (40.0, 0.0), margin) and _robot_held(cm, (0.0, 0.0), margin)
    assert log.having("lasers-only costmap grown to")
    # the wall's marks survived the grow at the same world cells
    assert _marked(core, (5.0, 0.0)) and _marked(core, (5.0, 0.9))
    out = core.cycle(0.2)
    plan = out.global_plan
    assert out.status.status == ACTIVE and plan is not None and out.plan_frame == "odom"
    np.testing.assert_allclose(plan[0, :2], [0.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(plan[-1, :2], [40.0, 0.0], atol=1e-9)
    # around the wall: where the path crosses x = 5 it is beyond its end (|y| > 1 m) by the
    # footprint's inscribed radius, and no pose of it is inscribed in or on an obstacle
    at_wall = plan[np.argmin(np.abs(plan[:, 0] - 5.0)), 1]
    assert abs(at_wall) > 1.0 + core.planner.fp.inscribed_radius_m
    costs = cm.cost_at(plan[:, :2])  # (most of the way is unknown: the lasers saw 8 m)
    assert not np.isin(costs, [INSCRIBED, LETHAL]).any() and (costs == UNKNOWN).mean() > 0.5
    assert len(out.targets) >= 3


def test_without_a_map_a_goal_beyond_the_bound_is_rejected_with_the_reason():
    core, _, log = _core(
        with_map=False, map_wait_s=0.0, costmap=CostmapParams(window_max_cells=400_000)
    )
    core.cycle(0.0)
    shape = core.planner.costmap.cost.shape
    # (200 + 2 x 8 m) x 16 m of cells = 1.38 M > 400 000
    r = core.on_goal(0.1, "odom", 1.0, Pose2D(200.0, 0.0, 0.0))
    assert r.status == ABORTED
    assert r.text.startswith(
        "goal rejected: (200.00, 0.00) is beyond the lasers-only costmap's bound: the robot and "
        "the goal with the 8 m margin need 216.1 m x 16.1 m = "
    ), r.text
    assert r.text.endswith("cells > costmap.window_max_cells (400000)")
    assert log.having("beyond the lasers-only costmap's bound")[0][0] == "warn"
    assert core.planner.costmap.cost.shape == shape  # nothing grew
    out = core.cycle(0.2)
    assert out.status.status == ABORTED and out.status.text == r.text
    # a goal within the bound is then accepted (40 m: 56 x 16 m = 358 k cells)
    assert core.on_goal(0.3, "odom", 2.0, Pose2D(40.0, 0.0, 0.0)).status == ACTIVE


def test_without_a_map_the_window_follows_the_robot_and_never_loses_its_cell():
    """The robot drives 30 m toward a goal 40 m away with a 400 000-cell bound: the window
    grows, then rolls to hold the robot and the goal; every cycle the robot's cell is on the
    grid with the margin. Then the robot is carried 60 m the other way: the goal can no longer
    be held with it, it is aborted with the reason and the window holds the robot alone."""
    core, tf, log = _core(
        with_map=False, map_wait_s=0.0, costmap=CostmapParams(window_max_cells=400_000)
    )
    core.cycle(0.0)
    assert core.on_goal(0.05, "odom", 1.0, Pose2D(40.0, 0.0, 0.0)).status == ACTIVE
    margin = core.planner.costmap.p.window_margin_m
    for k in range(31):
        xy = (1.0 * k, 0.5 * math.sin(0.3 * k))
        tf.edges["base_link"] = ("odom", Pose2D(*xy, 0.0))
        out = core.cycle(0.1 + 0.1 * k)
        cm = core.planner.costmap
        assert out.status.status == ACTIVE, out.status.text
        assert _robot_held(cm, xy, margin) and _robot_held(cm, (40.0, 0.0), margin)
        assert cm.width * cm.height <= 400_000
    assert log.having("lasers-only costmap rolled to")
    tf.edges["base_link"] = ("odom", Pose2D(-30.0, 0.0, 0.0))
    out = core.cycle(5.0)
    assert out.status.status == ABORTED
    assert out.status.text.startswith(
        "goal aborted: (40.00, 0.00) is beyond the lasers-only costmap's bound"
    ), out.status.text
    cm = core.planner.costmap
    assert _robot_held(cm, (-30.0, 0.0), margin) and cm.width * cm.height <= 400_000
    assert core.cycle(5.1).status.status == ABORTED  # and the next cycles keep it held


def test_with_a_map_the_costmap_never_moves():
    core, _, _ = _core()
    cm = core.planner.costmap
    shape, origin = cm.cost.shape, (cm.origin_x_m, cm.origin_y_m)
    r = core.on_goal(0.0, "map", 1.0, Pose2D(40.0, 3.0, 0.0))
    assert r.status == ABORTED and r.text == "goal rejected: (40.00, 3.00) is off the map"
    core.frames.lookup.edges["base_link"] = ("odom", Pose2D(12.0, 5.0, 0.0))
    core.cycle(0.1)
    assert core.planner.costmap is cm
    assert cm.cost.shape == shape and (cm.origin_x_m, cm.origin_y_m) == origin


def leg_ranges(laser: Pose2D, ang: np.ndarray, legs, leg_r_m: float = 0.06) -> np.ndarray:
    """Ranges [m] of rays from ``laser`` (in the world) at ``ang`` (in the laser frame) to the
    nearest of the leg discs (centres ``legs`` (L, 2) in the world); inf: no return."""
    d = np.stack([np.cos(ang + laser.yaw), np.sin(ang + laser.yaw)], axis=1)
    best = np.full(len(ang), np.inf)
    for c in np.asarray(legs, float):
        oc = np.array([laser.x, laser.y]) - c
        b = d @ oc
        disc = b * b - (oc @ oc - leg_r_m**2)
        t = -b - np.sqrt(np.where(disc >= 0.0, disc, 0.0))
        best = np.where((disc >= 0.0) & (t > 0.0) & (t < best), t, best)
    return best


def test_a_walking_leg_pair_is_one_person_with_its_velocity_in_the_output():
    """Two legs 0.2 m apart walking across the corridor 2.6 m ahead at 0.8 m/s (+y): the
    cycle's people hold one moving person at that speed, in the global frame."""
    core, _, _ = _core()
    ang = np.linspace(-1.0, 1.0, 401)  # 0.005 rad: ~5 points per leg at 2.6 m
    v_mps, seen = 0.8, []
    for k in range(25):
        t = 0.1 * k
        y = -1.0 + v_mps * t
        r = leg_ranges(LASER, ang, [(3.0, y - 0.1), (3.0, y + 0.1)])
        core.on_scan(t, "front_laser", t, t, r, ang[0], ang[1] - ang[0], 0.05, 20.0)
        out = core.cycle(t)
        seen.append((t, y, [q for q in out.people if not q.static]))
    assert out.plan_frame == "map"
    t, y, people = seen[-1]
    assert len(people) == 1, people
    (q,) = people
    assert q.speed_mps == pytest.approx(v_mps, abs=0.15)
    assert abs(q.vx) < 0.15 and q.vy > 0.0
    qx, qy, _ = q.at(t - q.stamp_s)
    assert (qx, qy) == pytest.approx((3.0, y), abs=0.15)
    assert not out.people[0].static and out.people_horizon_s > 0.0
    # a person never walked here before the pair: nothing moving in the first cycle
    assert seen[0][2] == []


def test_a_lagging_cycle_with_12_scans_keeps_the_person_and_logs_the_lag():
    """The same pair walking at 0.8 m/s, scanned at 25 Hz, but the cycle runs once per 12
    scans (0.48 s: a node lagging under load): one moving person with his velocity, and the
    lag is logged (once per LOG_THROTTLE_S)."""
    core, _, log = _core()
    ang = np.linspace(-1.0, 1.0, 401)
    v_mps = 0.8
    for k in range(75):
        t = k / 25.0
        y = -1.0 + v_mps * t
        r = leg_ranges(LASER, ang, [(3.0, y - 0.1), (3.0, y + 0.1)])
        core.on_scan(t, "front_laser", t, t, r, ang[0], ang[1] - ang[0], 0.05, 20.0)
        if (k + 1) % 12 == 0:
            out = core.cycle(t)
    (q,) = [q for q in out.people if not q.static]
    assert q.speed_mps == pytest.approx(v_mps, abs=0.15) and q.vy > 0.0
    qx, qy, _ = q.at(t - q.stamp_s)
    assert (qx, qy) == pytest.approx((3.0, y), abs=0.15)
    lag = log.having("scans in one cycle")
    assert len(lag) == 1 and lag[0][1].startswith("12 scans in one cycle (stamps over 0.44 s")


def test_a_scan_is_taken_while_a_cycle_holds_the_core():
    """A scan callback does not wait for a running cycle (it did: rospy's queue of the scan
    topic then dropped the scans behind it, and a 0.7 s cycle under load got 2 of 35)."""
    core, _, _ = _core()
    core.cycle(0.0)
    with core._lock:  # a long cycle
        th = threading.Thread(target=_wall_scan, args=(core, 0.1, 0.1))
        th.start()
        th.join(timeout=10.0)
        taken = not th.is_alive()
        assert len(core.planner.scans) == (1 if taken else 0)
    th.join()
    assert taken
    core.cycle(0.2)
    assert _marked(core, (2.5, 0.0)) and core.planner.scans == []


def test_guard_decision_and_diagnostics_due_at_1_hz_and_on_a_change():
    core, _, _ = _core()
    decisions = {}

    def step(now_s, robot, vel):  # the planner's step, its guard decision scripted
        d = decisions.get(round(now_s, 3), GuardDecision(False, math.inf, None, None, ""))
        core.planner.guard_decision = d
        return StepResult(ACTIVE, d.text or "goal 1 active", np.zeros((0, 3)), np.zeros(0), None)

    core.planner.step = step
    hold = GuardDecision(True, 1.2, 3, "arm", "hold: ttc 1.2 s to person 3 (arm)")
    decisions.update({round(0.1 * k, 3): hold for k in range(12, 20)})
    due = []
    for k in range(30):
        out = core.cycle(0.1 * k)
        assert out.guard is core.planner.guard_decision
        if out.guard_diagnostics:
            due.append((round(0.1 * k, 3), out.guard.stop))
    period = round(DIAGNOSTICS_PERIOD_S, 3)
    # first cycle, then 1 Hz; the hold at 1.2 s at once, its end at 2.0 s at once
    assert due == [(0.0, False), (period, False), (1.2, True), (2.0, False)]
    assert core.cycle(2.5).guard_diagnostics is False
    assert core.cycle(3.0).guard_diagnostics is True
    assert core.cycle(1.0).guard_diagnostics is True  # the clock went back (a sim restart)


def test_the_guards_hold_reaches_the_status_text():
    """A person walking head-on at the robot (1.2 m/s, 2.5 m ahead, the robot at rest with an
    active goal): the planner's TTC guard holds; the cycle's status is ACTIVE with the text
    'hold: ttc ... to person 7 (base)' (contract 2) and the targets are the robot's pose."""
    core, _, _ = _core()
    assert core.on_goal(0.0, "map", 0.0, Pose2D(6.0, 0.0, 0.0)).status == ACTIVE
    out = core.cycle(0.0)
    assert out.status.text == "goal 1 active" and len(out.targets) >= 3
    walker = PredictedPerson(7, 2.5, 0.0, -1.2, 0.0, 0.25, 0.1)
    core.planner.people = lambda now_s: [walker]
    out = core.cycle(0.1)
    assert out.guard.stop and out.guard.person_id == 7 and out.guard.part == "base"
    assert out.status.status == ACTIVE
    assert out.status.text == out.guard.text and out.status.text.startswith("hold: ttc ")
    assert out.status.text.endswith("to person 7 (base)")
    np.testing.assert_allclose(out.targets, [[0.0, 0.0, 0.0]], atol=1e-9)  # hold here
    assert out.guard_diagnostics  # the level changed: /diagnostics at once
    assert [q.id for q in out.people] == [7]


def test_a_hold_follows_the_braking_base_then_stays_where_it_came_to_rest():
    """The planner holds (one target: the robot's pose, text "hold: ...") while the base
    brakes from 0.5 m/s at 1 m/s^2 and is then pushed on at 0.04 m/s (the guided person walking
    into the handle): the target follows the base until it is slower than
    HOLD_LATCH_SPEED_MPS, then stays at that pose, so the guidance's virtual torque pulls the
    base back; the next non-hold output is the planner's again and a later hold latches anew."""
    from adaptive_guide.navigation.node_core import HOLD_LATCH_SPEED_MPS

    core, tf, _ = _core()
    state = {"x": 0.0, "hold": True}

    def step(now_s, robot, vel):  # the planner's hold (its _hold_here) or a band of 2 poses
        x = float(robot[0])
        if state["hold"]:
            return StepResult(ACTIVE, "hold: yielding to person 3", np.array([[x, 0.0, 0.0]]),
                              np.zeros(1), None)  # fmt: skip
        band = np.array([[x, 0.0, 0.0], [x + 1.0, 0.0, 0.0]])
        return StepResult(ACTIVE, "goal 1 active", band, np.array([0.0, 2.0]), None)

    core.planner.step = step
    x, v, dt = 0.0, 0.5, 0.1
    latched_at = None
    for k in range(20):
        t = k * dt
        v = max(v - 1.0 * dt, 0.04)  # brakes, then the person's push keeps 0.04 m/s
        x += v * dt
        tf.edges["base_link"] = ("odom", Pose2D(x, 0.0, 0.0))
        core.on_odom(t, Pose2D(x, 0.0, 0.0), (v, 0.0, 0.0))
        out = core.cycle(t)
        (tx,) = out.targets[:, 0]
        if v >= HOLD_LATCH_SPEED_MPS:
            assert tx == pytest.approx(x, abs=1e-9)  # follows the braking base
        else:
            latched_at = x if latched_at is None else latched_at
            assert tx == pytest.approx(latched_at, abs=1e-9)  # stays where it came to rest
    assert latched_at is not None and x - latched_at == pytest.approx(0.04 * 1.5, abs=1e-6)
    state["hold"] = False
    out = core.cycle(2.0)
    np.testing.assert_allclose(out.targets[:, 0], [x, x + 1.0], atol=1e-9)
    state["hold"] = True
    out = core.cycle(2.1)  # a new hold latches at once (the base is slow) at the base's pose
    assert out.targets[0, 0] == pytest.approx(x, abs=1e-9)


def test_the_hold_flag_is_true_only_while_an_active_goal_holds():
    """/obstacle_avoidance/hold: no goal -> false; an active goal with a band -> false; the
    guard's hold (a person walking head-on at the robot) -> true; the goal ended -> false."""
    core, _, _ = _core()
    out = core.cycle(0.0)
    assert out is None or not out.hold  # no goal: the base is idle, not held
    assert core.on_goal(0.0, "map", 0.0, Pose2D(6.0, 0.0, 0.0)).status == ACTIVE
    out = core.cycle(0.1)
    assert len(out.targets) >= 3 and not out.hold
    core.planner.people = lambda now_s: [PredictedPerson(7, 2.5, 0.0, -1.2, 0.0, 0.25, 0.1)]
    out = core.cycle(0.2)
    assert out.guard.stop and out.hold
    core.planner.status = ABORTED
    core.planner.goal = None
    assert not core.cycle(0.3).hold
