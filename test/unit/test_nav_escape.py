"""A robot beside a wall plans its way out (issue 12 "never freeze", issue 13 patrols).

Willow seed 11 (2026-12-25): the base came to rest by a table of the map; from there every
plan failed ("goal unreachable", "goal is inside an obstacle"), and every later goal of the
patrol was aborted after the patience: 2 of 20 goals. Two causes, both in the global plan's
footprint check: its first poses took the path's tangent at once (an in-place turn that swung
the base's corners into the table), and the repair around those poses blocked the cells round
the start, so the next plan found the start sealed. Now the path's yaw turns from the robot's
over ``heading_blend_m``, near the start only a pose deeper in than the robot counts
(footprint.counted_collisions), repairs there make cells costly, not blocked, and the goal
cell is never blocked by a repair.

Goal 15 of the same patrol, after those fixes: a turn in a room of desks drove the base over
a chair's legs of the map (the emulator lets the base pass through map geometry); with two
leg cells under the base every band was in collision ("local plan in collision: holding")
for 118 s. Now the cells under the bare base are no obstacle while it stands on them
(``footprint_clearing``, costmap_2d's footprint clearing, for the map too).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.footprint import blend_headings, counted_collisions
from adaptive_guide.navigation.global_planner import NoPathError
from adaptive_guide.navigation.map_io import map_from_geometry
from adaptive_guide.navigation.planner import (
    ABORTED,
    ACTIVE,
    SUCCEEDED,
    NavigationParams,
    NavigationPlanner,
)

CYCLE_S = 0.1
HALF_M = 2.0  # the hall's half width; wall faces at +-(HALF_M - 0.05)


def _hall():
    h = HALF_M
    walls = [(-2.0, -h, 14, -h, 0.1), (-2.0, h, 14, h, 0.1), (-2.0, -h, -2.0, h, 0.1),
             (14, -h, 14, h, 0.1)]  # fmt: skip
    return map_from_geometry(walls, [(8.0, 0.0, 0.6, 0.6, 0.3)])


def _planner(**kw) -> NavigationPlanner:
    p = NavigationPlanner(NavigationParams(**kw))
    p.set_map(_hall())
    return p


#: a chair's five legs (5 cm squares) round (2.0, 1.0) [m]
CHAIR = [(2.0 + dx, 1.0 + dy, 0.05, 0.05, 0.0) for dx, dy in
         ((0.25, 0.0), (0.08, 0.24), (-0.2, 0.15), (-0.2, -0.15), (0.08, -0.24))]  # fmt: skip


def _walk(p: NavigationPlanner, robot: np.ndarray, t_end_s: float = 40.0):
    """Closed loop (the band's pose at the next cycle is the robot's). Returns the last
    status, the texts seen and the robot's path."""
    vel = np.zeros(3)
    texts, path = set(), [robot.copy()]
    status = ACTIVE
    for k in range(int(round(t_end_s / CYCLE_S))):
        r = p.step(k * CYCLE_S, robot, vel)
        status = r.status
        texts.add(r.text)
        if status != ACTIVE:
            break
        if len(r.targets) > 1:
            new = np.array(
                [np.interp(CYCLE_S, r.target_times_s, r.targets[:, i]) for i in range(3)]
            )
        else:
            new = robot.copy()
        vel, robot = (new - robot) / CYCLE_S, new
        path.append(robot.copy())
    return status, texts, np.array(path)


def _old_rules() -> dict:
    """The rules before the fix: the tangent at once, every pose near the start counted."""
    return dict(heading_blend_m=0.0, escape_zone_m=0.0, escape_tolerance_m=0.0, escape_max_m=0.0)


