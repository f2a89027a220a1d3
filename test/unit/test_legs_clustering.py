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


def test_dbscan_labels_equal_scikit_learns():
    """legs.clustering.dbscan_labels is scikit-learn's DBSCAN (labels and their numbering,
    border points to the lowest-numbered cluster) on scan-like and tie-prone point sets."""
    from sklearn.cluster import DBSCAN

    from adaptive_guide.legs.clustering import dbscan_labels

    rng = np.random.default_rng(7)
    cases = 0
    for trial in range(400):
        n = int(rng.integers(1, 300))
        k = int(rng.integers(1, 8))
        centres = rng.uniform(-5.0, 5.0, (k, 2))
        pts = centres[rng.integers(0, k, n)] + rng.normal(0.0, rng.uniform(0.02, 0.3), (n, 2))
        if trial % 4 == 0:  # on a 5 cm grid: duplicates and distances exactly eps
            pts = np.round(pts / 0.05) * 0.05
        for eps in (float(rng.uniform(0.03, 0.3)), 0.05, 0.1):
            ms = int(rng.integers(1, 8))
            ref = DBSCAN(eps=eps, min_samples=ms, algorithm="ball_tree").fit_predict(pts)
            got = dbscan_labels(pts, eps, ms)
            assert np.array_equal(got, ref), (trial, eps, ms)
            cases += 1
    assert cases == 1200
    # a border point (x = 0.35 m, 2 neighbours) between two clusters joins the first one sklearn
    # expands: the cluster of the lowest-index core point (here the right one, listed first)
    right = [[0.5, 0.0], [0.55, 0.0], [0.6, 0.0], [0.65, 0.0], [0.7, 0.0]]
    left = [[0.0, 0.0], [0.05, 0.0], [0.1, 0.0], [0.15, 0.0], [0.2, 0.0]]
    pts = np.array(right + [[0.35, 0.0]] + left)
    got = dbscan_labels(pts, 0.151, 4)
    assert got.tolist() == DBSCAN(eps=0.151, min_samples=4).fit_predict(pts).tolist()
    assert got.tolist() == [0] * 5 + [0] + [1] * 5
    assert dbscan_labels(np.zeros((0, 2)), 0.1, 3).shape == (0,)
