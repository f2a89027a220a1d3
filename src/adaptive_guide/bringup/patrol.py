"""The goals of a patrol run (``scripts/bringup --patrol loop|random``), ROS-free.

- ``loop`` (benchmarks): the scenario's reference_path_m as a closed loop
  (:func:`adaptive_guide.bringup.planning.patrol_goals`).
- ``random``: ``--goals N`` goals picked on the map the planner gets in this run (the
  map_publisher's ``map_file`` in the node plan, so the picker and the planner see one map) by
  :func:`adaptive_guide.navigation.places.pick_goals`, from the scenario's start, seeded with
  the run's ``--seed``: each reachable in the planner's costmap graph, ``min_goal_distance_m``
  from the previous one, with room for the guided system. Each goal gets a time budget (sim)
  of ``goal_base_time_s + path_length / goal_min_speed_mps``; the run's timeout is raised to
  their sum (plus the start-up) when it is shorter.

Both are driven by :class:`adaptive_guide.evaluation.patrol.PatrolDriver` in the run monitor.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from adaptive_guide.bringup.config import RandomPatrolParams
from adaptive_guide.bringup.planning import NodeSpec, Target, patrol_goals
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.navigation.places import MapRoom, PickedGoal, pick_goals

PATROL_LOOP = "loop"
PATROL_RANDOM = "random"
PATROL_KINDS = (PATROL_LOOP, PATROL_RANDOM)


@dataclass(frozen=True)
class PatrolPlan:
    """A patrol's goals (odom = the map frame in the emulator), their budgets [s] (None: loop)
    and, for a random patrol, what the picker chose (for the report)."""

    kind: str
    goals: list[Target]
    budgets_s: list[float] | None = None
    picked: list[PickedGoal] | None = None
    map_file: str | None = None

    def report(self) -> dict:
        """report.json ``patrol_plan``."""
        out: dict = {"kind": self.kind, "goals": [list(g) for g in self.goals]}
        if self.picked is not None:
            out["planned_path_length_m"] = [g.path_length_m for g in self.picked]
            out["straight_m"] = [g.straight_m for g in self.picked]
            out["turn_rad"] = [g.turn_rad for g in self.picked]
            out["path_clearance_m"] = [g.path_clearance_m for g in self.picked]
            out["budgets_s"] = self.budgets_s
            out["map_file"] = self.map_file
        return out


def planner_map_file(specs: list[NodeSpec]) -> str | None:
    """The map the planner gets in this run: map_publisher's ``map_file`` (None: no /map)."""
    for s in specs:
        if s.name == "map_publisher":
            return str(s.params.get("map_file") or "") or None
    return None


def random_patrol(
    map_file: str | Path,
    scenario: Scenario,
    n_goals: int,
    seed: int,
    params: RandomPatrolParams | None = None,
) -> PatrolPlan:
    """``n_goals`` random goals on ``map_file`` from the scenario's start (module doc);
    ValueError with the picker's reason when it cannot find them."""
    p = params or RandomPatrolParams()
    room = MapRoom.from_yaml(map_file, room=p.picker.room)
    s = scenario.start
    picked = pick_goals(room, (s.x_m, s.y_m, s.yaw_rad), n_goals, seed, p.picker)
    budgets = [p.goal_base_time_s + g.path_length_m / p.goal_min_speed_mps for g in picked]
    goals = [(g.pose.x, g.pose.y, g.pose.yaw) for g in picked]
    return PatrolPlan(PATROL_RANDOM, goals, budgets, picked, str(map_file))


def plan_patrol(
    kind: str | None,
    specs: list[NodeSpec],
    scenario: Scenario,
    n_goals: int,
    seed: int,
    params: RandomPatrolParams | None = None,
) -> PatrolPlan | None:
    """The run's patrol (None without one); ValueError when a random patrol has no map."""
    if kind is None:
        return None
    if kind == PATROL_LOOP:
        return PatrolPlan(PATROL_LOOP, patrol_goals(scenario))
    if kind != PATROL_RANDOM:
        raise ValueError(f"patrol must be one of {PATROL_KINDS}, got {kind!r}")
    map_file = planner_map_file(specs)
    if map_file is None:
        raise ValueError(
            "--patrol random needs the planner node with a map (map_publisher): "
            "a scenario map or config/maps/<scenario>.yaml"
        )
    return random_patrol(map_file, scenario, n_goals, seed, params)
