"""The guided system's footprint: the base, the arm and the person walking behind the handle.

The paper (Sec. II-E) needs a path that is collision-free "for both the mobile base, the
robotic arm, and the human subject". The guidance (Algorithm 1) puts the handle set-point
X_EE_des on the base's own past path at the distance D2 behind the base (lines 7-13) and the
person's set-point X_H_des on the handle's past path at D3 behind it (lines 16-22). So along a
planned path, at the pose with index i:

- the base is the padded rectangle ``base_length_m x base_width_m`` (robot_description) at the
  path pose, heading along the path tangent;
- the arm is a capsule of radius ``arm_radius_m`` from its mount on the base (``arm_mount_x_m``
  in base_link) to the handle point ``h_i``: the first earlier path point at Euclidean distance
  >= D2 (``handle_distance_m``) from pose i, as Algorithm 1 line 9 picks it;
- the person is a disc of radius ``person_radius_m`` at ``q_i``, the first point before ``h_i``
  at Euclidean distance >= D3 (``person_distance_m``) from it (Algorithm 1 line 17).

Before the start of the path the trailing points lie on a straight tail behind the start pose
(the way the robot arrived, with the person behind it). Checking every path pose this way sweeps
the base, the arm (it cuts corners on the inside of a turn, where the chord runs) and the person
(who follows the path itself) over the whole path. Obstacles are the centres of lethal costmap
cells; a footprint is in collision when one of them lies inside it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import wrap_angle
from adaptive_guide.params import param


@dataclass(frozen=True)
class FootprintParams:
    """Dimensions of the guided system [m] (base from robot_description, D2/D3 of Alg. 1)."""

    base_length_m: float = param(rd.BASE_LENGTH_M, lo=0.1, hi=3.0)
    base_width_m: float = param(rd.BASE_WIDTH_M, lo=0.1, hi=3.0)
    padding_m: float = param(0.03, lo=0.0, hi=0.5)  # added on every side of every part
    # the URDF's and the guidance's dimensions from robot_description (the YAML's copies are
    # tied to them by test/unit/test_shared_constants.py)
    arm_mount_x_m: float = param(rd.ARM_MOUNT_X_M, lo=-2.0, hi=2.0)  # arm_link0 in base_link
    arm_radius_m: float = param(0.06, lo=0.0, hi=0.5)
    # D2: base -> handle (Alg. 1 l. 9)
    handle_distance_m: float = param(rd.HANDLE_DISTANCE_M, lo=0.0, hi=3.0)
    # D3: handle -> person (Alg. 1 l. 17)
    person_distance_m: float = param(rd.PERSON_DISTANCE_M, lo=0.0, hi=3.0)
    person_radius_m: float = param(0.25, lo=0.05, hi=1.0)  # half the shoulder width + margin


class GuidedFootprint:
    """Geometry and collision checks of base + arm + trailing person (see the module doc)."""

    def __init__(self, params: FootprintParams | None = None):
        self.p = params or FootprintParams()
        p = self.p
        self.half_length_m = p.base_length_m / 2.0 + p.padding_m
        self.half_width_m = p.base_width_m / 2.0 + p.padding_m
        self.arm_radius_m = p.arm_radius_m + p.padding_m
        self.person_radius_m = p.person_radius_m + p.padding_m
        #: the radius a path must keep from obstacle cell centres in a straight corridor
        self.inscribed_radius_m = max(self.half_width_m, self.person_radius_m, self.arm_radius_m)
        self.base_circumscribed_radius_m = math.hypot(self.half_length_m, self.half_width_m)

    # ------------------------------------------------------------------ circle model (TEB)
    def base_circles(self, n: int = 3) -> tuple[np.ndarray, float]:
        """``n`` circles along base_link's x covering the padded rectangle: (x offsets [m], r)."""
        step = 2.0 * self.half_length_m / n
        xs = -self.half_length_m + step * (np.arange(n) + 0.5)
        return xs, math.hypot(step / 2.0, self.half_width_m)

    # ------------------------------------------------------------------ trailing points
    def trailing_indices(self, xy: np.ndarray, yaw0: float, spacing_m: float) -> tuple:
        """Handle and person points for every pose of the path ``xy`` (N x 2).

        Returns (ext_xy, handle_idx, person_idx): the path with its straight tail behind the
        start prepended, and per pose i the indices into ext_xy of h_i and q_i.
        """
        p = self.p
        tail_len = p.handle_distance_m + p.person_distance_m + 2.0 * spacing_m
        n_tail = int(math.ceil(tail_len / spacing_m))
        back = np.array([-math.cos(yaw0), -math.sin(yaw0)])
        tail = xy[0] + back * spacing_m * np.arange(n_tail, 0, -1)[:, None]
        ext = np.vstack([tail, xy])
        idx = np.arange(n_tail, len(ext))
        handle = self._first_behind(ext, idx, p.handle_distance_m, spacing_m)
        person = self._first_behind(ext, handle, p.person_distance_m, spacing_m)
        return ext, handle, person

    @staticmethod
    def _first_behind(ext: np.ndarray, idx: np.ndarray, dist_m: float, spacing_m: float):
        """Per index i, the largest j < i with |ext[j] - ext[i]| >= dist_m (Alg. 1 l. 8/17)."""
        if dist_m <= 0.0:
            return idx.copy()
        # a path point >= dist_m away lies at least dist_m of arc back; look up to 4x that far
        kmax = int(math.ceil(4.0 * dist_m / spacing_m)) + 2
        k = np.arange(1, kmax + 1)
        j = idx[:, None] - k[None, :]
        jc = np.clip(j, 0, None)
        d = np.linalg.norm(ext[jc] - ext[idx][:, None, :], axis=2)
        ok = (d >= dist_m - 1e-9) & (j >= 0)
        first = np.argmax(ok, axis=1)
        found = ok[np.arange(len(idx)), first]
        out = np.where(found, idx - k[first], 0)
        return out

    # ------------------------------------------------------------------ clearance
    def clearance(
        self,
        poses: np.ndarray,
        obstacles: cKDTree | None,
        spacing_m: float,
        reach_m: float = 0.5,
        trailing_yaw0: float | None = None,
        parts: bool = False,
        check_tail: bool = True,
    ):
        """Clearance [m] of the whole footprint at each pose (N x 3: x, y, yaw) of a path.

        ``obstacles``: KD-tree of obstacle points (lethal cell centres). The value is the
        smallest distance from an obstacle point to the base rectangle, the arm capsule or the
        person disc (negative inside), capped at ``reach_m``. ``parts``: also return the three
        per-part arrays (base, arm, person). ``check_tail=False``: the arm and the person are
        not checked at poses whose trailing points still lie on the assumed straight tail behind
        the start (that part is the robot's past, not the plan).
        """
        poses = np.asarray(poses, dtype=float)
        n = len(poses)
        cap = np.full(n, reach_m)
        if obstacles is None or obstacles.n == 0 or n == 0:
            return (cap, cap.copy(), cap.copy(), cap.copy()) if parts else cap
        yaw0 = poses[0, 2] if trailing_yaw0 is None else trailing_yaw0
        ext, hi, qi = self.trailing_indices(poses[:, :2], yaw0, spacing_m)
        pts = obstacles.data
        c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])

        # base rectangle
        def near(centres: np.ndarray, radii: np.ndarray):
            lists = obstacles.query_ball_point(centres, radii + reach_m, return_sorted=False)
            counts = np.fromiter((len(v) for v in lists), dtype=np.int64, count=len(lists))
            if counts.sum() == 0:
                return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
            owner = np.repeat(np.arange(len(lists)), counts)
            return owner, np.concatenate([np.asarray(v, dtype=np.int64) for v in lists])

        base_c = np.full(n, reach_m)
        own, k = near(poses[:, :2], np.full(n, self.base_circumscribed_radius_m))
        if own.size:
            d = pts[k] - poses[own, :2]
            lx = c[own] * d[:, 0] + s[own] * d[:, 1]
            ly = -s[own] * d[:, 0] + c[own] * d[:, 1]
            qx = np.abs(lx) - self.half_length_m
            qy = np.abs(ly) - self.half_width_m
            outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
            sd = outside + np.minimum(np.maximum(qx, qy), 0.0)
            np.minimum.at(base_c, own, sd)

        # arm capsule from the mount to the handle point
        mount = poses[:, :2] + self.p.arm_mount_x_m * np.column_stack([c, s])
        handle = ext[hi]
        mid = 0.5 * (mount + handle)
        half = 0.5 * np.linalg.norm(handle - mount, axis=1)
        arm_c = np.full(n, reach_m)
        own, k = near(mid, half + self.arm_radius_m)
        if own.size:
            a, b = mount[own], handle[own]
            ab = b - a
            L2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
            t = np.clip(np.einsum("ij,ij->i", pts[k] - a, ab) / L2, 0.0, 1.0)
            dist = np.linalg.norm(pts[k] - (a + t[:, None] * ab), axis=1) - self.arm_radius_m
            np.minimum.at(arm_c, own, dist)

        # the person's disc
        person = ext[qi]
        per_c = np.full(n, reach_m)
        own, k = near(person, np.full(n, self.person_radius_m))
        if own.size:
            dist = np.linalg.norm(pts[k] - person[own], axis=1) - self.person_radius_m
            np.minimum.at(per_c, own, dist)

        if not check_tail:
            n_tail = len(ext) - n
            arm_c[hi < n_tail] = reach_m
            per_c[qi < n_tail] = reach_m
        total = np.minimum(np.minimum(base_c, arm_c), per_c)
        np.minimum(total, reach_m, out=total)
        return (total, base_c, arm_c, per_c) if parts else total


