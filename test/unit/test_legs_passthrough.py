"""Scan -> points -> base frame -> passthrough (paper Sec. II-D)."""

import math

import numpy as np

from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import passthrough_mask, ranges_to_points


def test_bad_ranges_are_dropped_and_counted():
    r = np.array([1.0, np.nan, np.inf, -np.inf, 0.01, 30.0, 2.0, -1.0])
    sp = ranges_to_points(r, 0.0, 0.1, range_min_m=0.05, range_max_m=10.0)
    assert sp.n_beams == 8
    assert sp.n_nonfinite == 3
    assert sp.n_out_of_range == 3  # 0.01, 30.0, -1.0
    assert len(sp.points) == 2
    # beam 6 at 0.6 rad, 2 m
    np.testing.assert_allclose(sp.points[1], [2 * math.cos(0.6), 2 * math.sin(0.6)], atol=1e-12)


def test_non_finite_angles_and_empty_scan_give_no_points():
    assert len(ranges_to_points(np.ones(5), math.nan, 0.1, 0.0, 10.0).points) == 0
    assert len(ranges_to_points(np.ones(5), 0.0, math.inf, 0.0, 10.0).points) == 0
    sp = ranges_to_points(np.array([]), 0.0, 0.1, 0.0, 10.0)
    assert sp.n_beams == 0 and len(sp.points) == 0


def test_pose2d_moves_points_into_the_base_frame():
    # rear_laser of urdf/adaptive_guide.urdf: (-0.45, -0.27), yaw -135 deg
    rear = Pose2D(-0.45, -0.27, -3 * math.pi / 4)
    p = rear.apply(np.array([[1.0, 0.0]]))  # 1 m along the laser's x axis
    np.testing.assert_allclose(p[0], [-0.45 - math.sqrt(0.5), -0.27 - math.sqrt(0.5)], atol=1e-12)


def test_angle_window_may_cross_pi():
    pts = np.array([[-1.4, 0.0], [-1.0, 0.9], [1.4, 0.0], [-1.0, -0.9], [0.0, -1.4], [-0.3, 0.0]])
    keep = passthrough_mask(pts, 0.65, 2.6, 2.0, 4.283)  # behind, +-65 deg around -x
    assert keep.tolist() == [True, True, False, True, False, False]  # last: range 0.3 < 0.65


def test_full_circle_window_keeps_every_bearing_in_range():
    a = np.linspace(-math.pi, math.pi, 17)
    pts = np.column_stack((np.cos(a), np.sin(a)))
    assert passthrough_mask(pts, 0.5, 1.5, -math.pi, math.pi).all()
    assert not passthrough_mask(pts * 2.0, 0.5, 1.5, -math.pi, math.pi).any()
