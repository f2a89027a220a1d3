"""The proof of concept's pieces without the simulator: its scenario; the target source
(nodes/obstacle_avoidance's own core fed as the node feeds it: its targets equal the core's on
the same inputs, the emulator's tf tree as the lookup, the guided person excluded); the lane's
judge with the planner (the base arrives on SUCCEEDED, as in the ROS lane); a kinematic base
following the targets reaches the goal without contact; the aggregation into poc.json."""

from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest
from test_nav_frames import FakeTf

from adaptive_guide.emulator import load_scenario
from adaptive_guide.evaluation.clearance import ClearanceModel
from adaptive_guide.evaluation.judge import ABORTED, REACHED, load_goal_region
from adaptive_guide.experiments.config import load_experiment_params
from adaptive_guide.experiments.lane import FixedTargets, ScanFeed, _verdict, goal_judge
from adaptive_guide.experiments.poc import (
    EmulatorFrames,
    PlannerTargets,
    load_navigation_params,
    poc_scenario,
    summarize_poc,
)
from adaptive_guide.geometry import Pose2D, YawFrame
from adaptive_guide.navigation.costmap import LETHAL
from adaptive_guide.navigation.frames import FrameResolver, TransformUnavailableError
from adaptive_guide.navigation.map_io import map_from_scenario
from adaptive_guide.navigation.node_core import ObstacleAvoidanceCore
from adaptive_guide.navigation.planner import ACTIVE, SUCCEEDED

MOUNTS = {  # the lasers in base_link (planar; the URDF's are similar)
    "front_laser": YawFrame(0.45, 0.27, 0.28, math.pi / 4),
    "rear_laser": YawFrame(-0.45, -0.27, 0.28, -3 * math.pi / 4),
}


class FakeEmu:
    def static_frames(self):
        return dict(MOUNTS)


class FakeScan:
    """An emulator ScanData: in its laser's frame, stamped [s]; no returns unless ``ranges``."""

    def __init__(self, frame_id, stamp_s=0.0, ranges=None, n=540):
        self.frame_id, self.stamp_s = frame_id, stamp_s
        self.angle_min, self.angle_increment = -2.356, 4.712 / n
        self.range_min, self.range_max = 0.05, 30.0
        self.ranges = np.full(n, np.inf, np.float32) if ranges is None else ranges


def _discs_scan(frame_id, stamp_s, base: Pose2D, discs, n=540) -> FakeScan:
    """A scan of ``frame_id`` (base at ``base`` in odom) whose rays hit discs ((x, y, r) in odom
    [m]): the nearest intersection per ray, inf elsewhere."""
    scan = FakeScan(frame_id, stamp_s, n=n)
    m = MOUNTS[frame_id]
    laser = base.compose(Pose2D(m.x, m.y, m.yaw))
    ang = laser.yaw + scan.angle_min + scan.angle_increment * np.arange(n)
    u = np.column_stack((np.cos(ang), np.sin(ang)))
    r = np.full(n, np.inf)
    for cx, cy, rad in discs:
        d = np.array([cx - laser.x, cy - laser.y])
        b = u @ d
        disc = b * b - (d @ d - rad * rad)
        hit = (disc >= 0) & (b - np.sqrt(np.maximum(disc, 0)) > 0)
        r = np.where(hit, np.minimum(r, b - np.sqrt(np.maximum(disc, 0))), r)
    scan.ranges = r.astype(np.float32)
    return scan


def _goal(scn) -> Pose2D:
    return Pose2D(scn.goal.x_m, scn.goal.y_m, scn.goal.yaw_rad)


def test_the_poc_scenario_is_the_corridor_plus_a_crossing_pedestrian():
    p = load_experiment_params()
    scn = poc_scenario(p)
    assert scn.name == "corridor_two_turns"
    ped = scn.pedestrians[-1]
    assert ped.waypoints_m == p.poc.pedestrian_waypoints_m
    # it crosses the third leg of the corridor (between its walls at y = 4.8 and 7.2)
    ys = [w[1] for w in ped.waypoints_m]
    assert min(ys) <= 5.0 and max(ys) >= 7.0 and all(11.0 == w[0] for w in ped.waypoints_m)


