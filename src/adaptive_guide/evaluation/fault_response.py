"""How the base answered each fault event of a run (issue 12's targets): below 0.05 m/s within
0.5 s sim of the fault, with a bounded deceleration, and moving again within 3 s sim of the
fault clearing. ROS-free; judged on the trace's base poses, as the stalls are.

Per event of report.json ``events`` (``t_s`` start, ``end_s`` clear; an instant event such as
``regrasp`` clears the fault it ends and is answered there, not here) the answer adds:

- ``speed_at_fault_mps``: the base's linear speed at the fault's start [m/s];
- ``stopped_after_s``: from the start until the speed is first below ``still_speed_mps`` [s]
  (0.0 when it already was; None when it never was before the run ended);
- ``max_decel_mps2``: the largest drop of the speed per second from the start to that stop
  [m/s^2], over ``decel_window_s`` (finite differences of positions are noisy at 20-50 Hz);
- ``resumed_after_s``: from the fault's end (for ``let_go`` and ``stop_walking``: the
  ``regrasp`` / ``resume_walking`` that ended it) until the speed is first above
  ``still_speed_mps`` again [s] (None: never moved again, or the fault never ended).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from adaptive_guide.evaluation.stalls import STILL_SPEED_MPS, fault_intervals, find_stalls

#: events that clear a fault rather than start one (their fault is answered at its own entry)
CLEARING_KINDS = ("regrasp", "resume_walking")
#: issue 12: below 0.05 m/s within this after a fault [s] sim
STOP_BUDGET_S = 0.5
#: issue 12: the walk resumes within this after the fault clears [s] sim
RESUME_BUDGET_S = 3.0


def base_speed(t_s: Sequence[float], base: Sequence[Sequence[float]]) -> np.ndarray:
    """Linear speed [m/s] per sample over the interval that ends there (first = second)."""
    t = np.asarray(t_s, dtype=float)
    b = np.asarray(base, dtype=float).reshape(-1, 3)
    if t.size < 2:
        return np.zeros(t.size)
    v = np.hypot(np.diff(b[:, 0]), np.diff(b[:, 1])) / np.maximum(np.diff(t), 1e-9)
    return np.concatenate([v[:1], v])


def _first(mask: np.ndarray, t: np.ndarray, t_from: float) -> float | None:
    """The first sample time >= t_from where mask holds, minus t_from (None: none)."""
    idx = np.nonzero(mask & (t >= t_from))[0]
    return None if idx.size == 0 else float(t[idx[0]] - t_from)


def _max_decel(t: np.ndarray, v: np.ndarray, t0: float, t1: float, window_s: float) -> float:
    """Largest (v(t) - v(t + window)) / window over [t0, t1] [m/s^2] (0 when the speed only
    rose)."""
    sel = np.nonzero((t >= t0 - window_s) & (t <= t1 + window_s))[0]
    best = 0.0
    for i in sel:
        j = np.searchsorted(t, t[i] + window_s)
        if j >= t.size or t[i] > t1:
            break
        best = max(best, (v[i] - v[j]) / (t[j] - t[i]))
    return float(best)


def fault_response(
    events: Sequence[dict],
    t_s: Sequence[float],
    base: Sequence[Sequence[float]],
    still_speed_mps: float = STILL_SPEED_MPS,
    decel_window_s: float = 0.1,
) -> list[dict]:
    """``events`` (report.json's, in start order) each with the answer keys of the module
    docstring added (clearing events get none); the inputs are not changed."""
    t = np.asarray(t_s, dtype=float)
    v = base_speed(t, base)
    out = []
    for ev in events:
        e = dict(ev)
        out.append(e)
        t0 = e.get("t_s")
        if t0 is None or e.get("kind") in CLEARING_KINDS or t.size < 2:
            continue
        i0 = min(int(np.searchsorted(t, t0)), t.size - 1)
        e["speed_at_fault_mps"] = float(v[i0])
        stop = _first(v < still_speed_mps, t, float(t0))
        e["stopped_after_s"] = stop
        e["max_decel_mps2"] = _max_decel(
            t, v, float(t0), float(t0) + (stop if stop is not None else 0.0), decel_window_s
        )
        end = e.get("end_s")
        e["resumed_after_s"] = None if end is None else _first(v > still_speed_mps, t, float(end))
    return out


def _late(after_s: float | None, budget_s: float) -> bool:
    """Never (None) or later than the budget."""
    return after_s is None or after_s > budget_s


def response_summary(events: Sequence[dict]) -> dict:
    """Worst answers over the faults: ``{"faults", "max_stopped_after_s",
    "max_resumed_after_s", "max_decel_mps2", "late_stops", "late_resumes"}`` (a stop later than
    :data:`STOP_BUDGET_S` or never, a resume later than :data:`RESUME_BUDGET_S` or never, for a
    fault that ended)."""
    faults = [e for e in events if "stopped_after_s" in e]
    stops = [e["stopped_after_s"] for e in faults]
    resumes = [e["resumed_after_s"] for e in faults if e.get("end_s") is not None]
    late_stop = [e["kind"] for e in faults if _late(e["stopped_after_s"], STOP_BUDGET_S)]
    late_resume = [
        e["kind"]
        for e in faults
        if e.get("end_s") is not None and _late(e["resumed_after_s"], RESUME_BUDGET_S)
    ]
    known = [s for s in stops if s is not None]
    known_r = [r for r in resumes if r is not None]
    return {
        "faults": len(faults),
        "max_stopped_after_s": max(known) if known else None,
        "max_resumed_after_s": max(known_r) if known_r else None,
        "max_decel_mps2": max((e["max_decel_mps2"] for e in faults), default=None),
        "late_stops": late_stop,
        "late_resumes": late_resume,
    }


def fault_keys(
    events: Sequence[dict], t_s: Sequence[float], base: Sequence[Sequence[float]]
) -> dict:
    """report.json's ``events`` (with the base's answer), ``fault_response`` and ``stalls`` of a
    trace (both lanes)."""
    answered = fault_response(events, t_s, base)
    return {
        "events": answered,
        "fault_response": response_summary(answered),
        "stalls": find_stalls(t_s, base, fault_intervals(answered)),
    }
