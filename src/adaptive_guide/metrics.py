"""Run metrics of a guided walk (report.json, INTERFACES.md "Run reports"), ROS-free.

Both lanes fill a :class:`RunTrace` — the bringup from the topics of a ROS run, the experiments
from the in-process emulator — and :func:`compute_report` turns it into the report's figures:

- ``outside_footprint_pct``: % of samples at which the person (ground truth Σ_H, at leg height)
  is outside the base's *swept* footprint, the union of the base rectangle over the whole run
  (the grey area of the paper's Fig. 4); rasterised at ``grid_m``.
- ``mean_abs_py_m``, ``max_abs_py_m``: the person's lateral deviation |p_y| from Σ_H_des, the y
  of the translation Σ_H_des -> Σ_H expressed in Σ_H_des (eq. 13 before saturation; Fig. 6), from
  the ground-truth person pose, so the figure does not depend on the tracker.
- ``min_clearance_m``: the smallest distance of base, arm and person to any obstacle;
  ``collisions``: the number of contact *events* (a contact that lasts counts once).
- ``max_hand_force_n``: the largest force between the hand and the handle.
- ``outside_footprint_walking_pct`` (added for the experiments): as ``outside_footprint_pct``
  but counted from the first sample at which the person is inside the swept footprint. At the
  start the person stands behind the still base, D2 + D3 behind its centre, where no footprint
  has been swept yet: those samples say nothing about the guidance (the paper's adaptive
  trials report 0 %). ``first_entry_s`` is that instant.
- ``mean_hand_force_n``, ``p95_hand_force_n``: mean and 95th percentile of the hand force (less
  sensitive to the start-up transient than the maximum).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from adaptive_guide import robot_description as rd


@dataclass
class RunTrace:
    """Time series of one run, all planar poses in odom (x [m], y [m], yaw [rad])."""

    t_s: list[float] = field(default_factory=list)
    base: list[tuple[float, float, float]] = field(default_factory=list)
    human: list[tuple[float, float] | None] = field(default_factory=list)  # ground truth Σ_H
    human_desired: list[tuple[float, float, float] | None] = field(default_factory=list)
    ee_desired: list[tuple[float, float] | None] = field(default_factory=list)  # X̂_EE_des
    hand_force_n: list[float] = field(default_factory=list)
    clearance_m: list[float] = field(default_factory=list)  # min over base, arm, person
    p_sat: list[tuple[float, float] | None] = field(default_factory=list)
    k_y_n_per_m: list[float | None] = field(default_factory=list)
    alpha_base: list[float | None] = field(default_factory=list)
    targets: list[tuple[float, float]] = field(default_factory=list)  # X_B_targets (last set)

    def add(
        self,
        t_s: float,
        base: tuple[float, float, float],
        human: tuple[float, float] | None,
        human_desired: tuple[float, float, float] | None,
        ee_desired: tuple[float, float] | None,
        hand_force_n: float,
        clearance_m: float,
        p_sat: tuple[float, float] | None = None,
        k_y_n_per_m: float | None = None,
        alpha_base: float | None = None,
    ) -> None:
        """Append one sample."""
        self.t_s.append(float(t_s))
        self.base.append(tuple(map(float, base)))
        self.human.append(None if human is None else (float(human[0]), float(human[1])))
        self.human_desired.append(
            None if human_desired is None else tuple(map(float, human_desired))
        )
        self.ee_desired.append(
            None if ee_desired is None else (float(ee_desired[0]), float(ee_desired[1]))
        )
        self.hand_force_n.append(float(hand_force_n))
        self.clearance_m.append(float(clearance_m))
        self.p_sat.append(None if p_sat is None else (float(p_sat[0]), float(p_sat[1])))
        self.k_y_n_per_m.append(None if k_y_n_per_m is None else float(k_y_n_per_m))
        self.alpha_base.append(None if alpha_base is None else float(alpha_base))


def lateral_deviation(
    human_xy: tuple[float, float], desired_pose: tuple[float, float, float]
) -> float:
    """y of Σ_H in the frame of Σ_H_des [m] (l_y of eq. 13; p_y = -l_y)."""
    dx, dy = human_xy[0] - desired_pose[0], human_xy[1] - desired_pose[1]
    yaw = desired_pose[2]
    return -math.sin(yaw) * dx + math.cos(yaw) * dy


def swept_footprint_mask(
    base: np.ndarray, length_m: float, width_m: float, grid_m: float, margin_m: float = 1.0
) -> tuple[np.ndarray, np.ndarray, float]:
    """Raster of the union of the base rectangle over its poses.

    Returns (mask[row, col], origin_xy, grid_m), row along y, col along x.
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
        c, s = math.cos(yaw), math.sin(yaw)
        u = c * px + s * py
        v = -s * px + c * py
        inside = (np.abs(u) <= length_m / 2) & (np.abs(v) <= width_m / 2)
        rows, cols = np.nonzero(inside)
        mask[cj - r + rows, ci - r + cols] = True
    return mask, lo, grid_m


