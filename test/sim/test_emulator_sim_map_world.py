"""Worlds from maps in PyBullet DIRECT (issue 13 item 2): a wall cell of the map is seen by the
emulated LiDAR where the map puts it relative to the robot (the map frame is the emulator's
odom), with the grid unrotated or rotated; unknown cells are not seen; on the Willow map
every return ends on an occupied cell, and the two-pass cast gives the one-pass ranges."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from adaptive_guide.emulator import Emulator, EmulatorParams
from adaptive_guide.emulator.config import LidarParams
from adaptive_guide.emulator.map_world import gap_to_occupied
from adaptive_guide.emulator.scenario import PoseSpec, Scenario, load_scenario
from adaptive_guide.navigation.map_io import OccupancyMap, save_map
from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.sim

WILLOW = PACKAGE_ROOT.parent / "shared" / "data" / "maps" / "willow-full-0.05.yaml"


def exact_params(**lidar) -> EmulatorParams:
    return dataclasses.replace(
        EmulatorParams(), lidar=LidarParams(noise_sigma_m=0.0, dropout_prob=0.0, **lidar)
    )


def wall_map(rotated: bool) -> OccupancyMap:
    """A 0.1 m thick wall from map x = 3.0 to 3.1 for y in [-3, 3], with a block of unknown
    cells in front of it (x in [1.5, 2.5], y in [-1, 1]); everything else free."""
    res = 0.05
    if not rotated:  # origin (-2, -3): col = (x + 2) / res, row = (y + 3) / res
        data = np.zeros((120, 140), dtype=np.int8)
        data[:, 100:102] = 100
        data[40:80, 70:90] = -1
        return OccupancyMap(data, res, -2.0, -3.0)
    # yaw pi/2 about origin (5, -3): grid x along map +y, grid y along map -x, so
    # x = 5 - (row + 1/2) res and y = -3 + (col + 1/2) res
    data = np.zeros((140, 120), dtype=np.int8)
    data[38:40, :] = 100
    data[50:70, 40:80] = -1
    return OccupancyMap(data, res, 5.0, -3.0, origin_yaw_rad=math.pi / 2)


@pytest.mark.parametrize("rotated", [False, True])
def test_a_map_wall_is_seen_where_the_map_puts_it(bullet, tmp_path, rotated):
    _, cid = bullet
    path = save_map(wall_map(rotated), tmp_path / "wall.yaml")
    scn = Scenario(map=str(path), start=PoseSpec(0.0, 0.0, 0.0), goal=PoseSpec(1.0, 0.0, 0.0))
    assert scn.grid.origin_yaw_rad == (math.pi / 2 if rotated else 0.0)
    emu = Emulator(cid, exact_params(), scn, subject_id=0)
    assert emu.world.map_box_count == 1  # one wall, one box: the unknown block adds none
    assert emu.lidars["front"].near_pass_m == 8.0
    scan = emu.get_scan("front", fresh=True)
    lf = emu.static_frames()["front_laser"]
    a = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))
    # the beam along base_link +x hits the wall's near face at x = 3.0 (the robot at 0, 0)
    i = int(np.argmin(np.abs(a + lf.yaw)))
    assert scan.ranges[i] == pytest.approx(3.0 - lf.x, abs=1e-3)
    # every return is on that face, none on the unknown block at x 1.5-2.5 in front of it
    ok = np.isfinite(scan.ranges)
    xb = lf.x + scan.ranges[ok] * np.cos(a[ok] + lf.yaw)
    yb = lf.y + scan.ranges[ok] * np.sin(a[ok] + lf.yaw)
    assert ok.sum() > 100
    assert np.allclose(xb, 3.0, atol=2e-3)
    assert np.abs(yb).max() > 2.0  # the wall is seen on both sides of the unknown block


def test_the_robot_sees_the_map_wall_relative_to_its_own_pose(bullet, tmp_path):
    # odom = the map frame: a robot started at (1, 0.5) facing -x sees the same wall behind it
    _, cid = bullet
    path = save_map(wall_map(False), tmp_path / "wall.yaml")
    scn = Scenario(map=str(path), start=PoseSpec(1.0, 0.5, math.pi), goal=PoseSpec(0.0, 0.0))
    emu = Emulator(cid, exact_params(), scn, subject_id=0)
    assert emu.base_pose() == pytest.approx((1.0, 0.5, math.pi))
    rear = emu.get_scan("rear", fresh=True)
    rf = emu.static_frames()["rear_laser"]
    a = rear.angle_min + rear.angle_increment * np.arange(len(rear.ranges))
    ok = np.isfinite(rear.ranges)
    # base_link x of the returns: the wall at map x = 3.0 is 2.0 m behind the base
    xb = rf.x + rear.ranges[ok] * np.cos(a[ok] + rf.yaw)
    assert ok.sum() > 50
    assert np.allclose(xb, -2.0, atol=2e-3)


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not there")
def test_willow_returns_end_on_occupied_cells_and_two_passes_equal_one(bullet):
    pb, cid = bullet
    scn = load_scenario("willow_walk")
    emu = Emulator(cid, exact_params(), scn, subject_id=0)
    assert emu.world.map_box_count == 6308
    emu.step(0.5, cmd_vel=(0.5, 0.0, 0.1))  # off the start pose: the odom frame carries the base
    grid = scn.grid
    for name in ("front", "rear"):
        scan = emu.get_scan(name, fresh=True)
        lf = emu._in_odom(emu.lidars[name].mount)  # the laser in odom = the map frame
        a = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges)) + lf.yaw
        ok = np.isfinite(scan.ranges)
        assert ok.sum() > 200
        # every return ends on the surface of an occupied cell of the map (within 1 mm)
        r = scan.ranges[ok].astype(float)
        x, y = lf.x + r * np.cos(a[ok]), lf.y + r * np.sin(a[ok])
        gaps = [gap_to_occupied(grid, xi, yi) for xi, yi in zip(x, y, strict=True)]
        assert max(gaps) < 1e-3
    # the same scan in one pass (map_near_pass_m 0) has the same ranges
    cid2 = pb.connect(pb.DIRECT)
    try:
        one = Emulator(cid2, exact_params(map_near_pass_m=0.0), scn, subject_id=0)
        one.step(0.5, cmd_vel=(0.5, 0.0, 0.1))
        assert one.lidars["front"].near_pass_m == 0.0
        r2, r1 = emu.get_scan("front", fresh=True).ranges, one.get_scan("front", fresh=True).ranges
        np.testing.assert_allclose(r2, r1, atol=1e-5)
        assert np.isfinite(r1).sum() == np.isfinite(r2).sum()
    finally:
        pb.disconnect(cid2)
