"""Planning of one bringup run: which nodes, with which parameters, and the goal, ROS-free.

:func:`plan_nodes` lists the nodes (config/<node>.yaml as their private parameters, the run's
overrides on top) and, with a predefined trajectory, the X_B_targets human_guidance reads;
:func:`goal_of` is X_B_goal; :func:`patrol_goals` the goals of a patrol (benchmarks).
With ``safety_supervisor`` the supervisor joins (:func:`safety_supervisor_params`) and
virtual_torques requires its /safety/alpha_limit (a silent supervisor stops the base).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from adaptive_guide.bringup.config import PLANNER_REFERENCE, BringupParams
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.guidance.human_guidance import load_targets_file
from adaptive_guide.navigation.map_io import map_from_scenario, save_map
from adaptive_guide.robot_description import PACKAGE_ROOT

CONFIG_DIR = PACKAGE_ROOT / "config"
MAPS_DIR = CONFIG_DIR / "maps"

#: Debian's ros-robot-state-publisher (launch/robot.launch starts the same, at the same rate)
ROBOT_STATE_PUBLISHER = "/usr/lib/robot_state_publisher/robot_state_publisher"
#: tf of the arm links [Hz], as often as the emulator's /joint_states: ee_link (the legs
#: tracker's handle, per scan) comes from this chain alone
ROBOT_STATE_PUBLISHER_HZ = 50.0

Target = tuple[float, float, float]  # x [m], y [m], yaw [rad] in odom


@dataclass(frozen=True)
class NodeSpec:
    """A node to start: nodes/<name>, its private parameters and extra ROS args."""

    name: str
    params: dict[str, Any]
    args: tuple[str, ...] = ()
    # a program that is not nodes/<name> (a Debian ROS node), run with the same env and args
    executable: str = ""


def node_yaml(name: str) -> dict[str, Any]:
    """config/<name>.yaml as a dict (empty when the file does not exist)."""
    path = CONFIG_DIR / f"{name}.yaml"
    data = yaml.safe_load(path.read_text()) if path.exists() else None
    return data or {}


def write_targets_csv(points: list[list[float]], path: Path) -> Path:
    """A predefined trajectory (x_m, y_m per line) for human_guidance's ~targets_file."""
    lines = ["# x_m, y_m (odom): predefined X_B_targets written by scripts/bringup"]
    lines += [f"{p[0]:.4f}, {p[1]:.4f}" for p in points]
    path.write_text("\n".join(lines) + "\n")
    return path


def densify(points: list[list[float]], spacing_m: float = 0.1) -> list[list[float]]:
    """Targets every ``spacing_m`` along a polyline (Alg. 1 picks the first one >= D1 away)."""
    out: list[list[float]] = []
    for (x0, y0), (x1, y1) in itertools.pairwise(points):
        n = max(1, math.ceil(math.hypot(x1 - x0, y1 - y0) / spacing_m))
        out += [[x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n] for i in range(n)]
    if points:
        out.append(list(points[-1]))
    return out


def _targets_file(cfg: BringupParams, scenario: Scenario, run_dir: Path) -> Path:
    """The predefined trajectory's file: the scenario's reference path (written into the run
    folder) or the file given as --planner."""
    if cfg.planner == PLANNER_REFERENCE:
        if len(scenario.reference_path_m) < 2:
            raise ValueError(f"scenario {scenario.name} has no reference_path_m")
        return write_targets_csv(densify(scenario.reference_path_m), run_dir / "targets.csv")
    path = Path(cfg.planner).resolve()
    if not path.exists():
        raise FileNotFoundError(f"no targets file {path}")
    return path


