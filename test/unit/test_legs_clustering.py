"""DBSCAN and the leg-like clusters (paper Sec. II-D)."""

import numpy as np

from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import LegsTrackerParams, leg_clusters, ranges_to_points
from adaptive_guide.legs.synthetic import LaserModel, Scene, cast

P = LegsTrackerParams()
LASER = LaserModel()


def clusters_of(scene: Scene, sensor: Pose2D | None = None):
    sensor = sensor or Pose2D()
    r = cast(scene, sensor, LASER)
    sp = ranges_to_points(
        r, LASER.angle_min_rad, LASER.angle_increment_rad, LASER.range_min_m, LASER.range_max_m
    )
    pts = sensor.apply(sp.points)
    return leg_clusters(
        pts,
        np.array([sensor.x, sensor.y]),
        P.dbscan_eps_m,
        P.dbscan_min_samples,
        P.leg_min_width_m,
        P.leg_max_width_m,
        P.leg_min_points,
        P.leg_max_points,
        P.leg_centre_offset_m,
    )


def test_two_legs_give_two_clusters_near_the_leg_axes():
    scene = Scene()
    legs = scene.add_person((1.4, 0.0), heading_rad=np.pi)  # facing the laser, 0.2 m apart
    cl = clusters_of(scene)
    assert len(cl) == 2
    got = sorted((c.centroid for c in cl), key=lambda c: c[1])
    want = sorted(legs, key=lambda c: c[1])
    for g, w in zip(got, want, strict=True):
        # the visible half's centroid moved back by the centre offset: within 1.5 cm of the axis
        assert np.hypot(*(g - w)) < 0.015
    for c in cl:
        assert 0.08 < c.width_m < 0.13  # a 0.12 m leg seen from the front


def test_centre_offset_corrects_the_near_side_bias():
    scene = Scene()
    scene.circles.append((1.5, 0.0, 0.06))
    (c,) = clusters_of(scene)
    # without the offset the centroid lies ~pi/4 * r = 0.047 m in front of the axis
    assert abs(c.centroid[0] - 1.5) < 0.01
    assert abs((c.centroid[0] - P.leg_centre_offset_m) - (1.5 - np.pi / 4 * 0.06)) < 0.01


def test_wall_is_not_a_leg_and_sparse_clutter_is_noise():
    scene = Scene(segments=[(2.0, -1.5, 2.0, 1.5)])  # a 3 m wall
    scene.circles.append((6.0, 3.0, 0.02))  # a thin pole far away: 1-2 returns
    assert clusters_of(scene) == []


def test_two_legs_together_make_one_wide_cluster():
    scene = Scene()
    scene.add_person((1.2, 0.0), heading_rad=np.pi, stance_width_m=0.12)  # legs touching
    (c,) = clusters_of(scene)
    assert c.width_m >= P.merged_legs_min_width_m
    assert abs(c.centroid[1]) < 0.01
