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


# ---------------------------------------------------------------- incremental update (issue 13)
def _random_world(rng, n=400, res=0.05):
    """A static map with boxes and unknown patches, and the costmaps fed alike."""
    data = np.zeros((n, n), dtype=np.int8)
    for _ in range(40):
        r, c = rng.integers(0, n, 2)
        data[r : r + rng.integers(1, 12), c : c + rng.integers(1, 12)] = 100
    for _ in range(8):
        r, c = rng.integers(0, n, 2)
        data[r : r + rng.integers(5, 60), c : c + rng.integers(5, 60)] = -1
    return OccupancyMap(data, res, 0.0, 0.0)


def _random_scan(rng, size_m):
    """A sensor somewhere and rays to random discs (moving obstacles) or into the void."""
    sensor = rng.uniform(0.5, size_m - 0.5, 2)
    n = int(rng.integers(20, 200))
    ang = rng.uniform(-math.pi, math.pi, n)
    rng_m = rng.uniform(0.1, 3.0, n)
    hit = rng.random(n) < 0.7
    ends = sensor + np.column_stack([np.cos(ang), np.sin(ang)]) * rng_m[:, None]
    if rng.random() < 0.3:  # a cluster of hits: a pedestrian
        c = sensor + rng.uniform(-2.0, 2.0, 2)
        ends[: n // 3] = c + rng.normal(0.0, 0.1, (n // 3, 2))
        hit[: n // 3] = True
    return sensor, ends, hit


def _assert_same(inc: Costmap, ref: Costmap):
    np.testing.assert_array_equal(inc.cost, ref.cost)
    np.testing.assert_array_equal(inc.distance_m, ref.distance_m)  # inf where inf
    ti, tr = inc.obstacle_tree, ref.obstacle_tree
    assert (ti is None) == (tr is None)
    if ti is not None:
        np.testing.assert_array_equal(ti.data, tr.data)


@pytest.mark.parametrize("seed", range(6))
def test_incremental_update_equals_a_full_reinflation_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    m = _random_world(rng)
    p = CostmapParams(
        obstacle_persistence_s=float(rng.choice([0.0, 0.35])),
        inflation_radius_m=float(rng.choice([0.5, 1.0, 2.5])),
    )
    inc = Costmap.from_map(p, 0.34, m)
    ref = Costmap.from_map(p, 0.34, m)
    size = m.width * m.resolution_m
    windowed = 0
    for k in range(40):
        now = 0.1 * k
        for cm in (inc, ref):
            cm.expire(now)
        for _ in range(int(rng.integers(1, 3))):  # a scan pair, or one scan
            sensor, ends, hit = _random_scan(rng, size)
            mark = rng.random(len(hit)) < 0.9
            for cm in (inc, ref):
                cm.update_scan(tuple(sensor), ends, hit, now, mark)
        inc.update()
        ref.update(full=True)
        windowed += 0 < inc.last_update_cells < inc.cost.size
        _assert_same(inc, ref)
    assert windowed > 10  # the comparison covered real windows, not only full updates


def test_incremental_update_without_a_map_and_for_a_moving_pedestrian():
    p = CostmapParams(size_x_m=12.0, size_y_m=12.0)
    inc = Costmap.window(p, 0.34, 0.0, 0.0, "odom")
    ref = Costmap.window(p, 0.34, 0.0, 0.0, "odom")
    sensor = np.array([-5.0, 0.0])
    for k in range(30):  # a pedestrian crossing in front of the laser
        target = (0.0, -3.0 + 0.2 * k)
        for cm in (inc, ref):
            _scan_at(cm, sensor, [target], max_range=8.0, stamp=0.1 * k)
        inc.update()
        ref.update(full=True)
        if k >= 2:  # (the first scans observe the whole fan: their unknown cells change)
            # only the window around the old and the new place is rewritten
            assert inc.last_update_cells < 0.5 * inc.cost.size
        _assert_same(inc, ref)


def test_an_update_without_changes_rewrites_nothing():
    cm = _empty(size=6.0)
    sensor = np.array([0.5, 3.0])
    _scan_at(cm, sensor, [(3.0, 3.0)])
    cm.update()
    assert 0 < cm.last_update_cells < cm.cost.size
    v = cm.version
    cm.update()
    assert cm.version == v and cm.last_update_cells == 0
    _scan_at(cm, sensor, [(3.0, 3.0)], stamp=0.1)  # the same obstacle again
    cm.update()
    assert cm.last_update_cells == 0


def test_the_distance_field_is_exact_up_to_its_range_and_inf_beyond():
    cm = _empty(size=8.0)
    data = np.zeros((160, 160), dtype=np.int8)
    data[:, 0] = 100  # a wall at x = 0.025
    cm.set_static(OccupancyMap(data, 0.05, 0.0, 0.0))
    d = cm.distance_m[80]
    x = (np.arange(160) + 0.5) * 0.05 - 0.025
    near = x <= cm.distance_range_m
    np.testing.assert_allclose(d[near], x[near], atol=1e-12)
    assert np.all(np.isinf(d[~near])) and cm.distance_range_m >= 2.0
