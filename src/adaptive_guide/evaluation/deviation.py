"""The person's lateral deviation |p_y| from Σ_H_des (eq. 13 before saturation; Fig. 6),
ROS-free."""

from __future__ import annotations

import numpy as np

from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.geometry import rot2


def lateral_deviation(
    human_xy: tuple[float, float], desired_pose: tuple[float, float, float]
) -> float:
    """y [m] of Σ_H in the frame of Σ_H_des (l_y of eq. 13; p_y = -l_y)."""
    dx, dy = human_xy[0] - desired_pose[0], human_xy[1] - desired_pose[1]
    return rot2(dx, dy, -desired_pose[2])[1]


def abs_py_series(trace: RunTrace) -> np.ndarray:
    """|p_y| [m] per sample (NaN where Σ_H or Σ_H_des is missing)."""
    return np.array(
        [
            abs(lateral_deviation(h, d)) if h is not None and d is not None else np.nan
            for h, d in zip(trace.human, trace.human_desired, strict=True)
        ],
        dtype=float,
    )


def normalized_py_profile(trace: RunTrace, bins: int = 50) -> list[float]:
    """Mean |p_y| [m] in ``bins`` bins of normalised time (Fig. 6b)."""
    t = np.asarray(trace.t_s, dtype=float)
    if len(t) < 2:
        return [float("nan")] * bins
    s = (t - t[0]) / (t[-1] - t[0])
    vals = abs_py_series(trace)
    idx = np.minimum((s * bins).astype(int), bins - 1)
    out = []
    for b in range(bins):
        v = vals[(idx == b) & np.isfinite(vals)]
        out.append(float(v.mean()) if v.size else float("nan"))
    return out
