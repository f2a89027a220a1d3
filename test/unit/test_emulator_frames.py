"""The emulator's frames in the geometry vocabulary (pure): arm_link0 of the URDF, a scenario
pose."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator.scenario import PoseSpec
from adaptive_guide.geometry import Pose2D, YawFrame, quat_from_yaw, yaw_from_quat


def test_arm_frame_maps_points_both_ways_and_composes():
    arm0 = YawFrame(-0.2, 0.0, 0.581, math.pi)  # arm_link0 in base_link (URDF)
    p = (0.6, 0.1, 0.36)
    b = arm0.to_parent(p)
    assert b == pytest.approx((-0.8, -0.1, 0.941))
    assert arm0.from_parent(b) == pytest.approx(p)
    base = YawFrame(1.0, 2.0, 0.0, math.pi / 2)  # base_link in odom
    both = base.compose(arm0)
    assert both.to_parent(p) == pytest.approx(base.to_parent(arm0.to_parent(p)))
    assert both.yaw == pytest.approx(3 * math.pi / 2)  # the plain sum (see YawFrame.compose)
    q = arm0.quat_to_parent(quat_from_yaw(0.2))
    assert yaw_from_quat(arm0.quat_from_parent(q)) == pytest.approx(0.2)


def test_scenario_pose_spec_gives_a_geometry_pose():
    spec = PoseSpec(1.5, -2.0, 0.25)
    pose = spec.pose()
    assert isinstance(pose, Pose2D) and pose == (1.5, -2.0, 0.25)
    assert pose.transform_point(1.0, 0.0) == pytest.approx(
        (1.5 + math.cos(0.25), -2.0 + math.sin(0.25))
    )
