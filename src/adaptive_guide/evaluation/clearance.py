"""Clearance of base, arm and person to the scenario's obstacles and to the pedestrians, in plan
view, ROS-free.

The emulator publishes no clearance topic, so both lanes compute it from the scenario file
(config/scenarios/*.yaml, :mod:`adaptive_guide.emulator.scenario`), built exactly as the
emulator's world: a wall (``wall_<i>``, scenario order) is a box of length + thickness along its
segment, a box (``box_<i>``) is a yawed rectangle, and a scenario's ``map:`` adds its merged
boxes (``map_<i>``, emulator.map_world.map_boxes order; thousands on a building map, so only
the nearest of them are measured: those a cheap lower bound cannot rule out, enough for the
smallest clearance and every contact). Pedestrians (``pedestrian_<i>``) are not
recomputed from their spec and the time (social pedestrians react to the robot): the lanes hand
in the emulator's own states (``Emulator.pedestrian_states()`` in-process,
/ground_truth/pedestrians in the ROS lane), and a pedestrian's body for contacts is the disc of
``body_radius_m`` (0.22 m by default, the scenario's) around its centre (contract 4 of issue 11).
The robot is the base rectangle (``robot_description`` footprint) plus the arm as a capsule from
arm_link0 (its mount read from the URDF) to ee_link; the person is a disc around Σ_H. Distances
are in metres; <= 0 means contact (a negative value is an estimate of the penetration depth).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple, Protocol

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.map_world import map_boxes
from adaptive_guide.emulator.pedestrian import BODY_RADIUS_M  # the body disc's default [m]
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.evaluation.polygons import (
    point_polygon_signed,
    point_segment_distance,
    polygon_distance,
    rectangle,
    segment_polygon_distance,
)
from adaptive_guide.geometry import Pose2D
from adaptive_guide.robot_description import ARM_BASE_IN_BASE  # arm_link0 in base_link (URDF)

#: the walker's body around Σ_H [m] and the arm capsule's radius [m] (config/bringup.yaml's
#: person_radius_m and arm_radius_m by default)
PERSON_RADIUS_M = 0.22
ARM_RADIUS_M = 0.05
#: the robot's and the person's parts, in the order of the report's ``contacts_by_part``
PARTS = ("base", "arm", "person")
PEDESTRIAN = "pedestrian"  # a pedestrian's kind (the others: "wall", "box", "map", "robot")
#: the guided person's contact with the robot's own base (kind "robot"): the emulator has no
#: contact between the walker and the robot, so a base that drives over the person it guides
#: (a U-turn swinging round them, a person pressed at its rear) shows only as their disc
#: overlapping the footprint; measured as the pair ("person", ROBOT_BASE)
ROBOT_BASE = "robot_base"
#: besides the nearest, every map box that may be within this [m] of a part is measured into
#: ``pairs`` (the contact log's pairs; contact_m is 0 by default): a larger margin costs a
#: polygon distance per box (~1 ms) on a building map
MAP_MEASURED_WITHIN_M = 0.05


class PedestrianLike(Protocol):
    """What the clearance needs of a pedestrian: ``emulator.pedestrian.PedestrianState`` and
    :class:`PedestrianBody` both have it (odom, [m], [m/s])."""

    name: str
    x: float
    y: float
    vx: float
    vy: float
    body_radius_m: float


class PedestrianBody(NamedTuple):
    """A pedestrian's body for contacts: the disc of ``body_radius_m`` [m] around (x, y) [m] in
    odom, moving at (vx, vy) [m/s]; named ``pedestrian_<i>`` (scenario order)."""

    name: str
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    body_radius_m: float = BODY_RADIUS_M


def body_name(kind: str, index: int) -> str:
    """The report's name of the ``index``-th (scenario order) obstacle of ``kind``."""
    return f"{kind}_{index}"


def kind_of(body: str) -> str:
    """``wall``, ``box`` or ``pedestrian`` of a body name (:func:`body_name`)."""
    return body.rsplit("_", 1)[0]


