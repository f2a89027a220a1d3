"""Costmap layers: inflation values (costmap_2d formula), marking and ray-traced clearing of an
obstacle that moved (ros-planning/navigation issue 808), expiry, OccupancyGrid translation; the
map-less window that grows and rolls (issue 13 item 4): marks kept at their world cells, origin
moved by whole cells, the robot's cell never lost, the memory bound, bit for bit the full
re-inflation."""

from __future__ import annotations

import copy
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
from adaptive_guide.params import ParamError, from_mapping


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


# ---------------------------------------------------------------------- the moving window
WINDOW = dict(size_x_m=10.0, size_y_m=8.0, window_margin_m=3.0, window_grow_step_m=1.0)


def _walk_scan(cm, rng, sensor, stamp):
    """A scan from ``sensor``: 150 rays to random ranges, 70 % of them hits."""
    n = 150
    ang = rng.uniform(-math.pi, math.pi, n)
    r = rng.uniform(0.3, 4.0, n)
    ends = sensor + np.column_stack([np.cos(ang), np.sin(ang)]) * r[:, None]
    cm.update_scan(tuple(sensor), ends, rng.random(n) < 0.7, stamp)


def test_marks_survive_a_grow_at_the_same_world_position():
    p = CostmapParams(**WINDOW)
    cm = Costmap.window(p, 0.34, 0.0, 0.0, "odom")
    sensor = np.array([0.0, 0.0])
    targets = [(2.0, 1.0), (-2.5, -1.5), (1.0, -3.0)]
    _scan_at(cm, sensor, targets, fov=2 * math.pi, n=721, stamp=1.5)
    cm.update()
    marked_xy = cm.cell_to_world(np.argwhere(cm.marks)[:, ::-1])
    observed = int(cm.observed.sum())
    lethal_costs = int((cm.cost == LETHAL).sum())
    ox, oy, w, h = cm.origin_x_m, cm.origin_y_m, cm.width, cm.height
    assert len(marked_xy) >= 3 and (w, h) == (200, 160)
    # a point 20 m away on the -x, +y diagonal: the grid grows left and up (keeps its cells)
    fit = cm.hold(np.array([[0.0, 0.0], [-20.01, 12.01]]), 3.0, 1.0, p.window_max_cells)
    assert fit.ok and fit.regridded and not fit.rolled
    dc, dr = (cm.origin_x_m - ox) / 0.05, (cm.origin_y_m - oy) / 0.05
    assert dc == pytest.approx(round(dc), abs=1e-9) and dr == pytest.approx(round(dr), abs=1e-9)
    # left: the cell of x = -23.01 m (361 cells left of the old edge at -5 m) and the 1 m step
    # (20 cells); up: the cell of y = 15.01 m (381 above the old edge at -4 m) + 20, bottom kept
    assert (round(dc), round(dr)) == (-381, 0)
    assert (cm.width, cm.height) == (w + 381, 401)
    # the same world cells are marked, with their stamps; nothing else is
    cells = cm.world_to_cell(marked_xy)
    assert cm.marks[cells[:, 1], cells[:, 0]].all() and int(cm.marks.sum()) == len(marked_xy)
    assert np.all(cm.mark_time[cells[:, 1], cells[:, 0]] == 1.5)
    assert int(cm.observed.sum()) == observed
    np.testing.assert_allclose(cm.cell_to_world(cells), marked_xy, atol=1e-9)
    assert int((cm.cost == LETHAL).sum()) == lethal_costs
    # the new cells are unknown, the grown region's corner is where the point asked for it
    assert cm.cost_at(np.array([[-20.01, 12.01]]))[0] == UNKNOWN
    assert cm.in_bounds(cm.world_to_cell(np.array([[-23.01, 15.01]])))[0]