def test_counted_collisions_near_the_start_only_when_deeper():
    xy = np.column_stack([np.arange(10) * 0.05, np.zeros(10)])  # 0 .. 0.45 m
    clear = np.array([-0.02, -0.02, -0.03, -0.05, 0.1, 0.1, 0.1, -0.01, 0.1, 0.1])
    # zone 0.3 m, tolerance 0.02: pose 3 (0.15 m, 3 cm deeper) counts, 1-2 do not; pose 7
    # (0.35 m) is beyond the zone and counts
    assert counted_collisions(xy, clear, 0.3, 0.02).tolist() == [3, 7]
    # a robot clear of everything: a pose near it within the tolerance is passed
    clear0 = np.array([0.05, -0.01, -0.03, 0.1])
    assert counted_collisions(xy[:4], clear0, 0.3, 0.02).tolist() == [2]
    # zone 0: every colliding pose from 1 on counts (the old rule)
    assert counted_collisions(xy, clear, 0.0, 0.0).tolist() == [1, 2, 3, 7]
    assert counted_collisions(xy[:1], clear[:1], 0.3, 0.02).size == 0


def test_blend_headings_turns_from_the_robot_to_the_tangent():
    xy = np.column_stack([np.arange(41) * 0.05, np.zeros(41)])  # 2 m straight along +x
    tangent = np.full(41, math.pi / 2)
    yaw = blend_headings(xy, tangent, -math.pi / 2 + 0.1, 1.0)  # the shorter way: via 0
    assert yaw[0] == pytest.approx(-math.pi / 2 + 0.1)
    assert yaw[10] == pytest.approx(-math.pi / 2 + 0.1 + 0.5 * (math.pi - 0.1))
    assert np.allclose(yaw[20:], math.pi / 2)
    assert np.all(np.diff(yaw[:21]) > 0)
    flat = blend_headings(xy, tangent, 0.3, 0.0)
    assert flat[0] == pytest.approx(0.3) and np.allclose(flat[1:], math.pi / 2)


@pytest.mark.parametrize("gap_m", [0.20, 0.05, 0.01])
def test_a_robot_beside_a_wall_plans_away_from_it(gap_m):
    """The base's side ``gap_m`` from the wall face (0.01: inside the 3 cm padding), yaw along
    the wall, a goal 4 m on at the hall's centre line: the old rules found no path (the start
    sealed); now the plan's poses beyond the escape zone are all clear, its first pose is the
    robot's, and none is deeper in than the robot is."""
    y = HALF_M - 0.05 - 0.615 / 2 - gap_m
    robot = np.array([2.0, y, 0.0])
    old = _planner(**_old_rules())
    old.set_goal(0.0, 6.0, 0.0, 0.0)
    with pytest.raises(NoPathError):
        old._plan_global(robot)
    p = _planner()
    assert p.set_goal(0.0, 6.0, 0.0, 0.0)[0] == ACTIVE
    path = p._plan_global(robot)
    assert path[0, 2] == pytest.approx(0.0)
    clear = p.fp.clearance(
        path, p.costmap.obstacle_tree, p.p.path_spacing_m, trailing_yaw0=0.0, check_tail=False
    )
    d = np.hypot(*(path[:, :2] - robot[:2]).T)
    assert clear[d > p.p.escape_zone_m].min() >= 0.0
    assert clear.min() >= min(clear[0], 0.0) - p.p.escape_tolerance_m
    assert np.linalg.norm(path[-1, :2] - [6.0, 0.0]) < 1e-9


def test_plans_from_every_place_and_heading_in_the_hall():
    """Starts across the hall up to the wall (the base's corner inside the padding at the
    outermost), four headings, three goals (ahead, past the box, a U-turn): none fails; with
    the old rules 20 of these 108 fail (all "goal unreachable": the start sealed; the code
    before the fix failed 105 of 680 on a finer grid of the same, 2026-12-25)."""

    def failures(**kw) -> list:
        fails = []
        for y in np.arange(0.0, 1.61, 0.2):
            for yaw0 in (0.0, 0.5, -0.5, math.pi / 2):
                for goal in ((6.0, 0.0, 0.0), (12.0, -1.0, 0.0), (0.0, 0.0, math.pi)):
                    p = _planner(**kw)
                    p.set_goal(0.0, *goal)
                    try:
                        p._plan_global(np.array([2.0, y, yaw0]))
                    except NoPathError as e:
                        fails.append((round(y, 2), yaw0, goal, e.reason))
        return fails

    assert failures() == []
    old = failures(**_old_rules())
    assert len(old) >= 10 and all("unreachable" in f[3] for f in old)


