"""A layered 2D costmap (costmap_2d semantics): static layer, obstacle layer, inflation.

Cell costs are costmap_2d's: 0 free, 1..252 inflated, 253 inscribed (the footprint's inscribed
circle touches an obstacle), 254 lethal, 255 unknown. ``data[row, col]``: row = y index,
col = x index, cell (0, 0)'s lower-left corner at (origin_x_m, origin_y_m); no rotation.

- Static layer: from an :class:`~adaptive_guide.navigation.map_io.OccupancyMap` (/map).
- Obstacle layer: laser end points mark cells lethal; every ray clears the cells it passes
  through (ray tracing, also for no-return rays up to ``raytrace_range_m``), so an obstacle that
  moved away (a pedestrian who walked on: ros-planning/navigation issue 808) is cleared by the
  next rays through its old cells. Marks not re-observed within ``obstacle_persistence_s`` expire
  (cells no ray reaches any more, e.g. behind the robot).
- Footprint clearing (costmap_2d's ``footprint_clearing_enabled``, applied to the static layer
  too): the cells under the robot's own base (:meth:`Costmap.set_footprint_cleared`, each
  cycle) are no obstacle while it stands on them - the robot is there, so they are free; a
  chair of the map that has been moved, or (in the emulator, which lets the base pass through
  map geometry) a base that was driven over a chair's legs and could then plan no way out.
  The cells come back when the base has left them (and the lasers mark what is really there).
- Inflation: cost 253 within the inscribed radius of an obstacle cell centre, then
  ``252 exp(-cost_scaling_factor (d - r_inscribed))`` up to ``inflation_radius_m`` (costmap_2d's
  InflationLayer formula), from an exact Euclidean distance transform.

Incremental (costmap_2d's update bounds): a scan or an expiry records the bounding box of the
cells whose obstacle state really changed (and of cells that stopped being unknown); the next
:meth:`Costmap.update` re-runs the distance transform only on that box grown by twice the
distance range and rewrites distances and costs only on the box grown by the range. That is
exact, bit for bit the full re-inflation (``update(full=True)``; tested on random scan
sequences): a cell farther than the range from every changed cell keeps every obstacle within
the range, and the distance field holds distances up to :attr:`Costmap.distance_range_m`
only (inf beyond), which is what the inflation and the TEB's clearance read. A new static
layer recomputes everything.

Without a map the grid is a lasers-only window that grows or rolls (:meth:`Costmap.hold`,
:meth:`Costmap.regrid`): it keeps given points (the robot, the goal) at least
``window_margin_m`` from its edges, within ``window_max_cells``. The origin moves by whole
cells (from a fixed anchor, so no round-off builds up), every layer is copied to the same world
cells, new cells are unknown, and only the strips within the distance range of the old
extent's edges are re-inflated: bit for bit the full re-inflation of the moved grid.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.spatial import cKDTree

from adaptive_guide.navigation.map_io import OccupancyMap
from adaptive_guide.params import param

# costmap_2d's cost values (costmap_2d/cost_values.h)
FREE = 0
#: the highest cost of a traversable cell (costmap_2d's MAX_NON_OBSTACLE): inflation costs are
#: 1..MAX_NON_OBSTACLE, the global planner scales cost_factor by cost / MAX_NON_OBSTACLE
MAX_NON_OBSTACLE = 252
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255

#: the distance field is exact up to at least this [m] (inf beyond): the TEB's clearance reads
#: it up to its circles' radius + min_obstacle_dist_m + penalty_epsilon (0.4 + 0.25 + 0.05 m);
#: with a margin for tuning. Larger values grow the window of an incremental update.
DISTANCE_FIELD_MIN_RANGE_M = 2.0


@dataclass(frozen=True)
class CostmapParams:
    """Costmap layers (costmap_2d names, SI units)."""

    resolution_m: float = param(0.05, lo=0.005, hi=1.0)  # used when no /map is given
    size_x_m: float = param(20.0, lo=1.0, hi=500.0)  # window without a map, centred on start
    size_y_m: float = param(20.0, lo=1.0, hi=500.0)
    lethal_threshold: int = param(65, lo=1, hi=100)  # /map value >= this is an obstacle
    track_unknown_space: bool = True  # unknown map cells stay unknown until a ray clears them
    obstacle_range_m: float = param(6.0, lo=0.1, hi=100.0)  # mark hits up to this range
    raytrace_range_m: float = param(8.0, lo=0.1, hi=100.0)  # clear along rays up to this range
    obstacle_persistence_s: float = param(5.0, lo=0.0, hi=1e6)  # 0 = marks never expire
    inflation_radius_m: float = param(1.0, lo=0.0, hi=10.0)
    cost_scaling_factor: float = param(3.0, lo=0.0, hi=100.0)  # [1/m]
    # without a map the window grows (or rolls) to keep the robot and the goal at least this
    # far from its edges [m] (>= raytrace_range_m: a scan's rays stay on the grid)
    window_margin_m: float = param(8.0, lo=0.0, hi=500.0)
    # a side that has to move goes this much beyond the margin (fewer, larger grows) [m]
    window_grow_step_m: float = param(5.0, lo=0.0, hi=500.0)
    # the memory bound of the map-less window [cells]: ~22 bytes each in the costmap's layers,
    # ~17 more in the global plan's copy and the A* buffers (4 M: 100 m x 100 m at 5 cm,
    # ~160 MB); a goal whose window would need more is rejected
    window_max_cells: int = param(4_000_000, lo=1, hi=100_000_000)

    def __post_init__(self) -> None:
        r = self.resolution_m
        start = round(self.size_x_m / r) * round(self.size_y_m / r)
        if start > self.window_max_cells:
            raise ValueError(  # (from_mapping prefixes the namespace: .../costmap)
                f"window_max_cells {self.window_max_cells} is below the {start} cells of "
                f"size_x_m x size_y_m at resolution_m {r}"
            )
        robot = (math.ceil(2.0 * self.window_margin_m / r) + 2) ** 2
        if robot > self.window_max_cells:
            raise ValueError(
                f"window_max_cells {self.window_max_cells} is below the {robot} cells of a "
                f"window of twice window_margin_m at resolution_m {r}: the robot alone would "
                "not fit"
            )


@dataclass(frozen=True)
class WindowFit:
    """What :meth:`Costmap.hold` did."""

    ok: bool  # the points and their margin fit within max_cells (else nothing changed)
    regridded: bool  # the grid moved: grew, or rolled
    rolled: bool  # ... and dropped cells of the old extent (they are forgotten)
    needed_cells: int  # the smallest window holding the points and their margin [cells]
    needed_size_m: tuple[float, float]  # its size (x, y) [m]


class Costmap:
    """The layered grid; call :meth:`update` (or read :attr:`cost`) after changing layers."""

    def __init__(
        self,
        params: CostmapParams,
        inscribed_radius_m: float,
        width: int,
        height: int,
        resolution_m: float,
        origin_x_m: float,
        origin_y_m: float,
        frame_id: str = "map",
    ):
        self.p = params
        self.inscribed_radius_m = float(inscribed_radius_m)
        self.width, self.height = int(width), int(height)
        self.resolution_m = float(resolution_m)
        self.origin_x_m, self.origin_y_m = float(origin_x_m), float(origin_y_m)
        # the origin after a regrid is the anchor + whole cells (no round-off accumulates)
        self._anchor_m = (self.origin_x_m, self.origin_y_m)
        self._offset_cells = (0, 0)  # (col, row) of the current cell (0, 0) from the anchor
        self.frame_id = frame_id
        shape = (self.height, self.width)
        init = UNKNOWN if params.track_unknown_space else FREE
        self.static = np.full(shape, init, dtype=np.uint8)
        self.marks = np.zeros(shape, dtype=bool)  # obstacle layer
        self.mark_time = np.zeros(shape, dtype=np.float64)
        self.observed = np.zeros(shape, dtype=bool)  # cleared by a ray at least once
        self.cleared = np.zeros(shape, dtype=bool)  # under the robot's base: no obstacle
        self._cleared_flat = np.zeros(0, dtype=np.int64)  # its cells (flat indices)
        #: distances [m] are exact up to this, inf beyond (see the module doc)
        self.distance_range_m = max(
            params.inflation_radius_m, self.inscribed_radius_m, DISTANCE_FIELD_MIN_RANGE_M
        )
        self._dirty = True  # the next update recomputes everything
        self._lethal_box: list[int] | None = None  # [r0, r1, c0, c1): obstacle state changed
        self._unknown_box: list[int] | None = None  # cells that stopped being unknown
        self._cost = np.zeros(shape, dtype=np.uint8)
        self._dist = np.zeros(shape, dtype=np.float64)
        self._lethal = np.zeros(shape, dtype=bool)
        self._marks_at_update = np.zeros(shape, dtype=bool)  # the marks the grid was made of
        self._tree: cKDTree | None = None
        self._tree_stale = True
        self.version = 0  # bumped whenever the master grid changes
        self.last_update_cells = 0  # cells the last update rewrote (0: nothing to do)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_map(cls, params: CostmapParams, inscribed_radius_m: float, m: OccupancyMap):
        cm = cls(
            params,
            inscribed_radius_m,
            m.width,
            m.height,
            m.resolution_m,
            m.origin_x_m,
            m.origin_y_m,
            m.frame_id,
        )
        cm.set_static(m)
        cm.update()  # inflate now (on the map's arrival), not on the first goal
        return cm

    @classmethod
    def window(cls, params: CostmapParams, inscribed_radius_m: float, cx: float, cy: float, frame):
        """A map-less costmap of size_x_m x size_y_m centred on (cx, cy) [m]."""
        r = params.resolution_m
        w = int(round(params.size_x_m / r))
        h = int(round(params.size_y_m / r))
        return cls(params, inscribed_radius_m, w, h, r, cx - w * r / 2, cy - h * r / 2, frame)

    def set_static(self, m: OccupancyMap) -> None:
        """Static layer from a map of the same geometry."""
        if m.data.shape != self.static.shape:
            raise ValueError("map geometry differs from the costmap's")
        d = m.data.astype(np.int16)
        st = np.full(d.shape, FREE, dtype=np.uint8)
        st[d >= self.p.lethal_threshold] = LETHAL
        st[d < 0] = UNKNOWN if self.p.track_unknown_space else FREE
        self.static = st
        self._dirty = True

    # ------------------------------------------------------------------ moving window
    def hold(
        self, points_xy: np.ndarray, margin_m: float, step_m: float, max_cells: int
    ) -> WindowFit:
        """Grow or roll the grid so that every finite point of ``points_xy`` (N, 2) [m] is at
        least ``margin_m`` inside it, with at most ``max_cells`` cells.

        A side that is too close moves out to the margin + ``step_m``; the grid grows (keeps
        all it has) while that stays within ``max_cells``, else it rolls: it becomes the points'
        box with margin (+ the step when that fits) and drops the rest. When the points' box
        with margin alone exceeds ``max_cells`` nothing changes and ``ok`` is False."""
        xy = np.asarray(points_xy, dtype=float).reshape(-1, 2)
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if not len(xy):
            return WindowFit(True, False, False, 0, (0.0, 0.0))
        res = self.resolution_m
        org = np.array([self.origin_x_m, self.origin_y_m])
        lo = np.floor((xy.min(axis=0) - margin_m - org) / res).astype(np.int64)  # (col, row)
        hi = np.floor((xy.max(axis=0) + margin_m - org) / res).astype(np.int64) + 1
        nw, nh = (int(v) for v in hi - lo)
        needed = nw * nh
        size_m = (nw * res, nh * res)
        if needed > max_cells:
            return WindowFit(False, False, False, needed, size_m)
        if lo[0] >= 0 and lo[1] >= 0 and hi[0] <= self.width and hi[1] <= self.height:
            return WindowFit(True, False, False, needed, size_m)
        step = int(math.ceil(step_m / res))
        c0 = int(lo[0]) - step if lo[0] < 0 else 0
        r0 = int(lo[1]) - step if lo[1] < 0 else 0
        c1 = int(hi[0]) + step if hi[0] > self.width else self.width
        r1 = int(hi[1]) + step if hi[1] > self.height else self.height
        rolled = (c1 - c0) * (r1 - r0) > max_cells
        if rolled:  # the points' box, with the step on every side if that still fits
            pad = step if (nw + 2 * step) * (nh + 2 * step) <= max_cells else 0
            c0, r0 = int(lo[0]) - pad, int(lo[1]) - pad
            c1, r1 = int(hi[0]) + pad, int(hi[1]) + pad
        self.regrid(c0, r0, c1 - c0, r1 - r0)
        return WindowFit(True, True, rolled, needed, size_m)

    def regrid(self, col0: int, row0: int, width: int, height: int) -> None:
        """Make the grid the cells [col0, col0 + width) x [row0, row0 + height) of the current
        one (indices may be negative or beyond it): every layer keeps its value at the same
        world cell, cells new to the grid are unknown (free without track_unknown_space), cells
        outside it are dropped. Distances and costs are re-inflated only within the distance
        range of the old extent's edges (see the module doc): the result equals a full
        re-inflation of the moved grid."""
        width, height = int(width), int(height)
        if width <= 0 or height <= 0:
            raise ValueError(f"regrid to an empty grid ({width} x {height} cells)")
        col0, row0 = int(col0), int(row0)
        old_w, old_h = self.width, self.height
        # the overlap, in the old grid's cells
        oc0, oc1 = max(col0, 0), min(col0 + width, old_w)
        or0, or1 = max(row0, 0), min(row0 + height, old_h)
        overlap = oc0 < oc1 and or0 < or1
        src = np.s_[or0:or1, oc0:oc1]
        dst = np.s_[or0 - row0 : or1 - row0, oc0 - col0 : oc1 - col0]

        def moved(a: np.ndarray, fill) -> np.ndarray:
            out = np.full((height, width), fill, dtype=a.dtype)
            if overlap:
                out[dst] = a[src]
            return out

        init = UNKNOWN if self.p.track_unknown_space else FREE
        self.static = moved(self.static, init)
        self.marks = moved(self.marks, False)
        self.mark_time = moved(self.mark_time, 0.0)
        self.observed = moved(self.observed, False)
        self.cleared = moved(self.cleared, False)
        self._cleared_flat = np.flatnonzero(self.cleared)  # flat indices of the new grid
        # a new cell has no obstacle within range (dist inf) and is unknown: cost = init
        self._cost = moved(self._cost, init)
        self._dist = moved(self._dist, np.inf)
        self._lethal = moved(self._lethal, False)
        self._marks_at_update = moved(self._marks_at_update, False)
        self._lethal_box = _shift_box(self._lethal_box, row0, col0, height, width)
        self._unknown_box = _shift_box(self._unknown_box, row0, col0, height, width)
        self.width, self.height = width, height
        oc, orow = self._offset_cells[0] + col0, self._offset_cells[1] + row0
        self._offset_cells = (oc, orow)
        self.origin_x_m = self._anchor_m[0] + oc * self.resolution_m
        self.origin_y_m = self._anchor_m[1] + orow * self.resolution_m
        if overlap and not self._dirty:
            # the old extent in the new grid's cells; each of its edges that is not an edge of
            # both grids changed what is within range: re-inflate a strip of +-range around it
            a0, a1, b0, b1 = or0 - row0, or1 - row0, oc0 - col0, oc1 - col0
            m = self._range_cells()
            strips = []
            if a0 > 0 or row0 > 0:
                strips.append([a0 - m, a0 + m, b0 - m, b1 + m])
            if a1 < height or row0 + height < old_h:
                strips.append([a1 - m, a1 + m, b0 - m, b1 + m])
            if b0 > 0 or col0 > 0:
                strips.append([a0 - m, a1 + m, b0 - m, b0 + m])
            if b1 < width or col0 + width < old_w:
                strips.append([a0 - m, a1 + m, b1 - m, b1 + m])
            for r0, r1, c0, c1 in strips:
                self._reinflate(max(r0, 0), min(r1, height), max(c0, 0), min(c1, width))
        elif not overlap:
            self._dirty = True  # nothing kept: the next update inflates it all
        self._tree_stale = True
        self.version += 1

    def _range_cells(self) -> int:
        """The distance field's range in cells (a cell farther than this from every lethal
        cell has distance inf)."""
        return int(math.ceil(self.distance_range_m / self.resolution_m)) + 1

    def _reinflate(self, r0: int, r1: int, c0: int, c1: int) -> None:
        """Distances and costs of the cells [r0, r1) x [c0, c1) from the current lethal cells
        (the transform sees every lethal cell within range of the window)."""
        if r0 >= r1 or c0 >= c1:
            return
        m = self._range_cells()
        e0, e1 = max(r0 - m, 0), min(r1 + m, self.height)
        f0, f1 = max(c0 - m, 0), min(c1 + m, self.width)
        d = self._distance(self._lethal[e0:e1, f0:f1])
        ws = np.s_[r0:r1, c0:c1]
        self._dist[ws] = d[r0 - e0 : r1 - e0, c0 - f0 : c1 - f0]
        cost = inflate(
            self._dist[ws], self.inscribed_radius_m, self.p.inflation_radius_m,
            self.p.cost_scaling_factor,
        )  # fmt: skip
        unknown = (self.static[ws] == UNKNOWN) & ~self.observed[ws] & ~self._lethal[ws]
        cost[unknown & (cost < INSCRIBED)] = UNKNOWN
        self._cost[ws] = cost

    # ------------------------------------------------------------------ geometry
    def world_to_cell(self, xy: np.ndarray) -> np.ndarray:
        """(N, 2) [m] -> (N, 2) integer (col, row); may lie outside the grid."""
        xy = np.asarray(xy, dtype=float)
        return np.floor((xy - [self.origin_x_m, self.origin_y_m]) / self.resolution_m).astype(
            np.int64
        )

    def cell_to_world(self, cr: np.ndarray) -> np.ndarray:
        """(N, 2) (col, row) -> cell centres (N, 2) [m]."""
        cr = np.asarray(cr, dtype=float)
        return (cr + 0.5) * self.resolution_m + [self.origin_x_m, self.origin_y_m]

    def in_bounds(self, cr: np.ndarray) -> np.ndarray:
        cr = np.atleast_2d(cr)
        c, r = cr[:, 0], cr[:, 1]
        return (c >= 0) & (c < self.width) & (r >= 0) & (r < self.height)

    # ------------------------------------------------------------------ obstacle layer
    def update_scan(
        self,
        sensor_xy: tuple[float, float],
        end_xy: np.ndarray,
        is_hit: np.ndarray,
        stamp_s: float,
        mark: np.ndarray | None = None,
    ) -> None:
        """One laser scan in the costmap frame.

        sensor_xy: the laser's position [m]; end_xy (N, 2): each ray's end point [m] (for a
        no-return ray a point along it at >= raytrace_range_m); is_hit (N,): the ray hit
        something at end_xy; mark (N,): which hits may be marked (default all hits; the
        planner leaves out the guided person and tracked moving obstacles). Rays clear first,
        then hits mark, so a cell hit in this scan stays an obstacle.
        """
        end_xy = np.asarray(end_xy, dtype=float).reshape(-1, 2)
        is_hit = np.asarray(is_hit, dtype=bool).reshape(-1)
        if end_xy.shape[0] == 0:
            return
        o = np.asarray(sensor_xy, dtype=float)
        d = end_xy - o
        rng = np.linalg.norm(d, axis=1)
        ok = np.isfinite(rng) & (rng > 1e-6)
        d, rng, hit, ends = d[ok], rng[ok], is_hit[ok], end_xy[ok]
        mk = (np.ones_like(hit) if mark is None else np.asarray(mark, bool).reshape(-1)[ok]) & hit
        res = self.resolution_m
        # clearing: sample every ray at half a cell up to (range - one cell) or raytrace range
        length = np.minimum(np.where(hit, rng - res, rng), self.p.raytrace_range_m)
        length = np.maximum(length, 0.0)
        step = 0.5 * res
        m = int(math.ceil(length.max() / step)) + 1 if length.size else 0
        touched: list[np.ndarray] = []  # flat indices of cleared and marked cells
        if m > 0:
            t = np.arange(m) * step
            u = d / rng[:, None]
            valid = t[None, :] <= length[:, None]
            px = o[0] + u[:, 0:1] * t[None, :]
            py = o[1] + u[:, 1:2] * t[None, :]
            cx = np.floor((px[valid] - self.origin_x_m) / res).astype(np.int64)
            cy = np.floor((py[valid] - self.origin_y_m) / res).astype(np.int64)
            inb = (cx >= 0) & (cx < self.width) & (cy >= 0) & (cy < self.height)
            cx, cy = cx[inb], cy[inb]
            if cx.size:
                flat = cy * self.width + cx
                touched.append(flat)
                self._note_observed(flat)
                self.marks[cy, cx] = False
                self.observed[cy, cx] = True
        # marking: hits within obstacle range
        sel = mk & (rng <= self.p.obstacle_range_m)
        if sel.any():
            cr = self.world_to_cell(ends[sel])
            inb = self.in_bounds(cr)
            cr = cr[inb]
            flat = cr[:, 1] * self.width + cr[:, 0]
            touched.append(flat)
            self._note_observed(flat)
            self.marks[cr[:, 1], cr[:, 0]] = True
            self.mark_time[cr[:, 1], cr[:, 0]] = stamp_s
            self.observed[cr[:, 1], cr[:, 0]] = True
        if touched:
            cells = np.concatenate(touched)
            # the obstacle state changed where a cell's mark differs from the one the grid was
            # made of (a static obstacle stays lethal whatever its mark)
            changed = cells[
                (self.marks.flat[cells] != self._marks_at_update.flat[cells])
                & (self.static.flat[cells] != LETHAL)
            ]
            self._lethal_box = _grow_box(self._lethal_box, changed, self.width)

    def expire(self, now_s: float) -> None:
        """Drop marks older than obstacle_persistence_s (0 disables)."""
        if self.p.obstacle_persistence_s <= 0.0:
            return
        # the marked cells first: a scan of the bool grid, not of every cell's time
        marked = np.flatnonzero(self.marks)
        old = marked[self.mark_time.flat[marked] < now_s - self.p.obstacle_persistence_s]
        if old.size:
            self.marks.flat[old] = False
            old = old[self.static.flat[old] != LETHAL]
            self._lethal_box = _grow_box(self._lethal_box, old, self.width)

    def clear_marks(self) -> int:
        """Drop every mark of the obstacle layer (move_base's clear-costmap recovery; the next
        scans mark again what is really there). Returns how many marks were dropped."""
        marked = np.flatnonzero(self.marks)
        if marked.size:
            self.marks.flat[marked] = False
            changed = marked[self.static.flat[marked] != LETHAL]
            self._lethal_box = _grow_box(self._lethal_box, changed, self.width)
        return int(marked.size)

    def set_footprint_cleared(self, cells_cr: np.ndarray) -> int:
        """The cells (K, 2) (col, row) under the robot's base now (off-grid ones ignored):
        they are no obstacle until the next call, and their marks are dropped (costmap_2d's
        footprint clearing). Returns how many of them held an obstacle of the static layer or
        a mark (0 when the base stands clear, as it should)."""
        cr = np.asarray(cells_cr, dtype=np.int64).reshape(-1, 2)
        cr = cr[self.in_bounds(cr)]
        new = np.unique(cr[:, 1] * self.width + cr[:, 0])
        old = self._cleared_flat
        under = int(np.count_nonzero((self.static.flat[new] == LETHAL) | self.marks.flat[new]))
        flips = np.setxor1d(old, new, assume_unique=True)
        # only a flip on an obstacle cell changes the grid (the base moving over free cells,
        # every cycle, must not re-inflate its surroundings)
        flips = flips[(self.static.flat[flips] == LETHAL) | self.marks.flat[flips]]
        if flips.size:
            self._lethal_box = _grow_box(self._lethal_box, flips, self.width)
        self.cleared.flat[old] = False
        self.cleared.flat[new] = True
        self.marks.flat[new] = False
        self._cleared_flat = new
        return under

    def _note_observed(self, flat: np.ndarray) -> None:
        """Cells ``flat`` are observed now: those that were unknown change their cost."""
        new = flat[~self.observed.flat[flat] & (self.static.flat[flat] == UNKNOWN)]
        self._unknown_box = _grow_box(self._unknown_box, new, self.width)

    # ------------------------------------------------------------------ master grid
    def update(self, full: bool = False) -> None:
        """Bring the master grid, the distance field and the obstacle KD-tree up to date: only
        the windows the scans changed since the last update (see the module doc), or all of it
        after a new static layer or with ``full`` (the reference the incremental update equals
        bit for bit)."""
        if full or self._dirty:
            self._update_all()
        elif self._lethal_box is not None or self._unknown_box is not None:
            self._update_windows()
        else:
            self.last_update_cells = 0
            return
        self._lethal_box = self._unknown_box = None
        self._dirty = False
        self.version += 1

    def _update_all(self) -> None:
        lethal = ((self.static == LETHAL) | self.marks) & ~self.cleared
        self._lethal = lethal
        self._dist = self._distance(lethal)
        cost = inflate(
            self._dist, self.inscribed_radius_m, self.p.inflation_radius_m,
            self.p.cost_scaling_factor,
        )  # fmt: skip
        # unknown space keeps 255 unless the inflation makes it inscribed or lethal
        unknown = (self.static == UNKNOWN) & ~self.observed & ~lethal
        cost[unknown & (cost < INSCRIBED)] = UNKNOWN
        self._cost = cost
        self._marks_at_update = self.marks.copy()
        self._tree_stale = True
        self.last_update_cells = cost.size

    def _update_windows(self) -> None:
        h, w = self.height, self.width
        m = self._range_cells()
        win = None  # [r0, r1, c0, c1): distances and costs rewritten
        if self._lethal_box is not None:
            r0, r1, c0, c1 = self._lethal_box
            lb = np.s_[r0:r1, c0:c1]
            self._lethal[lb] = ((self.static[lb] == LETHAL) | self.marks[lb]) & ~self.cleared[lb]
            self._marks_at_update[lb] = self.marks[lb]  # every changed mark is inside lb
            # the transform sees every obstacle within the range of the window (2 m around)
            e0, e1 = max(r0 - 2 * m, 0), min(r1 + 2 * m, h)
            f0, f1 = max(c0 - 2 * m, 0), min(c1 + 2 * m, w)
            win = [max(r0 - m, 0), min(r1 + m, h), max(c0 - m, 0), min(c1 + m, w)]
            d = self._distance(self._lethal[e0:e1, f0:f1])
            self._dist[win[0] : win[1], win[2] : win[3]] = d[
                win[0] - e0 : win[1] - e0, win[2] - f0 : win[3] - f0
            ]
            self._tree_stale = True
        if self._unknown_box is not None:
            win = self._unknown_box if win is None else _union(win, self._unknown_box)
        r0, r1, c0, c1 = win
        ws = np.s_[r0:r1, c0:c1]
        cost = inflate(
            self._dist[ws], self.inscribed_radius_m, self.p.inflation_radius_m,
            self.p.cost_scaling_factor,
        )  # fmt: skip
        unknown = (self.static[ws] == UNKNOWN) & ~self.observed[ws] & ~self._lethal[ws]
        cost[unknown & (cost < INSCRIBED)] = UNKNOWN
        # a new array (1 byte per cell): a caller holding the old grid keeps its snapshot
        self._cost = self._cost.copy()
        self._cost[ws] = cost
        self.last_update_cells = cost.size

    def _distance(self, lethal: np.ndarray) -> np.ndarray:
        """Exact Euclidean distance [m] from each cell centre to the nearest cell of
        ``lethal``, inf beyond distance_range_m (and everywhere without an obstacle)."""
        if not lethal.any():
            return np.full(lethal.shape, np.inf)
        dist = ndimage.distance_transform_edt(~lethal) * self.resolution_m
        dist[dist > self.distance_range_m] = np.inf
        return dist

    def snapshot(self) -> Costmap:
        """The master grid now, with its geometry (size, origin, frame), for a reader outside
        the owner's lock (the node publishes it while a goal may grow the window): later
        scans, updates and regrids of this costmap do not change the snapshot's
        :attr:`cost` or :meth:`to_occupancy_values` (the master grid is replaced on every
        change, never written in place). Its other layers are shared: read only those two."""
        self.update()
        return copy.copy(self)

    @property
    def cost(self) -> np.ndarray:
        """The master grid (uint8, costmap_2d values)."""
        self.update()
        return self._cost

    @property
    def distance_m(self) -> np.ndarray:
        """Distance [m] from each cell centre to the nearest lethal cell centre, exact up to
        :attr:`distance_range_m`, inf beyond (and where there is none). Updated in place."""
        self.update()
        return self._dist

    @property
    def obstacle_tree(self) -> cKDTree | None:
        """KD-tree of lethal cell centres [m] (None when there are none); rebuilt when it is
        asked for after the obstacles changed."""
        self.update()
        if self._tree_stale:
            rows, cols = np.nonzero(self._lethal)
            pts = self.cell_to_world(np.column_stack([cols, rows]))
            self._tree = cKDTree(pts) if rows.size else None
            self._tree_stale = False
        return self._tree

    def distance_at(self, xy: np.ndarray) -> np.ndarray:
        """Bilinear interpolation of :attr:`distance_m` at points (N, 2) [m]; outside the grid
        the distance is 0 (the grid's edge is treated as unknown territory)."""
        self.update()
        return bilinear(self._dist, xy, self.origin_x_m, self.origin_y_m, self.resolution_m)

    def cost_at(self, xy: np.ndarray) -> np.ndarray:
        """Master cost of the cells containing points (N, 2); off-grid points are UNKNOWN."""
        cr = self.world_to_cell(np.atleast_2d(xy))
        inb = self.in_bounds(cr)
        out = np.full(len(cr), UNKNOWN, dtype=np.uint8)
        out[inb] = self.cost[cr[inb, 1], cr[inb, 0]]
        return out

    def to_occupancy_values(self) -> np.ndarray:
        """int8 nav_msgs/OccupancyGrid values (costmap_2d's translation: 254 -> 100,
        253 -> 99, 1..252 -> 1..98, 255 -> -1)."""
        return _OCCUPANCY_OF_COST[self.cost]  # one table look-up per cell (4 M cells: ~10 ms)


def _occupancy_table() -> np.ndarray:
    """The OccupancyGrid value of each cost 0..255 (see Costmap.to_occupancy_values)."""
    c = np.arange(256, dtype=np.int16)
    out = np.rint(1.0 + 97.0 * (c - 1) / (MAX_NON_OBSTACLE - 1)).astype(np.int16)
    out[c == 0] = 0
    out[c == INSCRIBED] = 99
    out[c == LETHAL] = 100
    out[c == UNKNOWN] = -1
    return out.astype(np.int8)


_OCCUPANCY_OF_COST = _occupancy_table()


def _grow_box(box: list[int] | None, flat: np.ndarray, width: int) -> list[int] | None:
    """The bounding box [r0, r1, c0, c1) of ``box`` and the cells ``flat`` (row-major)."""
    if not len(flat):
        return box
    rows, cols = np.divmod(flat, width)
    new = [int(rows.min()), int(rows.max()) + 1, int(cols.min()), int(cols.max()) + 1]
    return new if box is None else _union(box, new)


def _shift_box(box: list[int] | None, row0: int, col0: int, h: int, w: int) -> list[int] | None:
    """``box`` [r0, r1, c0, c1) in a grid whose cell (col0, row0) becomes (0, 0), clipped to
    h x w cells (None when nothing of it is left)."""
    if box is None:
        return None
    r0, r1 = max(box[0] - row0, 0), min(box[1] - row0, h)
    c0, c1 = max(box[2] - col0, 0), min(box[3] - col0, w)
    return [r0, r1, c0, c1] if r0 < r1 and c0 < c1 else None


def _union(a: list[int], b: list[int]) -> list[int]:
    return [min(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), max(a[3], b[3])]


def inflate(dist_m: np.ndarray, inscribed_m: float, radius_m: float, scaling: float) -> np.ndarray:
    """costmap_2d InflationLayer costs from a distance field [m] (0 on lethal cells)."""
    cost = np.zeros(dist_m.shape, dtype=np.uint8)
    band = (dist_m > inscribed_m) & (dist_m <= max(radius_m, inscribed_m))
    cost[band] = np.clip(
        np.floor(MAX_NON_OBSTACLE * np.exp(-scaling * (dist_m[band] - inscribed_m))),
        1,
        MAX_NON_OBSTACLE,
    ).astype(np.uint8)
    cost[dist_m <= inscribed_m] = INSCRIBED
    cost[dist_m <= 0.0] = LETHAL
    return cost


def bilinear(grid: np.ndarray, xy: np.ndarray, ox: float, oy: float, res: float) -> np.ndarray:
    """Bilinear interpolation of cell-centred ``grid`` at points (N, 2) [m]; 0 outside."""
    xy = np.atleast_2d(np.asarray(xy, dtype=float))
    h, w = grid.shape
    fx = (xy[:, 0] - ox) / res - 0.5
    fy = (xy[:, 1] - oy) / res - 0.5
    inside = (fx >= 0) & (fx <= w - 1) & (fy >= 0) & (fy <= h - 1)
    fx = np.clip(fx, 0, w - 1.000001)
    fy = np.clip(fy, 0, h - 1.000001)
    x0 = np.floor(fx).astype(np.int64)
    y0 = np.floor(fy).astype(np.int64)
    ax, ay = fx - x0, fy - y0
    big = 1e3  # inf (no obstacle at all) as a large finite distance
    v00 = np.minimum(grid[y0, x0], big)
    v10 = np.minimum(grid[y0, x0 + 1], big)
    v01 = np.minimum(grid[y0 + 1, x0], big)
    v11 = np.minimum(grid[y0 + 1, x0 + 1], big)
    out = (v00 * (1 - ax) + v10 * ax) * (1 - ay) + (v01 * (1 - ax) + v11 * ax) * ay
    return np.where(inside, out, 0.0)