@dataclass(frozen=True)
class Clearances:
    """Smallest distance [m] of each part to any obstacle (inf: no obstacle / no part);
    ``pairs``: the distance [m] of the (part, body) pairs measured - every pedestrian's, and
    each wall's, box's or map box's that may be within MAP_MEASURED_WITHIN_M of the part or
    is needed for its smallest distance (a lower bound rules the others out) - ``people_m``:
    the smallest distance of any part to a pedestrian's body (inf: no pedestrian)."""

    base_m: float
    arm_m: float
    person_m: float
    pairs: Mapping[tuple[str, str], float] = field(default_factory=dict)
    people_m: float = math.inf

    @property
    def min_m(self) -> float:
        return min(self.base_m, self.arm_m, self.person_m)


def obstacle_polygons(scenario: Scenario) -> list[np.ndarray]:
    """The scenario's walls and boxes as convex polygons in odom (the emulator's world)."""
    return [poly for _name, poly in named_obstacle_polygons(scenario)]


def named_obstacle_polygons(scenario: Scenario) -> list[tuple[str, np.ndarray]]:
    """(``wall_<i>`` / ``box_<i>``, convex polygon in odom) of the scenario's walls, then boxes."""
    polygons = []
    for i, w in enumerate(scenario.walls):
        length = math.hypot(w.x1_m - w.x0_m, w.y1_m - w.y0_m)
        yaw = math.atan2(w.y1_m - w.y0_m, w.x1_m - w.x0_m)
        cx, cy = 0.5 * (w.x0_m + w.x1_m), 0.5 * (w.y0_m + w.y1_m)
        poly = rectangle(cx, cy, yaw, length + w.thickness_m, w.thickness_m)
        polygons.append((body_name("wall", i), poly))
    for i, b in enumerate(scenario.boxes):
        poly = rectangle(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m)
        polygons.append((body_name("box", i), poly))
    return polygons


def map_obstacle_polygons(scenario: Scenario) -> list[tuple[str, np.ndarray]]:
    """(``map_<i>``, convex polygon in odom) of the boxes the emulator builds from the
    scenario's ``map:`` (none without one)."""
    if scenario.grid is None:
        return []
    boxes = map_boxes(scenario.grid, scenario.map_wall_height_m, scenario.map_occupied_threshold)
    return [
        (body_name("map", i), rectangle(x, y, yaw, sx, sy))
        for i, (x, y, yaw, sx, sy, _h) in enumerate(boxes)
    ]