def test_the_walk_from_beside_a_wall_reaches_the_goal_without_touching_it():
    """Closed loop: from 1 cm off the wall the robot reaches a goal 4 m on; its bare base
    (the padding off) never touches a wall."""
    y = HALF_M - 0.05 - 0.615 / 2 - 0.01
    p = _planner(planner_patience_s=3.0)
    p.set_goal(0.0, 6.0, 0.0, 0.0)
    status, texts, path = _walk(p, np.array([2.0, y, 0.0]))
    assert status == SUCCEEDED, texts
    _, base_c, _, _ = p.fp.clearance(path, p.costmap.obstacle_tree, p.p.path_spacing_m, parts=True)
    # the bare base: a cell centre's half-cell round-off at most
    assert base_c.min() + p.fp.p.padding_m > -0.005


@pytest.mark.parametrize("yaw0", [0.0, 0.6])
def test_a_base_standing_over_a_chairs_legs_drives_off_them(yaw0):
    """The base over a chair of the map (legs under it, as the emulator allows): without the
    footprint clearing it stands and the goal is aborted after the patience; with it, it
    reaches the goal, and once off the chair it
    never drives over a leg again (the legs under it are obstacles again once it left them)."""
    h = HALF_M
    walls = [(-2.0, -h, 14, -h, 0.1), (-2.0, h, 14, h, 0.1), (-2.0, -h, -2.0, h, 0.1),
             (14, -h, 14, h, 0.1)]  # fmt: skip
    m = map_from_geometry(walls, CHAIR)
    robot = np.array([2.0, 1.0, yaw0])

    def planner(**kw):
        p = NavigationPlanner(NavigationParams(**kw))
        p.set_map(m)
        p.set_goal(0.0, 7.0, -0.5, 0.0)
        return p

    p = planner(footprint_clearing=False)
    status, texts, path = _walk(p, robot.copy(), 20.0)
    assert status == ABORTED and np.allclose(path[-1], robot)  # stood, then gave up
    p = planner()
    status, texts, path = _walk(p, robot.copy())
    assert status == SUCCEEDED, texts
    legs = np.array([c[:2] for c in CHAIR])
    hl, hw = 0.978 / 2, 0.615 / 2

    def legs_under(pose) -> int:
        d = legs - pose[:2]
        c, s_ = math.cos(pose[2]), math.sin(pose[2])
        x, y = c * d[:, 0] + s_ * d[:, 1], -s_ * d[:, 0] + c * d[:, 1]
        return int(((np.abs(x) <= hl + 0.025) & (np.abs(y) <= hw + 0.025)).sum())

    n = [legs_under(q) for q in path]
    assert n[0] >= 2
    off = n.index(0)
    assert off * CYCLE_S < 10.0 and max(n[off:]) == 0


def test_the_final_heading_is_not_the_grid_paths_last_diagonal_step():
    """A grid path along a corridor whose last cells step diagonally (as A* ends on a goal cell
    off its row): the heading at the end is the chord of the last 0.6 m (half the angle off
    the corridor, or less), not of the last 0.3 m (Willow seed 11 goal 15: -2.4 rad in a
    corridor along pi, the base turned so touched its wall at the goal, then "goal
    unreachable")."""
    from adaptive_guide.navigation.footprint import path_headings, resample_path

    cells = [(0.05 * i, 0.0) for i in range(40)] + [(1.95 + 0.05 * j, -0.05 * j) for j in (1, 2)]
    xy = resample_path(np.array(cells), 0.05)
    yaw = path_headings(xy, 0.3, 0.05)
    half = math.atan2(xy[-1, 1] - xy[-7, 1], xy[-1, 0] - xy[-7, 0])  # the old end chord
    assert abs(half) > 0.2
    assert abs(yaw[-1]) <= 0.5 * abs(half) and np.all(np.abs(yaw[:30]) < 1e-9)
