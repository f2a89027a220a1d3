"""Arc-length-bounded planar pose histories and the "pose at distance D" query of Algorithm 1.

Algorithm 1 (lines 7-13 and 16-22) picks, in a history of past poses, the one whose Euclidean
distance to a reference pose "= D". On a sampled history no sample is exactly at D, so
:meth:`PoseHistory.at_distance` walks back from the newest sample to the oldest and returns the
first point where the polyline through the samples crosses the circle of radius D around the
reference, found exactly on that segment (the root of a quadratic, i.e. linear interpolation
between the two samples that bracket D). Walking from the newest sample means that on a path
that loops back, the most recent crossing is taken, which is the one just behind the robot.

If no sample is at least D away (the history is shorter than D, e.g. at start-up), the history
is extended backwards along the heading of its oldest sample: the robot is assumed to have
arrived along its initial heading. At start-up this puts X_EE_des exactly D2 behind the base,
where the handle is, so nothing jumps.

The history keeps only as much past as ``max_length_m`` of arc length (the oldest samples are
dropped), and a new sample is stored only when the pose has moved ``min_spacing_m``, so memory
is bounded by ``max_length_m / min_spacing_m + 2`` samples however long the robot runs.
"""

from __future__ import annotations

import math
from collections import deque

from adaptive_guide.geometry import Pose2D, wrap_angle

__all__ = ["PoseHistory", "StampedPoseBuffer"]


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


class PoseHistory:
    """Past planar poses, newest last, bounded by arc length.

    Each sample keeps the yaw it was given (used only to extrapolate beyond the oldest sample);
    the yaw of a pose returned by :meth:`at_distance` is the direction of motion along the
    history at that point (from the older to the newer sample), so that its x axis points along
    the motion (Sec. II-F, II-G).
    """

    def __init__(self, max_length_m: float, min_spacing_m: float = 0.02):
        if not (max_length_m > 0.0 and min_spacing_m > 0.0 and min_spacing_m < max_length_m):
            raise ValueError("need 0 < min_spacing_m < max_length_m")
        self.max_length_m = float(max_length_m)
        self.min_spacing_m = float(min_spacing_m)
        self._poses: deque[Pose2D] = deque()
        self._seg: deque[float] = deque()  # _seg[i] = |pose[i+1] - pose[i]| [m]
        self._length_m = 0.0

    def __len__(self) -> int:
        return len(self._poses)

    @property
    def length_m(self) -> float:
        """Arc length of the stored polyline [m]."""
        return self._length_m

    @property
    def newest(self) -> Pose2D | None:
        return self._poses[-1] if self._poses else None

    def poses(self) -> list[Pose2D]:
        """A copy of the samples, oldest first."""
        return list(self._poses)

    def clear(self) -> None:
        self._poses.clear()
        self._seg.clear()
        self._length_m = 0.0

    def append(self, pose: Pose2D) -> bool:
        """Store ``pose`` if it is at least ``min_spacing_m`` from the newest sample.

        Non-finite poses are ignored. Returns whether the pose was stored. While the newest
        sample is kept, its yaw is refreshed so that a robot turning on the spot at start-up
        extrapolates along its current heading.
        """
        if not _finite(pose.x, pose.y, pose.yaw):
            return False
        if not self._poses:
            self._poses.append(Pose2D(*pose))
            return True
        last = self._poses[-1]
        step = math.hypot(pose.x - last.x, pose.y - last.y)
        if step < self.min_spacing_m:
            if len(self._poses) == 1:
                self._poses[-1] = Pose2D(last.x, last.y, pose.yaw)
            return False
        self._poses.append(Pose2D(*pose))
        self._seg.append(step)
        self._length_m += step
        # drop the oldest samples while what remains still spans max_length_m
        while self._seg and self._length_m - self._seg[0] >= self.max_length_m:
            self._length_m -= self._seg.popleft()
            self._poses.popleft()
        return True

    def at_distance(self, distance_m: float, ref_x: float, ref_y: float) -> Pose2D | None:
        """The pose on the history at Euclidean distance ``distance_m`` from (ref_x, ref_y).

        Walks back from the newest sample; see the module docstring for the interpolation and
        the extrapolation used when the history is shorter than ``distance_m``. Returns None
        only for an empty history or non-finite input.
        """
        if not self._poses or not _finite(distance_m, ref_x, ref_y) or distance_m < 0.0:
            return None
        d2 = distance_m * distance_m
        poses = self._poses
        newer = poses[-1]
        if (newer.x - ref_x) ** 2 + (newer.y - ref_y) ** 2 >= d2:
            # the reference is already D or more from the newest sample (it jumped away from
            # the history): the closest point we have is the newest sample itself
            return Pose2D(newer.x, newer.y, self._motion_yaw(len(poses) - 1))
        for i in range(len(poses) - 2, -1, -1):
            older = poses[i]
            if (older.x - ref_x) ** 2 + (older.y - ref_y) ** 2 >= d2:
                # crossing on the segment newer -> older: |e + t v| = D, t in (0, 1]
                ex, ey = newer.x - ref_x, newer.y - ref_y
                vx, vy = older.x - newer.x, older.y - newer.y
                vv = vx * vx + vy * vy
                ev = ex * vx + ey * vy
                disc = max(ev * ev - vv * (ex * ex + ey * ey - d2), 0.0)
                t = min(max((-ev + math.sqrt(disc)) / vv, 0.0), 1.0)
                yaw = math.atan2(-vy, -vx)  # motion runs from older to newer
                return Pose2D(newer.x + t * vx, newer.y + t * vy, yaw)
            newer = older
        # shorter than D: extend back from the oldest sample along its heading
        o = poses[0]
        ux, uy = math.cos(o.yaw), math.sin(o.yaw)
        dx, dy = o.x - ref_x, o.y - ref_y
        du = dx * ux + dy * uy
        s = du + math.sqrt(max(du * du - (dx * dx + dy * dy) + d2, 0.0))
        return Pose2D(o.x - s * ux, o.y - s * uy, o.yaw)

    def _motion_yaw(self, i: int) -> float:
        """Direction of motion at sample i [rad] (its stored yaw if it has no neighbour)."""
        p = self._poses
        if len(p) < 2:
            return p[i].yaw
        j = max(i, 1)
        return math.atan2(p[j].y - p[j - 1].y, p[j].x - p[j - 1].x)


