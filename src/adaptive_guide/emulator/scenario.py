"""Scenario files (config/scenarios/*.yaml): static walls and boxes and/or a map_server map
(``map:``, its occupied cells become walls: emulator/map_world.py), pedestrians (oblivious or
social, with pauses; the social force's parameters under ``social_force:``), start, goal,
and fault events (``events:``, docs/emulator.md "Fault events"). Every position is in the
scenario's frame, which is the map's frame and the emulator's odom.

A bad file raises adaptive_guide.params.ParamError naming the key and the file, e.g.
``walls[2]/thickness_m: -0.1 is below its minimum 0.01 (in config/scenarios/x.yaml)``.
ROS-free and pybullet-free.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, ClassVar

from adaptive_guide.emulator.map_world import OCCUPIED_THRESHOLD, map_to_cell
from adaptive_guide.emulator.pedestrian import BODY_RADIUS_M
from adaptive_guide.emulator.social_force import SocialForceParams
from adaptive_guide.geometry import Pose2D
from adaptive_guide.navigation.map_io import MapError, OccupancyMap, load_map
from adaptive_guide.params import ParamError, from_mapping, load_yaml, param
from adaptive_guide.robot_description import PACKAGE_ROOT

SCENARIO_DIR = PACKAGE_ROOT / "config" / "scenarios"


@dataclass(frozen=True)
class PoseSpec:
    """A validated planar pose of a scenario file (keys ``x_m``, ``y_m``, ``yaw_rad``); the
    geometry type is :meth:`pose`."""

    x_m: float = param(0.0, lo=-1e4, hi=1e4)
    y_m: float = param(0.0, lo=-1e4, hi=1e4)
    yaw_rad: float = param(0.0, lo=-2 * math.pi, hi=2 * math.pi)

    def pose(self) -> Pose2D:
        """The pose as :class:`adaptive_guide.geometry.Pose2D` (x [m], y [m], yaw [rad], the
        yaw as written: not wrapped)."""
        return Pose2D(self.x_m, self.y_m, self.yaw_rad)


@dataclass(frozen=True)
class Wall:
    """A straight wall from (x0, y0) to (x1, y1)."""

    x0_m: float = param(lo=-1e4, hi=1e4)
    y0_m: float = param(lo=-1e4, hi=1e4)
    x1_m: float = param(lo=-1e4, hi=1e4)
    y1_m: float = param(lo=-1e4, hi=1e4)
    thickness_m: float = param(0.1, lo=0.01, hi=5.0)
    height_m: float = param(2.0, lo=0.05, hi=10.0)


@dataclass(frozen=True)
class Box:
    """A box standing on the floor, centred at (x, y), yawed."""

    x_m: float = param(lo=-1e4, hi=1e4)
    y_m: float = param(lo=-1e4, hi=1e4)
    size_x_m: float = param(lo=0.01, hi=100.0)
    size_y_m: float = param(lo=0.01, hi=100.0)
    height_m: float = param(1.0, lo=0.05, hi=10.0)
    yaw_rad: float = param(0.0, lo=-2 * math.pi, hi=2 * math.pi)


#: pedestrian behaviours: walks its polyline whatever happens (the worst case), or avoids
#: people, the robot and walls by the social force model (emulator/social_force.py)
BEHAVIOURS = ("oblivious", "social")


@dataclass(frozen=True)
class PedestrianSpec:
    """A pedestrian walking a polyline of [x, y] waypoints at ``speed_mps`` (the social one's
    desired speed v0), back and forth if ``loop``, pausing ``wait_s[i]`` [s] at waypoint i
    (default: no pauses), with a body disc of ``body_radius_m`` for contacts and the social
    force. ``behaviour``: ``oblivious`` (default) or ``social``."""

    waypoints_m: list[list[float]] = param([[0.0, 0.0], [1.0, 0.0]], lo=-1e4, hi=1e4)
    speed_mps: float = param(1.0, lo=0.0, hi=3.0)
    loop: bool = False
    start_delay_s: float = param(0.0, lo=0.0, hi=1e4)
    leg_radius_m: float = param(0.055, lo=0.02, hi=0.2)
    leg_separation_m: float = param(0.2, lo=0.05, hi=0.6)
    behaviour: str = "oblivious"
    wait_s: list[float] = param([], lo=0.0, hi=1e4)
    body_radius_m: float = param(BODY_RADIUS_M, lo=0.05, hi=1.0)

    def __post_init__(self) -> None:
        if len(self.waypoints_m) < 2 or any(len(w) != 2 for w in self.waypoints_m):
            raise ValueError("waypoints_m needs at least 2 [x, y] pairs")

    def check(self, key: str) -> None:
        """ParamError naming the full key (``pedestrians[1]/wait_s``) for a bad behaviour or a
        wait_s that does not give one pause per waypoint; ``key`` is the pedestrian's."""
        if self.behaviour not in BEHAVIOURS:
            raise ParamError(
                f"{key}/behaviour: {self.behaviour!r} is not one of {', '.join(BEHAVIOURS)}"
            )
        if self.wait_s and len(self.wait_s) != len(self.waypoints_m):
            raise ParamError(
                f"{key}/wait_s: {len(self.wait_s)} pauses for {len(self.waypoints_m)} waypoints"
                " (one per waypoint [s], or none)"
            )

    @property
    def social(self) -> bool:
        return self.behaviour == "social"


