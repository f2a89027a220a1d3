"""The guided U-turn where there is no room to turn: go on to a spot where the turn fits.

A goal behind the robot (a dead end, an office entered facing its back wall) needs a turn of
~180 deg. The guided person holds the handle D2 + D3 = 1.2 m behind the base centre and
follows the base's own path (Algorithm 1), so a turn on the spot swings them round the base on
a 1.2 m radius (a free disc of ~1.45 m radius with their body), and a path straight back runs
into them. Where the free space at the robot is smaller (Willow's 1.5 m office passage, the
2.4 m north corridor's dead end: contacts, the person pressed at the base's rear, the tracker
lost) neither works.

What guides do instead: a guide dog's "about turn" is made on the spot, the handler turning in
place while the dog walks round them, which needs a circle the dog's length plus the handle's
(here base + arm: ~1.7 m radius); a vehicle with a trailer, which is what a person following
the base's track is, turns where a loop fits and never reverses the trailer blind. Walking a
blind person backwards, or swinging them, is what guides avoid. So here: when the plan to the
goal leaves behind the robot (more than ``min_turn_rad`` off its heading) and the robot stands
where the turn does not fit (less than ``turn_room_m`` from every obstacle or unknown cell),
the system first walks on, forwards, to the nearest spot that has that room (reachable without
passing the person: the person's disc is closed to the base, and the path must leave within
``max_departure_rad`` of the heading), and the turn is made there, where the planner's plan
round the standing person fits; then it goes to the goal. Total detour is bounded by
``max_detour_m``; without such a spot nothing changes (the planner's plan as before).

ROS-free; :class:`UTurnManoeuvre` is meant for the planner's global plan (one via point per
goal at most, kept until the base is within ``reached_m`` of it); it is not wired into
planner.py yet (the lines it needs, and what it did on Willow's U-turns: docs/bringup.md).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from adaptive_guide.geometry import wrap_angle
from adaptive_guide.navigation.costmap import INSCRIBED, LETHAL, UNKNOWN, Costmap
from adaptive_guide.navigation.global_planner import GridPath, GridPlanner, NoPathError
from adaptive_guide.params import param

log = logging.getLogger("adaptive_guide.navigation")


@dataclass(frozen=True)
class UTurnParams:
    """config/obstacle_avoidance.yaml ``uturn`` (SI units)."""

    enabled: bool = True
    # the plan to the goal leaves this far off the robot's heading: a U-turn [rad]
    min_turn_rad: float = param(2.3, lo=0.0, hi=math.pi)
    # the plan's departure heading: the chord of its first metres [m]
    departure_chord_m: float = param(1.2, lo=0.05, hi=10.0)
    # the turn fits where the base centre is this far from every obstacle or unknown cell [m]:
    # a turn on the spot sweeps the person 1.2 m + their body 0.28 m round it (1.5 m), but the
    # planner's plan round the standing person needs less (seed 4 goal 5 turned with 1.41 m,
    # 0 contacts), and no dead end on Willow has 1.3 m within 12 m ahead (docs/bringup.md)
    turn_room_m: float = param(1.2, lo=0.1, hi=5.0)
    # the spot is searched within this of the robot [m]
    search_radius_m: float = param(8.0, lo=0.5, hi=50.0)
    # the path to the spot leaves within this of the robot's heading (forwards) [rad]
    max_departure_rad: float = param(1.6, lo=0.0, hi=math.pi)
    # robot -> spot -> goal at most this much longer than robot -> goal [m]
    max_detour_m: float = param(20.0, lo=0.0, hi=1000.0)
    # the spot is passed (the plan goes to the goal) once the base is within this [m]
    reached_m: float = param(0.5, lo=0.05, hi=5.0)
    # spots tried (A* twice each), the nearest first, at least spread_m apart
    max_candidates: int = param(12, lo=1, hi=200)
    spread_m: float = param(0.5, lo=0.05, hi=10.0)


@dataclass(frozen=True)
class TurnSpot:
    """The chosen spot [m] (global frame) and why."""

    xy: tuple[float, float]
    room_m: float  # its distance to the nearest obstacle or unknown cell
    to_spot_m: float  # the plan's length robot -> spot
    detour_m: float  # (robot -> spot -> goal) - (robot -> goal)
    turn_rad: float  # the direct plan's departure off the heading


def departure_turn(xy: np.ndarray, yaw: float, chord_m: float) -> float:
    """|heading of the chord to the first point of path ``xy`` (N, 2) at least ``chord_m``
    from its start (its last point if none is) - ``yaw``| [rad]; 0 for a path of one point."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) < 2:
        return 0.0
    d = np.hypot(*(xy - xy[0]).T)
    far = np.nonzero(d >= chord_m)[0]
    p = xy[far[0]] if far.size else xy[-1]
    if math.hypot(*(p - xy[0])) < 1e-9:
        return 0.0
    return abs(wrap_angle(math.atan2(p[1] - xy[0, 1], p[0] - xy[0, 0]) - yaw))