def path_headings(xy: np.ndarray, lookahead_m: float, spacing_m: float) -> np.ndarray:
    """Heading [rad] along a path: the direction of the chord over +-lookahead_m (a smooth
    tangent for a grid path). Near the ends the chord keeps its full length (the first or the
    last 2 lookahead_m): a half chord at the end took a grid path's last diagonal step for the
    final heading, 0.7 rad off a corridor, and the base turned so touched its wall at the goal
    (Willow seed 11 goal 15)."""
    n = len(xy)
    if n < 2:
        return np.zeros(n)
    k = max(1, int(round(lookahead_m / spacing_m)))
    i = np.arange(n)
    if n - 1 >= 2 * k:
        c = np.clip(i, k, n - 1 - k)
        a, b = xy[c - k], xy[c + k]
    else:  # shorter than one chord: the whole path's
        a, b = xy[np.zeros(n, dtype=int)], xy[np.full(n, n - 1)]
    d = b - a
    return np.arctan2(d[:, 1], d[:, 0])


def counted_collisions(
    xy: np.ndarray,
    clear: np.ndarray,
    zone_m: float,
    tolerance_m: float,
    escape_max_m: float = 0.0,
) -> np.ndarray:
    """Indices (from 1 on) of the poses of a path or band starting at the robot (``xy`` (N, 2)
    [m], ``clear`` (N,) their clearance [m], pose 0 the robot's) whose collision counts.

    A pose near the start is excused if it is not deeper in than the robot is now
    (clear >= min(clear[0], 0) - ``tolerance_m``): within ``zone_m`` [m] of the start always
    (a robot beside a wall, or within the padding of one, cannot leave without passing that
    close), and, when the robot itself is in collision, on the way out too: the poses before
    the first clear one, up to ``escape_max_m`` [m] from the start (a base that ended up over
    a chair's legs of the map must cross them to leave). Counting those poses held the robot
    where it was for good."""
    xy = np.asarray(xy, dtype=float)
    clear = np.asarray(clear, dtype=float)
    if len(clear) < 2:
        return np.zeros(0, dtype=np.int64)
    idx = np.nonzero(clear[1:] < 0.0)[0] + 1
    dist = np.hypot(*(xy[idx] - xy[0]).T)
    excusable = dist <= zone_m
    if clear[0] < 0.0:
        ok = np.nonzero(clear[1:] >= 0.0)[0]
        first_clear = ok[0] + 1 if ok.size else len(clear)
        excusable |= (idx < first_clear) & (dist <= escape_max_m)
    deeper = clear[idx] < min(float(clear[0]), 0.0) - tolerance_m
    return idx[~excusable | deeper]


