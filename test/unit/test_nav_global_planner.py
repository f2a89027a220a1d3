"""Global planner (the compiled A*): path cost equals an exact Dijkstra oracle
(scipy.sparse.csgraph.dijkstra on a graph built independently) to 1e-9 on random maps and
weights and on the real Willow map; paths are valid 8-connected paths of traversable cells with
that cost; an unreachable goal, bad start/goal cells and non-finite or off-map inputs raise
NoPathError with the reason."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage

from adaptive_guide.navigation.costmap import INSCRIBED, UNKNOWN, Costmap, CostmapParams, inflate
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import (
    DijkstraPlanner,
    GlobalPlannerParams,
    GridPlanner,
    NoPathError,
    cell_weights,
    oracle_cost,
    oracle_costs,
    path_cost,
)
from adaptive_guide.navigation.map_io import load_map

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


# ---------------------------------------------------------------- the compiled A* (issue 13)
WILLOW = Path(__file__).resolve().parents[3] / "shared" / "data" / "maps" / "willow-full-0.05.yaml"


def test_astar_cost_equals_the_oracle_on_many_random_grids_and_weights():
    rng = np.random.default_rng(13)
    checked = 0
    for k in range(40):
        p = GlobalPlannerParams(
            neutral_cost=float(rng.choice([1.0, 0.3, 2.0, 0.01])),
            cost_factor=float(rng.choice([0.0, 3.0, 10.0, 100.0])),
            unknown_cost=float(rng.choice([0.0, 2.0, 100.0])),
            allow_unknown=bool(k % 4),
        )
        planner = GridPlanner(p)
        cost = _random_costmap(rng, h=30 + k, w=50 - k // 2, unknown=k % 2 == 0)
        s = _free_cell(rng, cost)
        goals = np.array([_free_cell(rng, cost) for _ in range(5)])
        refs = oracle_costs(cost, s, goals, RES, p)
        for g, ref in zip(goals, refs, strict=True):
            g = (int(g[0]), int(g[1]))
            if not np.isfinite(ref):
                with pytest.raises(NoPathError):
                    planner.plan(cost, s, g, RES)
                continue
            path = planner.plan(cost, s, g, RES)
            _check_path(cost, path, s, g, p)
            assert path.cost == pytest.approx(ref, rel=1e-9, abs=1e-12)
            checked += 1
    assert checked >= 150


def _check_path(cost, path, s, g, p):
    """A valid 8-connected path of traversable cells from s to g whose weights sum to its cost."""
    assert tuple(path.cells[0]) == s and tuple(path.cells[-1]) == g
    if len(path.cells) > 1:
        steps = np.abs(np.diff(path.cells, axis=0))
        assert steps.max() == 1 and np.all(steps.sum(axis=1) >= 1)
    assert np.all(np.isfinite(cell_weights(cost[path.cells[:, 1], path.cells[:, 0]], p)))
    assert path_cost(cost, path.cells, RES, p) == pytest.approx(path.cost, rel=1e-12, abs=1e-15)


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not there")
def test_astar_cost_equals_the_oracle_on_the_willow_map():
    m = load_map(WILLOW)
    cm = Costmap.from_map(CostmapParams(), GuidedFootprint().inscribed_radius_m, m)
    cost = cm.cost
    p = GlobalPlannerParams()
    planner = GridPlanner(p)
    rng = np.random.default_rng(5)
    free = np.argwhere(cost < INSCRIBED)
    checked = 0
    for _ in range(2):  # one oracle run per start, to 6 goals each
        r, c = free[rng.integers(len(free))]
        s = (int(c), int(r))
        goals = free[rng.integers(len(free), size=6)][:, ::-1]
        refs = oracle_costs(cost, s, goals, m.resolution_m, p)
        for g, ref in zip(goals, refs, strict=True):
            g = (int(g[0]), int(g[1]))
            if not np.isfinite(ref):
                with pytest.raises(NoPathError, match="unreachable"):
                    planner.plan(cost, s, g, m.resolution_m)
                continue
            path = planner.plan(cost, s, g, m.resolution_m)
            _check_path(cost, path, s, g, p)
            assert path.cost == pytest.approx(ref, rel=1e-9)
            checked += 1
    assert checked >= 6


@pytest.mark.parametrize(
    ("start", "goal", "res", "match"),
    [
        ((np.nan, 3), (10, 3), RES, "start is not a finite integer cell"),
        ((2, 3), (10, np.inf), RES, "goal is not a finite integer cell"),
        ((2.5, 3), (10, 3), RES, "start is not a finite integer cell"),
        (None, (10, 3), RES, "start is not a \\(col, row\\) cell"),
        ((2, 3), (10, 3, 1), RES, "goal is not a \\(col, row\\) cell"),
        ((-1, 3), (10, 3), RES, "start is off the map"),
        ((2, 3), (10, 10**12), RES, "goal is off the map"),
        ((2, 3), (10, 3), np.nan, "invalid resolution"),
        ((2, 3), (10, 3), 0.0, "invalid resolution"),
        ((2, 3), (10, 3), "x", "invalid resolution"),
    ],
)
def test_bad_inputs_give_a_reason_never_a_crash(start, goal, res, match):
    cost = np.zeros((20, 30), dtype=np.uint8)
    with pytest.raises(NoPathError, match=match):
        GridPlanner().plan(cost, start, goal, res)


def test_bad_grids_and_weights_give_a_reason():
    with pytest.raises(NoPathError, match="invalid costmap grid"):
        GridPlanner().plan(np.zeros((0, 5), np.uint8), (0, 0), (1, 0), RES)
    with pytest.raises(NoPathError, match="invalid costmap grid"):
        GridPlanner().plan(np.zeros(5, np.uint8), (0, 0), (1, 0), RES)
    with pytest.raises(NoPathError, match="costs must be integers"):
        GridPlanner().plan(np.full((5, 5), 300), (0, 0), (1, 0), RES)
    with pytest.raises(NoPathError, match="costs must be integers"):
        GridPlanner().plan(np.full((5, 5), np.nan), (0, 0), (1, 0), RES)
    # an int grid in 0..255 is accepted as costs
    assert GridPlanner().plan(np.zeros((5, 5), int), (0, 0), (4, 0), RES).cost == pytest.approx(
        4 * RES
    )
    # weights bypassing the params' validation still give a reason
    p = GlobalPlannerParams()
    object.__setattr__(p, "neutral_cost", float("nan"))
    with pytest.raises(NoPathError, match="invalid planner weights"):
        GridPlanner(p).plan(np.zeros((5, 5), np.uint8), (0, 0), (4, 0), RES)


def test_start_equals_goal_and_the_dijkstra_planner_agree():
    rng = np.random.default_rng(3)
    cost = _random_costmap(rng)
    s = _free_cell(rng, cost)
    path = GridPlanner().plan(cost, s, s, RES)
    assert path.cost == 0.0 and path.cells.tolist() == [list(s)]
    for _ in range(5):  # the previous planner (scipy, cached CSR) finds the same costs
        g = _free_cell(rng, cost)
        try:
            a = GridPlanner().plan(cost, s, g, RES).cost
        except NoPathError:
            with pytest.raises(NoPathError):
                DijkstraPlanner().plan(cost, s, g, RES)
            continue
        assert DijkstraPlanner().plan(cost, s, g, RES).cost == pytest.approx(a, rel=1e-9)
