"""What is never the guided person: furniture (fixed in odom while the base moves) and tracks
without gait (issue 12, beyond the paper).

- :class:`StaticMap`: what stays at one odom place (a table leg, a box at leg height) for
  ``window_s`` while the base moved more than ``base_motion_m`` is static; the place is
  remembered for ``memory_s`` (the base may then stop, and a standing base cannot tell
  furniture from a standing person). A person holding the handle moves with the base; a
  walking person's stance foot rests for a fraction of a gait cycle only (``presence`` of the
  window is required). Judged on points, not clusters: a box seen at a corner is one wide
  cluster, seen face-on a leg-sized one, so its clusters come and go while its points stay.
- :class:`GaitCheck`: a track that travels in odom (it should be walking) while the vector
  between its two legs does not move is no walker (a cart, a pair of boxes dragged by the
  prediction): it is let go.
- :class:`FollowCheck`: a track that stays at one odom place while the handle it should hold
  goes away from there is not holding it (a table leg locked after a loss while the base
  creeps on, too slowly for the static map): it is let go. The hand is on the handle and the
  pelvis (Sigma_H) within an arm's length of it: a handle that travels more than an arm's
  swing from a pelvis that does not move is in nobody's hand.

A track let go by a rule leaves its spot in the static map's memory (:meth:`StaticMap.remember`),
so the search after the loss does not take the same thing again at once.

All need odometry: without it (the real bag) nothing is rejected.
"""

from __future__ import annotations

import math
from collections import Counter, deque

import numpy as np


class StaticMap:
    """Odom cells (side ``cell_m``) that every scan of a laser hit over ``window_s`` while the
    base moved more than ``base_motion_m``: furniture. Each scan marks the cells of its points
    and their 8 neighbours (a thin table leg seen from two sides, noise); a cell hit in at least
    ``presence`` of the window's scans of that laser is static and remembered for
    ``memory_s``. Points in static cells are dropped before the clustering, so furniture never
    becomes a leg (the person's own points: a stance foot rests for part of a step only)."""

    _NEIGHBOURS = tuple((di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1))

    def __init__(
        self,
        window_s: float,
        cell_m: float,
        base_motion_m: float,
        memory_s: float,
        presence: float = 0.8,
    ):
        self.window_s = window_s
        self.cell_m = cell_m
        self.base_motion_m = base_motion_m
        self.memory_s = memory_s
        self.presence = presence
        self.reset()

    def reset(self) -> None:
        # per laser: the window's scans (stamp [s], base position in odom [m], cells hit) and
        # how many of them hit each cell
        self._scans: dict[str, deque[tuple[float, tuple[float, float], set]]] = {}
        self._counts: dict[str, Counter] = {}
        self.memory: dict[tuple[int, int], float] = {}  # static cell -> last confirmed [s]

    def _cells(self, pts: np.ndarray) -> list[tuple[int, int]]:
        ij = np.floor(np.asarray(pts, dtype=float).reshape(-1, 2) / self.cell_m).astype(int)
        return [(int(i), int(j)) for i, j in ij]

    def remember(self, stamp_s: float, centres_xy: np.ndarray, radius_m: float) -> None:
        """Mark the cells within radius_m [m] of each centre (N, 2) in odom as static from
        stamp_s [s] (for memory_s): a track let go as no person (rejection rules) leaves its
        spot here, so the search after the loss does not lock onto it again."""
        n = int(math.ceil(radius_m / self.cell_m))
        for cx, cy in np.asarray(centres_xy, dtype=float).reshape(-1, 2):
            ci, cj = math.floor(cx / self.cell_m), math.floor(cy / self.cell_m)
            for di in range(-n, n + 1):
                for dj in range(-n, n + 1):
                    # the cell's centre within radius_m (+ half a cell: the cell touches it)
                    x = (ci + di + 0.5) * self.cell_m - cx
                    y = (cj + dj + 0.5) * self.cell_m - cy
                    if math.hypot(x, y) <= radius_m + 0.5 * self.cell_m:
                        self.memory[(ci + di, cj + dj)] = stamp_s

    def update(
        self, stamp_s: float, base_xy: np.ndarray, pts: np.ndarray, source: str = ""
    ) -> np.ndarray:
        """Add one scan's points (N, 2) in odom (base at base_xy in odom) of laser ``source``;
        returns the static mask (N,) of these points."""
        cells = self._cells(pts)
        hit = {(i + di, j + dj) for i, j in set(cells) for di, dj in self._NEIGHBOURS}
        scans = self._scans.setdefault(source, deque())
        counts = self._counts.setdefault(source, Counter())
        bx, by = float(base_xy[0]), float(base_xy[1])
        scans.append((stamp_s, (bx, by), hit))
        counts.update(hit)
        while len(scans) > 1 and stamp_s - scans[1][0] >= self.window_s:
            counts.subtract(scans.popleft()[2])  # keep one scan at least window_s old
        if len(self.memory) > 10000 or (self.memory and len(scans) == 1):
            self.memory = {c: t for c, t in self.memory.items() if stamp_s - t <= self.memory_s}
        # plain floats: a window of 25-50 scans per laser, every scan (numpy per pair: 3 % of
        # a study trial's CPU)
        moved = max(math.hypot(b[0] - bx, b[1] - by) for _, b, _ in scans)
        judged = stamp_s - scans[0][0] >= 0.9 * self.window_s and moved > self.base_motion_m
        need = self.presence * len(scans)
        static = np.zeros(len(cells), dtype=bool)
        for k, c in enumerate(cells):
            if judged and counts[c] >= need:
                self.memory[c] = stamp_s
                static[k] = True
            elif stamp_s - self.memory.get(c, -np.inf) <= self.memory_s:
                static[k] = True
        return static