def _segment_point_distances(a: np.ndarray, b: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distances [m] of points (K, 2) to the segment a-b."""
    ab = b - a
    u = np.clip(((pts - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.hypot(*(pts - (a + u[:, None] * ab)).T)


class _Rects(NamedTuple):
    """Rectangles: centres (K, 2) [m], unit axes (K, 2) each, half sizes (K,) [m]."""

    centre: np.ndarray
    ux: np.ndarray
    uy: np.ndarray
    hx: np.ndarray
    hy: np.ndarray


def _rectangles(polys: Sequence[np.ndarray]) -> _Rects:
    """The rectangles of :func:`~.polygons.rectangle` corner sets (4 x 2: the local corners
    (+, +), (-, +), (-, -), (+, -))."""
    q = np.array(polys, dtype=float).reshape(-1, 4, 2)
    ex, ey = q[:, 0] - q[:, 1], q[:, 0] - q[:, 3]  # 2 hx along local x, 2 hy along local y
    lx, ly = np.hypot(*ex.T), np.hypot(*ey.T)
    ux = ex / np.maximum(lx, 1e-12)[:, None]
    uy = ey / np.maximum(ly, 1e-12)[:, None]
    return _Rects(q.mean(axis=1), ux, uy, 0.5 * lx, 0.5 * ly)


def _rect_distances(r: _Rects, pts: np.ndarray) -> np.ndarray:
    """Distances [m] (0 inside) between rectangles and points, broadcast: each of K rectangles
    to one point (2,), or one rectangle to each of K points (K, 2)."""
    rel = pts - r.centre
    dx = np.maximum(np.abs((rel * r.ux).sum(axis=1)) - r.hx, 0.0)
    dy = np.maximum(np.abs((rel * r.uy).sum(axis=1)) - r.hy, 0.0)
    return np.hypot(dx, dy)


class ClearanceModel:
    """Obstacles of one scenario; :meth:`evaluate` per sample, with the pedestrians' bodies of
    that instant."""

    def __init__(
        self,
        scenario: Scenario,
        person_radius_m: float = PERSON_RADIUS_M,
        arm_radius_m: float = ARM_RADIUS_M,
        base_length_m: float = rd.BASE_LENGTH_M,
        base_width_m: float = rd.BASE_WIDTH_M,
    ):
        self.person_radius_m = person_radius_m
        self.arm_radius_m = arm_radius_m
        self.base_size = (base_length_m, base_width_m)
        self.named_polygons = named_obstacle_polygons(scenario)
        self.polygons = [poly for _n, poly in self.named_polygons]
        # the walls' and boxes' rectangles for the cheap lower bounds that pick the ones a
        # sample measures exactly (as the map's boxes: every pair within
        # MAP_MEASURED_WITHIN_M and the nearest; the polygon distances were a tenth of a study
        # trial's CPU, measuring every wall at every sample)
        self._rects = _rectangles([q for _n, q in self.named_polygons])
        self._base_circumradius_m = 0.5 * math.hypot(base_length_m, base_width_m)
        # the map's boxes, with their centres and circumradii for the lower bounds
        self.map_polygons = map_obstacle_polygons(scenario)
        corners = np.array([q for _n, q in self.map_polygons]).reshape(-1, 4, 2)
        self._map_c = corners.mean(axis=1)
        self._map_r = np.hypot(*(corners[:, 0] - self._map_c).T) if len(corners) else np.zeros(0)
        #: each scenario pedestrian's body radius [m], for poses that come without it (ROS lane)
        self.pedestrian_radii_m = [float(s.body_radius_m) for s in scenario.pedestrians]

    def pedestrian_bodies(
        self,
        positions: Sequence[Sequence[float]],
        velocities: Sequence[Sequence[float]] | None = None,
    ) -> list[PedestrianBody]:
        """Bodies of the pedestrians at ``positions`` ((x, y) [m] in odom, scenario order, as
        /ground_truth/pedestrians gives them) moving at ``velocities`` ((vx, vy) [m/s]; None:
        still), with the scenario's body radii (a pedestrian beyond the scenario's: the
        default radius). A non-finite position is no pedestrian (bad input: left out, the
        others keep their names); a non-finite velocity counts as still."""
        out = []
        for i, p in enumerate(positions):
            x, y = float(p[0]), float(p[1])
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            v = (0.0, 0.0) if velocities is None else velocities[i]
            vx, vy = (float(v[0]), float(v[1])) if all(map(math.isfinite, v)) else (0.0, 0.0)
            r = self.pedestrian_radii_m[i] if i < len(self.pedestrian_radii_m) else BODY_RADIUS_M
            out.append(PedestrianBody(body_name(PEDESTRIAN, i), x, y, vx, vy, r))
        return out

    def _nearest_map(self, part: str, bounds: np.ndarray, exact, best: float, pairs: dict) -> float:
        """The smallest distance [m] of ``part`` to the map's boxes: boxes in order of their
        lower bound (``bounds`` [m]), measured exactly (``exact(polygon)``) until the next
        bound exceeds both the best so far and MAP_MEASURED_WITHIN_M (so every pair a contact
        threshold can catch is in ``pairs``)."""
        for i in np.argsort(bounds, kind="stable"):
            if bounds[i] > max(best, MAP_MEASURED_WITHIN_M):
                break
            name, q = self.map_polygons[i]
            d = pairs[part, name] = exact(q)
            best = min(best, d)
        return best

    def _named(self, part: str, bounds: np.ndarray, exact, disc_d: list, pairs: dict) -> float:
        """``part``'s distances [m] to the walls and boxes and to the pedestrians' discs
        (``disc_d``: (name, distance)) into ``pairs``, in scenario order, then the discs; a
        wall or box is measured exactly (``exact(polygon)``) unless its lower bound
        (``bounds`` [m]) exceeds both the best so far and MAP_MEASURED_WITHIN_M (the same
        smallest distance and the same contacts as measuring all). Returns the smallest."""
        best = min((d for _n, d in disc_d), default=math.inf)
        got = {}
        for i in np.argsort(bounds, kind="stable"):
            if bounds[i] > max(best, MAP_MEASURED_WITHIN_M):
                break
            got[i] = d = exact(self.named_polygons[i][1])
            best = min(best, d)
        for i in sorted(got):
            pairs[part, self.named_polygons[i][0]] = got[i]
        for name, d in disc_d:
            pairs[part, name] = d
        return best

    def _base(self, base: Pose2D, foot: np.ndarray, discs, pairs: dict) -> float:
        disc_d = [(name, point_polygon_signed(c, foot) - r) for name, c, r in discs]
        centre = np.array([base.x, base.y])
        bounds = _rect_distances(self._rects, centre) - self._base_circumradius_m
        best = self._named("base", bounds, lambda q: polygon_distance(foot, q), disc_d, pairs)
        if not self.map_polygons:
            return best
        # the box centres' distance to the footprint rectangle, less each box's circumradius
        bounds = _rect_distances(_rectangles([foot]), self._map_c) - self._map_r
        return self._nearest_map("base", bounds, lambda q: polygon_distance(foot, q), best, pairs)

    def _arm(self, base: Pose2D, ee_xy: Sequence[float], discs, pairs: dict) -> float:
        a = np.array(base.transform_point(ARM_BASE_IN_BASE.x, ARM_BASE_IN_BASE.y))
        b = np.asarray(ee_xy, dtype=float)
        ra = self.arm_radius_m
        disc_d = [(name, point_segment_distance(c, a, b) - r - ra) for name, c, r in discs]
        # every point of the capsule's axis is within half its length of its midpoint
        half_m = 0.5 * float(np.hypot(*(b - a)))
        bounds = _rect_distances(self._rects, 0.5 * (a + b)) - half_m - ra
        exact = lambda q: segment_polygon_distance(a, b, q) - ra  # noqa: E731
        best = self._named("arm", bounds, exact, disc_d, pairs)
        if not self.map_polygons:
            return best
        bounds = _segment_point_distances(a, b, self._map_c) - self._map_r - ra
        return self._nearest_map("arm", bounds, exact, best, pairs)

    def _person(self, person_xy: Sequence[float], discs, pairs: dict) -> float:
        h = np.asarray(person_xy, dtype=float)
        rp = self.person_radius_m
        disc_d = [(name, float(np.linalg.norm(h - c)) - r - rp) for name, c, r in discs]
        bounds = _rect_distances(self._rects, h) - rp
        exact = lambda q: point_polygon_signed(h, q) - rp  # noqa: E731
        best = self._named("person", bounds, exact, disc_d, pairs)
        if not self.map_polygons:
            return best
        bounds = np.hypot(*(self._map_c - h).T) - self._map_r - rp
        return self._nearest_map("person", bounds, exact, best, pairs)

    def evaluate(
        self,
        base: Sequence[float],
        ee_xy: Sequence[float] | None = None,
        person_xy: Sequence[float] | None = None,
        pedestrians: Sequence[PedestrianLike] = (),
    ) -> Clearances:
        """Clearances for the base pose (x, y, yaw) in odom, the handle's plan position in odom
        (None: no arm term), Σ_H (None: no person term) and the pedestrians' bodies of the same
        instant (the emulator's states, each a disc of its ``body_radius_m``). ``pairs`` also
        holds the person's disc against the robot's own base (``ROBOT_BASE``; not an obstacle:
        it is in no part's smallest clearance, only a contact pair)."""
        discs = [
            (p.name, np.array([float(p.x), float(p.y)]), float(p.body_radius_m))
            for p in pedestrians
        ]
        pose = Pose2D(*(float(v) for v in base))
        pairs: dict[tuple[str, str], float] = {}
        foot = rectangle(pose.x, pose.y, pose.yaw, *self.base_size)  # the base's footprint
        base_d = self._base(pose, foot, discs, pairs)
        arm_d = math.inf if ee_xy is None else self._arm(pose, ee_xy, discs, pairs)
        person_d = math.inf if person_xy is None else self._person(person_xy, discs, pairs)
        if person_xy is not None:
            h = np.asarray(person_xy, dtype=float)
            pairs["person", ROBOT_BASE] = point_polygon_signed(h, foot) - self.person_radius_m
        people = min(
            (d for (_part, body), d in pairs.items() if kind_of(body) == PEDESTRIAN),
            default=math.inf,
        )
        return Clearances(base_d, arm_d, person_d, pairs, people)


def ee_in_odom(base: Sequence[float], ee_in_arm: Sequence[float]) -> tuple[float, float]:
    """Plan position [m] in odom of ee_link given in arm_link0 (the ee_pose topic), for the
    base pose (x [m], y [m], yaw [rad]) in odom."""
    bx, by = ARM_BASE_IN_BASE.transform_point(float(ee_in_arm[0]), float(ee_in_arm[1]))
    return Pose2D(*(float(v) for v in base)).transform_point(bx, by)
