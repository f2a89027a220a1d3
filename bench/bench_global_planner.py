"""Benchmark of the global planner at building scale (issue 13 item 1, `make bench ARGS=global`).

The map: the real Willow Garage office floor (../shared/data/maps/willow-full-0.05, 1165 x 945
cells at 5 cm) padded with unknown cells to 2000 x 2000 (100 m x 100 m, 4 M cells), inflated
by the planner's own costmap. Figures, each beside its reference measured in the same run:

- plans between 8 pairs of cells 50 m apart in a straight line (47.5-52.5 m; their paths are
  ~65 m long), and between 8 pairs whose shortest path is 47.5-52.5 m long, in the map's
  largest known free component: the compiled A* (GridPlanner) against the exact oracle
  (global_planner.oracle_cost: the graph built from scratch, scipy.sparse.csgraph.dijkstra)
  and against the previous planner (DijkstraPlanner: scipy's Dijkstra over every cell on the
  cached CSR structure); wall and CPU time, nodes expanded, the cost's largest relative
  difference to the oracle (the goal <= 20 ms median, cost equal to 1e-9);
- the costmap update per scan pair (front and rear laser, 541 rays each, ray-cast on the map,
  a pedestrian walking ahead, the robot driving along a planned path): the incremental update
  against a full re-inflation fed the same scans (and checked equal);
- from a goal message to the first plan through the node's core (ObstacleAvoidanceCore:
  on_goal, then its timer cycles until a global plan comes out; the rospy shell adds the wait
  for its next timer tick, <= 1 / controller_frequency_hz, and message conversion);
- the map-less window (issue 13 item 4) at its memory bound (costmap.window_max_cells, 4 M
  cells): a grow to 2000 x 2000 cells and a roll of a 2000 x 2000 grid, each after 40 scan
  pairs cast on the Willow walls, against a full re-inflation of the moved grid (and checked
  equal); the next update and the KD-tree rebuild the planner then asks for; the per-cycle
  check that nothing has to move; the layers' bytes per cell.

Wall times on the shared 2-core machine depend on its load (printed at start and end); the
CPU times and the ratios to the same-run references are the steadier figures.
"""

from __future__ import annotations

import copy
import json
import math
import os
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.costmap import INSCRIBED, LETHAL, UNKNOWN, Costmap, CostmapParams
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import (
    DijkstraPlanner,
    GlobalPlannerParams,
    GridPlanner,
    oracle_cost,
)
from adaptive_guide.navigation.map_io import OccupancyMap, load_map
from adaptive_guide.navigation.node_core import ObstacleAvoidanceCore
from adaptive_guide.navigation.planner import NavigationParams

BENCH = "global_planner"
ROOT = Path(__file__).resolve().parents[1]
WILLOW = ROOT.parent / "shared" / "data" / "maps" / "willow-full-0.05.yaml"
SIZE = 2000  # cells per side of the padded map
PATH_M = 50.0  # straight-line distance of the benchmark's start/goal pairs [m]
N_PAIRS = 8
LASER_RAYS = 541  # 270 deg at 0.5 deg (config/emulator.yaml)
LASER_RANGE_M = 30.0


def emit(metric, value, unit, reference=None, ref_value=None):
    line = {"bench": BENCH, "metric": metric, "value": round(float(value), 4), "unit": unit}
    if reference is not None and ref_value:
        line["reference"] = reference
        line["ratio"] = round(float(value) / float(ref_value), 4)
    print(json.dumps(line), flush=True)


def padded_willow() -> OccupancyMap:
    """The Willow map centred in a SIZE x SIZE grid of unknown cells (same origin offset)."""
    m = load_map(WILLOW)
    data = np.full((SIZE, SIZE), -1, dtype=np.int8)
    r0, c0 = (SIZE - m.height) // 2, (SIZE - m.width) // 2
    data[r0 : r0 + m.height, c0 : c0 + m.width] = m.data
    res = m.resolution_m
    return OccupancyMap(data, res, m.origin_x_m - c0 * res, m.origin_y_m - r0 * res, "map")


def _free_cells(cost: np.ndarray) -> np.ndarray:
    """(row, col) of the largest connected component of known traversable cells that have
    room for the guided system (cost 0: at least the inflation radius from every obstacle)."""
    comp = ndimage.label(cost < INSCRIBED)[0]
    main = np.argmax(np.bincount(comp.ravel())[1:]) + 1
    return np.argwhere((comp == main) & (cost == 0))