class GaitCheck:
    """Over a sliding window: the track's odom travel and its inter-leg vector's motion."""

    def __init__(
        self, window_s: float, min_travel_m: float, min_leg_motion_m: float, min_samples: int
    ):
        self.window_s = window_s
        self.min_travel_m = min_travel_m
        self.min_leg_motion_m = min_leg_motion_m
        self.min_samples = min_samples
        self.reset()

    def reset(self) -> None:
        self._track: deque[tuple[float, np.ndarray]] = deque()  # (stamp [s], position [m])
        self._offsets: deque[tuple[float, np.ndarray]] = deque()  # (stamp, leg1 - leg0 [m])

    def no_gait(self, stamp_s: float, person_xy: np.ndarray, offset: np.ndarray | None) -> bool:
        """Add one scan (offset: the inter-leg vector when both legs were seen apart, else
        None); True when the track travelled but its legs did not move relative to each
        other over the window (no gait: not a walker)."""
        self._track.append((stamp_s, np.asarray(person_xy, dtype=float).copy()))
        if offset is not None:
            self._offsets.append((stamp_s, np.asarray(offset, dtype=float).copy()))
        for q in (self._track, self._offsets):
            while q and stamp_s - q[0][0] > self.window_s:
                q.popleft()
        if stamp_s - self._track[0][0] < 0.9 * self.window_s:
            return False
        travel = float(np.hypot(*(self._track[-1][1] - self._track[0][1])))
        if travel <= self.min_travel_m or len(self._offsets) < self.min_samples:
            return False
        offsets = np.array([o for _, o in self._offsets])
        spread = float(np.hypot(*(offsets - offsets.mean(axis=0)).T).max())
        return spread < self.min_leg_motion_m


class FollowCheck:
    """Over a sliding window: how far the handle went from where it is now, and how far the
    track did (both in odom). A person holding the handle moves when it does: a handle that
    travelled more than ``min_handle_travel_m`` while the track stayed within
    ``max_track_motion_m`` is not in that track's hand."""

    def __init__(self, window_s: float, min_handle_travel_m: float, max_track_motion_m: float):
        self.window_s = window_s
        self.min_handle_travel_m = min_handle_travel_m
        self.max_track_motion_m = max_track_motion_m
        self.reset()

    def reset(self) -> None:
        # (stamp [s], track x, y, handle x, y [m] in odom)
        self._hist: deque[tuple[float, float, float, float, float]] = deque()

    def no_follow(self, stamp_s: float, person_xy: np.ndarray, handle_xy: np.ndarray) -> bool:
        """Add one scan (the track's and the handle's odom positions [m]); True when, within
        the window, the handle was more than min_handle_travel_m from its place now while the
        track never left max_track_motion_m of its own place now (it does not follow)."""
        px, py = float(person_xy[0]), float(person_xy[1])
        hx, hy = float(handle_xy[0]), float(handle_xy[1])
        self._hist.append((stamp_s, px, py, hx, hy))
        while self._hist and stamp_s - self._hist[0][0] > self.window_s:
            self._hist.popleft()
        # plain floats: one window of ~80 scans (two lasers at 20 Hz), every scan
        handle_travel = track_motion = 0.0
        for _, x, y, u, v in self._hist:
            handle_travel = max(handle_travel, math.hypot(u - hx, v - hy))
            track_motion = max(track_motion, math.hypot(x - px, y - py))
        return handle_travel > self.min_handle_travel_m and track_motion < self.max_track_motion_m