def plan_nodes(
    cfg: BringupParams, scenario_file: Path, scenario: Scenario, run_dir: Path
) -> tuple[list[NodeSpec], list[Target] | None]:
    """The nodes of this run with their parameters (the emulator last: /clock starts once the
    rest listens); and the predefined targets (None with the planner node)."""
    specs: list[NodeSpec] = []
    if cfg.human_pose_source == "legs_tracker":
        specs.append(NodeSpec("legs_tracker", node_yaml("legs_tracker")))
    static_targets = None
    hg = node_yaml("human_guidance")
    if cfg.uses_planner_node:
        # the scenario's own map (its world is built from it) or config/maps/<scenario>.yaml
        map_yaml = scenario.map_path or MAPS_DIR / f"{scenario.name}.yaml"
        if not map_yaml.exists() and cfg.scenario_map:
            # no surveyed map of this world: its own walls and boxes (as the in-process lane's
            # PlannerTargets uses), so the goal may lie beyond the lasers-only window
            map_yaml = save_map(map_from_scenario(scenario), run_dir / "map.yaml")
        if map_yaml.exists():  # else: the planner's lasers-only costmap window
            mp = {**node_yaml("map_publisher"), "map_file": str(map_yaml)}
            specs.append(NodeSpec("map_publisher", mp))
        specs.append(NodeSpec("obstacle_avoidance", node_yaml("obstacle_avoidance")))
        hg["targets_file"] = ""
    else:
        path = _targets_file(cfg, scenario, run_dir)
        static_targets = [tuple(t) for t in load_targets_file(path)]
        hg["targets_file"] = str(path)
    specs.append(NodeSpec("human_guidance", hg))
    ap = {**node_yaml("adaptive_pulling"), "mode": cfg.condition}
    specs.append(NodeSpec("adaptive_pulling", ap))
    vt = node_yaml("virtual_torques")
    ba = node_yaml("base_admittance")
    if cfg.safety_supervisor:
        specs.append(NodeSpec("safety_supervisor", safety_supervisor_params(cfg)))
        # a configured supervisor that is silent is a stop (torque off and the brake on)
        vt["require_alpha_limit"] = True
        ba["require_alpha_limit"] = True
    specs.append(NodeSpec("virtual_torques", vt))
    specs.append(NodeSpec("base_admittance", ba))
    specs += speech_specs(run_dir)
    # tf map -> odom (REP-105) where no localiser runs: the emulator's odom is the map frame
    specs.append(NodeSpec("map_odom", node_yaml("map_odom")))
    # tf of every arm link from /joint_states and /robot_description (rviz, tools)
    rsp = {"publish_frequency": ROBOT_STATE_PUBLISHER_HZ}
    specs.append(NodeSpec("robot_state_publisher", rsp, executable=ROBOT_STATE_PUBLISHER))
    emu = node_yaml("emulator")
    emu.update(
        publish_robot_tf=False,  # robot_state_publisher's links (one parent per tf frame)
        scenario=str(scenario_file),
        subject_id=cfg.subject_id,
        seed=cfg.seed,
        real_time_factor=cfg.real_time_factor,
    )
    specs.append(NodeSpec("emulator", emu))
    return specs, static_targets


def speech_specs(run_dir: Path) -> list[NodeSpec]:
    """The speech node (one WAV per sentence in <run>/speech/, <run>/speech.jsonl) and the
    cues node that feeds it (docs/speech.md)."""
    sp = {**node_yaml("speech"), "output_dir": str(run_dir)}
    return [NodeSpec("speech", sp), NodeSpec("speech_cues", node_yaml("speech_cues"))]


def safety_supervisor_params(cfg: BringupParams) -> dict[str, Any]:
    """config/safety_supervisor.yaml fitted to the graph: without the planner node nobody
    publishes targets (that source goes); with the ground truth as Σ_H there is no tracker
    status (the tracker checks are off)."""
    ss = node_yaml("safety_supervisor")
    if not cfg.uses_planner_node:
        ss["sources"] = [s for s in ss.get("sources", []) if s.get("name") != "targets"]
    if cfg.human_pose_source == "ground_truth":
        for check in ("tracker_lost", "tracker_coasting"):
            ss[check] = {**ss.get(check, {}), "policy": "off"}
    return ss


def patrol_goals(scenario: Scenario) -> list[Target]:
    """The scenario's reference_path_m as a closed loop of goals, starting with the point after
    the start; each goal's yaw points to the next one."""
    pts = [tuple(p) for p in scenario.reference_path_m]
    if len(pts) < 2:
        raise ValueError(f"scenario {scenario.name}: a patrol needs reference_path_m points")
    loop = pts[1:] + pts[:1]
    return [
        (a[0], a[1], math.atan2(b[1] - a[1], b[0] - a[0]))
        for a, b in zip(loop, loop[1:] + loop[:1], strict=True)
    ]


def goal_of(scenario: Scenario, static_targets: list[Target] | None) -> Target:
    """X_B_goal: the scenario's goal; with a predefined trajectory its last target."""
    if static_targets:
        x, y, yaw = static_targets[-1]
        return (float(x), float(y), float(yaw))
    g = scenario.goal
    return (g.x_m, g.y_m, g.yaw_rad)
