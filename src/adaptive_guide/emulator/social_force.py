"""Social pedestrians: the social force model of Helbing & Molnár (1995), "Social force model
for pedestrian dynamics", Phys. Rev. E 51(5):4282-4286. ROS-free and pybullet-free.

Each social pedestrian a (a point at its body centre r_a with velocity v_a) accelerates by

    dv_a/dt = (v0_a e_a - v_a) / tau                          driving term (toward the target)
            + sum_b w(e_a, -f_ab) f_ab,  f_ab = -grad V(b_ab)   other pedestrians (elliptical)
            + sum_B -grad U(|r_a - r_B^a|)                     walls and boxes

with V(b) = V0 exp(-b / sigma), 2 b = sqrt((|r_ab| + |r_ab - v_b dt_s e_b|)^2 - (v_b dt_s)^2)
(the ellipse of b's next step, dt_s = 2 s), the field-of-view weight w = 1 when b is within the
view cone 2 phi = 200 deg around e_a and c = 0.5 outside, U(d) = U0 exp(-d / R) from the
nearest point r_B^a of each obstacle, and the speed capped at v_max = 1.3 v0 (the paper's
parameter values are the defaults of :class:`SocialForceParams`). Attraction terms and the
fluctuation term are left out: the pedestrians are deterministic.

The guided person is one more pedestrian b; the robot repels like a pedestrian walking at its
velocity, V(b) from the nearest point of its base rectangle and of the arm's capsule (arm_link0
to ee_link): a wall's U from robot and wall together would close every gap under about 1.1 m
(robot_repulsion). Additions, each named beside its code: (1) the route (the paper leaves e_a
to "the shortest way ... a polygon"): when the straight line to the next waypoint crosses the
robot (base, arm and guided person, inflated by the pedestrian's body and ``detour_margin_m``
and swept ``anticipation_s`` along the robot's velocity), e_a points at the corner of that
convex hull on the side that is quicker in time (SocialPedestrian.direction); (2) the
pedestrian repulsion of someone in view gets a sideways part to the right
(``pass_right_weight``), the pass-on-the-right convention that also breaks the exact symmetry
of a head-on encounter (which the point model turns into a deadlock); (3) impenetrable bodies
(keep_apart); (4) impatience (Helbing, Farkas & Vicsek 2000; SocialPedestrian.impatient_speed);
(5) a waypoint is a route hint: one without a pause (not the end) that the robot covers (inside
its tight hull: base, arm or guided person on it) is passed at the hull's border nearest to it
(SocialPedestrian.pass_covered). Without it a pedestrian whose next waypoint the standing robot
covered walked at it and stood there for good, each of them waiting for the other.

Integration: semi-implicit Euler at ``step_s`` (100 Hz), deterministic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from adaptive_guide.emulator.gait import leg_offsets, step_frequency_hz, step_length_m
from adaptive_guide.emulator.pedestrian import (
    XY,
    PedestrianBase,
    PedestrianState,
    legs_at,
)
from adaptive_guide.params import param


@dataclass(frozen=True)
class SocialForceParams:
    """The social force model's parameters (SI); defaults = Helbing & Molnár 1995's values."""

    relaxation_time_s: float = param(0.5, lo=0.01, hi=10.0)  # tau
    pedestrian_strength_m2ps2: float = param(2.1, lo=0.0, hi=100.0)  # V0
    pedestrian_range_m: float = param(0.3, lo=0.01, hi=10.0)  # sigma
    step_time_s: float = param(2.0, lo=0.0, hi=10.0)  # dt_s of the elliptical potential
    obstacle_strength_m2ps2: float = param(10.0, lo=0.0, hi=1000.0)  # U0
    obstacle_range_m: float = param(0.2, lo=0.01, hi=10.0)  # R
    field_of_view_deg: float = param(200.0, lo=0.0, hi=360.0)  # 2 phi
    outside_view_weight: float = param(0.5, lo=0.0, hi=1.0)  # c
    max_speed_factor: float = param(1.3, lo=1.0, hi=3.0)  # v_max / v0
    # impatience (Helbing, Farkas & Vicsek 2000): the averaging time [s] of the speed along
    # e_a; held up, the desired speed rises toward v_max (0: off)
    impatience_time_s: float = param(2.0, lo=0.0, hi=60.0)
    # extensions (module docstring): the sideways share of a repulsion in view [1] ...
    pass_right_weight: float = param(0.3, lo=0.0, hi=2.0)
    # ... and the route around the robot: margin beyond body contact [m], look-ahead [s]
    detour_margin_m: float = param(0.3, lo=0.0, hi=3.0)
    anticipation_s: float = param(1.5, lo=0.0, hi=10.0)
    # route: a waypoint without a pause is passed within this distance [m]; one with a pause
    # (or the end) is approached slowing down over slow_down_m [m] and reached within 5 cm
    pass_waypoint_m: float = param(0.3, lo=0.05, hi=3.0)
    slow_down_m: float = param(0.5, lo=0.05, hi=5.0)
    step_s: float = param(0.01, lo=0.001, hi=0.05)  # integration step [s]


#: a pause's waypoint counts as reached within this distance [m]
REACH_M = 0.05
#: a pedestrian does not walk closer than this to another body (keep_apart) [m]
CONTACT_MARGIN_M = 0.02
#: a pedestrian slower than this [m/s] within pass_waypoint_m of a pause's waypoint is there
STUCK_SPEED_MPS = 0.05
#: addition (5): a covered waypoint is passed at the robot hull's border, this far outside [m]
COVERED_OUT_M = 0.05
#: below this speed [m/s] the heading is kept (a standing person does not turn)
HEADING_MIN_SPEED_MPS = 0.05
#: a world of more static rectangles than this (a map's walls: thousands) hands the force only
#: those within NEAR_RECTS_M [m] of a moving pedestrian; the list is chosen again once one has
#: moved RESELECT_M [m]. Beyond 4 m a border's U0/R exp(-d/R) is 1e-7 m/s^2 (Helbing's R 0.2
#: m): what is dropped. Fewer rectangles are all used, always (the small worlds: unchanged)
MANY_RECTS = 256
NEAR_RECTS_M = 4.0
RESELECT_M = 1.0


class Robot(NamedTuple):
    """The robot and the guided person as obstacles, in odom: base centre and yaw [m, rad],
    half length and half width [m], world velocity (vx, vy) [m/s]; the arm from (ax, ay) to
    (bx, by) [m] with radius [m]; the person (x, y, vx, vy, radius) or None."""

    x: float
    y: float
    yaw: float
    half_length_m: float
    half_width_m: float
    vx: float
    vy: float
    arm: tuple[float, float, float, float]
    arm_radius_m: float
    person: tuple[float, float, float, float, float] | None


# ==================================================================== geometry (vectorised)
def rect_table(boxes: Sequence[Sequence[float]]) -> np.ndarray:
    """(M, 6) [cx, cy, cos, sin, half_x, half_y] of rectangles (x, y, yaw, size_x, size_y, ...)."""
    rows = [(b[0], b[1], math.cos(b[2]), math.sin(b[2]), 0.5 * b[3], 0.5 * b[4]) for b in boxes]
    return np.array(rows, dtype=float).reshape(-1, 6)


def rect_nearest(p: np.ndarray, rects: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Away-vectors and signed distances from points ``p`` (N, 2) to rectangles (M, 6).

    Returns n (N, M, 2), the unit vector from the nearest boundary point toward p (outward
    when p is inside), and d (N, M) [m], the distance (negative inside: the depth)."""
    c, s, h = rects[:, 2], rects[:, 3], rects[:, 4:6]
    rel = p[:, None, :] - rects[None, :, 0:2]
    lx = c * rel[..., 0] + s * rel[..., 1]  # in the rectangle's frame
    ly = -s * rel[..., 0] + c * rel[..., 1]
    qx, qy = np.clip(lx, -h[:, 0], h[:, 0]), np.clip(ly, -h[:, 1], h[:, 1])
    dx, dy = lx - qx, ly - qy
    d = np.hypot(dx, dy)
    inside = d < 1e-12
    # inside: out through the nearer side
    px, py = h[:, 0] - np.abs(lx), h[:, 1] - np.abs(ly)
    use_x = px < py
    dx = np.where(inside, np.where(use_x, np.sign(lx) + (lx == 0), 0.0), dx)
    dy = np.where(inside, np.where(use_x, 0.0, np.sign(ly) + (ly == 0)), dy)
    d = np.where(inside, -np.minimum(px, py), d)
    norm = np.maximum(np.hypot(dx, dy), 1e-12)
    nx, ny = dx / norm, dy / norm
    return np.stack((c * nx - s * ny, s * nx + c * ny), axis=-1), d


