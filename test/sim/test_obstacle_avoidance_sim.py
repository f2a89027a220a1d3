"""The obstacle avoidance in the emulator (PyBullet DIRECT, no ROS): the corridor with two 90°
turns (config/scenarios/corridor_two_turns.yaml) plus a pedestrian who crosses leg 1 in front
of the robot and walks back along it. The planner core gets the emulator's two LiDAR scans,
odometry and the walker's position (as /human_pose would give it); the base follows the
elastic band (move_base style: band velocity -> /cmd_vel); the walker (subject 1) holds the
handle behind. Checks: the goal is reached (SUCCEEDED), the base and arm never touch a wall or
box, the base keeps its distance from the pedestrian, the walker is not marked an obstacle."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from adaptive_guide.emulator import Emulator, EmulatorParams, load_scenario
from adaptive_guide.emulator.scenario import PedestrianSpec
from adaptive_guide.navigation.map_io import map_from_scenario
from adaptive_guide.navigation.planner import ACTIVE, SUCCEEDED, NavigationPlanner

pytestmark = pytest.mark.sim

CYCLE_S = 0.1


def _cmd_from_band(targets, times, pose):
    """Base velocity (base_link) that reaches the band's pose at t = CYCLE_S."""
    x = np.interp(CYCLE_S, times, targets[:, 0])
    y = np.interp(CYCLE_S, times, targets[:, 1])
    th = np.interp(CYCLE_S, times, np.unwrap(targets[:, 2]))
    vxw, vyw = (x - pose[0]) / CYCLE_S, (y - pose[1]) / CYCLE_S
    c, s = math.cos(pose[2]), math.sin(pose[2])
    wz = math.remainder(th - pose[2], math.tau) / CYCLE_S
    return c * vxw + s * vyw, -s * vxw + c * vyw, wz


def test_corridor_two_turns_with_a_crossing_pedestrian(bullet):
    _, cid = bullet
    base = load_scenario("corridor_two_turns")
    ped = PedestrianSpec(
        waypoints_m=[[4.5, 1.0], [4.5, -0.8], [-2.0, -0.8]], speed_mps=0.8, start_delay_s=4.0
    )
    scenario = dataclasses.replace(base, pedestrians=[ped])
    emu = Emulator(cid, EmulatorParams(), scenario=scenario, subject_id=1, seed=0)
    frames = emu.static_frames()
    nav = NavigationPlanner()
    nav.set_map(map_from_scenario(scenario))
    g = scenario.goal
    assert nav.set_goal(emu.time, g.x_m, g.y_m, g.yaw_rad)[0] == ACTIVE
    min_clear, min_ped, marked_walker = np.inf, np.inf, 0
    status = ACTIVE
    cmd = (0.0, 0.0, 0.0)
    for _ in range(int(90.0 / CYCLE_S)):
        for _k in range(10):
            scans = emu.step(0.01, cmd_vel=cmd)
            pose = emu.base_pose()
            for sc in scans:
                f = frames[sc.frame_id]
                c, s = math.cos(pose[2]), math.sin(pose[2])
                sensor = (pose[0] + c * f.x - s * f.y, pose[1] + s * f.x + c * f.y, pose[2] + f.yaw)
                nav.add_scan(
                    sc.stamp_s,
                    sensor,
                    np.asarray(sc.ranges, float),
                    sc.angle_min,
                    sc.angle_increment,
                    sc.range_min,
                    sc.range_max,
                )
        pose = np.array(emu.base_pose())
        hp = emu.human_pose()  # what legs_tracker publishes on /human_pose (here ground truth)
        if hp is not None:
            nav.set_human_position(emu.time, hp[0], hp[1])
        vx, vy, wz = emu.base_velocity()
        c, s = math.cos(pose[2]), math.sin(pose[2])
        r = nav.step(emu.time, pose, np.array([c * vx - s * vy, s * vx + c * vy, wz]))
        status = r.status
        min_clear = min(min_clear, emu.min_clearance(0.5))
        # the pedestrian's legs to the base rectangle (ground truth)
        for p_, _bodies in emu.pedestrians:
            for lx, ly in p_.legs(emu.time):
                dx, dy = lx - pose[0], ly - pose[1]
                bx, by = c * dx + s * dy, -s * dx + c * dy
                d = math.hypot(max(abs(bx) - 0.489, 0.0), max(abs(by) - 0.3075, 0.0))
                min_ped = min(min_ped, d - p_.leg_radius_m)
        legs = emu.human_legs()
        if legs is not None:  # obstacle-layer marks on the walker's legs (not the static map)
            cm = nav.costmap
            cells = cm.world_to_cell(np.array(legs))
            ok = cm.in_bounds(cells)
            marked_walker += int(cm.marks[cells[ok, 1], cells[ok, 0]].any())
        if status != ACTIVE:
            break
        cmd = (
            _cmd_from_band(r.targets, r.target_times_s, pose)
            if len(r.targets) > 1
            else (0.0, 0.0, 0.0)
        )
    final = np.array(emu.base_pose())
    assert status == SUCCEEDED, (nav.text, final)
    assert np.hypot(final[0] - g.x_m, final[1] - g.y_m) <= 0.25
    assert min_clear > 0.0  # base and arm never touched a wall or box
    assert min_ped > 0.15  # the crossing pedestrian was avoided
    assert marked_walker == 0  # the guided person is not an obstacle