def pairs_50m(cost: np.ndarray, res: float, rng) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """N_PAIRS (start, goal) cells (col, row) PATH_M +- 5 % apart in a straight line."""
    free = _free_cells(cost)
    pairs = []
    while len(pairs) < N_PAIRS:
        a, b = free[rng.integers(len(free), size=2)]
        if abs(np.hypot(*(a - b)) * res - PATH_M) <= 0.05 * PATH_M:
            pairs.append(((int(a[1]), int(a[0])), (int(b[1]), int(b[0]))))
    return pairs


def pairs_50m_path(cost: np.ndarray, res: float, rng) -> list:
    """N_PAIRS (start, goal) cells whose shortest path is PATH_M +- 5 % long."""
    free, planner, pairs = _free_cells(cost), GridPlanner(), []
    while len(pairs) < N_PAIRS:
        a, b = free[rng.integers(len(free), size=2)]
        if not 0.5 * PATH_M <= np.hypot(*(a - b)) * res <= PATH_M:
            continue
        s, g = (int(a[1]), int(a[0])), (int(b[1]), int(b[0]))
        if abs(_length_m(planner.plan(cost, s, g, res).cells, res) - PATH_M) <= 0.05 * PATH_M:
            pairs.append((s, g))
    return pairs


def _length_m(cells: np.ndarray, res: float) -> float:
    return float(np.sum(np.linalg.norm(np.diff(cells, axis=0), axis=1)) * res)


def _timed(fn, *args):
    t0, c0 = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - t0, time.process_time() - c0


def bench_plans(cost: np.ndarray, res: float, pairs, tag: str) -> None:
    """A*, the oracle and the previous planner on the same pairs; figures named plan_<tag>_*."""
    p = GlobalPlannerParams()
    astar, dijkstra = GridPlanner(p), DijkstraPlanner(p)
    _, first_s, _ = _timed(astar.plan, cost, *pairs[0], res)  # allocates the grid's buffers
    a_t, a_cpu, o_t, o_cpu, d_t, rel, exp, length = [], [], [], [], [], [], [], []
    for s, g in pairs:
        path, t, c = _timed(astar.plan, cost, s, g, res)
        a_t.append(t), a_cpu.append(c), exp.append(astar.expanded)
        length.append(_length_m(path.cells, res))
        ref, t, c = _timed(oracle_cost, cost, s, g, res, p)
        o_t.append(t), o_cpu.append(c)
        rel.append(abs(path.cost - ref) / ref)
        _, t, _ = _timed(dijkstra.plan, cost, s, g, res)
        d_t.append(t)
    oracle = "exact Dijkstra oracle (graph from scratch, scipy.sparse.csgraph.dijkstra)"
    ms, name = 1e3, f"plan_{tag}"
    emit(f"{name}_median_ms", ms * np.median(a_t), "ms", oracle, ms * np.median(o_t))
    emit(f"{name}_cpu_median_ms", ms * np.median(a_cpu), "ms", oracle, ms * np.median(o_cpu))
    emit(f"{name}_max_ms", ms * np.max(a_t), "ms", oracle, ms * np.max(o_t))
    emit(
        f"{name}_vs_previous_planner_ms",
        ms * np.median(a_t),
        "ms",
        "previous planner (scipy Dijkstra over every cell, cached CSR)",
        ms * np.median(d_t),
    )
    emit(f"{name}_first_call_ms", ms * first_s, "ms")
    emit(f"{name}_expanded_median", np.median(exp), "cells")
    emit(f"{name}_path_length_median_m", np.median(length), "m")
    emit(f"{name}_cost_rel_diff_max", max(rel), "ratio")


