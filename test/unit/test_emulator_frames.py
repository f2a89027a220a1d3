"""Yaw frames and quaternions (pure)."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator.frames import YawFrame, quat_from_yaw, quat_mul, yaw_from_quat


def test_yaw_quaternion_round_trip_and_composition():
    for yaw in (-3.0, -1.0, 0.0, 0.5, 3.1):
        assert yaw_from_quat(quat_from_yaw(yaw)) == pytest.approx(yaw)
    q = quat_mul(quat_from_yaw(0.4), quat_from_yaw(0.3))
    assert yaw_from_quat(q) == pytest.approx(0.7)


def test_frame_maps_points_both_ways_and_composes():
    arm0 = YawFrame(-0.2, 0.0, 0.581, math.pi)  # arm_link0 in base_link (URDF)
    p = (0.6, 0.1, 0.36)
    b = arm0.to_parent(p)
    assert b == pytest.approx((-0.8, -0.1, 0.941))
    assert arm0.from_parent(b) == pytest.approx(p)
    base = YawFrame(1.0, 2.0, 0.0, math.pi / 2)  # base_link in odom
    both = base.compose(arm0)
    assert both.to_parent(p) == pytest.approx(base.to_parent(arm0.to_parent(p)))
    q = arm0.quat_to_parent(quat_from_yaw(0.2))
    assert yaw_from_quat(arm0.quat_from_parent(q)) == pytest.approx(0.2)
