"""Global planner: shortest 8-connected grid path on the costmap (ROS global_planner style).

The grid is a graph whose nodes are cells; an edge joins 8-neighbours and weighs

    w(u, v) = step(u, v) [m] * (c(u) + c(v)) / 2,  c = neutral_cost + cost_factor * cost / 252,

with step = resolution or resolution * sqrt(2); cells at or above the inscribed cost (253) are
not traversable, unknown cells (255) cost ``unknown_cost`` (or are blocked).

:class:`GridPlanner` searches it with the compiled A* of ``adaptive_guide.grid_astar``
(cpp_controller/src/grid_astar.cpp): the same graph and bit-identical edge weights, the
heuristic the octile distance times the smallest per-metre weight (``neutral_cost``), which is
admissible and consistent, so its path is a shortest path (the cost equals the Dijkstra oracle's
to rounding) and the search stops when the goal is reached instead of covering the whole map.
:class:`DijkstraPlanner` is the previous planner (scipy.sparse.csgraph.dijkstra over every
cell, the CSR structure cached per grid size) and :func:`oracle_cost` the reference Dijkstra on
a graph built from scratch; both stay for the tests and the benchmark.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix
from scipy.sparse.csgraph import dijkstra

from adaptive_guide.grid_astar import GridAStar
from adaptive_guide.navigation.costmap import INSCRIBED, MAX_NON_OBSTACLE, UNKNOWN
from adaptive_guide.params import param

SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class GlobalPlannerParams:
    neutral_cost: float = param(1.0, lo=0.01, hi=100.0)  # per metre of free space
    cost_factor: float = param(3.0, lo=0.0, hi=100.0)  # extra per metre at cost MAX_NON_OBSTACLE
    allow_unknown: bool = True
    unknown_cost: float = param(2.0, lo=0.0, hi=100.0)  # per metre, added like cost_factor


class NoPathError(RuntimeError):
    """No path exists; ``reason`` says why."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


@dataclass
class GridPath:
    cells: np.ndarray  # (K, 2) (col, row) from start to goal
    cost: float  # sum of edge weights [weighted m]


def cell_weights(cost: np.ndarray, p: GlobalPlannerParams) -> np.ndarray:
    """Per-cell traversal weight c (inf where not traversable), flattened row-major."""
    c = cost.astype(np.float64).ravel()
    w = p.neutral_cost + p.cost_factor * c / MAX_NON_OBSTACLE
    unk = c == UNKNOWN
    w[unk] = (p.neutral_cost + p.unknown_cost) if p.allow_unknown else np.inf
    w[(c >= INSCRIBED) & ~unk] = np.inf
    return w


_OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
_STEPS = np.array([SQRT2 if dr and dc else 1.0 for dr, dc in _OFFSETS])


class _Structure:
    """The 8-connected grid graph of a (height, width) grid in CSR form: 8 entries per node, in
    ascending flat-index order of the neighbours (so no sorting is ever needed); a neighbour off
    the grid is the node itself with an infinite weight. Built once per grid size; per plan
    only the weights change, written into a reused buffer."""

    def __init__(self, height: int, width: int):
        self.h, self.w = height, width
        n = height * width
        rr, cc = np.divmod(np.arange(n), width)
        dst = np.empty((n, 8), dtype=np.int32)
        for k, (dr, dc) in enumerate(_OFFSETS):
            r2, c2 = rr + dr, cc + dc
            ok = (r2 >= 0) & (r2 < height) & (c2 >= 0) & (c2 < width)
            dst[:, k] = np.where(ok, r2 * width + c2, np.arange(n))
        self.indices = dst.ravel()
        self.indptr = np.arange(0, 8 * n + 1, 8, dtype=np.int32)
        self._pad = np.full((height + 2, width + 2), np.inf)
        self._W = np.empty((height, width, 8))

    def graph(self, cw: np.ndarray, resolution_m: float) -> csr_matrix:
        """CSR graph for per-cell weights ``cw`` (h, w); edges touching a non-traversable cell
        (inf) or leaving the grid weigh inf, which Dijkstra never relaxes."""
        h, w = self.h, self.w
        pad, W = self._pad, self._W
        pad[1:-1, 1:-1] = cw
        for k, (dr, dc) in enumerate(_OFFSETS):
            np.add(cw, pad[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w], out=W[:, :, k])
            W[:, :, k] *= 0.5 * _STEPS[k] * resolution_m
        n = h * w
        return csr_matrix((W.reshape(-1), self.indices, self.indptr), shape=(n, n))


