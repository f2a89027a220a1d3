"""Emulator (PyBullet DIRECT): base follows cmd_vel within limits and stops on timeout; the arm
holds and tracks its equilibrium; scanners see walls at the right range and not the chassis."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator import Emulator, EmulatorParams
from adaptive_guide.emulator.config import LidarParams
from adaptive_guide.emulator.scenario import PoseSpec, Scenario, Wall

pytestmark = pytest.mark.sim


def params(**lidar) -> EmulatorParams:
    return (
        dataclasses.replace(EmulatorParams(), lidar=LidarParams(**lidar))
        if lidar
        else (EmulatorParams())
    )


def test_base_follows_cmd_vel_within_limits_and_stops_on_timeout(bullet):
    pb, cid = bullet
    emu = Emulator(cid, params(), Scenario(start=PoseSpec(1.0, 2.0, 0.5)), subject_id=0)
    lim = emu.params.base
    for _ in range(150):  # 1.5 s at 0.6 m/s forward, 0.3 m/s left, 0.4 rad/s
        emu.step(0.01, cmd_vel=(0.6, 0.3, 0.4))
    assert emu.base_velocity() == pytest.approx((0.6, 0.3, 0.4), abs=1e-9)
    for _ in range(200):  # over the limits: clamped
        emu.step(0.01, cmd_vel=(5.0, 0.0, -5.0))
    vx, vy, wz = emu.base_velocity()
    assert math.hypot(vx, vy) == pytest.approx(lim.max_linear_speed_mps, abs=1e-6)
    assert wz == pytest.approx(-lim.max_angular_speed_radps, abs=1e-6)
    emu.step(0.01, cmd_vel=(math.nan, 0.0, 0.0))  # dropped: the last valid command stays
    assert emu.base.rejected == 1
    assert emu.base_velocity()[0] == pytest.approx(lim.max_linear_speed_mps)
    # silence: the driver keeps the command for the timeout, then decelerates to a stop
    emu.step(lim.cmd_timeout_s - 0.02)
    assert emu.base_velocity()[0] == pytest.approx(lim.max_linear_speed_mps)
    emu.step(0.05 + lim.max_linear_speed_mps / lim.timeout_decel_mps2)
    assert emu.base_velocity() == (0.0, 0.0, 0.0)
    # the PyBullet body is where the driver says
    emu.get_scan("front", fresh=True)
    pos, orn = pb.getBasePositionAndOrientation(emu.robot.body, physicsClientId=cid)
    x, y, yaw = emu.base_pose()
    assert pos[:2] == pytest.approx((x, y), abs=1e-9)
    assert pb.getEulerFromQuaternion(orn)[2] == pytest.approx(yaw, abs=1e-9)


def test_arm_holds_its_posture_and_tracks_the_equilibrium(bullet):
    _, cid = bullet
    emu = Emulator(cid, params(), Scenario(), subject_id=0)
    p0, q0 = emu.ee_pose()
    emu.step(1.0)
    p1, _ = emu.ee_pose()
    assert np.linalg.norm(np.subtract(p1, p0)) < 2e-3  # gravity compensated, no drift
    # 10 cm up and 10 cm to the base's left, given in base_link
    a0 = emu.static_frames()[rd.ARM_BASE_LINK]
    target_b = np.add(a0.to_parent(p0), (0.0, 0.1, 0.1))
    assert emu.set_equilibrium(target_b, a0.quat_to_parent(q0), frame="base_link")
    emu.set_stiffness([1000.0, 1000.0, 1000.0])
    emu.step(3.0)
    got_b = a0.to_parent(emu.ee_pose()[0])
    assert np.linalg.norm(np.subtract(got_b, target_b)) < 0.01
    assert not emu.set_equilibrium((0, 0, 0), (0, 0, 0, 1), frame="map")
    assert not emu.set_equilibrium((math.nan, 0, 0), (0, 0, 0, 1))


def test_lidar_sees_a_wall_at_the_right_range(bullet):
    _, cid = bullet
    wall = Wall(x0_m=3.0, y0_m=-5.0, x1_m=3.0, y1_m=5.0, thickness_m=0.1)
    emu = Emulator(
        cid, params(noise_sigma_m=0.0, dropout_prob=0.0), Scenario(walls=[wall]), subject_id=0
    )
    scan = emu.get_scan("front", fresh=True)
    assert scan.frame_id == "front_laser"
    assert len(scan.ranges) == 541
    assert scan.angle_min == pytest.approx(math.radians(-135.0))
    assert scan.angle_increment == pytest.approx(math.radians(0.5))
    lf = emu.static_frames()["front_laser"]
    a = scan.angle_min + scan.angle_increment * np.arange(len(scan.ranges))
    # the beam along base_link +x is at laser angle -yaw_mount (-45 deg)
    i = int(np.argmin(np.abs(a + lf.yaw)))
    assert scan.ranges[i] == pytest.approx(3.0 - 0.05 - lf.x, abs=1e-3)
    # every beam that hits the wall hits it at x = 2.95 in base_link
    ok = np.isfinite(scan.ranges)
    xb = lf.x + scan.ranges[ok] * np.cos(a[ok] + lf.yaw)
    assert ok.sum() > 100
    assert np.allclose(xb, 2.95, atol=2e-3)
    # the rear scanner sees the wall only along the robot's right side (its field's edge
    # beam points forward there), at the same x; neither sees its own chassis
    rear = emu.get_scan("rear", fresh=True)
    rf = emu.static_frames()["rear_laser"]
    ok = np.isfinite(rear.ranges)
    xb = rf.x + rear.ranges[ok] * np.cos(a[ok] + rf.yaw)
    assert 90 < ok.sum() < 120  # base-frame beams in (-54 deg, 0]: tan = 4.73 / 3.4
    assert np.allclose(xb, 2.95, atol=2e-3)
    assert emu.robot.body not in set(scan.hit_ids.tolist()) | set(rear.hit_ids.tolist())


def test_lidar_noise_and_dropouts_as_configured(bullet):
    _, cid = bullet
    walls = [
        Wall(x0_m=-6, y0_m=-6, x1_m=6, y1_m=-6),
        Wall(x0_m=6, y0_m=-6, x1_m=6, y1_m=6),
        Wall(x0_m=6, y0_m=6, x1_m=-6, y1_m=6),
        Wall(x0_m=-6, y0_m=6, x1_m=-6, y1_m=-6),
    ]
    emu = Emulator(
        cid, params(noise_sigma_m=0.02, dropout_prob=0.05), Scenario(walls=walls), subject_id=0
    )
    errs, drops, n = [], 0, 0
    for _ in range(10):
        s = emu.get_scan("front", fresh=True)
        lf = emu.static_frames()["front_laser"]
        a = s.angle_min + s.angle_increment * np.arange(len(s.ranges)) + lf.yaw
        ox, oy = lf.x, lf.y
        # true range to the square room's inner faces (|x|, |y| = 5.95)
        with np.errstate(divide="ignore"):
            tx = np.where(np.cos(a) > 0, (5.95 - ox) / np.cos(a), (-5.95 - ox) / np.cos(a))
            ty = np.where(np.sin(a) > 0, (5.95 - oy) / np.sin(a), (-5.95 - oy) / np.sin(a))
        true = np.minimum(np.abs(tx), np.abs(ty))
        ok = np.isfinite(s.ranges)
        errs.append(s.ranges[ok] - true[ok])
        drops += (~ok).sum()
        n += ok.size
    e = np.concatenate(errs)
    assert np.std(e) == pytest.approx(0.02, rel=0.1)
    assert abs(np.mean(e)) < 0.003
    assert drops / n == pytest.approx(0.05, abs=0.01)