def inside_footprint(
    base: np.ndarray,
    human: np.ndarray,
    length_m: float = rd.BASE_LENGTH_M,
    width_m: float = rd.BASE_WIDTH_M,
    grid_m: float = 0.02,
) -> np.ndarray:
    """Per person sample (N, 2): is it inside the base's swept footprint (bool (N,))."""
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


def outside_footprint_pct(
    base: np.ndarray,
    human: np.ndarray,
    length_m: float = rd.BASE_LENGTH_M,
    width_m: float = rd.BASE_WIDTH_M,
    grid_m: float = 0.02,
    from_first_entry: bool = False,
) -> float:
    """% of the person's samples outside the base's swept footprint.

    from_first_entry: count only from the first sample inside it (module docstring); a person
    who never enters it is outside 100 % of the time.
    """
    if len(human) == 0 or len(base) == 0:
        return float("nan")
    inside = inside_footprint(base, human, length_m, width_m, grid_m)
    if from_first_entry and inside.any():
        inside = inside[int(np.argmax(inside)) :]
    return 100.0 * float(np.mean(~inside))


def count_events(flags: np.ndarray) -> int:
    """Number of rising edges (a contact that lasts several samples counts once)."""
    flags = np.asarray(flags, dtype=bool)
    if flags.size == 0:
        return 0
    return int(flags[0]) + int(np.sum(flags[1:] & ~flags[:-1]))


def path_length_m(xy: np.ndarray) -> float:
    if len(xy) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(xy[:, :2], axis=0), axis=1)))


def compute_report(
    trace: RunTrace,
    *,
    scenario: str,
    subject: int,
    condition: str,
    reached: bool,
    contact_m: float = 0.0,
) -> dict:
    """The report's figures (INTERFACES.md keys plus a few more)."""
    base = np.asarray(trace.base, dtype=float).reshape(-1, 3)
    human_ok = [h for h in trace.human if h is not None]
    human = np.asarray(human_ok, dtype=float).reshape(-1, 2)
    py = [
        abs(lateral_deviation(h, d))
        for h, d in zip(trace.human, trace.human_desired, strict=True)
        if h is not None and d is not None
    ]
    clearance = np.asarray(trace.clearance_m, dtype=float)
    t = np.asarray(trace.t_s, dtype=float)
    t_h = np.asarray([ti for ti, h in zip(t, trace.human, strict=True) if h is not None])
    inside = inside_footprint(base, human)
    first = int(np.argmax(inside)) if inside.any() else None
    return {
        "scenario": scenario,
        "subject": int(subject),
        "condition": condition,
        "reached": bool(reached),
        "duration_s": float(t[-1] - t[0]) if len(t) > 1 else 0.0,
        "collisions": count_events(clearance <= contact_m) if clearance.size else 0,
        "min_clearance_m": float(clearance.min()) if clearance.size else float("nan"),
        "outside_footprint_pct": outside_footprint_pct(base, human),
        "mean_abs_py_m": float(np.mean(py)) if py else float("nan"),
        "max_abs_py_m": float(np.max(py)) if py else float("nan"),
        "max_hand_force_n": float(np.max(trace.hand_force_n)) if trace.hand_force_n else 0.0,
        "path_length_m": path_length_m(base),
        "human_path_length_m": path_length_m(human),
        "samples": len(t),
        "outside_footprint_walking_pct": outside_footprint_pct(base, human, from_first_entry=True),
        "mean_hand_force_n": float(np.mean(trace.hand_force_n)) if trace.hand_force_n else 0.0,
        "p95_hand_force_n": (
            float(np.percentile(trace.hand_force_n, 95)) if trace.hand_force_n else 0.0
        ),
        "first_entry_s": float(t_h[first] - t[0]) if first is not None else float("nan"),
    }