# ==================================================================== fault events
#: the scan topics a laser_dropout may silence
SCAN_TOPICS = ("/scan_front", "/scan_rear")


@dataclass(frozen=True, kw_only=True)
class FaultEvent:
    """One scheduled fault: fires once, ``at_s`` [s] of sim time after the event clock starts
    (the emulator's start, or the first goal in the ROS graph: ``events/clock_starts_at_goal``)
    or once the base has travelled ``after_m`` [m] (path length since the emulator's start).
    Exactly one of the two is given. Subclasses add their kind's keys (SI units)."""

    kind: ClassVar[str] = ""
    at_s: float | None = param(None, lo=0.0, hi=1e6)
    after_m: float | None = param(None, lo=0.0, hi=1e6)

    def __post_init__(self) -> None:
        if (self.at_s is None) == (self.after_m is None):
            raise ValueError(f"{self.kind} needs exactly one of at_s [s] or after_m [m]")

    @property
    def duration(self) -> float | None:
        """How long the fault lasts [s] sim, for the timed kinds; None otherwise."""
        return getattr(self, "duration_s", None)

    def details(self) -> dict[str, Any]:
        """The kind's own keys and values (everything but the trigger)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in _TRIGGER}


_TRIGGER = ("at_s", "after_m")


@dataclass(frozen=True, kw_only=True)
class LetGo(FaultEvent):
    """The hand leaves the handle (hand force 0); the person stands, or keeps walking alone."""

    kind: ClassVar[str] = "let_go"
    keep_walking: bool = False


@dataclass(frozen=True, kw_only=True)
class Regrasp(FaultEvent):
    """The person reaches for the handle: the hand holds it again once it is within reach."""

    kind: ClassVar[str] = "regrasp"


@dataclass(frozen=True, kw_only=True)
class StopWalking(FaultEvent):
    """The person stops walking (stands; still holding if they held) until resume_walking."""

    kind: ClassVar[str] = "stop_walking"


@dataclass(frozen=True, kw_only=True)
class ResumeWalking(FaultEvent):
    """The person walks again (guided: when pulled; alone: at the preferred speed)."""

    kind: ClassVar[str] = "resume_walking"


@dataclass(frozen=True, kw_only=True)
class StepAside(FaultEvent):
    """The person steps sideways by distance_m [m] (+ = to their left, - = right)."""

    kind: ClassVar[str] = "step_aside"
    distance_m: float = param(lo=-3.0, hi=3.0)

    def __post_init__(self) -> None:
        super().__post_init__()
        if abs(self.distance_m) < 0.01:
            raise ValueError("distance_m: a side step needs at least 0.01 m")


@dataclass(frozen=True, kw_only=True)
class LaserDropout(FaultEvent):
    """One scanner's topic goes silent for duration_s [s] sim."""

    kind: ClassVar[str] = "laser_dropout"
    topic: str = param()
    duration_s: float = param(lo=0.0, hi=1e5, lo_open=True)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.topic not in SCAN_TOPICS:
            raise ValueError(f"topic: {self.topic!r} is not a scan topic {SCAN_TOPICS}")


@dataclass(frozen=True, kw_only=True)
class OdomFreeze(FaultEvent):
    """/odom and the odom -> base_link tf stop updating (the last is held) for duration_s."""

    kind: ClassVar[str] = "odom_freeze"
    duration_s: float = param(lo=0.0, hi=1e5, lo_open=True)


@dataclass(frozen=True, kw_only=True)
class EStop(FaultEvent):
    """/e_stop true (latched) at the event, false duration_s [s] sim later."""

    kind: ClassVar[str] = "e_stop"
    duration_s: float = param(lo=0.0, hi=1e5, lo_open=True)


#: kind -> its dataclass
EVENT_KINDS: dict[str, type[FaultEvent]] = {
    c.kind: c
    for c in (
        LetGo,
        Regrasp,
        StopWalking,
        ResumeWalking,
        StepAside,
        LaserDropout,
        OdomFreeze,
        EStop,
    )
}


