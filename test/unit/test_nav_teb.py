"""Timed elastic band: in closed loop (the robot executes the first 0.2 s of each band) the base
keeps its minimum clearance from a pedestrian crossing its path (predicted at constant
velocity) and from static obstacles, within the velocity limits; warm start; the time term.
People (issue 11): head-on in a 4 m hall the base, the arm and the person behind all clear the
pedestrian by a sidestep begun metres ahead; the prediction uncertainty inflates the discs
(and the sidestep); the people clearance places arm and person on the band / the past path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.map_io import map_from_geometry
from adaptive_guide.navigation.teb import Band, DynamicObstacle, TebParams, TebPlanner

DT = 0.2  # the robot executes this much of each band (fewer cycles, a lean test)


def _teb(**kw):
    fp = GuidedFootprint()
    cx, cr = fp.base_circles()
    return TebPlanner(TebParams(**kw), cx, cr, fp.person_radius_m, 1.2), cx, cr


def _hall(boxes=()):
    walls = [(-3, -4, 13, -4, 0.1), (13, -4, 13, 4, 0.1), (13, 4, -3, 4, 0.1), (-3, 4, -3, -4, 0.1)]
    m = map_from_geometry(walls, list(boxes))
    return Costmap.from_map(CostmapParams(), 0.34, m)


def _local_path(robot, goal, horizon=3.0):
    d = goal[:2] - robot[:2]
    L = float(np.linalg.norm(d))
    end = robot[:2] + d / L * min(L, horizon)
    n = max(2, int(min(L, horizon) / 0.05))
    xy = np.linspace(robot[:2], end, n)[1:]
    yaw = math.atan2(d[1], d[0])
    return np.column_stack([xy, np.full(len(xy), yaw)]), L <= horizon


def _run(teb, cm, robot, goal, pedestrians, steps, cx, cr):
    vel = np.zeros(3)
    t = 0.0
    min_dyn, min_static, vmax = np.inf, np.inf, 0.0
    for _ in range(steps):
        path, final = _local_path(robot, goal)
        dyn = [
            DynamicObstacle(p[0] + p[2] * t, p[1] + p[3] * t, p[2], p[3], p[4]) for p in pedestrians
        ]
        band = teb.plan(robot, vel, path, cm.distance_at, dyn, stop_at_goal=final)
        tm = band.times
        new = np.array(
            [np.interp(DT, tm, band.poses[:, k]) for k in (0, 1)]
            + [np.interp(DT, tm, np.unwrap(band.poses[:, 2]))]
        )
        vel = (new - robot) / DT
        vmax = max(vmax, float(np.hypot(vel[0], vel[1])))
        robot = new
        t += DT
        c, s = math.cos(robot[2]), math.sin(robot[2])
        centres = robot[:2] + cx[:, None] * np.array([c, s])
        for p in pedestrians:
            o = np.array([p[0] + p[2] * t, p[1] + p[3] * t])
            min_dyn = min(min_dyn, float(np.min(np.linalg.norm(centres - o, axis=1)) - cr - p[4]))
        min_static = min(min_static, float(np.min(cm.distance_at(centres) - cr)))
        if np.linalg.norm(robot[:2] - goal[:2]) < 0.15:
            break
    return robot, min_dyn, min_static, vmax


def test_band_keeps_its_clearance_from_a_crossing_pedestrian():
    teb, cx, cr = _teb()
    cm = _hall()
    start, goal = np.array([0.0, 0.0, 0.0]), np.array([7.0, 0.0, 0.0])
    # time the pedestrian (r 0.25 m, 0.6 m/s, crossing x = 3.5 northwards) to meet the robot
    # that ignores it: the reference run without the prediction passes x = 3.5 at t_cross
    ref, _, _ = _teb(include_dynamic_obstacles=False)
    t_cross = _time_at_x(ref, cm, start, goal, 3.5, cx, cr)
    ped = [(3.5, -0.6 * t_cross, 0.0, 0.6, 0.25)]
    ref.reset()
    _, ref_dyn, _, _ = _run(ref, cm, start, goal, ped, 100, cx, cr)
    assert ref_dyn < -0.3  # without the prediction: a collision
    robot, min_dyn, min_static, vmax = _run(teb, cm, start, goal, ped, 100, cx, cr)
    assert min_dyn >= 0.3 - 0.08  # dynamic_obstacle_dist_m, soft-constraint tolerance
    assert min_static > 0.0
    assert np.linalg.norm(robot[:2] - goal[:2]) < 0.3
    assert vmax <= 0.5 * 1.15  # max_vel_x_mps with the soft penalty


def _time_at_x(teb, cm, robot, goal, x, cx, cr):
    vel, t = np.zeros(3), 0.0
    while robot[0] < x and t < 30.0:
        path, final = _local_path(robot, goal)
        band = teb.plan(robot, vel, path, cm.distance_at, [], stop_at_goal=final)
        new = np.array([np.interp(DT, band.times, band.poses[:, k]) for k in range(3)])
        vel, robot, t = (new - robot) / DT, new, t + DT
    return t


def test_band_keeps_its_clearance_from_a_static_box():
    teb, cx, cr = _teb()
    cm = _hall(boxes=[(3.0, 0.3, 0.6, 0.6, 0.0)])  # a box slightly off the straight line
    robot, _, min_static, _ = _run(
        teb, cm, np.array([0.0, 0.0, 0.0]), np.array([6.0, 0.0, 0.0]), [], 90, cx, cr
    )
    assert min_static >= teb.p.min_obstacle_dist_m - 0.05
    assert np.linalg.norm(robot[:2] - [6.0, 0.0]) < 0.3


def test_warm_start_and_time_optimality():
    teb, _, _ = _teb()
    cm = _hall()
    path, _ = _local_path(np.zeros(3), np.array([3.0, 0.0, 0.0]))
    b1 = teb.plan(np.zeros(3), np.zeros(3), path, cm.distance_at, [], stop_at_goal=True)
    b2 = teb.plan(np.zeros(3), np.zeros(3), path, cm.distance_at, [], stop_at_goal=True)
    assert b2.info["cost"] <= b1.info["cost"] + 1e-9
    # 3 m from rest to rest at <= 0.5 m/s and 0.5 m/s^2: at least 7 s, and not much more
    assert 6.8 <= b2.info["duration_s"] <= 9.0
    assert b2.info["max_speed_mps"] == pytest.approx(0.5, abs=0.05)
    assert np.all(np.abs(b2.poses[:, 1]) < 0.02)  # straight


# ---------------------------------------------------------------------- people (issue 11)
D2, D3 = 0.8, 0.4  # handle and person behind the base along its path (Alg. 1) [m]
BODY_R = 0.22  # a pedestrian's body disc (emulator default body_radius_m) [m]


def _people_teb(**kw):
    fp = GuidedFootprint()
    cx, cr = fp.base_circles()
    teb = TebPlanner(TebParams(**kw), cx, cr, fp.person_radius_m, D2 + D3, fp.arm_radius_m, D2)
    return teb, fp, cx, cr


def _corridor(width_m: float):
    h = width_m / 2
    walls = [(-4, -h, 14, -h, 0.1), (-4, h, 14, h, 0.1), (-4, -h, -4, h, 0.1), (14, -h, 14, h, 0.1)]
    return Costmap.from_map(CostmapParams(), 0.34, map_from_geometry(walls, []))


def _behind(trail: np.ndarray, lag: float) -> np.ndarray:
    """The point ``lag`` [m] of arc behind the end of the polyline ``trail``."""
    seg = np.linalg.norm(np.diff(trail, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    a = s[-1] - lag
    return np.array([np.interp(a, s, trail[:, 0]), np.interp(a, s, trail[:, 1])])


def _person_obstacle(ped, t, **unc):
    x, y, vx, vy = ped[0] + ped[2] * t, ped[1] + ped[3] * t, ped[2], ped[3]
    return DynamicObstacle(x, y, vx, vy, BODY_R + 0.03, id=7, **unc)


def _run_people(teb, fp, cm, goal, ped, steps, unc):
    """Closed loop with a pedestrian (x, y, vx, vy) at constant velocity; the base's past path
    carries the handle (D2) and the person (D2 + D3). Returns the smallest clearances [m] of
    base (rectangle), arm (handle disc) and person (disc) to the pedestrian's body, the base's
    largest lateral offset [m] and the distance to the pedestrian when it reached 0.3 m of it."""
    robot, vel, t = np.zeros(3), np.zeros(3), 0.0
    trail = [np.array([-2.0, 0.0]), np.zeros(2)]
    out = {"base": np.inf, "arm": np.inf, "person": np.inf, "y_max": 0.0, "start_dist": None}
    for _ in range(steps):
        path, final = _local_path(robot, goal)
        obs = [_person_obstacle(ped, t, **unc)]
        band = teb.plan(robot, vel, path, cm.distance_at, obs, final, np.array(trail))
        new = np.array([np.interp(DT, band.times, band.poses[:, k]) for k in range(3)])
        vel, robot, t = (new - robot) / DT, new, t + DT
        trail.append(robot[:2].copy())
        o = np.array([ped[0] + ped[2] * t, ped[1] + ped[3] * t])
        c, s = math.cos(robot[2]), math.sin(robot[2])
        d = o - robot[:2]
        bx, by = c * d[0] + s * d[1], -s * d[0] + c * d[1]
        base = math.hypot(max(abs(bx) - fp.half_length_m, 0), max(abs(by) - fp.half_width_m, 0))
        tr = np.array(trail)
        arm = np.hypot(*(_behind(tr, D2) - o)) - fp.arm_radius_m
        person = np.hypot(*(_behind(tr, D2 + D3) - o)) - fp.person_radius_m
        for k, v in (("base", base), ("arm", arm), ("person", person)):
            out[k] = min(out[k], v - BODY_R)
        if abs(robot[1]) > 0.3 and out["start_dist"] is None:
            out["start_dist"] = float(np.hypot(*d))
        out["y_max"] = max(out["y_max"], abs(robot[1]))
        if o[0] < robot[0] - 4.0:
            break
    return out


UNC = {"sigma0_m": 0.04, "sigma_growth_mps": 0.5, "n_sigma": 1.0, "sigma_max_m": 0.3}
HEAD_ON = (9.0, 0.2, -0.9, 0.0)  # 0.9 m/s head-on, 0.2 m off the robot's line


def test_head_on_pedestrian_in_a_4_m_hall_base_arm_and_person_sidestep_early():
    teb, fp, _, _ = _people_teb()
    cm = _corridor(4.0)
    goal = np.array([12.0, 0.0, 0.0])
    out = _run_people(teb, fp, cm, goal, HEAD_ON, 120, UNC)
    # measured: base 0.66, arm 0.87, person 0.68 m from the body; the sidestep (0.3 m off
    # the line) began 4.2 m from the pedestrian, 1.05 m aside at most
    assert out["base"] >= 0.4 and out["arm"] >= 0.4 and out["person"] >= 0.4, out
    assert out["start_dist"] is not None and out["start_dist"] >= 3.0, out
    ref, fp, _, _ = _people_teb(include_dynamic_obstacles=False)
    blind = _run_people(ref, fp, cm, goal, HEAD_ON, 120, UNC)
    assert min(blind["base"], blind["arm"], blind["person"]) < 0.0  # without people: contact


def test_uncertainty_inflates_the_people_discs_and_the_sidestep():
    o = DynamicObstacle(0.0, 0.0, 1.0, 0.0, 0.25, **UNC)
    r = o.radius_at(np.array([0.0, 0.2, 0.5, 1.0, 5.0]))
    assert r == pytest.approx([0.29, 0.39, 0.54, 0.55, 0.55])  # 0.25 + min(0.04 + 0.5 t, 0.3)
    cm = _corridor(4.0)
    goal = np.array([12.0, 0.0, 0.0])
    teb, fp, _, _ = _people_teb()
    sure = _run_people(teb, fp, cm, goal, HEAD_ON, 120, {})
    teb, fp, _, _ = _people_teb()
    unsure = _run_people(teb, fp, cm, goal, HEAD_ON, 120, UNC)
    # the 0.3 m of uncertainty moves the band (and base, arm, person) that much farther away
    assert unsure["y_max"] >= sure["y_max"] + 0.15, (sure, unsure)
    assert unsure["base"] >= sure["base"] + 0.15, (sure, unsure)


def test_people_clearance_places_arm_and_person_behind_the_base():
    teb, fp, _, _ = _people_teb()
    poses = np.column_stack([np.linspace(0, 3, 11), np.zeros(11), np.zeros(11)])
    band = Band(poses, np.full(10, 0.6))
    teb._trail = np.array([[-3.0, 0.0], [0.0, 0.0]])
    # a person standing 0.8 m beside where the guided person is now (x = -1.2 on the trail)
    obs = [DynamicObstacle(-1.2, 0.8, 0.0, 0.0, 0.25, id=3)]
    pc = teb.people_clearance(band, obs)
    assert pc["people_clearance_part"][0] == "person" and pc["people_clearance_id"][0] == 3
    assert pc["people_clearance_m"][0] == pytest.approx(0.8 - fp.person_radius_m - 0.25)
    # 1.8 s later (pose 3 at x = 0.9) the handle (D2 behind: x = 0.1) is nearest
    d_arm = math.hypot(0.1 + 1.2, 0.8) - fp.arm_radius_m - 0.25
    d_person = math.hypot(-0.3 + 1.2, 0.8) - fp.person_radius_m - 0.25
    assert pc["people_clearance_m"][3] == pytest.approx(min(d_arm, d_person))
    # a moving person is compared at each pose's time
    walker = [DynamicObstacle(0.0, 5.0, 0.5, -5.0 / 3.0, 0.25, id=4)]  # at (1.5, 0) at t = 3 s
    pc = teb.people_clearance(band, walker)
    assert pc["people_clearance_m"][5] == pytest.approx(-cr_overlap(fp, teb, 1.5))


def cr_overlap(fp, teb, x):
    """Depth [m] of a 0.25 m disc at (x, 0) inside the base circle centred nearest it at
    pose (x, 0, 0): the circles' radius plus 0.25 minus the centre distance."""
    return teb.cr + 0.25 - float(np.min(np.abs(teb.cx)))


