"""Named places beside a map, the room the guided system needs, and random reachable goals.

ROS-free. Three things share one check, :class:`MapRoom`:

- :meth:`MapRoom.check` says why a pose (x [m], y [m], yaw [rad], map frame) is no place for
  the guided system, or None: the base cell must be known free space and outside the planner's
  inscribed radius (the global planner could not end a path there), and the guided system
  standing at the pose, arrived along ``yaw``, must keep ``min_clearance_m`` from every
  occupied or unknown cell: the padded base rectangle, the arm capsule from its mount to the
  handle D2 behind, the person's disc D3 behind the handle (D2 + D3 = 1.2 m behind the base),
  the same :class:`~adaptive_guide.navigation.footprint.GuidedFootprint` the planner checks its
  paths with (config/obstacle_avoidance.yaml ``footprint``). Unknown cells count as obstacles
  here: nobody knows what stands there.
- :meth:`MapRoom.reachable` / :meth:`MapRoom.plan`: a goal is reachable when the planner's own
  graph connects it to the start: the costmap built as the planner builds it from this map
  (:class:`~adaptive_guide.navigation.costmap.Costmap`, the footprint's inscribed radius) and
  the same 8-connected graph and edge weights (:class:`~adaptive_guide.navigation.global_planner
  .GridPlanner`, a finite plan). Connected components of its traversable cells answer "is there
  a finite plan" for every cell at once; the A* gives the path and its length.
- Places files (:func:`load_places`): ``<map stem>.places.yaml`` maps a name to a pose,
  ``name: {x_m, y_m, yaw_rad}`` in the map's frame; each place is validated at load and a bad
  one raises :class:`PlacesError` naming its key and the reason. Lookup (:func:`places_path`):
  beside the map YAML first, then ``config/maps/`` (maps in ../shared/ are not ours to write
  beside).
- :func:`pick_goals`: N random goals, seeded, each reachable from the previous one, at least
  ``min_goal_distance_m`` from it (straight line), its plan at most ``max_path_length_m``, with
  room for the guided system arriving along the plan's last heading (:meth:`MapRoom.check`);
  preferably one whose plan leaves within ``max_turn_rad`` of the heading the system arrived
  with (a turn on the spot of ~180 deg swings the person round the base: in a ROS run the
  legs tracker lost the person, who ended up at the base's rear, and the patrol stalled);
  optionally (``min_path_clearance_m``) only goals whose plan keeps that far from occupied
  cells all the way (no squeeze through a door narrower than twice that); and, but for the
  last, only goals with a way on: room to turn on the spot (``turn_room_m``) or a next goal
  that leaves within ``max_turn_rad`` (found in ``exit_tries`` tries), so the patrol does not
  end a leg at the end of a dead end it cannot turn in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy import ndimage
from scipy.spatial import cKDTree

from adaptive_guide.geometry import Pose2D, wrap_angle
from adaptive_guide.navigation.costmap import INSCRIBED, UNKNOWN, Costmap
from adaptive_guide.navigation.footprint import GuidedFootprint
from adaptive_guide.navigation.global_planner import GridPath, GridPlanner, NoPathError
from adaptive_guide.navigation.map_io import MapError, OccupancyMap, load_map
from adaptive_guide.navigation.planner import NavigationParams
from adaptive_guide.params import load_yaml, param
from adaptive_guide.robot_description import PACKAGE_ROOT

NAVIGATION_CONFIG = PACKAGE_ROOT / "config" / "obstacle_avoidance.yaml"
PLACES_DIR = PACKAGE_ROOT / "config" / "maps"
PLACES_SUFFIX = ".places.yaml"
PLACE_KEYS = ("x_m", "y_m", "yaw_rad")


class PlacesError(ValueError):
    """A places file that cannot be used; the message names the file and the place's key."""


@dataclass(frozen=True)
class RoomParams:
    """How much room a place (or a patrol goal) must leave the guided system."""

    # every part (padded base, arm, person disc) this far from occupied and unknown cells [m]
    min_clearance_m: float = param(0.10, lo=0.0, hi=2.0)


