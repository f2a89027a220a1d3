"""Stalls of a run (issue 12 "never freeze"): the base still for longer than 30 s of sim time
while no fault event is active and the goal is not reached. ROS-free.

"Still" is judged on the trace's base poses (finite differences between samples, the trace's
own clock): linear speed below :data:`STILL_SPEED_MPS` (the issue's "stopped" figure) and yaw
rate below :data:`STILL_YAW_RATE_RADPS` (a base turning on the spot to search is not frozen).
A fault is active from its start to its end (report.json ``events``: ``t_s`` .. ``end_s``; an
event that never ended is active to the end of the run).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from adaptive_guide.geometry import wrap_angle

#: below this linear speed the base is still [m/s] (issue 12: "below 0.05 m/s")
STILL_SPEED_MPS = 0.05
#: ... and below this yaw rate [rad/s] (about 6 deg/s)
STILL_YAW_RATE_RADPS = 0.1
#: a still spell longer than this is a stall [s] sim (issue 12)
STALL_MIN_S = 30.0


def fault_intervals(events: Sequence[dict]) -> list[tuple[float, float]]:
    """[start, end] [s] of each fault event of report.json ``events`` (``end_s`` None: to the
    end of the run, +inf); instant events (end == start) give nothing."""
    out = []
    for ev in events:
        t0 = ev.get("t_s")
        if t0 is None:
            continue
        t1 = ev.get("end_s")
        t1 = math.inf if t1 is None else float(t1)
        if t1 > t0:
            out.append((float(t0), t1))
    return out


def still_mask(
    t_s: Sequence[float],
    base: Sequence[Sequence[float]],
    speed_mps: float = STILL_SPEED_MPS,
    yaw_rate_radps: float = STILL_YAW_RATE_RADPS,
) -> np.ndarray:
    """Per sample: is the base still over the interval that ends there (the first sample takes
    the second's)? ``base`` rows are (x [m], y [m], yaw [rad])."""
    t = np.asarray(t_s, dtype=float)
    b = np.asarray(base, dtype=float).reshape(-1, 3)
    if t.size < 2:
        return np.zeros(t.size, dtype=bool)
    dt = np.maximum(np.diff(t), 1e-9)
    v = np.hypot(np.diff(b[:, 0]), np.diff(b[:, 1])) / dt
    dyaw = wrap_angle(np.diff(b[:, 2]))
    w = np.abs(dyaw) / dt
    still = (v < speed_mps) & (w < yaw_rate_radps)
    return np.concatenate([still[:1], still])


def find_stalls(
    t_s: Sequence[float],
    base: Sequence[Sequence[float]],
    faults: Sequence[tuple[float, float]] = (),
    reached_s: float | None = None,
    min_duration_s: float = STALL_MIN_S,
    speed_mps: float = STILL_SPEED_MPS,
    yaw_rate_radps: float = STILL_YAW_RATE_RADPS,
) -> dict:
    """The stalls of a trace: spells of consecutive samples with the base still, no fault
    active (``faults``: [start, end] [s]) and before ``reached_s`` (None: never reached),
    lasting more than ``min_duration_s``. Returns ``{"count", "intervals": [[t0, t1], ...],
    "total_s", "min_duration_s", "still_speed_mps", "still_yaw_rate_radps"}``."""
    t = np.asarray(t_s, dtype=float)
    ok = still_mask(t, base, speed_mps, yaw_rate_radps)
    for t0, t1 in faults:
        ok &= ~((t >= t0) & (t <= t1))
    if reached_s is not None:
        ok &= t < reached_s
    intervals = []
    i, n = 0, t.size
    while i < n:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and ok[j + 1]:
            j += 1
        if t[j] - t[i] > min_duration_s:
            intervals.append([float(t[i]), float(t[j])])
        i = j + 1
    return {
        "count": len(intervals),
        "intervals": intervals,
        "total_s": float(sum(b - a for a, b in intervals)),
        "min_duration_s": min_duration_s,
        "still_speed_mps": speed_mps,
        "still_yaw_rate_radps": yaw_rate_radps,
    }
