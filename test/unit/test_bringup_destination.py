"""scripts/bringup --destination NAME, ROS-free: nodes/destination joins the graph when the
planner's map has a places file, and the name is matched as the node matches it."""

from __future__ import annotations

import pytest

from adaptive_guide.bringup.destination import with_destination_node
from adaptive_guide.bringup.planning import NodeSpec
from adaptive_guide.robot_description import PACKAGE_ROOT

WILLOW = (PACKAGE_ROOT / "../shared/data/maps/willow-full-0.05.yaml").resolve()


def graph(map_file: str | None) -> list[NodeSpec]:
    specs = [NodeSpec("obstacle_avoidance", {}), NodeSpec("emulator", {})]
    if map_file is not None:
        specs.insert(0, NodeSpec("map_publisher", {"map_file": map_file}))
    return specs


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not here")
def test_a_map_with_places_gets_the_node_and_the_place_goal():
    specs, plan = with_destination_node(graph(str(WILLOW)), "Meeting")
    names = [s.name for s in specs]
    assert names == ["map_publisher", "obstacle_avoidance", "destination", "emulator"]
    dest = specs[2].params
    assert dest["map_file"] == str(WILLOW) and dest["match"]["near_miss_cutoff"] == 0.8
    assert plan is not None and plan.place == "meeting_room" and plan.asked == "Meeting"
    assert plan.goal == (30.0, 35.25, -1.5708)
    specs, plan = with_destination_node(graph(str(WILLOW)), None)
    assert "destination" in [s.name for s in specs] and plan is None


@pytest.mark.skipif(not WILLOW.exists(), reason="the shared Willow map is not here")
def test_a_name_the_node_would_refuse_fails_before_the_run():
    with pytest.raises(ValueError, match="could be office north west or office south west"):
        with_destination_node(graph(str(WILLOW)), "office")
    with pytest.raises(ValueError, match="too long"):
        with_destination_node(graph(str(WILLOW)), "x" * 10_000)


def test_no_places_no_node_and_no_destination():
    specs, plan = with_destination_node(graph("corridor_two_turns"), None)
    assert [s.name for s in specs] == ["map_publisher", "obstacle_avoidance", "emulator"]
    assert plan is None
    with pytest.raises(ValueError, match=r"has no corridor_two_turns\.places\.yaml"):
        with_destination_node(graph("corridor_two_turns"), "kitchen")
    with pytest.raises(ValueError, match="no map"):
        with_destination_node(graph(None), "kitchen")
