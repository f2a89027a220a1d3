"""Timed elastic band: in closed loop (the robot executes the first 0.2 s of each band) the base
keeps its minimum clearance from a pedestrian crossing its path (predicted at constant
velocity) and from static obstacles, within the velocity limits; warm start; the time term."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.map_io import map_from_geometry
from adaptive_guide.navigation.teb import DynamicObstacle, TebParams, TebPlanner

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