@dataclass(frozen=True)
class GoalPickParams:
    """Random patrol goals (:func:`pick_goals`)."""

    min_goal_distance_m: float = param(5.0, lo=0.0, hi=1000.0)  # straight line from the previous
    max_path_length_m: float = param(25.0, lo=0.1, hi=10000.0)  # its plan from the previous goal
    max_tries_per_goal: int = param(400, lo=1, hi=100000)  # random cells tried per goal
    # the arrival heading: chord of the plan's last metres (the person follows the path)
    arrival_chord_m: float = param(1.2, lo=0.05, hi=10.0)
    # preferred: the plan leaves within this of the heading the system arrived with [rad]
    # (the chord of its first arrival_chord_m); a goal that needs more of a turn on the spot
    # is taken only when no other was found in max_tries_per_goal (a dead end)
    max_turn_rad: float = param(1.75, lo=0.0, hi=math.pi)
    # every cell of the plan at least this far from an occupied cell's centre [m]: no goal
    # whose plan squeezes through a passage narrower than twice this (0: any plan)
    min_path_clearance_m: float = param(0.6, lo=0.0, hi=10.0)
    # a way out of every goal but the last: a goal the guided system cannot turn round at
    # (nearer than turn_room_m to an occupied or unknown cell: a turn on the spot sweeps the
    # person, D2 + D3 = 1.2 m behind the base, with their 0.25 m body) is taken only when
    # exit_tries random candidates found a valid next goal from it that leaves within
    # max_turn_rad (the next goal's last resort); else only when no other was found (Willow:
    # goals at the end of 1.5 m dead ends left no way on but a U-turn through the walls and
    # the person). One goal ahead: a dead end longer than min_goal_distance_m can still
    # hold two goals in a row, the second with no way on
    turn_room_m: float = param(1.5, lo=0.0, hi=10.0)
    exit_tries: int = param(10, lo=0, hi=100000)  # 0: no look-ahead
    room: RoomParams = RoomParams()


@dataclass(frozen=True)
class PickedGoal:
    """A patrol goal: its pose (map frame; yaw = the plan's arrival heading) and the plan
    from the previous goal (the start for the first one)."""

    pose: Pose2D
    path_length_m: float  # of the planned cell path [m]
    straight_m: float  # straight line from the previous goal [m]
    turn_rad: float = 0.0  # |departure heading - the previous arrival heading| [rad]
    path_clearance_m: float = math.inf  # the plan's smallest distance to an occupied cell [m]


def navigation_params(path: str | Path = NAVIGATION_CONFIG) -> NavigationParams:
    """The planner's own parameters (footprint, costmap, global planner weights)."""
    return load_yaml(NavigationParams, path, strict=False)