def test_emulator_frames_are_the_emulator_nodes_tf_tree():
    """odom -> base_link at a stamp interpolated between the lane's samples (as tf2 between the
    /tf messages), past the newest unavailable; the lasers' static mounts; no map frame, so the
    core's resolver treats map as odom, as in the ROS graph."""
    fr = EmulatorFrames("odom", "base_link", buffer_s=10.0)
    fr.bind(MOUNTS)
    p0, p1 = Pose2D(1.0, 2.0, 0.5), Pose2D(2.0, 2.5, 0.7)
    fr.add_base(1.0, p0)
    fr.add_base(1.1, p1)
    mid = fr("odom", "base_link", 1.075)
    np.testing.assert_allclose(mid, [1.75, 2.375, 0.65], atol=1e-12)
    front = Pose2D(0.45, 0.27, math.pi / 4)
    np.testing.assert_allclose(fr("odom", "front_laser", 1.075), mid.compose(front), atol=1e-12)
    assert fr("odom", "base_link", None) == p1 and fr("odom", "base_link", 1.1) == p1
    assert fr("base_link", "rear_laser", 1.05) == Pose2D(-0.45, -0.27, -3 * math.pi / 4)
    np.testing.assert_allclose(fr("base_link", "odom", None), p1.inverse(), atol=1e-12)
    np.testing.assert_allclose(
        fr("front_laser", "rear_laser", None),
        front.inverse().compose(Pose2D(-0.45, -0.27, -3 * math.pi / 4)),
        atol=1e-12,
    )
    assert fr("map", "map", 1.0) == Pose2D()
    for target, source, stamp in (
        ("odom", "base_link", 1.2),  # past the newest (tf2: extrapolation into the future)
        ("odom", "base_link", 0.9),  # before the oldest
        ("map", "base_link", 1.1),  # no localisation
        ("odom", "camera", None),  # not a frame of the robot
    ):
        with pytest.raises(TransformUnavailableError):
            fr(target, source, stamp)
    res = FrameResolver(fr, "odom", "base_link", map_equals_odom_fallback=True)
    np.testing.assert_allclose(res.resolve("map", "front_laser", 1.075), mid.compose(front))
    assert res.resolve("map", "base_link", 1.5) == p1  # stamped failed: the latest


def _drive(src: PlannerTargets, core: ObstacleAvoidanceCore, tf: FakeTf, n_ticks: int):
    """Feed the source (as the lane does) and a reference core (as nodes/obstacle_avoidance
    calls it, over a fake tf) the same /odom, scans and /human_pose of a base driving east at
    0.4 m/s past a box, with the person walking beside it (1.5 m to its left, where the base's
    past path does not put them); yield both cycles' outputs."""
    params = core.p
    box = (3.0, 0.6, 0.15)  # a round obstacle beside the path (x, y, r) [m]
    dt, period = 0.01, 1.0 / params.controller_frequency_hz
    next_s = -math.inf
    for k in range(n_ticks):
        t = 1.0 + k * dt
        base = Pose2D(0.4 * (t - 1.0), 0.0, 0.0)
        twist = (0.4, 0.0, 0.0)
        tf.edges["base_link"] = ("odom", base)
        src.on_odom(t, base, twist)
        core.on_odom(t, base, twist)
        if k == 0:
            r = core.on_goal(t, "odom", t, src.goal())
            assert r.status == ACTIVE, r.text
        if k % 4 == 0:  # 25 Hz per laser, stamped at the tick
            legs = [(base.x + 0.3, 1.4, 0.06), (base.x + 0.3, 1.6, 0.06)]
            for name in MOUNTS:
                s = _discs_scan(name, t, base, [box, *legs])
                src.on_scan(t, s)
                core.on_scan(
                    t, name, t, t, s.ranges, s.angle_min, s.angle_increment, s.range_min,
                    s.range_max,
                )  # fmt: skip
            src.on_human(t, t, (0.3, 1.5), "base_link")  # the tracker's Σ_H in base_link
            core.on_human(t, "base_link", t, 0.3, 1.5)
        mine = src.update(t)
        if t + 1e-9 >= next_s:  # the node's timer
            next_s = t + period
            yield mine, core.cycle(t)
        else:
            assert mine is None


