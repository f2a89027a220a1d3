"""The report's figures of one run (report.json, INTERFACES.md "Run reports"), ROS-free.

:func:`compute_report` turns a :class:`~adaptive_guide.evaluation.trace.RunTrace` into:

- ``outside_footprint_pct`` (:mod:`.footprint`): % of samples with the person outside the base's
  swept footprint; ``outside_footprint_walking_pct``: the same counted from the first sample
  inside it (``first_entry_s`` is that instant).
- ``mean_abs_py_m``, ``max_abs_py_m``: the person's lateral deviation |p_y| from Σ_H_des
  (:mod:`.deviation`, eq. 13; Fig. 6), from the ground-truth person pose, so the figure does not
  depend on the tracker.
- ``min_clearance_m``: the smallest distance of base, arm and person to any obstacle;
  ``collisions``: the number of contact *events* of base, arm or person with any obstacle (a
  contact that lasts counts once, and so do contacts of several parts that overlap in time).
- ``contacts``, ``contacts_by_part``, ``contacts_unavoidable``, ``contacts_avoidable``,
  ``people_min_clearance_m`` (:mod:`.contacts`): the contact episodes per (part, body) pair,
  each with the other body named and judged avoidable or not, and the smallest distance of any
  part to a pedestrian's body (None without pedestrians); from the lane's
  :class:`~.contacts.ContactLog` (none given: no contacts).
- ``holds``, ``hold_time_s``, ``hold_episodes`` (:mod:`.holds`): the robot's holds for people,
  from the obstacle avoidance's status texts (none given: no holds).
- ``max_hand_force_n``: the largest force between the hand and the handle, also under the name
  ``peak_hand_force_n`` (issue 12: ISO/TS 15066 allows 140 N quasi-static on the hand; the
  controller bounds its own force at ``max_force_n``); ``mean_hand_force_n``,
  ``p95_hand_force_n``: its mean and 95th percentile (less sensitive to a transient than the
  peak).
- ``path_length_m``, ``human_path_length_m``, ``samples``, ``duration_s``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from adaptive_guide.evaluation.contacts import contact_summary
from adaptive_guide.evaluation.deviation import lateral_deviation
from adaptive_guide.evaluation.footprint import inside_footprint, outside_pct
from adaptive_guide.evaluation.holds import hold_figures
from adaptive_guide.evaluation.trace import RunTrace


def count_events(flags: np.ndarray) -> int:
    """Number of rising edges (a contact that lasts several samples counts once)."""
    flags = np.asarray(flags, dtype=bool)
    if flags.size == 0:
        return 0
    return int(flags[0]) + int(np.sum(flags[1:] & ~flags[:-1]))


def path_length_m(xy: np.ndarray) -> float:
    """Length [m] of the polyline through the rows' first two columns."""
    if len(xy) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(xy[:, :2], axis=0), axis=1)))


def _footprint_figures(trace: RunTrace, base: np.ndarray, human: np.ndarray) -> dict:
    """The footprint figures, from one raster of the swept footprint."""
    t = np.asarray(trace.t_s, dtype=float)
    t_h = np.asarray([ti for ti, h in zip(t, trace.human, strict=True) if h is not None])
    inside = inside_footprint(base, human)
    empty = len(human) == 0 or len(base) == 0
    first = int(np.argmax(inside)) if inside.any() else None
    return {
        "outside_footprint_pct": float("nan") if empty else outside_pct(inside),
        "outside_footprint_walking_pct": (
            float("nan") if empty else outside_pct(inside, from_first_entry=True)
        ),
        "first_entry_s": float(t_h[first] - t[0]) if first is not None else float("nan"),
    }


def _force_figures(force_n: list[float]) -> dict:
    return {
        "max_hand_force_n": float(np.max(force_n)) if force_n else 0.0,
        "mean_hand_force_n": float(np.mean(force_n)) if force_n else 0.0,
        "p95_hand_force_n": float(np.percentile(force_n, 95)) if force_n else 0.0,
    }


def compute_report(
    trace: RunTrace,
    *,
    scenario: str,
    subject: int,
    condition: str,
    reached: bool,
    contact_m: float = 0.0,
    contacts: Mapping[str, Any] | None = None,
    status_texts: Sequence[tuple[float, str]] = (),
) -> dict:
    """The report's figures (INTERFACES.md keys plus a few more), each computed once.

    ``contacts``: the run's :meth:`ContactLog.summary <.contacts.ContactLog.summary>` (None:
    no contact recorded); ``status_texts``: the changes (t [s], text) of the obstacle
    avoidance's status text on the trace's clock (the holds; the walk ends at the trace's last
    sample)."""
    base = np.asarray(trace.base, dtype=float).reshape(-1, 3)
    human = np.asarray([h for h in trace.human if h is not None], dtype=float).reshape(-1, 2)
    py = [
        abs(lateral_deviation(h, d))
        for h, d in zip(trace.human, trace.human_desired, strict=True)
        if h is not None and d is not None
    ]
    clearance = np.asarray(trace.clearance_m, dtype=float)
    t = np.asarray(trace.t_s, dtype=float)
    foot = _footprint_figures(trace, base, human)
    force = _force_figures(trace.hand_force_n)
    return {
        "scenario": scenario,
        "subject": int(subject),
        "condition": condition,
        "reached": bool(reached),
        "duration_s": float(t[-1] - t[0]) if len(t) > 1 else 0.0,
        "collisions": count_events(clearance <= contact_m) if clearance.size else 0,
        "min_clearance_m": float(clearance.min()) if clearance.size else float("nan"),
        "outside_footprint_pct": foot["outside_footprint_pct"],
        "mean_abs_py_m": float(np.mean(py)) if py else float("nan"),
        "max_abs_py_m": float(np.max(py)) if py else float("nan"),
        "max_hand_force_n": force["max_hand_force_n"],
        "path_length_m": path_length_m(base),
        "human_path_length_m": path_length_m(human),
        "samples": len(t),
        "outside_footprint_walking_pct": foot["outside_footprint_walking_pct"],
        "mean_hand_force_n": force["mean_hand_force_n"],
        "p95_hand_force_n": force["p95_hand_force_n"],
        "first_entry_s": foot["first_entry_s"],
        "peak_hand_force_n": force["max_hand_force_n"],
        **(dict(contacts) if contacts is not None else contact_summary([])),
        **hold_figures(status_texts, float(t[-1]) if len(t) else None),
    }


def finite_or_none(obj: Any) -> Any:
    """JSON-safe copy of a report: NaN/inf -> None (JSON has no NaN), numpy scalars -> Python,
    through dicts, lists and tuples."""
    if isinstance(obj, dict):
        return {k: finite_or_none(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [finite_or_none(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj
