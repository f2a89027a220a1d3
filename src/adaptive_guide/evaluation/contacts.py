"""Contacts of a run, per part and per body (report.json ``contacts``; issue 11), ROS-free.

Both lanes feed a :class:`ContactLog` with every clearance sample
(:class:`~adaptive_guide.evaluation.clearance.Clearances`, whose ``pairs`` hold the distance of
each (part, body) pair) and the base's and pedestrians' speeds of that instant. A contact
*episode* is a run of contiguous samples with the clearance of one (part, body) pair at or below
``contact_m`` (part: ``base``, ``arm``, ``person``; body: ``wall_<i>``, ``box_<i>``,
``map_<i>``, ``pedestrian_<i>``, and ``robot_base`` for the guided person against the robot's
own base). An episode is *unavoidable* only when the robot had been standing still
(base speed below :data:`STILL_SPEED_MPS` and yaw rate below :data:`STILL_YAW_RATE_RADPS`, the
stall detector's "still") for at least :data:`STILL_BEFORE_S` up to the sample the contact
starts at, and the other body is a pedestrian walking (speed above :data:`WALKING_SPEED_MPS`)
at that sample: a pedestrian walked into a robot that was not moving. Every other contact is
avoidable.

:class:`PedestrianVelocity` estimates the pedestrians' velocities from their poses over time
where they come without one (/ground_truth/pedestrians is a PoseArray).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from adaptive_guide.evaluation.clearance import PARTS, PEDESTRIAN, Clearances, kind_of
from adaptive_guide.evaluation.stalls import STILL_SPEED_MPS, STILL_YAW_RATE_RADPS

#: the robot must have stood still this long before the contact for it to be unavoidable [s]
STILL_BEFORE_S = 1.0
#: a pedestrian faster than this at the contact walked into the robot [m/s]
WALKING_SPEED_MPS = 0.1


@dataclass
class _Episode:
    part: str
    body: str
    start_s: float
    end_s: float
    min_clearance_m: float
    unavoidable: bool

    def as_dict(self) -> dict[str, Any]:
        return {
            "part": self.part,
            "body": self.body,
            "kind": kind_of(self.body),
            "start_s": self.start_s,
            "end_s": self.end_s,
            "min_clearance_m": self.min_clearance_m,
            "unavoidable": self.unavoidable,
        }


class ContactLog:
    """The contact episodes of a run, sample by sample (module docstring); :meth:`summary`
    gives the report's keys."""

    def __init__(
        self,
        contact_m: float = 0.0,
        still_speed_mps: float = STILL_SPEED_MPS,
        still_yaw_rate_radps: float = STILL_YAW_RATE_RADPS,
        still_before_s: float = STILL_BEFORE_S,
        walking_speed_mps: float = WALKING_SPEED_MPS,
    ):
        self.contact_m = contact_m
        self.still_speed_mps = still_speed_mps
        self.still_yaw_rate_radps = still_yaw_rate_radps
        self.still_before_s = still_before_s
        self.walking_speed_mps = walking_speed_mps
        self.episodes: list[_Episode] = []
        self._open: dict[tuple[str, str], _Episode] = {}
        self._still_since_s: float | None = None  # first sample of the current still spell
        self.people_min_m = math.inf  # smallest distance of any part to a pedestrian [m]
        self.samples = 0

    def _robot_still_for(self, t_s: float, speed_mps: float, yaw_rate_radps: float) -> float:
        """Update the still spell with this sample; how long [s] the base has been still up to
        ``t_s`` (-inf: it is moving)."""
        still = speed_mps < self.still_speed_mps and abs(yaw_rate_radps) < self.still_yaw_rate_radps
        if not still:
            self._still_since_s = None
            return -math.inf
        if self._still_since_s is None:
            self._still_since_s = t_s
        return t_s - self._still_since_s

    def add(
        self,
        t_s: float,
        clearances: Clearances,
        base_speed_mps: float,
        base_yaw_rate_radps: float = 0.0,
        pedestrian_speeds_mps: Mapping[str, float] | None = None,
    ) -> None:
        """One clearance sample at ``t_s`` [s]: the base's linear speed [m/s] and yaw rate
        [rad/s] at that instant, each pedestrian's speed [m/s] by body name."""
        self.samples += 1
        self.people_min_m = min(self.people_min_m, clearances.people_m)
        still_s = self._robot_still_for(t_s, base_speed_mps, base_yaw_rate_radps)
        speeds = pedestrian_speeds_mps or {}
        touching = set()
        for (part, body), d in clearances.pairs.items():
            if not d <= self.contact_m:  # NaN is no contact
                continue
            touching.add((part, body))
            ep = self._open.get((part, body))
            if ep is None:
                walked_in = speeds.get(body, 0.0) > self.walking_speed_mps
                unavoidable = (
                    kind_of(body) == PEDESTRIAN and still_s >= self.still_before_s and walked_in
                )
                ep = _Episode(part, body, t_s, t_s, d, unavoidable)
                self._open[part, body] = ep
                self.episodes.append(ep)
            ep.end_s, ep.min_clearance_m = t_s, min(ep.min_clearance_m, d)
        for key in [k for k in self._open if k not in touching]:
            del self._open[key]  # the pair is clear again: its episode is over

    def summary(self) -> dict[str, Any]:
        """``contacts`` (episodes in the order they started: part, body, kind, start_s, end_s
        (its last contact sample), min_clearance_m, unavoidable), ``contacts_by_part``,
        ``contacts_unavoidable``, ``contacts_avoidable``, ``people_min_clearance_m`` (None
        without pedestrians)."""
        return contact_summary(self.episodes, self.people_min_m)


