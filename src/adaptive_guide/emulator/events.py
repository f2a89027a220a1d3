"""The fault-event timeline of a scenario: which events fire now, which end, what is active.

ROS-free and pybullet-free. The emulator steps it after every physics step with the sim time,
the base's travelled path length and two facts of the walker (does the hand hold the handle,
is a side step under way); it answers with :class:`EventRecord` s (``start`` / ``end``), which
the emulator applies to the walker and the node turns into its outputs (silenced scans, held
odometry, /e_stop). When a fault ends:

* ``laser_dropout``, ``odom_freeze``, ``e_stop``: ``duration_s`` after it fired;
* ``let_go`` and ``regrasp``: when the hand holds the handle again (seen at a later step);
* ``stop_walking``: when a ``resume_walking`` fires (``resume_walking`` itself is instant);
* ``step_aside``: when the side step is done (the walker says so).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from adaptive_guide.emulator.scenario import FaultEvent

START, END = "start", "end"
#: kinds that end after their duration_s
TIMED_KINDS = ("laser_dropout", "odom_freeze", "e_stop")
#: kinds that end when the hand holds the handle again
GRIP_KINDS = ("let_go", "regrasp")
_EPS_S = 1e-9


@dataclass(frozen=True)
class EventRecord:
    """A fault event starting or ending at ``t_s`` [s] sim, the base having travelled
    ``travelled_m`` [m]; ``index`` is the event's position in the scenario's list."""

    index: int
    kind: str
    phase: str  # START or END
    t_s: float
    travelled_m: float
    details: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        """A flat JSON-able dict (the /emulator/events payload)."""
        return {
            "index": self.index,
            "kind": self.kind,
            "phase": self.phase,
            "t_s": self.t_s,
            "travelled_m": self.travelled_m,
            **self.details,
        }


class EventTimeline:
    """The events of one scenario on sim time and base travel.

    ``origin_s``: where the ``at_s`` clock starts [s] sim (None: not yet; ``after_m`` events
    fire regardless)."""

    def __init__(self, events: Sequence[FaultEvent], origin_s: float | None = 0.0):
        self.events = tuple(events)
        self._pending = list(range(len(self.events)))  # not fired yet, in file order
        self._active: dict[int, float] = {}  # index -> when it ends [s] (inf: on a condition)
        self.origin_s = origin_s  # (sets the next firing's time and travel)

    @property
    def origin_s(self) -> float | None:
        return self._origin_s

    @origin_s.setter
    def origin_s(self, t_s: float | None) -> None:
        self._origin_s = t_s
        self._next_due()

    def _next_due(self) -> None:
        """The earliest time [s] and travel [m] at which a pending event may fire: stepped at
        1 kHz, the timeline does nothing else until then while no event is active."""
        evs = [self.events[i] for i in self._pending]
        at = [e.at_s for e in evs if e.at_s is not None]
        o = self._origin_s
        self._next_t = o + min(at) - _EPS_S if at and o is not None else math.inf
        self._next_m = min((e.after_m for e in evs if e.after_m is not None), default=math.inf)

    # ------------------------------------------------------------------ queries
    def active(self, kind: str | None = None) -> list[FaultEvent]:
        """The active events (of ``kind``)."""
        evs = (self.events[i] for i in sorted(self._active))
        return [e for e in evs if kind is None or e.kind == kind]

    def any_active(self) -> bool:
        return bool(self._active)

    def laser_dropped(self, topic: str) -> bool:
        """Is the scan topic (``/scan_front`` / ``/scan_rear``) silenced now?"""
        return any(e.topic == topic for e in self.active("laser_dropout"))

    @property
    def odom_frozen(self) -> bool:
        return bool(self.active("odom_freeze"))

    @property
    def e_stop(self) -> bool:
        return bool(self.active("e_stop"))

    @property
    def pending(self) -> list[FaultEvent]:
        """Events that have not fired yet."""
        return [self.events[i] for i in self._pending]

    # ------------------------------------------------------------------ stepping
    def step(
        self,
        t_s: float,
        travelled_m: float,
        holding: bool | None = None,
        side_stepping: bool = False,
    ) -> list[EventRecord]:
        """Advance to ``t_s`` [s] with the base's path length ``travelled_m`` [m] and the
        walker's state (``holding`` None: no walker, the grip kinds never end). Returns the
        ends first, then the starts, each in file order. The ends are judged before the starts,
        so an event's condition is first checked at the next step, once the emulator has
        applied it to the walker."""
        if not self._active and t_s < self._next_t and travelled_m < self._next_m:
            return []
        out = self._end_due(t_s, travelled_m, holding, side_stepping)
        due = [i for i in self._pending if self._due(self.events[i], t_s, travelled_m)]
        for i in due:
            self._pending.remove(i)
            out += self._fire(i, t_s, travelled_m)
        if due:
            self._next_due()
        return out

    def _due(self, ev: FaultEvent, t_s: float, travelled_m: float) -> bool:
        if ev.after_m is not None:
            return travelled_m >= ev.after_m
        return self.origin_s is not None and t_s - self.origin_s + _EPS_S >= ev.at_s

    def _fire(self, i: int, t_s: float, travelled_m: float) -> list[EventRecord]:
        ev = self.events[i]
        out = [EventRecord(i, ev.kind, START, t_s, travelled_m, ev.details())]
        if ev.kind == "resume_walking":
            out += self._end(
                [j for j in self._active if self.events[j].kind == "stop_walking"], t_s, travelled_m
            )
            out.append(EventRecord(i, ev.kind, END, t_s, travelled_m, ev.details()))
            return out
        dur = ev.duration
        self._active[i] = t_s + dur if dur is not None else math.inf
        return out

    def _end_due(
        self, t_s: float, travelled_m: float, holding: bool | None, side_stepping: bool
    ) -> list[EventRecord]:
        done = []
        for i, t_end in self._active.items():
            kind = self.events[i].kind
            if t_s + _EPS_S >= t_end:
                done.append(i)
            elif kind in GRIP_KINDS and holding:
                done.append(i)
            elif kind == "step_aside" and not side_stepping:
                done.append(i)
        return self._end(done, t_s, travelled_m)

    def _end(self, indices: list[int], t_s: float, travelled_m: float) -> list[EventRecord]:
        out = []
        for i in sorted(indices):
            del self._active[i]
            ev = self.events[i]
            out.append(EventRecord(i, ev.kind, END, t_s, travelled_m, ev.details()))
        return out
