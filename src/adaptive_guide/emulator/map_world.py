"""Worlds from maps: the occupied cells of a map_server map as few merged standing boxes.

An occupancy grid (navigation.map_io.OccupancyMap: ``data[row, col]``, row 0 at the origin,
-1 unknown, 0..100) becomes LiDAR-visible geometry: every cell whose value is at least the
occupied threshold is covered by exactly one box, cells that are free or unknown by none
(unknown means nobody has looked there: nothing is there for the emulated LiDARs to see).
Cells are merged into rectangles so that the world's single static triangle mesh stays small
and the rays fast: each row's runs of occupied cells, a run continuing the rectangle of the
row below when it spans the same columns (an exact, disjoint cover).

Frames: the grid is placed by its origin pose (x, y, yaw) in the map frame, which is the
scenario's frame, which is the emulator's odom (the base starts at the scenario's start pose
in it): cell (r, c) covers [c, c + 1] x [r, r + 1] * resolution in the grid's own axes.

ROS-free and pybullet-free.
"""

from __future__ import annotations

import math

import numpy as np

from adaptive_guide.navigation.map_io import OccupancyMap

#: a cell with at least this value is an obstacle (obstacle_avoidance's costmap
#: ``lethal_threshold`` default, and what map_io.save_map writes black)
OCCUPIED_THRESHOLD = 65


def occupied_mask(m: OccupancyMap, threshold: int = OCCUPIED_THRESHOLD) -> np.ndarray:
    """(height, width) bool: the cells that are walls (value >= threshold; -1 never is)."""
    return m.data.astype(np.int16) >= threshold


def merge_rectangles(mask: np.ndarray) -> np.ndarray:
    """Rectangles (K, 4) int ``[r0, c0, r1, c1)`` covering exactly the True cells of ``mask``,
    disjointly: each row's runs, a run extending the rectangle below it when it has the same
    columns (row runs merged vertically). Rows are visited bottom to top."""
    mask = np.asarray(mask, dtype=bool)
    if mask.ndim != 2:
        raise ValueError(f"merge_rectangles: a 2-D mask is needed, got shape {mask.shape}")
    h, w = mask.shape
    padded = np.zeros((h, w + 2), dtype=np.int8)
    padded[:, 1:-1] = mask
    edges = np.diff(padded, axis=1)  # +1 where a run starts, -1 one past where it ends
    done: list[tuple[int, int, int, int]] = []
    open_rects: dict[tuple[int, int], int] = {}  # (c0, c1) -> r0 of the rectangle in progress
    for r in range(h):
        starts = np.flatnonzero(edges[r] == 1)
        ends = np.flatnonzero(edges[r] == -1)
        runs = set(zip(starts.tolist(), ends.tolist(), strict=True))
        for span in [s for s in open_rects if s not in runs]:
            done.append((open_rects.pop(span), span[0], r, span[1]))
        for span in runs:
            open_rects.setdefault(span, r)
    done += [(r0, c0, h, c1) for (c0, c1), r0 in open_rects.items()]
    return np.array(sorted(done), dtype=np.int64).reshape(-1, 4)


def rectangles_mask(rects: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """How many rectangles ``[r0, c0, r1, c1)`` cover each cell of a grid of ``shape`` (int):
    the merge's cover is exact and disjoint when this equals the mask as 0/1."""
    count = np.zeros(shape, dtype=np.int32)
    for r0, c0, r1, c1 in np.asarray(rects, dtype=np.int64).reshape(-1, 4):
        count[r0:r1, c0:c1] += 1
    return count


def cell_to_map(m: OccupancyMap, row: float, col: float) -> tuple[float, float]:
    """The map-frame point [m] of the grid coordinates (row, col) [cells] (corner (0, 0) is
    the origin; a cell's centre is (r + 0.5, c + 0.5)), through the origin's yaw."""
    gx, gy = col * m.resolution_m, row * m.resolution_m
    c, s = math.cos(m.origin_yaw_rad), math.sin(m.origin_yaw_rad)
    return m.origin_x_m + c * gx - s * gy, m.origin_y_m + s * gx + c * gy


def map_to_cell(m: OccupancyMap, x_m: float, y_m: float) -> tuple[int, int] | None:
    """The (row, col) of the cell holding the map-frame point (x, y) [m]; None off the grid."""
    dx, dy = x_m - m.origin_x_m, y_m - m.origin_y_m
    c, s = math.cos(m.origin_yaw_rad), math.sin(m.origin_yaw_rad)
    col = math.floor((c * dx + s * dy) / m.resolution_m)
    row = math.floor((-s * dx + c * dy) / m.resolution_m)
    if 0 <= row < m.height and 0 <= col < m.width:
        return row, col
    return None


def map_boxes(
    m: OccupancyMap, height_m: float = 2.0, threshold: int = OCCUPIED_THRESHOLD
) -> list[tuple[float, float, float, float, float, float]]:
    """The map's walls as standing boxes (x, y, yaw, size_x, size_y, height) [m, rad] in the
    map frame (World.boxes' layout): the merged rectangles of the occupied cells, yawed by
    the grid's origin yaw."""
    res = m.resolution_m
    out = []
    for r0, c0, r1, c1 in merge_rectangles(occupied_mask(m, threshold)).tolist():
        x, y = cell_to_map(m, 0.5 * (r0 + r1), 0.5 * (c0 + c1))
        out.append((x, y, m.origin_yaw_rad, (c1 - c0) * res, (r1 - r0) * res, height_m))
    return out


def gap_to_occupied(
    m: OccupancyMap, x_m: float, y_m: float, threshold: int = OCCUPIED_THRESHOLD
) -> float:
    """Distance [m] from the map-frame point (x, y) to the nearest occupied cell among the
    3 x 3 cells around the point's cell (0 inside one; inf if none is occupied or the point is
    off the grid): how the tests check that a LiDAR return lies on a wall of the map."""
    cell = map_to_cell(m, x_m, y_m)
    if cell is None:
        return math.inf
    dx, dy = x_m - m.origin_x_m, y_m - m.origin_y_m
    c, s = math.cos(m.origin_yaw_rad), math.sin(m.origin_yaw_rad)
    gx, gy = (c * dx + s * dy) / m.resolution_m, (-s * dx + c * dy) / m.resolution_m
    best = math.inf
    for r in range(max(0, cell[0] - 1), min(m.height, cell[0] + 2)):
        for col in range(max(0, cell[1] - 1), min(m.width, cell[1] + 2)):
            if m.data[r, col] >= threshold:
                ex, ey = max(col - gx, 0.0, gx - col - 1), max(r - gy, 0.0, gy - r - 1)
                best = min(best, math.hypot(ex, ey) * m.resolution_m)
    return best