class StampedPoseBuffer:
    """Recent (time [s], Pose2D) samples, e.g. the base pose from /odom, for looking up the pose
    at another message's stamp. Keeps ``max_age_s`` of samples (bounded memory; the nodes'
    value is adaptive_pulling's ``odom_buffer_s``)."""

    def __init__(self, max_age_s: float):
        self.max_age_s = max_age_s
        self._items: deque[tuple[float, Pose2D]] = deque()

    def __len__(self) -> int:
        return len(self._items)

    @property
    def newest(self) -> tuple[float, Pose2D] | None:
        return self._items[-1] if self._items else None

    def add(self, t_s: float, pose: Pose2D) -> None:
        """Add a sample; out-of-order or non-finite samples are ignored."""
        if not (math.isfinite(t_s) and _finite(*pose)):
            return
        if self._items and t_s <= self._items[-1][0]:
            if t_s < self._items[-1][0] - self.max_age_s:  # time went back (sim restart)
                self._items.clear()
            else:
                return
        self._items.append((t_s, Pose2D(*pose)))
        while self._items and self._items[0][0] < t_s - self.max_age_s:
            self._items.popleft()

    def at(self, t_s: float, tolerance_s: float = 0.1) -> Pose2D | None:
        """The pose at ``t_s``, interpolated linearly (yaw on the short arc); None when t_s is
        more than ``tolerance_s`` outside the stored span (the nearest end is used inside it)."""
        items = self._items
        if not items or not math.isfinite(t_s):
            return None
        if t_s >= items[-1][0]:
            return items[-1][1] if t_s - items[-1][0] <= tolerance_s else None
        if t_s <= items[0][0]:
            return items[0][1] if items[0][0] - t_s <= tolerance_s else None
        for i in range(len(items) - 1, 0, -1):
            t0, p0 = items[i - 1]
            if t0 <= t_s:
                t1, p1 = items[i]
                a = (t_s - t0) / (t1 - t0)
                yaw = p0.yaw + a * wrap_angle(p1.yaw - p0.yaw)
                return Pose2D(p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y), wrap_angle(yaw))
        return None
