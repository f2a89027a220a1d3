"""The body of nodes/map_publisher, ROS-free: which file, and the grid it serves.

The map is read as map_server reads it (navigation.map_io.load_map). A rotated origin
(yaw != 0) is allowed here, as in the emulator's worlds, and the grid is served resampled onto
an unrotated grid of the same resolution (map_io.axis_aligned: a wall is never lost), because
obstacle_avoidance's costmap needs an unrotated /map; the emulator builds the same map
rotated, so the served map and the world agree where they overlap to within a cell.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from adaptive_guide.navigation.map_io import OccupancyMap, axis_aligned, load_map
from adaptive_guide.robot_description import PACKAGE_ROOT

MAPS_DIR = PACKAGE_ROOT / "config" / "maps"


@dataclass(frozen=True)
class MapPublisherParams:
    # a YAML path (absolute, or relative to the working directory or the repository root;
    # the bringup passes a scenario's ``map:`` here) or a name under config/maps/
    map_file: str = "corridor_two_turns"
    frame_id: str = "map"


def resolve_map_file(map_file: str) -> Path:
    """The map's YAML: a name under config/maps/ (no .yaml suffix) or a path (absolute, from
    the working directory if it exists there, else from the repository root)."""
    path = Path(map_file)
    if path.suffix not in (".yaml", ".yml"):
        return MAPS_DIR / f"{map_file}.yaml"
    if path.is_absolute() or path.exists():
        return path
    return PACKAGE_ROOT / path


def served_map(map_file: str, frame_id: str = "map") -> tuple[OccupancyMap, str]:
    """The grid to publish and a note for the log ("" or how a rotated map was served);
    map_io.MapError (naming the file and the reason) when the map does not load."""
    path = resolve_map_file(map_file)
    m = load_map(path, frame_id=frame_id, allow_rotated=True)
    if m.origin_yaw_rad == 0.0:
        return m, ""
    flat = axis_aligned(m)
    note = (
        f"origin yaw {m.origin_yaw_rad:.4f} rad: served on an unrotated {flat.width}x"
        f"{flat.height} grid (the planner needs one)"
    )
    return flat, note
