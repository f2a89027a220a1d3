"""The proof of concept's pieces without the simulator: its scenario, the planner adapter (a
kinematic base following its X_B_targets reaches the goal without touching the corridor) and
the aggregation into poc.json."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from adaptive_guide.evaluation.clearance import ClearanceModel
from adaptive_guide.experiments.config import load_experiment_params
from adaptive_guide.experiments.poc import PlannerTargets, poc_scenario, summarize_poc
from adaptive_guide.geometry import Pose2D, YawFrame
from adaptive_guide.navigation.planner import SUCCEEDED


class FakeEmu:
    def static_frames(self):
        return {
            "front_laser": YawFrame(0.45, 0.27, 0.28, math.pi / 4),
            "rear_laser": YawFrame(-0.45, -0.27, 0.28, -3 * math.pi / 4),
        }


class FakeScan:
    def __init__(self, frame_id, n=540):
        self.frame_id = frame_id
        self.angle_min, self.angle_increment = -2.356, 4.712 / n
        self.range_min, self.range_max = 0.05, 30.0
        self.ranges = np.full(n, np.inf, dtype=np.float32)


def test_the_poc_scenario_is_the_corridor_plus_a_crossing_pedestrian():
    p = load_experiment_params()
    scn = poc_scenario(p)
    assert scn.name == "corridor_two_turns"
    ped = scn.pedestrians[-1]
    assert ped.waypoints_m == p.poc.pedestrian_waypoints_m
    # it crosses the third leg of the corridor (between its walls at y = 4.8 and 7.2)
    ys = [w[1] for w in ped.waypoints_m]
    assert min(ys) <= 5.0 and max(ys) >= 7.0 and all(11.0 == w[0] for w in ped.waypoints_m)


def test_planner_targets_lead_from_the_start_along_the_corridor():
    p = load_experiment_params()
    scn = poc_scenario(p)
    goal = Pose2D(scn.goal.x_m, scn.goal.y_m, scn.goal.yaw_rad)
    src = PlannerTargets(scn, goal)
    src.bind(FakeEmu())
    base = Pose2D(0.0, 0.0, 0.0)
    out = src.update(0.0, base, [FakeScan("front_laser"), FakeScan("rear_laser")])
    assert out, src.text
    xy = np.array([(t.x, t.y) for t in out])
    assert xy[-1, 0] > 1.0 and np.all(np.abs(xy[:, 1]) < 1.2)  # east, inside the corridor
    assert not src.aborted
    assert src.update(0.01, base, []) is None  # the next cycle is 1 / controller_frequency_hz on
    cm = src.costmap()
    assert cm is not None and cm[0].ndim == 2 and cm[2] > 0


def test_a_base_following_the_planner_targets_reaches_the_goal_without_contact():
    """Algorithm 1's lines 1-6 on the planner's targets (the first one D1 = 1 m away) drive a
    kinematic base at 0.5 m/s: it arrives within the planner's goal tolerance (SUCCEEDED) in
    about the path's length / speed, and its footprint never touches the corridor's walls or
    boxes (static map only: the scans are empty)."""
    p = load_experiment_params()
    scn = replace(poc_scenario(p), pedestrians=[])
    goal = Pose2D(scn.goal.x_m, scn.goal.y_m, scn.goal.yaw_rad)
    src = PlannerTargets(scn, goal)
    src.bind(FakeEmu())
    clearance = ClearanceModel(scn)
    base, targets, dt, t = Pose2D(scn.start.x_m, scn.start.y_m, scn.start.yaw_rad), None, 0.1, 0.0
    min_clear, path_m = math.inf, 0.0
    while t < 90.0 and src.status != SUCCEEDED:
        targets = src.update(t, base, []) or targets
        assert targets and not src.aborted, src.text
        tg = next(
            (q for q in targets if math.hypot(q.x - base.x, q.y - base.y) >= 1.0), targets[-1]
        )
        d = math.hypot(tg.x - base.x, tg.y - base.y)
        if d > 1e-9:
            yaw = math.atan2(tg.y - base.y, tg.x - base.x)
            step = min(d, 0.5 * dt)
            base = Pose2D(base.x + step * math.cos(yaw), base.y + step * math.sin(yaw), yaw)
            path_m += step
        min_clear = min(min_clear, clearance.evaluate(t, tuple(base)).base_m)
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