@pytest.mark.parametrize("seed", range(3))
def test_grow_and_roll_equal_a_full_reinflation_and_keep_the_robot(seed):
    """A robot wandering 25 m with scans, a window bounded at 60 000 cells (60 x 50 m would be
    1.2 M): it grows, then rolls; after each move the incremental update equals a full
    re-inflation bit for bit, the robot's cell is on the grid with the margin around it, and
    the grid never exceeds the bound."""
    rng = np.random.default_rng(seed)
    p = CostmapParams(**WINDOW, window_max_cells=60_000, obstacle_persistence_s=0.5)
    cm = Costmap.window(p, 0.34, 0.0, 0.0, "odom")
    grows = rolls = 0
    pos = np.zeros(2)
    heading = rng.uniform(-math.pi, math.pi)
    for k in range(60):
        heading += rng.normal(0.0, 0.4)
        pos = pos + 0.45 * np.array([math.cos(heading), math.sin(heading)])
        cm.expire(0.1 * k)
        _walk_scan(cm, rng, pos, 0.1 * k)
        if k % 4 == 0:  # scans pending at a move, too
            cm.update()
        fit = cm.hold(pos[None], p.window_margin_m, p.window_grow_step_m, p.window_max_cells)
        assert fit.ok
        grows += fit.regridded and not fit.rolled
        rolls += fit.rolled
        assert cm.width * cm.height <= p.window_max_cells
        col, row = cm.world_to_cell(pos[None])[0]
        margin = int(p.window_margin_m / cm.resolution_m)
        assert margin <= col < cm.width - margin and margin <= row < cm.height - margin
        ref = copy.deepcopy(cm)
        cm.update()
        ref.update(full=True)
        _assert_same(cm, ref)
    assert grows >= 3 and rolls >= 1


@pytest.mark.parametrize("seed", range(3))
def test_a_regrid_of_a_costmap_with_a_static_layer_equals_a_full_reinflation(seed):
    rng = np.random.default_rng(10 + seed)
    m = _random_world(rng, n=200)
    cm = Costmap.from_map(CostmapParams(), 0.34, m)
    for k in range(8):
        sensor, ends, hit = _random_scan(rng, cm.width * cm.resolution_m)
        cm.update_scan(tuple(sensor), ends, hit, 0.1 * k)
        if k % 2:
            cm.update()
        c0, r0 = (int(v) for v in rng.integers(-60, 60, 2))
        w, h = (int(v) for v in rng.integers(120, 280, 2))
        before = cm.static.copy()
        cm.regrid(c0, r0, w, h)
        # the static layer moved with the grid: a kept cell has its old value
        rr, cc = np.mgrid[0:h, 0:w]
        src_r, src_c = rr + r0, cc + c0
        kept = (src_r >= 0) & (src_r < before.shape[0]) & (src_c >= 0) & (src_c < before.shape[1])
        np.testing.assert_array_equal(cm.static[kept], before[src_r[kept], src_c[kept]])
        assert np.all(cm.static[~kept] == UNKNOWN)
        ref = copy.deepcopy(cm)
        cm.update()
        ref.update(full=True)
        _assert_same(cm, ref)


def test_a_window_beyond_the_bound_is_refused_and_nothing_changes():
    p = CostmapParams(**WINDOW)
    cm = Costmap.window(p, 0.34, 0.0, 0.0, "odom")
    _scan_at(cm, np.zeros(2), [(2.0, 0.0)])
    cost, version = cm.cost, cm.version
    # 100 m in x with 3 m each side: the cells from the one of x = -3 m to the one of x = 103 m,
    # 2121 x 121 = 256 641 > 200 000
    fit = cm.hold(np.array([[0.0, 0.0], [100.0, 0.0]]), 3.0, 1.0, 200_000)
    assert not fit.ok and not fit.regridded
    assert fit.needed_cells == 2121 * 121
    assert fit.needed_size_m == pytest.approx((106.05, 6.05), abs=1e-9)
    assert cm.cost is cost and cm.version == version and (cm.width, cm.height) == (200, 160)
    # non-finite points are ignored (nothing to hold)
    assert cm.hold(np.array([[math.nan, 0.0]]), 3.0, 1.0, 200_000).ok


def test_window_params_are_validated_naming_the_key():
    with pytest.raises(
        ParamError,
        match=r"^/oa/costmap: window_max_cells 1000 is below the 160000 cells of size_x_m x "
        r"size_y_m at resolution_m 0\.05$",
    ):
        from_mapping(CostmapParams, {"window_max_cells": 1000}, namespace="/oa/costmap")
    with pytest.raises(ParamError, match=r"window_margin_m.*robot alone"):
        from_mapping(
            CostmapParams,
            {"size_x_m": 2.0, "size_y_m": 2.0, "window_margin_m": 50.0, "window_max_cells": 5000},
            namespace="costmap",
        )
    with pytest.raises(ParamError, match=r"costmap/window_max_cells: expected an integer"):
        from_mapping(CostmapParams, {"window_max_cells": 4e6}, namespace="costmap")


