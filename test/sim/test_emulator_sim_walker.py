"""Emulator (PyBullet DIRECT): the walker's legs in the scans, the handle drags the walker,
free-walking drift equals the pure model's, pedestrians, determinism."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet
import pytest

from adaptive_guide.emulator import Emulator, EmulatorParams, subject
from adaptive_guide.emulator.config import LidarParams
from adaptive_guide.emulator.scenario import Scenario, load_scenario
from adaptive_guide.emulator.walker import Walker

pytestmark = pytest.mark.sim


def odom_points(emu: Emulator, name: str) -> np.ndarray:
    s = emu.last_scans[name]
    f = emu.base_frame().compose(emu.static_frames()[f"{name}_laser"])
    pts = s.points()
    c, sn = math.cos(f.yaw), math.sin(f.yaw)
    return np.column_stack(
        (f.x + c * pts[:, 0] - sn * pts[:, 1], f.y + sn * pts[:, 0] + c * pts[:, 1])
    )


def leg_clusters(emu: Emulator) -> list[np.ndarray]:
    """Scan points (both scanners, odom) near each true leg centre."""
    pts = np.vstack([odom_points(emu, "front"), odom_points(emu, "rear")])
    legs = np.array(emu.human_legs())
    d = np.linalg.norm(pts[:, None, :] - legs[None, :, :], axis=2)
    near = d.min(axis=1) < 0.15
    owner = d.argmin(axis=1)
    return [pts[near & (owner == i)] for i in range(2)]


def test_walker_legs_are_two_leg_width_clusters_that_move_with_the_gait(bullet):
    _, cid = bullet
    sid = 6
    r = subject(sid).leg_radius_m
    emu = Emulator(cid, EmulatorParams(), Scenario(), subject_id=sid, seed=0)
    emu.walker.holding = False  # walks away behind the robot... turned around to face it
    emu.walker.theta = math.pi
    assert 0.3 < emu.walker_clearance() < 1.0  # legs about 0.7 m behind the chassis
    emu.step(0.5)
    sep_along = []
    for _ in range(12):
        emu.step(0.08)
        clusters = leg_clusters(emu)
        assert [len(c) >= 4 for c in clusters] == [True, True]
        legs = np.array(emu.human_legs())
        for c, leg in zip(clusters, legs, strict=True):
            width = np.max(np.linalg.norm(c[:, None] - c[None], axis=2))
            assert 0.8 * r < width < 2 * r + 0.06  # a visible arc of the cylinder
            # points lie on the cylinder's surface (noise 1.5 cm)
            assert np.abs(np.linalg.norm(c - leg, axis=1) - r).mean() < 0.02
        h = emu.walker.theta
        sep_along.append(float((legs[0] - legs[1]) @ (math.cos(h), math.sin(h))))
    # the legs swing past each other: the along-track separation changes sign
    assert min(sep_along) < -0.1 and max(sep_along) > 0.1
    # the walker walked away, behind the robot (-x); its legs were clear of everything
    assert emu.walker_clearance(0.5) == 0.5
    assert emu.human_pose()[0] < -2.0


def test_pulling_the_handle_drags_the_walker(bullet):
    _, cid = bullet
    emu = Emulator(cid, EmulatorParams(), Scenario(), subject_id=2, seed=0)
    x0 = emu.human_pose()[0]
    emu.step(1.0)
    assert abs(emu.human_pose()[0] - x0) < 0.02  # no pull: the guided walker stands
    fx = []
    for _ in range(60):
        emu.step(0.1, cmd_vel=(0.6, 0.0, 0.0))
        fx.append(emu.ee_wrench()[0][0])
    dx_robot = emu.base_pose()[0]
    dx_human = emu.human_pose()[0] - x0
    assert dx_robot > 3.0
    assert dx_human == pytest.approx(dx_robot, abs=0.3)  # followed, lagging a little
    # the person holds back: the hand force on ee_link points backwards in odom, i.e. +x in
    # arm_link0 (which is yawed by pi)
    assert np.mean(fx[20:]) > 2.0
    # a lateral equilibrium shift with lateral stiffness pulls the walker sideways (to -y)
    pos, quat = emu.ee_pose()
    emu.set_stiffness([1000.0, 600.0, 500.0])
    y0 = emu.human_pose()[1]
    emu.set_equilibrium((pos[0], pos[1] + 0.3, pos[2]), quat)  # arm_link0 +y = odom -y
    for _ in range(30):
        emu.step(0.1, cmd_vel=(0.6, 0.0, 0.0))
    assert emu.human_pose()[1] - y0 < -0.1


def test_free_walker_drift_in_the_emulator_is_the_models(bullet):
    """Without guidance the emulated walker is the pure model (whose 10 m drift statistics
    test/unit checks against veering_statistics), step for step, over 10 m."""
    _, cid = bullet
    sid, seed = 9, 3
    prm = dataclasses.replace(EmulatorParams(), walker_holds_handle=False)
    emu = Emulator(cid, prm, Scenario(), subject_id=sid, seed=seed)
    w = emu.walker
    ref = Walker(subject(sid), 0.0, 0.0, 0.0, seed=seed, holding=False)
    x0, y0 = w.x, w.y
    assert ref.theta == w.theta  # the same initial orientation error
    while math.hypot(w.x - x0, w.y - y0) < 10.0:
        emu.step()
        ref.step(emu.dt)
    assert (w.x - x0, w.y - y0) == pytest.approx((ref.x, ref.y), abs=1e-9)
    assert w.steps == ref.steps > 10
    assert emu.base_pose() == (0.0, 0.0, 0.0)  # the robot stood still meanwhile


def test_pedestrian_crosses_and_is_seen(bullet):
    _, cid = bullet
    emu = Emulator(cid, EmulatorParams(), load_scenario("crossing_pedestrian"), subject_id=0)
    ped, bodies = emu.pedestrians[0]
    emu.step(2.0 + 3.0 / 1.1)  # start delay, then 3 m: at the path's centre (5, 0)
    x, y, _, v = ped.state(emu.time)
    assert (x, y) == pytest.approx((5.0, 0.0), abs=0.05)
    assert v == 1.1
    hits = set(emu.get_scan("front", fresh=True).hit_ids.tolist())
    assert set(bodies) <= hits


def _trajectory(seed: int) -> tuple[list, np.ndarray]:
    cid = pybullet.connect(pybullet.DIRECT)
    try:
        emu = Emulator(cid, EmulatorParams(), "corridor_two_turns", subject_id=4, seed=seed)
        traj = []
        for k in range(20):
            emu.step(0.1, cmd_vel=(0.5, 0.0, 0.2 * math.sin(k / 3)))
            traj.append((*emu.base_pose(), *emu.human_pose(), *emu.ee_wrench()[0]))
        return traj, emu.last_scans["front"].ranges.copy()
    finally:
        pybullet.disconnect(cid)


def test_same_seed_same_trajectory():
    a, sa = _trajectory(7)
    b, sb = _trajectory(7)
    c, sc = _trajectory(8)
    assert a == b
    assert np.array_equal(sa, sb)
    assert a != c and not np.array_equal(sa, sc)


def test_min_clearance_sees_a_contact(bullet):
    _, cid = bullet
    emu = Emulator(
        cid,
        dataclasses.replace(EmulatorParams(), lidar=LidarParams(rate_hz=5.0)),
        "corridor_two_turns",
        subject_id=0,
    )
    assert emu.min_clearance() > 0.5  # start in the corridor, 1.2 m to the walls
    while emu.base_pose()[1] < 0.80:  # drive left toward the wall (inner face at y = 1.15)
        emu.step(0.01, cmd_vel=(0.0, 0.5, 0.0))
    assert 0.0 < emu.min_clearance() < 0.05  # the chassis' side is at y + 0.3075
    while emu.base_pose()[1] < 0.95:
        emu.step(0.01, cmd_vel=(0.0, 0.5, 0.0))
    assert emu.min_clearance() < 0.0
    assert emu.walker_clearance() == 1.0  # no walker