def parse_event(data: Any, namespace: str) -> FaultEvent:
    """One ``events:`` entry (a mapping with ``kind``) as its validated dataclass; ParamError
    names the key's full name (``events[2]/duration_s``)."""
    if isinstance(data, FaultEvent):
        return data
    if not isinstance(data, Mapping):
        raise ParamError(f"{namespace}: expected a mapping with a kind, got {data!r}")
    if "kind" not in data:
        raise ParamError(f"{namespace}/kind: missing parameter (one of {', '.join(EVENT_KINDS)})")
    kind = data["kind"]
    if kind not in EVENT_KINDS:
        raise ParamError(
            f"{namespace}/kind: unknown event kind {kind!r} (known: {', '.join(EVENT_KINDS)})"
        )
    rest = {k: v for k, v in data.items() if k != "kind"}
    return from_mapping(EVENT_KINDS[kind], rest, namespace=namespace)


def parse_events(data: Any, namespace: str = "events") -> tuple[FaultEvent, ...]:
    """The ``events:`` list of a scenario (mappings or FaultEvents) as validated events."""
    if data is None:
        return ()
    if not isinstance(data, list | tuple):
        raise ParamError(f"{namespace}: expected a list of events, got {data!r}")
    return tuple(parse_event(d, f"{namespace}[{i}]") for i, d in enumerate(data))


@dataclass(frozen=True)
class Scenario:
    """One world. The robot starts at ``start``; ``goal`` is X_B_goal for the planner;
    ``reference_path_m`` is an optional predefined base path (the validation study's).

    ``map``: an optional map_server YAML (a path relative to the repository root, e.g.
    ``../shared/data/maps/willow-full-0.05.yaml``, or absolute), loaded here: its cells of at
    least ``map_occupied_threshold`` become walls ``map_wall_height_m`` [m] high, beside the
    walls and boxes; start, goal and pedestrians are in its frame. A map that does not load,
    or a start or goal off the map or on an occupied cell, is a ParamError naming the key."""

    name: str = "unnamed"
    description: str = ""
    start: PoseSpec = field(default_factory=PoseSpec)
    goal: PoseSpec = field(default_factory=PoseSpec)
    walls: list[Wall] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    pedestrians: list[PedestrianSpec] = field(default_factory=list)
    reference_path_m: list[list[float]] = param([], lo=-1e4, hi=1e4)
    # the social pedestrians' model parameters (Helbing & Molnar 1995 values by default)
    social_force: SocialForceParams = field(default_factory=SocialForceParams)
    # FaultEvents in the order of the file (given as mappings with a kind, parsed here: the
    # parameter loader passes a bare ``tuple`` field through unconverted)
    events: tuple = ()
    map: str = ""
    map_wall_height_m: float = param(2.0, lo=0.05, hi=10.0)
    map_occupied_threshold: int = param(OCCUPIED_THRESHOLD, lo=1, hi=100)

    def __post_init__(self) -> None:
        if any(len(w) != 2 for w in self.reference_path_m):
            raise ValueError("reference_path_m needs [x, y] pairs")
        for i, ped in enumerate(self.pedestrians):
            ped.check(f"pedestrians[{i}]")
        object.__setattr__(self, "events", parse_events(self.events))
        object.__setattr__(self, "_grid", self._load_map())

    def _load_map(self) -> OccupancyMap | None:
        """The ``map:`` grid (rotated origins allowed), start and goal checked on it."""
        if not self.map:
            return None
        try:
            grid = load_map(self.map_path, allow_rotated=True)
        except MapError as e:
            raise ParamError(f"map: {e}") from e
        for key in ("start", "goal"):
            pose = getattr(self, key)
            cell = map_to_cell(grid, pose.x_m, pose.y_m)
            where = f"({pose.x_m}, {pose.y_m})"
            if cell is None:
                raise ParamError(f"{key}: {where} is off the map {self.map_path}")
            if grid.data[cell] >= self.map_occupied_threshold:
                raise ParamError(f"{key}: {where} is on an occupied cell of {self.map_path}")
        return grid

    @property
    def map_path(self) -> Path | None:
        """The ``map:`` YAML as an absolute path (None without one)."""
        if not self.map:
            return None
        p = Path(self.map)
        return p if p.is_absolute() else (PACKAGE_ROOT / p).resolve()

    @property
    def grid(self) -> OccupancyMap | None:
        """The ``map:`` as loaded (its cells in ``data[row, col]``), None without one."""
        return self._grid  # type: ignore[attr-defined]


def scenario_path(name_or_path: str | Path) -> Path:
    """A scenario's file: a path, or a name under config/scenarios/ (with or without .yaml)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml"):
        return p if p.is_absolute() else (PACKAGE_ROOT / p if not p.exists() else p)
    return SCENARIO_DIR / f"{p.name}.yaml"


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load and validate a scenario; ParamError names the key and the file."""
    path = scenario_path(name_or_path)
    if not path.exists():
        known = ", ".join(sorted(f.stem for f in SCENARIO_DIR.glob("*.yaml")))
        raise ParamError(f"{path}: no such scenario file (known: {known})")
    return load_yaml(Scenario, path, strict=False)
