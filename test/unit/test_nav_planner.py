"""The move_base-like planner core: goal validation (ABORTED with the reason), ACTIVE ->
SUCCEEDED within the goal tolerance, replanning when the path becomes blocked, ABORTED after
the patience in a blocked corridor, the guided person is not an obstacle, moving people are
tracked at constant velocity and not marked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import LETHAL
from adaptive_guide.navigation.map_io import corridor_two_turns_map, map_from_geometry
from adaptive_guide.navigation.people import PeopleTracker
from adaptive_guide.navigation.planner import (
    ABORTED,
    ACTIVE,
    SUCCEEDED,
    NavigationParams,
    NavigationPlanner,
)


def _planner(**kw) -> NavigationPlanner:
    p = NavigationPlanner(NavigationParams(**kw))
    p.set_map(corridor_two_turns_map())
    return p


def _wall_scan(p: NavigationPlanner, stamp: float, sensor, wall_x: float, y0: float, y1: float):
    """A scan whose rays hit a wall across the corridor at x = wall_x (y0..y1)."""
    ys = np.linspace(y0, y1, 60)
    ang = np.arctan2(ys - sensor[1], wall_x - sensor[0])
    r = np.hypot(wall_x - sensor[0], ys - sensor[1])
    order = np.argsort(ang)
    ang, r = ang[order], r[order]
    inc = (ang[-1] - ang[0]) / (len(ang) - 1)
    # resample on a regular fan
    grid = ang[0] + inc * np.arange(len(ang))
    p.add_scan(stamp, (sensor[0], sensor[1], 0.0), np.interp(grid, ang, r), ang[0], inc, 0.05, 20.0)


@pytest.mark.parametrize(
    "goal, frame_error, words",
    [
        ((14.0, 6.0, 0.0), "unknown frame 'foo'", "unknown frame"),
        ((4.0, 0.85, 0.0), None, "inside an obstacle"),
        ((4.0, 0.45, 0.0), None, "closer to an obstacle"),
        ((40.0, 6.0, 0.0), None, "off the map"),
        ((math.nan, 6.0, 0.0), None, "non-finite"),
    ],
)
def test_bad_goals_abort_with_the_reason(goal, frame_error, words):
    p = _planner()
    status, text = p.set_goal(0.0, *goal, frame_error=frame_error)
    assert status == ABORTED and words in text
    r = p.step(0.1, np.zeros(3), np.zeros(3))
    assert r.status == ABORTED and len(r.targets) == 0


def test_active_then_succeeded_within_tolerance():
    p = _planner(xy_goal_tolerance_m=0.2)
    assert p.set_goal(0.0, 3.0, 0.0, 0.0)[0] == ACTIVE
    r = p.step(0.0, np.zeros(3), np.zeros(3))
    assert r.status == ACTIVE and r.global_plan is not None and len(r.targets) >= 3
    assert np.linalg.norm(r.global_plan[-1, :2] - [3.0, 0.0]) < 1e-9
    r = p.step(0.1, np.array([2.75, 0.0, 0.0]), np.zeros(3))
    assert r.status == ACTIVE  # 0.25 m off
    r = p.step(0.2, np.array([2.85, 0.05, 0.0]), np.zeros(3))
    assert r.status == SUCCEEDED and "reached" in r.text and len(r.targets) == 0


def test_replans_around_a_new_obstacle_and_aborts_when_the_corridor_is_blocked():
    p = _planner(planner_frequency_hz=0.0, planner_patience_s=1.0)
    assert p.set_goal(0.0, 6.0, 0.0, 0.0)[0] == ACTIVE
    robot = np.zeros(3)
    r = p.step(0.0, robot, np.zeros(3))
    assert r.global_plan is not None
    assert np.abs(r.global_plan[:, 1]).max() < 0.5  # straight along the corridor
    # a standing obstacle on the path (a wall piece from y = -0.1 to 0.6 at x = 2.0): replan
    for k in range(3):
        _wall_scan(p, 0.1 + 0.01 * k, (0.3, 0.0), 2.0, -0.1, 0.6)
    r = p.step(0.1, robot, np.zeros(3))
    assert r.global_plan is not None, "blocked path not replanned"
    at = r.global_plan[np.argmin(np.abs(r.global_plan[:, 0] - 2.0))]
    assert at[1] < -0.1 - p.fp.half_width_m
    assert r.status == ACTIVE
    # the rest of the corridor closes (wall piece from y = -1.2 to 1.2): no path
    for k in range(3):
        _wall_scan(p, 0.2 + 0.01 * k, (0.3, 0.0), 2.0, -1.2, 1.2)
    r = p.step(0.2, robot, np.zeros(3))
    assert r.status == ACTIVE and "replanning" in r.text and len(r.targets) == 0
    r = p.step(0.8, robot, np.zeros(3))
    assert r.status == ACTIVE
    r = p.step(1.3, robot, np.zeros(3))
    assert r.status == ABORTED and "no path" in r.text


def test_the_guided_person_behind_the_handle_is_not_an_obstacle():
    walls = [(-4, -4, 8, -4, 0.1), (8, -4, 8, 4, 0.1), (8, 4, -4, 4, 0.1), (-4, 4, -4, -4, 0.1)]
    p = NavigationPlanner()
    p.set_map(map_from_geometry(walls, []))
    # the rear laser sees the person's legs ~1.2 m behind base_link and a real obstacle at 2.5 m
    sensor = (-0.45, -0.28, math.pi)
    pts = np.array([[-1.2, 0.1], [-1.2, -0.1], [-2.5, 1.5]])
    ang = np.arctan2(pts[:, 1] - sensor[1], pts[:, 0] - sensor[0]) - sensor[2]
    ang = (ang + math.pi) % (2 * math.pi) - math.pi
    order = np.argsort(ang)
    inc = 0.002
    a0 = ang[order][0]
    n = int((ang[order][-1] - a0) / inc) + 2
    ranges = np.full(n, np.inf)
    for i in order:
        ranges[int(round((ang[i] - a0) / inc))] = np.hypot(*(pts[i] - sensor[:2]))
    p.add_scan(0.0, sensor, ranges, a0, inc, 0.05, 20.0)
    p.step(0.0, np.zeros(3), np.zeros(3))
    cm = p.costmap
    assert cm.cost_at(np.array([[-1.2, 0.1], [-1.2, -0.1]])).max() < LETHAL
    assert cm.cost_at(np.array([[-2.5, 1.5]]))[0] == LETHAL


def test_tracker_estimates_a_walking_pedestrian():
    tr = PeopleTracker()
    # two legs (r 5.5 cm, 0.2 m apart) seen from the -x side: arcs of points, 5 mm noise
    legs = np.array([[0.0, 0.1], [0.0, -0.1]])
    arc = np.linspace(0.6 * math.pi, 1.4 * math.pi, 8)
    rng = np.random.default_rng(0)
    for k in range(10):
        t = 0.1 * k
        pts = np.vstack(
            [
                leg
                + [1.0 * t, 0.0]
                + 0.055 * np.column_stack([np.cos(arc), np.sin(arc)])
                + rng.normal(0, 0.005, (8, 2))
                for leg in legs
            ]
        )
        moving = tr.update(pts, t, np.array([-3.0, 0.0]))
    assert moving.all()
    (o,) = tr.people(0.9)
    assert o.vx == pytest.approx(1.0, abs=0.15) and abs(o.vy) < 0.15
    assert o.x == pytest.approx(0.9, abs=0.1)
    # a wall-sized cluster is not a pedestrian
    wall = np.column_stack([np.linspace(0, 3, 60), np.full(60, 2.0)])
    assert not tr.update(wall, 1.0).any()


def test_a_failing_periodic_replan_keeps_a_clear_path():
    p = _planner(planner_frequency_hz=10.0, planner_patience_s=0.5)
    assert p.set_goal(0.0, 6.0, 0.0, 0.0)[0] == ACTIVE
    r = p.step(0.0, np.zeros(3), np.zeros(3))
    assert r.global_plan is not None
    from adaptive_guide.navigation.global_planner import NoPathError

    def fail(robot):
        raise NoPathError("test: planner failure")

    p._plan_global = fail
    for k in range(1, 12):  # 1.1 s of failing replans, the path itself stays clear
        r = p.step(0.1 * k, np.zeros(3), np.zeros(3))
        assert r.status == ACTIVE and len(r.targets) >= 3