def path_length_m(xy: np.ndarray) -> float:
    """Polyline length [m]."""
    xy = np.asarray(xy, dtype=float)
    return float(np.hypot(*np.diff(xy, axis=0).T).sum()) if len(xy) > 1 else 0.0


class UTurnManoeuvre:
    """One goal's U-turn state (module doc): :meth:`via` says where the global plan should go
    now (a turn spot, or None: the goal); :meth:`reset` on a new goal."""

    def __init__(
        self,
        params: UTurnParams,
        grid: GridPlanner,
        inscribed_radius_m: float,
        person_radius_m: float,
    ):
        self.p = params
        self.grid = grid
        self.inscribed_radius_m = inscribed_radius_m
        self.person_radius_m = person_radius_m
        self.spot: TurnSpot | None = None  # the active via point
        self.used = False  # this goal already had its via point (one per goal)
        self.last_reason = ""  # why the last check made no via point (for logs, tests)
        self._room_here = math.nan  # the room at the robot in the last search [m]

    def reset(self) -> None:
        """A new goal: no via point, one may be made again."""
        self.spot = None
        self.used = False
        self.last_reason = ""

    def abandon(self) -> None:
        """No verified path to the spot (the planner's footprint check): drop it and plan to
        the goal as before (no other spot for this goal)."""
        if self.spot is not None:
            log.warning("U-turn spot (%.2f, %.2f) abandoned: no clear path to it", *self.spot.xy)
        self.spot = None
        self.last_reason = "spot abandoned"

    def via(
        self,
        cm: Costmap,
        cost: np.ndarray,
        robot: np.ndarray,
        person_xy: np.ndarray | None,
        goal_xy: np.ndarray,
    ) -> np.ndarray | None:
        """The point [m] the global plan should go to now instead of ``goal_xy``, or None.

        ``cost`` is the plan's copy of the costmap grid (uint8), ``robot`` (x, y, yaw) [m, rad],
        ``person_xy`` the guided person: the fresh Σ_H, else the trailing point on the base's
        past path (at a leg's start the tracker has not locked yet); None: not known. Bad
        input (non-finite) gives None: the plan as before."""
        if self.spot is not None:
            if (
                math.hypot(robot[0] - self.spot.xy[0], robot[1] - self.spot.xy[1])
                <= self.p.reached_m
            ):
                log.info("U-turn spot (%.2f, %.2f) reached: on to the goal", *self.spot.xy)
                self.spot = None
                return None
            return np.array(self.spot.xy)
        if not self.p.enabled or self.used:
            return None
        if person_xy is None or not np.all(np.isfinite(robot[:3])):
            self.last_reason = "no fresh person or robot pose"
            return None
        if not np.all(np.isfinite(person_xy)) or not np.all(np.isfinite(goal_xy)):
            self.last_reason = "non-finite person or goal"
            return None
        spot = self.find_spot(cm, cost, robot, np.asarray(person_xy, float), goal_xy)
        if spot is None:
            return None
        self.spot, self.used = spot, True
        log.info(
            "U-turn of %.2f rad with %.2f m of room: first on to (%.2f, %.2f) (room %.2f m, "
            "%.1f m away, detour %.1f m)",
            spot.turn_rad, self._room_here, *spot.xy, spot.room_m, spot.to_spot_m, spot.detour_m,
        )  # fmt: skip
        return np.array(spot.xy)

    # ------------------------------------------------------------------ the search
    def find_spot(
        self,
        cm: Costmap,
        cost: np.ndarray,
        robot: np.ndarray,
        person_xy: np.ndarray,
        goal_xy: np.ndarray,
    ) -> TurnSpot | None:
        """The turn spot for this plan, or None with :attr:`last_reason` (module doc)."""
        p = self.p
        res = cm.resolution_m
        rc = int(math.ceil(p.search_radius_m / res))
        rcell = cm.world_to_cell(np.asarray(robot[None, :2], float))[0]
        c0, r0 = max(int(rcell[0]) - rc, 0), max(int(rcell[1]) - rc, 0)
        c1, r1 = min(int(rcell[0]) + rc + 1, cm.width), min(int(rcell[1]) + rc + 1, cm.height)
        if c0 >= c1 or r0 >= r1:
            self.last_reason = "the robot is off the costmap"
            return None
        win = cost[r0:r1, c0:c1]
        # room: the distance to obstacles and unknown cells (nothing is known to be free there)
        blocked = (win == LETHAL) | (win == UNKNOWN)
        room = ndimage.distance_transform_edt(~blocked) * res if blocked.any() else None
        if room is None:
            room = np.full(win.shape, np.inf)
        lr, lc = int(rcell[1]) - r0, int(rcell[0]) - c0
        self._room_here = float(room[lr, lc])
        if self._room_here >= p.turn_room_m:
            self.last_reason = f"room to turn here ({self._room_here:.2f} m)"
            return None
        start = (int(rcell[0]), int(rcell[1]))
        goal = tuple(int(v) for v in cm.world_to_cell(np.asarray(goal_xy, float)[None, :2])[0])
        try:
            direct = self.grid.plan(cost, start, goal, res)
        except NoPathError as e:
            self.last_reason = f"no direct plan: {e.reason}"
            return None
        dxy = cm.cell_to_world(direct.cells)
        dxy[0] = robot[:2]
        turn = departure_turn(dxy, float(robot[2]), p.departure_chord_m)
        if turn < p.min_turn_rad:
            self.last_reason = f"no U-turn ({turn:.2f} rad)"
            return None
        direct_m = path_length_m(dxy)
        # the base may not pass the person: their disc (+ the base's inscribed radius) closed
        # (a person pressed against the base: a smaller disc, the plan leaves from the robot)
        closed = cost.copy()
        reach = self.person_radius_m + self.inscribed_radius_m
        gap = math.hypot(person_xy[0] - robot[0], person_xy[1] - robot[1]) - 2.0 * res
        self._close_disc(cm, closed, person_xy, min(reach, gap))
        ok = (win < INSCRIBED) & (room >= p.turn_room_m)
        trav = closed[r0:r1, c0:c1] < INSCRIBED
        trav[lr, lc] = True
        lab, _ = ndimage.label(trav, structure=np.ones((3, 3), bool))
        ok &= lab == lab[lr, lc]
        rows, cols = np.nonzero(ok)
        if rows.size == 0:
            self.last_reason = f"no spot with {p.turn_room_m:.2f} m of room within reach"
            return None
        xy = cm.cell_to_world(np.column_stack([cols + c0, rows + r0]))
        order = np.argsort(np.hypot(xy[:, 0] - robot[0], xy[:, 1] - robot[1]))
        picked: list[int] = []
        for i in order:
            if all(math.hypot(*(xy[i] - xy[j])) >= p.spread_m for j in picked):
                picked.append(int(i))
                if len(picked) >= p.max_candidates:
                    break
        best: TurnSpot | None = None
        reasons = []
        for i in picked:
            cell = (int(cols[i] + c0), int(rows[i] + r0))
            try:
                a = self.grid.plan(closed, start, cell, res)
                b = self.grid.plan(cost, cell, goal, res)
            except NoPathError:
                reasons.append("no plan")
                continue
            axy = self._xy(cm, a, robot)
            dep = departure_turn(axy, float(robot[2]), p.departure_chord_m)
            if dep > p.max_departure_rad:
                reasons.append(f"leaves {dep:.2f} rad off the heading")
                continue
            la = path_length_m(axy)
            detour = la + path_length_m(cm.cell_to_world(b.cells)) - direct_m
            if detour > p.max_detour_m:
                reasons.append(f"detour {detour:.1f} m")
                continue
            if best is None or detour < best.detour_m:
                best = TurnSpot(
                    (float(xy[i, 0]), float(xy[i, 1])), float(room[rows[i], cols[i]]), la,
                    detour, turn,
                )  # fmt: skip
        if best is None:
            self.last_reason = "no usable spot: " + ", ".join(sorted(set(reasons)))
        return best

    @staticmethod
    def _xy(cm: Costmap, gp: GridPath, robot: np.ndarray) -> np.ndarray:
        xy = cm.cell_to_world(gp.cells)
        xy[0] = robot[:2]
        return xy

    @staticmethod
    def _close_disc(cm: Costmap, cost: np.ndarray, centre: np.ndarray, radius_m: float) -> None:
        """Raise the cells within ``radius_m`` of ``centre`` [m] to INSCRIBED (in place)."""
        (ca, ra), (cb, rb) = cm.world_to_cell(
            np.array([centre - radius_m, centre + radius_m], float)
        )
        ca, ra = max(int(ca), 0), max(int(ra), 0)
        cb, rb = min(int(cb), cm.width - 1), min(int(rb), cm.height - 1)
        if cb < ca or rb < ra:
            return
        rows, cols = np.mgrid[ra : rb + 1, ca : cb + 1]
        w = cm.cell_to_world(np.column_stack([cols.ravel(), rows.ravel()]))
        inside = (np.hypot(w[:, 0] - centre[0], w[:, 1] - centre[1]) <= radius_m).reshape(
            rows.shape
        )
        sub = cost[ra : rb + 1, ca : cb + 1]
        sub[inside] = np.maximum(sub[inside], INSCRIBED)