def inside_any(p: Sequence[float], rects: np.ndarray) -> bool:
    """Is the point p (x, y) inside any of the rectangles (M, 6) (on the boundary: no)?"""
    if not len(rects):
        return False
    return bool(np.any(rect_nearest(np.array([p], dtype=float), rects)[1] < 0.0))


def segment_nearest(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Away-vectors (N, 2) and distances (N,) [m] from points p (N, 2) to the segment a-b."""
    ab = b - a
    u = np.clip(((p - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    r = p - (a + u[:, None] * ab)
    d = np.hypot(r[:, 0], r[:, 1])
    return r / np.maximum(d, 1e-12)[:, None], d


def convex_hull(pts: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (K, 2) of points (N, 2) (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, pts.tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float)

    def half(seq):
        out: list = []
        for q in seq:
            while (
                len(out) >= 2
                and (
                    (out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                    - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])
                )
                <= 0.0
            ):
                out.pop()
            out.append(q)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def polygon_edges(poly: np.ndarray) -> np.ndarray:
    """Edge vectors (K, 2) of a polygon (K, 2): vertex i to vertex i + 1."""
    return np.roll(poly, -1, axis=0) - poly


def segment_crosses_convex(
    p: np.ndarray, t: np.ndarray, poly: np.ndarray, edges: np.ndarray | None = None
) -> bool:
    """Does the segment p-t meet the counter-clockwise convex polygon (Cyrus-Beck clipping)?
    ``edges``: its polygon_edges, if known."""
    d = t - p
    lo, hi = 0.0, 1.0
    edges = polygon_edges(poly) if edges is None else edges
    # outward normals of a counter-clockwise polygon: (ey, -ex)
    nx, ny = edges[:, 1], -edges[:, 0]
    num = nx * (poly[:, 0] - p[0]) + ny * (poly[:, 1] - p[1])  # >= 0: p inside this edge
    den = nx * d[0] + ny * d[1]
    for n_i, d_i in zip(num.tolist(), den.tolist(), strict=True):
        if abs(d_i) < 1e-12:
            if n_i < 0.0:
                return False
            continue
        u = n_i / d_i
        if d_i > 0.0:
            hi = min(hi, u)
        else:
            lo = max(lo, u)
        if lo > hi:
            return False
    return True


def inside_convex(p: np.ndarray, poly: np.ndarray, edges: np.ndarray | None = None) -> bool:
    """Is p inside the counter-clockwise convex polygon (``edges``: its polygon_edges)?"""
    e = polygon_edges(poly) if edges is None else edges
    r = p - poly
    return bool(np.all(e[:, 0] * r[:, 1] - e[:, 1] * r[:, 0] >= 0.0))


_OCTAGON = np.array(
    [(math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)) for k in range(8)]
) / math.cos(math.pi / 8)  # circumscribes the unit disc


def inflate_convex(poly: np.ndarray, r_m: float) -> np.ndarray:
    """A counter-clockwise convex polygon grown by r_m [m]: a convex polygon (2K vertices)
    that contains every point within r_m of ``poly`` (its corners' arcs circumscribed by two
    tangents each, at most 0.41 r_m beyond them)."""
    edges = polygon_edges(poly)
    n = np.stack((edges[:, 1], -edges[:, 0]), axis=-1)
    n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), 1e-12)[:, None]  # outward normal of edge i
    n_in, n_out = np.roll(n, 1, axis=0), n  # the edges before and after vertex i
    m = n_in + n_out
    m /= np.maximum(np.hypot(m[:, 0], m[:, 1]), 1e-12)[:, None]
    half = np.arccos(np.clip(np.sum(n_in * m, axis=1), -1.0, 1.0))  # a quarter of the turn
    out = []
    for a, b in ((n_in, m), (m, n_out)):
        q = a + b
        q /= np.maximum(np.hypot(q[:, 0], q[:, 1]), 1e-12)[:, None]
        out.append(poly + (r_m / np.cos(0.5 * half))[:, None] * q)
    return np.stack(out, axis=1).reshape(-1, 2)


class RobotHull(NamedTuple):
    """The robot's convex hull for the detour: polygon (K, 2) counter-clockwise [m], its
    polygon_edges, and the robot's velocity (2,) [m/s] it moves with."""

    poly: np.ndarray
    edges: np.ndarray
    velocity: np.ndarray


def intercept(d: np.ndarray, u: np.ndarray, speed_mps: float) -> float:
    """The time [s] for a walker at speed_mps to meet a point at d (relative, [m]) that moves
    with u [m/s]: the smallest t > 0 with |d + u t| = speed t (inf if never)."""
    a = float(u @ u) - speed_mps * speed_mps
    b = float(d @ u)
    c = float(d @ d)
    if abs(a) < 1e-12:
        return c / (-2.0 * b) if b < 0.0 else math.inf
    disc = b * b - a * c
    if disc < 0.0:
        return math.inf
    roots = [(-b - math.sqrt(disc)) / a, (-b + math.sqrt(disc)) / a]
    pos = [r for r in roots if r > 0.0]
    return min(pos) if pos else math.inf


def robot_hull(robot: Robot, inflate_m: float, anticipation_s: float) -> np.ndarray:
    """The convex hull of the base rectangle, the arm and the guided person's disc, swept along
    the robot's velocity for ``anticipation_s`` [s] and grown by ``inflate_m`` [m]."""
    c, s = math.cos(robot.yaw), math.sin(robot.yaw)
    hl, hw = robot.half_length_m, robot.half_width_m
    corners = [(robot.x + c * u - s * v, robot.y + s * u + c * v)
               for u, v in ((hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw))]  # fmt: skip
    ax, ay, bx, by = robot.arm
    pts = np.array([*corners, (ax, ay), (bx, by)])
    if robot.person is not None:
        px, py, _, _, pr = robot.person
        pts = np.concatenate((pts, np.array([px, py]) + pr * _OCTAGON))
    sweep = np.array([robot.vx, robot.vy]) * anticipation_s
    if np.hypot(*sweep) > 1e-6:
        pts = np.concatenate((pts, pts + sweep))
    return inflate_convex(convex_hull(pts), inflate_m)


# ==================================================================== the forces
def elliptical_repulsion(
    r: np.ndarray, vb: np.ndarray, e: np.ndarray, weight: np.ndarray, prm: SocialForceParams
) -> np.ndarray:
    """sum_b w(e_a, -f_ab) f_ab (N, 2) [m/s^2] for the pairs r_ab = r_a - r_b (N, K, 2) with
    b's velocities ``vb`` (broadcast to (N, K, 2)), a's directions ``e`` (N, 2, unit) and a
    pair weight (N, K; 0 drops a pair). f_ab = -grad V(b), V(b) = V0 exp(-b / sigma), b the
    semi-minor axis of the ellipse through r_a with foci r_b and r_b + v_b dt_s (Helbing &
    Molnár 1995), plus the pass-on-the-right share to a's right when b is in view."""
    vb = np.broadcast_to(vb, r.shape)
    step = np.hypot(vb[..., 0], vb[..., 1]) * prm.step_time_s  # v_b dt_s [m]
    y = r - vb * prm.step_time_s  # r_ab - v_b dt_s e_b
    nr = np.maximum(np.hypot(r[..., 0], r[..., 1]), 1e-9)
    ny = np.maximum(np.hypot(y[..., 0], y[..., 1]), 1e-9)
    # 2 b = sqrt((|r| + |y|)^2 - (v_b dt_s)^2)
    b = 0.5 * np.sqrt(np.maximum((nr + ny) ** 2 - step**2, 1e-12))
    grad_b = ((nr + ny) / (4.0 * b))[..., None] * (r / nr[..., None] + y / ny[..., None])
    f = (prm.pedestrian_strength_m2ps2 / prm.pedestrian_range_m
         * np.exp(-b / prm.pedestrian_range_m))[..., None] * grad_b  # fmt: skip
    # field of view: b in view when the direction to b is within phi of e_a
    cos_phi = math.cos(math.radians(0.5 * prm.field_of_view_deg))
    in_view = -(r[..., 0] * e[:, None, 0] + r[..., 1] * e[:, None, 1]) / nr >= cos_phi
    w = np.where(in_view, 1.0, prm.outside_view_weight) * weight
    f = f * w[..., None]
    right = np.stack((e[:, 1], -e[:, 0]), axis=-1)  # a's right-hand side
    side = prm.pass_right_weight * np.hypot(f[..., 0], f[..., 1]) * in_view
    return f.sum(axis=1) + side.sum(axis=1)[:, None] * right


def pedestrian_repulsion(
    pos: np.ndarray, e: np.ndarray, others: np.ndarray, self_index: np.ndarray,
    prm: SocialForceParams,
) -> np.ndarray:  # fmt: skip
    """The elliptical repulsion (N, 2) [m/s^2] on pedestrians at ``pos`` (N, 2) heading ``e``
    from the pedestrians ``others`` (K, >= 4: x, y, vx, vy, ...); others[self_index[a]] is a
    itself (-1: not among them)."""
    if len(others) == 0 or len(pos) == 0:
        return np.zeros_like(pos)
    r = pos[:, None, :] - others[None, :, 0:2]  # r_ab (N, K, 2)
    weight = np.ones(r.shape[:2])
    rows = np.nonzero(self_index >= 0)[0]
    weight[rows, self_index[rows]] = 0.0
    return elliptical_repulsion(r, others[None, :, 2:4], e, weight, prm)


class Obstacles(NamedTuple):
    """Away-vectors n (N, M, 2) and surface distances d (N, M) [m] from N points to the M
    obstacles (walls and boxes, then the base rectangle, then the arm's capsule surface), and
    each one's share (N,) of a gap a pedestrian may close per step (1 for what stands still,
    0.5 for the robot, which moves too)."""

    n: np.ndarray
    d: np.ndarray
    share: np.ndarray
    n_static: int  # the first n_static are walls and boxes, the rest the robot


def obstacles_near(pos: np.ndarray, rects: np.ndarray, robot: Robot | None) -> Obstacles:
    """:class:`Obstacles` of the points ``pos`` (N, 2): the rectangles (M, 6), and the robot's
    base and arm unless ``robot`` is None (one rect_nearest for all rectangles)."""
    share = [1.0] * len(rects)
    n_static = len(rects)
    if robot is not None:
        base = [robot.x, robot.y, math.cos(robot.yaw), math.sin(robot.yaw),
                robot.half_length_m, robot.half_width_m]  # fmt: skip
        rects = np.vstack((rects, [base])) if len(rects) else np.array([base])
        share.append(0.5)
    if len(rects):
        n, d = rect_nearest(pos, rects)
    else:
        n, d = np.zeros((len(pos), 0, 2)), np.zeros((len(pos), 0))
    if robot is not None:
        ax, ay, bx, by = robot.arm
        na, da = segment_nearest(pos, np.array([ax, ay]), np.array([bx, by]))
        n = np.concatenate((n, na[:, None, :]), axis=1)
        d = np.concatenate((d, (da - robot.arm_radius_m)[:, None]), axis=1)
        share.append(0.5)
    return Obstacles(n, d, np.array(share), n_static)


def obstacle_repulsion(obstacles: Obstacles, prm: SocialForceParams) -> np.ndarray:
    """sum_B -grad U(d_aB) (N, 2) [m/s^2], U(d) = U0 exp(-d / R), d the distance from r_a to
    the nearest point of each wall and box (Helbing & Molnár 1995's border term)."""
    k = prm.obstacle_strength_m2ps2 / prm.obstacle_range_m
    n, d = obstacles.n[:, : obstacles.n_static], obstacles.d[:, : obstacles.n_static]
    mag = k * np.exp(-np.maximum(d, -1.0) / prm.obstacle_range_m)
    return np.sum(mag[..., None] * n, axis=1)


def robot_repulsion(
    obstacles: Obstacles, e: np.ndarray, robot: Robot | None, prm: SocialForceParams
) -> np.ndarray:
    """The robot repels like a pedestrian walking at its velocity (N, 2) [m/s^2]: the
    elliptical potential V(b) from the nearest point of the base rectangle and of the arm's
    capsule (which moves with it), with the field-of-view weight. A border's U (walls) would
    close every gap under about 1.1 m between the robot and a wall (5.5 m/s^2 from each side
    at 0.45 m, against a driving term of about 2 m/s^2)."""
    if robot is None:
        return np.zeros_like(e)
    n, d = obstacles.n[:, obstacles.n_static :], obstacles.d[:, obstacles.n_static :]
    r = n * np.maximum(d, 1e-3)[..., None]  # from the nearest point to r_a
    return elliptical_repulsion(r, np.array([robot.vx, robot.vy]), e, np.ones(d.shape), prm)


def keep_apart(
    pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, bodies: np.ndarray,
    self_index: np.ndarray, obstacles: Obstacles, dt_s: float,
) -> np.ndarray:  # fmt: skip
    """Bodies are impenetrable (the extension of Helbing, Farkas & Vicsek 2000, Nature 407:487,
    whose body force acts once discs touch; here a kinematic constraint before they do): the
    velocities ``vel`` (N, 2) of the body discs (``radius`` (N,)) at ``pos`` are limited so
    that no step closes a gap below CONTACT_MARGIN_M to an obstacle (its share of the gap:
    walls and boxes all of it, the robot half) or a pedestrian (``bodies`` (K, 5): x, y, vx,
    vy, radius; half the gap, as they move too); bodies[self_index[a]] is a itself. Only the
    approach is removed: the pedestrian slides along. Returns the new velocities."""
    # (gaps (N, K), normals (N, K, 2), shares (K,))
    cons = [(obstacles.d - radius[:, None], obstacles.n, obstacles.share)]
    if len(bodies):
        r = pos[:, None, :] - bodies[None, :, 0:2]
        dist = np.maximum(np.hypot(r[..., 0], r[..., 1]), 1e-9)
        gap = dist - radius[:, None] - bodies[None, :, 4]
        rows = np.nonzero(self_index >= 0)[0]
        gap[rows, self_index[rows]] = np.inf
        cons.append((gap, r / dist[..., None], np.full(len(bodies), 0.5)))
    for _ in range(2):  # a second pass for what one constraint's correction did to another
        for gap, n, share in cons:
            vn = n[..., 0] * vel[:, None, 0] + n[..., 1] * vel[:, None, 1]
            allowed = -share * np.maximum(gap - CONTACT_MARGIN_M, 0.0) / dt_s
            deficit = np.where(vn < allowed, allowed - vn, 0.0)
            vel = vel + np.sum(deficit[..., None] * n, axis=1)
    return vel


# ==================================================================== pedestrians
class SocialPedestrian(PedestrianBase):
    """A social pedestrian: walks its waypoints (back and forth if ``loop``, pausing
    ``wait_s[i]`` [s] at waypoint i) at the desired speed ``speed_mps`` = v0 after
    ``start_delay_s``, moved by :class:`SocialCrowd`. The same constructor and reading methods
    as the oblivious :class:`~adaptive_guide.emulator.pedestrian.Pedestrian`, but its state is
    integrated, so ``state`` / ``legs`` give the current one (their time argument is the
    current sim time, kept for the common interface)."""

    def _init_path(self, waypoints: list[tuple[float, float]]) -> None:
        """Its integrated state: at the first waypoint, facing the second, standing."""
        self.wp = np.array(waypoints, dtype=float)
        self.speed = float(self.speed)
        self.pos = self.wp[0].copy()
        self.vel = np.zeros(2)
        d = self.wp[1] - self.wp[0]
        self.heading = math.atan2(d[1], d[0])
        self.phase = 0.0  # gait phase [steps]
        self.k, self.dir = 1, 1  # target waypoint, direction along the list
        self.wait_left: float | None = None  # pausing at waypoint k, this long still [s]
        self.done = False  # stands at the end of a path that does not loop
        self._side = 0  # detour around the robot: +1 left, -1 right, 0 none
        self.v_bar: float | None = None  # mean speed along e_a [m/s] (None: standing)
        self.moving_s = 0.0  # since it set off [s]

    # ------------------------------------------------------------------ route
    def _ends_here(self, k: int) -> bool:
        return not self.loop and k == len(self.wp) - 1

    def _advance(self) -> None:
        n = len(self.wp)
        if self.loop and not 0 <= self.k + self.dir < n:
            self.dir = -self.dir
        self.k += self.dir
        self._side = 0

    def desired(self, t_s: float, dt_s: float, prm: SocialForceParams):
        """(target point (2,), desired speed [m/s]) now, or None while standing (the start
        delay, a pause, the end); updates the route (arrivals, pauses) for the step dt_s."""
        if t_s < self.delay or self.done:
            return None
        if self.wait_left is not None:
            self.wait_left -= dt_s
            if self.wait_left > 1e-9:
                return None
            self.wait_left = None
            self._advance()
        for _ in range(len(self.wp) + 1):  # pass through the waypoints already reached
            target = self.wp[self.k]
            d = math.dist(self.pos, target)
            if self.waits[self.k] > 0.0 or self._ends_here(self.k):
                # arrived (or as near as the others let it come): stand for the pause, or
                # for good at the end
                blocked = d < prm.pass_waypoint_m and math.hypot(*self.vel) < STUCK_SPEED_MPS
                if d < REACH_M or blocked:
                    self.done = self._ends_here(self.k)
                    self.wait_left = None if self.done else self.waits[self.k]
                    return None
                return target, self.speed * min(1.0, max(0.2, d / prm.slow_down_m))
            if d >= prm.pass_waypoint_m:
                return target, self.speed
            self._advance()
        return self.wp[self.k], self.speed

    def pass_covered(self, t_s: float, want, hull: RobotHull, prm: SocialForceParams):
        """Addition (5): while the target of ``want`` (from :meth:`desired`) is a waypoint
        without a pause, not the end, that ``hull`` (the robot's tight hull) covers, aim at the
        hull's border point nearest to it (COVERED_OUT_M outside) instead, and pass the
        waypoint once within ``pass_waypoint_m`` of that point (the route's next waypoint
        then; its straight line may not cross the walls that the covered one routed round, so
        the covered one is not simply skipped). Returns the new ``want`` (None: stands)."""
        for _ in range(len(self.wp)):
            if want is None or len(hull.poly) < 3:
                return want
            k = self.k
            w = self.wp[k]
            if self.waits[k] > 0.0 or self._ends_here(k) or not np.array_equal(want[0], w):
                return want
            if not inside_convex(w, hull.poly, hull.edges):
                return want
            ab = hull.edges
            u = np.clip(
                np.einsum("ij,ij->i", w - hull.poly, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1
            )
            q = hull.poly + u[:, None] * ab
            gap = np.hypot(*(q - w).T)
            i = int(np.argmin(gap))
            aim = q[i] + (q[i] - w) / max(float(gap[i]), 1e-9) * COVERED_OUT_M
            if math.dist(self.pos, aim) >= prm.pass_waypoint_m:
                return aim, want[1]
            self._advance()
            want = self.desired(t_s, 0.0, prm)
        return want

    def direction(self, target: np.ndarray, hulls: Sequence[RobotHull]) -> np.ndarray:
        """e_a: toward the target, or, when the straight line crosses the robot's hull, toward
        the corner of the hull on the quicker side: the corner moves with the robot, so each
        side is timed as walking at v0 to meet its corner (intercept) and on to the target
        (the polygonal shortest way in time: behind a robot that drives across, ahead of it
        only when clearly faster). The side is kept while the hull blocks. ``hulls``: the
        hull with the detour margin, then tighter ones: the first that the pedestrian is not
        inside counts (pushed inside the margin it still goes round, never cuts in)."""
        p = self.pos
        to_t = target - p
        outside = [h for h in hulls if len(h.poly) >= 3 and not inside_convex(p, h.poly, h.edges)]
        hull = outside[0] if outside else None
        if (
            hull is None
            or inside_convex(target, hull.poly, hull.edges)
            or not segment_crosses_convex(p, target, hull.poly, hull.edges)
        ):
            self._side = 0
        else:
            rel = hull.poly - p
            ang = np.arctan2(to_t[0] * rel[:, 1] - to_t[1] * rel[:, 0], rel @ to_t)
            corners = {1: hull.poly[int(np.argmax(ang))], -1: hull.poly[int(np.argmin(ang))]}
            meet = {k: intercept(c - p, hull.velocity, self.speed) for k, c in corners.items()}
            if self._side == 0:
                v0 = max(self.speed, 1e-6)
                cost = {
                    k: t + math.dist(corners[k] + hull.velocity * t, target) / v0
                    if math.isfinite(t) else math.inf
                    for k, t in meet.items()
                }  # fmt: skip
                self._side = 1 if cost[1] <= cost[-1] else -1
            t = meet[self._side]
            aim = corners[self._side] + (hull.velocity * t if math.isfinite(t) else 0.0)
            to_t = aim - p
        n = math.hypot(to_t[0], to_t[1])
        return to_t / n if n > 1e-9 else np.zeros(2)

    def impatient_speed(
        self, e: np.ndarray, v_des: float, dt_s: float, prm: SocialForceParams
    ) -> float:
        """The desired speed with impatience (Helbing, Farkas & Vicsek 2000, Nature 407:487):
        v0(t) = (1 - n) v0 + n v_max, n = 1 - v_bar / v0, v_bar the speed along e_a averaged
        over impatience_time_s (v0 while the pedestrian sets off, for 3 tau). Held up in front
        of a narrow door it presses on harder; walking freely n = 0."""
        if prm.impatience_time_s <= 0.0 or v_des <= 0.0:
            return v_des
        if self.v_bar is None:
            self.v_bar, self.moving_s = v_des, 0.0
        self.moving_s += dt_s
        if self.moving_s > 3.0 * prm.relaxation_time_s:  # setting off is not being held up
            along = float(self.vel @ e)
            self.v_bar += (along - self.v_bar) * min(1.0, dt_s / prm.impatience_time_s)
        n = min(1.0, max(0.0, 1.0 - self.v_bar / v_des))
        return (1.0 - n) * v_des + n * prm.max_speed_factor * self.speed

    # ------------------------------------------------------------------ reading
    def state(self, t_s: float | None = None) -> tuple[float, float, float, float]:
        """(x, y, heading, speed) now (``t_s`` is ignored: the state is the current one)."""
        return float(self.pos[0]), float(self.pos[1]), self.heading, float(np.hypot(*self.vel))

    def legs(self, t_s: float | None = None) -> tuple[XY, XY]:
        """(x, y) of the left and right leg at the scan height now, swinging with the gait at
        the actual speed along the actual heading."""
        x, y, h, v = self.state()
        offsets = leg_offsets(self.phase, step_length_m(v, self.wr), self.hs)
        return legs_at(x, y, h, offsets, self.sep)

    def pedestrian_state(self, t_s: float | None = None) -> PedestrianState:
        x, y, h, _ = self.state()
        return PedestrianState(self.name, x, y, h, float(self.vel[0]), float(self.vel[1]),
                               self.body_radius_m, self.legs(), self.leg_radius_m)  # fmt: skip


class SocialCrowd:
    """The social pedestrians of a world with the static rectangles ``boxes`` (x, y, yaw,
    size_x, size_y, ...: World.boxes), stepped together at ``params.step_s``."""

    def __init__(
        self,
        pedestrians: Sequence[SocialPedestrian],
        boxes: Sequence[Sequence[float]],
        params: SocialForceParams | None = None,
    ):
        self.peds = list(pedestrians)
        self.prm = params or SocialForceParams()
        self.rects = rect_table(boxes)
        self._rect_r = np.hypot(self.rects[:, 4], self.rects[:, 5])  # circumradii [m]
        self._near: tuple[tuple[int, ...], np.ndarray, np.ndarray] | None = None

    def _rects_near(self, idx: list[int], pos: np.ndarray) -> np.ndarray:
        """The static rectangles for the moving pedestrians ``idx`` at ``pos`` (N, 2): all of
        them in a small world, else those within NEAR_RECTS_M + RESELECT_M of one of them when
        last chosen (chosen again when the set changes or one has moved RESELECT_M)."""
        if len(self.rects) <= MANY_RECTS:
            return self.rects
        key = tuple(idx)
        if self._near is not None and self._near[0] == key:
            moved = np.hypot(*(pos - self._near[1]).T)
            if moved.max() <= RESELECT_M:
                return self._near[2]
        gap = np.hypot(*(self.rects[None, :, 0:2] - pos[:, None, :]).transpose(2, 0, 1))
        keep = (gap.min(axis=0) - self._rect_r) <= NEAR_RECTS_M + RESELECT_M
        self._near = (key, pos.copy(), self.rects[keep])
        return self._near[2]

    def step(
        self, t_s: float, dt_s: float, robot: Robot | None = None, others: np.ndarray | None = None
    ) -> None:
        """Advance every social pedestrian from t_s by dt_s [s], avoiding each other, the
        ``others`` (K, 5: x, y, vx, vy, body radius of the oblivious pedestrians), the robot
        and the guided person (``robot``), walls and boxes."""
        prm = self.prm
        bodies = [np.array([*p.pos, *p.vel, p.body_radius_m]) for p in self.peds]
        if others is not None and len(others):
            bodies += list(np.asarray(others, dtype=float)[:, :5])
        if robot is not None and robot.person is not None:
            bodies.append(np.array(robot.person, dtype=float))
        bodies_a = np.array(bodies).reshape(-1, 5)
        moving, targets, speeds = [], [], []
        hulls: dict[tuple[float, float], RobotHull] = {}
        for i, ped in enumerate(self.peds):
            want = ped.desired(t_s, dt_s, prm)
            if want is None:
                ped.vel[:] = 0.0  # stands (start delay, a pause, the end)
                ped.v_bar = None
                continue
            hull: list[RobotHull] = []
            if robot is not None:  # per body radius and step: with the margin, and tight
                for r, ahead_s in ((ped.body_radius_m + prm.detour_margin_m, prm.anticipation_s),
                                   (ped.body_radius_m + CONTACT_MARGIN_M, 0.0)):  # fmt: skip
                    if (r, ahead_s) not in hulls:
                        poly = robot_hull(robot, r, ahead_s)
                        velocity = np.array([robot.vx, robot.vy])
                        hulls[r, ahead_s] = RobotHull(poly, polygon_edges(poly), velocity)
                    hull.append(hulls[r, ahead_s])
            if hull:  # addition (5): a waypoint the robot covers is passed
                want = ped.pass_covered(t_s, want, hull[-1], prm)
                if want is None:
                    ped.vel[:] = 0.0
                    ped.v_bar = None
                    continue
            moving.append(i)
            e = ped.direction(want[0], hull)
            targets.append(e)
            speeds.append(ped.impatient_speed(e, want[1], dt_s, prm))
        if moving:
            self._integrate(moving, np.array(targets), np.array(speeds), bodies_a, robot, dt_s)

    def _integrate(self, idx, e, v_des, bodies, robot, dt_s) -> None:
        """Semi-implicit Euler of dv/dt = driving + pedestrians + obstacles for the moving
        pedestrians ``idx`` (their e_a and desired speeds), the bodies kept apart, the speed
        capped at v_max = 1.3 v0."""
        prm = self.prm
        peds = [self.peds[i] for i in idx]
        pos = np.array([p.pos for p in peds])
        vel = np.array([p.vel for p in peds])
        own = np.array(idx)
        acc = (v_des[:, None] * e - vel) / prm.relaxation_time_s  # driving term
        acc += pedestrian_repulsion(pos, e, bodies, own, prm)
        near = obstacles_near(pos, self._rects_near(idx, pos), robot)
        acc += obstacle_repulsion(near, prm) + robot_repulsion(near, e, robot, prm)
        vel = vel + acc * dt_s
        radius = np.array([p.body_radius_m for p in peds])
        vel = keep_apart(pos, vel, radius, bodies, own, near, dt_s)
        v_max = prm.max_speed_factor * np.array([p.speed for p in peds])
        speed = np.hypot(vel[:, 0], vel[:, 1])
        vel *= np.minimum(1.0, v_max / np.maximum(speed, 1e-12))[:, None]
        for p, v in zip(peds, vel, strict=True):
            p.vel = v
            p.pos = p.pos + v * dt_s
            s = float(np.hypot(*v))
            if s > HEADING_MIN_SPEED_MPS:
                p.heading = math.atan2(v[1], v[0])
            p.phase += step_frequency_hz(s, p.wr) * dt_s