def _cast(static_lethal: np.ndarray, cm: Costmap, pose, person_xy) -> tuple:
    """One laser at ``pose`` (x, y, yaw): LASER_RAYS ranges to the map's walls or a 0.25 m
    disc at person_xy; returns (sensor_xy, end points, hits) as the planner feeds them."""
    x, y, yaw = pose
    ang = yaw + np.linspace(-0.75 * math.pi, 0.75 * math.pi, LASER_RAYS)
    t = np.arange(0.05, LASER_RANGE_M, 0.5 * cm.resolution_m)
    px = x + np.cos(ang)[:, None] * t[None, :]
    py = y + np.sin(ang)[:, None] * t[None, :]
    cr = cm.world_to_cell(np.column_stack([px.ravel(), py.ravel()]))
    inb = cm.in_bounds(cr)
    wall = np.zeros(len(cr), dtype=bool)
    wall[inb] = static_lethal[cr[inb, 1], cr[inb, 0]]
    wall = wall.reshape(px.shape) | (np.hypot(px - person_xy[0], py - person_xy[1]) <= 0.25)
    first = np.where(wall.any(axis=1), wall.argmax(axis=1), len(t) - 1)
    hit = wall.any(axis=1)
    far = cm.p.raytrace_range_m + 0.1
    r = np.where(hit, t[first], far)
    ends = np.column_stack([x + r * np.cos(ang), y + r * np.sin(ang)])
    return (x, y), ends, hit


def bench_scan_updates(m: OccupancyMap, path_xy: np.ndarray) -> None:
    """The robot drives 0.1 m per cycle along ``path_xy`` with a pedestrian 2 m ahead who
    sways sideways; per cycle both lasers' scans go into an incremental costmap and into one
    re-inflated in full, which must agree."""
    inscribed = GuidedFootprint().inscribed_radius_m
    inc = Costmap.from_map(CostmapParams(), inscribed, m)
    ref = Costmap.from_map(CostmapParams(), inscribed, m)
    static_lethal = inc.static == LETHAL
    inc_t, inc_cpu, ref_t, cells, equal = [], [], [], [], True
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path_xy, axis=0), axis=1))])
    for k in range(40):
        d = 0.1 * k
        x, y = np.interp(d, s, path_xy[:, 0]), np.interp(d, s, path_xy[:, 1])
        xa, ya = np.interp(d + 0.3, s, path_xy[:, 0]), np.interp(d + 0.3, s, path_xy[:, 1])
        yaw = math.atan2(ya - y, xa - x)
        ahead = np.array(
            [np.interp(d + 2.0, s, path_xy[:, 0]), np.interp(d + 2.0, s, path_xy[:, 1])]
        )
        person = ahead + 0.3 * math.sin(0.5 * k) * np.array([-math.sin(yaw), math.cos(yaw)])
        c, sn = math.cos(yaw), math.sin(yaw)
        scans = [
            _cast(static_lethal, inc, (x + 0.45 * c - 0.28 * sn, y + 0.45 * sn + 0.28 * c,
                                       yaw + math.pi / 4), person),
            _cast(static_lethal, inc, (x - 0.45 * c + 0.28 * sn, y - 0.45 * sn - 0.28 * c,
                                       yaw - 3 * math.pi / 4), person),
        ]  # fmt: skip
        stamp = 0.1 * k
        t0, c0 = time.perf_counter(), time.process_time()
        for sxy, ends, hit in scans:
            inc.update_scan(sxy, ends, hit, stamp)
        inc.update()
        inc_t.append(time.perf_counter() - t0), inc_cpu.append(time.process_time() - c0)
        cells.append(inc.last_update_cells)
        t0 = time.perf_counter()
        for sxy, ends, hit in scans:
            ref.update_scan(sxy, ends, hit, stamp)
        ref.update(full=True)
        ref_t.append(time.perf_counter() - t0)
        equal &= bool(np.array_equal(inc.cost, ref.cost))
    full = "the same scans with a full re-inflation"
    emit("costmap_scan_pair_update_ms", 1e3 * np.median(inc_t), "ms", full, 1e3 * np.median(ref_t))
    emit("costmap_scan_pair_update_cpu_ms", 1e3 * np.median(inc_cpu), "ms")
    emit("costmap_scan_pair_cells_rewritten_median", np.median(cells), "cells")
    emit("costmap_incremental_equals_full", float(equal), "bool")