def test_planner_targets_are_the_node_cores_targets_for_the_same_inputs():
    scn = load_scenario("open_lab")
    params = load_navigation_params()
    src = PlannerTargets(scn, _goal(scn), params)
    src.bind(FakeEmu())
    edges = {n: ("base_link", Pose2D(m.x, m.y, m.yaw)) for n, m in MOUNTS.items()}
    tf = FakeTf({"base_link": ("odom", Pose2D()), **edges})
    core = ObstacleAvoidanceCore(params, tf, 0.0)
    core.on_map(map_from_scenario(scn))
    n = 0
    for mine, ref in _drive(src, core, tf, 400):
        assert ref is not None and ref.targets is not None and len(ref.targets) > 3
        assert mine is not None and len(mine) == len(ref.targets)
        assert np.array_equal(np.array(mine), ref.targets)  # the same band, to the bit
        assert src.status == ref.status.status == ACTIVE and src.text == ref.status.text
        n += 1
    assert n == 40 and src.cycles == 40
    assert mine[-1].x > 3.0 and mine[-1].y > 1.0  # the band leads on towards the goal (10, 2)
    assert np.array_equal(src.core.planner.costmap.cost, core.planner.costmap.cost)
    assert src.core.planner.costmap.cost.max() == LETHAL  # the box is marked in both
    assert not src.aborted and not src.succeeded
    assert src.log.warnings == ["no tf map -> odom: treating them as one frame"]


def _person_marked(human: bool) -> tuple[bool, PlannerTargets]:
    """A person standing 1.5 m to the left of the still base (as after a sharp turn: not where
    the base's past path puts the handle or the person): are their legs lethal in the costmap
    after one cycle, with (``human``) or without the tracker's /human_pose there?"""
    scn = load_scenario("open_lab")
    src = PlannerTargets(scn, _goal(scn))
    src.bind(FakeEmu())
    base, t = Pose2D(0.0, 0.0, 0.0), 2.0
    src.on_odom(t, base, (0.0, 0.0, 0.0))
    legs = [(0.3, 1.4, 0.06), (0.3, 1.6, 0.06)]
    src.on_scan(t, _discs_scan("front_laser", t, base, legs))
    if human:
        src.on_human(t, t, (0.3, 1.5), "base_link")
    assert src.update(t) is not None
    cm = src.core.planner.costmap
    g = np.mgrid[-0.1:0.1:0.025, -0.1:0.1:0.025].reshape(2, -1).T  # around each leg [m]
    cells = cm.world_to_cell(np.vstack([g + leg[:2] for leg in legs]))
    return bool(np.any(cm.cost[cells[:, 1], cells[:, 0]] == LETHAL)), src


def test_the_guided_person_is_not_an_obstacle():
    marked, _ = _person_marked(human=False)
    assert marked  # without /human_pose the legs beside the base are an obstacle
    marked, src = _person_marked(human=True)
    assert not marked, "the guided person (Σ_H) was marked"
    assert src.core.planner.human is not None


def test_the_lane_gives_the_tracked_person_to_the_target_source():
    """ScanFeed: the tracker's Σ_H (base_link, the scan's stamp) to adaptive_pulling's step and
    to the target source (obstacle_avoidance's /human_pose), received now."""
    calls = []
    tracker = SimpleNamespace(process_scan=lambda *a, **k: SimpleNamespace(person_xy=(-1.1, 0.1)))
    steps = SimpleNamespace(
        base_frame="base_link", ap=SimpleNamespace(on_human=lambda *a: calls.append(("ap", a)))
    )
    source = SimpleNamespace(on_human=lambda *a: calls.append(("oa", a)))
    feed = ScanFeed(tracker, {"rear_laser": Pose2D(-0.45, -0.27, 0.0)}, merge_scans=False)
    feed.feed([FakeScan("rear_laser", stamp_s=4.987)], steps, source, 4.99)
    assert calls == [
        ("ap", (4.987, 4.987, (-1.1, 0.1), "base_link")),
        ("oa", (4.99, 4.987, (-1.1, 0.1), "base_link")),
    ]


class _Emu:
    def __init__(self, base_xy, person_xy):
        self.base_xy, self.person_xy = base_xy, person_xy

    def base_pose(self):
        return (*self.base_xy, 0.0)

    def human_pose(self):
        return (*self.person_xy, 0.0)


