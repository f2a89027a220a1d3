"""The base's swept footprint and the person's time outside it (Fig. 4), ROS-free.

``outside_footprint_pct``: % of samples at which the person (ground truth Σ_H, at leg height) is
outside the base's *swept* footprint, the union of the base rectangle over the whole run (the
grey area of the paper's Fig. 4); rasterised at ``grid_m``. ``from_first_entry``: counted from
the first sample at which the person is inside it. At the start the person stands behind the
still base, D2 + D3 behind its centre, where no footprint has been swept yet: those samples say
nothing about the guidance (the paper's adaptive trials report 0 %).
"""

from __future__ import annotations

import math

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import rot2

GRID_M = 0.02  # raster cell of the footprint metric [m]


def swept_footprint_mask(
    base: np.ndarray, length_m: float, width_m: float, grid_m: float, margin_m: float = 1.0
) -> tuple[np.ndarray, np.ndarray, float]:
    """Raster of the union of the base rectangle over its poses (N, 3) in odom.

    Returns (mask[row, col], origin_xy [m], grid_m), row along y, col along x.
    """
    lo = base[:, :2].min(axis=0) - (max(length_m, width_m) + margin_m)
    hi = base[:, :2].max(axis=0) + (max(length_m, width_m) + margin_m)
    nx, ny = (np.ceil((hi - lo) / grid_m).astype(int) + 1).tolist()
    mask = np.zeros((ny, nx), dtype=bool)
    # cell centres of a local patch around each pose; the rectangle test in the base frame
    half = 0.5 * math.hypot(length_m, width_m)
    r = int(math.ceil(half / grid_m)) + 1
    offs = np.arange(-r, r + 1) * grid_m
    gx, gy = np.meshgrid(offs, offs)
    for x, y, yaw in base:
        ci, cj = int(round((x - lo[0]) / grid_m)), int(round((y - lo[1]) / grid_m))
        px = lo[0] + ci * grid_m + gx - x
        py = lo[1] + cj * grid_m + gy - y
        u, v = rot2(px, py, -yaw)  # the cell offsets (odom axes) in the base frame
        inside = (np.abs(u) <= length_m / 2) & (np.abs(v) <= width_m / 2)
        rows, cols = np.nonzero(inside)
        mask[cj - r + rows, ci - r + cols] = True
    return mask, lo, grid_m


def inside_footprint(
    base: np.ndarray,
    human: np.ndarray,
    length_m: float = rd.BASE_LENGTH_M,
    width_m: float = rd.BASE_WIDTH_M,
    grid_m: float = GRID_M,
) -> np.ndarray:
    """Per person sample (N, 2) [m]: is it inside the base's swept footprint (bool (N,))."""
    human = np.asarray(human, dtype=float).reshape(-1, 2)
    if len(human) == 0 or len(base) == 0:
        return np.zeros(len(human), dtype=bool)
    mask, lo, g = swept_footprint_mask(np.asarray(base, float), length_m, width_m, grid_m)
    cols = np.round((human[:, 0] - lo[0]) / g).astype(int)
    rows = np.round((human[:, 1] - lo[1]) / g).astype(int)
    ok = (rows >= 0) & (rows < mask.shape[0]) & (cols >= 0) & (cols < mask.shape[1])
    inside = np.zeros(len(human), dtype=bool)
    inside[ok] = mask[rows[ok], cols[ok]]
    return inside


def outside_pct(inside: np.ndarray, from_first_entry: bool = False) -> float:
    """% of samples not ``inside`` (NaN without samples); ``from_first_entry``: counted from
    the first inside sample (a person who never enters is outside 100 % of the time)."""
    inside = np.asarray(inside, dtype=bool)
    if inside.size == 0:
        return float("nan")
    if from_first_entry and inside.any():
        inside = inside[int(np.argmax(inside)) :]
    return 100.0 * float(np.mean(~inside))


def outside_footprint_pct(
    base: np.ndarray,
    human: np.ndarray,
    length_m: float = rd.BASE_LENGTH_M,
    width_m: float = rd.BASE_WIDTH_M,
    grid_m: float = GRID_M,
    from_first_entry: bool = False,
) -> float:
    """% of the person's samples outside the base's swept footprint (module docstring)."""
    if len(human) == 0 or len(base) == 0:
        return float("nan")
    return outside_pct(inside_footprint(base, human, length_m, width_m, grid_m), from_first_entry)
