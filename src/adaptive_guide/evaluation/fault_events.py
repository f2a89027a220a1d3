"""The run's record of the emulator's fault events (``/emulator/events`` in the ROS lane, the
Emulator's ``event_records`` in-process), merged per event into report.json's ``events``.
ROS-free."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

_RECORD_KEYS = ("index", "kind", "phase", "t_s", "travelled_m")


class FaultEventLog:
    """Start and end records (``EventRecord.as_dict()``) merged into one entry per event:
    ``{index, kind, t_s, travelled_m, end_s, end_travelled_m, <the kind's keys>}`` (``end_s``
    None while the fault is still active)."""

    def __init__(self) -> None:
        self._events: dict[int, dict[str, Any]] = {}
        self.bad = 0  # records that could not be used

    def add(self, rec: Mapping[str, Any]) -> bool:
        """Merge one record; False (counted in ``bad``) when it lacks a key or a phase."""
        if not all(k in rec for k in _RECORD_KEYS) or rec["phase"] not in ("start", "end"):
            self.bad += 1
            return False
        ev = self._events.setdefault(
            int(rec["index"]),
            {"index": int(rec["index"]), "kind": rec["kind"], "t_s": None, "end_s": None},
        )
        details = {k: v for k, v in rec.items() if k not in _RECORD_KEYS}
        if rec["phase"] == "start":
            ev.update(t_s=rec["t_s"], travelled_m=rec["travelled_m"], **details)
        else:
            ev.update(end_s=rec["t_s"], end_travelled_m=rec["travelled_m"])
        return True

    def events(self, goal_s: float | None = None) -> list[dict[str, Any]]:
        """The events in the order they started; with ``goal_s`` [s] sim each gets
        ``after_goal_s`` (its start counted from the goal, as the report's duration_s)."""
        out = sorted(
            (dict(e) for e in self._events.values()),
            key=lambda e: (e["t_s"] is None, e["t_s"] or 0.0, e["index"]),
        )
        if goal_s is not None:
            for e in out:
                e["after_goal_s"] = None if e["t_s"] is None else e["t_s"] - goal_s
        return out