_ASTAR_REASONS = {
    "start_off_map": "start is off the map",
    "goal_off_map": "goal is off the map",
    "start_blocked": "start is inside an obstacle (or its inscribed radius)",
    "goal_blocked": "goal is inside an obstacle (or its inscribed radius)",
    "unreachable": "goal unreachable: no collision-free path",
    "invalid_resolution": "invalid resolution (not finite or <= 0)",
    "invalid_params": "invalid planner weights (not finite or negative)",
    "invalid_grid": "invalid costmap grid (empty or too large)",
}


def _cell(name: str, cell) -> tuple[int, int]:
    """(col, row) as ints; NoPathError naming ``name`` when it is not two finite integers."""
    try:
        c, r = (float(v) for v in cell)
    except (TypeError, ValueError):
        raise NoPathError(f"{name} is not a (col, row) cell: {cell!r}") from None
    if not (math.isfinite(c) and math.isfinite(r)) or c != int(c) or r != int(r):
        raise NoPathError(f"{name} is not a finite integer cell: {cell!r}")
    return int(c), int(r)


class GridPlanner:
    """Exact A* on a costmap grid, compiled (see the module doc). Its buffers are kept for the
    next plan of the same grid size."""

    def __init__(self, params: GlobalPlannerParams | None = None):
        self.p = params or GlobalPlannerParams()
        self._astar = GridAStar()
        self.expanded = 0  # nodes the last plan took from the open list

    def plan(
        self, cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int], resolution_m: float
    ) -> GridPath:
        """Cheapest path between cells ``start``, ``goal`` ((col, row)) on ``cost`` (uint8
        costmap_2d values, (rows, cols)) with cells ``resolution_m`` [m] wide; NoPathError with
        the reason if there is none (or an input is not valid)."""
        cost = np.asarray(cost)
        if cost.ndim != 2 or cost.size == 0:
            raise NoPathError(f"invalid costmap grid of shape {cost.shape}")
        if cost.dtype != np.uint8:
            if not (
                np.issubdtype(cost.dtype, np.integer) and cost.min() >= 0 and cost.max() <= 255
            ):
                raise NoPathError("invalid costmap grid: costs must be integers 0..255")
            cost = cost.astype(np.uint8)
        s, g = _cell("start", start), _cell("goal", goal)
        try:
            res = float(resolution_m)
        except (TypeError, ValueError):
            res = math.nan
        h, w = cost.shape
        # off-grid cells before the C++ call: its int arguments cannot take Python's big ints
        for name, (c, r) in (("start", s), ("goal", g)):
            if not (0 <= c < w and 0 <= r < h):
                raise NoPathError(f"{name} is off the map")
        p = self.p
        status, cells, total, self.expanded = self._astar.plan(
            cost, s[0], s[1], g[0], g[1], res,
            p.neutral_cost, p.cost_factor, p.unknown_cost, p.allow_unknown,
        )  # fmt: skip
        if status != "ok":
            raise NoPathError(_ASTAR_REASONS.get(status, status))
        return GridPath(cells.astype(np.int64), float(total))