def test_path_progress_is_arc_length_and_negative_behind_the_start():
    from adaptive_guide.navigation.teb import path_progress

    poly = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    s = path_progress(np.array([[1.0, 0.3], [2.2, 1.0], [-0.4, 0.1], [3.0, 3.0]]), poly)
    np.testing.assert_allclose(s, [1.0, 3.0, -0.4, 4.0], atol=1e-12)


def test_a_band_folded_behind_the_robot_is_started_over_from_the_path():
    """The robot has moved 0.6 m on while the warm band stayed behind (held by the TTC guard):
    the pruning keeps the fold (its nearest pose is the start), the backward check drops it."""
    from adaptive_guide.navigation.teb import REINIT_BACKWARD_M

    teb = _teb()[0]
    path = np.column_stack([np.linspace(0.3, 3.0, 10), np.zeros(10), np.zeros(10)])
    old = np.array([[0.0, 0.0, 0.0], [-0.45, 0.1, 0.0], [-0.4, 0.15, 0.0], [0.5, 0.0, 0.0],
                    [1.5, 0.0, 0.0], [3.0, 0.0, 0.0]])  # fmt: skip
    teb.band = Band(old, np.full(5, 0.3))
    b = teb._warm(np.array([0.0, 0.0, 0.0]), path)
    assert np.all(b.poses[1:, 0] > -REINIT_BACKWARD_M)  # started over along the path
    # a band only slightly behind (within the tolerance) is kept as the warm start
    old[1:3, 0] = -0.1
    teb.band = Band(old, np.full(5, 0.3))
    b = teb._warm(np.array([0.0, 0.0, 0.0]), path)
    assert b.poses[1, 0] == pytest.approx(-0.1)