class MapRoom:
    """Room and reachability on one map, as the planner sees it (see the module doc)."""

    def __init__(
        self,
        occupancy: OccupancyMap,
        nav: NavigationParams | None = None,
        room: RoomParams | None = None,
    ):
        self.map = occupancy
        self.nav = nav or navigation_params()
        self.room = room or RoomParams()
        self.fp = GuidedFootprint(self.nav.footprint)
        self.costmap = Costmap.from_map(self.nav.costmap, self.fp.inscribed_radius_m, occupancy)
        self.cost = self.costmap.cost
        self.planner = GridPlanner(self.nav.global_planner)
        d = occupancy.data.astype(np.int16)
        self.free = (d >= 0) & (d < self.nav.costmap.lethal_threshold)
        # the obstacle points of the room check: non-free cells that touch free space (a part
        # whose centre is free can only hold a non-free cell if it holds one of these: each
        # part is convex)
        edge = ~self.free & ndimage.binary_dilation(self.free, structure=np.ones((3, 3)))
        rows, cols = np.nonzero(edge)
        self.obstacles = cKDTree(self.costmap.cell_to_world(np.column_stack([cols, rows])))
        # distance [m] from each cell centre to the nearest occupied cell centre (the walls the
        # emulator builds from the map; unknown cells are no walls there)
        occupied = d >= self.nav.costmap.lethal_threshold
        self.occupied_dist_m = ndimage.distance_transform_edt(~occupied) * occupancy.resolution_m
        # the planner's graph: an edge joins traversable 8-neighbours, so its components are
        # the 8-connected components of the traversable cells
        ok = self.cost < INSCRIBED
        if self.nav.global_planner.allow_unknown:
            ok |= self.cost == UNKNOWN
        self.traversable = ok
        self._nonfree_dist_m: np.ndarray | None = None  # room_m's, made on first use
        self.component, _ = ndimage.label(ok, structure=np.ones((3, 3)))

    @classmethod
    def from_yaml(cls, map_yaml: str | Path, **kw) -> MapRoom:
        return cls(load_map(map_yaml), **kw)

    # ------------------------------------------------------------------ cells
    def cell(self, x_m: float, y_m: float) -> tuple[int, int] | None:
        """(col, row) of a point [m], None when off the map."""
        c, r = self.costmap.world_to_cell(np.array([[x_m, y_m]]))[0]
        if 0 <= c < self.map.width and 0 <= r < self.map.height:
            return int(c), int(r)
        return None

    def _free_at(self, xy: np.ndarray) -> bool:
        cell = self.cell(float(xy[0]), float(xy[1]))
        return cell is not None and bool(self.free[cell[1], cell[0]])

    # ------------------------------------------------------------------ the check
    def check(self, pose: Pose2D | tuple[float, float, float]) -> str | None:
        """Why ``pose`` (x [m], y [m], yaw [rad], map frame) has no room for the guided
        system, or None when it has (see the module doc)."""
        x, y, yaw = (float(v) for v in pose)
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            return f"not a finite pose ({x}, {y}, {yaw})"
        cell = self.cell(x, y)
        if cell is None:
            return f"({x:.2f}, {y:.2f}) is off the map"
        c, r = cell
        if not self.free[r, c]:
            kind = "unknown" if self.map.data[r, c] < 0 else "occupied"
            return f"({x:.2f}, {y:.2f}) is in an {kind} cell, not free space"
        if self.cost[r, c] >= INSCRIBED:
            return (
                f"({x:.2f}, {y:.2f}) is within the planner's inscribed radius "
                f"{self.fp.inscribed_radius_m:.2f} m of an obstacle"
            )
        return self._room(x, y, yaw)

    def _room(self, x: float, y: float, yaw: float) -> str | None:
        """The guided system at (x, y) arrived along yaw: every part clear by min_clearance_m."""
        fp, spacing = self.fp, self.nav.path_spacing_m
        poses = np.array([[x, y, yaw]])
        ext, hi, qi = fp.trailing_indices(poses[:, :2], yaw, spacing)
        handle, person = ext[hi[0]], ext[qi[0]]
        for name, xy in (("handle", handle), ("person", person)):
            if not self._free_at(xy):
                return (
                    f"no room for the guided system: the {name} point ({xy[0]:.2f}, "
                    f"{xy[1]:.2f}) behind the base is not free space"
                )
        reach = self.room.min_clearance_m + 0.5
        _, base_c, arm_c, per_c = fp.clearance(poses, self.obstacles, spacing, reach, parts=True)
        parts = {"base": base_c[0], "arm": arm_c[0], "person": per_c[0]}
        name, worst = min(parts.items(), key=lambda kv: kv[1])
        if worst < self.room.min_clearance_m:
            return (
                f"no room for the guided system: the {name} is {worst:.2f} m from an obstacle "
                f"or unknown cell (needs {self.room.min_clearance_m:.2f} m; the person stands "
                f"{fp.p.handle_distance_m + fp.p.person_distance_m:.2f} m behind the base)"
            )
        return None

    # ------------------------------------------------------------------ reachability
    def reachable(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Does the planner's graph hold a finite path between points ``a`` and ``b`` [m]?"""
        ca, cb = self.cell(*a), self.cell(*b)
        if ca is None or cb is None:
            return False
        la = self.component[ca[1], ca[0]]
        return bool(la > 0 and la == self.component[cb[1], cb[0]])

    def plan(self, a: tuple[float, float], b: tuple[float, float]) -> GridPath:
        """The global planner's path from ``a`` to ``b`` [m]; NoPathError with its reason."""
        ca, cb = self.cell(*a), self.cell(*b)
        if ca is None or cb is None:
            raise NoPathError("start or goal is off the map")
        return self.planner.plan(self.cost, ca, cb, self.map.resolution_m)

    @property
    def room_m(self) -> np.ndarray:
        """Distance [m] from each cell centre to the nearest occupied or unknown cell (unknown
        cells are no room to turn in: nobody knows them); made on first use."""
        if self._nonfree_dist_m is None:
            self._nonfree_dist_m = ndimage.distance_transform_edt(self.free) * self.map.resolution_m
        return self._nonfree_dist_m

    def path_clearance_m(self, path: GridPath) -> float:
        """The smallest distance [m] from a cell of ``path`` to an occupied cell."""
        c = path.cells
        return float(self.occupied_dist_m[c[:, 1], c[:, 0]].min()) if len(c) else math.inf

    def path_xy(self, path: GridPath) -> np.ndarray:
        """A cell path's centres [m] (K, 2)."""
        return self.costmap.cell_to_world(path.cells)


def path_length_m(xy: np.ndarray) -> float:
    """Length of a polyline (K, 2) [m]."""
    return float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0


def arrival_heading(xy: np.ndarray, chord_m: float) -> float:
    """The heading [rad] of a path's end: from the last point at least ``chord_m`` of straight
    line before it (the whole path's chord if it is shorter)."""
    end = xy[-1]
    d = np.linalg.norm(xy - end, axis=1)
    back = np.nonzero(d >= chord_m)[0]
    p0 = xy[back[-1]] if back.size else xy[0]
    return wrap_angle(math.atan2(end[1] - p0[1], end[0] - p0[0]))


# ---------------------------------------------------------------------- places files
def places_path(map_yaml: str | Path, places_dir: str | Path = PLACES_DIR) -> Path:
    """``<map stem>.places.yaml``: beside the map when it is there, else in ``places_dir``
    (config/maps/). The returned path may not exist (the second candidate then)."""
    map_yaml = Path(map_yaml)
    name = map_yaml.stem + PLACES_SUFFIX
    beside = map_yaml.with_name(name)
    return beside if beside.is_file() else Path(places_dir) / name


def _parse_place(path: Path, name: str, value) -> Pose2D:
    if not isinstance(value, dict):
        raise PlacesError(
            f"{path}: {name}: expected a mapping {{x_m, y_m, yaw_rad}}, got {value!r}"
        )
    unknown = sorted(set(value) - set(PLACE_KEYS))
    if unknown:
        raise PlacesError(f"{path}: {name}/{unknown[0]}: unknown key (known: x_m, y_m, yaw_rad)")
    nums = []
    for k in PLACE_KEYS:
        if k not in value:
            raise PlacesError(f"{path}: {name}/{k}: missing")
        v = value[k]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise PlacesError(f"{path}: {name}/{k}: expected a finite number, got {v!r}")
        nums.append(float(v))
    return Pose2D(*nums)


def read_places(path: str | Path) -> dict[str, Pose2D]:
    """A places file's poses, parsed but not checked against a map (PlacesError naming the
    key on a bad entry)."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as e:
        raise PlacesError(f"{path}: cannot read places: {e}") from e
    if not isinstance(data, dict) or not data:
        raise PlacesError(f"{path}: expected a non-empty mapping name -> {{x_m, y_m, yaw_rad}}")
    return {str(name): _parse_place(path, str(name), v) for name, v in data.items()}


def validate_places(places: dict[str, Pose2D], room: MapRoom) -> dict[str, str]:
    """Per bad place its reason (empty when all are good): no room (:meth:`MapRoom.check`),
    or not connected to the first place in the planner's graph."""
    bad = {name: why for name, p in places.items() if (why := room.check(p)) is not None}
    good = [n for n in places if n not in bad]
    if good:
        first = places[good[0]]
        for n in good[1:]:
            p = places[n]
            if not room.reachable((first.x, first.y), (p.x, p.y)):
                bad[n] = f"not reachable from {good[0]!r}: no finite plan in the planner's graph"
    return bad


def load_places(
    map_yaml: str | Path,
    places_file: str | Path | None = None,
    room: MapRoom | None = None,
) -> dict[str, Pose2D]:
    """The named places of a map, each validated against it: name -> Pose2D (x [m], y [m],
    yaw [rad], map frame). The file is ``places_file`` or :func:`places_path` of the map.
    :class:`PlacesError` names the file and each bad place's key with its reason;
    a map that cannot be read raises it too."""
    path = Path(places_file) if places_file is not None else places_path(map_yaml)
    if not path.is_file():
        raise PlacesError(f"{path}: no places file for map {map_yaml}")
    places = read_places(path)
    if room is None:
        try:
            room = MapRoom.from_yaml(map_yaml)
        except MapError as e:
            raise PlacesError(f"{path}: cannot load its map: {e}") from e
    bad = validate_places(places, room)
    if bad:
        lines = "; ".join(f"{name}: {why}" for name, why in bad.items())
        raise PlacesError(f"{path}: {len(bad)} bad place(s): {lines}")
    return places


# ---------------------------------------------------------------------- random goals
def pick_goals(
    room: MapRoom,
    start: Pose2D | tuple[float, float, float],
    n: int,
    seed: int,
    params: GoalPickParams | None = None,
) -> list[PickedGoal]:
    """``n`` random patrol goals from ``start`` (see the module doc), reproducible by ``seed``.
    ValueError when the start is not connected to anything or a goal cannot be found in
    ``max_tries_per_goal`` tries (the reason says which)."""
    p = params or GoalPickParams()
    if n < 1:
        raise ValueError(f"a patrol needs at least one goal, got {n}")
    checker = room if room.room == p.room else _with_room(room, p.room)
    rng = np.random.default_rng(seed)
    sx, sy = float(start[0]), float(start[1])
    s_cell = room.cell(sx, sy)
    if s_cell is None or room.component[s_cell[1], s_cell[0]] == 0:
        raise ValueError(f"the start ({sx:.2f}, {sy:.2f}) is not in the planner's free space")
    label = room.component[s_cell[1], s_cell[0]]
    # candidates: known free cells of the start's component (unknown cells are no goals) and,
    # as every cell of the plan, clear of occupied cells by min_path_clearance_m
    ok = (room.component == label) & room.free & (room.occupied_dist_m >= p.min_path_clearance_m)
    cells = _Cells(room, *np.nonzero(ok))
    goals: list[PickedGoal] = []
    prev = (sx, sy, float(start[2]))
    exit_goal: PickedGoal | None = None  # the look-ahead's next goal from prev
    for k in range(n):
        rows, cols = cells.near(prev, p)
        exits = cells if p.exit_tries > 0 and k < n - 1 else None
        goal, found = _pick_one(checker, prev, rows, cols, rng, p, exits)
        if exit_goal is not None and (goal is None or goal.turn_rad > p.max_turn_rad):
            # the look-ahead's next goal: valid and within the turn limit from prev (its own
            # way on was not looked for)
            goal, found = exit_goal, None
        exit_goal = found
        if goal is None:
            raise ValueError(
                f"goal {k + 1} of {n}: no cell with room {p.min_goal_distance_m} m or more from "
                f"({prev[0]:.2f}, {prev[1]:.2f}) with a plan of at most {p.max_path_length_m} m "
                f"clear by {p.min_path_clearance_m} m in {p.max_tries_per_goal} tries"
            )
        goals.append(goal)
        prev = tuple(goal.pose)
    return goals


class _Cells:
    """The goal candidates (rows, cols of the map) and their centres [m]."""

    def __init__(self, room: MapRoom, rows: np.ndarray, cols: np.ndarray):
        res = room.map.resolution_m
        self.rows, self.cols = rows, cols
        self.cx = room.map.origin_x_m + (cols + 0.5) * res
        self.cy = room.map.origin_y_m + (rows + 0.5) * res

    def near(self, prev, p: GoalPickParams) -> tuple[np.ndarray, np.ndarray]:
        """Only cells at min_goal_distance_m .. max_path_length_m from ``prev`` (the plan is
        never shorter than the straight line): the tries go where a goal can be."""
        dist = np.hypot(self.cx - prev[0], self.cy - prev[1])
        i = np.nonzero((dist >= p.min_goal_distance_m) & (dist <= p.max_path_length_m))[0]
        return self.rows[i], self.cols[i]


def _with_room(room: MapRoom, rp: RoomParams) -> MapRoom:
    """``room`` with other room parameters (the costmap and components are shared)."""
    other = object.__new__(MapRoom)
    other.__dict__.update(room.__dict__)
    other.room = rp
    return other


def _pick_one(
    room, prev, rows, cols, rng, p: GoalPickParams, exits: _Cells | None = None
) -> tuple[PickedGoal | None, PickedGoal | None]:
    """One goal from ``prev`` (x, y, arrival yaw): the first valid candidate within the turn
    limit (with ``exits``: and a way out of it, :func:`_exit`), else the valid one with the
    smallest turn, then one without a way out. Returns (goal or None, the next goal its way
    out found, or None)."""
    fallback: tuple[bool, float, PickedGoal] | None = None  # (stuck there, turn, goal)
    for _ in range(p.max_tries_per_goal if len(rows) else 0):
        i = int(rng.integers(len(rows)))
        goal = _candidate(room, prev, int(rows[i]), int(cols[i]), p)
        if goal is None:
            continue
        if goal.turn_rad > p.max_turn_rad:
            rank = (False, goal.turn_rad, goal)
        elif exits is None:
            return goal, None
        else:
            found = _exit(room, goal, exits, rng, p)
            if found is not None:
                return goal, (None if found is goal else found)
            rank = (True, goal.turn_rad, goal)  # arrives well, leaves by a turn it has no room for
        if fallback is None or rank[:2] < fallback[:2]:
            fallback = rank
    return (None if fallback is None else fallback[2]), None


def _candidate(room, prev, row: int, col: int, p: GoalPickParams) -> PickedGoal | None:
    """The goal at cell (col, row) from ``prev`` when it is valid (module doc), else None."""
    res = room.map.resolution_m
    x, y = room.map.origin_x_m + (col + 0.5) * res, room.map.origin_y_m + (row + 0.5) * res
    straight = math.hypot(x - prev[0], y - prev[1])
    if straight < p.min_goal_distance_m or straight > p.max_path_length_m:
        return None  # the plan is never shorter than the straight line
    if room.cost[row, col] >= INSCRIBED:
        return None
    try:
        path = room.plan(prev[:2], (x, y))
    except NoPathError:
        return None
    xy = room.path_xy(path)
    length = path_length_m(xy)
    if length > p.max_path_length_m:
        return None
    clearance = room.path_clearance_m(path)
    if clearance < p.min_path_clearance_m:
        return None
    yaw = arrival_heading(xy, p.arrival_chord_m)
    if room.check((x, y, yaw)) is not None:
        return None
    leave = arrival_heading(xy[::-1], p.arrival_chord_m) + math.pi  # the first chord
    turn = abs(wrap_angle(leave - prev[2]))
    return PickedGoal(Pose2D(x, y, yaw), length, straight, turn, clearance)


def _exit(room, goal: PickedGoal, cells: _Cells, rng, p: GoalPickParams) -> PickedGoal | None:
    """The way out of ``goal``: ``goal`` itself when it has turn_room_m of room (to occupied
    and unknown cells: it can turn there), else a valid next goal from it within max_turn_rad
    among exit_tries random candidates (None: no way out found)."""
    if _has_room(room, goal, p):
        return goal
    rows, cols = cells.near(tuple(goal.pose), p)
    for _ in range(p.exit_tries if len(rows) else 0):
        i = int(rng.integers(len(rows)))
        nxt = _candidate(room, tuple(goal.pose), int(rows[i]), int(cols[i]), p)
        if nxt is not None and nxt.turn_rad <= p.max_turn_rad:
            return nxt
    return None


def _has_room(room, goal: PickedGoal, p: GoalPickParams) -> bool:
    """Can the guided system turn on the spot at ``goal`` (turn_room_m of room there)?"""
    c = room.cell(goal.pose.x, goal.pose.y)
    return c is not None and bool(room.room_m[c[1], c[0]] >= p.turn_room_m)