def test_with_the_planner_the_run_ends_when_it_reports_succeeded():
    """As the ROS lane with the planner node (bringup/running.py: GoalJudge(goal, the bringup
    region, base_from_planner)): the base has arrived on SUCCEEDED, wherever the planner's own
    tolerance left it; the person must be in the region all the same."""
    scn = poc_scenario(load_experiment_params())
    src = PlannerTargets(scn, _goal(scn))
    g = src.goal()
    judge = goal_judge(src, load_goal_region("bringup"))
    assert judge.base_from_planner and judge.goal_xy == (g.x, g.y)
    near = _Emu((g.x - 0.19, g.y), (g.x - 1.3, g.y))  # 0.19 m: within xy_goal_tolerance_m 0.2
    src.status = ACTIVE
    assert _verdict(judge, 10.0, near, src) is None  # at the goal, but no SUCCEEDED yet
    src.status = SUCCEEDED
    assert src.succeeded and not src.aborted
    far_person = _Emu((g.x - 0.19, g.y), (g.x - 1.7, g.y))  # radius_person_m 1.6
    assert _verdict(judge, 10.1, far_person, src) is None
    assert _verdict(judge, 10.2, near, src) == REACHED
    assert judge.verdict.t_s == 10.2 and judge.base_arrived_s == 10.1
    # ABORTED ends the run at once
    src.status = 4
    assert src.aborted and _verdict(goal_judge(src, judge.region), 3.0, near, src) == ABORTED


def test_fixed_targets_end_by_the_distance_as_before():
    """The validation study (no planner): the base within validation_radius_base_m (0.15 m) of
    the last target; never aborted, never succeeded."""
    targets = FixedTargets([Pose2D(0.0, 0.0, 0.0), Pose2D(4.0, 0.0, 0.0)])
    assert not (targets.uses_planner or targets.aborted or targets.succeeded)
    judge = goal_judge(targets, load_goal_region("validation"))
    assert not judge.base_from_planner and judge.region.radius_base_m == 0.15
    assert _verdict(judge, 1.0, _Emu((3.84, 0.0), (2.6, 0.0)), targets) is None
    assert _verdict(judge, 1.1, _Emu((3.86, 0.0), (2.6, 0.0)), targets) == REACHED
    assert targets.update(0.0) == targets.targets and targets.update(0.01) is None