def blend_headings(
    xy: np.ndarray, headings: np.ndarray, yaw0_rad: float, blend_m: float
) -> np.ndarray:
    """``headings`` [rad] along the path ``xy`` (N, 2) turned from ``yaw0_rad`` (the robot's
    yaw at the first point) to the tangent linearly over the first ``blend_m`` [m] of arc
    (the shorter way round); beyond it, the tangent. The first point has ``yaw0_rad`` always
    (it is the robot); ``blend_m`` 0: the tangent from the second point on."""
    headings = np.asarray(headings, dtype=float)
    if len(headings) == 0 or not math.isfinite(yaw0_rad):
        return headings.copy()
    if blend_m <= 0.0:
        out = headings.copy()
        out[0] = wrap_angle(float(yaw0_rad))
        return out
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    w = np.clip(s / blend_m, 0.0, 1.0)
    turn = np.arctan2(np.sin(headings - yaw0_rad), np.cos(headings - yaw0_rad))
    return wrap_angle(yaw0_rad + w * turn)


def resample_path(xy: np.ndarray, spacing_m: float) -> np.ndarray:
    """Points at equal arc-length spacing along a polyline (first and last kept)."""
    xy = np.asarray(xy, dtype=float)
    if len(xy) < 2:
        return xy.copy()
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0.0:
        return xy[:1].copy()
    n = max(2, int(math.ceil(s[-1] / spacing_m)) + 1)
    t = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(t, s, xy[:, 0]), np.interp(t, s, xy[:, 1])])
