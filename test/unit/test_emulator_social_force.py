"""Social pedestrians (pure): Helbing & Molnár 1995's social force terms against their formulas,
and behaviour with numbers: head-on pass in a corridor, around a standing robot, away from a
wall, the speed cap, pauses at waypoints, determinism."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.social_force import (
    CONTACT_MARGIN_M,
    REACH_M,
    Robot,
    SocialCrowd,
    SocialForceParams,
    SocialPedestrian,
    convex_hull,
    inside_any,
    keep_apart,
    obstacle_repulsion,
    obstacles_near,
    pedestrian_repulsion,
    rect_nearest,
    rect_table,
    robot_hull,
    segment_crosses_convex,
)

DT = 0.01
HL, HW = 0.5 * rd.BASE_LENGTH_M, 0.5 * rd.BASE_WIDTH_M
#: a 2.4 m corridor along x (walls 0.1 m thick, inner faces at y = +-1.15)
CORRIDOR = [(5.0, 1.2, 0.0, 14.0, 0.1, 2.0), (5.0, -1.2, 0.0, 14.0, 0.1, 2.0)]


def run(crowd: SocialCrowd, t_end_s: float, robot=None, on_step=None) -> float:
    t = 0.0
    while t < t_end_s - 1e-9:
        crowd.step(t, DT, robot)
        t += DT
        if on_step is not None:
            on_step(t)
    return t


def test_elliptical_potential_force_is_minus_its_gradient():
    prm = SocialForceParams()
    V0, sigma, dt = 2.1, 0.3, 2.0  # the paper's values are the defaults
    assert (prm.pedestrian_strength_m2ps2, prm.pedestrian_range_m, prm.step_time_s) == (
        V0, sigma, dt,
    )  # fmt: skip
    rb, vb = np.array([1.0, 0.3]), np.array([-0.8, 0.2])

    def potential(ra):
        r = ra - rb
        y = r - vb * dt
        s = np.hypot(*vb) * dt
        b = 0.5 * math.sqrt((np.hypot(*r) + np.hypot(*y)) ** 2 - s * s)
        return V0 * math.exp(-b / sigma)

    ra, e = np.array([0.0, 0.0]), np.array([1.0, 0.0])  # b ahead: in view, weight 1
    no_side = SocialForceParams(pass_right_weight=0.0)
    f = pedestrian_repulsion(ra[None], e[None], np.array([[*rb, *vb]]), np.array([-1]), no_side)
    h = 1e-6
    grad = [(potential(ra + h * u) - potential(ra - h * u)) / (2 * h) for u in np.eye(2)]
    assert f[0] == pytest.approx(-np.array(grad), rel=1e-5)
    # behind a (outside the 200 deg view): weight c = 0.5
    back = pedestrian_repulsion(ra[None], -e[None], np.array([[*rb, *vb]]), np.array([-1]),
                                no_side)  # fmt: skip
    assert back[0] == pytest.approx(0.5 * f[0])
    # the pass-on-the-right share points to a's right (-y when heading +x)
    side = pedestrian_repulsion(ra[None], e[None], np.array([[*rb, *vb]]), np.array([-1]), prm)
    assert side[0] - f[0] == pytest.approx([0.0, -0.3 * np.hypot(*f[0])])
    # a pedestrian does not repel itself
    own = pedestrian_repulsion(ra[None], e[None], np.array([[*ra, 1.0, 0.0]]), np.array([0]), prm)
    assert np.all(own == 0.0)


def test_a_wall_at_0_3_m_pushes_away_with_u0_over_r_exp():
    prm = SocialForceParams()
    assert (prm.obstacle_strength_m2ps2, prm.obstacle_range_m) == (10.0, 0.2)
    rects = rect_table([(0.0, -0.05, 0.0, 10.0, 0.1, 2.0)])  # wall face at y = 0
    f = obstacle_repulsion(obstacles_near(np.array([[1.0, 0.3]]), rects, None), prm)
    assert f[0] == pytest.approx([0.0, 10.0 / 0.2 * math.exp(-0.3 / 0.2)])  # 11.16 m/s^2, +y
    # walking along it at 0.3 m, the pedestrian moves away from it and never nearer
    ped = SocialPedestrian([(-3.0, 0.3), (5.0, 0.3)], 1.0)
    crowd = SocialCrowd([ped], [(0.0, -0.05, 0.0, 20.0, 0.1, 2.0)])
    ys = []
    run(crowd, 3.0, on_step=lambda t: ys.append(ped.pos[1]))
    assert min(ys) >= 0.3 and ys[-1] > 0.35


def test_head_on_in_a_corridor_they_pass_without_their_discs_overlapping():
    a = SocialPedestrian([(0.0, 0.0), (10.0, 0.0)], 1.2)  # exactly head-on, on one line
    b = SocialPedestrian([(10.0, 0.0), (0.0, 0.0)], 1.2)
    crowd = SocialCrowd([a, b], CORRIDOR)
    gaps, walls = [], []

    def watch(t):
        gaps.append(math.dist(a.pos, b.pos) - a.body_radius_m - b.body_radius_m)
        walls.append(1.15 - max(abs(a.pos[1]), abs(b.pos[1])) - 0.22)

    run(crowd, 14.0, on_step=watch)
    assert min(gaps) > 0.1  # measured 0.15 m between the body discs
    assert min(walls) > 0.3  # and well inside the corridor
    assert a.done and b.done  # both arrived
    assert a.pos == pytest.approx([10.0, 0.0], abs=REACH_M)
    assert b.pos == pytest.approx([0.0, 0.0], abs=REACH_M)


def _robot(yaw: float, person: bool = True) -> Robot:
    c, s = math.cos(yaw), math.sin(yaw)
    arm = (5.0 + 0.3 * c, 0.3 * s, 5.0 - 0.6 * c, -0.6 * s)
    pers = (5.0 - 1.3 * c, -1.3 * s, 0.0, 0.0, 0.22) if person else None
    return Robot(5.0, 0.0, yaw, HL, HW, 0.0, 0.0, arm, 0.05, pers)


def clearance_watch(ped, robot, yaw: float):
    """A list and a per-step callback that appends the pedestrian's clearance [m] to the base
    (the rectangle at (5, 0) with ``yaw``) and to the guided person (0.22 m disc)."""
    rect = np.array([[5.0, 0.0, math.cos(yaw), math.sin(yaw), HL, HW]])
    clear: list[float] = []

    def watch(_t):
        clear.append(rect_nearest(ped.pos[None], rect)[1][0, 0] - ped.body_radius_m)
        clear.append(math.dist(ped.pos, robot.person[:2]) - 0.22 - ped.body_radius_m)

    return clear, watch


@pytest.mark.parametrize("yaw", [0.0, math.pi / 2, 0.4, -2.0])
@pytest.mark.parametrize("y0", [0.0, 0.2, -0.3])
def test_walks_around_a_standing_robot(yaw, y0):
    robot = _robot(yaw)
    ped = SocialPedestrian([(0.0, y0), (10.0, y0)], 1.2)
    crowd = SocialCrowd([ped], [])
    clear, watch = clearance_watch(ped, robot, yaw)
    t = run(crowd, 15.0, robot, watch)
    assert min(clear) > 0.1  # measured >= 0.35 m
    assert ped.done and t == pytest.approx(15.0)  # it got past (to its goal)


def test_speed_never_above_v_max():
    # started 5 cm from a wall behind it, a crowd around: the wall alone would push it faster
    prm = SocialForceParams()
    peds = [SocialPedestrian([(0.05, 0.0), (8.0, 0.0)], 1.0)]
    peds += [SocialPedestrian([(8.0, y), (0.5, -y)], 1.3) for y in (-0.6, 0.0, 0.7)]
    crowd = SocialCrowd(peds, [(-0.05, 0.0, 0.0, 0.1, 6.0, 2.0), *CORRIDOR], prm)
    ratio = []
    run(crowd, 10.0, on_step=lambda t: ratio.extend(np.hypot(*p.vel) / p.speed for p in peds))
    assert max(ratio) <= prm.max_speed_factor + 1e-12
    assert max(ratio) == pytest.approx(1.3)  # the cap acted


def test_wait_s_holds_at_the_waypoint_for_its_time():
    ped = SocialPedestrian([(0.0, 0.0), (3.0, 0.0), (3.0, 3.0)], 1.0, wait_s=[0.0, 1.5, 0.0])
    crowd = SocialCrowd([ped], [])
    standing = []

    def watch(t):
        standing.append((t, np.hypot(*ped.vel) == 0.0, math.dist(ped.pos, (3.0, 0.0))))

    run(crowd, 10.0, on_step=watch)
    at_wp = [t for t, still, d in standing if still and d < REACH_M]
    assert at_wp[-1] - at_wp[0] + DT == pytest.approx(1.5, abs=0.02)
    # it walked before and after, and stands for good at the end
    assert at_wp[0] > 2.5 and ped.done and ped.pos == pytest.approx([3.0, 3.0], abs=REACH_M)


def test_start_delay_and_a_loop_back_and_forth():
    ped = SocialPedestrian([(0.0, 0.0), (2.0, 0.0)], 1.0, loop=True, start_delay_s=1.0)
    crowd = SocialCrowd([ped], [])
    run(crowd, 1.0)
    assert ped.pos.tolist() == [0.0, 0.0] and ped.state()[3] == 0.0
    xs = []
    run(crowd, 8.0, on_step=lambda t: xs.append(ped.pos[0]))
    assert max(xs) > 1.7 and min(xs[200:]) < 0.3  # went out to the far end and came back


def test_legs_swing_with_the_actual_speed_and_heading():
    ped = SocialPedestrian([(0.0, 0.0), (0.0, 6.0)], 1.0)  # walks +y
    crowd = SocialCrowd([ped], [])
    along = []

    def watch(t):
        (lx, ly), (rx, ry) = ped.legs()
        along.append(ly - ry)
        assert lx - rx == pytest.approx(-0.2, abs=1e-9)  # left leg at -x when heading +y

    run(crowd, 3.0, on_step=watch)
    assert max(along) > 0.2 and min(along) < -0.2  # the legs pass each other
    _, _, h, v = ped.state()
    assert h == pytest.approx(math.pi / 2) and v == pytest.approx(1.0, abs=0.01)


def _trajectory():
    peds = [SocialPedestrian([(0.0, 0.1), (9.0, 0.0)], 1.1),
            SocialPedestrian([(9.0, 0.0), (0.0, 0.2)], 1.3, wait_s=[0.5, 0.0])]  # fmt: skip
    crowd = SocialCrowd(peds, CORRIDOR)
    out = []
    run(crowd, 9.0, _robot(0.3), lambda t: out.append([*peds[0].pos, *peds[1].vel]))
    return np.array(out)


def test_deterministic():
    assert np.array_equal(_trajectory(), _trajectory())


def test_geometry_helpers():
    hull = convex_hull(np.array([[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.5]], dtype=float))
    assert len(hull) == 4
    assert segment_crosses_convex(np.array([-1.0, 0.5]), np.array([3.0, 0.5]), hull)
    assert not segment_crosses_convex(np.array([-1.0, 1.5]), np.array([3.0, 1.5]), hull)
    rects = rect_table([(0.0, 0.0, 0.5, 2.0, 1.0, 1.0)])
    assert inside_any((0.1, 0.1), rects) and not inside_any((2.0, 0.0), rects)
    n, d = rect_nearest(np.array([[0.0, 0.0]]), rect_table([(0.0, 0.0, 0.0, 2.0, 1.0, 1.0)]))
    assert d[0, 0] == pytest.approx(-0.5) and abs(n[0, 0, 1]) == pytest.approx(1.0)
    # the robot as obstacles: the base rectangle (half of a gap) and the arm capsule's surface
    near = obstacles_near(np.array([[5.0, 1.0]]), np.zeros((0, 6)), _robot(0.0))
    assert near.d[0] == pytest.approx([1.0 - HW, 1.0 - 0.05]) and near.share.tolist() == [0.5] * 2
    assert near.n[0].ravel() == pytest.approx([0.0, 1.0, 0.0, 1.0])
    # the robot's hull holds the base, the arm, the person and the inflation
    h = robot_hull(_robot(0.0), 0.5, 0.0)
    xs, ys = h[:, 0], h[:, 1]
    assert xs.min() <= 5.0 - 1.3 - 0.22 - 0.5 and xs.max() >= 5.0 + HL + 0.5
    assert ys.max() >= HW + 0.5


def test_keep_apart_removes_only_the_approach():
    rects = rect_table([(0.0, -0.05, 0.0, 10.0, 0.1, 2.0)])  # wall face at y = 0
    pos = np.array([[0.0, 0.22 + 0.03]])  # body disc 3 cm off the wall
    vel = np.array([[1.0, -2.0]])
    near = obstacles_near(pos, rects, None)
    out = keep_apart(pos, vel, np.array([0.22]), np.zeros((0, 5)), np.array([-1]), near, DT)
    # it may close the gap down to the margin in this step, no further; it slides along
    assert out[0] == pytest.approx([1.0, -(0.03 - CONTACT_MARGIN_M) / DT])
    # another pedestrian (moving too): half the gap
    other = np.array([[0.0, 1.0 + 0.44 + 0.06, 0.0, 0.0, 0.22]])
    pos = np.array([[0.0, 1.0]])
    near = obstacles_near(pos, np.zeros((0, 6)), None)
    out = keep_apart(pos, np.array([[0.0, 5.0]]), np.array([0.22]), other, np.array([-1]), near,
                     DT)  # fmt: skip
    assert out[0] == pytest.approx([0.0, 0.5 * (0.06 - CONTACT_MARGIN_M) / DT])


@pytest.mark.parametrize(("width_m", "min_gap_m"), [(2.4, 0.0), (3.0, 0.1)])
def test_overtaking_the_guided_system_from_behind_never_touches_it(width_m, min_gap_m):
    """Robot and guided person walk at 0.5 m/s along a corridor's centre, the pedestrian comes
    from behind at 1.3 m/s: in 3 m it passes (measured 0.10 m from the person); in 2.4 m
    there is no room beside the person for the wall's border force, and it follows behind
    the person (the elliptical potential alone would let it walk into the person's disc,
    -0.15 m; the impenetrable bodies keep 0.02 m)."""
    h = 0.5 * width_m + 0.05
    ped = SocialPedestrian([(-6.0, 0.2), (16.0, 0.2)], 1.3)
    crowd = SocialCrowd([ped], [(5.0, h, 0.0, 40.0, 0.1, 2.0), (5.0, -h, 0.0, 40.0, 0.1, 2.0)])
    gaps = []
    t = 0.0
    while t < 30.0 and not ped.done:
        rx = 0.5 * t
        person = (rx - 1.3, 0.0, 0.5, 0.0, 0.22)
        robot = Robot(rx, 0.0, 0.0, HL, HW, 0.5, 0.0, (rx + 0.3, 0.0, rx - 0.6, 0.0), 0.05, person)
        crowd.step(t, DT, robot)
        t += DT
        rect = np.array([[rx, 0.0, 1.0, 0.0, HL, HW]])
        gaps.append(rect_nearest(ped.pos[None], rect)[1][0, 0] - 0.22)
        gaps.append(math.dist(ped.pos, person[:2]) - 0.44)
    assert min(gaps) > min_gap_m
    assert ped.done == (width_m > 2.5)


def _guided_system_at(t: float, vx: float) -> Robot:
    """The robot driving along +x at vx from x = 0, its arm, and the guided person 1.3 m
    behind the base centre."""
    rx = vx * t
    person = (rx - 1.3, 0.0, vx, 0.0, 0.22)
    return Robot(rx, 0.0, 0.0, HL, HW, vx, 0.0, (rx + 0.3, 0.0, rx - 0.6, 0.0), 0.05, person)


def _worst_gap(peds, walls, vx: float, t_end_s: float) -> tuple[float, float]:
    """Smallest body-disc gap [m] of the pedestrians to base, arm and person, and to each
    other, while the guided system drives at vx (it does not yield)."""
    crowd = SocialCrowd(peds, walls)
    robot_gap = ped_gap = math.inf
    t = 0.0
    while t < t_end_s and not all(p.done for p in peds):
        robot = _guided_system_at(t, vx)
        crowd.step(t, DT, robot)
        t += DT
        robot = _guided_system_at(t, vx)
        rect = np.array([[robot.x, 0.0, 1.0, 0.0, HL, HW]])
        for p in peds:
            robot_gap = min(
                robot_gap,
                rect_nearest(p.pos[None], rect)[1][0, 0] - 0.22,
                math.dist(p.pos, robot.person[:2]) - 0.44,
                abs(p.pos[1]) - 0.05 - 0.22 if robot.arm[2] <= p.pos[0] <= robot.arm[0] else 1.0,
            )
        for i, a in enumerate(peds):
            for b in peds[:i]:
                ped_gap = min(ped_gap, math.dist(a.pos, b.pos) - 0.44)
    return robot_gap, ped_gap


@pytest.mark.parametrize("angle_deg", [45, 90, 135])
def test_crossing_a_driving_robot_passes_behind_or_ahead_without_contact(angle_deg):
    """A pedestrian at 0.8 m/s crossing the path of the robot driving at 0.5 m/s, timed to meet
    it: it goes round the moving system on the quicker side (a corner of a 45 deg crossing
    used to run away from it: it walked 10 m alongside) and arrives."""
    a = math.radians(angle_deg)
    start, end = (5 - 4 * math.cos(a), -4 * math.sin(a)), (5 + 4 * math.cos(a), 4 * math.sin(a))
    ped = SocialPedestrian([start, end], 0.8, start_delay_s=8.0)
    robot_gap, _ = _worst_gap([ped], [], 0.5, 30.0)
    assert robot_gap > 0.2  # measured 0.35-0.39 m
    assert ped.done and ped.pos == pytest.approx(end, abs=REACH_M)


def test_a_group_of_three_head_on_in_a_4_m_hall():
    peds = [SocialPedestrian([(14.0, y), (-6.0, y)], 1.1) for y in (-0.6, 0.0, 0.6)]
    hall = [(5.0, 2.05, 0.0, 40.0, 0.1, 2.0), (5.0, -2.05, 0.0, 40.0, 0.1, 2.0)]
    robot_gap, ped_gap = _worst_gap(peds, hall, 0.5, 30.0)
    assert robot_gap > 0.1  # measured 0.23 m
    assert ped_gap >= 0.0  # measured 0.02 m: side by side, never overlapping
    assert all(p.done for p in peds)


@pytest.mark.parametrize(
    ("door_m", "range_m"), [(1.2, 0.2), (0.9, 0.1), (0.8, 0.1)]
)  # fmt: skip
def test_through_a_doorway(door_m, range_m):
    """Through a door in a wall at x = 5: with the paper's R = 0.2 m a door of 1.2 m (a
    narrower one holds the pedestrian in front of it: the jambs' border forces exceed the
    driving force, docs/emulator.md), with R = 0.1 m (social_force/obstacle_range_m) 0.8 m."""
    h = 0.5 * door_m
    walls = [
        (5.0, h + 2.0, math.pi / 2, 4.0, 0.1, 2.0),
        (5.0, -h - 2.0, math.pi / 2, 4.0, 0.1, 2.0),
    ]
    ped = SocialPedestrian([(0.0, 0.2), (5.0, 0.0), (10.0, 0.2)], 1.2)
    crowd = SocialCrowd([ped], walls, SocialForceParams(obstacle_range_m=range_m))
    rects = rect_table(walls)
    gaps = []
    run(crowd, 15.0, on_step=lambda t: gaps.append(rect_nearest(ped.pos[None], rects)[1].min()))
    assert ped.done
    assert min(gaps) - ped.body_radius_m > 0.15  # measured 0.18 m (0.8 m door) to 0.38 m


@pytest.mark.parametrize("impatience_s", [0.0, 2.0])
def test_impatience_presses_through_a_1_m_door(impatience_s):
    """Held up in front of a 1.0 m door at 1.2 m/s (the jambs' border forces balance the
    driving term), the impatient pedestrian's desired speed rises toward v_max and it gets
    through; without impatience it stays in front. Walking freely it keeps v0."""
    walls = [(5.0, 2.5, math.pi / 2, 4.0, 0.1, 2.0), (5.0, -2.5, math.pi / 2, 4.0, 0.1, 2.0)]
    prm = SocialForceParams(impatience_time_s=impatience_s)
    ped = SocialPedestrian([(0.0, 0.2), (5.0, 0.0), (10.0, 0.2)], 1.2)
    run(SocialCrowd([ped], walls, prm), 20.0)
    assert ped.done == (impatience_s > 0.0)
    free = SocialPedestrian([(0.0, 0.0), (20.0, 0.0)], 1.1)
    speeds = []
    run(SocialCrowd([free], [], prm), 12.0, on_step=lambda t: speeds.append(np.hypot(*free.vel)))
    assert max(speeds) < 1.1 * 1.01  # measured 1.101 (no impatience while setting off)


def test_a_pedestrian_with_speed_0_stands_without_nan():
    ped = SocialPedestrian([(0.0, 0.0), (10.0, 0.0)], 0.0)
    run(SocialCrowd([ped], []), 1.0, _robot(0.0))
    assert ped.pos.tolist() == [0.0, 0.0] and np.all(np.isfinite(ped.vel))


@pytest.mark.parametrize("yaw", [0.0, 0.3, -0.3])
def test_a_waypoint_the_standing_robot_covers_is_passed_for_the_next(yaw):
    """Addition (5): the route's middle waypoint lies under the standing robot's base (as the
    end of a doorway's exit where the robot waits). The pedestrian goes round to the next
    waypoint instead of standing in front of the robot for good (before: it stood 0.3 m
    from the base's front for the whole run, and the robot waited for it)."""
    robot = _robot(yaw)
    ped = SocialPedestrian([(9.0, 0.3), (5.2, 0.0), (5.0, 4.0)], 1.0)
    crowd = SocialCrowd([ped], [])
    clear, watch = clearance_watch(ped, robot, yaw)
    run(crowd, 20.0, robot, watch)
    assert ped.done  # at the end waypoint
    assert min(clear) > 0.0


def test_a_covered_waypoint_with_a_pause_is_still_waited_at():
    """A waypoint with a pause (or the end) is a place to be, not a hint: the pedestrian does
    not skip it, and stays as near as the robot lets it."""
    robot = _robot(0.0)
    ped = SocialPedestrian([(9.0, 0.3), (5.2, 0.0), (5.0, 4.0)], 1.0, wait_s=[0.0, 3.0, 0.0])
    crowd = SocialCrowd([ped], [])
    rect = np.array([[5.0, 0.0, 1.0, 0.0, HL, HW]])
    clear = []
    run(crowd, 20.0, robot, lambda t: clear.append(rect_nearest(ped.pos[None], rect)[1][0, 0]))
    assert not ped.done and ped.k == 1  # still heading for the pause's waypoint
    assert min(clear) > ped.body_radius_m  # beside the base, never through it
