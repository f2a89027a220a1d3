"""``scripts/bringup --destination NAME`` and nodes/destination in the graph, ROS-free.

When the map the planner gets in this run (the map_publisher's ``map_file``) has a places
file (:func:`adaptive_guide.navigation.places.places_path`: ``<map stem>.places.yaml`` beside
it or in config/maps/), nodes/destination joins the graph with that map (config/destination.yaml
plus ``map_file``), so a person can pick a place with scripts/guide during the run. With
``--destination NAME`` the name is matched here as the node matches it
(:class:`~adaptive_guide.guide.matching.PlaceMatcher`, the same parameters): the place's pose
is the run's goal for the judge and the report, and the run monitor sends the name on
/guide/destination (the node sends the planner its goal). A name the node would refuse fails
the run before anything starts, with the node's own refusal sentence.
"""

from __future__ import annotations

from dataclasses import dataclass

from adaptive_guide.bringup.patrol import planner_map_file
from adaptive_guide.bringup.planning import NodeSpec, Target, node_yaml
from adaptive_guide.guide.destination import DestinationCore, DestinationParams
from adaptive_guide.guide.matching import MATCHED
from adaptive_guide.navigation.map_publisher_core import resolve_map_file
from adaptive_guide.navigation.places import places_path, read_places
from adaptive_guide.params import from_mapping

NODE = "destination"


@dataclass(frozen=True)
class DestinationPlan:
    """``--destination``: what was asked, the place it matched and its pose (map frame =
    the emulator's odom)."""

    asked: str
    place: str
    goal: Target


def with_destination_node(
    specs: list[NodeSpec], name: str | None
) -> tuple[list[NodeSpec], DestinationPlan | None]:
    """``specs`` with nodes/destination before the emulator when the planner's map has a
    places file, and the plan of ``--destination name`` (None without one); ValueError when
    a name is asked for and there are no places, or the node would refuse it."""
    map_file = planner_map_file(specs)
    places_file = places_path(resolve_map_file(map_file)) if map_file else None
    if places_file is None or not places_file.is_file():
        if name is not None:
            where = f"map {map_file} has no {places_file.name}" if map_file else "no map"
            raise ValueError(
                f"--destination {name!r}: the planner has {where} (a places file "
                "<map stem>.places.yaml beside the map or in config/maps/; docs/destination.md)"
            )
        return specs, None
    dp = {**node_yaml(NODE), "map_file": map_file}
    i = next((k for k, s in enumerate(specs) if s.name == "emulator"), len(specs))
    specs = [*specs[:i], NodeSpec(NODE, dp), *specs[i:]]
    if name is None:
        return specs, None
    params = from_mapping(DestinationParams, dp, namespace=f"/{NODE}", strict=True)
    places = read_places(places_file)  # the node checks them against the map at its start
    core = DestinationCore(places, params)
    m = core.matcher.match(name)
    if m.kind != MATCHED:
        raise ValueError(f"--destination {name[:80]!r} refused: {core.refusal(name, m)}")
    p = places[m.place]
    return specs, DestinationPlan(name, m.place, (p.x, p.y, p.yaw))