def contact_summary(episodes: Sequence[_Episode], people_min_m: float = math.inf) -> dict:
    """The report's contact keys of ``episodes`` (empty: a run without contacts)."""
    contacts = [e.as_dict() for e in episodes]
    unavoidable = sum(e.unavoidable for e in episodes)
    return {
        "contacts": contacts,
        "contacts_by_part": {p: sum(e.part == p for e in episodes) for p in PARTS},
        "contacts_unavoidable": unavoidable,
        "contacts_avoidable": len(episodes) - unavoidable,
        "people_min_clearance_m": people_min_m if math.isfinite(people_min_m) else None,
    }


def contact_totals(reports: Sequence[dict]) -> dict:
    """Over runs (their reports): contact episodes by part, unavoidable and avoidable ones, the
    smallest people clearance [m] (None: no run had a pedestrian), holds and their time [s]."""
    people = [r.get("people_min_clearance_m") for r in reports]
    people = [v for v in people if v is not None and math.isfinite(v)]
    return {
        "contacts_by_part": {
            part: sum(int((r.get("contacts_by_part") or {}).get(part, 0)) for r in reports)
            for part in PARTS
        },
        "contacts_unavoidable": sum(int(r.get("contacts_unavoidable", 0)) for r in reports),
        "contacts_avoidable": sum(int(r.get("contacts_avoidable", 0)) for r in reports),
        "people_min_clearance_m": min(people, default=None),
        "holds": sum(int(r.get("holds", 0)) for r in reports),
        "hold_time_s": float(sum(r.get("hold_time_s") or 0.0 for r in reports)),
    }


class PedestrianVelocity:
    """Velocities [m/s] of the pedestrians from their positions over time: the displacement
    between the newest poses and the oldest ones within ``window_s`` (finite differences over a
    few messages, so a message's jitter does not make a walker of a standing pedestrian)."""

    def __init__(self, window_s: float = 0.2):
        self.window_s = window_s
        self._hist: deque[tuple[float, list[tuple[float, float]]]] = deque()

    def update(self, t_s: float, positions: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
        """The pedestrians at ``positions`` ((x, y) [m], a fixed order) at ``t_s`` [s]: their
        velocities (vx, vy) [m/s] (zero until a second pose; after a change of the number of
        pedestrians the history starts again)."""
        now = [(float(p[0]), float(p[1])) for p in positions]
        h = self._hist
        if h and (len(h[-1][1]) != len(now) or t_s < h[-1][0]):
            h.clear()
        if not h or t_s > h[-1][0]:
            h.append((t_s, now))
        while len(h) > 2 and t_s - h[1][0] >= self.window_s:
            h.popleft()  # keep the oldest pose within the window (and at least one before)
        t0, old = h[0]
        dt = t_s - t0
        if dt <= 0.0:
            return [(0.0, 0.0)] * len(now)
        return [((x - x0) / dt, (y - y0) / dt) for (x, y), (x0, y0) in zip(now, old, strict=True)]