def trace_to_arrays(trace: RunTrace) -> dict[str, np.ndarray]:
    """The trace as float arrays (NaN for a missing sample) for ``np.savez``."""

    def arr(rows, width):
        return np.array(
            [[np.nan] * width if r is None else list(r) for r in rows], dtype=float
        ).reshape(-1, width)

    def col(vals):
        return np.array([np.nan if v is None else v for v in vals], dtype=float)

    return {
        "t_s": np.asarray(trace.t_s, dtype=float),
        "base": arr(trace.base, 3),
        "human": arr(trace.human, 2),
        "human_desired": arr(trace.human_desired, 3),
        "ee_desired": arr(trace.ee_desired, 2),
        "hand_force_n": col(trace.hand_force_n),
        "clearance_m": col(trace.clearance_m),
        "p_sat": arr(trace.p_sat, 2),
        "k_y_n_per_m": col(trace.k_y_n_per_m),
        "alpha_base": col(trace.alpha_base),
        "targets": np.asarray(trace.targets, dtype=float).reshape(-1, 2),
    }


def trace_from_arrays(data) -> RunTrace:
    """Inverse of :func:`trace_to_arrays` (NaN rows become None)."""

    def rows(a):
        return [None if np.isnan(r).any() else tuple(float(v) for v in r) for r in a]

    def vals(a):
        return [None if np.isnan(v) else float(v) for v in a]

    tr = RunTrace()
    tr.t_s = [float(v) for v in data["t_s"]]
    tr.base = [tuple(float(v) for v in r) for r in data["base"]]
    tr.human = rows(data["human"])
    tr.human_desired = rows(data["human_desired"])
    tr.ee_desired = rows(data["ee_desired"])
    tr.hand_force_n = [float(v) for v in data["hand_force_n"]]
    tr.clearance_m = [float(v) for v in data["clearance_m"]]
    tr.p_sat = rows(data["p_sat"])
    tr.k_y_n_per_m = vals(data["k_y_n_per_m"])
    tr.alpha_base = vals(data["alpha_base"])
    tr.targets = [tuple(float(v) for v in r) for r in data["targets"]]
    return tr


def normalized_py_profile(trace: RunTrace, bins: int = 50) -> list[float]:
    """Mean |p_y| in ``bins`` bins of normalised time (Fig. 6b)."""
    t = np.asarray(trace.t_s, dtype=float)
    if len(t) < 2:
        return [float("nan")] * bins
    s = (t - t[0]) / (t[-1] - t[0])
    out = []
    vals = np.array(
        [
            abs(lateral_deviation(h, d)) if h is not None and d is not None else np.nan
            for h, d in zip(trace.human, trace.human_desired, strict=True)
        ]
    )
    idx = np.minimum((s * bins).astype(int), bins - 1)
    for b in range(bins):
        v = vals[(idx == b) & np.isfinite(vals)]
        out.append(float(v.mean()) if v.size else float("nan"))
    return out