def test_a_snapshot_keeps_its_grid_and_geometry_through_scans_and_regrids():
    cm = Costmap.window(CostmapParams(**WINDOW), 0.34, 0.0, 0.0, "odom")
    _scan_at(cm, np.zeros(2), [(2.0, 0.0)])
    snap = cm.snapshot()
    cost, values = snap.cost.copy(), snap.to_occupancy_values().copy()
    geometry = (snap.width, snap.height, snap.origin_x_m, snap.origin_y_m)
    _scan_at(cm, np.zeros(2), [(2.0, 1.5)], stamp=0.1)
    cm.update()
    cm.hold(np.array([[30.0, -20.0]]), 3.0, 1.0, 10**6)
    cm.update()
    assert cm.cost.shape != cost.shape  # the original moved
    np.testing.assert_array_equal(snap.cost, cost)
    np.testing.assert_array_equal(snap.to_occupancy_values(), values)
    assert (snap.width, snap.height, snap.origin_x_m, snap.origin_y_m) == geometry


@pytest.mark.parametrize("seed", range(3))
def test_footprint_clearing_frees_the_cells_under_the_base_and_gives_them_back(seed):
    """Cells set cleared are no obstacle (static or marked) while they stay cleared, their
    marks are dropped, they come back when cleared no more; the incremental update equals the
    full re-inflation bit for bit all along (a base footprint walked across random boxes)."""
    rng = np.random.default_rng(seed)
    m = _random_world(rng)
    p = CostmapParams(obstacle_persistence_s=0.0)
    inc = Costmap.from_map(p, 0.34, m)
    ref = Costmap.from_map(p, 0.34, m)
    static = inc.static == LETHAL
    size = m.width * m.resolution_m
    seen_under = 0
    for k in range(30):
        sensor, ends, hit = _random_scan(rng, size)
        c0 = rng.integers(10, m.width - 30, 2)
        dc, dr = np.meshgrid(np.arange(20), np.arange(13))  # a base of 1.0 x 0.65 m
        cells = np.column_stack([c0[0] + dc.ravel(), c0[1] + dr.ravel()])
        for cm in (inc, ref):
            cm.update_scan(tuple(sensor), ends, hit, 0.1 * k)
            under = cm.set_footprint_cleared(cells)
        inc.update()
        ref.update(full=True)
        _assert_same(inc, ref)
        box = np.s_[c0[1] : c0[1] + 13, c0[0] : c0[0] + 20]
        assert not inc.marks[box].any()
        assert (inc.cost[box] != LETHAL).all()  # none lethal: cleared
        seen_under += under > 0
    assert seen_under > 3  # the footprint stood on boxes of the map
    for cm in (inc, ref):
        assert cm.set_footprint_cleared(np.zeros((0, 2))) == 0
    inc.update()
    ref.update(full=True)
    _assert_same(inc, ref)
    lethal_now = inc.cost == LETHAL
    assert (lethal_now[static]).all()  # every cell of the map is an obstacle again


def test_footprint_clearing_over_free_cells_rewrites_nothing():
    cm = _empty(size=6.0)
    cm.update()
    for k in range(5):  # the base driving over free floor
        cells = np.column_stack([np.arange(20) + 10 * k, np.full(20, 40)])
        assert cm.set_footprint_cleared(cells) == 0
        cm.update()
        assert cm.last_update_cells == 0


def test_clear_marks_drops_every_mark_and_equals_a_full_reinflation():
    rng = np.random.default_rng(7)
    m = _random_world(rng)
    p = CostmapParams(obstacle_persistence_s=0.0)
    inc = Costmap.from_map(p, 0.34, m)
    ref = Costmap.from_map(p, 0.34, m)
    for k in range(10):
        sensor, ends, hit = _random_scan(rng, m.width * m.resolution_m)
        for cm in (inc, ref):
            cm.update_scan(tuple(sensor), ends, hit, 0.1 * k)
    inc.update()
    n = int(inc.marks.sum())
    assert n > 20
    assert inc.clear_marks() == n and ref.clear_marks() == n
    inc.update()
    ref.update(full=True)
    _assert_same(inc, ref)
    assert not inc.marks.any()
    np.testing.assert_array_equal(inc.cost == LETHAL, inc.static == LETHAL)  # the map alone