def _scanned_window(m: OccupancyMap, path_xy: np.ndarray, cols: int, rows: int) -> Costmap:
    """A map-less costmap of cols x rows cells on the padded map's cells, fed 40 scan pairs
    cast on its walls by a robot driving 0.1 m per cycle along ``path_xy``."""
    p = CostmapParams()
    cm = Costmap(p, GuidedFootprint().inscribed_radius_m, cols, rows, m.resolution_m,
                 m.origin_x_m, m.origin_y_m, "odom")  # fmt: skip
    static_lethal = np.zeros((rows, cols), dtype=bool)
    w = min(cols, m.width)
    static_lethal[:, :w] = m.data[:rows, :w] >= p.lethal_threshold
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path_xy, axis=0), axis=1))])
    for k in range(40):
        d = 0.1 * k
        x, y = np.interp(d, s, path_xy[:, 0]), np.interp(d, s, path_xy[:, 1])
        xa, ya = np.interp(d + 0.3, s, path_xy[:, 0]), np.interp(d + 0.3, s, path_xy[:, 1])
        yaw = math.atan2(ya - y, xa - x)
        for off in (math.pi / 4, -3 * math.pi / 4):
            sxy, ends, hit = _cast(static_lethal, cm, (x, y, yaw + off), (1e9, 1e9))
            cm.update_scan(sxy, ends, hit, 0.1 * k)
        cm.update()
    cm.obstacle_tree  # noqa: B018 (the planner asks for it every cycle: built before timing)
    return cm


def _window_move(base: Costmap, points_xy: np.ndarray, tag: str, rolled: bool) -> None:
    """hold() on copies of ``base`` (3 times): its time, the next update and KD-tree rebuild,
    against a full re-inflation of the same moved grid (checked equal)."""
    p = base.p
    move_t, move_cpu, after_t, full_t, equal, shape = [], [], [], [], True, None
    for _ in range(3):
        cm = copy.deepcopy(base)
        t0, c0 = time.perf_counter(), time.process_time()
        fit = cm.hold(points_xy, p.window_margin_m, p.window_grow_step_m, p.window_max_cells)
        move_t.append(time.perf_counter() - t0), move_cpu.append(time.process_time() - c0)
        assert fit.regridded and fit.rolled == rolled, fit
        ref = copy.deepcopy(cm)
        t0 = time.perf_counter()
        cm.update()
        cm.obstacle_tree  # noqa: B018
        after_t.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref.update(full=True)
        full_t.append(time.perf_counter() - t0)
        equal &= bool(np.array_equal(cm.cost, ref.cost))
        equal &= bool(np.array_equal(cm.distance_m, ref.distance_m))
        shape = cm.cost.shape
    full = "a full re-inflation of the moved grid"
    emit(f"window_{tag}_ms", 1e3 * np.median(move_t), "ms", full, 1e3 * np.median(full_t))
    emit(f"window_{tag}_cpu_ms", 1e3 * np.median(move_cpu), "ms")
    emit(f"window_{tag}_then_update_and_tree_ms", 1e3 * np.median(after_t), "ms")
    emit(f"window_{tag}_cells", shape[0] * shape[1], "cells")
    emit(f"window_{tag}_equals_full", float(equal), "bool")


def bench_window_moves(m: OccupancyMap, path_xy: np.ndarray) -> None:
    """The map-less window at the bound (module doc): a grow of 2000 x 1880 cells by its
    right side to 2000 x 2000, and a roll of 2000 x 2000 to the robot and a goal 70 m
    apart on the diagonal."""
    p = CostmapParams()
    res = m.resolution_m
    margin = p.window_margin_m
    grow = _scanned_window(m, path_xy, SIZE - 120, SIZE)
    assert grow.width * grow.height <= p.window_max_cells
    # a point whose margin reaches 20 cells past the right edge: + 20 + the step = 120 cells
    x = grow.origin_x_m + (grow.width + 19.5) * res - margin
    y = grow.origin_y_m + 0.5 * grow.height * res
    _window_move(grow, np.array([[x, y]]), "grow_to_2000x2000", rolled=False)
    bpc = sum(
        a.nbytes for a in vars(grow).values() if isinstance(a, np.ndarray) and a.ndim == 2
    ) / (grow.width * grow.height)
    emit("window_layer_bytes_per_cell", bpc, "B")
    full = _scanned_window(m, path_xy, SIZE, SIZE)
    o = np.array([full.origin_x_m, full.origin_y_m])
    robot = o + (SIZE + 10) * res - margin  # 10 cells past the top right corner's margin
    goal = robot - 70.0 / math.sqrt(2.0)  # 70 m behind it on the diagonal
    _window_move(full, np.array([robot, goal]), "roll_2000x2000", rolled=True)
    # each cycle without a move: the check alone
    t = []
    inside = np.array([o + 0.5 * SIZE * res])
    for _ in range(200):
        t0 = time.perf_counter()
        full.hold(inside, margin, p.window_grow_step_m, p.window_max_cells)
        t.append(time.perf_counter() - t0)
    emit("window_hold_without_move_us", 1e6 * np.median(t), "us")