def test_planner_targets_lead_from_the_start_along_the_corridor():
    p = load_experiment_params()
    scn = poc_scenario(p)
    src = PlannerTargets(scn, _goal(scn))
    src.bind(FakeEmu())
    src.on_odom(0.0, Pose2D(0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    for name in MOUNTS:
        src.on_scan(0.0, FakeScan(name))
    out = src.update(0.0)
    assert out, src.text
    xy = np.array([(t.x, t.y) for t in out])
    assert xy[-1, 0] > 1.0 and np.all(np.abs(xy[:, 1]) < 1.2)  # east, inside the corridor
    assert src.status == ACTIVE and not src.aborted
    assert src.update(0.01) is None  # the next cycle is 1 / controller_frequency_hz on
    cm = src.costmap()
    assert cm is not None and cm[0].ndim == 2 and cm[2] > 0


def test_a_base_following_the_planner_targets_reaches_the_goal_without_contact():
    """Algorithm 1's lines 1-6 on the planner's targets (the first one D1 = 1 m away) drive a
    kinematic base at 0.5 m/s (its /odom twist the same): it arrives within the planner's goal
    tolerance (SUCCEEDED) in about the path's length / speed, and its footprint never touches
    the corridor's walls or boxes (static map only: the scans are empty)."""
    p = load_experiment_params()
    scn = replace(poc_scenario(p), pedestrians=[])
    goal = _goal(scn)
    src = PlannerTargets(scn, goal)
    src.bind(FakeEmu())
    clearance = ClearanceModel(scn)
    base, targets, dt, t = Pose2D(scn.start.x_m, scn.start.y_m, scn.start.yaw_rad), None, 0.1, 0.0
    min_clear, path_m, twist = math.inf, 0.0, (0.0, 0.0, 0.0)
    while t < 90.0 and not src.succeeded:
        src.on_odom(t, base, twist)
        targets = src.update(t) or targets
        assert targets and not src.aborted, src.text
        tg = next(
            (q for q in targets if math.hypot(q.x - base.x, q.y - base.y) >= 1.0), targets[-1]
        )
        d = math.hypot(tg.x - base.x, tg.y - base.y)
        twist = (0.0, 0.0, 0.0)
        if d > 1e-9:
            yaw = math.atan2(tg.y - base.y, tg.x - base.x)
            step = min(d, 0.5 * dt)
            twist = (step / dt, 0.0, 0.0)  # along its heading (the yaw jumps: no wz)
            base = Pose2D(base.x + step * math.cos(yaw), base.y + step * math.sin(yaw), yaw)
            path_m += step
        min_clear = min(min_clear, clearance.evaluate(tuple(base)).base_m)
        t += dt
    assert src.status == SUCCEEDED, src.text
    assert math.hypot(base.x - goal.x, base.y - goal.y) <= src.core.p.xy_goal_tolerance_m + 1e-9
    straight = math.hypot(goal.x - scn.start.x_m, goal.y - scn.start.y_m)
    assert straight < path_m < 1.3 * straight  # around two corners (measured 1.17x), no detour
    assert min_clear > 0.1  # the base never came near an obstacle (measured 0.29 m)


def test_poc_summary_counts_reached_and_collisions():
    p = load_experiment_params()
    reports = [
        {"subject": 1, "reached": True, "collisions": 0, "min_clearance_m": 0.30},
        {"subject": 2, "reached": False, "collisions": 2, "min_clearance_m": -0.01},
        {"subject": 3, "reached": True, "collisions": 1, "min_clearance_m": float("nan")},
    ]
    s = summarize_poc(reports[:2] + [dict(reports[2], min_clearance_m=0.12)], p, 12.5)
    assert (s["subjects"], s["reached"], s["collisions_total"]) == (3, 2, 3)
    assert s["zero_collisions_every_subject"] is False and s["min_clearance_m"] == -0.01
    assert s["wall_time_s"] == 12.5 and s["scenario"] == p.poc.scenario
    assert s["pedestrian"]["waypoints_m"] == p.poc.pedestrian_waypoints_m
    clean = summarize_poc([reports[0], dict(reports[0], subject=4)], p, 1.0)
    assert clean["zero_collisions_every_subject"] is True and clean["collisions_total"] == 0
    assert summarize_poc([reports[2]], p, 0.0)["trials"][0]["min_clearance_m"] is None  # NaN
    assert summarize_poc([], p, 0.0)["min_clearance_m"] is None


def test_poc_summary_and_report_sum_contacts_by_part_people_clearance_and_holds():
    from adaptive_guide.experiments.report import poc_section

    p = load_experiment_params()
    a = {"subject": 1, "reached": True, "collisions": 2, "min_clearance_m": -0.1,
         "contacts_by_part": {"base": 2, "arm": 1, "person": 0}, "contacts_unavoidable": 1,
         "contacts_avoidable": 2, "people_min_clearance_m": -0.1, "holds": 2,
         "hold_time_s": 3.5, "duration_s": 40.0}  # fmt: skip
    b = dict(a, subject=2, contacts_by_part={"base": 0, "arm": 0, "person": 1},
             contacts_unavoidable=0, contacts_avoidable=1, people_min_clearance_m=0.35,
             holds=1, hold_time_s=1.25)  # fmt: skip
    c = dict(a, subject=3, contacts_by_part={"base": 0, "arm": 0, "person": 0},
             contacts_unavoidable=0, contacts_avoidable=0, people_min_clearance_m=None,
             holds=0, hold_time_s=0.0)  # fmt: skip
    s = summarize_poc([a, b, c], p, 1.0)
    assert s["contacts_by_part"] == {"base": 2, "arm": 1, "person": 1}
    assert (s["contacts_unavoidable"], s["contacts_avoidable"]) == (1, 3)
    assert s["people_min_clearance_m"] == -0.1
    assert s["holds"] == 3 and s["hold_time_s"] == pytest.approx(4.75)
    text = "\n".join(poc_section(s))
    assert "base / arm / person (unavoidable): 2 / 1 / 1 (1); avoidable: 3" in text
    assert "pedestrian's body (base, arm or person): -0.100 m" in text
    assert "holds for people: 3, 4.8 s in total" in text
    assert "| 2 | True | 2 | 0 / 0 / 1 (0) |" in text  # subject 2's row
    # trials without a pedestrian: no people clearance
    assert summarize_poc([c], p, 1.0)["people_min_clearance_m"] is None
