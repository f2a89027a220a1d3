"""Costmap layers: inflation values (costmap_2d formula), marking and ray-traced clearing of an
obstacle that moved (ros-planning/navigation issue 808), expiry, OccupancyGrid translation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.costmap import (
    INSCRIBED,
    LETHAL,
    UNKNOWN,
    Costmap,
    CostmapParams,
)
from adaptive_guide.navigation.map_io import OccupancyMap


def _empty(size=4.0, res=0.05, **kw):
    n = int(round(size / res))
    m = OccupancyMap(np.zeros((n, n), dtype=np.int8), res, 0.0, 0.0)
    return Costmap.from_map(CostmapParams(**kw), 0.34, m)


def test_inflation_values_follow_the_costmap_2d_formula():
    p = dict(inflation_radius_m=1.0, cost_scaling_factor=3.0)
    cm = _empty(**p)
    data = np.zeros((80, 80), dtype=np.int8)
    data[40, 40] = 100  # one obstacle cell, centre (2.025, 2.025)
    cm.set_static(OccupancyMap(data, 0.05, 0.0, 0.0))
    cost = cm.cost
    rows, cols = np.mgrid[0:80, 0:80]
    d = 0.05 * np.hypot(rows - 40, cols - 40)
    assert cost[40, 40] == LETHAL
    assert np.all(cost[(d > 0) & (d <= 0.34)] == INSCRIBED)
    band = (d > 0.34) & (d <= 1.0)
    expect = np.floor(252.0 * np.exp(-3.0 * (d[band] - 0.34)))
    np.testing.assert_array_equal(cost[band], np.clip(expect, 1, 252))
    assert np.all(cost[d > 1.0] == 0)
    # examples: 0.5 m -> 252 exp(-0.48) = 155.9; 1.0 m -> 34.8
    assert cost[40, 50] == 155 and cost[40, 60] == 34


def test_unknown_cells_stay_unknown_until_a_ray_clears_them():
    data = np.full((40, 40), -1, dtype=np.int8)
    cm = Costmap.from_map(CostmapParams(), 0.34, OccupancyMap(data, 0.05, 0.0, 0.0))
    assert np.all(cm.cost == UNKNOWN)
    cm.update_scan((0.1, 1.0), np.array([[1.91, 1.0]]), np.array([True]), 0.0)
    row = cm.cost[20]  # y = 1.0: the ray clears up to the hit (cell 38), which is lethal
    assert np.all(row[2:38] != UNKNOWN) and np.all(row[2:30] < INSCRIBED)
    assert row[38] == LETHAL
    assert cm.cost[35, 5] == UNKNOWN


def _scan_at(cm, sensor, targets, radius=0.2, n=181, fov=math.pi, max_range=5.0, stamp=0.0):
    """Cast rays from ``sensor`` against discs at ``targets`` (no walls); inf = no return."""
    ang = np.linspace(-fov / 2, fov / 2, n)
    u = np.column_stack([np.cos(ang), np.sin(ang)])
    r = np.full(n, np.inf)
    for cx, cy in targets:
        oc = np.array([cx, cy]) - sensor
        b = u @ oc
        disc = b * b - (oc @ oc - radius * radius)
        t = b - np.sqrt(np.maximum(disc, 0.0))
        hit = (disc >= 0) & (t > 0)
        r = np.where(hit & (t < r), t, r)
    hit = np.isfinite(r) & (r < max_range)
    ends = sensor + u * np.where(hit, r, 9.0)[:, None]
    cm.update_scan(tuple(sensor), ends, hit, stamp)


def test_a_pedestrian_who_walked_away_is_cleared():
    cm = _empty(size=6.0)
    sensor = np.array([0.5, 3.0])
    _scan_at(cm, sensor, [(3.0, 3.0)])
    assert cm.marks.sum() > 3
    old = cm.marks.copy()
    assert cm.cost_at(np.array([[2.82, 3.0]]))[0] == LETHAL
    # the pedestrian stepped 1 m aside: the rays through its old place clear it
    _scan_at(cm, sensor, [(3.0, 4.2)], stamp=0.1)
    assert not (cm.marks & old).any()
    assert cm.cost_at(np.array([[2.82, 3.0]]))[0] < INSCRIBED
    assert cm.marks[int(4.2 / 0.05), 55:62].any()
    # and walked out of range: no returns at all (inf ranges) clear as well
    _scan_at(cm, sensor, [], stamp=0.2)
    assert cm.marks.sum() == 0
    assert cm.cost.max() == 0


def test_marks_expire_after_their_persistence():
    cm = _empty(obstacle_persistence_s=1.0)
    cm.update_scan((0.2, 2.0), np.array([[3.0, 2.0]]), np.array([True]), stamp_s=10.0)
    assert cm.marks.sum() == 1
    cm.expire(10.9)
    assert cm.marks.sum() == 1
    cm.expire(11.1)
    assert cm.marks.sum() == 0


def test_hits_beyond_obstacle_range_only_clear():
    cm = _empty(size=10.0, obstacle_range_m=2.0)
    cm.update_scan((0.2, 5.0), np.array([[4.0, 5.0]]), np.array([True]), 0.0)
    assert cm.marks.sum() == 0 and cm.observed.sum() > 50


def test_occupancy_values_translation():
    cm = _empty()
    data = np.zeros((80, 80), dtype=np.int8)
    data[10, 10] = 100
    data[70, 70] = -1
    cm.set_static(OccupancyMap(data, 0.05, 0.0, 0.0))
    v = cm.to_occupancy_values()
    assert v[10, 10] == 100 and v[10, 12] == 99 and v[70, 70] == -1 and v[40, 40] == 0
    inflated = cm.cost[10, 25]
    assert 0 < inflated < INSCRIBED and 1 <= v[10, 25] <= 98


def test_distance_field_interpolates_between_cell_centres():
    cm = _empty()
    data = np.zeros((80, 80), dtype=np.int8)
    data[:, 0] = 100  # a wall at x = 0.025
    cm.set_static(OccupancyMap(data, 0.05, 0.0, 0.0))
    xs = np.array([[0.5, 2.0], [1.0125, 2.0], [2.0, 2.0]])
    np.testing.assert_allclose(cm.distance_at(xs), xs[:, 0] - 0.025, atol=1e-9)
    assert cm.distance_at(np.array([[-1.0, 2.0]]))[0] == 0.0


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_end_points_are_ignored(bad):
    cm = _empty()
    cm.update_scan((1.0, 1.0), np.array([[bad, 1.0], [2.0, 1.0]]), np.array([True, True]), 0.0)
    assert cm.marks.sum() == 1
