"""PoseHistory: arc-length bound and the "pose at distance D" interpolation of Algorithm 1."""

import math

import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.history import PoseHistory


def straight(h: PoseHistory, length_m: float, step_m: float = 0.05, yaw: float = 0.0):
    n = round(length_m / step_m)
    for i in range(n + 1):
        h.append(Pose2D(i * step_m * math.cos(yaw), i * step_m * math.sin(yaw), yaw))


def test_interpolates_the_crossing_on_a_straight_line():
    h = PoseHistory(5.0, 0.02)
    straight(h, 2.0, 0.3)  # samples at 0, 0.3, ..., 1.8: D = 0.8 falls between 0.9 and 1.2
    p = h.at_distance(0.8, 1.8, 0.0)
    assert p.x == pytest.approx(1.0, abs=1e-12)
    assert p.y == pytest.approx(0.0, abs=1e-12)
    assert p.yaw == pytest.approx(0.0, abs=1e-12)  # x along the motion


def test_crossing_is_exact_euclidean_distance_on_a_curve():
    h = PoseHistory(10.0, 0.01)
    for i in range(200):  # quarter circle of radius 2 m, counter-clockwise
        a = 0.5 * math.pi * i / 199
        h.append(Pose2D(2 * math.cos(a), 2 * math.sin(a), a + 0.5 * math.pi))
    ref = h.newest
    p = h.at_distance(0.8, ref.x, ref.y)
    assert math.hypot(p.x - ref.x, p.y - ref.y) == pytest.approx(0.8, abs=1e-9)
    assert math.hypot(p.x, p.y) == pytest.approx(2.0, abs=2e-4)  # on the arc (chord sag)
    # motion direction is the tangent, counter-clockwise: yaw = angle + pi/2
    assert p.yaw == pytest.approx(math.atan2(p.y, p.x) + 0.5 * math.pi, abs=0.01)


def test_shorter_than_d_extrapolates_back_along_the_oldest_heading():
    h = PoseHistory(5.0, 0.02)
    yaw = 0.5
    straight(h, 0.3, 0.05, yaw)  # 0.3 m long, D = 0.8
    ref = h.newest
    p = h.at_distance(0.8, ref.x, ref.y)
    assert math.hypot(p.x - ref.x, p.y - ref.y) == pytest.approx(0.8, abs=1e-12)
    assert p.x == pytest.approx(-0.5 * math.cos(yaw), abs=1e-12)
    assert p.y == pytest.approx(-0.5 * math.sin(yaw), abs=1e-12)
    assert p.yaw == pytest.approx(yaw)


def test_single_sample_at_startup_gives_the_point_d_behind():
    h = PoseHistory(5.0, 0.02)
    h.append(Pose2D(1.0, 2.0, math.pi / 2))
    p = h.at_distance(0.8, 1.0, 2.0)
    assert (p.x, p.y, p.yaw) == pytest.approx((1.0, 1.2, math.pi / 2), abs=1e-12)


def test_bounded_by_arc_length_and_spacing():
    h = PoseHistory(2.0, 0.05)
    straight(h, 100.0, 0.01)  # 10001 poses offered, 1 cm apart
    assert 2.0 <= h.length_m < 2.0 + 0.05 + 1e-9
    assert len(h) <= 2.0 / 0.05 + 2
    assert 100.0 - 0.05 < h.poses()[-1].x <= 100.0 + 1e-9  # newest kept within the spacing


def test_ignores_nan_and_empty_history():
    h = PoseHistory(2.0, 0.05)
    assert h.at_distance(0.8, 0.0, 0.0) is None
    assert not h.append(Pose2D(float("nan"), 0.0, 0.0))
    assert len(h) == 0
    h.append(Pose2D(0.0, 0.0, 0.0))
    assert h.at_distance(float("nan"), 0.0, 0.0) is None


def test_rejects_bad_bounds():
    with pytest.raises(ValueError):
        PoseHistory(0.1, 0.2)


def test_stamped_buffer_interpolates_and_bounds():
    from adaptive_guide.guidance.history import StampedPoseBuffer

    b = StampedPoseBuffer(max_age_s=1.0)
    b.add(0.0, Pose2D(0.0, 0.0, 3.0))
    b.add(0.1, Pose2D(1.0, 2.0, -3.0))  # yaw wraps through pi
    p = b.at(0.05)
    assert (p.x, p.y) == pytest.approx((0.5, 1.0))
    assert abs(p.yaw) == pytest.approx(math.pi, abs=1e-9)
    assert b.at(0.15) == Pose2D(1.0, 2.0, -3.0)  # within tolerance of the newest
    assert b.at(0.5) is None
    for i in range(100):
        b.add(0.2 + 0.1 * i, Pose2D(0.0, 0.0, 0.0))
    assert len(b) <= 11
