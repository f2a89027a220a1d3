"""The proof of concept's pieces without the simulator: its scenario and the planner adapter."""

from __future__ import annotations

import math

import numpy as np

from adaptive_guide.emulator.frames import YawFrame
from adaptive_guide.experiments.config import load_experiment_params
from adaptive_guide.experiments.poc import PlannerTargets, poc_scenario
from adaptive_guide.guidance.history import Pose2D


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
