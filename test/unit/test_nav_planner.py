"""The move_base-like planner core: goal validation (ABORTED with the reason), ACTIVE ->
SUCCEEDED within the goal tolerance, replanning when the path becomes blocked, ABORTED after
the patience in a blocked corridor, the guided person is not an obstacle, moving people are
tracked at constant velocity and not marked. People (issue 11): the planner yields ("hold:
yielding to person <id>") to a head-on pedestrian in a 2.4 m corridor and goes on when he
turns away; a pedestrian standing in the corridor becomes static after the patience time and
is planned around (the goal is reached); the guided person is never listed; the TTC guard's
stop is a hold with its text."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import LETHAL, CostmapParams
from adaptive_guide.navigation.map_io import corridor_two_turns_map, map_from_geometry
from adaptive_guide.navigation.people import PeopleTracker
from adaptive_guide.navigation.planner import (
    ABORTED,
    ACTIVE,
    CELLS_HOLD_MAX_S,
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
    # after the patience the recovery clears the marks once; the wall, still there, is seen
    # again by the next scans, and after another patience the goal is aborted
    r = p.step(1.3, robot, np.zeros(3))
    assert r.status == ACTIVE and "recovery" in r.text and len(r.targets) == 0
    for t in (1.4, 1.9, 2.25):
        _wall_scan(p, t, (0.3, 0.0), 2.0, -1.2, 1.2)
        r = p.step(t, robot, np.zeros(3))
        assert r.status == ACTIVE and len(r.targets) == 0, (t, r.text)
    _wall_scan(p, 2.4, (0.3, 0.0), 2.0, -1.2, 1.2)
    r = p.step(2.4, robot, np.zeros(3))
    assert r.status == ABORTED and "no path" in r.text


def test_stale_marks_that_close_the_way_are_cleared_once_before_an_abort():
    """A wall marked once across the corridor and never seen again (no ray passes there any
    more: marks without expiry): without the recovery the goal is aborted after the
    patience; with it the marks are cleared, a path is found, and the goal stays ACTIVE."""
    for recovery in (False, True):
        p = _planner(
            planner_frequency_hz=0.0, planner_patience_s=1.0, clear_marks_recovery=recovery,
            costmap=CostmapParams(obstacle_persistence_s=0.0),
        )  # fmt: skip
        robot = np.zeros(3)
        assert p.set_goal(0.0, 6.0, 0.0, 0.0)[0] == ACTIVE
        _wall_scan(p, 0.0, (0.3, 0.0), 2.0, -1.2, 1.2)
        r = p.step(0.1, robot, np.zeros(3))
        assert r.status == ACTIVE and len(r.targets) == 0
        r = p.step(1.2, robot, np.zeros(3))
        if not recovery:
            assert r.status == ABORTED and "no path" in r.text
            continue
        assert r.status == ACTIVE and "recovery" in r.text
        r = p.step(1.3, robot, np.zeros(3))
        assert r.status == ACTIVE and r.global_plan is not None and len(r.targets) >= 3
        assert r.global_plan[:, 0].max() > 5.5  # through where the marks were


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


# ---------------------------------------------------------------------- people (issue 11)
LEG_R = 0.055  # [m]
CYCLE_S = 0.1


def _corridor_map(width_m: float):
    h = width_m / 2
    walls = [(-4, -h, 14, -h, 0.1), (-4, h, 14, h, 0.1), (-4, -h, -4, h, 0.1), (14, -h, 14, h, 0.1)]
    return map_from_geometry(walls, [])


def _legs_scan(p: NavigationPlanner, stamp: float, sensor, people_xy):
    """A 360 deg scan (0.5 deg) from ``sensor`` (x, y) that sees only the legs (two discs of
    LEG_R, 0.2 m apart across y) of the people at ``people_xy``; other rays return nothing."""
    ang = -math.pi + np.radians(0.5) * np.arange(720)
    u = np.column_stack([np.cos(ang), np.sin(ang)])
    ranges = np.full(len(ang), np.inf)
    for x, y in people_xy:
        for c in ((x, y + 0.1), (x, y - 0.1)):
            d = np.asarray(c) - sensor[:2]
            b = u @ d
            disc = b * b - (d @ d - LEG_R**2)
            hit = (disc >= 0) & (b > 0)
            r = np.where(hit, b - np.sqrt(np.maximum(disc, 0)), np.inf)
            ranges = np.minimum(ranges, r)
    p.add_scan(stamp, (sensor[0], sensor[1], 0.0), ranges, ang[0], np.radians(0.5), 0.05, 20.0)


def _drive(p: NavigationPlanner, people_at, t_end: float, robot=None):
    """Closed loop: each cycle a scan of the people (``people_at(t)`` -> [(x, y)]), a step,
    and the robot moves to the band's pose at t + CYCLE_S (a hold: it stays). Returns the log
    [(t, robot (3,), StepResult)]."""
    robot = np.zeros(3) if robot is None else robot
    vel = np.zeros(3)
    log = []
    for k in range(int(round(t_end / CYCLE_S))):
        t = k * CYCLE_S
        _legs_scan(p, t, robot, people_at(t))
        r = p.step(t, robot, vel)
        log.append((t, robot.copy(), r))
        if r.status != ACTIVE:
            break
        if len(r.targets) > 1:
            new = np.array(
                [np.interp(CYCLE_S, r.target_times_s, r.targets[:, i]) for i in range(3)]
            )
        else:
            new = robot.copy()
        vel, robot = (new - robot) / CYCLE_S, new
    return log


def test_yields_to_a_head_on_pedestrian_in_a_narrow_corridor_and_goes_on_after():
    p = NavigationPlanner(NavigationParams())
    p.set_map(_corridor_map(2.4))
    assert p.set_goal(0.0, 10.0, 0.0, 0.0)[0] == ACTIVE

    def ped(t):  # walks towards the robot at 0.9 m/s, turns at t = 4.5 s and walks away
        x = 7.0 - 0.9 * min(t, 4.5) + 1.2 * max(t - 4.5, 0.0)
        return [(x, 0.1)]

    log = _drive(p, ped, 9.0)
    texts = [r.text for _, _, r in log]
    held = [i for i, s in enumerate(texts) if s.startswith("hold: yielding to person")]
    assert held, texts
    assert all(log[i][2].status == ACTIVE for i in held)
    for i in held:  # a hold: the only target is the robot's pose
        assert len(log[i][2].targets) == 1
        assert np.allclose(log[i][2].targets[0], log[i][1])
    # the robot stopped short of the pedestrian and went on once he had turned away
    x_held = log[held[0]][1][0]
    assert ped(log[held[0]][0])[0][0] - x_held > 2.0
    resumed = [i for i in range(held[-1] + 1, len(log)) if not texts[i].startswith("hold: ")]
    assert resumed and len(log[resumed[0]][2].targets) > 1
    assert log[-1][1][0] > x_held + 1.0  # and moved on
    # never closer than 1 m (base centre to the pedestrian)
    assert min(math.hypot(ped(t)[0][0] - r[0], 0.1 - r[1]) for t, r, _ in log) > 1.0


def test_a_pedestrian_standing_in_a_corridor_becomes_an_obstacle_planned_around():
    p = NavigationPlanner(NavigationParams(people_patience_s=3.0))
    p.set_map(_corridor_map(2.4))
    assert p.set_goal(0.0, 7.0, 0.0, 0.0)[0] == ACTIVE
    stand = (3.0, 0.4)  # no room to sidestep him while he is predicted: wait, then go around

    def ped(t):  # walks in from x = 5 at 0.8 m/s and stops at x = 3 (t = 2.5 s)
        return [(max(5.0 - 0.8 * t, stand[0]), stand[1])]

    log = _drive(p, ped, 30.0)
    texts = [r.text for _, _, r in log]
    assert log[-1][2].status == SUCCEEDED, (texts[-5:], log[-1][1])
    (q,) = p.people(log[-1][0])
    # measured: the band waited short of him (x 1.2 m) until he was static at 6.2 s, then the
    # path went around him; the goal at 18.5 s
    assert q.static
    gap = min(math.hypot(r[0] - ped(t)[0][0], r[1] - stand[1]) for t, r, _ in log)
    assert gap >= 0.34 + 0.22 + 0.15, gap  # base half width + body + a margin
    # the robot passed him: its path went below him, the base never touched his legs
    xs = np.array([r[0] for _, r, _ in log])
    ys = np.array([r[1] for _, r, _ in log])
    at = np.argmin(np.abs(xs - stand[0]))
    assert ys[at] < stand[1] - 0.5
    cm = p.costmap
    assert cm.cost_at(np.array([[stand[0], stand[1] + 0.1]]))[0] == LETHAL  # marked: static


def test_the_guided_person_is_never_listed_among_the_people():
    p = NavigationPlanner(NavigationParams())
    p.set_map(_corridor_map(4.0))
    robot = np.zeros(3)
    for k in range(8):  # a stranger at (3, 1) and someone at (-3, 1) before Σ_H is known
        t = k * CYCLE_S
        _legs_scan(p, t, robot, [(3.0, 1.0), (-3.0, 1.0)])
        p.step(t, robot, np.zeros(3))
    assert len(p.people(0.7)) == 2
    # Σ_H arrives there (/human_pose): that track is no longer listed, its points not tracked
    for k in range(8, 16):
        t = k * CYCLE_S
        p.set_human_position(t, -3.0, 1.05)
        _legs_scan(p, t, robot, [(3.0, 1.0), (-3.0, 1.0)])
        p.step(t, robot, np.zeros(3))
        (q,) = p.people(t)
        assert math.hypot(q.x - 3.0, q.y - 1.0) < 0.1


def test_the_ttc_guard_holds_on_a_pedestrian_rushing_at_the_base():
    p = NavigationPlanner(NavigationParams())
    p.set_map(_corridor_map(4.0))
    assert p.set_goal(0.0, 10.0, 0.0, 0.0)[0] == ACTIVE
    robot, vel = np.zeros(3), np.array([0.5, 0.0, 0.0])
    texts = []
    for k in range(10):  # 1.5 m/s towards the base from 4.5 m, 0.1 m off its line
        t = k * CYCLE_S
        _legs_scan(p, t, robot, [(4.5 - 1.5 * t, 0.1)])
        r = p.step(t, robot, vel)
        texts.append(r.text)
    d = p.guard_decision
    assert d.stop and d.part == "base" and d.ttc_s < 1.5, d
    assert texts[-1] == d.text and d.text.startswith("hold: ttc ")
    assert r.status == ACTIVE and len(r.targets) == 1


def test_a_person_standing_in_the_way_is_waited_for_not_aborted():
    p = NavigationPlanner(NavigationParams(planner_patience_s=1.0))
    p.set_map(_corridor_map(2.0))
    assert p.set_goal(0.0, 7.0, 0.0, 0.0)[0] == ACTIVE

    def ped(t):  # two people stand across the corridor for 8 s, then walk out of it
        x = 3.0 + 1.0 * max(t - 8.0, 0.0) ** 2
        return [(x, -0.45), (x, 0.45)] if t < 12.0 else []

    log = _drive(p, ped, 30.0)
    texts = [r.text for _, _, r in log]
    waiting = [t for (t, _, r) in log if r.text.startswith("hold: waiting for person")]
    # far beyond planner_patience_s (1 s) of no path: held, status ACTIVE, then on to the goal
    assert waiting and waiting[-1] - waiting[0] >= 4.0, texts
    assert all(r.status == ACTIVE for _, _, r in log[:-1])
    assert log[-1][2].status == SUCCEEDED, texts[-3:]
    # the robot never came within 0.5 m of them (base centre to body centre, minus the base)
    xs = [r[0] for t, r, _ in log if t < 8.0]
    assert max(xs) < 3.0 - 0.5 - p.fp.half_length_m


def _hall_map(width_m: float = 4.0, length_m: float = 14.0):
    h = width_m / 2
    walls = [(-2.0, -h, length_m, -h, 0.1), (-2.0, h, length_m, h, 0.1),
             (-2.0, -h, -2.0, h, 0.1), (length_m, -h, length_m, h, 0.1)]  # fmt: skip
    return map_from_geometry(walls, [])


@pytest.mark.parametrize("cost", [150, 0])
def test_the_global_path_steps_aside_of_a_head_on_pedestrians_corridor(cost):
    """A 4 m hall, a pedestrian 8 m ahead walking at the robot at 1 m/s, 0.2 m off its line:
    with the passing layer the global path leaves his predicted corridor well before he gets
    there (from 2 m on, at least its half-width off his line); without it the path stays
    straight. The costmap itself is not changed (the layer is on the plan's copy)."""
    from adaptive_guide.navigation.people import PredictedPerson

    p = NavigationPlanner(NavigationParams(people_path_cost=cost))
    p.set_map(_hall_map())
    assert p.set_goal(0.0, 12.0, 0.0, 0.0)[0] == ACTIVE
    ped = PredictedPerson(id=1, x=8.0, y=0.2, vx=-1.0, vy=0.0, radius_m=0.3, stamp_s=0.0)
    p.people = lambda now_s: [ped]
    p._now = 0.0
    before = p.costmap.cost.copy()
    path = p._plan_global(np.array([0.0, 0.0, 0.0]))
    assert np.array_equal(p.costmap.cost, before)
    ahead = path[(path[:, 0] > 2.0) & (path[:, 0] < 8.0)]
    if cost:  # to the right, away from his side, out of his corridor (to the grid's cell)
        edge = p.fp.inscribed_radius_m + p.p.people_path_margin_m + ped.radius_m - ped.y
        assert np.min(-ahead[:, 1]) >= edge - 0.05
    else:
        assert np.max(np.abs(path[:, 1])) < 0.1
    assert path[-1, 0] == pytest.approx(12.0)


def test_a_static_person_is_not_a_corridor():
    from adaptive_guide.navigation.people import PredictedPerson

    p = NavigationPlanner(NavigationParams())
    p.set_map(_hall_map())
    assert p.set_goal(0.0, 12.0, 0.0, 0.0)[0] == ACTIVE
    ped = PredictedPerson(1, 8.0, 0.2, -1.0, 0.0, 0.3, 0.0, static=True)
    p.people = lambda now_s: [ped]
    p._now = 0.0
    cost = p.costmap.cost.copy()
    p._mark_people_paths(cost, np.array([0.0, 0.0, 0.0]))
    assert np.array_equal(cost, p.costmap.cost)


def test_a_crossing_person_and_one_walking_away_are_not_corridors():
    """The passing layer marks only people who walk toward the robot on a line near it: a
    crosser 4 m ahead and a person walking away change nothing."""
    from adaptive_guide.navigation.people import PredictedPerson

    p = NavigationPlanner(NavigationParams())
    p.set_map(_hall_map())
    assert p.set_goal(0.0, 12.0, 0.0, 0.0)[0] == ACTIVE
    crosser = PredictedPerson(1, 4.0, -1.5, 0.0, 1.0, 0.3, 0.0)
    away = PredictedPerson(2, 3.0, 0.2, 1.0, 0.0, 0.3, 0.0)
    head_on = PredictedPerson(3, 8.0, 0.2, -1.0, 0.0, 0.3, 0.0)
    robot = np.array([0.0, 0.0, 0.0])
    assert not p._passes_near(crosser, robot) and not p._passes_near(away, robot)
    assert p._passes_near(head_on, robot)
    p.people = lambda now_s: [crosser, away]
    p._now = 0.0
    cost = p.costmap.cost.copy()
    p._mark_people_paths(cost, robot)
    assert np.array_equal(cost, p.costmap.cost)


@pytest.mark.parametrize("width_m", [4.0, 1.6])
def test_a_u_turn_plans_round_the_guided_person_where_there_is_room(width_m):
    """A goal behind the robot (a U-turn) with the guided person standing 1.2 m behind it:
    in a 4 m hall the global path keeps the base's centre at least the person's radius + the
    base's inscribed radius from Σ_H (it went straight through the person before); in a 1.6 m
    passage there is no way round them and the path is planned as before (no abort)."""
    p = NavigationPlanner()
    p.set_map(_hall_map(width_m=width_m))
    robot = np.array([0.0, 0.0, math.pi])  # facing the hall's west end, the person behind
    person = np.array([1.2, 0.0])
    p._now = 1.0
    p.set_human_position(1.0, *person)
    assert p.set_goal(1.0, 8.0, 0.0, 0.0)[0] == ACTIVE
    path = p._plan_global(robot)
    d = np.hypot(path[:, 0] - person[0], path[:, 1] - person[1])
    reach = p.fp.person_radius_m + p.fp.inscribed_radius_m
    res = p.costmap.resolution_m
    assert path[-1, 0] == pytest.approx(8.0)
    if width_m > 2.0:
        assert d.min() >= reach - math.sqrt(2) * res  # to the cell centres' grid
        assert np.max(np.abs(path[:, 1])) > reach - 0.1  # it went round, not through
    else:
        assert d.min() < 0.1  # through the person's place, as without the rule
    # a stale Σ_H is no obstacle: the straight path through the person's old place
    p._now = 1.0 + p.p.human_pose_timeout_s + 0.1
    if width_m > 2.0:
        stale = p._plan_global(robot)
        assert np.min(np.hypot(stale[:, 0] - person[0], stale[:, 1] - person[1])) < 0.1


def _held_beside_the_band(ped) -> list[float]:
    """The planner in a 6 m hall, goal 10 m ahead, the robot standing; the person ``ped(t)``
    walks beside the path, and the first cycle's band (at 0.8 s, once he is tracked) is made
    to touch his cells. Checks that there is one hold (contiguous, from 0.8 s, the latch's
    text) and that the walk goes on after it; returns the held cycles' times [s]."""
    p = NavigationPlanner(NavigationParams())
    p.set_map(_hall_map(6.0))
    assert p.set_goal(0.0, 10.0, 0.0, 0.0)[0] == ACTIVE
    fp_clearance = p.fp.clearance
    touch = {"on": False}

    def clearance(*a, **kw):  # the base rectangle's clearance of the band: -0.05 m once
        out = fp_clearance(*a, **kw)
        if touch["on"] and kw.get("parts"):
            out[1][1:] = -0.05
        return out

    p.fp.clearance = clearance
    robot, texts = np.zeros(3), []
    for k in range(int(round(6.0 / CYCLE_S))):
        t = k * CYCLE_S
        _legs_scan(p, t, robot, ped(t))
        touch["on"] = k == 8  # the people are tracked by then
        r = p.step(t, robot, np.zeros(3))
        texts.append((round(t, 2), r.text, len(r.targets)))
    held = [t for t, s, n in texts if n == 1]  # a hold: the robot's pose, the only target
    # held from the touch (0.8 s; before the latch: for 0.8 s alone)
    assert held and held[0] == pytest.approx(0.8), texts
    assert np.allclose(np.diff(held), CYCLE_S), texts  # one hold, not a flicker
    assert all(s == "hold: yielding to person 0" for t, s, n in texts if n == 1), texts
    after = [(t, s, n) for t, s, n in texts if t > held[-1]]
    assert after and all(n > 1 and not s.startswith("hold") for _, s, n in after), texts
    return held


def test_a_band_that_meets_a_moving_persons_cells_holds_until_they_leave_its_reach():
    """The band's base touches the cells of a moving person (one slowing in a door, whose
    legs the costmap marks): the hold is latched while that person stays within reach of the
    band, not for that cycle alone (the next cycle's band, which missed the cells, drove on:
    in people_doorway the base crept 0.7 m toward the door between such holds and blocked its
    exit). He walks slowly ahead, 0.9 m beside the path, and turns away from it at 2 s."""

    def ped(t):  # 0.3 m/s along +x, 0.9 m left of the path; from 2 s away at 1 m/s
        return [(2.5 + 0.3 * t, 0.9 + 1.0 * max(t - 2.0, 0.0))]

    held = _held_beside_the_band(ped)
    # released when he had left its reach (the base's circumscribed radius + a body + 0.3 m),
    # measured 1.5 s after the touch: before CELLS_HOLD_MAX_S
    assert 1.0 <= held[-1] - held[0] < CELLS_HOLD_MAX_S - 1.0, held


def test_a_latched_hold_is_judged_anew_after_cells_hold_max_s():
    """Someone walking to and fro beside the band (up to 0.5 m/s, never static) cannot hold
    the robot for good: the latch ends CELLS_HOLD_MAX_S after the touch, and the band, clear
    of obstacle cells, goes on."""
    held = _held_beside_the_band(lambda t: [(2.5 + 0.5 * math.sin(t), 0.9)])
    assert held[-1] == pytest.approx(0.8 + CELLS_HOLD_MAX_S - CYCLE_S), held
