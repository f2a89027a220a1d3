"""Scenario files (config/scenarios/*.yaml): static walls and boxes, pedestrians, start, goal.

A bad file raises adaptive_guide.params.ParamError naming the key and the file, e.g.
``walls[2]/thickness_m: -0.1 is below its minimum 0.01 (in config/scenarios/x.yaml)``.
ROS-free and pybullet-free.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from adaptive_guide.geometry import Pose2D
from adaptive_guide.params import ParamError, load_yaml, param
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


@dataclass(frozen=True)
class PedestrianSpec:
    """A pedestrian walking a polyline of [x, y] waypoints."""

    waypoints_m: list[list[float]] = param([[0.0, 0.0], [1.0, 0.0]], lo=-1e4, hi=1e4)
    speed_mps: float = param(1.0, lo=0.0, hi=3.0)
    loop: bool = False
    start_delay_s: float = param(0.0, lo=0.0, hi=1e4)
    leg_radius_m: float = param(0.055, lo=0.02, hi=0.2)
    leg_separation_m: float = param(0.2, lo=0.05, hi=0.6)

    def __post_init__(self) -> None:
        if len(self.waypoints_m) < 2 or any(len(w) != 2 for w in self.waypoints_m):
            raise ValueError("waypoints_m needs at least 2 [x, y] pairs")


@dataclass(frozen=True)
class Scenario:
    """One world. The robot starts at ``start``; ``goal`` is X_B_goal for the planner;
    ``reference_path_m`` is an optional predefined base path (the validation study's)."""

    name: str = "unnamed"
    description: str = ""
    start: PoseSpec = field(default_factory=PoseSpec)
    goal: PoseSpec = field(default_factory=PoseSpec)
    walls: list[Wall] = field(default_factory=list)
    boxes: list[Box] = field(default_factory=list)
    pedestrians: list[PedestrianSpec] = field(default_factory=list)
    reference_path_m: list[list[float]] = param([], lo=-1e4, hi=1e4)

    def __post_init__(self) -> None:
        if any(len(w) != 2 for w in self.reference_path_m):
            raise ValueError("reference_path_m needs [x, y] pairs")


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
