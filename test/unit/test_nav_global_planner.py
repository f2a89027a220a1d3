"""Global planner: path cost equals an exact Dijkstra oracle (scipy.sparse.csgraph.dijkstra on
a graph built independently) on random maps, paths use only traversable cells, an unreachable
goal and bad start/goal cells raise NoPathError with the reason."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage

from adaptive_guide.navigation.costmap import INSCRIBED, UNKNOWN, inflate
from adaptive_guide.navigation.global_planner import (
    GlobalPlannerParams,
    GridPlanner,
    NoPathError,
    oracle_cost,
    path_cost,
)

RES = 0.05


def _random_costmap(rng, h=70, w=90, n_boxes=12, unknown=False):
    occ = np.zeros((h, w), dtype=bool)
    for _ in range(n_boxes):
        r, c = rng.integers(0, h), rng.integers(0, w)
        occ[r : r + rng.integers(2, 15), c : c + rng.integers(2, 15)] = True
    dist = ndimage.distance_transform_edt(~occ) * RES
    cost = inflate(dist, 0.15, 0.8, 3.0)
    if unknown:
        unk = np.zeros_like(occ)
        unk[rng.integers(0, h - 10) :][:10, :] = True
        cost[unk & (cost < INSCRIBED)] = UNKNOWN
    return cost


def _free_cell(rng, cost):
    free = np.argwhere(cost < INSCRIBED)
    r, c = free[rng.integers(len(free))]
    return int(c), int(r)


def test_path_cost_equals_the_dijkstra_oracle_on_random_maps():
    rng = np.random.default_rng(7)
    p = GlobalPlannerParams()
    planner = GridPlanner(p)
    checked = 0
    for k in range(16):
        cost = _random_costmap(rng, unknown=k % 3 == 0)
        s, g = _free_cell(rng, cost), _free_cell(rng, cost)
        ref = oracle_cost(cost, s, g, RES, p)
        if not np.isfinite(ref):
            with pytest.raises(NoPathError):
                planner.plan(cost, s, g, RES)
            continue
        path = planner.plan(cost, s, g, RES)
        assert tuple(path.cells[0]) == s and tuple(path.cells[-1]) == g
        steps = np.abs(np.diff(path.cells, axis=0))
        assert steps.max() == 1  # 8-connected moves
        assert np.all(cost[path.cells[:, 1], path.cells[:, 0]] != INSCRIBED)
        assert path.cost == pytest.approx(ref, rel=1e-9)
        assert path_cost(cost, path.cells, RES, p) == pytest.approx(path.cost, rel=1e-12)
        checked += 1
    assert checked >= 10


def test_unknown_space_blocks_when_not_allowed():
    cost = np.zeros((20, 30), dtype=np.uint8)
    cost[:, 15] = UNKNOWN
    with pytest.raises(NoPathError, match="unreachable"):
        GridPlanner(GlobalPlannerParams(allow_unknown=False)).plan(cost, (2, 2), (28, 2), RES)
    path = GridPlanner(GlobalPlannerParams(allow_unknown=True)).plan(cost, (2, 2), (28, 2), RES)
    assert path.cost > 26 * RES


def test_unreachable_goal_and_bad_cells():
    cost = np.zeros((40, 40), dtype=np.uint8)
    cost[:, 20] = INSCRIBED  # a wall across the map
    planner = GridPlanner()
    with pytest.raises(NoPathError, match="unreachable"):
        planner.plan(cost, (5, 5), (35, 5), RES)
    with pytest.raises(NoPathError, match="goal is inside an obstacle"):
        planner.plan(cost, (5, 5), (20, 5), RES)
    with pytest.raises(NoPathError, match="start is inside an obstacle"):
        planner.plan(cost, (20, 5), (5, 5), RES)
    with pytest.raises(NoPathError, match="off the map"):
        planner.plan(cost, (5, 5), (45, 5), RES)
    # a straight free run costs its length times the neutral cost
    assert planner.plan(cost, (2, 3), (12, 3), RES).cost == pytest.approx(10 * RES)