def _lookup(poses: dict[str, Pose2D]):
    """A tf of fixed planar transforms into odom (base_link, the lasers) for the core."""

    def lookup(target: str, source: str, stamp) -> Pose2D | None:
        if target == source:
            return Pose2D()
        if target == "odom" and source in poses:
            return poses[source]
        return None

    return lookup


def _goal_to_plan(m: OccupancyMap, pair) -> tuple[float, float, int] | None:
    """One core: (map -> costmap [s], goal -> first plan [s], cycles), None without a plan
    (the guided system's footprint does not fit the way: a door too narrow for it)."""
    res = m.resolution_m
    (sc, sr), (gc, gr) = pair
    start = Pose2D(m.origin_x_m + (sc + 0.5) * res, m.origin_y_m + (sr + 0.5) * res, 0.0)
    core = ObstacleAvoidanceCore(NavigationParams(), _lookup({"base_link": start}), 0.0)
    t0 = time.perf_counter()
    core.on_map(m)
    t_map = time.perf_counter() - t0
    core.on_odom(0.0, start, (0.0, 0.0, 0.0))
    goal = Pose2D(m.origin_x_m + (gc + 0.5) * res, m.origin_y_m + (gr + 0.5) * res, 0.0)
    t0 = time.perf_counter()
    core.on_goal(1.0, "map", None, goal)
    for k in range(5):
        out = core.cycle(1.0 + 0.1 * k)
        if out is not None and out.global_plan is not None:
            return t_map, time.perf_counter() - t0, k + 1
        if core.planner.text.startswith("replanning"):
            return None
    return None


def bench_goal_to_plan(m: OccupancyMap, pairs) -> None:
    """The node's core with the padded map: a goal 50 m away, then its timer cycles (10 Hz,
    without the wait between them) until the first global plan comes out; 3 pairs."""
    runs, tried = [], 0
    for pair in pairs:
        tried += 1
        r = _goal_to_plan(m, pair)
        if r is not None:
            runs.append(r)
        if len(runs) == 3:
            break
    t_map, t_plan, cycles = (np.array(v) for v in zip(*runs, strict=True))
    emit("node_goal_to_first_plan_median_s", np.median(t_plan), "s")
    emit("node_goal_to_first_plan_max_s", np.max(t_plan), "s")
    emit("node_goal_to_first_plan_cycles_max", np.max(cycles), "cycles")
    emit("node_pairs_without_a_guided_path", tried - len(runs), "pairs")
    emit("node_map_to_costmap_median_s", np.median(t_map), "s")


def main() -> None:
    emit("load_average_1min_start", os.getloadavg()[0], "")
    m = padded_willow()
    t0 = time.perf_counter()
    cm = Costmap.from_map(CostmapParams(), GuidedFootprint().inscribed_radius_m, m)
    emit("costmap_full_inflation_2000x2000_ms", 1e3 * (time.perf_counter() - t0), "ms")
    cost, res = cm.cost, cm.resolution_m
    emit("map_cells", cost.size, "cells")
    emit("map_unknown_fraction", float(np.mean(cost == UNKNOWN)), "ratio")
    pairs = pairs_50m(cost, res, np.random.default_rng(0))
    bench_plans(cost, res, pairs, "50m_straight")
    bench_plans(cost, res, pairs_50m_path(cost, res, np.random.default_rng(1)), "50m_path")
    path = GridPlanner().plan(cost, *pairs[0], res)
    bench_scan_updates(m, cm.cell_to_world(path.cells))
    bench_goal_to_plan(m, pairs)
    bench_window_moves(m, cm.cell_to_world(path.cells))
    emit("load_average_1min_end", os.getloadavg()[0], "")


if __name__ == "__main__":
    main()
