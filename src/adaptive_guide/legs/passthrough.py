"""Scan to points, into the base frame, and the passthrough filter (paper Sec. II-D).

"The first step consists of filtering the laser point cloud data using a passthrough filter
based on user-defined angle and distance ranges to discard noise and background objects."
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from adaptive_guide.geometry import TWO_PI


@dataclass
class ScanPoints:
    """The valid returns of one scan in the sensor frame, and why the others were dropped."""

    points: np.ndarray  # (N, 2) [m]
    n_beams: int
    n_nonfinite: int  # NaN or inf
    n_out_of_range: int  # outside [range_min, range_max] of the scan


def ranges_to_points(
    ranges: np.ndarray,
    angle_min_rad: float,
    angle_increment_rad: float,
    range_min_m: float,
    range_max_m: float,
) -> ScanPoints:
    """Polar returns -> Cartesian points in the sensor frame; NaN/inf and out-of-range dropped.

    A scan whose angle parameters are not finite yields no point (the caller logs it).
    """
    r = np.asarray(ranges, dtype=float).ravel()
    n = r.size
    if not (math.isfinite(angle_min_rad) and math.isfinite(angle_increment_rad)) or n == 0:
        return ScanPoints(np.zeros((0, 2)), n, n, 0)
    finite = np.isfinite(r)
    lo = range_min_m if math.isfinite(range_min_m) else 0.0
    hi = range_max_m if math.isfinite(range_max_m) and range_max_m > 0 else np.inf
    with np.errstate(invalid="ignore"):
        in_range = finite & (r >= lo) & (r <= hi) & (r > 0.0)
    a = angle_min_rad + angle_increment_rad * np.flatnonzero(in_range)
    rv = r[in_range]
    pts = np.column_stack((rv * np.cos(a), rv * np.sin(a)))
    return ScanPoints(pts, n, int(n - finite.sum()), int(finite.sum() - in_range.sum()))


def passthrough_mask(
    points_base: np.ndarray,
    min_range_m: float,
    max_range_m: float,
    min_angle_rad: float,
    max_angle_rad: float,
) -> np.ndarray:
    """Points (N, 2) in the base frame inside the region: range from the base origin in
    [min, max] and bearing in the counter-clockwise window [min_angle, max_angle] (which may
    cross +-pi). The bearing is measured from min_angle into [0, 2 pi) (not an angle wrap:
    a window test)."""
    x, y = points_base[:, 0], points_base[:, 1]
    rng = np.hypot(x, y)
    width = max_angle_rad - min_angle_rad
    keep = (rng >= min_range_m) & (rng <= max_range_m)
    if width < TWO_PI - 1e-9:
        rel = np.mod(np.arctan2(y, x) - min_angle_rad, TWO_PI)
        keep &= rel <= width
    return keep