class DijkstraPlanner:
    """The previous planner: scipy's Dijkstra from the start over every cell, on the CSR
    structure cached per grid size (the benchmark's second reference; see the module doc)."""

    def __init__(self, params: GlobalPlannerParams | None = None):
        self.p = params or GlobalPlannerParams()
        self._struct: _Structure | None = None

    def _structure(self, h: int, w: int) -> _Structure:
        if self._struct is None or (self._struct.h, self._struct.w) != (h, w):
            self._struct = _Structure(h, w)
        return self._struct

    def plan(
        self, cost: np.ndarray, start: tuple[int, int], goal: tuple[int, int], resolution_m: float
    ) -> GridPath:
        """Cheapest path between cells ``start``, ``goal`` ((col, row)); NoPathError if none."""
        h, w = cost.shape
        for name, (c, r) in (("start", start), ("goal", goal)):
            if not (0 <= c < w and 0 <= r < h):
                raise NoPathError(f"{name} is off the map")
        cw = cell_weights(cost, self.p)
        s = int(start[1]) * w + int(start[0])
        g = int(goal[1]) * w + int(goal[0])
        if not np.isfinite(cw[s]):
            raise NoPathError("start is inside an obstacle (or its inscribed radius)")
        if not np.isfinite(cw[g]):
            raise NoPathError("goal is inside an obstacle (or its inscribed radius)")
        st = self._structure(h, w)
        if s == g:
            return GridPath(np.array([[start[0], start[1]]]), 0.0)
        graph = st.graph(cw.reshape(h, w), resolution_m)
        dist, pred = dijkstra(graph, indices=s, return_predecessors=True)
        if not np.isfinite(dist[g]):
            raise NoPathError("goal unreachable: no collision-free path")
        nodes = [g]
        while nodes[-1] != s:
            nodes.append(int(pred[nodes[-1]]))
            if nodes[-1] < 0:  # pragma: no cover - guarded by the finite distance above
                raise NoPathError("internal: broken predecessor chain")
        nodes = np.array(nodes[::-1])
        cells = np.column_stack([nodes % w, nodes // w])
        return GridPath(cells, float(dist[g]))


def path_cost(
    cost: np.ndarray, cells: np.ndarray, resolution_m: float, p: GlobalPlannerParams
) -> float:
    """The planner's edge-weight sum along a cell path (inf if it crosses a blocked cell)."""
    if len(cells) < 2:
        return 0.0
    c = cell_weights(cost[cells[:, 1], cells[:, 0]], p)
    step = np.linalg.norm(np.diff(cells, axis=0), axis=1) * resolution_m
    return float(np.sum(step * 0.5 * (c[:-1] + c[1:])))


def oracle_cost(
    cost: np.ndarray,
    start: tuple[int, int],
    goal: tuple[int, int],
    resolution_m: float,
    p: GlobalPlannerParams,
) -> float:
    """Reference: exact Dijkstra cost on the same graph, built from scratch (COO -> CSR) and
    solved by scipy.sparse.csgraph.dijkstra without heuristic or limit (tests, benchmark)."""
    return float(oracle_costs(cost, start, np.array([goal]), resolution_m, p)[0])


def oracle_costs(
    cost: np.ndarray,
    start: tuple[int, int],
    goals: np.ndarray,
    resolution_m: float,
    p: GlobalPlannerParams,
) -> np.ndarray:
    """:func:`oracle_cost` from one start to every cell of ``goals`` ((N, 2) (col, row)):
    one Dijkstra run (inf where unreachable)."""
    h, w = cost.shape
    cw = cell_weights(cost, p).reshape(h, w)
    rows, cols, data = [], [], []
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        r0, r1 = max(0, -dr), h - max(0, dr)
        c0, c1 = max(0, -dc), w - max(0, dc)
        rr, cc = np.mgrid[r0:r1, c0:c1]
        a = cw[rr, cc]
        b = cw[rr + dr, cc + dc]
        wt = math.hypot(dr, dc) * resolution_m * 0.5 * (a + b)
        ok = np.isfinite(wt)
        u = (rr * w + cc)[ok]
        v = ((rr + dr) * w + cc + dc)[ok]
        rows += [u, v]
        cols += [v, u]
        data += [wt[ok], wt[ok]]
    g = coo_matrix(
        (np.concatenate(data), (np.concatenate(rows), np.concatenate(cols))), shape=(h * w, h * w)
    ).tocsr()
    d = dijkstra(g, indices=start[1] * w + start[0])
    goals = np.asarray(goals, dtype=np.int64).reshape(-1, 2)
    return d[goals[:, 1] * w + goals[:, 0]]
